/* One run's mutable state and scratch for a compiled model. Two threads may
 * simulate one model with two ns_data. ns_data keeps no pointer to its model:
 * every function takes the model it was created for (m, d, ...). */
#ifndef NS_DATA_H
#define NS_DATA_H

#include "ns_error.h"
#include "ns_math.h"
#include "ns_model.h"

/* The kinematic state of a body (or of the ground) in W. */
typedef struct ns_body_state {
  ns_pose T;    /* world pose of the body frame */
  double dR[9]; /* T.R − I, accurate for small rotations */
  double dp[3]; /* T.p − r0: trajectory plus deviation */
  double v[3];  /* CoM velocity, W */
  double w[3];  /* angular velocity, W */
  double wb[3]; /* angular velocity, body frame */
  double th[3]; /* Cardan angles of the deviation (bodies; zero for the ground) */
} ns_body_state;

typedef struct ns_data {
  double t;
  int equilibrium;           /* 1: velocities zero, ground and trajectory at rest */
  int piece;                 /* ≥ 0: the trajectory piece of the integration segment the
                                run is in (ns_trajectory_eval_piece), so that the
                                right-hand side at a stop time keeps the segment's
                                piece; −1: the piece containing t (half-open) */
  const unsigned char* skip; /* NULL, or per element: 1 leaves it out of the element loop (the
                              * part of a Jacobian that is analytic) */

  /* trajectory at t: position, velocity, acceleration of the axes x, y */
  double s[2], sd[2], sdd[2];

  ns_body_state ground;
  double ground_t;   /* the time ground holds (NAN: none; set_ground reuses it) */
  ns_body_state* bs; /* nbody */
  double* force;     /* 3·nbody: Σ F in W */
  double* moment;    /* 3·nbody: Σ M about the CoM, in W */
  double* act_force; /* per element (actuators: assigned scalar force, N) */
  double* magnitude; /* per element: Σ |f|₁ of the forces it applied, last evaluation (N) */
  int current;       /* element being evaluated (for magnitudes) */

  /* servo (docs/MODEL.md §4.5): the command u (N, N, N·m) the actuators add, the
   * error e = reference − measured it came from, the sampled controller's
   * states (∫e dt, derivative filter), and reading scratch (nchannel) */
  double servo_u[3], servo_e[3], servo_z[3], servo_w[3];
  double servo_nf[3][2][2]; /* sampled notches: direct-form-II-transposed states */
  double* servo_ML;

  ns_error err;
  char sun_msg[256];    /* the last SUNDIALS error message */
  volatile int* cancel; /* optional: non-zero stops a run between steps */
} ns_data;

/* Creates run data for a compiled model (sized for it: use it with m only);
 * NULL when out of memory. */
ns_data* ns_data_create(const ns_model* m);
void ns_data_free(ns_data* d);

/* Sets time and state x (nstate values: per body δr, θ, δv, ω) and computes
 * every body's pose and velocities, the ground's, and the trajectory. */
void ns_data_set_state(const ns_model* m, ns_data* d, double t, const double* x);

/* The static balance at state x: sets d to t = 0 with the ground and the
 * trajectory at rest (the pose ns_equilibrium solves for, whatever the floor
 * vibration's u(0)) and evaluates every element's forces, so that reports
 * read afterwards (ns_element_report_at, ns_motion_errors, ns_sensors_read)
 * describe the balance. Returns as ns_data_forces. */
int ns_data_set_rest(const ns_model* m, ns_data* d, const double* x);

/* Runs the model's steps before the element loop (ns_step_fn: the servo's
 * command, the motors' force assignment) at the state in d; x and xdot as
 * for ns_step_fn (NULL: no ODE state, no rates). Returns 0 or the first
 * step's failure (d->err filled). */
int ns_data_steps(const ns_model* m, ns_data* d, const double* x, double* xdot);

/* Runs the steps without the ODE's state (x NULL: no controller command) and
 * evaluates every element at the current state into force/moment. Returns 0,
 * or a negative status with d->err filled (naming the element and time). */
int ns_data_forces(const ns_model* m, ns_data* d);

/* The full right-hand side ẋ = f(t, x). Returns 0, > 0 for a recoverable
 * failure (non-finite value), < 0 for a fatal one; d->err says which. */
int ns_rhs(const ns_model* m, ns_data* d, double t, const double* x, double* xdot);

/* The body's (or ground's) state. */
static inline const ns_body_state* ns_body_state_of(const ns_data* d, int body)
{
  return body == NS_GROUND ? &d->ground : &d->bs[body];
}

/* World position p and velocity v (may be NULL) of a point c fixed on the
 * body of state s, given in the body frame. */
static inline void ns_point_state_at(const ns_body_state* s, const double c[3], double p[3], double v[3])
{
  double rc[3];
  ns_m3_mul_v(rc, s->T.R, c);
  ns_v3_add(p, s->T.p, rc);
  if (v) {
    ns_v3_cross(v, s->w, rc);
    ns_v3_add(v, v, s->v);
  }
}

/* World position and velocity of a point fixed on a body, given in the
 * body frame (ground included). */
static inline void ns_point_state(const ns_data* d, int body, const double c[3], double p[3], double v[3])
{
  ns_point_state_at(ns_body_state_of(d, body), c, p, v);
}

/* ns_relative_point's arithmetic on the states A, B of its two bodies, with
 * its two constants given: full0 = (r0_a − r0_b) + c and K = (r0_a − r0_b) +
 * (c − o) (an element that evaluates it in every right-hand side keeps them;
 * the result is bit for bit ns_relative_point's). */
static inline void ns_relative_point_at(const ns_body_state* A, const ns_body_state* B, const double c[3],
                                        const double full0[3], const double K[3], double out[3])
{
  double dev[3], t[3], full[3];
  /* the deviation: trajectory and state offsets, and A's rotation of c */
  ns_m3_mul_v(t, A->dR, c);
  for (int i = 0; i < 3; i++) dev[i] = (A->dp[i] - B->dp[i]) + t[i];
  /* B's rotation of the whole relative vector */
  for (int i = 0; i < 3; i++) full[i] = full0[i] + dev[i];
  ns_m3_mul_tv(t, B->dR, full);
  for (int i = 0; i < 3; i++) out[i] = (K[i] + dev[i]) + t[i];
}

/* The constants of ns_relative_point_at for point c on body a and origin o
 * on body b (NS_GROUND: at the world origin). */
void ns_relative_point_constants(const ns_model* m, int a, const double c[3], int b, const double o[3], double full0[3],
                                 double K[3]);

/* Position of point c (body a's frame) relative to point o (body b's frame),
 * in b's frame: R_bᵀ(p_a(c) − p_b) − o. Computed in deviation form, so that
 * rounding that depends on the state stays at the size of the deviations
 * (1e-22 m for µm motions) rather than of the positions (1e-17 m). */
void ns_relative_point(const ns_model* m, const ns_data* d, int a, const double c[3], int b, const double o[3],
                       double out[3]);

#endif
