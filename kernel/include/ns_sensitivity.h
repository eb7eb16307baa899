/* Forward parametric sensitivities of a transient run (docs/SENSITIVITY.md):
 * CVODES integrates s_k = ∂x/∂p_k beside the state (staggered corrector),
 * from the equilibrium's ∂x0/∂p_k, and the run records ∂e/∂p_k of every
 * error signal. A parameter p_k moves one or more model fields ("targets")
 * along fixed weights: field = nominal + weight·(p_k − p_k,nominal). */
#ifndef NS_SENSITIVITY_H
#define NS_SENSITIVITY_H

#include "ns_data.h"
#include "ns_model.h"
#include "ns_recording.h"
#include "ns_transient.h"

#define NS_SENS_TARGETS_MAX 32 /* fields one parameter may move */
#define NS_SENS_PARAMS_MAX 32  /* parameters of one run */

/* One model field a parameter moves: the descriptor (ns_sens_kind_name), the
 * object (marker, body or element index) and the component; weight is
 * ∂field/∂p; nominal is the field's value when the target was resolved. */
typedef struct ns_sens_target {
  int kind, index, comp;
  double weight, nominal;
} ns_sens_target;

/* A parameter: its name (for messages), its typical magnitude pbar (> 0:
 * the sensitivity's tolerances are the state's divided by it, and the
 * difference increments scale with it) and its targets. */
typedef struct ns_sens_param {
  char name[2 * NS_NAME_MAX];
  double pbar;
  int ntarget;
  ns_sens_target target[NS_SENS_TARGETS_MAX];
} ns_sens_param;

/* The field kinds a target can address, by name: "marker.p" (a marker's
 * offset on its body, comp 0..2, m; markers of actuators, bushings and
 * pads), "body.mass" (kg), "pad.load.a" (Richards scale, N), "pad.load.k0"
 * (linear stiffness, N/m), "pad.c" (squeeze-film damping, N·s/m), "pad.P0"
 * (preload, N), "pad.h0" (design gap, m), "bushing.K" and "bushing.C"
 * (comp 0..35, row-major), "surface.amp" (the amplitude factor of a
 * surface's flatness map, 1 as built; surfaces with pads only). Returns the
 * number of kinds; ns_sens_kind_name(i) names kind i (NULL out of range). */
int ns_sens_kind_count(void);
const char* ns_sens_kind_name(int kind);

/* Resolves a target on compiled model m: kind by name, the object by name
 * (a marker, a body, or an element of the kind's element kind), component
 * comp, weight finite. Records the field's nominal value. Returns NS_OK, or
 * NS_EINVAL with err naming what is wrong and what was expected (the kinds,
 * the component range, why a field cannot be moved during a run). */
int ns_sens_target_resolve(const ns_model* m, const char* kind, const char* object, int comp, double weight,
                           ns_sens_target* out, ns_error* err);

/* Moves every target of p to nominal + weight·delta and refreshes what is
 * derived from it (delta = 0 restores the nominal values exactly). The model
 * must not be shared with a run in another thread meanwhile. */
void ns_sens_perturb(ns_model* m, const ns_sens_param* p, double delta);

/* Checks that the model's settings support sensitivities: a CVODES
 * integrator (BDF dense/KLU or Adams, not ARKODE's ERK) and no sampled servo
 * (its held command is not a state). NS_OK or NS_EINVAL with err saying so. */
int ns_sens_check(const ns_model* m, ns_error* err);

/* ∂x0/∂p_k at the static equilibrium x0 (ns_equilibrium's solution) for
 * every parameter, by the implicit-function theorem on the force balance of
 * the free position DOFs: ∂q/∂p = −(∂r/∂q)⁻¹ ∂r/∂p (both by central
 * differences); velocities zero, the held axes fixed, the continuous servo's
 * controller states by differencing its start. s0 is np × nstate. Returns
 * NS_OK or a negative status with d->err filled (a singular balance). */
int ns_sens_initial(ns_model* m, ns_data* d, const double* x0, int np, const ns_sens_param* P, double* s0);

/* The error signals whose sensitivities a run records: the 6 motion errors
 * e_x … e_thz, then the solver's measurement errors (m->solver.n of them,
 * in the solver's DOF order). */
int ns_sens_nsignal(const ns_model* m);

/* The transient run with sensitivities: ns_sens_check, ns_sens_initial,
 * then ns_simulate with CVODES forward sensitivities (CV_STAGGERED,
 * right-hand sides by central differences along (s_k, e_k) through
 * ns_sens_perturb; the steps are the state's: the sensitivities' local
 * errors are not in the error test unless m->settings.sens_error_control,
 * docs/SENSITIVITY.md says when they must be; their corrector's and error
 * test's weights are the state's tolerances divided by pbar).
 * Fills rec and st as ns_simulate does, and de[(i·np + k)·nsig + j] =
 * ∂(signal j)/∂p_k at sample i (de holds rec->cap · np · nsig values;
 * nsig = ns_sens_nsignal). The model's fields are at their nominal values
 * on return. Returns as ns_simulate. */
int ns_sens_simulate(ns_model* m, ns_data* d, const double* x0, int np, const ns_sens_param* P, ns_recording* rec,
                     ns_run_stats* st, double* de);

#endif
