/* Transient simulation (docs/MODEL.md §5.4) with SUNDIALS: CVODES BDF (dense or
 * KLU), CVODES Adams, or ARKODE explicit Runge–Kutta; stops at trajectory
 * breakpoints, samples at a fixed rate, checks the touch-down guards after
 * every step and locates a touch-down in the step by bisection. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */

#include <arkode/arkode_erkstep.h>
#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <float.h>
#include <stdlib.h>
#include <string.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <time.h>

#include "ns_nvector.h"
#include "ns_sim.h"

typedef struct run_ctx {
  const ns_model* m;
  ns_data* d;
  int n;
  double* f0;          /* Jacobian scratch: f(x) */
  double* f1;          /* f(x + δ e_j) */
  double* xp;          /* perturbed state */
  unsigned char* conn; /* nbody × nbody: bodies joined by an element */
  int* colour;         /* nbody: the bodies perturbed together in a difference Jacobian */
  int ncolour;
  double* dx;          /* n: the difference increments of one Jacobian */
  int nroot;           /* touch-down guards (ns_element_ops.roots), checked after every step */
  double* gv;          /* their values at the last check */
  long nrhs, njac_rhs; /* right-hand sides by the integrator, and inside FD Jacobians */
  long nguard;         /* guard evaluations */
  /* settings.analytic_jacobian: the elements with an analytic Jacobian (skip),
   * its part of ∂ẋ/∂x (A, n×n) and scratch; all NULL otherwise */
  unsigned char* skip;
  double *A, *Kq, *Cu;
  const ns_transient_hook* hook; /* NULL, or the sensitivity analysis' */
} run_ctx;

void* ns_transient_hook_user(void* cvode_user_data) { return ((run_ctx*)cvode_user_data)->hook->user; }

/* ---- callbacks ------------------------------------------------------------ */

/* SUNDIALS error messages go into the run's error record, never to stderr */
static void err_cb(int code, const char* module, const char* function, char* msg, void* user)
{
  ns_data* d = user;
  (void)code;
  snprintf(d->sun_msg, sizeof d->sun_msg, "%s/%s: %s", module, function, msg);
}

static int rhs_cb(sunrealtype t, N_Vector y, N_Vector ydot, void* user)
{
  run_ctx* c = user;
  c->nrhs++;
  return ns_rhs(c->m, c->d, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
}

/* the touch-down guards at (t, x) into c->gv; returns the smallest */
static double guards(run_ctx* c, double t, const double* x)
{
  const ns_model* m = c->m;
  ns_data_set_state(m, c->d, t, x);
  double gmin = INFINITY;
  for (int k = 0, r = 0; k < m->nelement; k++) {
    const ns_element* e = &m->element[k];
    if (!e->ops->nroot) continue;
    e->ops->roots(m, c->d, e, c->gv + r);
    for (int j = 0; j < e->ops->nroot; j++, r++) gmin = fmin(gmin, c->gv[r]);
  }
  c->nguard++;
  return gmin;
}

/* the servo's controller states, after the bodies', are nm-scale errors and
 * their integrals */
double ns_state_scale(const ns_model* m, int j)
{
  if (j >= NS_BODY_STATES * m->nbody) return 1e-9;
  int k = j % NS_BODY_STATES;
  return k < 6 ? 1e-6 : 1e-4;
}

/* A distance-2 colouring of the bodies (greedy, in body order): no body is
 * joined (conn) to two bodies of one colour, so the state entries k of all
 * bodies of a colour can be perturbed in one right-hand side and each row
 * body's difference belongs to the one perturbed body it is joined to (the
 * Curtis–Powell–Reid grouping). With controller states, whose rows depend on
 * every state, every body is a colour of its own. Returns the colours. */
static int colour_bodies(const unsigned char* conn, int nb, int singletons, int* colour)
{
  int ncolour = 0;
  for (int b = 0; b < nb; b++) {
    int c = singletons ? b : 0;
    for (int clash = 1; clash && !singletons; c += clash) {
      clash = 0;
      for (int o = 0; o < b && !clash; o++)
        for (int i = 0; colour[o] == c && i < nb && !clash; i++) clash = conn[i * nb + b] && conn[i * nb + o];
    }
    colour[b] = c;
    if (c >= ncolour) ncolour = c + 1;
  }
  return ncolour;
}

/* writes (f1 − fx)/dx of column j into J: the rows of the bodies joined to
 * column j's body (every body for a controller column), then the controller's
 * rows; a sparse column's entries start at colptr[j] (its pattern, set by
 * fd_jacobian in the same order) */
static void put_column(run_ctx* c, int j, const double* fx, SUNMatrix J, int sparse)
{
  const int n = c->n, nb = c->m->nbody, nbs = NS_BODY_STATES * nb;
  const int bj = j < nbs ? j / NS_BODY_STATES : -1; /* -1: a controller state reaches every body */
  sunrealtype* val = sparse ? SUNSparseMatrix_Data(J) : NULL;
  sunindextype p = sparse ? SUNSparseMatrix_IndexPointers(J)[j] : 0;
  const double dx = c->dx[j];
  for (int bi = 0; bi < nb; bi++) {
    if (bj >= 0 && !c->conn[bi * nb + bj]) continue;
    for (int i = NS_BODY_STATES * bi; i < NS_BODY_STATES * (bi + 1); i++) {
      double v = (c->f1[i] - fx[i]) / dx;
      if (c->A) v += c->A[(size_t)i * n + j];
      if (sparse) val[p++] = v;
      else SM_ELEMENT_D(J, i, j) = v;
    }
  }
  for (int i = nbs; i < n; i++) {
    double v = (c->f1[i] - fx[i]) / dx;
    if (sparse) val[p++] = v;
    else SM_ELEMENT_D(J, i, j) = v;
  }
}

/* forward-difference Jacobian (the RHS allocates nothing): one evaluation
 * per colour and body state entry (colour_bodies), then one per controller
 * state. Each column's increment and difference are those of a column-by-
 * column Jacobian, and so are its values, bit for bit: a row's right-hand
 * side reads only the bodies it is joined to, of which one is perturbed. */
static int fd_jacobian(run_ctx* c, double t, const double* x, const double* fx, SUNMatrix J, int sparse)
{
  const int n = c->n, nb = c->m->nbody, nbs = NS_BODY_STATES * nb;
  memcpy(c->xp, x, (size_t)n * sizeof(double));
  if (sparse) { /* the pattern, column by column */
    sunindextype* colptr = SUNSparseMatrix_IndexPointers(J);
    sunindextype* rowval = SUNSparseMatrix_IndexValues(J);
    sunindextype nz = 0;
    for (int j = 0; j < n; j++) {
      int bj = j < nbs ? j / NS_BODY_STATES : -1;
      colptr[j] = nz;
      for (int bi = 0; bi < nb; bi++) {
        if (bj >= 0 && !c->conn[bi * nb + bj]) continue;
        for (int i = NS_BODY_STATES * bi; i < NS_BODY_STATES * (bi + 1); i++) rowval[nz++] = i;
      }
      for (int i = nbs; i < n; i++) rowval[nz++] = i;
    }
    colptr[n] = nz;
  }
  const int npass = c->ncolour * NS_BODY_STATES + (n - nbs);
  for (int pass = 0; pass < npass; pass++) {
    int colour = pass < c->ncolour * NS_BODY_STATES ? pass / NS_BODY_STATES : -1, k = pass % NS_BODY_STATES;
    /* the columns of this pass: entry k of every body of the colour, or one controller state */
    for (int b = 0; b < nb; b++) {
      if (colour != c->colour[b]) continue;
      int j = NS_BODY_STATES * b + k;
      c->dx[j] = 1.4901161193847656e-08 * fmax(fabs(x[j]), ns_state_scale(c->m, j));
      c->xp[j] = x[j] + c->dx[j];
    }
    int jc = colour < 0 ? nbs + pass - c->ncolour * NS_BODY_STATES : -1;
    if (jc >= 0) {
      c->dx[jc] = 1.4901161193847656e-08 * fmax(fabs(x[jc]), ns_state_scale(c->m, jc));
      c->xp[jc] = x[jc] + c->dx[jc];
    }
    c->njac_rhs++;
    int rc = ns_rhs(c->m, c->d, t, c->xp, c->f1);
    memcpy(c->xp, x, (size_t)n * sizeof(double));
    if (rc) return rc;
    for (int b = 0; b < nb; b++)
      if (colour == c->colour[b]) put_column(c, NS_BODY_STATES * b + k, fx, J, sparse);
    if (jc >= 0) put_column(c, jc, fx, J, sparse);
  }
  return 0;
}

static int jac_cb(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* user, N_Vector t1, N_Vector t2,
                  N_Vector t3)
{
  (void)t1, (void)t2, (void)t3;
  run_ctx* c = user;
  int sparse = SUNMatGetID(J) == SUNMATRIX_SPARSE, rc = 0;
  if (!sparse) SUNMatZero(J);
  const double* x = N_VGetArrayPointer(y);
  const double* fx = N_VGetArrayPointer(fy);
  if (c->A) {
    /* the analytic elements' part, and the differences of the rest */
    ns_data_set_state(c->m, c->d, t, x);
    rc = ns_jacobian_analytic_part(c->m, c->d, c->skip, c->A, c->Kq, c->Cu);
    c->d->skip = c->skip;
    c->njac_rhs++;
    if (!rc) rc = ns_rhs(c->m, c->d, t, x, c->f0);
    fx = c->f0;
  }
  if (!rc) rc = fd_jacobian(c, t, x, fx, J, sparse);
  c->d->skip = NULL;
  return rc < 0 ? -1 : rc;
}

/* ---- recording ------------------------------------------------------------ */

/* stores the sample at time t, state x; fails (d->err filled, the sample not
 * counted) when an interferometer cannot read */
/* Physical bounds on the deviations: a body 0.1 m from its reference has
 * diverged, whatever the integrator says; 1.2 rad is where the Cardan angles
 * approach their singularity (|β| = 90°). */
#define DIVERGED_M 0.1
#define DIVERGED_RAD 1.2

static double maxabs3(const double* v) { return fmax(fabs(v[0]), fmax(fabs(v[1]), fabs(v[2]))); }

static int check_bounds(const ns_model* m, ns_data* d, double t, const double* x)
{
  for (int i = 0; i < m->nbody; i++) {
    const double* xi = x + NS_BODY_STATES * i;
    double dr = maxabs3(xi), th = maxabs3(xi + 3);
    if (!(dr < DIVERGED_M) || !(th < DIVERGED_RAD))
      return ns_error_set(&d->err, NS_ESOLVER, m->body[i].name, t,
                          "divergence: body '%s' is %.3g m and %.3g rad from its reference at t = %.6f s "
                          "(bounds %g m, %g rad)",
                          m->body[i].name, dr, th, t, DIVERGED_M, DIVERGED_RAD);
  }
  return NS_OK;
}

static int record_sample(const ns_model* m, ns_data* d, ns_recording* r, double t, const double* x)
{
  int i = r->n;
  int bound = check_bounds(m, d, t, x);
  if (bound) return bound;
  ns_data_set_state(m, d, t, x);
  if (m->servo.mode != NS_SERVO_NONE) {
    /* the command in force at t (continuous: from the states; sampled: the
     * held one), the error measured now, and the divergence check */
    int rc = m->servo.mode == NS_SERVO_CONTINUOUS ? ns_servo_continuous(m, d, x + m->servo.state0, NULL)
                                                  : ns_servo_error(m, d, d->servo_e);
    if (rc || (rc = ns_servo_check(m, d, d->servo_e))) return rc;
    memcpy(r->u + NS_SERVO_AXES * i, d->servo_u, sizeof d->servo_u);
    memcpy(r->te + NS_SERVO_AXES * i, d->servo_e, sizeof d->servo_e);
  }
  int rc = ns_data_steps(m, d, NULL, NULL); /* the motors' forces (the command is set above) */
  if (rc) return rc;
  r->t[i] = t;
  r->phase[i] = (unsigned char)ns_trajectory_phase(&m->traj, t);
  r->s[2 * i] = d->s[0];
  r->s[2 * i + 1] = d->s[1];
  ns_motion_errors(m, d, r->e + 6 * i);
  for (int j = 0; j < r->nact; j++) r->act[(size_t)r->nact * i + j] = d->act_force[r->act_element[j]];
  if (r->state) memcpy(r->state + (size_t)m->nstate * i, x, (size_t)m->nstate * sizeof(double));
  rc = ns_sensors_read(m, d, r->ML + (size_t)r->nchannel * i, r->meas + (size_t)r->nmeas * i,
                       r->em + (size_t)r->nmeas * i);
  if (rc) return rc;
  r->n++;
  return NS_OK;
}

/* a sample reports the instant t under the half-open convention (on a
 * breakpoint: the piece that starts there, as its phase label does), not the
 * integration segment's piece */
static int record(const ns_model* m, ns_data* d, ns_recording* r, double t, const double* x)
{
  if (r->n == r->cap) { /* a streamed recording hands its full chunk on */
    int rc = r->sink ? ns_recording_flush(r, &d->err)
                     : ns_error_set(&d->err, NS_EINVAL, "recording", t, "the recording is full at t = %.6f s", t);
    if (rc) return rc;
  }
  const int held = d->piece;
  d->piece = -1;
  int rc = record_sample(m, d, r, t, x);
  d->piece = held;
  return rc;
}

/* the piece of the segment that starts after the breakpoints before bp[ib]:
 * piece ib − 1 covers [bp[ib − 1], bp[ib]] */
static int segment_piece(int ib, int nbp) { return ib >= 1 && ib < nbp ? ib - 1 : -1; }

/* ---- the integrators behind one interface ---------------------------------- */

typedef struct integ {
  ns_integrator kind;
  void* mem;
  SUNMatrix J;
  SUNLinearSolver LS;
  SUNNonlinearSolver NLS;
} integ;

static const char* flag_name(const integ* g, int flag, char* buf, size_t len)
{
  char* s = g->kind == NS_ERK ? ERKStepGetReturnFlagName(flag) : CVodeGetReturnFlagName(flag);
  snprintf(buf, len, "%s", s ? s : "unknown flag");
  free(s);
  return buf;
}

/* gives ERKStep the pair t (ARKODE copies the table) */
static int set_table(void* mem, const ns_rk_table* t)
{
  double d[NS_RK_STAGES_MAX];
  if (t->stages > NS_RK_STAGES_MAX) return -1;
  for (int i = 0; i < t->stages; i++) d[i] = t->b[i] - t->e[i];
  ARKodeButcherTable B =
      ARKodeButcherTable_Create(t->stages, t->q, t->p, (double*)t->c, (double*)t->A, (double*)t->b, d);
  if (!B) return -1;
  int flag = ERKStepSetTable(mem, B);
  ARKodeButcherTable_Free(B);
  return flag;
}

static int integ_init(integ* g, run_ctx* c, SUNContext ctx, N_Vector y, N_Vector atol, const char** call)
{
  const ns_model* m = c->m;
  const ns_settings* s = &m->settings;
  int flag = 0;
  g->kind = s->integrator == NS_ERK8 ? NS_ERK : s->integrator; /* one ERKStep, two tables */
  if (g->kind == NS_ERK) {
    *call = "ERKStepCreate";
    if (!(g->mem = ERKStepCreate(rhs_cb, 0.0, y, ctx))) return -1;
    if (s->integrator == NS_ERK8) {
      *call = "ERKStepSetTable";
      if ((flag = set_table(g->mem, ns_erk8_table()))) return flag;
    } else {
      *call = "ERKStepSetTableNum";
      if ((flag = ERKStepSetTableNum(g->mem, ARKODE_DORMAND_PRINCE_7_4_5))) return flag;
    }
    *call = "ERKStepSVtolerances";
    if ((flag = ERKStepSVtolerances(g->mem, s->rtol, atol))) return flag;
    if ((flag = ERKStepSetUserData(g->mem, c))) return flag;
    if ((flag = ERKStepSetErrHandlerFn(g->mem, err_cb, c->d))) return flag;
    *call = "ERKStepSetMaxNumSteps";
    if ((flag = ERKStepSetMaxNumSteps(g->mem, s->max_steps))) return flag;
    if (s->max_step_s > 0 && (flag = ERKStepSetMaxStep(g->mem, s->max_step_s))) return flag;
    return 0;
  }
  *call = "CVodeCreate";
  if (!(g->mem = CVodeCreate(g->kind == NS_ADAMS ? CV_ADAMS : CV_BDF, ctx))) return -1;
  *call = "CVodeInit";
  if ((flag = CVodeInit(g->mem, rhs_cb, 0.0, y))) return flag;
  *call = "CVodeSVtolerances";
  if ((flag = CVodeSVtolerances(g->mem, s->rtol, atol))) return flag;
  if ((flag = CVodeSetUserData(g->mem, c))) return flag;
  if ((flag = CVodeSetErrHandlerFn(g->mem, err_cb, c->d))) return flag;
  *call = "CVodeSetMaxNumSteps";
  if ((flag = CVodeSetMaxNumSteps(g->mem, s->max_steps))) return flag;
  if (s->max_step_s > 0 && (flag = CVodeSetMaxStep(g->mem, s->max_step_s))) return flag;
  if (g->kind == NS_ADAMS) {
    *call = "SUNNonlinSol_FixedPoint";
    if (!(g->NLS = SUNNonlinSol_FixedPoint(y, 0, ctx))) return -1;
    *call = "CVodeSetNonlinearSolver";
    if ((flag = CVodeSetNonlinearSolver(g->mem, g->NLS))) return flag;
  } else {
    int n = c->n;
    if (g->kind == NS_BDF_KLU) {
      long nnz = 0;
      for (int i = 0; i < m->nbody * m->nbody; i++) nnz += c->conn[i];
      nnz *= NS_BODY_STATES * NS_BODY_STATES;
      int nbs = NS_BODY_STATES * m->nbody;
      nnz += (long)(n - nbs) * n + (long)nbs * (n - nbs); /* controller columns and rows */
      *call = "SUNSparseMatrix";
      if (!(g->J = SUNSparseMatrix(n, n, nnz, CSC_MAT, ctx))) return -1;
      *call = "SUNLinSol_KLU";
      if (!(g->LS = SUNLinSol_KLU(y, g->J, ctx))) return -1;
    } else {
      *call = "SUNDenseMatrix";
      if (!(g->J = SUNDenseMatrix(n, n, ctx))) return -1;
      *call = "SUNLinSol_Dense";
      if (!(g->LS = SUNLinSol_Dense(y, g->J, ctx))) return -1;
    }
    *call = "CVodeSetLinearSolver";
    if ((flag = CVodeSetLinearSolver(g->mem, g->LS, g->J))) return flag;
    *call = "CVodeSetJacFn";
    if ((flag = CVodeSetJacFn(g->mem, jac_cb))) return flag;
  }
  return 0;
}

static int integ_stop(integ* g, double tstop)
{
  return g->kind == NS_ERK ? ERKStepSetStopTime(g->mem, tstop) : CVodeSetStopTime(g->mem, tstop);
}

static int integ_dky(integ* g, double t, N_Vector y)
{
  return g->kind == NS_ERK ? ERKStepGetDky(g->mem, t, 0, y) : CVodeGetDky(g->mem, t, 0, y);
}

/* The first touch-down in the last step (tlo, thi], where every guard is
 * positive at tlo and one is at or below zero at thi: bisection on the
 * smallest guard along the step's interpolant, to the time resolution of
 * SUNDIALS' own root finding (100 units of roundoff of t and h); leaves t
 * and y at the earliest point found with a guard ≤ 0, c->gv there. */
static int locate_touchdown(integ* g, run_ctx* c, double tlo, double thi, N_Vector y, double* t)
{
  const double tol = 100 * DBL_EPSILON * (fabs(thi) + fabs(thi - tlo));
  int flag = 0;
  while (thi - tlo > tol) {
    double tm = tlo + 0.5 * (thi - tlo);
    if ((flag = integ_dky(g, tm, y)) < 0) return flag;
    if (guards(c, tm, N_VGetArrayPointer(y)) <= 0) thi = tm;
    else tlo = tm;
  }
  if ((flag = integ_dky(g, thi, y)) < 0) return flag;
  guards(c, thi, N_VGetArrayPointer(y));
  *t = thi;
  return CV_ROOT_RETURN;
}

/* Advances to tout: y at tout, or at the stop time on the way (CV_NORMAL's
 * result). With touch-down guards it goes one step at a time and checks the
 * guards at every step's end (what root finding on them would see, at one
 * evaluation a step); a guard at or below zero returns CV_ROOT_RETURN with t
 * and y at the touch-down. */
static int integ_advance(integ* g, run_ctx* c, double tout, N_Vector y, double* t)
{
  const int erk = g->kind == NS_ERK;
  if (!c->nroot) return erk ? ERKStepEvolve(g->mem, tout, y, t, ARK_NORMAL) : CVode(g->mem, tout, y, t, CV_NORMAL);
  /* the integrators' step limit per call (settings.max_steps; 0: SUNDIALS'
   * default 500, negative: none), which one-step calls do not see */
  const long mxstep = c->m->settings.max_steps == 0 ? 500 : c->m->settings.max_steps;
  for (long nstep = 0;; nstep++) {
    double tn = 0.0;
    int flag = erk ? ERKStepGetCurrentTime(g->mem, &tn) : CVodeGetCurrentTime(g->mem, &tn);
    if (flag < 0) return flag;
    if (tn >= tout) { /* the last step passed tout: interpolate */
      *t = tout;
      return integ_dky(g, tout, y);
    }
    if (mxstep > 0 && nstep >= mxstep) {
      *t = tn;
      snprintf(c->d->sun_msg, sizeof c->d->sun_msg, "%s: at t = %.9g, mxstep steps taken before reaching tout",
               erk ? "ERKStepEvolve" : "CVode", tn);
      return erk ? ARK_TOO_MUCH_WORK : CV_TOO_MUCH_WORK;
    }
    flag = erk ? ERKStepEvolve(g->mem, tout, y, t, ARK_ONE_STEP) : CVode(g->mem, tout, y, t, CV_ONE_STEP);
    if (flag < 0) return flag;
    if (guards(c, *t, N_VGetArrayPointer(y)) <= 0) return locate_touchdown(g, c, tn, *t, y, t);
    if (flag == CV_TSTOP_RETURN && *t > tout) {
      /* the step reached a stop time beyond tout: CV_NORMAL returns at tout
       * and keeps the stop time for the next call */
      if ((flag = integ_stop(g, *t)) < 0) return flag;
      *t = tout;
      return integ_dky(g, tout, y);
    }
    if (flag == CV_TSTOP_RETURN) return flag;
  }
}

/* the integrator's counters since its creation (ERK) or last re-initialization (CVODE) */
static void integ_counters(const integ* g, ns_run_stats* st)
{
  memset(st, 0, sizeof *st);
  if (g->kind == NS_ERK) {
    ERKStepGetNumSteps(g->mem, &st->steps);
    ERKStepGetNumRhsEvals(g->mem, &st->rhs_evals);
    ERKStepGetNumErrTestFails(g->mem, &st->err_test_fails);
    ERKStepGetLastStep(g->mem, &st->last_step_s);
    return;
  }
  CVodeGetNumSteps(g->mem, &st->steps);
  CVodeGetNumRhsEvals(g->mem, &st->rhs_evals);
  CVodeGetNumErrTestFails(g->mem, &st->err_test_fails);
  CVodeGetNumNonlinSolvIters(g->mem, &st->nonlin_iters);
  CVodeGetNumNonlinSolvConvFails(g->mem, &st->conv_fails);
  CVodeGetLastStep(g->mem, &st->last_step_s);
  if (g->kind != NS_ADAMS) {
    CVodeGetNumJacEvals(g->mem, &st->jac_evals);
    CVodeGetNumLinSolvSetups(g->mem, &st->lin_setups);
  }
}

/* total = base + the integrator's current counters */
static void integ_stats(const integ* g, const ns_run_stats* base, ns_run_stats* total)
{
  ns_run_stats now;
  integ_counters(g, &now);
  total->steps = base->steps + now.steps;
  total->rhs_evals = base->rhs_evals + now.rhs_evals;
  total->jac_evals = base->jac_evals + now.jac_evals;
  total->lin_setups = base->lin_setups + now.lin_setups;
  total->nonlin_iters = base->nonlin_iters + now.nonlin_iters;
  total->err_test_fails = base->err_test_fails + now.err_test_fails;
  total->conv_fails = base->conv_fails + now.conv_fails;
  total->last_step_s = now.last_step_s;
}

/* restarts at (t, y) after a discontinuity; base accumulates the counters
 * that CVodeReInit clears (ERKStepReset keeps counting) */
static int integ_reinit(integ* g, run_ctx* c, double t, N_Vector y, ns_run_stats* base)
{
  if (g->kind == NS_ERK) return ERKStepReset(g->mem, t, y);
  integ_stats(g, base, base);
  const ns_transient_hook* h = c->hook;
  int flag = h && h->before_reinit ? h->before_reinit(h->user, g->mem, t) : 0;
  if (!flag) flag = CVodeReInit(g->mem, t, y);
  if (!flag && h && h->after_reinit) flag = h->after_reinit(h->user, g->mem, t);
  return flag;
}

static void integ_free(integ* g)
{
  if (g->kind == NS_ERK) ERKStepFree(&g->mem);
  else CVodeFree(&g->mem);
  SUNLinSolFree(g->LS);
  SUNMatDestroy(g->J);
  SUNNonlinSolFree(g->NLS);
}

/* ---- the run --------------------------------------------------------------- */

static double now_s(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* the element with the largest force magnitude at the last state */
static const char* worst_element(const ns_model* m, ns_data* d, double t, const double* x, double* mag)
{
  ns_data_set_state(m, d, t, x);
  ns_data_forces(m, d);
  int w = -1;
  *mag = 0.0;
  for (int k = 0; k < m->nelement; k++)
    if (w < 0 || !(d->magnitude[k] <= *mag)) {
      w = k;
      *mag = d->magnitude[k];
    }
  return w >= 0 ? m->element[w].name : "none";
}

/* touch-down: the first guard at or below zero (c->gv, at the state in d) */
static int touchdown(const ns_model* m, ns_data* d, const double* gv, double t)
{
  int r = 0;
  for (int k = 0; k < m->nelement; k++) {
    const ns_element* e = &m->element[k];
    for (int j = 0; j < e->ops->nroot; j++, r++) {
      if (gv[r] > 0) continue;
      ns_guard gd;
      e->ops->touchdown_guard(m, d, e, j, &gd);
      return ns_error_set(&d->err, NS_ETOUCHDOWN, e->name, t, "%s: %s '%s' %s %.4g %s reached %s %.4g %s at t = %.6f s",
                          gd.event, e->ops->kind, e->name, gd.quantity, gd.value * gd.scale, gd.unit, gd.limit_name,
                          gd.limit * gd.scale, gd.unit, t);
    }
  }
  return ns_error_set(&d->err, NS_ETOUCHDOWN, "root", t, "a guard fired at t = %.6f s", t);
}

int ns_simulate(const ns_model* m, ns_data* d, const double* x0, ns_recording* rec, ns_run_stats* st)
{
  return ns_simulate_hooked(m, d, x0, rec, st, NULL);
}

int ns_simulate_hooked(const ns_model* m, ns_data* d, const double* x0, ns_recording* rec, ns_run_stats* st,
                       const ns_transient_hook* hook)
{
  memset(st, 0, sizeof *st);
  ns_error_clear(&d->err);
  rec->n = 0;
  double wall0 = now_s();
  const int n = m->nstate, nb = m->nbody;
  const long ncap = rec->total;
  rec->first = 0;
  const double fs = m->settings.sample_rate_hz;
  run_ctx c = {.m = m, .d = d, .n = n, .hook = hook};
  if (hook && (m->settings.integrator == NS_ERK || m->settings.integrator == NS_ERK8))
    return ns_error_set(&d->err, NS_EINVAL, "transient", 0.0, "a hooked run needs a CVODES integrator, not ERK");
  for (int k = 0; k < m->nelement; k++) c.nroot += m->element[k].ops->nroot;
  c.f0 = malloc((size_t)n * sizeof(double));
  c.f1 = malloc((size_t)n * sizeof(double));
  c.xp = malloc((size_t)n * sizeof(double));
  c.conn = calloc((size_t)nb * (size_t)nb, 1);
  c.colour = malloc((size_t)(nb > 0 ? nb : 1) * sizeof(int));
  c.dx = malloc((size_t)n * sizeof(double));
  c.gv = malloc((size_t)(c.nroot ? c.nroot : 1) * sizeof(double));
  if (m->settings.analytic_jacobian &&
      (m->settings.integrator == NS_BDF_DENSE || m->settings.integrator == NS_BDF_KLU)) {
    int any = 0;
    c.skip = calloc((size_t)(m->nelement > 0 ? m->nelement : 1), 1);
    for (int k = 0; c.skip && k < m->nelement; k++) any |= c.skip[k] = m->element[k].ops->jacobian != NULL;
    if (any) {
      size_t nq = 6 * (size_t)nb;
      c.A = malloc((size_t)n * (size_t)n * sizeof(double));
      c.Kq = malloc(nq * nq * sizeof(double));
      c.Cu = malloc(nq * nq * sizeof(double));
    }
    if (!c.skip || (any && (!c.A || !c.Kq || !c.Cu))) {
      free(c.f0), free(c.f1), free(c.xp), free(c.conn), free(c.colour), free(c.dx), free(c.gv), free(c.skip), free(c.A),
          free(c.Kq), free(c.Cu);
      return ns_error_set(&d->err, NS_ENOMEM, "transient", 0.0, "out of memory setting up the analytic Jacobian");
    }
  }
  SUNContext ctx = NULL;
  N_Vector y = NULL, atol = NULL;
  integ g = {m->settings.integrator, NULL, NULL, NULL, NULL};
  ns_run_stats base = {0};
  int rc = NS_OK, flag = 0;
  const char* call = "malloc";
  char buf[64];
  if (!c.f0 || !c.f1 || !c.xp || !c.conn || !c.colour || !c.dx || !c.gv) {
    rc = ns_error_set(&d->err, NS_ENOMEM, "transient", 0.0, "out of memory setting up the transient");
    goto done;
  }
  for (int i = 0; i < nb; i++) c.conn[i * nb + i] = 1;
  for (int k = 0; k < m->nelement; k++) {
    int a = m->element[k].a, b = m->element[k].b;
    if (a >= 0 && b >= 0) c.conn[a * nb + b] = c.conn[b * nb + a] = 1;
  }
  /* feedback joins the measured bodies to the driven ones: a dense pattern */
  if (m->servo.mode == NS_SERVO_CONTINUOUS) memset(c.conn, 1, (size_t)nb * (size_t)nb);
  c.ncolour = colour_bodies(c.conn, nb, n > NS_BODY_STATES * nb, c.colour);
  call = "SUNContext_Create";
  if ((flag = SUNContext_Create(NULL, &ctx))) goto sunfail;
  call = "N_VNew_Serial";
  y = N_VNew_Serial(n, ctx);
  atol = N_VNew_Serial(n, ctx);
  if (!y || !atol) {
    flag = -1;
    goto sunfail;
  }
  /* the fused vector operations (one pass over the states for a linear
   * combination of the history arrays instead of one call per term); the
   * integrator's vectors are clones of y and inherit them, and the
   * kernel's own loops for the arithmetic (nvector.c: the library's are
   * built without optimization) */
  N_VEnableFusedOps_Serial(y, SUNTRUE);
  ns_nvector_fast_ops(y);
  memcpy(N_VGetArrayPointer(y), x0, (size_t)n * sizeof(double));
  {
    double* a = N_VGetArrayPointer(atol);
    const ns_settings* s = &m->settings;
    const double kinds[4] = {s->atol_pos_m, s->atol_ang_rad, s->atol_vel_mps, s->atol_omega_radps};
    for (int j = 0; j < NS_BODY_STATES * nb; j++) a[j] = kinds[(j % NS_BODY_STATES) / 3];
    /* controller states: the filter state is an error (m or rad), the
     * integrator's weight in u is ki/kp times the error's */
    for (int j = NS_BODY_STATES * nb; j < n; j++) {
      int ax = (j - m->servo.state0) / NS_SERVO_STATES, k = (j - m->servo.state0) % NS_SERVO_STATES;
      const ns_servo_axis* sa = &m->servo.axis[ax];
      double scale = ax == NS_SERVO_THZ ? s->atol_ang_rad : s->atol_pos_m;
      double wi = sa->kp > 0 ? sa->ki / sa->kp : 0.0;
      a[j] = k == 0 && wi > 1.0 ? scale / wi : scale;
      if (k >= 2) {
        /* a notch's (q, q̇): its output error (b1 − a1) δq̇ weighs like kp·atol */
        const ns_notch* nt = &sa->notch[(k - 2) / 2];
        double wn = 2 * NS_PI * fmax(nt->f_hz, 1e-3), gap = 2 * fabs(nt->zeta_p - nt->zeta_z) * wn;
        double aqd = fmax(sa->kp, 1.0) * scale / fmax(gap, 1e-12);
        a[j] = (k - 2) % 2 ? aqd : aqd / wn;
      }
    }
  }
  if ((flag = integ_init(&g, &c, ctx, y, atol, &call))) goto sunfail;
  if (hook && hook->init && (rc = hook->init(hook->user, g.mem, y, g.kind != NS_ADAMS))) goto done;

  const double* bp;
  int nbp = ns_trajectory_breakpoints(&m->traj, &bp), ib = 0;
  while (ib < nbp && bp[ib] <= 0.0) ib++;
  d->piece = segment_piece(ib, nbp);
  /* sampled servo: controller updates at js / rate are stop times too */
  const int sampled = m->servo.mode == NS_SERVO_SAMPLED;
  const double Tend = ns_trajectory_duration(&m->traj), srate = sampled ? m->servo.rate_hz : 0.0;
  long js = 1, nsv = sampled ? (long)floor(Tend * srate * (1 + 1e-12)) : 0;
#define NEXT_EVENT() fmin(ib < nbp ? bp[ib] : INFINITY, js <= nsv ? (double)js / srate : INFINITY)
  double t = 0.0;
  if (m->servo.mode != NS_SERVO_NONE) {
    ns_data_set_state(m, d, 0.0, x0);
    if ((rc = ns_servo_start(m, d, NULL))) goto done;
    if (sampled && (rc = ns_servo_sample(m, d))) goto done;
  }
  if ((rc = record(m, d, rec, 0.0, x0))) goto done;
  if (hook && hook->sample && (rc = hook->sample(hook->user, g.mem, 0, 0.0, x0))) goto done;
  if (NEXT_EVENT() < INFINITY && (flag = integ_stop(&g, NEXT_EVENT()))) {
    call = "SetStopTime";
    goto sunfail;
  }
  for (long k = 1; k < ncap; k++) {
    double tk = (double)k / fs;
    if (d->cancel && *d->cancel) {
      rc = ns_error_set(&d->err, NS_ECANCEL, "transient", t, "run cancelled at t = %.6f s", t);
      goto done;
    }
    /* pass every event (breakpoint, servo sample) before this sample: stop there and restart */
    for (double ev; (ev = NEXT_EVENT()) <= tk;) {
      const double eps = 1e-12 * fmax(1.0, fabs(ev));
      if (ev > t + 1e-12 * fmax(1.0, fabs(t))) {
        call = "advance";
        flag = integ_advance(&g, &c, ev, y, &t);
        if (flag == CV_ROOT_RETURN) goto root;
        if (flag < 0) goto sunfail;
        t = ev;
      }
      int is_b = ib < nbp && bp[ib] <= ev + eps, restart = 0;
      if (is_b) restart = ib + 1 < nbp, ib++, d->piece = segment_piece(ib, nbp);
      if (js <= nsv && (double)js / srate <= ev + eps) {
        /* the controller's update: the command jumps, the integrator restarts */
        ns_data_set_state(m, d, t, N_VGetArrayPointer(y));
        if ((rc = ns_servo_sample(m, d))) goto done;
        js++;
        restart = 1;
      }
      if (restart && (flag = integ_reinit(&g, &c, t, y, &base))) {
        call = "ReInit";
        goto sunfail;
      }
      if (NEXT_EVENT() < INFINITY && (flag = integ_stop(&g, NEXT_EVENT()))) {
        call = "SetStopTime";
        goto sunfail;
      }
    }
    if (tk > t + 1e-12 * fmax(1.0, fabs(t))) { /* a sample on a breakpoint takes the state there */
      call = "advance";
      /* ARKODE's Hermite interpolant is of lower order than its steps: land on
       * every sample instead */
      if (g.kind == NS_ERK && (flag = integ_stop(&g, tk))) {
        call = "SetStopTime";
        goto sunfail;
      }
      flag = integ_advance(&g, &c, tk, y, &t);
      if (g.kind == NS_ERK && NEXT_EVENT() < INFINITY && flag >= 0 && flag != CV_ROOT_RETURN &&
          integ_stop(&g, NEXT_EVENT())) {
        call = "SetStopTime";
        goto sunfail;
      }
      if (flag == CV_ROOT_RETURN) goto root;
      if (flag < 0) goto sunfail;
    }
    if ((rc = record(m, d, rec, tk, N_VGetArrayPointer(y)))) goto done;
    if (hook && hook->sample && (rc = hook->sample(hook->user, g.mem, rec->n - 1, tk, N_VGetArrayPointer(y))))
      goto done;
  }
#undef NEXT_EVENT
  goto done;

root: /* d holds the state at the touch-down (locate_touchdown) */
  rc = touchdown(m, d, c.gv, t);
  goto done;

sunfail:
  if (g.mem) integ_stats(&g, &base, st);
  if (d->err.code != NS_OK && d->err.code != NS_ENONFINITE) {
    rc = d->err.code;
  } else {
    double mag = 0.0;
    char prev[512];
    snprintf(prev, sizeof prev, "%s", d->err.code ? d->err.msg : "");
    const char* w = y ? worst_element(m, d, t, N_VGetArrayPointer(y), &mag) : "none";
    rc = ns_error_set(&d->err, NS_ESOLVER, w, t,
                      "%s failed: %s at t = %.9g s, step size %.3g s; largest contribution: element '%s' (%.3g N); %s",
                      call, g.mem ? flag_name(&g, flag, buf, sizeof buf) : "setup failure", t, st->last_step_s, w, mag,
                      prev[0] ? prev : d->sun_msg);
  }
done:
  d->piece = -1;
  { /* a streamed recording's last samples (also those before a failure) */
    ns_error ferr;
    int frc = ns_recording_flush(rec, rc ? &ferr : &d->err);
    if (!rc) rc = frc;
  }
  if (g.mem) integ_stats(&g, &base, st);
  /* our own counts: ERKStep's counter includes stages it never evaluates */
  st->rhs_evals = c.nrhs;
  st->jac_rhs_evals = c.njac_rhs;
  st->root_evals = c.nguard;
  st->wall_s = now_s() - wall0;
  integ_free(&g);
  N_VDestroy(y), N_VDestroy(atol);
  SUNContext_Free(&ctx);
  free(c.f0), free(c.f1), free(c.xp), free(c.conn), free(c.colour), free(c.dx), free(c.gv), free(c.skip), free(c.A),
      free(c.Kq), free(c.Cu);
  return rc;
}
