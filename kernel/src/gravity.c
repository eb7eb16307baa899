/* Gravity: m g at a body's CoM (docs/MODEL.md §2.4); the reaction goes to the ground. */
#include <string.h>

#include "ns_elements.h"

static const double G_W[3] = {0.0, 0.0, -NS_G_STANDARD};

/* gravity: m g at the CoM */
static int gravity_force(const ns_model* m, ns_data* d, const ns_element* e)
{
  double f[3];
  ns_v3_scale(f, G_W, m->body[e->a].mass_kg);
  ns_apply_force(m, d, e->a, f, d->bs[e->a].T.p);
  return 0;
}

static void gravity_report(const ns_model* m, const ns_data* d, const ns_element* e, ns_element_report* r)
{
  (void)d;
  r->gap_m = r->stiffness_Npm = NAN;
  r->force_N = m->body[e->a].mass_kg * G_W[2];
  memset(r->wrench_A, 0, sizeof r->wrench_A);
  r->wrench_A[2] = r->force_N;
}

const ns_element_ops ns_gravity_ops = {
    .kind = "gravity",
    .force = gravity_force,
    .report = gravity_report,
};
