/* Model-building helpers shared by the kernel tests (after check.h). */
#ifndef NS_TEST_KIT_H
#define NS_TEST_KIT_H

#include "check.h"
#include "ns_model.h"

/* R = rotation by t about the unit axis a (Rodrigues), row-major */
static inline void kit_rot(double* R, const double* a, double t)
{
  double c = cos(t), s = sin(t), v = 1 - c;
  R[0] = c + a[0] * a[0] * v;
  R[1] = a[0] * a[1] * v - a[2] * s;
  R[2] = a[0] * a[2] * v + a[1] * s;
  R[3] = a[1] * a[0] * v + a[2] * s;
  R[4] = c + a[1] * a[1] * v;
  R[5] = a[1] * a[2] * v - a[0] * s;
  R[6] = a[2] * a[0] * v - a[1] * s;
  R[7] = a[2] * a[1] * v + a[0] * s;
  R[8] = c + a[2] * a[2] * v;
}

/* a trajectory of one dwell of T seconds */
static inline void dwell(ns_model* m, double T)
{
  ns_segment s = {0};
  s.kind = NS_SEG_DWELL;
  s.duration_s = T;
  ns_error err;
  CHECK(ns_trajectory_build(&m->traj, &s, 1, 0.0, &err) == NS_OK);
}

/* a marker at (x, y, z) of body's frame, axes parallel to it; its index */
static inline int marker_at(ns_model* m, const char* name, int body, double x, double y, double z)
{
  ns_pose T;
  ns_pose_identity(&T);
  ns_v3_set(T.p, x, y, z);
  ns_error err;
  return ns_model_add_marker(m, name, body, &T, &err);
}

#endif
