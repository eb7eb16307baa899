/* core.vibration and the vibration description reader: the foundation
 * vibration (ns_vibration.h) for Lua, as a userdata with eval, components and
 * rms; the model builder reads the ground's with nslua_vibration_from_table. */
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ns_lua.h"
#include "ns_vibration.h"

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
  if (nslua_get_whole(L, t, c, "n", s.n_freq, 0, INT_MAX, &n) ||
      nslua_get_num(L, t, c, "jitter", s.jitter, &s.jitter) ||
      nslua_get_whole(L, t, c, "seed", 1, 0, NSLUA_MAX_SEED, &seed) ||
      nslua_get_num(L, t, c, "f_min", s.f_min_hz, &s.f_min_hz) ||
      nslua_get_num(L, t, c, "f_max", s.f_max_hz, &s.f_max_hz) || nslua_get_num(L, t, c, "ramp", s.ramp_s, &s.ramp_s))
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
    else
      return lua_pushfstring(L, "vibration: quantity '%s' (displacement, velocity, acceleration)", NSLUA_EXCERPT_OF(q)),
             -1;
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
        if (nslua_get_num(L, top, pass ? "vibration scale" : "vibration rms", dir_names[j], pass ? 1.0 : s.rms[j], &x))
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

void nslua_register_vibration(lua_State* L)
{
  static const luaL_Reg vib_methods[] = {
      {"eval", l_vib_eval}, {"components", l_vib_components}, {"rms", l_vib_rms}, {NULL, NULL}};
  luaL_newmetatable(L, VIB_MT);
  luaL_newlib(L, vib_methods);
  lua_setfield(L, -2, "__index");
  lua_pop(L, 1);
  lua_pushcfunction(L, l_vibration), lua_setfield(L, -2, "vibration");
}
