/* Simulation procedure (docs/MODEL.md §5): static equilibrium with KINSOL, the
 * transient with a selectable SUNDIALS integrator, and the recorded samples. */
#ifndef NS_SIM_H
#define NS_SIM_H

#include <stddef.h>

#include "ns_data.h"
#include "ns_element.h"
#include "ns_model.h"

typedef struct ns_eq_report {
  double residual_N;  /* max |ΣF| (N) and |ΣM| (N·m) over the solved equations */
  double hold_N[2];   /* motor holding force along x and y (summed over movers) */
  long iterations, fevals;
} ns_eq_report;

/* Solves the static equilibrium (§5.3): velocities zero, ground and trajectory
 * at rest, each actuated axis held at its reference. Writes the state into
 * x (nstate values) and the report; leaves d at the solution. */
int ns_equilibrium(const ns_model* m, ns_data* d, double* x, ns_eq_report* rep);

/* Solver statistics of one transient run. */
typedef struct ns_run_stats {
  long steps, rhs_evals, jac_evals, jac_rhs_evals /* RHS evaluations inside FD Jacobians */, lin_setups, nonlin_iters, err_test_fails, conv_fails, root_evals;
  double last_step_s, wall_s;
} ns_run_stats;

/* Samples of one run, at the model's sample rate, from t = 0 to the
 * trajectory's end. Column arrays of length n (act: nact per sample). */
typedef struct ns_recording {
  int n, cap, nact; /* samples written; samples the trajectory needs; actuators */
  double* t;
  unsigned char* phase;
  double* s;     /* 2 per sample: ideal x, y */
  double* e;     /* 6 per sample: e_x, e_y, e_z, e_θx, e_θy, e_θz */
  double* act;   /* nact per sample: actuator forces, N, in element order */
  double* state; /* nstate per sample */
  int* act_element; /* element index of each actuator column */
  int nchannel, nmeas; /* interferometer channels; measured DOFs of the solver */
  double* ML;    /* nchannel per sample: readings (m), channels in global order */
  double* meas;  /* nmeas per sample: measured DOFs (m, rad), solver row order */
  double* em;    /* nmeas per sample: measurement-result errors (m, rad) */
  int nservo;    /* 3 with a servo, else 0 */
  double* u;     /* nservo per sample: servo commands u_x (N), u_y (N), u_θz (N·m) */
  double* te;    /* nservo per sample: the servo's error e = reference − measured (m, m, rad) */
} ns_recording;

/* The most samples a recording holds: 5e7 (5000 s at 10 kHz). A longer run
 * is refused before it starts (ns_recording_samples), never truncated. */
#define NS_REC_MAX_SAMPLES 50000000L

/* The samples the model's trajectory needs, floor(T·rate) + 1, as a long:
 * more than NS_REC_MAX_SAMPLES means the run cannot be recorded. */
long ns_recording_samples(const ns_model* m);

/* Bytes of a recording of m in one block (the struct and every buffer), or 0
 * when its sample count exceeds NS_REC_MAX_SAMPLES. */
size_t ns_recording_bytes(const ns_model* m);

/* Lays a recording of m out in mem: ns_recording_bytes(m) bytes, aligned for
 * double, owned by the caller (who may count it against a memory budget, as
 * the Lua glue does with a userdata); do not ns_recording_free it. NULL when
 * the sample count exceeds NS_REC_MAX_SAMPLES or mem is NULL. */
ns_recording* ns_recording_place(const ns_model* m, void* mem);

/* As ns_recording_place in a block of its own; NULL when out of memory or
 * too long. Free with ns_recording_free (NULL is fine). */
ns_recording* ns_recording_create(const ns_model* m);
void ns_recording_free(ns_recording* r);

/* Integrates from state x0 at t = 0 (normally the equilibrium) to the end of
 * the trajectory, filling rec (rec->n is the number of samples written, also
 * on failure) and st. Stops at every trajectory breakpoint; touch-down is
 * located by root finding. On failure d->err names the flag, the time, the
 * step size and the element with the largest contribution. */
int ns_simulate(const ns_model* m, ns_data* d, const double* x0, ns_recording* rec, ns_run_stats* st);

/* Motion errors of the operating point in the metrology body's frame at the
 * state in d (docs/MODEL.md §6, §8): e[0..2] position (m), e[3..5] rotation vector (rad). */
void ns_motion_errors(const ns_model* m, const ns_data* d, double e[6]);

/* The true displacement of the operating point since the nominal pose
 * (docs/MODEL.md §6, §8): its pose in the current metrology frame relative to its
 * nominal pose there; out[0..2] translation (m), out[3..5] the rotation vector
 * of R R_nomᵀ (rad), in the metrology frame. NaN without an operating point. */
void ns_true_displacement(const ns_model* m, const ns_data* d, double out[6]);

/* Sensor values at the state in d (after ns_data_set_state): ML[nchannel]
 * readings (m), meas[n_dof] = S · readings and em[n_dof] = measured − true
 * displacement (docs/MODEL.md §6), for the solver's DOFs; meas and em may be NULL,
 * and are not written without a solver. Allocates nothing. Returns NS_OK, or
 * NS_EINVAL with d->err naming the channel and the time when a beam misses its
 * mirror (or the optics fail otherwise). */
int ns_sensors_read(const ns_model* m, ns_data* d, double* ML, double* meas, double* em);

/* ---- servo (servo.c, docs/MODEL.md §4.5) ---- */

/* The servo's error e = reference − measured for every axis (m, m, rad) at the
 * state in d (after ns_data_set_state): measured from the displacement solver
 * (interferometer readings) or the true operating-point pose. Allocates
 * nothing. Returns NS_OK, or the sensors' error with d->err filled. */
int ns_servo_error(const ns_model* m, ns_data* d, double e[3]);

/* Continuous controller: from its states xs (NS_SERVO_STATES per axis) and
 * the error at the state in d, writes the command into d->servo_u and, when
 * xsdot is not NULL, the states' derivatives. Returns as ns_servo_error. */
int ns_servo_continuous(const ns_model* m, ns_data* d, const double* xs, double* xsdot);

/* Sampled controller: one update at the state in d (period T_s = 1/rate):
 * measures e, advances ∫e and the filter (backward Euler) and sets the held
 * command d->servo_u. Returns as ns_servo_error. */
int ns_servo_sample(const ns_model* m, ns_data* d);

/* Controller states at the start of a run, at the state in d: integrators
 * zero, derivative filters at the current error (no derivative kick). Writes
 * the continuous states into xs (may be NULL) and the sampled ones into d. */
int ns_servo_start(const ns_model* m, ns_data* d, double* xs);

/* NS_ESOLVER with "servo unstable on axis y at t = …" when |e| of an axis is
 * beyond its bound (docs/SERVO.md: the divergence criterion), else NS_OK. */
int ns_servo_check(const ns_model* m, ns_data* d, const double e[3]);

/* Evaluates element k's report at the state in d (after ns_data_set_state). */
void ns_element_report_at(const ns_model* m, ns_data* d, int k, ns_element_report* r);

#endif
