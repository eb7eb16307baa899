/* core.map and the map description reader: flatness-error maps (ns_map.h) for
 * Lua, as a userdata with eval, info and pv; the model builder reads a
 * surface's map with nslua_map_from_table. */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ns_lua.h"
#include "ns_map.h"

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
      if (!lua_istable(L, top) || nslua_get_num(L, top, ctx, "amplitude", NAN, &A[i]) ||
          nslua_get_num(L, top, ctx, "wavelength", NAN, &W[i]) || nslua_get_num(L, top, ctx, "angle", 0, &th[i]) ||
          nslua_get_num(L, top, ctx, "phase", 0, &ph[i])) {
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
    if (nslua_get_num(L, t, "map random", "pv", NAN, &pv) ||
        nslua_get_num(L, t, "map random", "lambda_min", NAN, &lmin) ||
        nslua_get_num(L, t, "map random", "lambda_max", 0.0, &lmax) ||
        nslua_get_num(L, t, "map random", "exponent", 2.0, &ex) ||
        nslua_get_whole(L, t, "map random", "seed", 1, 0, NSLUA_MAX_SEED, &seed))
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
      if (nslua_get_num(L, t, "map grid", "coord_unit", 1, &cs) ||
          nslua_get_num(L, t, "map grid", "height_unit", 1, &hs))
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
      double* u = nslua_get_array(L, -3, "map grid: u", &nu);
      if (!u) return lua_remove(L, -2), lua_remove(L, -2), lua_remove(L, -2), -1;
      double* v = nslua_get_array(L, -2, "map grid: v", &nv);
      if (!v) return free(u), lua_remove(L, -2), lua_remove(L, -2), lua_remove(L, -2), -1;
      double* z = malloc((size_t)(nu > 0 ? nu : 1) * (size_t)(nv > 0 ? nv : 1) * sizeof(double));
      const char* msg = NULL;
      if (!z) msg = "map grid: out of memory";
      if (!msg && lua_rawlen(L, -1) != (size_t)nv) msg = "map grid: z needs one row per v";
      for (int j = 0; !msg && j < nv; j++) {
        lua_rawgeti(L, -1, j + 1);
        int nr;
        double* row = lua_istable(L, -1) ? nslua_get_array(L, -1, "map grid: z row", &nr) : NULL;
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
      if (nslua_get_num(L, t, "map polynomial", keys[i], 0, &coef[i])) return -1;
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
  if (ns_map_extrema(m, r[0], r[1], r[2], r[3], 201, &lo, NULL, &hi, NULL, &err)) return luaL_error(L, "%s", err.msg);
  lua_pushnumber(L, hi - lo), lua_pushnumber(L, lo), lua_pushnumber(L, hi);
  return 3;
}

void nslua_register_map(lua_State* L)
{
  static const luaL_Reg map_methods[] = {{"eval", l_map_eval}, {"info", l_map_info}, {"pv", l_map_pv}, {NULL, NULL}};
  luaL_newmetatable(L, MAP_MT);
  luaL_newlib(L, map_methods);
  lua_setfield(L, -2, "__index");
  lua_pushcfunction(L, l_map_gc), lua_setfield(L, -2, "__gc");
  lua_pop(L, 1);
  lua_pushcfunction(L, l_map), lua_setfield(L, -2, "map");
}
