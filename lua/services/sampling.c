/* The sampling part of nanostage.core (pure: no file, no process): GSL's
 * generators and distributions for the tolerance Monte Carlo
 * (lua/nanostage/mc.lua, docs/MONTE_CARLO.md). Only GSL computes here; the
 * designs (Latin hypercube, Saltelli) and the estimators are in Lua. */
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_qrng.h>
#include <gsl/gsl_rng.h>
#include <math.h>

#include "ns_lua.h"

#define RNG_MT "nanostage.rng"
#define MAX_POINTS 100000000 /* a sanity cap on one request (points × dimensions) */
#define MAX_CHOLESKY 64

/* A generator: r == NULL once collected, so __gc is safe twice. */
typedef struct lrng {
  gsl_rng* r;
} lrng;

/* core.rng(seed) → a MT19937 generator (gsl_rng_mt19937) seeded with seed, a
 * whole number in [1, 2^32 − 1] (MT19937 uses 32 bits of its seed; GSL maps
 * 0 to 4357, so 0 is refused rather than aliased). The same seed gives the
 * same sequence on every machine with this GSL. Errors: a seed out of range. */
static int l_rng(lua_State* L)
{
  lua_Integer seed = luaL_checkinteger(L, 1);
  if (seed < 1 || seed > 4294967295LL)
    return luaL_error(L, "rng: the seed must be a whole number in [1, 4294967295], got %I", seed);
  lrng* g = lua_newuserdatauv(L, sizeof *g, 0);
  g->r = NULL;
  luaL_setmetatable(L, RNG_MT);
  g->r = gsl_rng_alloc(gsl_rng_mt19937);
  if (!g->r) return luaL_error(L, "rng: out of memory");
  gsl_rng_set(g->r, (unsigned long)seed);
  return 1;
}

static gsl_rng* check_rng(lua_State* L)
{
  lrng* g = luaL_checkudata(L, 1, RNG_MT);
  if (!g->r) luaL_error(L, "rng: the generator was released");
  return g->r;
}

/* rng:uniform() → a number in the open interval (0, 1) (gsl_rng_uniform_pos) */
static int l_rng_uniform(lua_State* L)
{
  lua_pushnumber(L, gsl_rng_uniform_pos(check_rng(L)));
  return 1;
}

/* rng:integer(n) → a whole number in [0, n − 1], each equally likely
 * (gsl_rng_uniform_int); n in [1, 2^32 − 1] */
static int l_rng_integer(lua_State* L)
{
  gsl_rng* r = check_rng(L);
  lua_Integer n = luaL_checkinteger(L, 2);
  if (n < 1 || n > 4294967295LL) return luaL_error(L, "rng:integer: n must be in [1, 4294967295], got %I", n);
  lua_pushinteger(L, (lua_Integer)gsl_rng_uniform_int(r, (unsigned long)n));
  return 1;
}

static int l_rng_gc(lua_State* L)
{
  lrng* g = luaL_checkudata(L, 1, RNG_MT);
  if (g->r) gsl_rng_free(g->r);
  g->r = NULL;
  return 0;
}

/* core.sobol(d, n) → the first n points of GSL's d-dimensional Sobol'
 * sequence (gsl_qrng_sobol, Antonov–Saleev; d in [1, 40]), a list of n lists
 * of d numbers in [0, 1). Errors: d or n out of range. */
static int l_sobol(lua_State* L)
{
  lua_Integer d = luaL_checkinteger(L, 1), n = luaL_checkinteger(L, 2);
  unsigned int dmax = gsl_qrng_sobol->max_dimension;
  if (d < 1 || d > (lua_Integer)dmax)
    return luaL_error(L, "sobol: the dimension must be in [1, %d], got %I", (int)dmax, d);
  if (n < 0 || n * d > MAX_POINTS) return luaL_error(L, "sobol: %I points of dimension %I are too many", n, d);
  gsl_qrng* q = gsl_qrng_alloc(gsl_qrng_sobol, (unsigned int)d);
  if (!q) return luaL_error(L, "sobol: out of memory");
  double x[40];
  lua_createtable(L, (int)n, 0);
  for (lua_Integer i = 1; i <= n; i++) {
    if (gsl_qrng_get(q, x) != GSL_SUCCESS) {
      gsl_qrng_free(q);
      return luaL_error(L, "sobol: the sequence is exhausted after %I points", i - 1);
    }
    lua_createtable(L, (int)d, 0);
    for (lua_Integer k = 0; k < d; k++) {
      lua_pushnumber(L, x[k]);
      lua_rawseti(L, -2, k + 1);
    }
    lua_rawseti(L, -2, i);
  }
  gsl_qrng_free(q);
  return 1;
}

/* core.gauss_quantile(p) → Φ⁻¹(p) of the standard normal, p in (0, 1)
 * (gsl_cdf_ugaussian_Pinv). Errors: p outside (0, 1). */
static int l_gauss_quantile(lua_State* L)
{
  double p = luaL_checknumber(L, 1);
  if (!(p > 0 && p < 1)) return luaL_error(L, "gauss_quantile: p must be in (0, 1), got %g", p);
  lua_pushnumber(L, gsl_cdf_ugaussian_Pinv(p));
  return 1;
}

/* core.gauss_cdf(x) → Φ(x), Q(x) = 1 − Φ(x) of the standard normal
 * (gsl_cdf_ugaussian_P, _Q: each accurate in its own tail) */
static int l_gauss_cdf(lua_State* L)
{
  double x = luaL_checknumber(L, 1);
  lua_pushnumber(L, gsl_cdf_ugaussian_P(x));
  lua_pushnumber(L, gsl_cdf_ugaussian_Q(x));
  return 2;
}

/* core.cholesky(A) → L with A = L Lᵀ, L lower triangular (a list of n rows
 * of n numbers), by gsl_linalg_cholesky_decomp1; or nil, message when A is
 * not symmetric positive definite. A: a list of n rows of n finite numbers,
 * n in [1, 64]. Errors: a malformed matrix. */
static int l_cholesky(lua_State* L)
{
  luaL_checktype(L, 1, LUA_TTABLE);
  lua_Integer n = luaL_len(L, 1);
  if (n < 1 || n > MAX_CHOLESKY) return luaL_error(L, "cholesky: expected 1 to %d rows, got %I", MAX_CHOLESKY, n);
  double a[MAX_CHOLESKY * MAX_CHOLESKY];
  for (lua_Integer i = 0; i < n; i++) {
    if (lua_rawgeti(L, 1, i + 1) != LUA_TTABLE) return luaL_error(L, "cholesky: row %I is not a list", i + 1);
    if (luaL_len(L, -1) != n) return luaL_error(L, "cholesky: row %I has not %I entries", i + 1, n);
    for (lua_Integer j = 0; j < n; j++) {
      lua_rawgeti(L, -1, j + 1);
      int ok;
      double v = lua_tonumberx(L, -1, &ok);
      if (!ok || !isfinite(v)) return luaL_error(L, "cholesky: entry (%I, %I) is not a finite number", i + 1, j + 1);
      a[i * n + j] = v;
      lua_pop(L, 1);
    }
    lua_pop(L, 1);
  }
  for (lua_Integer i = 0; i < n; i++)
    for (lua_Integer j = 0; j < i; j++)
      if (fabs(a[i * n + j] - a[j * n + i]) > 1e-12 * (fabs(a[i * n + j]) + fabs(a[j * n + i]) + 1e-300)) {
        lua_pushnil(L);
        lua_pushfstring(L, "the matrix is not symmetric: entry (%d, %d) differs from (%d, %d)", (int)i + 1, (int)j + 1,
                        (int)j + 1, (int)i + 1);
        return 2;
      }
  gsl_matrix_view m = gsl_matrix_view_array(a, (size_t)n, (size_t)n);
  gsl_error_handler_t* old = gsl_set_error_handler_off();
  int status = gsl_linalg_cholesky_decomp1(&m.matrix);
  gsl_set_error_handler(old);
  if (status != GSL_SUCCESS) {
    lua_pushnil(L);
    lua_pushliteral(L, "the matrix is not positive definite");
    return 2;
  }
  lua_createtable(L, (int)n, 0);
  for (lua_Integer i = 0; i < n; i++) {
    lua_createtable(L, (int)n, 0);
    for (lua_Integer j = 0; j < n; j++) {
      lua_pushnumber(L, j <= i ? a[i * n + j] : 0.0);
      lua_rawseti(L, -2, j + 1);
    }
    lua_rawseti(L, -2, i + 1);
  }
  return 1;
}

/* sets rng, sobol, gauss_quantile, gauss_cdf, cholesky in the table on top of the stack */
void nslua_register_sampling(lua_State* L)
{
  static const luaL_Reg fns[] = {
      {"rng", l_rng},           {"sobol", l_sobol}, {"gauss_quantile", l_gauss_quantile}, {"gauss_cdf", l_gauss_cdf},
      {"cholesky", l_cholesky}, {NULL, NULL}};
  static const luaL_Reg methods[] = {{"uniform", l_rng_uniform}, {"integer", l_rng_integer}, {NULL, NULL}};
  if (luaL_newmetatable(L, RNG_MT)) {
    luaL_newlib(L, methods);
    lua_setfield(L, -2, "__index");
    lua_pushcfunction(L, l_rng_gc);
    lua_setfield(L, -2, "__gc");
  }
  lua_pop(L, 1);
  luaL_setfuncs(L, fns, 0);
}
