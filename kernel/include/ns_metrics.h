/* Phase metrics of sampled error signals (docs/MODEL.md §6): group statistics, moving average and std, settling time.
 */
#ifndef NS_METRICS_H
#define NS_METRICS_H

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

/* Finds the runs of phase p in phase[0..n-1]: run k is [start[k], end[k])
 * (end = the first sample after it; for the end of a step, the first sample
 * of the settle). Writes at most max_runs runs (start or end may be NULL) and
 * returns the total number of runs found. */
int ns_phase_runs(const unsigned char* phase, int n, ns_phase p, int* start, int* end, int max_runs);

#endif
