/* Lua bindings of the forward sensitivities (kernel/src/sensitivity.c): the
 * parameter table model:simulate takes, and a run's sensitivity methods. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ns_lua.h"
#include "ns_metrics.h"
#include "ns_sensitivity.h"
#include "ns_sim.h"

/* raises "sensitivity parameter '<name>': <message>" */
static int sens_error(lua_State* L, ns_sens_param* P, const char* name, const char* msg)
{
  (void)P; /* a Lua block: collected */
  lua_pushfstring(L, "sensitivity parameter '%s': %s", name, msg);
  return lua_error(L);
}

int nslua_sens_params(lua_State* L, int idx, const ns_model* m, ns_sens_param** out)
{
  luaL_checktype(L, idx, LUA_TTABLE);
  int np = (int)luaL_len(L, idx);
  if (np < 1 || np > NS_SENS_PARAMS_MAX)
    return luaL_argerror(L, idx, lua_pushfstring(L, "expected 1 to %d parameters, got %d", NS_SENS_PARAMS_MAX, np));
  ns_sens_param* P = lua_newuserdatauv(L, (size_t)np * sizeof *P, 0); /* left on the stack */
  memset(P, 0, (size_t)np * sizeof *P);
  const int top = lua_gettop(L);
  for (int k = 0; k < np; k++) {
    lua_rawgeti(L, idx, k + 1);
    if (!lua_istable(L, -1)) return sens_error(L, P, "?", "expected a table {name, pbar, targets}");
    lua_getfield(L, -1, "name");
    const char* name = lua_tostring(L, -1);
    snprintf(P[k].name, sizeof P[k].name, "%s", name ? name : "?");
    lua_pop(L, 1);
    lua_getfield(L, -1, "pbar");
    P[k].pbar = lua_tonumber(L, -1);
    lua_pop(L, 1);
    if (!(P[k].pbar > 0) || !isfinite(P[k].pbar))
      return sens_error(L, P, P[k].name, "pbar must be a finite number > 0");
    lua_getfield(L, -1, "targets");
    int nt = lua_istable(L, -1) ? (int)luaL_len(L, -1) : 0;
    if (nt < 1 || nt > NS_SENS_TARGETS_MAX)
      return sens_error(L, P, P[k].name,
                        lua_pushfstring(L, "expected 1 to %d targets, got %d", NS_SENS_TARGETS_MAX, nt));
    for (int j = 0; j < nt; j++) {
      lua_rawgeti(L, -1, j + 1);
      lua_getfield(L, -1, "kind");
      lua_getfield(L, -2, "object");
      lua_getfield(L, -3, "comp");
      lua_getfield(L, -4, "weight");
      const char *kind = lua_tostring(L, -4), *obj = lua_tostring(L, -3);
      int comp = (int)lua_tointeger(L, -2);
      double w = lua_tonumber(L, -1);
      ns_error err;
      if (!kind || !obj) return sens_error(L, P, P[k].name, "a target needs a kind and an object (strings)");
      if (ns_sens_target_resolve(m, kind, obj, comp, w, &P[k].target[j], &err))
        return sens_error(L, P, P[k].name, err.msg);
      lua_pop(L, 5);
    }
    P[k].ntarget = nt;
    lua_settop(L, top);
  }
  *out = P;
  return np;
}

static lrun* check_sens(lua_State* L, int i)
{
  lrun* r = nslua_checkrun(L, i);
  if (!r->np) luaL_argerror(L, i, "the run has no sensitivities (model:simulate(x0, params))");
  return r;
}

/* the signal index j of name (e_x … e_thz, e_m<dof>), or −1 */
static int signal_index(const lrun* r, const char* name)
{
  for (int j = 0; j < 6; j++)
    if (strcmp(name, nslua_error_names[j]) == 0) return j;
  for (int j = 0; j < r->nsig - 6; j++)
    if (strncmp(name, "e_m", 3) == 0 && strcmp(name + 3, nslua_dof_names[r->m->solver.disp.dof[j]]) == 0) return 6 + j;
  return -1;
}

static int param_index(lua_State* L, const lrun* r, int arg)
{
  const char* name = luaL_checkstring(L, arg);
  for (int k = 0; k < r->np; k++)
    if (strcmp(name, r->P[k].name) == 0) return k;
  return luaL_argerror(L, arg, lua_pushfstring(L, "no sensitivity parameter '%s'", NSLUA_EXCERPT_OF(name)));
}

/* run:sensitivity_signals() → the names of the signals with sensitivities */
static int l_signals(lua_State* L)
{
  lrun* r = check_sens(L, 1);
  lua_createtable(L, r->nsig, 0);
  for (int j = 0; j < r->nsig; j++) {
    if (j < 6) lua_pushstring(L, nslua_error_names[j]);
    else lua_pushfstring(L, "e_m%s", nslua_dof_names[r->m->solver.disp.dof[j - 6]]);
    lua_rawseti(L, -2, j + 1);
  }
  return 1;
}

/* run:sensitivity(param, signal) → {∂signal/∂param at each sample} (SI per SI) */
static int l_sensitivity(lua_State* L)
{
  lrun* r = check_sens(L, 1);
  int k = param_index(L, r, 2);
  const char* name = luaL_checkstring(L, 3);
  int j = signal_index(r, name);
  if (j < 0)
    return luaL_argerror(L, 3, lua_pushfstring(L, "no error signal '%s' with sensitivities", NSLUA_EXCERPT_OF(name)));
  const int n = r->rec->n;
  lua_createtable(L, n, 0);
  for (int i = 0; i < n; i++) {
    lua_pushnumber(L, r->de[((size_t)i * r->np + k) * r->nsig + j]);
    lua_rawseti(L, -2, i + 1);
  }
  return 1;
}

/* run:sensitivity_metrics() → {param = {signal = {group = {mean, std, rms}}}}:
 * the derivatives of the smooth metrics (ns_stats_group_derivative); a
 * derivative that is undefined (an empty group, std or rms 0) is absent */
static int l_metrics(lua_State* L)
{
  lrun* r = check_sens(L, 1);
  const int n = r->rec->n;
  double* x = malloc(((size_t)n + 1) * sizeof(double));
  double* dx = malloc(((size_t)n + 1) * sizeof(double));
  if (!x || !dx) {
    free(x), free(dx);
    return luaL_error(L, "out of memory");
  }
  lua_getfield(L, 1, "sensitivity_signals");
  lua_pushvalue(L, 1);
  lua_call(L, 1, 1);
  int names = lua_gettop(L);
  lua_createtable(L, 0, r->np);
  for (int k = 0; k < r->np; k++) {
    lua_createtable(L, 0, r->nsig);
    for (int j = 0; j < r->nsig; j++) {
      lua_rawgeti(L, names, j + 1);
      const char* name = lua_tostring(L, -1);
      nslua_run_column(r, name, x);
      for (int i = 0; i < n; i++) dx[i] = r->de[((size_t)i * r->np + k) * r->nsig + j];
      lua_createtable(L, 0, NS_GROUP_COUNT);
      for (int g = 0; g < NS_GROUP_COUNT; g++) {
        double v[3];
        ns_stats_group_derivative(x, dx, r->rec->phase, n, (ns_group)g, &v[0], &v[1], &v[2]);
        lua_createtable(L, 0, 3);
        const char* key[] = {"mean", "std", "rms"};
        for (int q = 0; q < 3; q++)
          if (!isnan(v[q])) lua_pushnumber(L, v[q]), lua_setfield(L, -2, key[q]);
        lua_setfield(L, -2, ns_group_name((ns_group)g));
      }
      lua_setfield(L, -3, name);
      lua_pop(L, 1);
    }
    lua_setfield(L, -2, r->P[k].name);
  }
  free(x), free(dx);
  return 1;
}

void nslua_sens_methods(lua_State* L)
{
  lua_pushcfunction(L, l_signals), lua_setfield(L, -2, "sensitivity_signals");
  lua_pushcfunction(L, l_sensitivity), lua_setfield(L, -2, "sensitivity");
  lua_pushcfunction(L, l_metrics), lua_setfield(L, -2, "sensitivity_metrics");
}
