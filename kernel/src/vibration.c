/* Foundation vibration: the portable generator, floor-criterion presets, and
 * the spectral sum with its exact time derivative. */
#include "ns_vibration.h"

#include <math.h>
#include <string.h>

#define PI 3.14159265358979323846

/* ---- xoshiro256** seeded by SplitMix64 ---- */

static uint64_t splitmix64(uint64_t* x)
{
  uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

void ns_rng_seed(ns_rng* r, uint64_t seed)
{
  uint64_t x = seed;
  for (int i = 0; i < 4; i++) r->s[i] = splitmix64(&x);
}

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

uint64_t ns_rng_next(ns_rng* r)
{
  uint64_t* s = r->s;
  uint64_t result = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rotl(s[3], 45);
  return result;
}

double ns_rng_uniform(ns_rng* r) { return (double)(ns_rng_next(r) >> 11) * 0x1.0p-53; }

/* ---- presets ---- */

static const struct {
  const char* name;
  double v_mps;
} criteria[] = {{"workshop", 800e-6}, {"office", 400e-6}, {"residential", 200e-6}, {"theatre", 100e-6}, {"VC-A", 50e-6},
                {"VC-B", 25e-6},      {"VC-C", 12.5e-6},  {"VC-D", 6.25e-6},       {"VC-E", 3.12e-6}};

double ns_vibration_criterion(const char* name)
{
  for (size_t i = 0; name && i < sizeof criteria / sizeof criteria[0]; i++)
    if (strcmp(name, criteria[i].name) == 0) return criteria[i].v_mps;
  return -1.0;
}

void ns_vibration_spec_default(ns_vibration_spec* s)
{
  memset(s, 0, sizeof *s);
  s->f_min_hz = 1.0;
  s->f_max_hz = 80.0;
  s->n_freq = 400;
  s->jitter = 0.5;
  s->seed = 1;
  s->quantity = NS_VIB_DISPLACEMENT;
  s->shape = NS_VIB_WHITE;
}

int ns_vibration_preset(ns_vibration_spec* s, const char* name, ns_error* err)
{
  double V = ns_vibration_criterion(name);
  if (V < 0)
    return ns_error_set(err, NS_EINVAL, "vibration", NAN,
                        "preset: unknown floor criterion '%s' (expected VC-A ... VC-E, workshop, "
                        "office, residential, theatre)",
                        name ? name : "(null)");
  double b = pow(2.0, 1.0 / 6.0) - pow(2.0, -1.0 / 6.0);
  s->f_min_hz = 1.0;
  s->f_max_hz = 80.0;
  s->quantity = NS_VIB_VELOCITY;
  s->shape = NS_VIB_PROPORTIONAL;
  for (int j = 0; j < NS_VIB_DIRS; j++) s->rms[j] = j < 3 ? V * sqrt(log(80.0) / b) : 0.0;
  return NS_OK;
}

/* ---- realisation ---- */

int ns_vibration_init(ns_vibration* v, const ns_vibration_spec* s, ns_error* err)
{
  const char* w = "vibration";
  if (!(isfinite(s->f_min_hz) && s->f_min_hz > 0))
    return ns_error_set(err, NS_EINVAL, w, NAN, "f_min: must be > 0 (got %g Hz)", s->f_min_hz);
  if (!(isfinite(s->f_max_hz) && s->f_max_hz > s->f_min_hz))
    return ns_error_set(err, NS_EINVAL, w, NAN,
                        "f_max: the band needs f_min < f_max (got f_min = %g Hz, f_max = %g Hz)", s->f_min_hz,
                        s->f_max_hz);
  if (s->n_freq < 1 || s->n_freq > NS_VIB_MAX)
    return ns_error_set(err, NS_EINVAL, w, NAN, "n_freq: must be in 1..%d (got %d)", NS_VIB_MAX, s->n_freq);
  if (!(s->jitter >= 0 && s->jitter < 1))
    return ns_error_set(err, NS_EINVAL, w, NAN, "jitter: must be in [0, 1) (got %g)", s->jitter);
  if (s->quantity < NS_VIB_DISPLACEMENT || s->quantity > NS_VIB_ACCELERATION || s->shape < NS_VIB_WHITE ||
      s->shape > NS_VIB_PROPORTIONAL)
    return ns_error_set(err, NS_EINVAL, w, NAN, "quantity/shape: unknown value");
  static const char* dir[NS_VIB_DIRS] = {"x", "y", "z", "rx", "ry", "rz"};
  for (int j = 0; j < NS_VIB_DIRS; j++)
    if (!(isfinite(s->rms[j]) && s->rms[j] >= 0))
      return ns_error_set(err, NS_EINVAL, w, NAN, "rms.%s: must be >= 0 (got %g)", dir[j], s->rms[j]);
  if (!(isfinite(s->ramp_s) && s->ramp_s >= 0))
    return ns_error_set(err, NS_EINVAL, w, NAN, "ramp: must be a finite time >= 0 s (got %g)", s->ramp_s);

  memset(v, 0, sizeof *v);
  v->spec = *s;
  ns_rng r;
  ns_rng_seed(&r, s->seed);
  int n = s->n_freq;
  double df = (s->f_max_hz - s->f_min_hz) / n;
  for (int j = 0; j < NS_VIB_DIRS; j++) {
    /* draws first, so a direction at rest does not shift the others */
    double shape_sum = 0.0;
    for (int k = 0; k < n; k++) {
      double u1 = ns_rng_uniform(&r), u2 = ns_rng_uniform(&r);
      double f = s->f_min_hz + (k + 0.5 + s->jitter * (u1 - 0.5)) * df;
      v->f_hz[j][k] = f;
      v->phi_rad[j][k] = 2.0 * PI * u2;
      shape_sum += (s->shape == NS_VIB_WHITE ? 1.0 : 1.0 / f) * df;
    }
    if (s->rms[j] == 0.0) continue;
    /* S(f) = S0·shape(f), Σ S(f_k) Δf = rms² */
    double S0 = s->rms[j] * s->rms[j] / shape_sum;
    for (int k = 0; k < n; k++) {
      double f = v->f_hz[j][k], S = S0 * (s->shape == NS_VIB_WHITE ? 1.0 : 1.0 / f);
      double a = sqrt(2.0 * S * df), w2 = 2.0 * PI * f;
      if (s->quantity == NS_VIB_VELOCITY) a /= w2;
      if (s->quantity == NS_VIB_ACCELERATION) a /= w2 * w2;
      v->A[j][k] = a;
    }
    v->n[j] = n;
  }
  return NS_OK;
}

void ns_vibration_eval(const void* ctx, double t, double u[6], double udot[6])
{
  const ns_vibration* v = ctx;
  /* the onset weight w(t) and its rate (smootherstep: C² at both ends) */
  double w = 1.0, wd = 0.0, T = v->spec.ramp_s;
  if (T > 0 && t < T) {
    double tau = t > 0 ? t / T : 0.0;
    w = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
    wd = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / T;
  }
  for (int j = 0; j < NS_VIB_DIRS; j++) {
    double x = 0.0, xd = 0.0;
    for (int k = 0; w > 0 && k < v->n[j]; k++) {
      double om = 2.0 * PI * v->f_hz[j][k], ph = om * t + v->phi_rad[j][k];
      x += v->A[j][k] * cos(ph);
      xd -= v->A[j][k] * om * sin(ph);
    }
    u[j] = w * x;
    udot[j] = w * xd + wd * x;
  }
}

double ns_vibration_rms(const ns_vibration* v, int j, ns_vib_quantity q)
{
  double s = 0.0;
  for (int k = 0; k < v->n[j]; k++) {
    double g = pow(2.0 * PI * v->f_hz[j][k], 2.0 * (double)q);
    s += 0.5 * v->A[j][k] * v->A[j][k] * g;
  }
  return sqrt(s);
}
