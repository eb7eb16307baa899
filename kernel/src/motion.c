/* Motion errors of the operating point in the metrology frame (docs/MODEL.md §6, §8). */
#include "ns_measure.h"

/* world pose of a marker with its body at the ideal (nominal + trajectory) pose */
static void ideal_pose(const ns_model* m, const ns_data* d, int body, const ns_pose* T, ns_pose* out)
{
  ns_pose B;
  ns_pose_identity(&B);
  if (body != NS_GROUND) {
    const ns_body* b = &m->body[body];
    ns_v3_copy(B.p, b->r0);
    if (b->rides & NS_RIDES_X) B.p[0] += d->s[0];
    if (b->rides & NS_RIDES_Y) B.p[1] += d->s[1];
  }
  ns_pose_mul(out, &B, T);
}

void ns_motion_errors(const ns_model* m, const ns_data* d, double e[6])
{
  if (m->op_marker < 0) {
    for (int i = 0; i < 6; i++) e[i] = NAN;
    return;
  }
  const ns_marker* op = &m->marker[m->op_marker];
  ns_pose id;
  ns_pose_identity(&id);
  ns_pose opW, metW, opI, metI, rel, relI;
  ns_pose_mul(&opW, &ns_body_state_of(d, op->body)->T, &op->T);
  metW = ns_body_state_of(d, m->metrology_body)->T;
  ideal_pose(m, d, op->body, &op->T, &opI);
  ideal_pose(m, d, m->metrology_body, &id, &metI);
  ns_pose_invmul(&rel, &metW, &opW);
  ns_pose_invmul(&relI, &metI, &opI);
  ns_v3_sub(e, rel.p, relI.p);
  double dR[9];
  ns_m3_mult(dR, rel.R, relI.R);
  ns_rotvec_from_R(e + 3, dR);
}
