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

static int actuator_force(const ns_model* m, const ns_element* e, ns_data* d)
{
  double f[3], p[3], nf[3];
  actuator_wrench(m, e, d, f, p);
  ns_v3_scale(nf, f, -1.0);
  ns_apply_force(m, d, e->a, f, p);
  ns_apply_force(m, d, e->b, nf, p);
  return 0;
}

static void actuator_report(const ns_model* m, const ns_element* e, const ns_data* d, ns_element_report* r)
{
  double p[3], arm[3];
  actuator_wrench(m, e, d, r->wrench_A, p);
  ns_v3_sub(arm, p, ns_body_state_of(d, e->a)->T.p);
  ns_v3_cross(r->wrench_A + 3, arm, r->wrench_A);
  r->gap_m = r->stiffness_Npm = NAN;
  r->force_N = d->act_force[e - m->element];
}

static void actuator_free(void* p) { free(p); }

const ns_element_ops ns_actuator_ops = {"actuator", actuator_force, 0, NULL, actuator_report, actuator_free, NULL};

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
    return ns_error_set(err, NS_EINVAL, name, NAN, "actuator '%s': direction must be finite and non-zero, the force limit finite and ≥ 0", name);
  if (in->source == NS_ACT_ASSIGN && fabs(in->dir[in->axis]) < 1e-6 * n)
    return ns_error_set(err, NS_EINVAL, name, NAN,
                        "actuator '%s': direction has no component along its axis %c", name, in->axis ? 'y' : 'x');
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

/* F = m_axis·a_axis, shared by the lever rule about the moved group's CoM
 * (the coordinate across the axis) so that the net yaw moment is zero. */
void ns_assign_forces(const ns_model* m, ns_data* d)
{
  for (int axis = 0; axis < 2; axis++) {
    int mask = axis ? NS_RIDES_Y : NS_RIDES_X, across = 1 - axis;
    int idx[2], n = 0;
    for (int k = 0; k < m->nelement; k++) {
      const ns_element* e = &m->element[k];
      if (e->ops != &ns_actuator_ops) continue;
      const ns_actuator_params* a = e->p;
      if (a->source == NS_ACT_CONSTANT) {
        d->act_force[k] = a->constant_N;
        continue;
      }
      if (a->axis != axis) continue;
      if (n < 2) idx[n] = k;
      n++;
      d->act_force[k] = 0.0;
    }
    if (n == 0) continue;
    double mass = 0.0, mc = 0.0;
    for (int i = 0; i < m->nbody; i++) {
      const ns_body* b = &m->body[i];
      if (!(b->rides & mask)) continue;
      double c = b->r0[across];
      if (across == 1 && (b->rides & NS_RIDES_Y)) c += d->s[1];
      if (across == 0 && (b->rides & NS_RIDES_X)) c += d->s[0];
      mass += b->mass_kg;
      mc += b->mass_kg * c;
    }
    double F = mass * d->sdd[axis], share[2] = {F, 0.0};
    if (m->servo.mode != NS_SERVO_NONE) F += d->servo_u[axis], share[0] = F; /* feedforward + feedback */
    if (n >= 2) {
      double c1 = acting_coord(m, d, &m->element[idx[0]], across);
      double c2 = acting_coord(m, d, &m->element[idx[1]], across), cg = mass > 0 ? mc / mass : 0.0;
      share[0] = F * (c2 - cg) / (c2 - c1);
      share[1] = F * (cg - c1) / (c2 - c1);
      /* the servo's yaw moment M_z through the x pair: forces along x at y = c1 < c2 give
       * M_z = −c1 ΔF1 − c2 ΔF2, so ΔF1 = +M_z/(c2 − c1), ΔF2 = −M_z/(c2 − c1) */
      if (axis == 0 && m->servo.mode != NS_SERVO_NONE) {
        double dF = d->servo_u[NS_SERVO_THZ] / (c2 - c1);
        share[0] += dF;
        share[1] -= dF;
      }
    }
    for (int j = 0; j < (n < 2 ? n : 2); j++) {
      const ns_actuator_params* a = m->element[idx[j]].p;
      double f = share[j] / a->dir[axis];
      /* per-motor force limit: saturation of the total force */
      if (a->limit_N > 0) f = f > a->limit_N ? a->limit_N : (f < -a->limit_N ? -a->limit_N : f);
      d->act_force[idx[j]] = f;
    }
  }
}
