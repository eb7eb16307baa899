/* Lumped orifice-fed circular pad: flow balance, film pressure, load and stiffness. */
#include "ns_orifice.h"

#include <math.h>
#include <stddef.h>

#define PI 3.14159265358979323846
#define QUAD_N 512 /* Simpson intervals on the land, in s = ln(r/r0)/ln(R_o/r0) */

void ns_orifice_defaults(ns_orifice_pad* p)
{
  p->R_o_m = 20e-3;
  p->r0_m = 2e-3;
  p->d_orifice_m = 0.10e-3;
  p->n_orifice = 1;
  p->p_supply_Pa = 5e5;
  p->p_ambient_Pa = 101325.0;
  p->mu_Pas = 1.81e-5;
  p->T_K = 293.0;
  p->Cd = 0.8;
  p->kappa = 1.4;
  p->R_gas = 287.0;
}

static int positive(double x) { return isfinite(x) && x > 0.0; }

int ns_orifice_check(const ns_orifice_pad* p, ns_error* err)
{
  const char* w = "orifice pad";
  if (!p) return ns_error_set(err, NS_EINVAL, w, NAN, "no parameters");
  if (!positive(p->R_o_m))
    return ns_error_set(err, NS_EINVAL, w, NAN, "radius: pad radius must be > 0 (got %g m)", p->R_o_m);
  if (!positive(p->r0_m) || p->r0_m >= p->R_o_m)
    return ns_error_set(err, NS_EINVAL, w, NAN, "feed_radius: must be > 0 and below the pad radius %g m (got %g m)",
                        p->R_o_m, p->r0_m);
  if (!positive(p->d_orifice_m))
    return ns_error_set(err, NS_EINVAL, w, NAN, "orifice_diameter: must be > 0 (got %g m)", p->d_orifice_m);
  if (p->n_orifice < 1)
    return ns_error_set(err, NS_EINVAL, w, NAN, "n_orifice: at least one orifice (got %d)", p->n_orifice);
  if (!positive(p->p_ambient_Pa))
    return ns_error_set(err, NS_EINVAL, w, NAN, "ambient: pressure must be > 0 absolute (got %g Pa)", p->p_ambient_Pa);
  if (!positive(p->p_supply_Pa))
    return ns_error_set(err, NS_EINVAL, w, NAN,
                        "supply: gauge supply pressure must be > 0, i.e. above ambient (got %g Pa)", p->p_supply_Pa);
  if (!positive(p->mu_Pas))
    return ns_error_set(err, NS_EINVAL, w, NAN, "viscosity: must be > 0 (got %g Pa.s)", p->mu_Pas);
  if (!positive(p->T_K)) return ns_error_set(err, NS_EINVAL, w, NAN, "temperature: must be > 0 K (got %g K)", p->T_K);
  if (!positive(p->Cd) || p->Cd > 1.0)
    return ns_error_set(err, NS_EINVAL, w, NAN, "Cd: discharge coefficient must be in (0, 1] (got %g)", p->Cd);
  if (!isfinite(p->kappa) || p->kappa <= 1.0)
    return ns_error_set(err, NS_EINVAL, w, NAN, "kappa: must be > 1 (got %g)", p->kappa);
  if (!positive(p->R_gas)) return ns_error_set(err, NS_EINVAL, w, NAN, "R_gas: must be > 0 (got %g)", p->R_gas);
  return NS_OK;
}

double ns_orifice_flow(const ns_orifice_pad* p, double p_d_Pa, double* dm_dpd)
{
  double ps = p->p_ambient_Pa + p->p_supply_Pa, k = p->kappa;
  double area = p->n_orifice * PI * 0.25 * p->d_orifice_m * p->d_orifice_m;
  double crit = pow(2.0 / (k + 1.0), k / (k - 1.0));
  double coef = p->Cd * area * ps * sqrt(2.0 * k / ((k - 1.0) * p->R_gas * p->T_K));
  double beta = p_d_Pa / ps, dbeta = 1.0 / ps;
  if (beta >= 1.0) {
    if (dm_dpd) *dm_dpd = 0.0;
    return 0.0;
  }
  if (beta < crit) beta = crit, dbeta = 0.0; /* choked: the flow no longer depends on p_d */
  double e1 = 2.0 / k, e2 = (k + 1.0) / k;
  double psi = pow(beta, e1) - pow(beta, e2);
  if (psi <= 0.0) psi = 0.0;
  double m = coef * sqrt(psi);
  if (dm_dpd) {
    double dpsi = e1 * pow(beta, e1 - 1.0) - e2 * pow(beta, e2 - 1.0);
    *dm_dpd = psi > 0.0 ? coef * 0.5 / sqrt(psi) * dpsi * dbeta : 0.0;
  }
  return m;
}

/* film mass flow π h³ (p_d² − p_a²) / (12 μ R T ln(R_o/r0)) */
static double film_flow(const ns_orifice_pad* p, double h, double pd)
{
  double pa = p->p_ambient_Pa;
  return PI * h * h * h * (pd * pd - pa * pa) / (12.0 * p->mu_Pas * p->R_gas * p->T_K * log(p->R_o_m / p->r0_m));
}

double ns_orifice_pressure(const ns_orifice_pad* p, double p_d_Pa, double r_m)
{
  double pa = p->p_ambient_Pa;
  if (r_m <= p->r0_m) return p_d_Pa;
  if (r_m >= p->R_o_m) return pa;
  double L = log(r_m / p->r0_m) / log(p->R_o_m / p->r0_m);
  return sqrt(p_d_Pa * p_d_Pa * (1.0 - L) + pa * pa * L);
}

int ns_orifice_eval(const ns_orifice_pad* p, double h_m, ns_orifice_point* out, ns_error* err)
{
  int rc = ns_orifice_check(p, err);
  if (rc) return rc;
  if (!positive(h_m)) return ns_error_set(err, NS_EINVAL, "orifice pad", NAN, "gap: must be > 0 (got %g m)", h_m);
  double pa = p->p_ambient_Pa, ps = pa + p->p_supply_Pa;

  /* flow balance g(p_d) = orifice − film: g(p_a) > 0, g(p_s) < 0, decreasing */
  double lo = pa, hi = ps;
  for (int it = 0; it < 200 && hi - lo > 1e-13 * ps; it++) {
    double mid = 0.5 * (lo + hi);
    if (ns_orifice_flow(p, mid, NULL) - film_flow(p, h_m, mid) > 0.0) lo = mid;
    else hi = mid;
  }
  double pd = 0.5 * (lo + hi);

  /* load and dW/dp_d by Simpson's rule in s = ln(r/r0)/ln(R_o/r0), dr = r ln(R_o/r0) ds */
  double lnR = log(p->R_o_m / p->r0_m), W = 0.0, dW = 0.0;
  for (int i = 0; i <= QUAD_N; i++) {
    double s = (double)i / QUAD_N, r = p->r0_m * exp(s * lnR);
    double pr = sqrt(pd * pd * (1.0 - s) + pa * pa * s);
    double wgt = (i == 0 || i == QUAD_N) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    double jac = 2.0 * PI * r * r * lnR;
    W += wgt * (pr - pa) * jac;
    dW += wgt * (pd / pr) * (1.0 - s) * jac;
  }
  W = W / (3.0 * QUAD_N) + PI * p->r0_m * p->r0_m * (pd - pa);
  dW = dW / (3.0 * QUAD_N) + PI * p->r0_m * p->r0_m;

  /* implicit differentiation of m_orifice(p_d) = m_film(p_d, h) */
  double dmo, mo = ns_orifice_flow(p, pd, &dmo);
  double mf = film_flow(p, h_m, pd);
  double dmf_dh = 3.0 * mf / h_m;
  double dmf_dpd = PI * h_m * h_m * h_m * 2.0 * pd / (12.0 * p->mu_Pas * p->R_gas * p->T_K * lnR);
  double dpd_dh = dmf_dh / (dmo - dmf_dpd);

  out->h_m = h_m;
  out->p_d_Pa = pd;
  out->mdot_kgs = mo;
  out->W_N = W;
  out->k_Npm = -dW * dpd_dh;
  out->choked = pd / ps < pow(2.0 / (p->kappa + 1.0), p->kappa / (p->kappa - 1.0));
  return NS_OK;
}
