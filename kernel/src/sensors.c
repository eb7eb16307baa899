/* Sensors in the compiled model: interferometers on bodies, their nominal L_0 and
 * layout, the displacement solver, and the readings and measurement-result errors
 * of one state (docs/MODEL.md §3, §5.2, §6, §8). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ns_compile.h"
#include "ns_sim.h"

/* "X, Y1" style list of an interferometer's channel names */
static void channel_list(const ns_ifm* ifm, char* buf, size_t cap)
{
  buf[0] = 0;
  for (int k = 0; k < ifm->n_channel; k++) {
    size_t len = strlen(buf);
    snprintf(buf + len, cap - len, "%s'%s'", k ? ", " : "", ifm->ch[k].fm.name);
  }
}

int ns_model_find_channel(const ns_model* m, const char* name)
{
  for (int i = 0, g = 0; i < m->nifm; i++)
    for (int k = 0; k < m->ifm[i].n_channel; k++, g++)
      if (strcmp(m->ifm[i].ch[k].fm.name, name) == 0) return g;
  return -1;
}

const ns_ifm_channel* ns_model_channel(const ns_model* m, int g)
{
  for (int i = 0; i < m->nifm; i++) {
    if (g < m->ifm[i].n_channel) return &m->ifm[i].ch[g];
    g -= m->ifm[i].n_channel;
  }
  return NULL;
}

int ns_model_add_interferometer(ns_model* m, const ns_ifm* ifm, ns_error* err)
{
  if (!m || !ifm) return ns_error_set(err, NS_EINVAL, NULL, NAN, "ns_model_add_interferometer: missing argument");
  const char* nm = ifm->name;
  char chans[NS_IFM_MAX_CHANNELS * (NS_IFM_NAME_MAX + 4)];
  channel_list(ifm, chans, sizeof chans);
  if (m->compiled)
    return ns_error_set(err, NS_ESTATE, nm, NAN, "interferometer '%s': the model is already compiled", nm);
  if (ifm->n_channel < 1) return ns_error_set(err, NS_EINVAL, nm, NAN, "interferometer '%s' has no channels", nm);
  int bad = ifm->body != NS_GROUND && (ifm->body < 0 || ifm->body >= m->nbody);
  int badm = ifm->mirror.body != NS_GROUND && (ifm->mirror.body < 0 || ifm->mirror.body >= m->nbody);
  if (bad || badm)
    return ns_error_set(err, NS_EINVAL, nm, NAN, "interferometer '%s' (channels %s): %s body index %d does not exist",
                        nm, chans, bad ? "mounting" : "mirror", bad ? ifm->body : ifm->mirror.body);
  for (int k = 0; k < ifm->n_channel; k++) {
    const char* cn = ifm->ch[k].fm.name;
    if (!cn[0]) return ns_error_set(err, NS_EINVAL, nm, NAN, "interferometer '%s': channel %d has no name", nm, k + 1);
    if (ns_model_find_channel(m, cn) >= 0)
      return ns_error_set(err, NS_EINVAL, cn, NAN, "interferometer '%s': channel name '%s' is used twice in the model",
                          nm, cn);
  }
  if (m->nifm >= m->cap_ifm) {
    int nc = m->cap_ifm ? 2 * m->cap_ifm : 4;
    ns_ifm* p = realloc(m->ifm, (size_t)nc * sizeof *p);
    if (!p) return ns_error_set(err, NS_ENOMEM, nm, NAN, "out of memory adding interferometer '%s'", nm);
    m->ifm = p;
    m->cap_ifm = nc;
  }
  m->ifm[m->nifm] = *ifm;
  m->nchannel += ifm->n_channel;
  return m->nifm++;
}

int ns_model_set_solver(ns_model* m, int n, const int* channel, unsigned mask, ns_error* err)
{
  const char* what = "displacement solver";
  if (m->compiled) return ns_error_set(err, NS_ESTATE, what, NAN, "displacement solver: the model is already compiled");
  if (n < 1 || n > NS_DISP_MAX_CHANNELS || !channel)
    return ns_error_set(err, NS_EINVAL, what, NAN, "displacement solver: %d channels (1..%d allowed)", n,
                        NS_DISP_MAX_CHANNELS);
  if (mask == 0 || (mask & ~(unsigned)NS_DOF_ALL))
    return ns_error_set(err, NS_EINVAL, what, NAN, "displacement solver: DOF mask 0x%x is empty or has unknown bits",
                        mask);
  for (int j = 0; j < n; j++) {
    if (channel[j] < 0 || channel[j] >= m->nchannel)
      return ns_error_set(err, NS_EINVAL, what, NAN, "displacement solver: channel index %d does not exist",
                          channel[j]);
    for (int i = 0; i < j; i++)
      if (channel[i] == channel[j])
        return ns_error_set(err, NS_EINVAL, what, NAN, "displacement solver: channel '%s' is listed twice",
                            ns_model_channel(m, channel[j])->fm.name);
  }
  m->solver.n = n;
  memcpy(m->solver.channel, channel, (size_t)n * sizeof(int));
  m->solver.mask = mask;
  return NS_OK;
}

/* world pose of the body frame in the nominal pose: every deviation zero, the
 * trajectory at its start s0 */
static void nominal_body(const ns_model* m, int body, const double* s0, ns_pose* out)
{
  ns_pose_identity(out);
  if (body == NS_GROUND) return;
  const ns_body* b = &m->body[body];
  ns_v3_copy(out->p, b->r0);
  if (b->rides & NS_RIDES_X) out->p[0] += s0[0];
  if (b->rides & NS_RIDES_Y) out->p[1] += s0[1];
}

static int compile_sensors(ns_model* m, ns_error* err)
{
  double s0[2], v0[2], a0[2];
  ns_trajectory_eval(&m->traj, 0.0, s0, v0, a0);
  free(m->channel);
  m->channel = calloc((size_t)(m->nchannel ? m->nchannel : 1), sizeof *m->channel);
  if (!m->channel) return ns_error_set(err, NS_ENOMEM, "sensors", NAN, "out of memory compiling the sensors");

  /* the metrology frame and the operating point, nominal */
  ns_pose G0, op0;
  nominal_body(m, m->metrology_body, s0, &G0);
  int have_op = m->op_marker >= 0;
  ns_pose_identity(&m->op_nominal_G);
  if (have_op) {
    const ns_marker* op = &m->marker[m->op_marker];
    ns_pose B;
    nominal_body(m, op->body, s0, &B);
    ns_pose_mul(&op0, &B, &op->T);
    ns_pose_invmul(&m->op_nominal_G, &G0, &op0);
  }

  /* L_0 and the layout of every channel */
  for (int i = 0, g = 0; i < m->nifm; i++) {
    ns_ifm* ifm = &m->ifm[i];
    ns_pose B, W_I, W_M;
    nominal_body(m, ifm->body, s0, &B);
    ns_pose_mul(&W_I, &B, &ifm->body_I);
    nominal_body(m, ifm->mirror.body, s0, &B);
    ns_pose_mul(&W_M, &B, &ifm->mirror.body_M);
    ns_error e;
    if (ns_ifm_set_nominal(ifm, &W_I, &W_M, &e))
      return ns_error_set(err, e.code, e.what, NAN, "interferometer '%s' at the nominal pose: %s", ifm->name, e.msg);
    double d[NS_IFM_MAX_CHANNELS][3], p[NS_IFM_MAX_CHANNELS][3];
    double o_G[3] = {0, 0, 0};
    if (have_op) ns_v3_copy(o_G, m->op_nominal_G.p);
    if (ns_disp_layout(ifm, &W_I, &W_M, &G0, o_G, d, p, &e)) return ns_error_set(err, e.code, e.what, NAN, "%s", e.msg);
    for (int k = 0; k < ifm->n_channel; k++, g++) {
      ns_channel_ref* c = &m->channel[g];
      c->ifm = i;
      c->k = k;
      ns_v3_copy(c->d, d[k]);
      if (have_op) ns_v3_copy(c->p, p[k]);
      else ns_v3_set(c->p, NAN, NAN, NAN);
    }
  }

  /* the solver's S from the nominal layout */
  ns_solver* sv = &m->solver;
  if (sv->n > 0) {
    if (!have_op)
      return ns_error_set(err, NS_EINVAL, "displacement solver", NAN,
                          "displacement solver: the model has no operating point to measure");
    double d[NS_DISP_MAX_CHANNELS][3], p[NS_DISP_MAX_CHANNELS][3];
    const char* names[NS_DISP_MAX_CHANNELS];
    for (int j = 0; j < sv->n; j++) {
      const ns_channel_ref* c = &m->channel[sv->channel[j]];
      ns_v3_copy(d[j], c->d);
      ns_v3_copy(p[j], c->p);
      names[j] = m->ifm[c->ifm].ch[c->k].fm.name;
    }
    int rc = ns_disp_build(&sv->disp, sv->n, (const double(*)[3])d, (const double(*)[3])p, sv->mask, names, err);
    if (rc) return rc;
  }
  return NS_OK;
}

int ns_model_compile_sensors(ns_model* m, ns_error* err)
{
  int rc = compile_sensors(m, err);
  if (rc && err) { /* the step names itself: the glue needs no guess from the text */
    char msg[sizeof err->msg];
    snprintf(msg, sizeof msg, "sensors: %.*s", (int)(sizeof msg - sizeof "sensors: "), err->msg);
    memcpy(err->msg, msg, sizeof msg);
  }
  return rc;
}

void ns_true_displacement(const ns_model* m, const ns_data* d, double out[6])
{
  if (m->op_marker < 0) {
    for (int i = 0; i < 6; i++) out[i] = NAN;
    return;
  }
  const ns_marker* op = &m->marker[m->op_marker];
  ns_pose opW, rel;
  ns_pose_mul(&opW, &ns_body_state_of(d, op->body)->T, &op->T);
  ns_pose_invmul(&rel, &ns_body_state_of(d, m->metrology_body)->T, &opW);
  ns_v3_sub(out, rel.p, m->op_nominal_G.p);
  double dR[9];
  ns_m3_mult(dR, rel.R, m->op_nominal_G.R);
  ns_rotvec_from_R(out + 3, dR);
}

int ns_sensors_read(const ns_model* m, ns_data* d, double* ML, double* meas, double* em)
{
  /* readings: the mount and mirror poses from the bodies (eq. 15) */
  for (int i = 0, g = 0; i < m->nifm; i++) {
    const ns_ifm* ifm = &m->ifm[i];
    ns_pose W_I, W_M;
    ns_pose_mul(&W_I, &ns_body_state_of(d, ifm->body)->T, &ifm->body_I);
    ns_pose_mul(&W_M, &ns_body_state_of(d, ifm->mirror.body)->T, &ifm->mirror.body_M);
    ns_error e;
    if (ns_ifm_read(ifm, &W_I, &W_M, ML + g, &e))
      return ns_error_set(&d->err, e.code, e.what, d->t, "interferometer '%s' at t = %.6f s: %s", ifm->name, d->t,
                          e.msg);
    g += ifm->n_channel;
  }

  /* measured DOFs and their errors */
  const ns_solver* sv = &m->solver;
  if (sv->n == 0) return NS_OK;
  double r[NS_DISP_MAX_CHANNELS], mv[6], tr[6];
  for (int j = 0; j < sv->n; j++) r[j] = ML[sv->channel[j]];
  ns_disp_apply(&sv->disp, r, mv);
  if (meas) memcpy(meas, mv, (size_t)sv->disp.n_dof * sizeof(double));
  if (em) {
    ns_true_displacement(m, d, tr);
    for (int j = 0; j < sv->disp.n_dof; j++) em[j] = mv[j] - tr[sv->disp.dof[j]];
  }
  return NS_OK;
}
