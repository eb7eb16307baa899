/* Small fixed-size linear algebra: rotations, Cardan angles, rotation vectors, poses. */
#include "ns_math.h"

#include <string.h>

void ns_m3_mul(double* O, const double* A, const double* B)
{
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) O[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

void ns_m3_tmul(double* O, const double* A, const double* B)
{
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) O[3 * i + j] = A[i] * B[j] + A[3 + i] * B[3 + j] + A[6 + i] * B[6 + j];
}

void ns_m3_mult(double* O, const double* A, const double* B)
{
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      O[3 * i + j] = A[3 * i] * B[3 * j] + A[3 * i + 1] * B[3 * j + 1] + A[3 * i + 2] * B[3 * j + 2];
}

void ns_m3_identity(double* O)
{
  static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  memcpy(O, I, sizeof I);
}

void ns_cardan_to_R(double* R, const double* th)
{
  double ca = cos(th[0]), sa = sin(th[0]);
  double cb = cos(th[1]), sb = sin(th[1]);
  double cp = cos(th[2]), sp = sin(th[2]);
  R[0] = cp * cb;
  R[1] = cp * sb * sa - sp * ca;
  R[2] = cp * sb * ca + sp * sa;
  R[3] = sp * cb;
  R[4] = sp * sb * sa + cp * ca;
  R[5] = sp * sb * ca - cp * sa;
  R[6] = -sb;
  R[7] = cb * sa;
  R[8] = cb * ca;
}

/* cos x − 1 without cancellation */
static double cosm1(double x)
{
  double h = sin(0.5 * x);
  return -2.0 * h * h;
}

void ns_cardan_to_dR(double* dR, const double* th)
{
  double sa = sin(th[0]), sb = sin(th[1]), sp = sin(th[2]);
  double ma = cosm1(th[0]), mb = cosm1(th[1]), mp = cosm1(th[2]);
  double ca = 1.0 + ma, cb = 1.0 + mb, cp = 1.0 + mp;
  dR[0] = mp * mb + mp + mb;
  dR[1] = cp * sb * sa - sp * ca;
  dR[2] = cp * sb * ca + sp * sa;
  dR[3] = sp * cb;
  dR[4] = sp * sb * sa + mp * ma + mp + ma;
  dR[5] = sp * sb * ca - cp * sa;
  dR[6] = -sb;
  dR[7] = cb * sa;
  dR[8] = mb * ma + mb + ma;
}

/* inverse of ω = [α̇ − ψ̇ sβ; β̇ cα + ψ̇ sα cβ; −β̇ sα + ψ̇ cα cβ] */
void ns_cardan_E(double E[9], const double th[3])
{
  double ca = cos(th[0]), sa = sin(th[0]), cb = cos(th[1]), sb = sin(th[1]);
  const double e[9] = {1, 0, -sb, 0, ca, sa * cb, 0, -sa, ca * cb};
  memcpy(E, e, sizeof e);
}

void ns_cardan_rates(double* thdot, const double* th, const double* w)
{
  double ca = cos(th[0]), sa = sin(th[0]);
  double cb = cos(th[1]), sb = sin(th[1]);
  double psid = (sa * w[1] + ca * w[2]) / cb;
  thdot[0] = w[0] + psid * sb;
  thdot[1] = ca * w[1] - sa * w[2];
  thdot[2] = psid;
}

void ns_rotvec_from_R(double* phi, const double* R)
{
  double c = 0.5 * (R[0] + R[4] + R[8] - 1.0);
  double v[3] = {R[7] - R[5], R[2] - R[6], R[3] - R[1]}; /* 2 sinθ · axis */
  double s = 0.5 * ns_v3_norm(v);
  if (c > 1.0) c = 1.0;
  if (c < -1.0) c = -1.0;
  double th = atan2(s, c);
  if (s < 1e-6 && c > 0) {
    /* small angle: θ/sinθ ≈ 1 + θ²/6 */
    ns_v3_scale(phi, v, 0.5 * (1.0 + th * th / 6.0));
    return;
  }
  if (c < -0.999999) {
    /* near π: axis from the diagonal of (R + I)/2 = a aᵀ */
    int k = (R[0] >= R[4] && R[0] >= R[8]) ? 0 : (R[4] >= R[8] ? 1 : 2);
    double a[3];
    a[k] = sqrt(fmax(0.0, 0.5 * (R[4 * k] + 1.0)));
    for (int i = 0; i < 3; i++)
      if (i != k) a[i] = 0.5 * (R[3 * i + k] + R[3 * k + i]) / (2.0 * a[k]);
    if (ns_v3_dot(a, v) < 0) ns_v3_scale(a, a, -1.0);
    ns_v3_scale(phi, a, th);
    return;
  }
  ns_v3_scale(phi, v, 0.5 * th / s);
}

void ns_pose_mul(ns_pose* o, const ns_pose* a, const ns_pose* b)
{
  ns_pose r;
  ns_m3_mul(r.R, a->R, b->R);
  ns_m3_mul_v(r.p, a->R, b->p);
  ns_v3_add(r.p, r.p, a->p);
  *o = r;
}

void ns_pose_inv(ns_pose* o, const ns_pose* a)
{
  ns_pose r;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) r.R[3 * i + j] = a->R[3 * j + i];
  ns_m3_mul_v(r.p, r.R, a->p);
  ns_v3_scale(r.p, r.p, -1.0);
  *o = r;
}

void ns_pose_invmul(ns_pose* o, const ns_pose* a, const ns_pose* b)
{
  ns_pose r;
  double d[3];
  ns_m3_tmul(r.R, a->R, b->R);
  ns_v3_sub(d, b->p, a->p);
  ns_m3_mul_tv(r.p, a->R, d);
  *o = r;
}

void ns_pose_identity(ns_pose* o)
{
  ns_m3_identity(o->R);
  o->p[0] = o->p[1] = o->p[2] = 0.0;
}

void ns_pose_point(double* o, const ns_pose* a, const double* x)
{
  double t[3];
  ns_m3_mul_v(t, a->R, x);
  ns_v3_add(o, t, a->p);
}
