/* Height maps e(u, v) on a surface, with their gradient: the flatness error of a
 * guide surface (docs/MODEL.md §4.4) or the unflatness of a mirror (§3.1). */
#ifndef NS_MAP_H
#define NS_MAP_H

#include <stdint.h>

#include "ns_error.h"

typedef enum ns_map_kind {
  NS_MAP_NONE = 0,  /* e ≡ 0 */
  NS_MAP_WAVINESS,  /* Σ cosine components, given */
  NS_MAP_RANDOM,    /* Σ cosine components, drawn from a power-law PSD, PV-scaled */
  NS_MAP_GRID,      /* measured heights on a regular grid, bicubic Hermite (C¹) */
  NS_MAP_POLYNOMIAL /* quadratic: bow and twist */
} ns_map_kind;

#define NS_MAP_MAX_COMPONENTS 256 /* cosine components of waviness and random maps */
#define NS_MAP_GRID_MAX 1000000   /* grid nodes nu·nv */

/* One cosine component: A cos(k_u u + k_v v + φ), k = (2π/λ)(cos θ, sin θ). */
typedef struct ns_map_component {
  double amp_m, ku_radpm, kv_radpm, phase_rad;
} ns_map_component;

/* A map is plain data, owned by whoever embeds it (a surface, a mirror). The
 * only heap memory is a grid map's node data, allocated by ns_map_grid /
 * ns_map_grid_csv and released by ns_map_free: a bitwise copy of a grid map
 * shares it (move it, or use ns_map_copy). A zeroed struct is NS_MAP_NONE. */
typedef struct ns_map {
  ns_map_kind kind;
  /* waviness, random */
  int n;
  ns_map_component c[NS_MAP_MAX_COMPONENTS];
  /* polynomial: a0 + a_u du + a_v dv + a_uu du² + a_vv dv² + a_uv du dv, du = u − u_c */
  double poly[6]; /* a0, a_u, a_v, a_uu, a_vv, a_uv (m, m/m, m/m²) */
  double u_c_m, v_c_m;
  /* grid: nodes gu[nu], gv[nv]; node data z, z_u, z_v, z_uv, each nu·nv,
   * row-major [j·nu + i] at (gu[i], gv[j]); one block owned by the map */
  int nu, nv;
  double *gu, *gv, *z, *zu, *zv, *zuv;
  /* random: what was asked and realised */
  double pv_m, lambda_min_m, lambda_max_m, exponent, region_m[4]; /* u0, u1, v0, v1 */
  uint64_t seed;
  double emin_m, emax_m, argmin_m[2], argmax_m[2]; /* extrema over the region */
} ns_map;

/* Height e(u, v) in m at surface coordinates (u, v) in m; writes ∂e/∂u, ∂e/∂v
 * into grad (may be NULL). Allocation-free; safe from many threads on one map. */
double ns_map_eval(const ns_map* map, double u, double v, double grad[2]);

/* The second derivatives hess = (e_uu, e_uv, e_vv) (1/m) at (u, v): exact for
 * the cosine kinds (waviness, random), the polynomial and none. NS_EINVAL for
 * a grid map (its bicubic patches are only C¹ across cells), hess zeroed. */
int ns_map_hessian(const ns_map* map, double u, double v, double hess[3]);

/* Releases a grid map's node data and resets *map to NS_MAP_NONE. Safe on a
 * zeroed map and twice. */
void ns_map_free(ns_map* map);

/* Deep copy (dst must not hold a grid: free it first). NS_ENOMEM or NS_OK. */
int ns_map_copy(ns_map* dst, const ns_map* src, ns_error* err);

/* Every init below frees *map first (it must be zeroed or a valid map), then
 * checks its arguments; on failure *map is NS_MAP_NONE and err names the
 * parameter. */

/* Waviness: e = Σ_i amp[i] cos(2π (u cos θ_i + v sin θ_i)/λ_i + φ_i);
 * 0 < n ≤ NS_MAP_MAX_COMPONENTS, λ > 0, finite amplitudes. */
int ns_map_waviness(ns_map* map, int n, const double amp_m[], const double wavelength_m[], const double angle_rad[],
                    const double phase_rad[], ns_error* err);

/* Random: NS_MAP_MAX_COMPONENTS components (32 radial frequencies × 8
 * directions) of an isotropic field whose radial PSD (variance per unit
 * |spatial frequency|) is ∝ f^(−exponent) on [1/L, 1/λ_min], L = the larger
 * side of the region [u0,u1]×[v0,v1]. Draws (generator of ns_vibration.h,
 * seeded with seed), for ring i = 0..31 and direction j = 0..7: radial jitter,
 * direction jitter, phase. Ring i covers [f_i, f_i+1] (log-spaced), its
 * frequency is f_i (f_i+1/f_i)^u; direction θ = π (j + u)/8; phase 2π u;
 * amplitude sqrt(2·var_i/8), var_i the PSD integral over the ring. The sum is
 * then scaled so max − min over the region equals pv_m to 1e-9 relative
 * (extrema from a fine grid, refined by projected Newton). pv > 0,
 * 0 < λ_min < L, u0 < u1, v0 < v1. */
int ns_map_random(ns_map* map, double pv_m, double lambda_min_m, double exponent, double u0, double u1, double v0,
                  double v1, uint64_t seed, ns_error* err);

/* The same with the band [1/λ_max, 1/λ_min] instead of [1/L, 1/λ_min]
 * (λ_min < λ_max; λ_max ≤ 0 means L): a waviness band such as 20–60 mm. */
int ns_map_random_band(ns_map* map, double pv_m, double lambda_min_m, double lambda_max_m, double exponent, double u0,
                       double u1, double v0, double v1, uint64_t seed, ns_error* err);

/* Grid: heights z[j·nu + i] (m) at (u[i], v[j]), strictly increasing node
 * coordinates, nu, nv ≥ 2. Bicubic Hermite with node slopes from the
 * three-point (non-uniform) finite-difference formula, one-sided at the
 * edges; outside the grid the same tensor form continues linearly with the
 * edge value and slope (C¹ everywhere). The arrays are copied. */
int ns_map_grid(ns_map* map, int nu, int nv, const double u_m[], const double v_m[], const double z_m[], ns_error* err);

/* Grid from CSV text: the first non-comment row is a corner cell (ignored)
 * then the u coordinates; every further row is v then one height per u.
 * '#' starts a comment line; blank lines are skipped; cells separated by
 * commas. Coordinates are multiplied by coord_scale and heights by
 * height_scale to give m. Errors name source:line:col ("missing cell",
 * "not a number: 'abc'"). */
int ns_map_grid_csv(ns_map* map, const char* text, const char* source, double coord_scale, double height_scale,
                    ns_error* err);

/* Polynomial: coef = a0, a_u, a_v, a_uu, a_vv, a_uv about (u_c, v_c):
 * bow is a_uu, a_vv, twist a_uv. */
int ns_map_polynomial(ns_map* map, const double coef[6], double u_c_m, double v_c_m, ns_error* err);

/* Extrema of e over [u0,u1]×[v0,v1]: a grid of about ngrid² points, then a
 * box-constrained Newton refinement of the best candidates (for cosine-sum
 * maps; other kinds keep the grid value refined by bisection of the
 * gradient). Any out pointer may be NULL. NS_ENOMEM or NS_OK. */
int ns_map_extrema(const ns_map* map, double u0, double u1, double v0, double v1, int ngrid, double* emin,
                   double argmin[2], double* emax, double argmax[2], ns_error* err);

/* The i-th realised cosine component of a waviness or random map as amplitude
 * (m), wavelength (m), direction angle (rad, in (−π, π]) and phase (rad).
 * Returns NS_OK, or NS_EINVAL when i is out of 0..map->n−1. */
int ns_map_component_info(const ns_map* map, int i, double* amp_m, double* wavelength_m, double* angle_rad,
                          double* phase_rad);

#endif
