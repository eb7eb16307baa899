/* core.metrics_*: the kernel's phase metrics (ns_metrics.h) on plain Lua arrays of samples and phase names. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ns_lua.h"
#include "ns_metrics.h"

/* a buffer owned by a userdata on the stack, so an error frees it */
static void* scratch(lua_State* L, size_t bytes) { return lua_newuserdatauv(L, bytes ? bytes : 1, 0); }

/* the array of numbers at arg into a scratch buffer; *n its length */
static double* check_samples(lua_State* L, int arg, int* n)
{
  luaL_checktype(L, arg, LUA_TTABLE);
  lua_Integer len = luaL_len(L, arg);
  if (len > 0x7fffffff / 8) luaL_argerror(L, arg, "too many samples");
  double* x = scratch(L, (size_t)len * sizeof(double));
  for (lua_Integer i = 1; i <= len; i++) {
    int isnum = 0;
    lua_rawgeti(L, arg, i);
    double v = lua_tonumberx(L, -1, &isnum);
    if (!isnum) {
      if (lua_isnil(L, -1) || lua_isboolean(L, -1)) v = NAN; /* a gap in the series */
      else luaL_argerror(L, arg, lua_pushfstring(L, "sample %d is not a number", (int)i));
    }
    lua_pop(L, 1);
    x[i - 1] = v;
  }
  *n = (int)len;
  return x;
}

/* the phase code of a phase name, or -1 */
static int phase_code(const char* s)
{
  for (int p = 0; p < NS_PHASE_COUNT; p++)
    if (strcmp(s, ns_phase_name((ns_phase)p)) == 0) return p;
  return -1;
}

static int bad_phase(lua_State* L, int arg, const char* s)
{
  return luaL_argerror(L, arg,
                       lua_pushfstring(L,
                                       "unknown phase '%s' (rest, scan_accel, scan_work, "
                                       "scan_decel, step, settle)",
                                       NSLUA_EXCERPT_OF(s)));
}

/* the array of phase names at arg (n entries expected) into a scratch buffer */
static unsigned char* check_phases(lua_State* L, int arg, int n)
{
  luaL_checktype(L, arg, LUA_TTABLE);
  if (luaL_len(L, arg) != n)
    luaL_argerror(L, arg,
                  lua_pushfstring(L, "expected %d phase names (one per sample), got %d", n, (int)luaL_len(L, arg)));
  unsigned char* ph = scratch(L, (size_t)n);
  for (int i = 1; i <= n; i++) {
    lua_rawgeti(L, arg, i);
    const char* s = lua_tostring(L, -1);
    if (!s) luaL_argerror(L, arg, lua_pushfstring(L, "phase %d is not a string", i));
    int p = phase_code(s);
    if (p < 0) bad_phase(L, arg, s);
    ph[i - 1] = (unsigned char)p;
    lua_pop(L, 1);
  }
  return ph;
}

void nslua_push_stats(lua_State* L, const ns_stats* s)
{
  lua_createtable(L, 0, 8);
  lua_pushinteger(L, s->n), lua_setfield(L, -2, "n");
  const char* k[] = {"min", "max", "maxabs", "p2p", "mean", "std", "rms"};
  const double v[] = {s->min, s->max, s->maxabs, s->p2p, s->mean, s->std, s->rms};
  for (int i = 0; i < 7; i++)
    if (!isnan(v[i])) lua_pushnumber(L, v[i]), lua_setfield(L, -2, k[i]);
}

static void push_array_nan_false(lua_State* L, const double* x, int n)
{
  lua_createtable(L, n, 0);
  for (int i = 0; i < n; i++) {
    if (isnan(x[i])) lua_pushboolean(L, 0);
    else lua_pushnumber(L, x[i]);
    lua_rawseti(L, -2, i + 1);
  }
}

/* core.metrics_table(x, phase) -> {Sca = stats, Scw, St, PE, SB, SS, AL}:
 * stats = {n, min, max, maxabs, p2p, mean, std, rms} (absent when n = 0) of
 * the samples x (numbers) by their phase names (docs/MODEL.md §6). */
static int l_metrics_table(lua_State* L)
{
  lua_settop(L, 2); /* scratch buffers go above the arguments */
  int n;
  const double* x = check_samples(L, 1, &n);
  const unsigned char* ph = check_phases(L, 2, n);
  ns_stats tab[NS_GROUP_COUNT];
  ns_metrics_table(x, ph, n, tab);
  lua_createtable(L, 0, NS_GROUP_COUNT);
  for (int g = 0; g < NS_GROUP_COUNT; g++) {
    nslua_push_stats(L, &tab[g]);
    lua_setfield(L, -2, ns_group_name((ns_group)g));
  }
  return 1;
}

/* core.metrics_stats(x) -> stats of the finite samples of x (nil, false or
 * NaN entries are skipped). */
static int l_metrics_stats(lua_State* L)
{
  lua_settop(L, 1); /* scratch buffers go above the arguments */
  int n;
  const double* x = check_samples(L, 1, &n);
  ns_stats s;
  ns_stats_finite(x, n, &s);
  nslua_push_stats(L, &s);
  return 1;
}

/* core.metrics_moving(x, phase, fs_hz, window_s) -> ma, msd: arrays like x,
 * the centred moving average and std over window_s inside scan_work runs,
 * false where undefined. Raises on bad arguments. */
static int l_metrics_moving(lua_State* L)
{
  lua_settop(L, 4); /* scratch buffers go above the arguments */
  int n;
  const double* x = check_samples(L, 1, &n);
  const unsigned char* ph = check_phases(L, 2, n);
  double fs = luaL_checknumber(L, 3), w = luaL_checknumber(L, 4);
  double* ma = scratch(L, (size_t)n * sizeof(double));
  double* msd = scratch(L, (size_t)n * sizeof(double));
  ns_error err;
  if (ns_moving_stats(x, ph, n, fs, w, ma, msd, &err) != NS_OK) return luaL_error(L, "metrics_moving: %s", err.msg);
  push_array_nan_false(L, ma, n);
  push_array_nan_false(L, msd, n);
  return 2;
}

/* core.metrics_settling(x, fs_hz, i_start, window[, i_end]) -> seconds | nil:
 * the time from sample i_start (1-based) until |x| stays within window up to
 * sample i_end (inclusive; default the last); nil if it never settles. */
static int l_metrics_settling(lua_State* L)
{
  lua_settop(L, 5); /* scratch buffers go above the arguments */
  int n;
  const double* x = check_samples(L, 1, &n);
  double fs = luaL_checknumber(L, 2);
  lua_Integer i0 = luaL_checkinteger(L, 3);
  double w = luaL_checknumber(L, 4);
  lua_Integer i1 = luaL_optinteger(L, 5, n);
  luaL_argcheck(L, fs > 0 && isfinite(fs), 2, "sample rate must be finite and > 0");
  luaL_argcheck(L, i1 >= 1 && i1 <= n, 5, "end sample out of range");
  luaL_argcheck(L, i0 >= 1 && i0 <= i1, 3, "start sample out of range");
  luaL_argcheck(L, w >= 0 && isfinite(w), 4, "window must be finite and >= 0");
  double t = ns_settling_time(x, (int)i1, fs, (int)i0 - 1, w);
  if (isnan(t)) lua_pushnil(L);
  else lua_pushnumber(L, t);
  return 1;
}

/* core.metrics_runs(phase, name) -> {{first, after}, ...}: the runs of one
 * phase (1-based first sample, and the first sample after the run). */
static int l_metrics_runs(lua_State* L)
{
  lua_settop(L, 2); /* scratch buffers go above the arguments */
  luaL_checktype(L, 1, LUA_TTABLE);
  int n = (int)luaL_len(L, 1);
  const unsigned char* ph = check_phases(L, 1, n);
  const char* name = luaL_checkstring(L, 2);
  int p = phase_code(name);
  if (p < 0) bad_phase(L, 2, name);
  int count = ns_phase_runs(ph, n, (ns_phase)p, NULL, NULL, 0);
  int* se = scratch(L, 2 * (size_t)count * sizeof(int));
  ns_phase_runs(ph, n, (ns_phase)p, se, se + count, count);
  lua_createtable(L, count, 0);
  for (int k = 0; k < count; k++) {
    lua_createtable(L, 2, 0);
    lua_pushinteger(L, se[k] + 1), lua_rawseti(L, -2, 1);
    lua_pushinteger(L, se[count + k] + 1), lua_rawseti(L, -2, 2);
    lua_rawseti(L, -2, k + 1);
  }
  return 1;
}

void nslua_push_signal_metrics(lua_State* L, const double* x, const unsigned char* ph, int n, double fs_hz,
                               double window_s, double settle_window)
{
  int top = lua_gettop(L);
  double* ma = scratch(L, (size_t)n * sizeof(double));
  double* msd = scratch(L, (size_t)n * sizeof(double));
  int nst = ns_phase_runs(ph, n, NS_PHASE_STEP, NULL, NULL, 0);
  int nse = ns_phase_runs(ph, n, NS_PHASE_SETTLE, NULL, NULL, 0);
  int* runs = scratch(L, 2 * ((size_t)nst + (size_t)nse) * sizeof(int));
  int *st_end = runs + nst, *se_start = runs + 2 * nst, *se_end = se_start + nse;
  ns_phase_runs(ph, n, NS_PHASE_STEP, runs, st_end, nst);
  ns_phase_runs(ph, n, NS_PHASE_SETTLE, se_start, se_end, nse);

  ns_stats tab[NS_GROUP_COUNT];
  ns_metrics_table(x, ph, n, tab);
  lua_createtable(L, 0, NS_GROUP_COUNT + 3);
  for (int g = 0; g < NS_GROUP_COUNT; g++) {
    nslua_push_stats(L, &tab[g]);
    lua_setfield(L, -2, ns_group_name((ns_group)g));
  }
  ns_error err;
  if (ns_moving_stats(x, ph, n, fs_hz, window_s, ma, msd, &err) == NS_OK) {
    ns_stats s;
    ns_stats_finite(ma, n, &s);
    nslua_push_stats(L, &s);
    lua_setfield(L, -2, "MA");
    ns_stats_finite(msd, n, &s);
    nslua_push_stats(L, &s);
    lua_setfield(L, -2, "MSD");
  } else {
    for (int k = 0; k < 2; k++) {
      lua_createtable(L, 0, 1);
      lua_pushinteger(L, 0), lua_setfield(L, -2, "n");
      lua_setfield(L, -2, k ? "MSD" : "MA");
    }
  }
  /* a step's settling: over the settle run that starts where the step ends */
  lua_createtable(L, nst, 0);
  for (int k = 0; k < nst; k++) {
    double v = NAN;
    for (int j = 0; j < nse; j++)
      if (se_start[j] == st_end[k]) v = ns_settling_time(x, se_end[j], fs_hz, st_end[k], settle_window);
    if (isnan(v)) lua_pushboolean(L, 0);
    else lua_pushnumber(L, v);
    lua_rawseti(L, -2, k + 1);
  }
  lua_setfield(L, -2, "settle");
  lua_replace(L, top + 1);
  lua_settop(L, top + 1);
}

static int cmp_double(const void* a, const void* b)
{
  double x = *(const double*)a, y = *(const double*)b;
  return (x > y) - (x < y);
}

double nslua_scan_speed(const double* t, const double* x, const unsigned char* ph, int n, double* tmp)
{
  int m = 0;
  for (int i = 1; i < n; i++)
    if (ph[i] == NS_PHASE_SCAN_WORK && ph[i - 1] == NS_PHASE_SCAN_WORK)
      tmp[m++] = fabs((x[i] - x[i - 1]) / (t[i] - t[i - 1]));
  return nslua_median(tmp, m);
}

double nslua_median(double* v, int n) { return nslua_rank(v, n, (n + 1) / 2 - 1); }

double nslua_rank(double* v, int n, int r)
{
  if (n <= 0 || r < 0 || r >= n) return NAN;
  qsort(v, (size_t)n, sizeof(double), cmp_double);
  return v[r];
}

/* core.metrics_signal(x, phase, fs_hz, window_s, settle_window) -> the
 * metrics of one signal (nslua_push_signal_metrics) of the samples x
 * (numbers; nil or false a gap) by their phase names. */
static int l_metrics_signal(lua_State* L)
{
  lua_settop(L, 5); /* scratch buffers go above the arguments */
  int n;
  const double* x = check_samples(L, 1, &n);
  const unsigned char* ph = check_phases(L, 2, n);
  double fs = luaL_checknumber(L, 3), w = luaL_checknumber(L, 4), sw = luaL_checknumber(L, 5);
  nslua_push_signal_metrics(L, x, ph, n, fs, w, sw);
  return 1;
}

/* core.metrics_scan_speed(t, x, phase) -> the median |Δx/Δt| (m/s) over
 * consecutive scan_work samples, or nil when there are none */
static int l_metrics_scan_speed(lua_State* L)
{
  lua_settop(L, 3); /* scratch buffers go above the arguments */
  int n, nx;
  const double* t = check_samples(L, 1, &n);
  const double* x = check_samples(L, 2, &nx);
  if (nx != n) luaL_argerror(L, 2, lua_pushfstring(L, "expected %d samples (one per time), got %d", n, nx));
  const unsigned char* ph = check_phases(L, 3, n);
  double v = nslua_scan_speed(t, x, ph, n, scratch(L, (size_t)n * sizeof(double)));
  if (isnan(v)) lua_pushnil(L);
  else lua_pushnumber(L, v);
  return 1;
}

/* sets the metrics_* functions in the table on top of the stack */
void nslua_register_metrics(lua_State* L)
{
  static const luaL_Reg fns[] = {{"metrics_table", l_metrics_table},
                                 {"metrics_stats", l_metrics_stats},
                                 {"metrics_moving", l_metrics_moving},
                                 {"metrics_settling", l_metrics_settling},
                                 {"metrics_runs", l_metrics_runs},
                                 {"metrics_signal", l_metrics_signal},
                                 {"metrics_scan_speed", l_metrics_scan_speed},
                                 {NULL, NULL}};
  luaL_setfuncs(L, fns, 0);
}
