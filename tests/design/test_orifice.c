/* Tests of the lumped orifice pad: the docs/PARAMETERS.md worked example, analytic
 * stiffness against central differences, flow balance, and bad input. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"

#define PI_ 3.14159265358979323846
#include "ns_orifice.h"

static double load(const ns_orifice_pad* p, double h)
{
  ns_orifice_point o;
  CHECK(ns_orifice_eval(p, h, &o, NULL) == NS_OK);
  return o.W_N;
}

int main(void)
{
  /* reference: docs/PARAMETERS.md worked example [D], 40 mm pad, loads N and
   * stiffnesses N/um at 4, 6, 8, 10, 12, 15 um; the table's stiffness is the
   * central difference over +-1 um (the model's analytic k agrees with it
   * within 5 % except at 4 um, where k changes fastest) */
  static const double gaps[6] = {4, 6, 8, 10, 12, 15};
  static const double W[3][6] = {
      {163, 151, 120, 84, 56, 32}, {209, 190, 145, 98, 65, 38}, {257, 228, 167, 111, 74, 43}};
  static const double K[3][6] = {
      {2.3, 10.7, 18.1, 16.3, 11.3, 5.6}, {4.0, 16.9, 24.6, 20.3, 13.0, 6.4}, {6.3, 24.1, 31.0, 23.6, 14.5, 7.2}};
  ns_orifice_pad p;
  ns_orifice_defaults(&p);
  double worst_W = 0, worst_K = 0, worst_Ka = 0;
  for (int s = 0; s < 3; s++) {
    p.p_supply_Pa = (4.0 + s) * 1e5;
    for (int i = 0; i < 6; i++) {
      double h = gaps[i] * 1e-6;
      ns_orifice_point o;
      CHECK(ns_orifice_eval(&p, h, &o, NULL) == NS_OK);
      double ksec = (load(&p, h - 1e-6) - load(&p, h + 1e-6)) / 2e-6 * 1e-6;
      double eW = fabs(o.W_N / W[s][i] - 1), eK = fabs(ksec / K[s][i] - 1);
      double eKa = fabs(o.k_Npm * 1e-6 / K[s][i] - 1);
      worst_W = fmax(worst_W, eW), worst_K = fmax(worst_K, eK);
      if (i > 0) worst_Ka = fmax(worst_Ka, eKa);
      CHECK(eW <= 0.02);
      CHECK(eK <= 0.05);
      if (i > 0) CHECK(eKa <= 0.05);
      /* analytic stiffness = −dW/dh by a small central difference */
      double dh = 1e-9, kcd = (load(&p, h - dh) - load(&p, h + dh)) / (2 * dh);
      CHECK_REL(o.k_Npm, kcd, 1e-4);
      /* the flow balance holds: orifice flow = film flow */
      double lnR = log(p.R_o_m / p.r0_m), pa = p.p_ambient_Pa;
      double film = PI_ * h * h * h * (o.p_d_Pa * o.p_d_Pa - pa * pa) / (12 * p.mu_Pas * p.R_gas * p.T_K * lnR);
      CHECK_REL(o.mdot_kgs, film, 1e-9);
      CHECK(o.p_d_Pa > pa && o.p_d_Pa < pa + p.p_supply_Pa);
    }
  }
  printf("worked example: worst load error %.2f %%, worst +-1 um secant stiffness error %.2f %%, "
         "worst analytic stiffness error (6-15 um) %.2f %%\n",
         100 * worst_W, 100 * worst_K, 100 * worst_Ka);

  /* choking: at 15 um and 5 bar the pocket ratio is below 0.528, at 4 um above */
  ns_orifice_defaults(&p);
  ns_orifice_point o;
  ns_orifice_eval(&p, 15e-6, &o, NULL);
  CHECK(o.choked);
  ns_orifice_eval(&p, 4e-6, &o, NULL);
  CHECK(!o.choked);
  /* the film pressure is p_d in the pocket, p_a at the rim, decreasing between */
  CHECK(ns_orifice_pressure(&p, o.p_d_Pa, 1e-3) == o.p_d_Pa);
  CHECK_REL(ns_orifice_pressure(&p, o.p_d_Pa, p.R_o_m), p.p_ambient_Pa, 1e-12);
  CHECK(ns_orifice_pressure(&p, o.p_d_Pa, 10e-3) < o.p_d_Pa);

  /* bad input names the parameter */
  ns_error err;
  ns_orifice_defaults(&p);
  p.p_supply_Pa = -2e4;
  CHECK(ns_orifice_eval(&p, 8e-6, &o, &err) == NS_EINVAL && strstr(err.msg, "supply"));
  ns_orifice_defaults(&p);
  p.R_o_m = 0;
  CHECK(ns_orifice_eval(&p, 8e-6, &o, &err) == NS_EINVAL && strstr(err.msg, "radius"));
  ns_orifice_defaults(&p);
  p.r0_m = 0.03;
  CHECK(ns_orifice_eval(&p, 8e-6, &o, &err) == NS_EINVAL && strstr(err.msg, "feed_radius"));
  ns_orifice_defaults(&p);
  p.d_orifice_m = -1;
  CHECK(ns_orifice_eval(&p, 8e-6, &o, &err) == NS_EINVAL && strstr(err.msg, "orifice_diameter"));
  ns_orifice_defaults(&p);
  CHECK(ns_orifice_eval(&p, 0.0, &o, &err) == NS_EINVAL && strstr(err.msg, "gap"));
  CHECK_DONE();
}
