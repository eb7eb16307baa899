/* The ground's motion (a floor's spectral sum: hundreds of cosines) is a
 * function of time alone, so ns_data_set_state evaluates it once per distinct
 * time: the corrector's iterations at one time, the touch-down guards at the
 * step's end and a sample there reuse it. Checked with a counting ground
 * function: the same time twice is one call, and the pose is the one of that
 * time; a rest state (the equilibrium's) holds the ground still and the next
 * moving state is computed afresh; an Adams run calls it at most once per
 * step, failed step, sample and restart (before: at every RHS, guard and
 * sample, about 3 per step). */
#include <stdlib.h>

#include "check.h"
#include "kit.h"
#include "ns_elements.h"
#include "ns_sim.h"

static long calls;

/* z = 1 nm · sin(2π·50 Hz · t) */
static void ground(const void* ctx, double t, double u[6], double udot[6])
{
  (void)ctx;
  const double w = 2 * 3.14159265358979323846 * 50.0;
  calls++;
  for (int j = 0; j < 6; j++) u[j] = udot[j] = 0.0;
  u[2] = 1e-9 * sin(w * t);
  udot[2] = 1e-9 * w * cos(w * t);
}

int main(void)
{
  ns_error err;
  ns_model* m = ns_model_create();
  double J[9] = {1e-3, 0, 0, 0, 1e-3, 0, 0, 0, 1e-3}, r0[3] = {0, 0, 10e-6};
  int b = ns_model_add_body(m, "puck", 1.0, J, r0, 0, &err);
  const double o[3] = {0, 0, 0}, u[3] = {1, 0, 0}, n[3] = {0, 0, 1};
  ns_pad_params p = {0};
  p.surface = ns_model_add_surface(m, "floor", NS_GROUND, o, u, n, &err);
  p.marker = marker_at(m, "F", b, 0, 0, 0);
  p.h0_m = 10e-6, p.hmin_m = 0.5e-6, p.c_Nspm = 100.0, p.preload = NS_PRELOAD_NONE;
  p.load.kind = NS_LOAD_LINEAR, p.load.f0_N = 0.0, p.load.k0_Npm = 1e6, p.load.hr_m = 10e-6;
  CHECK(ns_add_pad(m, "pad_1", &p, &err) >= 0);
  m->op_marker = p.marker;
  m->ground_fn = ground;
  dwell(m, 0.05);
  m->settings.integrator = NS_ADAMS;
  m->settings.sample_rate_hz = 1e3;
  CHECK(ns_model_compile(m, &err) == NS_OK);
  ns_data* d = ns_data_create(m);
  double* x = calloc((size_t)m->nstate, sizeof(double));

  ns_data_set_state(m, d, 0.01, x);
  ns_data_set_state(m, d, 0.01, x);
  CHECK_MSG(calls == 1, "two states at t = 0.01 s: %ld ground evaluations", calls);
  ns_data_set_state(m, d, 0.015, x);
  CHECK(calls == 2);
  CHECK_MSG(fabs(d->ground.T.p[2] - 1e-9 * sin(2 * 3.14159265358979323846 * 50.0 * 0.015)) < 1e-24,
            "the ground at t = 0.015 s: z = %.6g m", d->ground.T.p[2]);
  CHECK(ns_data_set_rest(m, d, x) == 0); /* t = 0, the ground still */
  CHECK_MSG(calls == 2 && d->ground.T.p[2] == 0.0, "at rest the ground is still (z = %g m)", d->ground.T.p[2]);
  ns_data_set_state(m, d, 0.015, x);
  CHECK_MSG(calls == 3 && d->ground.T.p[2] != 0.0, "moving again: evaluated afresh (%ld calls)", calls);

  ns_recording* rec = ns_recording_create(m);
  ns_run_stats st;
  calls = 0;
  int rc = ns_simulate(m, d, x, rec, &st);
  CHECK_MSG(rc == NS_OK, "%s", d->err.msg);
  long bound = st.steps + st.err_test_fails + st.conv_fails + rec->n + 10;
  printf("adams: %ld steps, %ld RHS, %ld guard evaluations, %d samples: %ld ground evaluations (bound %ld)\n", st.steps,
         st.rhs_evals, st.root_evals, rec->n, calls, bound);
  CHECK_MSG(calls <= bound, "%ld ground evaluations for %ld steps and %d samples", calls, st.steps, rec->n);
  free(x);
  ns_recording_free(rec);
  ns_data_free(d);
  ns_model_free(m);
  CHECK_DONE();
}
