/* Trajectory generator (docs/MODEL.md §4.1): moves and dwells on the x and y axes as
 * analytic piecewise-cubic position, with a phase label for every instant. */
#ifndef NS_TRAJECTORY_H
#define NS_TRAJECTORY_H

#include "ns_error.h"

#define NS_TRAJ_MAX_SEGMENTS 64
#define NS_TRAJ_MAX_PIECES 512 /* ≥ 7 per move (S-curve), 2 per dwell (settle + rest) */

/* Phase labels (docs/MODEL.md §4.1, §8). Stored as unsigned char in sampled data. */
typedef enum ns_phase {
  NS_PHASE_REST = 0,
  NS_PHASE_SCAN_ACCEL,
  NS_PHASE_SCAN_WORK,
  NS_PHASE_SCAN_DECEL,
  NS_PHASE_STEP,
  NS_PHASE_SETTLE,
  NS_PHASE_COUNT
} ns_phase;

/* "rest", "scan_accel", "scan_work", "scan_decel", "step", "settle"; "?" out of range. */
const char* ns_phase_name(ns_phase p);

typedef enum ns_segment_kind { NS_SEG_MOVE = 0, NS_SEG_DWELL = 1 } ns_segment_kind;
typedef enum ns_move_role { NS_ROLE_SCAN = 0, NS_ROLE_STEP = 1 } ns_move_role;

/* One segment of the trajectory. For a move: axis (0 = x, 1 = y), signed
 * distance_m (≠ 0), vmax (m/s, > 0), amax (m/s², > 0), jmax (m/s³, ≥ 0;
 * 0 = trapezoidal, > 0 = jerk-limited S-curve) and role. For a dwell:
 * duration_s (≥ 0; 0 gives no piece). Fields of the other kind are ignored. */
typedef struct ns_segment {
  ns_segment_kind kind;
  int axis;
  double distance_m;
  double vmax;
  double amax;
  double jmax;
  ns_move_role role;
  double duration_s;
} ns_segment;

/* One piece: on [t_s[k], t_s[k+1]) each axis i follows
 * s = s0 + v0 τ + a0 τ²/2 + j τ³/6 with τ = t − t_s[k] (only the moving axis
 * has non-zero v0, a0, j). axis is the moving axis, or −1 in a dwell;
 * segment is the index of the segment that produced the piece. */
typedef struct ns_traj_piece {
  double s0[2], v0[2], a0[2], j[2];
  ns_phase phase;
  int axis;
  int segment;
} ns_traj_piece;

/* A built trajectory: plain data of fixed size, no pointers, so it can be
 * embedded by value, copied with memcpy and shared read-only between threads.
 * t_s[0..npieces] are the breakpoints (strictly increasing, t_s[0] = 0,
 * t_s[npieces] = duration); s_end is the commanded end position. */
typedef struct ns_trajectory {
  int nseg;
  ns_segment seg[NS_TRAJ_MAX_SEGMENTS];
  double t_pe_s;
  int npieces;
  ns_traj_piece piece[NS_TRAJ_MAX_PIECES];
  double t_s[NS_TRAJ_MAX_PIECES + 1];
  double s_end[2];
} ns_trajectory;

/* Builds tr from n segments seg[0..n-1] (copied), starting at rest at
 * s = (0, 0), t = 0. t_pe_s (s, ≥ 0) is the settle window after a step. Moves
 * are trapezoidal (jmax = 0; triangular when vmax is not reached) or 7-piece
 * S-curves (jmax > 0, with the reduced cases when amax and/or vmax are not
 * reached), solved in closed form. Returns NS_OK, or NS_EINVAL with err filled
 * (naming the segment index and the parameter) for a non-finite value,
 * vmax ≤ 0, amax ≤ 0, jmax < 0, distance 0, a bad axis, kind or role, a
 * negative dwell, n < 0 or n > NS_TRAJ_MAX_SEGMENTS; tr is then left empty
 * (duration 0, at rest). */
int ns_trajectory_build(ns_trajectory* tr, const ns_segment* seg, int n, double t_pe_s, ns_error* err);

/* Position s (m), velocity v (m/s) and acceleration a (m/s²) of both axes at
 * time t (s); any output may be NULL. For t < 0 the start at rest, for
 * t ≥ duration the end at rest (exactly the commanded cumulative position).
 * No allocation; safe to call concurrently on a shared tr. */
void ns_trajectory_eval(const ns_trajectory* tr, double t, double s[2], double v[2], double a[2]);

/* As ns_trajectory_eval, but with piece k's polynomials whatever interval t
 * is in: the closed interval [t_s[k], t_s[k+1]] of an integration segment
 * between two breakpoints, whose right end belongs to the next piece under
 * the half-open convention. A run that integrates up to a breakpoint holds
 * the segment's piece so that the right-hand side at the stop time is the
 * segment's own, not the next piece's (whose acceleration jumps). k out of
 * range (e.g. −1) falls back to ns_trajectory_eval. */
void ns_trajectory_eval_piece(const ns_trajectory* tr, int k, double t, double s[2], double v[2], double a[2]);

/* The phase at t (s): pieces are half-open [t0, t1), the final instant
 * belongs to the last piece; rest before 0 and after the end. */
ns_phase ns_trajectory_phase(const ns_trajectory* tr, double t);

/* The index of the piece containing t (same convention as the phase), or −1
 * for t < 0, an empty trajectory, or t > duration. */
int ns_trajectory_piece_at(const ns_trajectory* tr, double t);

/* Total duration in s. */
double ns_trajectory_duration(const ns_trajectory* tr);

/* Sets *t to the breakpoints (owned by tr, valid while tr lives): every piece
 * boundary, strictly increasing, including 0 and the end. Returns their
 * count (npieces + 1; 1 for an empty trajectory). */
int ns_trajectory_breakpoints(const ns_trajectory* tr, const double** t);

/* What a dump or a document needs to know about one piece. */
typedef struct ns_piece_info {
  double t0, t1; /* s: the piece is [t0, t1) */
  ns_phase phase;
  int axis;    /* the moving axis, −1 in a dwell */
  int segment; /* the index of the segment it belongs to */
} ns_piece_info;

/* The number of pieces. */
int ns_trajectory_piece_count(const ns_trajectory* tr);

/* Fills *out for piece i (0 ≤ i < count). Returns NS_OK, or NS_EINVAL for i
 * out of range (out untouched). */
int ns_trajectory_piece_info(const ns_trajectory* tr, int i, ns_piece_info* out);

/* The scan–step–scan preset of docs/MODEL.md §4.1. Lengths in m, speeds in m/s,
 * accelerations in m/s², jerks in m/s³ (0 = trapezoidal), times in s. */
typedef struct ns_scan_step_scan {
  double rest_before_s; /* 0.1 s */
  double scan_m;        /* +100 mm along x (the return scan is −scan_m) */
  double scan_vmax;     /* 250 mm/s */
  double scan_amax;     /* 9.81 m/s² */
  double scan_jmax;     /* 0 */
  double step_m;        /* +40 mm along y */
  double step_vmax;     /* 400 mm/s */
  double step_amax;     /* 6.03 m/s² */
  double step_jmax;     /* 0 */
  double settle_s;      /* 0.5 s dwell after the step */
  double t_pe_s;        /* 0.5 s settle window */
  double rest_after_s;  /* 0.1 s */
} ns_scan_step_scan;

/* Fills p with the paper's numbers (Liang et al. 2019 §3.1) and the library's
 * default lengths, as listed beside the fields above. */
void ns_scan_step_scan_defaults(ns_scan_step_scan* p);

/* Builds the segments dwell(rest_before), scan x +scan_m, step y +step_m,
 * dwell(settle), scan x −scan_m, dwell(rest_after) with t_pe = p->t_pe_s.
 * Returns as ns_trajectory_build. */
int ns_trajectory_scan_step_scan(ns_trajectory* tr, const ns_scan_step_scan* p, ns_error* err);

#endif
