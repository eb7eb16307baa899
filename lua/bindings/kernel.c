/* Lua bindings of the kernel: the model userdata (built by description.c),
 * its equilibrium, runs and their samples (and a run's CSV writer). */
#define _POSIX_C_SOURCE 200809L /* dup, fdopen */

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ns_elements.h"
#include "ns_lua.h"
#include "ns_metrics.h"
#include "ns_sensitivity.h"
#include "ns_shortest.h"
#include "ns_sim.h"
#include "ns_vibration.h"

#define RUN_MT "nanostage.run"

static lmodel* checkmodel(lua_State* L, int i)
{
  lmodel* lm = luaL_checkudata(L, i, MODEL_MT);
  if (!lm->m) luaL_argerror(L, i, "model is closed");
  return lm;
}

static int l_model_gc(lua_State* L)
{
  lmodel* lm = luaL_checkudata(L, 1, MODEL_MT);
  ns_model_free(lm->m);
  lm->m = NULL;
  return 0;
}

static int l_model_tostring(lua_State* L)
{
  lmodel* lm = luaL_checkudata(L, 1, MODEL_MT);
  if (!lm->m) return lua_pushliteral(L, "nanostage.model (closed)"), 1;
  lua_pushfstring(L, "nanostage.model (%d bodies, %d elements, %d states)", lm->m->nbody, lm->m->nelement,
                  lm->m->nstate);
  return 1;
}

void nslua_push_array(lua_State* L, const double* x, int n)
{
  lua_createtable(L, n, 0);
  for (int i = 0; i < n; i++) {
    lua_pushnumber(L, x[i]);
    lua_rawseti(L, -2, i + 1);
  }
}

static void push_report(lua_State* L, const ns_model* m, int k, const ns_element_report* r)
{
  lua_createtable(L, 0, 6);
  lua_pushstring(L, m->element[k].name);
  lua_setfield(L, -2, "name");
  lua_pushstring(L, m->element[k].ops->kind);
  lua_setfield(L, -2, "kind");
  if (!isnan(r->gap_m)) lua_pushnumber(L, r->gap_m), lua_setfield(L, -2, "gap");
  if (!isnan(r->force_N)) lua_pushnumber(L, r->force_N), lua_setfield(L, -2, "force");
  if (!isnan(r->stiffness_Npm)) lua_pushnumber(L, r->stiffness_Npm), lua_setfield(L, -2, "stiffness");
  nslua_push_array(L, r->wrench_A, 6);
  lua_setfield(L, -2, "wrench");
}

/* pushes a failure's message, kind, code, what and time (nil when it does
 * not apply): the fields of the glue's error object (nanostage.errors) */
static int push_error(lua_State* L, int code, const ns_error* e)
{
  lua_pushstring(L, e->msg);
  lua_pushstring(L, ns_error_kind(code));
  lua_pushinteger(L, code);
  lua_pushstring(L, e->what);
  if (isnan(e->t_s)) lua_pushnil(L);
  else lua_pushnumber(L, e->t_s);
  return 5;
}

/* model:equilibrium() → report {x, residual, hold_x, hold_y, iterations,
 * elements = {{name, kind, gap, force, stiffness, wrench}...}, errors = {6}}
 * or nil, message, kind, code, what, t (the failure: push_error) */
static int l_equilibrium(lua_State* L)
{
  const ns_model* m = checkmodel(L, 1)->m;
  ns_data* d = ns_data_create(m);
  double* x = malloc((size_t)m->nstate * sizeof(double));
  if (!d || !x) {
    ns_data_free(d), free(x);
    return luaL_error(L, "out of memory in the equilibrium");
  }
  ns_eq_report rep;
  int rc = ns_equilibrium(m, d, x, &rep);
  if (rc) {
    lua_pushnil(L);
    int n = push_error(L, rc, &d->err);
    ns_data_free(d), free(x);
    return 1 + n;
  }
  lua_createtable(L, 0, 8);
  nslua_push_array(L, x, m->nstate);
  lua_setfield(L, -2, "x");
  lua_pushnumber(L, rep.residual_N), lua_setfield(L, -2, "residual");
  lua_pushnumber(L, rep.hold_N[0]), lua_setfield(L, -2, "hold_x");
  lua_pushnumber(L, rep.hold_N[1]), lua_setfield(L, -2, "hold_y");
  lua_pushinteger(L, rep.iterations), lua_setfield(L, -2, "iterations");
  lua_pushinteger(L, rep.fevals), lua_setfield(L, -2, "fevals");
  ns_data_set_rest(m, d, x); /* the balance with the floor at rest, as solved */
  lua_createtable(L, m->nelement, 0);
  for (int k = 0; k < m->nelement; k++) {
    ns_element_report r;
    ns_element_report_at(m, d, k, &r);
    push_report(L, m, k, &r);
    lua_rawseti(L, -2, k + 1);
  }
  lua_setfield(L, -2, "elements");
  double e[6];
  ns_motion_errors(m, d, e);
  nslua_push_array(L, e, 6);
  lua_setfield(L, -2, "errors");
  /* every signal's static-balance value by column name: motion errors, readings,
   * measured DOFs and measurement errors */
  lua_createtable(L, 0, 6 + m->nchannel + 6);
  for (int j = 0; j < 6; j++) lua_pushnumber(L, e[j]), lua_setfield(L, -2, nslua_error_names[j]);
  if (m->nchannel > 0) {
    double mv[6], em[6];
    double* ML = malloc((size_t)m->nchannel * sizeof(double));
    if (ML && ns_sensors_read(m, d, ML, mv, em) == NS_OK) {
      for (int g = 0; g < m->nchannel; g++) lua_pushnumber(L, ML[g]), lua_setfield(L, -2, ns_model_channel(m, g)->fm.name);
      for (int j = 0; m->solver.n && j < m->solver.disp.n_dof; j++) {
        const char* dn = nslua_dof_names[m->solver.disp.dof[j]];
        lua_pushfstring(L, "m_%s", dn);
        lua_pushnumber(L, mv[j]);
        lua_rawset(L, -3);
        lua_pushfstring(L, "e_m%s", dn);
        lua_pushnumber(L, em[j]);
        lua_rawset(L, -3);
      }
    }
    free(ML);
  }
  lua_setfield(L, -2, "values");
  ns_data_free(d), free(x);
  return 1;
}

/* the state argument at index i: nstate numbers */
static double* check_state(lua_State* L, int i, const ns_model* m)
{
  luaL_checktype(L, i, LUA_TTABLE);
  if ((int)luaL_len(L, i) != m->nstate)
    luaL_argerror(L, i, lua_pushfstring(L, "expected a state of %d numbers", m->nstate));
  double* x = malloc((size_t)m->nstate * sizeof(double));
  if (!x) luaL_error(L, "out of memory");
  for (int j = 0; j < m->nstate; j++) {
    lua_rawgeti(L, i, j + 1);
    x[j] = lua_tonumber(L, -1);
    lua_pop(L, 1);
    if (!isfinite(x[j])) {
      free(x);
      luaL_argerror(L, i, lua_pushfstring(L, "state item %d is not a finite number", j + 1));
    }
  }
  return x;
}

static volatile int* g_cancel; /* set by the host's SIGINT handler */

/* core.set_cancel_flag(): internal; the host passes its flag pointer */
void nslua_set_cancel(volatile int* flag) { g_cancel = flag; }

int nslua_cancelled(void) { return g_cancel && *g_cancel; }

static int (*g_take_interrupt)(lua_State* L); /* the host's pending interrupt */

void nslua_set_interrupt(int (*take)(lua_State* L)) { g_take_interrupt = take; }

const char* nslua_take_interrupt(lua_State* L)
{
  if (!g_take_interrupt || !g_take_interrupt(L)) lua_pushliteral(L, "interrupted");
  return lua_tostring(L, -1);
}

int nslua_raise_interrupt(lua_State* L)
{
  luaL_where(L, 1);
  nslua_take_interrupt(L);
  lua_concat(L, 2);
  return lua_error(L);
}

/* model:simulate(x0 [, params]) → run (its status tells success; run:ok() the
 * message); with params (sensitivity.c's nslua_sens_params) the run carries
 * the forward sensitivities of its error signals (run:sensitivity...) */
static int new_block(lua_State* L)
{
  lua_newuserdatauv(L, (size_t)lua_tointeger(L, 1), 0);
  return 1;
}

static int l_simulate(lua_State* L)
{
  const ns_model* m = checkmodel(L, 1)->m;
  luaL_checktype(L, 2, LUA_TTABLE);
  lua_settop(L, 3); /* the optional parameters at 3, the blocks above */
  /* the recording is bounded before the run starts, and its block is a Lua
   * userdata, counted against the memory cap (--max-memory) like any Lua value */
  long ns = ns_recording_samples(m);
  double T = ns_trajectory_duration(&m->traj), fs = m->settings.sample_rate_hz;
  /* (lua_error, not luaL_error: the message is the user's, with no position in the package) */
  if (ns > NS_REC_MAX_SAMPLES) {
    lua_pushfstring(L, "a run of %f s at %f Hz needs more than %d samples, the most a recording holds; "
                    "shorten the trajectory or lower solver.sample_rate", T, fs, (int)NS_REC_MAX_SAMPLES);
    return lua_error(L);
  }
  size_t bytes = ns_recording_bytes(m);
  lua_pushcfunction(L, new_block);
  lua_pushinteger(L, (lua_Integer)bytes);
  if (lua_pcall(L, 1, 1, 0) != LUA_OK) {
    lua_pushfstring(L, "the recording of %d samples (%f s at %f Hz) needs %d MiB, more than the memory cap "
                    "leaves (--max-memory, NANOSTAGE_MAX_MEMORY); shorten the trajectory or lower solver.sample_rate",
                    (int)ns, T, fs, (int)(bytes >> 20) + 1);
    return lua_error(L);
  }
  int block = lua_gettop(L);
  ns_sens_param* P = NULL;
  int np = lua_isnoneornil(L, 3) ? 0 : nslua_sens_params(L, 3, m, &P), sblock = 0;
  const int pblock = np ? lua_gettop(L) : 0;
  if (np > 0) { /* the sensitivities' block, also under the memory cap */
    lua_pushcfunction(L, new_block);
    lua_pushinteger(L, (lua_Integer)((size_t)(ns > 0 ? ns : 1) * (size_t)np * (size_t)ns_sens_nsignal(m) * sizeof(double)));
    if (lua_pcall(L, 1, 1, 0) != LUA_OK) {
      lua_pushfstring(L, "the sensitivities of %d samples need more memory than the cap leaves (--max-memory, "
                      "NANOSTAGE_MAX_MEMORY); fewer parameters or a lower solver.sample_rate", (int)ns);
      return lua_error(L);
    }
    sblock = lua_gettop(L);
  }
  double* x0 = check_state(L, 2, m);
  lrun* r = lua_newuserdatauv(L, sizeof *r, 3);
  memset(r, 0, sizeof *r);
  r->model_ref = LUA_NOREF;
  luaL_setmetatable(L, RUN_MT);
  lua_pushvalue(L, block);
  lua_setiuservalue(L, -2, 1); /* the run owns its recording's block */
  r->rec = ns_recording_place(m, lua_touserdata(L, block));
  r->P = P, r->np = np, r->nsig = ns_sens_nsignal(m);
  if (sblock) {
    lua_pushvalue(L, sblock);
    lua_setiuservalue(L, -2, 2); /* and the sensitivities' */
    r->de = lua_touserdata(L, sblock);
    lua_pushvalue(L, pblock);
    lua_setiuservalue(L, -2, 3); /* and its parameters' */
  }
  ns_data* d = ns_data_create(m);
  if (!d) {
    free(x0);
    return luaL_error(L, "out of memory creating a run");
  }
  lua_pushvalue(L, 1);
  r->model_ref = luaL_ref(L, LUA_REGISTRYINDEX);
  r->m = m;
  d->cancel = g_cancel;
  r->status = np ? ns_sens_simulate(checkmodel(L, 1)->m, d, x0, np, P, r->rec, &r->st, r->de)
                 : ns_simulate(m, d, x0, r->rec, &r->st);
  if (r->status) r->err = d->err;
  if (r->status == NS_ECANCEL) {
    nslua_take_interrupt(L); /* the run's message reports it: the count hook must not raise it again */
    lua_pop(L, 1);
  }
  ns_data_free(d), free(x0);
  return 1;
}

lrun* nslua_checkrun(lua_State* L, int i)
{
  lrun* r = luaL_checkudata(L, i, RUN_MT);
  if (!r->rec) luaL_argerror(L, i, "run is closed");
  /* the model is referenced, but its __gc can still be called by hand */
  lua_rawgeti(L, LUA_REGISTRYINDEX, r->model_ref);
  const lmodel* lm = lua_touserdata(L, -1);
  lua_pop(L, 1);
  if (!lm || !lm->m) luaL_argerror(L, i, "the run's model is closed");
  return r;
}

static int l_run_gc(lua_State* L)
{
  lrun* r = luaL_checkudata(L, 1, RUN_MT);
  r->P = NULL, r->np = 0, r->de = NULL; /* blocks of its user values */
  r->rec = NULL; /* its block is the run's user value, collected with it */
  if (r->model_ref != LUA_NOREF) luaL_unref(L, LUA_REGISTRYINDEX, r->model_ref);
  r->model_ref = LUA_NOREF;
  return 0;
}

/* run:ok() → true, or false, message, kind, code, what, t (push_error) */
static int l_run_ok(lua_State* L)
{
  lrun* r = nslua_checkrun(L, 1);
  lua_pushboolean(L, r->status == 0);
  if (r->status == 0) return 1;
  return 1 + push_error(L, r->status, &r->err);
}

int nslua_run_column(const lrun* r, const char* name, double* buf)
{
  const ns_recording* rec = r->rec;
  const int n = rec->n;
  if (strcmp(name, "t") == 0) {
    memcpy(buf, rec->t, (size_t)n * sizeof(double));
    return 1;
  }
  if (strcmp(name, "x") == 0 || strcmp(name, "y") == 0) {
    int a = name[0] == 'y';
    for (int i = 0; i < n; i++) buf[i] = rec->s[2 * i + a];
    return 1;
  }
  for (int j = 0; j < 6; j++)
    if (strcmp(name, nslua_error_names[j]) == 0) {
      for (int i = 0; i < n; i++) buf[i] = rec->e[6 * i + j];
      return 1;
    }
  for (int g = 0; g < rec->nchannel; g++)
    if (strcmp(name, ns_model_channel(r->m, g)->fm.name) == 0) {
      for (int i = 0; i < n; i++) buf[i] = rec->ML[(size_t)rec->nchannel * i + g];
      return 1;
    }
  for (int j = 0; j < rec->nmeas; j++) {
    const char* dn = nslua_dof_names[r->m->solver.disp.dof[j]];
    const double* src = NULL;
    if (strncmp(name, "m_", 2) == 0 && strcmp(name + 2, dn) == 0) src = rec->meas;
    if (strncmp(name, "e_m", 3) == 0 && strcmp(name + 3, dn) == 0) src = rec->em;
    if (src) {
      for (int i = 0; i < n; i++) buf[i] = src[(size_t)rec->nmeas * i + j];
      return 1;
    }
  }
  for (int j = 0; j < rec->nact; j++)
    if (strncmp(name, "F_", 2) == 0 && strcmp(name + 2, r->m->element[rec->act_element[j]].name) == 0) {
      for (int i = 0; i < n; i++) buf[i] = rec->act[(size_t)rec->nact * i + j];
      return 1;
    }
  for (int a = 0; rec->nservo && a < 3; a++) {
    if (!r->m->servo.axis[a].on) continue;
    const double* src = NULL;
    if (strncmp(name, "u_", 2) == 0 && strcmp(name + 2, nslua_servo_axes[a]) == 0) src = rec->u;
    if (strncmp(name, "te_", 3) == 0 && strcmp(name + 3, nslua_servo_axes[a]) == 0) src = rec->te;
    if (src) {
      for (int i = 0; i < n; i++) buf[i] = src[(size_t)rec->nservo * i + (size_t)a];
      return 1;
    }
  }
  return 0;
}

/* run:columns() → the names of every column, in CSV order */
static int l_run_columns(lua_State* L)
{
  lrun* r = nslua_checkrun(L, 1);
  lua_newtable(L);
  int k = 0;
  const char* fixed[] = {"t", "phase", "x", "y"};
  for (int i = 0; i < 4; i++) lua_pushstring(L, fixed[i]), lua_rawseti(L, -2, ++k);
  for (int i = 0; i < 6; i++) lua_pushstring(L, nslua_error_names[i]), lua_rawseti(L, -2, ++k);
  for (int g = 0; g < r->rec->nchannel; g++) lua_pushstring(L, ns_model_channel(r->m, g)->fm.name), lua_rawseti(L, -2, ++k);
  for (int j = 0; j < r->rec->nmeas; j++)
    lua_pushfstring(L, "m_%s", nslua_dof_names[r->m->solver.disp.dof[j]]), lua_rawseti(L, -2, ++k);
  for (int j = 0; j < r->rec->nmeas; j++)
    lua_pushfstring(L, "e_m%s", nslua_dof_names[r->m->solver.disp.dof[j]]), lua_rawseti(L, -2, ++k);
  for (int j = 0; j < r->rec->nact; j++)
    lua_pushfstring(L, "F_%s", r->m->element[r->rec->act_element[j]].name), lua_rawseti(L, -2, ++k);
  /* with a servo: its commands u_*, then its errors te_* (reference − measured) */
  for (int pass = 0; r->rec->nservo && pass < 2; pass++)
    for (int a = 0; a < 3; a++)
      if (r->m->servo.axis[a].on)
        lua_pushfstring(L, "%s%s", pass ? "te_" : "u_", nslua_servo_axes[a]), lua_rawseti(L, -2, ++k);
  return 1;
}

/* run:column(name) → array of samples ("phase" gives phase names) */
static int l_run_column(lua_State* L)
{
  lrun* r = nslua_checkrun(L, 1);
  const char* name = luaL_checkstring(L, 2);
  const int n = r->rec->n;
  if (strcmp(name, "phase") == 0) {
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) lua_pushstring(L, ns_phase_name((ns_phase)r->rec->phase[i])), lua_rawseti(L, -2, i + 1);
    return 1;
  }
  double* buf = malloc(((size_t)n + 1) * sizeof(double));
  if (!buf) return luaL_error(L, "out of memory");
  if (!nslua_run_column(r, name, buf)) {
    free(buf);
    return luaL_argerror(L, 2, lua_pushfstring(L, "no column named '%s'", NSLUA_EXCERPT_OF(name)));
  }
  lua_createtable(L, n, 0);
  for (int i = 0; i < n; i++) lua_pushnumber(L, buf[i]), lua_rawseti(L, -2, i + 1);
  free(buf);
  return 1;
}

static void push_stats(lua_State* L, const ns_stats* s)
{
  lua_createtable(L, 0, 8);
  lua_pushinteger(L, s->n), lua_setfield(L, -2, "n");
  const char* k[] = {"min", "max", "maxabs", "p2p", "mean", "std", "rms"};
  const double v[] = {s->min, s->max, s->maxabs, s->p2p, s->mean, s->std, s->rms};
  for (int i = 0; i < 7; i++)
    if (!isnan(v[i])) lua_pushnumber(L, v[i]), lua_setfield(L, -2, k[i]);
}

/* run:metrics([names]) → {signal = {Sca = stats, Scw = ..., ...}} for the
 * motion errors (or the named columns) */
static int l_run_metrics(lua_State* L)
{
  lrun* r = nslua_checkrun(L, 1);
  const int n = r->rec->n;
  double* buf = malloc(((size_t)n + 1) * sizeof(double));
  if (!buf) return luaL_error(L, "out of memory");
  lua_newtable(L);
  int nn = lua_istable(L, 2) ? (int)luaL_len(L, 2) : 6;
  for (int j = 0; j < nn; j++) {
    const char* name = j < 6 ? nslua_error_names[j] : NULL;
    if (lua_istable(L, 2)) {
      lua_rawgeti(L, 2, j + 1);
      name = lua_tostring(L, -1);
      lua_pop(L, 1);
    }
    if (!name || !nslua_run_column(r, name, buf)) {
      free(buf);
      return luaL_argerror(L, 2, lua_pushfstring(L, "no column named '%s'", name ? NSLUA_EXCERPT_OF(name) : "?"));
    }
    ns_stats tab[NS_GROUP_COUNT];
    ns_metrics_table(buf, r->rec->phase, n, tab);
    lua_createtable(L, 0, NS_GROUP_COUNT);
    for (int g = 0; g < NS_GROUP_COUNT; g++) {
      push_stats(L, &tab[g]);
      lua_setfield(L, -2, ns_group_name((ns_group)g));
    }
    lua_setfield(L, -2, name);
  }
  free(buf);
  return 1;
}

/* run:stats() → solver statistics */
static int l_run_stats(lua_State* L)
{
  lrun* r = nslua_checkrun(L, 1);
  const ns_run_stats* s = &r->st;
  lua_createtable(L, 0, 12);
  lua_pushinteger(L, s->steps), lua_setfield(L, -2, "steps");
  lua_pushinteger(L, s->rhs_evals), lua_setfield(L, -2, "rhs_evals");
  lua_pushinteger(L, s->jac_evals), lua_setfield(L, -2, "jac_evals");
  lua_pushinteger(L, s->jac_rhs_evals), lua_setfield(L, -2, "jac_rhs_evals");
  lua_pushinteger(L, s->lin_setups), lua_setfield(L, -2, "lin_setups");
  lua_pushinteger(L, s->nonlin_iters), lua_setfield(L, -2, "nonlin_iters");
  lua_pushinteger(L, s->err_test_fails), lua_setfield(L, -2, "err_test_fails");
  lua_pushinteger(L, s->conv_fails), lua_setfield(L, -2, "conv_fails");
  lua_pushinteger(L, s->root_evals), lua_setfield(L, -2, "root_evals");
  lua_pushnumber(L, s->wall_s), lua_setfield(L, -2, "wall_s");
  if (r->np) lua_pushinteger(L, s->sens_rhs_evals), lua_setfield(L, -2, "sens_rhs_evals");
  lua_pushinteger(L, r->rec->n), lua_setfield(L, -2, "samples");
  lua_pushstring(L, nslua_integrators[r->m->settings.integrator]), lua_setfield(L, -2, "integrator");
  return 1;
}

/* run:state(i) → the full state at sample i (1-based) */
static int l_run_state(lua_State* L)
{
  lrun* r = nslua_checkrun(L, 1);
  lua_Integer i = luaL_checkinteger(L, 2);
  luaL_argcheck(L, i >= 1 && i <= r->rec->n, 2, "sample index out of range");
  nslua_push_array(L, r->rec->state + (size_t)r->m->nstate * (size_t)(i - 1), r->m->nstate);
  return 1;
}

/* core.format_number(x) → the string the result files write for x: its
 * shortest round-trip form (ns_shortest) */
static int l_format_number(lua_State* L)
{
  char buf[NS_SHORTEST_MAX];
  lua_pushlstring(L, buf, (size_t)ns_shortest(luaL_checknumber(L, 1), buf));
  return 1;
}

/* run:write_csv(temp, header) → true or nil, message. Writes the CSV (the
 * header names with units, one per column) into temp, an open temporary of
 * core.fs_temp (the caller commits or discards it). A Ctrl-C or the time
 * limit stops the write within a row. */
static int l_run_write_csv(lua_State* L)
{
  lrun* r = nslua_checkrun(L, 1);
  const char* path;
  int fd = nslua_temp_fd(L, 2, &path);
  luaL_checktype(L, 3, LUA_TTABLE);
  lua_pushcfunction(L, l_run_columns);
  lua_pushvalue(L, 1);
  lua_call(L, 1, 1);
  int ncol = (int)luaL_len(L, -1), cols = lua_gettop(L);
  const int n = r->rec->n;
  double* data = malloc((size_t)ncol * ((size_t)n + 1) * sizeof(double));
  char* is_phase = malloc((size_t)ncol + 1);
  if (!data || !is_phase) {
    free(data), free(is_phase);
    return luaL_error(L, "out of memory");
  }
  for (int c = 0; c < ncol; c++) {
    lua_rawgeti(L, cols, c + 1);
    const char* name = lua_tostring(L, -1);
    is_phase[c] = strcmp(name, "phase") == 0;
    if (!is_phase[c]) nslua_run_column(r, name, data + (size_t)c * (size_t)n);
    lua_pop(L, 1);
  }
  int dfd = dup(fd);
  FILE* f = dfd >= 0 ? fdopen(dfd, "w") : NULL;
  if (!f && dfd >= 0) close(dfd);
  int ok = f != NULL, e = errno;
  for (int c = 0; ok && c < ncol; c++) {
    lua_rawgeti(L, 3, c + 1);
    ok = fprintf(f, "%s%s", c ? "," : "", lua_isstring(L, -1) ? lua_tostring(L, -1) : "?") >= 0;
    lua_pop(L, 1);
  }
  if (ok) ok = fputc('\n', f) != EOF;
  int cancelled = 0;
  /* a row at a time: the time to the ns, every other number in its shortest
   * round-trip form (ns_shortest: reads back as the same double) */
  size_t cap = (size_t)ncol * (NS_SHORTEST_MAX + 1) + 64, len;
  char* row = ok ? malloc(cap) : NULL;
  if (ok && !row) ok = 0, e = ENOMEM;
  for (int i = 0; ok && i < n; i++) {
    if ((cancelled = nslua_cancelled())) break;
    len = 0;
    for (int c = 0; c < ncol; c++) {
      double v = data[(size_t)c * (size_t)n + (size_t)i];
      if (c) row[len++] = ',';
      if (is_phase[c]) {
        const char* ph = ns_phase_name((ns_phase)r->rec->phase[i]);
        size_t pl = strlen(ph);
        if (pl > NS_SHORTEST_MAX) pl = NS_SHORTEST_MAX; /* phase names are short words */
        memcpy(row + len, ph, pl);
        len += pl;
      } else if (c == 0) {
        int w = snprintf(row + len, 64, "%.9f", v); /* the row's 64 spare bytes */
        len += w > 0 && w < 64 ? (size_t)w : 0;
      } else {
        len += (size_t)ns_shortest(v, row + len);
      }
    }
    row[len++] = '\n';
    ok = fwrite(row, 1, len, f) == len;
  }
  free(row);
  if (!ok) e = errno;
  if (f && fclose(f) != 0 && ok) ok = 0, e = errno;
  free(data), free(is_phase);
  if (cancelled) {
    const char* why = nslua_take_interrupt(L);
    lua_pushnil(L);
    lua_pushfstring(L, "writing '%s': %s", path, why);
    return 2;
  }
  if (!ok) {
    lua_pushnil(L);
    lua_pushfstring(L, "cannot write '%s': %s", NSLUA_EXCERPT_OF(path), strerror(e));
    return 2;
  }
  lua_pushboolean(L, 1);
  return 1;
}

/* core.phase_names() → the trajectory phase names */
static int l_phase_names(lua_State* L)
{
  lua_createtable(L, NS_PHASE_COUNT, 0);
  for (int p = 0; p < NS_PHASE_COUNT; p++) lua_pushstring(L, ns_phase_name((ns_phase)p)), lua_rawseti(L, -2, p + 1);
  return 1;
}

/* model:trajectory(t) → x, y, vx, vy, ax, ay, phase */
static int l_model_trajectory(lua_State* L)
{
  const ns_model* m = checkmodel(L, 1)->m;
  double t = luaL_checknumber(L, 2), s[2], v[2], a[2];
  ns_trajectory_eval(&m->traj, t, s, v, a);
  lua_pushnumber(L, s[0]), lua_pushnumber(L, s[1]), lua_pushnumber(L, v[0]), lua_pushnumber(L, v[1]);
  lua_pushnumber(L, a[0]), lua_pushnumber(L, a[1]);
  lua_pushstring(L, ns_phase_name(ns_trajectory_phase(&m->traj, t)));
  return 7;
}

/* model:servo() → nil (open loop) or {mode, measured, rate, state0, axes =
 * {x = {kp, ki, kd, tau, plant, bandwidth, phase_margin, integrator_ratio,
 * bound}, ...}} with the gains as compiled (designed from the bandwidth) */
static int l_model_servo(lua_State* L)
{
  const ns_model* m = checkmodel(L, 1)->m;
  const ns_servo* sv = &m->servo;
  if (sv->mode == NS_SERVO_NONE) return lua_pushnil(L), 1;
  lua_createtable(L, 0, 5);
  lua_pushstring(L, sv->mode == NS_SERVO_SAMPLED ? "sampled" : "continuous"), lua_setfield(L, -2, "mode");
  lua_pushstring(L, sv->source == NS_SERVO_MEAS_TRUE ? "true_pose" : "interferometers"), lua_setfield(L, -2, "measured");
  if (sv->mode == NS_SERVO_SAMPLED) lua_pushnumber(L, sv->rate_hz), lua_setfield(L, -2, "rate");
  lua_pushinteger(L, sv->state0), lua_setfield(L, -2, "state0");
  lua_newtable(L);
  for (int a = 0; a < 3; a++) {
    const ns_servo_axis* x = &sv->axis[a];
    if (!x->on) continue;
    lua_createtable(L, 0, 9);
    const char* k[] = {"kp", "ki", "kd", "tau", "plant", "bound"};
    const double v[] = {x->kp, x->ki, x->kd, x->tau_s, x->plant, x->bound};
    for (int i = 0; i < 6; i++) lua_pushnumber(L, v[i]), lua_setfield(L, -2, k[i]);
    lua_createtable(L, x->nnotch, 0);
    for (int i = 0; i < x->nnotch; i++) {
      lua_createtable(L, 0, 3);
      lua_pushnumber(L, x->notch[i].f_hz), lua_setfield(L, -2, "frequency");
      lua_pushnumber(L, x->notch[i].zeta_z), lua_setfield(L, -2, "zeta_z");
      lua_pushnumber(L, x->notch[i].zeta_p), lua_setfield(L, -2, "zeta_p");
      lua_rawseti(L, -2, i + 1);
    }
    lua_setfield(L, -2, "notches");
    if (x->bandwidth_hz > 0) {
      lua_pushnumber(L, x->bandwidth_hz), lua_setfield(L, -2, "bandwidth");
      lua_pushnumber(L, x->phase_margin_rad), lua_setfield(L, -2, "phase_margin");
      lua_pushnumber(L, x->integrator_ratio), lua_setfield(L, -2, "integrator_ratio");
    }
    lua_setfield(L, -2, nslua_servo_axes[a]);
  }
  lua_setfield(L, -2, "axes");
  return 1;
}

/* model:info() → {nstate, duration, breakpoints, bodies = {names}} */
static int l_model_info(lua_State* L)
{
  const ns_model* m = checkmodel(L, 1)->m;
  lua_createtable(L, 0, 4);
  lua_pushinteger(L, m->nstate), lua_setfield(L, -2, "nstate");
  lua_pushnumber(L, ns_trajectory_duration(&m->traj)), lua_setfield(L, -2, "duration");
  const double* bp;
  int nbp = ns_trajectory_breakpoints(&m->traj, &bp);
  nslua_push_array(L, bp, nbp);
  lua_setfield(L, -2, "breakpoints");
  lua_createtable(L, m->nbody, 0);
  for (int i = 0; i < m->nbody; i++) lua_pushstring(L, m->body[i].name), lua_rawseti(L, -2, i + 1);
  lua_setfield(L, -2, "bodies");
  return 1;
}

/* model:channels() → {{name, interferometer, index, body, mirror_body, direction,
 * hit, L0}...}: every interferometer channel in column order; direction (unit)
 * and hit (m, relative to the operating point) are the nominal layout in the
 * metrology frame, L0 (m) the nominal path length */
static int l_model_channels(lua_State* L)
{
  const ns_model* m = checkmodel(L, 1)->m;
  lua_createtable(L, m->nchannel, 0);
  for (int g = 0; g < m->nchannel; g++) {
    const ns_channel_ref* c = &m->channel[g];
    const ns_ifm* ifm = &m->ifm[c->ifm];
    lua_createtable(L, 0, 8);
    lua_pushstring(L, ifm->ch[c->k].fm.name), lua_setfield(L, -2, "name");
    lua_pushstring(L, ifm->name), lua_setfield(L, -2, "interferometer");
    lua_pushinteger(L, g + 1), lua_setfield(L, -2, "index");
    lua_pushstring(L, ns_model_body_name(m, ifm->body)), lua_setfield(L, -2, "body");
    lua_pushstring(L, ns_model_body_name(m, ifm->mirror.body)), lua_setfield(L, -2, "mirror_body");
    nslua_push_array(L, c->d, 3), lua_setfield(L, -2, "direction");
    nslua_push_array(L, c->p, 3), lua_setfield(L, -2, "hit");
    lua_pushnumber(L, ifm->ch[c->k].L0), lua_setfield(L, -2, "L0");
    lua_rawseti(L, -2, g + 1);
  }
  return 1;
}

/* model:solver_matrix() → S as rows (one per measured DOF, one column per solver
 * channel; m/m and rad/m), with fields dofs, channels and cond; nil without a solver */
static int l_model_solver_matrix(lua_State* L)
{
  const ns_model* m = checkmodel(L, 1)->m;
  const ns_solver* sv = &m->solver;
  if (sv->n == 0) return lua_pushnil(L), 1;
  const ns_disp* s = &sv->disp;
  lua_createtable(L, s->n_dof, 3);
  for (int j = 0; j < s->n_dof; j++) {
    lua_createtable(L, s->n_channel, 0);
    for (int k = 0; k < s->n_channel; k++) lua_pushnumber(L, ns_disp_S(s, j, k)), lua_rawseti(L, -2, k + 1);
    lua_rawseti(L, -2, j + 1);
  }
  lua_createtable(L, s->n_dof, 0);
  for (int j = 0; j < s->n_dof; j++) lua_pushstring(L, nslua_dof_names[s->dof[j]]), lua_rawseti(L, -2, j + 1);
  lua_setfield(L, -2, "dofs");
  lua_createtable(L, s->n_channel, 0);
  for (int k = 0; k < s->n_channel; k++)
    lua_pushstring(L, ns_model_channel(m, sv->channel[k])->fm.name), lua_rawseti(L, -2, k + 1);
  lua_setfield(L, -2, "channels");
  lua_pushnumber(L, s->cond), lua_setfield(L, -2, "cond");
  return 1;
}

/* model:generators() → the realised generators (docs/MODEL.md §9): for every
 * surface with a spectral map its cosine components {amp, ku, kv, phase} (SI),
 * and the ground vibration's frequencies, amplitudes, phases per direction */
static int l_model_generators(lua_State* L)
{
  const ns_model* m = checkmodel(L, 1)->m;
  static const char* const kinds[] = {"none", "waviness", "random", "grid", "polynomial"};
  lua_createtable(L, 0, 2);
  lua_newtable(L);
  for (int i = 0; i < m->nsurface; i++) {
    const ns_map* mp = &m->surface[i].map;
    if (mp->kind == NS_MAP_NONE) continue;
    lua_createtable(L, 0, 3);
    lua_pushstring(L, kinds[mp->kind]), lua_setfield(L, -2, "kind");
    if (mp->kind == NS_MAP_WAVINESS || mp->kind == NS_MAP_RANDOM) {
      lua_createtable(L, mp->n, 0);
      for (int k = 0; k < mp->n; k++) {
        const ns_map_component* c = &mp->c[k];
        double v[4] = {c->amp_m, c->ku_radpm, c->kv_radpm, c->phase_rad};
        nslua_push_array(L, v, 4);
        lua_rawseti(L, -2, k + 1);
      }
      lua_setfield(L, -2, "components");
    } else if (mp->kind == NS_MAP_POLYNOMIAL) {
      nslua_push_array(L, mp->poly, 6);
      lua_setfield(L, -2, "poly");
    }
    lua_setfield(L, -2, m->surface[i].name);
  }
  lua_setfield(L, -2, "surfaces");
  if (m->vibration) {
    static const char* const dirs[] = {"x", "y", "z", "rx", "ry", "rz"};
    const ns_vibration* v = m->vibration;
    lua_createtable(L, 0, 6);
    for (int j = 0; j < NS_VIB_DIRS; j++) {
      if (v->n[j] == 0) continue;
      lua_createtable(L, 0, 3);
      nslua_push_array(L, v->f_hz[j], v->n[j]), lua_setfield(L, -2, "f_hz");
      nslua_push_array(L, v->A[j], v->n[j]), lua_setfield(L, -2, "amplitude");
      nslua_push_array(L, v->phi_rad[j], v->n[j]), lua_setfield(L, -2, "phase");
      lua_setfield(L, -2, dirs[j]);
    }
    lua_setfield(L, -2, "ground");
  }
  return 1;
}

/* model:description() → the table the model was built from */
static int l_model_description(lua_State* L)
{
  checkmodel(L, 1);
  lua_getiuservalue(L, 1, 1);
  return 1;
}

void nslua_register_kernel(lua_State* L)
{
  static const luaL_Reg model_methods[] = {{"equilibrium", l_equilibrium},
                                           {"simulate", l_simulate},
                                           {"trajectory", l_model_trajectory},
                                           {"info", l_model_info},
                                           {"servo", l_model_servo},
                                           {"description", l_model_description},
                                           {"generators", l_model_generators},
                                           {"channels", l_model_channels},
                                           {"solver_matrix", l_model_solver_matrix},
                                           {NULL, NULL}};
  static const luaL_Reg run_methods[] = {{"ok", l_run_ok},           {"columns", l_run_columns},
                                         {"column", l_run_column},   {"metrics", l_run_metrics},
                                         {"stats", l_run_stats},     {"state", l_run_state},
                                         {"write_csv", l_run_write_csv}, {NULL, NULL}};
  luaL_newmetatable(L, MODEL_MT);
  luaL_newlib(L, model_methods);
  lua_setfield(L, -2, "__index");
  lua_pushcfunction(L, l_model_gc), lua_setfield(L, -2, "__gc");
  lua_pushcfunction(L, l_model_tostring), lua_setfield(L, -2, "__tostring");
  lua_pop(L, 1);
  luaL_newmetatable(L, RUN_MT);
  luaL_newlib(L, run_methods);
  nslua_sens_methods(L);
  lua_setfield(L, -2, "__index");
  lua_pushcfunction(L, l_run_gc), lua_setfield(L, -2, "__gc");
  lua_pop(L, 1);
  lua_pushcfunction(L, l_phase_names), lua_setfield(L, -2, "phase_names");
  lua_pushcfunction(L, l_format_number), lua_setfield(L, -2, "format_number");
}
