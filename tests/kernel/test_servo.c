/* Validation of the servo (docs/MODEL.md §4.5, docs/SERVO.md) on a single free mass
 * driven by one motor, against analytic references: the PD loop's second-order
 * free response (overshoot e^{−ζπ/√(1−ζ²)}, settling), the PID loop with its
 * filtered derivative against the exact solution of the linear closed loop
 * (matrix exponential), the sampled controller converging to the continuous
 * one as its rate rises, the gain rule's crossover and phase margin, and the
 * bad inputs (no motor, rate above the sample rate, unstable gains). */
#include <complex.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "ns_elements.h"
#include "ns_sim.h"

static const double MASS = 10.0, A0 = 1e-6; /* kg; initial offset (m): e(0) = +A0 */

/* one free body on one x motor, true-pose feedback, a dwell of T seconds */
static ns_model* mass_model(double T, double fs, ns_servo_mode mode, double rate, double kp, double ki, double kd,
                            double tau, int yaxis)
{
  ns_error err;
  ns_model* m = ns_model_create();
  double J[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, r0[3] = {0, 0, 0};
  int b = ns_model_add_body(m, "mass", MASS, J, r0, NS_RIDES_X, &err);
  ns_pose Id;
  ns_pose_identity(&Id);
  int mk = ns_model_add_marker(m, "O", b, &Id, &err);
  ns_actuator_params ap = {0};
  ap.marker = mk, ap.stator = NS_GROUND, ap.dir[0] = 1, ap.axis = 0, ap.source = NS_ACT_ASSIGN;
  CHECK(ns_add_actuator(m, "motor_x", &ap, &err) >= 0);
  m->op_marker = mk;
  ns_segment s = {0};
  s.kind = NS_SEG_DWELL, s.duration_s = T;
  CHECK(ns_trajectory_build(&m->traj, &s, 1, 0.0, &err) == NS_OK);
  m->settings.integrator = NS_BDF_DENSE;
  m->settings.rtol = 1e-10;
  m->settings.atol_pos_m = 1e-17;
  m->settings.atol_vel_mps = 1e-15;
  m->settings.sample_rate_hz = fs;
  ns_servo* sv = &m->servo;
  sv->mode = mode, sv->source = NS_SERVO_MEAS_TRUE, sv->rate_hz = rate;
  ns_servo_axis* ax = &sv->axis[yaxis ? NS_SERVO_Y : NS_SERVO_X];
  ax->on = 1, ax->kp = kp, ax->ki = ki, ax->kd = kd, ax->tau_s = tau;
  return m;
}

/* runs from δx = −A0 (controller: integrator 0, filter at e(0)); returns the
 * recording (x = state 0 per sample) or NULL, with the message in msg */
static ns_recording* run(ns_model* m, char* msg, size_t len)
{
  ns_data* d = ns_data_create(m);
  ns_recording* rec = ns_recording_create(m);
  double* x = calloc((size_t)m->nstate, sizeof(double));
  x[0] = -A0;
  ns_data_set_state(m, d, 0.0, x);
  if (m->servo.mode == NS_SERVO_CONTINUOUS) ns_servo_start(m, d, x + m->servo.state0);
  ns_run_stats st;
  int rc = ns_simulate(m, d, x, rec, &st);
  if (msg) snprintf(msg, len, "%s", rc ? d->err.msg : "");
  free(x);
  ns_data_free(d);
  if (rc) {
    ns_recording_free(rec);
    return NULL;
  }
  return rec;
}

/* the position of sample i */
static double pos(const ns_model* m, const ns_recording* r, int i) { return r->state[(size_t)m->nstate * i]; }

/* largest overshoot above 0 (the reference) and the 2 % settling time */
static void step_metrics(const double* t, const double* x, int n, double* over, double* ts)
{
  *over = 0, *ts = 0;
  for (int i = 0; i < n; i++) {
    if (x[i] > *over) *over = x[i];
    if (fabs(x[i]) > 0.02 * A0) *ts = t[i + (i + 1 < n)];
  }
}

/* exp(A) of a 4×4 matrix: scaling and squaring with a degree-24 Taylor series */
static void expm4(const double A[16], double E[16])
{
  double nrm = 0;
  for (int i = 0; i < 16; i++) nrm = fmax(nrm, fabs(A[i]));
  int sq = 0;
  while (nrm > 0.1) nrm /= 2, sq++;
  double B[16], P[16], T[16];
  for (int i = 0; i < 16; i++) B[i] = A[i] / ldexp(1.0, sq), E[i] = (i % 5 == 0), P[i] = (i % 5 == 0);
  for (int k = 1; k <= 24; k++) {
    for (int r = 0; r < 4; r++)
      for (int c = 0; c < 4; c++) {
        double s = 0;
        for (int q = 0; q < 4; q++) s += P[4 * r + q] * B[4 * q + c];
        T[4 * r + c] = s / k;
      }
    memcpy(P, T, sizeof P);
    for (int i = 0; i < 16; i++) E[i] += P[i];
  }
  for (int s = 0; s < sq; s++) {
    for (int r = 0; r < 4; r++)
      for (int c = 0; c < 4; c++) {
        double v = 0;
        for (int q = 0; q < 4; q++) v += E[4 * r + q] * E[4 * q + c];
        T[4 * r + c] = v;
      }
    memcpy(E, T, sizeof T);
  }
}

/* PD, τ → 0: m ẍ + kd ẋ + kp x = 0 from x = −A0, ẋ = 0 overshoots to
 * A0 e^{−ζπ/√(1−ζ²)} at t = π/ω_d and settles as the analytic free response */
static void test_pd_second_order(void)
{
  const double zeta = 0.3, wn = 2 * NS_PI * 20, kp = MASS * wn * wn, kd = 2 * zeta * MASS * wn;
  ns_model* m = mass_model(0.5, 1e5, NS_SERVO_CONTINUOUS, 0, kp, 0, kd, 1e-7, 0);
  ns_error err;
  CHECK(ns_model_compile(m, &err) == NS_OK);
  char msg[512];
  ns_recording* r = run(m, msg, sizeof msg);
  CHECK(r != NULL);
  if (!r) {
    fprintf(stderr, "%s\n", msg);
    ns_model_free(m);
    return;
  }
  double* x = malloc((size_t)r->n * sizeof(double));
  double* xa = malloc((size_t)r->n * sizeof(double));
  const double wd = wn * sqrt(1 - zeta * zeta);
  for (int i = 0; i < r->n; i++) {
    x[i] = pos(m, r, i);
    double t = r->t[i];
    xa[i] = -A0 * exp(-zeta * wn * t) * (cos(wd * t) + zeta / sqrt(1 - zeta * zeta) * sin(wd * t));
  }
  double os, ts, osa, tsa;
  step_metrics(r->t, x, r->n, &os, &ts);
  step_metrics(r->t, xa, r->n, &osa, &tsa);
  double os_formula = A0 * exp(-zeta * NS_PI / sqrt(1 - zeta * zeta));
  printf("PD (ζ 0.3, 20 Hz): overshoot %.6f %% (formula %.6f %%), 2 %% settling %.5f s (analytic %.5f s)\n",
         100 * os / A0, 100 * os_formula / A0, ts, tsa);
  CHECK_REL(os, os_formula, 0.01);
  CHECK_REL(ts, tsa, 0.01);
  CHECK_REL(osa, os_formula, 1e-4); /* the sampled grid finds the analytic peak */
  free(x), free(xa);
  ns_recording_free(r);
  ns_model_free(m);
}

/* the gains of the rule at 20 Hz, 45°, β = 10 */
static void rule_gains(double* kp, double* ki, double* kd, double* tau)
{
  ns_error err;
  CHECK(ns_servo_design(MASS, 20.0, 45 * NS_PI / 180, 10.0, 0, NULL, kp, ki, kd, tau, &err) == NS_OK);
}

/* the exact closed loop [x, v, z, w]: ẋ = v, m v̇ = kp e + ki z + kd (e − w)/τ,
 * ż = e, ẇ = (e − w)/τ with e = −x */
static void exact_pid(double kp, double ki, double kd, double tau, double t, double out[4])
{
  double A[16] = {0,        1, 0, 0,       (-kp - kd / tau) / MASS, 0, ki / MASS, -kd / (tau * MASS), -1, 0, 0, 0,
                  -1 / tau, 0, 0, -1 / tau};
  for (int i = 0; i < 16; i++) A[i] *= t;
  double E[16], x0[4] = {-A0, 0, 0, A0};
  expm4(A, E);
  for (int r = 0; r < 4; r++) {
    out[r] = 0;
    for (int c = 0; c < 4; c++) out[r] += E[4 * r + c] * x0[c];
  }
}

static void test_pid_exact(void)
{
  double kp, ki, kd, tau;
  rule_gains(&kp, &ki, &kd, &tau);
  ns_model* m = mass_model(0.5, 1e4, NS_SERVO_CONTINUOUS, 0, kp, ki, kd, tau, 0);
  ns_error err;
  CHECK(ns_model_compile(m, &err) == NS_OK);
  CHECK(m->nstate == 12 + 3 * NS_SERVO_STATES);
  ns_recording* r = run(m, NULL, 0);
  CHECK(r != NULL);
  if (!r) return;
  double* x = malloc((size_t)r->n * sizeof(double));
  double* xa = malloc((size_t)r->n * sizeof(double));
  double dev = 0;
  for (int i = 0; i < r->n; i++) {
    double ex[4];
    exact_pid(kp, ki, kd, tau, r->t[i], ex);
    x[i] = pos(m, r, i), xa[i] = ex[0];
    dev = fmax(dev, fabs(x[i] - xa[i]));
    /* the recorded command and error are the law's */
    CHECK_NEAR(r->te[3 * i], -x[i], 1e-22);
  }
  double os, ts, osa, tsa;
  step_metrics(r->t, x, r->n, &os, &ts);
  step_metrics(r->t, xa, r->n, &osa, &tsa);
  printf("PID (rule, 20 Hz, 45°): overshoot %.5f %% (exact %.5f %%), settling %.4f s (exact %.4f s), "
         "max |x − exact| %.3g of the step\n",
         100 * os / A0, 100 * osa / A0, ts, tsa, dev / A0);
  CHECK_REL(os, osa, 0.01);
  CHECK_REL(ts, tsa, 0.01);
  CHECK(dev < 1e-5 * A0);
  free(x), free(xa);
  ns_recording_free(r);
  ns_model_free(m);
}

/* the sampled controller (ZOH) tends to the continuous one: its deviation
 * falls about as the servo period */
static void test_sampled_converges(void)
{
  double kp, ki, kd, tau;
  rule_gains(&kp, &ki, &kd, &tau);
  ns_model* mc = mass_model(0.3, 1e5, NS_SERVO_CONTINUOUS, 0, kp, ki, kd, tau, 0);
  ns_error err;
  CHECK(ns_model_compile(mc, &err) == NS_OK);
  mc->settings.integrator = NS_ERK;
  ns_recording* rc = run(mc, NULL, 0);
  CHECK(rc != NULL);
  const double rates[3] = {1e3, 1e4, 1e5};
  double dev[3];
  for (int k = 0; k < 3; k++) {
    ns_model* m = mass_model(0.3, 1e5, NS_SERVO_SAMPLED, rates[k], kp, ki, kd, tau, 0);
    m->settings.integrator = NS_ERK;
    CHECK(ns_model_compile(m, &err) == NS_OK);
    CHECK(m->nstate == 12);
    ns_recording* r = run(m, NULL, 0);
    CHECK(r != NULL && rc != NULL && r->n == rc->n);
    dev[k] = 0;
    for (int i = 0; r && rc && i < r->n; i++) dev[k] = fmax(dev[k], fabs(pos(m, r, i) - pos(mc, rc, i)));
    /* the command is held: constant between servo samples */
    if (r && k == 0) CHECK(r->u[3 * 5] == r->u[3 * 9] && r->u[3 * 101] != r->u[3 * 99]);
    printf("sampled at %6.0f Hz: max |x − continuous| = %.4g of the step\n", rates[k], dev[k] / A0);
    ns_recording_free(r);
    ns_model_free(m);
  }
  CHECK(dev[1] < dev[0] / 5 && dev[2] < dev[1] / 5);
  CHECK(dev[2] < 2e-3 * A0);
  ns_recording_free(rc);
  ns_model_free(mc);
}

/* the rule: |C N P|(jω_c) = 1 and arg = −180° + PM, with and without a notch */
static void test_rule(void)
{
  ns_notch nt = {90.0, 0.02, 0.3};
  for (int with = 0; with < 2; with++) {
    double kp, ki, kd, tau;
    ns_error err;
    CHECK(ns_servo_design(MASS, 30.0, 40 * NS_PI / 180, 8.0, with, &nt, &kp, &ki, &kd, &tau, &err) == NS_OK);
    double w = 2 * NS_PI * 30.0;
    double complex s = I * w, C = kp + ki / s + kd * s / (tau * s + 1), P = 1 / (MASS * s * s), N = 1;
    double wn = 2 * NS_PI * nt.f_hz;
    if (with) N = (s * s + 2 * nt.zeta_z * wn * s + wn * wn) / (s * s + 2 * nt.zeta_p * wn * s + wn * wn);
    double complex L = C * N * P;
    double pm = carg(L) * 180 / NS_PI + 180;
    printf("rule (30 Hz, 40°%s): |L(jω_c)| = %.12f, phase margin %.9f°\n", with ? ", notch at 90 Hz" : "", cabs(L), pm);
    CHECK_NEAR(cabs(L), 1.0, 1e-12);
    CHECK_NEAR(pm, 40.0, 1e-9);
    CHECK(kp > 0 && ki > 0 && kd > 0 && tau > 0);
  }
  double a, b, c, d;
  ns_error err;
  CHECK(ns_servo_design(MASS, 30.0, 85 * NS_PI / 180, 8.0, 0, NULL, &a, &b, &c, &d, &err) == NS_EINVAL);
  CHECK(strstr(err.msg, "needs a lead of 90°") != NULL);
}

static void test_bad_input(void)
{
  ns_error err;
  /* a servo rate above the sample rate */
  ns_model* m = mass_model(0.1, 1e4, NS_SERVO_SAMPLED, 2e4, 1, 0, 0, 0, 0);
  CHECK(ns_model_compile(m, &err) == NS_EINVAL);
  CHECK(strstr(err.msg, "servo: rate 20000 Hz is above the sample rate 10000 Hz") != NULL);
  printf("bad input: %s\n", err.msg);
  ns_model_free(m);
  /* y controlled, but the only motor is along x */
  m = mass_model(0.1, 1e4, NS_SERVO_CONTINUOUS, 0, 1, 0, 0, 0, 1);
  CHECK(ns_model_compile(m, &err) == NS_EINVAL);
  CHECK(strstr(err.msg, "servo on axis y: the model has no motor along y") != NULL);
  printf("bad input: %s\n", err.msg);
  ns_model_free(m);
  /* yaw needs the pair of x motors */
  m = mass_model(0.1, 1e4, NS_SERVO_CONTINUOUS, 0, 1, 0, 0, 0, 0);
  m->servo.axis[NS_SERVO_THZ].on = 1, m->servo.axis[NS_SERVO_THZ].kp = 1;
  CHECK(ns_model_compile(m, &err) == NS_EINVAL);
  CHECK(strstr(err.msg, "servo on axis θz: the yaw moment is steered by two x motors or more, the model has 1") !=
        NULL);
  printf("bad input: %s\n", err.msg);
  ns_model_free(m);
  /* interferometer feedback without a solver */
  m = mass_model(0.1, 1e4, NS_SERVO_CONTINUOUS, 0, 1, 0, 0, 0, 0);
  m->servo.source = NS_SERVO_MEAS_IFM;
  CHECK(ns_model_compile(m, &err) == NS_EINVAL);
  CHECK(strstr(err.msg, "the displacement solver does not measure x") != NULL);
  ns_model_free(m);
  /* negative damping: the loop diverges and the run stops with the axis and time */
  const double wn = 2 * NS_PI * 20;
  for (int mode = NS_SERVO_CONTINUOUS; mode <= NS_SERVO_SAMPLED; mode++) {
    m = mass_model(2.0, 1e4, (ns_servo_mode)mode, 1e4, MASS * wn * wn, 0, -2 * 0.2 * MASS * wn, 1e-4, 0);
    m->settings.integrator = NS_ERK;
    CHECK(ns_model_compile(m, &err) == NS_OK);
    char msg[512];
    ns_recording* r = run(m, msg, sizeof msg);
    CHECK(r == NULL);
    CHECK(strstr(msg, "servo unstable on axis x at t = ") != NULL);
    printf("bad input (%s): %s\n", mode == NS_SERVO_SAMPLED ? "sampled" : "continuous", msg);
    ns_model_free(m);
  }
}

int main(void)
{
  test_rule();
  test_pd_second_order();
  test_pid_exact();
  test_sampled_converges();
  test_bad_input();
  CHECK_DONE();
}
