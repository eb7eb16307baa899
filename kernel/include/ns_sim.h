/* The simulation procedure in one include (docs/MODEL.md §5): each concept has
 * its own header. */
#ifndef NS_SIM_H
#define NS_SIM_H

#include "ns_data.h"        /* one run's state: poses, forces */
#include "ns_element.h"     /* force elements, their reports */
#include "ns_equilibrium.h" /* the static equilibrium */
#include "ns_measure.h"     /* motion errors, true displacement, sensor readings */
#include "ns_model.h"       /* the compiled model and its builders */
#include "ns_recording.h"   /* the recorded samples */
#include "ns_servo.h"       /* the servo, also at run time */
#include "ns_transient.h"   /* the transient run */

#endif
