/* A pad's tabulated flatness path (kernel/src/pad.c) against direct
 * evaluation of the map: a carriage riding x on one pad over a wavy floor
 * (two cosines, 0.5 and 0.2 µm, λ = 2 and 3 mm, oblique), moving at up to
 * 0.25 m/s. At random times and random deviations (|δ| ≤ 1 µm per
 * component, µrad tilts, mm/s and mrad/s rates) the gap and its rate from
 * the table must match the direct evaluation (settings.direct_maps):
 *   gap: third order |δ|³ A k³/6 ≈ 3e-14 m, plus the Hermite interpolation
 *        in t (Δs k)⁴ A / 384 ≈ 5e-14 m  → bound 2e-13 m (the node
 *        intervals around the move's breakpoints, where p̈ jumps, are
 *        evaluated directly: a Hermite cell there misses by ≈ 1.3e-12 m);
 *   rate: the slope at the actual point, second order |δ|² A k³/2 · v
 *        ≈ 2e-8 m/s → bound 1e-7 m/s.
 * A first-order table (no ½δᵀHδ, the nominal slope in ḣ) misses by
 * ½|δ|² A k² ≈ 1.5e-11 m and |δ| A k² v ≈ 2e-6 m/s. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "ns_elements.h"
#include "ns_sim.h"

#define K0 1e8   /* N/m */
#define C0 1e4   /* N·s/m */
#define H0 10e-6 /* m */

static ns_model* build(int direct)
{
  ns_error err;
  ns_model* m = ns_model_create();
  double J[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, r0[3] = {0, 0, H0 + 0.02}, o[3] = {0, 0, 0}, u[3] = {1, 0, 0},
         n[3] = {0, 0, 1};
  int b = ns_model_add_body(m, "carriage", 5.0, J, r0, NS_RIDES_X, &err);
  ns_pose T;
  ns_pose_identity(&T);
  T.p[0] = 0.031, T.p[1] = -0.017, T.p[2] = -0.02; /* the pad's face, H0 above the floor */
  int mk = ns_model_add_marker(m, "pad_face", b, &T, &err);
  int sf = ns_model_add_surface(m, "floor", NS_GROUND, o, u, n, &err);
  const double amp[2] = {0.5e-6, 0.2e-6}, lam[2] = {2e-3, 3e-3}, ang[2] = {0.5, -1.1}, ph[2] = {0.3, 2.0};
  CHECK(ns_map_waviness(&m->surface[sf].map, 2, amp, lam, ang, ph, &err) == NS_OK);
  ns_pad_params p = {0};
  p.marker = mk, p.surface = sf, p.h0_m = H0, p.hmin_m = 1e-6, p.c_Nspm = C0;
  p.load.kind = NS_LOAD_LINEAR, p.load.f0_N = 0, p.load.k0_Npm = K0, p.load.hr_m = H0;
  CHECK(ns_add_pad(m, "pad", &p, &err) >= 0);
  m->op_marker = mk;
  ns_segment seg[3] = {
      {.kind = NS_SEG_DWELL, .duration_s = 0.01},
      {.kind = NS_SEG_MOVE, .axis = 0, .distance_m = 0.02, .vmax = 0.25, .amax = 9.81, .role = NS_ROLE_SCAN},
      {.kind = NS_SEG_DWELL, .duration_s = 0.01},
  };
  CHECK(ns_trajectory_build(&m->traj, seg, 3, 0.0, &err) == NS_OK);
  m->settings.direct_maps = direct;
  CHECK_MSG(ns_model_compile(m, &err) == NS_OK, "%s", err.msg);
  return m;
}

static double urand(void) { return 2.0 * rand() / (double)RAND_MAX - 1.0; }

/* gap and gap rate of the pad at (t, x): force = K0 (H0 − h) − C0 ḣ */
static void gap(const ns_model* m, ns_data* d, double t, const double* x, double* h, double* hdot)
{
  ns_data_set_state(m, d, t, x);
  ns_element_report r;
  ns_element_report_at(m, d, 0, &r);
  *h = r.gap_m;
  *hdot = (K0 * (H0 - r.gap_m) - r.force_N) / C0;
}

int main(void)
{
  ns_model *mt = build(0), *md = build(1);
  ns_data *dt = ns_data_create(mt), *dd = ns_data_create(md);
  double x[NS_BODY_STATES], wh = 0, wr = 0, T = ns_trajectory_duration(&mt->traj);
  srand(7);
  for (int trial = 0; trial < 2000; trial++) {
    double t = T * (0.5 + 0.5 * urand());
    for (int k = 0; k < 3; k++) {
      x[k] = 1e-6 * urand();     /* δr */
      x[3 + k] = 5e-6 * urand(); /* θ */
      x[6 + k] = 1e-3 * urand(); /* δv */
      x[9 + k] = 1e-3 * urand(); /* ω */
    }
    double h1, r1, h2, r2;
    gap(mt, dt, t, x, &h1, &r1);
    gap(md, dd, t, x, &h2, &r2);
    wh = fmax(wh, fabs(h1 - h2));
    wr = fmax(wr, fabs(r1 - r2));
  }
  printf("table vs direct over 2000 states: gap %.3g m, gap rate %.3g m/s\n", wh, wr);
  CHECK_MSG(wh <= 2e-13, "gap differs by %.3g m", wh);
  CHECK_MSG(wr <= 1e-7, "gap rate differs by %.3g m/s", wr);
  ns_data_free(dt), ns_data_free(dd);
  ns_model_free(mt), ns_model_free(md);
  CHECK_DONE();
}
