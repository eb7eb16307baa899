/* The element kinds and their constructors: one source file per kind. */
#ifndef NS_ELEMENTS_H
#define NS_ELEMENTS_H

#include "ns_element.h"

/* Standard gravity g (m/s², CGPM 1901), its one home: the gravity element's
 * pull along −z, and core.g for the templates (lua/bindings/description.c). */
#define NS_G_STANDARD 9.80665

extern const ns_element_ops ns_gravity_ops;  /* gravity.c: a = the body, b = ground, p = NULL */
extern const ns_element_ops ns_pad_ops;      /* pad.c */
extern const ns_element_ops ns_bushing_ops;  /* bushing.c */
extern const ns_element_ops ns_actuator_ops; /* actuator.c */

/* ---- aerostatic bearing pad (docs/MODEL.md §2.1) ---- */

typedef enum { NS_LOAD_RICHARDS, NS_LOAD_LINEAR, NS_LOAD_TABLE } ns_load_kind;
typedef enum { NS_PRELOAD_NONE, NS_PRELOAD_CONSTANT, NS_PRELOAD_MAGNET } ns_preload_kind;
typedef enum { NS_DIR_NOMINAL, NS_DIR_SURFACE } ns_pad_direction;

#define NS_TABLE_MAX 64

/* A load model f_air(h). Richards: a/(1 + exp(b − c·h/h_unit))^(1/d); linear:
 * f0 + k0·(hr − h); table: PCHIP through (h, F), linear outside. */
typedef struct ns_load_model {
  ns_load_kind kind;
  double a_N, b, c, d, h_unit_m; /* Richards */
  double f0_N, k0_Npm, hr_m;     /* linear */
  int n;                         /* table */
  double h_m[NS_TABLE_MAX], F_N[NS_TABLE_MAX], dF[NS_TABLE_MAX];
} ns_load_model;

typedef struct ns_pad_params {
  int marker;  /* acting point F on body a */
  int surface; /* guide surface on body b */
  ns_load_model load;
  ns_preload_kind preload;
  double P0_N;   /* constant or magnet preload at the design gap */
  double gm_m;   /* magnet: magnetic gap beyond the film */
  double c_Nspm; /* squeeze-film damping */
  double h0_m;   /* design gap */
  double hmin_m; /* touch-down threshold */
  ns_pad_direction direction;
} ns_pad_params;

/* The Richards load law, its one home: f(h) = a/(1 + exp(b − c·h))^(1/d)
 * (c in 1/unit of h), writing df/dh into dfdh (may be NULL). With grad not
 * NULL it also writes ∂f/∂a, ∂f/∂b, ∂f/∂c, ∂f/∂d, evaluated as the
 * least-squares fit needs them (lua/bindings/fit.c: by pow, b − c·h capped at 700 so
 * that any trial coefficients give finite values); without, as the
 * simulation's hot path evaluates it (exp and log). The two agree to a few
 * ulps where b − c·h < 700; each is kept as it was, so that the fit's and the
 * simulation's printed numbers stay what they were. */
double ns_richards(double a, double b, double c, double d, double h, double* dfdh, double grad[4]);

/* Air film load and its stiffness −df/dh at gap h (m). */
double ns_load_eval(const ns_load_model* L, double h_m, double* k_Npm);
/* Preload force f_pre ≥ 0 and its derivative at gap h. */
double ns_preload_eval(const ns_pad_params* p, double h_m, double* dfdh);
/* Fills the PCHIP slopes of a table load model; NS_EINVAL unless the gaps
 * increase strictly and there are 2..NS_TABLE_MAX points. */
int ns_load_table_init(ns_load_model* L, ns_error* err);

/* Adds a pad between the marker's body (a) and the surface's body (b).
 * Checks the parameters; p is copied. */
int ns_add_pad(ns_model* m, const char* name, const ns_pad_params* p, ns_error* err);

/* ---- bushing: linear 6-DOF spring-damper (docs/MODEL.md §2.2) ---- */

typedef struct ns_bushing_params {
  int marker_a, marker_b; /* P_A on body a, P_B on body b */
  double K[36], C[36];    /* row-major, P_B axes, on [δ; φ] and their rates */
  double W0[6];           /* static wrench on A (force; moment), P_B axes */
} ns_bushing_params;

int ns_add_bushing(ns_model* m, const char* name, const ns_bushing_params* p, ns_error* err);

/* ---- actuator: linear motor (docs/MODEL.md §2.3, force from §4.2) ---- */

typedef enum { NS_ACT_ASSIGN, NS_ACT_CONSTANT } ns_act_source;

typedef struct ns_actuator_params {
  int marker;    /* acting point P on the mover (body a) */
  int stator;    /* body b: a reaction frame (ground), the base, ... */
  double dir[3]; /* force direction, in the stator's axes (normalized) */
  int axis;      /* 0 = x, 1 = y: the motion axis it drives */
  ns_act_source source;
  double constant_N; /* NS_ACT_CONSTANT */
  double limit_N;    /* > 0: the total force saturates at ±limit_N (servo runs); 0 = none */
} ns_actuator_params;

int ns_add_actuator(ns_model* m, const char* name, const ns_actuator_params* p, ns_error* err);

/* Assigned motors per motion axis, at most (ns_add_actuator refuses more). */
#define NS_AXIS_MOTORS_MAX 16

/* The ideal-joint share rule (docs/MODEL.md §4.2; its step before the element loop
 * gives every assigned actuator its force): n ≥ 1 motors driving one axis at
 * coordinates c[j] across it (m), the moved group's CoM at cg, the total force
 * F along the axis (N) and, when Mz is not NULL, a yaw moment *Mz (N·m, the
 * servo's θz command; x axis: forces along x at y = c give −c·F). Writes the
 * shares s[j] along the axis: the least-norm Σ s_j² solution of Σ s_j = F and
 * Σ c_j s_j = cg F − M_z. n = 1: s = F; n = 2 (c distinct): the unique
 * solution, the lever rule; all c equal: no moment can be steered, s_j = F/n. Pure. */
void ns_actuator_shares(int n, const double* c, double cg, double F, const double* Mz, double* s);

#endif
