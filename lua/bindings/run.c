/* Lua bindings of the kernel's runs: model:simulate (the recording under
 * the memory cap, the host's Ctrl-C), the run userdata and its samples,
 * metrics and statistics, and a run's CSV writer; the host's cancel flag and
 * pending interrupt, which every long C loop of the glue checks. */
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

#define RUN_MT "nanostage.run"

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

/* model:simulate(x0 [, params [, options]]) → run (its status tells success;
 * run:ok() the message); with params (sensitivity.c's nslua_sens_params) the
 * run carries the forward sensitivities of its error signals
 * (run:sensitivity...); params.error_control = true puts them in the error
 * test (ns_settings); options.state = true records the full state at every
 * sample (run:state), otherwise only the signals */
static int new_block(lua_State* L)
{
  lua_newuserdatauv(L, (size_t)lua_tointeger(L, 1), 0);
  return 1;
}

static int l_simulate(lua_State* L)
{
  const ns_model* m = nslua_checkmodel(L, 1)->m;
  luaL_checktype(L, 2, LUA_TTABLE);
  lua_settop(L, 4); /* the optional parameters at 3, the options at 4, the blocks above */
  int what = NS_REC_SIGNALS;
  if (!lua_isnil(L, 4)) {
    luaL_checktype(L, 4, LUA_TTABLE);
    lua_getfield(L, 4, "state");
    if (!lua_isnil(L, -1) && !lua_isboolean(L, -1)) luaL_argerror(L, 4, "options.state must be a boolean");
    if (lua_toboolean(L, -1)) what |= NS_REC_STATE;
    lua_pop(L, 1);
  }
  /* the recording is bounded before the run starts, and its block is a Lua
   * userdata, counted against the memory cap (--max-memory) like any Lua value */
  long ns = ns_recording_samples(m);
  double T = ns_trajectory_duration(&m->traj), fs = m->settings.sample_rate_hz;
  /* (lua_error, not luaL_error: the message is the user's, with no position in the package) */
  if (ns > NS_REC_MAX_SAMPLES) {
    lua_pushfstring(L,
                    "a run of %f s at %f Hz needs more than %d samples, the most a recording holds; "
                    "shorten the trajectory or lower solver.sample_rate",
                    T, fs, (int)NS_REC_MAX_SAMPLES);
    return lua_error(L);
  }
  size_t bytes = ns_recording_bytes_with(m, what);
  lua_pushcfunction(L, new_block);
  lua_pushinteger(L, (lua_Integer)bytes);
  if (lua_pcall(L, 1, 1, 0) != LUA_OK) {
    lua_pushfstring(L,
                    "the recording of %d samples (%f s at %f Hz) needs %d MiB, more than the memory cap "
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
    lua_pushinteger(
        L, (lua_Integer)((size_t)(ns > 0 ? ns : 1) * (size_t)np * (size_t)ns_sens_nsignal(m) * sizeof(double)));
    if (lua_pcall(L, 1, 1, 0) != LUA_OK) {
      lua_pushfstring(L,
                      "the sensitivities of %d samples need more memory than the cap leaves (--max-memory, "
                      "NANOSTAGE_MAX_MEMORY); fewer parameters or a lower solver.sample_rate",
                      (int)ns);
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
  r->rec = ns_recording_place_with(m, lua_touserdata(L, block), what);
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
  if (np) {
    /* params.error_control: the sensitivities in the error test for this run */
    ns_model* mm = nslua_checkmodel(L, 1)->m;
    const int held = mm->settings.sens_error_control;
    lua_getfield(L, 3, "error_control");
    mm->settings.sens_error_control = lua_toboolean(L, -1);
    lua_pop(L, 1);
    r->status = ns_sens_simulate(mm, d, x0, np, P, r->rec, &r->st, r->de);
    mm->settings.sens_error_control = held;
  } else {
    r->status = ns_simulate(m, d, x0, r->rec, &r->st);
  }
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
  r->rec = NULL;                        /* its block is the run's user value, collected with it */
  if (r->model_ref != LUA_NOREF) luaL_unref(L, LUA_REGISTRYINDEX, r->model_ref);
  r->model_ref = LUA_NOREF;
  return 0;
}

/* run:ok() → true, or false, message, kind, code, what, t (nslua_push_error) */
static int l_run_ok(lua_State* L)
{
  lrun* r = nslua_checkrun(L, 1);
  lua_pushboolean(L, r->status == 0);
  if (r->status == 0) return 1;
  return 1 + nslua_push_error(L, r->status, &r->err);
}

/* a column of the recording in place: sample i is p[i * stride] */
typedef struct colview {
  const double* p;
  size_t stride;
} colview;

/* the view of the column name (not "phase"); 0 when there is none */
static int column_view(const lrun* r, const char* name, colview* v)
{
  const ns_recording* rec = r->rec;
  if (strcmp(name, "t") == 0) return *v = (colview){rec->t, 1}, 1;
  if (strcmp(name, "x") == 0 || strcmp(name, "y") == 0) return *v = (colview){rec->s + (name[0] == 'y'), 2}, 1;
  for (int j = 0; j < 6; j++)
    if (strcmp(name, nslua_error_names[j]) == 0) return *v = (colview){rec->e + j, 6}, 1;
  for (int g = 0; g < rec->nchannel; g++)
    if (strcmp(name, ns_model_channel(r->m, g)->fm.name) == 0)
      return *v = (colview){rec->ML + g, (size_t)rec->nchannel}, 1;
  for (int j = 0; j < rec->nmeas; j++) {
    const char* dn = nslua_dof_names[r->m->solver.disp.dof[j]];
    if (strncmp(name, "m_", 2) == 0 && strcmp(name + 2, dn) == 0)
      return *v = (colview){rec->meas + j, (size_t)rec->nmeas}, 1;
    if (strncmp(name, "e_m", 3) == 0 && strcmp(name + 3, dn) == 0)
      return *v = (colview){rec->em + j, (size_t)rec->nmeas}, 1;
  }
  for (int j = 0; j < rec->nact; j++)
    if (strncmp(name, "F_", 2) == 0 && strcmp(name + 2, r->m->element[rec->act_element[j]].name) == 0)
      return *v = (colview){rec->act + j, (size_t)rec->nact}, 1;
  for (int a = 0; rec->nservo && a < 3; a++) {
    if (!r->m->servo.axis[a].on) continue;
    if (strncmp(name, "u_", 2) == 0 && strcmp(name + 2, nslua_servo_axes[a]) == 0)
      return *v = (colview){rec->u + a, (size_t)rec->nservo}, 1;
    if (strncmp(name, "te_", 3) == 0 && strcmp(name + 3, nslua_servo_axes[a]) == 0)
      return *v = (colview){rec->te + a, (size_t)rec->nservo}, 1;
  }
  return 0;
}

int nslua_run_column(const lrun* r, const char* name, double* buf)
{
  colview v;
  if (!column_view(r, name, &v)) return 0;
  for (int i = 0; i < r->rec->n; i++) buf[i] = v.p[(size_t)i * v.stride];
  return 1;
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
  for (int g = 0; g < r->rec->nchannel; g++)
    lua_pushstring(L, ns_model_channel(r->m, g)->fm.name), lua_rawseti(L, -2, ++k);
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
  /* the buffer is a userdata: collected whatever raises below (out of memory) */
  double* buf = lua_newuserdatauv(L, ((size_t)n + 1) * sizeof(double), 0);
  if (!nslua_run_column(r, name, buf))
    return luaL_argerror(L, 2, lua_pushfstring(L, "no column named '%s'", NSLUA_EXCERPT_OF(name)));
  lua_createtable(L, n, 0);
  for (int i = 0; i < n; i++) lua_pushnumber(L, buf[i]), lua_rawseti(L, -2, i + 1);
  return 1;
}

/* run:metrics([names]) → {signal = {Sca = stats, Scw = ..., ...}} for the
 * motion errors (or the named columns) */
static int l_run_metrics(lua_State* L)
{
  lrun* r = nslua_checkrun(L, 1);
  const int n = r->rec->n;
  lua_settop(L, 2);
  /* the buffer is a userdata: collected whatever raises below (a names table
   * whose __len raises leaked a malloc'd one: the API fuzzer under ASan, seed 880560) */
  double* buf = lua_newuserdatauv(L, ((size_t)n + 1) * sizeof(double), 0);
  int nn = lua_istable(L, 2) ? (int)luaL_len(L, 2) : 6;
  lua_newtable(L);
  for (int j = 0; j < nn; j++) {
    const char* name = j < 6 ? nslua_error_names[j] : NULL;
    int named = lua_istable(L, 2); /* the name stays on the stack while it is used (a number converted
                                      by lua_tostring is no longer the table's string) */
    if (named) {
      lua_rawgeti(L, 2, j + 1);
      name = lua_tostring(L, -1);
    }
    if (!name || !nslua_run_column(r, name, buf))
      return luaL_argerror(L, 2, lua_pushfstring(L, "no column named '%s'", name ? NSLUA_EXCERPT_OF(name) : "?"));
    ns_stats tab[NS_GROUP_COUNT];
    ns_metrics_table(buf, r->rec->phase, n, tab);
    lua_createtable(L, 0, NS_GROUP_COUNT);
    for (int g = 0; g < NS_GROUP_COUNT; g++) {
      nslua_push_stats(L, &tab[g]);
      lua_setfield(L, -2, ns_group_name((ns_group)g));
    }
    lua_setfield(L, named ? -3 : -2, name);
    if (named) lua_pop(L, 1);
  }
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
  if (!r->rec->state)
    return luaL_error(L, "run:state: the run was simulated without its state (model:simulate(x0, params, "
                         "{state = true}) records it)");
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
  lua_settop(L, 3);
  lua_pushcfunction(L, l_run_columns);
  lua_pushvalue(L, 1);
  lua_call(L, 1, 1);
  int ncol = (int)luaL_len(L, -1), cols = lua_gettop(L);
  const int n = r->rec->n;
  /* the columns in place (a view each; NULL p: the phase) and the header
   * line, all in Lua values (collected whatever raises); then the rows a
   * row at a time: the time to the ns, every other number in its shortest
   * round-trip form (ns_shortest: reads back as the same double) */
  colview* view = lua_newuserdatauv(L, ((size_t)ncol + 1) * sizeof(colview), 0);
  size_t cap = (size_t)ncol * (NS_SHORTEST_MAX + 1) + 64, len;
  char* row = lua_newuserdatauv(L, cap, 0);
  for (int c = 0; c < ncol; c++) {
    lua_rawgeti(L, cols, c + 1);
    const char* name = lua_tostring(L, -1);
    if (strcmp(name, "phase") == 0) view[c] = (colview){NULL, 0};
    else column_view(r, name, &view[c]);
    lua_pop(L, 1);
  }
  luaL_Buffer hb;
  luaL_buffinit(L, &hb);
  for (int c = 0; c < ncol; c++) {
    if (c) luaL_addchar(&hb, ',');
    lua_rawgeti(L, 3, c + 1);
    luaL_addstring(&hb, lua_isstring(L, -1) ? lua_tostring(L, -1) : "?");
    lua_pop(L, 1);
  }
  luaL_addchar(&hb, '\n');
  luaL_pushresult(&hb);
  size_t hlen;
  const char* head = lua_tolstring(L, -1, &hlen);
  /* from here to fclose nothing raises */
  int dfd = dup(fd);
  FILE* f = dfd >= 0 ? fdopen(dfd, "w") : NULL;
  if (!f && dfd >= 0) close(dfd);
  int ok = f != NULL, e = errno;
  if (ok) ok = fwrite(head, 1, hlen, f) == hlen;
  int cancelled = 0;
  for (int i = 0; ok && i < n; i++) {
    if ((cancelled = nslua_cancelled())) break;
    len = 0;
    for (int c = 0; c < ncol; c++) {
      if (c) row[len++] = ',';
      if (!view[c].p) {
        const char* ph = ns_phase_name((ns_phase)r->rec->phase[i]);
        size_t pl = strlen(ph);
        if (pl > NS_SHORTEST_MAX) pl = NS_SHORTEST_MAX; /* phase names are short words */
        memcpy(row + len, ph, pl);
        len += pl;
        continue;
      }
      double v = view[c].p[(size_t)i * view[c].stride];
      if (c == 0) {
        int w = snprintf(row + len, 64, "%.9f", v); /* the row's 64 spare bytes */
        len += w > 0 && w < 64 ? (size_t)w : 0;
      } else {
        len += (size_t)ns_shortest(v, row + len);
      }
    }
    row[len++] = '\n';
    ok = fwrite(row, 1, len, f) == len;
  }
  if (!ok) e = errno;
  if (f && fclose(f) != 0 && ok) ok = 0, e = errno;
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

/* a column of the run copied into a userdata on the stack (NULL when there
 * is no such column; nothing pushed then) */
static double* column_copy(lua_State* L, const lrun* r, const char* name)
{
  colview v;
  if (!column_view(r, name, &v)) return NULL;
  double* buf = lua_newuserdatauv(L, ((size_t)r->rec->n + 1) * sizeof(double), 0);
  for (int i = 0; i < r->rec->n; i++) buf[i] = v.p[(size_t)i * v.stride];
  return buf;
}

/* run:scan_info() → n, t_first, t_last, speed | nil: the samples, the first
 * and last sample time, and the scan speed of the ideal x (the median |Δx/Δt|
 * over consecutive scan_work samples; nil without scan_work) */
static int l_run_scan_info(lua_State* L)
{
  lrun* r = nslua_checkrun(L, 1);
  lua_settop(L, 1);
  const ns_recording* rec = r->rec;
  const int n = rec->n;
  double* x = column_copy(L, r, "x");
  double v = nslua_scan_speed(rec->t, x, rec->phase, n, lua_newuserdatauv(L, ((size_t)n + 1) * sizeof(double), 0));
  lua_pushinteger(L, n);
  if (n > 0) lua_pushnumber(L, rec->t[0]), lua_pushnumber(L, rec->t[n - 1]);
  else lua_pushnil(L), lua_pushnil(L);
  if (isnan(v)) lua_pushnil(L);
  else lua_pushnumber(L, v);
  return 4;
}

/* run:signal_metrics(name, fs_hz, window_s, settle_window) → the metrics of
 * one column (nslua_push_signal_metrics), or nil when the run has no such
 * column */
static int l_run_signal_metrics(lua_State* L)
{
  lrun* r = nslua_checkrun(L, 1);
  const char* name = luaL_checkstring(L, 2);
  double fs = luaL_checknumber(L, 3), w = luaL_checknumber(L, 4), sw = luaL_checknumber(L, 5);
  lua_settop(L, 5);
  double* x = column_copy(L, r, name);
  if (!x) {
    lua_pushnil(L);
    return 1;
  }
  nslua_push_signal_metrics(L, x, r->rec->phase, r->rec->n, fs, w, sw);
  return 1;
}

/* run:step_settling(names, windows, fs_hz) → {{t_end, t_window, name =
 * seconds | false ...}...}: for each step run that something follows, from
 * its end (the first sample after it) to the last sample before the next
 * moving phase (scan_accel, scan_work, scan_decel, step) or the end, the
 * settling time of each column of names into its window (windows[i], in the
 * column's unit) over that interval; false when it never settles there */
static int l_run_step_settling(lua_State* L)
{
  lrun* r = nslua_checkrun(L, 1);
  luaL_checktype(L, 2, LUA_TTABLE);
  luaL_checktype(L, 3, LUA_TTABLE);
  double fs = luaL_checknumber(L, 4);
  lua_settop(L, 4);
  const ns_recording* rec = r->rec;
  const int n = rec->n, nn = (int)luaL_len(L, 2);
  const unsigned char* ph = rec->phase;
  /* the columns, each a userdata at 4 + 2k (name) and 5 + 2k (samples) */
  for (int k = 0; k < nn; k++) {
    lua_rawgeti(L, 2, k + 1);
    const char* name = lua_tostring(L, -1);
    if (!name || !column_copy(L, r, name))
      return luaL_argerror(L, 2, lua_pushfstring(L, "no column named '%s'", name ? NSLUA_EXCERPT_OF(name) : "?"));
  }
  lua_newtable(L);
  int nsteps = 0;
  for (int i = 0; i < n;) {
    if (ph[i] != NS_PHASE_STEP) {
      i++;
      continue;
    }
    int j = i;
    while (j < n && ph[j] == NS_PHASE_STEP) j++;
    if (j >= n) break;
    int k = j; /* the window: from the step's end to the next move */
    while (k < n && (ph[k] == NS_PHASE_REST || ph[k] == NS_PHASE_SETTLE)) k++;
    lua_createtable(L, 0, 2 + nn);
    lua_pushnumber(L, rec->t[j]), lua_setfield(L, -2, "t_end");
    lua_pushnumber(L, rec->t[k - 1] - rec->t[j]), lua_setfield(L, -2, "t_window");
    for (int c = 0; c < nn; c++) {
      const double* x = lua_touserdata(L, 6 + 2 * c);
      lua_rawgeti(L, 3, c + 1);
      double w = lua_tonumber(L, -1);
      lua_pop(L, 1);
      double v = k > j ? ns_settling_time(x, k, fs, j, w) : NAN;
      if (isnan(v)) lua_pushboolean(L, 0);
      else lua_pushnumber(L, v);
      lua_setfield(L, -2, lua_tostring(L, 5 + 2 * c));
    }
    lua_rawseti(L, -2, ++nsteps);
    i = k;
  }
  return 1;
}

/* core.phase_names() → the trajectory phase names */
static int l_phase_names(lua_State* L)
{
  lua_createtable(L, NS_PHASE_COUNT, 0);
  for (int p = 0; p < NS_PHASE_COUNT; p++) lua_pushstring(L, ns_phase_name((ns_phase)p)), lua_rawseti(L, -2, p + 1);
  return 1;
}

void nslua_register_run(lua_State* L)
{
  static const luaL_Reg run_methods[] = {{"ok", l_run_ok},
                                         {"columns", l_run_columns},
                                         {"column", l_run_column},
                                         {"metrics", l_run_metrics},
                                         {"stats", l_run_stats},
                                         {"state", l_run_state},
                                         {"write_csv", l_run_write_csv},
                                         {"scan_info", l_run_scan_info},
                                         {"signal_metrics", l_run_signal_metrics},
                                         {"step_settling", l_run_step_settling},
                                         {NULL, NULL}};
  luaL_newmetatable(L, RUN_MT);
  luaL_newlib(L, run_methods);
  nslua_sens_methods(L);
  lua_setfield(L, -2, "__index");
  lua_pushcfunction(L, l_run_gc), lua_setfield(L, -2, "__gc");
  lua_pop(L, 1);
  /* model:simulate, among the model's methods (model.c registers them first) */
  luaL_getmetatable(L, MODEL_MT);
  if (lua_istable(L, -1)) {
    lua_getfield(L, -1, "__index");
    if (lua_istable(L, -1)) lua_pushcfunction(L, l_simulate), lua_setfield(L, -2, "simulate");
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  lua_pushcfunction(L, l_phase_names), lua_setfield(L, -2, "phase_names");
  lua_pushcfunction(L, l_format_number), lua_setfield(L, -2, "format_number");
}
