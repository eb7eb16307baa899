/* Foundation vibration as a spectral sum, analytic in time with its exact
 * rate (docs/MODEL.md §4.3), and the portable random generator shared by the
 * generators (vibration phases, random flatness maps). */
#ifndef NS_VIBRATION_H
#define NS_VIBRATION_H

#include <stdint.h>

#include "ns_error.h"

/* ---- the portable generator: xoshiro256** seeded by SplitMix64 ----
 * Reference: D. Blackman, S. Vigna, "Scrambled linear pseudorandom number
 * generators" (2018), prng.di.unimi.it. The four state words are the first
 * four SplitMix64 outputs from the seed; a uniform double in [0, 1) is the
 * top 53 bits of the next output times 2^-53. Bit-identical on every
 * platform with 64-bit unsigned arithmetic. */
typedef struct ns_rng {
  uint64_t s[4];
} ns_rng;

void ns_rng_seed(ns_rng* r, uint64_t seed);
uint64_t ns_rng_next(ns_rng* r);
double ns_rng_uniform(ns_rng* r); /* [0, 1) */

/* ---- vibration ---- */

#define NS_VIB_MAX 1024 /* frequencies per direction */
#define NS_VIB_DIRS 6   /* x, y, z (m), θx, θy, θz (rad) */

/* the quantity whose PSD is prescribed */
typedef enum ns_vib_quantity {
  NS_VIB_DISPLACEMENT = 0, /* rms in m (rad) */
  NS_VIB_VELOCITY,         /* rms in m/s (rad/s) */
  NS_VIB_ACCELERATION      /* rms in m/s² (rad/s²) */
} ns_vib_quantity;

/* the PSD shape of that quantity in [f_min, f_max] */
typedef enum ns_vib_shape {
  NS_VIB_WHITE = 0,       /* S(f) = const */
  NS_VIB_PROPORTIONAL = 1 /* S(f) ∝ 1/f: equal RMS in every 1/n-octave band (VC curves) */
} ns_vib_shape;

/* What to generate. rms[j] is the band RMS of the chosen quantity in
 * direction j (0 leaves the direction at rest). */
typedef struct ns_vibration_spec {
  double f_min_hz, f_max_hz; /* band, 0 < f_min < f_max */
  int n_freq;                /* frequencies per direction, 1..NS_VIB_MAX (default 400) */
  double jitter;             /* frequency jitter, fraction of Δf, [0, 1) (default 0.5) */
  uint64_t seed;
  ns_vib_quantity quantity;
  ns_vib_shape shape;
  double rms[NS_VIB_DIRS];
  double ramp_s; /* onset window (s, ≥ 0; default 0 = none): the signal is
                    faded in by w(t) = 10τ³ − 15τ⁴ + 6τ⁵, τ = t/ramp_s, so that
                    u and u̇ start from 0 at t = 0 and reach the spectral sum
                    with w, w′, w″ continuous at ramp_s */
} ns_vibration_spec;

/* The realised signal u_j(t) = Σ_k A[j][k] cos(2π f[j][k] t + phi[j][k]):
 * plain data (about 150 kB), no pointers; copy freely. n[j] = 0 for a
 * direction at rest. Readable by the model dump. */
typedef struct ns_vibration {
  int n[NS_VIB_DIRS];
  double f_hz[NS_VIB_DIRS][NS_VIB_MAX];
  double A[NS_VIB_DIRS][NS_VIB_MAX]; /* displacement amplitude, m or rad */
  double phi_rad[NS_VIB_DIRS][NS_VIB_MAX];
  ns_vibration_spec spec; /* what it was made from */
} ns_vibration;

/* Fills s with defaults: band 1–80 Hz, 400 frequencies, jitter 0.5, seed 1,
 * white displacement, every rms 0, no onset ramp. */
void ns_vibration_spec_default(ns_vibration_spec* s);

/* Sets s to a floor criterion: "VC-A" … "VC-E", "workshop", "office",
 * "residential", "theatre" (docs/PARAMETERS.md: one-third-octave RMS velocity V,
 * 1–80 Hz). Interpretation: a velocity PSD S_v(f) = V²/(b f), b = 2^(1/6) −
 * 2^(−1/6) = 0.2316 the relative width of a one-third octave, so every
 * one-third-octave band inside 1–80 Hz carries RMS velocity exactly V; the
 * translational rms[0..2] are the band total V·sqrt(ln(80)/b) = 4.35 V and the
 * rotations 0. Keeps n_freq, jitter and seed. NS_EINVAL for an unknown name. */
int ns_vibration_preset(ns_vibration_spec* s, const char* name, ns_error* err);

/* The one-third-octave RMS velocity (m/s) of a named criterion, or −1. */
double ns_vibration_criterion(const char* name);

/* Realises s into v (the whole struct is overwritten). Random draws, in
 * order: for j = 0..5, for k = 0..n−1: the jitter u1 then the phase u2 from
 * one generator seeded with s->seed; f = f_min + (k + 0.5 + jitter (u1 −
 * 0.5)) Δf, Δf = (f_max − f_min)/n, φ = 2π u2. A = sqrt(2 S(f) Δf) (for
 * the displacement; divided by 2πf or (2πf)² for velocity or acceleration),
 * with S normalised so Σ_k S(f_k) Δf = rms² exactly. NS_EINVAL naming the
 * parameter for f_min ≥ f_max, f_min ≤ 0, rms < 0, n_freq or jitter out of
 * range, a negative or non-finite ramp. */
int ns_vibration_init(ns_vibration* v, const ns_vibration_spec* s, ns_error* err);

/* Ground displacement u (m, rad) and its exact rate udot at time t: the
 * kernel's ns_ground_fn (ns_model.h) with ctx = a const ns_vibration*.
 * With an onset ramp, u = w(t)·Σ and u̇ = w·Σ̇ + w′·Σ (exact), and the
 * ground is at rest for t ≤ 0. Allocation-free and thread-safe. */
void ns_vibration_eval(const void* ctx, double t, double u[6], double udot[6]);

/* The RMS of quantity q in direction j implied by the realised components
 * (Σ A²(2πf)^(2q)/2)^(1/2), with q = 0, 1, 2 for displacement, velocity,
 * acceleration. */
double ns_vibration_rms(const ns_vibration* v, int j, ns_vib_quantity q);

#endif
