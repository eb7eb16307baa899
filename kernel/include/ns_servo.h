/* Servo control (docs/MODEL.md §4.5, docs/SERVO.md): a PID with a filtered
 * derivative per controlled axis (x, y, θz) on e = reference − measured, its
 * command added to the ideal-joint feedforward and shared among the motors;
 * continuous (controller states in the ODE) or sampled (zero-order hold). */
#ifndef NS_SERVO_H
#define NS_SERVO_H

#include "ns_error.h"

enum { NS_SERVO_X = 0, NS_SERVO_Y = 1, NS_SERVO_THZ = 2, NS_SERVO_AXES = 3 };

typedef enum {
  NS_SERVO_NONE = 0,   /* open loop (the default): no controller, no extra states */
  NS_SERVO_CONTINUOUS, /* controller states appended to the ODE state */
  NS_SERVO_SAMPLED     /* discrete controller at rate_hz, command held between samples */
} ns_servo_mode;

typedef enum {
  NS_SERVO_MEAS_IFM = 0, /* the displacement solver's result from the interferometer readings */
  NS_SERVO_MEAS_TRUE     /* the true operating-point pose in the metrology frame */
} ns_servo_source;

#define NS_SERVO_NOTCH_MAX 2 /* notch filters per axis, in series with the PID */
/* per axis, continuous mode: ∫e dt, the derivative filter's state, and (q, q̇)
 * of each notch (unused ones stay zero) */
#define NS_SERVO_STATES (2 + 2 * NS_SERVO_NOTCH_MAX)

/* A notch N(s) = (s² + 2ζ_z ω_n s + ω_n²)/(s² + 2ζ_p ω_n s + ω_n²), unit gain
 * far from ω_n = 2π f_hz, depth ζ_z/ζ_p at ω_n: against a lightly damped
 * structural mode inside the loop (docs/SERVO.md). */
typedef struct ns_notch {
  double f_hz, zeta_z, zeta_p;
} ns_notch;

/* One controlled axis. Units: x, y in m and N; θz in rad and N·m. The control
 * law is u = kp e + ki ∫e dt + kd ė_f with ė_f = s/(τ s + 1) e. */
typedef struct ns_servo_axis {
  int on;
  double bandwidth_hz;      /* > 0: gains from the rule (ns_servo_design); 0: kp..tau_s as given */
  double phase_margin_rad;  /* rule: phase margin at the crossover */
  double integrator_ratio;  /* rule: crossover / integrator corner frequency (β) */
  double kp, ki, kd, tau_s; /* the gains (designed at compile time when bandwidth_hz > 0) */
  int nnotch;
  ns_notch notch[NS_SERVO_NOTCH_MAX];
  double bound; /* |e| above this stops the run ("servo unstable"); m or rad */
  double plant; /* rigid-body mass (kg) or yaw inertia (kg·m²), filled at compile */
  int meas_row; /* row of the solver's result used as "measured" (ifm source) */
} ns_servo_axis;

typedef struct ns_servo {
  ns_servo_mode mode;
  ns_servo_source source;
  double rate_hz; /* sampled mode: controller rate, ≤ the sample rate */
  ns_servo_axis axis[NS_SERVO_AXES];
  int state0;   /* continuous: index of axis 0's first controller state */
  double s0[2]; /* trajectory at t = 0 (the nominal pose's reference) */
} ns_servo;

/* Short name of axis i: "x", "y", "θz". */
const char* ns_servo_axis_name(int i);

/* The gain rule for a rigid body 1/(plant·s²): a lead-lag PID whose crossover
 * is ω_c = 2π·bandwidth_hz with phase margin pm_rad. In series form
 * C(s) = K (1 + ω_i/s) (1 + s/ω_z)/(1 + s/ω_p) with ω_i = ω_c/β, ω_z = ω_c/√α,
 * ω_p = ω_c √α, sin φ = (α − 1)/(α + 1) for φ = pm + atan(1/β) (the lead's
 * peak phase makes up the margin and the integrator's lag at ω_c), and K such
 * that |C N P|(jω_c) = 1; converted exactly to the parallel gains kp, ki, kd
 * and the filter time constant τ = 1/ω_p. The notches N (nnotch, may be 0)
 * are part of the loop: the lead also makes up their phase lag at ω_c. Pure.
 * Returns NS_OK, or NS_EINVAL with err filled for a non-positive input or a
 * lead φ ≥ 90°. */
int ns_servo_design(double plant, double bandwidth_hz, double pm_rad, double beta, int nnotch, const ns_notch* notch,
                    double* kp, double* ki, double* kd, double* tau_s, ns_error* err);

/* ---- at run time (servo.c): m is the compiled model, d its run data ---- */
struct ns_model;
struct ns_data;

/* The servo's error e = reference − measured for every axis (m, m, rad) at the
 * state in d (after ns_data_set_state): measured from the displacement solver
 * (interferometer readings) or the true operating-point pose. Allocates
 * nothing. Returns NS_OK, or the sensors' error with d->err filled. */
int ns_servo_error(const struct ns_model* m, struct ns_data* d, double e[3]);

/* Continuous controller: from its states xs (NS_SERVO_STATES per axis) and
 * the error at the state in d, writes the command into d->servo_u and, when
 * xsdot is not NULL, the states' derivatives. Returns as ns_servo_error. */
int ns_servo_continuous(const struct ns_model* m, struct ns_data* d, const double* xs, double* xsdot);

/* Sampled controller: one update at the state in d (period T_s = 1/rate):
 * measures e, advances ∫e and the filter (backward Euler) and sets the held
 * command d->servo_u. Returns as ns_servo_error. */
int ns_servo_sample(const struct ns_model* m, struct ns_data* d);

/* Controller states at the start of a run, at the state in d: integrators
 * zero, derivative filters at the current error (no derivative kick). Writes
 * the continuous states into xs (may be NULL) and the sampled ones into d. */
int ns_servo_start(const struct ns_model* m, struct ns_data* d, double* xs);

/* NS_ESOLVER with "servo unstable on axis y at t = …" when |e| of an axis is
 * beyond its bound (docs/SERVO.md: the divergence criterion), else NS_OK. */
int ns_servo_check(const struct ns_model* m, struct ns_data* d, const double e[3]);

#endif
