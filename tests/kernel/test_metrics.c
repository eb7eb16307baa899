/* Tests of the phase metrics against hand-computed statistics, an analytic moving average of a sine and a decaying
 * cosine's envelope. */
#include "check.h"
#include "ns_metrics.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const double PI = 3.14159265358979323846;

static void check_stats(const ns_stats* s, int n, double mn, double mx, double maxabs, double p2p, double mean,
                        double sd, double rms, int line)
{
  const double tol = 1e-14;
  int ok = s->n == n && fabs(s->min - mn) <= tol && fabs(s->max - mx) <= tol && fabs(s->maxabs - maxabs) <= tol &&
           fabs(s->p2p - p2p) <= tol && fabs(s->mean - mean) <= tol && fabs(s->std - sd) <= tol &&
           fabs(s->rms - rms) <= tol;
  if (!ok) {
    check_failures++;
    fprintf(stderr,
            "line %d: stats n=%d min=%.17g max=%.17g maxabs=%.17g p2p=%.17g mean=%.17g std=%.17g rms=%.17g\n"
            "   expected n=%d min=%.17g max=%.17g maxabs=%.17g p2p=%.17g mean=%.17g std=%.17g rms=%.17g\n",
            line, s->n, s->min, s->max, s->maxabs, s->p2p, s->mean, s->std, s->rms, n, mn, mx, maxabs, p2p, mean, sd,
            rms);
  }
}
#define CHECK_STATS(s, ...) check_stats(s, __VA_ARGS__, __LINE__)

static int all_nan(const ns_stats* s)
{
  return isnan(s->min) && isnan(s->max) && isnan(s->maxabs) && isnan(s->p2p) && isnan(s->mean) && isnan(s->std) &&
         isnan(s->rms);
}

/* Reference: hand-computed statistics of 8 samples (population std):
 *  Sca {1, 4}: mean 2.5, std 1.5, rms √(17/2)
 *  Scw {−2, 3}: mean 0.5, std 2.5, rms √(13/2)
 *  St {−1}, PE {2}, SB {0.5}
 *  SS {1, −2, 3, 4, −1}: mean 1, deviations 0 −3 2 3 −2 → var 26/5, rms √(31/5)
 *  AL: Σx = 13.5, Σx² = 71.25 → mean 1.6875, var 71.25/8 − 1.6875² = 6.05859375 */
static void test_groups(void)
{
  const double x[8] = {0.5, 1, -2, 3, 4, -1, 2, 6};
  const unsigned char ph[8] = {NS_PHASE_REST,       NS_PHASE_SCAN_ACCEL, NS_PHASE_SCAN_WORK, NS_PHASE_SCAN_WORK,
                               NS_PHASE_SCAN_DECEL, NS_PHASE_STEP,       NS_PHASE_SETTLE,    NS_PHASE_REST};
  ns_stats t[NS_GROUP_COUNT];
  ns_metrics_table(x, ph, 8, t);
  CHECK_STATS(&t[NS_GROUP_SCA], 2, 1, 4, 4, 3, 2.5, 1.5, sqrt(17.0 / 2));
  CHECK_STATS(&t[NS_GROUP_SCW], 2, -2, 3, 3, 5, 0.5, 2.5, sqrt(13.0 / 2));
  CHECK_STATS(&t[NS_GROUP_ST], 1, -1, -1, 1, 0, -1, 0, 1);
  CHECK_STATS(&t[NS_GROUP_PE], 1, 2, 2, 2, 0, 2, 0, 2);
  CHECK_STATS(&t[NS_GROUP_SB], 1, 0.5, 0.5, 0.5, 0, 0.5, 0, 0.5);
  CHECK_STATS(&t[NS_GROUP_SS], 5, -2, 4, 4, 6, 1, sqrt(26.0 / 5), sqrt(31.0 / 5));
  CHECK_STATS(&t[NS_GROUP_AL], 8, -2, 6, 6, 8, 1.6875, sqrt(6.05859375), sqrt(71.25 / 8));

  /* the same through ns_stats_group, and SB of a negative first sample */
  ns_stats s;
  ns_stats_group(x, ph, 8, NS_GROUP_SCW, &s);
  CHECK_STATS(&s, 2, -2, 3, 3, 5, 0.5, 2.5, sqrt(13.0 / 2));
  const double y[2] = {-3, 7};
  ns_stats_group(y, NULL, 2, NS_GROUP_SB, &s);
  CHECK_STATS(&s, 1, -3, -3, 3, 0, -3, 0, 3);
  ns_stats_group(y, NULL, 2, NS_GROUP_AL, &s);
  CHECK_STATS(&s, 2, -3, 7, 7, 10, 2, 5, sqrt(29.0));

  /* an empty selection and n = 0 give NaNs */
  const unsigned char rest[8] = {0};
  ns_stats_group(x, rest, 8, NS_GROUP_PE, &s);
  CHECK(s.n == 0 && all_nan(&s));
  ns_stats_group(x, ph, 0, NS_GROUP_SB, &s);
  CHECK(s.n == 0 && all_nan(&s));
  ns_stats_compute(x, 0, &s);
  CHECK(s.n == 0 && all_nan(&s));
  /* a non-finite sample poisons its group only */
  double z[8];
  memcpy(z, x, sizeof z);
  z[2] = NAN;
  ns_metrics_table(z, ph, 8, t);
  CHECK(t[NS_GROUP_SCW].n == 2 && all_nan(&t[NS_GROUP_SCW]));
  CHECK(all_nan(&t[NS_GROUP_AL]) && all_nan(&t[NS_GROUP_SS]));
  CHECK_STATS(&t[NS_GROUP_SCA], 2, 1, 4, 4, 3, 2.5, 1.5, sqrt(17.0 / 2));
  /* ns_stats_finite leaves the NaN out: {1, 4, 3} → mean 8/3, var (25/9 + 16/9 + 1/9)/3 = 14/9, rms √(26/3) */
  const double w[4] = {1, NAN, 4, 3};
  ns_stats_finite(w, 4, &s);
  CHECK_STATS(&s, 3, 1, 4, 4, 3, 8.0 / 3, sqrt(14.0 / 9), sqrt(26.0 / 3));
  /* all zeros: rms 0, not NaN */
  const double zero[3] = {0, 0, 0};
  ns_stats_compute(zero, 3, &s);
  CHECK_STATS(&s, 3, 0, 0, 0, 0, 0, 0, 0);

  /* names */
  const char* names[NS_GROUP_COUNT] = {"Sca", "Scw", "St", "PE", "SB", "SS", "AL"};
  for (int g = 0; g < NS_GROUP_COUNT; g++) CHECK(strcmp(ns_group_name((ns_group)g), names[g]) == 0);
}

/* Reference: the membership table of docs/MODEL.md §8. */
static void test_membership(void)
{
  /* rows: groups; columns: rest, scan_accel, scan_work, scan_decel, step, settle */
  const int want[NS_GROUP_COUNT][NS_PHASE_COUNT] = {
      {0, 1, 0, 1, 0, 0}, /* Sca */
      {0, 0, 1, 0, 0, 0}, /* Scw */
      {0, 0, 0, 0, 1, 0}, /* St */
      {0, 0, 0, 0, 0, 1}, /* PE */
      {0, 0, 0, 0, 0, 0}, /* SB: by sample index */
      {0, 1, 1, 1, 1, 0}, /* SS */
      {1, 1, 1, 1, 1, 1}, /* AL */
  };
  for (int g = 0; g < NS_GROUP_COUNT; g++)
    for (int p = 0; p < NS_PHASE_COUNT; p++) CHECK(ns_group_contains((ns_group)g, (ns_phase)p) == want[g][p]);
}

/* Reference: two-pass statistics keep the std of 1e9 + {0, 1, 2, 3} (√1.25),
 * which Σx² − n·mean² would lose entirely (x² ~ 1e18 > 2^53). */
static void test_careful(void)
{
  const double x[4] = {1e9, 1e9 + 1, 1e9 + 2, 1e9 + 3};
  ns_stats s;
  ns_stats_compute(x, 4, &s);
  CHECK_NEAR(s.mean, 1e9 + 1.5, 0);
  CHECK_NEAR(s.std, sqrt(1.25), 1e-12);
  CHECK_NEAR(s.rms, sqrt((1e18 * 4 + 2e9 * 6 + 14) / 4), 1e-6);
  /* huge values: rms scaled by max|x| does not overflow */
  const double big[2] = {1e200, -1e200};
  ns_stats_compute(big, 2, &s);
  CHECK(isfinite(s.rms) && fabs(s.rms / 1e200 - 1) < 1e-15);
}

#define NS 4000
static double xs[NS], ma[NS], msd[NS];
static unsigned char phs[NS];

/* Reference: for e = A sin(ωt) and a window T,
 *   MA(t)  = A sin(ωt) · sin(ωT/2)/(ωT/2)
 *   MSD(t)² = (A²/2)(1 − cos(2ωt) · sin(ωT)/(ωT)) − MA(t)².
 * The trapezoidal rule with step h errs by at most h² max|f''|/12 on the
 * window mean: A ω² h²/12 for MA; for MSD² (|d²(e−MA)²/dt²| ≤ 6A²ω²) by
 * A²ω²h²/2, i.e. MSD within that / (2 MSD). A window of whole periods
 * makes the trapezoidal rule exact (MA = 0, MSD = A/√2 to rounding). */
static void sine_case(double f_hz, double fs, double window_s, double T_eff, int r0, int r1, double tol_scale)
{
  const double A = 3e-9, w = 2 * PI * f_hz, h = 1 / fs;
  for (int i = 0; i < NS; i++) {
    xs[i] = A * sin(w * i * h);
    phs[i] = (i >= r0 && i < r1) ? NS_PHASE_SCAN_WORK : NS_PHASE_SCAN_ACCEL;
  }
  ns_error err;
  CHECK(ns_moving_stats(xs, phs, NS, fs, window_s, ma, msd, &err) == NS_OK);
  int m = (int)lround(T_eff * fs / 2);
  double tol_ma = tol_scale * A * w * w * h * h / 12 + 1e-24;
  int nvalid = 0;
  for (int i = 0; i < NS; i++) {
    int valid = i - m >= r0 && i + m < r1;
    CHECK(valid ? !isnan(ma[i]) && !isnan(msd[i]) : isnan(ma[i]) && isnan(msd[i]));
    if (!valid) continue;
    nvalid++;
    double t = i * h;
    double x = w * T_eff / 2;
    double ma_ref = A * sin(w * t) * sin(x) / x;
    double ms_ref = 0.5 * A * A * (1 - cos(2 * w * t) * sin(w * T_eff) / (w * T_eff)) - ma_ref * ma_ref;
    double msd_ref = sqrt(ms_ref);
    double tol_msd = tol_scale * (A * A * w * w * h * h / 2) / (2 * msd_ref) + 1e-24;
    CHECK_NEAR(ma[i], ma_ref, tol_ma);
    CHECK_NEAR(msd[i], msd_ref, tol_msd);
  }
  CHECK(nvalid == r1 - r0 - 2 * m);
}

static void test_moving(void)
{
  /* 62.5 Hz at 10 kHz, 32 ms window = 2 whole periods: exact (tolerance 1e-10 of the bound's scale) */
  sine_case(62.5, 1e4, 0.032, 0.032, 500, 3500, 1e-6);
  /* 20 Hz: 0.64 periods per window, the trapezoid bound applies */
  sine_case(20.0, 1e4, 0.032, 0.032, 500, 3500, 1.0);
  /* a window that is not an even number of samples: m = round(160.75) = 161, T = 32.2 ms */
  sine_case(20.0, 1e4, 0.03215, 0.0322, 300, 3900, 1.0);

  /* whole-period window: MA = 0 and MSD = A/√2 to rounding */
  for (int i = 0; i < NS; i++) {
    xs[i] = sin(2 * PI * 62.5 * i / 1e4);
    phs[i] = NS_PHASE_SCAN_WORK;
  }
  ns_error err;
  CHECK(ns_moving_stats(xs, phs, NS, 1e4, 0.032, ma, msd, &err) == NS_OK);
  CHECK_NEAR(ma[2000], 0, 1e-15);
  CHECK_NEAR(msd[2000], sqrt(0.5), 1e-14);
  CHECK(isnan(ma[159]) && !isnan(ma[160]) && !isnan(ma[NS - 161]) && isnan(ma[NS - 160]));

  /* a window never bridges two scan_work runs separated by one other sample */
  for (int i = 0; i < NS; i++) phs[i] = i == 2000 ? NS_PHASE_SCAN_DECEL : NS_PHASE_SCAN_WORK;
  CHECK(ns_moving_stats(xs, phs, NS, 1e4, 0.032, ma, NULL, &err) == NS_OK);
  CHECK(!isnan(ma[2000 - 161]) && isnan(ma[2000 - 160]) && isnan(ma[2000]) && isnan(ma[2000 + 160]) &&
        !isnan(ma[2000 + 161]));

  /* tiny hand case: m = 1 (window 2 samples), x = 0 3 6 0 → MA[1] = (0/2 + 3 + 6/2)/2 = 3,
   * MSD[1]² = (9/2 + 0 + 9/2)/2 = 4.5; MA[2] = (3/2 + 6 + 0/2)/2 = 3.75,
   * MSD[2]² = ((3−3.75)²/2 + 2.25² + 3.75²/2)/2 = (0.28125 + 5.0625 + 7.03125)/2 = 6.1875 */
  const double x4[4] = {0, 3, 6, 0};
  const unsigned char p4[4] = {NS_PHASE_SCAN_WORK, NS_PHASE_SCAN_WORK, NS_PHASE_SCAN_WORK, NS_PHASE_SCAN_WORK};
  double ma4[4], msd4[4];
  CHECK(ns_moving_stats(x4, p4, 4, 10.0, 0.2, ma4, msd4, &err) == NS_OK);
  CHECK(isnan(ma4[0]) && isnan(ma4[3]) && isnan(msd4[0]));
  CHECK_NEAR(ma4[1], 3, 1e-15);
  CHECK_NEAR(msd4[1], sqrt(4.5), 1e-15);
  CHECK_NEAR(ma4[2], 3.75, 1e-15);
  CHECK_NEAR(msd4[2], sqrt(6.1875), 1e-15);

  /* bad arguments */
  ns_error_clear(&err);
  CHECK(ns_moving_stats(x4, p4, 4, 0.0, 0.2, ma4, msd4, &err) == NS_EINVAL && strstr(err.msg, "fs_hz"));
  CHECK(ns_moving_stats(x4, p4, 4, 10.0, -1, ma4, msd4, &err) == NS_EINVAL && strstr(err.msg, "window_s"));
  CHECK(ns_moving_stats(x4, p4, 4, 10.0, 0.09, ma4, msd4, &err) == NS_EINVAL && strstr(err.msg, "window"));
  CHECK(ns_moving_stats(x4, p4, 4, 10.0, NAN, ma4, msd4, &err) == NS_EINVAL);
}

/* Reference: for x(t) = A e^{−σt} cos(ω_d t) the envelope A e^{−σt} enters
 * [−w, w] at t_env = ln(A/w)/σ; |x| reaches the envelope at every t = kπ/ω_d,
 * so the last sample outside lies within π/ω_d (+ one sample) before t_env:
 * t_env − π/ω_d − 1/fs ≤ t_s ≤ t_env + 1/fs. */
static void test_settling(void)
{
  const double fs = 1e4, A = 50e-9, sigma = 20.0, wd = 2 * PI * 150.0, win = 1e-9;
  const int n = 4000, i0 = 500;
  for (int i = 0; i < n; i++) {
    double t = (i - i0) / fs;
    xs[i] = i < i0 ? A : A * exp(-sigma * t) * cos(wd * t);
  }
  double ts = ns_settling_time(xs, n, fs, i0, win);
  double t_env = log(A / win) / sigma;
  CHECK(ts >= t_env - PI / wd - 1 / fs && ts <= t_env + 1 / fs);
  /* a wider window settles sooner; the window 0 never settles (x ≠ 0 at the last sample) */
  CHECK(ns_settling_time(xs, n, fs, i0, 5e-9) < ts);
  CHECK(isnan(ns_settling_time(xs, n, fs, i0, 0.0)));

  /* hand case: window 1 at 10 Hz: last outside sample is index 4 → settled from 5 → 0.5 s */
  const double x7[7] = {5, 3, -2, 0.5, 1.5, 0.2, -0.1};
  CHECK_NEAR(ns_settling_time(x7, 7, 10, 0, 1.0), 0.5, 1e-15);
  CHECK_NEAR(ns_settling_time(x7, 7, 10, 2, 1.0), 0.3, 1e-15);
  CHECK_NEAR(ns_settling_time(x7, 7, 10, 5, 1.0), 0.0, 0);
  CHECK_NEAR(ns_settling_time(x7, 4, 10, 0, 1.0), 0.3, 1e-15); /* range [0, 4): last outside is index 2 */
  CHECK(isnan(ns_settling_time(x7, 5, 10, 0, 1.0)));           /* last sample of the range outside */
  CHECK_NEAR(ns_settling_time(x7, 7, 10, 0, 1.5), 0.3, 1e-15); /* |1.5| ≤ 1.5 is inside */
  const double xn[3] = {0, NAN, 0};
  CHECK_NEAR(ns_settling_time(xn, 3, 10, 0, 1.0), 0.2, 1e-15); /* NaN counts as outside */
  CHECK(isnan(ns_settling_time(x7, 7, 0, 0, 1.0)));
  CHECK(isnan(ns_settling_time(x7, 7, 10, 7, 1.0)));
  CHECK(isnan(ns_settling_time(x7, 7, 10, -1, 1.0)));
  CHECK(isnan(ns_settling_time(x7, 7, 10, 0, -1.0)));

  /* phase runs: the end of each step is the first settle sample */
  const unsigned char ph[12] = {NS_PHASE_REST,   NS_PHASE_STEP,       NS_PHASE_STEP, NS_PHASE_SETTLE,
                                NS_PHASE_SETTLE, NS_PHASE_SCAN_ACCEL, NS_PHASE_STEP, NS_PHASE_STEP,
                                NS_PHASE_STEP,   NS_PHASE_SETTLE,     NS_PHASE_REST, NS_PHASE_STEP};
  int st[4], en[4];
  CHECK(ns_phase_runs(ph, 12, NS_PHASE_STEP, st, en, 4) == 3);
  CHECK(st[0] == 1 && en[0] == 3 && st[1] == 6 && en[1] == 9 && st[2] == 11 && en[2] == 12);
  CHECK(ns_phase_runs(ph, 12, NS_PHASE_STEP, st, en, 1) == 3 && st[0] == 1);
  CHECK(ns_phase_runs(ph, 12, NS_PHASE_SCAN_WORK, st, en, 4) == 0);
}

/* the streaming pass against the batch functions on a synthetic run of every
 * phase (two scan_work runs, two steps each followed by a settle, one by
 * rest, a step at the very end): the group statistics to round-off (n, min,
 * max, maxabs, p2p exactly), the moving statistics and settling times
 * exactly */
static void test_streaming(void)
{
  enum { N = 4000 };
  static double x[N], mav[N], msdv[N], ring[2 * (2 * 25 + 1)];
  static unsigned char ph[N];
  const ns_phase seq[] = {NS_PHASE_REST,       NS_PHASE_SCAN_ACCEL, NS_PHASE_SCAN_WORK, NS_PHASE_SCAN_DECEL,
                          NS_PHASE_STEP,       NS_PHASE_SETTLE,     NS_PHASE_REST,      NS_PHASE_SCAN_ACCEL,
                          NS_PHASE_SCAN_WORK,  NS_PHASE_SCAN_DECEL, NS_PHASE_STEP,      NS_PHASE_SETTLE,
                          NS_PHASE_SCAN_ACCEL, NS_PHASE_STEP};
  const int len[] = {100, 200, 900, 200, 150, 400, 100, 200, 700, 200, 150, 580, 100, 20};
  int i = 0;
  for (int k = 0; k < 14; k++)
    for (int j = 0; j < len[k]; j++, i++) ph[i] = (unsigned char)seq[k];
  CHECK(i == N);
  /* a decaying oscillation on an offset (the worst case for one-pass sums) */
  for (i = 0; i < N; i++) x[i] = 0.1 + 2e-8 * exp(-i / 900.0) * sin(0.05 * i) + 1e-12 * cos(0.31 * i);
  const double fs = 1e4, window = 5e-3, w = 3e-9;
  const int m = ns_moving_half(fs, window);
  CHECK(m == 25);
  ns_settle_entry settle[8], step[8];
  ns_signal_acc a;
  ns_signal_acc_init(&a, m, ring, 8, settle, step, w, w);
  CHECK(ns_signal_acc_ring(m) == sizeof ring / sizeof ring[0]);
  for (i = 0; i < N; i++) ns_signal_acc_add(&a, i / fs, ph[i], x[i] - 0.1);
  ns_signal_acc_finish(&a);
  for (i = 0; i < N; i++) x[i] -= 0.1;

  ns_stats t[NS_GROUP_COUNT], s;
  ns_metrics_table(x, ph, N, t);
  for (int g = 0; g < NS_GROUP_COUNT; g++) {
    ns_stats_acc_result(&a.group[g], &s);
    CHECK(s.n == t[g].n && s.min == t[g].min && s.max == t[g].max && s.maxabs == t[g].maxabs && s.p2p == t[g].p2p);
    double tol = 1e-13 * t[g].maxabs;
    CHECK_MSG(fabs(s.mean - t[g].mean) <= tol && fabs(s.std - t[g].std) <= tol && fabs(s.rms - t[g].rms) <= tol,
              "group %s: mean %.17g/%.17g std %.17g/%.17g rms %.17g/%.17g", ns_group_name((ns_group)g), s.mean,
              t[g].mean, s.std, t[g].std, s.rms, t[g].rms);
  }
  ns_error err;
  CHECK(ns_moving_stats(x, ph, N, fs, window, mav, msdv, &err) == NS_OK);
  ns_stats bm, bs, am, as;
  ns_stats_finite(mav, N, &bm);
  ns_stats_finite(msdv, N, &bs);
  ns_stats_acc_result(&a.ma, &am);
  ns_stats_acc_result(&a.msd, &as);
  CHECK(am.n == bm.n && am.n == (900 - 50) + (700 - 50) && as.n == bs.n);
  CHECK(am.min == bm.min && am.max == bm.max && as.min == bs.min && as.max == bs.max); /* the same window values */
  CHECK(fabs(am.mean - bm.mean) <= 1e-13 * bm.maxabs && fabs(as.std - bs.std) <= 1e-13 * bs.maxabs);

  /* settling: the settle run after each step (the last step has none), and
   * the interval to the next move (the first step's: settle and rest) */
  int sst[4], sen[4], tst[4], ten[4];
  int nst = ns_phase_runs(ph, N, NS_PHASE_STEP, tst, ten, 4), nse = ns_phase_runs(ph, N, NS_PHASE_SETTLE, sst, sen, 4);
  CHECK(nst == 3 && nse == 2 && a.nsettle == 3 && a.nstep == 2);
  for (int k = 0; k < 2; k++) {
    double v = ns_settling_time(x, sen[k], fs, ten[k], w);
    CHECK_MSG(isnan(v) ? a.settle[k].count < 0 : (double)a.settle[k].count / fs == v, "settle %d: %ld against %g s", k,
              a.settle[k].count, v);
    int next = ten[k];
    while (next < N && (ph[next] == NS_PHASE_SETTLE || ph[next] == NS_PHASE_REST)) next++;
    double u = ns_settling_time(x, next, fs, ten[k], w);
    CHECK(isnan(u) ? a.step[k].count < 0 : (double)a.step[k].count / fs == u);
    CHECK(a.step[k].t_end == ten[k] / fs && a.step[k].t_window == (next - 1) / fs - ten[k] / fs);
  }
  CHECK(a.settle[0].count > 0 && a.step[0].count >= a.settle[0].count); /* it does settle, later than at once */
  CHECK(a.settle[2].count < 0);                                         /* the step at the end */

  /* a non-finite sample poisons the groups it is in, as in the batch functions */
  ns_stats_acc q = {0};
  ns_stats_acc_add(&q, 1.0), ns_stats_acc_add(&q, NAN), ns_stats_acc_add(&q, 3.0);
  ns_stats_acc_result(&q, &s);
  CHECK(s.n == 3 && all_nan(&s));
  ns_stats_acc e = {0};
  ns_stats_acc_result(&e, &s);
  CHECK(s.n == 0 && all_nan(&s));
  CHECK(ns_moving_half(fs, 0) == 0 && ns_moving_half(NAN, 1) == 0 && ns_moving_half(fs, 1e-5) == 0);
}

int main(void)
{
  test_streaming();
  test_groups();
  test_membership();
  test_careful();
  test_moving();
  test_settling();
  CHECK_DONE();
}
