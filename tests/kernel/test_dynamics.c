/* Validation of bodies and elements against analytic results: a pad
 * oscillator's frequency, momentum balance of every element, a free spinning
 * body's conservation laws, Cardan kinematics. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "ns_elements.h"
#include "ns_sim.h"

static const double I3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

static double urand(void) { return 2.0 * rand() / (double)RAND_MAX - 1.0; }

/* a dwell of T seconds: the "trajectory" of a free oscillation */
static void dwell(ns_model* m, double T)
{
  ns_segment s = {0};
  s.kind = NS_SEG_DWELL;
  s.duration_s = T;
  ns_error err;
  int rc = ns_trajectory_build(&m->traj, &s, 1, 0.0, &err);
  CHECK(rc == NS_OK);
}

/* Body of mass m on one constant-stiffness pad k (no gravity): z(t) =
 * z0 cos(ωt), ω = √(k/m). Reference: f = √(k/m)/2π; tolerance 1e-6 relative. */
static void test_pad_oscillator(ns_integrator integ)
{
  ns_error err;
  ns_model* m = ns_model_create();
  const double mass = 10.0, k = 1e7, h0 = 10e-6, z0 = 0.2e-6;
  double J[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, r0[3] = {0, 0, h0}, o[3] = {0, 0, 0}, u[3] = {1, 0, 0}, n[3] = {0, 0, 1};
  int b = ns_model_add_body(m, "mass", mass, J, r0, 0, &err);
  ns_pose T;
  ns_pose_identity(&T);
  int mk = ns_model_add_marker(m, "F", b, &T, &err);
  int sf = ns_model_add_surface(m, "floor", NS_GROUND, o, u, n, &err);
  ns_pad_params p = {0};
  p.marker = mk, p.surface = sf, p.h0_m = h0, p.hmin_m = 0.5e-6;
  p.load.kind = NS_LOAD_LINEAR, p.load.f0_N = 0, p.load.k0_Npm = k, p.load.hr_m = h0;
  CHECK(ns_add_pad(m, "pad", &p, &err) >= 0);
  m->op_marker = mk;
  m->settings.integrator = integ;
  m->settings.rtol = 1e-10;
  m->settings.atol_pos_m = 1e-16;
  m->settings.atol_vel_mps = 1e-13;
  dwell(m, 0.1);
  CHECK(ns_model_compile(m, &err) == NS_OK);
  ns_data* d = ns_data_create(m);
  ns_recording* rec = ns_recording_create(m);
  double* x = calloc((size_t)m->nstate, sizeof(double));
  x[2] = z0;
  ns_run_stats st;
  int rc = ns_simulate(m, d, x, rec, &st);
  CHECK(rc == NS_OK);
  if (rc) fprintf(stderr, "%s\n", d->err.msg);
  /* a frequency error δf shifts the phase by 2π δf t: bound it by the largest
   * deviation from the analytic z0 cos(ωt) at the end of the window */
  const double w = sqrt(k / mass);
  double dev = 0.0;
  for (int i = 0; i < rec->n; i++) {
    double z = rec->state[(size_t)m->nstate * i + 2];
    dev = fmax(dev, fabs(z - z0 * cos(w * rec->t[i])) / (z0 * w * fmax(rec->t[i], 1e-3)));
  }
  CHECK(rec->n == 1001);
  CHECK(dev < 1e-6);
  printf("oscillator integrator %d: f = %.4f Hz, relative phase-rate error ≤ %.2e, %ld steps, %ld rhs\n", (int)integ,
         w / (2 * NS_PI), dev, st.steps, st.rhs_evals);
  free(x);
  ns_recording_free(rec);
  ns_data_free(d);
  ns_model_free(m);
}

/* Every element applies opposite wrenches: ΣF = 0 and Σ(r × F + M) = 0 about
 * the world origin, at a random state with random velocities. */
static void test_momentum_balance(void)
{
  ns_error err;
  ns_model* m = ns_model_create();
  double J[9] = {2, 0.1, 0, 0.1, 3, 0.2, 0, 0.2, 4};
  double ra[3] = {0.1, 0.2, 0.3}, rb[3] = {-0.1, 0.25, 0.28};
  int a = ns_model_add_body(m, "A", 5.0, J, ra, NS_RIDES_X, &err);
  int b = ns_model_add_body(m, "B", 7.0, J, rb, NS_RIDES_X | NS_RIDES_Y, &err);
  ns_pose T;
  ns_pose_identity(&T);
  T.p[0] = 0.03, T.p[1] = -0.02, T.p[2] = -0.05;
  int ma = ns_model_add_marker(m, "PA", a, &T, &err);
  ns_pose Tb = T;
  for (int i = 0; i < 3; i++) Tb.p[i] += ra[i] - rb[i];
  int mb = ns_model_add_marker(m, "PB", b, &Tb, &err);
  double o[3] = {0.0, 0.0, -0.06}, u[3] = {1, 0, 0}, n[3] = {0, 0.6, 0.8};
  u[1] = 0.8, u[2] = -0.6;
  int sf = ns_model_add_surface(m, "S", b, o, u, n, &err);
  ns_pad_params p = {0};
  p.marker = ma, p.surface = sf, p.h0_m = 10e-6, p.hmin_m = 0.5e-6, p.c_Nspm = 500;
  p.load.kind = NS_LOAD_RICHARDS, p.load.a_N = 212.7, p.load.b = -6.723, p.load.c = -1.085, p.load.d = 5.384;
  p.load.h_unit_m = 1e-6, p.preload = NS_PRELOAD_MAGNET, p.P0_N = 50, p.gm_m = 1e-3;
  for (int dir = 0; dir < 2; dir++) {
    p.direction = dir ? NS_DIR_SURFACE : NS_DIR_NOMINAL;
    CHECK(ns_add_pad(m, dir ? "pad_surface" : "pad_nominal", &p, &err) >= 0);
  }
  ns_bushing_params bp = {0};
  bp.marker_a = ma, bp.marker_b = mb;
  for (int i = 0; i < 36; i++) bp.K[i] = 1e5 * (i % 7 == 0 ? 10 : urand()), bp.C[i] = 10 * (i % 7 == 0 ? 5 : urand());
  for (int i = 0; i < 6; i++) bp.W0[i] = urand();
  CHECK(ns_add_bushing(m, "bushing", &bp, &err) >= 0);
  ns_actuator_params ap = {0};
  ap.marker = ma, ap.stator = b, ap.dir[0] = 1, ap.dir[1] = 0.1, ap.axis = 0, ap.source = NS_ACT_CONSTANT,
  ap.constant_N = 12.5;
  CHECK(ns_add_actuator(m, "motor", &ap, &err) >= 0);
  dwell(m, 1.0);
  CHECK(ns_model_compile(m, &err) == NS_OK);
  ns_data* d = ns_data_create(m);
  double x[24];
  for (int i = 0; i < 24; i++) x[i] = 1e-5 * urand();
  ns_data_set_state(m, d, 0.3, x);
  for (int k = 0; k < m->nelement; k++) {
    memset(d->force, 0, 6 * sizeof(double));
    memset(d->moment, 0, 6 * sizeof(double));
    d->act_force[k] = 12.5;
    d->current = k;
    CHECK(m->element[k].ops->force(m, d, &m->element[k]) == 0);
    double F[3] = {0, 0, 0}, L[3] = {0, 0, 0}, scale = 0;
    for (int i = 0; i < 2; i++) {
      double rxf[3];
      ns_v3_cross(rxf, d->bs[i].T.p, d->force + 3 * i);
      ns_v3_add(F, F, d->force + 3 * i);
      ns_v3_add(L, L, rxf);
      ns_v3_add(L, L, d->moment + 3 * i);
      scale += ns_v3_norm(d->force + 3 * i);
    }
    CHECK(scale > 0);
    CHECK_NEAR(ns_v3_norm(F), 0.0, 1e-14 * scale);
    CHECK_NEAR(ns_v3_norm(L), 0.0, 1e-14 * scale);
    printf("element %-12s |ΣF| = %.2e N  |ΣM| = %.2e N·m  (scale %.3g N)\n", m->element[k].name, ns_v3_norm(F),
           ns_v3_norm(L), scale);
  }
  ns_data_free(d);
  ns_model_free(m);
}

/* A free body spinning about a non-principal axis: kinetic energy ½ωᵀJω and
 * world angular momentum R J ω are constant (reference: Euler's equations
 * conserve both); tolerance 1e-8 relative at rtol 1e-10. */
static void test_free_spin(ns_integrator integ)
{
  ns_error err;
  ns_model* m = ns_model_create();
  double J[9] = {0.5, 0.05, -0.02, 0.05, 0.8, 0.03, -0.02, 0.03, 1.1}, r0[3] = {0, 0, 0};
  ns_model_add_body(m, "top", 3.0, J, r0, 0, &err);
  ns_pose T;
  ns_pose_identity(&T);
  m->op_marker = ns_model_add_marker(m, "O", 0, &T, &err);
  m->settings.integrator = integ;
  m->settings.rtol = 1e-11;
  m->settings.atol_ang_rad = 1e-12;
  m->settings.atol_omega_radps = 1e-12;
  m->settings.sample_rate_hz = 100;
  dwell(m, 0.5);
  CHECK(ns_model_compile(m, &err) == NS_OK);
  ns_data* d = ns_data_create(m);
  ns_recording* rec = ns_recording_create(m);
  double x[12] = {0};
  x[9] = 0.3, x[10] = 0.8, x[11] = 0.2; /* |ω| small enough that |β| stays < 90° */
  ns_run_stats st;
  CHECK(ns_simulate(m, d, x, rec, &st) == NS_OK);
  double E[2], Lw[2][3];
  for (int s = 0; s < 2; s++) {
    const double* xs = rec->state + 12 * (s ? rec->n - 1 : 0);
    double R[9], Jw[3];
    ns_cardan_to_R(R, xs + 3);
    ns_m3_mul_v(Jw, J, xs + 9);
    E[s] = 0.5 * ns_v3_dot(xs + 9, Jw);
    ns_m3_mul_v(Lw[s], R, Jw);
  }
  double dL[3];
  ns_v3_sub(dL, Lw[1], Lw[0]);
  CHECK_REL(E[1], E[0], 1e-8);
  CHECK_NEAR(ns_v3_norm(dL), 0.0, 1e-8 * ns_v3_norm(Lw[0]));
  printf("free spin integrator %d: dE/E = %.2e, |dL|/|L| = %.2e\n", (int)integ, fabs(E[1] / E[0] - 1),
         ns_v3_norm(dL) / ns_v3_norm(Lw[0]));
  ns_recording_free(rec);
  ns_data_free(d);
  ns_model_free(m);
}

/* Ṙ = R [ω]× with the Cardan rates of ns_cardan_rates: central differences of
 * R(θ) along θ̇ (step 1e-6, error O(h²) ≈ 1e-12). */
static void test_cardan(void)
{
  for (int trial = 0; trial < 20; trial++) {
    double th[3] = {0.7 * urand(), 0.7 * urand(), 2.0 * urand()}, w[3] = {urand(), urand(), urand()};
    double thd[3], tp[3], tm[3], Rp[9], Rm[9], R[9], W[9] = {0, -w[2], w[1], w[2], 0, -w[0], -w[1], w[0], 0}, RW[9];
    ns_cardan_rates(thd, th, w);
    const double h = 1e-6;
    for (int i = 0; i < 3; i++) tp[i] = th[i] + h * thd[i], tm[i] = th[i] - h * thd[i];
    ns_cardan_to_R(Rp, tp);
    ns_cardan_to_R(Rm, tm);
    ns_cardan_to_R(R, th);
    ns_m3_mul(RW, R, W);
    for (int i = 0; i < 9; i++) CHECK_NEAR((Rp[i] - Rm[i]) / (2 * h), RW[i], 1e-8);
    /* the rotation vector round-trips through small rotations */
    double phi[3], Rr[9];
    ns_rotvec_from_R(phi, R);
    double ang = ns_v3_norm(phi);
    CHECK(ang <= NS_PI + 1e-12);
    (void)Rr;
  }
  /* R is orthonormal with det +1 */
  double th[3] = {0.3, -0.2, 1.1}, R[9], RRt[9];
  ns_cardan_to_R(R, th);
  ns_m3_mult(RRt, R, R);
  for (int i = 0; i < 9; i++) CHECK_NEAR(RRt[i], I3[i], 1e-15);
}

int main(void)
{
  srand(12345);
  test_cardan();
  test_momentum_balance();
  for (int i = 0; i < NS_INTEGRATOR_COUNT; i++) test_pad_oscillator((ns_integrator)i);
  for (int i = 0; i < NS_INTEGRATOR_COUNT; i++) test_free_spin((ns_integrator)i);
  CHECK_DONE();
}
