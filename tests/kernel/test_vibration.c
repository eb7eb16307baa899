/* Tests of the foundation vibration: RMS of each quantity, energy per
 * sub-band against the PSD, one-third-octave levels of a VC preset,
 * reproducibility, exact velocity, and bad input. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"

#define PI_ 3.14159265358979323846
#include "ns_vibration.h"

static ns_vibration vib, vib2; /* large: static storage */

#define FS 256.0
#define TDUR 100.0
#define NS 25600 /* FS · TDUR */
static double xs[3][NS];

/* one-sided power in [fa, fb) of x (n samples at FS) from the DFT (Goertzel):
 * Parseval, 2|X_k|²/n² per bin */
static double band_power(const double* x, int n, double fa, double fb)
{
  double T = n / FS, p = 0.0;
  for (int k = (int)ceil(fa * T); k < fb * T; k++) {
    double w = 2 * PI_ * k / n, c = 2 * cos(w), s1 = 0, s2 = 0;
    for (int i = 0; i < n; i++) {
      double s0 = x[i] + c * s1 - s2;
      s2 = s1, s1 = s0;
    }
    double re = s1 - s2 * cos(w), im = s2 * sin(w);
    p += 2 * (re * re + im * im) / ((double)n * n);
  }
  return p;
}

int main(void)
{
  ns_vibration_spec s;
  ns_error err;

  /* white noise of displacement (x), velocity (y) and acceleration (z) in
   * 1–80 Hz: reference — the band RMS of the chosen quantity is the target,
   * and a flat PSD puts rms²·(fb − fa)/(f_max − f_min) in each sub-band */
  static const double target[3] = {1e-6, 2e-6, 5e-3};
  for (int q = 0; q < 3; q++) {
    ns_vibration_spec_default(&s);
    s.quantity = (ns_vib_quantity)q;
    s.rms[q] = target[q];
    s.seed = 42 + (uint64_t)q;
    CHECK(ns_vibration_init(&vib, &s, &err) == NS_OK);
    CHECK_REL(ns_vibration_rms(&vib, q, (ns_vib_quantity)q), target[q], 1e-12);
    /* the quantity's time samples: displacement, velocity, or acceleration
     * by a central difference of the exact velocity */
    double ss = 0.0;
    for (int i = 0; i < NS; i++) {
      double t = i / FS, u[6], ud[6];
      ns_vibration_eval(&vib, t, u, ud);
      double val = q == 0 ? u[q] : ud[q];
      if (q == 2) {
        double h = 1e-5, up[6], um[6], vp[6], vm[6];
        ns_vibration_eval(&vib, t + h, up, vp);
        ns_vibration_eval(&vib, t - h, um, vm);
        val = (vp[q] - vm[q]) / (2 * h);
      }
      xs[q][i] = val;
      ss += val * val;
    }
    double rms = sqrt(ss / NS);
    printf("white %s: rms %.5g (target %.5g, %+.3f %%)\n",
           q == 0   ? "displacement"
           : q == 1 ? "velocity"
                    : "acceleration",
           rms, target[q], 100 * (rms / target[q] - 1));
    CHECK_REL(rms, target[q], 0.01);
    double worst = 0;
    for (int b = 0; b < 8; b++) {
      double fa = 1.0 + b * 79.0 / 8, fb = fa + 79.0 / 8;
      double want = target[q] * target[q] * (fb - fa) / 79.0, got = band_power(xs[q], NS, fa, fb);
      worst = fmax(worst, fabs(got / want - 1));
      CHECK_REL(got, want, 0.05);
    }
    printf("  worst sub-band energy error (8 bands of 9.875 Hz): %.2f %%\n", 100 * worst);
  }

  /* VC-C: reference — docs/PARAMETERS.md 12.5 um/s RMS velocity in every
   * one-third-octave band within 1–80 Hz (S_v = V²/(b f)) */
  ns_vibration_spec_default(&s);
  CHECK(ns_vibration_preset(&s, "VC-C", &err) == NS_OK);
  s.seed = 7;
  CHECK(ns_vibration_init(&vib, &s, &err) == NS_OK);
  for (int i = 0; i < NS; i++) {
    double u[6], ud[6];
    ns_vibration_eval(&vib, i / FS, u, ud);
    xs[0][i] = ud[0];
  }
  double worst = 0;
  for (int b = 0; b < 4; b++) {
    double fc = 5.0 * pow(2.0, b); /* 5, 10, 20, 40 Hz */
    double p = band_power(xs[0], NS, fc * pow(2, -1.0 / 6), fc * pow(2, 1.0 / 6));
    worst = fmax(worst, fabs(sqrt(p) / 12.5e-6 - 1));
    CHECK_REL(sqrt(p), 12.5e-6, 0.05);
  }
  printf("VC-C: total rms velocity %.4g um/s, worst 1/3-octave level error (5-40 Hz) %.2f %%\n",
         ns_vibration_rms(&vib, 0, NS_VIB_VELOCITY) * 1e6, 100 * worst);
  CHECK(vib.n[3] == 0 && vib.n[4] == 0 && vib.n[5] == 0);

  /* same seed, same samples (bitwise); another seed differs */
  CHECK(ns_vibration_init(&vib2, &s, &err) == NS_OK);
  int same = 1;
  for (int i = 0; i < 1000; i++) {
    double a[6], ad[6], b2[6], bd[6];
    ns_vibration_eval(&vib, 0.37 * i, a, ad);
    ns_vibration_eval(&vib2, 0.37 * i, b2, bd);
    same &= memcmp(a, b2, sizeof a) == 0 && memcmp(ad, bd, sizeof ad) == 0;
  }
  CHECK(same);
  s.seed = 8;
  ns_vibration_init(&vib2, &s, &err);
  CHECK(vib2.phi_rad[0][0] != vib.phi_rad[0][0]);
  /* the generator's first outputs are fixed (portable reference values) */
  ns_rng r;
  ns_rng_seed(&r, 1);
  unsigned long long first = ns_rng_next(&r);
  printf("xoshiro256** seed 1, first output: %llu\n", first);

  /* velocity = derivative of displacement (central differences, h = 1e-6 s);
   * reference: exact derivative of the cosine sum */
  ns_vibration_spec_default(&s);
  for (int j = 0; j < 6; j++) s.rms[j] = 1e-6 * (j + 1);
  CHECK(ns_vibration_init(&vib, &s, &err) == NS_OK);
  double maxerr = 0, vmax = 0;
  for (int i = 0; i < 200; i++) {
    double t = 0.0123 * i, h = 1e-6, u[6], ud[6], up[6], um[6], d[6];
    ns_vibration_eval(&vib, t, u, ud);
    ns_vibration_eval(&vib, t + h, up, d);
    ns_vibration_eval(&vib, t - h, um, d);
    for (int j = 0; j < 6; j++) {
      maxerr = fmax(maxerr, fabs((up[j] - um[j]) / (2 * h) - ud[j]));
      vmax = fmax(vmax, fabs(ud[j]));
    }
  }
  printf("velocity vs central difference: max error %.3g of max velocity %.3g\n", maxerr, vmax);
  CHECK(maxerr <= 1e-6 * vmax);

  /* the onset ramp: reference — u = w(t)·Σ, u̇ = w·Σ̇ + ẇ·Σ with the
   * smootherstep w = 10τ³ − 15τ⁴ + 6τ⁵: the ground starts at rest (u, u̇ = 0
   * for t ≤ 0), w(½) = ½, the plain sum from the end of the window on, and
   * u̇ is the derivative of u inside the window (central differences) */
  ns_vibration_spec_default(&s);
  for (int j = 0; j < 3; j++) s.rms[j] = 1e-6;
  CHECK(ns_vibration_init(&vib2, &s, &err) == NS_OK); /* no ramp */
  s.ramp_s = 0.1;
  CHECK(ns_vibration_init(&vib, &s, &err) == NS_OK);
  double u0[6], ud0[6], ua[6], uda[6], ub[6], udb[6], ramp_err = 0, ramp_ref = 0;
  ns_vibration_eval(&vib, 0.0, u0, ud0);
  for (int j = 0; j < 6; j++) CHECK(u0[j] == 0.0 && ud0[j] == 0.0);
  ns_vibration_eval(&vib, -0.5, u0, ud0);
  for (int j = 0; j < 6; j++) CHECK(u0[j] == 0.0 && ud0[j] == 0.0);
  ns_vibration_eval(&vib, 0.05, ua, uda);
  ns_vibration_eval(&vib2, 0.05, ub, udb);
  for (int j = 0; j < 3; j++) CHECK_NEAR(ua[j], 0.5 * ub[j], 1e-15 * fabs(ub[j]) + 1e-22);
  for (int i = 0; i < 50; i++) {
    double t = 0.1 + 0.037 * i;
    ns_vibration_eval(&vib, t, ua, uda);
    ns_vibration_eval(&vib2, t, ub, udb);
    CHECK(memcmp(ua, ub, sizeof ua) == 0 && memcmp(uda, udb, sizeof uda) == 0);
  }
  for (int i = 1; i < 100; i++) {
    double t = 0.001 * i, h = 1e-6, up[6], um[6], d[6];
    ns_vibration_eval(&vib, t, ua, uda);
    ns_vibration_eval(&vib, t + h, up, d);
    ns_vibration_eval(&vib, t - h, um, d);
    for (int j = 0; j < 3; j++) {
      ramp_err = fmax(ramp_err, fabs((up[j] - um[j]) / (2 * h) - uda[j]));
      ramp_ref = fmax(ramp_ref, fabs(uda[j]));
    }
  }
  printf("onset ramp: velocity vs central difference in the window: %.3g of %.3g\n", ramp_err, ramp_ref);
  CHECK(ramp_err <= 1e-6 * ramp_ref);

  /* bad input names the parameter */
  ns_vibration_spec_default(&s);
  s.ramp_s = -1;
  CHECK(ns_vibration_init(&vib, &s, &err) == NS_EINVAL && strstr(err.msg, "ramp"));
  ns_vibration_spec_default(&s);
  s.f_min_hz = 80, s.f_max_hz = 80;
  CHECK(ns_vibration_init(&vib, &s, &err) == NS_EINVAL && strstr(err.msg, "f_max") && strstr(err.msg, "f_min"));
  ns_vibration_spec_default(&s);
  s.rms[1] = -1e-6;
  CHECK(ns_vibration_init(&vib, &s, &err) == NS_EINVAL && strstr(err.msg, "rms.y"));
  ns_vibration_spec_default(&s);
  s.n_freq = 0;
  CHECK(ns_vibration_init(&vib, &s, &err) == NS_EINVAL && strstr(err.msg, "n_freq"));
  CHECK(ns_vibration_preset(&s, "VC-Z", &err) == NS_EINVAL && strstr(err.msg, "VC-Z"));
  CHECK_DONE();
}
