/* Phase metrics: statistics by phase group, moving average and std over scan_work, settling time. */
#include "ns_metrics.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

const char* ns_group_name(ns_group g)
{
  switch (g) {
  case NS_GROUP_SCA:
    return "Sca";
  case NS_GROUP_SCW:
    return "Scw";
  case NS_GROUP_ST:
    return "St";
  case NS_GROUP_PE:
    return "PE";
  case NS_GROUP_SB:
    return "SB";
  case NS_GROUP_SS:
    return "SS";
  case NS_GROUP_AL:
    return "AL";
  default:
    return "?";
  }
}

int ns_group_contains(ns_group g, ns_phase p)
{
  if ((int)p < 0 || p >= NS_PHASE_COUNT) return 0;
  switch (g) {
  case NS_GROUP_SCA:
    return p == NS_PHASE_SCAN_ACCEL || p == NS_PHASE_SCAN_DECEL;
  case NS_GROUP_SCW:
    return p == NS_PHASE_SCAN_WORK;
  case NS_GROUP_ST:
    return p == NS_PHASE_STEP;
  case NS_GROUP_PE:
    return p == NS_PHASE_SETTLE;
  case NS_GROUP_SS:
    return p == NS_PHASE_SCAN_ACCEL || p == NS_PHASE_SCAN_WORK || p == NS_PHASE_SCAN_DECEL || p == NS_PHASE_STEP;
  case NS_GROUP_AL:
    return 1;
  case NS_GROUP_SB:
  default:
    return 0;
  }
}

/* whether sample i is selected for group g (SB handled by the caller) */
static int selected(const unsigned char* phase, int i, ns_group g)
{
  if (g == NS_GROUP_AL) return 1;
  return phase ? ns_group_contains(g, (ns_phase)phase[i]) : 0;
}

/* the statistics over the selected samples (all: every sample; skip: leave
 * out non-finite ones instead of poisoning the result); SB is not handled here */
static void stats_select(const double* x, const unsigned char* phase, int n, ns_group g, int all, int skip,
                         ns_stats* out)
{
  /* first pass: count, extremes, sum */
  int m = 0, finite = 1;
  double mn = INFINITY, mx = -INFINITY, sum = 0.0;
  for (int i = 0; i < n; i++) {
    if (!all && !selected(phase, i, g)) continue;
    double v = x[i];
    if (skip && !isfinite(v)) continue;
    if (!isfinite(v)) finite = 0;
    m++;
    if (v < mn) mn = v;
    if (v > mx) mx = v;
    sum += v;
  }
  out->n = m;
  if (m == 0 || !finite) {
    out->min = out->max = out->maxabs = out->p2p = out->mean = out->std = out->rms = NAN;
    return;
  }
  double mean = sum / m;

  /* second pass: deviations from the mean (with the rounding correction of
   * the corrected two-pass algorithm) and the scaled mean square */
  double maxabs = fmax(fabs(mn), fabs(mx));
  double sd = 0.0, sd2 = 0.0, sq = 0.0;
  for (int i = 0; i < n; i++) {
    if (!all && !selected(phase, i, g)) continue;
    if (skip && !isfinite(x[i])) continue;
    double d = x[i] - mean;
    sd += d;
    sd2 += d * d;
    if (maxabs > 0) {
      double r = x[i] / maxabs;
      sq += r * r;
    }
  }
  mean += sd / m;
  double var = (sd2 - sd * sd / m) / m;
  out->min = mn;
  out->max = mx;
  out->maxabs = maxabs;
  out->p2p = mx - mn;
  out->mean = mean;
  out->std = sqrt(fmax(var, 0.0));
  out->rms = maxabs > 0 ? maxabs * sqrt(sq / m) : 0.0;
}

void ns_stats_compute(const double* x, int n, ns_stats* out)
{
  stats_select(x, NULL, x ? n : 0, NS_GROUP_AL, 1, 0, out);
}

void ns_stats_finite(const double* x, int n, ns_stats* out)
{
  stats_select(x, NULL, x ? n : 0, NS_GROUP_AL, 1, 1, out);
}

void ns_stats_group(const double* x, const unsigned char* phase, int n, ns_group g, ns_stats* out)
{
  if (!x || n < 0) n = 0;
  if (g == NS_GROUP_SB) {
    stats_select(x, NULL, n > 0 ? 1 : 0, NS_GROUP_AL, 1, 0, out);
    return;
  }
  stats_select(x, phase, n, g, g == NS_GROUP_AL, 0, out);
}

void ns_stats_group_derivative(const double* x, const double* dx, const unsigned char* phase, int n, ns_group g,
                               double* dmean, double* dstd, double* drms)
{
  ns_stats st;
  ns_stats_group(x, phase, n, g, &st);
  *dmean = *dstd = *drms = NAN;
  if (st.n == 0 || !isfinite(st.mean)) return;
  const int sb = g == NS_GROUP_SB, all = g == NS_GROUP_AL;
  double sd = 0.0, sdx = 0.0, sxx = 0.0;
  for (int i = 0; i < (sb ? 1 : n); i++) {
    if (!sb && !all && !selected(phase, i, g)) continue;
    sd += dx[i];
    sdx += (x[i] - st.mean) * dx[i];
    sxx += x[i] * dx[i];
  }
  *dmean = sd / st.n;
  *dstd = sb ? 0.0 : st.std > 0 ? sdx / st.n / st.std : NAN;
  *drms = st.rms > 0 ? sxx / st.n / st.rms : NAN;
}

void ns_metrics_table(const double* x, const unsigned char* phase, int n, ns_stats out[NS_GROUP_COUNT])
{
  for (int g = 0; g < NS_GROUP_COUNT; g++) ns_stats_group(x, phase, n, (ns_group)g, &out[g]);
}

/* the trapezoidal mean and std of the 2m + 1 samples w[0..2m] (ns_moving_stats) */
static void window_moments(const double* w, int m, double* mean_out, double* sd_out)
{
  double s = 0.5 * (w[0] + w[2 * m]);
  for (int k = 1; k < 2 * m; k++) s += w[k];
  double mean = s / (2 * m);
  *mean_out = mean;
  if (!sd_out) return;
  double d0 = w[0] - mean, d1 = w[2 * m] - mean;
  double q = 0.5 * (d0 * d0 + d1 * d1);
  for (int k = 1; k < 2 * m; k++) {
    double d = w[k] - mean;
    q += d * d;
  }
  *sd_out = sqrt(q / (2 * m));
}

int ns_moving_half(double fs_hz, double window_s)
{
  if (!isfinite(fs_hz) || fs_hz <= 0 || !isfinite(window_s) || window_s <= 0) return 0;
  double half = round(0.5 * window_s * fs_hz);
  return half < 1 || half > 1e9 ? 0 : (int)half;
}

int ns_moving_stats(const double* x, const unsigned char* phase, int n, double fs_hz, double window_s, double* ma,
                    double* msd, ns_error* err)
{
  if (n < 0 || (n > 0 && (!x || !phase)))
    return ns_error_set(err, NS_EINVAL, "moving_stats", NAN, "moving_stats: bad samples (n = %d, x or phase NULL)", n);
  if (!isfinite(fs_hz) || fs_hz <= 0)
    return ns_error_set(err, NS_EINVAL, "moving_stats", NAN, "moving_stats: fs_hz must be finite and > 0 (got %g)",
                        fs_hz);
  if (!isfinite(window_s) || window_s <= 0)
    return ns_error_set(err, NS_EINVAL, "moving_stats", NAN, "moving_stats: window_s must be finite and > 0 s (got %g)",
                        window_s);
  double half = round(0.5 * window_s * fs_hz);
  if (half < 1 || half > 1e9)
    return ns_error_set(err, NS_EINVAL, "moving_stats", NAN,
                        "moving_stats: window %g s at %g Hz spans %g half-windows of samples, expected 1 to 1e9",
                        window_s, fs_hz, half);
  int m = (int)half;

  /* run by run: i is the start of a scan_work run, e its end (exclusive) */
  for (int i = 0; i < n; i++) {
    if (ma) ma[i] = NAN;
    if (msd) msd[i] = NAN;
  }
  int i = 0;
  while (i < n) {
    if (phase[i] != NS_PHASE_SCAN_WORK) {
      i++;
      continue;
    }
    int e = i;
    while (e < n && phase[e] == NS_PHASE_SCAN_WORK) e++;

    /* centres whose window [c − m, c + m] lies inside [i, e) */
    for (int c = i + m; c + m < e; c++) {
      double mean, sd;
      window_moments(x + (c - m), m, &mean, msd ? &sd : NULL);
      if (ma) ma[c] = mean;
      if (msd) msd[c] = sd;
    }
    i = e;
  }
  return NS_OK;
}

double ns_settling_time(const double* x, int n, double fs_hz, int i_start, double window)
{
  if (!x || i_start < 0 || i_start >= n || !(fs_hz > 0) || !isfinite(fs_hz) || !(window >= 0)) return NAN;
  /* the last sample outside the window */
  int last = -1;
  for (int i = n - 1; i >= i_start; i--)
    if (!(fabs(x[i]) <= window)) {
      last = i;
      break;
    }
  if (last == n - 1) return NAN;
  int k = last < 0 ? i_start : last + 1;
  return (k - i_start) / fs_hz;
}

int ns_phase_runs(const unsigned char* phase, int n, ns_phase p, int* start, int* end, int max_runs)
{
  int count = 0;
  if (!phase) return 0;
  int i = 0;
  while (i < n) {
    if (phase[i] != (unsigned char)p) {
      i++;
      continue;
    }
    int e = i;
    while (e < n && phase[e] == (unsigned char)p) e++;
    if (count < max_runs) {
      if (start) start[count] = i;
      if (end) end[count] = e;
    }
    count++;
    i = e;
  }
  return count;
}

/* ---- one streaming pass ---------------------------------------------------- */

void ns_stats_acc_add(ns_stats_acc* a, double x)
{
  a->n++;
  if (!isfinite(x)) {
    a->nonfinite = 1;
    return;
  }
  if (a->n == 1 || x < a->min) a->min = x;
  if (a->n == 1 || x > a->max) a->max = x;
  double d = x - a->mean;
  a->mean += d / (double)a->n;
  a->m2 += d * (x - a->mean);
  double ax = fabs(x);
  if (ax > a->scale) {
    double r = a->scale / ax;
    a->ssq = 1.0 + a->ssq * r * r;
    a->scale = ax;
  } else if (ax > 0) {
    double r = ax / a->scale;
    a->ssq += r * r;
  }
}

void ns_stats_acc_result(const ns_stats_acc* a, ns_stats* out)
{
  out->n = (int)a->n;
  if (a->n == 0 || a->nonfinite) {
    out->min = out->max = out->maxabs = out->p2p = out->mean = out->std = out->rms = NAN;
    return;
  }
  out->min = a->min;
  out->max = a->max;
  out->maxabs = fmax(fabs(a->min), fabs(a->max));
  out->p2p = a->max - a->min;
  out->mean = a->mean;
  out->std = sqrt(fmax(a->m2 / (double)a->n, 0.0));
  out->rms = a->scale > 0 ? a->scale * sqrt(a->ssq / (double)a->n) : 0.0;
}

size_t ns_signal_acc_ring(int m) { return m > 0 ? 2 * (2 * (size_t)m + 1) : 0; }

void ns_signal_acc_init(ns_signal_acc* a, int m, double* ring, int max_steps, ns_settle_entry* settle,
                        ns_settle_entry* step, double settle_w, double step_w)
{
  memset(a, 0, sizeof *a);
  a->m = ring ? m : 0;
  a->ring = ring;
  a->prev = -1;
  a->settle_w = settle_w;
  a->step_w = step_w;
  a->max_steps = max_steps;
  a->settle = settle;
  a->step = step;
  a->a_start = a->b_start = -1;
}

/* the entry of an interval [start, end) whose last sample outside is last:
 * ns_settling_time's count, -1 when the last sample is outside */
static long settle_count(long start, long last, long end)
{
  if (last == end - 1) return -1;
  return (last < 0 ? start : last + 1) - start;
}

/* closes the open intervals that sample i (phase p; -1: the end) does not continue */
static void close_intervals(ns_signal_acc* a, int p)
{
  if (a->a_start >= 0 && p != NS_PHASE_SETTLE) {
    a->settle[a->nsettle - 1].count = settle_count(a->a_start, a->a_last, a->i);
    a->settle[a->nsettle - 1].t_window = a->t_prev - a->settle[a->nsettle - 1].t_end;
    a->a_start = -1;
  }
  if (a->b_start >= 0 && p != NS_PHASE_SETTLE && p != NS_PHASE_REST) {
    a->step[a->nstep - 1].count = settle_count(a->b_start, a->b_last, a->i);
    a->step[a->nstep - 1].t_window = a->t_prev - a->step[a->nstep - 1].t_end;
    a->b_start = -1;
  }
}

void ns_signal_acc_add(ns_signal_acc* a, double t, int p, double x)
{
  close_intervals(a, p);
  /* a step run ends here: its two measures start (a settle run must follow
   * for the first; the second takes whatever rest and settle follow) */
  if (a->prev == NS_PHASE_STEP && p != NS_PHASE_STEP) {
    if (a->nsettle < a->max_steps) {
      a->settle[a->nsettle++] = (ns_settle_entry){-1, t, 0.0};
      if (p == NS_PHASE_SETTLE) a->a_start = a->i, a->a_last = -1;
    }
    if (a->nstep < a->max_steps) {
      a->step[a->nstep++] = (ns_settle_entry){-1, t, 0.0};
      a->b_start = a->i, a->b_last = -1;
      if (p != NS_PHASE_SETTLE && p != NS_PHASE_REST) { /* an empty interval: never settles */
        a->b_start = -1;
        a->step[a->nstep - 1].t_window = a->t_prev - t;
      }
    }
  }
  if (a->a_start >= 0 && !(fabs(x) <= a->settle_w)) a->a_last = a->i;
  if (a->b_start >= 0 && !(fabs(x) <= a->step_w)) a->b_last = a->i;

  /* the groups */
  for (int g = 0; g < NS_GROUP_COUNT; g++)
    if (g == NS_GROUP_SB ? a->i == 0 : ns_group_contains((ns_group)g, (ns_phase)p)) ns_stats_acc_add(&a->group[g], x);

  /* the moving window over the current scan_work run */
  if (a->m > 0) {
    if (p != NS_PHASE_SCAN_WORK) a->run_len = 0;
    else {
      const long W = 2 * (long)a->m + 1;
      long pos = a->run_len % W;
      a->ring[pos] = a->ring[pos + W] = x;
      a->run_len++;
      if (a->run_len >= W) {
        double mean, sd;
        window_moments(a->ring + (a->run_len - W) % W, a->m, &mean, &sd);
        if (isfinite(mean)) ns_stats_acc_add(&a->ma, mean);
        if (isfinite(sd)) ns_stats_acc_add(&a->msd, sd);
      }
    }
  }
  a->prev = p;
  a->t_prev = t;
  a->i++;
}

void ns_signal_acc_finish(ns_signal_acc* a)
{
  close_intervals(a, -1);
  /* a step run at the very end: the settle measure lists it (no settle follows), the other does not */
  if (a->prev == NS_PHASE_STEP && a->nsettle < a->max_steps)
    a->settle[a->nsettle++] = (ns_settle_entry){-1, a->t_prev, 0.0};
}
