/* The compiled system model: bodies, markers, surfaces, elements, the
 * trajectory and the solver settings. Built once, then read-only; one run's
 * mutable state lives in ns_data (ns_data.h). */
#ifndef NS_MODEL_H
#define NS_MODEL_H

#include "ns_displacement.h"
#include "ns_error.h"
#include "ns_interferometer.h"
#include "ns_map.h"
#include "ns_math.h"
#include "ns_servo.h"
#include "ns_trajectory.h"

struct ns_vibration;

#define NS_GROUND (-1) /* body index of the ground pseudo-body */
#define NS_NAME_MAX 64
#define NS_BODY_STATES 12 /* δr(3) θ(3) δv(3) ω(3) */

/* which trajectory axes a body rides (docs/MODEL.md §1) */
enum { NS_RIDES_X = 1, NS_RIDES_Y = 2 };

/* A rigid body in deviation coordinates. The body frame sits at the CoM with
 * axes parallel to W in the nominal pose. */
typedef struct ns_body {
  char name[NS_NAME_MAX];
  double mass_kg;
  double J[9];    /* inertia about the CoM, body axes, kg·m² */
  double Jinv[9]; /* its inverse */
  double r0[3];   /* nominal CoM position in W, m */
  int rides;      /* NS_RIDES_* mask */
} ns_body;

/* A frame fixed on a body (or the ground): pose relative to the body frame. */
typedef struct ns_marker {
  char name[NS_NAME_MAX];
  int body;
  ns_pose T;
} ns_marker;

/* A guide surface on a body: origin o, in-plane axes u, v and outward normal
 * n, all in the body frame (m), and its flatness-error map e(u, v). */
typedef struct ns_surface {
  char name[NS_NAME_MAX];
  int body;
  double o[3], u[3], v[3], n[3];
  ns_map map;
  /* the map's amplitude factor: the pads read amp · map (1 as built; a
   * sensitivity target "surface.amp" moves it: every map kind is linear in
   * its amplitudes, so d/d(amp) is the map itself) */
  double amp;
} ns_surface;

struct ns_element_ops;
struct ns_model;
struct ns_data;

/* A step of the right-hand side before the element loop (ns_data_steps): the
 * servo's command, the motors' force assignment. x and xdot are the full state
 * and its derivative (a step with states of its own writes their rates there);
 * x is NULL when forces are evaluated without the ODE's state (equilibrium,
 * linearization, recording), and a step that needs it does nothing then; xdot
 * may be NULL (no rates wanted). Returns 0, NS_ENONFINITE (recoverable) or
 * another negative status, with d->err filled. */
typedef int (*ns_step_fn)(const struct ns_model* m, struct ns_data* d, const double* x, double* xdot);
#define NS_STEP_MAX 8

/* A force element joining body a to body b (b may be NS_GROUND). */
typedef struct ns_element {
  const struct ns_element_ops* ops;
  char name[NS_NAME_MAX];
  int a, b;
  void* p; /* kind-specific parameters, owned by the model */
} ns_element;

/* Ground motion u(t) and its rate: translations (m) and small rotations
 * (rad, Trans·Rz·Ry·Rx, docs/MODEL.md §8). NULL means the ground is at rest. */
typedef void (*ns_ground_fn)(const void* ctx, double t, double u[6], double udot[6]);

/* The largest state count for which NS_BDF takes the dense solver: from 24
 * states on KLU with the coloured difference Jacobian costs less
 * (tests/bench/bench_scaling.lua, docs/PERFORMANCE.md "Cost against model size"). */
#define NS_BDF_DENSE_MAX_STATES 12

typedef enum ns_integrator {
  NS_BDF_DENSE = 0, /* CVODE BDF + Newton, dense direct solver */
  NS_BDF_KLU,       /* CVODE BDF + Newton, SuiteSparse KLU on the sparse Jacobian */
  NS_ADAMS,         /* CVODE Adams–Moulton + fixed-point iteration */
  NS_ERK,           /* ARKODE explicit Runge–Kutta, Dormand–Prince 5(4) */
  NS_AUTO,          /* chosen by ns_model_compile: ERK under a sampled servo
                       (a one-step method loses nothing by the restart at every
                       controller update, a multistep one restarts at order 1),
                       else Adams */
  NS_BDF,           /* chosen by ns_model_compile by the state count: NS_BDF_DENSE
                       up to NS_BDF_DENSE_MAX_STATES states, else NS_BDF_KLU */
  NS_ERK8,          /* ARKODE explicit Runge–Kutta, Dormand–Prince 8 with its
                       order-5 embedding (erk8.c): for tight tolerances */
  NS_INTEGRATOR_COUNT
} ns_integrator;

typedef struct ns_settings {
  ns_integrator integrator;
  double rtol;
  double atol_pos_m, atol_ang_rad, atol_vel_mps, atol_omega_radps;
  double sample_rate_hz;  /* output samples, default 10 kHz */
  double max_step_s;      /* 0 = unlimited */
  long max_steps;         /* per output interval */
  double eq_ftol_N;       /* static-equilibrium residual tolerance */
  int direct_maps;        /* 1: pads evaluate spectral flatness maps directly in
                             every right-hand side instead of the path table
                             (pad.c; exact, a few hundred cosines per call) */
  int analytic_jacobian;  /* BDF: 1 = an element whose kind has an analytic Jacobian (pads, bushings)
                           * takes it, the rest by differences; 0 (default) = differences throughout */
  int sens_error_control; /* 1: forward sensitivities in CVODES' error test (ns_sens_simulate); 0 (default): the
                           * state's alone */
} ns_settings;

/* Where one interferometer channel sits in the model: channels are numbered
 * across the interferometers in order (global index g). d and p are its
 * nominal beam direction and hit point relative to the operating point, in the
 * metrology frame (ns_disp_layout), filled by ns_model_compile. */
typedef struct ns_channel_ref {
  int ifm, k;  /* interferometer index and channel index within it */
  double d[3]; /* unit beam direction */
  double p[3]; /* hit point − operating point (m); NaN without an operating point */
} ns_channel_ref;

/* One displacement solver (docs/MODEL.md §3.3): its input channels, the requested
 * DOFs, and S, built by ns_model_compile from the nominal layout. */
typedef struct ns_solver {
  int n;                             /* 0: the model has no solver */
  int channel[NS_DISP_MAX_CHANNELS]; /* global channel index of each column */
  unsigned mask;                     /* requested NS_DOF_* bits */
  ns_disp disp;                      /* S (rows = measured DOFs) */
} ns_solver;

typedef struct ns_model {
  int nbody, nmarker, nsurface, nelement;
  ns_body* body;
  ns_marker* marker;
  ns_surface* surface;
  ns_element* element;
  int cap_body, cap_marker, cap_surface, cap_element;

  int nstate; /* NS_BODY_STATES · nbody, plus the servo's controller states (continuous mode) */

  ns_trajectory traj;

  /* docs/MODEL.md §6: the operating point (a marker) and the metrology body */
  int op_marker;
  int metrology_body;

  /* docs/MODEL.md §3: interferometers (owned), their channels, one solver */
  int nifm, cap_ifm, nchannel;
  ns_ifm* ifm;
  ns_channel_ref* channel; /* nchannel, after compile */
  ns_solver solver;
  ns_pose op_nominal_G; /* the operating point in the metrology frame, nominal pose */

  ns_ground_fn ground_fn;
  const void* ground_ctx;
  struct ns_vibration* vibration; /* owned (freed with the model) when it drives the ground */

  ns_settings settings;
  ns_servo servo; /* docs/MODEL.md §4.5; mode NS_SERVO_NONE (zeroed) = open loop */

  /* the steps before the element loop, in order (ns_model_compile): the
   * servo's command (continuous mode), then each element kind's step */
  int nstep;
  ns_step_fn step[NS_STEP_MAX];
  ns_integrator asked_integrator; /* as the settings gave it: NS_AUTO and NS_BDF are resolved
                                     again when the servo or trajectory changes */
  int compiled;
} ns_model;

/* Creates an empty model with default settings; NULL when out of memory.
 * The caller owns it and frees it with ns_model_free. */
ns_model* ns_model_create(void);
void ns_model_free(ns_model* m);
void ns_settings_default(ns_settings* s);

/* Builders (before ns_model_compile). Each returns the new object's index
 * (≥ 0) or a negative status with err filled. Units are SI. */
int ns_model_add_body(ns_model* m, const char* name, double mass_kg, const double J[9], const double r0[3], int rides,
                      ns_error* err);
int ns_model_add_marker(ns_model* m, const char* name, int body, const ns_pose* T, ns_error* err);
int ns_model_add_surface(ns_model* m, const char* name, int body, const double o[3], const double u[3],
                         const double n[3], ns_error* err);
/* Takes ownership of p (freed with ops->free) whether or not it succeeds. */
int ns_model_add_element(ns_model* m, const struct ns_element_ops* ops, const char* name, int a, int b, void* p,
                         ns_error* err);

/* Adds interferometer *ifm (copied): its mount body ifm->body, its mirror's body
 * and every channel name (unique across the model) are checked. Returns its
 * index, or NS_EINVAL with err naming the interferometer and its channels. */
int ns_model_add_interferometer(ns_model* m, const ns_ifm* ifm, ns_error* err);

/* Sets the model's displacement solver: n channels by global index (see
 * ns_model_find_channel) and the DOFs to measure (NS_DOF_* mask). S is built
 * at compile time from the nominal layout. Returns NS_OK or NS_EINVAL. */
int ns_model_set_solver(ns_model* m, int n, const int* channel, unsigned mask, ns_error* err);

/* ---- the model's setters (before ns_model_compile; NS_ESTATE after it) ----
 * Each checks its input and returns NS_OK or a negative status with err
 * naming what is wrong; on failure the model is unchanged. */

/* The solver settings (copied): positive tolerances, sample rate and step
 * limits, a known integrator (NS_AUTO is resolved at compile time). */
int ns_model_set_settings(ns_model* m, const ns_settings* s, ns_error* err);

/* The ground's motion u(t) (ns_ground_fn, ctx borrowed: it must outlive the
 * model); fn NULL puts the ground at rest. Drops an owned vibration. */
int ns_model_set_ground(ns_model* m, ns_ground_fn fn, const void* ctx, ns_error* err);

/* The ground driven by the foundation vibration v (ns_vibration_eval), which
 * the model takes over (freed with it, also when this fails). v must be a
 * realised signal: per direction 0..NS_VIB_MAX components with finite,
 * non-negative frequencies and finite amplitudes and phases. */
int ns_model_set_vibration(ns_model* m, struct ns_vibration* v, ns_error* err);

/* The operating point: a marker index, or −1 for none (the default). */
int ns_model_set_operating_point(ns_model* m, int marker, ns_error* err);

/* The metrology body (motion errors are taken in its frame): a body index
 * or NS_GROUND (the default). */
int ns_model_set_metrology_body(ns_model* m, int body, ns_error* err);

/* The flatness-error map of surface k: the model takes over *map's contents
 * (freed with the model, also when this fails) and replaces the previous map. */
int ns_model_set_surface_map(ns_model* m, int surface, ns_map* map, ns_error* err);

/* ---- the run's part: trajectory and servo ----
 * These belong to a run, not to the compiled structure: they may be set
 * before ns_model_compile or on a compiled model, where only what depends on
 * them is rebuilt (each kind's trajectory tabulation; the servo's plant,
 * gains, controller states and step), not the bodies, elements or sensors.
 * Not while a run of m is in progress. After ns_model_set_servo on a compiled
 * model, create the ns_data anew (its size follows the servo). On failure
 * the model keeps its previous trajectory or servo, still compiled. */

/* The trajectory (copied): a built one (ns_trajectory_build,
 * ns_trajectory_scan_step_scan) starting at rest at s = (0, 0), t = 0, its
 * breakpoints strictly increasing and finite. */
int ns_model_set_trajectory(ns_model* m, const ns_trajectory* tr, ns_error* err);

/* The servo (copied; mode NS_SERVO_NONE = open loop): a known mode and
 * measurement source, a finite rate, per axis finite gains and bound and at
 * most NS_SERVO_NOTCH_MAX notches. What needs the model (motors, the
 * measurement, the rate against the sample rate, the designed gains) is
 * checked when compiled (at once on a compiled model). */
int ns_model_set_servo(ns_model* m, const ns_servo* sv, ns_error* err);

/* Checks the model and freezes it. Sensors: L_0 of every channel is taken at
 * the nominal pose (every deviation zero, trajectory at its start), the layout
 * of every channel and the solver's S are built there; a beam that misses its
 * mirror there or a rank-deficient solver fails with the channel named.
 * Returns NS_OK or NS_EINVAL. */
int ns_model_compile(ns_model* m, ns_error* err);

/* Index of the named body, NS_GROUND for "ground", or -2 when there is none. */
int ns_model_find_body(const ns_model* m, const char* name);
/* Index of the named marker or element, or -1. */
int ns_model_find_marker(const ns_model* m, const char* name);
/* the index of the surface named name, or -1 */
int ns_model_find_surface(const ns_model* m, const char* name);
int ns_model_find_element(const ns_model* m, const char* name);
/* Global index of the named interferometer channel, or -1. */
int ns_model_find_channel(const ns_model* m, const char* name);
/* Channel g's data (g < m->nchannel). */
const ns_ifm_channel* ns_model_channel(const ns_model* m, int g);

/* "ground" for NS_GROUND, else the body's name */
const char* ns_model_body_name(const ns_model* m, int body);

#endif
