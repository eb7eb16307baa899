/* A trajectory's breakpoints are integrated exactly on both sides: a free
 * body riding x feels only the reference's inertial force −m·a_ref(t), which
 * jumps at every breakpoint of a trapezoidal move, so its deviation is
 * δx(t) = −(s(t) − s(0)) piece by piece (parabolas, lines). Every integrator,
 * at tight tolerances, must follow those pieces to 1e-12 of the move's length
 * at every sample, also on the samples that fall on breakpoints; a right-hand
 * side that sees the next piece at a stop time integrates the last step
 * across the jump and misses it. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "ns_sim.h"

static double run(ns_integrator integ, double* worst_t)
{
  ns_error err;
  ns_model* m = ns_model_create();
  double J[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, r0[3] = {0, 0, 0};
  int b = ns_model_add_body(m, "slider", 10.0, J, r0, NS_RIDES_X, &err);
  CHECK(b == 0);
  ns_pose T;
  ns_pose_identity(&T);
  m->op_marker = ns_model_add_marker(m, "op", b, &T, &err);
  /* rest 0.05 s, a trapezoid of 5 mm at 0.1 m/s and 2 m/s² (breakpoints at
   * 0.1, 0.1, 0.05 s intervals, none on the 1 kHz sample grid but the first), rest */
  ns_segment seg[3] = {
      {.kind = NS_SEG_DWELL, .duration_s = 0.05},
      {.kind = NS_SEG_MOVE,
       .axis = 0,
       .distance_m = 0.005,
       .vmax = 0.1,
       .amax = 2.0,
       .jmax = 0.0,
       .role = NS_ROLE_SCAN},
      {.kind = NS_SEG_DWELL, .duration_s = 0.0123},
  };
  CHECK(ns_trajectory_build(&m->traj, seg, 3, 0.0, &err) == NS_OK);
  m->settings.integrator = integ;
  m->settings.rtol = 1e-13;
  m->settings.atol_pos_m = 1e-18;
  m->settings.atol_vel_mps = 1e-16;
  m->settings.sample_rate_hz = 1e3;
  CHECK(ns_model_compile(m, &err) == NS_OK);
  ns_data* d = ns_data_create(m);
  ns_recording* rec = ns_recording_create(m);
  double* x = calloc((size_t)m->nstate, sizeof(double));
  ns_run_stats st;
  int rc = ns_simulate(m, d, x, rec, &st);
  CHECK_MSG(rc == NS_OK, "%s", d->err.msg);
  double worst = 0.0;
  for (int i = 0; i < rec->n; i++) {
    double s[2];
    ns_trajectory_eval(&m->traj, rec->t[i], s, NULL, NULL);
    double dx = rec->state[(size_t)m->nstate * i]; /* δx of the slider */
    double e = fabs(dx + s[0]);
    if (e > worst) worst = e, *worst_t = rec->t[i];
  }
  CHECK(rec->n == (int)floor(ns_trajectory_duration(&m->traj) * 1e3 + 1e-9) + 1);
  free(x);
  ns_recording_free(rec);
  ns_data_free(d);
  ns_model_free(m);
  return worst;
}

int main(void)
{
  static const char* names[] = {"bdf_dense", "bdf_klu", "adams", "erk"};
  const ns_integrator kinds[] = {NS_BDF_DENSE, NS_BDF_KLU, NS_ADAMS, NS_ERK};
  for (int k = 0; k < 4; k++) {
    double t = 0.0, e = run(kinds[k], &t);
    printf("%-9s largest |δx + s| = %.3g m (%.3g of the move) at t = %.4f s\n", names[k], e, e / 0.005, t);
    CHECK_MSG(e <= 1e-12 * 0.005, "%s misses the analytic pieces by %.3g m at t = %.4f s", names[k], e, t);
  }
  CHECK_DONE();
}
