/* Static equilibrium (docs/MODEL.md §5.3) with KINSOL: Newton with line search on
 * the position deviations of every free body, actuated axes held. */
#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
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

/* held[6 i + k]: position DOF k of body i held by its motors */
static void held_dofs(const ns_model* m, unsigned char* held)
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
  held_dofs(m, held);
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
  if (!z || !us || !fs || !J) { flag = -1; goto fail; }
  LS = SUNLinSol_Dense(z, J, ctx);
  kin = KINCreate(ctx);
  if (!LS || !kin) { flag = -1; call = "KINCreate"; goto fail; }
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
      rc = ns_error_set(&d->err, NS_ETOUCHDOWN, e->name, 0.0,
                        "%s in the static equilibrium: %s '%s' %s %.4g %s ≤ %s %.4g %s", gd.event, e->ops->kind,
                        e->name, gd.quantity, gd.value * gd.scale, gd.unit, gd.limit_name, gd.limit * gd.scale,
                        gd.unit);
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
    rc = ns_error_set(&d->err, NS_ESOLVER, "equilibrium", 0.0,
                      "static equilibrium failed: %s returned %s (%d) after %ld iterations; %s", call,
                      name ? name : "an error", flag, rep->iterations, d->sun_msg);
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
