/* Aerostatic bearing pad: a nonlinear air-film spring with preload and
 * squeeze damping between a point on one body and a guide surface on another. */
#include <stdlib.h>
#include <string.h>

#include "ns_elements.h"

double ns_richards(double a, double b, double c, double d, double h, double* dfdh, double grad[4])
{
  if (grad) {
    /* the least-squares path: a·D^(−1/d) by pow, b − c h capped at 700 so that
     * E and every derivative stay finite for any trial coefficients */
    double E = exp(fmin(b - c * h, 700.0)), D = 1.0 + E, Dp = pow(D, -1.0 / d), f = a * Dp;
    double db = -a / d * Dp / D * E;
    grad[0] = Dp;
    grad[1] = db;
    grad[2] = -h * db;
    grad[3] = a * Dp * log(D) / (d * d);
    if (dfdh) *dfdh = -c * db;
    return f;
  }
  /* the simulation's path: a (1 + E)^(−1/d) as a·exp(−log(1 + E)/d), a third
   * of pow's cost; E ≥ 1e-3 over any credible gap range, so log(1 + E) keeps
   * 13 digits */
  double E = exp(b - c * h);
  double f = a * exp(-log(1.0 + E) / d);
  if (dfdh) *dfdh = f * (c / d) * E / (1.0 + E);
  return f;
}

double ns_load_eval(const ns_load_model* L, double h, double* k)
{
  switch (L->kind) {
  case NS_LOAD_RICHARDS: {
    double slope, f = ns_richards(L->a_N, L->b, L->c / L->h_unit_m, L->d, h, k ? &slope : NULL, NULL);
    if (k) *k = -slope;
    return f;
  }
  case NS_LOAD_LINEAR:
    if (k) *k = L->k0_Npm;
    return L->f0_N + L->k0_Npm * (L->hr_m - h);
  case NS_LOAD_TABLE: {
    const int n = L->n;
    if (h <= L->h_m[0] || h >= L->h_m[n - 1]) {
      int i = h <= L->h_m[0] ? 0 : n - 1;
      if (k) *k = -L->dF[i];
      return L->F_N[i] + L->dF[i] * (h - L->h_m[i]);
    }
    int lo = 0, hi = n - 1;
    while (hi - lo > 1) {
      int mid = (lo + hi) / 2;
      if (L->h_m[mid] <= h) lo = mid;
      else hi = mid;
    }
    /* cubic Hermite on [h_lo, h_hi] */
    double dh = L->h_m[hi] - L->h_m[lo], s = (h - L->h_m[lo]) / dh;
    double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
    double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
    double d00 = 6 * s * s - 6 * s, d10 = 3 * s * s - 4 * s + 1, d01 = -d00, d11 = 3 * s * s - 2 * s;
    double f = h00 * L->F_N[lo] + h10 * dh * L->dF[lo] + h01 * L->F_N[hi] + h11 * dh * L->dF[hi];
    if (k) *k = -((d00 * L->F_N[lo] + d01 * L->F_N[hi]) / dh + d10 * L->dF[lo] + d11 * L->dF[hi]);
    return f;
  }
  }
  if (k) *k = NAN;
  return NAN;
}

/* Fritsch–Carlson monotone slopes */
int ns_load_table_init(ns_load_model* L, ns_error* err)
{
  int n = L->n;
  if (n < 2 || n > NS_TABLE_MAX)
    return ns_error_set(err, NS_EINVAL, "table", NAN, "a load table needs 2 to %d points, got %d", NS_TABLE_MAX, n);
  double del[NS_TABLE_MAX];
  for (int i = 0; i + 1 < n; i++) {
    double dh = L->h_m[i + 1] - L->h_m[i];
    if (!(dh > 0) || !isfinite(L->F_N[i]) || !isfinite(L->F_N[i + 1]))
      return ns_error_set(err, NS_EINVAL, "table", NAN,
                          "load table: gaps must increase strictly and loads be finite (point %d)", i + 2);
    del[i] = (L->F_N[i + 1] - L->F_N[i]) / dh;
  }
  if (n == 2) {
    L->dF[0] = L->dF[1] = del[0];
    return NS_OK;
  }
  for (int i = 1; i + 1 < n; i++) {
    if (del[i - 1] * del[i] <= 0) {
      L->dF[i] = 0.0;
    } else {
      double h1 = L->h_m[i] - L->h_m[i - 1], h2 = L->h_m[i + 1] - L->h_m[i];
      double w1 = 2 * h2 + h1, w2 = h2 + 2 * h1;
      L->dF[i] = (w1 + w2) / (w1 / del[i - 1] + w2 / del[i]);
    }
  }
  /* one-sided three-point ends, limited to keep monotonicity */
  for (int e = 0; e < 2; e++) {
    int i = e ? n - 1 : 0, j = e ? n - 2 : 1, jj = e ? n - 3 : 2;
    double h1 = fabs(L->h_m[j] - L->h_m[i]), h2 = fabs(L->h_m[jj] - L->h_m[j]);
    double d1 = del[e ? n - 2 : 0], d2 = del[e ? n - 3 : 1];
    double s = ((2 * h1 + h2) * d1 - h1 * d2) / (h1 + h2);
    if (s * d1 <= 0) s = 0;
    else if (d1 * d2 <= 0 && fabs(s) > fabs(3 * d1)) s = 3 * d1;
    L->dF[i] = s;
  }
  return NS_OK;
}

double ns_preload_eval(const ns_pad_params* p, double h, double* dfdh)
{
  switch (p->preload) {
  case NS_PRELOAD_CONSTANT:
    if (dfdh) *dfdh = 0.0;
    return p->P0_N;
  case NS_PRELOAD_MAGNET: {
    double r = (p->h0_m + p->gm_m) / (h + p->gm_m);
    if (dfdh) *dfdh = -2.0 * p->P0_N * r * r / (h + p->gm_m);
    return p->P0_N * r * r;
  }
  case NS_PRELOAD_NONE:
  default:
    if (dfdh) *dfdh = 0.0;
    return 0.0;
  }
}

/* The flatness map along the pad's nominal path: a spectral map (waviness,
 * random) costs a few hundred cosines per evaluation, so it is tabulated once
 * along the path p(t) the pad follows at zero deviation (the trajectory's
 * offset between the two bodies) and expanded to second order in the
 * deviation δ = p − p(t):
 *   e(p) = E(t) + G(t)·δ + ½ δᵀH(t)δ,   ∇e(p) = G(t) + H(t)δ,
 * E = e(p(t)) and G = ∇e(p(t)) cubic Hermite in t (with Ė = G·ṗ and
 * Ġ = H·ṗ), H = ∇²e(p(t)) linear in t. The gap rate uses the slope ∇e(p) at
 * the pad's actual point. The neglected third-order term is |δ|³ Σ A k³ / 6:
 * 3e-14 m for 1 µm deviations on a 0.5 µm, 2 mm wave. A node interval that
 * holds a trajectory breakpoint (where p̈ jumps and e(p(t)) is only C¹) is
 * evaluated directly: a Hermite cell across it would miss by Δp̈·|∇e|·h²/64,
 * about 1e-12 m at 9.81 m/s². tests/kernel/test_pad_path.c checks the table
 * against direct evaluation; settings.direct_maps skips the table, and so
 * does a trajectory longer than PATH_MAX_NODES nodes (30 s; 22 MB a pad), so
 * that the table's memory stays bounded: such a run evaluates directly. */
#define PATH_RATE_HZ 1e4
#define PATH_MAX_NODES 300000

typedef struct pad_path {
  int n;               /* nodes at t_i = i/PATH_RATE_HZ; 0: evaluate the map directly */
  double K0[3];        /* the expansion point: pad_data's K when tabulated (K follows a moved marker, K0 stays) */
  double* E;           /* n: e(p(t_i)) */
  double* Et;          /* n: dE/dt */
  double* G;           /* 2n: ∇e(p(t_i)) */
  double* Gt;          /* 2n: dG/dt = H ṗ */
  double* H;           /* 3n: (e_uu, e_uv, e_vv) at p(t_i) */
  unsigned char* kink; /* n: a breakpoint lies inside (t_i, t_i+1): evaluate directly */
} pad_path;

/* a pad's parameters (first, so e->p is an ns_pad_params*), its path table
 * and what its right-hand side reads that the model fixes at compile time
 * (pad_prepare; ns_sens_perturb runs it again when it moves the pad's
 * marker, so full0 and K follow the acting point while the table keeps its
 * expansion point K0; the load's c and unit are not parameters) */
typedef struct pad_data {
  ns_pad_params p;
  pad_path path;
  double c_pm;     /* Richards: c / h_unit (1/m) */
  double full0[3]; /* ns_relative_point_at's constants of F over the surface origin; */
  double K[3];     /* K: F relative to the surface origin at the nominal pose, in B */
  int flat;        /* the surface has no flatness map: e ≡ 0 */
} pad_data;

/* the trajectory's offset of F relative to B (W = B's nominal axes) at d's s */
static void path_offset(const ns_model* m, const ns_element* e, const double s[2], double off[3])
{
  int ra = e->a == NS_GROUND ? 0 : m->body[e->a].rides, rb = e->b == NS_GROUND ? 0 : m->body[e->b].rides;
  off[0] = ((ra & NS_RIDES_X) ? s[0] : 0.0) - ((rb & NS_RIDES_X) ? s[0] : 0.0);
  off[1] = ((ra & NS_RIDES_Y) ? s[1] : 0.0) - ((rb & NS_RIDES_Y) ? s[1] : 0.0);
  off[2] = 0.0;
}

/* cubic Hermite on node values f0, f1 and rates r0, r1 over a step h, at τ ∈ [0, 1] */
static double hermite(double tau, double h, double f0, double r0, double f1, double r1)
{
  double h00 = (1 + 2 * tau) * (1 - tau) * (1 - tau), h10 = tau * (1 - tau) * (1 - tau);
  double h01 = tau * tau * (3 - 2 * tau), h11 = tau * tau * (tau - 1);
  return h00 * f0 + h10 * h * r0 + h01 * f1 + h11 * h * r1;
}

/* e and ∇e at surface coordinates (u, v) of the pad at time t, trajectory s,
 * the map as built (the table or a direct evaluation) */
static double pad_map_built(const ns_model* m, const ns_element* e, const ns_surface* sf, double t, const double s[2],
                            double u, double v, double grad[2])
{
  const pad_data* pd = e->p;
  const pad_path* P = &pd->path;
  if (P->n == 0) return ns_map_eval(&sf->map, u, v, grad);
  double off[3], q[3];
  path_offset(m, e, s, off);
  ns_v3_add(q, P->K0, off);
  double du = u - ns_v3_dot(sf->u, q), dv = v - ns_v3_dot(sf->v, q);
  double x = t * PATH_RATE_HZ;
  int i = x <= 0 ? 0 : (int)x;
  if (i > P->n - 2) i = P->n - 2;
  if (P->kink[i]) return ns_map_eval(&sf->map, u, v, grad);
  double tau = x - i, h = 1.0 / PATH_RATE_HZ;
  if (tau < 0) tau = 0;
  if (tau > 1) tau = 1;
  double E = hermite(tau, h, P->E[i], P->Et[i], P->E[i + 1], P->Et[i + 1]);
  double gu = hermite(tau, h, P->G[2 * i], P->Gt[2 * i], P->G[2 * i + 2], P->Gt[2 * i + 2]);
  double gv = hermite(tau, h, P->G[2 * i + 1], P->Gt[2 * i + 1], P->G[2 * i + 3], P->Gt[2 * i + 3]);
  const double* H0 = P->H + 3 * i;
  double huu = (1 - tau) * H0[0] + tau * H0[3], huv = (1 - tau) * H0[1] + tau * H0[4];
  double hvv = (1 - tau) * H0[2] + tau * H0[5];
  double su = huu * du + huv * dv, sv = huv * du + hvv * dv; /* Hδ */
  if (grad) grad[0] = gu + su, grad[1] = gv + sv;
  return E + gu * du + gv * dv + 0.5 * (du * su + dv * sv);
}

/* the map the pad reads: the surface's amplitude factor times the map as
 * built (× 1 is exact: a run at amp = 1 is the run without the factor) */
static double pad_map(const ns_model* m, const ns_element* e, const ns_surface* sf, double t, const double s[2],
                      double u, double v, double grad[2])
{
  double z = pad_map_built(m, e, sf, t, s, u, v, grad);
  if (grad) grad[0] *= sf->amp, grad[1] *= sf->amp;
  return sf->amp * z;
}

/* the path table along the model's trajectory (ns_element_ops.trajectory):
 * replaces the previous one; none with direct maps, a map without a
 * spectral part or a trajectory too long to tabulate */
static int pad_tabulate(const ns_model* m, ns_element* e, ns_error* err)
{
  pad_data* pd = e->p;
  const ns_surface* sf = &m->surface[pd->p.surface];
  free(pd->path.E);
  pd->path = (pad_path){0};
  if (m->settings.direct_maps || (sf->map.kind != NS_MAP_WAVINESS && sf->map.kind != NS_MAP_RANDOM)) return NS_OK;
  pad_path* P = &pd->path;
  ns_v3_copy(P->K0, pd->K); /* set by pad_prepare, which runs first */
  double nd = ceil(ns_trajectory_duration(&m->traj) * PATH_RATE_HZ) + 2;
  if (nd > PATH_MAX_NODES) return NS_OK;
  int n = (int)nd;
  P->E = malloc(9 * (size_t)n * sizeof(double) + (size_t)n);
  if (!P->E) return ns_error_set(err, NS_ENOMEM, e->name, NAN, "out of memory tabulating pad '%s'", e->name);
  P->Et = P->E + n;
  P->G = P->E + 2 * n;
  P->Gt = P->E + 4 * n;
  P->H = P->E + 6 * n;
  P->kink = (unsigned char*)(P->E + 9 * n);
  memset(P->kink, 0, (size_t)n);
  const double* bp;
  int nbp = ns_trajectory_breakpoints(&m->traj, &bp);
  for (int j = 0; j < nbp; j++) {
    double xb = bp[j] * PATH_RATE_HZ;
    int i = (int)floor(xb);
    if (xb > i && i >= 0 && i < n) P->kink[i] = 1;
  }
  for (int i = 0; i < n; i++) {
    double t = i / PATH_RATE_HZ, s[2], sd[2], a[2], off[3], offd[3], q[3], g[2], *H = P->H + 3 * i;
    ns_trajectory_eval(&m->traj, t, s, sd, a);
    path_offset(m, e, s, off);
    path_offset(m, e, sd, offd);
    ns_v3_add(q, P->K0, off);
    double qu = ns_v3_dot(sf->u, q), qv = ns_v3_dot(sf->v, q), pu = ns_v3_dot(sf->u, offd), pv = ns_v3_dot(sf->v, offd);
    P->E[i] = ns_map_eval(&sf->map, qu, qv, g);
    ns_map_hessian(&sf->map, qu, qv, H);
    P->Et[i] = g[0] * pu + g[1] * pv;
    P->G[2 * i] = g[0], P->G[2 * i + 1] = g[1];
    P->Gt[2 * i] = H[0] * pu + H[1] * pv, P->Gt[2 * i + 1] = H[1] * pu + H[2] * pv;
  }
  P->n = n;
  return NS_OK;
}

/* gap h, its rate, the world force direction, the acting point and the
 * map's gradient there */
typedef struct pad_kin {
  double h, hdot, nW[3], pF[3], grad[2];
} pad_kin;

static void pad_kinematics(const ns_model* m, const ns_element* e, const ns_data* d, pad_kin* k)
{
  const pad_data* pd = e->p;
  const ns_pad_params* p = &pd->p;
  const double* c = m->marker[p->marker].T.p;
  const ns_surface* s = &m->surface[p->surface];
  const ns_body_state* A = ns_body_state_of(d, e->a);
  const ns_body_state* B = ns_body_state_of(d, e->b);
  double vF[3], rel[3], pB[3], vrel[3], vB[3], t3[3];
  ns_point_state_at(A, c, k->pF, vF);
  /* F's position (from the surface origin) and velocity relative to B, in B's frame */
  ns_relative_point_at(A, B, c, pd->full0, pd->K, pB);
  ns_v3_sub(rel, k->pF, B->T.p);
  ns_v3_cross(t3, B->w, rel);
  ns_v3_sub(vrel, vF, B->v);
  ns_v3_sub(vrel, vrel, t3);
  ns_m3_mul_tv(vB, B->T.R, vrel);
  double* grad = k->grad;
  if (pd->flat) {
    /* e ≡ 0: what the map's terms would add is zero */
    grad[0] = grad[1] = 0.0;
    k->h = ns_v3_dot(s->n, pB);
    k->hdot = ns_v3_dot(s->n, vB);
  } else {
    double u = ns_v3_dot(s->u, pB), v = ns_v3_dot(s->v, pB);
    double e_s = pad_map(m, e, s, d->t, d->s, u, v, grad);
    k->h = ns_v3_dot(s->n, pB) - e_s;
    k->hdot = ns_v3_dot(s->n, vB) - grad[0] * ns_v3_dot(s->u, vB) - grad[1] * ns_v3_dot(s->v, vB);
  }
  if (p->direction == NS_DIR_SURFACE) ns_m3_mul_v(k->nW, B->T.R, s->n);
  else ns_v3_copy(k->nW, s->n);
}

/* the film's, the preload's and the damping's force along the direction at
 * gap h and rate hdot; k (may be NULL) gets the stiffness −d(f_air − f_pre)/dh */
static double pad_scalar_force(const pad_data* pd, double h, double hdot, double* k)
{
  const ns_pad_params* p = &pd->p;
  double ka = 0.0, dpre = 0.0, fa;
  if (p->load.kind == NS_LOAD_RICHARDS) {
    /* ns_load_eval's Richards case with c / h_unit kept */
    double slope;
    fa = ns_richards(p->load.a_N, p->load.b, pd->c_pm, p->load.d, h, k ? &slope : NULL, NULL);
    if (k) ka = -slope;
  } else {
    fa = ns_load_eval(&p->load, h, k ? &ka : NULL);
  }
  double f = fa - ns_preload_eval(p, h, k ? &dpre : NULL) - p->c_Nspm * hdot;
  if (k) *k = ka + dpre;
  return f;
}

static int pad_force(const ns_model* m, ns_data* d, const ns_element* e)
{
  pad_kin k;
  pad_kinematics(m, e, d, &k);
  double f = pad_scalar_force(e->p, k.h, k.hdot, NULL), fa[3], fb[3];
  ns_v3_scale(fa, k.nW, f);
  ns_v3_scale(fb, k.nW, -f);
  ns_apply_force(m, d, e->a, fa, k.pF);
  ns_apply_force(m, d, e->b, fb, k.pF);
  return 0;
}

/* the gap alone, for the touch-down guard */
static void pad_roots(const ns_model* m, const ns_data* d, const ns_element* e, double* g)
{
  const pad_data* pd = e->p;
  const ns_pad_params* p = &pd->p;
  const ns_surface* s = &m->surface[p->surface];
  double pB[3];
  ns_relative_point_at(ns_body_state_of(d, e->a), ns_body_state_of(d, e->b), m->marker[p->marker].T.p, pd->full0, pd->K,
                       pB);
  double h = ns_v3_dot(s->n, pB);
  if (!pd->flat) h -= pad_map(m, e, s, d->t, d->s, ns_v3_dot(s->u, pB), ns_v3_dot(s->v, pB), NULL);
  g[0] = h - p->hmin_m;
}

static void pad_report(const ns_model* m, const ns_data* d, const ns_element* e, ns_element_report* r)
{
  pad_kin k;
  pad_kinematics(m, e, d, &k);
  r->gap_m = k.h;
  r->force_N = pad_scalar_force(e->p, k.h, k.hdot, &r->stiffness_Npm);
  const ns_body_state* A = ns_body_state_of(d, e->a);
  double arm[3];
  ns_v3_scale(r->wrench_A, k.nW, r->force_N);
  ns_v3_sub(arm, k.pF, A->T.p);
  ns_v3_cross(r->wrench_A + 3, arm, r->wrench_A);
}

static void pad_free(void* p)
{
  if (p) free(((pad_data*)p)->path.E);
  free(p);
}

/* The tangent of the pad's generalized forces (ns_tangent_fn): with
 * a = n − ∇e_u u − ∇e_v v the gap's gradient in B's frame, δh = a·δρ,
 * δḣ = a·δv_r, δf = −k δh − c δḣ (k = −d(f_air − f_pre)/dh), the direction's
 * turn with B (surface direction), and the moment arms. Exact for a flat
 * guide; with a flatness map the curvature term of the gap rate,
 * −(∇²e δ(u, v))·v_r(u, v), is left out of δḣ (relative to the film
 * stiffness it is c |∇²e| |v_r| / k, about 1e-6 for 0.25 µm waves of 5 mm
 * at 0.4 m/s). */
static void pad_tangent(const ns_model* m, const ns_data* d, const ns_element* e, const ns_tangent t[2], double dg[12])
{
  const ns_pad_params* p = e->p;
  const ns_surface* s = &m->surface[p->surface];
  const double* c = m->marker[p->marker].T.p;
  const ns_body_state* A = ns_body_state_of(d, e->a);
  const ns_body_state* B = ns_body_state_of(d, e->b);
  pad_kin k;
  pad_kinematics(m, e, d, &k);
  double rho[3], vr[3], drho[3], dvr[3], a[3], kk;
  ns_relative_kinematics(m, d, e->a, c, e->b, t, rho, vr, drho, dvr);
  for (int i = 0; i < 3; i++) a[i] = s->n[i] - k.grad[0] * s->u[i] - k.grad[1] * s->v[i];
  double f = pad_scalar_force(e->p, k.h, k.hdot, &kk);
  double df = -kk * ns_v3_dot(a, drho) - p->c_Nspm * ns_v3_dot(a, dvr);
  /* F_a = f n_W (n_W = R_b n turns with B for the surface direction) */
  double dnW[3] = {0, 0, 0}, FA[3], dFA[3], q[3], u3[3];
  if (p->direction == NS_DIR_SURFACE) {
    ns_v3_cross(q, t[1].eta, s->n);
    ns_m3_mul_v(dnW, B->T.R, q);
  }
  ns_v3_scale(FA, k.nW, f);
  for (int i = 0; i < 3; i++) dFA[i] = df * k.nW[i] + f * dnW[i];
  /* M_a = c × R_aᵀ F_a: δ(R_aᵀ F_a) = −η_a × R_aᵀ F_a + R_aᵀ δF_a */
  double RF[3], dRF[3];
  ns_m3_mul_tv(RF, A->T.R, FA);
  ns_m3_mul_tv(dRF, A->T.R, dFA);
  ns_v3_cross(q, t[0].eta, RF);
  ns_v3_sub(dRF, dRF, q);
  ns_v3_copy(dg, dFA);
  ns_v3_cross(dg + 3, c, dRF);
  /* F_b = −F_a, M_b = ρ × R_bᵀ F_b */
  double FB[3], dFB[3];
  ns_v3_scale(FB, FA, -1.0);
  ns_v3_scale(dFB, dFA, -1.0);
  ns_m3_mul_tv(RF, B->T.R, FB);
  ns_m3_mul_tv(dRF, B->T.R, dFB);
  ns_v3_cross(q, t[1].eta, RF);
  ns_v3_sub(dRF, dRF, q);
  ns_v3_copy(dg + 6, dFB);
  ns_v3_cross(dg + 9, drho, RF);
  ns_v3_cross(u3, rho, dRF);
  ns_v3_add(dg + 9, dg + 9, u3);
}

static int pad_jacobian(const ns_model* m, ns_data* d, const ns_element* e, int nq, double* K, double* C)
{
  return ns_jacobian_by_tangents(m, d, e, nq, K, C, pad_tangent);
}

/* the guard: the gap against h_min */
static void pad_guard(const ns_model* m, const ns_data* d, const ns_element* e, int j, ns_guard* gd)
{
  (void)j;
  pad_kin k;
  pad_kinematics(m, e, d, &k);
  *gd = (ns_guard){.event = "bearing touch-down",
                   .quantity = "gap",
                   .limit_name = "h_min",
                   .value = k.h,
                   .limit = ((const ns_pad_params*)e->p)->hmin_m,
                   .scale = 1e6,
                   .unit = "µm"};
}

/* the constants of pad_data (ns_element_ops.prepare, at compile time) */
static int pad_prepare(const ns_model* m, ns_element* e, ns_error* err)
{
  (void)err;
  pad_data* pd = e->p;
  const ns_surface* sf = &m->surface[pd->p.surface];
  pd->c_pm = pd->p.load.kind == NS_LOAD_RICHARDS ? pd->p.load.c / pd->p.load.h_unit_m : 0.0;
  ns_relative_point_constants(m, e->a, m->marker[pd->p.marker].T.p, e->b, sf->o, pd->full0, pd->K);
  pd->flat = sf->map.kind == NS_MAP_NONE;
  return NS_OK;
}

const ns_element_ops ns_pad_ops = {
    .kind = "pad",
    .force = pad_force,
    .nroot = 1,
    .roots = pad_roots,
    .touchdown_guard = pad_guard,
    .report = pad_report,
    .jacobian = pad_jacobian,
    .free = pad_free,
    .prepare = pad_prepare,
    .trajectory = pad_tabulate,
};

static int check_load(const ns_load_model* L, const char* name, ns_error* err)
{
  switch (L->kind) {
  case NS_LOAD_RICHARDS:
    if (!(L->a_N > 0) || !isfinite(L->a_N) || !isfinite(L->b) || !isfinite(L->c) || L->c == 0 || !(L->d > 0) ||
        !isfinite(L->d) || !(L->h_unit_m > 0))
      return ns_error_set(err, NS_EINVAL, name, NAN,
                          "pad '%s': Richards model needs a > 0, finite b, c ≠ 0, d > 0 and a positive gap unit", name);
    return 0;
  case NS_LOAD_LINEAR:
    if (!isfinite(L->f0_N) || !(L->k0_Npm > 0) || !isfinite(L->k0_Npm) || !(L->hr_m > 0))
      return ns_error_set(err, NS_EINVAL, name, NAN,
                          "pad '%s': constant-stiffness model needs finite f0, k0 > 0 and a positive rated gap", name);
    return 0;
  case NS_LOAD_TABLE:
    return 0;
  }
  return ns_error_set(err, NS_EINVAL, name, NAN, "pad '%s': unknown load model %d", name, (int)L->kind);
}

int ns_add_pad(ns_model* m, const char* name, const ns_pad_params* in, ns_error* err)
{
  if (in->marker < 0 || in->marker >= m->nmarker || in->surface < 0 || in->surface >= m->nsurface)
    return ns_error_set(err, NS_EINVAL, name, NAN, "pad '%s': marker or surface does not exist", name);
  if (check_load(&in->load, name, err)) return err ? err->code : NS_EINVAL;
  if (!(in->h0_m > 0) || !(in->hmin_m >= 0) || !(in->c_Nspm >= 0) || !(in->P0_N >= 0) || !isfinite(in->h0_m) ||
      !isfinite(in->c_Nspm) || !isfinite(in->P0_N))
    return ns_error_set(err, NS_EINVAL, name, NAN,
                        "pad '%s': design gap must be positive; h_min, damping and preload non-negative and finite",
                        name);
  if (in->preload == NS_PRELOAD_MAGNET && !(in->gm_m > 0))
    return ns_error_set(err, NS_EINVAL, name, NAN, "pad '%s': magnet preload needs a positive magnetic gap", name);
  pad_data* pd = calloc(1, sizeof *pd);
  if (!pd) return ns_error_set(err, NS_ENOMEM, name, NAN, "out of memory adding pad '%s'", name);
  pd->p = *in;
  ns_pad_params* p = &pd->p;
  if (p->load.kind == NS_LOAD_TABLE) {
    int rc = ns_load_table_init(&p->load, err);
    if (rc) {
      free(pd);
      return rc;
    }
  }
  return ns_model_add_element(m, &ns_pad_ops, name, m->marker[p->marker].body, m->surface[p->surface].body, pd, err);
}
