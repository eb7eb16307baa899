/* The integrators' vector arithmetic on the serial N_Vector (nvector.c). */
#ifndef NS_NVECTOR_H
#define NS_NVECTOR_H

#include <sundials/sundials_nvector.h>

/* Replaces the arithmetic operations of serial vector v (N_VNew_Serial;
 * after N_VEnableFusedOps_Serial, which it would undo) by the kernel's own
 * loops, bit for bit the serial ones' results; the vectors cloned from v
 * afterwards (an integrator's) inherit them. */
void ns_nvector_fast_ops(N_Vector v);

#endif
