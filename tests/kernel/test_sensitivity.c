/* Forward sensitivities (sensitivity.c) on a 1-DOF pad oscillator against the
 * analytic ∂z/∂k. A 1 kg puck (held in x, y and its rotations by a bushing
 * with no z stiffness) under gravity on a linear pad of stiffness k
 * (no damping) over a floor that moves as u = U sin ωt: m z̈ = −k (z − u) − m g,
 * at rest at the equilibrium z_eq = −m g/k, so
 *   z(t) = −m g/k + U A (sin ωt − (ω/ωn) sin ωn t),  A = ωn²/(ωn² − ω²), ωn² = k/m,
 * and ∂z/∂k = m g/k² + (∂z/∂ωn)/(2 m ωn). The run records e_z = z − u (the
 * operating point in the floor's frame), whose k-derivative is ∂z/∂k.
 * Tolerance: |∂e_z/∂k − analytic| ≤ 1e-5 · max |analytic| at every sample
 * (rtol 1e-10, atol 1e-16 m), with BDF (Newton) and Adams (fixed point).
 * The flatness map: over a floor waved as e = A cos(2π u/λ + φ) (tabulated
 * along the pad's path), the gap is z − e at the pad's point, so for the
 * linear pad ∂e_z/∂(amplitude factor) = e(0) and ∂e_z/∂(the pad marker's x)
 * = ∂e/∂u(0) = −A (2π/λ) sin φ at every sample (the moment arm's effect on
 * e_z is second order: the marker sits under the operating point); the
 * same bound.
 * Also: the metric derivatives against differences of the metrics, and the
 * refusals (unknown kind, the operating point, ERK, a sampled servo). */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "kit.h"
#include "ns_elements.h"
#include "ns_metrics.h"
#include "ns_sensitivity.h"
#include "ns_sim.h"

#define PI 3.14159265358979323846
static const double U = 1e-7, W = 2 * PI * 50.0, K = 1e7, MASS = 1.0;

static void floor_motion(const void* ctx, double t, double u[6], double udot[6])
{
  (void)ctx;
  for (int j = 0; j < 6; j++) u[j] = udot[j] = 0.0;
  u[2] = U * sin(W * t);
  udot[2] = U * W * cos(W * t);
}

static double dz_dk(double t)
{
  double wn = sqrt(K / MASS), q = wn * wn - W * W, A = wn * wn / q, dA = -2 * wn * W * W / (q * q);
  double shape = sin(W * t) - W / wn * sin(wn * t);
  double dshape = W / (wn * wn) * sin(wn * t) - W / wn * t * cos(wn * t);
  return MASS * NS_G_STANDARD / (K * K) + U * (dA * shape + A * dshape) / (2 * MASS * wn);
}

static const double MAP_A = 0.2e-6, MAP_L = 2e-3, MAP_PHI = 1.0;

/* the oscillator; waved: its floor waved by the map above */
static ns_model* oscillator(ns_integrator integ, int waved)
{
  ns_error err;
  ns_model* m = ns_model_create();
  double J[9] = {1e-3, 0, 0, 0, 1e-3, 0, 0, 0, 1e-3}, r0[3] = {0, 0, 10e-6};
  int b = ns_model_add_body(m, "puck", MASS, J, r0, 0, &err);
  CHECK(ns_model_add_element(m, &ns_gravity_ops, "gravity", b, NS_GROUND, NULL, &err) >= 0);
  const double o[3] = {0, 0, 0}, u[3] = {1, 0, 0}, n[3] = {0, 0, 1};
  ns_pad_params p = {0};
  p.surface = ns_model_add_surface(m, "floor", NS_GROUND, o, u, n, &err);
  if (waved) {
    ns_map map = {0};
    const double amp[1] = {MAP_A}, lam[1] = {MAP_L}, ang[1] = {0.0}, ph[1] = {MAP_PHI};
    CHECK_MSG(ns_map_waviness(&map, 1, amp, lam, ang, ph, &err) == NS_OK, "%s", err.msg);
    CHECK_MSG(ns_model_set_surface_map(m, p.surface, &map, &err) == NS_OK, "%s", err.msg);
  }
  p.marker = marker_at(m, "F", b, 0, 0, 0);
  p.h0_m = 10e-6, p.hmin_m = 0.5e-6, p.c_Nspm = 0.0, p.preload = NS_PRELOAD_NONE;
  p.load.kind = NS_LOAD_LINEAR, p.load.f0_N = 0.0, p.load.k0_Npm = K, p.load.hr_m = 10e-6;
  CHECK(ns_add_pad(m, "pad", &p, &err) >= 0);
  /* the other five DOFs held by a bushing with no z stiffness */
  ns_bushing_params bp = {0};
  bp.marker_a = marker_at(m, "B_puck", b, 0, 0, 0);
  bp.marker_b = marker_at(m, "B_floor", NS_GROUND, 0, 0, 10e-6);
  const double kb[6] = {1e6, 1e6, 0, 1e3, 1e3, 1e3};
  for (int i = 0; i < 6; i++) bp.K[7 * i] = kb[i], bp.C[7 * i] = 0.01 * kb[i];
  CHECK(ns_add_bushing(m, "holder", &bp, &err) >= 0);
  m->op_marker = marker_at(m, "O", b, 0, 0, 0);
  m->ground_fn = floor_motion;
  dwell(m, 0.05);
  m->settings.integrator = integ;
  m->settings.rtol = 1e-10;
  m->settings.atol_pos_m = m->settings.atol_ang_rad = 1e-16;
  m->settings.atol_vel_mps = m->settings.atol_omega_radps = 1e-13;
  m->settings.eq_ftol_N = 1e-12;
  m->settings.sample_rate_hz = 2e3;
  CHECK_MSG(ns_model_compile(m, &err) == NS_OK, "%s", err.msg);
  return m;
}

static void run(ns_integrator integ, const char* label)
{
  ns_model* m = oscillator(integ, 0);
  ns_error err;
  ns_sens_param P = {"k", K, 1, {{0}}};
  CHECK_MSG(ns_sens_target_resolve(m, "pad.load.k0", "pad", 0, 1.0, &P.target[0], &err) == NS_OK, "%s", err.msg);
  ns_data* d = ns_data_create(m);
  double* x0 = calloc((size_t)m->nstate, sizeof(double));
  ns_eq_report rep;
  CHECK_MSG(ns_equilibrium(m, d, x0, &rep) == NS_OK, "%s", d->err.msg);
  double s0[NS_BODY_STATES];
  CHECK(ns_sens_initial(m, d, x0, 1, &P, s0) == NS_OK);
  double want0 = MASS * NS_G_STANDARD / (K * K);
  printf("%s: ∂z_eq/∂k = %.9g (analytic %.9g) m/(N/m)\n", label, s0[2], want0);
  CHECK_NEAR(s0[2], want0, 1e-6 * want0);
  ns_recording* rec = ns_recording_create(m);
  const int nsig = ns_sens_nsignal(m);
  CHECK(nsig == 6);
  double* de = malloc((size_t)rec->cap * (size_t)nsig * sizeof(double));
  ns_run_stats st;
  int rc = ns_sens_simulate(m, d, x0, 1, &P, rec, &st, de);
  CHECK_MSG(rc == NS_OK, "%s", d->err.msg);
  CHECK_MSG(((ns_pad_params*)m->element[1].p)->load.k0_Npm == K, "k restored after the run");
  double scale = 0.0, worst = 0.0;
  for (int i = 0; i < rec->n; i++) scale = fmax(scale, fabs(dz_dk(rec->t[i])));
  for (int i = 0; i < rec->n; i++) worst = fmax(worst, fabs(de[(size_t)i * nsig + 2] - dz_dk(rec->t[i])));
  printf("%s: %d samples, %ld steps; max |∂e_z/∂k − analytic| = %.3g of max %.3g (relative %.2g)\n", label, rec->n,
         st.steps, worst, scale, worst / scale);
  CHECK(rec->n == rec->cap);
  CHECK_MSG(worst <= 1e-5 * scale, "%s: relative error %.3g > 1e-5", label, worst / scale);
  free(de), free(x0);
  ns_recording_free(rec);
  ns_data_free(d);
  ns_model_free(m);
}

/* ∂mean, ∂std, ∂rms of a group along dx against central differences of ns_stats_group */
static void metric_derivatives(void)
{
  enum { N = 200 };
  double x[N], dx[N], xp[N], xm[N];
  unsigned char ph[N];
  for (int i = 0; i < N; i++) {
    x[i] = 1.0 + sin(0.1 * i);
    dx[i] = cos(0.037 * i) + 0.5;
    ph[i] = i < 100 ? NS_PHASE_STEP : NS_PHASE_SETTLE;
  }
  const double h = 1e-6;
  for (int i = 0; i < N; i++) xp[i] = x[i] + h * dx[i], xm[i] = x[i] - h * dx[i];
  for (int g = 0; g < NS_GROUP_COUNT; g++) {
    double dm, ds, dr;
    ns_stats sp, sm;
    ns_stats_group_derivative(x, dx, ph, N, (ns_group)g, &dm, &ds, &dr);
    ns_stats_group(xp, ph, N, (ns_group)g, &sp);
    ns_stats_group(xm, ph, N, (ns_group)g, &sm);
    if (sp.n == 0) {
      CHECK(isnan(dm) && isnan(ds) && isnan(dr));
      continue;
    }
    CHECK_NEAR(dm, (sp.mean - sm.mean) / (2 * h), 1e-8);
    CHECK_NEAR(ds, (sp.std - sm.std) / (2 * h), 1e-7);
    CHECK_NEAR(dr, (sp.rms - sm.rms) / (2 * h), 1e-8);
  }
}

static void refusals(void)
{
  ns_model* m = oscillator(NS_BDF_DENSE, 0);
  ns_error err;
  ns_sens_target t;
  CHECK(ns_sens_target_resolve(m, "pad.stiffness", "pad", 0, 1.0, &t, &err) == NS_EINVAL);
  CHECK_MSG(strstr(err.msg, "unknown field kind 'pad.stiffness'") && strstr(err.msg, "pad.load.k0"), "%s", err.msg);
  CHECK(ns_sens_target_resolve(m, "marker.p", "O", 2, 1.0, &t, &err) == NS_EINVAL);
  CHECK_MSG(strstr(err.msg, "the operating point"), "%s", err.msg);
  CHECK(ns_sens_target_resolve(m, "surface.amp", "wall", 0, 1.0, &t, &err) == NS_EINVAL);
  CHECK_MSG(strstr(err.msg, "no surface 'wall'"), "%s", err.msg);
  CHECK(ns_sens_target_resolve(m, "pad.load.a", "pad", 0, 1.0, &t, &err) == NS_EINVAL);
  CHECK_MSG(strstr(err.msg, "not Richards"), "%s", err.msg);
  CHECK(ns_sens_target_resolve(m, "pad.c", "gravity", 0, 1.0, &t, &err) == NS_EINVAL);
  CHECK_MSG(strstr(err.msg, "needs a pad"), "%s", err.msg);
  CHECK(ns_sens_target_resolve(m, "bushing.K", "pad", 0, 1.0, &t, &err) == NS_EINVAL);
  CHECK(ns_sens_target_resolve(m, "body.mass", "nobody", 0, 1.0, &t, &err) == NS_EINVAL);
  CHECK_MSG(strstr(err.msg, "no body 'nobody'"), "%s", err.msg);
  CHECK(ns_sens_target_resolve(m, "body.mass", "puck", 1, 1.0, &t, &err) == NS_EINVAL);
  CHECK_MSG(strstr(err.msg, "component 1, expected 0 to 0"), "%s", err.msg);
  m->settings.integrator = NS_ERK;
  CHECK(ns_sens_check(m, &err) == NS_EINVAL);
  CHECK_MSG(strstr(err.msg, "CVODES integrator") && strstr(err.msg, "erk"), "%s", err.msg);
  m->settings.integrator = NS_BDF_DENSE;
  m->servo.mode = NS_SERVO_SAMPLED;
  CHECK(ns_sens_check(m, &err) == NS_EINVAL);
  CHECK_MSG(strstr(err.msg, "sampled servo"), "%s", err.msg);
  m->servo.mode = NS_SERVO_NONE;
  ns_model_free(m);
}

/* ∂e_z/∂(the floor's amplitude factor) and ∂e_z/∂(the pad marker's x) over the waved floor */
static void map_targets(void)
{
  ns_model* m = oscillator(NS_BDF_DENSE, 1);
  ns_error err;
  ns_sens_param P[2] = {{"amp", 1.0, 1, {{0}}}, {"F.x", 0.01, 1, {{0}}}};
  CHECK_MSG(ns_sens_target_resolve(m, "surface.amp", "floor", 0, 1.0, &P[0].target[0], &err) == NS_OK, "%s", err.msg);
  CHECK_MSG(ns_sens_target_resolve(m, "marker.p", "F", 0, 1.0, &P[1].target[0], &err) == NS_OK, "%s", err.msg);
  CHECK(P[0].target[0].nominal == 1.0);
  ns_data* d = ns_data_create(m);
  double* x0 = calloc((size_t)m->nstate, sizeof(double));
  ns_eq_report rep;
  CHECK_MSG(ns_equilibrium(m, d, x0, &rep) == NS_OK, "%s", d->err.msg);
  ns_recording* rec = ns_recording_create(m);
  const int nsig = ns_sens_nsignal(m);
  double* de = malloc((size_t)rec->cap * 2 * (size_t)nsig * sizeof(double));
  ns_run_stats st;
  CHECK_MSG(ns_sens_simulate(m, d, x0, 2, P, rec, &st, de) == NS_OK, "%s", d->err.msg);
  CHECK_MSG(m->surface[0].amp == 1.0 && m->marker[((ns_pad_params*)m->element[1].p)->marker].T.p[0] == 0.0,
            "the fields restored after the run");
  const double k = 2 * PI / MAP_L, want[2] = {MAP_A * cos(MAP_PHI), -MAP_A * k * sin(MAP_PHI)};
  for (int q = 0; q < 2; q++) {
    double worst = 0.0;
    for (int i = 0; i < rec->n; i++) worst = fmax(worst, fabs(de[((size_t)i * 2 + q) * nsig + 2] - want[q]));
    printf("waved floor: max |∂e_z/∂%s − analytic %.6g| = %.3g (relative %.2g) over %d samples\n", P[q].name, want[q],
           worst, worst / fabs(want[q]), rec->n);
    CHECK_MSG(worst <= 1e-5 * fabs(want[q]), "%s: relative error %.3g > 1e-5", P[q].name, worst / fabs(want[q]));
  }
  free(de), free(x0);
  ns_recording_free(rec);
  ns_data_free(d);
  ns_model_free(m);
}

int main(void)
{
  map_targets();
  run(NS_BDF_DENSE, "bdf_dense");
  run(NS_ADAMS, "adams");
  metric_derivatives();
  refusals();
  CHECK_DONE();
}
