/* Displacement solvers: eq. 17 for the 2 + 1 layout and the least-squares layout solver. */
#include "ns_displacement.h"

#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* singular values below this fraction of the largest (after scaling each column
 * to unit norm) count as zero; a null-space component above NULL_TOL names a DOF */
#define RANK_TOL 1e-10
#define NULL_TOL 1e-6

const char* ns_dof_name(int i)
{
  static const char* names[6] = {"x", "y", "z", "θx", "θy", "θz"};
  return (i >= 0 && i < 6) ? names[i] : "?";
}

int ns_disp_2p1(const double* XY1Y2, double D_b, double* x_y_thz, ns_error* err)
{
  if (!XY1Y2 || !x_y_thz) return ns_error_set(err, NS_EINVAL, "2+1 solver", NAN, "ns_disp_2p1: missing argument");
  if (!(D_b > 0) || !isfinite(D_b))
    return ns_error_set(err, NS_EINVAL, "2+1 solver", NAN, "2+1 solver: beam spacing D_b must be positive (got %g m)",
                        D_b);
  x_y_thz[0] = XY1Y2[0];
  x_y_thz[1] = 0.5 * (XY1Y2[1] + XY1Y2[2]);
  x_y_thz[2] = (XY1Y2[1] - XY1Y2[2]) / D_b;
  return NS_OK;
}

/* appends "a, b, c" style items to buf */
static void append(char* buf, size_t cap, const char* item, int* first)
{
  size_t len = strlen(buf);
  if (len + 1 >= cap) return;
  snprintf(buf + len, cap - len, "%s%s", *first ? "" : ", ", item);
  *first = 0;
}

static void channel_label(char* out, size_t cap, const char* const* names, int k)
{
  if (names && names[k] && names[k][0]) snprintf(out, cap, "%s", names[k]);
  else snprintf(out, cap, "#%d", k);
}

int ns_disp_build(ns_disp* s, int n, const double (*d)[3], const double (*p)[3], unsigned mask,
                  const char* const* names, ns_error* err)
{
  const char* what = "displacement solver";
  if (!s || !d || !p) return ns_error_set(err, NS_EINVAL, what, NAN, "ns_disp_build: s, d and p are required");
  memset(s, 0, sizeof *s);
  if (n < 1 || n > NS_DISP_MAX_CHANNELS)
    return ns_error_set(err, NS_EINVAL, what, NAN, "displacement solver: %d channels (1..%d allowed)", n,
                        NS_DISP_MAX_CHANNELS);
  if (mask == 0 || (mask & ~NS_DOF_ALL))
    return ns_error_set(err, NS_EINVAL, what, NAN, "displacement solver: DOF mask 0x%x is empty or has unknown bits",
                        mask);

  /* sensitivity rows [d_kᵀ, (p_k × d_k)ᵀ] */
  for (int k = 0; k < n; k++) {
    double nd = ns_v3_norm(d[k]);
    if (!(fabs(nd - 1.0) < 1e-9) || !isfinite(ns_v3_norm(p[k]))) {
      char lab[40];
      channel_label(lab, sizeof lab, names, k);
      return ns_error_set(err, NS_EINVAL, what, NAN,
                          "displacement solver: channel %s needs a unit beam direction and a "
                          "finite hit point (|d| = %g)",
                          lab, nd);
    }
    double* row = s->A + 6 * k;
    ns_v3_copy(row, d[k]);
    ns_v3_cross(row + 3, p[k], d[k]);
  }
  s->n_channel = n;
  s->mask = mask;
  int m = 0;
  for (int j = 0; j < 6; j++)
    if (mask & (1u << j)) s->dof[m++] = j;
  s->n_dof = m;

  /* the measured columns, each scaled to unit norm (translations and angles mix
   * m and rad per m) */
  double a[NS_DISP_MAX_CHANNELS * 6], scale[6];
  for (int j = 0; j < m; j++) {
    double c2 = 0;
    for (int k = 0; k < n; k++) c2 += s->A[6 * k + s->dof[j]] * s->A[6 * k + s->dof[j]];
    scale[j] = c2 > 0 ? sqrt(c2) : 1.0;
    for (int k = 0; k < n; k++) a[m * k + j] = s->A[6 * k + s->dof[j]] / scale[j];
  }

  /* a = U Σ Vᵀ; the full Vᵀ gives the null space when n < m */
  int r = n < m ? n : m;
  double sv[6], u[NS_DISP_MAX_CHANNELS * 6], vt[36], superb[6];
  lapack_int info = LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'S', 'A', n, m, a, m, sv, u, r, vt, m, superb);
  if (info != 0)
    return ns_error_set(err, NS_ESOLVER, what, NAN, "displacement solver: LAPACK dgesvd failed (info %d)", (int)info);
  int rank = 0;
  for (int i = 0; i < r; i++)
    if (sv[i] > RANK_TOL * sv[0]) rank++;

  if (rank < m) {
    /* name the DOFs with a component in the null space, and the channels */
    char dofs[96] = "", req[96] = "", chans[256] = "";
    int f1 = 1, f2 = 1, f3 = 1;
    for (int j = 0; j < m; j++) {
      double w = 0;
      for (int i = rank; i < m; i++) w += vt[m * i + j] * vt[m * i + j];
      if (w > NULL_TOL) append(dofs, sizeof dofs, ns_dof_name(s->dof[j]), &f1);
      append(req, sizeof req, ns_dof_name(s->dof[j]), &f2);
    }
    for (int k = 0; k < n; k++) {
      char lab[40];
      channel_label(lab, sizeof lab, names, k);
      append(chans, sizeof chans, lab, &f3);
    }
    return ns_error_set(err, NS_EINVAL, what, NAN,
                        "displacement solver: the layout of %d channel(s) (%s) has rank %d for "
                        "the %d requested DOFs (%s); cannot resolve: %s",
                        n, chans, rank, m, req, dofs);
  }
  s->cond = sv[0] / sv[m - 1];

  /* S = diag(1/scale) V Σ⁻¹ Uᵀ */
  for (int j = 0; j < m; j++)
    for (int k = 0; k < n; k++) {
      double acc = 0;
      for (int i = 0; i < m; i++) acc += vt[m * i + j] * u[r * k + i] / sv[i];
      s->S[n * j + k] = acc / scale[j];
    }
  return NS_OK;
}

double ns_disp_S(const ns_disp* s, int row, int col) { return s->S[s->n_channel * row + col]; }

void ns_disp_apply(const ns_disp* s, const double* readings, double* measured)
{
  for (int j = 0; j < s->n_dof; j++) {
    double acc = 0;
    for (int k = 0; k < s->n_channel; k++) acc += s->S[s->n_channel * j + k] * readings[k];
    measured[j] = acc;
  }
}

int ns_disp_layout(const ns_ifm* ifm, const ns_pose* W_I, const ns_pose* W_M, const ns_pose* W_G, const double* o_G,
                   double (*d)[3], double (*p)[3], ns_error* err)
{
  if (!ifm || !W_I || !W_M || !W_G || !o_G || !d || !p)
    return ns_error_set(err, NS_EINVAL, NULL, NAN, "ns_disp_layout: missing argument");
  for (int k = 0; k < ifm->n_channel; k++) {
    const ns_ifm_channel* ch = &ifm->ch[k];
    ns_pose W_Ik, W_Mk;
    ns_pose_mul(&W_Ik, W_I, &ch->I_Ik);
    ns_pose_mul(&W_Mk, W_M, &ch->M_Mk);

    /* R's axis: through I_k's origin along its z; the mirror plane: through M_k's
     * origin, normal to its z */
    double dir[3] = {W_Ik.R[2], W_Ik.R[5], W_Ik.R[8]};
    double nrm[3] = {W_Mk.R[2], W_Mk.R[5], W_Mk.R[8]};
    double dn = ns_v3_dot(dir, nrm), rel[3], hit[3];
    if (fabs(dn) < 1e-9)
      return ns_error_set(err, NS_EINVAL, ch->fm.name, NAN,
                          "channel '%s' of interferometer '%s': beam parallel to its mirror plane", ch->fm.name,
                          ifm->name);
    ns_v3_sub(rel, W_Mk.p, W_Ik.p);
    ns_v3_copy(hit, W_Ik.p);
    ns_v3_axpy(hit, ns_v3_dot(rel, nrm) / dn, dir);

    /* into the metrology frame, relative to the operating point */
    double hit_G[3], tmp[3];
    ns_v3_sub(tmp, hit, W_G->p);
    ns_m3_mul_tv(hit_G, W_G->R, tmp);
    ns_v3_sub(p[k], hit_G, o_G);
    ns_m3_mul_tv(d[k], W_G->R, dir);
  }
  return NS_OK;
}
