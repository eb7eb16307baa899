/* Lua bindings of the linear analysis: model:linearize(), model:modes() and
 * model:frf() on the nanostage.model userdata (docs/MODEL.md §7), and
 * core.solve (a dense linear system by LAPACK). */
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ns_elements.h"
#include "ns_linear.h"
#include "ns_lua.h"
#include "ns_sim.h"

static const char* const output_names[6] = {"e_x", "e_y", "e_z", "e_thx", "e_thy", "e_thz"};
static const char* const output_units[6] = {"m/N", "m/N", "m/N", "rad/N", "rad/N", "rad/N"};

/* one linearization job: its data, state and linear model, freed by release;
 * a userdata (JOB_MT), so an error raised anywhere also frees it */
#define JOB_MT "nanostage.linear_job"
typedef struct job {
  ns_data* d;
  double* x;
  ns_linear lin;
  ns_modes md;
} job;

static void release(job* j)
{
  ns_modes_free(&j->md);
  ns_linear_free(&j->lin);
  ns_data_free(j->d);
  free(j->x);
  memset(j, 0, sizeof *j);
}

static int job_gc(lua_State* L)
{
  release(luaL_checkudata(L, 1, JOB_MT));
  return 0;
}

/* the options table at index i: x0 (a state; default the static
 * equilibrium) -> a job, pushed as a userdata; raises a Lua error on failure */
static job* prepare(lua_State* L, const ns_model* m, int opt, const char* what)
{
  job* j = lua_newuserdatauv(L, sizeof *j, 0);
  memset(j, 0, sizeof *j);
  luaL_setmetatable(L, JOB_MT);
  j->d = ns_data_create(m);
  j->x = malloc((size_t)m->nstate * sizeof(double));
  if (!j->d || !j->x) luaL_error(L, "%s: out of memory", what);
  int given = 0;
  if (lua_istable(L, opt)) {
    lua_getfield(L, opt, "x0");
    if (lua_istable(L, -1)) {
      if (luaL_len(L, -1) != m->nstate) luaL_error(L, "%s: x0 must be a state of %d numbers", what, m->nstate);
      for (int k = 0; k < m->nstate; k++) {
        lua_rawgeti(L, -1, k + 1);
        j->x[k] = lua_tonumber(L, -1);
        lua_pop(L, 1);
      }
      given = 1;
    }
    lua_pop(L, 1);
  }
  if (!given) {
    ns_eq_report rep;
    if (ns_equilibrium(m, j->d, j->x, &rep))
      luaL_error(L, "%s: the model has no static equilibrium to linearize at: %s", what, j->d->err.msg);
  }
  if (ns_linearize(m, j->d, j->x, NULL, &j->lin)) luaL_error(L, "%s: linearization failed: %s", what, j->d->err.msg);
  return j;
}

static void push_matrix(lua_State* L, const double* A, int nr, int nc)
{
  lua_createtable(L, nr, 0);
  for (int i = 0; i < nr; i++) {
    lua_createtable(L, nc, 0);
    for (int k = 0; k < nc; k++) lua_pushnumber(L, A[(size_t)i * nc + k]), lua_rawseti(L, -2, k + 1);
    lua_rawseti(L, -2, i + 1);
  }
}

static void push_dofs(lua_State* L, const ns_model* m)
{
  lua_createtable(L, NS_LINEAR_DOFS * m->nbody, 0);
  for (int j = 0; j < NS_LINEAR_DOFS * m->nbody; j++) {
    lua_pushfstring(L, "%s.%s", m->body[j / NS_LINEAR_DOFS].name, ns_linear_dof_name(j % NS_LINEAR_DOFS));
    lua_rawseti(L, -2, j + 1);
  }
}

/* model:linearize([{x0 = state}]) → {nq, nx, dofs, M, C, K, A, Y, outputs,
 * asymmetry, x0}: matrices as lists of rows, SI, coordinates q = (δr, θ) per
 * body; raises when the equilibrium fails */
static int l_linearize(lua_State* L)
{
  const ns_model* m = nslua_checkmodel(L, 1)->m;
  job* j = prepare(L, m, 2, "linearize");
  const ns_linear* lin = &j->lin;
  lua_createtable(L, 0, 12);
  lua_pushinteger(L, lin->nq), lua_setfield(L, -2, "nq");
  lua_pushinteger(L, lin->nx), lua_setfield(L, -2, "nx");
  push_dofs(L, m), lua_setfield(L, -2, "dofs");
  push_matrix(L, lin->M, lin->nq, lin->nq), lua_setfield(L, -2, "M");
  push_matrix(L, lin->C, lin->nq, lin->nq), lua_setfield(L, -2, "C");
  push_matrix(L, lin->K, lin->nq, lin->nq), lua_setfield(L, -2, "K");
  push_matrix(L, lin->A, lin->nx, lin->nx), lua_setfield(L, -2, "A");
  push_matrix(L, lin->Y, 6, lin->nq), lua_setfield(L, -2, "Y");
  lua_createtable(L, 6, 0);
  for (int k = 0; k < 6; k++) lua_pushstring(L, output_names[k]), lua_rawseti(L, -2, k + 1);
  lua_setfield(L, -2, "outputs");
  lua_pushnumber(L, lin->asymmetry), lua_setfield(L, -2, "asymmetry");
  lua_createtable(L, lin->nx, 0);
  for (int k = 0; k < lin->nx; k++) lua_pushnumber(L, lin->x0[k]), lua_rawseti(L, -2, k + 1);
  lua_setfield(L, -2, "x0");
  release(j);
  return 1;
}

/* {body = {x = .., y = .., ..., [total = ..]}} of an nq-vector */
static void push_by_body(lua_State* L, const ns_model* m, const double* v, int with_total)
{
  lua_createtable(L, 0, m->nbody);
  for (int i = 0; i < m->nbody; i++) {
    lua_createtable(L, 0, 7);
    double tot = 0.0;
    for (int k = 0; k < NS_LINEAR_DOFS; k++) {
      double x = v[NS_LINEAR_DOFS * i + k];
      tot += x;
      lua_pushnumber(L, x), lua_setfield(L, -2, ns_linear_dof_name(k));
    }
    if (with_total) lua_pushnumber(L, tot), lua_setfield(L, -2, "total");
    lua_setfield(L, -2, m->body[i].name);
  }
}

/* model:modes([{x0 = state, rigid_tol = 1e-10}]) → modes, info. modes[i] =
 * {index, kind = "rigid" | "elastic", frequency_hz (damped, |Im λ|/2π),
 * natural_hz (|λ|/2π), undamped_hz, damping_ratio, overdamped, lambda_re,
 * lambda_im, mac, axis ("x", "y" or nil), body, dof, label, shape =
 * {body = {x, y, z, thx, thy, thz}}, participation = {body = {x, ..., total}}}
 * (kinetic-energy fractions); info = {nrigid, asymmetry, bodies, dofs,
 * eigenvalues = {{re, im}, ...}, x0}. Raises when the equilibrium fails. */
static int l_modes(lua_State* L)
{
  const ns_model* m = nslua_checkmodel(L, 1)->m;
  double tol = 0.0;
  if (lua_istable(L, 2)) {
    lua_getfield(L, 2, "rigid_tol");
    tol = luaL_optnumber(L, -1, 0.0);
    lua_pop(L, 1);
  }
  job* j = prepare(L, m, 2, "modes");
  ns_error err;
  if (ns_modes_compute(m, j->d, &j->lin, tol, &j->md, &err)) return luaL_error(L, "modes: %s", err.msg);
  const ns_modes* md = &j->md;
  const int nq = md->nq;
  lua_createtable(L, md->n, 0);
  for (int k = 0; k < md->n; k++) {
    const ns_mode* o = &md->mode[k];
    lua_createtable(L, 0, 20);
    lua_pushinteger(L, k + 1), lua_setfield(L, -2, "index");
    lua_pushstring(L, o->kind == NS_MODE_RIGID ? "rigid" : "elastic"), lua_setfield(L, -2, "kind");
    lua_pushnumber(L, o->damped_hz), lua_setfield(L, -2, "frequency_hz");
    lua_pushnumber(L, o->natural_hz), lua_setfield(L, -2, "natural_hz");
    lua_pushnumber(L, o->undamped_hz), lua_setfield(L, -2, "undamped_hz");
    lua_pushnumber(L, o->damping_ratio), lua_setfield(L, -2, "damping_ratio");
    lua_pushboolean(L, o->overdamped), lua_setfield(L, -2, "overdamped");
    if (o->kind == NS_MODE_ELASTIC) {
      lua_pushnumber(L, o->lambda_re), lua_setfield(L, -2, "lambda_re");
      lua_pushnumber(L, o->lambda_im), lua_setfield(L, -2, "lambda_im");
      lua_pushnumber(L, o->mac), lua_setfield(L, -2, "mac");
    }
    if (o->axis >= 0) lua_pushstring(L, o->axis ? "y" : "x"), lua_setfield(L, -2, "axis");
    lua_pushstring(L, m->body[o->body].name), lua_setfield(L, -2, "body");
    lua_pushstring(L, ns_linear_dof_name(o->dof)), lua_setfield(L, -2, "dof");
    if (o->axis >= 0) lua_pushfstring(L, "%s axis (open loop: held only in the equilibrium)", o->axis ? "y" : "x");
    else lua_pushfstring(L, "%s %s", m->body[o->body].name, ns_linear_dof_name(o->dof));
    lua_setfield(L, -2, "label");
    push_by_body(L, m, md->shape + (size_t)k * nq, 0), lua_setfield(L, -2, "shape");
    push_by_body(L, m, md->energy + (size_t)k * nq, 1), lua_setfield(L, -2, "participation");
    lua_createtable(L, nq, 0);
    for (int q = 0; q < nq; q++) lua_pushnumber(L, md->shape[(size_t)k * nq + q]), lua_rawseti(L, -2, q + 1);
    lua_setfield(L, -2, "vector");
    lua_rawseti(L, -2, k + 1);
  }
  lua_createtable(L, 0, 6);
  lua_pushinteger(L, md->nrigid), lua_setfield(L, -2, "nrigid");
  lua_pushnumber(L, j->lin.asymmetry), lua_setfield(L, -2, "asymmetry");
  lua_createtable(L, m->nbody, 0);
  for (int i = 0; i < m->nbody; i++) lua_pushstring(L, m->body[i].name), lua_rawseti(L, -2, i + 1);
  lua_setfield(L, -2, "bodies");
  push_dofs(L, m), lua_setfield(L, -2, "dofs");
  lua_createtable(L, md->nx, 0);
  for (int k = 0; k < md->nx; k++) {
    lua_createtable(L, 2, 0);
    lua_pushnumber(L, md->eig_re[k]), lua_rawseti(L, -2, 1);
    lua_pushnumber(L, md->eig_im[k]), lua_rawseti(L, -2, 2);
    lua_rawseti(L, -2, k + 1);
  }
  lua_setfield(L, -2, "eigenvalues");
  lua_createtable(L, j->lin.nx, 0);
  for (int k = 0; k < j->lin.nx; k++) lua_pushnumber(L, j->lin.x0[k]), lua_rawseti(L, -2, k + 1);
  lua_setfield(L, -2, "x0");
  release(j);
  return 2;
}

/* model:frf(actuator, freqs_hz[, {x0 = state}]) → {actuator, freqs = {...},
 * outputs = {"e_x", ...}, units = {...}, e_x = {re, im, magnitude, phase}, ...}:
 * the operating point's motion errors (metrology frame, docs/MODEL.md §6) per newton
 * of the actuator's force (1 .. 1e6 frequencies); phase in degrees. Raises when the equilibrium
 * fails, the actuator is unknown or the model has no operating point. */
static int l_frf(lua_State* L)
{
  const ns_model* m = nslua_checkmodel(L, 1)->m;
  const char* name = luaL_checkstring(L, 2);
  luaL_checktype(L, 3, LUA_TTABLE);
  int k = ns_model_find_element(m, name);
  if (k < 0 || !ns_element_motor(&m->element[k], NULL)) {
    luaL_Buffer b;
    luaL_buffinit(L, &b);
    int n = 0;
    for (int e = 0; e < m->nelement; e++)
      if (ns_element_motor(&m->element[e], NULL)) {
        luaL_addstring(&b, n++ ? ", " : "");
        luaL_addstring(&b, m->element[e].name);
      }
    luaL_pushresult(&b);
    return luaL_argerror(
        L, 2,
        lua_pushfstring(L, "no actuator named '%s' (actuators: %s)", NSLUA_EXCERPT_OF(name), lua_tostring(L, -1)));
  }
  if (m->op_marker < 0) return luaL_error(L, "frf: the model has no operating point");
  lua_Integer len = luaL_len(L, 3);
  luaL_argcheck(L, len >= 1 && len <= 1000000, 3, "expected a list of 1 .. 1000000 frequencies (Hz)");
  int nf = (int)len;
  /* a userdata buffer: collected also when an error unwinds */
  double* f = lua_newuserdatauv(L, (size_t)nf * 13 * sizeof(double), 0);
  for (int i = 0; i < nf; i++) {
    lua_rawgeti(L, 3, i + 1);
    int isnum = 0;
    f[i] = lua_tonumberx(L, -1, &isnum);
    lua_pop(L, 1);
    if (!isnum || !(f[i] >= 0) || !isfinite(f[i]))
      return luaL_argerror(L, 3, lua_pushfstring(L, "frequency %d is not a finite number ≥ 0", i + 1));
  }
  double* re = f + nf;
  double* im = re + (size_t)nf * 6;
  job* j = prepare(L, m, 4, "frf");
  double* b = malloc((size_t)j->lin.nq * sizeof(double));
  ns_error err;
  int rc = b ? ns_linear_actuator_input(m, j->d, &j->lin, k, b, &err) : NS_ENOMEM;
  if (!rc) rc = ns_frf(&j->lin, b, j->lin.Y, 6, f, nf, re, im, &err);
  free(b);
  release(j);
  if (rc) return luaL_error(L, "frf: %s", rc == NS_ENOMEM ? "out of memory" : err.msg);
  lua_createtable(L, 0, 10);
  lua_pushstring(L, name), lua_setfield(L, -2, "actuator");
  lua_createtable(L, nf, 0);
  for (int i = 0; i < nf; i++) lua_pushnumber(L, f[i]), lua_rawseti(L, -2, i + 1);
  lua_setfield(L, -2, "freqs");
  lua_createtable(L, 6, 0);
  for (int o = 0; o < 6; o++) lua_pushstring(L, output_names[o]), lua_rawseti(L, -2, o + 1);
  lua_setfield(L, -2, "outputs");
  lua_createtable(L, 6, 0);
  for (int o = 0; o < 6; o++) lua_pushstring(L, output_units[o]), lua_rawseti(L, -2, o + 1);
  lua_setfield(L, -2, "units");
  for (int o = 0; o < 6; o++) {
    lua_createtable(L, 0, 4);
    const char* keys[4] = {"re", "im", "magnitude", "phase"};
    for (int q = 0; q < 4; q++) {
      lua_createtable(L, nf, 0);
      for (int i = 0; i < nf; i++) {
        double r = re[(size_t)i * 6 + o], x = im[(size_t)i * 6 + o];
        double v = q == 0 ? r : q == 1 ? x : q == 2 ? hypot(r, x) : atan2(x, r) * 180.0 / NS_PI;
        lua_pushnumber(L, v), lua_rawseti(L, -2, i + 1);
      }
      lua_setfield(L, -2, keys[q]);
    }
    lua_setfield(L, -2, output_names[o]);
  }
  return 1;
}

/* core.solve(A, b) → x with A x = b (A: list of n rows of n numbers), by
 * LAPACK's dgesv; nil, message when A is singular */
static int l_solve(lua_State* L)
{
  luaL_checktype(L, 1, LUA_TTABLE);
  luaL_checktype(L, 2, LUA_TTABLE);
  int n = (int)luaL_len(L, 2);
  luaL_argcheck(L, n >= 1 && n <= 64 && (int)luaL_len(L, 1) == n, 1, "expected an n×n matrix, 1 ≤ n ≤ 64");
  double A[64 * 64], b[64];
  lapack_int piv[64];
  for (int i = 0; i < n; i++) {
    lua_rawgeti(L, 1, i + 1);
    luaL_argcheck(L, lua_istable(L, -1) && (int)luaL_len(L, -1) == n, 1, "each row must have n numbers");
    for (int j = 0; j < n; j++) {
      lua_rawgeti(L, -1, j + 1);
      A[i * n + j] = luaL_checknumber(L, -1);
      lua_pop(L, 1);
    }
    lua_pop(L, 1);
    lua_rawgeti(L, 2, i + 1);
    b[i] = luaL_checknumber(L, -1);
    lua_pop(L, 1);
  }
  lapack_int info = LAPACKE_dgesv(LAPACK_ROW_MAJOR, n, 1, A, n, piv, b, 1);
  if (info != 0) {
    lua_pushnil(L);
    lua_pushfstring(L, "singular matrix (LAPACK dgesv info %d)", (int)info);
    return 2;
  }
  nslua_push_array(L, b, n);
  return 1;
}

void nslua_register_linear(lua_State* L)
{
  if (luaL_newmetatable(L, JOB_MT)) lua_pushcfunction(L, job_gc), lua_setfield(L, -2, "__gc");
  lua_pop(L, 1);
  static const luaL_Reg methods[] = {{"linearize", l_linearize}, {"modes", l_modes}, {"frf", l_frf}, {NULL, NULL}};
  luaL_getmetatable(L, MODEL_MT);
  if (lua_istable(L, -1)) {
    lua_getfield(L, -1, "__index");
    if (lua_istable(L, -1)) luaL_setfuncs(L, methods, 0);
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  lua_pushcfunction(L, l_solve), lua_setfield(L, -2, "solve");
}
