/* The actuator kind against analytic results: the share rule for n = 1, 2, 3
 * motors on one axis (least norm, lever rule), a three-motor axis in a model
 * (no motor dropped: net force m·a, zero yaw about the CoM), the wrench on
 * the mover and the stator, and the per-axis limit. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "kit.h"
#include "ns_elements.h"
#include "ns_sim.h"

/* the least-norm solution written out: s_j = F/n + (c_j − c̄)·λ, with λ from
 * Σ c_j s_j = cg F − M_z (an independent evaluation of the rule) */
static void least_norm(int n, const double* c, double cg, double F, double Mz, double* s)
{
  double cm = 0, ss = 0;
  for (int j = 0; j < n; j++) cm += c[j] / n;
  for (int j = 0; j < n; j++) ss += (c[j] - cm) * (c[j] - cm);
  for (int j = 0; j < n; j++) s[j] = F / n + (c[j] - cm) * ((cg - cm) * F - Mz) / ss;
}

static void test_shares(void)
{
  double s[3], r[3];
  /* n = 1: the whole force */
  double c1 = 0.3;
  ns_actuator_shares(1, &c1, 0.1, 42.0, NULL, s);
  CHECK(s[0] == 42.0);

  /* n = 2, lever rule: c = (−0.2, 0.3), cg = 0.05, F = 100 N: s = F (c2 − cg, cg − c1)/(c2 − c1) = (50, 50);
   * with M_z = 7 N·m: ±M_z/(c2 − c1) = ±14 N */
  double c2[2] = {-0.2, 0.3}, Mz = 7.0;
  ns_actuator_shares(2, c2, 0.05, 100.0, NULL, s);
  CHECK_NEAR(s[0], 50.0, 1e-12);
  CHECK_NEAR(s[1], 50.0, 1e-12);
  ns_actuator_shares(2, c2, 0.05, 100.0, &Mz, s);
  CHECK_NEAR(s[0], 64.0, 1e-12);
  CHECK_NEAR(s[1], 36.0, 1e-12);
  /* the same as the least-norm rule (the unique solution), to round-off */
  least_norm(2, c2, 0.05, 100.0, Mz, r);
  CHECK_NEAR(s[0], r[0], 1e-12);
  CHECK_NEAR(s[1], r[1], 1e-12);

  /* n = 3: c = (−1, 0, 1), cg = 0.25, F = 30 N, M_z = 4 N·m: c̄ = 0, Σd² = 2,
   * λ = (cg F − M_z)/2 = 1.75, s = (10 − 1.75, 10, 10 + 1.75) */
  double c3[3] = {-1.0, 0.0, 1.0}, Mz3 = 4.0;
  ns_actuator_shares(3, c3, 0.25, 30.0, &Mz3, s);
  CHECK_NEAR(s[0], 8.25, 1e-13);
  CHECK_NEAR(s[1], 10.0, 1e-13);
  CHECK_NEAR(s[2], 11.75, 1e-13);
  /* least norm: orthogonal to the null space (1, −2, 1) of the two conditions */
  CHECK_NEAR(s[0] - 2 * s[1] + s[2], 0.0, 1e-12);

  /* n = 3, unequal spacing: both conditions hold, s ⟂ null space */
  double c4[3] = {-0.15, 0.02, 0.31}, cg = 0.04, F = -73.0;
  ns_actuator_shares(3, c4, cg, F, &Mz, s);
  least_norm(3, c4, cg, F, Mz, r);
  double sum = 0, mom = 0;
  for (int j = 0; j < 3; j++) {
    sum += s[j], mom += c4[j] * s[j];
    CHECK_NEAR(s[j], r[j], 1e-12);
  }
  CHECK_NEAR(sum, F, 1e-12);
  CHECK_NEAR(mom, cg * F - Mz, 1e-12);
  /* null space of [1 1 1; c]: (c2 − c3, c3 − c1, c1 − c2) */
  double nz[3] = {c4[1] - c4[2], c4[2] - c4[0], c4[0] - c4[1]};
  CHECK_NEAR(s[0] * nz[0] + s[1] * nz[1] + s[2] * nz[2], 0.0, 1e-12);

  /* all motors on one line: equal shares */
  double c5[3] = {0.1, 0.1, 0.1};
  ns_actuator_shares(3, c5, 0.0, 9.0, NULL, s);
  for (int j = 0; j < 3; j++) CHECK_NEAR(s[j], 3.0, 1e-15);
  printf("shares: n = 1, 2, 3 as the analytic least-norm solution\n");
}

/* A 5 kg carriage riding x, driven by three x motors at y = −0.1, 0.05, 0.2 m
 * (relative to its CoM at y = 0.02 m) on an x move: at every instant of the
 * acceleration the motors' total is m·a, their yaw moment about the CoM zero,
 * and each force the least-norm share (none dropped: the old two-motor rule
 * gave the third 0 N). */
static void test_three_motors(void)
{
  ns_error err;
  ns_model* m = ns_model_create();
  const double mass = 5.0, J[9] = {0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1}, r0[3] = {0.0, 0.02, 0.1};
  int b = ns_model_add_body(m, "carriage", mass, J, r0, NS_RIDES_X, &err);
  const double y[3] = {-0.1, 0.05, 0.2};
  int k[3];
  for (int j = 0; j < 3; j++) {
    char name[16];
    snprintf(name, sizeof name, "motor_%d", j + 1);
    ns_actuator_params a = {0};
    a.marker = marker_at(m, name, b, 0.0, y[j] - r0[1], 0.0);
    a.stator = NS_GROUND, a.dir[0] = 1.0, a.axis = 0, a.source = NS_ACT_ASSIGN;
    k[j] = ns_add_actuator(m, name, &a, &err);
    CHECK(k[j] >= 0);
  }
  ns_segment seg = {0};
  seg.kind = NS_SEG_MOVE, seg.axis = 0, seg.distance_m = 0.05, seg.vmax = 0.2, seg.amax = 2.0, seg.jmax = 0.0;
  CHECK(ns_trajectory_build(&m->traj, &seg, 1, 0.0, &err) == NS_OK);
  CHECK(ns_model_compile(m, &err) == NS_OK);
  ns_data* d = ns_data_create(m);
  double x[12] = {0};
  ns_data_set_state(m, d, 0.02, x);
  CHECK(ns_data_forces(m, d) == 0);
  const double F = mass * d->sdd[0];
  CHECK_NEAR(d->sdd[0], 2.0, 1e-12); /* in the acceleration */
  double s[3], sum = 0, yaw = 0;
  least_norm(3, y, r0[1], F, 0.0, s);
  for (int j = 0; j < 3; j++) {
    double f = d->act_force[k[j]];
    CHECK_NEAR(f, s[j], 1e-12 * fabs(F));
    CHECK(fabs(f) > 0.1 * fabs(F) / 3); /* every motor takes a share */
    sum += f, yaw += -(y[j] - r0[1]) * f;
  }
  CHECK_NEAR(sum, F, 1e-12 * fabs(F));
  CHECK_NEAR(yaw, 0.0, 1e-12 * fabs(F));
  /* the element loop applies them: ΣF_x = m a, M_z about the CoM = 0 */
  CHECK_NEAR(d->force[0], F, 1e-12 * fabs(F));
  CHECK_NEAR(d->moment[2], 0.0, 1e-12 * fabs(F));
  printf("three x motors: %.6g, %.6g, %.6g N (m·a = %.6g N)\n", d->act_force[k[0]], d->act_force[k[1]],
         d->act_force[k[2]], F);
  ns_data_free(d);
  ns_model_free(m);
}

/* One tilted motor between two bodies: the force f·dir at the acting point on
 * the mover, −f·dir at the same point on the stator; the report's wrench;
 * the motor capability (axis, limit); the per-axis limit of ns_add_actuator. */
static void test_wrench_and_limits(void)
{
  ns_error err;
  ns_model* m = ns_model_create();
  const double J[9] = {0.1, 0, 0, 0, 0.2, 0, 0, 0, 0.3}, ra[3] = {0.1, 0.2, 0.3}, rb[3] = {-0.2, 0.0, 0.1};
  int a = ns_model_add_body(m, "mover", 2.0, J, ra, 0, &err);
  int b = ns_model_add_body(m, "stator", 7.0, J, rb, 0, &err);
  ns_actuator_params p = {0};
  p.marker = marker_at(m, "P", a, 0.05, -0.04, 0.02);
  p.stator = b, p.dir[0] = 3.0, p.dir[1] = 4.0, p.axis = 1, p.source = NS_ACT_CONSTANT, p.constant_N = 10.0;
  p.limit_N = 25.0;
  int k = ns_add_actuator(m, "tilted", &p, &err);
  CHECK(k >= 0);
  ns_motor mo;
  CHECK(ns_element_motor(&m->element[k], &mo) && mo.axis == -1 && mo.limit_N == 25.0);
  dwell(m, 0.1);
  CHECK(ns_model_compile(m, &err) == NS_OK);
  ns_data* d = ns_data_create(m);
  double x[24] = {0};
  ns_data_set_state(m, d, 0.0, x);
  CHECK(ns_data_forces(m, d) == 0);
  /* f = 10 N along (0.6, 0.8, 0) at P = r_a + (0.05, −0.04, 0.02) */
  const double f[3] = {6.0, 8.0, 0.0}, arm_a[3] = {0.05, -0.04, 0.02};
  double arm_b[3], mA[3], mB[3];
  for (int i = 0; i < 3; i++) arm_b[i] = ra[i] + arm_a[i] - rb[i];
  ns_v3_cross(mA, arm_a, f);
  ns_v3_cross(mB, arm_b, f);
  for (int i = 0; i < 3; i++) {
    CHECK_NEAR(d->force[i], f[i], 1e-14);
    CHECK_NEAR(d->force[3 + i], -f[i], 1e-14);
    CHECK_NEAR(d->moment[i], mA[i], 1e-14);
    CHECK_NEAR(d->moment[3 + i], -mB[i], 1e-14);
  }
  ns_element_report r;
  ns_element_report_at(m, d, k, &r);
  CHECK(r.force_N == 10.0 && isnan(r.gap_m));
  for (int i = 0; i < 3; i++) {
    CHECK_NEAR(r.wrench_A[i], f[i], 1e-14);
    CHECK_NEAR(r.wrench_A[3 + i], mA[i], 1e-14);
  }
  ns_data_free(d);
  ns_model_free(m);

  /* NS_AXIS_MOTORS_MAX assigned motors on y, then one more is refused, naming the axis */
  m = ns_model_create();
  a = ns_model_add_body(m, "mover", 2.0, J, ra, NS_RIDES_Y, &err);
  int rc = 0;
  for (int j = 0; j <= NS_AXIS_MOTORS_MAX; j++) {
    char name[16];
    snprintf(name, sizeof name, "m%d", j);
    ns_actuator_params q = {0};
    q.marker = marker_at(m, name, a, 0.01 * j, 0, 0);
    q.stator = NS_GROUND, q.dir[1] = 1.0, q.axis = 1, q.source = NS_ACT_ASSIGN;
    rc = ns_add_actuator(m, name, &q, &err);
    if (j < NS_AXIS_MOTORS_MAX) CHECK(rc >= 0);
  }
  CHECK(rc == NS_EINVAL && strstr(err.msg, "axis y has 16 motors already"));
  /* past the constructor, straight through ns_model_add_element: refused at compile time */
  ns_actuator_params* extra = calloc(1, sizeof *extra);
  extra->marker = marker_at(m, "m_extra", a, 0.5, 0, 0);
  extra->stator = NS_GROUND, extra->dir[1] = 1.0, extra->axis = 1, extra->source = NS_ACT_ASSIGN;
  CHECK(ns_model_add_element(m, &ns_actuator_ops, "m_extra", a, NS_GROUND, extra, &err) >= 0);
  dwell(m, 0.1);
  CHECK(ns_model_compile(m, &err) == NS_EINVAL && strstr(err.msg, "axis y has 17 motors, at most 16"));
  ns_model_free(m);
}

int main(void)
{
  test_shares();
  test_three_motors();
  test_wrench_and_limits();
  CHECK_DONE();
}
