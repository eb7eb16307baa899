/* Plane-mirror interferometers: the single-axis beam-path model f_m (docs/MODEL.md §3.1,
 * eqs. 3–12) and multi-axis interferometers built from its channels (§3.2, eq. 16). */
#ifndef NS_INTERFEROMETER_H
#define NS_INTERFEROMETER_H

#include "ns_error.h"
#include "ns_map.h"
#include "ns_math.h"

#define NS_IFM_NAME_MAX 32    /* bytes of a channel or interferometer name, with the NUL */
#define NS_IFM_MAX_CHANNELS 8 /* channels of one multi-axis interferometer */

/* One single-axis plane-mirror interferometer with its mirror patch: plain data.
 * Frame I sits on the output aperture, z along the exit beam toward the mirror;
 * R (the image of the cube corner) lies on I's z axis at z = -L_n. The mirror
 * frame M has its origin on the reflecting surface and z normal to it, pointing
 * away from the interferometer when aligned (M ideally parallel to I). */
typedef struct ns_fm {
  char name[NS_IFM_NAME_MAX]; /* channel name used in messages ("X", "Y1") */
  double L_n;                 /* aperture-to-R distance (m) */
  double x_A, y_A;            /* exit point A's offset from R's axis, in I (m) */
  double half_x, half_y;      /* mirror half-extent along M's x, y (m); 0 = unbounded */
  double e0;                  /* uniform surface offset along +z_M (m), added to unflat */
  ns_map unflat;              /* surface displacement e along +z_M (m) at M's (x, y) (m) */
} ns_fm;

/* A traced beam path. Points are in the exit-point frame A (= I translated to A,
 * eq. 3), in m; hit_B and hit_E are the hit points' (x, y) in the mirror frame M. */
typedef struct ns_fm_path {
  double A[3], B[3], A1[3], C[3], D[3], E[3], F[3];
  double hit_B[2], hit_E[2]; /* (m) */
  double cos_B, cos_E;       /* cosine of the incidence angle at B and at E */
  double e_B, e_E;           /* e0 + unflatness at B and at E (m), along +z_M */
  double L_geom;             /* |AB| + |BC| + |DE| + |EF| on the ideal plane (m) */
  double L;                  /* L_geom + 2 e_B cos_B + 2 e_E cos_E (m), eq. 11 */
} ns_fm_path;

/* Fills fm with name, L_n, x_A, y_A (m), an unbounded mirror and no unflatness.
 * Returns NS_OK, or NS_EINVAL for a NULL fm or a non-finite constant. */
int ns_fm_init(ns_fm* fm, const char* name, double L_n, double x_A, double y_A, ns_error* err);

/* Traces the beam path of eqs. 3–11 for the mirror pose I_M (frame M in frame I).
 * M_Mk is the pose of the frame passed as I_M within the mirror frame on which
 * half_x, half_y and unflat are given (NULL = the same frame); the multi-axis
 * code passes a channel's sub-frame here so that all channels of one mirror
 * share one extent and one map. Writes every point into *out (required).
 * Returns NS_OK, or NS_EINVAL with err filled (what = the channel name) when the
 * mirror's normal is (near-)perpendicular to the beam, the mirror faces away or
 * lies behind the exit point, the reflected beam does not come back to R's
 * plane, or a hit point B or E lies outside the mirror's extent ("beam misses
 * mirror"). Allocates nothing. */
int ns_fm_trace(const ns_fm* fm, const ns_pose* I_M, const ns_pose* M_Mk, ns_fm_path* out, ns_error* err);

/* The path length L (m) of eq. 11 for the mirror pose I_M, i.e. ns_fm_trace's L.
 * The reading of eq. 12 is then ML = (L - L_0) / 4. */
int ns_fm_length(const ns_fm* fm, const ns_pose* I_M, double* L, ns_error* err);

/* One channel of a multi-axis interferometer. */
typedef struct ns_ifm_channel {
  ns_fm fm;     /* optics, name, mirror extent and unflatness (in the mirror frame M) */
  ns_pose I_Ik; /* the channel's frame I_k in the interferometer frame I */
  ns_pose M_Mk; /* the matching frame M_k in the mirror frame M */
  double L0;    /* path length at the nominal pose (m); see ns_ifm_set_nominal */
} ns_ifm_channel;

/* A mirror: the frame M fixed on a body (the index is stored data only). */
typedef struct ns_mirror {
  int body;       /* index of the body carrying the mirror */
  ns_pose body_M; /* pose of M in that body's frame */
} ns_mirror;

/* A multi-axis interferometer: its mount and its channels, reading one mirror. */
typedef struct ns_ifm {
  char name[NS_IFM_NAME_MAX];
  int body;         /* index of the mounting body (stored data only) */
  ns_pose body_I;   /* pose of I in the mounting body's frame */
  ns_mirror mirror; /* the mirror its channels read */
  int n_channel;
  ns_ifm_channel ch[NS_IFM_MAX_CHANNELS];
} ns_ifm;

/* Starts an interferometer with no channels. Returns NS_OK or NS_EINVAL. */
int ns_ifm_init(ns_ifm* ifm, const char* name, int body, const ns_pose* body_I, const ns_mirror* mirror, ns_error* err);

/* Appends channel *ch (copied; its L0 is reset to 0) and writes its index into *k
 * (may be NULL). Returns NS_OK, or NS_EINVAL when the interferometer is full or
 * the name repeats one already present. */
int ns_ifm_add_channel(ns_ifm* ifm, const ns_ifm_channel* ch, int* k, ns_error* err);

/* The pose of channel k's mirror frame in its interferometer frame,
 * Ik_Mk = (W_I · I_Ik)⁻¹ (W_M · M_Mk), from the world poses W_I and W_M. */
void ns_ifm_channel_pose(const ns_ifm* ifm, int k, const ns_pose* W_I, const ns_pose* W_M, ns_pose* Ik_Mk);

/* Path lengths L[k] (m) of every channel for world poses W_I of the interferometer
 * frame and W_M of the mirror frame. Returns the first failing channel's error. */
int ns_ifm_lengths(const ns_ifm* ifm, const ns_pose* W_I, const ns_pose* W_M, double* L, ns_error* err);

/* Sets each channel's L0 from the nominal world poses W_I0, W_M0 (docs/MODEL.md §3.1:
 * L_0 belongs to the nominal pose, so static sag shows in the readings). */
int ns_ifm_set_nominal(ns_ifm* ifm, const ns_pose* W_I0, const ns_pose* W_M0, ns_error* err);

/* Readings ML[k] = (L_k - L0_k) / 4 (m) of eq. 16 for world poses W_I, W_M; a
 * reading grows as the mirror moves away along the beam. Allocates nothing. */
int ns_ifm_read(const ns_ifm* ifm, const ns_pose* W_I, const ns_pose* W_M, double* ML, ns_error* err);

#endif
