/* Force elements behind an ops table: one file per kind (pad.c, bushing.c,
 * actuator.c, gravity.c), each exporting its ops and a constructor. */
#ifndef NS_ELEMENT_H
#define NS_ELEMENT_H

#include "ns_data.h"
#include "ns_model.h"

/* What an element reports at a state (equilibrium report, dumps, tests). */
typedef struct ns_element_report {
  double gap_m;         /* pads: current gap h; NaN otherwise */
  double force_N;       /* scalar force along the element's line (pads, actuators) */
  double stiffness_Npm; /* pads: −d(f_air − f_pre)/dh at the gap; NaN otherwise */
  double wrench_A[6];   /* force (W) and moment about A's CoM (W) applied to A */
} ns_element_report;

/* What guard j of an element watches, for the touch-down messages of the
 * equilibrium and the transient ("bearing touch-down: pad 'p' gap 0.4 µm
 * reached h_min 0.5 µm"): the event, the watched quantity and its limit, in
 * SI units, and how to print them (value·scale, unit). */
typedef struct ns_guard {
  const char* event;      /* "bearing touch-down" */
  const char* quantity;   /* "gap" */
  const char* limit_name; /* "h_min" */
  double value, limit;    /* SI */
  double scale;           /* printed value = SI value · scale */
  const char* unit;       /* "µm" */
} ns_guard;

/* A motor: an element whose scalar force d->act_force[k] is set by the step
 * before the element loop (the ideal-joint assignment, docs/MODEL.md §4.2), or is
 * constant. */
typedef struct ns_motor {
  int axis;       /* motion axis its force is assigned along (0 = x, 1 = y), or −1: a constant force */
  double limit_N; /* > 0: the force saturates at ±limit_N; 0 = none */
} ns_motor;

/* Analytic Jacobian of one element at the state in d: adds −∂F/∂q into K and
 * −∂F/∂u into C (nq×nq, row-major, nq = 6·nbody), where F is the element's
 * generalized force per body [ΣF (W); ΣM (body frame)], q the position
 * deviations (δr, θ) and u the velocities (δv, ω) of the state. Returns 0, or
 * a negative status with d->err filled. */
typedef int (*ns_element_jacobian_fn)(const ns_model* m, ns_data* d, const ns_element* e, int nq, double* K, double* C);

#define NS_ELEMENT_ROOTS_MAX 8

/* An element kind: its behaviour (force) and its capabilities, each optional
 * slot NULL (or 0) when the kind has no such capability. Written with
 * designated initializers; the kernel asks a capability, never a kind. */
typedef struct ns_element_ops {
  const char* kind;
  /* Adds the element's wrench to d->force/d->moment of bodies a and b, using
   * the poses in d. Returns 0, or a negative status with d->err filled. */
  int (*force)(const ns_model* m, ns_data* d, const ns_element* e);
  /* Optional: number of touch-down guards (≤ NS_ELEMENT_ROOTS_MAX) and their
   * values at the state in d (g ≤ 0 means the guarded limit is reached): root
   * functions of the transient, and the check of the static equilibrium. */
  int nroot;
  void (*roots)(const ns_model* m, const ns_data* d, const ns_element* e, double* g);
  /* Optional, with roots: what guard j watches, at the state in d. */
  void (*touchdown_guard)(const ns_model* m, const ns_data* d, const ns_element* e, int j, ns_guard* gd);
  /* Optional: fills r (fields that do not apply are NaN). */
  void (*report)(const ns_model* m, const ns_data* d, const ns_element* e, ns_element_report* r);
  /* Optional: the element is a motor; fills mo. */
  void (*motor)(const ns_element* e, ns_motor* mo);
  /* Optional (motors): the world acting point and unit direction of its force
   * at the state in d (the force is d->act_force[k] along dir at p). */
  void (*motor_line)(const ns_model* m, const ns_data* d, const ns_element* e, double p[3], double dir[3]);
  /* Optional: the kind's step of the right-hand side before the element loop
   * (e.g. the motors' force assignment), run once per evaluation when the
   * model has an element of this kind (ns_model_compile collects them). */
  ns_step_fn step;
  /* Optional: the analytic Jacobian (ns_element_jacobian_fn); the
   * linearization and the BDF integrators use it instead of differences when
   * the settings ask for analytic Jacobians. */
  ns_element_jacobian_fn jacobian;
  void (*free)(void* p);
  /* Optional: called once by ns_model_compile, when every body, marker and
   * element is known (e.g. to check what only the whole model can tell). */
  int (*prepare)(const ns_model* m, ns_element* e, ns_error* err);
  /* Optional: called by ns_model_compile after every prepare, and again by
   * ns_model_set_trajectory on a compiled model: (re)builds what the kind
   * tabulates along the trajectory, replacing (freeing) the previous table. */
  int (*trajectory)(const ns_model* m, ns_element* e, ns_error* err);
} ns_element_ops;

/* ---- analytic Jacobians by tangents (jacobian.c) ----
 * The tangent of one body's kinematics along one state direction: position
 * δp (W), body-frame rotation η (δR = R [η]×), velocity δv (W) and
 * body-frame angular velocity δω. */
typedef struct ns_tangent {
  double dp[3], eta[3], dv[3], dw[3];
} ns_tangent;

/* A kind's force law differentiated along one state direction: from the
 * tangents of bodies a and b (t[0], t[1]; zero for the body the direction is
 * not of) at the state in d, the tangent of the element's generalized forces
 * g = [F_a (W); M_a (a's frame, about its CoM); F_b; M_b]. */
typedef void (*ns_tangent_fn)(const ns_model* m, const ns_data* d, const ns_element* e, const ns_tangent t[2],
                              double dg[12]);

/* An ns_element_jacobian_fn from a kind's tangent: one direction per state
 * entry (δr, θ, δv, ω) of each of the element's bodies (not the ground). */
int ns_jacobian_by_tangents(const ns_model* m, ns_data* d, const ns_element* e, int nq, double* K, double* C,
                            ns_tangent_fn tangent);

/* The analytic part of the ODE's Jacobian ∂ẋ/∂x at the state in d: the
 * elements k with skip[k] (each kind's jacobian) in the rows of δv̇ and ω̇
 * (ns_rhs: δv̇ = ΣF/m, ω̇ = J⁻¹(ΣM − ω × Jω)). A is n×n (n = m->nstate),
 * row-major, zeroed first; Kq and Cu are nq×nq scratch (nq = 6·nbody).
 * Returns 0 or an element's failure (d->err filled). */
int ns_jacobian_analytic_part(const ns_model* m, ns_data* d, const unsigned char* skip, double* A, double* Kq,
                              double* Cu);

/* The kinematics of point c (body a's frame) relative to body b, shared by
 * the kinds: ρ = R_bᵀ(p_a(c) − p_b) and its velocity in b's frame
 * vr = R_bᵀ(v_a(c) − v_b) − ω_b × ρ, and (t not NULL) their tangents along
 * the bodies' tangents t. */
void ns_relative_kinematics(const ns_model* m, const ns_data* d, int a, const double c[3], int b, const ns_tangent* t,
                            double rho[3], double vr[3], double drho[3], double dvr[3]);

/* Whether element e is a motor (fills mo when it is and mo is not NULL). */
static inline int ns_element_motor(const ns_element* e, ns_motor* mo)
{
  ns_motor tmp;
  if (!e->ops->motor) return 0;
  e->ops->motor(e, mo ? mo : &tmp);
  return 1;
}

/* Applies force f (W) at world point x to body `body` (ground: ignored) and
 * adds |f|₁ to the current element's contribution magnitude. */
static inline void ns_apply_force(const ns_model* m, ns_data* d, int body, const double f[3], const double x[3])
{
  (void)m;
  d->magnitude[d->current] += fabs(f[0]) + fabs(f[1]) + fabs(f[2]);
  if (body == NS_GROUND) return;
  double r[3], mo[3];
  ns_v3_sub(r, x, d->bs[body].T.p);
  ns_v3_cross(mo, r, f);
  ns_v3_add(d->force + 3 * body, d->force + 3 * body, f);
  ns_v3_add(d->moment + 3 * body, d->moment + 3 * body, mo);
}

/* Applies a pure moment mo (W) to body `body`. */
static inline void ns_apply_moment(ns_data* d, int body, const double mo[3])
{
  if (body == NS_GROUND) return;
  ns_v3_add(d->moment + 3 * body, d->moment + 3 * body, mo);
}

/* Evaluates element k's report at the state in d (after ns_data_set_state). */
void ns_element_report_at(const ns_model* m, ns_data* d, int k, ns_element_report* r);

#endif
