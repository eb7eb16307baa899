/* Sensors in the model: interferometers on bodies, L_0 at the nominal pose, the
 * solver from the nominal layout, measurement-result errors (docs/MODEL.md §3, §6),
 * and the errors that name the channel. */
#include <string.h>

#include "check.h"
#include "ns_sim.h"

/* interferometer frames for beams along world +x and +y (I's y = world +z) */
static const double R_BEAM_X[9] = {0, 0, 1, 1, 0, 0, 0, 1, 0};
static const double R_BEAM_Y[9] = {-1, 0, 0, 0, 0, 1, 0, 1, 0};

static const double LN = 0.025, XA = 0.00635, DB = 0.019, D0X = 0.25, D0Y = 0.4;
static const double COM[3] = {0.1, 0.2, 0.05}; /* the slider's nominal CoM */
static const double OP[3] = {0.0, 0.0, 0.03};  /* O relative to the CoM */
static const double SX = 0.02;                 /* the x move of the trajectory */

static ns_pose pose(const double* R, double x, double y, double z)
{
  ns_pose P;
  if (R) memcpy(P.R, R, sizeof P.R);
  else ns_pose_identity(&P);
  ns_v3_set(P.p, x, y, z);
  return P;
}

static void add_ch(ns_ifm* ifm, const char* name, double a, double half_x, double half_y)
{
  ns_ifm_channel ch;
  memset(&ch, 0, sizeof ch);
  ns_fm_init(&ch.fm, name, LN, XA, 0.0, NULL);
  ch.fm.half_x = half_x;
  ch.fm.half_y = half_y;
  ch.I_Ik = pose(NULL, a, 0, 0);
  ch.M_Mk = pose(NULL, a, 0, 0);
  CHECK(ns_ifm_add_channel(ifm, &ch, NULL, NULL) == NS_OK);
}

/* options of the small test stage */
typedef struct opts {
  double bx, hx;   /* X beam's y and z offsets from O (Abbe arms) */
  double hy;       /* Y beams' z offset from O */
  unsigned mask;   /* solver DOFs */
  double half;     /* X mirror's half length along y (0: unbounded) */
  int mirror_body; /* 0 = the slider; other values test the checks */
} opts;

/* one slider riding x and y, O on it, an X interferometer and a two-axis Y
 * interferometer on the ground (the metrology frame), mirrors on the slider;
 * trajectory: dwell 0.1 s, x move SX. Returns the compiled model or NULL with
 * err filled. */
static ns_model* stage(const opts* o, ns_error* err)
{
  ns_model* m = ns_model_create();
  double J[9] = {0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.2};
  int b = ns_model_add_body(m, "slider", 10.0, J, COM, NS_RIDES_X | NS_RIDES_Y, err);
  ns_pose T = pose(NULL, OP[0], OP[1], OP[2]);
  m->op_marker = ns_model_add_marker(m, "O", b, &T, err);
  ns_segment seg[2] = {{0}, {0}};
  seg[0].kind = NS_SEG_DWELL, seg[0].duration_s = 0.1;
  seg[1].kind = NS_SEG_MOVE, seg[1].axis = 0, seg[1].distance_m = SX, seg[1].vmax = 0.2, seg[1].amax = 5.0;
  CHECK(ns_trajectory_build(&m->traj, seg, 2, 0.0, err) == NS_OK);

  /* O's nominal world position; mirrors 0.1 m from O on the slider's -x, -y sides */
  double Ow[3] = {COM[0] + OP[0], COM[1] + OP[1], COM[2] + OP[2]};
  ns_ifm ix, iy;
  ns_mirror mx = {o->mirror_body, pose(R_BEAM_X, Ow[0] - 0.1 - COM[0], OP[1], OP[2] + o->hx)};
  ns_pose Ix = pose(R_BEAM_X, Ow[0] - 0.1 - D0X, Ow[1] + o->bx, Ow[2] + o->hx);
  ns_ifm_init(&ix, "ifm_x", NS_GROUND, &Ix, &mx, NULL);
  add_ch(&ix, "X", 0.0, o->half, 0.0);
  ns_mirror my = {0, pose(R_BEAM_Y, 0.0, Ow[1] - 0.1 - COM[1], OP[2] + o->hy)};
  ns_pose Iy = pose(R_BEAM_Y, Ow[0], Ow[1] - 0.1 - D0Y, Ow[2] + o->hy);
  ns_ifm_init(&iy, "ifm_y", NS_GROUND, &Iy, &my, NULL);
  add_ch(&iy, "Y1", -DB / 2, 0.0, 0.0);
  add_ch(&iy, "Y2", DB / 2, 0.0, 0.0);
  if (ns_model_add_interferometer(m, &ix, err) < 0 || ns_model_add_interferometer(m, &iy, err) < 0) {
    ns_model_free(m);
    return NULL;
  }
  int ch[3] = {0, 1, 2};
  if (ns_model_set_solver(m, 3, ch, o->mask, err) || ns_model_compile(m, err)) {
    ns_model_free(m);
    return NULL;
  }
  return m;
}

/* sets the slider's deviation (δr, Cardan angles) at time t and reads */
static int read_at(const ns_model* m, ns_data* d, double t, const double* dr, const double* th, double* ML,
                   double* meas, double* em, double* tr)
{
  double x[NS_BODY_STATES] = {0};
  ns_v3_copy(x, dr);
  ns_v3_copy(x + 3, th);
  ns_data_set_state(m, d, t, x);
  int rc = ns_sensors_read(m, d, ML, meas, em);
  ns_true_displacement(m, d, tr);
  return rc;
}

/* Reference: at the nominal pose every reading is 0 (L_0 is taken there); a pure
 * translation δ of the slider (plus the trajectory's x move) reads exactly δ + s
 * on every measured DOF, so e_m = 0 (to 1e-15 m) whatever the Abbe offsets. */
static void test_translation(void)
{
  ns_error err;
  opts o = {0.03, 0.02, -0.015, NS_DOF_X | NS_DOF_Y | NS_DOF_RZ, 0.0, 0};
  ns_model* m = stage(&o, &err);
  CHECK(m != NULL);
  if (!m) return;
  CHECK(m->nchannel == 3 && m->solver.disp.n_dof == 3);
  ns_data* d = ns_data_create(m);
  double ML[3], meas[3], em[3], tr[6], zero[3] = {0, 0, 0};
  CHECK(read_at(m, d, 0.0, zero, zero, ML, meas, em, tr) == NS_OK);
  for (int k = 0; k < 3; k++) CHECK_NEAR(ML[k], 0.0, 1e-16);
  double dr[3] = {1.3e-6, -2.1e-6, 0.7e-6};
  double T = ns_trajectory_duration(&m->traj);
  CHECK(read_at(m, d, T, dr, zero, ML, meas, em, tr) == NS_OK);
  CHECK_NEAR(ML[0], SX + dr[0], 1e-15);
  CHECK_NEAR(ML[1], dr[1], 1e-15);
  CHECK_NEAR(meas[0], SX + dr[0], 1e-15);
  CHECK_NEAR(tr[0], SX + dr[0], 1e-15);
  for (int j = 0; j < 3; j++) CHECK_NEAR(em[j], 0.0, 1e-15);
  printf("translation: e_m = (%.2g, %.2g, %.2g) m\n", em[0], em[1], em[2]);
  ns_data_free(d);
  ns_model_free(m);
}

/* Reference (docs/MODEL.md §3.3, first order): a rotation θ of the slider about its
 * CoM moves the hit point p (relative to O) by θ × p beyond O's motion, so a
 * measured DOF the layout cannot separate from an unmeasured rotation carries the
 * Abbe term: pitch θy with the X beam h_x above O gives e_mx = h_x θy; roll θx
 * with the Y beams h_y above O gives e_my = −h_y θx. Second-order terms are
 * below (D_0 + L_n + 1 m) θ²; the tolerance is that. */
static void test_abbe(void)
{
  ns_error err;
  opts o = {0.0, 0.02, -0.015, NS_DOF_X | NS_DOF_Y | NS_DOF_RZ, 0.0, 0};
  ns_model* m = stage(&o, &err);
  CHECK(m != NULL);
  if (!m) return;
  ns_data* d = ns_data_create(m);
  double ML[3], meas[3], em[3], tr[6], zero[3] = {0, 0, 0};
  const double th = 1e-6, tol = (D0Y + LN + 1.0) * th * th;
  double pitch[3] = {0, th, 0}, roll[3] = {th, 0, 0}, yaw[3] = {0, 0, th};
  CHECK(read_at(m, d, 0.0, zero, pitch, ML, meas, em, tr) == NS_OK);
  CHECK_NEAR(em[0], o.hx * th, tol);
  CHECK_NEAR(em[1], 0.0, tol);
  printf("pitch %.0e rad, X beam %.0f mm above O: e_mx = %.6g m (h θ = %.6g m)\n", th, 1e3 * o.hx, em[0], o.hx * th);
  CHECK(read_at(m, d, 0.0, zero, roll, ML, meas, em, tr) == NS_OK);
  CHECK_NEAR(em[1], -o.hy * th, tol);
  CHECK_NEAR(em[0], 0.0, tol);
  printf("roll %.0e rad, Y beams %.0f mm from O's height: e_my = %.6g m (−h θ = %.6g m)\n", th, 1e3 * o.hy, em[1],
         -o.hy * th);
  /* yaw: θz is measured, and the layout has no arm for it: e_m second order */
  CHECK(read_at(m, d, 0.0, zero, yaw, ML, meas, em, tr) == NS_OK);
  for (int j = 0; j < 3; j++) CHECK_NEAR(em[j], 0.0, tol);
  CHECK_NEAR(meas[2], th, 1e-12 * th + tol);
  ns_data_free(d);
  ns_model_free(m);

  /* yaw with the X beam b off O in y: S built from the nominal layout removes
   * the arm (x = X + b (Y1 − Y2)/D_b), eq. 17 used directly shows −b θz */
  o.bx = 0.03;
  o.hx = 0.0;
  m = stage(&o, &err);
  CHECK(m != NULL);
  if (!m) return;
  d = ns_data_create(m);
  CHECK(read_at(m, d, 0.0, zero, yaw, ML, meas, em, tr) == NS_OK);
  double x17[3];
  CHECK(ns_disp_2p1(ML, DB, x17, &err) == NS_OK);
  CHECK_NEAR(em[0], 0.0, tol);
  CHECK_NEAR(x17[0] - tr[0], -o.bx * th, tol);
  printf("yaw %.0e rad, X beam %.0f mm off O: general solver e_mx = %.3g m; eq. 17 %.6g m (−b θ = %.6g m)\n", th,
         1e3 * o.bx, em[0], x17[0] - tr[0], -o.bx * th);

  /* the same yaw after the x move: O has moved SX away from the Y beams'
   * midpoint, so the arm is −SX: e_my = −SX θz (S stays the nominal one) */
  CHECK(read_at(m, d, ns_trajectory_duration(&m->traj), zero, yaw, ML, meas, em, tr) == NS_OK);
  CHECK_NEAR(em[1], -SX * th, tol);
  ns_data_free(d);
  ns_model_free(m);
}

/* bad input: a rank-deficient solver, a mirror on a body that does not exist, a
 * beam that misses its mirror at the nominal pose and during a run: each names
 * the channel */
static void test_errors(void)
{
  ns_error err;
  opts o = {0.0, 0.0, 0.0, NS_DOF_X | NS_DOF_Y | NS_DOF_Z, 0.0, 0};
  CHECK(stage(&o, &err) == NULL);
  CHECK(strstr(err.msg, "rank") && strstr(err.msg, "X, Y1, Y2") && strstr(err.msg, "cannot resolve: z"));
  printf("rank: %s\n", err.msg);

  o.mask = NS_DOF_X | NS_DOF_Y | NS_DOF_RZ;
  o.mirror_body = 7;
  CHECK(stage(&o, &err) == NULL);
  CHECK(strstr(err.msg, "ifm_x") && strstr(err.msg, "'X'") && strstr(err.msg, "does not exist"));
  printf("body: %s\n", err.msg);

  o.mirror_body = 0;
  o.bx = 0.01;
  o.half = 0.010; /* the mirror ends 10 mm from its centre; the passes are ±6.35 mm about the beam, 10 mm off */
  ns_model* m = stage(&o, &err);
  CHECK(m == NULL);
  CHECK(strstr(err.msg, "nominal") && strstr(err.msg, "beam misses mirror") && strstr(err.msg, "'X'"));
  printf("nominal: %s\n", err.msg);
  if (m) ns_model_free(m);

  /* during a run: a 6 mm y excursion takes pass E off the mirror */
  o.bx = 0.0;
  m = stage(&o, &err);
  CHECK(m != NULL);
  if (!m) return;
  ns_data* d = ns_data_create(m);
  double ML[3], meas[3], em[3], tr[6], zero[3] = {0, 0, 0}, dr[3] = {0, 0.006, 0};
  CHECK(read_at(m, d, 0.125, dr, zero, ML, meas, em, tr) == NS_EINVAL);
  CHECK(strstr(d->err.msg, "beam misses mirror") && strstr(d->err.msg, "'X'") && strstr(d->err.msg, "t = 0.125"));
  CHECK(d->err.t_s == 0.125);
  printf("run: %s\n", d->err.msg);
  ns_data_free(d);
  ns_model_free(m);

  /* a duplicate channel name across interferometers */
  m = ns_model_create();
  double J[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  ns_model_add_body(m, "b", 1.0, J, COM, 0, &err);
  ns_ifm a;
  ns_mirror mir = {0, pose(NULL, 0, 0, 0.1)};
  ns_pose I0 = pose(NULL, 0, 0, 0);
  ns_ifm_init(&a, "a", NS_GROUND, &I0, &mir, NULL);
  add_ch(&a, "Z", 0.0, 0.0, 0.0);
  CHECK(ns_model_add_interferometer(m, &a, &err) == 0);
  CHECK(ns_model_add_interferometer(m, &a, &err) == NS_EINVAL && strstr(err.msg, "'Z'"));
  ns_model_free(m);
}

int main(void)
{
  test_translation();
  test_abbe();
  test_errors();
  CHECK_DONE();
}
