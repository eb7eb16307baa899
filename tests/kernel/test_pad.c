/* The pad kind against analytic forces and moments: a body over a ground
 * plane on one pad at an offset point, at a prescribed height, tilt and
 * vertical velocity. Reference: the Richards law written out here,
 * f = a/(1 + exp(b − c·h/µm))^(1/d), its stiffness, a constant or magnet
 * preload, squeeze damping c·ḣ, the moment arm × force, the guard h − h_min. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "kit.h"
#include "ns_elements.h"
#include "ns_sim.h"

/* orifice_40mm_5bar of the library */
static const double A_N = 212.70, B = -6.723, C = -1.085, D = 5.384;

static double richards(double h, double* k)
{
  double E = exp(B - C * h / 1e-6), f = A_N / pow(1 + E, 1 / D);
  *k = -f * (C / 1e-6) * E / (D * (1 + E)); /* −df/dh, with dE/dh = −(c/µm) E */
  return f;
}

typedef struct pad_case {
  ns_preload_kind preload;
  double z, alpha, zdot; /* body height deviation (m), tilt about x (rad), vertical velocity (m/s) */
} pad_case;

static void run_case(const pad_case* pc)
{
  ns_error err;
  ns_model* m = ns_model_create();
  const double h0 = 8e-6, J[9] = {0.2, 0, 0, 0, 0.3, 0, 0, 0, 0.4}, r0[3] = {0.01, 0.02, 0.05};
  const double c[3] = {0.03, -0.04, -0.05}; /* the pad's point F from the CoM, h0 over the plane at zero deviation */
  int b = ns_model_add_body(m, "slider", 3.0, J, r0, 0, &err);
  const double o[3] = {0, 0, r0[2] + c[2] - h0}, u[3] = {1, 0, 0}, n[3] = {0, 0, 1};
  int sf = ns_model_add_surface(m, "plane", NS_GROUND, o, u, n, &err);
  ns_pose T;
  ns_pose_identity(&T);
  ns_v3_copy(T.p, c);
  ns_pad_params p = {0};
  p.marker = ns_model_add_marker(m, "F", b, &T, &err);
  p.surface = sf, p.h0_m = h0, p.hmin_m = 1e-6, p.c_Nspm = 450.0;
  p.load.kind = NS_LOAD_RICHARDS, p.load.a_N = A_N, p.load.b = B, p.load.c = C, p.load.d = D, p.load.h_unit_m = 1e-6;
  p.preload = pc->preload, p.P0_N = 40.0, p.gm_m = 200e-6;
  int k = ns_add_pad(m, "pad", &p, &err);
  CHECK(k >= 0);
  dwell(m, 0.1);
  CHECK(ns_model_compile(m, &err) == NS_OK);
  ns_data* d = ns_data_create(m);
  double x[12] = {0};
  x[2] = pc->z, x[3] = pc->alpha, x[8] = pc->zdot;
  ns_data_set_state(m, d, 0.0, x);
  CHECK(ns_data_forces(m, d) == 0);

  /* analytic: R = Rx(α), F = r0 + δz + R c, h = F_z − o_z = h0 + δz + (R c − c)_z, ḣ = ż (no rotation
   * rate); cos α − 1 = −2 sin²(α/2) */
  double ca = cos(pc->alpha), sa = sin(pc->alpha), cm1 = -2 * sin(pc->alpha / 2) * sin(pc->alpha / 2);
  double Rc[3] = {c[0], ca * c[1] - sa * c[2], sa * c[1] + ca * c[2]};
  double h = h0 + pc->z + (sa * c[1] + cm1 * c[2]), kr;
  double fair = richards(h, &kr);
  double pre = 0.0, dpre = 0.0;
  if (pc->preload == NS_PRELOAD_CONSTANT) pre = 40.0;
  if (pc->preload == NS_PRELOAD_MAGNET) {
    double q = (h0 + 200e-6) / (h + 200e-6);
    pre = 40.0 * q * q, dpre = -2 * 40.0 * q * q / (h + 200e-6);
  }
  double f = fair - pre - 450.0 * pc->zdot;
  double fv[3] = {0, 0, f}, mo[3];
  ns_v3_cross(mo, Rc, fv);
  CHECK_NEAR(d->force[0], 0.0, 1e-15);
  CHECK_NEAR(d->force[1], 0.0, 1e-15);
  CHECK_REL(d->force[2], f, 1e-12);
  for (int i = 0; i < 3; i++) CHECK_NEAR(d->moment[i], mo[i], 1e-12 * fabs(f));

  ns_element_report r;
  ns_element_report_at(m, d, k, &r);
  CHECK_NEAR(r.gap_m, h, 2e-17); /* the positions (0.05 m) round at 7e-18 m */
  CHECK_REL(r.force_N, f, 1e-12);
  CHECK_REL(r.stiffness_Npm, kr + dpre, 1e-10);
  for (int i = 0; i < 3; i++) CHECK_NEAR(r.wrench_A[3 + i], mo[i], 1e-12 * fabs(f));

  /* the guard: g = h − h_min, and what it watches */
  double g;
  m->element[k].ops->roots(m, d, &m->element[k], &g);
  CHECK_NEAR(g, h - 1e-6, 2e-17);
  ns_guard gd;
  m->element[k].ops->touchdown_guard(m, d, &m->element[k], 0, &gd);
  CHECK(strcmp(gd.quantity, "gap") == 0 && strcmp(gd.limit_name, "h_min") == 0);
  CHECK_NEAR(gd.value, h, 2e-17);
  CHECK(gd.limit == 1e-6);
  printf("pad (preload %d, z %+.1e m, α %+.1e, ż %+.1e m/s): h = %.6f µm, f = %.9g N, k = %.6g N/m\n", (int)pc->preload,
         pc->z, pc->alpha, pc->zdot, h * 1e6, f, r.stiffness_Npm);
  ns_data_free(d);
  ns_model_free(m);
}

/* the equilibrium's touch-down check uses the pad's guard: a 20 kg body
 * (196 N) presses the film below h_min = 7 µm (f(6.5 µm) ≈ 181 N) */
static void test_equilibrium_guard(void)
{
  ns_error err;
  ns_model* m = ns_model_create();
  const double J[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, r0[3] = {0, 0, 8e-6};
  int b = ns_model_add_body(m, "heavy", 20.0, J, r0, 0, &err);
  ns_model_add_element(m, &ns_gravity_ops, "gravity", b, NS_GROUND, NULL, &err);
  const double o[3] = {0, 0, 0}, u[3] = {1, 0, 0}, n[3] = {0, 0, 1};
  int sf = ns_model_add_surface(m, "floor", NS_GROUND, o, u, n, &err);
  ns_pose T;
  ns_pose_identity(&T);
  ns_pad_params p = {0};
  p.marker = ns_model_add_marker(m, "F", b, &T, &err);
  p.surface = sf, p.h0_m = 8e-6, p.hmin_m = 7e-6, p.c_Nspm = 0;
  p.load.kind = NS_LOAD_RICHARDS, p.load.a_N = A_N, p.load.b = B, p.load.c = C, p.load.d = D, p.load.h_unit_m = 1e-6;
  CHECK(ns_add_pad(m, "pad", &p, &err) >= 0);
  /* the other five directions: a soft bushing at the CoM */
  ns_bushing_params bp = {0};
  bp.marker_a = ns_model_add_marker(m, "Ba", b, &T, &err);
  bp.marker_b = ns_model_add_marker(m, "Bg", NS_GROUND, &T, &err);
  for (int i = 0; i < 6; i++) bp.K[7 * i] = i == 2 ? 0.0 : 1e4;
  CHECK(ns_add_bushing(m, "restraint", &bp, &err) >= 0);
  dwell(m, 0.1);
  CHECK(ns_model_compile(m, &err) == NS_OK);
  ns_data* d = ns_data_create(m);
  double x[12];
  ns_eq_report rep;
  int rc = ns_equilibrium(m, d, x, &rep);
  CHECK(rc == NS_ETOUCHDOWN);
  CHECK_MSG(strstr(d->err.msg, "bearing touch-down in the static equilibrium: pad 'pad' gap") &&
                strstr(d->err.msg, "µm ≤ h_min 7 µm"),
            "%s", d->err.msg);
  printf("equilibrium guard: %s\n", d->err.msg);
  ns_data_free(d);
  ns_model_free(m);
}

int main(void)
{
  const pad_case cases[] = {
      {NS_PRELOAD_NONE, 0.0, 0.0, 0.0},
      {NS_PRELOAD_CONSTANT, -1.5e-6, 0.0, 0.0},
      {NS_PRELOAD_MAGNET, 0.7e-6, 2e-5, 0.0},
      {NS_PRELOAD_CONSTANT, 0.3e-6, -1e-5, 2e-4},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) run_case(&cases[i]);
  test_equilibrium_guard();
  CHECK_DONE();
}
