/* The Lua glue's internal interface: each part registers its functions into
 * the table on top of the stack (a part of nanostage.core, core.c). */
#ifndef NS_LUA_H
#define NS_LUA_H

#include <lauxlib.h>
#include <lua.h>

#include "ns_transient.h" /* ns_run_stats, ns_error: the run object */

void nslua_register_yaml(lua_State* L);      /* yaml.c: load_yaml */
void nslua_register_units(lua_State* L);     /* units.c: units_* */
void nslua_register_model(lua_State* L);     /* model.c: the model object */
void nslua_register_run(lua_State* L);       /* run.c: model:simulate, the run object, phase_names */
void nslua_register_linear(lua_State* L);    /* linear.c: model:linearize, model:modes, model:frf, solve */
void nslua_register_identity(lua_State* L);  /* identity.c: hash, versions */
void nslua_register_fs(lua_State* L);        /* fs.c: fs_* (directories, atomic writes) */
void nslua_register_fit(lua_State* L);       /* fit.c: fit_richards */
void nslua_register_orifice(lua_State* L);   /* orifice.c: orifice_curve */
void nslua_register_map(lua_State* L);       /* map.c: map */
void nslua_register_vibration(lua_State* L); /* vibration.c: vibration */
void nslua_register_bench(lua_State* L);     /* bench.c: bench_rhs */
void nslua_register_metrics(lua_State* L);   /* metrics.c: metrics_* (phase metrics on Lua arrays) */
void nslua_register_hdf5(lua_State* L);      /* hdf5.c: h5_write, h5_read (sweep results) */
void nslua_register_proc(lua_State* L);      /* proc.c: proc_* (worker processes, lock files) */
void nslua_register_plot(lua_State* L);      /* plot.c: plot (PLplot figures) */
void nslua_register_sandbox(lua_State* L);   /* sandbox.c: sandbox_call (a memory-capped call) */
void nslua_register_httpd(lua_State* L);     /* httpd.c: httpd (the GUI's loopback server) */
void nslua_register_sampling(lua_State* L);  /* sampling.c: rng, sobol, gauss_*, cholesky (GSL) */

/* Description readers of the generators (map.c, vibration.c): fill a map or a
 * vibration from the table at index idx (SI); 0, or −1 with a message pushed. */
struct ns_map;
struct ns_vibration;
int nslua_map_from_table(lua_State* L, int idx, struct ns_map* map);
int nslua_vibration_from_table(lua_State* L, int idx, struct ns_vibration* v);

/* Table readers of those bindings (fields.c), nil-safe: t[key] as a finite
 * number (def when absent; def NaN: required) or a whole number in [lo, hi]:
 * 0, or −1 with a message "<ctx>: '<key>' ..." pushed. nslua_get_array: the
 * finite numbers of the sequence at t (raw reads) in a fresh array of *n
 * (the caller frees), or NULL with a message pushed. */
int nslua_get_num(lua_State* L, int t, const char* ctx, const char* key, double def, double* out);
int nslua_get_whole(lua_State* L, int t, const char* ctx, const char* key, double def, lua_Integer lo, lua_Integer hi,
                    double* out);
double* nslua_get_array(lua_State* L, int t, const char* ctx, int* n);
/* the largest seed a description may give: every whole number up to it is a double */
#define NSLUA_MAX_SEED ((lua_Integer)1 << 53)

/* The model userdata (metatable MODEL_MT): closed (m == NULL) until built,
 * so __gc is always safe. description.c builds it, model.c gives it methods
 * (run.c adds simulate, linear.c the linear analysis). */
#define MODEL_MT "nanostage.model"
struct ns_model;
typedef struct lmodel {
  struct ns_model* m;
} lmodel;
/* The model at index i (raises when it is not one, or closed) (model.c). */
lmodel* nslua_checkmodel(lua_State* L, int i);
/* Pushes a kernel failure's message, kind, code, what and time (nil when it
 * does not apply), the fields of the glue's error object (nanostage.errors),
 * after a nil / false; returns how many values it pushed (model.c). */
int nslua_push_error(lua_State* L, int code, const ns_error* e);

void nslua_register_description(lua_State* L); /* description.c: model */

/* A run (run.c, metatable "nanostage.run") keeps its model alive through a
 * registry reference; a run with sensitivities also holds np parameters and
 * de[(i·np + k)·nsig + j] = ∂(signal j)/∂p_k at sample i (ns_sens_simulate). */
struct ns_recording;
struct ns_sens_param;
typedef struct lrun {
  struct ns_recording* rec;
  ns_run_stats st;
  int model_ref;
  const struct ns_model* m;
  int status;
  ns_error err;            /* the failure when status != 0 */
  struct ns_sens_param* P; /* the run's third user value's block; NULL without sensitivities */
  int np, nsig;
  double* de;             /* the run's second user value's block */
  struct lstream* stream; /* a streamed run's CSV and accumulators (run.c; its second user value); else NULL */
} lrun;
/* The run at index i (raises when closed or its model is); the samples of
 * its column name into buf (rec->n values), 0 when there is none (run.c). */
lrun* nslua_checkrun(lua_State* L, int i);
int nslua_run_column(const lrun* r, const char* name, double* buf);
/* sensitivity.c: the parameters at index idx ({{name, pbar, targets =
 * {{kind, object, comp, weight}...}}...}) resolved on m into *P, a Lua
 * block pushed on the stack (collected with it); returns their number (≥ 1)
 * or raises a Lua error naming the parameter and target. nslua_sens_methods adds the runs'
 * sensitivity methods to the table on top of the stack. */
int nslua_sens_params(lua_State* L, int idx, const struct ns_model* m, struct ns_sens_param** P);
void nslua_sens_methods(lua_State* L);
void nslua_register_laws(lua_State* L); /* description.c: load_eval, interferometer_eval */

/* Names shared by the description reader and the run objects (description.c). */
extern const char* const nslua_integrators[];  /* settings.integrator, NULL-terminated */
extern const char* const nslua_error_names[6]; /* e_x … e_thz */
extern const char* const nslua_dof_names[6];   /* x … thz */
extern const char* const nslua_servo_axes[3];  /* x, y, thz */

/* An input a message quotes: s itself, or its first NSLUA_EXCERPT bytes and
 * "..." copied into buf (core.c). */
#define NSLUA_EXCERPT 1024
typedef char nslua_excerpt_buf[NSLUA_EXCERPT + 4];
const char* nslua_excerpt(const char* s, nslua_excerpt_buf buf);
#define NSLUA_EXCERPT_OF(s) nslua_excerpt((s), (char[NSLUA_EXCERPT + 4]){0}) /* buffer of the block */

/* luaL_checkoption whose message quotes an excerpt of a wrong name (core.c) */
int nslua_checkoption(lua_State* L, int arg, const char* def, const char* const lst[]);

/* Pushes the statistics s as {n, min, max, maxabs, p2p, mean, std, rms},
 * leaving out those that are NaN (no samples) (metrics.c). */
struct ns_stats;
void nslua_push_stats(lua_State* L, const struct ns_stats* s);
/* Pushes the metrics of one signal x[0..n-1] with phase codes ph (metrics.c):
 * {Sca = stats, ..., AL (ns_metrics_table), MA, MSD (the statistics of the
 * finite moving average and std over window_s inside scan_work at fs_hz;
 * {n = 0} when that window is not defined), settle = {seconds | false, one a
 * step: the settling time of |x| into settle_window over the settle run that
 * follows the step, false without one or when it never settles}}. Raises
 * only when out of memory (its buffers are Lua userdata). */
void nslua_push_signal_metrics(lua_State* L, const double* x, const unsigned char* ph, int n, double fs_hz,
                               double window_s, double settle_window);
/* The scan speed of an ideal position x at times t: the median |Δx/Δt| over
 * pairs of consecutive scan_work samples; NaN when there is none. tmp holds n
 * doubles (metrics.c). */
double nslua_scan_speed(const double* t, const double* x, const unsigned char* ph, int n, double* tmp);
/* The upper median of v[0..n-1], and the value of rank r (0-based) among
 * them (both sort v); NaN for n = 0 or r out of range (metrics.c). */
double nslua_median(double* v, int n);
double nslua_rank(double* v, int n, int r);
/* Pushes an array of n numbers (model.c). */
void nslua_push_array(lua_State* L, const double* x, int n);

/* The host's cancel flag (set by SIGINT); runs check it between steps. */
void nslua_set_cancel(volatile int* flag);
/* Whether the host's cancel flag is set (run.c); long C loops check it. */
int nslua_cancelled(void);
/* The host's pending interrupt: take(L) pushes its message ("interrupted",
 * "time limit ... exceeded") and clears it, so the host's count hook does not
 * raise it again, or returns 0 when none is pending. nslua_take_interrupt
 * pushes and returns that message (default "interrupted"), for C functions
 * that stop on the cancel flag and return nil, message; nslua_raise_interrupt
 * raises it at the calling Lua function's position (proc_wait). */
void nslua_set_interrupt(int (*take)(lua_State* L));
const char* nslua_take_interrupt(lua_State* L);
int nslua_raise_interrupt(lua_State* L);

/* Whether process pid is running: it exists (or is not ours to signal) and
 * is not a zombie (proc.c). */
int nslua_process_alive(long pid);

/* Temporary files beside their target, committed by rename (fs.c; the one
 * atomic writer, core.fs_temp documents the scheme). nslua_temp_new pushes
 * the temporary (returns 1) or nil, message (returns 2); nslua_temp_fd gives
 * the open descriptor of the temporary at idx (raises when it is closed) and
 * its target path; nslua_temp_commit pushes what temp:commit() returns;
 * nslua_temp_discard removes the temporary. */
#define TEMP_MT "nanostage.tempfile"
int nslua_temp_new(lua_State* L, const char* path);
int nslua_temp_fd(lua_State* L, int idx, const char** target);
int nslua_temp_commit(lua_State* L, int idx);
void nslua_temp_discard(lua_State* L, int idx);

/* Makes the nanostage package of the installation at prefix loadable in L
 * (standard libraries open): package.path starts with prefix/share/lua/5.4,
 * package.path and package.cpath keep only absolute entries (the working
 * directory is never searched), nanostage.core is preloaded. For hosts that
 * embed Lua (the nanostage program, the fuzz targets); raises on out of memory. */
void nslua_open_package(lua_State* L, const char* prefix);

/* luaopen for "nanostage.core" (core.c): every function of the parts units,
 * laws, metrics (pure: no file, no process), yaml, model, fit, fs, proc,
 * plot, bench, sandbox in one table, and each part's own table in core.parts (the
 * template sandbox hands out the pure ones). */
int luaopen_nanostage_core(lua_State* L);

#endif
