/* Trajectory generator: builds trapezoidal and S-curve moves and dwells into analytic pieces with phase labels. */
#include "ns_trajectory.h"

#include <float.h>
#include <math.h>
#include <string.h>

const char* ns_phase_name(ns_phase p)
{
  switch (p) {
  case NS_PHASE_REST:
    return "rest";
  case NS_PHASE_SCAN_ACCEL:
    return "scan_accel";
  case NS_PHASE_SCAN_WORK:
    return "scan_work";
  case NS_PHASE_SCAN_DECEL:
    return "scan_decel";
  case NS_PHASE_STEP:
    return "step";
  case NS_PHASE_SETTLE:
    return "settle";
  default:
    return "?";
  }
}

/* one piece of a move in the move's own frame: starts at local position 0, runs forward */
typedef struct local_piece {
  double dur, v0, a0, j;
  ns_phase phase;
} local_piece;

static void reset(ns_trajectory* tr)
{
  tr->nseg = 0;
  tr->t_pe_s = 0.0;
  tr->npieces = 0;
  tr->t_s[0] = 0.0;
  tr->s_end[0] = tr->s_end[1] = 0.0;
}

static int bad(ns_trajectory* tr, ns_error* err, const char* fmt, int i, const char* name, double got)
{
  reset(tr);
  return ns_error_set(err, NS_EINVAL, "trajectory", NAN, fmt, i, name, got);
}

/* checks one segment; returns NS_OK or NS_EINVAL with a message naming index and parameter */
static int check_segment(ns_trajectory* tr, const ns_segment* g, int i, ns_error* err)
{
  if (g->kind == NS_SEG_DWELL) {
    if (!isfinite(g->duration_s))
      return bad(tr, err, "segment %d (dwell): %s must be finite (got %g)", i, "duration_s", g->duration_s);
    if (g->duration_s < 0)
      return bad(tr, err, "segment %d (dwell): %s must be >= 0 s (got %g)", i, "duration_s", g->duration_s);
    return NS_OK;
  }
  if (g->kind != NS_SEG_MOVE)
    return bad(tr, err, "segment %d: %s must be move or dwell (got %g)", i, "kind", (double)g->kind);
  if (g->axis != 0 && g->axis != 1)
    return bad(tr, err, "segment %d (move): %s must be 0 (x) or 1 (y) (got %g)", i, "axis", (double)g->axis);
  if (g->role != NS_ROLE_SCAN && g->role != NS_ROLE_STEP)
    return bad(tr, err, "segment %d (move): %s must be scan or step (got %g)", i, "role", (double)g->role);
  const char* names[4] = {"distance_m", "vmax", "amax", "jmax"};
  const double vals[4] = {g->distance_m, g->vmax, g->amax, g->jmax};
  for (int k = 0; k < 4; k++)
    if (!isfinite(vals[k])) return bad(tr, err, "segment %d (move): %s must be finite (got %g)", i, names[k], vals[k]);
  if (g->distance_m == 0)
    return bad(tr, err, "segment %d (move): %s must be non-zero (got %g)", i, "distance_m", g->distance_m);
  if (g->vmax <= 0) return bad(tr, err, "segment %d (move): %s must be > 0 m/s (got %g)", i, "vmax", g->vmax);
  if (g->amax <= 0) return bad(tr, err, "segment %d (move): %s must be > 0 m/s^2 (got %g)", i, "amax", g->amax);
  if (g->jmax < 0)
    return bad(tr, err, "segment %d (move): %s must be >= 0 m/s^3 (0 = trapezoidal) (got %g)", i, "jmax", g->jmax);
  return NS_OK;
}

/* plans a move of length d > 0 into at most 7 local pieces; returns their count */
static int plan_move(double d, double V, double A, double J, ns_move_role role, local_piece* p)
{
  ns_phase acc = role == NS_ROLE_SCAN ? NS_PHASE_SCAN_ACCEL : NS_PHASE_STEP;
  ns_phase work = role == NS_ROLE_SCAN ? NS_PHASE_SCAN_WORK : NS_PHASE_STEP;
  ns_phase dec = role == NS_ROLE_SCAN ? NS_PHASE_SCAN_DECEL : NS_PHASE_STEP;
  double vp, tc;

  /* trapezoid: accelerate at A to vp, cruise tc, decelerate; triangular when d < V²/A */
  if (J == 0) {
    double ta;
    if (d * A >= V * V) {
      vp = V;
      ta = V / A;
      tc = fmax(d / V - V / A, 0.0);
    } else {
      vp = sqrt(d * A);
      ta = vp / A;
      tc = 0.0;
    }
    p[0] = (local_piece){ta, 0.0, A, 0.0, acc};
    p[1] = (local_piece){tc, vp, 0.0, 0.0, work};
    p[2] = (local_piece){ta, vp, -A, 0.0, dec};
    return 3;
  }

  /* S-curve: the distance to reach V and stop again is D(V) = V·T_acc(V), with
   * T_acc = V/A + A/J when A is reached (V ≥ A²/J), else 2√(V/J) */
  double vA = A * A / J;
  double dV = V * (V >= vA ? V / A + A / J : 2.0 * sqrt(V / J));
  if (d >= dV) {
    vp = V;
    tc = (d - dV) / V;
  } else {
    /* vmax not reached: solve D(vp) = d for the peak velocity in closed form */
    tc = 0.0;
    if (d <= 2.0 * A * A * A / (J * J)) vp = cbrt(d * d * J / 4.0); /* A not reached: 2 vp^{3/2}/√J = d */
    else {
      double b = A / J; /* A reached: vp²/A + vp A/J = d, stable root */
      vp = 2.0 * d / (b + sqrt(b * b + 4.0 * d / A));
    }
  }
  double ap = vp >= vA ? A : sqrt(vp * J);
  double tj = ap / J;
  double ta = vp >= vA ? fmax(vp / A - A / J, 0.0) : 0.0;
  double vj = 0.5 * ap * ap / J; /* velocity gained in one jerk piece */
  p[0] = (local_piece){tj, 0.0, 0.0, J, acc};
  p[1] = (local_piece){ta, vj, ap, 0.0, acc};
  p[2] = (local_piece){tj, vp - vj, ap, -J, acc};
  p[3] = (local_piece){tc, vp, 0.0, 0.0, work};
  p[4] = (local_piece){tj, vp, 0.0, -J, dec};
  p[5] = (local_piece){ta, vp - vj, -ap, 0.0, dec};
  p[6] = (local_piece){tj, vj, -ap, J, dec};
  return 7;
}

/* appends a piece of duration dur unless it is too short to separate two breakpoints */
static void add_piece(ns_trajectory* tr, double dur, double tiny, ns_phase phase, int axis, int segment,
                      const double s0[2], double v0, double a0, double j)
{
  int k = tr->npieces;
  double t0 = tr->t_s[k], t1 = t0 + dur;
  if (!(dur > tiny) || !(t1 > t0) || k >= NS_TRAJ_MAX_PIECES) return;
  ns_traj_piece* p = &tr->piece[k];
  memset(p, 0, sizeof *p);
  p->s0[0] = s0[0];
  p->s0[1] = s0[1];
  if (axis >= 0) {
    p->v0[axis] = v0;
    p->a0[axis] = a0;
    p->j[axis] = j;
  }
  p->phase = phase;
  p->axis = axis;
  p->segment = segment;
  tr->t_s[k + 1] = t1;
  tr->npieces = k + 1;
}

int ns_trajectory_build(ns_trajectory* tr, const ns_segment* seg, int n, double t_pe_s, ns_error* err)
{
  if (!tr) return ns_error_set(err, NS_EINVAL, "trajectory", NAN, "trajectory: tr is NULL");
  reset(tr);
  if (n < 0 || n > NS_TRAJ_MAX_SEGMENTS)
    return ns_error_set(err, NS_EINVAL, "trajectory", NAN, "trajectory: %d segments, expected 0 to %d", n,
                        NS_TRAJ_MAX_SEGMENTS);
  if (n > 0 && !seg) return ns_error_set(err, NS_EINVAL, "trajectory", NAN, "trajectory: seg is NULL");
  if (!isfinite(t_pe_s) || t_pe_s < 0)
    return ns_error_set(err, NS_EINVAL, "trajectory", NAN, "trajectory: t_pe_s must be finite and >= 0 s (got %g)",
                        t_pe_s);
  for (int i = 0; i < n; i++) {
    int rc = check_segment(tr, &seg[i], i, err);
    if (rc) return rc;
  }

  if (n > 0) memcpy(tr->seg, seg, (size_t)n * sizeof *seg);
  tr->nseg = n;
  tr->t_pe_s = t_pe_s;

  double pos[2] = {0.0, 0.0}; /* commanded cumulative position */
  int after_step = 0;
  for (int i = 0; i < n; i++) {
    const ns_segment* g = &seg[i];
    if (g->kind == NS_SEG_DWELL) {
      /* a zero dwell is transparent: it neither settles nor breaks "directly follows a step" */
      if (g->duration_s == 0) continue;
      double tiny = 4.0 * DBL_EPSILON * g->duration_s;
      if (after_step && t_pe_s > 0) {
        double ts = fmin(g->duration_s, t_pe_s);
        add_piece(tr, ts, tiny, NS_PHASE_SETTLE, -1, i, pos, 0, 0, 0);
        if (g->duration_s > t_pe_s) add_piece(tr, g->duration_s - t_pe_s, tiny, NS_PHASE_REST, -1, i, pos, 0, 0, 0);
      } else add_piece(tr, g->duration_s, tiny, NS_PHASE_REST, -1, i, pos, 0, 0, 0);
      after_step = 0;
      continue;
    }

    /* a move: plan in the local frame, map to the axis with the sign of the distance */
    local_piece lp[7];
    double d = fabs(g->distance_m), sg = g->distance_m > 0 ? 1.0 : -1.0;
    int np = plan_move(d, g->vmax, g->amax, g->jmax, g->role, lp);
    double total = 0.0;
    for (int k = 0; k < np; k++) total += lp[k].dur;
    double tiny = 4.0 * DBL_EPSILON * total;
    double sl = 0.0; /* local position at the start of piece k */
    for (int k = 0; k < np; k++) {
      double s0[2] = {pos[0], pos[1]};
      s0[g->axis] = pos[g->axis] + sg * sl;
      add_piece(tr, lp[k].dur, tiny, lp[k].phase, g->axis, i, s0, sg * lp[k].v0, sg * lp[k].a0, sg * lp[k].j);
      double tau = lp[k].dur;
      sl += tau * (lp[k].v0 + tau * (0.5 * lp[k].a0 + tau * lp[k].j / 6.0));
    }
    /* snap the end of the move to the commanded position */
    pos[g->axis] += g->distance_m;
    after_step = g->role == NS_ROLE_STEP;
  }
  tr->s_end[0] = pos[0];
  tr->s_end[1] = pos[1];
  return NS_OK;
}

/* the largest k < npieces with t_s[k] ≤ t, for 0 ≤ t < t_end */
static int find_piece(const ns_trajectory* tr, double t)
{
  int lo = 0, hi = tr->npieces - 1;
  while (lo < hi) {
    int mid = lo + (hi - lo + 1) / 2;
    if (tr->t_s[mid] <= t) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

/* piece k's polynomials at t (any t: the piece's cubic, continued past its ends) */
static void eval_piece(const ns_trajectory* tr, int k, double t, double so[2], double vo[2], double ao[2])
{
  const ns_traj_piece* p = &tr->piece[k];
  double tau = t - tr->t_s[k];
  for (int i = 0; i < 2; i++) {
    double j = p->j[i], a0 = p->a0[i], v0 = p->v0[i];
    so[i] = p->s0[i] + tau * (v0 + tau * (0.5 * a0 + tau * (j / 6.0)));
    vo[i] = v0 + tau * (a0 + tau * (0.5 * j));
    ao[i] = a0 + tau * j;
  }
}

static void put(const double so[2], const double vo[2], const double ao[2], double s[2], double v[2], double a[2])
{
  for (int i = 0; i < 2; i++) {
    if (s) s[i] = so[i];
    if (v) v[i] = vo[i];
    if (a) a[i] = ao[i];
  }
}

void ns_trajectory_eval(const ns_trajectory* tr, double t, double s[2], double v[2], double a[2])
{
  double so[2] = {0, 0}, vo[2] = {0, 0}, ao[2] = {0, 0};
  double t_end = tr->t_s[tr->npieces];
  if (isnan(t)) {
    so[0] = so[1] = vo[0] = vo[1] = ao[0] = ao[1] = NAN;
  } else if (t >= t_end) {
    so[0] = tr->s_end[0];
    so[1] = tr->s_end[1];
  } else if (t >= 0) {
    eval_piece(tr, find_piece(tr, t), t, so, vo, ao);
  }
  put(so, vo, ao, s, v, a);
}

void ns_trajectory_eval_piece(const ns_trajectory* tr, int k, double t, double s[2], double v[2], double a[2])
{
  if (k < 0 || k >= tr->npieces || isnan(t)) {
    ns_trajectory_eval(tr, t, s, v, a);
    return;
  }
  double so[2], vo[2], ao[2];
  eval_piece(tr, k, t, so, vo, ao);
  put(so, vo, ao, s, v, a);
}

int ns_trajectory_piece_at(const ns_trajectory* tr, double t)
{
  int n = tr->npieces;
  if (n == 0 || !(t >= 0) || t > tr->t_s[n]) return -1;
  if (t == tr->t_s[n]) return n - 1;
  return find_piece(tr, t);
}

ns_phase ns_trajectory_phase(const ns_trajectory* tr, double t)
{
  int k = ns_trajectory_piece_at(tr, t);
  return k < 0 ? NS_PHASE_REST : tr->piece[k].phase;
}

double ns_trajectory_duration(const ns_trajectory* tr) { return tr->t_s[tr->npieces]; }

int ns_trajectory_breakpoints(const ns_trajectory* tr, const double** t)
{
  if (t) *t = tr->t_s;
  return tr->npieces + 1;
}

int ns_trajectory_piece_count(const ns_trajectory* tr) { return tr->npieces; }

int ns_trajectory_piece_info(const ns_trajectory* tr, int i, ns_piece_info* out)
{
  if (i < 0 || i >= tr->npieces || !out) return NS_EINVAL;
  out->t0 = tr->t_s[i];
  out->t1 = tr->t_s[i + 1];
  out->phase = tr->piece[i].phase;
  out->axis = tr->piece[i].axis;
  out->segment = tr->piece[i].segment;
  return NS_OK;
}

void ns_scan_step_scan_defaults(ns_scan_step_scan* p)
{
  p->rest_before_s = 0.1;
  p->scan_m = 0.100;
  p->scan_vmax = 0.250;
  p->scan_amax = 9.81;
  p->scan_jmax = 0.0;
  p->step_m = 0.040;
  p->step_vmax = 0.400;
  p->step_amax = 6.03;
  p->step_jmax = 0.0;
  p->settle_s = 0.5;
  p->t_pe_s = 0.5;
  p->rest_after_s = 0.1;
}

int ns_trajectory_scan_step_scan(ns_trajectory* tr, const ns_scan_step_scan* p, ns_error* err)
{
  if (!p) return ns_error_set(err, NS_EINVAL, "trajectory", NAN, "scan_step_scan: parameters are NULL");
  ns_segment g[6];
  memset(g, 0, sizeof g);
  g[0] = (ns_segment){.kind = NS_SEG_DWELL, .duration_s = p->rest_before_s};
  g[1] = (ns_segment){.kind = NS_SEG_MOVE,
                      .axis = 0,
                      .distance_m = p->scan_m,
                      .vmax = p->scan_vmax,
                      .amax = p->scan_amax,
                      .jmax = p->scan_jmax,
                      .role = NS_ROLE_SCAN};
  g[2] = (ns_segment){.kind = NS_SEG_MOVE,
                      .axis = 1,
                      .distance_m = p->step_m,
                      .vmax = p->step_vmax,
                      .amax = p->step_amax,
                      .jmax = p->step_jmax,
                      .role = NS_ROLE_STEP};
  g[3] = (ns_segment){.kind = NS_SEG_DWELL, .duration_s = p->settle_s};
  g[4] = g[1];
  g[4].distance_m = -p->scan_m;
  g[5] = (ns_segment){.kind = NS_SEG_DWELL, .duration_s = p->rest_after_s};
  return ns_trajectory_build(tr, g, 6, p->t_pe_s, err);
}
