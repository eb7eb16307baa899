/* Displacement solvers: interferometer readings to the measured displacement of the
 * operating point (docs/MODEL.md §3.3, eq. 17, and the general least-squares layout solver). */
#ifndef NS_DISPLACEMENT_H
#define NS_DISPLACEMENT_H

#include "ns_error.h"
#include "ns_interferometer.h"
#include "ns_math.h"

/* The six DOFs of a small displacement (δx, δy, δz, δθx, δθy, δθz), in this order,
 * as indices 0..5 and as mask bits. Angles are a small rotation vector (rad) about
 * the operating point, expressed in the metrology frame. */
enum {
  NS_DOF_X = 1u << 0,
  NS_DOF_Y = 1u << 1,
  NS_DOF_Z = 1u << 2,
  NS_DOF_RX = 1u << 3,
  NS_DOF_RY = 1u << 4,
  NS_DOF_RZ = 1u << 5,
  NS_DOF_ALL = 63u
};

#define NS_DISP_MAX_CHANNELS 16

/* A linear solver measured = S · readings, built once from the nominal layout. */
typedef struct ns_disp {
  int n_channel;                      /* columns of S */
  int n_dof;                          /* rows of S: the measured DOFs */
  unsigned mask;                      /* NS_DOF_* bits of the measured DOFs */
  int dof[6];                         /* DOF index (0..5) of each row of S */
  double A[NS_DISP_MAX_CHANNELS * 6]; /* sensitivity rows [d_kᵀ, (p_k × d_k)ᵀ], n_channel × 6 */
  double S[6 * NS_DISP_MAX_CHANNELS]; /* row-major n_dof × n_channel; m or rad per m */
  double cond;                        /* condition number of the column-scaled layout */
} ns_disp;

/* A DOF's short name: "x", "y", "z", "θx", "θy", "θz" (i = 0..5), or "?". */
const char* ns_dof_name(int i);

/* Eq. 17 for the 2 + 1 layout: readings (X, Y1, Y2) in m, beam spacing D_b in m
 * (Y1 on the +x side, beams along +x and +y); writes (x, y, θz) in m, m, rad.
 * Returns NS_OK, or NS_EINVAL when D_b is not positive and finite. */
int ns_disp_2p1(const double* XY1Y2, double D_b, double* x_y_thz, ns_error* err);

/* Builds S from n channels with nominal unit beam directions d[k] (pointing from
 * the interferometer toward the mirror) and nominal hit points p[k] (m, relative
 * to the operating point), both in the metrology frame: channel k's first-order
 * sensitivity row is [d_kᵀ, (p_k × d_k)ᵀ] on (δx, δy, δz, δθx, δθy, δθz), and S is
 * the least-squares inverse on the DOFs in mask (SVD, LAPACK dgesvd). names
 * (may be NULL) label the channels in messages. Returns NS_OK, or NS_EINVAL when
 * an argument is out of range or the layout cannot resolve the requested DOFs
 * (the message gives the rank and names the unresolvable DOFs). Allocates only
 * inside LAPACK; call it once per layout. */
int ns_disp_build(ns_disp* s, int n, const double (*d)[3], const double (*p)[3], unsigned mask,
                  const char* const* names, ns_error* err);

/* Element (row, col) of S: DOF row (s->dof[row]) per channel col. */
double ns_disp_S(const ns_disp* s, int row, int col);

/* measured[i] = Σ_k S[i][k] readings[k] for the n_dof measured DOFs (m, rad).
 * Allocates nothing. */
void ns_disp_apply(const ns_disp* s, const double* readings, double* measured);

/* The nominal layout of interferometer ifm's channels, for ns_disp_build: W_I and
 * W_M are the nominal world poses of the interferometer and mirror frames, W_G the
 * metrology frame's nominal world pose and o_G the operating point in G (m).
 * Writes d[k] (unit: channel frame I_k's z axis) and p[k] (where R's axis of
 * channel k meets the plane of its mirror frame M_k, minus o_G), in G, for
 * k < ifm->n_channel. Returns NS_OK, or NS_EINVAL when a beam runs parallel to its
 * mirror plane. */
int ns_disp_layout(const ns_ifm* ifm, const ns_pose* W_I, const ns_pose* W_M, const ns_pose* W_G, const double* o_G,
                   double (*d)[3], double (*p)[3], ns_error* err);

#endif
