/* What the metrology sees at a state (docs/MODEL.md §6, §8): the operating point's
 * motion errors and true displacement in the metrology frame, the sensors' readings. */
#ifndef NS_MEASURE_H
#define NS_MEASURE_H

#include "ns_data.h"
#include "ns_model.h"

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

#endif
