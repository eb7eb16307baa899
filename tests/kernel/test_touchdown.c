/* Touch-down is found at the right time: a 1 kg puck on one pad of linear
 * stiffness k (no damping, no preload, no gravity) thrown at the floor with
 * velocity v0 from the pad's rated gap h_r oscillates as
 * h(t) = h_r + (v0/ω) sin ωt, ω = √(k/m), and reaches h_min at
 * t* = asin((h_r − h_min) ω / |v0|) / ω. The guards are checked after every
 * step and a touch-down is located within the step: every integrator must
 * report it within 1e-9 s of t*, for a steep approach and for a grazing one
 * (the gap's rate at h_min 7 times smaller), and a throw whose lowest gap
 * stays 0.1 µm above h_min runs to the end. Stepping one step at a time keeps
 * the integrators' limit of steps per output interval (settings.max_steps):
 * 3 steps are too few for the first 0.1 ms. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "kit.h"
#include "ns_elements.h"
#include "ns_sim.h"

static const double K = 1e6, HR = 10e-6, HMIN = 0.5e-6, MASS = 1.0;

/* the run's status; *t the touch-down time reported */
static int run(ns_integrator integ, double v0, long max_steps, double* t, char* msg, size_t len)
{
  ns_error err;
  ns_model* m = ns_model_create();
  double J[9] = {1e-3, 0, 0, 0, 1e-3, 0, 0, 0, 1e-3}, r0[3] = {0, 0, HR};
  int b = ns_model_add_body(m, "puck", MASS, J, r0, 0, &err);
  const double o[3] = {0, 0, 0}, u[3] = {1, 0, 0}, n[3] = {0, 0, 1};
  ns_pad_params p = {0};
  p.surface = ns_model_add_surface(m, "floor", NS_GROUND, o, u, n, &err);
  p.marker = marker_at(m, "F", b, 0, 0, 0);
  p.h0_m = HR, p.hmin_m = HMIN, p.preload = NS_PRELOAD_NONE;
  p.load.kind = NS_LOAD_LINEAR, p.load.f0_N = 0.0, p.load.k0_Npm = K, p.load.hr_m = HR;
  CHECK(ns_add_pad(m, "pad_1", &p, &err) >= 0);
  m->op_marker = p.marker;
  dwell(m, 0.004);
  m->settings.integrator = integ;
  m->settings.rtol = 1e-12;
  m->settings.atol_pos_m = 1e-17;
  m->settings.atol_vel_mps = 1e-14;
  if (max_steps) m->settings.max_steps = max_steps;
  CHECK(ns_model_compile(m, &err) == NS_OK);
  ns_data* d = ns_data_create(m);
  ns_recording* rec = ns_recording_create(m);
  double* x = calloc((size_t)m->nstate, sizeof(double));
  x[8] = v0; /* ż */
  ns_run_stats st;
  int rc = ns_simulate(m, d, x, rec, &st);
  *t = d->err.t_s;
  snprintf(msg, len, "%s", d->err.msg);
  free(x);
  ns_recording_free(rec);
  ns_data_free(d);
  ns_model_free(m);
  return rc;
}

int main(void)
{
  static const char* names[] = {"bdf_dense", "bdf_klu", "adams", "erk"};
  const ns_integrator kinds[] = {NS_BDF_DENSE, NS_BDF_KLU, NS_ADAMS, NS_ERK};
  const double w = sqrt(K / MASS);
  const double throws[2] = {-0.05, -0.0096}; /* lowest gap HR − |v0|/ω: −40 µm (steep), 0.4 µm (grazing) */
  char msg[512];
  for (int k = 0; k < 4; k++) {
    for (int c = 0; c < 2; c++) {
      double v0 = throws[c], want = asin((HR - HMIN) * w / -v0) / w, t = NAN;
      int rc = run(kinds[k], v0, 0, &t, msg, sizeof msg);
      printf("%-9s v0 = %g m/s: touch-down at %.12f s, analytic %.12f s (%.2g s)\n", names[k], v0, t, want, t - want);
      CHECK_MSG(rc == NS_ETOUCHDOWN, "%s, v0 = %g: status %d (%s)", names[k], v0, rc, msg);
      CHECK_MSG(fabs(t - want) <= 1e-9, "%s, v0 = %g: touch-down at %.12f s, analytic %.12f s", names[k], v0, t, want);
      CHECK_MSG(strstr(msg, "bearing touch-down: pad 'pad_1' gap") && strstr(msg, "reached h_min 0.5 µm"), "%s", msg);
    }
    /* lowest gap 0.6 µm: no touch-down */
    double t = NAN;
    int rc = run(kinds[k], -0.0094, 0, &t, msg, sizeof msg);
    CHECK_MSG(rc == NS_OK, "%s, v0 = -0.0094 m/s (lowest gap 0.6 µm): status %d (%s)", names[k], rc, msg);
    rc = run(kinds[k], -0.05, 3, &t, msg, sizeof msg);
    CHECK_MSG(rc == NS_ESOLVER && strstr(msg, "TOO_MUCH_WORK") && strstr(msg, "mxstep steps"),
              "%s with max_steps 3: status %d (%s)", names[k], rc, msg);
  }
  CHECK_DONE();
}
