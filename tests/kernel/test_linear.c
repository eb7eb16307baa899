/* Validation of the linear analysis against analytic results: 1-DOF and
 * 2-DOF pad-mass systems, a free body's six rigid modes, a Richards pad's
 * stiffness, the static compliance, A against ns_rhs, and a free decay. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "kit.h"
#include "ns_elements.h"
#include "ns_linear.h"
#include "ns_sim.h"

static const double J1[9] = {0.2, 0, 0, 0, 0.3, 0, 0, 0, 0.4};

/* a vertical pad from body a's point (x, y, z in a's frame) onto a z-up
 * surface of body b (origin in b's frame) */
static void vpad(ns_model* m, const char* name, int a, const double pa[3], int b, const double ob[3],
                 const ns_load_model* L, double c, double h0)
{
  ns_error err;
  char sn[64];
  snprintf(sn, sizeof sn, "%s_surface", name);
  double u[3] = {1, 0, 0}, n[3] = {0, 0, 1};
  int sf = ns_model_add_surface(m, sn, b, ob, u, n, &err);
  ns_pad_params p = {0};
  p.marker = marker_at(m, name, a, pa[0], pa[1], pa[2]);
  p.surface = sf, p.h0_m = h0, p.hmin_m = 0.5e-6, p.c_Nspm = c, p.load = *L;
  CHECK(ns_add_pad(m, name, &p, &err) >= 0);
}

/* the equilibrium, its failure message printed */
static int equilibrium(const ns_model* m, ns_data* d, double* x)
{
  ns_eq_report rep;
  int rc = ns_equilibrium(m, d, x, &rep);
  if (rc) fprintf(stderr, "equilibrium: %s\n", d->err.msg);
  return rc;
}

/* a diagonal bushing between body a and b (NS_GROUND) at a's CoM, for the
 * directions the pads leave free (the equilibrium solves every free DOF) */
static void restraint(ns_model* m, const char* name, int a, int b, const double k[6])
{
  ns_error err;
  char na[64], nb[64];
  snprintf(na, sizeof na, "%s_a", name), snprintf(nb, sizeof nb, "%s_b", name);
  const double* r = m->body[a].r0;
  const double* o = b == NS_GROUND ? NULL : m->body[b].r0;
  ns_bushing_params bp = {0};
  bp.marker_a = marker_at(m, na, a, 0, 0, 0);
  bp.marker_b = marker_at(m, nb, b, r[0] - (o ? o[0] : 0), r[1] - (o ? o[1] : 0), r[2] - (o ? o[2] : 0));
  for (int i = 0; i < 6; i++) bp.K[7 * i] = k[i];
  CHECK(ns_add_bushing(m, name, &bp, &err) >= 0);
}

static ns_load_model linear_load(double k, double hr)
{
  ns_load_model L;
  memset(&L, 0, sizeof L);
  L.kind = NS_LOAD_LINEAR, L.k0_Npm = k, L.hr_m = hr, L.f0_N = 0.0;
  return L;
}

static void linearize_modes(ns_model* m, const double* x0, ns_linear* lin, ns_modes* md)
{
  ns_data* d = ns_data_create(m);
  int rc = ns_linearize(m, d, x0, NULL, lin);
  CHECK(rc == NS_OK);
  if (rc) fprintf(stderr, "%s\n", d->err.msg);
  ns_error err;
  rc = ns_modes_compute(m, d, lin, 0, md, &err);
  CHECK(rc == NS_OK);
  if (rc) fprintf(stderr, "%s\n", err.msg);
  ns_data_free(d);
}

/* 1-DOF: mass m on one pad k with damping c under its CoM (the other five
 * DOFs free). Reference: ω = √(k/m), ζ = c/(2√(km)), λ = −ζω ± iω√(1 − ζ²);
 * 1e-9 relative. */
static void test_one_dof(void)
{
  ns_error err;
  ns_model* m = ns_model_create();
  const double mass = 10.0, k = 1e8, c = 2000.0, h0 = 10e-6;
  double r0[3] = {0, 0, h0}, o[3] = {0, 0, 0}, pa[3] = {0, 0, 0};
  int b = ns_model_add_body(m, "mass", mass, J1, r0, 0, &err);
  ns_load_model L = linear_load(k, h0);
  vpad(m, "pad", b, pa, NS_GROUND, o, &L, c, h0);
  dwell(m, 0.1);
  CHECK(ns_model_compile(m, &err) == NS_OK);
  double x0[12] = {0};
  ns_linear lin;
  ns_modes md;
  linearize_modes(m, x0, &lin, &md);
  const double w = sqrt(k / mass), z = c / (2 * sqrt(k * mass));
  CHECK(md.nrigid == 5);
  const ns_mode* e = &md.mode[5];
  CHECK(e->kind == NS_MODE_ELASTIC);
  CHECK_REL(e->undamped_hz, w / (2 * NS_PI), 1e-9);
  CHECK_REL(e->natural_hz, w / (2 * NS_PI), 1e-9);
  CHECK_REL(e->damping_ratio, z, 1e-9);
  CHECK_REL(e->damped_hz, w * sqrt(1 - z * z) / (2 * NS_PI), 1e-9);
  CHECK(e->body == 0 && e->dof == 2);
  CHECK_REL(md.energy[(size_t)5 * 6 + 2], 1.0, 1e-12);
  printf("1-DOF: f = %.12g Hz (analytic %.12g), zeta = %.12g (analytic %.12g)\n", e->undamped_hz, w / (2 * NS_PI),
         e->damping_ratio, z);
  ns_modes_free(&md);
  ns_linear_free(&lin);
  ns_model_free(m);
}

/* 2-DOF: ground —k1— m1 —k2— m2 along z. Reference: ω² are the roots of
 * det(K − ω² M) = 0, ω² = (a ± √(a² − 4 k1 k2/(m1 m2)))/2 with
 * a = (k1 + k2)/m1 + k2/m2; 1e-9 relative. */
static void test_two_dof(void)
{
  ns_error err;
  ns_model* m = ns_model_create();
  const double m1 = 20.0, m2 = 5.0, k1 = 2e8, k2 = 5e7, h0 = 10e-6;
  double r1[3] = {0, 0, h0}, r2[3] = {0, 0, 2 * h0}, o[3] = {0, 0, 0}, pa[3] = {0, 0, 0};
  int b1 = ns_model_add_body(m, "m1", m1, J1, r1, 0, &err);
  int b2 = ns_model_add_body(m, "m2", m2, J1, r2, 0, &err);
  ns_load_model L1 = linear_load(k1, h0), L2 = linear_load(k2, h0);
  vpad(m, "pad1", b1, pa, NS_GROUND, o, &L1, 0.0, h0);
  vpad(m, "pad2", b2, pa, b1, o, &L2, 0.0, h0);
  dwell(m, 0.1);
  CHECK(ns_model_compile(m, &err) == NS_OK);
  double x0[24] = {0};
  ns_linear lin;
  ns_modes md;
  linearize_modes(m, x0, &lin, &md);
  double a = (k1 + k2) / m1 + k2 / m2, disc = sqrt(a * a - 4 * k1 * k2 / (m1 * m2));
  double f1 = sqrt((a - disc) / 2) / (2 * NS_PI), f2 = sqrt((a + disc) / 2) / (2 * NS_PI);
  CHECK(md.nrigid == 10);
  CHECK_REL(md.mode[10].undamped_hz, f1, 1e-9);
  CHECK_REL(md.mode[11].undamped_hz, f2, 1e-9);
  CHECK_REL(md.mode[10].natural_hz, f1, 1e-9);
  CHECK_REL(md.mode[11].natural_hz, f2, 1e-9);
  printf("2-DOF: f = %.12g, %.12g Hz (analytic %.12g, %.12g)\n", md.mode[10].undamped_hz, md.mode[11].undamped_hz, f1,
         f2);
  ns_modes_free(&md);
  ns_linear_free(&lin);
  ns_model_free(m);
}

/* A free body (no elements): six rigid-body modes, aligned with its six
 * coordinates. Reference: K = 0. */
static void test_free_body(void)
{
  ns_error err;
  ns_model* m = ns_model_create();
  double r0[3] = {0.1, 0.2, 0.3};
  double J[9] = {0.2, 0.01, 0, 0.01, 0.3, 0.02, 0, 0.02, 0.4};
  ns_model_add_body(m, "free", 3.0, J, r0, 0, &err);
  dwell(m, 0.1);
  CHECK(ns_model_compile(m, &err) == NS_OK);
  double x0[12] = {0};
  ns_linear lin;
  ns_modes md;
  linearize_modes(m, x0, &lin, &md);
  CHECK(md.nrigid == 6);
  int seen[6] = {0};
  for (int k = 0; k < 6; k++) {
    CHECK(md.mode[k].kind == NS_MODE_RIGID);
    CHECK(md.mode[k].axis == -1);
    seen[md.mode[k].dof] = 1;
  }
  for (int k = 0; k < 3; k++) CHECK(seen[k]); /* the translations are pure coordinates */
  printf("free body: %d rigid modes\n", md.nrigid);
  ns_modes_free(&md);
  ns_linear_free(&lin);
  ns_model_free(m);
}

static ns_load_model richards(void)
{
  ns_load_model L;
  memset(&L, 0, sizeof L);
  /* orifice_40mm_5bar of the library */
  L.kind = NS_LOAD_RICHARDS, L.a_N = 212.70, L.b = -6.723, L.c = -1.085, L.d = 5.384, L.h_unit_m = 1e-6;
  return L;
}

/* A body under gravity on one Richards pad with a constant preload, at its
 * static equilibrium gap h: the linearized vertical stiffness equals
 * k(h) = −df_air/dh from ns_load_eval (1e-7 relative), and the analytic
 * Jacobians (pad and restraint bushing) give the same linearization. */
static void test_richards(void)
{
  ns_error err;
  ns_model* m = ns_model_create();
  const double mass = 8.0, h0 = 8e-6;
  double r0[3] = {0, 0, h0}, o[3] = {0, 0, 0}, pa[3] = {0, 0, 0};
  int b = ns_model_add_body(m, "mass", mass, J1, r0, 0, &err);
  ns_model_add_element(m, &ns_gravity_ops, "gravity", b, NS_GROUND, NULL, &err);
  ns_load_model L = richards();
  char sn[] = "floor";
  double u[3] = {1, 0, 0}, n[3] = {0, 0, 1};
  int sf = ns_model_add_surface(m, sn, NS_GROUND, o, u, n, &err);
  ns_pad_params p = {0};
  p.marker = marker_at(m, "pad", b, pa[0], pa[1], pa[2]);
  p.surface = sf, p.h0_m = h0, p.hmin_m = 0.5e-6, p.c_Nspm = 300, p.load = L;
  p.preload = NS_PRELOAD_CONSTANT, p.P0_N = 60.0;
  CHECK(ns_add_pad(m, "pad", &p, &err) >= 0);
  const double kr[6] = {1e5, 1e5, 0, 1e3, 1e3, 1e3};
  restraint(m, "restraint", b, NS_GROUND, kr);
  dwell(m, 0.1);
  CHECK(ns_model_compile(m, &err) == NS_OK);
  ns_data* d = ns_data_create(m);
  double x0[12];
  CHECK(equilibrium(m, d, x0) == NS_OK);
  double h = h0 + x0[2], k;
  ns_load_eval(&L, h, &k);
  ns_linear lin, lin2;
  CHECK(ns_linearize(m, d, x0, NULL, &lin) == NS_OK);
  CHECK_REL(lin.K[2 * 6 + 2], k, 1e-7);
  CHECK_REL(lin.C[2 * 6 + 2], 300.0, 1e-9);
  printf("Richards pad at h = %.6f um: K_zz = %.10g N/m, k(h) = %.10g N/m (rel %.2e)\n", h * 1e6, lin.K[14], k,
         fabs(lin.K[14] / k - 1));
  ns_linear_opts o2;
  ns_linear_opts_default(&o2);
  o2.analytic = 1;
  CHECK(ns_linearize(m, d, x0, &o2, &lin2) == NS_OK);
  CHECK(lin2.analytic == 2);
  for (int i = 0; i < lin.nq * lin.nq; i++) CHECK_NEAR(lin2.K[i], lin.K[i], 1e-7 * k);
  for (int i = 0; i < lin.nx * lin.nx; i++) CHECK_NEAR(lin2.A[i], lin.A[i], 1e-7 * k / mass);
  ns_linear_free(&lin);
  ns_linear_free(&lin2);
  ns_data_free(d);
  ns_model_free(m);
}

/* a body with an operating point, on a coupled 6×6 bushing to ground, with a constant-force actuator at an offset point
 */
static ns_model* bushing_model(double F)
{
  ns_error err;
  ns_model* m = ns_model_create();
  double r0[3] = {0.05, -0.02, 0.1};
  double J[9] = {0.2, 0.01, 0, 0.01, 0.3, 0.02, 0, 0.02, 0.4};
  int b = ns_model_add_body(m, "body", 5.0, J, r0, 0, &err);
  int pa = marker_at(m, "PA", b, -0.05, 0.02, -0.1);
  int pb = marker_at(m, "PB", NS_GROUND, 0, 0, 0);
  ns_bushing_params bp = {0};
  bp.marker_a = pa, bp.marker_b = pb;
  const double kd[6] = {2e6, 3e6, 5e6, 4e4, 5e4, 6e4};
  for (int i = 0; i < 6; i++) bp.K[7 * i] = kd[i], bp.C[7 * i] = 1e-3 * kd[i];
  bp.K[0 * 6 + 4] = bp.K[4 * 6 + 0] = 1e5; /* x–θy coupling */
  bp.K[1 * 6 + 3] = bp.K[3 * 6 + 1] = -8e4;
  CHECK(ns_add_bushing(m, "bushing", &bp, &err) >= 0);
  ns_actuator_params ap = {0};
  ap.marker = marker_at(m, "motor", b, 0.03, 0.04, 0.02);
  ap.stator = NS_GROUND;
  ns_v3_set(ap.dir, 0.6, 0.0, 0.8);
  ap.axis = 0, ap.source = NS_ACT_CONSTANT, ap.constant_N = F;
  CHECK(ns_add_actuator(m, "motor", &ap, &err) >= 0);
  m->op_marker = marker_at(m, "O_t", b, 0.01, 0.02, 0.07);
  dwell(m, 0.1);
  CHECK(ns_model_compile(m, &err) == NS_OK);
  return m;
}

/* Low-frequency limit of the FRF equals the static compliance: the change
 * of the operating point's motion errors between the equilibria with and
 * without a 1 N actuator force (nonlinear, independent), 1e-5 relative. */
static void test_static_compliance(void)
{
  ns_model* m0 = bushing_model(0.0);
  ns_model* m1 = bushing_model(1.0);
  ns_data* d0 = ns_data_create(m0);
  ns_data* d1 = ns_data_create(m1);
  double x0[12], x1[12], e0[6], e1[6];
  CHECK(equilibrium(m0, d0, x0) == NS_OK);
  ns_motion_errors(m0, d0, e0);
  CHECK(equilibrium(m1, d1, x1) == NS_OK);
  ns_motion_errors(m1, d1, e1);
  ns_linear lin;
  CHECK(ns_linearize(m0, d0, x0, NULL, &lin) == NS_OK);
  double b[6], f[2] = {0.0, 1e-3}, re[12], im[12];
  ns_error err;
  CHECK(ns_linear_actuator_input(m0, d0, &lin, ns_model_find_element(m0, "motor"), b, &err) == NS_OK);
  CHECK(ns_frf(&lin, b, lin.Y, 6, f, 2, re, im, &err) == NS_OK);
  double big = 0.0;
  for (int i = 0; i < 6; i++) big = fmax(big, fabs(e1[i] - e0[i]));
  for (int i = 0; i < 6; i++) {
    CHECK_NEAR(re[i], e1[i] - e0[i], 1e-5 * big);
    CHECK_NEAR(re[6 + i], e1[i] - e0[i], 1e-5 * big);
    CHECK_NEAR(im[i], 0.0, 1e-15);
  }
  printf("static compliance: H(0) e_x = %.9e m/N, equilibrium difference %.9e m/N\n", re[0], e1[0] - e0[0]);
  ns_linear_free(&lin);
  ns_data_free(d0), ns_data_free(d1);
  ns_model_free(m0), ns_model_free(m1);
}

/* two stacked bodies on off-centre Richards pads with preloads and gravity,
 * bushings in x, y, θz (tilted at the equilibrium when off_y ≠ 0) */
static ns_model* stack_model(double off_y)
{
  ns_error err;
  ns_model* m = ns_model_create();
  const double h0 = 8e-6;
  double r1[3] = {0, off_y, 0.05}, r2[3] = {0, 0, 0.15};
  double J[9] = {0.3, 0, 0, 0, 0.2, 0, 0, 0, 0.4};
  int b1 = ns_model_add_body(m, "lower", 12.0, J, r1, 0, &err);
  int b2 = ns_model_add_body(m, "upper", 4.0, J1, r2, 0, &err);
  ns_model_add_element(m, &ns_gravity_ops, "g1", b1, NS_GROUND, NULL, &err);
  ns_model_add_element(m, &ns_gravity_ops, "g2", b2, NS_GROUND, NULL, &err);
  ns_load_model L = richards();
  double u[3] = {1, 0, 0}, n[3] = {0, 0, 1};
  double o0[3] = {0, 0, 0}, o1[3] = {0, -off_y, 0.05};
  int floor = ns_model_add_surface(m, "floor", NS_GROUND, o0, u, n, &err);
  int top = ns_model_add_surface(m, "top", b1, o1, u, n, &err);
  int k = 0;
  for (int i = -1; i <= 1; i += 2)
    for (int j = -1; j <= 1; j += 2) {
      char name[32];
      ns_pad_params p = {0};
      snprintf(name, sizeof name, "low%d", k);
      p.marker = marker_at(m, name, b1, 0.1 * i, 0.08 * j - off_y, -0.05 + h0);
      p.surface = floor, p.h0_m = h0, p.hmin_m = 0.5e-6, p.c_Nspm = 300, p.load = L;
      p.preload = NS_PRELOAD_CONSTANT, p.P0_N = 105.0; /* f_air(8 µm) = 144 N carries 16 kg / 4 */
      CHECK(ns_add_pad(m, name, &p, &err) >= 0);
      snprintf(name, sizeof name, "up%d", k++);
      p.marker = marker_at(m, name, b2, 0.05 * i, 0.04 * j, -0.05 + h0);
      p.surface = top, p.P0_N = 134.0; /* carries 4 kg / 4 */
      CHECK(ns_add_pad(m, name, &p, &err) >= 0);
    }
  const double k1[6] = {2e5, 3e5, 0, 0, 0, 4e3}, k2[6] = {1e5, 1.5e5, 0, 0, 0, 1e3};
  restraint(m, "r_lower", b1, NS_GROUND, k1);
  restraint(m, "r_upper", b2, b1, k2);
  m->op_marker = marker_at(m, "O_t", b2, 0, 0, 0.02);
  return m;
}

/* A equals the central-difference Jacobian of ns_rhs at a tilted
 * equilibrium (1e-6 of the largest entry per block row). */
static void test_A_against_rhs(void)
{
  ns_model* m = stack_model(0.01);
  dwell(m, 0.1);
  ns_error err;
  CHECK(ns_model_compile(m, &err) == NS_OK);
  ns_data* d = ns_data_create(m);
  double x0[24], xp[24], xm[24], fp[24], fm[24];
  CHECK(equilibrium(m, d, x0) == NS_OK);
  ns_linear lin;
  CHECK(ns_linearize(m, d, x0, NULL, &lin) == NS_OK);
  double worst = 0.0, amax = 0.0;
  for (int i = 0; i < 24 * 24; i++) amax = fmax(amax, fabs(lin.A[i]));
  d->equilibrium = 1;
  for (int j = 0; j < 24; j++) {
    memcpy(xp, x0, sizeof xp), memcpy(xm, x0, sizeof xm);
    xp[j] += 1e-10, xm[j] -= 1e-10;
    ns_rhs(m, d, 0.0, xp, fp);
    ns_rhs(m, d, 0.0, xm, fm);
    for (int i = 0; i < 24; i++) worst = fmax(worst, fabs((fp[i] - fm[i]) / 2e-10 - lin.A[i * 24 + j]));
  }
  d->equilibrium = 0;
  CHECK(worst < 1e-6 * amax);
  printf("A vs ns_rhs differences: max deviation %.3e of max|A| %.3e; tilt %.3e rad; K asymmetry %.2e\n", worst, amax,
         x0[3], lin.asymmetry);
  ns_linear_free(&lin);
  ns_data_free(d);
  ns_model_free(m);
}

/* Free decay from the equilibrium displaced by 1 nm along one mode's shape
 * oscillates at that mode's damped frequency |Im λ|/2π: period from the
 * interpolated zero crossings of the modal coordinate, within 0.5 %. */
static void test_free_decay(void)
{
  ns_model* m = stack_model(0.0);
  dwell(m, 0.05);
  m->settings.integrator = NS_ERK;
  m->settings.sample_rate_hz = 2e5;
  m->settings.rtol = 1e-10;
  m->settings.atol_pos_m = 1e-16;
  m->settings.atol_vel_mps = 1e-13;
  m->settings.atol_ang_rad = 1e-16;
  m->settings.atol_omega_radps = 1e-13;
  ns_error err;
  CHECK(ns_model_compile(m, &err) == NS_OK);
  ns_data* d = ns_data_create(m);
  double x0[24];
  CHECK(equilibrium(m, d, x0) == NS_OK);
  ns_linear lin;
  ns_modes md;
  CHECK(ns_linearize(m, d, x0, NULL, &lin) == NS_OK);
  CHECK(ns_modes_compute(m, d, &lin, 0, &md, &err) == NS_OK);
  CHECK(md.nrigid == 0);
  int tested = 0;
  for (int pick = md.nrigid; pick < md.n; pick++) {
    if (md.mode[pick].damped_hz < 100.0) continue; /* ≥ 5 periods in the window */
    tested++;
    const double* sh = md.shape + (size_t)pick * lin.nq;
    double x[24];
    memcpy(x, x0, sizeof x);
    for (int j = 0; j < lin.nq; j++) x[12 * (j / 6) + j % 6] += 1e-9 * sh[j];
    ns_recording* rec = ns_recording_create(m);
    ns_run_stats st;
    int rc = ns_simulate(m, d, x, rec, &st);
    CHECK(rc == NS_OK);
    if (rc) fprintf(stderr, "%s\n", d->err.msg);
    /* modal coordinate: φᵀ M (q − q0) */
    double* Mphi = calloc((size_t)lin.nq, sizeof(double));
    for (int i = 0; i < lin.nq; i++)
      for (int j = 0; j < lin.nq; j++) Mphi[i] += lin.M[i * lin.nq + j] * sh[j];
    double prev = 0, t_first = -1, t_last = -1;
    int ncross = 0;
    for (int s = 0; s < rec->n; s++) {
      const double* xs = rec->state + (size_t)m->nstate * s;
      double y = 0;
      for (int j = 0; j < lin.nq; j++) y += Mphi[j] * (xs[12 * (j / 6) + j % 6] - x0[12 * (j / 6) + j % 6]);
      if (s > 0 && ((prev > 0) != (y > 0))) {
        double tc = rec->t[s - 1] + (rec->t[s] - rec->t[s - 1]) * prev / (prev - y);
        if (t_first < 0) t_first = tc;
        t_last = tc;
        ncross++;
      }
      prev = y;
    }
    double f_sim = ncross > 1 ? 0.5 * (ncross - 1) / (t_last - t_first) : 0.0;
    CHECK(ncross > 10);
    CHECK_REL(f_sim, md.mode[pick].damped_hz, 5e-3);
    printf("free decay of mode %d: %.4f Hz simulated, %.4f Hz modal (%.2e relative, %d crossings)\n", pick + 1, f_sim,
           md.mode[pick].damped_hz, fabs(f_sim / md.mode[pick].damped_hz - 1), ncross);
    free(Mphi);
    ns_recording_free(rec);
  }
  CHECK(tested >= 4);
  ns_modes_free(&md);
  ns_linear_free(&lin);
  ns_data_free(d);
  ns_model_free(m);
}

/* K and C of the linearization at x0 with analytic Jacobians against the
 * central differences: every entry within tol of the largest */
static void compare_jacobians(const ns_model* m, const double* x0, int nanalytic, double tol, const char* what)
{
  ns_data* d = ns_data_create(m);
  ns_linear fd, an;
  ns_linear_opts o2;
  ns_linear_opts_default(&o2);
  o2.analytic = 1;
  CHECK(ns_linearize(m, d, x0, NULL, &fd) == NS_OK);
  CHECK(ns_linearize(m, d, x0, &o2, &an) == NS_OK);
  CHECK(an.analytic == nanalytic);
  double kmax = 0, cmax = 0, ke = 0, ce = 0;
  for (int i = 0; i < fd.nq * fd.nq; i++) kmax = fmax(kmax, fabs(fd.K[i])), cmax = fmax(cmax, fabs(fd.C[i]));
  for (int i = 0; i < fd.nq * fd.nq; i++) {
    ke = fmax(ke, fabs(an.K[i] - fd.K[i]) / kmax);
    ce = fmax(ce, fabs(an.C[i] - fd.C[i]) / cmax);
    CHECK_MSG(fabs(an.K[i] - fd.K[i]) <= tol * kmax, "%s: K[%d][%d]: analytic %.10g, differences %.10g", what,
              i / fd.nq, i % fd.nq, an.K[i], fd.K[i]);
    CHECK_MSG(fabs(an.C[i] - fd.C[i]) <= tol * cmax, "%s: C[%d][%d]: analytic %.10g, differences %.10g", what,
              i / fd.nq, i % fd.nq, an.C[i], fd.C[i]);
  }
  printf("analytic Jacobians, %s: max |K − K_fd| = %.2e max|K|, max |C − C_fd| = %.2e max|C|\n", what, ke, ce);
  ns_linear_free(&fd);
  ns_linear_free(&an);
  ns_data_free(d);
}

/* a bushing between markers of b1 and b2 at the same nominal point, the
 * markers turned by tha and thb; K coupled (translations kt, rotations kr) */
static void coupled_bushing(ns_model* m, int b1, int b2, const double pa[3], const double tha[3], const double thb[3],
                            double kt, double kr)
{
  ns_error err;
  ns_bushing_params bp = {0};
  ns_pose Ta, Tb;
  ns_cardan_to_R(Ta.R, tha);
  ns_cardan_to_R(Tb.R, thb);
  ns_v3_copy(Ta.p, pa);
  for (int i = 0; i < 3; i++) Tb.p[i] = m->body[b1].r0[i] + pa[i] - m->body[b2].r0[i];
  bp.marker_a = ns_model_add_marker(m, "Ba", b1, &Ta, &err);
  bp.marker_b = ns_model_add_marker(m, "Bb", b2, &Tb, &err);
  for (int i = 0; i < 6; i++)
    for (int j = 0; j < 6; j++) {
      double k = i < 3 && j < 3 ? kt : (i >= 3 && j >= 3 ? kr : sqrt(kt * kr) * 1e-2);
      bp.K[6 * i + j] = i == j ? k * (i % 3 + 1) : 0.02 * k * (i + 2 * j + 1) * (i < j ? 1 : -1);
      bp.C[6 * i + j] = 1e-3 * bp.K[6 * i + j];
    }
  for (int i = 0; i < 6; i++) bp.W0[i] = 3.0 * (i - 2);
  CHECK(ns_add_bushing(m, "mount12", &bp, &err) >= 0);
}

/* The analytic Jacobians of the pad and the bushing (ns_element_ops.jacobian)
 * against the central differences, at a general state: two bodies displaced,
 * tilted about every axis and moving. (1) A pad with the surface direction
 * from one onto a tilted guide of two, each body on a pad to the floor, a
 * stiff coupled bushing between them and a restraint to the ground: every
 * entry of K and C within 1e-8 of the largest. (2) A soft bushing whose
 * markers are turned 0.5 rad against each other (the rotation vector's
 * Jacobian J_r⁻¹ far from I): within 1e-7. The differences' own error is
 * 1e-10 to 1e-9 here. */
static void test_analytic_jacobians(void)
{
  ns_error err;
  ns_model* m = ns_model_create();
  double J[9] = {0.2, 0.01, 0, 0.01, 0.3, 0.02, 0, 0.02, 0.4};
  double r1[3] = {0.05, -0.02, 0.1}, r2[3] = {-0.1, 0.08, 0.25};
  int b1 = ns_model_add_body(m, "one", 5.0, J, r1, 0, &err);
  int b2 = ns_model_add_body(m, "two", 3.0, J, r2, 0, &err);
  ns_load_model L = richards();
  /* a pad from one (at c) onto a tilted guide of two 8 µm below it, the force along the guide's normal */
  const double c[3] = {0.1, 0.05, 0.0};
  double o[3], u[3] = {1, 0, 0.01}, n[3] = {-0.01, 0.02, 1};
  ns_v3_scale(n, n, 1 / ns_v3_norm(n));
  double uu[3];
  ns_v3_axpy(u, -ns_v3_dot(u, n), n);
  ns_v3_scale(uu, u, 1 / ns_v3_norm(u));
  for (int i = 0; i < 3; i++) o[i] = r1[i] + c[i] - r2[i] - 8e-6 * n[i];
  int sf = ns_model_add_surface(m, "guide", b2, o, uu, n, &err);
  ns_pad_params p = {0};
  p.marker = marker_at(m, "F12", b1, c[0], c[1], c[2]);
  p.surface = sf, p.h0_m = 8e-6, p.hmin_m = 0.5e-6, p.c_Nspm = 300, p.load = L, p.direction = NS_DIR_SURFACE;
  p.preload = NS_PRELOAD_MAGNET, p.P0_N = 30, p.gm_m = 1e-4;
  CHECK(ns_add_pad(m, "pad12", &p, &err) >= 0);
  /* each body on a pad to the ground plane z = 0 */
  double oz[3] = {0, 0, 0}, ux[3] = {1, 0, 0}, nz[3] = {0, 0, 1};
  int g = ns_model_add_surface(m, "floor", NS_GROUND, oz, ux, nz, &err);
  const double pa1[3] = {0.02, 0.01, -r1[2] + 8e-6}, pa2[3] = {-0.01, 0.03, -r2[2] + 9e-6};
  ns_pad_params q = p;
  q.surface = g, q.direction = NS_DIR_NOMINAL, q.preload = NS_PRELOAD_CONSTANT;
  q.marker = marker_at(m, "F1", b1, pa1[0], pa1[1], pa1[2]);
  CHECK(ns_add_pad(m, "pad1", &q, &err) >= 0);
  q.marker = marker_at(m, "F2", b2, pa2[0], pa2[1], pa2[2]);
  CHECK(ns_add_pad(m, "pad2", &q, &err) >= 0);
  const double pb[3] = {0.01, 0.02, 0.03}, th1[3] = {0.1, -0.2, 0.3};
  coupled_bushing(m, b1, b2, pb, th1, th1, 2e6, 2e4);
  const double kr[6] = {1e5, 2e5, 3e5, 1e3, 2e3, 3e3};
  restraint(m, "ground1", b1, NS_GROUND, kr);
  dwell(m, 0.1);
  CHECK(ns_model_compile(m, &err) == NS_OK);
  const double x0[24] = {1e-6,  -2e-6, 0.5e-6,  2e-4,  -3e-4, 1e-4, 1e-3,  -2e-3, 3e-4,  0.02,  -0.01, 0.03,
                         -1e-6, 3e-6,  -0.3e-6, -1e-4, 2e-4,  3e-4, -2e-3, 1e-3,  -1e-4, -0.03, 0.02,  0.01};
  compare_jacobians(m, x0, 5, 1e-8, "3 pads, 2 bushings");
  ns_model_free(m);

  m = ns_model_create();
  b1 = ns_model_add_body(m, "one", 5.0, J, r1, 0, &err);
  b2 = ns_model_add_body(m, "two", 3.0, J, r2, 0, &err);
  const double tha[3] = {0.1, -0.2, 0.3}, thb[3] = {-0.05, 0.15, 0.4};
  coupled_bushing(m, b1, b2, pb, tha, thb, 1e3, 10.0);
  dwell(m, 0.1);
  CHECK(ns_model_compile(m, &err) == NS_OK);
  compare_jacobians(m, x0, 1, 1e-7, "a bushing turned 0.5 rad");
  ns_model_free(m);
}

/* The BDF integrators with the analytic element Jacobians
 * (settings.analytic_jacobian) against the differences: the stack's free
 * motion from the equilibrium plus a 10 nm / 1 µrad kick, dense and KLU; the
 * states agree within 1e-8 of the motion (both within tolerances 1e-10 /
 * 1e-16 m of the exact solution; the Newton iterations differ). */
static void test_bdf_analytic(void)
{
  double ref[24 * 256];
  int nref = 0;
  for (int run = 0; run < 3; run++) {
    ns_model* m = stack_model(0.01);
    dwell(m, 0.02);
    m->settings.integrator = run == 2 ? NS_BDF_KLU : NS_BDF_DENSE;
    m->settings.analytic_jacobian = run > 0;
    m->settings.sample_rate_hz = 1e4;
    m->settings.rtol = 1e-10;
    m->settings.atol_pos_m = m->settings.atol_ang_rad = 1e-16;
    m->settings.atol_vel_mps = m->settings.atol_omega_radps = 1e-13;
    ns_error err;
    CHECK(ns_model_compile(m, &err) == NS_OK);
    ns_data* d = ns_data_create(m);
    double x0[24], x[24];
    CHECK(equilibrium(m, d, x0) == NS_OK);
    memcpy(x, x0, sizeof x);
    x[2] += 1e-8, x[3] += 1e-6, x[12 + 1] -= 1e-8, x[12 + 5] += 1e-6;
    ns_recording* rec = ns_recording_create(m);
    ns_run_stats st;
    int rc = ns_simulate(m, d, x, rec, &st);
    CHECK(rc == NS_OK);
    if (rc) fprintf(stderr, "%s\n", d->err.msg);
    CHECK(rec->n == 201); /* 0.02 s at 10 kHz */
    double amp = 0, dev = 0;
    for (int s = 0; s < rec->n && s < 256; s++)
      for (int j = 0; j < 24; j++) {
        double v = rec->state[24 * s + j] - x0[j];
        if (run == 0) ref[24 * s + j] = v;
        amp = fmax(amp, fabs(ref[24 * s + j]));
        if (run > 0) dev = fmax(dev, fabs(v - ref[24 * s + j]));
      }
    if (run == 0) nref = rec->n;
    else CHECK(rec->n == nref);
    if (run > 0) CHECK_MSG(dev <= 1e-8 * amp, "run %d: deviation %.3g of %.3g", run, dev, amp);
    printf("BDF %s, %s Jacobian: %ld steps, %ld Jacobians, %ld RHS in them; max deviation from the differences %.2e of "
           "the motion\n",
           run == 2 ? "KLU" : "dense", run ? "analytic" : "difference", st.steps, st.jac_evals, st.jac_rhs_evals,
           amp > 0 ? dev / amp : 0.0);
    ns_recording_free(rec);
    ns_data_free(d);
    ns_model_free(m);
  }
}

int main(void)
{
  test_one_dof();
  test_two_dof();
  test_free_body();
  test_richards();
  test_static_compliance();
  test_A_against_rhs();
  test_free_decay();
  test_analytic_jacobians();
  test_bdf_analytic();
  CHECK_DONE();
}
