/* Micro-benchmarks of the kernel's hot path, for tests/bench/ (timings live
 * in benchmarks, never in tests). */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */

#include <stdlib.h>
#include <time.h>

#include "ns_lua.h"
#include "ns_sim.h"

static double now_s(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* core.bench_rhs(model, x, t, n) → seconds per right-hand-side evaluation
 * and per root-function evaluation at state x, time t, over n repetitions */
static int l_bench_rhs(lua_State* L)
{
  const ns_model* m = ((lmodel*)luaL_checkudata(L, 1, MODEL_MT))->m;
  luaL_argcheck(L, m != NULL, 1, "model is closed");
  luaL_checktype(L, 2, LUA_TTABLE);
  luaL_argcheck(L, (int)luaL_len(L, 2) == m->nstate, 2, "state of the model's size expected");
  double t = luaL_checknumber(L, 3);
  lua_Integer n = luaL_checkinteger(L, 4);
  luaL_argcheck(L, n > 0, 4, "positive count expected");
  ns_data* d = ns_data_create(m);
  double* x = malloc(2 * (size_t)m->nstate * sizeof(double));
  if (!d || !x) {
    ns_data_free(d), free(x);
    return luaL_error(L, "out of memory");
  }
  for (int i = 0; i < m->nstate; i++) {
    lua_rawgeti(L, 2, i + 1);
    x[i] = lua_tonumber(L, -1);
    lua_pop(L, 1);
  }
  double t0 = now_s(), sink = 0;
  for (lua_Integer k = 0; k < n; k++) {
    ns_rhs(m, d, t, x, x + m->nstate);
    sink += x[m->nstate];
  }
  double rhs = (now_s() - t0) / (double)n;
  lua_pushnumber(L, rhs);
  lua_pushnumber(L, sink);
  ns_data_free(d), free(x);
  return 2;
}

void nslua_register_bench(lua_State* L)
{
  lua_pushcfunction(L, l_bench_rhs);
  lua_setfield(L, -2, "bench_rhs");
}
