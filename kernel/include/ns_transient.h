/* The transient run (docs/MODEL.md §5): a selectable SUNDIALS integrator from the
 * equilibrium to the trajectory's end, into a recording. */
#ifndef NS_TRANSIENT_H
#define NS_TRANSIENT_H

#include "ns_data.h"
#include "ns_model.h"
#include "ns_recording.h"

/* Solver statistics of one transient run. */
typedef struct ns_run_stats {
  long steps, rhs_evals, jac_evals, jac_rhs_evals /* RHS evaluations inside FD Jacobians */, lin_setups, nonlin_iters,
      err_test_fails, conv_fails, root_evals;
  long sens_rhs_evals; /* RHS evaluations in the sensitivities' right-hand sides and signals (ns_sens_simulate) */
  double last_step_s, wall_s;
} ns_run_stats;

/* Integrates from state x0 at t = 0 (normally the equilibrium) to the end of
 * the trajectory, filling rec (rec->n is the number of samples written, also
 * on failure) and st. Stops at every trajectory breakpoint; touch-down is
 * located by root finding. On failure d->err names the flag, the time, the
 * step size and the element with the largest contribution. */
int ns_simulate(const ns_model* m, ns_data* d, const double* x0, ns_recording* rec, ns_run_stats* st);

/* Hooks into a CVODES run (the forward sensitivities, sensitivity.c), each
 * given the integrator's memory (CVODES's void*): init once the integrator is
 * set up (y: the state vector, an N_Vector to clone; newton: 1 under BDF,
 * 0 under Adams' fixed-point iteration); before_reinit and after_reinit
 * around every restart at t (breakpoints); sample after sample i at (t, x)
 * was recorded. Each returns 0 or a negative status with d->err filled,
 * which ends the run. */
typedef struct ns_transient_hook {
  void* user;
  int (*init)(void* user, void* cvode_mem, void* y, int newton);
  int (*before_reinit)(void* user, void* cvode_mem, double t);
  int (*after_reinit)(void* user, void* cvode_mem, double t);
  int (*sample)(void* user, void* cvode_mem, int i, double t, const double* x);
} ns_transient_hook;

/* ns_simulate with hook (NULL: ns_simulate). A hook needs a CVODES
 * integrator: under ARKODE's ERK it fails with NS_EINVAL. */
int ns_simulate_hooked(const ns_model* m, ns_data* d, const double* x0, ns_recording* rec, ns_run_stats* st,
                       const ns_transient_hook* hook);

/* The hook's user pointer of the run whose CVODES user data is
 * cvode_user_data (what CVODES passes to a callback such as the sensitivity
 * right-hand side). */
void* ns_transient_hook_user(void* cvode_user_data);

/* An explicit Runge–Kutta pair: stages s, order q of the solution b, order p
 * of the embedded solution d = b − e (e: the error weights), abscissae c,
 * strictly lower triangular A row-major (A[s·i + j]). */
#define NS_RK_STAGES_MAX 16
typedef struct ns_rk_table {
  int stages, q, p;
  const double *c, *A, *b, *e;
} ns_rk_table;

/* The pair of the NS_ERK8 integrator (erk8.c): Dormand–Prince 8 with its
 * order-5 embedding, 12 stages. Static, never NULL. */
const ns_rk_table* ns_erk8_table(void);

/* The typical magnitude of state j (m, rad, m/s, rad/s; the servo's
 * controller states nm-scale), the floor of difference increments. */
double ns_state_scale(const ns_model* m, int j);

#endif
