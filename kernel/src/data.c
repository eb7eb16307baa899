/* Run data: state → poses and velocities, force evaluation, the right-hand side. */
#include "ns_data.h"

#include <stdlib.h>
#include <string.h>

#include "ns_element.h"

ns_data* ns_data_create(const ns_model* m)
{
  if (!m || !m->compiled) return NULL;
  ns_data* d = calloc(1, sizeof *d);
  if (!d) return NULL;
  size_t nb = (size_t)m->nbody, ne = (size_t)(m->nelement > 0 ? m->nelement : 1);
  d->bs = calloc(nb, sizeof *d->bs);
  d->force = calloc(3 * nb, sizeof(double));
  d->moment = calloc(3 * nb, sizeof(double));
  d->act_force = calloc(ne, sizeof(double));
  d->magnitude = calloc(ne, sizeof(double));
  if (m->servo.mode != NS_SERVO_NONE && m->servo.source == NS_SERVO_MEAS_IFM)
    d->servo_ML = calloc((size_t)(m->nchannel > 0 ? m->nchannel : 1), sizeof(double));
  if (!d->bs || !d->force || !d->moment || !d->act_force || !d->magnitude ||
      (m->servo.mode != NS_SERVO_NONE && m->servo.source == NS_SERVO_MEAS_IFM && !d->servo_ML)) {
    ns_data_free(d);
    return NULL;
  }
  ns_error_clear(&d->err);
  ns_pose_identity(&d->ground.T);
  d->ground_t = NAN;
  d->piece = -1;
  return d;
}

void ns_data_free(ns_data* d)
{
  if (!d) return;
  free(d->bs);
  free(d->force);
  free(d->moment);
  free(d->act_force);
  free(d->magnitude);
  free(d->servo_ML);
  free(d);
}

/* the ground's pose Trans(u)·Rz·Ry·Rx and its velocities */
static void set_ground(const ns_model* m, ns_data* d)
{
  ns_body_state* g = &d->ground;
  /* a function of t alone: the corrector's iterations, the guards and the
   * samples at one time reuse it (a floor's spectral sum is hundreds of
   * cosines) */
  if (m->ground_fn && !d->equilibrium && d->ground_t == d->t) return;
  d->ground_t = NAN;
  if (!m->ground_fn || d->equilibrium) {
    ns_pose_identity(&g->T);
    memset(g->dR, 0, sizeof g->dR);
    memset(g->dp, 0, sizeof g->dp);
    memset(g->v, 0, sizeof g->v);
    memset(g->w, 0, sizeof g->w);
    memset(g->wb, 0, sizeof g->wb);
    return;
  }
  double u[6], ud[6];
  m->ground_fn(m->ground_ctx, d->t, u, ud);
  d->ground_t = d->t;
  ns_cardan_to_dR(g->dR, u + 3);
  for (int i = 0; i < 9; i++) g->T.R[i] = g->dR[i] + (i % 4 == 0 ? 1.0 : 0.0);
  ns_v3_copy(g->T.p, u);
  ns_v3_copy(g->dp, u);
  ns_v3_copy(g->v, ud);
  double ca = cos(u[3]), sa = sin(u[3]), cb = cos(u[4]), sb = sin(u[4]);
  g->wb[0] = ud[3] - ud[5] * sb;
  g->wb[1] = ud[4] * ca + ud[5] * sa * cb;
  g->wb[2] = -ud[4] * sa + ud[5] * ca * cb;
  ns_m3_mul_v(g->w, g->T.R, g->wb);
}

void ns_data_set_state(const ns_model* m, ns_data* d, double t, const double* x)
{
  d->t = t;
  if (d->equilibrium) {
    memset(d->s, 0, sizeof d->s);
    memset(d->sd, 0, sizeof d->sd);
    memset(d->sdd, 0, sizeof d->sdd);
  } else {
    ns_trajectory_eval_piece(&m->traj, d->piece, t, d->s, d->sd, d->sdd);
  }
  set_ground(m, d);
  for (int i = 0; i < m->nbody; i++) {
    const ns_body* b = &m->body[i];
    const double* xi = x + NS_BODY_STATES * i;
    ns_body_state* s = &d->bs[i];
    ns_v3_copy(s->dp, xi);
    ns_v3_copy(s->v, xi + 6);
    if (b->rides & NS_RIDES_X) {
      s->dp[0] += d->s[0];
      s->v[0] += d->sd[0];
    }
    if (b->rides & NS_RIDES_Y) {
      s->dp[1] += d->s[1];
      s->v[1] += d->sd[1];
    }
    ns_v3_add(s->T.p, b->r0, s->dp);
    ns_cardan_to_dR(s->dR, xi + 3);
    ns_v3_copy(s->th, xi + 3);
    for (int k = 0; k < 9; k++) s->T.R[k] = s->dR[k] + (k % 4 == 0 ? 1.0 : 0.0);
    ns_v3_copy(s->wb, xi + 9);
    ns_m3_mul_v(s->w, s->T.R, s->wb);
  }
}

void ns_relative_point_constants(const ns_model* m, int a, const double c[3], int b, const double o[3], double full0[3],
                                 double K[3])
{
  static const double zero[3] = {0, 0, 0};
  const double* ra = a == NS_GROUND ? zero : m->body[a].r0;
  const double* rb = b == NS_GROUND ? zero : m->body[b].r0;
  for (int i = 0; i < 3; i++) {
    full0[i] = (ra[i] - rb[i]) + c[i];
    K[i] = (ra[i] - rb[i]) + (c[i] - o[i]);
  }
}

void ns_relative_point(const ns_model* m, const ns_data* d, int a, const double c[3], int b, const double o[3],
                       double out[3])
{
  double full0[3], K[3];
  ns_relative_point_constants(m, a, c, b, o, full0, K);
  ns_relative_point_at(ns_body_state_of(d, a), ns_body_state_of(d, b), c, full0, K, out);
}

int ns_data_steps(const ns_model* m, ns_data* d, const double* x, double* xdot)
{
  for (int j = 0; j < m->nstep; j++) {
    int rc = m->step[j](m, d, x, xdot);
    if (rc) return rc;
  }
  return 0;
}

/* the element loop: every element's wrench into force/moment */
static int element_forces(const ns_model* m, ns_data* d)
{
  memset(d->force, 0, 3 * (size_t)m->nbody * sizeof(double));
  memset(d->moment, 0, 3 * (size_t)m->nbody * sizeof(double));
  for (int k = 0; k < m->nelement; k++) {
    const ns_element* e = &m->element[k];
    d->current = k;
    d->magnitude[k] = 0.0;
    if (d->skip && d->skip[k]) continue;
    int rc = e->ops->force(m, d, e);
    if (rc) return rc;
    if (!isfinite(d->magnitude[k]))
      return ns_error_set(&d->err, NS_ENONFINITE, e->name, d->t, "%s '%s' produced a non-finite force at t = %.9g s",
                          e->ops->kind, e->name, d->t);
  }
  return 0;
}

int ns_data_set_rest(const ns_model* m, ns_data* d, const double* x)
{
  const int saved = d->equilibrium;
  d->equilibrium = 1;
  ns_data_set_state(m, d, 0.0, x);
  int rc = ns_data_forces(m, d);
  d->equilibrium = saved;
  return rc;
}

int ns_data_forces(const ns_model* m, ns_data* d)
{
  int rc = ns_data_steps(m, d, NULL, NULL);
  return rc ? rc : element_forces(m, d);
}

int ns_rhs(const ns_model* m, ns_data* d, double t, const double* x, double* xdot)
{
  ns_data_set_state(m, d, t, x);
  /* the steps (the controller's command and its states' rates, the force
   * assignment), then the elements */
  int rc = ns_data_steps(m, d, x, xdot);
  if (!rc) rc = element_forces(m, d);
  if (rc == NS_ENONFINITE) return 1;
  if (rc) return -1;
  for (int i = 0; i < m->nbody; i++) {
    const ns_body* b = &m->body[i];
    const ns_body_state* s = &d->bs[i];
    const double* xi = x + NS_BODY_STATES * i;
    double* fi = xdot + NS_BODY_STATES * i;
    /* kinematics: δṙ = δv, Cardan rates from ω */
    ns_v3_copy(fi, xi + 6);
    ns_cardan_rates(fi + 3, xi + 3, xi + 9);
    /* Newton: δv̇ = ΣF/m − a_ref */
    ns_v3_scale(fi + 6, d->force + 3 * i, 1.0 / b->mass_kg);
    if (b->rides & NS_RIDES_X) fi[6] -= d->sdd[0];
    if (b->rides & NS_RIDES_Y) fi[7] -= d->sdd[1];
    /* Euler, body frame: J ω̇ = M − ω × Jω */
    double Mb[3], Jw[3], gyr[3];
    ns_m3_mul_tv(Mb, s->T.R, d->moment + 3 * i);
    ns_m3_mul_v(Jw, b->J, s->wb);
    ns_v3_cross(gyr, s->wb, Jw);
    ns_v3_sub(Mb, Mb, gyr);
    ns_m3_mul_v(fi + 9, b->Jinv, Mb);
  }
  for (int j = 0; j < m->nstate; j++)
    if (!isfinite(xdot[j])) {
      const char* who = j < NS_BODY_STATES * m->nbody ? ns_model_body_name(m, j / NS_BODY_STATES) : "servo";
      ns_error_set(&d->err, NS_ENONFINITE, who, t, "non-finite derivative of %s '%s' at t = %.9g s",
                   j < NS_BODY_STATES * m->nbody ? "body" : "controller", who, t);
      return 1;
    }
  return 0;
}

void ns_element_report_at(const ns_model* m, ns_data* d, int k, ns_element_report* r)
{
  const ns_element* e = &m->element[k];
  for (int i = 0; i < 6; i++) r->wrench_A[i] = NAN;
  r->gap_m = r->force_N = r->stiffness_Npm = NAN;
  if (e->ops->report) e->ops->report(m, d, e, r);
}
