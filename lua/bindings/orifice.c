/* core.orifice_curve and the orifice description reader: the lumped
 * orifice-fed pad of lua/services/orifice_design.c (ns_design) for Lua. */
#include <limits.h>
#include <stdlib.h>

#include "ns_lua.h"
#include "ns_orifice.h"

/* Reads an orifice description (SI numbers; names as in ns_orifice_pad without
 * units: pad_radius, feed_radius, orifice_diameter, n_orifice, supply (gauge),
 * ambient, viscosity, temperature, Cd, kappa, R_gas; defaults from
 * ns_orifice_defaults) at index t. 0, or −1 with a message pushed. */
static int orifice_from_table(lua_State* L, int t, ns_orifice_pad* p)
{
  ns_orifice_pad d;
  ns_orifice_defaults(&d);
  double n = d.n_orifice;
  const char* c = "orifice";
  if (nslua_get_num(L, t, c, "pad_radius", d.R_o_m, &p->R_o_m) ||
      nslua_get_num(L, t, c, "feed_radius", d.r0_m, &p->r0_m) ||
      nslua_get_num(L, t, c, "orifice_diameter", d.d_orifice_m, &p->d_orifice_m) ||
      nslua_get_whole(L, t, c, "n_orifice", n, 0, INT_MAX, &n) ||
      nslua_get_num(L, t, c, "supply", d.p_supply_Pa, &p->p_supply_Pa) ||
      nslua_get_num(L, t, c, "ambient", d.p_ambient_Pa, &p->p_ambient_Pa) ||
      nslua_get_num(L, t, c, "viscosity", d.mu_Pas, &p->mu_Pas) ||
      nslua_get_num(L, t, c, "temperature", d.T_K, &p->T_K) || nslua_get_num(L, t, c, "Cd", d.Cd, &p->Cd) ||
      nslua_get_num(L, t, c, "kappa", d.kappa, &p->kappa) || nslua_get_num(L, t, c, "R_gas", d.R_gas, &p->R_gas))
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
  if (orifice_from_table(L, 1, &p)) return luaL_pushfail(L), lua_insert(L, -2), 2;
  int n;
  double* h = nslua_get_array(L, 2, "orifice_curve: gaps", &n);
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

void nslua_register_orifice(lua_State* L)
{
  lua_pushcfunction(L, l_orifice_curve), lua_setfield(L, -2, "orifice_curve");
}
