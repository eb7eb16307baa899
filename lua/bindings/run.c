/* Lua bindings of the kernel's runs: model:simulate (the recording under
 * the memory cap, the host's Ctrl-C), the run userdata and its samples,
 * metrics and statistics, and a run's CSV writer; the host's cancel flag and
 * pending interrupt, which every long C loop of the glue checks. */
#define _POSIX_C_SOURCE 200809L /* dup, fdopen */

#include <errno.h>
#include <stdarg.h>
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

/* a column of the recording in place: sample i is p[i * stride] */
typedef struct colview {
  const double* p;
  size_t stride;
} colview;

static int column_view(const lrun* r, const char* name, colview* v);
static void push_columns(lua_State* L, const ns_model* m, const ns_recording* rec);

/* the bytes of a CSV row of ncol columns */
static size_t row_bytes(int ncol) { return (size_t)ncol * (NS_SHORTEST_MAX + 1) + 64; }

/* writes rows i0..i1-1 of rec to f (the columns view[0..ncol-1], p NULL the
 * phase; the time to the ns, every other number in its shortest round-trip
 * form: ns_shortest reads back as the same double) a row at a time through
 * row (row_bytes(ncol)); 1 done, 0 an I/O error (errno), 2 cancelled */
static int write_rows(FILE* f, const colview* view, int ncol, const ns_recording* rec, int i0, int i1, char* row)
{
  for (int i = i0; i < i1; i++) {
    if (nslua_cancelled()) return 2;
    size_t len = 0;
    for (int c = 0; c < ncol; c++) {
      if (c) row[len++] = ',';
      if (!view[c].p) {
        const char* ph = ns_phase_name((ns_phase)rec->phase[i]);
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
    if (fwrite(row, 1, len, f) != len) return 0;
  }
  return 1;
}

/* A streamed run (model:simulate's options.stream): the CSV written and the
 * metrics accumulated chunk by chunk as the samples are produced; the run
 * keeps no series. */
#define STREAM_CHUNK 1024
typedef struct lstream {
  FILE* f;
  int ncol, status, io_errno; /* status: write_rows' 1, 0, 2 */
  colview* view;              /* per CSV column, into the chunk (p NULL: the phase) */
  ns_signal_acc* acc;         /* per column (t and phase unused) */
  double* above_thr;          /* per column: |x| ≥ thr is counted in above (inf: never) */
  long* above;
  char* row;
  long n;
  double t_first, t_last, speed, fs_a, window_s, step_fs;
} lstream;

static int stream_sink(void* user, const ns_recording* r, ns_error* err)
{
  lstream* s = user;
  if (r->n > 0) {
    if (s->n == 0) s->t_first = r->t[0];
    s->t_last = r->t[r->n - 1];
    s->n += r->n;
  }
  for (int c = 1; c < s->ncol; c++) {
    const colview v = s->view[c];
    if (!v.p) continue;
    for (int i = 0; i < r->n; i++) {
      double x = v.p[(size_t)i * v.stride];
      ns_signal_acc_add(&s->acc[c], r->t[i], r->phase[i], x);
      if (fabs(x) >= s->above_thr[c]) s->above[c]++;
    }
  }
  if (s->status == 1) {
    s->status = write_rows(s->f, s->view, s->ncol, r, 0, r->n, s->row);
    if (s->status == 0) s->io_errno = errno;
  }
  if (s->status == 2)
    return ns_error_set(err, NS_ECANCEL, "transient", r->t[0], "run cancelled while writing its samples");
  if (s->status == 0)
    return ns_error_set(err, NS_EINVAL, "timeseries.csv", r->t[0], "writing the samples: %s", strerror(s->io_errno));
  return NS_OK;
}

/* the speeds a run of m will measure on its ideal x, |Δx/Δt| over each pair
 * of consecutive scan_work samples (run:scan_info's), visited in order: f(v, u) */
static long each_speed(const ns_model* m, long n, void (*f)(double v, void* u), void* u)
{
  const double fs = m->settings.sample_rate_hz;
  double tp = 0.0, xp = 0.0, s[2], v[2], a[2];
  int pp = -1;
  long k = 0;
  for (long i = 0; i < n; i++) {
    double t = (double)i / fs;
    ns_trajectory_eval(&m->traj, t, s, v, a);
    int p = (int)ns_trajectory_phase(&m->traj, t);
    if (i > 0 && p == NS_PHASE_SCAN_WORK && pp == NS_PHASE_SCAN_WORK) f(fabs((s[0] - xp) / (t - tp)), u), k++;
    tp = t, xp = s[0], pp = p;
  }
  return k;
}

/* the selection of one rank among the speeds in bounded memory: a histogram
 * of the values in [lo, hi] (each bin's count and extremes), narrowed to the
 * bin that holds the rank until the values there fit the buffer */
#define SPEED_BINS 1024
#define SPEED_CAP 65536
typedef struct select_pass {
  double lo, hi, *buf;
  long hist[SPEED_BINS], nbuf;
  double bmin[SPEED_BINS], bmax[SPEED_BINS];
  int want; /* -1: fill the histogram; else collect the values of this bin */
} select_pass;

static int bin_of(const select_pass* q, double v)
{
  int b = (int)((v - q->lo) / (q->hi - q->lo) * SPEED_BINS);
  return b < 0 ? 0 : b >= SPEED_BINS ? SPEED_BINS - 1 : b;
}

static void select_visit(double v, void* u)
{
  select_pass* q = u;
  if (!(v >= q->lo && v <= q->hi)) return;
  int b = bin_of(q, v);
  if (q->want >= 0) {
    if (b == q->want && q->nbuf < SPEED_CAP) q->buf[q->nbuf++] = v;
    return;
  }
  if (!q->hist[b] || v < q->bmin[b]) q->bmin[b] = v;
  if (!q->hist[b] || v > q->bmax[b]) q->bmax[b] = v;
  q->hist[b]++;
}

static void minmax_visit(double v, void* u)
{
  double* mm = u;
  if (v < mm[0]) mm[0] = v;
  if (v > mm[1]) mm[1] = v;
}

/* a selection block on the stack (a userdata: collected whatever raises) */
static select_pass* new_select(lua_State* L)
{
  select_pass* q = lua_newuserdatauv(L, sizeof(select_pass) + SPEED_CAP * sizeof(double), 0);
  q->buf = (double*)(q + 1);
  return q;
}

/* the scan speed of m's trajectory at the run's sample times: the value
 * nslua_scan_speed finds on the recorded x (the upper median), selected
 * exactly without holding the speeds (q: a block for the selection) */
static double trajectory_speed(const ns_model* m, long n, select_pass* q)
{
  double mm[2] = {INFINITY, -INFINITY};
  long k = each_speed(m, n, minmax_visit, mm);
  if (k == 0) return NAN;
  long r = (k + 1) / 2 - 1, below = 0; /* the rank wanted; the values under lo */
  q->lo = mm[0], q->hi = mm[1];
  for (;;) {
    if (q->lo == q->hi) return q->lo;
    memset(q->hist, 0, sizeof q->hist);
    q->want = -1;
    each_speed(m, n, select_visit, q);
    int b = 0;
    while (below + q->hist[b] <= r) below += q->hist[b++];
    if (q->hist[b] <= SPEED_CAP) {
      q->want = b, q->nbuf = 0;
      each_speed(m, n, select_visit, q);
      return nslua_rank(q->buf, (int)q->nbuf, (int)(r - below));
    }
    q->lo = q->bmin[b], q->hi = q->bmax[b];
  }
}

/* model:scan_speed() → the scan speed (m/s) a run of the model will measure
 * (run:scan_info), or nil without scan_work: known before the run, as a
 * streamed run needs it for its slit window */
static int l_model_scan_speed(lua_State* L)
{
  const ns_model* m = nslua_checkmodel(L, 1)->m;
  long n = ns_recording_samples(m);
  if (n > NS_REC_MAX_SAMPLES) return luaL_error(L, "model:scan_speed: the run is too long to be sampled");
  double v = trajectory_speed(m, n, new_select(L));
  if (isnan(v)) lua_pushnil(L);
  else lua_pushnumber(L, v);
  return 1;
}

/* the number at t[k] (a list), or def */
static double list_number(lua_State* L, int t, int k, double def)
{
  lua_rawgeti(L, t, k);
  double v = lua_isnumber(L, -1) ? lua_tonumber(L, -1) : def;
  lua_pop(L, 1);
  return v;
}

/* sets the stream up from options.stream at index o for the chunk
 * recording rec of m: {temp, setup = function(columns) → header, settle
 * windows, step windows, above thresholds (lists, one per column), window_s,
 * step_fs}; its block is pushed (the run's second user value) */
static lstream* stream_setup(lua_State* L, int o, const ns_model* m, ns_recording* rec)
{
  const long total = ns_recording_samples(m);
  lua_getfield(L, o, "setup");
  luaL_argcheck(L, lua_isfunction(L, -1), 4, "options.stream.setup must be a function");
  push_columns(L, m, rec);
  lua_insert(L, -2); /* columns, setup */
  int cols = lua_gettop(L) - 1, ncol = (int)luaL_len(L, cols);
  lua_pushvalue(L, cols); /* columns, setup, columns */
  lua_call(L, 1, 4);      /* header, settle, step, above */
  int hdr = cols + 1, wa = cols + 2, wb = cols + 3, thr = cols + 4;
  for (int k = 0; k < 4; k++)
    if (!lua_istable(L, hdr + k)) luaL_argerror(L, 4, "options.stream.setup must return four lists");
  lua_getfield(L, o, "window_s");
  double window_s = luaL_checknumber(L, -1);
  lua_getfield(L, o, "step_fs");
  double step_fs = luaL_checknumber(L, -1);
  lua_pop(L, 2);
  const double fs_a = (double)(total - 1) / ((double)(total - 1) / m->settings.sample_rate_hz);
  const int half = ns_moving_half(fs_a, window_s), max_steps = ns_trajectory_piece_count(&m->traj) + 1;
  const size_t nring = half > 0 && half < total ? ns_signal_acc_ring(half) : 0;
  size_t bytes = sizeof(lstream) +
                 (size_t)ncol * (sizeof(colview) + sizeof(ns_signal_acc) + sizeof(double) + sizeof(long) +
                                 nring * sizeof(double) + 2 * (size_t)max_steps * sizeof(ns_settle_entry)) +
                 row_bytes(ncol) + 64;
  lstream* s = lua_newuserdatauv(L, bytes, 0);
  memset(s, 0, bytes);
  char* p = (char*)(s + 1);
  s->view = (colview*)p, p += (size_t)ncol * sizeof(colview);
  s->acc = (ns_signal_acc*)p, p += (size_t)ncol * sizeof(ns_signal_acc);
  s->above_thr = (double*)p, p += (size_t)ncol * sizeof(double);
  s->above = (long*)p, p += (size_t)ncol * sizeof(long);
  double* rings = (double*)p;
  p += (size_t)ncol * nring * sizeof(double);
  ns_settle_entry* entries = (ns_settle_entry*)p;
  p += 2 * (size_t)ncol * (size_t)max_steps * sizeof(ns_settle_entry);
  s->row = p;
  s->ncol = ncol;
  s->status = 1;
  s->fs_a = fs_a, s->window_s = window_s, s->step_fs = step_fs;
  s->speed = trajectory_speed(m, total, new_select(L));
  lua_pop(L, 1);
  lrun probe = {.rec = rec, .m = m};
  for (int c = 0; c < ncol; c++) {
    lua_rawgeti(L, cols, c + 1);
    const char* name = lua_tostring(L, -1);
    if (strcmp(name, "phase") == 0) s->view[c] = (colview){NULL, 0};
    else column_view(&probe, name, &s->view[c]);
    lua_pop(L, 1);
    ns_signal_acc_init(&s->acc[c], nring ? half : 0, nring ? rings + (size_t)c * nring : NULL, max_steps,
                       entries + (size_t)c * 2 * (size_t)max_steps, entries + ((size_t)c * 2 + 1) * (size_t)max_steps,
                       list_number(L, wa, c + 1, 0.0), list_number(L, wb, c + 1, 0.0));
    s->above_thr[c] = list_number(L, thr, c + 1, INFINITY);
  }
  /* the header line, written before the run starts */
  luaL_Buffer hb;
  luaL_buffinit(L, &hb);
  for (int c = 0; c < ncol; c++) {
    if (c) luaL_addchar(&hb, ',');
    lua_rawgeti(L, hdr, c + 1);
    luaL_addstring(&hb, lua_isstring(L, -1) ? lua_tostring(L, -1) : "?");
    lua_pop(L, 1);
  }
  luaL_addchar(&hb, '\n');
  luaL_pushresult(&hb);
  lua_insert(L, cols); /* the header string at cols, the block above */
  lua_replace(L, cols + 1);
  lua_settop(L, cols + 1);
  return s; /* the stack: ..., header, block */
}

static int l_simulate(lua_State* L)
{
  const ns_model* m = nslua_checkmodel(L, 1)->m;
  luaL_checktype(L, 2, LUA_TTABLE);
  lua_settop(L, 4); /* the optional parameters at 3, the options at 4, the blocks above */
  int what = NS_REC_SIGNALS, streamed = 0;
  if (!lua_isnil(L, 4)) {
    luaL_checktype(L, 4, LUA_TTABLE);
    lua_getfield(L, 4, "state");
    if (!lua_isnil(L, -1) && !lua_isboolean(L, -1)) luaL_argerror(L, 4, "options.state must be a boolean");
    if (lua_toboolean(L, -1)) what |= NS_REC_STATE;
    lua_pop(L, 1);
    lua_getfield(L, 4, "stream");
    streamed = !lua_isnil(L, -1);
    if (streamed && !lua_istable(L, -1)) luaL_argerror(L, 4, "options.stream must be a table");
    lua_pop(L, 1);
    if (streamed && (what & NS_REC_STATE)) luaL_argerror(L, 4, "a streamed run records no state");
    if (streamed && !lua_isnil(L, 3)) luaL_argerror(L, 4, "a streamed run has no sensitivities");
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
  size_t bytes = streamed ? ns_recording_chunk_bytes(m, what, STREAM_CHUNK) : ns_recording_bytes_with(m, what);
  lua_pushcfunction(L, new_block);
  lua_pushinteger(L, (lua_Integer)bytes);
  if (lua_pcall(L, 1, 1, 0) != LUA_OK) {
    lua_pushfstring(L,
                    "the recording of %d samples (%f s at %f Hz) needs %d MiB, more than the memory cap "
                    "leaves (--max-memory, NANOSTAGE_MAX_MEMORY); shorten the trajectory or lower solver.sample_rate",
                    (int)ns, T, fs, (int)(bytes >> 20) + 1);
    return lua_error(L);
  }
  int block = lua_gettop(L), fd = -1, header = 0;
  lstream* stream = NULL;
  const char* path = NULL;
  if (streamed) {
    ns_recording* rec = ns_recording_place_chunk(m, lua_touserdata(L, block), what, STREAM_CHUNK, stream_sink, NULL);
    lua_getfield(L, 4, "stream");
    int o = lua_gettop(L);
    lua_getfield(L, o, "temp");
    fd = nslua_temp_fd(L, lua_gettop(L), &path);
    stream = stream_setup(L, o, m, rec);
    header = lua_gettop(L) - 1;
    rec->sink_user = stream;
  }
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
  r->rec = streamed ? lua_touserdata(L, block) : ns_recording_place_with(m, lua_touserdata(L, block), what);
  if (stream) {
    r->stream = stream;
    lua_pushvalue(L, header + 1);
    lua_setiuservalue(L, -2, 2); /* and its stream's */
  }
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
  if (stream) { /* the CSV: from here to fclose nothing raises */
    int dfd = dup(fd);
    stream->f = dfd >= 0 ? fdopen(dfd, "w") : NULL;
    if (!stream->f && dfd >= 0) close(dfd);
    size_t hlen;
    const char* head = lua_tolstring(L, header, &hlen);
    if (!stream->f || fwrite(head, 1, hlen, stream->f) != hlen) stream->status = 0, stream->io_errno = errno;
  }
  if (np) { /* (never streamed) */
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
  if (stream) {
    if (stream->f && fclose(stream->f) != 0 && stream->status == 1) stream->status = 0, stream->io_errno = errno;
    stream->f = NULL;
    for (int c = 0; c < stream->ncol; c++) ns_signal_acc_finish(&stream->acc[c]);
    if (!r->status && stream->status != 1)
      r->status =
          ns_error_set(&d->err, stream->status == 2 ? NS_ECANCEL : NS_EINVAL, "timeseries.csv", NAN, "writing '%s': %s",
                       NSLUA_EXCERPT_OF(path), stream->status == 2 ? "interrupted" : strerror(stream->io_errno));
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

/* the run at i, which must hold its samples (not a streamed one) */
static lrun* nslua_checksamples(lua_State* L, int i)
{
  lrun* r = nslua_checkrun(L, i);
  if (r->stream)
    luaL_error(L, "a streamed run holds no samples (they were written to its timeseries.csv as they were produced)");
  return r;
}

static int l_run_gc(lua_State* L)
{
  lrun* r = luaL_checkudata(L, 1, RUN_MT);
  r->P = NULL, r->np = 0, r->de = NULL, r->stream = NULL; /* blocks of its user values */
  r->rec = NULL;                                          /* its block is the run's user value, collected with it */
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
  push_columns(L, r->m, r->rec);
  return 1;
}

/* the column names of a recording of m, in CSV order */
static void push_columns(lua_State* L, const ns_model* m, const ns_recording* rec)
{
  const struct {
    const ns_model* m;
    const ns_recording* rec;
  } run = {m, rec}, *r = &run;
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
}

/* run:column(name) → array of samples ("phase" gives phase names) */
static int l_run_column(lua_State* L)
{
  lrun* r = nslua_checksamples(L, 1);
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

/* a streamed run's accumulator of column name (NULL: not streamed, or no such column) */
static const ns_signal_acc* stream_acc(const lrun* r, const char* name)
{
  const lstream* s = r->stream;
  if (!s || strcmp(name, "t") == 0 || strcmp(name, "phase") == 0) return NULL;
  colview v;
  if (!column_view(r, name, &v)) return NULL;
  for (int c = 1; c < s->ncol; c++)
    if (s->view[c].p == v.p) return &s->acc[c];
  return NULL;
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
    const ns_signal_acc* acc = name ? stream_acc(r, name) : NULL;
    if (!name || (r->stream ? !acc : !nslua_run_column(r, name, buf)))
      return luaL_argerror(L, 2, lua_pushfstring(L, "no column named '%s'", name ? NSLUA_EXCERPT_OF(name) : "?"));
    ns_stats tab[NS_GROUP_COUNT];
    if (acc)
      for (int g = 0; g < NS_GROUP_COUNT; g++) ns_stats_acc_result(&acc->group[g], &tab[g]);
    else ns_metrics_table(buf, r->rec->phase, n, tab);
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
  lua_pushinteger(L, r->rec->first + r->rec->n), lua_setfield(L, -2, "samples");
  lua_pushstring(L, nslua_integrators[r->m->settings.integrator]), lua_setfield(L, -2, "integrator");
  return 1;
}

/* run:state(i) → the full state at sample i (1-based) */
static int l_run_state(lua_State* L)
{
  lrun* r = nslua_checksamples(L, 1);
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
  lrun* r = nslua_checksamples(L, 1);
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
   * line, all in Lua values (collected whatever raises); then the rows */
  colview* view = lua_newuserdatauv(L, ((size_t)ncol + 1) * sizeof(colview), 0);
  char* row = lua_newuserdatauv(L, row_bytes(ncol), 0);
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
  if (ok) {
    int w = write_rows(f, view, ncol, r->rec, 0, n, row);
    cancelled = w == 2, ok = w != 0;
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
  if (r->stream) { /* measured on the trajectory before the run (the same samples of x) */
    const lstream* s = r->stream;
    lua_pushinteger(L, s->n);
    if (s->n > 0) lua_pushnumber(L, s->t_first), lua_pushnumber(L, s->t_last);
    else lua_pushnil(L), lua_pushnil(L);
    if (isnan(s->speed)) lua_pushnil(L);
    else lua_pushnumber(L, s->speed);
    return 4;
  }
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

/* raises "a streamed run holds WHAT: simulate again with these" (printf's formats) */
static int stream_mismatch(lua_State* L, const char* fmt, ...)
{
  char what[512];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(what, sizeof what, fmt, ap);
  va_end(ap);
  return luaL_error(L, "a streamed run holds %s: simulate again with these", what);
}

/* pushes a streamed signal's metrics as nslua_push_signal_metrics does */
static void push_acc_metrics(lua_State* L, const ns_signal_acc* a, double fs)
{
  lua_createtable(L, 0, NS_GROUP_COUNT + 3);
  ns_stats st;
  for (int g = 0; g < NS_GROUP_COUNT; g++) {
    ns_stats_acc_result(&a->group[g], &st);
    nslua_push_stats(L, &st);
    lua_setfield(L, -2, ns_group_name((ns_group)g));
  }
  for (int k = 0; k < 2; k++) {
    if (a->m > 0) ns_stats_acc_result(k ? &a->msd : &a->ma, &st), nslua_push_stats(L, &st);
    else lua_createtable(L, 0, 1), lua_pushinteger(L, 0), lua_setfield(L, -2, "n");
    lua_setfield(L, -2, k ? "MSD" : "MA");
  }
  lua_createtable(L, a->nsettle, 0);
  for (int k = 0; k < a->nsettle; k++) {
    if (a->settle[k].count < 0) lua_pushboolean(L, 0);
    else lua_pushnumber(L, (double)a->settle[k].count / fs);
    lua_rawseti(L, -2, k + 1);
  }
  lua_setfield(L, -2, "settle");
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
  if (r->stream) {
    const lstream* s = r->stream;
    const ns_signal_acc* a = stream_acc(r, name);
    if (!a) {
      lua_pushnil(L);
      return 1;
    }
    if (fs != s->fs_a || w != s->window_s || sw != a->settle_w)
      return stream_mismatch(L,
                             "the metrics of the options it ran with (%.9g Hz, slit window %.9g s, settle window "
                             "%.3g), not of %.9g Hz, %.9g s, %.3g",
                             s->fs_a, s->window_s, a->settle_w, fs, w, sw);
    push_acc_metrics(L, a, fs);
    return 1;
  }
  double* x = column_copy(L, r, name);
  if (!x) {
    lua_pushnil(L);
    return 1;
  }
  nslua_push_signal_metrics(L, x, r->rec->phase, r->rec->n, fs, w, sw);
  return 1;
}

/* run:step_settling of a streamed run (the arguments checked at 2, 3, 4) */
static int stream_step_settling(lua_State* L, const lrun* r, int nn, double fs)
{
  const ns_signal_acc* first = NULL;
  for (int c = 0; c < nn; c++) {
    lua_rawgeti(L, 2, c + 1);
    const char* name = lua_tostring(L, -1);
    const ns_signal_acc* a = name ? stream_acc(r, name) : NULL;
    if (!a) return luaL_argerror(L, 2, lua_pushfstring(L, "no column named '%s'", name ? NSLUA_EXCERPT_OF(name) : "?"));
    if (list_number(L, 3, c + 1, NAN) != a->step_w || fs != r->stream->step_fs)
      return stream_mismatch(L, "the settling times of the windows it ran with (%s: %.3g at %.9g Hz)",
                             NSLUA_EXCERPT_OF(name), a->step_w, r->stream->step_fs);
    if (!first) first = a;
    lua_pop(L, 1);
  }
  int ns = first ? first->nstep : 0;
  lua_createtable(L, ns, 0);
  for (int k = 0; k < ns; k++) {
    lua_createtable(L, 0, 2 + nn);
    lua_pushnumber(L, first->step[k].t_end), lua_setfield(L, -2, "t_end");
    lua_pushnumber(L, first->step[k].t_window), lua_setfield(L, -2, "t_window");
    for (int c = 0; c < nn; c++) {
      lua_rawgeti(L, 2, c + 1);
      const ns_signal_acc* a = stream_acc(r, lua_tostring(L, -1));
      if (a->step[k].count < 0) lua_pushboolean(L, 0);
      else lua_pushnumber(L, (double)a->step[k].count / fs);
      lua_settable(L, -3);
    }
    lua_rawseti(L, -2, k + 1);
  }
  return 1;
}

/* run:count_above(name, threshold) → the samples of column name with |x| ≥
 * threshold (a streamed run: counted as it ran, for the threshold its
 * options gave) */
static int l_run_count_above(lua_State* L)
{
  lrun* r = nslua_checkrun(L, 1);
  const char* name = luaL_checkstring(L, 2);
  double thr = luaL_checknumber(L, 3);
  colview v;
  if (!column_view(r, name, &v) || strcmp(name, "t") == 0)
    return luaL_argerror(L, 2, lua_pushfstring(L, "no column named '%s'", NSLUA_EXCERPT_OF(name)));
  if (r->stream) {
    const lstream* s = r->stream;
    for (int c = 1; c < s->ncol; c++)
      if (s->view[c].p == v.p) {
        if (thr != s->above_thr[c])
          return stream_mismatch(L, "the count of |%s| >= %.17g, not >= %.17g", NSLUA_EXCERPT_OF(name), s->above_thr[c],
                                 thr);
        lua_pushinteger(L, s->above[c]);
        return 1;
      }
  }
  long k = 0;
  for (int i = 0; i < r->rec->n; i++) k += fabs(v.p[(size_t)i * v.stride]) >= thr;
  lua_pushinteger(L, k);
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
  if (r->stream) return stream_step_settling(L, r, nn, fs);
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
                                         {"count_above", l_run_count_above},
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
    if (lua_istable(L, -1)) {
      lua_pushcfunction(L, l_simulate), lua_setfield(L, -2, "simulate");
      lua_pushcfunction(L, l_model_scan_speed), lua_setfield(L, -2, "scan_speed");
    }
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  lua_pushcfunction(L, l_phase_names), lua_setfield(L, -2, "phase_names");
  lua_pushcfunction(L, l_format_number), lua_setfield(L, -2, "format_number");
}
