/* The static equilibrium (docs/MODEL.md §5.3), solved with KINSOL. */
#ifndef NS_EQUILIBRIUM_H
#define NS_EQUILIBRIUM_H

#include "ns_data.h"
#include "ns_model.h"

typedef struct ns_eq_report {
  double residual_N; /* max |ΣF| (N) and |ΣM| (N·m) over the solved equations */
  double hold_N[2];  /* motor holding force along x and y (summed over movers) */
  long iterations, fevals;
} ns_eq_report;

/* Solves the static equilibrium (§5.3): velocities zero, ground and trajectory
 * at rest, each actuated axis held at its reference. Writes the state into
 * x (nstate values) and the report; leaves d at the solution. */
int ns_equilibrium(const ns_model* m, ns_data* d, double* x, ns_eq_report* rep);

/* The position DOFs the equilibrium holds: held[6 i + k] = 1 when DOF k of
 * body i is held by its motors (6 · nbody values). */
void ns_equilibrium_held(const ns_model* m, unsigned char* held);

#endif
