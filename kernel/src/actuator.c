/* Actuator (linear motor) and the ideal-joint driving-force assignment:
 * f(t)·d on the mover at its acting point, the reaction on the stator. */
#include <stdlib.h>
#include <string.h>

#include "ns_elements.h"

/* world force of the actuator on its mover, and its acting point */
static void actuator_wrench(const ns_model* m, const ns_element* e, const ns_data* d, double f[3], double p[3])
{
  const ns_actuator_params* a = e->p;
  double dW[3];
  ns_m3_mul_v(dW, ns_body_state_of(d, e->b)->T.R, a->dir);
  ns_point_state(d, e->a, m->marker[a->marker].T.p, p, NULL);
  ns_v3_scale(f, dW, d->act_force[e - m->element]);
}

static int actuator_force(const ns_model* m, ns_data* d, const ns_element* e)
{
  double f[3], p[3], nf[3];
  actuator_wrench(m, e, d, f, p);
  ns_v3_scale(nf, f, -1.0);
  ns_apply_force(m, d, e->a, f, p);
  ns_apply_force(m, d, e->b, nf, p);
  return 0;
}

static void actuator_report(const ns_model* m, const ns_data* d, const ns_element* e, ns_element_report* r)
{
  double p[3], arm[3];
  actuator_wrench(m, e, d, r->wrench_A, p);
  ns_v3_sub(arm, p, ns_body_state_of(d, e->a)->T.p);
  ns_v3_cross(r->wrench_A + 3, arm, r->wrench_A);
  r->gap_m = r->stiffness_Npm = NAN;
  r->force_N = d->act_force[e - m->element];
}

static void actuator_motor(const ns_element* e, ns_motor* mo)
{
  const ns_actuator_params* a = e->p;
  mo->axis = a->source == NS_ACT_ASSIGN ? a->axis : -1;
  mo->limit_N = a->limit_N;
}

static void actuator_line(const ns_model* m, const ns_data* d, const ns_element* e, double p[3], double dir[3])
{
  const ns_actuator_params* a = e->p;
  ns_m3_mul_v(dir, ns_body_state_of(d, e->b)->T.R, a->dir);
  ns_point_state(d, e->a, m->marker[a->marker].T.p, p, NULL);
}

static void actuator_free(void* p) { free(p); }

/* at compile time: at most NS_AXIS_MOTORS_MAX assigned motors on its axis
 * (also for an element added by ns_model_add_element, past ns_add_actuator) */
static int actuator_prepare(const ns_model* m, ns_element* e, ns_error* err)
{
  const ns_actuator_params* a = e->p;
  if (a->source != NS_ACT_ASSIGN) return NS_OK;
  int n = 0;
  for (int k = 0; k < m->nelement; k++) {
    ns_motor mo;
    if (ns_element_motor(&m->element[k], &mo) && mo.axis == a->axis) n++;
  }
  if (n > NS_AXIS_MOTORS_MAX)
    return ns_error_set(err, NS_EINVAL, e->name, NAN, "actuator '%s': axis %c has %d motors, at most %d", e->name,
                        a->axis ? 'y' : 'x', n, NS_AXIS_MOTORS_MAX);
  return NS_OK;
}

static int assign_step(const ns_model* m, ns_data* d, const double* x, double* xdot);

const ns_element_ops ns_actuator_ops = {
    .kind = "actuator",
    .force = actuator_force,
    .report = actuator_report,
    .motor = actuator_motor,
    .motor_line = actuator_line,
    .step = assign_step,
    .free = actuator_free,
    .prepare = actuator_prepare,
};

int ns_add_actuator(ns_model* m, const char* name, const ns_actuator_params* in, ns_error* err)
{
  if (in->marker < 0 || in->marker >= m->nmarker)
    return ns_error_set(err, NS_EINVAL, name, NAN, "actuator '%s': acting-point marker does not exist", name);
  if (in->stator != NS_GROUND && (in->stator < 0 || in->stator >= m->nbody))
    return ns_error_set(err, NS_EINVAL, name, NAN, "actuator '%s': stator body does not exist", name);
  if (in->axis != 0 && in->axis != 1)
    return ns_error_set(err, NS_EINVAL, name, NAN, "actuator '%s': axis must be x (0) or y (1)", name);
  double n = ns_v3_norm(in->dir);
  if (!(n > 0) || !isfinite(n) || !isfinite(in->constant_N) || !(in->limit_N >= 0) || !isfinite(in->limit_N))
    return ns_error_set(err, NS_EINVAL, name, NAN,
                        "actuator '%s': direction must be finite and non-zero, the force limit finite and ≥ 0", name);
  if (in->source == NS_ACT_ASSIGN && fabs(in->dir[in->axis]) < 1e-6 * n)
    return ns_error_set(err, NS_EINVAL, name, NAN, "actuator '%s': direction has no component along its axis %c", name,
                        in->axis ? 'y' : 'x');
  if (in->source == NS_ACT_ASSIGN) {
    int nm = 0;
    for (int k = 0; k < m->nelement; k++) {
      ns_motor mo;
      if (ns_element_motor(&m->element[k], &mo) && mo.axis == in->axis) nm++;
    }
    if (nm >= NS_AXIS_MOTORS_MAX)
      return ns_error_set(err, NS_EINVAL, name, NAN,
                          "actuator '%s': axis %c has %d motors already, the most there can be", name,
                          in->axis ? 'y' : 'x', NS_AXIS_MOTORS_MAX);
  }
  ns_actuator_params* p = malloc(sizeof *p);
  if (!p) return ns_error_set(err, NS_ENOMEM, name, NAN, "out of memory adding actuator '%s'", name);
  *p = *in;
  ns_v3_scale(p->dir, in->dir, 1.0 / n);
  return ns_model_add_element(m, &ns_actuator_ops, name, m->marker[p->marker].body, p->stator, p, err);
}

/* nominal coordinate c (0 = x, 1 = y) of an actuator's acting point at the
 * ideal trajectory position */
static double acting_coord(const ns_model* m, const ns_data* d, const ns_element* e, int c)
{
  const ns_actuator_params* a = e->p;
  const ns_marker* mk = &m->marker[a->marker];
  double r = mk->T.p[c];
  if (mk->body != NS_GROUND) {
    const ns_body* b = &m->body[mk->body];
    r += b->r0[c];
    if (c == 1 && (b->rides & NS_RIDES_Y)) r += d->s[1];
    if (c == 0 && (b->rides & NS_RIDES_X)) r += d->s[0];
  }
  return r;
}

void ns_actuator_shares(int n, const double* c, double cg, double F, const double* Mz, double* s)
{
  if (n == 1) {
    s[0] = F;
    return;
  }
  if (n == 2 && c[1] != c[0]) {
    /* the unique solution, as the lever rule: the shares' moment about the
     * CoM is zero, and ±M_z/(c2 − c1) adds the yaw moment */
    s[0] = F * (c[1] - cg) / (c[1] - c[0]);
    s[1] = F * (cg - c[0]) / (c[1] - c[0]);
    if (Mz) {
      double dF = *Mz / (c[1] - c[0]);
      s[0] += dF;
      s[1] -= dF;
    }
    return;
  }
  /* least norm: s_j = F/n + (c_j − c̄) (T − c̄ F)/Σ(c_j − c̄)², T = cg F − M_z */
  double cm = 0.0, ss = 0.0, cc = 0.0;
  for (int j = 0; j < n; j++) cm += c[j];
  cm /= n;
  for (int j = 0; j < n; j++) ss += (c[j] - cm) * (c[j] - cm), cc += c[j] * c[j];
  /* all on one line (a spread below 1e-12 of the coordinates): no moment to steer, equal shares */
  double lam = ss > 1e-24 * cc ? ((cg - cm) * F - (Mz ? *Mz : 0.0)) / ss : 0.0;
  for (int j = 0; j < n; j++) s[j] = F / n + (c[j] - cm) * lam;
}

/* The ideal-joint force assignment (docs/MODEL.md §4.2, §8), the step before the
 * element loop: per motion axis F = m_axis·a_axis (plus the servo's command),
 * shared among the axis's n motors by ns_actuator_shares so that the net yaw
 * moment about the moved group's CoM is zero (plus the servo's θz command
 * through the x motors); constant motors get their constant. */
static int assign_step(const ns_model* m, ns_data* d, const double* x, double* xdot)
{
  (void)x, (void)xdot;
  int idx[NS_AXIS_MOTORS_MAX];
  double c[NS_AXIS_MOTORS_MAX], share[NS_AXIS_MOTORS_MAX];
  for (int axis = 0; axis < 2; axis++) {
    int mask = axis ? NS_RIDES_Y : NS_RIDES_X, across = 1 - axis;
    int n = 0;
    for (int k = 0; k < m->nelement; k++) {
      const ns_element* e = &m->element[k];
      if (e->ops != &ns_actuator_ops) continue; /* this kind's own elements */
      const ns_actuator_params* a = e->p;
      if (a->source == NS_ACT_CONSTANT) {
        d->act_force[k] = a->constant_N;
        continue;
      }
      if (a->axis != axis) continue;
      idx[n++] = k; /* n ≤ NS_AXIS_MOTORS_MAX: checked by ns_add_actuator */
      d->act_force[k] = 0.0;
    }
    if (n == 0) continue;
    double mass = 0.0, mc = 0.0;
    for (int i = 0; i < m->nbody; i++) {
      const ns_body* b = &m->body[i];
      if (!(b->rides & mask)) continue;
      double cb = b->r0[across];
      if (across == 1 && (b->rides & NS_RIDES_Y)) cb += d->s[1];
      if (across == 0 && (b->rides & NS_RIDES_X)) cb += d->s[0];
      mass += b->mass_kg;
      mc += b->mass_kg * cb;
    }
    double F = mass * d->sdd[axis];
    const double* Mz = NULL;
    if (m->servo.mode != NS_SERVO_NONE) {
      F += d->servo_u[axis];                         /* feedforward + feedback */
      if (axis == 0) Mz = &d->servo_u[NS_SERVO_THZ]; /* the servo's yaw moment through the x motors */
    }
    for (int j = 0; j < n; j++) c[j] = acting_coord(m, d, &m->element[idx[j]], across);
    ns_actuator_shares(n, c, mass > 0 ? mc / mass : 0.0, F, Mz, share);
    for (int j = 0; j < n; j++) {
      const ns_actuator_params* a = m->element[idx[j]].p;
      double f = share[j] / a->dir[axis];
      /* per-motor force limit: saturation of the total force */
      if (a->limit_N > 0) f = f > a->limit_N ? a->limit_N : (f < -a->limit_N ? -a->limit_N : f);
      d->act_force[idx[j]] = f;
    }
  }
  return 0;
}
