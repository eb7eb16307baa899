/* The integrators' vector arithmetic: SUNDIALS' serial N_Vector with its
 * operations replaced by the loops of this file.
 *
 * Debian 12's SUNDIALS 6.4.1 libraries are compiled without optimization: an
 * element of N_VLinearSum_Serial costs about 19 instructions (every operand
 * reloaded from the stack), so on the H-type's 36 states the vector work of
 * an Adams step was as large as a right-hand side (docs/PERFORMANCE.md). The
 * same loops compiled with the kernel's flags take one or two instructions
 * an element. Each operation does the serial implementation's arithmetic in
 * its order — the same special cases of the coefficients (x + y for a = b =
 * 1, c(x + y) for a = b, ...), the same sequential sums in the norms and dot
 * products — so that every result is bit for bit what the serial vector
 * gives (tests/kernel/test_nvector.c compares every operation on random
 * vectors with the library's, coefficient case by case). The vector itself,
 * its cloning and its storage stay the library's; operations this file does
 * not list keep the serial ones. */
#include "ns_nvector.h"

#include <math.h>
#include <nvector/nvector_serial.h>

#define LEN(v) NV_LENGTH_S(v)
#define DATA(v) NV_DATA_S(v)

/* ---- the special cases of a linear sum z = a x + b y ---------------------- */

static void v_axpy(double a, N_Vector x, N_Vector y) /* y ← a x + y */
{
  const sunindextype n = LEN(x);
  const double* restrict xd = DATA(x);
  double* restrict yd = DATA(y);
  if (a == 1.0) {
    for (sunindextype i = 0; i < n; i++) yd[i] += xd[i];
  } else if (a == -1.0) {
    for (sunindextype i = 0; i < n; i++) yd[i] -= xd[i];
  } else {
    for (sunindextype i = 0; i < n; i++) yd[i] += a * xd[i];
  }
}

/* z = a x + b y in the serial vector's cases; x, y and z may alias each other */
static void lin_sum(double a, const double* xd, double b, const double* yd, double* zd, sunindextype n)
{
  if (a == 1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; i++) zd[i] = xd[i] + yd[i];
  } else if (a == 1.0 && b == -1.0) {
    for (sunindextype i = 0; i < n; i++) zd[i] = xd[i] - yd[i];
  } else if (a == -1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; i++) zd[i] = yd[i] - xd[i];
  } else if (a == 1.0) {
    for (sunindextype i = 0; i < n; i++) zd[i] = b * yd[i] + xd[i];
  } else if (b == 1.0) {
    for (sunindextype i = 0; i < n; i++) zd[i] = a * xd[i] + yd[i];
  } else if (a == -1.0) {
    for (sunindextype i = 0; i < n; i++) zd[i] = b * yd[i] - xd[i];
  } else if (b == -1.0) {
    for (sunindextype i = 0; i < n; i++) zd[i] = a * xd[i] - yd[i];
  } else if (a == b) {
    for (sunindextype i = 0; i < n; i++) zd[i] = a * (xd[i] + yd[i]);
  } else if (a == -b) {
    for (sunindextype i = 0; i < n; i++) zd[i] = a * (xd[i] - yd[i]);
  } else {
    for (sunindextype i = 0; i < n; i++) zd[i] = (a * xd[i]) + (b * yd[i]);
  }
}

static void nv_linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z)
{
  if (b == 1.0 && z == y) {
    v_axpy(a, x, y);
    return;
  }
  if (a == 1.0 && z == x) {
    v_axpy(b, y, x);
    return;
  }
  lin_sum(a, DATA(x), b, DATA(y), DATA(z), LEN(x));
}

static void nv_const(double c, N_Vector z)
{
  const sunindextype n = LEN(z);
  double* restrict zd = DATA(z);
  for (sunindextype i = 0; i < n; i++) zd[i] = c;
}

static void nv_prod(N_Vector x, N_Vector y, N_Vector z)
{
  const sunindextype n = LEN(x);
  const double *xd = DATA(x), *yd = DATA(y);
  double* zd = DATA(z);
  for (sunindextype i = 0; i < n; i++) zd[i] = xd[i] * yd[i];
}

static void nv_div(N_Vector x, N_Vector y, N_Vector z)
{
  const sunindextype n = LEN(x);
  const double *xd = DATA(x), *yd = DATA(y);
  double* zd = DATA(z);
  for (sunindextype i = 0; i < n; i++) zd[i] = xd[i] / yd[i];
}

static void nv_scale(double c, N_Vector x, N_Vector z)
{
  const sunindextype n = LEN(x);
  const double* xd = DATA(x);
  double* zd = DATA(z);
  if (z == x) {
    for (sunindextype i = 0; i < n; i++) zd[i] *= c;
  } else if (c == 1.0) {
    for (sunindextype i = 0; i < n; i++) zd[i] = xd[i];
  } else if (c == -1.0) {
    for (sunindextype i = 0; i < n; i++) zd[i] = -xd[i];
  } else {
    for (sunindextype i = 0; i < n; i++) zd[i] = c * xd[i];
  }
}

static void nv_abs(N_Vector x, N_Vector z)
{
  const sunindextype n = LEN(x);
  const double* xd = DATA(x);
  double* zd = DATA(z);
  for (sunindextype i = 0; i < n; i++) zd[i] = fabs(xd[i]);
}

static void nv_inv(N_Vector x, N_Vector z)
{
  const sunindextype n = LEN(x);
  const double* xd = DATA(x);
  double* zd = DATA(z);
  for (sunindextype i = 0; i < n; i++) zd[i] = 1.0 / xd[i];
}

static void nv_add_const(N_Vector x, double b, N_Vector z)
{
  const sunindextype n = LEN(x);
  const double* xd = DATA(x);
  double* zd = DATA(z);
  for (sunindextype i = 0; i < n; i++) zd[i] = xd[i] + b;
}

static double nv_dot(N_Vector x, N_Vector y)
{
  const sunindextype n = LEN(x);
  const double *xd = DATA(x), *yd = DATA(y);
  double s = 0.0;
  for (sunindextype i = 0; i < n; i++) s += xd[i] * yd[i];
  return s;
}

static double nv_max_norm(N_Vector x)
{
  const sunindextype n = LEN(x);
  const double* xd = DATA(x);
  double mx = 0.0;
  for (sunindextype i = 0; i < n; i++)
    if (fabs(xd[i]) > mx) mx = fabs(xd[i]);
  return mx;
}

/* Σ (x w)², in order */
static double wsqr_sum(N_Vector x, N_Vector w)
{
  const sunindextype n = LEN(x);
  const double *xd = DATA(x), *wd = DATA(w);
  double s = 0.0;
  for (sunindextype i = 0; i < n; i++) {
    double p = xd[i] * wd[i];
    s += p * p;
  }
  return s;
}

static double wsqr_sum_mask(N_Vector x, N_Vector w, N_Vector id)
{
  const sunindextype n = LEN(x);
  const double *xd = DATA(x), *wd = DATA(w), *md = DATA(id);
  double s = 0.0;
  for (sunindextype i = 0; i < n; i++)
    if (md[i] > 0.0) {
      double p = xd[i] * wd[i];
      s += p * p;
    }
  return s;
}

static double rms(double s, sunindextype n)
{
  double q = s / (double)n;
  return q <= 0.0 ? 0.0 : sqrt(q);
}

static double nv_wrms_norm(N_Vector x, N_Vector w) { return rms(wsqr_sum(x, w), LEN(x)); }

static double nv_wrms_norm_mask(N_Vector x, N_Vector w, N_Vector id) { return rms(wsqr_sum_mask(x, w, id), LEN(x)); }

static double nv_min(N_Vector x)
{
  const sunindextype n = LEN(x);
  const double* xd = DATA(x);
  double mn = xd[0];
  for (sunindextype i = 1; i < n; i++)
    if (xd[i] < mn) mn = xd[i];
  return mn;
}

static void nv_compare(double c, N_Vector x, N_Vector z)
{
  const sunindextype n = LEN(x);
  const double* xd = DATA(x);
  double* zd = DATA(z);
  for (sunindextype i = 0; i < n; i++) zd[i] = fabs(xd[i]) >= c ? 1.0 : 0.0;
}

static sunbooleantype nv_inv_test(N_Vector x, N_Vector z)
{
  const sunindextype n = LEN(x);
  const double* xd = DATA(x);
  double* zd = DATA(z);
  sunbooleantype ok = SUNTRUE;
  for (sunindextype i = 0; i < n; i++) {
    if (xd[i] == 0.0) ok = SUNFALSE;
    else zd[i] = 1.0 / xd[i];
  }
  return ok;
}

/* ---- fused and vector array operations ------------------------------------ */

static int nv_linear_combination(int nv, double* c, N_Vector* X, N_Vector z)
{
  if (nv < 1) return -1;
  if (nv == 1) {
    nv_scale(c[0], X[0], z);
    return 0;
  }
  if (nv == 2) {
    nv_linear_sum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  const sunindextype n = LEN(z);
  double* zd = DATA(z);
  if (X[0] == z) {
    if (c[0] != 1.0)
      for (sunindextype j = 0; j < n; j++) zd[j] *= c[0];
  } else {
    const double* xd = DATA(X[0]);
    for (sunindextype j = 0; j < n; j++) zd[j] = c[0] * xd[j];
  }
  for (int i = 1; i < nv; i++) {
    const double* xd = DATA(X[i]);
    const double ci = c[i];
    for (sunindextype j = 0; j < n; j++) zd[j] += ci * xd[j];
  }
  return 0;
}

static int nv_scale_add_multi(int nv, double* a, N_Vector x, N_Vector* Y, N_Vector* Z)
{
  if (nv < 1) return -1;
  if (nv == 1) {
    nv_linear_sum(a[0], x, 1.0, Y[0], Z[0]);
    return 0;
  }
  const sunindextype n = LEN(x);
  const double* xd = DATA(x);
  for (int i = 0; i < nv; i++) {
    const double* yd = DATA(Y[i]);
    double* zd = DATA(Z[i]);
    const double ai = a[i];
    if (Y == Z) {
      for (sunindextype j = 0; j < n; j++) zd[j] += ai * xd[j];
    } else {
      for (sunindextype j = 0; j < n; j++) zd[j] = ai * xd[j] + yd[j];
    }
  }
  return 0;
}

static int nv_dot_prod_multi(int nv, N_Vector x, N_Vector* Y, double* dots)
{
  if (nv < 1) return -1;
  for (int i = 0; i < nv; i++) dots[i] = nv_dot(x, Y[i]);
  return 0;
}

static int nv_wrms_norm_array(int nv, N_Vector* X, N_Vector* W, double* nrm)
{
  if (nv < 1) return -1;
  for (int i = 0; i < nv; i++) nrm[i] = nv_wrms_norm(X[i], W[i]);
  return 0;
}

static int nv_wrms_norm_mask_array(int nv, N_Vector* X, N_Vector* W, N_Vector id, double* nrm)
{
  if (nv < 1) return -1;
  for (int i = 0; i < nv; i++) nrm[i] = nv_wrms_norm_mask(X[i], W[i], id);
  return 0;
}

static int nv_const_array(int nv, double c, N_Vector* Z)
{
  if (nv < 1) return -1;
  for (int i = 0; i < nv; i++) nv_const(c, Z[i]);
  return 0;
}

static int nv_scale_array(int nv, double* c, N_Vector* X, N_Vector* Z)
{
  if (nv < 1) return -1;
  if (nv == 1) {
    nv_scale(c[0], X[0], Z[0]);
    return 0;
  }
  for (int i = 0; i < nv; i++) {
    const sunindextype n = LEN(X[i]);
    const double* xd = DATA(X[i]);
    double* zd = DATA(Z[i]);
    const double ci = c[i];
    if (X == Z) {
      for (sunindextype j = 0; j < n; j++) zd[j] *= ci;
    } else {
      for (sunindextype j = 0; j < n; j++) zd[j] = ci * xd[j];
    }
  }
  return 0;
}

void ns_nvector_fast_ops(N_Vector v)
{
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = nv_linear_sum;
  o->nvconst = nv_const;
  o->nvprod = nv_prod;
  o->nvdiv = nv_div;
  o->nvscale = nv_scale;
  o->nvabs = nv_abs;
  o->nvinv = nv_inv;
  o->nvaddconst = nv_add_const;
  o->nvdotprod = nv_dot;
  o->nvdotprodlocal = nv_dot;
  o->nvmaxnorm = nv_max_norm;
  o->nvmaxnormlocal = nv_max_norm;
  o->nvwrmsnorm = nv_wrms_norm;
  o->nvwrmsnormmask = nv_wrms_norm_mask;
  o->nvwsqrsumlocal = wsqr_sum;
  o->nvwsqrsummasklocal = wsqr_sum_mask;
  o->nvmin = nv_min;
  o->nvminlocal = nv_min;
  o->nvcompare = nv_compare;
  o->nvinvtest = nv_inv_test;
  o->nvinvtestlocal = nv_inv_test;
  o->nvlinearcombination = nv_linear_combination;
  o->nvscaleaddmulti = nv_scale_add_multi;
  o->nvdotprodmulti = nv_dot_prod_multi;
  o->nvdotprodmultilocal = nv_dot_prod_multi;
  o->nvconstvectorarray = nv_const_array;
  o->nvscalevectorarray = nv_scale_array;
  o->nvwrmsnormvectorarray = nv_wrms_norm_array;
  o->nvwrmsnormmaskvectorarray = nv_wrms_norm_mask_array;
}
