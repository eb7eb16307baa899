/* Lua bindings of the kernel's model: the model userdata (built by
 * description.c) and its methods — equilibrium, trajectory, servo, info,
 * channels, solver matrix, generators, description. Its runs are run.c's
 * (model:simulate), its linear analysis linear.c's. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ns_elements.h"
#include "ns_lua.h"
#include "ns_sim.h"
#include "ns_vibration.h"

lmodel* nslua_checkmodel(lua_State* L, int i)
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

int nslua_push_error(lua_State* L, int code, const ns_error* e)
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
 * or nil, message, kind, code, what, t (the failure: nslua_push_error) */
static int l_equilibrium(lua_State* L)
{
  const ns_model* m = nslua_checkmodel(L, 1)->m;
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
    int n = nslua_push_error(L, rc, &d->err);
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
      for (int g = 0; g < m->nchannel; g++)
        lua_pushnumber(L, ML[g]), lua_setfield(L, -2, ns_model_channel(m, g)->fm.name);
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

/* model:trajectory(t) → x, y, vx, vy, ax, ay, phase */
static int l_model_trajectory(lua_State* L)
{
  const ns_model* m = nslua_checkmodel(L, 1)->m;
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
  const ns_model* m = nslua_checkmodel(L, 1)->m;
  const ns_servo* sv = &m->servo;
  if (sv->mode == NS_SERVO_NONE) return lua_pushnil(L), 1;
  lua_createtable(L, 0, 5);
  lua_pushstring(L, sv->mode == NS_SERVO_SAMPLED ? "sampled" : "continuous"), lua_setfield(L, -2, "mode");
  lua_pushstring(L, sv->source == NS_SERVO_MEAS_TRUE ? "true_pose" : "interferometers"),
      lua_setfield(L, -2, "measured");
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
  const ns_model* m = nslua_checkmodel(L, 1)->m;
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
  const ns_model* m = nslua_checkmodel(L, 1)->m;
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
  const ns_model* m = nslua_checkmodel(L, 1)->m;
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
  const ns_model* m = nslua_checkmodel(L, 1)->m;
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
  nslua_checkmodel(L, 1);
  lua_getiuservalue(L, 1, 1);
  return 1;
}

void nslua_register_model(lua_State* L)
{
  static const luaL_Reg model_methods[] = {
      {"equilibrium", l_equilibrium}, {"trajectory", l_model_trajectory},       {"info", l_model_info},
      {"servo", l_model_servo},       {"description", l_model_description},     {"generators", l_model_generators},
      {"channels", l_model_channels}, {"solver_matrix", l_model_solver_matrix}, {NULL, NULL}};
  luaL_newmetatable(L, MODEL_MT);
  luaL_newlib(L, model_methods);
  lua_setfield(L, -2, "__index");
  lua_pushcfunction(L, l_model_gc), lua_setfield(L, -2, "__gc");
  lua_pushcfunction(L, l_model_tostring), lua_setfield(L, -2, "__tostring");
  lua_pop(L, 1);
}
