/* Validation of the displacement solvers: eq. 17, the general layout solver, Abbe arms, rank checks. */
#include "check.h"
#include "kit.h"
#include "ns_displacement.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double urand(double lo, double hi) { return lo + (hi - lo) * (rand() / (double)RAND_MAX); }

/* a magnitude in [lo, hi] on a log scale with a random sign */
static double lrand(double lo, double hi)
{
  double v = exp(urand(log(lo), log(hi)));
  return rand() & 1 ? v : -v;
}

/* interferometer frames for beams along world +x, +y, +z (I's y = world +z for
 * horizontal beams, docs/MODEL.md §8), as row-major R with columns x_I, y_I, z_I */
static const double R_BEAM_X[9] = {0, 0, 1, 1, 0, 0, 0, 1, 0};
static const double R_BEAM_Y[9] = {-1, 0, 0, 0, 0, 1, 0, 1, 0};
static const double R_BEAM_Z[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

static ns_pose pose(const double* R, double x, double y, double z)
{
  ns_pose P;
  memcpy(P.R, R, sizeof P.R);
  ns_v3_set(P.p, x, y, z);
  return P;
}

static ns_pose trans(double x, double y, double z)
{
  ns_pose P;
  ns_pose_identity(&P);
  ns_v3_set(P.p, x, y, z);
  return P;
}

/* R = exp([φ]×) (Rodrigues) */
static void rotvec_R(double* R, const double* phi)
{
  double t = ns_v3_norm(phi);
  double a[3] = {1, 0, 0};
  if (t > 0) ns_v3_scale(a, phi, 1.0 / t);
  kit_rot(R, a, t);
}

/* the rigid motion that rotates by φ about point c and then translates by δ:
 * x ↦ R(φ)(x − c) + c + δ; applied on the left of a world pose */
static void move(ns_pose* out, const ns_pose* W, const double* phi, const double* c, const double* del)
{
  ns_pose Q;
  double q[3];
  rotvec_R(Q.R, phi);
  ns_m3_mul_v(q, Q.R, c);
  for (int i = 0; i < 3; i++) Q.p[i] = c[i] - q[i] + del[i];
  ns_pose_mul(out, &Q, W);
}

static const double LN = 0.05, XA = 0.006, YA = 0.0;

/* an interferometer with its mirror; channels are added with offsets (a, b) in I */
static void make_ifm(ns_ifm* ifm, const char* name, const ns_pose* W_I, const ns_pose* W_M)
{
  ns_mirror mir = {1, *W_M};
  ns_ifm_init(ifm, name, 0, W_I, &mir, NULL);
}

static void add_ch(ns_ifm* ifm, const char* name, double a, double b)
{
  ns_ifm_channel ch;
  memset(&ch, 0, sizeof ch);
  ns_fm_init(&ch.fm, name, LN, XA, YA, NULL);
  ch.I_Ik = trans(a, b, 0);
  ch.M_Mk = trans(a, b, 0);
  ns_error err;
  CHECK_MSG(ns_ifm_add_channel(ifm, &ch, NULL, &err) == NS_OK, "add %s: %s", name, err.msg);
}

/* a stage: interferometers on the base (world poses = their mount), mirrors on the
 * slider, the operating point O at the world origin, metrology frame = world */
typedef struct stage {
  int n_ifm;
  ns_ifm ifm[3];
  ns_pose W_I[3], W_M0[3];
  int n; /* channels in all */
  double d[NS_DISP_MAX_CHANNELS][3], p[NS_DISP_MAX_CHANNELS][3];
  const char* names[NS_DISP_MAX_CHANNELS];
} stage;

static void stage_finish(stage* st)
{
  ns_pose G;
  ns_pose_identity(&G);
  double o[3] = {0, 0, 0};
  ns_error err;
  st->n = 0;
  for (int i = 0; i < st->n_ifm; i++) {
    CHECK_MSG(ns_ifm_set_nominal(&st->ifm[i], &st->W_I[i], &st->W_M0[i], &err) == NS_OK, "nominal: %s", err.msg);
    CHECK_MSG(ns_disp_layout(&st->ifm[i], &st->W_I[i], &st->W_M0[i], &G, o, st->d + st->n, st->p + st->n, &err) ==
                  NS_OK,
              "layout: %s", err.msg);
    for (int k = 0; k < st->ifm[i].n_channel; k++) st->names[st->n + k] = st->ifm[i].ch[k].fm.name;
    st->n += st->ifm[i].n_channel;
  }
}

/* readings of every channel after moving the slider (all mirrors) by (φ about c, δ) */
static void stage_read(const stage* st, const double* phi, const double* c, const double* del, double* ML)
{
  int n = 0;
  for (int i = 0; i < st->n_ifm; i++) {
    ns_pose W_M;
    ns_error err;
    move(&W_M, &st->W_M0[i], phi, c, del);
    CHECK_MSG(ns_ifm_read(&st->ifm[i], &st->W_I[i], &W_M, ML + n, &err) == NS_OK, "read: %s", err.msg);
    n += st->ifm[i].n_channel;
  }
}

/* H-type 2 + 1: X beam along +x at height z_b through y = x_off (O at the origin);
 * Y1, Y2 along +y at x = ±D_b/2 (Y1 on the +x side), height z_b. */
static void stage_2p1(stage* st, double Db, double y_off, double z_b)
{
  memset(st, 0, sizeof *st);
  st->n_ifm = 2;
  st->W_I[0] = pose(R_BEAM_X, -0.45, 0, 0);
  st->W_M0[0] = pose(R_BEAM_X, -0.15, 0, 0);
  make_ifm(&st->ifm[0], "ix", &st->W_I[0], &st->W_M0[0]);
  add_ch(&st->ifm[0], "X", y_off, z_b); /* I's x = world y, I's y = world z */
  st->W_I[1] = pose(R_BEAM_Y, 0, -0.40, 0);
  st->W_M0[1] = pose(R_BEAM_Y, 0, -0.12, 0);
  make_ifm(&st->ifm[1], "iy", &st->W_I[1], &st->W_M0[1]);
  add_ch(&st->ifm[1], "Y1", -Db / 2, z_b); /* I's x = world −x */
  add_ch(&st->ifm[1], "Y2", Db / 2, z_b);
  stage_finish(st);
}

/* Reference: eq. 17, x = X, y = (Y1 + Y2)/2, θz = (Y1 − Y2)/D_b, as a matrix product. */
static void test_2p1(void)
{
  const double Db = 0.05;
  double worst = 0;
  for (int t = 0; t < 1000; t++) {
    double r[3] = {urand(-1e-3, 1e-3), urand(-1e-3, 1e-3), urand(-1e-3, 1e-3)}, o[3];
    const double S17[3][3] = {{1, 0, 0}, {0, 0.5, 0.5}, {0, 1 / Db, -1 / Db}};
    CHECK_MSG(ns_disp_2p1(r, Db, o, NULL) == NS_OK, "2+1");
    for (int i = 0; i < 3; i++) {
      double ref = S17[i][0] * r[0] + S17[i][1] * r[1] + S17[i][2] * r[2];
      double e = fabs(o[i] - ref);
      if (e > worst) worst = e;
      CHECK_MSG(e <= 1e-15, "eq. 17 row %d: %.17g vs %.17g", i, o[i], ref);
    }
  }
  double r[3] = {0, 0, 0}, o[3];
  CHECK_MSG(ns_disp_2p1(r, 0.0, o, NULL) == NS_EINVAL, "D_b = 0 accepted");
  printf("2+1: eq. 17 worst |error| %.3g over 1000 random readings\n", worst);
}

/* Reference: for the H-type 2 + 1 geometry (X beam through O's y) the restricted
 * sensitivity matrix is [[1,0,0],[0,1,D_b/2],[0,1,−D_b/2]], whose inverse is eq. 17. */
static void test_general_equals_2p1(void)
{
  const double Db = 0.05;
  stage st;
  stage_2p1(&st, Db, 0.0, 0.02);
  ns_disp s;
  ns_error err;
  CHECK_MSG(ns_disp_build(&s, st.n, (const double(*)[3])st.d, (const double(*)[3])st.p, NS_DOF_X | NS_DOF_Y | NS_DOF_RZ,
                          st.names, &err) == NS_OK,
            "build: %s", err.msg);
  const double S17[3][3] = {{1, 0, 0}, {0, 0.5, 0.5}, {0, 1 / Db, -1 / Db}};
  double worstS = 0, worstA = 0;
  for (int i = 0; i < 3; i++)
    for (int k = 0; k < 3; k++) {
      double e = fabs(ns_disp_S(&s, i, k) - S17[i][k]);
      if (e > worstS) worstS = e;
      CHECK_MSG(e < 1e-12, "S[%d][%d] = %.17g, eq. 17 %.17g", i, k, ns_disp_S(&s, i, k), S17[i][k]);
    }
  for (int t = 0; t < 100; t++) {
    double r[3] = {urand(-1e-4, 1e-4), urand(-1e-4, 1e-4), urand(-1e-4, 1e-4)}, a[3], b[3];
    ns_disp_2p1(r, Db, a, NULL);
    ns_disp_apply(&s, r, b);
    for (int i = 0; i < 3; i++)
      if (fabs(a[i] - b[i]) > worstA) worstA = fabs(a[i] - b[i]);
  }
  CHECK_MSG(worstA < 1e-12, "general vs 2+1 on readings: %.3g", worstA);
  printf("general = 2+1: max |S - S17| %.3g, max |apply - eq.17| %.3g (cond %.3g)\n", worstS, worstA, s.cond);
}

/* Reference: a 3 + 3 layout (X1..X3 along +x at (y, z) = (0, 0), (0.08, 0), (0, 0.05);
 * Y1, Y2 along +y at (x, z) = (0, 0), (0, 0.05); Z1 along +z at (x, y) = (0.05, 0.05))
 * has a full-rank 6×6 sensitivity matrix A, so S A = I; readings from f_m of a small
 * pose (δ, φ) recover it up to second-order terms (cosine error ℓ φ², hit-point
 * sliding |δ| |φ|, second-order rotation |p| φ²) amplified by |S| ≤ 1/lever. */
static void test_six_dof(void)
{
  stage st;
  memset(&st, 0, sizeof st);
  st.n_ifm = 3;
  st.W_I[0] = pose(R_BEAM_X, -0.45, 0, 0);
  st.W_M0[0] = pose(R_BEAM_X, -0.15, 0, 0);
  make_ifm(&st.ifm[0], "ix", &st.W_I[0], &st.W_M0[0]);
  add_ch(&st.ifm[0], "X1", 0.0, 0.0);
  add_ch(&st.ifm[0], "X2", 0.08, 0.0);
  add_ch(&st.ifm[0], "X3", 0.0, 0.05);
  st.W_I[1] = pose(R_BEAM_Y, 0, -0.40, 0);
  st.W_M0[1] = pose(R_BEAM_Y, 0, -0.12, 0);
  make_ifm(&st.ifm[1], "iy", &st.W_I[1], &st.W_M0[1]);
  add_ch(&st.ifm[1], "Y1", 0.0, 0.0);
  add_ch(&st.ifm[1], "Y2", 0.0, 0.05);
  st.W_I[2] = pose(R_BEAM_Z, 0.05, 0.05, -0.35);
  st.W_M0[2] = pose(R_BEAM_Z, 0.05, 0.05, -0.06);
  make_ifm(&st.ifm[2], "iz", &st.W_I[2], &st.W_M0[2]);
  add_ch(&st.ifm[2], "Z1", 0.0, 0.0);
  stage_finish(&st);

  ns_disp s;
  ns_error err;
  CHECK_MSG(ns_disp_build(&s, st.n, (const double(*)[3])st.d, (const double(*)[3])st.p, NS_DOF_ALL, st.names, &err) ==
                NS_OK,
            "build 3+3: %s", err.msg);
  /* S · A = I on the six columns */
  double worstI = 0;
  for (int i = 0; i < 6; i++)
    for (int j = 0; j < 6; j++) {
      double acc = 0;
      for (int k = 0; k < st.n; k++) acc += ns_disp_S(&s, i, k) * s.A[6 * k + j];
      double e = fabs(acc - (i == j));
      if (e > worstI) worstI = e;
    }
  CHECK_MSG(worstI < 1e-12, "S A - I: %.3g", worstI);
  /* exact linear readings A q recover q */
  double worstLin = 0, worstT = 0, worstR = 0, worstBound = 0;
  const double c[3] = {0, 0, 0};
  for (int t = 0; t < 200; t++) {
    double q[6], r[NS_DISP_MAX_CHANNELS], m[6];
    for (int i = 0; i < 6; i++) q[i] = lrand(1e-9, 1e-6);
    for (int k = 0; k < st.n; k++) {
      r[k] = 0;
      for (int j = 0; j < 6; j++) r[k] += s.A[6 * k + j] * q[j];
    }
    ns_disp_apply(&s, r, m);
    for (int i = 0; i < 6; i++)
      if (fabs(m[i] - q[i]) > worstLin) worstLin = fabs(m[i] - q[i]);
    /* f_m readings of the same pose */
    stage_read(&st, q + 3, c, q, r);
    ns_disp_apply(&s, r, m);
    double dmax = 0, amax = 0;
    for (int i = 0; i < 3; i++) {
      dmax = fmax(dmax, fabs(q[i]));
      amax = fmax(amax, fabs(q[3 + i]));
    }
    /* second-order bound: (|δ| + 1 m · |φ|) |φ|, × 10 for the angle rows' 1/lever */
    double bound = 10.0 * (dmax + 1.0 * amax) * amax + 1e-15;
    for (int i = 0; i < 6; i++) {
      double e = fabs(m[i] - q[i]);
      if (i < 3 && e > worstT) worstT = e;
      if (i >= 3 && e > worstR) worstR = e;
      if (e / bound > worstBound) worstBound = e / bound;
      CHECK_MSG(e < (i < 3 ? 1.0 : 20.0) * bound, "3+3 f_m recovery of %s: %.3g vs bound %.3g", ns_dof_name(i), e,
                bound);
    }
  }
  CHECK_MSG(worstLin < 1e-12, "linear recovery %.3g", worstLin);
  printf("3+3: |S A - I| %.3g (cond %.3g); linear recovery %.3g; f_m recovery of 1e-9..1e-6 "
         "poses: translations %.3g m, angles %.3g rad (worst / bound %.3g)\n",
         worstI, s.cond, worstLin, worstT, worstR, worstBound);
}

/* Reference: a pure translation of the slider is measured exactly (x = δx, y = δy,
 * θz = 0). A yaw θ about a vertical axis through Q moves O by θ ẑ × (O − Q); a
 * beam whose line passes a distance b (along y) from O reads x_O − b θ, so eq. 17
 * shows the Abbe error −b θ, and the general solver, built with the beam's hit
 * point (Abbe arm b), removes it to second order. */
static void test_abbe(void)
{
  const double Db = 0.05, b = 0.03;
  stage st;
  stage_2p1(&st, Db, b, 0.02);
  ns_disp s;
  ns_error err;
  CHECK_MSG(ns_disp_build(&s, st.n, (const double(*)[3])st.d, (const double(*)[3])st.p, NS_DOF_X | NS_DOF_Y | NS_DOF_RZ,
                          st.names, &err) == NS_OK,
            "build: %s", err.msg);
  CHECK_MSG(fabs(st.p[0][1] - b) < 1e-15, "X hit point y = %g, want %g", st.p[0][1], b);
  /* pure translation */
  const double zero[3] = {0, 0, 0};
  double worstT = 0;
  for (int t = 0; t < 20; t++) {
    double del[3] = {lrand(1e-9, 1e-4), lrand(1e-9, 1e-4), lrand(1e-9, 1e-5)}, r[3], a[3], g[3];
    stage_read(&st, zero, zero, del, r);
    ns_disp_2p1(r, Db, a, NULL);
    ns_disp_apply(&s, r, g);
    double tru[3] = {del[0], del[1], 0};
    for (int i = 0; i < 3; i++) worstT = fmax(worstT, fmax(fabs(a[i] - tru[i]), fabs(g[i] - tru[i])));
  }
  CHECK_MSG(worstT < 1e-15, "translation measured with error %.3g", worstT);
  /* yaw about a vertical axis through Q, away from the beams */
  const double Q[3] = {0.1, -0.2, 0.0};
  double worst17 = 0, worstG = 0;
  for (int t = 0; t < 4; t++) {
    double th = t % 2 ? -1e-6 : 1e-6;
    if (t >= 2) th *= 10;
    double phi[3] = {0, 0, th}, r[3], a[3], g[3];
    stage_read(&st, phi, Q, zero, r);
    double tru[3] = {-th * (0 - Q[1]), th * (0 - Q[0]), th}; /* θ ẑ × (O − Q) */
    ns_disp_2p1(r, Db, a, NULL);
    ns_disp_apply(&s, r, g);
    double abbe = a[0] - tru[0], tol = 10 * 1.0 * th * th;
    CHECK_MSG(fabs(abbe - (-b * th)) < tol, "eq. 17 Abbe term %.6g, want -b θ = %.6g", abbe, -b * th);
    CHECK_MSG(fabs(g[0] - tru[0]) < tol && fabs(g[1] - tru[1]) < tol && fabs(g[2] - tru[2]) < 20 * tol,
              "general solver with Abbe arm: errors %.3g %.3g %.3g", g[0] - tru[0], g[1] - tru[1], g[2] - tru[2]);
    worst17 = fmax(worst17, fabs(abbe - (-b * th)));
    for (int i = 0; i < 3; i++) worstG = fmax(worstG, fabs(g[i] - tru[i]) / (i == 2 ? 20 : 1));
    if (t == 0)
      printf("abbe: θz = 1 urad about Q: eq. 17 x error %.6g m (−b θ = %.6g m); general solver "
             "errors (%.3g m, %.3g m, %.3g rad)\n",
             abbe, -b * th, g[0] - tru[0], g[1] - tru[1], g[2] - tru[2]);
  }
  printf("abbe: translation error %.3g m; |Abbe - (-b θ)| worst %.3g m; general worst %.3g\n", worstT, worst17, worstG);
}

/* Reference: two parallel x beams at the same height span only x and θz; asking
 * also for z (or for θy) leaves a null direction, which must be named. */
static void test_rank_deficient(void)
{
  double d[2][3] = {{1, 0, 0}, {1, 0, 0}};
  double p[2][3] = {{-0.15, 0.0, 0.0}, {-0.15, 0.05, 0.0}};
  const char* names[2] = {"X1", "X2"};
  ns_disp s;
  ns_error err;
  ns_error_clear(&err);
  int rc =
      ns_disp_build(&s, 2, (const double(*)[3])d, (const double(*)[3])p, NS_DOF_X | NS_DOF_RZ | NS_DOF_Z, names, &err);
  CHECK_MSG(rc == NS_EINVAL && strstr(err.msg, "cannot resolve: z") && strstr(err.msg, "rank 2") &&
                strstr(err.msg, "X1, X2"),
            "x, θz, z: rc %d '%s'", rc, err.msg);
  printf("rank: %s\n", err.msg);
  rc = ns_disp_build(&s, 2, (const double(*)[3])d, (const double(*)[3])p, NS_DOF_X | NS_DOF_RY, names, &err);
  CHECK_MSG(rc == NS_EINVAL && strstr(err.msg, "cannot resolve: θy"), "x, θy: rc %d '%s'", rc, err.msg);
  /* a single beam cannot separate x from θz: both named */
  rc =
      ns_disp_build(&s, 1, (const double(*)[3])d + 1, (const double(*)[3])p + 1, NS_DOF_X | NS_DOF_RZ, names + 1, &err);
  CHECK_MSG(rc == NS_EINVAL && strstr(err.msg, "cannot resolve: x, θz"), "one beam: rc %d '%s'", rc, err.msg);
  printf("rank: %s\n", err.msg);
  /* and the same two beams do resolve x and θz */
  rc = ns_disp_build(&s, 2, (const double(*)[3])d, (const double(*)[3])p, NS_DOF_X | NS_DOF_RZ, names, &err);
  CHECK_MSG(rc == NS_OK, "x, θz: %s", err.msg);
}

int main(void)
{
  srand(12345);
  test_2p1();
  test_general_equals_2p1();
  test_six_dof();
  test_abbe();
  test_rank_deficient();
  CHECK_DONE();
}
