/* Tests of the flatness maps: PV of a random map equals the tolerance,
 * gradients against central differences for every kind, grid nodes and C¹
 * continuity, the CSV reader, and bad input. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "ns_map.h"

#define PI_ 3.14159265358979323846

/* max |∇e − central difference| over points, relative to max |∇e|
 * (reference: the derivative of the map's own height) */
static double grad_error(const ns_map* m, double u0, double u1, double v0, double v1, double h)
{
  double worst = 0, gmax = 1e-300;
  for (int i = 0; i < 37; i++)
    for (int j = 0; j < 37; j++) {
      double u = u0 + (u1 - u0) * (i + 0.31) / 36.0, v = v0 + (v1 - v0) * (j + 0.17) / 36.0, g[2];
      ns_map_eval(m, u, v, g);
      double cu = (ns_map_eval(m, u + h, v, NULL) - ns_map_eval(m, u - h, v, NULL)) / (2 * h);
      double cv = (ns_map_eval(m, u, v + h, NULL) - ns_map_eval(m, u, v - h, NULL)) / (2 * h);
      worst = fmax(worst, fmax(fabs(cu - g[0]), fabs(cv - g[1])));
      gmax = fmax(gmax, fmax(fabs(g[0]), fabs(g[1])));
    }
  return worst / gmax;
}

static ns_map m, m2;

int main(void)
{
  ns_error err;

  /* none: zero height and gradient */
  double g[2] = {1, 1};
  CHECK(ns_map_eval(&m, 0.1, 0.2, g) == 0.0 && g[0] == 0 && g[1] == 0);

  /* waviness: reference A cos(2π(u cos θ + v sin θ)/λ + φ) */
  double A[2] = {0.2e-6, 0.1e-6}, L[2] = {40e-3, 25e-3}, th[2] = {0.0, 0.6}, ph[2] = {0.3, -1.0};
  CHECK(ns_map_waviness(&m, 2, A, L, th, ph, &err) == NS_OK);
  double u = 0.0371, v = -0.0123;
  double want =
      A[0] * cos(2 * PI_ * u / L[0] + ph[0]) + A[1] * cos(2 * PI_ * (u * cos(0.6) + v * sin(0.6)) / L[1] + ph[1]);
  CHECK_REL(ns_map_eval(&m, u, v, NULL), want, 1e-12);
  double ge = grad_error(&m, -0.1, 0.1, -0.1, 0.1, 1e-6);
  printf("waviness gradient: relative error %.2g\n", ge);
  CHECK(ge < 1e-6);

  /* random: reference — max − min over the region = pv (1e-9 relative),
   * and no point of an independent 801×801 grid lies outside [min, max] */
  double pv = 1.9e-6, u0 = -0.3, u1 = 0.3, v0 = -0.225, v1 = 0.225;
  CHECK(ns_map_random(&m, pv, 10e-3, 2.0, u0, u1, v0, v1, 12345, &err) == NS_OK);
  CHECK(m.n == NS_MAP_MAX_COMPONENTS);
  double emin = ns_map_eval(&m, m.argmin_m[0], m.argmin_m[1], NULL);
  double emax = ns_map_eval(&m, m.argmax_m[0], m.argmax_m[1], NULL);
  printf("random: pv %.15g (target %.15g, rel %.2g)\n", emax - emin, pv, fabs((emax - emin) / pv - 1));
  CHECK_REL(emax - emin, pv, 1e-9);
  double gmin = INFINITY, gmax = -INFINITY;
  for (int i = 0; i <= 800; i++)
    for (int j = 0; j <= 800; j++) {
      double e = ns_map_eval(&m, u0 + (u1 - u0) * i / 800.0, v0 + (v1 - v0) * j / 800.0, NULL);
      gmin = fmin(gmin, e), gmax = fmax(gmax, e);
    }
  printf("random: independent 801x801 grid: max %.6g below the refined max by %.2g, min %.2g above\n", gmax,
         emax - gmax, gmin - emin);
  CHECK(gmax <= emax + 1e-9 * pv && gmin >= emin - 1e-9 * pv);
  /* a second extrema search with another grid agrees */
  double e2min, e2max;
  CHECK(ns_map_extrema(&m, u0, u1, v0, v1, 257, &e2min, NULL, &e2max, NULL, &err) == NS_OK);
  CHECK_REL(e2max - e2min, pv, 1e-9);
  ge = grad_error(&m, u0, u1, v0, v1, 1e-6);
  printf("random gradient: relative error %.2g\n", ge);
  CHECK(ge < 1e-5);
  /* same seed, same map; realised components reported */
  CHECK(ns_map_random(&m2, pv, 10e-3, 2.0, u0, u1, v0, v1, 12345, &err) == NS_OK);
  CHECK(memcmp(m.c, m2.c, sizeof m.c) == 0);
  double a, wl, an, phs;
  CHECK(ns_map_component_info(&m, 5, &a, &wl, &an, &phs) == NS_OK);
  CHECK(wl >= 10e-3 * (1 - 1e-12) && wl <= 0.6 * (1 + 1e-12) && a > 0);
  CHECK(ns_map_component_info(&m, 256, &a, &wl, &an, &phs) == NS_EINVAL);

  /* polynomial: reference — the quadratic and its derivative */
  double coef[6] = {1e-7, 2e-7, -1e-7, 3e-6, -2e-6, 5e-6};
  CHECK(ns_map_polynomial(&m, coef, 0.01, -0.02, &err) == NS_OK);
  double du = 0.05 - 0.01, dv = 0.03 + 0.02;
  CHECK_REL(ns_map_eval(&m, 0.05, 0.03, g),
            coef[0] + coef[1] * du + coef[2] * dv + coef[3] * du * du + coef[4] * dv * dv + coef[5] * du * dv, 1e-12);
  ge = grad_error(&m, -0.2, 0.2, -0.2, 0.2, 1e-5);
  printf("polynomial gradient: relative error %.2g\n", ge);
  CHECK(ge < 1e-8);

  /* grid: non-uniform nodes of a smooth function */
  enum { NU = 7, NV = 5 };
  double gu[NU] = {0, 0.01, 0.025, 0.03, 0.05, 0.06, 0.08}, gv[NV] = {-0.02, 0, 0.015, 0.03, 0.05};
  double z[NU * NV];
  for (int j = 0; j < NV; j++)
    for (int i = 0; i < NU; i++) z[j * NU + i] = 1e-6 * sin(40 * gu[i]) * cos(30 * gv[j]) + 1e-7 * gu[i];
  CHECK(ns_map_grid(&m, NU, NV, gu, gv, z, &err) == NS_OK);
  /* reference: Hermite interpolation reproduces its nodes */
  double node_err = 0;
  for (int j = 0; j < NV; j++)
    for (int i = 0; i < NU; i++) node_err = fmax(node_err, fabs(ns_map_eval(&m, gu[i], gv[j], NULL) - z[j * NU + i]));
  CHECK(node_err <= 1e-21);
  /* C¹ across every cell boundary and at the edges of the extrapolation:
   * value and gradient from both sides agree to O(δ) */
  double jump = 0, vjump = 0, d = 1e-10;
  for (int i = 0; i < NU; i++)
    for (int k = 0; k < 11; k++) {
      double vv = -0.03 + 0.09 * k / 10.0, ga[2], gb[2];
      double ea = ns_map_eval(&m, gu[i] - d, vv, ga), eb = ns_map_eval(&m, gu[i] + d, vv, gb);
      vjump = fmax(vjump, fabs(ea - eb));
      jump = fmax(jump, fmax(fabs(ga[0] - gb[0]), fabs(ga[1] - gb[1])) / 1e-4);
    }
  for (int j = 0; j < NV; j++)
    for (int k = 0; k < 11; k++) {
      double uu = -0.01 + 0.1 * k / 10.0, ga[2], gb[2];
      ns_map_eval(&m, uu, gv[j] - d, ga);
      ns_map_eval(&m, uu, gv[j] + d, gb);
      jump = fmax(jump, fmax(fabs(ga[0] - gb[0]), fabs(ga[1] - gb[1])) / 1e-4);
    }
  printf("grid: node error %.2g m, largest jump across a cell edge (2e-10 m apart): value %.2g m, gradient %.2g "
         "(relative to 1e-4)\n",
         node_err, vjump, jump);
  CHECK(vjump < 2 * d * 2e-4); /* at most 2δ·|∇e|, |∇e| < 2e-4 here */
  CHECK(jump < 1e-4);
  ge = grad_error(&m, -0.01, 0.09, -0.03, 0.06, 1e-7);
  printf("grid gradient (inside and outside): relative error %.2g\n", ge);
  CHECK(ge < 1e-4);
  ns_map_copy(&m2, &m, &err);
  CHECK(ns_map_eval(&m2, 0.031, 0.011, NULL) == ns_map_eval(&m, 0.031, 0.011, NULL));
  ns_map_free(&m2);
  ns_map_free(&m2);

  /* CSV: the same grid as text, in mm and um */
  const char* csv = "# a measured map\nv\\u, 0, 10, 20\n-5, 0.1, 0.2, 0.3\n\n0, 0.4, 0.5, 0.6\r\n5, 0.7, 0.8, 0.9\n";
  CHECK(ns_map_grid_csv(&m, csv, "plate.csv", 1e-3, 1e-6, &err) == NS_OK);
  CHECK(m.nu == 3 && m.nv == 3);
  CHECK_REL(ns_map_eval(&m, 0.01, 0.0, NULL), 0.5e-6, 1e-12);
  CHECK_REL(ns_map_eval(&m, 0.02, 0.005, NULL), 0.9e-6, 1e-12);
  CHECK(ns_map_grid_csv(&m, "x,0,1\n0,1,2\n1,3\n", "bad.csv", 1, 1, &err) == NS_EINVAL);
  printf("csv short row: %s\n", err.msg);
  CHECK(strstr(err.msg, "bad.csv:3:") && strstr(err.msg, "missing cell"));
  CHECK(ns_map_grid_csv(&m, "x,0,1\n0,1,abc\n1,3,4\n", "bad.csv", 1, 1, &err) == NS_EINVAL);
  printf("csv non-number: %s\n", err.msg);
  CHECK(strstr(err.msg, "bad.csv:2:5:") && strstr(err.msg, "abc"));
  CHECK(ns_map_grid_csv(&m, "x,0,1\n0,,2\n1,3,4\n", "bad.csv", 1, 1, &err) == NS_EINVAL);
  CHECK(strstr(err.msg, "bad.csv:2:3: missing cell"));
  CHECK(ns_map_grid_csv(&m, "x,0,0\n0,1,2\n1,3,4\n", "dup.csv", 1, 1, &err) == NS_EINVAL);
  CHECK(strstr(err.msg, "dup.csv") && strstr(err.msg, "increase"));
  CHECK(m.kind == NS_MAP_NONE);

  /* bad input names the parameter */
  CHECK(ns_map_random(&m, -1e-6, 1e-3, 2, 0, 1, 0, 1, 1, &err) == NS_EINVAL && strstr(err.msg, "pv"));
  CHECK(ns_map_random(&m, 1e-6, 2.0, 2, 0, 1, 0, 1, 1, &err) == NS_EINVAL && strstr(err.msg, "lambda_min"));
  CHECK(ns_map_random(&m, 1e-6, 1e-3, 2, 1, 0, 0, 1, 1, &err) == NS_EINVAL && strstr(err.msg, "u0 < u1"));
  double badL[1] = {0};
  CHECK(ns_map_waviness(&m, 1, A, badL, NULL, NULL, &err) == NS_EINVAL && strstr(err.msg, "wavelength"));
  ns_map_free(&m);
  CHECK_DONE();
}
