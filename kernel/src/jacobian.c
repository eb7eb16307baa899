/* Analytic element Jacobians by tangents: the direction of one column (one
 * state entry of body a or b) is pushed through the element's kinematics and
 * force law to the tangent of its generalized forces, exactly (forward mode,
 * by hand). The kinds supply the tangent of their force law (pad.c,
 * bushing.c); this file the columns and the shared kinematics. */
#include <string.h>

#include "ns_element.h"

/* the tangent of body `body`'s kinematics along its state entry k (0..11) */
static void body_tangent(const ns_data* d, int body, int k, ns_tangent* t)
{
  memset(t, 0, sizeof *t);
  if (k < 3) {
    t->dp[k] = 1.0;
  } else if (k < 6) {
    double E[9]; /* δR = R [E δθ]× */
    ns_cardan_E(E, d->bs[body].th);
    for (int i = 0; i < 3; i++) t->eta[i] = E[3 * i + k - 3];
  } else if (k < 9) {
    t->dv[k - 6] = 1.0;
  } else {
    t->dw[k - 9] = 1.0;
  }
}

int ns_jacobian_by_tangents(const ns_model* m, ns_data* d, const ns_element* e, int nq, double* K, double* C,
                            ns_tangent_fn tangent)
{
  (void)m;
  const int who[2] = {e->a, e->b};
  for (int s = 0; s < 2; s++) {
    if (who[s] == NS_GROUND) continue;
    for (int k = 0; k < NS_BODY_STATES; k++) {
      ns_tangent t[2];
      memset(t, 0, sizeof t);
      body_tangent(d, who[s], k, &t[s]);
      double dg[12];
      tangent(m, d, e, t, dg);
      double* M = k < 6 ? K : C; /* position columns into K, velocity columns into C */
      const size_t col = (size_t)(6 * who[s] + k % 6);
      for (int o = 0; o < 2; o++) {
        if (who[o] == NS_GROUND) continue;
        for (int r = 0; r < 6; r++) M[(size_t)(6 * who[o] + r) * (size_t)nq + col] -= dg[6 * o + r];
      }
    }
  }
  return 0;
}

int ns_jacobian_analytic_part(const ns_model* m, ns_data* d, const unsigned char* skip, double* A, double* Kq,
                              double* Cu)
{
  const int n = m->nstate, nq = 6 * m->nbody;
  memset(A, 0, (size_t)n * (size_t)n * sizeof(double));
  memset(Kq, 0, (size_t)nq * (size_t)nq * sizeof(double));
  memset(Cu, 0, (size_t)nq * (size_t)nq * sizeof(double));
  for (int k = 0; k < m->nelement; k++) {
    const ns_element* e = &m->element[k];
    if (!skip[k]) continue;
    int rc = e->ops->jacobian(m, d, e, nq, Kq, Cu);
    if (rc) return rc;
  }
  /* δv̇ = ΣF/m, ω̇ = J⁻¹ (ΣM (body) − ω × Jω): the rows of body i, columns (δr, θ) and (δv, ω) of body j */
  for (int i = 0; i < m->nbody; i++) {
    const ns_body* b = &m->body[i];
    for (int r = 0; r < 6; r++) {
      double* row = A + (size_t)(NS_BODY_STATES * i + 6 + r) * (size_t)n;
      for (int jq = 0; jq < nq; jq++) {
        double kq = 0.0, cu = 0.0;
        if (r < 3) {
          kq = Kq[(size_t)(6 * i + r) * nq + jq] / b->mass_kg;
          cu = Cu[(size_t)(6 * i + r) * nq + jq] / b->mass_kg;
        } else {
          for (int c = 0; c < 3; c++) {
            kq += b->Jinv[3 * (r - 3) + c] * Kq[(size_t)(6 * i + 3 + c) * nq + jq];
            cu += b->Jinv[3 * (r - 3) + c] * Cu[(size_t)(6 * i + 3 + c) * nq + jq];
          }
        }
        row[NS_BODY_STATES * (jq / 6) + jq % 6] = -kq;
        row[NS_BODY_STATES * (jq / 6) + 6 + jq % 6] = -cu;
      }
    }
  }
  return 0;
}

/* o = R (a × b) */
static void rot_cross(double o[3], const double R[9], const double a[3], const double b[3])
{
  double c[3];
  ns_v3_cross(c, a, b);
  ns_m3_mul_v(o, R, c);
}

void ns_relative_kinematics(const ns_model* m, const ns_data* d, int a, const double c[3], int b, const ns_tangent* t,
                            double rho[3], double vr[3], double drho[3], double dvr[3])
{
  (void)m;
  const ns_body_state* A = ns_body_state_of(d, a);
  const ns_body_state* B = ns_body_state_of(d, b);
  double Rc[3], pF[3], wc[3], vF[3], r[3], wrel[3], t3[3];
  ns_m3_mul_v(Rc, A->T.R, c);
  ns_v3_add(pF, A->T.p, Rc);
  rot_cross(wc, A->T.R, A->wb, c); /* R_a (ω_a × c) */
  ns_v3_add(vF, A->v, wc);
  ns_v3_sub(r, pF, B->T.p);
  ns_m3_mul_tv(rho, B->T.R, r);
  ns_v3_sub(wrel, vF, B->v);
  ns_m3_mul_tv(vr, B->T.R, wrel);
  ns_v3_cross(t3, B->wb, rho);
  ns_v3_sub(vr, vr, t3);
  if (!t) return;
  const ns_tangent* tA = &t[0];
  const ns_tangent* tB = &t[1];
  /* δp_F = δp_a + R_a (η_a × c); δv_F = δv_a + R_a (η_a × (ω_a × c)) + R_a (δω_a × c) */
  double dpF[3], dvF[3], wxc[3], dr[3], dw[3], q[3];
  rot_cross(dpF, A->T.R, tA->eta, c);
  ns_v3_add(dpF, dpF, tA->dp);
  ns_v3_cross(wxc, A->wb, c);
  rot_cross(dvF, A->T.R, tA->eta, wxc);
  rot_cross(q, A->T.R, tA->dw, c);
  ns_v3_add(dvF, dvF, q);
  ns_v3_add(dvF, dvF, tA->dv);
  /* δρ = −η_b × ρ + R_bᵀ (δp_F − δp_b) */
  ns_v3_sub(dr, dpF, tB->dp);
  ns_m3_mul_tv(drho, B->T.R, dr);
  ns_v3_cross(q, tB->eta, rho);
  ns_v3_sub(drho, drho, q);
  /* δv_r = −η_b × R_bᵀ w + R_bᵀ δw − δω_b × ρ − ω_b × δρ, w = v_F − v_b */
  double Rw[3];
  ns_m3_mul_tv(Rw, B->T.R, wrel);
  ns_v3_sub(dw, dvF, tB->dv);
  ns_m3_mul_tv(dvr, B->T.R, dw);
  ns_v3_cross(q, tB->eta, Rw);
  ns_v3_sub(dvr, dvr, q);
  ns_v3_cross(q, tB->dw, rho);
  ns_v3_sub(dvr, dvr, q);
  ns_v3_cross(q, B->wb, drho);
  ns_v3_sub(dvr, dvr, q);
}
