/* Bushing: a linear 6-DOF spring-damper between two markers (isolators,
 * flexure hinges), acting at P_A with the exactly opposite wrench on B. */
#include <stdlib.h>
#include <string.h>

#include "ns_elements.h"

/* wrench on A in W (force, moment about P_A's world position) */
static void bushing_wrench(const ns_model* m, const ns_element* e, const ns_data* d, double fW[3],
                           double mW[3], double pA[3])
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
}

static int bushing_force(const ns_model* m, ns_data* d, const ns_element* e)
{
  double f[3], mo[3], pA[3], nf[3], nm[3];
  bushing_wrench(m, e, d, f, mo, pA);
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
  bushing_wrench(m, e, d, f, mo, pA);
  r->gap_m = r->stiffness_Npm = NAN;
  r->force_N = ns_v3_norm(f);
  ns_v3_copy(r->wrench_A, f);
  ns_v3_sub(arm, pA, ns_body_state_of(d, e->a)->T.p);
  ns_v3_cross(t3, arm, f);
  ns_v3_add(r->wrench_A + 3, t3, mo);
}

static void bushing_free(void* p) { free(p); }

const ns_element_ops ns_bushing_ops = {
  .kind = "bushing",
  .force = bushing_force,
  .report = bushing_report,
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
  return ns_model_add_element(m, &ns_bushing_ops, name, m->marker[p->marker_a].body, m->marker[p->marker_b].body, p, err);
}
