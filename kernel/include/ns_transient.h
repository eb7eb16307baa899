/* The transient run (docs/MODEL.md §5): a selectable SUNDIALS integrator from the
 * equilibrium to the trajectory's end, into a recording. */
#ifndef NS_TRANSIENT_H
#define NS_TRANSIENT_H

#include "ns_data.h"
#include "ns_model.h"
#include "ns_recording.h"

/* Solver statistics of one transient run. */
typedef struct ns_run_stats {
  long steps, rhs_evals, jac_evals, jac_rhs_evals /* RHS evaluations inside FD Jacobians */, lin_setups, nonlin_iters, err_test_fails, conv_fails, root_evals;
  double last_step_s, wall_s;
} ns_run_stats;

/* Integrates from state x0 at t = 0 (normally the equilibrium) to the end of
 * the trajectory, filling rec (rec->n is the number of samples written, also
 * on failure) and st. Stops at every trajectory breakpoint; touch-down is
 * located by root finding. On failure d->err names the flag, the time, the
 * step size and the element with the largest contribution. */
int ns_simulate(const ns_model* m, ns_data* d, const double* x0, ns_recording* rec, ns_run_stats* st);

#endif
