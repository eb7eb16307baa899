/* Plane-mirror interferometers: the beam-path trace of eqs. 3–11 and multi-axis readings (eq. 16). */
#include "ns_interferometer.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* smallest cosine between the beam and the mirror normal, and between the
 * returning beam and R's axis, that still counts as a path */
#define FM_MIN_COS 1e-9

static const char* fm_name(const ns_fm* fm) { return fm->name[0] ? fm->name : "interferometer"; }

static int all_finite(const double* a, int n)
{
  for (int i = 0; i < n; i++)
    if (!isfinite(a[i])) return 0;
  return 1;
}

static void copy_name(char* dst, const char* src) { snprintf(dst, NS_IFM_NAME_MAX, "%s", src ? src : ""); }

int ns_fm_init(ns_fm* fm, const char* name, double L_n, double x_A, double y_A, ns_error* err)
{
  if (!fm) return ns_error_set(err, NS_EINVAL, name, NAN, "ns_fm_init: fm is NULL");
  memset(fm, 0, sizeof *fm);
  copy_name(fm->name, name);
  if (!isfinite(L_n) || !isfinite(x_A) || !isfinite(y_A) || L_n < 0)
    return ns_error_set(err, NS_EINVAL, fm_name(fm), NAN,
                        "interferometer '%s': L_n >= 0, x_A and y_A must be finite (got %g, %g, %g m)", fm_name(fm),
                        L_n, x_A, y_A);
  fm->L_n = L_n;
  fm->x_A = x_A;
  fm->y_A = y_A;
  fm->unflat.kind = NS_MAP_NONE;
  return NS_OK;
}

/* a point p (frame A) in the mirror frame M: M_Mk · (A_Mk)⁻¹ p; writes (x, y) */
static void hit_in_mirror(double* xy, const ns_pose* A_Mk, const ns_pose* M_Mk, const double* p)
{
  double d[3], q[3];
  ns_v3_sub(d, p, A_Mk->p);
  ns_m3_mul_tv(q, A_Mk->R, d);
  if (M_Mk) {
    double r[3];
    ns_pose_point(r, M_Mk, q);
    ns_v3_copy(q, r);
  }
  xy[0] = q[0];
  xy[1] = q[1];
}

/* "beam misses mirror" when a hit point lies outside a bounded extent */
static int check_extent(const ns_fm* fm, const char* pt, const double* xy, ns_error* err)
{
  int out_x = fm->half_x > 0 && fabs(xy[0]) > fm->half_x;
  int out_y = fm->half_y > 0 && fabs(xy[1]) > fm->half_y;
  if (!out_x && !out_y) return NS_OK;
  return ns_error_set(err, NS_EINVAL, fm_name(fm), NAN,
                      "beam misses mirror: channel '%s' hit point %s at (x, y) = (%.6g, %.6g) mm "
                      "in the mirror frame, outside its half-extent (%.6g, %.6g) mm",
                      fm_name(fm), pt, 1e3 * xy[0], 1e3 * xy[1], 1e3 * fm->half_x, 1e3 * fm->half_y);
}

int ns_fm_trace(const ns_fm* fm, const ns_pose* I_M, const ns_pose* M_Mk, ns_fm_path* out, ns_error* err)
{
  if (!fm || !I_M || !out)
    return ns_error_set(err, NS_EINVAL, fm ? fm_name(fm) : NULL, NAN, "ns_fm_trace: fm, I_M and out are required");
  const char* nm = fm_name(fm);
  if (!all_finite(I_M->R, 9) || !all_finite(I_M->p, 3))
    return ns_error_set(err, NS_ENONFINITE, nm, NAN, "channel '%s': the mirror pose is not finite", nm);

  /* eq. 3: A_M T = (I_A T)⁻¹ I_M T with I_A T = Trans(x_A, y_A, −L_n) */
  ns_pose A_M = *I_M;
  A_M.p[0] -= fm->x_A;
  A_M.p[1] -= fm->y_A;
  A_M.p[2] += fm->L_n;
  const double* PM = A_M.p;
  double V[3] = {-A_M.R[2], -A_M.R[5], -A_M.R[8]}; /* R·(0, 0, −1) */
  double VV = ns_v3_dot(V, V);
  double cos_B = -V[2] / sqrt(VV);

  /* the beam runs along +z from A; the normal must face it */
  if (fabs(cos_B) < FM_MIN_COS)
    return ns_error_set(err, NS_EINVAL, nm, NAN,
                        "channel '%s': mirror normal perpendicular to the beam "
                        "(cos of incidence %.3g)",
                        nm, cos_B);
  if (cos_B < 0)
    return ns_error_set(err, NS_EINVAL, nm, NAN,
                        "channel '%s': the beam meets the back of the mirror "
                        "(mirror z axis points toward the interferometer)",
                        nm);

  /* eqs. 4–5: B on the plane V·(P − P_M) = 0 with x = y = 0 */
  double* A = out->A;
  double* B = out->B;
  ns_v3_set(A, 0, 0, 0);
  ns_v3_set(B, 0, 0, ns_v3_dot(V, PM) / V[2]);
  if (!(B[2] > 0))
    return ns_error_set(err, NS_EINVAL, nm, NAN,
                        "channel '%s': the mirror lies behind the exit point (B at z = %.6g mm "
                        "in the exit-point frame)",
                        nm, 1e3 * B[2]);

  /* eq. 6: A mirrored about the normal line through B */
  double* A1 = out->A1;
  double k = 2.0 * ns_v3_dot(V, B) / VV;
  for (int i = 0; i < 3; i++) A1[i] = 2.0 * B[i] - k * V[i] - A[i];

  /* eq. 7: the reflected beam meets R's plane z = 0 at C */
  double BA1[3];
  ns_v3_sub(BA1, A1, B);
  double nBA1 = ns_v3_norm(BA1);
  if (!(BA1[2] < -FM_MIN_COS * nBA1))
    return ns_error_set(err, NS_EINVAL, nm, NAN,
                        "channel '%s': the reflected beam does not return to the interferometer "
                        "(incidence angle %.6g deg >= 45 deg)",
                        nm, acos(cos_B) * 57.29577951308232);
  double* C = out->C;
  double s = -B[2] / BA1[2];
  for (int i = 0; i < 3; i++) C[i] = B[i] + s * BA1[i];
  C[2] = 0.0;

  /* eq. 8: the cube corner returns C mirrored about R's axis (I's z axis) */
  double* D = out->D;
  ns_v3_set(D, -C[0] - 2.0 * fm->x_A, -C[1] - 2.0 * fm->y_A, C[2]);

  /* eq. 9: D travels parallel to C→B back to the mirror, hitting it at E */
  double CB[3], PD[3];
  ns_v3_sub(CB, B, C);
  ns_v3_sub(PD, PM, D);
  double* E = out->E;
  double s2 = ns_v3_dot(V, PD) / ns_v3_dot(V, CB);
  for (int i = 0; i < 3; i++) E[i] = D[i] + s2 * CB[i];

  /* eq. 10: and returns along R's axis direction to the plane z = 0 at F */
  double* F = out->F;
  ns_v3_set(F, E[0], E[1], 0.0);

  /* eq. 11 */
  double DE[3];
  ns_v3_sub(DE, E, D);
  double nDE = ns_v3_norm(DE);
  out->L_geom = ns_v3_norm(B) + nBA1 * s + nDE + fabs(E[2]);
  out->cos_B = cos_B;
  out->cos_E = fabs(ns_v3_dot(V, DE)) / (sqrt(VV) * nDE);

  /* hit points on the mirror, its extent, and its unflatness */
  hit_in_mirror(out->hit_B, &A_M, M_Mk, B);
  hit_in_mirror(out->hit_E, &A_M, M_Mk, E);
  int rc = check_extent(fm, "B", out->hit_B, err);
  if (rc) return rc;
  rc = check_extent(fm, "E", out->hit_E, err);
  if (rc) return rc;
  out->e_B = fm->e0 + ns_map_eval(&fm->unflat, out->hit_B[0], out->hit_B[1], NULL);
  out->e_E = fm->e0 + ns_map_eval(&fm->unflat, out->hit_E[0], out->hit_E[1], NULL);

  /* a surface displaced by e along +z_M (away from the beam) lengthens each
   * reflection by 2 e cos(incidence), to first order in e */
  out->L = out->L_geom + 2.0 * out->e_B * out->cos_B + 2.0 * out->e_E * out->cos_E;
  if (!isfinite(out->L)) return ns_error_set(err, NS_ENONFINITE, nm, NAN, "channel '%s': path length not finite", nm);
  return NS_OK;
}

int ns_fm_length(const ns_fm* fm, const ns_pose* I_M, double* L, ns_error* err)
{
  ns_fm_path path;
  int rc = ns_fm_trace(fm, I_M, NULL, &path, err);
  if (L) *L = rc ? NAN : path.L;
  return rc;
}

int ns_ifm_init(ns_ifm* ifm, const char* name, int body, const ns_pose* body_I, const ns_mirror* mirror, ns_error* err)
{
  if (!ifm || !body_I || !mirror)
    return ns_error_set(err, NS_EINVAL, name, NAN, "ns_ifm_init: ifm, body_I and mirror are required");
  memset(ifm, 0, sizeof *ifm);
  copy_name(ifm->name, name);
  ifm->body = body;
  ifm->body_I = *body_I;
  ifm->mirror = *mirror;
  return NS_OK;
}

int ns_ifm_add_channel(ns_ifm* ifm, const ns_ifm_channel* ch, int* k, ns_error* err)
{
  if (!ifm || !ch) return ns_error_set(err, NS_EINVAL, NULL, NAN, "ns_ifm_add_channel: ifm and ch are required");
  if (ifm->n_channel >= NS_IFM_MAX_CHANNELS)
    return ns_error_set(err, NS_EINVAL, ifm->name, NAN, "interferometer '%s': more than %d channels", ifm->name,
                        NS_IFM_MAX_CHANNELS);
  for (int j = 0; j < ifm->n_channel; j++)
    if (strcmp(ifm->ch[j].fm.name, ch->fm.name) == 0)
      return ns_error_set(err, NS_EINVAL, ifm->name, NAN, "interferometer '%s': channel name '%s' used twice",
                          ifm->name, ch->fm.name);
  int n = ifm->n_channel++;
  ifm->ch[n] = *ch;
  ifm->ch[n].L0 = 0.0;
  if (k) *k = n;
  return NS_OK;
}

void ns_ifm_channel_pose(const ns_ifm* ifm, int k, const ns_pose* W_I, const ns_pose* W_M, ns_pose* Ik_Mk)
{
  ns_pose W_Ik, W_Mk;
  ns_pose_mul(&W_Ik, W_I, &ifm->ch[k].I_Ik);
  ns_pose_mul(&W_Mk, W_M, &ifm->ch[k].M_Mk);
  ns_pose_invmul(Ik_Mk, &W_Ik, &W_Mk);
}

int ns_ifm_lengths(const ns_ifm* ifm, const ns_pose* W_I, const ns_pose* W_M, double* L, ns_error* err)
{
  if (!ifm || !W_I || !W_M || !L) return ns_error_set(err, NS_EINVAL, NULL, NAN, "ns_ifm_lengths: missing argument");
  for (int k = 0; k < ifm->n_channel; k++) {
    ns_pose Ik_Mk;
    ns_fm_path path;
    ns_ifm_channel_pose(ifm, k, W_I, W_M, &Ik_Mk);
    int rc = ns_fm_trace(&ifm->ch[k].fm, &Ik_Mk, &ifm->ch[k].M_Mk, &path, err);
    if (rc) return rc;
    L[k] = path.L;
  }
  return NS_OK;
}

int ns_ifm_set_nominal(ns_ifm* ifm, const ns_pose* W_I0, const ns_pose* W_M0, ns_error* err)
{
  double L[NS_IFM_MAX_CHANNELS];
  int rc = ns_ifm_lengths(ifm, W_I0, W_M0, L, err);
  if (rc) return rc;
  for (int k = 0; k < ifm->n_channel; k++) ifm->ch[k].L0 = L[k];
  return NS_OK;
}

int ns_ifm_read(const ns_ifm* ifm, const ns_pose* W_I, const ns_pose* W_M, double* ML, ns_error* err)
{
  int rc = ns_ifm_lengths(ifm, W_I, W_M, ML, err);
  if (rc) return rc;
  for (int k = 0; k < ifm->n_channel; k++) ML[k] = 0.25 * (ML[k] - ifm->ch[k].L0);
  return NS_OK;
}
