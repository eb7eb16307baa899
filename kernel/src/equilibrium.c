/* Static equilibrium (docs/MODEL.md §5.3) with KINSOL: Newton with line search on
 * the position deviations of every free body, actuated axes held. */
#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "ns_sim.h"

typedef struct eq_ctx {
  const ns_model* m;
  ns_data* d;
  int n;      /* unknowns */
  int* map;   /* unknown j → state index */
  double* x;  /* full state */
  double* xd; /* scratch derivative */
} eq_ctx;

void ns_equilibrium_held(const ns_model* m, unsigned char* held)
{
  memset(held, 0, 6 * (size_t)m->nbody);
  for (int k = 0; k < m->nelement; k++) {
    const ns_element* e = &m->element[k];
    ns_motor mo;
    if (e->a != NS_GROUND && ns_element_motor(e, &mo) && mo.axis >= 0) held[6 * e->a + mo.axis] = 1;
  }
}

/* KINSOL's messages go into the run's error record, never to stderr */
static void kin_err(int code, const char* module, const char* function, char* msg, void* user)
{
  ns_data* d = user;
  (void)code;
  snprintf(d->sun_msg, sizeof d->sun_msg, "%s/%s: %s", module, function, msg);
}

static void kin_info(const char* module, const char* function, char* msg, void* user)
{
  (void)module, (void)function, (void)msg, (void)user;
}

/* residual: ΣF (W) and ΣM (W) of every free position DOF */
static int eq_residual(N_Vector z, N_Vector fz, void* user)
{
  eq_ctx* c = user;
  const double* zv = N_VGetArrayPointer(z);
  double* fv = N_VGetArrayPointer(fz);
  for (int j = 0; j < c->n; j++) c->x[c->map[j]] = zv[j] * 1e-6;
  ns_data_set_state(c->m, c->d, 0.0, c->x);
  int rc = ns_data_forces(c->m, c->d);
  if (rc == NS_ENONFINITE) return 1;
  if (rc) return -1;
  for (int j = 0; j < c->n; j++) {
    int s = c->map[j], i = s / NS_BODY_STATES, k = s % NS_BODY_STATES;
    fv[j] = k < 3 ? c->d->force[3 * i + k] : c->d->moment[3 * i + k - 3];
    if (!isfinite(fv[j])) return 1;
  }
  return 0;
}

/* The physical state at KINSOL's last iterate z, for the message of a failed
 * equilibrium: the most unbalanced body (force and moment over its free DOFs),
 * the range of the elements' gaps and the elements whose touch-down guard is
 * reached. Appends to buf (size n). */
static void eq_diagnose(eq_ctx* c, N_Vector z, N_Vector fz, char* buf, size_t n)
{
  const ns_model* m = c->m;
  ns_data* d = c->d;
  size_t len = strlen(buf);
  if (eq_residual(z, fz, c) != 0) {
    snprintf(buf + len, n - len, " At the last iterate the forces are not finite.");
    return;
  }
  const double* fv = N_VGetArrayPointer(fz);
  static const char* axis = "xyz";
  /* a DOF no element restrains (a zero column of the Jacobian: a 1 µm or
   * 1 µrad step changes no residual by 1 nN) makes Newton's matrix singular */
  double* zv = N_VGetArrayPointer(z);
  double* f0 = malloc((size_t)c->n * sizeof(double));
  int nfree = 0, last = -1;
  if (f0) {
    memcpy(f0, fv, (size_t)c->n * sizeof(double));
    for (int j = 0; j < c->n && len < n; j++) {
      double keep = zv[j], change = 0;
      zv[j] = keep + 1.0;
      if (eq_residual(z, fz, c) == 0)
        for (int i = 0; i < c->n; i++) change = fmax(change, fabs(fv[i] - f0[i]));
      else change = INFINITY;
      zv[j] = keep;
      if (change > 1e-9) continue;
      int st = c->map[j], i = st / NS_BODY_STATES, k = st % NS_BODY_STATES;
      if (i != last)
        len += (size_t)snprintf(buf + len, n - len, "%s body '%s'",
                                nfree ? ";" : " Not restrained by any element:", m->body[i].name);
      len += (size_t)snprintf(buf + len, n - len, " %s %c", k < 3 ? "along" : "about", axis[k % 3]);
      last = i, nfree++;
    }
    eq_residual(z, fz, c);
    free(f0);
  }
  if (nfree) {
    if (len < n) snprintf(buf + len, n - len, ". Add a bearing, a flexure or a motor for each of these directions.");
    return;
  }
  int wb = -1, wf = 0, wm = 0;
  double worst = -1, bf[2] = {0, 0}; /* the worst body's largest |force| (N), |moment| (N·m) */
  for (int i = 0; i < m->nbody; i++) {
    double f = 0, mo = 0;
    int kf = 0, km = 0;
    for (int j = 0; j < c->n; j++) {
      int s = c->map[j];
      if (s / NS_BODY_STATES != i) continue;
      int k = s % NS_BODY_STATES;
      if (k < 3 && fabs(fv[j]) > f) f = fabs(fv[j]), kf = k;
      if (k >= 3 && fabs(fv[j]) > mo) mo = fabs(fv[j]), km = k - 3;
    }
    if (f + mo > worst) worst = f + mo, wb = i, wf = kf, wm = km, bf[0] = f, bf[1] = mo;
  }
  if (wb >= 0)
    len += (size_t)snprintf(buf + len, n - len,
                            " At the last iterate body '%s' is unbalanced by %.3g N along %c and %.3g N·m about %c",
                            m->body[wb].name, bf[0], axis[wf], bf[1], axis[wm]);
  double hlo = INFINITY, hhi = -INFINITY;
  int nlow = 0;
  const char *lo_name = NULL, *hi_name = NULL;
  char low[160] = ""; /* the first names at their guard */
  ns_guard gfirst = {0};
  for (int k = 0; k < m->nelement && len < n; k++) {
    const ns_element* e = &m->element[k];
    if (e->ops->report) {
      ns_element_report r;
      e->ops->report(m, d, e, &r);
      if (isfinite(r.gap_m) && r.gap_m < hlo) hlo = r.gap_m, lo_name = e->name;
      if (isfinite(r.gap_m) && r.gap_m > hhi) hhi = r.gap_m, hi_name = e->name;
    }
    if (!e->ops->nroot || !e->ops->touchdown_guard) continue;
    double g[NS_ELEMENT_ROOTS_MAX];
    e->ops->roots(m, d, e, g);
    for (int j = 0; j < e->ops->nroot; j++)
      if (g[j] <= 0) {
        if (!nlow) e->ops->touchdown_guard(m, d, e, j, &gfirst);
        size_t l = strlen(low);
        if (nlow < 4) snprintf(low + l, sizeof low - l, "%s'%s'", nlow ? ", " : "", e->name);
        else if (nlow == 4) snprintf(low + l, sizeof low - l, ", …");
        nlow++;
        break;
      }
  }
  if (len < n && lo_name && lo_name == hi_name)
    len += (size_t)snprintf(buf + len, n - len, "; gap %.3g µm ('%s')", hlo * 1e6, lo_name);
  else if (len < n && lo_name)
    len += (size_t)snprintf(buf + len, n - len, "; gaps from %.3g µm ('%s') to %.3g µm ('%s')", hlo * 1e6, lo_name,
                            hhi * 1e6, hi_name);
  if (len < n && nlow)
    len += (size_t)snprintf(buf + len, n - len, "; %s (%s ≤ %s %.3g %s): %s", gfirst.event, gfirst.quantity,
                            gfirst.limit_name, gfirst.limit * gfirst.scale, gfirst.unit, low);
  if (len < n)
    snprintf(buf + len, n - len, ". %s",
             nlow ? "The bearings cannot carry the load where they are: check the pad "
                    "groups' positions against the bodies' centres of mass, the loads and "
                    "the preloads."
                  : "Check the loads, the preloads and the pad groups' positions.");
}

int ns_equilibrium(const ns_model* m, ns_data* d, double* x, ns_eq_report* rep)
{
  memset(rep, 0, sizeof *rep);
  ns_error_clear(&d->err);
  unsigned char* held = malloc(6 * (size_t)m->nbody);
  int* map = malloc(6 * (size_t)m->nbody * sizeof(int));
  double* xd = malloc((size_t)m->nstate * sizeof(double));
  if (!held || !map || !xd) {
    free(held), free(map), free(xd);
    return ns_error_set(&d->err, NS_ENOMEM, "equilibrium", 0.0, "out of memory in the static equilibrium");
  }
  ns_equilibrium_held(m, held);
  int n = 0;
  for (int i = 0; i < m->nbody; i++)
    for (int k = 0; k < 6; k++)
      if (!held[6 * i + k]) map[n++] = NS_BODY_STATES * i + k;
  memset(x, 0, (size_t)m->nstate * sizeof(double));
  memset(d->servo_u, 0, sizeof d->servo_u); /* axes held by the motors, no feedback */
  d->equilibrium = 1;
  eq_ctx c = {m, d, n, map, x, xd};

  SUNContext ctx = NULL;
  N_Vector z = NULL, us = NULL, fs = NULL;
  SUNMatrix J = NULL;
  SUNLinearSolver LS = NULL;
  void* kin = NULL;
  int rc = NS_OK, flag = 0;
  const char* call = "SUNContext_Create";
  if ((flag = SUNContext_Create(NULL, &ctx))) goto fail;
  call = "N_VNew_Serial";
  z = N_VNew_Serial(n, ctx), us = N_VNew_Serial(n, ctx), fs = N_VNew_Serial(n, ctx);
  J = SUNDenseMatrix(n, n, ctx);
  if (!z || !us || !fs || !J) {
    flag = -1;
    goto fail;
  }
  LS = SUNLinSol_Dense(z, J, ctx);
  kin = KINCreate(ctx);
  if (!LS || !kin) {
    flag = -1;
    call = "KINCreate";
    goto fail;
  }
  N_VConst(0.0, z);
  N_VConst(1.0, us); /* unknowns are in µm (and µrad) */
  N_VConst(1.0, fs);
  call = "KINInit";
  if ((flag = KINInit(kin, eq_residual, z))) goto fail;
  call = "KINSetUserData";
  if ((flag = KINSetUserData(kin, &c))) goto fail;
  call = "KINSetErrHandlerFn";
  if ((flag = KINSetErrHandlerFn(kin, kin_err, d)) || (flag = KINSetInfoHandlerFn(kin, kin_info, d))) goto fail;
  call = "KINSetLinearSolver";
  if ((flag = KINSetLinearSolver(kin, LS, J))) goto fail;
  call = "KINSetFuncNormTol";
  if ((flag = KINSetFuncNormTol(kin, m->settings.eq_ftol_N))) goto fail;
  call = "KINSetScaledStepTol";
  if ((flag = KINSetScaledStepTol(kin, 1e-14))) goto fail;
  call = "KINSetNumMaxIters";
  if ((flag = KINSetNumMaxIters(kin, 500))) goto fail;
  call = "KINSetMaxNewtonStep";
  if ((flag = KINSetMaxNewtonStep(kin, 1e4))) goto fail; /* µm: ten millimetres */
  call = "KINSetMaxSetupCalls";
  if ((flag = KINSetMaxSetupCalls(kin, 1))) goto fail;
  call = "KINSol";
  flag = KINSol(kin, z, KIN_LINESEARCH, us, fs);
  KINGetNumNonlinSolvIters(kin, &rep->iterations);
  KINGetNumFuncEvals(kin, &rep->fevals);
  if (flag < 0) goto fail;
  flag = 0;

  /* the solution: residual, holding forces, gaps above h_min */
  eq_residual(z, fs, &c);
  rep->residual_N = N_VMaxNorm(fs);
  for (int i = 0; i < m->nbody; i++)
    for (int k = 0; k < 2; k++)
      if (held[6 * i + k]) rep->hold_N[k] -= d->force[3 * i + k];
  /* every element's touch-down guards at the solution */
  for (int k = 0; k < m->nelement && !rc; k++) {
    const ns_element* e = &m->element[k];
    double g[NS_ELEMENT_ROOTS_MAX];
    if (!e->ops->nroot) continue;
    e->ops->roots(m, d, e, g);
    for (int j = 0; j < e->ops->nroot; j++) {
      if (g[j] > 0) continue;
      ns_guard gd;
      e->ops->touchdown_guard(m, d, e, j, &gd);
      rc =
          ns_error_set(&d->err, NS_ETOUCHDOWN, e->name, 0.0,
                       "%s in the static equilibrium: %s '%s' %s %.4g %s ≤ %s %.4g %s", gd.event, e->ops->kind, e->name,
                       gd.quantity, gd.value * gd.scale, gd.unit, gd.limit_name, gd.limit * gd.scale, gd.unit);
      break;
    }
  }
  /* servo: integrators zero, derivative filters at the error (no kick at t = 0) */
  if (!rc && m->servo.mode == NS_SERVO_CONTINUOUS) rc = ns_servo_start(m, d, x + m->servo.state0);
  if (!rc && !(rep->residual_N <= 1e3 * m->settings.eq_ftol_N))
    rc = ns_error_set(&d->err, NS_ESOLVER, "equilibrium", 0.0,
                      "static equilibrium did not converge: residual %.3g N after %ld iterations", rep->residual_N,
                      rep->iterations);
  goto done;

fail:
  if (d->err.code == NS_OK) {
    const char* name = kin && call[0] == 'K' && strcmp(call, "KINSol") == 0 ? KINGetReturnFlagName(flag) : NULL;
    char why[sizeof d->err.msg] = "";
    if (strcmp(call, "KINSol") == 0) {
      snprintf(why, sizeof why, "static equilibrium not found (%s after %ld iteration%s).",
               name ? name : "KINSol failed", rep->iterations, rep->iterations == 1 ? "" : "s");
      eq_diagnose(&c, z, fs, why, sizeof why);
    } else {
      snprintf(why, sizeof why, "static equilibrium failed: %s returned %s (%d); %s", call, name ? name : "an error",
               flag, d->sun_msg);
    }
    rc = ns_error_set(&d->err, NS_ESOLVER, "equilibrium", 0.0, "%s", why);
    free((void*)name);
  } else {
    rc = d->err.code;
  }
done:
  d->equilibrium = 0;
  KINFree(&kin);
  SUNLinSolFree(LS);
  SUNMatDestroy(J);
  N_VDestroy(z), N_VDestroy(us), N_VDestroy(fs);
  SUNContext_Free(&ctx);
  free(held), free(map), free(xd);
  return rc;
}
