/* The model description (docs/MODEL.md §9, docs/DUMP.md) read into a kernel model:
 * bodies, markers, surfaces with their maps, elements, the ground's vibration,
 * sensors, servo, trajectory and settings — every entry checked, every error a
 * Lua error naming the entry; and the readers' own uses (core.load_eval,
 * core.interferometer_eval). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ns_elements.h"
#include "ns_lua.h"
#include "ns_sim.h"
#include "ns_vibration.h"

/* ---- reading the description table --------------------------------------- */

/* the description path of the value being read, for messages */
typedef struct dpath {
  const char* section;
  int index;
  const char* name;
} dpath;

static int fail(lua_State* L, const dpath* p, const char* key, const char* what)
{
  if (p->name) return luaL_error(L, "model description: %s '%s': %s: %s", p->section, p->name, key, what);
  return luaL_error(L, "model description: %s[%d]: %s: %s", p->section, p->index, key, what);
}

/* number field; def = NAN means required */
static double getnum(lua_State* L, int t, const char* key, double def, const dpath* p)
{
  lua_getfield(L, t, key);
  double v = def;
  if (lua_isnil(L, -1)) {
    if (isnan(def)) fail(L, p, key, "missing number");
  } else if (!lua_isnumber(L, -1)) {
    fail(L, p, key, lua_pushfstring(L, "expected a number, got %s", luaL_typename(L, -1)));
  } else {
    v = lua_tonumber(L, -1);
    if (!isfinite(v)) fail(L, p, key, "must be finite");
  }
  lua_pop(L, 1);
  return v;
}

/* string field; def = NULL means required (the string stays valid while the
 * description table lives) */
static const char* getstr(lua_State* L, int t, const char* key, const char* def, const dpath* p)
{
  lua_getfield(L, t, key);
  const char* s = def;
  if (lua_isnil(L, -1)) {
    if (!def) fail(L, p, key, "missing string");
  } else if (lua_type(L, -1) != LUA_TSTRING) {
    fail(L, p, key, lua_pushfstring(L, "expected a string, got %s", luaL_typename(L, -1)));
  } else {
    s = lua_tostring(L, -1);
  }
  lua_pop(L, 1);
  return s;
}

/* array field of exactly n numbers (or, with n2 > 0, of n2 numbers); returns
 * the count read, 0 when absent and optional */
static int getvec(lua_State* L, int t, const char* key, double* out, int n, int n2, int required, const dpath* p)
{
  lua_getfield(L, t, key);
  if (lua_isnil(L, -1) && !required) {
    lua_pop(L, 1);
    return 0;
  }
  if (!lua_istable(L, -1)) fail(L, p, key, lua_pushfstring(L, "expected a list of %d numbers", n));
  int len = (int)luaL_len(L, -1);
  if (len != n && !(n2 > 0 && len == n2))
    fail(L, p, key,
         n2 > 0 ? lua_pushfstring(L, "expected %d or %d numbers, got %d", n, n2, len)
                : lua_pushfstring(L, "expected %d numbers, got %d", n, len));
  for (int i = 0; i < len; i++) {
    lua_rawgeti(L, -1, i + 1);
    if (!lua_isnumber(L, -1)) fail(L, p, key, lua_pushfstring(L, "item %d is not a number", i + 1));
    out[i] = lua_tonumber(L, -1);
    if (!isfinite(out[i])) fail(L, p, key, lua_pushfstring(L, "item %d is not finite", i + 1));
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  return len;
}

static int option(lua_State* L, const char* s, const char* const* names, const char* key, const dpath* p)
{
  for (int i = 0; names[i]; i++)
    if (strcmp(s, names[i]) == 0) return i;
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  luaL_addstring(&b, "expected one of");
  for (int i = 0; names[i]; i++) {
    luaL_addstring(&b, i ? ", " : " ");
    luaL_addstring(&b, names[i]);
  }
  lua_pushfstring(L, "; got '%s'", NSLUA_EXCERPT_OF(s));
  luaL_addvalue(&b);
  luaL_pushresult(&b);
  return fail(L, p, key, lua_tostring(L, -1));
}

static int body_ref(lua_State* L, const ns_model* m, const char* name, const char* key, const dpath* p)
{
  int b = ns_model_find_body(m, name);
  if (b < NS_GROUND) fail(L, p, key, lua_pushfstring(L, "no body named '%s'", NSLUA_EXCERPT_OF(name)));
  return b;
}

static int marker_ref(lua_State* L, const ns_model* m, const char* name, const char* key, const dpath* p)
{
  int k = ns_model_find_marker(m, name);
  if (k < 0) fail(L, p, key, lua_pushfstring(L, "no marker named '%s'", NSLUA_EXCERPT_OF(name)));
  return k;
}

static void check_rc(lua_State* L, int rc, const ns_error* err)
{
  if (rc < 0) luaL_error(L, "model description: %s", err->msg);
}

/* iterates the array field `key` of the description at index 1, calling fn
 * with the item on top of the stack */
static void each(lua_State* L, const char* key, ns_model* m,
                 void (*fn)(lua_State* L, ns_model* m, int t, const dpath* p))
{
  lua_getfield(L, 1, key);
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    return;
  }
  luaL_checktype(L, -1, LUA_TTABLE);
  int n = (int)luaL_len(L, -1);
  for (int i = 1; i <= n; i++) {
    lua_rawgeti(L, -1, i);
    if (!lua_istable(L, -1)) luaL_error(L, "model description: %s[%d]: expected a table", key, i);
    dpath p = {key, i, NULL};
    lua_getfield(L, -1, "name");
    p.name = lua_tostring(L, -1);
    lua_pop(L, 1);
    fn(L, m, lua_gettop(L), &p);
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
}

static void read_pose(lua_State* L, int t, ns_pose* T, const dpath* p)
{
  ns_pose_identity(T);
  getvec(L, t, "p", T->p, 3, 0, 0, p);
  double R[9];
  if (getvec(L, t, "R", R, 9, 0, 0, p)) memcpy(T->R, R, sizeof R);
}

static void add_body(lua_State* L, ns_model* m, int t, const dpath* p)
{
  ns_error err;
  double J[9] = {0}, r0[3];
  int nJ = getvec(L, t, "inertia", J, 3, 9, 1, p);
  if (nJ == 3) {
    double d[3] = {J[0], J[1], J[2]};
    memset(J, 0, sizeof J);
    J[0] = d[0], J[4] = d[1], J[8] = d[2];
  }
  getvec(L, t, "r0", r0, 3, 0, 1, p);
  const char* rides = getstr(L, t, "rides", "", p);
  int mask = 0;
  for (const char* c = rides; *c; c++) {
    if (*c == 'x') mask |= NS_RIDES_X;
    else if (*c == 'y') mask |= NS_RIDES_Y;
    else fail(L, p, "rides", "expected a combination of 'x' and 'y'");
  }
  check_rc(L, ns_model_add_body(m, getstr(L, t, "name", NULL, p), getnum(L, t, "mass", NAN, p), J, r0, mask, &err),
           &err);
}

static void add_marker(lua_State* L, ns_model* m, int t, const dpath* p)
{
  ns_error err;
  ns_pose T;
  read_pose(L, t, &T, p);
  int b = body_ref(L, m, getstr(L, t, "body", NULL, p), "body", p);
  check_rc(L, ns_model_add_marker(m, getstr(L, t, "name", NULL, p), b, &T, &err), &err);
}

static void add_surface(lua_State* L, ns_model* m, int t, const dpath* p)
{
  ns_error err;
  double o[3], u[3], n[3];
  getvec(L, t, "o", o, 3, 0, 1, p);
  getvec(L, t, "u", u, 3, 0, 1, p);
  getvec(L, t, "n", n, 3, 0, 1, p);
  int b = body_ref(L, m, getstr(L, t, "body", NULL, p), "body", p);
  int k = ns_model_add_surface(m, getstr(L, t, "name", NULL, p), b, o, u, n, &err);
  check_rc(L, k, &err);
  /* the flatness-error map e(u, v) of the surface (docs/MODEL.md §4.4) */
  if (lua_getfield(L, t, "map") == LUA_TTABLE) {
    ns_map map = {0};
    if (nslua_map_from_table(L, -1, &map)) fail(L, p, "map", lua_tostring(L, -1));
    check_rc(L, ns_model_set_surface_map(m, k, &map, &err), &err);
  }
  lua_pop(L, 1);
}

/* the foundation vibration of the ground (docs/MODEL.md §4.3), owned by the model */
static void read_ground(lua_State* L, ns_model* m)
{
  if (lua_getfield(L, 1, "ground") == LUA_TTABLE) {
    int t = lua_gettop(L);
    ns_vibration* scratch = lua_newuserdatauv(L, sizeof *scratch, 0); /* collected if reading fails */
    memset(scratch, 0, sizeof *scratch);
    if (nslua_vibration_from_table(L, t, scratch)) luaL_error(L, "model description: ground: %s", lua_tostring(L, -1));
    ns_vibration* v = malloc(sizeof *v);
    if (!v) luaL_error(L, "out of memory for the ground vibration");
    *v = *scratch;
    ns_error err;
    check_rc(L, ns_model_set_vibration(m, v, &err), &err);
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
}

static void read_load(lua_State* L, int t, ns_load_model* ld, const dpath* p)
{
  static const char* const kinds[] = {"richards", "linear", "table", NULL};
  lua_getfield(L, t, "load");
  if (!lua_istable(L, -1)) fail(L, p, "load", "expected a load-model table");
  int lt = lua_gettop(L);
  ld->kind = (ns_load_kind)option(L, getstr(L, lt, "kind", NULL, p), kinds, "load.kind", p);
  if (ld->kind == NS_LOAD_RICHARDS) {
    ld->a_N = getnum(L, lt, "a", NAN, p);
    ld->b = getnum(L, lt, "b", NAN, p);
    ld->c = getnum(L, lt, "c", NAN, p);
    ld->d = getnum(L, lt, "d", NAN, p);
    ld->h_unit_m = getnum(L, lt, "h_unit", 1e-6, p);
  } else if (ld->kind == NS_LOAD_LINEAR) {
    ld->f0_N = getnum(L, lt, "f0", NAN, p);
    ld->k0_Npm = getnum(L, lt, "k0", NAN, p);
    ld->hr_m = getnum(L, lt, "hr", NAN, p);
  } else {
    lua_getfield(L, lt, "h");
    int n = lua_istable(L, -1) ? (int)luaL_len(L, -1) : 0;
    lua_pop(L, 1);
    if (n < 2 || n > NS_TABLE_MAX) fail(L, p, "load.h", lua_pushfstring(L, "expected 2 to %d gaps", NS_TABLE_MAX));
    ld->n = n;
    getvec(L, lt, "h", ld->h_m, n, 0, 1, p);
    getvec(L, lt, "F", ld->F_N, n, 0, 1, p);
  }
  lua_pop(L, 1);
}

/* The element readers: one per kind, from the description's element table t
 * (docs/DUMP.md) to the kind's constructor. Each returns the constructor's status. */
typedef int (*element_reader)(lua_State* L, ns_model* m, int t, const char* name, const dpath* p, ns_error* err);

static int read_gravity(lua_State* L, ns_model* m, int t, const char* name, const dpath* p, ns_error* err)
{
  int b = body_ref(L, m, getstr(L, t, "body", NULL, p), "body", p);
  return ns_model_add_element(m, &ns_gravity_ops, name, b, NS_GROUND, NULL, err);
}

static int read_pad(lua_State* L, ns_model* m, int t, const char* name, const dpath* p, ns_error* err)
{
  static const char* const pre[] = {"none", "constant", "magnet", NULL};
  static const char* const dirs[] = {"nominal", "surface", NULL};
  ns_pad_params pp;
  memset(&pp, 0, sizeof pp);
  pp.marker = marker_ref(L, m, getstr(L, t, "marker", NULL, p), "marker", p);
  pp.surface = -1;
  const char* sname = getstr(L, t, "surface", NULL, p);
  for (int i = 0; i < m->nsurface; i++)
    if (strcmp(m->surface[i].name, sname) == 0) pp.surface = i;
  if (pp.surface < 0) fail(L, p, "surface", lua_pushfstring(L, "no surface named '%s'", NSLUA_EXCERPT_OF(sname)));
  read_load(L, t, &pp.load, p);
  lua_getfield(L, t, "preload");
  if (lua_istable(L, -1)) {
    int pt = lua_gettop(L);
    pp.preload = (ns_preload_kind)option(L, getstr(L, pt, "kind", "none", p), pre, "preload.kind", p);
    pp.P0_N = getnum(L, pt, "P0", 0.0, p);
    pp.gm_m = getnum(L, pt, "gm", 0.0, p);
  }
  lua_pop(L, 1);
  pp.c_Nspm = getnum(L, t, "c", 0.0, p);
  pp.h0_m = getnum(L, t, "h0", NAN, p);
  pp.hmin_m = getnum(L, t, "hmin", 0.5e-6, p);
  pp.direction = (ns_pad_direction)option(L, getstr(L, t, "direction", "nominal", p), dirs, "direction", p);
  return ns_add_pad(m, name, &pp, err);
}

static int read_bushing(lua_State* L, ns_model* m, int t, const char* name, const dpath* p, ns_error* err)
{
  ns_bushing_params bp;
  memset(&bp, 0, sizeof bp);
  bp.marker_a = marker_ref(L, m, getstr(L, t, "marker_a", NULL, p), "marker_a", p);
  bp.marker_b = marker_ref(L, m, getstr(L, t, "marker_b", NULL, p), "marker_b", p);
  double K[36], C[36] = {0};
  int nk = getvec(L, t, "K", K, 6, 36, 1, p), nc = getvec(L, t, "C", C, 6, 36, 0, p);
  for (int i = 0; i < 6; i++) {
    if (nk == 6) bp.K[7 * i] = K[i];
    if (nc == 6) bp.C[7 * i] = C[i];
  }
  if (nk == 36) memcpy(bp.K, K, sizeof K);
  if (nc == 36) memcpy(bp.C, C, sizeof C);
  getvec(L, t, "W0", bp.W0, 6, 0, 0, p);
  return ns_add_bushing(m, name, &bp, err);
}

static int read_actuator(lua_State* L, ns_model* m, int t, const char* name, const dpath* p, ns_error* err)
{
  static const char* const axes[] = {"x", "y", NULL};
  static const char* const src[] = {"assign", "constant", NULL};
  ns_actuator_params ap;
  memset(&ap, 0, sizeof ap);
  ap.marker = marker_ref(L, m, getstr(L, t, "marker", NULL, p), "marker", p);
  ap.stator = body_ref(L, m, getstr(L, t, "stator", NULL, p), "stator", p);
  getvec(L, t, "dir", ap.dir, 3, 0, 1, p);
  ap.axis = option(L, getstr(L, t, "axis", NULL, p), axes, "axis", p);
  ap.source = (ns_act_source)option(L, getstr(L, t, "source", "assign", p), src, "source", p);
  ap.constant_N = getnum(L, t, "force", 0.0, p);
  ap.limit_N = getnum(L, t, "limit", 0.0, p);
  return ns_add_actuator(m, name, &ap, err);
}

/* the element kinds of a description: kind name → reader (a new kind: its
 * reader above and one row here) */
static const struct {
  const char* kind;
  element_reader read;
} element_kinds[] = {
    {"gravity", read_gravity},
    {"pad", read_pad},
    {"bushing", read_bushing},
    {"actuator", read_actuator},
};
#define NKINDS (sizeof element_kinds / sizeof element_kinds[0])

static void add_element(lua_State* L, ns_model* m, int t, const dpath* p)
{
  ns_error err;
  const char* name = getstr(L, t, "name", NULL, p);
  const char* kind = getstr(L, t, "kind", NULL, p);
  const char* names[NKINDS + 1] = {NULL};
  for (size_t i = 0; i < NKINDS; i++) {
    if (strcmp(kind, element_kinds[i].kind) == 0) {
      check_rc(L, element_kinds[i].read(L, m, t, name, p, &err), &err);
      return;
    }
    names[i] = element_kinds[i].kind;
  }
  option(L, kind, names, "kind", p); /* raises: "expected one of gravity, pad, …" */
}

static void read_trajectory(lua_State* L, ns_model* m)
{
  static const char* const kinds[] = {"move", "dwell", NULL};
  static const char* const axes[] = {"x", "y", NULL};
  static const char* const roles[] = {"scan", "step", NULL};
  ns_segment seg[NS_TRAJ_MAX_SEGMENTS];
  ns_error err;
  lua_getfield(L, 1, "trajectory");
  if (!lua_istable(L, -1)) luaL_error(L, "model description: trajectory: expected a table of segments");
  int tt = lua_gettop(L);
  dpath tp = {"trajectory", 0, NULL};
  double t_pe = getnum(L, tt, "t_pe", 0.5, &tp);
  lua_getfield(L, tt, "segments");
  if (!lua_istable(L, -1)) luaL_error(L, "model description: trajectory.segments: expected a list");
  int n = (int)luaL_len(L, -1);
  if (n > NS_TRAJ_MAX_SEGMENTS)
    luaL_error(L, "model description: trajectory: more than %d segments", NS_TRAJ_MAX_SEGMENTS);
  for (int i = 0; i < n; i++) {
    lua_rawgeti(L, -1, i + 1);
    int st = lua_gettop(L);
    dpath p = {"trajectory.segments", i + 1, NULL};
    if (!lua_istable(L, st)) luaL_error(L, "model description: trajectory.segments[%d]: expected a table", i + 1);
    memset(&seg[i], 0, sizeof seg[i]);
    seg[i].kind = option(L, getstr(L, st, "kind", NULL, &p), kinds, "kind", &p) ? NS_SEG_DWELL : NS_SEG_MOVE;
    if (seg[i].kind == NS_SEG_MOVE) {
      seg[i].axis = option(L, getstr(L, st, "axis", NULL, &p), axes, "axis", &p);
      seg[i].distance_m = getnum(L, st, "distance", NAN, &p);
      seg[i].vmax = getnum(L, st, "vmax", NAN, &p);
      seg[i].amax = getnum(L, st, "amax", NAN, &p);
      seg[i].jmax = getnum(L, st, "jmax", 0.0, &p);
      seg[i].role = option(L, getstr(L, st, "role", "scan", &p), roles, "role", &p) ? NS_ROLE_STEP : NS_ROLE_SCAN;
    } else {
      seg[i].duration_s = getnum(L, st, "duration", NAN, &p);
    }
    lua_pop(L, 1);
  }
  lua_pop(L, 2);
  ns_trajectory* tr = lua_newuserdatauv(L, sizeof *tr, 0); /* scratch, collected */
  if (ns_trajectory_build(tr, seg, n, t_pe, &err)) luaL_error(L, "model description: trajectory: %s", err.msg);
  check_rc(L, ns_model_set_trajectory(m, tr, &err), &err);
  lua_pop(L, 1);
}

const char* const nslua_integrators[] = {"bdf_dense", "bdf_klu", "adams", "erk", "auto", "bdf", "erk8", NULL};

static void read_settings(lua_State* L, ns_model* m)
{
  lua_getfield(L, 1, "settings");
  if (lua_istable(L, -1)) {
    int t = lua_gettop(L);
    dpath p = {"settings", 0, "solver"};
    ns_settings set = m->settings, *s = &set;
    s->integrator = (ns_integrator)option(L, getstr(L, t, "integrator", nslua_integrators[s->integrator], &p),
                                          nslua_integrators, "integrator", &p);
    s->rtol = getnum(L, t, "rtol", s->rtol, &p);
    s->atol_pos_m = getnum(L, t, "atol_pos", s->atol_pos_m, &p);
    s->atol_ang_rad = getnum(L, t, "atol_ang", s->atol_ang_rad, &p);
    s->atol_vel_mps = getnum(L, t, "atol_vel", s->atol_vel_mps, &p);
    s->atol_omega_radps = getnum(L, t, "atol_omega", s->atol_omega_radps, &p);
    s->sample_rate_hz = getnum(L, t, "sample_rate", s->sample_rate_hz, &p);
    s->max_step_s = getnum(L, t, "max_step", s->max_step_s, &p);
    s->max_steps = (long)getnum(L, t, "max_steps", (double)s->max_steps, &p);
    s->eq_ftol_N = getnum(L, t, "eq_ftol", s->eq_ftol_N, &p);
    static const char* const maps[] = {"tabulated", "direct", NULL};
    s->direct_maps = option(L, getstr(L, t, "maps", maps[s->direct_maps ? 1 : 0], &p), maps, "maps", &p);
    static const char* const jac[] = {"differences", "analytic", NULL};
    s->analytic_jacobian = option(L, getstr(L, t, "jacobian", jac[s->analytic_jacobian], &p), jac, "jacobian", &p);
    ns_error err;
    check_rc(L, ns_model_set_settings(m, s, &err), &err);
  }
  lua_pop(L, 1);
}

/* ---- servo (docs/MODEL.md §4.5, docs/SERVO.md) ---------------------------------- */

const char* const nslua_servo_axes[3] = {"x", "y", "thz"};

/* the description's `servo` section: {mode, rate, measured, axes = {x = {...},
 * y = {...}, thz = {...}}}, each axis {bandwidth, phase_margin,
 * integrator_ratio} (the gain rule) or {kp, ki, kd, tau}, and bound */
static void read_servo(lua_State* L, ns_model* m)
{
  static const char* const modes[] = {"none", "continuous", "sampled", NULL};
  static const char* const sources[] = {"interferometers", "true_pose", NULL};
  lua_getfield(L, 1, "servo");
  if (lua_istable(L, -1)) {
    int t = lua_gettop(L);
    dpath p = {"servo", 0, "servo"};
    ns_servo servo = {0}, *sv = &servo;
    sv->mode = (ns_servo_mode)option(L, getstr(L, t, "mode", "continuous", &p), modes, "mode", &p);
    sv->source = (ns_servo_source)option(L, getstr(L, t, "measured", "interferometers", &p), sources, "measured", &p);
    sv->rate_hz = getnum(L, t, "rate", 0.0, &p);
    lua_getfield(L, t, "axes");
    if (!lua_istable(L, -1)) fail(L, &p, "axes", "expected a table {x = {...}, y = {...}, thz = {...}}");
    int at = lua_gettop(L);
    for (int a = 0; a < 3; a++) {
      lua_getfield(L, at, nslua_servo_axes[a]);
      if (lua_istable(L, -1)) {
        int xt = lua_gettop(L);
        dpath ap = {"servo.axes", 0, nslua_servo_axes[a]};
        ns_servo_axis* x = &sv->axis[a];
        x->on = 1;
        x->bandwidth_hz = getnum(L, xt, "bandwidth", 0.0, &ap);
        x->phase_margin_rad = getnum(L, xt, "phase_margin", 45.0 * NS_PI / 180.0, &ap);
        x->integrator_ratio = getnum(L, xt, "integrator_ratio", 10.0, &ap);
        double need = x->bandwidth_hz > 0 ? 0.0 : NAN; /* explicit gains are required without a bandwidth */
        x->kp = getnum(L, xt, "kp", need, &ap);
        x->ki = getnum(L, xt, "ki", 0.0, &ap);
        x->kd = getnum(L, xt, "kd", 0.0, &ap);
        x->tau_s = getnum(L, xt, "tau", 0.0, &ap);
        x->bound = getnum(L, xt, "bound", 0.0, &ap);
        lua_getfield(L, xt, "notches");
        if (lua_istable(L, -1)) {
          int nt = lua_gettop(L), nn = (int)luaL_len(L, nt);
          if (nn > NS_SERVO_NOTCH_MAX)
            fail(L, &ap, "notches", lua_pushfstring(L, "at most %d notches", NS_SERVO_NOTCH_MAX));
          for (int i = 0; i < nn; i++) {
            lua_rawgeti(L, nt, i + 1);
            if (!lua_istable(L, -1)) fail(L, &ap, "notches", "expected a list of {frequency, zeta_z, zeta_p}");
            int it = lua_gettop(L);
            x->notch[i].f_hz = getnum(L, it, "frequency", NAN, &ap);
            x->notch[i].zeta_z = getnum(L, it, "zeta_z", NAN, &ap);
            x->notch[i].zeta_p = getnum(L, it, "zeta_p", NAN, &ap);
            lua_pop(L, 1);
          }
          x->nnotch = nn;
        } else if (!lua_isnil(L, -1)) {
          fail(L, &ap, "notches", "expected a list of {frequency, zeta_z, zeta_p}");
        }
        lua_pop(L, 1);
      } else if (!lua_isnil(L, -1)) {
        dpath ap = {"servo.axes", 0, "servo"};
        fail(L, &ap, nslua_servo_axes[a], "expected a table of gains or a bandwidth");
      }
      lua_pop(L, 1);
    }
    lua_pop(L, 1);
    ns_error err;
    check_rc(L, ns_model_set_servo(m, sv, &err), &err);
  } else if (!lua_isnil(L, -1)) {
    luaL_error(L, "model description: servo: expected a table");
  }
  lua_pop(L, 1);
}

/* ---- sensors (docs/MODEL.md §3): interferometers and the displacement solver ---- */

const char* const nslua_dof_names[6] = {"x", "y", "z", "thx", "thy", "thz"};
const char* const nslua_error_names[6] = {"e_x", "e_y", "e_z", "e_thx", "e_thy", "e_thz"};

/* the pose sub-table `key` ({p = {3}, R = {9}, row-major}) of table t; identity
 * when absent; R must be a rotation */
static void read_subpose(lua_State* L, int t, const char* key, ns_pose* T, const dpath* p)
{
  ns_pose_identity(T);
  lua_getfield(L, t, key);
  if (!lua_isnil(L, -1)) {
    if (!lua_istable(L, -1)) fail(L, p, key, "expected a pose table {p = {x, y, z}, R = {9 numbers, row-major}}");
    read_pose(L, lua_gettop(L), T, p);
    double RtR[9], c[3];
    const double* R = T->R;
    ns_m3_tmul(RtR, R, R);
    ns_v3_cross(c, R, R + 3); /* row 0 × row 1 = row 2 for a rotation */
    for (int i = 0; i < 9; i++)
      if (fabs(RtR[i] - (i % 4 == 0 ? 1.0 : 0.0)) > 1e-9 || ns_v3_dot(c, R + 6) < 0)
        fail(L, p, key, "R is not a rotation matrix (orthonormal, determinant +1)");
  }
  lua_pop(L, 1);
}

/* a channel name must not shadow another run column */
static int reserved_column(const char* s)
{
  return !strcmp(s, "t") || !strcmp(s, "phase") || !strcmp(s, "x") || !strcmp(s, "y") || !strncmp(s, "e_", 2) ||
         !strncmp(s, "m_", 2) || !strncmp(s, "F_", 2) || !strncmp(s, "u_", 2) || !strncmp(s, "te_", 3);
}

/* one channel of the table at index t into ch (optics, sub-frames, mirror extent) */
static void read_channel(lua_State* L, int t, ns_ifm_channel* ch, double half_x, double half_y, const char* def_name,
                         const dpath* p)
{
  ns_error err;
  memset(ch, 0, sizeof *ch);
  const char* name = getstr(L, t, "name", def_name, p);
  if (strlen(name) >= NS_IFM_NAME_MAX)
    fail(L, p, "name", lua_pushfstring(L, "at most %d characters", NS_IFM_NAME_MAX - 1));
  if (reserved_column(name))
    fail(L, p, "name", "a channel may not be named t, phase, x, y or start with e_, m_ or F_ (run columns)");
  if (ns_fm_init(&ch->fm, name, getnum(L, t, "L_n", NAN, p), getnum(L, t, "x_A", 0.0, p), getnum(L, t, "y_A", 0.0, p),
                 &err))
    fail(L, p, "L_n", err.msg);
  ch->fm.half_x = getnum(L, t, "half_x", half_x, p);
  ch->fm.half_y = getnum(L, t, "half_y", half_y, p);
  if (ch->fm.half_x < 0 || ch->fm.half_y < 0) fail(L, p, "half_x", "mirror half-extents must be >= 0 (0: unbounded)");
  ch->fm.e0 = getnum(L, t, "e0", 0.0, p);
  read_subpose(L, t, "sub", &ch->I_Ik, p);
  read_subpose(L, t, "mirror_sub", &ch->M_Mk, p);
}

/* sensors.interferometers[i] */
static void add_interferometer(lua_State* L, ns_model* m, int t, const dpath* p)
{
  ns_error err;
  ns_ifm ifm;
  const char* name = getstr(L, t, "name", NULL, p);
  if (strlen(name) >= NS_IFM_NAME_MAX)
    fail(L, p, "name", lua_pushfstring(L, "at most %d characters", NS_IFM_NAME_MAX - 1));
  /* the channel names first, so that every later message can name them */
  lua_getfield(L, t, "channels");
  if (!lua_istable(L, -1) || luaL_len(L, -1) < 1) fail(L, p, "channels", "expected a list of one or more channels");
  int ct = lua_gettop(L), nch = (int)luaL_len(L, ct);
  if (nch > NS_IFM_MAX_CHANNELS) fail(L, p, "channels", lua_pushfstring(L, "at most %d channels", NS_IFM_MAX_CHANNELS));
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  for (int k = 1; k <= nch; k++) {
    lua_rawgeti(L, ct, k);
    lua_getfield(L, -1, "name");
    lua_pushfstring(L, "%s'%s'", k > 1 ? ", " : "", lua_isstring(L, -1) ? lua_tostring(L, -1) : "?");
    lua_remove(L, -2), lua_remove(L, -2);
    luaL_addvalue(&b);
  }
  luaL_pushresult(&b);
  const char* chans = lua_tostring(L, -1);
  dpath pi = {"sensors.interferometers", p->index, name};
  /* the bodies, by name, with the channels they carry in the message */
  const char* bn = getstr(L, t, "body", NULL, &pi);
  int body = ns_model_find_body(m, bn);
  if (body < NS_GROUND)
    luaL_error(L, "model description: sensors.interferometers '%s' (channels %s): body: no body named '%s'", name,
               chans, bn);
  ns_pose body_I;
  read_subpose(L, t, "pose", &body_I, &pi);
  lua_getfield(L, t, "mirror");
  if (!lua_istable(L, -1)) fail(L, &pi, "mirror", "expected a table {body = ..., pose = {p, R}}");
  int mt = lua_gettop(L);
  ns_mirror mir;
  const char* mbn = getstr(L, mt, "body", NULL, &pi);
  mir.body = ns_model_find_body(m, mbn);
  if (mir.body < NS_GROUND)
    luaL_error(L, "model description: sensors.interferometers '%s' (channels %s): mirror.body: no body named '%s'",
               name, chans, mbn);
  read_subpose(L, mt, "pose", &mir.body_M, &pi);
  double hx = getnum(L, mt, "half_x", 0.0, &pi), hy = getnum(L, mt, "half_y", 0.0, &pi);
  lua_pop(L, 1);
  if (ns_ifm_init(&ifm, name, body, &body_I, &mir, &err)) fail(L, &pi, "name", err.msg);
  for (int k = 1; k <= nch; k++) {
    lua_rawgeti(L, ct, k);
    if (!lua_istable(L, -1)) fail(L, &pi, "channels", lua_pushfstring(L, "item %d is not a table", k));
    lua_getfield(L, -1, "name");
    const char* cname = lua_tostring(L, -1);
    lua_pop(L, 1);
    dpath pc = {lua_pushfstring(L, "sensors.interferometers '%s' channel", name), k, cname};
    lua_insert(L, -2); /* keep the label below the channel table */
    ns_ifm_channel ch;
    read_channel(L, lua_gettop(L), &ch, hx, hy, NULL, &pc);
    if (ns_ifm_add_channel(&ifm, &ch, NULL, &err)) fail(L, &pc, "name", err.msg);
    lua_pop(L, 2);
  }
  check_rc(L, ns_model_add_interferometer(m, &ifm, &err), &err);
  lua_pop(L, 2); /* channels, channel list */
}

/* the description's `sensors` section */
static void read_sensors(lua_State* L, ns_model* m)
{
  lua_getfield(L, 1, "sensors");
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    return;
  }
  if (!lua_istable(L, -1)) luaL_error(L, "model description: sensors: expected a table");
  int st = lua_gettop(L);
  lua_getfield(L, st, "interferometers");
  if (!lua_isnil(L, -1)) {
    if (!lua_istable(L, -1)) luaL_error(L, "model description: sensors.interferometers: expected a list");
    int it = lua_gettop(L), n = (int)luaL_len(L, it);
    for (int i = 1; i <= n; i++) {
      lua_rawgeti(L, it, i);
      if (!lua_istable(L, -1)) luaL_error(L, "model description: sensors.interferometers[%d]: expected a table", i);
      dpath p = {"sensors.interferometers", i, NULL};
      add_interferometer(L, m, lua_gettop(L), &p);
      lua_pop(L, 1);
    }
  }
  lua_pop(L, 1);
  lua_getfield(L, st, "solver");
  if (!lua_isnil(L, -1)) {
    if (!lua_istable(L, -1)) luaL_error(L, "model description: sensors.solver: expected a table {channels, dofs}");
    int vt = lua_gettop(L);
    int ch[NS_DISP_MAX_CHANNELS], n = 0;
    unsigned mask = 0;
    lua_getfield(L, vt, "channels");
    if (!lua_istable(L, -1) || luaL_len(L, -1) < 1)
      luaL_error(L, "model description: sensors.solver.channels: expected a list of channel names");
    n = (int)luaL_len(L, -1);
    if (n > NS_DISP_MAX_CHANNELS)
      luaL_error(L, "model description: sensors.solver.channels: at most %d channels", NS_DISP_MAX_CHANNELS);
    for (int j = 0; j < n; j++) {
      lua_rawgeti(L, -1, j + 1);
      const char* cn = lua_tostring(L, -1);
      if (!cn) luaL_error(L, "model description: sensors.solver.channels[%d]: expected a channel name", j + 1);
      ch[j] = ns_model_find_channel(m, cn);
      if (ch[j] < 0)
        luaL_error(L, "model description: sensors.solver.channels[%d]: no channel named '%s'", j + 1,
                   NSLUA_EXCERPT_OF(cn));
      lua_pop(L, 1);
    }
    lua_pop(L, 1);
    lua_getfield(L, vt, "dofs");
    if (!lua_istable(L, -1) || luaL_len(L, -1) < 1)
      luaL_error(L, "model description: sensors.solver.dofs: expected a list of DOF names (x, y, z, thx, thy, thz)");
    for (int j = 1; j <= (int)luaL_len(L, -1); j++) {
      lua_rawgeti(L, -1, j);
      const char* dn = lua_tostring(L, -1);
      int k = -1;
      for (int i = 0; dn && i < 6; i++)
        if (!strcmp(dn, nslua_dof_names[i])) k = i;
      if (k < 0)
        luaL_error(L, "model description: sensors.solver.dofs[%d]: expected one of x, y, z, thx, thy, thz, got '%s'", j,
                   dn ? dn : "?");
      mask |= 1u << k;
      lua_pop(L, 1);
    }
    lua_pop(L, 1);
    ns_error err;
    if (ns_model_set_solver(m, n, ch, mask, &err)) luaL_error(L, "model description: sensors.solver: %s", err.msg);
  }
  lua_pop(L, 2);
}

/* core.model(desc) → model: builds and compiles; raises a Lua error naming
 * the offending entry of the description. */
static int l_model(lua_State* L)
{
  luaL_checktype(L, 1, LUA_TTABLE);
  lmodel* lm = lua_newuserdatauv(L, sizeof *lm, 1);
  lm->m = NULL;
  luaL_setmetatable(L, MODEL_MT);
  lm->m = ns_model_create();
  if (!lm->m) return luaL_error(L, "out of memory creating a model");
  ns_model* m = lm->m;
  each(L, "bodies", m, add_body);
  each(L, "markers", m, add_marker);
  each(L, "surfaces", m, add_surface);
  each(L, "elements", m, add_element);
  read_ground(L, m);
  read_sensors(L, m);
  read_trajectory(L, m);
  read_settings(L, m);
  read_servo(L, m);
  dpath p = {"model", 0, "top level"};
  const char* op = getstr(L, 1, "operating_point", "", &p);
  ns_error err;
  if (*op) check_rc(L, ns_model_set_operating_point(m, marker_ref(L, m, op, "operating_point", &p), &err), &err);
  check_rc(L,
           ns_model_set_metrology_body(
               m, body_ref(L, m, getstr(L, 1, "metrology_body", "ground", &p), "metrology_body", &p), &err),
           &err);
  if (ns_model_compile(m, &err)) return luaL_error(L, "model description: %s", err.msg);
  lua_pushvalue(L, 1);
  lua_setiuservalue(L, -2, 1); /* keep the description with the model */
  return 1;
}

/* core.load_eval(load, h) → f_air (N), stiffness −df/dh (N/m) of a load-model
 * description (the `load` table of a pad) at gap h (m) */
static int l_load_eval(lua_State* L)
{
  luaL_checktype(L, 1, LUA_TTABLE);
  double h = luaL_checknumber(L, 2), k;
  ns_load_model ld;
  memset(&ld, 0, sizeof ld);
  lua_createtable(L, 0, 1);
  lua_pushvalue(L, 1);
  lua_setfield(L, -2, "load");
  dpath p = {"load", 0, "model"};
  read_load(L, lua_gettop(L), &ld, &p);
  ns_error err;
  if (ld.kind == NS_LOAD_TABLE && ns_load_table_init(&ld, &err)) return luaL_error(L, "%s", err.msg);
  lua_pushnumber(L, ns_load_eval(&ld, h, &k));
  lua_pushnumber(L, k);
  return 2;
}

/* core.interferometer_eval(channel, pose [, nominal]) → {reading, L, L0, A, B,
 * A1, C, D, E, F, hit_B, hit_E, cos_B, cos_E}: one channel's optics alone
 * (docs/MODEL.md §3.1). channel: {name, L_n, x_A, y_A, half_x, half_y, e0} as in a
 * description; pose: the mirror frame M in the channel's frame I ({p, R});
 * nominal: the pose that defines L0 (default: the aligned mirror at channel.D_0,
 * or at pose.p[3]). Points in the exit-point frame A (m); raises on a failed trace. */
static int l_interferometer_eval(lua_State* L)
{
  luaL_checktype(L, 1, LUA_TTABLE);
  luaL_checktype(L, 2, LUA_TTABLE);
  lua_settop(L, 3);
  lua_createtable(L, 0, 3); /* index 4: {pose = arg 2, nominal = arg 3} for read_subpose */
  lua_pushvalue(L, 2), lua_setfield(L, 4, "pose");
  lua_pushvalue(L, 3), lua_setfield(L, 4, "nominal");
  dpath p = {"interferometer_eval", 0, "channel"};
  ns_ifm_channel ch;
  read_channel(L, 1, &ch, 0.0, 0.0, "channel", &p);
  ns_pose P, N;
  read_subpose(L, 4, "pose", &P, &p);
  if (!lua_isnil(L, 3)) {
    read_subpose(L, 4, "nominal", &N, &p);
  } else {
    ns_pose_identity(&N);
    N.p[2] = getnum(L, 1, "D_0", P.p[2], &p);
  }
  ns_fm_path path, path0;
  ns_error err;
  if (ns_fm_trace(&ch.fm, &N, NULL, &path0, &err))
    return luaL_error(L, "interferometer_eval: nominal pose: %s", err.msg);
  if (ns_fm_trace(&ch.fm, &P, NULL, &path, &err)) return luaL_error(L, "interferometer_eval: %s", err.msg);
  lua_createtable(L, 0, 16);
  lua_pushnumber(L, 0.25 * (path.L - path0.L)), lua_setfield(L, -2, "reading");
  lua_pushnumber(L, path.L), lua_setfield(L, -2, "L");
  lua_pushnumber(L, path0.L), lua_setfield(L, -2, "L0");
  lua_pushnumber(L, path.L_geom), lua_setfield(L, -2, "L_geom");
  const char* names[7] = {"A", "B", "A1", "C", "D", "E", "F"};
  const double* pts[7] = {path.A, path.B, path.A1, path.C, path.D, path.E, path.F};
  for (int i = 0; i < 7; i++) nslua_push_array(L, pts[i], 3), lua_setfield(L, -2, names[i]);
  nslua_push_array(L, path.hit_B, 2), lua_setfield(L, -2, "hit_B");
  nslua_push_array(L, path.hit_E, 2), lua_setfield(L, -2, "hit_E");
  lua_pushnumber(L, path.cos_B), lua_setfield(L, -2, "cos_B");
  lua_pushnumber(L, path.cos_E), lua_setfield(L, -2, "cos_E");
  return 1;
}

void nslua_register_description(lua_State* L) { lua_pushcfunction(L, l_model), lua_setfield(L, -2, "model"); }

void nslua_register_laws(lua_State* L)
{
  lua_pushcfunction(L, l_load_eval), lua_setfield(L, -2, "load_eval");
  lua_pushcfunction(L, l_interferometer_eval), lua_setfield(L, -2, "interferometer_eval");
  lua_pushnumber(L, NS_G_STANDARD), lua_setfield(L, -2, "g"); /* m/s², the gravity element's */
}
