/* The bushing and gravity kinds against analytic forces and moments.
 * Bushing: a body joined to the ground at an offset marker P_A = P_B, with a
 * coupled 6×6 K, a diagonal C and a static wrench W0; at a translation δ and
 * velocity δ̇ (no rotation) the wrench at P is w = W0 − K [δ; 0] − C [δ̇; 0],
 * and at a rotation φ about z, w = W0 − K [δ_P; φ e_z] with δ_P the point's
 * own displacement; on the CoM: the force, and the moment arm × force plus
 * the bushing's moment. Gravity: m g at the CoM, no moment. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "kit.h"
#include "ns_elements.h"
#include "ns_sim.h"

static const double J1[9] = {0.2, 0.01, 0, 0.01, 0.3, 0.02, 0, 0.02, 0.4};

static ns_model* model(int* k, const double arm[3], const double r0[3])
{
  ns_error err;
  ns_model* m = ns_model_create();
  int b = ns_model_add_body(m, "body", 4.0, J1, r0, 0, &err);
  ns_pose T;
  ns_pose_identity(&T);
  ns_v3_copy(T.p, arm);
  ns_bushing_params p = {0};
  p.marker_a = ns_model_add_marker(m, "PA", b, &T, &err);
  for (int i = 0; i < 3; i++) T.p[i] = r0[i] + arm[i];
  p.marker_b = ns_model_add_marker(m, "PB", NS_GROUND, &T, &err);
  for (int i = 0; i < 6; i++)
    for (int j = 0; j < 6; j++) p.K[6 * i + j] = i == j ? 1e5 * (i + 1) : 1e3 * (i + 2 * j + 1) * (i < j ? 1 : -1);
  for (int i = 0; i < 6; i++) p.C[7 * i] = 50.0 * (i + 1), p.W0[i] = 0.5 * (i - 2);
  *k = ns_add_bushing(m, "mount", &p, &err);
  CHECK(*k >= 0);
  ns_model_add_element(m, &ns_gravity_ops, "gravity", b, NS_GROUND, NULL, &err);
  dwell(m, 0.1);
  CHECK(ns_model_compile(m, &err) == NS_OK);
  return m;
}

/* w = W0 − K q − C qd (6-vectors, P_B axes = W here) */
static void wrench(const ns_bushing_params* p, const double q[6], const double qd[6], double w[6])
{
  for (int i = 0; i < 6; i++) {
    w[i] = p->W0[i];
    for (int j = 0; j < 6; j++) w[i] -= p->K[6 * i + j] * q[j] + p->C[6 * i + j] * qd[j];
  }
}

static void test_translation(void)
{
  const double arm[3] = {0.04, -0.03, 0.02}, r0[3] = {0.1, 0.2, 0.3}, mass = 4.0;
  int k;
  ns_model* m = model(&k, arm, r0);
  const ns_bushing_params* p = m->element[k].p;
  ns_data* d = ns_data_create(m);
  double x[12] = {0};
  const double dr[3] = {2e-6, -1e-6, 3e-6}, dv[3] = {1e-4, 2e-4, -3e-4};
  ns_v3_copy(x, dr);
  ns_v3_copy(x + 6, dv);
  ns_data_set_state(m, d, 0.0, x);
  CHECK(ns_data_forces(m, d) == 0);
  double q[6] = {dr[0], dr[1], dr[2], 0, 0, 0}, qd[6] = {dv[0], dv[1], dv[2], 0, 0, 0}, w[6], mo[3];
  wrench(p, q, qd, w);
  ns_v3_cross(mo, arm, w);
  ns_v3_add(mo, mo, w + 3);
  double scale = 1e-12 * 1e5 * 6;
  CHECK_NEAR(d->force[0], w[0], scale);
  CHECK_NEAR(d->force[1], w[1], scale);
  CHECK_NEAR(d->force[2], w[2] - mass * 9.80665, scale); /* plus gravity */
  for (int i = 0; i < 3; i++) CHECK_NEAR(d->moment[i], mo[i], scale);
  ns_element_report r;
  ns_element_report_at(m, d, k, &r);
  for (int i = 0; i < 3; i++) {
    CHECK_NEAR(r.wrench_A[i], w[i], scale);
    CHECK_NEAR(r.wrench_A[3 + i], mo[i], scale);
  }
  CHECK_NEAR(r.force_N, ns_v3_norm(w), scale);
  /* gravity's own report: m g along −z */
  ns_element_report_at(m, d, k + 1, &r);
  CHECK(r.force_N == -mass * 9.80665 && r.wrench_A[2] == -mass * 9.80665 && r.wrench_A[5] == 0.0);
  printf("bushing, translation: F = (%.9g, %.9g, %.9g) N at P\n", w[0], w[1], w[2]);
  ns_data_free(d);
  ns_model_free(m);
}

/* a rotation γ about z at the CoM: the point P moves by R_z(γ) arm − arm, the
 * relative rotation is γ e_z, and the angular rate ω_z adds C ω_z and the
 * point's velocity ω × R arm */
static void test_rotation(void)
{
  const double arm[3] = {0.04, -0.03, 0.02}, r0[3] = {0.1, 0.2, 0.3}, g = 3e-5, wz = 2e-3;
  int k;
  ns_model* m = model(&k, arm, r0);
  const ns_bushing_params* p = m->element[k].p;
  ns_data* d = ns_data_create(m);
  double x[12] = {0};
  x[5] = g, x[11] = wz;
  ns_data_set_state(m, d, 0.0, x);
  CHECK(ns_data_forces(m, d) == 0);
  double cg = cos(g), sg = sin(g);
  double Ra[3] = {cg * arm[0] - sg * arm[1], sg * arm[0] + cg * arm[1], arm[2]};
  double q[6] = {Ra[0] - arm[0], Ra[1] - arm[1], 0, 0, 0, g};
  double qd[6] = {-wz * Ra[1], wz * Ra[0], 0, 0, 0, wz}, w[6], mo[3];
  wrench(p, q, qd, w);
  ns_v3_cross(mo, Ra, w);
  ns_v3_add(mo, mo, w + 3);
  double scale = 1e-9 * 1e5 * 6 * 3e-5;
  CHECK_NEAR(d->force[0], w[0], scale);
  CHECK_NEAR(d->force[1], w[1], scale);
  for (int i = 0; i < 3; i++) CHECK_NEAR(d->moment[i], mo[i], scale);
  printf("bushing, rotation %.1e rad: M_z = %.9g N·m (analytic %.9g)\n", g, d->moment[2], mo[2]);
  ns_data_free(d);
  ns_model_free(m);
}

int main(void)
{
  test_translation();
  test_rotation();
  CHECK_DONE();
}
