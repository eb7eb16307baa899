/* Force elements behind an ops table: one file per kind (pad.c, bushing.c,
 * actuator.c, gravity.c), each exporting its ops and a constructor. */
#ifndef NS_ELEMENT_H
#define NS_ELEMENT_H

#include "ns_data.h"
#include "ns_model.h"

/* What an element reports at a state (equilibrium report, dumps, tests). */
typedef struct ns_element_report {
  double gap_m;         /* pads: current gap h; NaN otherwise */
  double force_N;       /* scalar force along the element's line (pads, actuators) */
  double stiffness_Npm; /* pads: −d(f_air − f_pre)/dh at the gap; NaN otherwise */
  double wrench_A[6];   /* force (W) and moment about A's CoM (W) applied to A */
} ns_element_report;

typedef struct ns_element_ops {
  const char* kind;
  /* Adds the element's wrench to d->force/d->moment of bodies a and b, using
   * the poses in d. Returns 0, or a negative status with d->err filled. */
  int (*force)(const ns_model* m, const ns_element* e, ns_data* d);
  /* Optional: number of root functions (touch-down guards) and their values
   * (g < 0 means the guarded limit is crossed). */
  int nroot;
  void (*roots)(const ns_model* m, const ns_element* e, const ns_data* d, double* g);
  /* Optional: fills r (fields that do not apply are NaN). */
  void (*report)(const ns_model* m, const ns_element* e, const ns_data* d, ns_element_report* r);
  void (*free)(void* p);
  /* Optional: called once by ns_model_compile, when the trajectory and every
   * body are known (e.g. to tabulate what depends only on them). */
  int (*prepare)(const ns_model* m, ns_element* e, ns_error* err);
} ns_element_ops;

/* Applies force f (W) at world point x to body `body` (ground: ignored) and
 * adds |f|₁ to the current element's contribution magnitude. */
void ns_apply_force(const ns_model* m, ns_data* d, int body, const double f[3], const double x[3]);

/* Applies a pure moment mo (W) to body `body`. */
void ns_apply_moment(ns_data* d, int body, const double mo[3]);

#endif
