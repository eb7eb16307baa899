/* Bushing: a linear 6-DOF spring-damper between two markers (isolators,
 * flexure hinges), acting at P_A with the exactly opposite wrench on B. */
#include <stdlib.h>
#include <string.h>

#include "ns_elements.h"

/* wrench on A in W (force, moment about P_A's world position); w (may be
 * NULL) gets it in P_B's axes and q the relative pose [δ; φ] and its rates */
static void bushing_wrench(const ns_model* m, const ns_element* e, const ns_data* d, double fW[3], double mW[3],
                           double pA[3], double w_out[6], double q_out[12])
{
  const ns_bushing_params* p = e->p;
  const ns_marker* ma = &m->marker[p->marker_a];
  const ns_marker* mb = &m->marker[p->marker_b];
  const ns_body_state* A = ns_body_state_of(d, e->a);
  const ns_body_state* B = ns_body_state_of(d, e->b);
  double vA[3], pB[3], vB[3], RB[9], RA[9], Rrel[9];
  ns_point_state(d, e->a, ma->T.p, pA, vA);
  ns_point_state(d, e->b, mb->T.p, pB, vB);
  ns_m3_mul(RA, A->T.R, ma->T.R);
  ns_m3_mul(RB, B->T.R, mb->T.R);

  /* relative pose of P_A in P_B: δ, φ = log(R_rel), and their rates */
  double q[12], dr[3], t3[3], t4[3], dw[3], rel[3];
  ns_v3_sub(dr, pA, pB);
  ns_relative_point(m, d, e->a, ma->T.p, e->b, mb->T.p, rel);
  ns_m3_mul_tv(q, mb->T.R, rel);
  ns_m3_tmul(Rrel, RB, RA);
  ns_rotvec_from_R(q + 3, Rrel);
  ns_v3_cross(t3, B->w, dr);
  ns_v3_sub(t4, vA, vB);
  ns_v3_sub(t4, t4, t3);
  ns_m3_mul_tv(q + 6, RB, t4);
  ns_v3_sub(dw, A->w, B->w);
  ns_m3_mul_tv(q + 9, RB, dw);

  /* w = W0 − K [δ; φ] − C [δ̇; φ̇], in P_B's axes */
  double w[6];
  for (int i = 0; i < 6; i++) {
    double s = p->W0[i];
    for (int j = 0; j < 6; j++) s -= p->K[6 * i + j] * q[j] + p->C[6 * i + j] * q[6 + j];
    w[i] = s;
  }
  ns_m3_mul_v(fW, RB, w);
  ns_m3_mul_v(mW, RB, w + 3);
  if (w_out) memcpy(w_out, w, sizeof w);
  if (q_out) memcpy(q_out, q, sizeof q);
}

static int bushing_force(const ns_model* m, ns_data* d, const ns_element* e)
{
  double f[3], mo[3], pA[3], nf[3], nm[3];
  bushing_wrench(m, e, d, f, mo, pA, NULL, NULL);
  ns_v3_scale(nf, f, -1.0);
  ns_v3_scale(nm, mo, -1.0);
  ns_apply_force(m, d, e->a, f, pA);
  ns_apply_moment(d, e->a, mo);
  ns_apply_force(m, d, e->b, nf, pA);
  ns_apply_moment(d, e->b, nm);
  return 0;
}

static void bushing_report(const ns_model* m, const ns_data* d, const ns_element* e, ns_element_report* r)
{
  double f[3], mo[3], pA[3], arm[3], t3[3];
  bushing_wrench(m, e, d, f, mo, pA, NULL, NULL);
  r->gap_m = r->stiffness_Npm = NAN;
  r->force_N = ns_v3_norm(f);
  ns_v3_copy(r->wrench_A, f);
  ns_v3_sub(arm, pA, ns_body_state_of(d, e->a)->T.p);
  ns_v3_cross(t3, arm, f);
  ns_v3_add(r->wrench_A + 3, t3, mo);
}

/* J_r⁻¹(φ) v: the rotation vector's change δφ for a body-frame turn v of
 * R(φ) (R(φ + δφ) = R(φ) exp([v]×)): v + ½ φ × v + β φ × (φ × v),
 * β = 1/θ² − (1 + cos θ)/(2 θ sin θ) → 1/12 + θ²/720 for small θ */
static void jr_inv(double o[3], const double phi[3], const double v[3])
{
  double th = ns_v3_norm(phi), a[3], b[3];
  double beta = th < 1e-3 ? 1.0 / 12 + th * th / 720 : 1 / (th * th) - (1 + cos(th)) / (2 * th * sin(th));
  ns_v3_cross(a, phi, v);
  ns_v3_cross(b, phi, a);
  for (int i = 0; i < 3; i++) o[i] = v[i] + 0.5 * a[i] + beta * b[i];
}

/* the tangent of the bushing's generalized forces (ns_tangent_fn):
 * δq = [R_mbᵀ δρ; J_r⁻¹(φ) ε] with ε = R_maᵀ η_a − R_relᵀ R_mbᵀ η_b, the rates'
 * tangents, δw = −K δq − C δq̇, turned into W with R_b R_mb, and the arms */
static void bushing_tangent(const ns_model* m, const ns_data* d, const ns_element* e, const ns_tangent t[2],
                            double dg[12])
{
  const ns_bushing_params* p = e->p;
  const ns_marker* ma = &m->marker[p->marker_a];
  const ns_marker* mb = &m->marker[p->marker_b];
  const ns_body_state* A = ns_body_state_of(d, e->a);
  const ns_body_state* B = ns_body_state_of(d, e->b);
  double fW[3], mW[3], pA[3], w[6], q[12];
  bushing_wrench(m, e, d, fW, mW, pA, w, q);
  double rho[3], vr[3], drho[3], dvr[3], dq[12], x[3], y[3];
  ns_relative_kinematics(m, d, e->a, ma->T.p, e->b, t, rho, vr, drho, dvr);
  ns_m3_mul_tv(dq, mb->T.R, drho);
  ns_m3_mul_tv(dq + 6, mb->T.R, dvr);
  /* the relative rotation R_rel = R_mbᵀ R_bᵀ R_a R_ma turns by ε */
  double RA[9], RB[9], Rrel[9], eps[3];
  ns_m3_mul(RA, A->T.R, ma->T.R);
  ns_m3_mul(RB, B->T.R, mb->T.R);
  ns_m3_tmul(Rrel, RB, RA);
  ns_m3_mul_tv(eps, ma->T.R, t[0].eta);
  ns_m3_mul_tv(x, mb->T.R, t[1].eta);
  ns_m3_mul_tv(y, Rrel, x);
  ns_v3_sub(eps, eps, y);
  jr_inv(dq + 3, q + 3, eps);
  /* φ̇ = R_mbᵀ (Q ω_a − ω_b), Q = R_bᵀ R_a: δφ̇ = R_mbᵀ (−η_b × Q ω_a + Q (η_a × ω_a) + Q δω_a − δω_b) */
  double Qw[3], s3[3], dph[3];
  ns_m3_mul_v(x, A->T.R, A->wb);
  ns_m3_mul_tv(Qw, B->T.R, x);
  ns_v3_cross(dph, t[1].eta, Qw);
  ns_v3_scale(dph, dph, -1.0);
  ns_v3_cross(s3, t[0].eta, A->wb);
  ns_v3_add(s3, s3, t[0].dw);
  ns_m3_mul_v(x, A->T.R, s3);
  ns_m3_mul_tv(y, B->T.R, x);
  ns_v3_add(dph, dph, y);
  ns_v3_sub(dph, dph, t[1].dw);
  ns_m3_mul_tv(dq + 9, mb->T.R, dph);
  double dw[6];
  for (int i = 0; i < 6; i++) {
    double s = 0.0;
    for (int j = 0; j < 6; j++) s -= p->K[6 * i + j] * dq[j] + p->C[6 * i + j] * dq[6 + j];
    dw[i] = s;
  }
  /* f_W = R_b R_mb w_f: δf_W = R_b (η_b × R_mb w_f) + R_b R_mb δw_f; m_W likewise */
  double dfW[3], dmW[3];
  for (int h = 0; h < 2; h++) {
    double* o = h ? dmW : dfW;
    ns_m3_mul_v(x, mb->T.R, w + 3 * h);
    ns_v3_cross(y, t[1].eta, x);
    ns_m3_mul_v(o, B->T.R, y);
    ns_m3_mul_v(x, RB, dw + 3 * h);
    ns_v3_add(o, o, x);
  }
  /* body-frame vectors and their tangents: R_iᵀ v → −η_i × R_iᵀ v + R_iᵀ δv */
  double Rf[3], dRf[3], Rm[3], dRm[3];
#define BODY_TANGENT(R, eta, v, dv, Rv, dRv)                                                                           \
  do {                                                                                                                 \
    ns_m3_mul_tv(Rv, R, v);                                                                                            \
    ns_m3_mul_tv(dRv, R, dv);                                                                                          \
    ns_v3_cross(x, eta, Rv);                                                                                           \
    ns_v3_sub(dRv, dRv, x);                                                                                            \
  } while (0)
  /* A: F = f_W, M = c_a × R_aᵀ f_W + R_aᵀ m_W */
  BODY_TANGENT(A->T.R, t[0].eta, fW, dfW, Rf, dRf);
  BODY_TANGENT(A->T.R, t[0].eta, mW, dmW, Rm, dRm);
  ns_v3_copy(dg, dfW);
  ns_v3_cross(dg + 3, ma->T.p, dRf);
  ns_v3_add(dg + 3, dg + 3, dRm);
  /* B: F = −f_W, M = −ρ × R_bᵀ f_W − R_bᵀ m_W */
  BODY_TANGENT(B->T.R, t[1].eta, fW, dfW, Rf, dRf);
  BODY_TANGENT(B->T.R, t[1].eta, mW, dmW, Rm, dRm);
#undef BODY_TANGENT
  ns_v3_scale(dg + 6, dfW, -1.0);
  ns_v3_cross(x, drho, Rf);
  ns_v3_cross(y, rho, dRf);
  for (int i = 0; i < 3; i++) dg[9 + i] = -x[i] - y[i] - dRm[i];
}

static int bushing_jacobian(const ns_model* m, ns_data* d, const ns_element* e, int nq, double* K, double* C)
{
  return ns_jacobian_by_tangents(m, d, e, nq, K, C, bushing_tangent);
}

static void bushing_free(void* p) { free(p); }

const ns_element_ops ns_bushing_ops = {
    .kind = "bushing",
    .force = bushing_force,
    .report = bushing_report,
    .jacobian = bushing_jacobian,
    .free = bushing_free,
};

int ns_add_bushing(ns_model* m, const char* name, const ns_bushing_params* in, ns_error* err)
{
  if (in->marker_a < 0 || in->marker_a >= m->nmarker || in->marker_b < 0 || in->marker_b >= m->nmarker)
    return ns_error_set(err, NS_EINVAL, name, NAN, "bushing '%s': marker does not exist", name);
  for (int i = 0; i < 36; i++)
    if (!isfinite(in->K[i]) || !isfinite(in->C[i]))
      return ns_error_set(err, NS_EINVAL, name, NAN, "bushing '%s': stiffness and damping must be finite", name);
  for (int i = 0; i < 6; i++)
    if (in->K[7 * i] < 0 || in->C[7 * i] < 0 || !isfinite(in->W0[i]))
      return ns_error_set(err, NS_EINVAL, name, NAN,
                          "bushing '%s': diagonal stiffness and damping must be non-negative, W0 finite", name);
  ns_bushing_params* p = malloc(sizeof *p);
  if (!p) return ns_error_set(err, NS_ENOMEM, name, NAN, "out of memory adding bushing '%s'", name);
  *p = *in;
  return ns_model_add_element(m, &ns_bushing_ops, name, m->marker[p->marker_a].body, m->marker[p->marker_b].body, p,
                              err);
}
