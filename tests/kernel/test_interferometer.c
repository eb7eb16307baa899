/* Validation of the plane-mirror interferometer model f_m and its multi-axis readings. */
#include "check.h"
#include "kit.h"
#include "ns_interferometer.h"

#include <stdio.h>
#include <string.h>

static const double PI = 3.14159265358979323846;

static ns_pose trans(double x, double y, double z)
{
  ns_pose P;
  ns_pose_identity(&P);
  ns_v3_set(P.p, x, y, z);
  return P;
}

/* the pose Trans(c) · Rot(axis, t) · Trans(−c) · P */
static ns_pose rotate_about(const ns_pose* P, const double* axis, double t, const double* c)
{
  ns_pose Q, out;
  double q[3];
  kit_rot(Q.R, axis, t);
  ns_m3_mul_v(q, Q.R, c);
  ns_v3_sub(Q.p, c, q);
  ns_pose_mul(&out, &Q, P);
  return out;
}

static double dist3(const double* a, const double* b)
{
  double d[3];
  ns_v3_sub(d, a, b);
  return ns_v3_norm(d);
}

static const double D0 = 0.3, LN = 0.05, XA = 0.006, YA = -0.004;

/* Reference: aligned mirror at D_0 gives A1 = A, C = A, L = 4 (D_0 + L_n); a
 * translation Δ along z reads ML = Δ (docs/MODEL.md §3.1 checks). */
static void test_aligned(void)
{
  ns_fm fm;
  ns_error err;
  CHECK_MSG(ns_fm_init(&fm, "X", LN, XA, YA, &err) == NS_OK, "init: %s", err.msg);
  ns_pose P = trans(0, 0, D0);
  ns_fm_path path;
  CHECK_MSG(ns_fm_trace(&fm, &P, NULL, &path, &err) == NS_OK, "trace: %s", err.msg);
  CHECK_MSG(dist3(path.A1, path.A) < 1e-15, "A1 = A: off by %.3g m", dist3(path.A1, path.A));
  CHECK_MSG(dist3(path.C, path.A) < 1e-15, "C = A: off by %.3g m", dist3(path.C, path.A));
  CHECK_MSG(fabs(path.L - 4 * (D0 + LN)) < 1e-15, "L = %.17g, want %.17g", path.L, 4 * (D0 + LN));
  double Dexp[3] = {-2 * XA, -2 * YA, 0}, Eexp[3] = {-2 * XA, -2 * YA, D0 + LN};
  CHECK_MSG(dist3(path.D, Dexp) < 1e-15 && dist3(path.E, Eexp) < 1e-15, "D, E off");
  CHECK_MSG(fabs(path.hit_B[0] - XA) < 1e-15 && fabs(path.hit_E[0] + XA) < 1e-15, "hit points");
  double L0 = path.L, worst = 0;
  for (double d = 1e-9; d <= 1.0001e-3; d *= 10) {
    for (int sg = -1; sg <= 1; sg += 2) {
      ns_pose Pd = trans(0, 0, D0 + sg * d);
      double L;
      CHECK_MSG(ns_fm_length(&fm, &Pd, &L, &err) == NS_OK, "length: %s", err.msg);
      double e = fabs((L - L0) / 4 - sg * d);
      if (e > worst) worst = e;
      CHECK_MSG(e <= 1e-15, "translation %g m reads with error %.3g m", sg * d, e);
    }
  }
  printf("aligned: |L - 4(D0+Ln)| = %.3g m; translation 1 nm..1 mm worst |ML - Δ| = %.3g m\n", fabs(L0 - 4 * (D0 + LN)),
         worst);
}

/* Reference: tilt θ about an axis ⊥ beam through a point y_c from R's axis along the
 * lever direction, (axis, lever, beam) right-handed: ML = −y_c θ − (D_0 + L_n) θ² + O(θ³).
 * Even part (ML(θ)+ML(−θ))/2 → quadratic, odd part (ML(θ)−ML(−θ))/2 → linear. */
static void test_tilt(void)
{
  ns_fm fm;
  ns_fm_init(&fm, "X", LN, XA, YA, NULL);
  ns_pose P0 = trans(0, 0, D0);
  double L0;
  ns_fm_length(&fm, &P0, &L0, NULL);
  const double axes[2][3] = {{1, 0, 0}, {0, 1, 0}};
  const double levers[2][3] = {{0, 1, 0}, {-1, 0, 0}}; /* x × y = z, y × (−x) = z */
  const double ycs[] = {0.0, 0.01, -0.025, 0.1};
  const double ths[] = {1e-3, 1e-4, 1e-5, 1e-6};
  double worst2 = 0, worst1 = 0;
  for (int a = 0; a < 2; a++)
    for (int i = 0; i < 4; i++)
      for (int j = 0; j < 4; j++) {
        double yc = ycs[i], th = ths[j], ML[2];
        double c[3] = {yc * levers[a][0], yc * levers[a][1], D0};
        for (int s = 0; s < 2; s++) {
          ns_pose P = rotate_about(&P0, axes[a], s ? -th : th, c);
          double L;
          ns_error err;
          CHECK_MSG(ns_fm_length(&fm, &P, &L, &err) == NS_OK, "tilt: %s", err.msg);
          ML[s] = (L - L0) / 4;
        }
        double c2 = 0.5 * (ML[0] + ML[1]) / (th * th), c1 = 0.5 * (ML[0] - ML[1]) / th;
        double r2 = fabs(c2 + (D0 + LN)) / (D0 + LN), e1 = fabs(c1 + yc);
        if (r2 > worst2) worst2 = r2;
        if (e1 > worst1) worst1 = e1;
        CHECK_MSG(r2 < 1e-3, "axis %d y_c %g θ %g: θ² coefficient %.9g, want %.9g", a, yc, th, c2, -(D0 + LN));
        CHECK_MSG(e1 < 1e-3 * fabs(yc) + 1e-10, "axis %d y_c %g θ %g: θ coefficient %.12g, want %g", a, yc, th, c1,
                  -yc);
      }
  printf("tilt: worst relative error of the θ² coefficient %.3g, worst |c1 + y_c| %.3g m/rad "
         "(θ = 1e-6..1e-3 rad)\n",
         worst2, worst1);
}

/* Reference: geometry only: a hit point outside the mirror or an unusable mirror
 * orientation is an error naming the channel. */
static void test_errors(void)
{
  ns_fm fm;
  ns_error err;
  ns_fm_init(&fm, "Xa", LN, XA, YA, NULL);
  fm.half_x = 0.008;
  fm.half_y = 0.008;
  double L;
  /* centred: B at (x_A, y_A), E at (−x_A, −y_A) on the mirror; both inside */
  ns_pose P = trans(0, 0, D0);
  CHECK_MSG(ns_fm_length(&fm, &P, &L, &err) == NS_OK, "centred bounded mirror: %s", err.msg);
  /* mirror centre moved +4 mm in x: B at 2 mm, E at −10 mm → E misses */
  P = trans(0.004, 0, D0);
  ns_error_clear(&err);
  int rc = ns_fm_length(&fm, &P, &L, &err);
  CHECK_MSG(rc == NS_EINVAL && strstr(err.msg, "beam misses mirror") && strstr(err.msg, "'Xa'") &&
                strstr(err.msg, " E ") && strcmp(err.what, "Xa") == 0,
            "E miss: rc %d msg '%s'", rc, err.msg);
  printf("error (E misses): %s\n", err.msg);
  P = trans(0, 0.02, D0);
  rc = ns_fm_length(&fm, &P, &L, &err);
  CHECK_MSG(rc == NS_EINVAL && strstr(err.msg, "beam misses mirror") && strstr(err.msg, " B "),
            "B miss: rc %d msg '%s'", rc, err.msg);
  /* normal perpendicular to the beam */
  const double ax[3] = {1, 0, 0};
  P = trans(0, 0, D0);
  kit_rot(P.R, ax, 0.5 * PI);
  rc = ns_fm_length(&fm, &P, &L, &err);
  CHECK_MSG(rc == NS_EINVAL && strstr(err.msg, "perpendicular") && strstr(err.msg, "'Xa'"),
            "perpendicular: rc %d msg '%s'", rc, err.msg);
  printf("error (perpendicular): %s\n", err.msg);
  /* incidence above 45°: the beam does not come back */
  kit_rot(P.R, ax, 1.0);
  rc = ns_fm_length(&fm, &P, &L, &err);
  CHECK_MSG(rc == NS_EINVAL && strstr(err.msg, "does not return"), "60 deg: rc %d '%s'", rc, err.msg);
  /* mirror turned round */
  kit_rot(P.R, ax, PI);
  rc = ns_fm_length(&fm, &P, &L, &err);
  CHECK_MSG(rc == NS_EINVAL && strstr(err.msg, "back of the mirror"), "back: rc %d '%s'", rc, err.msg);
  /* mirror behind the exit point */
  P = trans(0, 0, -LN - 0.01);
  rc = ns_fm_length(&fm, &P, &L, &err);
  CHECK_MSG(rc == NS_EINVAL && strstr(err.msg, "behind"), "behind: rc %d '%s'", rc, err.msg);
}

/* Reference: a surface displaced by e along +z_M (away from the interferometer)
 * adds 2 e cos(i) per hit: a constant e reads ML = +e (x_meas = x + f_mirror), and a
 * surface raised toward the interferometer (e < 0) shortens the path. To first
 * order this equals translating the mirror by e along its z axis. */
static void test_unflatness(void)
{
  ns_fm fm;
  ns_fm_init(&fm, "X", LN, XA, YA, NULL);
  ns_pose P = trans(0, 0, D0);
  double L0, L, worst = 0;
  ns_fm_length(&fm, &P, &L0, NULL);
  const double es[] = {1e-9, -1e-9, 50e-9, -50e-9, 1e-6};
  for (int i = 0; i < 5; i++) {
    fm.e0 = es[i];
    ns_fm_length(&fm, &P, &L, NULL);
    double e = fabs((L - L0) / 4 - es[i]);
    if (e > worst) worst = e;
    CHECK_MSG(e < 1e-15, "constant e = %g m reads %.17g", es[i], (L - L0) / 4);
  }
  fm.e0 = -20e-9;
  ns_fm_length(&fm, &P, &L, NULL);
  CHECK_MSG(L < L0, "a surface raised toward the interferometer must shorten the path");
  /* tilted mirror: e along the normal ≈ translating the mirror by e along z_M */
  const double ax[3] = {0.6, 0.8, 0};
  double c[3] = {0.01, -0.02, D0};
  ns_pose Pt = rotate_about(&P, ax, 1e-3, c);
  ns_pose Pe = Pt;
  double e = 100e-9, Le, Lt;
  for (int k = 0; k < 3; k++) Pe.p[k] += e * Pt.R[3 * k + 2];
  fm.e0 = 0;
  ns_fm_length(&fm, &Pe, &Lt, NULL);
  fm.e0 = e;
  ns_fm_length(&fm, &Pt, &Le, NULL);
  CHECK_MSG(fabs(Le - Lt) / 4 < 1e-14, "tilted: map %.17g vs moved plane %.17g", Le, Lt);
  printf("unflatness: constant e reads +e to %.3g m; tilted 1 mrad, e = 100 nm: "
         "|map - moved plane| = %.3g m in ML\n",
         worst, fabs(Le - Lt) / 4);
}

/* Reference: eq. 16 with sub-frames ±D_b/2: L0 from the nominal pose makes the
 * nominal reading zero; a mirror translation δ along the beam reads δ on every
 * channel, and a yaw θ about the mirror centre reads ±(D_b/2) θ − (D_0 + L_n) θ². */
static void test_multi_axis(void)
{
  const double Db = 0.05;
  ns_error err;
  /* y interferometer at the world origin, beam along +y, I's y axis = world +z */
  ns_pose W_I;
  double R[9] = {-1, 0, 0, 0, 0, 1, 0, 1, 0}; /* columns: x_I = −x_W, y_I = z_W, z_I = y_W */
  memcpy(W_I.R, R, sizeof R);
  ns_v3_set(W_I.p, 0, 0, 0);
  ns_pose W_M = W_I;
  W_M.p[1] = D0;
  ns_mirror mir = {2, W_M};
  ns_ifm ifm;
  ns_pose id;
  ns_pose_identity(&id);
  CHECK_MSG(ns_ifm_init(&ifm, "iy", 0, &id, &mir, &err) == NS_OK, "init");
  ns_ifm_channel ch;
  memset(&ch, 0, sizeof ch);
  ns_fm_init(&ch.fm, "Y1", LN, XA, YA, NULL);
  ch.fm.half_x = 0.2;
  ch.fm.half_y = 0.01;
  ch.I_Ik = trans(-Db / 2, 0, 0); /* Y1 on the world +x side */
  ch.M_Mk = trans(-Db / 2, 0, 0);
  CHECK_MSG(ns_ifm_add_channel(&ifm, &ch, NULL, &err) == NS_OK, "add Y1");
  snprintf(ch.fm.name, sizeof ch.fm.name, "Y2");
  ch.I_Ik = trans(Db / 2, 0, 0);
  ch.M_Mk = trans(Db / 2, 0, 0);
  CHECK_MSG(ns_ifm_add_channel(&ifm, &ch, NULL, &err) == NS_OK, "add Y2");
  CHECK_MSG(ns_ifm_add_channel(&ifm, &ch, NULL, &err) == NS_EINVAL, "duplicate name accepted");
  CHECK_MSG(ns_ifm_set_nominal(&ifm, &W_I, &W_M, &err) == NS_OK, "nominal: %s", err.msg);
  double ML[2];
  CHECK_MSG(ns_ifm_read(&ifm, &W_I, &W_M, ML, &err) == NS_OK && ML[0] == 0 && ML[1] == 0, "nominal reading %g %g",
            ML[0], ML[1]);
  ns_pose Wd = W_M;
  Wd.p[1] += 1e-6;
  ns_ifm_read(&ifm, &W_I, &Wd, ML, &err);
  CHECK_MSG(fabs(ML[0] - 1e-6) < 1e-15 && fabs(ML[1] - 1e-6) < 1e-15, "translation %g %g", ML[0], ML[1]);
  const double z[3] = {0, 0, 1};
  double th = 1e-6;
  ns_pose Wr = rotate_about(&W_M, z, th, W_M.p);
  ns_ifm_read(&ifm, &W_I, &Wr, ML, &err);
  double q = -(D0 + LN) * th * th; /* the cosine term of the tilt check */
  CHECK_MSG(fabs(ML[0] - (Db / 2 * th + q)) < 1e-15 && fabs(ML[1] - (-Db / 2 * th + q)) < 1e-15,
            "yaw: Y1 %.9g, Y2 %.9g, want ±%.9g %+.3g", ML[0], ML[1], Db / 2 * th, q);
  printf("multi-axis: yaw 1 urad reads Y1 %.9g m, Y2 %.9g m (want ±D_b/2 θ − (D0+Ln) θ² = "
         "±%.9g %+.3g); errors %.2g, %.2g m\n",
         ML[0], ML[1], Db / 2 * th, q, ML[0] - (Db / 2 * th + q), ML[1] - (-Db / 2 * th + q));
  /* the mirror's extent is in M (x_M = −x_W): moving the mirror by +s along world x
   * moves the hit points by +s along M's x; Y1 hits near M's x = −D_b/2, Y2 near +D_b/2 */
  ns_pose Ws = W_M;
  Ws.p[0] = 0.15;
  int rc = ns_ifm_read(&ifm, &W_I, &Ws, ML, &err);
  CHECK_MSG(rc == NS_OK, "shift +0.15 m: rc %d %s", rc, err.msg);
  Ws.p[0] = 0.19;
  rc = ns_ifm_read(&ifm, &W_I, &Ws, ML, &err);
  CHECK_MSG(rc == NS_EINVAL && strstr(err.msg, "beam misses mirror") && strstr(err.msg, "'Y2'"),
            "shift +0.19 m: rc %d '%s'", rc, err.msg);
  printf("multi-axis error: %s\n", err.msg);
  Ws.p[0] = -0.19;
  rc = ns_ifm_read(&ifm, &W_I, &Ws, ML, &err);
  CHECK_MSG(rc == NS_EINVAL && strstr(err.msg, "'Y1'"), "shift -0.19 m: rc %d '%s'", rc, err.msg);
}

int main(void)
{
  test_aligned();
  test_tilt();
  test_errors();
  test_unflatness();
  test_multi_axis();
  CHECK_DONE();
}
