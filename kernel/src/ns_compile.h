/* The kernel's compile steps, inside the kernel only (not installed): the
 * parts of ns_model_compile that live in the files of their concern. */
#ifndef NS_COMPILE_H
#define NS_COMPILE_H

#include "ns_model.h"

/* The sensor part of ns_model_compile (sensors.c): L_0 of every channel, the
 * layout and the solver's S at the nominal pose. Returns NS_OK, or NS_EINVAL
 * (NS_ENOMEM) with err's message beginning "sensors: ". */
int ns_model_compile_sensors(ns_model* m, ns_error* err);

/* The checks of a servo that need nothing but the servo (servo.c; used by
 * ns_model_set_servo and ns_model_compile_servo): a known mode and source, a
 * positive finite rate in sampled mode, at most NS_SERVO_NOTCH_MAX valid
 * notches below the servo's Nyquist frequency, at least one axis controlled.
 * Returns NS_OK or NS_EINVAL with err naming the axis. */
int ns_servo_check_spec(const ns_servo* sv, ns_error* err);

/* The servo part of ns_model_compile (servo.c): checks the servo, the motors
 * of every controlled axis, the measurement and the rate, fills each axis's
 * plant and (bandwidth given) its gains, appends the controller states and
 * (continuous mode) its command step. Idempotent on the same model (it is run
 * again when the trajectory or the servo is replaced). Returns NS_OK or NS_EINVAL. */
int ns_model_compile_servo(ns_model* m, ns_error* err);

/* Appends a step before the element loop (compile time; ns_step_fn).
 * NS_EINVAL when NS_STEP_MAX are already there. */
int ns_model_add_step(ns_model* m, ns_step_fn step, ns_error* err);

#endif
