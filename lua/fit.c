/* core.fit_richards, core.orifice_curve, core.map and core.vibration: the
 * bearing-curve tools (Richards least squares with GSL, the lumped orifice
 * pad) and the error generators (flatness maps, foundation vibration) for Lua,
 * with the table-to-C converters the model builder uses. */
#include <errno.h>
#include <limits.h>
#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ns_elements.h"
#include "ns_lua.h"
#include "ns_map.h"
#include "ns_orifice.h"
#include "ns_vibration.h"

/* ---- small table readers: nil, message on bad data ---- */

/* t[key] as a number (default def when absent); 0, or −1 with a message pushed */
static int get_num(lua_State* L, int t, const char* ctx, const char* key, double def, double* out)
{
  int ty = lua_getfield(L, t, key);
  if (ty == LUA_TNIL) {
    lua_pop(L, 1);
    if (isnan(def)) {
      lua_pushfstring(L, "%s: '%s' is required", ctx, key);
      return -1;
    }
    *out = def;
    return 0;
  }
  int ok;
  *out = lua_tonumberx(L, -1, &ok);
  lua_pop(L, 1);
  if (!ok || !isfinite(*out)) {
    lua_pushfstring(L, "%s: '%s' must be a finite number", ctx, key);
    return -1;
  }
  return 0;
}

/* like get_num, for a whole number in [lo, hi] (a count or a seed: a
 * value outside its C type is refused, not wrapped) */
static int get_whole(lua_State* L, int t, const char* ctx, const char* key, double def, lua_Integer lo,
                     lua_Integer hi, double* out)
{
  if (get_num(L, t, ctx, key, def, out)) return -1;
  if (*out != floor(*out) || *out < (double)lo || *out > (double)hi) {
    lua_pushfstring(L, "%s: '%s' must be a whole number in %I .. %I", ctx, key, lo, hi);
    return -1;
  }
  return 0;
}

#define MAX_SEED ((lua_Integer)1 << 53) /* every whole number up to it is a double */

/* the numbers of the sequence at index t into a fresh array (caller frees);
 * raw reads, so no metamethod can raise while the array is held */
static double* get_array(lua_State* L, int t, const char* ctx, int* n)
{
  size_t len = lua_rawlen(L, t);
  if (len > INT_MAX / sizeof(double)) {
    lua_pushfstring(L, "%s: too many numbers (%I)", ctx, (lua_Integer)len);
    return NULL;
  }
  *n = (int)len;
  double* a = malloc(((size_t)*n + 1) * sizeof(double));
  if (!a) {
    lua_pushfstring(L, "%s: out of memory", ctx);
    return NULL;
  }
  for (int i = 0; i < *n; i++) {
    int ok;
    lua_rawgeti(L, t, i + 1);
    a[i] = lua_tonumberx(L, -1, &ok);
    lua_pop(L, 1);
    if (!ok || !isfinite(a[i])) {
      free(a);
      lua_pushfstring(L, "%s[%d] is not a finite number", ctx, i + 1);
      return NULL;
    }
  }
  return a;
}

/* ---- Richards fit ---- */

typedef struct fit_data {
  size_t n;
  const double *h, *F; /* h in the fit unit */
} fit_data;

/* x = (a, b, c, ln d): the kernel's law (ns_richards) in the scaled gap h̃ */
static void richards(const gsl_vector* x, double h, double* f, double J[4])
{
  double d = exp(gsl_vector_get(x, 3)), g[4];
  *f = ns_richards(gsl_vector_get(x, 0), gsl_vector_get(x, 1), gsl_vector_get(x, 2), d, h, NULL, J ? g : NULL);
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
  if (get_num(L, 3, "fit_richards", "h_unit", 1e-6, &h_unit) ||
      get_whole(L, 3, "fit_richards", "max_iter", 200, 0, INT_MAX, &max_iter_d))
    return luaL_pushfail(L), lua_insert(L, -2), 2;
  if (!(h_unit > 0)) return luaL_pushfail(L), lua_pushliteral(L, "fit_richards: h_unit must be > 0"), 2;
  int nh, nF;
  double* h = get_array(L, 1, "fit_richards: h", &nh);
  if (!h) return luaL_pushfail(L), lua_insert(L, -2), 2;
  double* F = get_array(L, 2, "fit_richards: F", &nF);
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
  if (get_num(L, 3, "fit_richards", "a", a0, &a0) || get_num(L, 3, "fit_richards", "d", d0, &d0))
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
  if (get_num(L, 3, "fit_richards", "b", b0, &b0) || get_num(L, 3, "fit_richards", "c", c0, &c0))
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

/* ---- orifice pad ---- */

/* Reads an orifice description (SI numbers; names as in ns_orifice_pad without
 * units: pad_radius, feed_radius, orifice_diameter, n_orifice, supply (gauge),
 * ambient, viscosity, temperature, Cd, kappa, R_gas; defaults from
 * ns_orifice_defaults) at index t. 0, or −1 with a message pushed. */
int nslua_orifice_from_table(lua_State* L, int t, ns_orifice_pad* p)
{
  ns_orifice_pad d;
  ns_orifice_defaults(&d);
  double n = d.n_orifice;
  const char* c = "orifice";
  if (get_num(L, t, c, "pad_radius", d.R_o_m, &p->R_o_m) ||
      get_num(L, t, c, "feed_radius", d.r0_m, &p->r0_m) ||
      get_num(L, t, c, "orifice_diameter", d.d_orifice_m, &p->d_orifice_m) ||
      get_whole(L, t, c, "n_orifice", n, 0, INT_MAX, &n) || get_num(L, t, c, "supply", d.p_supply_Pa, &p->p_supply_Pa) ||
      get_num(L, t, c, "ambient", d.p_ambient_Pa, &p->p_ambient_Pa) ||
      get_num(L, t, c, "viscosity", d.mu_Pas, &p->mu_Pas) || get_num(L, t, c, "temperature", d.T_K, &p->T_K) ||
      get_num(L, t, c, "Cd", d.Cd, &p->Cd) || get_num(L, t, c, "kappa", d.kappa, &p->kappa) ||
      get_num(L, t, c, "R_gas", d.R_gas, &p->R_gas))
    return -1;
  p->n_orifice = (int)n;
  ns_error err;
  if (ns_orifice_check(p, &err)) {
    lua_pushstring(L, err.msg);
    return -1;
  }
  return 0;
}

/* core.orifice_curve(params, gaps_m) → loads (N), stiffnesses (N/m), pocket
 * pressures (Pa, absolute) | nil, message. */
static int l_orifice_curve(lua_State* L)
{
  luaL_checktype(L, 1, LUA_TTABLE);
  luaL_checktype(L, 2, LUA_TTABLE);
  ns_orifice_pad p;
  if (nslua_orifice_from_table(L, 1, &p)) return luaL_pushfail(L), lua_insert(L, -2), 2;
  int n;
  double* h = get_array(L, 2, "orifice_curve: gaps", &n);
  if (!h) return luaL_pushfail(L), lua_insert(L, -2), 2;
  lua_createtable(L, n, 0);
  lua_createtable(L, n, 0);
  lua_createtable(L, n, 0);
  for (int i = 0; i < n; i++) {
    ns_orifice_point o;
    ns_error err;
    if (ns_orifice_eval(&p, h[i], &o, &err)) {
      free(h);
      luaL_pushfail(L);
      lua_pushfstring(L, "orifice_curve: gaps[%d]: %s", i + 1, err.msg);
      return 2;
    }
    lua_pushnumber(L, o.W_N), lua_seti(L, -4, i + 1);
    lua_pushnumber(L, o.k_Npm), lua_seti(L, -3, i + 1);
    lua_pushnumber(L, o.p_d_Pa), lua_seti(L, -2, i + 1);
  }
  free(h);
  return 3;
}

/* ---- flatness maps ---- */

/* the whole file as a string (caller frees); NULL with a message pushed */
static char* read_file(lua_State* L, const char* path)
{
  FILE* f = fopen(path, "rb");
  if (!f) return lua_pushfstring(L, "map: cannot open '%s': %s", NSLUA_EXCERPT_OF(path), strerror(errno)), NULL;
  size_t cap = 1 << 16, n = 0;
  char* buf = malloc(cap);
  while (buf) {
    n += fread(buf + n, 1, cap - n - 1, f);
    if (n < cap - 1) break;
    char* nb = realloc(buf, cap *= 2);
    if (!nb) free(buf);
    buf = nb;
  }
  int bad = ferror(f);
  fclose(f);
  if (!buf || bad) return free(buf), lua_pushfstring(L, "map: cannot read '%s'", NSLUA_EXCERPT_OF(path)), NULL;
  buf[n] = 0;
  return buf;
}

/* Fills *map from a description table at index t (SI numbers):
 *   {kind = "none"}
 *   {kind = "waviness", components = {{amplitude=, wavelength=, angle=0, phase=0}, ...}}
 *   {kind = "random", pv=, lambda_min=, lambda_max=0 (0: the region size), exponent=2,
 *    region = {u0, u1, v0, v1}, seed=1}
 *   {kind = "grid", file = "path.csv", coord_unit = 1, height_unit = 1}
 *   {kind = "grid", u = {...}, v = {...}, z = {{row at v[1]}, ...}}
 *   {kind = "polynomial", a0=0, a_u=0, a_v=0, a_uu=0, a_vv=0, a_uv=0, centre = {0, 0}}
 * *map must be zeroed or valid (it is freed first). 0, or −1 with a message
 * pushed (naming the parameter, or file:line:col for a CSV). */
int nslua_map_from_table(lua_State* L, int t, ns_map* map)
{
  t = lua_absindex(L, t);
  ns_error err;
  int rc = NS_OK;
  lua_getfield(L, t, "kind");
  const char* kind = lua_tostring(L, -1);
  lua_pop(L, 1); /* the string stays in t */
  ns_map_free(map);
  if (!kind || strcmp(kind, "none") == 0) return 0;
  if (strcmp(kind, "waviness") == 0) {
    if (lua_getfield(L, t, "components") != LUA_TTABLE)
      return lua_pop(L, 1), lua_pushliteral(L, "map waviness: 'components' must be a list"), -1;
    lua_Integer n = luaL_len(L, -1);
    if (n < 1 || n > NS_MAP_MAX_COMPONENTS)
      return lua_pop(L, 1), lua_pushfstring(L, "map waviness: 1..%d components (got %I)", NS_MAP_MAX_COMPONENTS, n), -1;
    double A[NS_MAP_MAX_COMPONENTS], W[NS_MAP_MAX_COMPONENTS], th[NS_MAP_MAX_COMPONENTS], ph[NS_MAP_MAX_COMPONENTS];
    for (int i = 0; i < n; i++) {
      char ctx[48];
      snprintf(ctx, sizeof ctx, "map waviness component %d", i + 1);
      lua_geti(L, -1, i + 1);
      int top = lua_gettop(L);
      if (!lua_istable(L, top) || get_num(L, top, ctx, "amplitude", NAN, &A[i]) ||
          get_num(L, top, ctx, "wavelength", NAN, &W[i]) || get_num(L, top, ctx, "angle", 0, &th[i]) ||
          get_num(L, top, ctx, "phase", 0, &ph[i])) {
        if (lua_gettop(L) == top) lua_pushfstring(L, "%s: must be a table", ctx);
        lua_replace(L, top - 1), lua_settop(L, top - 1);
        return -1;
      }
      lua_pop(L, 1);
    }
    lua_pop(L, 1);
    rc = ns_map_waviness(map, (int)n, A, W, th, ph, &err);
  } else if (strcmp(kind, "random") == 0) {
    double pv, lmin, lmax, ex, seed, reg[4];
    if (get_num(L, t, "map random", "pv", NAN, &pv) || get_num(L, t, "map random", "lambda_min", NAN, &lmin) ||
        get_num(L, t, "map random", "lambda_max", 0.0, &lmax) ||
        get_num(L, t, "map random", "exponent", 2.0, &ex) || get_whole(L, t, "map random", "seed", 1, 0, MAX_SEED, &seed))
      return -1;
    if (lua_getfield(L, t, "region") != LUA_TTABLE || luaL_len(L, -1) != 4)
      return lua_pop(L, 1), lua_pushliteral(L, "map random: 'region' must be {u0, u1, v0, v1}"), -1;
    for (int i = 0; i < 4; i++) lua_geti(L, -1 - i, i + 1);
    for (int i = 3; i >= 0; i--) reg[i] = lua_tonumber(L, -1), lua_pop(L, 1);
    lua_pop(L, 1);
    rc = ns_map_random_band(map, pv, lmin, lmax, ex, reg[0], reg[1], reg[2], reg[3], (uint64_t)seed, &err);
  } else if (strcmp(kind, "grid") == 0) {
    if (lua_getfield(L, t, "file") == LUA_TSTRING) {
      const char* path = lua_tostring(L, -1);
      double cs, hs;
      if (get_num(L, t, "map grid", "coord_unit", 1, &cs) || get_num(L, t, "map grid", "height_unit", 1, &hs))
        return lua_remove(L, -2), -1;
      char* text = read_file(L, path);
      if (!text) return lua_remove(L, -2), -1;
      rc = ns_map_grid_csv(map, text, path, cs, hs, &err);
      free(text);
      lua_pop(L, 1);
    } else {
      lua_pop(L, 1);
      int nu, nv;
      lua_getfield(L, t, "u");
      lua_getfield(L, t, "v");
      lua_getfield(L, t, "z");
      if (!lua_istable(L, -3) || !lua_istable(L, -2) || !lua_istable(L, -1))
        return lua_pop(L, 3), lua_pushliteral(L, "map grid: needs 'file', or 'u', 'v' and 'z' (rows)"), -1;
      double* u = get_array(L, -3, "map grid: u", &nu);
      if (!u) return lua_remove(L, -2), lua_remove(L, -2), lua_remove(L, -2), -1;
      double* v = get_array(L, -2, "map grid: v", &nv);
      if (!v) return free(u), lua_remove(L, -2), lua_remove(L, -2), lua_remove(L, -2), -1;
      double* z = malloc((size_t)(nu > 0 ? nu : 1) * (size_t)(nv > 0 ? nv : 1) * sizeof(double));
      const char* msg = NULL;
      if (!z) msg = "map grid: out of memory";
      if (!msg && lua_rawlen(L, -1) != (size_t)nv) msg = "map grid: z needs one row per v";
      for (int j = 0; !msg && j < nv; j++) {
        lua_rawgeti(L, -1, j + 1);
        int nr;
        double* row = lua_istable(L, -1) ? get_array(L, -1, "map grid: z row", &nr) : NULL;
        if (!row || nr != nu) {
          if (row) free(row), lua_pushliteral(L, "x");
          lua_pop(L, 2);
          free(u), free(v), free(z);
          lua_pop(L, 3);
          lua_pushfstring(L, "map grid: z[%d] must be a row of %d numbers", j + 1, nu);
          return -1;
        }
        memcpy(z + (size_t)j * nu, row, (size_t)nu * sizeof(double));
        free(row);
        lua_pop(L, 1);
      }
      lua_pop(L, 3);
      if (msg) return free(u), free(v), free(z), lua_pushstring(L, msg), -1;
      rc = ns_map_grid(map, nu, nv, u, v, z, &err);
      free(u), free(v), free(z);
    }
  } else if (strcmp(kind, "polynomial") == 0) {
    static const char* keys[6] = {"a0", "a_u", "a_v", "a_uu", "a_vv", "a_uv"};
    double coef[6], c[2] = {0, 0};
    for (int i = 0; i < 6; i++)
      if (get_num(L, t, "map polynomial", keys[i], 0, &coef[i])) return -1;
    if (lua_getfield(L, t, "centre") == LUA_TTABLE) {
      lua_geti(L, -1, 1), lua_geti(L, -2, 2);
      c[0] = lua_tonumber(L, -2), c[1] = lua_tonumber(L, -1);
      lua_pop(L, 2);
    }
    lua_pop(L, 1);
    rc = ns_map_polynomial(map, coef, c[0], c[1], &err);
  } else {
    lua_pushfstring(L, "map: unknown kind '%s' (none, waviness, random, grid, polynomial)", NSLUA_EXCERPT_OF(kind));
    return -1;
  }
  if (rc) return lua_pushfstring(L, "map %s: %s", kind, err.msg), -1;
  return 0;
}

#define MAP_MT "nanostage.map"

static int l_map_gc(lua_State* L)
{
  ns_map_free((ns_map*)luaL_checkudata(L, 1, MAP_MT));
  return 0;
}

/* core.map(desc) → a map object | nil, message */
static int l_map(lua_State* L)
{
  luaL_checktype(L, 1, LUA_TTABLE);
  ns_map* m = lua_newuserdatauv(L, sizeof(ns_map), 0);
  memset(m, 0, sizeof *m); /* closed state before anything can fail */
  luaL_setmetatable(L, MAP_MT);
  if (nslua_map_from_table(L, 1, m)) return luaL_pushfail(L), lua_insert(L, -2), 2;
  return 1;
}

/* map:eval(u, v) → e, de/du, de/dv */
static int l_map_eval(lua_State* L)
{
  const ns_map* m = luaL_checkudata(L, 1, MAP_MT);
  double g[2], e = ns_map_eval(m, luaL_checknumber(L, 2), luaL_checknumber(L, 3), g);
  lua_pushnumber(L, e), lua_pushnumber(L, g[0]), lua_pushnumber(L, g[1]);
  return 3;
}

/* map:info() → {kind, n, components = {{amplitude, wavelength, angle, phase}...},
 * pv, min, max, argmin, argmax (random)}: the realised map for the dump */
static int l_map_info(lua_State* L)
{
  const ns_map* m = luaL_checkudata(L, 1, MAP_MT);
  static const char* kinds[] = {"none", "waviness", "random", "grid", "polynomial"};
  lua_newtable(L);
  lua_pushstring(L, kinds[m->kind]), lua_setfield(L, -2, "kind");
  if (m->kind == NS_MAP_WAVINESS || m->kind == NS_MAP_RANDOM) {
    lua_createtable(L, m->n, 0);
    for (int i = 0; i < m->n; i++) {
      double a, w, th, ph;
      ns_map_component_info(m, i, &a, &w, &th, &ph);
      lua_createtable(L, 0, 4);
      lua_pushnumber(L, a), lua_setfield(L, -2, "amplitude");
      lua_pushnumber(L, w), lua_setfield(L, -2, "wavelength");
      lua_pushnumber(L, th), lua_setfield(L, -2, "angle");
      lua_pushnumber(L, ph), lua_setfield(L, -2, "phase");
      lua_seti(L, -2, i + 1);
    }
    lua_setfield(L, -2, "components");
  }
  if (m->kind == NS_MAP_RANDOM) {
    lua_pushnumber(L, m->pv_m), lua_setfield(L, -2, "pv");
    lua_pushnumber(L, m->emin_m), lua_setfield(L, -2, "min");
    lua_pushnumber(L, m->emax_m), lua_setfield(L, -2, "max");
    lua_pushinteger(L, (lua_Integer)m->seed), lua_setfield(L, -2, "seed");
  }
  if (m->kind == NS_MAP_GRID) {
    lua_pushinteger(L, m->nu), lua_setfield(L, -2, "nu");
    lua_pushinteger(L, m->nv), lua_setfield(L, -2, "nv");
  }
  return 1;
}

/* map:pv(u0, u1, v0, v1) → max − min over the region, min, max */
static int l_map_pv(lua_State* L)
{
  const ns_map* m = luaL_checkudata(L, 1, MAP_MT);
  double r[4], lo, hi;
  for (int i = 0; i < 4; i++) r[i] = luaL_checknumber(L, i + 2);
  ns_error err;
  if (ns_map_extrema(m, r[0], r[1], r[2], r[3], 201, &lo, NULL, &hi, NULL, &err))
    return luaL_error(L, "%s", err.msg);
  lua_pushnumber(L, hi - lo), lua_pushnumber(L, lo), lua_pushnumber(L, hi);
  return 3;
}

/* ---- foundation vibration ---- */

static const char* const dir_names[NS_VIB_DIRS + 1] = {"x", "y", "z", "rx", "ry", "rz", NULL};

/* Fills *v from a description at index t (SI numbers):
 *   {preset = "VC-C" | ..., scale = {x=1, y=1, z=1, rx=, ry=, rz=}}  or
 *   {quantity = "displacement"|"velocity"|"acceleration", shape = "white"|"proportional",
 *    f_min=1, f_max=80, rms = {x=, y=, z=, rx=, ry=, rz=}}
 * and for both: n (400), jitter (0.5), seed (1), ramp (0 s: the onset window,
 * ns_vibration_spec.ramp_s). A preset fills f_min, f_max,
 * quantity, shape and rms.x/y/z; scale multiplies the rms per direction
 * (rotations need an explicit rms). 0, or −1 with a message pushed. */
int nslua_vibration_from_table(lua_State* L, int t, ns_vibration* v)
{
  t = lua_absindex(L, t);
  ns_vibration_spec s;
  ns_vibration_spec_default(&s);
  ns_error err;
  double n, seed;
  const char* c = "vibration";
  lua_getfield(L, t, "preset");
  const char* preset = lua_tostring(L, -1);
  lua_pop(L, 1);
  if (preset && ns_vibration_preset(&s, preset, &err)) return lua_pushstring(L, err.msg), -1;
  if (get_whole(L, t, c, "n", s.n_freq, 0, INT_MAX, &n) || get_num(L, t, c, "jitter", s.jitter, &s.jitter) ||
      get_whole(L, t, c, "seed", 1, 0, MAX_SEED, &seed) || get_num(L, t, c, "f_min", s.f_min_hz, &s.f_min_hz) ||
      get_num(L, t, c, "f_max", s.f_max_hz, &s.f_max_hz) || get_num(L, t, c, "ramp", s.ramp_s, &s.ramp_s))
    return -1;
  s.n_freq = (int)n;
  s.seed = (uint64_t)seed;
  lua_getfield(L, t, "quantity");
  const char* q = lua_tostring(L, -1);
  lua_getfield(L, t, "shape");
  const char* sh = lua_tostring(L, -1);
  lua_pop(L, 2);
  if (q) {
    if (strcmp(q, "displacement") == 0) s.quantity = NS_VIB_DISPLACEMENT;
    else if (strcmp(q, "velocity") == 0) s.quantity = NS_VIB_VELOCITY;
    else if (strcmp(q, "acceleration") == 0) s.quantity = NS_VIB_ACCELERATION;
    else return lua_pushfstring(L, "vibration: quantity '%s' (displacement, velocity, acceleration)", NSLUA_EXCERPT_OF(q)), -1;
  }
  if (sh) {
    if (strcmp(sh, "white") == 0) s.shape = NS_VIB_WHITE;
    else if (strcmp(sh, "proportional") == 0) s.shape = NS_VIB_PROPORTIONAL;
    else return lua_pushfstring(L, "vibration: shape '%s' (white, proportional)", NSLUA_EXCERPT_OF(sh)), -1;
  }
  for (int pass = 0; pass < 2; pass++) {
    if (lua_getfield(L, t, pass ? "scale" : "rms") == LUA_TTABLE) {
      int top = lua_gettop(L);
      for (int j = 0; j < NS_VIB_DIRS; j++) {
        double x;
        if (get_num(L, top, pass ? "vibration scale" : "vibration rms", dir_names[j], pass ? 1.0 : s.rms[j], &x))
          return lua_remove(L, top), -1;
        s.rms[j] = pass ? s.rms[j] * x : x;
      }
    }
    lua_pop(L, 1);
  }
  if (ns_vibration_init(v, &s, &err)) return lua_pushstring(L, err.msg), -1;
  return 0;
}

#define VIB_MT "nanostage.vibration"

/* core.vibration(desc) → a vibration object | nil, message */
static int l_vibration(lua_State* L)
{
  luaL_checktype(L, 1, LUA_TTABLE);
  ns_vibration* v = lua_newuserdatauv(L, sizeof(ns_vibration), 0);
  memset(v, 0, sizeof *v);
  luaL_setmetatable(L, VIB_MT);
  if (nslua_vibration_from_table(L, 1, v)) return luaL_pushfail(L), lua_insert(L, -2), 2;
  return 1;
}

/* vib:eval(t) → u (6 numbers in a list), udot (list) */
static int l_vib_eval(lua_State* L)
{
  const ns_vibration* v = luaL_checkudata(L, 1, VIB_MT);
  double u[6], ud[6];
  ns_vibration_eval(v, luaL_checknumber(L, 2), u, ud);
  lua_createtable(L, 6, 0);
  lua_createtable(L, 6, 0);
  for (int j = 0; j < 6; j++) {
    lua_pushnumber(L, u[j]), lua_seti(L, -3, j + 1);
    lua_pushnumber(L, ud[j]), lua_seti(L, -2, j + 1);
  }
  return 2;
}

/* vib:components() → {x = {f = {...}, A = {...}, phi = {...}}, y = ..., ...}:
 * the realised frequencies (Hz), displacement amplitudes (m, rad) and phases */
static int l_vib_components(lua_State* L)
{
  const ns_vibration* v = luaL_checkudata(L, 1, VIB_MT);
  lua_newtable(L);
  for (int j = 0; j < NS_VIB_DIRS; j++) {
    lua_createtable(L, 0, 3);
    const double* cols[3] = {v->f_hz[j], v->A[j], v->phi_rad[j]};
    static const char* names[3] = {"f", "A", "phi"};
    for (int k = 0; k < 3; k++) {
      lua_createtable(L, v->n[j], 0);
      for (int i = 0; i < v->n[j]; i++) lua_pushnumber(L, cols[k][i]), lua_seti(L, -2, i + 1);
      lua_setfield(L, -2, names[k]);
    }
    lua_setfield(L, -2, dir_names[j]);
  }
  return 1;
}

/* vib:rms(dir, quantity) → the RMS implied by the realised components */
static int l_vib_rms(lua_State* L)
{
  const ns_vibration* v = luaL_checkudata(L, 1, VIB_MT);
  static const char* const qs[] = {"displacement", "velocity", "acceleration", NULL};
  int j = nslua_checkoption(L, 2, NULL, dir_names);
  int q = nslua_checkoption(L, 3, "displacement", qs);
  lua_pushnumber(L, ns_vibration_rms(v, j, (ns_vib_quantity)q));
  return 1;
}

void nslua_register_fit(lua_State* L)
{
  gsl_set_error_handler_off(); /* GSL's default handler aborts; we report status codes */
  static const luaL_Reg map_methods[] = {{"eval", l_map_eval}, {"info", l_map_info}, {"pv", l_map_pv}, {NULL, NULL}};
  static const luaL_Reg vib_methods[] = {{"eval", l_vib_eval}, {"components", l_vib_components}, {"rms", l_vib_rms}, {NULL, NULL}};
  luaL_newmetatable(L, MAP_MT);
  luaL_newlib(L, map_methods);
  lua_setfield(L, -2, "__index");
  lua_pushcfunction(L, l_map_gc), lua_setfield(L, -2, "__gc");
  lua_pop(L, 1);
  luaL_newmetatable(L, VIB_MT);
  luaL_newlib(L, vib_methods);
  lua_setfield(L, -2, "__index");
  lua_pop(L, 1);
  lua_pushcfunction(L, l_fit_richards), lua_setfield(L, -2, "fit_richards");
  lua_pushcfunction(L, l_orifice_curve), lua_setfield(L, -2, "orifice_curve");
  lua_pushcfunction(L, l_map), lua_setfield(L, -2, "map");
  lua_pushcfunction(L, l_vibration), lua_setfield(L, -2, "vibration");
}
