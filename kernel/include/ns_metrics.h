/* Phase metrics of sampled error signals (docs/MODEL.md §6): group statistics, moving average and std, settling time.
 */
#ifndef NS_METRICS_H
#define NS_METRICS_H

#include <stddef.h>

#include "ns_error.h"
#include "ns_trajectory.h"

/* Statistics of n samples, in the unit of the samples. std is the population
 * std (divides by n); p2p = max − min; rms = √(mean of x²). With n = 0, or
 * when any sample is non-finite, every field except n is NaN. */
typedef struct ns_stats {
  int n;
  double min, max, maxabs, p2p, mean, std, rms;
} ns_stats;

/* Phase groups (docs/MODEL.md §6, §8). */
typedef enum ns_group {
  NS_GROUP_SCA = 0, /* scan_accel ∪ scan_decel */
  NS_GROUP_SCW,     /* scan_work */
  NS_GROUP_ST,      /* step */
  NS_GROUP_PE,      /* settle */
  NS_GROUP_SB,      /* sample 0 only (the static equilibrium) */
  NS_GROUP_SS,      /* scan_accel ∪ scan_work ∪ scan_decel ∪ step */
  NS_GROUP_AL,      /* every sample */
  NS_GROUP_COUNT
} ns_group;

/* "Sca", "Scw", "St", "PE", "SB", "SS", "AL"; "?" out of range. */
const char* ns_group_name(ns_group g);

/* 1 if phase p belongs to group g, else 0. AL contains every phase; SB
 * contains none (it is selected by sample index, not by phase). */
int ns_group_contains(ns_group g, ns_phase p);

/* Statistics of x[0..n-1] (two-pass mean and std, rms scaled by max|x|). */
void ns_stats_compute(const double* x, int n, ns_stats* out);

/* Statistics of the finite samples of x[0..n-1] only (n counts them), e.g.
 * of a moving average that is NaN outside the scan_work windows. */
void ns_stats_finite(const double* x, int n, ns_stats* out);

/* Statistics over the samples x[i] of group g, by their phase labels
 * phase[i] (ns_phase values; may be NULL for AL and SB). SB takes sample 0
 * only: n = 1, min = max = mean = x[0], maxabs = rms = |x[0]|, p2p = std = 0;
 * an empty selection gives n = 0 and NaNs. */
void ns_stats_group(const double* x, const unsigned char* phase, int n, ns_group g, ns_stats* out);

/* The derivatives of group g's mean, std and rms (as ns_stats_group) along
 * dx, dx[i] = ∂x[i]/∂p, by the chain rule on their definitions: ∂mean =
 * mean(dx), ∂std = mean((x − mean)·dx)/std, ∂rms = mean(x·dx)/rms over the
 * selected samples (SB: sample 0, ∂std = 0). NaN where the selection is
 * empty or not finite, or std (rms) is 0. */
void ns_stats_group_derivative(const double* x, const double* dx, const unsigned char* phase, int n, ns_group g,
                               double* dmean, double* dstd, double* drms);

/* The full table for one signal: out[g] = ns_stats_group(x, phase, n, g) for
 * every group. */
void ns_metrics_table(const double* x, const unsigned char* phase, int n, ns_stats out[NS_GROUP_COUNT]);

/* Moving average and moving (population) std of x over a window of
 * window_s seconds centred on each sample, for samples uniformly spaced at
 * fs_hz: MA(t) = (1/T)∫ x dτ, MSD(t) = √((1/T)∫ (x − MA(t))² dτ) over
 * [t − T/2, t + T/2]. Discretization: the trapezoidal rule on the 2m + 1
 * samples i − m … i + m, m = round(window_s·fs_hz/2), so the window used is
 * T = 2m/fs_hz (exactly window_s when window_s·fs_hz is an even integer,
 * e.g. 32 ms at 10 kHz). Defined only where all 2m + 1 samples lie in one
 * contiguous run of scan_work; NaN elsewhere. ma or msd may be NULL.
 * O(n·m), no allocation. Returns NS_OK, or NS_EINVAL (err filled) for
 * n < 0, fs_hz or window_s not finite and > 0, or m = 0. */
int ns_moving_stats(const double* x, const unsigned char* phase, int n, double fs_hz, double window_s, double* ma,
                    double* msd, ns_error* err);

/* Settling time (s) of x sampled at fs_hz: the time from sample i_start
 * until |x| enters [−window, window] and stays there to sample n − 1 (pass
 * n = the end of the range of interest, exclusive). Sample-resolved: if k is
 * the first sample ≥ i_start after which every sample is inside, the result
 * is (k − i_start)/fs_hz (0 if x[i_start] and all after are inside). A
 * non-finite sample counts as outside. NaN if x[n − 1] is outside (never
 * settles) or for bad arguments (x NULL, i_start ∉ [0, n), fs_hz not finite
 * and > 0, window not ≥ 0). */
double ns_settling_time(const double* x, int n, double fs_hz, int i_start, double window);

/* ---- the same metrics in one streaming pass ------------------------------
 * For runs whose samples are not held (a streamed run writes them to disk as
 * they are produced): every statistic above, accumulated sample by sample in
 * O(1) memory a signal (the moving window's 2m + 1 samples aside). The group
 * statistics use Welford's update for mean and std and a rescaled sum of
 * squares for rms (LAPACK's dnrm2 scheme), so they agree with the two-pass
 * ns_stats_* to round-off (relative ~1e-15 of the signal's magnitude; n, min,
 * max, maxabs, p2p exactly); the moving average and std, and the settling
 * times, are the same arithmetic as ns_moving_stats and ns_settling_time and
 * agree bit for bit. */

/* A running ns_stats: zero it, then ns_stats_acc_add each sample. */
typedef struct ns_stats_acc {
  long n;
  int nonfinite;
  double min, max, mean, m2, scale, ssq;
} ns_stats_acc;

/* Adds sample x (a non-finite one makes every field but n NaN, as in
 * ns_stats_compute). */
void ns_stats_acc_add(ns_stats_acc* a, double x);

/* The statistics of the samples added so far (ns_stats' conventions). */
void ns_stats_acc_result(const ns_stats_acc* a, ns_stats* out);

/* The settling of one signal after one step move (streamed): count is the
 * number of samples from the step's end to the first sample after which the
 * signal stays inside the window (so the time is count / fs), -1 when it
 * never settles (or, for the settle-run measure, no settle run follows). */
typedef struct ns_settle_entry {
  long count;
  double t_end, t_window; /* the step's end; the span of the interval (s) */
} ns_settle_entry;

/* Every metric of one signal in one pass: the group table, the moving
 * average and std over scan_work and their statistics, and per step move two
 * settling measures: over the settle run that directly follows it (window
 * settle_w; analysis.metrics' settle) and over the interval from its end to
 * the next move (rest and settle samples; window step_w; run:settling). Set
 * up by ns_signal_acc_init in caller-owned memory, fed in sample order. */
typedef struct ns_signal_acc {
  ns_stats_acc group[NS_GROUP_COUNT], ma, msd;
  int m;         /* the moving window's half width in samples; 0: not defined */
  double* ring;  /* 2(2m + 1) doubles: the last 2m + 1 scan_work samples, mirrored */
  long run_len;  /* samples of the current scan_work run */
  int prev;      /* the phase of the previous sample; -1 before the first */
  long i;        /* samples added */
  double t_prev; /* the time of the previous sample */
  double settle_w, step_w;
  int max_steps, nsettle, nstep; /* entries: at most max_steps each */
  ns_settle_entry *settle, *step;
  long a_start, a_last, b_start, b_last; /* the open intervals (a_start, b_start < 0: none) */
} ns_signal_acc;

/* The doubles of ring and the entries a signal's accumulator needs:
 * ns_signal_acc_ring(m) and max_steps each of settle and step. */
size_t ns_signal_acc_ring(int m);

/* The half width m of ns_moving_stats for window_s at fs_hz, or 0 when that
 * window is not defined (ns_moving_stats would refuse it). */
int ns_moving_half(double fs_hz, double window_s);

/* Sets a up: m from ns_moving_half (0: no MA/MSD), ring of
 * ns_signal_acc_ring(m) doubles (NULL if m = 0), settle and step of max_steps
 * entries each (a step run per entry; max_steps ≥ the trajectory's step
 * moves). */
void ns_signal_acc_init(ns_signal_acc* a, int m, double* ring, int max_steps, ns_settle_entry* settle,
                        ns_settle_entry* step, double settle_w, double step_w);

/* Adds the next sample: its time, phase (ns_phase) and value. */
void ns_signal_acc_add(ns_signal_acc* a, double t, int phase, double x);

/* Closes the intervals still open at the end of the samples. */
void ns_signal_acc_finish(ns_signal_acc* a);

/* Finds the runs of phase p in phase[0..n-1]: run k is [start[k], end[k])
 * (end = the first sample after it; for the end of a step, the first sample
 * of the settle). Writes at most max_runs runs (start or end may be NULL) and
 * returns the total number of runs found. */
int ns_phase_runs(const unsigned char* phase, int n, ns_phase p, int* start, int* end, int max_runs);

#endif
