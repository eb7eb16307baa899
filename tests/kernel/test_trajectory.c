/* Tests of the trajectory generator against closed-form move timing, derivatives and the phase conventions. */
#include "check.h"
#include "ns_trajectory.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static ns_trajectory tr; /* large: keep off the stack */

static ns_segment move(int axis, double d, double v, double a, double j, ns_move_role role)
{
  ns_segment g;
  memset(&g, 0, sizeof g);
  g.kind = NS_SEG_MOVE;
  g.axis = axis;
  g.distance_m = d;
  g.vmax = v;
  g.amax = a;
  g.jmax = j;
  g.role = role;
  return g;
}

static ns_segment dwell(double t)
{
  ns_segment g;
  memset(&g, 0, sizeof g);
  g.kind = NS_SEG_DWELL;
  g.duration_s = t;
  return g;
}

/* Reference: central differences of an analytic cubic are exact up to
 * h²·|j|/6 (in v) and rounding ε|s|/h. With h = 1e-6 s and |s| ≤ 0.2 m, |j| ≤
 * 1e4 m/s³: v to 1e-8 m/s, a to 1e-6 m/s², jerk to 1e-2 m/s³ (relative to
 * |a|/h rounding). Points closer than 2h to a breakpoint are skipped.
 * Also checks that s and v are continuous across every breakpoint (1e-12)
 * and, when smooth_a, that a is continuous too. */
static void check_derivatives(const ns_trajectory* t, int smooth_a)
{
  const double* bp;
  int nb = ns_trajectory_breakpoints(t, &bp);
  const double h = 1e-6;
  for (int k = 0; k + 1 < nb; k++) {
    for (int q = 1; q < 50; q++) {
      double tt = bp[k] + (bp[k + 1] - bp[k]) * q / 50.0;
      if (tt - bp[k] < 2 * h || bp[k + 1] - tt < 2 * h) continue;
      double s[2], v[2], a[2], sp[2], vp[2], ap[2], sm[2], vm[2], am[2];
      ns_trajectory_eval(t, tt, s, v, a);
      ns_trajectory_eval(t, tt + h, sp, vp, ap);
      ns_trajectory_eval(t, tt - h, sm, vm, am);
      for (int i = 0; i < 2; i++) {
        CHECK_NEAR((sp[i] - sm[i]) / (2 * h), v[i], 1e-8);
        CHECK_NEAR((vp[i] - vm[i]) / (2 * h), a[i], 1e-6);
      }
    }
    /* continuity across the breakpoint bp[k+1] (inside the range) */
    if (k + 2 < nb) {
      double s0[2], v0[2], a0[2], s1[2], v1[2], a1[2];
      double tb = bp[k + 1];
      ns_trajectory_eval(t, tb, s1, v1, a1);
      /* evaluate the left piece at its end through its own polynomial */
      const ns_traj_piece* p = &t->piece[k];
      double tau = tb - bp[k];
      for (int i = 0; i < 2; i++) {
        s0[i] = p->s0[i] + tau * (p->v0[i] + tau * (0.5 * p->a0[i] + tau * p->j[i] / 6.0));
        v0[i] = p->v0[i] + tau * (p->a0[i] + tau * 0.5 * p->j[i]);
        a0[i] = p->a0[i] + tau * p->j[i];
        CHECK_NEAR(s0[i], s1[i], 1e-12);
        CHECK_NEAR(v0[i], v1[i], 1e-12);
        if (smooth_a) CHECK_NEAR(a0[i], a1[i], 1e-9);
      }
    }
  }
}

/* checks |v| ≤ vmax, |a| ≤ amax, |jerk| ≤ jmax on a dense grid (20001 points),
 * returns the peaks found */
static void check_limits(const ns_trajectory* t, int axis, double V, double A, double J, double* vpk, double* apk)
{
  double T = ns_trajectory_duration(t);
  *vpk = *apk = 0;
  for (int q = 0; q <= 20000; q++) {
    double tt = T * q / 20000.0, v[2], a[2];
    ns_trajectory_eval(t, tt, NULL, v, a);
    *vpk = fmax(*vpk, fabs(v[axis]));
    *apk = fmax(*apk, fabs(a[axis]));
    CHECK(fabs(v[axis]) <= V * (1 + 1e-12));
    CHECK(fabs(a[axis]) <= A * (1 + 1e-12));
    int k = ns_trajectory_piece_at(t, tt);
    CHECK(k >= 0);
    if (k >= 0) CHECK(fabs(t->piece[k].j[axis]) <= J * (1 + 1e-15));
  }
}

/* Reference: trapezoid with d ≥ v²/a has t_acc = v/a and total d/v + v/a. */
static void test_trapezoid(void)
{
  const double d = 0.1, V = 0.25, A = 9.81;
  ns_segment g = move(0, d, V, A, 0, NS_ROLE_SCAN);
  ns_error err;
  CHECK(ns_trajectory_build(&tr, &g, 1, 0.5, &err) == NS_OK);
  const double* bp;
  CHECK(ns_trajectory_breakpoints(&tr, &bp) == 4);
  CHECK_NEAR(bp[0], 0.0, 0);
  CHECK_NEAR(bp[1], V / A, 1e-15);
  CHECK_NEAR(bp[2], d / V, 1e-15);
  CHECK_NEAR(bp[3], d / V + V / A, 1e-15);
  CHECK_NEAR(ns_trajectory_duration(&tr), d / V + V / A, 1e-15);
  CHECK(tr.piece[0].phase == NS_PHASE_SCAN_ACCEL && tr.piece[1].phase == NS_PHASE_SCAN_WORK &&
        tr.piece[2].phase == NS_PHASE_SCAN_DECEL);

  /* cruise velocity, accelerations, the analytic position at the cruise start (v²/2a) */
  double s[2], v[2], a[2];
  ns_trajectory_eval(&tr, 0.5 * (bp[1] + bp[2]), s, v, a);
  CHECK_NEAR(v[0], V, 1e-15);
  CHECK_NEAR(a[0], 0, 0);
  ns_trajectory_eval(&tr, 0.5 * bp[1], s, v, a);
  CHECK_NEAR(a[0], A, 0);
  CHECK_NEAR(s[0], 0.5 * A * pow(0.5 * bp[1], 2), 1e-17);
  ns_trajectory_eval(&tr, bp[1], s, v, a);
  CHECK_NEAR(s[0], V * V / (2 * A), 1e-17);
  CHECK_NEAR(a[0], 0, 0); /* at the breakpoint: the following piece */
  CHECK_NEAR(s[1], 0, 0);

  /* ends at rest exactly at the commanded position */
  ns_trajectory_eval(&tr, bp[3], s, v, a);
  CHECK(fabs(s[0] - d) <= 1e-15 * d && v[0] == 0 && a[0] == 0);
  ns_trajectory_eval(&tr, 10.0, s, v, a);
  CHECK(s[0] == d && v[0] == 0 && a[0] == 0 && s[1] == 0);
  ns_trajectory_eval(&tr, -1.0, s, v, a);
  CHECK(s[0] == 0 && v[0] == 0 && a[0] == 0);
  /* just before the end: the polynomial agrees with the snapped end */
  ns_trajectory_eval(&tr, bp[3] - 1e-9, s, v, a);
  CHECK_NEAR(s[0], d, 1e-15);
  check_derivatives(&tr, 0);

  /* negative distance on y: mirror image */
  g = move(1, -d, V, A, 0, NS_ROLE_STEP);
  CHECK(ns_trajectory_build(&tr, &g, 1, 0.5, &err) == NS_OK);
  ns_trajectory_eval(&tr, 0.5 * ns_trajectory_duration(&tr), s, v, a);
  CHECK_NEAR(v[1], -V, 1e-15);
  CHECK(v[0] == 0 && s[0] == 0);
  ns_trajectory_eval(&tr, ns_trajectory_duration(&tr), s, v, a);
  CHECK(s[1] == -d);
  for (int k = 0; k < 3; k++) CHECK(tr.piece[k].phase == NS_PHASE_STEP && tr.piece[k].axis == 1);
}

/* Reference: triangular move (d < v²/a): peak v_p = √(d a), total 2√(d/a). */
static void test_triangle(void)
{
  const double d = 0.001, V = 0.25, A = 9.81;
  ns_segment g = move(0, d, V, A, 0, NS_ROLE_SCAN);
  ns_error err;
  CHECK(ns_trajectory_build(&tr, &g, 1, 0.5, &err) == NS_OK);
  CHECK(ns_trajectory_piece_count(&tr) == 2);
  CHECK_NEAR(ns_trajectory_duration(&tr), 2 * sqrt(d / A), 1e-15);
  double s[2], v[2], a[2];
  ns_trajectory_eval(&tr, sqrt(d / A), s, v, a);
  CHECK_NEAR(v[0], sqrt(d * A), 1e-15);
  CHECK_NEAR(s[0], d / 2, 1e-17);
  CHECK(a[0] == -A);
  CHECK(tr.piece[0].phase == NS_PHASE_SCAN_ACCEL && tr.piece[1].phase == NS_PHASE_SCAN_DECEL);
  ns_trajectory_eval(&tr, ns_trajectory_duration(&tr), s, v, a);
  CHECK(fabs(s[0] - d) <= 1e-15 * d);
  check_derivatives(&tr, 0);
}

/* Reference: S-curve durations in closed form, with T_acc(v) = v/A + A/J when A
 * is reached (v ≥ A²/J), 2√(v/J) otherwise:
 *  full (A and V reached):        T = d/V + V/A + A/J
 *  A not reached, V reached:      T = d/V + 2√(V/J)
 *  V not reached, A reached:      v_p²/A + v_p A/J = d, T = 2(v_p/A + A/J)
 *  neither reached:               v_p = (d² J/4)^{1/3}, T = 4 (d/(2J))^{1/3} */
static void scurve_case(double d, double V, double A, double J, int npieces, double T, double vpk_ref, double apk_ref)
{
  ns_segment g = move(0, d, V, A, J, NS_ROLE_SCAN);
  ns_error err;
  CHECK(ns_trajectory_build(&tr, &g, 1, 0.5, &err) == NS_OK);
  CHECK(ns_trajectory_piece_count(&tr) == npieces);
  CHECK_NEAR(ns_trajectory_duration(&tr), T, 1e-14 * T);
  double vpk, apk;
  check_limits(&tr, 0, V, A, J, &vpk, &apk);
  /* the grid may miss the exact peak of a jerk piece by at most J·dt */
  double dt = T / 20000.0;
  CHECK(vpk <= vpk_ref * (1 + 1e-12) && vpk >= vpk_ref - apk_ref * dt);
  CHECK(apk <= apk_ref * (1 + 1e-12) && apk >= apk_ref - J * dt);
  /* exact peak velocity at the middle, s(T/2) = d/2 by symmetry */
  double s[2], v[2], a[2];
  ns_trajectory_eval(&tr, T / 2, s, v, a);
  CHECK_NEAR(v[0], vpk_ref, 1e-14 * vpk_ref);
  CHECK_NEAR(s[0], d / 2, 1e-14 * d);
  ns_trajectory_eval(&tr, T, s, v, a);
  CHECK(fabs(s[0] - d) <= 1e-15 * d && v[0] == 0 && a[0] == 0);
  check_derivatives(&tr, 1);
  /* phases: accel pieces before T/2, decel after, work in the middle if any */
  for (int k = 0; k < npieces; k++) {
    ns_piece_info pi;
    CHECK(ns_trajectory_piece_info(&tr, k, &pi) == NS_OK);
    double tm = 0.5 * (pi.t0 + pi.t1);
    ns_phase want = pi.t1 <= T / 2 * (1 + 1e-12)   ? NS_PHASE_SCAN_ACCEL
                    : pi.t0 >= T / 2 * (1 - 1e-12) ? NS_PHASE_SCAN_DECEL
                                                   : NS_PHASE_SCAN_WORK;
    CHECK(pi.phase == want);
    CHECK(ns_trajectory_phase(&tr, tm) == want);
  }
}

static void test_scurve(void)
{
  double d, V, A, J, vp;
  /* full 7-piece */
  d = 0.1, V = 0.25, A = 9.81, J = 1000;
  scurve_case(d, V, A, J, 7, d / V + V / A + A / J, V, A);
  /* amax not reached (V < A²/J), vmax reached: 5 pieces, peak a = √(V J) */
  d = 0.1, V = 0.25, A = 9.81, J = 100;
  scurve_case(d, V, A, J, 5, d / V + 2 * sqrt(V / J), V, sqrt(V * J));
  /* vmax not reached, amax reached: 6 pieces */
  d = 0.002, V = 0.25, A = 9.81, J = 10000;
  vp = 0.5 * A * (-A / J + sqrt(A * A / (J * J) + 4 * d / A));
  scurve_case(d, V, A, J, 6, 2 * (vp / A + A / J), vp, A);
  /* neither reached: 4 jerk pieces */
  d = 1e-5, V = 0.25, A = 9.81, J = 10000;
  vp = cbrt(d * d * J / 4);
  scurve_case(d, V, A, J, 4, 4 * cbrt(d / (2 * J)), vp, sqrt(vp * J));
  /* boundary V = A²/J exactly: the constant-acceleration pieces vanish */
  d = 0.1, V = 0.25, A = 5, J = 100;
  scurve_case(d, V, A, J, 5, d / V + V / A + A / J, V, A);
  /* boundary d = D(V) exactly (no cruise): V = 0.25, A = 5, J = 100 gives D = 2V√(V/J) = 0.025 */
  d = 0.025, V = 0.25, A = 5, J = 100;
  scurve_case(d, V, A, J, 4, 4 * sqrt(V / J), V, A);
}

/* Reference: the preset's breakpoints from the trapezoid formulas: rest 0.1;
 * scan t_a = 0.25/9.81, cruise to d/v = 0.4; step t_a = 0.4/6.03, cruise to
 * 0.04/0.4 = 0.1; settle 0.5; scan back; rest 0.1. */
static void test_preset(void)
{
  ns_scan_step_scan p;
  ns_scan_step_scan_defaults(&p);
  CHECK(p.scan_m == 0.1 && p.scan_vmax == 0.25 && p.scan_amax == 9.81 && p.step_m == 0.04 && p.step_vmax == 0.4 &&
        p.step_amax == 6.03 && p.settle_s == 0.5 && p.t_pe_s == 0.5 && p.rest_before_s == 0.1 &&
        p.rest_after_s == 0.1 && p.scan_jmax == 0 && p.step_jmax == 0);
  ns_error err;
  CHECK(ns_trajectory_scan_step_scan(&tr, &p, &err) == NS_OK);
  const double* bp;
  int nb = ns_trajectory_breakpoints(&tr, &bp);
  CHECK(nb == 13);
  if (nb != 13) return;
  double ta = 0.25 / 9.81, tb = 0.4 / 6.03;
  double ref[13];
  ref[0] = 0;
  ref[1] = 0.1;
  ref[2] = ref[1] + ta;
  ref[3] = ref[1] + 0.4;
  ref[4] = ref[3] + ta;
  ref[5] = ref[4] + tb;
  ref[6] = ref[4] + 0.1;
  ref[7] = ref[6] + tb;
  ref[8] = ref[7] + 0.5;
  ref[9] = ref[8] + ta;
  ref[10] = ref[8] + 0.4;
  ref[11] = ref[10] + ta;
  ref[12] = ref[11] + 0.1;
  for (int k = 0; k < 13; k++) CHECK_NEAR(bp[k], ref[k], 1e-14);
  for (int k = 0; k + 1 < 13; k++) CHECK(bp[k + 1] > bp[k]);
  CHECK_NEAR(ns_trajectory_duration(&tr), 0.1 + 2 * (0.4 + ta) + 0.1 + tb + 0.5 + 0.1, 1e-14);

  const ns_phase want[12] = {NS_PHASE_REST,       NS_PHASE_SCAN_ACCEL, NS_PHASE_SCAN_WORK,  NS_PHASE_SCAN_DECEL,
                             NS_PHASE_STEP,       NS_PHASE_STEP,       NS_PHASE_STEP,       NS_PHASE_SETTLE,
                             NS_PHASE_SCAN_ACCEL, NS_PHASE_SCAN_WORK,  NS_PHASE_SCAN_DECEL, NS_PHASE_REST};
  const int axis[12] = {-1, 0, 0, 0, 1, 1, 1, -1, 0, 0, 0, -1};
  for (int k = 0; k < 12; k++) {
    ns_piece_info pi;
    CHECK(ns_trajectory_piece_info(&tr, k, &pi) == NS_OK);
    CHECK(pi.phase == want[k] && pi.axis == axis[k]);
    CHECK(pi.t0 == bp[k] && pi.t1 == bp[k + 1]);
    /* a time exactly at a breakpoint belongs to the following piece */
    CHECK(ns_trajectory_phase(&tr, bp[k]) == want[k]);
    CHECK(ns_trajectory_phase(&tr, 0.5 * (bp[k] + bp[k + 1])) == want[k]);
    CHECK(ns_trajectory_piece_at(&tr, bp[k]) == k);
  }
  CHECK(ns_trajectory_piece_info(&tr, 12, NULL) == NS_EINVAL);
  /* the final instant belongs to the last piece; outside the range: rest */
  CHECK(ns_trajectory_piece_at(&tr, bp[12]) == 11);
  CHECK(ns_trajectory_phase(&tr, -1e-9) == NS_PHASE_REST);
  CHECK(ns_trajectory_phase(&tr, bp[12] + 1) == NS_PHASE_REST);
  CHECK(ns_trajectory_piece_at(&tr, bp[12] + 1) == -1);
  /* settle window exactly t_pe = 0.5 s, then scan_accel */
  CHECK_NEAR(bp[8] - bp[7], 0.5, 1e-15);
  CHECK(ns_trajectory_phase(&tr, bp[7]) == NS_PHASE_SETTLE);
  CHECK(ns_trajectory_phase(&tr, nextafter(bp[8], 0)) == NS_PHASE_SETTLE);
  CHECK(ns_trajectory_phase(&tr, bp[8]) == NS_PHASE_SCAN_ACCEL);
  CHECK(ns_trajectory_phase(&tr, nextafter(bp[7], 0)) == NS_PHASE_STEP);

  /* positions at the end of each move: exactly the commanded cumulative position */
  double s[2], v[2], a[2];
  ns_trajectory_eval(&tr, bp[4], s, v, a);
  CHECK(fabs(s[0] - 0.1) <= 1e-15 * 0.1 && s[1] == 0 && v[0] == 0 && v[1] == 0);
  ns_trajectory_eval(&tr, bp[7], s, v, a);
  CHECK(fabs(s[0] - 0.1) <= 1e-15 * 0.1 && fabs(s[1] - 0.04) <= 1e-15 * 0.04 && v[1] == 0);
  ns_trajectory_eval(&tr, bp[11], s, v, a);
  CHECK(fabs(s[0]) <= 1e-15 * 0.1 && fabs(s[1] - 0.04) <= 1e-15 * 0.04);
  ns_trajectory_eval(&tr, bp[12], s, v, a);
  CHECK(s[0] == 0 && s[1] == 0.04 && v[0] == 0 && v[1] == 0 && a[0] == 0 && a[1] == 0);
  /* the return scan runs at −250 mm/s with y held at 40 mm */
  ns_trajectory_eval(&tr, 0.5 * (bp[9] + bp[10]), s, v, a);
  CHECK_NEAR(v[0], -0.25, 1e-15);
  CHECK(s[1] == 0.04 && v[1] == 0);
  check_derivatives(&tr, 0);

  /* a 10 kHz sample grid: the sample at t = 0.1 s (a breakpoint) is scan_accel */
  CHECK(ns_trajectory_phase(&tr, 1000 / 1e4) == NS_PHASE_SCAN_ACCEL);
  CHECK(ns_trajectory_phase(&tr, 999 / 1e4) == NS_PHASE_REST);

  /* longer settle dwell: 0.5 s settle then rest; shorter: all settle */
  p.settle_s = 0.8;
  CHECK(ns_trajectory_scan_step_scan(&tr, &p, &err) == NS_OK);
  CHECK(ns_trajectory_piece_count(&tr) == 13);
  CHECK(tr.piece[7].phase == NS_PHASE_SETTLE && tr.piece[8].phase == NS_PHASE_REST);
  CHECK_NEAR(tr.t_s[8] - tr.t_s[7], 0.5, 1e-15);
  CHECK_NEAR(tr.t_s[9] - tr.t_s[8], 0.3, 1e-15);
  p.settle_s = 0.3;
  CHECK(ns_trajectory_scan_step_scan(&tr, &p, &err) == NS_OK);
  CHECK(ns_trajectory_piece_count(&tr) == 12);
  CHECK(tr.piece[7].phase == NS_PHASE_SETTLE && tr.piece[8].phase == NS_PHASE_SCAN_ACCEL);
  CHECK_NEAR(tr.t_s[8] - tr.t_s[7], 0.3, 1e-15);

  /* jerk-limited preset: 7 + 7 + 7 pieces of moves */
  ns_scan_step_scan_defaults(&p);
  p.scan_jmax = 2000;
  p.step_jmax = 1000;
  CHECK(ns_trajectory_scan_step_scan(&tr, &p, &err) == NS_OK);
  CHECK(ns_trajectory_piece_count(&tr) == 1 + 7 + 7 + 1 + 7 + 1);
  ns_trajectory_eval(&tr, ns_trajectory_duration(&tr), s, v, a);
  CHECK(s[0] == 0 && s[1] == 0.04);
  check_derivatives(&tr, 1);
}

/* dwell rules: a dwell not after a step is rest; t_pe = 0 gives no settle */
static void test_dwells(void)
{
  ns_error err;
  ns_segment g[4] = {dwell(0.2), move(1, 0.02, 0.1, 1, 0, NS_ROLE_STEP), dwell(0.0), dwell(0.7)};
  CHECK(ns_trajectory_build(&tr, g, 4, 0.5, &err) == NS_OK);
  /* rest, step ×3, settle, rest (the zero dwell is transparent) */
  CHECK(ns_trajectory_piece_count(&tr) == 6);
  CHECK(tr.piece[0].phase == NS_PHASE_REST && tr.piece[4].phase == NS_PHASE_SETTLE &&
        tr.piece[5].phase == NS_PHASE_REST);
  CHECK(tr.piece[4].segment == 3 && tr.piece[1].segment == 1);
  CHECK(ns_trajectory_build(&tr, g, 4, 0.0, &err) == NS_OK);
  CHECK(ns_trajectory_piece_count(&tr) == 5 && tr.piece[4].phase == NS_PHASE_REST);

  /* empty trajectory */
  CHECK(ns_trajectory_build(&tr, NULL, 0, 0.5, &err) == NS_OK);
  const double* bp;
  CHECK(ns_trajectory_breakpoints(&tr, &bp) == 1 && bp[0] == 0);
  CHECK(ns_trajectory_duration(&tr) == 0);
  CHECK(ns_trajectory_phase(&tr, 0) == NS_PHASE_REST);
  double s[2] = {1, 1};
  ns_trajectory_eval(&tr, 0.3, s, NULL, NULL);
  CHECK(s[0] == 0 && s[1] == 0);
  CHECK(strcmp(ns_phase_name(NS_PHASE_SCAN_WORK), "scan_work") == 0);
  CHECK(strcmp(ns_phase_name(NS_PHASE_SETTLE), "settle") == 0);
  CHECK(strcmp(ns_phase_name(NS_PHASE_REST), "rest") == 0);
  CHECK(strcmp(ns_phase_name(NS_PHASE_SCAN_ACCEL), "scan_accel") == 0);
  CHECK(strcmp(ns_phase_name(NS_PHASE_SCAN_DECEL), "scan_decel") == 0);
  CHECK(strcmp(ns_phase_name(NS_PHASE_STEP), "step") == 0);
}

static void expect_bad(const ns_segment* g, int n, double tpe, const char* what1, const char* what2)
{
  ns_error err;
  ns_error_clear(&err);
  int rc = ns_trajectory_build(&tr, g, n, tpe, &err);
  CHECK(rc == NS_EINVAL && err.code == NS_EINVAL);
  if (what1) CHECK(strstr(err.msg, what1) != NULL);
  if (what2) CHECK(strstr(err.msg, what2) != NULL);
  if (rc != NS_EINVAL || (what1 && !strstr(err.msg, what1)) || (what2 && !strstr(err.msg, what2)))
    fprintf(stderr, "  message: %s\n", err.msg);
  /* a failed build leaves an empty trajectory */
  CHECK(ns_trajectory_duration(&tr) == 0 && ns_trajectory_piece_count(&tr) == 0);
}

static void test_bad(void)
{
  ns_segment g[3] = {dwell(0.1), move(0, 0.1, 0.25, 9.81, 0, NS_ROLE_SCAN), dwell(0.1)};
  ns_segment b[3];
  memcpy(b, g, sizeof g);
  b[1].vmax = 0;
  expect_bad(b, 3, 0.5, "segment 1", "vmax");
  memcpy(b, g, sizeof g);
  b[1].amax = -1;
  expect_bad(b, 3, 0.5, "segment 1", "amax");
  memcpy(b, g, sizeof g);
  b[1].jmax = -1;
  expect_bad(b, 3, 0.5, "segment 1", "jmax");
  memcpy(b, g, sizeof g);
  b[1].distance_m = 0;
  expect_bad(b, 3, 0.5, "segment 1", "distance_m");
  memcpy(b, g, sizeof g);
  b[1].distance_m = NAN;
  expect_bad(b, 3, 0.5, "segment 1", "distance_m");
  memcpy(b, g, sizeof g);
  b[1].vmax = INFINITY;
  expect_bad(b, 3, 0.5, "segment 1", "vmax");
  memcpy(b, g, sizeof g);
  b[1].axis = 2;
  expect_bad(b, 3, 0.5, "segment 1", "axis");
  memcpy(b, g, sizeof g);
  b[2].duration_s = -0.1;
  expect_bad(b, 3, 0.5, "segment 2", "duration_s");
  memcpy(b, g, sizeof g);
  b[0].duration_s = NAN;
  expect_bad(b, 3, 0.5, "segment 0", "duration_s");
  expect_bad(g, 3, -1, "t_pe_s", NULL);
  expect_bad(g, NS_TRAJ_MAX_SEGMENTS + 1, 0.5, "65 segments", NULL);
  expect_bad(g, -1, 0.5, "segments", NULL);
  /* a good build after a bad one works */
  ns_error err;
  CHECK(ns_trajectory_build(&tr, g, 3, 0.5, &err) == NS_OK);
}

int main(void)
{
  test_trapezoid();
  test_triangle();
  test_scurve();
  test_preset();
  test_dwells();
  test_bad();
  CHECK_DONE();
}
