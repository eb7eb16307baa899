/* core.fit_richards: the least-squares Richards fit of a bearing's load curve
 * (GSL's trust-region Levenberg–Marquardt) on the kernel's law (ns_richards). */
#include <limits.h>
#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ns_elements.h"
#include "ns_lua.h"

typedef struct fit_data {
  size_t n;
  const double *h, *F; /* h in the fit unit */
} fit_data;

/* x = (a, b, c, ln d): the kernel's law (ns_richards, its fit path) in the scaled gap h̃ */
static void richards(const gsl_vector* x, double h, double* f, double J[4])
{
  double d = exp(gsl_vector_get(x, 3)), g[4];
  *f = ns_richards(gsl_vector_get(x, 0), gsl_vector_get(x, 1), gsl_vector_get(x, 2), d, h, NULL, g);
  if (J) J[0] = g[0], J[1] = g[1], J[2] = g[2], J[3] = g[3] * d; /* ∂f/∂ln d = d ∂f/∂d */
}

static int fit_f(const gsl_vector* x, void* p, gsl_vector* r)
{
  const fit_data* fd = p;
  for (size_t i = 0; i < fd->n; i++) {
    double f;
    richards(x, fd->h[i], &f, NULL);
    gsl_vector_set(r, i, f - fd->F[i]);
  }
  return GSL_SUCCESS;
}

static int fit_df(const gsl_vector* x, void* p, gsl_matrix* Jm)
{
  const fit_data* fd = p;
  for (size_t i = 0; i < fd->n; i++) {
    double f, J[4];
    richards(x, fd->h[i], &f, J);
    for (size_t k = 0; k < 4; k++) gsl_matrix_set(Jm, i, k, J[k]);
  }
  return GSL_SUCCESS;
}

/* core.fit_richards(h_m, F_N [, opts]) → {a, b, c, d, h_unit, rms_residual,
 * max_residual, iterations, status, warning?} | nil, message.
 * Least squares of F = a/(1 + exp(b − c h/h_unit))^(1/d) with GSL's
 * trust-region Levenberg–Marquardt (d kept positive as ln d). opts: h_unit
 * (m, default 1e-6), max_iter (200), a, b, c, d (initial guesses). Default
 * guess: a = 1.05 max F, d = 5, then b and c from the straight line
 * y = ln((a/F)^d − 1) = b − c h̃ through the data (least squares), i.e. c from
 * its slope and b from its value at the mid-point. warning when the RMS
 * residual exceeds 1 % of the load range. */
static int l_fit_richards(lua_State* L)
{
  luaL_checktype(L, 1, LUA_TTABLE);
  luaL_checktype(L, 2, LUA_TTABLE);
  int has_opts = lua_istable(L, 3);
  if (!has_opts) lua_settop(L, 2), lua_newtable(L);
  double h_unit, max_iter_d;
  if (nslua_get_num(L, 3, "fit_richards", "h_unit", 1e-6, &h_unit) ||
      nslua_get_whole(L, 3, "fit_richards", "max_iter", 200, 0, INT_MAX, &max_iter_d))
    return luaL_pushfail(L), lua_insert(L, -2), 2;
  if (!(h_unit > 0)) return luaL_pushfail(L), lua_pushliteral(L, "fit_richards: h_unit must be > 0"), 2;
  int nh, nF;
  double* h = nslua_get_array(L, 1, "fit_richards: h", &nh);
  if (!h) return luaL_pushfail(L), lua_insert(L, -2), 2;
  double* F = nslua_get_array(L, 2, "fit_richards: F", &nF);
  if (!F) return free(h), luaL_pushfail(L), lua_insert(L, -2), 2;
  const char* bad = NULL;
  if (nh != nF) bad = "fit_richards: h and F must have the same length";
  else if (nh < 5) bad = "fit_richards: needs at least 5 (gap, load) points for 4 coefficients";
  double Fmax = -INFINITY, Fmin = INFINITY;
  for (int i = 0; !bad && i < nh; i++) {
    if (!(h[i] > 0)) bad = "fit_richards: every gap in h must be > 0";
    if (!(F[i] > 0)) bad = "fit_richards: every load in F must be > 0";
    h[i] /= h_unit;
    Fmax = fmax(Fmax, F[i]), Fmin = fmin(Fmin, F[i]);
  }
  if (bad) return free(h), free(F), luaL_pushfail(L), lua_pushstring(L, bad), 2;

  /* initial guess */
  double a0 = 1.05 * Fmax, d0 = 5.0, b0, c0;
  if (nslua_get_num(L, 3, "fit_richards", "a", a0, &a0) || nslua_get_num(L, 3, "fit_richards", "d", d0, &d0))
    return free(h), free(F), luaL_pushfail(L), lua_insert(L, -2), 2;
  {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < nh; i++) {
      double y = log(fmax(pow(a0 / F[i], d0) - 1.0, 1e-12));
      sx += h[i], sy += y, sxx += h[i] * h[i], sxy += h[i] * y;
    }
    double den = nh * sxx - sx * sx, slope = den != 0 ? (nh * sxy - sx * sy) / den : 0.0;
    c0 = -slope;
    b0 = sy / nh + c0 * sx / nh; /* y(mid) = b − c h̄ */
  }
  if (nslua_get_num(L, 3, "fit_richards", "b", b0, &b0) || nslua_get_num(L, 3, "fit_richards", "c", c0, &c0))
    return free(h), free(F), luaL_pushfail(L), lua_insert(L, -2), 2;
  if (!(a0 > 0) || !(d0 > 0))
    return free(h), free(F), luaL_pushfail(L), lua_pushliteral(L, "fit_richards: initial a and d must be > 0"), 2;

  /* GSL trust-region Levenberg–Marquardt */
  fit_data fd = {(size_t)nh, h, F};
  gsl_multifit_nlinear_fdf fdf = {fit_f, fit_df, NULL, (size_t)nh, 4, &fd, 0, 0, 0};
  gsl_multifit_nlinear_parameters prm = gsl_multifit_nlinear_default_parameters();
  prm.trs = gsl_multifit_nlinear_trs_lm;
  gsl_multifit_nlinear_workspace* w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &prm, (size_t)nh, 4);
  if (!w) return free(h), free(F), luaL_pushfail(L), lua_pushliteral(L, "fit_richards: out of memory"), 2;
  double x0v[4] = {a0, b0, c0, log(d0)};
  gsl_vector_view x0 = gsl_vector_view_array(x0v, 4);
  int info = 0, status = gsl_multifit_nlinear_init(&x0.vector, &fdf, w);
  size_t max_iter = max_iter_d < 1 ? 1 : (size_t)max_iter_d;
  if (status == GSL_SUCCESS) status = gsl_multifit_nlinear_driver(max_iter, 1e-14, 1e-14, 0.0, NULL, NULL, &info, w);
  size_t iters = gsl_multifit_nlinear_niter(w);
  const gsl_vector* x = gsl_multifit_nlinear_position(w);
  const gsl_vector* r = gsl_multifit_nlinear_residual(w);
  double ss = 0, rmax = 0;
  for (int i = 0; i < nh; i++) {
    double ri = gsl_vector_get(r, (size_t)i);
    ss += ri * ri, rmax = fmax(rmax, fabs(ri));
  }
  double a = gsl_vector_get(x, 0), b = gsl_vector_get(x, 1), c = gsl_vector_get(x, 2), d = exp(gsl_vector_get(x, 3));
  gsl_multifit_nlinear_free(w);
  free(h);
  free(F);
  if (status != GSL_SUCCESS || !isfinite(a + b + c + d + ss)) {
    luaL_pushfail(L);
    lua_pushfstring(L, "fit did not converge after %d iterations: %s", (int)iters,
                    gsl_strerror(status != GSL_SUCCESS ? status : GSL_EBADFUNC));
    return 2;
  }
  double rms = sqrt(ss / nh);
  lua_createtable(L, 0, 10);
  lua_pushnumber(L, a), lua_setfield(L, -2, "a");
  lua_pushnumber(L, b), lua_setfield(L, -2, "b");
  lua_pushnumber(L, c), lua_setfield(L, -2, "c");
  lua_pushnumber(L, d), lua_setfield(L, -2, "d");
  lua_pushnumber(L, h_unit), lua_setfield(L, -2, "h_unit");
  lua_pushnumber(L, rms), lua_setfield(L, -2, "rms_residual");
  lua_pushnumber(L, rmax), lua_setfield(L, -2, "max_residual");
  lua_pushinteger(L, (lua_Integer)iters), lua_setfield(L, -2, "iterations");
  lua_pushstring(L, info == 1 ? "converged (step size)" : info == 2 ? "converged (gradient)" : "converged");
  lua_setfield(L, -2, "status");
  if (rms > 0.01 * (Fmax - Fmin)) {
    lua_pushfstring(L, "poor fit: RMS residual %f N exceeds 1 %% of the load range %f N", rms, Fmax - Fmin);
    lua_setfield(L, -2, "warning");
  }
  return 1;
}

void nslua_register_fit(lua_State* L)
{
  gsl_set_error_handler_off(); /* GSL's default handler aborts; we report status codes */
  lua_pushcfunction(L, l_fit_richards), lua_setfield(L, -2, "fit_richards");
}
