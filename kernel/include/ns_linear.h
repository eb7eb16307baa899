/* Linear analysis at the static equilibrium (docs/MODEL.md §7): the linearized
 * system M q̈ + C q̇ + K q = B u, its modes and its frequency responses. */
#ifndef NS_LINEAR_H
#define NS_LINEAR_H

#include "ns_data.h"
#include "ns_element.h"
#include "ns_model.h"

/* The generalized coordinates: per body q = (δr (3, W), θ (3, Cardan)), in
 * body order; NS_LINEAR_DOFS per body. */
#define NS_LINEAR_DOFS 6

/* Steps of the central differences, and whether analytic Jacobians are used. */
typedef struct ns_linear_opts {
  double step_pos_m, step_ang_rad; /* position steps (default 1e-9 m, 1e-9 rad) */
  double step_vel_mps,
      step_omega_radps; /* velocity steps (default 1e-6 m/s, 1e-6 rad/s: the forces are linear in the rates) */
  int richardson;       /* 1 (default): Richardson-extrapolated, O(h⁴) */
  /* 1: an element whose kind has an analytic Jacobian (ns_element_ops.jacobian:
   * pads, bushings) takes it, and is left out of the differences; 0 (the
   * default): differences for every element */
  int analytic;
} ns_linear_opts;

/* The linearized model. Matrices are row-major. M, C, K and inputs are in the
 * coordinates q (δr, θ): with E(θ0) the map ω = E θ̇ at the linearization
 * point, the rotational rows are premultiplied by Eᵀ and the velocity columns
 * by E, so that the equations are exact to first order also at a tilted
 * equilibrium (E = I at θ0 = 0). */
typedef struct ns_linear {
  int nbody, nq, nx; /* nq = 6·nbody, nx = 12·nbody (the state) */
  double* x0;        /* nx: the linearization state */
  double* M;         /* nq×nq: Eᵀ blockdiag(m I, J) E, symmetric positive definite */
  double* C;         /* nq×nq: −∂F/∂q̇ */
  double* K;         /* nq×nq: −∂F/∂q (not symmetric in general: follower and preload terms) */
  double* A;         /* nx×nx: ∂f/∂x of ẋ = f(x) in the state's own coordinates */
  double* Y;         /* 6×nq: operating point's motion errors (e_x … e_θz, docs/MODEL.md §6) per q */
  double asymmetry;  /* max|K − Kᵀ| / max|K| */
  int analytic;      /* number of elements whose Jacobian was analytic */
} ns_linear;

/* Fills opts with the defaults. */
void ns_linear_opts_default(ns_linear_opts* opts);

/* Linearizes the model at state x0 (normally the static equilibrium of
 * ns_equilibrium) with the trajectory and the ground at rest, open loop
 * (the motors are force sources: an actuated axis has no stiffness). opts
 * may be NULL (defaults). Allocates lin's arrays (free with
 * ns_linear_free, also after a failure). Returns NS_OK, or a negative
 * status with d->err filled. d is left at x0. */
int ns_linearize(const ns_model* m, ns_data* d, const double* x0, const ns_linear_opts* opts, ns_linear* lin);

/* Frees lin's arrays (safe on a zeroed or already-freed ns_linear). */
void ns_linear_free(ns_linear* lin);

/* The generalized input (nq values, in lin's coordinates) of a unit force
 * along f_dir (W) at world point p applied to body `body` and, with the
 * opposite sign at the same point, to body `react` (either may be
 * NS_GROUND: nothing). Uses the poses in d (call after ns_linearize). */
void ns_linear_point_force(const ns_model* m, const ns_data* d, const ns_linear* lin, int body, int react,
                           const double p[3], const double f_dir[3], double* b);

/* The generalized input of a unit force of actuator element k (its acting
 * point and direction at the linearization state). NS_EINVAL unless k is an
 * actuator. */
int ns_linear_actuator_input(const ns_model* m, ns_data* d, const ns_linear* lin, int k, double* b, ns_error* err);

enum { NS_MODE_RIGID = 0, NS_MODE_ELASTIC = 1 };

/* One mode: undamped from K φ = ω² M φ (K symmetrized), damped from the
 * eigenvalue λ of A whose mode shape matches φ best (MAC). */
typedef struct ns_mode {
  int kind;             /* NS_MODE_RIGID or NS_MODE_ELASTIC */
  double undamped_hz;   /* √(ω²)/2π (0 for rigid modes) */
  double natural_hz;    /* |λ|/2π of the matched eigenvalue of A */
  double damped_hz;     /* |Im λ|/2π */
  double damping_ratio; /* −Re λ/|λ|; for an overdamped match, φᵀCφ/(2ω φᵀMφ) */
  double lambda_re, lambda_im;
  double mac;     /* mass-weighted MAC of φ with the eigenvector of λ */
  int overdamped; /* 1 when the matched eigenvalue of A is real */
  int axis;       /* rigid: 0 = x, 1 = y motion axis (from its motors), −1 otherwise */
  int body, dof;  /* the coordinate with the largest kinetic-energy fraction */
} ns_mode;

/* The modes of a linearized model, sorted: rigid modes (motion axes first),
 * then elastic modes by undamped frequency. shape and energy are n×nq: the
 * undamped shape normalized to a largest component of +1, and each
 * coordinate's fraction of the mode's kinetic energy (φᵢ (Mφ)ᵢ / φᵀMφ, sums
 * to 1). eig_re/eig_im: all nx eigenvalues of A (rad/s). */
typedef struct ns_modes {
  int n, nq, nx, nrigid;
  ns_mode* mode;
  double* shape;
  double* energy;
  double* eig_re;
  double* eig_im;
} ns_modes;

/* Computes the modes of lin. rigid_tol: ω² below rigid_tol·max|ω²| is a
 * rigid-body mode (≤ 0: default 1e-10). Allocates out's arrays (free with
 * ns_modes_free, also after a failure). Returns NS_OK, or NS_ESOLVER (LAPACK
 * failure) / NS_ENOMEM with err filled. */
int ns_modes_compute(const ns_model* m, ns_data* d, const ns_linear* lin, double rigid_tol, ns_modes* out,
                     ns_error* err);

/* Frees out's arrays (safe on a zeroed ns_modes). */
void ns_modes_free(ns_modes* out);

/* Frequency responses H(f) = Y (−ω² M + iω C + K)⁻¹ b for an input b (nq)
 * and an output map Y (nout×nq, row-major; lin->Y for the operating point's
 * motion), at nf frequencies f_hz (ω = 2π f). Writes re and im (nf×nout,
 * per frequency the nout outputs). Returns NS_OK, or NS_EINVAL with err
 * filled when the dynamic stiffness is singular (f = 0 with rigid-body
 * modes), NS_ENOMEM. */
int ns_frf(const ns_linear* lin, const double* b, const double* Y, int nout, const double* f_hz, int nf, double* re,
           double* im, ns_error* err);

/* "x", "y", "z", "thx", "thy", "thz" for coordinate k of a body (0..5). */
const char* ns_linear_dof_name(int k);

#endif
