/* The compiled model: creation, builders, checks, lookup. */
#include "ns_model.h"

#include <stdlib.h>
#include <string.h>

#include "ns_compile.h"
#include "ns_element.h"
#include "ns_vibration.h"

void ns_settings_default(ns_settings* s)
{
  s->integrator = NS_BDF_DENSE;
  s->rtol = 1e-8;
  s->atol_pos_m = 1e-13;
  s->atol_ang_rad = 1e-13;
  s->atol_vel_mps = 1e-10;
  s->atol_omega_radps = 1e-10;
  s->sample_rate_hz = 1e4;
  s->max_step_s = 0.0;
  s->max_steps = 100000;
  s->eq_ftol_N = 1e-10;
  s->analytic_jacobian = 0;
}

ns_model* ns_model_create(void)
{
  ns_model* m = calloc(1, sizeof *m);
  if (!m) return NULL;
  m->op_marker = -1;
  m->metrology_body = NS_GROUND;
  ns_settings_default(&m->settings);
  return m;
}

void ns_model_free(ns_model* m)
{
  if (!m) return;
  for (int i = 0; i < m->nelement; i++)
    if (m->element[i].ops->free) m->element[i].ops->free(m->element[i].p);
  for (int i = 0; i < m->nsurface; i++) ns_map_free(&m->surface[i].map);
  for (int i = 0; i < m->nifm; i++)
    for (int k = 0; k < m->ifm[i].n_channel; k++) ns_map_free(&m->ifm[i].ch[k].fm.unflat);
  free(m->vibration);
  free(m->body);
  free(m->marker);
  free(m->surface);
  free(m->element);
  free(m->ifm);
  free(m->channel);
  free(m);
}

/* grows *arr (of elements of size sz) so that one more fits */
static int grow(void** arr, int* cap, int n, size_t sz)
{
  if (n < *cap) return 0;
  int nc = *cap ? 2 * *cap : 8;
  void* p = realloc(*arr, (size_t)nc * sz);
  if (!p) return -1;
  *arr = p;
  *cap = nc;
  return 0;
}

static int check_open(ns_model* m, const char* what, ns_error* err)
{
  if (m->compiled) return ns_error_set(err, NS_ESTATE, what, NAN, "%s: the model is already compiled", what);
  return 0;
}

static int check_name(const char* name, const char* kind, ns_error* err)
{
  if (!name || !*name || strlen(name) >= NS_NAME_MAX)
    return ns_error_set(err, NS_EINVAL, name, NAN, "%s name must have 1 to %d characters", kind, NS_NAME_MAX - 1);
  return 0;
}

static int check_body(const ns_model* m, int body, const char* who, ns_error* err)
{
  if (body != NS_GROUND && (body < 0 || body >= m->nbody))
    return ns_error_set(err, NS_EINVAL, who, NAN, "%s: body index %d does not exist", who, body);
  return 0;
}

static int all_finite(const double* x, int n)
{
  for (int i = 0; i < n; i++)
    if (!isfinite(x[i])) return 0;
  return 1;
}

/* inverse of a symmetric positive-definite 3x3 via the adjugate; 0 if not SPD */
static int spd_inverse(double* Ji, const double* J)
{
  double d1 = J[0], d2 = J[0] * J[4] - J[1] * J[3];
  double det =
      J[0] * (J[4] * J[8] - J[5] * J[7]) - J[1] * (J[3] * J[8] - J[5] * J[6]) + J[2] * (J[3] * J[7] - J[4] * J[6]);
  if (!(d1 > 0 && d2 > 0 && det > 0)) return 0;
  Ji[0] = (J[4] * J[8] - J[5] * J[7]) / det;
  Ji[1] = (J[2] * J[7] - J[1] * J[8]) / det;
  Ji[2] = (J[1] * J[5] - J[2] * J[4]) / det;
  Ji[3] = (J[5] * J[6] - J[3] * J[8]) / det;
  Ji[4] = (J[0] * J[8] - J[2] * J[6]) / det;
  Ji[5] = (J[2] * J[3] - J[0] * J[5]) / det;
  Ji[6] = (J[3] * J[7] - J[4] * J[6]) / det;
  Ji[7] = (J[1] * J[6] - J[0] * J[7]) / det;
  Ji[8] = (J[0] * J[4] - J[1] * J[3]) / det;
  return 1;
}

int ns_model_add_body(ns_model* m, const char* name, double mass_kg, const double J[9], const double r0[3], int rides,
                      ns_error* err)
{
  if (check_open(m, name, err) || check_name(name, "body", err)) return err ? err->code : NS_EINVAL;
  if (ns_model_find_body(m, name) >= 0 || strcmp(name, "ground") == 0)
    return ns_error_set(err, NS_EINVAL, name, NAN, "body '%s' is defined twice", name);
  if (!(mass_kg > 0) || !isfinite(mass_kg))
    return ns_error_set(err, NS_EINVAL, name, NAN, "body '%s': mass must be positive and finite, got %g kg", name,
                        mass_kg);
  if (!all_finite(J, 9) || !all_finite(r0, 3))
    return ns_error_set(err, NS_EINVAL, name, NAN, "body '%s': inertia and position must be finite", name);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < i; j++)
      if (fabs(J[3 * i + j] - J[3 * j + i]) > 1e-12 * (fabs(J[0]) + fabs(J[4]) + fabs(J[8])))
        return ns_error_set(err, NS_EINVAL, name, NAN, "body '%s': inertia tensor is not symmetric", name);
  double Ji[9];
  if (!spd_inverse(Ji, J))
    return ns_error_set(err, NS_EINVAL, name, NAN, "body '%s': inertia tensor is not positive definite", name);
  if (rides & ~(NS_RIDES_X | NS_RIDES_Y))
    return ns_error_set(err, NS_EINVAL, name, NAN, "body '%s': unknown motion axes mask %d", name, rides);
  if (grow((void**)&m->body, &m->cap_body, m->nbody, sizeof *m->body))
    return ns_error_set(err, NS_ENOMEM, name, NAN, "out of memory adding body '%s'", name);
  ns_body* b = &m->body[m->nbody];
  memset(b, 0, sizeof *b);
  strcpy(b->name, name);
  b->mass_kg = mass_kg;
  memcpy(b->J, J, sizeof b->J);
  memcpy(b->Jinv, Ji, sizeof b->Jinv);
  memcpy(b->r0, r0, sizeof b->r0);
  b->rides = rides;
  return m->nbody++;
}

int ns_model_add_marker(ns_model* m, const char* name, int body, const ns_pose* T, ns_error* err)
{
  if (check_open(m, name, err) || check_name(name, "marker", err) || check_body(m, body, name, err))
    return err ? err->code : NS_EINVAL;
  if (ns_model_find_marker(m, name) >= 0)
    return ns_error_set(err, NS_EINVAL, name, NAN, "marker '%s' is defined twice", name);
  if (!all_finite(T->R, 9) || !all_finite(T->p, 3))
    return ns_error_set(err, NS_EINVAL, name, NAN, "marker '%s': pose must be finite", name);
  if (grow((void**)&m->marker, &m->cap_marker, m->nmarker, sizeof *m->marker))
    return ns_error_set(err, NS_ENOMEM, name, NAN, "out of memory adding marker '%s'", name);
  ns_marker* k = &m->marker[m->nmarker];
  strcpy(k->name, name);
  k->body = body;
  k->T = *T;
  return m->nmarker++;
}

int ns_model_add_surface(ns_model* m, const char* name, int body, const double o[3], const double u[3],
                         const double n[3], ns_error* err)
{
  if (check_open(m, name, err) || check_name(name, "surface", err) || check_body(m, body, name, err))
    return err ? err->code : NS_EINVAL;
  double nn = ns_v3_norm(n), nu = ns_v3_norm(u);
  if (!all_finite(o, 3) || !(nn > 0) || !(nu > 0) || !isfinite(nn) || !isfinite(nu))
    return ns_error_set(err, NS_EINVAL, name, NAN, "surface '%s': origin, u and n must be finite and non-zero", name);
  if (fabs(ns_v3_dot(u, n)) > 1e-9 * nn * nu)
    return ns_error_set(err, NS_EINVAL, name, NAN, "surface '%s': in-plane axis u is not perpendicular to the normal n",
                        name);
  if (grow((void**)&m->surface, &m->cap_surface, m->nsurface, sizeof *m->surface))
    return ns_error_set(err, NS_ENOMEM, name, NAN, "out of memory adding surface '%s'", name);
  ns_surface* s = &m->surface[m->nsurface];
  memset(s, 0, sizeof *s);
  strcpy(s->name, name);
  s->body = body;
  ns_v3_copy(s->o, o);
  ns_v3_scale(s->n, n, 1.0 / nn);
  ns_v3_scale(s->u, u, 1.0 / nu);
  ns_v3_cross(s->v, s->n, s->u);
  s->amp = 1.0;
  return m->nsurface++;
}

int ns_model_add_element(ns_model* m, const ns_element_ops* ops, const char* name, int a, int b, void* p, ns_error* err)
{
  int rc = 0;
  if (check_open(m, name, err) || check_name(name, "element", err) || check_body(m, a, name, err) ||
      check_body(m, b, name, err))
    rc = err ? err->code : NS_EINVAL;
  else if (ns_model_find_element(m, name) >= 0)
    rc = ns_error_set(err, NS_EINVAL, name, NAN, "element '%s' is defined twice", name);
  else if (a == b)
    rc = ns_error_set(err, NS_EINVAL, name, NAN, "element '%s' joins body '%s' to itself", name,
                      ns_model_body_name(m, a));
  else if (!ops || !ops->force || ops->nroot < 0 || ops->nroot > NS_ELEMENT_ROOTS_MAX ||
           (ops->nroot && (!ops->roots || !ops->touchdown_guard)) || (ops->motor && !ops->motor_line))
    rc = ns_error_set(err, NS_EINVAL, name, NAN,
                      "element '%s': its kind's ops table needs a force, at most %d guards each with roots and "
                      "a touchdown_guard, and a motor_line with a motor",
                      name, NS_ELEMENT_ROOTS_MAX);
  else if (grow((void**)&m->element, &m->cap_element, m->nelement, sizeof *m->element))
    rc = ns_error_set(err, NS_ENOMEM, name, NAN, "out of memory adding element '%s'", name);
  if (rc) {
    if (ops && ops->free) ops->free(p);
    return rc;
  }
  ns_element* e = &m->element[m->nelement];
  e->ops = ops;
  strcpy(e->name, name);
  e->a = a;
  e->b = b;
  e->p = p;
  return m->nelement++;
}

/* the solver settings' own checks (ns_model_set_settings, ns_model_compile) */
static int check_settings(const ns_settings* s, ns_error* err)
{
  if (!(s->rtol > 0) || !(s->atol_pos_m > 0) || !(s->atol_ang_rad > 0) || !(s->atol_vel_mps > 0) ||
      !(s->atol_omega_radps > 0) || !(s->sample_rate_hz > 0) || s->max_steps <= 0 || !(s->eq_ftol_N > 0) ||
      !(s->max_step_s >= 0))
    return ns_error_set(err, NS_EINVAL, "settings", NAN,
                        "solver tolerances, sample rate and step limits must be positive");
  if ((unsigned)s->integrator >= NS_INTEGRATOR_COUNT)
    return ns_error_set(err, NS_EINVAL, "settings", NAN, "unknown integrator %d", (int)s->integrator);
  return NS_OK;
}

int ns_model_set_settings(ns_model* m, const ns_settings* s, ns_error* err)
{
  int rc = check_open(m, "settings", err);
  if (!rc) rc = check_settings(s, err);
  if (!rc) m->settings = *s;
  return rc;
}

int ns_model_set_ground(ns_model* m, ns_ground_fn fn, const void* ctx, ns_error* err)
{
  int rc = check_open(m, "ground", err);
  if (rc) return rc;
  free(m->vibration);
  m->vibration = NULL;
  m->ground_fn = fn;
  m->ground_ctx = ctx;
  return NS_OK;
}

int ns_model_set_vibration(ns_model* m, ns_vibration* v, ns_error* err)
{
  int rc = check_open(m, "ground", err);
  for (int j = 0; !rc && v && j < NS_VIB_DIRS; j++) {
    int ok = v->n[j] >= 0 && v->n[j] <= NS_VIB_MAX;
    for (int k = 0; ok && k < v->n[j]; k++)
      ok = v->f_hz[j][k] >= 0 && isfinite(v->f_hz[j][k]) && isfinite(v->A[j][k]) && isfinite(v->phi_rad[j][k]);
    if (!ok)
      rc = ns_error_set(err, NS_EINVAL, "ground", NAN,
                        "ground vibration: direction %d needs 0 to %d components with finite frequencies >= 0, "
                        "amplitudes and phases",
                        j + 1, NS_VIB_MAX);
  }
  if (!rc && !v) rc = ns_error_set(err, NS_EINVAL, "ground", NAN, "ground vibration: no signal given");
  if (rc) {
    free(v);
    return rc;
  }
  ns_model_set_ground(m, ns_vibration_eval, v, err);
  m->vibration = v;
  return NS_OK;
}

int ns_model_set_operating_point(ns_model* m, int marker, ns_error* err)
{
  int rc = check_open(m, "operating_point", err);
  if (!rc && (marker < -1 || marker >= m->nmarker))
    rc =
        ns_error_set(err, NS_EINVAL, "operating_point", NAN, "operating point: marker index %d does not exist", marker);
  if (!rc) m->op_marker = marker;
  return rc;
}

int ns_model_set_metrology_body(ns_model* m, int body, ns_error* err)
{
  int rc = check_open(m, "metrology_body", err);
  if (!rc) rc = check_body(m, body, "metrology body", err);
  if (!rc) m->metrology_body = body;
  return rc;
}

int ns_model_set_surface_map(ns_model* m, int surface, ns_map* map, ns_error* err)
{
  int rc = check_open(m, "surface map", err);
  if (!rc && (surface < 0 || surface >= m->nsurface))
    rc = ns_error_set(err, NS_EINVAL, "surface map", NAN, "surface map: surface index %d does not exist", surface);
  if (!rc && (unsigned)map->kind > NS_MAP_POLYNOMIAL)
    rc = ns_error_set(err, NS_EINVAL, m->surface[surface].name, NAN, "surface '%s': unknown map kind %d",
                      m->surface[surface].name, (int)map->kind);
  if (rc) {
    ns_map_free(map);
    return rc;
  }
  ns_map_free(&m->surface[surface].map);
  m->surface[surface].map = *map;
  *map = (ns_map){0}; /* moved: the caller's struct no longer shares a grid */
  return NS_OK;
}

/* the trajectory's checks: what ns_trajectory_build guarantees */
static int check_trajectory(const ns_trajectory* tr, ns_error* err)
{
  int ok = tr->nseg >= 0 && tr->nseg <= NS_TRAJ_MAX_SEGMENTS && tr->npieces >= 0 && tr->npieces <= NS_TRAJ_MAX_PIECES &&
           tr->t_s[0] == 0 && isfinite(tr->t_pe_s) && tr->t_pe_s >= 0;
  for (int k = 0; ok && k < tr->npieces; k++) ok = tr->t_s[k + 1] > tr->t_s[k] && isfinite(tr->t_s[k + 1]);
  if (ok && tr->npieces)
    ok = tr->piece[0].s0[0] == 0 && tr->piece[0].s0[1] == 0 && tr->piece[0].v0[0] == 0 && tr->piece[0].v0[1] == 0;
  if (!ok)
    return ns_error_set(err, NS_EINVAL, "trajectory", NAN,
                        "trajectory: not a built trajectory (at most %d segments and %d pieces, starting at rest at "
                        "s = 0, t = 0, breakpoints strictly increasing and finite)",
                        NS_TRAJ_MAX_SEGMENTS, NS_TRAJ_MAX_PIECES);
  return NS_OK;
}

/* What depends on the run's part (trajectory, servo), built at compile time
 * and again when either is replaced: each kind's trajectory tabulation, the
 * state size, the servo (plant, gains, states, command step), the integrator
 * NS_AUTO or NS_BDF stands for, the steps before the element loop. */
static int link_run(ns_model* m, ns_error* err)
{
  int rc;
  for (int k = 0; k < m->nelement; k++) {
    ns_element* e = &m->element[k];
    if (e->ops->trajectory && (rc = e->ops->trajectory(m, e, err))) return rc;
  }
  m->nstate = NS_BODY_STATES * m->nbody;
  m->nstep = 0;
  if ((rc = ns_model_compile_servo(m, err))) return rc;
  if (m->asked_integrator == NS_AUTO) m->settings.integrator = m->servo.mode == NS_SERVO_SAMPLED ? NS_ERK : NS_ADAMS;
  if (m->asked_integrator == NS_BDF)
    m->settings.integrator = m->nstate <= NS_BDF_DENSE_MAX_STATES ? NS_BDF_DENSE : NS_BDF_KLU;
  /* each kind's step once, in the order the kinds first appear */
  for (int k = 0; k < m->nelement; k++) {
    ns_step_fn st = m->element[k].ops->step;
    int seen = 0;
    for (int j = 0; st && j < m->nstep; j++) seen |= m->step[j] == st;
    if (st && !seen && (rc = ns_model_add_step(m, st, err))) return rc;
  }
  return NS_OK;
}

int ns_model_set_trajectory(ns_model* m, const ns_trajectory* tr, ns_error* err)
{
  int rc = check_trajectory(tr, err);
  if (rc || !m->compiled) {
    if (!rc) m->traj = *tr;
    return rc;
  }
  ns_trajectory old = m->traj;
  m->traj = *tr;
  if ((rc = link_run(m, err))) {
    m->traj = old;
    link_run(m, NULL); /* as it was: it linked before */
  }
  return rc;
}

int ns_model_set_servo(ns_model* m, const ns_servo* sv, ns_error* err)
{
  int rc = ns_servo_check_spec(sv, err);
  if (rc || !m->compiled) {
    if (!rc) m->servo = *sv;
    return rc;
  }
  ns_servo old = m->servo;
  m->servo = *sv;
  if ((rc = link_run(m, err))) {
    m->servo = old;
    link_run(m, NULL);
  }
  return rc;
}

int ns_model_compile(ns_model* m, ns_error* err)
{
  if (m->compiled) return NS_OK;
  if (m->nbody == 0) return ns_error_set(err, NS_EINVAL, "model", NAN, "the model has no bodies");
  if (m->op_marker >= m->nmarker)
    return ns_error_set(err, NS_EINVAL, "model", NAN, "operating-point marker %d does not exist", m->op_marker);
  if (check_body(m, m->metrology_body, "metrology body", err)) return err ? err->code : NS_EINVAL;
  int rc = check_settings(&m->settings, err);
  if (rc) return rc;
  if ((rc = ns_model_compile_sensors(m, err))) return rc;
  for (int k = 0; k < m->nelement; k++) {
    ns_element* e = &m->element[k];
    if (e->ops->prepare && (rc = e->ops->prepare(m, e, err))) return rc;
  }
  m->asked_integrator = m->settings.integrator;
  if ((rc = link_run(m, err))) return rc;
  m->compiled = 1;
  return NS_OK;
}

int ns_model_add_step(ns_model* m, ns_step_fn step, ns_error* err)
{
  if (m->nstep >= NS_STEP_MAX)
    return ns_error_set(err, NS_EINVAL, "model", NAN, "more than %d steps before the element loop", NS_STEP_MAX);
  m->step[m->nstep++] = step;
  return NS_OK;
}

int ns_model_find_body(const ns_model* m, const char* name)
{
  if (strcmp(name, "ground") == 0) return NS_GROUND;
  for (int i = 0; i < m->nbody; i++)
    if (strcmp(m->body[i].name, name) == 0) return i;
  return -2;
}

int ns_model_find_marker(const ns_model* m, const char* name)
{
  for (int i = 0; i < m->nmarker; i++)
    if (strcmp(m->marker[i].name, name) == 0) return i;
  return -1;
}

int ns_model_find_surface(const ns_model* m, const char* name)
{
  for (int i = 0; i < m->nsurface; i++)
    if (strcmp(m->surface[i].name, name) == 0) return i;
  return -1;
}

int ns_model_find_element(const ns_model* m, const char* name)
{
  for (int i = 0; i < m->nelement; i++)
    if (strcmp(m->element[i].name, name) == 0) return i;
  return -1;
}

const char* ns_model_body_name(const ns_model* m, int body)
{
  if (body == NS_GROUND) return "ground";
  if (body < 0 || body >= m->nbody) return "?";
  return m->body[body].name;
}
