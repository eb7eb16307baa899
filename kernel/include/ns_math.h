/* Small fixed-size linear algebra: 3-vectors, 3x3 row-major matrices, rigid poses. */
#ifndef NS_MATH_H
#define NS_MATH_H

#include <math.h>

#define NS_PI 3.14159265358979323846

/* A rigid pose: rotation R (row-major 3x3) and position p. As a homogeneous
 * transform a_b T = [R p; 0 1] it gives frame b in frame a. */
typedef struct ns_pose {
  double R[9];
  double p[3];
} ns_pose;

static inline void ns_v3_set(double* o, double x, double y, double z)
{
  o[0] = x;
  o[1] = y;
  o[2] = z;
}
static inline void ns_v3_copy(double* o, const double* a)
{
  o[0] = a[0];
  o[1] = a[1];
  o[2] = a[2];
}
static inline void ns_v3_add(double* o, const double* a, const double* b)
{
  o[0] = a[0] + b[0];
  o[1] = a[1] + b[1];
  o[2] = a[2] + b[2];
}
static inline void ns_v3_sub(double* o, const double* a, const double* b)
{
  o[0] = a[0] - b[0];
  o[1] = a[1] - b[1];
  o[2] = a[2] - b[2];
}
static inline void ns_v3_scale(double* o, const double* a, double s)
{
  o[0] = s * a[0];
  o[1] = s * a[1];
  o[2] = s * a[2];
}
static inline void ns_v3_axpy(double* o, double s, const double* a)
{
  o[0] += s * a[0];
  o[1] += s * a[1];
  o[2] += s * a[2];
}
static inline double ns_v3_dot(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline double ns_v3_norm(const double* a) { return sqrt(ns_v3_dot(a, a)); }
static inline void ns_v3_cross(double* o, const double* a, const double* b)
{
  double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
  o[0] = x;
  o[1] = y;
  o[2] = z;
}

/* o = R a and o = R^T a (o may not alias a) */
static inline void ns_m3_mul_v(double* o, const double* R, const double* a)
{
  o[0] = R[0] * a[0] + R[1] * a[1] + R[2] * a[2];
  o[1] = R[3] * a[0] + R[4] * a[1] + R[5] * a[2];
  o[2] = R[6] * a[0] + R[7] * a[1] + R[8] * a[2];
}
static inline void ns_m3_mul_tv(double* o, const double* R, const double* a)
{
  o[0] = R[0] * a[0] + R[3] * a[1] + R[6] * a[2];
  o[1] = R[1] * a[0] + R[4] * a[1] + R[7] * a[2];
  o[2] = R[2] * a[0] + R[5] * a[1] + R[8] * a[2];
}
/* O = A B, O = A^T B, O = A B^T (O may not alias A or B) */
void ns_m3_mul(double* O, const double* A, const double* B);
void ns_m3_tmul(double* O, const double* A, const double* B);
void ns_m3_mult(double* O, const double* A, const double* B);
void ns_m3_identity(double* O);

/* R = Rz(ψ) Ry(β) Rx(α) for Cardan angles th = (α, β, ψ). */
void ns_cardan_to_R(double* R, const double* th);
/* dR = R − I for Cardan angles th, computed without cancellation, so that
 * (R − I)·c keeps full relative precision for small rotations. */
void ns_cardan_to_dR(double* dR, const double* th);
/* E(θ), row-major: the body-frame angular velocity ω = E θ̇, and the
 * body-frame rotation δR = R [E δθ]× of a change δθ of the angles. */
void ns_cardan_E(double E[9], const double th[3]);
/* The Cardan rates (α̇, β̇, ψ̇) for body-frame angular velocity w at angles
 * th (docs/MODEL.md §1); valid for |β| < 90°. */
void ns_cardan_rates(double* thdot, const double* th, const double* w);
/* Rotation vector φ = log(R) (axis × angle, |φ| ≤ π). */
void ns_rotvec_from_R(double* phi, const double* R);

/* Pose algebra: o = a ∘ b, o = a⁻¹, o = a⁻¹ ∘ b; point and vector maps. */
void ns_pose_mul(ns_pose* o, const ns_pose* a, const ns_pose* b);
void ns_pose_inv(ns_pose* o, const ns_pose* a);
void ns_pose_invmul(ns_pose* o, const ns_pose* a, const ns_pose* b);
void ns_pose_identity(ns_pose* o);
void ns_pose_point(double* o, const ns_pose* a, const double* x);

#endif
