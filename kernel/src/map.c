/* Height maps: initialisation and validation of every kind, evaluation with
 * the gradient, extrema over a region, and a CSV reader for measured grids. */
#include "ns_map.h"

#include <ctype.h>
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ns_vibration.h" /* ns_rng */

#define PI 3.14159265358979323846
#define RANDOM_RINGS 32
#define RANDOM_DIRS 8

/* ---- evaluation ---- */

static double eval_cosines(const ns_map* m, double u, double v, double grad[2])
{
  double e = 0.0, gu = 0.0, gv = 0.0;
  for (int i = 0; i < m->n; i++) {
    const ns_map_component* c = &m->c[i];
    double ph = c->ku_radpm * u + c->kv_radpm * v + c->phase_rad, s = sin(ph);
    e += c->amp_m * cos(ph);
    gu -= c->amp_m * c->ku_radpm * s;
    gv -= c->amp_m * c->kv_radpm * s;
  }
  if (grad) grad[0] = gu, grad[1] = gv;
  return e;
}

/* cubic Hermite weights on (f_i, f'_i, f_i+1, f'_i+1) at x, linear beyond the
 * end nodes; returns the cell index i */
static int hermite_weights(const double* g, int n, double x, double w[4], double dw[4])
{
  if (x <= g[0]) {
    double t = x - g[0];
    w[0] = 1, w[1] = t, w[2] = 0, w[3] = 0;
    dw[0] = 0, dw[1] = 1, dw[2] = 0, dw[3] = 0;
    return 0;
  }
  if (x >= g[n - 1]) {
    double t = x - g[n - 1];
    w[0] = 0, w[1] = 0, w[2] = 1, w[3] = t;
    dw[0] = 0, dw[1] = 0, dw[2] = 0, dw[3] = 1;
    return n - 2;
  }
  int lo = 0, hi = n - 1; /* g[lo] <= x < g[hi] */
  while (hi - lo > 1) {
    int mid = (lo + hi) / 2;
    if (g[mid] <= x) lo = mid;
    else hi = mid;
  }
  double D = g[lo + 1] - g[lo], t = (x - g[lo]) / D, t2 = t * t, t3 = t2 * t;
  w[0] = 2 * t3 - 3 * t2 + 1;
  w[1] = D * (t3 - 2 * t2 + t);
  w[2] = -2 * t3 + 3 * t2;
  w[3] = D * (t3 - t2);
  dw[0] = (6 * t2 - 6 * t) / D;
  dw[1] = 3 * t2 - 4 * t + 1;
  dw[2] = (-6 * t2 + 6 * t) / D;
  dw[3] = 3 * t2 - 2 * t;
  return lo;
}

static double eval_grid(const ns_map* m, double u, double v, double grad[2])
{
  double wu[4], dwu[4], wv[4], dwv[4];
  int i = hermite_weights(m->gu, m->nu, u, wu, dwu);
  int j = hermite_weights(m->gv, m->nv, v, wv, dwv);
  double e = 0.0, eu = 0.0, ev = 0.0;
  for (int b = 0; b < 4; b++) {
    int jj = j + b / 2, vder = b % 2;
    for (int a = 0; a < 4; a++) {
      int ii = i + a / 2, uder = a % 2;
      size_t k = (size_t)jj * (size_t)m->nu + (size_t)ii;
      const double* D = uder ? (vder ? m->zuv : m->zu) : (vder ? m->zv : m->z);
      double d = D[k];
      e += wu[a] * wv[b] * d;
      eu += dwu[a] * wv[b] * d;
      ev += wu[a] * dwv[b] * d;
    }
  }
  if (grad) grad[0] = eu, grad[1] = ev;
  return e;
}

static double eval_poly(const ns_map* m, double u, double v, double grad[2])
{
  const double* a = m->poly;
  double du = u - m->u_c_m, dv = v - m->v_c_m;
  if (grad) {
    grad[0] = a[1] + 2 * a[3] * du + a[5] * dv;
    grad[1] = a[2] + 2 * a[4] * dv + a[5] * du;
  }
  return a[0] + a[1] * du + a[2] * dv + a[3] * du * du + a[4] * dv * dv + a[5] * du * dv;
}

double ns_map_eval(const ns_map* map, double u, double v, double grad[2])
{
  switch (map ? map->kind : NS_MAP_NONE) {
  case NS_MAP_WAVINESS:
  case NS_MAP_RANDOM:
    return eval_cosines(map, u, v, grad);
  case NS_MAP_GRID:
    return eval_grid(map, u, v, grad);
  case NS_MAP_POLYNOMIAL:
    return eval_poly(map, u, v, grad);
  case NS_MAP_NONE:
  default:
    if (grad) grad[0] = grad[1] = 0.0;
    return 0.0;
  }
}

int ns_map_hessian(const ns_map* map, double u, double v, double hess[3])
{
  hess[0] = hess[1] = hess[2] = 0.0;
  switch (map ? map->kind : NS_MAP_NONE) {
  case NS_MAP_WAVINESS:
  case NS_MAP_RANDOM:
    for (int i = 0; i < map->n; i++) {
      const ns_map_component* c = &map->c[i];
      double ac = c->amp_m * cos(c->ku_radpm * u + c->kv_radpm * v + c->phase_rad);
      hess[0] -= ac * c->ku_radpm * c->ku_radpm;
      hess[1] -= ac * c->ku_radpm * c->kv_radpm;
      hess[2] -= ac * c->kv_radpm * c->kv_radpm;
    }
    return NS_OK;
  case NS_MAP_POLYNOMIAL:
    hess[0] = 2 * map->poly[3], hess[1] = map->poly[5], hess[2] = 2 * map->poly[4];
    return NS_OK;
  case NS_MAP_GRID:
    return NS_EINVAL;
  case NS_MAP_NONE:
  default:
    return NS_OK;
  }
}

/* ---- ownership ---- */

void ns_map_free(ns_map* map)
{
  if (!map) return;
  if (map->kind == NS_MAP_GRID) free(map->gu); /* one block holds every grid array */
  memset(map, 0, sizeof *map);
}

/* one block: gu[nu], gv[nv], z, zu, zv, zuv[nu·nv] */
static int grid_alloc(ns_map* m, int nu, int nv)
{
  size_t nn = (size_t)nu * (size_t)nv;
  double* blk = malloc(((size_t)nu + (size_t)nv + 4 * nn) * sizeof(double));
  if (!blk) return NS_ENOMEM;
  m->kind = NS_MAP_GRID;
  m->nu = nu, m->nv = nv;
  m->gu = blk;
  m->gv = blk + nu;
  m->z = m->gv + nv;
  m->zu = m->z + nn;
  m->zv = m->zu + nn;
  m->zuv = m->zv + nn;
  return NS_OK;
}

int ns_map_copy(ns_map* dst, const ns_map* src, ns_error* err)
{
  *dst = *src;
  if (src->kind != NS_MAP_GRID) return NS_OK;
  if (grid_alloc(dst, src->nu, src->nv)) {
    memset(dst, 0, sizeof *dst);
    return ns_error_set(err, NS_ENOMEM, "map", NAN, "out of memory copying a grid map");
  }
  size_t nn = (size_t)src->nu * (size_t)src->nv;
  memcpy(dst->gu, src->gu, ((size_t)src->nu + (size_t)src->nv + 4 * nn) * sizeof(double));
  return NS_OK;
}

/* ---- waviness ---- */

int ns_map_waviness(ns_map* map, int n, const double amp_m[], const double wavelength_m[], const double angle_rad[],
                    const double phase_rad[], ns_error* err)
{
  ns_map_free(map);
  if (n < 1 || n > NS_MAP_MAX_COMPONENTS)
    return ns_error_set(err, NS_EINVAL, "map", NAN, "waviness: number of components must be 1..%d (got %d)",
                        NS_MAP_MAX_COMPONENTS, n);
  for (int i = 0; i < n; i++) {
    if (!isfinite(amp_m[i]))
      return ns_error_set(err, NS_EINVAL, "map", NAN, "waviness component %d: amplitude must be finite", i + 1);
    if (!(isfinite(wavelength_m[i]) && wavelength_m[i] > 0))
      return ns_error_set(err, NS_EINVAL, "map", NAN, "waviness component %d: wavelength must be > 0 (got %g m)", i + 1,
                          wavelength_m[i]);
    double th = angle_rad ? angle_rad[i] : 0.0, ph = phase_rad ? phase_rad[i] : 0.0;
    if (!isfinite(th) || !isfinite(ph))
      return ns_error_set(err, NS_EINVAL, "map", NAN, "waviness component %d: angle and phase must be finite", i + 1);
    double k = 2.0 * PI / wavelength_m[i];
    map->c[i] = (ns_map_component){amp_m[i], k * cos(th), k * sin(th), ph};
  }
  map->kind = NS_MAP_WAVINESS;
  map->n = n;
  return NS_OK;
}

int ns_map_component_info(const ns_map* map, int i, double* amp_m, double* wavelength_m, double* angle_rad,
                          double* phase_rad)
{
  if (!map || (map->kind != NS_MAP_WAVINESS && map->kind != NS_MAP_RANDOM) || i < 0 || i >= map->n) return NS_EINVAL;
  const ns_map_component* c = &map->c[i];
  double k = hypot(c->ku_radpm, c->kv_radpm);
  if (amp_m) *amp_m = c->amp_m;
  if (wavelength_m) *wavelength_m = 2.0 * PI / k;
  if (angle_rad) *angle_rad = atan2(c->kv_radpm, c->ku_radpm);
  if (phase_rad) *phase_rad = c->phase_rad;
  return NS_OK;
}

/* ---- extrema ---- */

/* maximises s·e on the box from x by projected Newton (Hessian by central
 * differences of the exact gradient); returns the value s·e at the end */
static double refine(const ns_map* m, double s, const double lo[2], const double hi[2], double x[2])
{
  double L = fmax(hi[0] - lo[0], hi[1] - lo[1]), hstep = 1e-7 * L;
  double g[2], f = s * ns_map_eval(m, x[0], x[1], g);
  for (int it = 0; it < 100; it++) {
    g[0] *= s, g[1] *= s;
    double H[2][2];
    for (int a = 0; a < 2; a++) {
      double xp[2] = {x[0], x[1]}, xm[2] = {x[0], x[1]}, gp[2], gm[2];
      xp[a] += hstep, xm[a] -= hstep;
      ns_map_eval(m, xp[0], xp[1], gp);
      ns_map_eval(m, xm[0], xm[1], gm);
      for (int b = 0; b < 2; b++) H[b][a] = s * (gp[b] - gm[b]) / (2 * hstep);
    }
    H[0][1] = H[1][0] = 0.5 * (H[0][1] + H[1][0]);
    int fr[2];
    for (int a = 0; a < 2; a++) fr[a] = !((x[a] <= lo[a] && g[a] <= 0) || (x[a] >= hi[a] && g[a] >= 0));
    double d[2] = {0, 0};
    if (fr[0] && fr[1]) {
      double det = H[0][0] * H[1][1] - H[0][1] * H[1][0];
      if (H[0][0] < 0 && det > 0) {
        d[0] = -(H[1][1] * g[0] - H[0][1] * g[1]) / det;
        d[1] = -(-H[1][0] * g[0] + H[0][0] * g[1]) / det;
      } else {
        double gn = hypot(g[0], g[1]);
        if (gn > 0) d[0] = 1e-3 * L * g[0] / gn, d[1] = 1e-3 * L * g[1] / gn;
      }
    } else {
      for (int a = 0; a < 2; a++)
        if (fr[a]) d[a] = H[a][a] < 0 ? -g[a] / H[a][a] : (g[a] > 0 ? 1e-3 * L : -1e-3 * L);
    }
    if (d[0] == 0 && d[1] == 0) break;
    /* backtracking, projected on the box */
    double t = 1.0, xn[2] = {x[0], x[1]}, gn2[2], fn = f;
    int ok = 0;
    for (int ls = 0; ls < 60; ls++, t *= 0.5) {
      for (int a = 0; a < 2; a++) xn[a] = fmin(hi[a], fmax(lo[a], x[a] + t * d[a]));
      fn = s * ns_map_eval(m, xn[0], xn[1], gn2);
      if (fn >= f) {
        ok = 1;
        break;
      }
    }
    if (!ok) break;
    double step = hypot(xn[0] - x[0], xn[1] - x[1]);
    x[0] = xn[0], x[1] = xn[1], f = fn, g[0] = gn2[0], g[1] = gn2[1];
    if (step <= 1e-14 * L) break;
  }
  return f;
}

#define NCAND 16

int ns_map_extrema(const ns_map* map, double u0, double u1, double v0, double v1, int ngrid, double* emin,
                   double argmin[2], double* emax, double argmax[2], ns_error* err)
{
  if (ngrid < 2) ngrid = 2;
  int nu = ngrid, nv = ngrid;
  size_t nn = (size_t)nu * (size_t)nv;
  double* e = malloc(nn * sizeof(double));
  if (!e) return ns_error_set(err, NS_ENOMEM, "map", NAN, "out of memory finding map extrema");
  double du = (u1 - u0) / (nu - 1), dv = (v1 - v0) / (nv - 1);

  /* grid values; for cosine sums, separably: cos(a + b) from e^{ia}·e^{ib} */
  int cos_kind = map->kind == NS_MAP_WAVINESS || map->kind == NS_MAP_RANDOM;
  double* tab = cos_kind ? malloc((size_t)map->n * (size_t)(nu + nv) * 2 * sizeof(double)) : NULL;
  if (cos_kind && tab) {
    double *cu = tab, *cv = tab + (size_t)map->n * (size_t)nu * 2;
    for (int c = 0; c < map->n; c++) {
      for (int i = 0; i < nu; i++) {
        double ph = map->c[c].ku_radpm * (u0 + i * du);
        cu[2 * ((size_t)c * nu + i)] = cos(ph), cu[2 * ((size_t)c * nu + i) + 1] = sin(ph);
      }
      for (int j = 0; j < nv; j++) {
        double ph = map->c[c].kv_radpm * (v0 + j * dv) + map->c[c].phase_rad;
        cv[2 * ((size_t)c * nv + j)] = map->c[c].amp_m * cos(ph);
        cv[2 * ((size_t)c * nv + j) + 1] = map->c[c].amp_m * sin(ph);
      }
    }
    memset(e, 0, nn * sizeof(double));
    for (int c = 0; c < map->n; c++)
      for (int j = 0; j < nv; j++) {
        double br = cv[2 * ((size_t)c * nv + j)], bi = cv[2 * ((size_t)c * nv + j) + 1];
        const double* a = cu + 2 * (size_t)c * nu;
        double* row = e + (size_t)j * nu;
        for (int i = 0; i < nu; i++) row[i] += a[2 * i] * br - a[2 * i + 1] * bi;
      }
  } else {
    for (int j = 0; j < nv; j++)
      for (int i = 0; i < nu; i++) e[(size_t)j * nu + i] = ns_map_eval(map, u0 + i * du, v0 + j * dv, NULL);
  }
  free(tab);

  /* for each sign: the best NCAND local extrema of the grid, refined */
  double lo[2] = {u0, v0}, hi[2] = {u1, v1};
  for (int pass = 0; pass < 2; pass++) {
    double s = pass ? 1.0 : -1.0, cval[NCAND];
    int cidx[NCAND], nc = 0;
    for (int j = 0; j < nv; j++)
      for (int i = 0; i < nu; i++) {
        double val = s * e[(size_t)j * nu + i];
        int peak = 1;
        for (int b = -1; b <= 1 && peak; b++)
          for (int a = -1; a <= 1; a++) {
            int ii = i + a, jj = j + b;
            if ((a || b) && ii >= 0 && ii < nu && jj >= 0 && jj < nv && s * e[(size_t)jj * nu + ii] > val) {
              peak = 0;
              break;
            }
          }
        if (!peak) continue;
        /* insert into the sorted candidate list */
        int pos = nc < NCAND ? nc++ : NCAND;
        if (pos == NCAND) {
          if (val <= cval[NCAND - 1]) continue;
          pos = NCAND - 1;
        }
        while (pos > 0 && cval[pos - 1] < val) {
          cval[pos] = cval[pos - 1], cidx[pos] = cidx[pos - 1];
          pos--;
        }
        cval[pos] = val, cidx[pos] = j * nu + i;
      }
    double best = -INFINITY, bx[2] = {u0, v0};
    for (int c = 0; c < nc; c++) {
      double x[2] = {u0 + (cidx[c] % nu) * du, v0 + (cidx[c] / nu) * dv};
      double f = refine(map, s, lo, hi, x);
      if (f > best) best = f, bx[0] = x[0], bx[1] = x[1];
    }
    if (pass) {
      if (emax) *emax = best;
      if (argmax) argmax[0] = bx[0], argmax[1] = bx[1];
    } else {
      if (emin) *emin = -best;
      if (argmin) argmin[0] = bx[0], argmin[1] = bx[1];
    }
  }
  free(e);
  return NS_OK;
}

/* ---- random ---- */

/* ∫ f^(−β) df on [a, b] */
static double power_integral(double a, double b, double beta)
{
  if (fabs(beta - 1.0) < 1e-12) return log(b / a);
  return (pow(b, 1.0 - beta) - pow(a, 1.0 - beta)) / (1.0 - beta);
}

int ns_map_random(ns_map* map, double pv_m, double lambda_min_m, double exponent, double u0, double u1, double v0,
                  double v1, uint64_t seed, ns_error* err)
{
  return ns_map_random_band(map, pv_m, lambda_min_m, 0.0, exponent, u0, u1, v0, v1, seed, err);
}

int ns_map_random_band(ns_map* map, double pv_m, double lambda_min_m, double lambda_max_m, double exponent, double u0,
                       double u1, double v0, double v1, uint64_t seed, ns_error* err)
{
  ns_map_free(map);
  const char* w = "map";
  if (!(isfinite(pv_m) && pv_m > 0))
    return ns_error_set(err, NS_EINVAL, w, NAN, "random: pv (flatness tolerance) must be > 0 (got %g m)", pv_m);
  if (!(isfinite(u0) && isfinite(u1) && u1 > u0))
    return ns_error_set(err, NS_EINVAL, w, NAN, "random: region needs u0 < u1 (got %g, %g m)", u0, u1);
  if (!(isfinite(v0) && isfinite(v1) && v1 > v0))
    return ns_error_set(err, NS_EINVAL, w, NAN, "random: region needs v0 < v1 (got %g, %g m)", v0, v1);
  double L = fmax(u1 - u0, v1 - v0);
  if (!(isfinite(lambda_min_m) && lambda_min_m > 0 && (lambda_max_m > 0 || lambda_min_m < L)))
    return ns_error_set(err, NS_EINVAL, w, NAN,
                        "random: lambda_min must be > 0 and below the surface size %g m (got %g m)", L, lambda_min_m);
  if (!isfinite(lambda_max_m)) return ns_error_set(err, NS_EINVAL, w, NAN, "random: lambda_max must be finite");
  if (lambda_max_m > 0) {
    if (!(lambda_max_m > lambda_min_m))
      return ns_error_set(err, NS_EINVAL, w, NAN, "random: lambda_max must exceed lambda_min %g m (got %g m)",
                          lambda_min_m, lambda_max_m);
    L = lambda_max_m;
  }
  if (!isfinite(exponent)) return ns_error_set(err, NS_EINVAL, w, NAN, "random: exponent must be finite");

  /* draw the components */
  ns_rng r;
  ns_rng_seed(&r, seed);
  double flo = 1.0 / L, fhi = 1.0 / lambda_min_m, q = pow(fhi / flo, 1.0 / RANDOM_RINGS);
  int n = 0;
  for (int i = 0; i < RANDOM_RINGS; i++) {
    double fa = flo * pow(q, i), fb = fa * q;
    double var = power_integral(fa, fb, exponent), amp = sqrt(2.0 * var / RANDOM_DIRS);
    for (int j = 0; j < RANDOM_DIRS; j++) {
      double uf = ns_rng_uniform(&r), ut = ns_rng_uniform(&r), up = ns_rng_uniform(&r);
      double f = fa * pow(q, uf), th = PI * (j + ut) / RANDOM_DIRS, k = 2.0 * PI * f;
      map->c[n++] = (ns_map_component){amp, k * cos(th), k * sin(th), 2.0 * PI * up};
    }
  }
  map->kind = NS_MAP_RANDOM;
  map->n = n;

  /* scale so max − min over the region is pv */
  double size = fmax(u1 - u0, v1 - v0);
  int ng = (int)ceil(8.0 * size / lambda_min_m) + 1;
  ng = ng < 65 ? 65 : (ng > 401 ? 401 : ng);
  double emin, emax;
  int rc = ns_map_extrema(map, u0, u1, v0, v1, ng, &emin, map->argmin_m, &emax, map->argmax_m, err);
  if (rc || !(emax > emin)) {
    ns_map_free(map);
    return rc ? rc : ns_error_set(err, NS_EINVAL, w, NAN, "random: degenerate field");
  }
  double scale = pv_m / (emax - emin);
  for (int i = 0; i < n; i++) map->c[i].amp_m *= scale;
  map->emin_m = ns_map_eval(map, map->argmin_m[0], map->argmin_m[1], NULL);
  map->emax_m = ns_map_eval(map, map->argmax_m[0], map->argmax_m[1], NULL);
  map->pv_m = pv_m;
  map->lambda_min_m = lambda_min_m;
  map->lambda_max_m = L;
  map->exponent = exponent;
  map->region_m[0] = u0, map->region_m[1] = u1, map->region_m[2] = v0, map->region_m[3] = v1;
  map->seed = seed;
  return NS_OK;
}

/* ---- grid ---- */

/* node derivatives of f (n values at x, stride fs) into d (stride ds):
 * three-point non-uniform formula, one-sided at the ends */
static void deriv1(const double* x, int n, const double* f, size_t fs, double* d, size_t ds)
{
  if (n == 2) {
    d[0] = d[ds] = (f[fs] - f[0]) / (x[1] - x[0]);
    return;
  }
  for (int i = 0; i < n; i++) {
    int c = i == 0 ? 1 : (i == n - 1 ? n - 2 : i); /* centre of the stencil */
    double h1 = x[c] - x[c - 1], h2 = x[c + 1] - x[c];
    double fm = f[(size_t)(c - 1) * fs], f0 = f[(size_t)c * fs], fp = f[(size_t)(c + 1) * fs];
    double r;
    if (i == c) r = -h2 / (h1 * (h1 + h2)) * fm + (h2 - h1) / (h1 * h2) * f0 + h1 / (h2 * (h1 + h2)) * fp;
    else if (i == 0)
      r = -(2 * h1 + h2) / (h1 * (h1 + h2)) * fm + (h1 + h2) / (h1 * h2) * f0 - h1 / (h2 * (h1 + h2)) * fp;
    else r = h2 / (h1 * (h1 + h2)) * fm - (h1 + h2) / (h1 * h2) * f0 + (2 * h2 + h1) / (h2 * (h1 + h2)) * fp;
    d[(size_t)i * ds] = r;
  }
}

int ns_map_grid(ns_map* map, int nu, int nv, const double u_m[], const double v_m[], const double z_m[], ns_error* err)
{
  ns_map_free(map);
  const char* w = "map";
  if (nu < 2 || nv < 2 || (double)nu * nv > NS_MAP_GRID_MAX)
    return ns_error_set(err, NS_EINVAL, w, NAN, "grid: needs at least 2×2 and at most %d nodes (got %d×%d)",
                        NS_MAP_GRID_MAX, nu, nv);
  for (int i = 0; i < nu; i++)
    if (!isfinite(u_m[i]) || (i && !(u_m[i] > u_m[i - 1])))
      return ns_error_set(err, NS_EINVAL, w, NAN, "grid: u coordinates must increase strictly (node %d: %g m)", i + 1,
                          u_m[i]);
  for (int j = 0; j < nv; j++)
    if (!isfinite(v_m[j]) || (j && !(v_m[j] > v_m[j - 1])))
      return ns_error_set(err, NS_EINVAL, w, NAN, "grid: v coordinates must increase strictly (node %d: %g m)", j + 1,
                          v_m[j]);
  size_t nn = (size_t)nu * (size_t)nv;
  for (size_t k = 0; k < nn; k++)
    if (!isfinite(z_m[k]))
      return ns_error_set(err, NS_EINVAL, w, NAN, "grid: height at u node %d, v node %d is not finite",
                          (int)(k % (size_t)nu) + 1, (int)(k / (size_t)nu) + 1);
  if (grid_alloc(map, nu, nv))
    return ns_error_set(err, NS_ENOMEM, w, NAN, "out of memory for a %d×%d grid map", nu, nv);
  memcpy(map->gu, u_m, (size_t)nu * sizeof(double));
  memcpy(map->gv, v_m, (size_t)nv * sizeof(double));
  memcpy(map->z, z_m, nn * sizeof(double));
  for (int j = 0; j < nv; j++) deriv1(map->gu, nu, map->z + (size_t)j * nu, 1, map->zu + (size_t)j * nu, 1);
  for (int i = 0; i < nu; i++) {
    deriv1(map->gv, nv, map->z + i, (size_t)nu, map->zv + i, (size_t)nu);
    deriv1(map->gv, nv, map->zu + i, (size_t)nu, map->zuv + i, (size_t)nu);
  }
  return NS_OK;
}

/* a number cell [s, e): locale-independent strtod; 0 on success */
static int parse_cell(const char* s, const char* e, double* out)
{
  while (s < e && isspace((unsigned char)*s)) s++;
  while (e > s && isspace((unsigned char)e[-1])) e--;
  if (s == e || e - s > 63) return -1;
  char buf[64];
  const char* dp = localeconv()->decimal_point;
  size_t k = 0;
  for (const char* p = s; p < e; p++) {
    char ch = *p;
    if (!(isdigit((unsigned char)ch) || ch == '.' || ch == '+' || ch == '-' || ch == 'e' || ch == 'E')) return -1;
    buf[k++] = (ch == '.' && dp && dp[0]) ? dp[0] : ch;
  }
  buf[k] = 0;
  char* end;
  *out = strtod(buf, &end);
  return (*end != 0 || !isfinite(*out)) ? -1 : 0;
}

int ns_map_grid_csv(ns_map* map, const char* text, const char* source, double coord_scale, double height_scale,
                    ns_error* err)
{
  ns_map_free(map);
  const char* src = source ? source : "(grid)";
  if (!text) return ns_error_set(err, NS_EINVAL, src, NAN, "%s: no text", src);
  if (!(coord_scale > 0) || !isfinite(height_scale))
    return ns_error_set(err, NS_EINVAL, src, NAN, "%s: bad unit scale", src);

  /* pass 1: count data rows and header cells */
  int nu = -1, nv = 0, rc = NS_OK;
  double *u = NULL, *v = NULL, *z = NULL;
  for (int pass = 0; pass < 2 && !rc; pass++) {
    int line = 0, row = 0;
    for (const char* p = text; *p && !rc;) {
      const char* eol = strchr(p, '\n');
      if (!eol) eol = p + strlen(p);
      const char* end = eol;
      if (end > p && end[-1] == '\r') end--;
      line++;
      const char* q = p;
      while (q < end && isspace((unsigned char)*q)) q++;
      if (q == end || *q == '#') {
        p = *eol ? eol + 1 : eol;
        continue;
      }
      /* split into cells */
      int col = 0;
      for (const char* c = p; !rc; col++) {
        const char* ce = memchr(c, ',', (size_t)(end - c));
        if (!ce) ce = end;
        if (pass == 1) {
          double val = 0;
          int want = row == 0 ? col > 0 : 1;
          if (want && parse_cell(c, ce, &val)) {
            int blank = 1;
            for (const char* t = c; t < ce; t++) blank &= isspace((unsigned char)*t) != 0;
            rc = ns_error_set(err, NS_EINVAL, src, NAN,
                              blank ? "%s:%d:%d: missing cell" : "%s:%d:%d: not a number: '%.*s'", src, line,
                              (int)(c - p) + 1, (int)(ce - c), c);
            break;
          }
          if (row == 0 && col > 0) u[col - 1] = val * coord_scale;
          if (row > 0 && col == 0) v[row - 1] = val * coord_scale;
          if (row > 0 && col > 0 && col <= nu) z[(size_t)(row - 1) * nu + (col - 1)] = val * height_scale;
        }
        if (ce == end) {
          col++;
          break;
        }
        c = ce + 1;
      }
      if (rc) break;
      if (pass == 0 && row == 0) nu = col - 1;
      if (pass == 1 && row > 0 && col != nu + 1)
        rc = ns_error_set(err, NS_EINVAL, src, NAN,
                          col < nu + 1 ? "%s:%d:%d: missing cell (row has %d heights, the header %d u values)"
                                       : "%s:%d:%d: extra cell (row has %d heights, the header %d u values)",
                          src, line, (int)(end - p) + 1, col - 1, nu);
      row++;
      p = *eol ? eol + 1 : eol;
    }
    if (rc) break;
    if (pass == 0) {
      nv = row - 1;
      if (nu < 2 || nv < 2) {
        rc = ns_error_set(err, NS_EINVAL, src, NAN,
                          "%s: a grid needs a header row of at least 2 u values and at least 2 data rows (got %d×%d)",
                          src, nu < 0 ? 0 : nu, nv < 0 ? 0 : nv);
        break;
      }
      if ((double)nu * nv > NS_MAP_GRID_MAX) {
        rc = ns_error_set(err, NS_EINVAL, src, NAN, "%s: grid too large (%d×%d > %d nodes)", src, nu, nv,
                          NS_MAP_GRID_MAX);
        break;
      }
      u = malloc((size_t)nu * sizeof(double));
      v = malloc((size_t)nv * sizeof(double));
      z = malloc((size_t)nu * (size_t)nv * sizeof(double));
      if (!u || !v || !z) rc = ns_error_set(err, NS_ENOMEM, src, NAN, "%s: out of memory", src);
    }
  }
  if (!rc) {
    rc = ns_map_grid(map, nu, nv, u, v, z, err);
    if (rc) {
      char msg[sizeof err->msg];
      snprintf(msg, sizeof msg, "%s", err ? err->msg : "");
      ns_error_set(err, rc, src, NAN, "%s: %s", src, msg);
    }
  }
  free(u);
  free(v);
  free(z);
  return rc;
}

/* ---- polynomial ---- */

int ns_map_polynomial(ns_map* map, const double coef[6], double u_c_m, double v_c_m, ns_error* err)
{
  ns_map_free(map);
  for (int i = 0; i < 6; i++)
    if (!isfinite(coef[i]))
      return ns_error_set(err, NS_EINVAL, "map", NAN, "polynomial: coefficient %d is not finite", i + 1);
  if (!isfinite(u_c_m) || !isfinite(v_c_m))
    return ns_error_set(err, NS_EINVAL, "map", NAN, "polynomial: centre must be finite");
  map->kind = NS_MAP_POLYNOMIAL;
  memcpy(map->poly, coef, sizeof map->poly);
  map->u_c_m = u_c_m;
  map->v_c_m = v_c_m;
  return NS_OK;
}
