/* Forward parametric sensitivities (docs/SENSITIVITY.md): the parameter
 * descriptors (which model field a target moves, what must be refreshed, why
 * a field cannot move during a run), the equilibrium's ∂x0/∂p by the
 * implicit-function theorem, and the CVODES staggered sensitivity problem
 * hooked into the transient run (ns_simulate_hooked), with its right-hand
 * sides and the recorded signals' derivatives by central differences. */
#include <cvodes/cvodes.h>
#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdlib.h>
#include <string.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "ns_elements.h"
#include "ns_sensitivity.h"
#include "ns_sim.h"

/* ---- the descriptors -------------------------------------------------------- */

enum { OBJ_MARKER, OBJ_BODY, OBJ_ELEMENT, OBJ_SURFACE };

typedef struct sens_kind {
  const char* name;
  int object;                /* OBJ_* */
  const ns_element_ops* ops; /* OBJ_ELEMENT: the element kind */
  int ncomp;                 /* components 0 .. ncomp − 1 */
  /* the field of object index, component comp */
  double* (*field)(ns_model* m, int index, int comp);
  /* NULL, or why this object's field cannot move during a run */
  const char* (*fixed)(const ns_model* m, int index, int comp);
} sens_kind;

static double* marker_p(ns_model* m, int i, int c) { return &m->marker[i].T.p[c]; }
static double* body_mass(ns_model* m, int i, int c) { return (void)c, &m->body[i].mass_kg; }
static double* surface_amp(ns_model* m, int i, int c) { return (void)c, &m->surface[i].amp; }
static ns_pad_params* pad(ns_model* m, int i) { return m->element[i].p; }
static double* pad_a(ns_model* m, int i, int c) { return (void)c, &pad(m, i)->load.a_N; }
static double* pad_k0(ns_model* m, int i, int c) { return (void)c, &pad(m, i)->load.k0_Npm; }
static double* pad_c(ns_model* m, int i, int c) { return (void)c, &pad(m, i)->c_Nspm; }
static double* pad_P0(ns_model* m, int i, int c) { return (void)c, &pad(m, i)->P0_N; }
static double* pad_h0(ns_model* m, int i, int c) { return (void)c, &pad(m, i)->h0_m; }
static double* bushing_K(ns_model* m, int i, int c) { return &((ns_bushing_params*)m->element[i].p)->K[c]; }
static double* bushing_C(ns_model* m, int i, int c) { return &((ns_bushing_params*)m->element[i].p)->C[c]; }

/* a marker moves when the elements read it in every evaluation: actuators,
 * bushings and pads. A pad's path over a spectral flatness map is tabulated
 * at compile time along its nominal acting point, but as a second-order
 * expansion in the deviation from it (pad.c, pad_map): a moved acting point
 * is a deviation, so the map's height and slope there are exact to first
 * order in the offset. The operating point and the sensors' layout are
 * built at compile time. */
static const char* marker_fixed(const ns_model* m, int i, int c)
{
  (void)c;
  if (i == m->op_marker) return "it is the operating point (the sensors' layout is built from it at compile time)";
  for (int k = 0; k < m->nelement; k++) {
    const ns_element* e = &m->element[k];
    if (e->ops == &ns_pad_ops && ((const ns_pad_params*)e->p)->marker == i) return NULL;
    if (e->ops == &ns_actuator_ops && ((const ns_actuator_params*)e->p)->marker == i) return NULL;
    if (e->ops == &ns_bushing_ops) {
      const ns_bushing_params* b = e->p;
      if (b->marker_a == i || b->marker_b == i) return NULL;
    }
  }
  return "no actuator, bushing or pad acts there (nothing of a run reads it)";
}

/* a surface's amplitude factor is read by its pads in every evaluation (the
 * table holds the map at amplitude 1); a surface no pad rides reads nothing */
static const char* surface_fixed(const ns_model* m, int i, int c)
{
  (void)c;
  for (int k = 0; k < m->nelement; k++)
    if (m->element[k].ops == &ns_pad_ops && ((const ns_pad_params*)m->element[k].p)->surface == i) return NULL;
  return "no pad rides on it (nothing of a run reads its map)";
}

/* the servo's gains are designed from the masses at compile time: a
 * sensitivity would hold them while a rebuilt stage redesigns them */
static const char* mass_fixed(const ns_model* m, int i, int c)
{
  (void)i, (void)c;
  return m->servo.mode != NS_SERVO_NONE ? "the servo's gains are designed from the masses when the model is compiled"
                                        : NULL;
}

static const char* load_richards(const ns_model* m, int i, int c)
{
  (void)c;
  return ((const ns_pad_params*)m->element[i].p)->load.kind == NS_LOAD_RICHARDS
             ? NULL
             : "the pad's load model is not Richards";
}

static const char* load_linear(const ns_model* m, int i, int c)
{
  (void)c;
  return ((const ns_pad_params*)m->element[i].p)->load.kind == NS_LOAD_LINEAR ? NULL
                                                                              : "the pad's load model is not linear";
}

static const sens_kind KINDS[] = {
    {"marker.p", OBJ_MARKER, NULL, 3, marker_p, marker_fixed},
    {"body.mass", OBJ_BODY, NULL, 1, body_mass, mass_fixed},
    {"pad.load.a", OBJ_ELEMENT, &ns_pad_ops, 1, pad_a, load_richards},
    {"pad.load.k0", OBJ_ELEMENT, &ns_pad_ops, 1, pad_k0, load_linear},
    {"pad.c", OBJ_ELEMENT, &ns_pad_ops, 1, pad_c, NULL},
    {"pad.P0", OBJ_ELEMENT, &ns_pad_ops, 1, pad_P0, NULL},
    {"pad.h0", OBJ_ELEMENT, &ns_pad_ops, 1, pad_h0, NULL},
    {"bushing.K", OBJ_ELEMENT, &ns_bushing_ops, 36, bushing_K, NULL},
    {"bushing.C", OBJ_ELEMENT, &ns_bushing_ops, 36, bushing_C, NULL},
    {"surface.amp", OBJ_SURFACE, NULL, 1, surface_amp, surface_fixed},
};
#define NKIND ((int)(sizeof KINDS / sizeof KINDS[0]))

int ns_sens_kind_count(void) { return NKIND; }

const char* ns_sens_kind_name(int kind) { return kind >= 0 && kind < NKIND ? KINDS[kind].name : NULL; }

int ns_sens_target_resolve(const ns_model* m, const char* kind, const char* object, int comp, double weight,
                           ns_sens_target* out, ns_error* err)
{
  int k = 0;
  while (k < NKIND && strcmp(KINDS[k].name, kind) != 0) k++;
  if (k == NKIND) {
    char list[256] = "";
    for (int j = 0; j < NKIND; j++)
      snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", j ? ", " : "", KINDS[j].name);
    return ns_error_set(err, NS_EINVAL, kind, NAN, "sensitivity: unknown field kind '%s' (expected one of %s)", kind,
                        list);
  }
  const sens_kind* K = &KINDS[k];
  int i = -1;
  if (K->object == OBJ_MARKER) i = ns_model_find_marker(m, object);
  else if (K->object == OBJ_SURFACE) i = ns_model_find_surface(m, object);
  else if (K->object == OBJ_BODY)
    i = ns_model_find_body(m, object) >= 0 ? ns_model_find_body(m, object) : -1; /* not the ground */
  else if ((i = ns_model_find_element(m, object)) >= 0 && m->element[i].ops != K->ops)
    return ns_error_set(err, NS_EINVAL, object, NAN, "sensitivity: element '%s' is a %s, %s needs a %s", object,
                        m->element[i].ops->kind, K->name, K->ops->kind);
  if (i < 0)
    return ns_error_set(err, NS_EINVAL, object, NAN, "sensitivity: %s: the model has no %s '%s'", K->name,
                        K->object == OBJ_MARKER    ? "marker"
                        : K->object == OBJ_BODY    ? "body"
                        : K->object == OBJ_SURFACE ? "surface"
                                                   : K->ops->kind,
                        object);
  if (comp < 0 || comp >= K->ncomp)
    return ns_error_set(err, NS_EINVAL, object, NAN, "sensitivity: %s of '%s': component %d, expected 0 to %d", K->name,
                        object, comp, K->ncomp - 1);
  if (!isfinite(weight))
    return ns_error_set(err, NS_EINVAL, object, NAN, "sensitivity: %s of '%s': the weight must be finite", K->name,
                        object);
  const char* why = K->fixed ? K->fixed(m, i, comp) : NULL;
  if (why)
    return ns_error_set(err, NS_EINVAL, object, NAN, "sensitivity: %s of '%s' cannot move during a run: %s", K->name,
                        object, why);
  out->kind = k, out->index = i, out->comp = comp, out->weight = weight;
  out->nominal = *K->field((ns_model*)m, i, comp);
  return NS_OK;
}

/* a pad keeps its acting point's constants (pad.c, pad_prepare): refreshed
 * when its marker moves (the path table keeps its expansion point) */
static void refresh_pads(ns_model* m, int marker)
{
  for (int k = 0; k < m->nelement; k++) {
    ns_element* e = &m->element[k];
    if (e->ops == &ns_pad_ops && ((const ns_pad_params*)e->p)->marker == marker) e->ops->prepare(m, e, NULL);
  }
}

void ns_sens_perturb(ns_model* m, const ns_sens_param* p, double delta)
{
  for (int j = 0; j < p->ntarget; j++) {
    const ns_sens_target* t = &p->target[j];
    *KINDS[t->kind].field(m, t->index, t->comp) = delta == 0.0 ? t->nominal : t->nominal + t->weight * delta;
    if (KINDS[t->kind].object == OBJ_MARKER) refresh_pads(m, t->index);
  }
}

int ns_sens_check(const ns_model* m, ns_error* err)
{
  if (m->settings.integrator == NS_ERK || m->settings.integrator == NS_ERK8)
    return ns_error_set(err, NS_EINVAL, "solver.integrator", NAN,
                        "sensitivities need a CVODES integrator (solver.integrator bdf_dense, bdf_klu or adams); "
                        "this model runs %s%s, and ARKODE's explicit Runge-Kutta has no forward sensitivity analysis",
                        m->settings.integrator == NS_ERK8 ? "erk8" : "erk",
                        m->asked_integrator == NS_AUTO ? " (auto chose it for the sampled servo)" : "");
  if (m->servo.mode == NS_SERVO_SAMPLED)
    return ns_error_set(err, NS_EINVAL, "servo", NAN,
                        "sensitivities need an open-loop or continuous servo: a sampled servo holds its command "
                        "between updates outside the state, so ∂u/∂p is not integrated");
  return NS_OK;
}

int ns_sens_nsignal(const ns_model* m) { return 6 + m->solver.n; }

/* The central differences' increments, relative to the scales (a state's
 * ns_state_scale, a parameter's pbar). The right-hand side's rounding is not
 * the unit roundoff of its result: elements read world poses (0.1 m) and the
 * motion is µm, so it sits near 1e-17 m; an increment of 1e-4 of a µm scale
 * (1e-10 m) keeps that noise at 1e-7 relative and the truncation (the pads'
 * curvature scale is 1 µm) at 1e-8. The signals are as smooth as geometry
 * and their readings are metres long (rounding 1e-16 m): 1e-3. */
#define DQ_EPS 1e-4
#define DQ_EPS_SIGNAL 1e-3

/* ---- the equilibrium: ∂x0/∂p ------------------------------------------------- */

/* the force balance r of the free DOFs (map) at the rest state x */
static int balance(const ns_model* m, ns_data* d, const double* x, int nq, const int* map, double* r)
{
  memset(d->servo_u, 0, sizeof d->servo_u); /* held by the motors, no feedback (ns_equilibrium) */
  int rc = ns_data_set_rest(m, d, x);
  if (rc) return rc;
  for (int j = 0; j < nq; j++) {
    int s = map[j], i = s / NS_BODY_STATES, k = s % NS_BODY_STATES;
    r[j] = k < 3 ? d->force[3 * i + k] : d->moment[3 * i + k - 3];
  }
  return NS_OK;
}

int ns_sens_initial(ns_model* m, ns_data* d, const double* x0, int np, const ns_sens_param* P, double* s0)
{
  const int n = m->nstate, nb = m->nbody;
  memset(s0, 0, (size_t)np * (size_t)n * sizeof(double));
  if (np == 0) return NS_OK;
  unsigned char* held = malloc(6 * (size_t)nb + 1);
  int* map = malloc((6 * (size_t)nb + 1) * sizeof(int));
  double* x = malloc((size_t)n * sizeof(double));
  double* rp = malloc((6 * (size_t)nb + 1) * sizeof(double));
  double* rm = malloc((6 * (size_t)nb + 1) * sizeof(double));
  double* A = malloc((36 * (size_t)nb * (size_t)nb + 1) * sizeof(double));
  double* B = malloc((6 * (size_t)nb * (size_t)np + 1) * sizeof(double));
  int* piv = malloc((6 * (size_t)nb + 1) * sizeof(int));
  int rc = NS_OK, nq = 0;
  if (!held || !map || !x || !rp || !rm || !A || !B || !piv) {
    rc = ns_error_set(&d->err, NS_ENOMEM, "sensitivity", 0.0, "out of memory in the equilibrium's sensitivities");
    goto done;
  }
  ns_equilibrium_held(m, held);
  for (int i = 0; i < nb; i++)
    for (int k = 0; k < 6; k++)
      if (!held[6 * i + k]) map[nq++] = NS_BODY_STATES * i + k;
  memcpy(x, x0, (size_t)n * sizeof(double));
  /* A = ∂r/∂q (column-major for LAPACK), B = −∂r/∂p */
  for (int j = 0; j < nq && !rc; j++) {
    double h = DQ_EPS * fmax(fabs(x0[map[j]]), ns_state_scale(m, map[j]));
    x[map[j]] = x0[map[j]] + h;
    rc = balance(m, d, x, nq, map, rp);
    x[map[j]] = x0[map[j]] - h;
    if (!rc) rc = balance(m, d, x, nq, map, rm);
    x[map[j]] = x0[map[j]];
    for (int i = 0; i < nq; i++) A[(size_t)j * nq + i] = (rp[i] - rm[i]) / (2 * h);
  }
  for (int k = 0; k < np && !rc; k++) {
    double h = DQ_EPS * P[k].pbar;
    ns_sens_perturb(m, &P[k], h);
    rc = balance(m, d, x, nq, map, rp);
    ns_sens_perturb(m, &P[k], -h);
    if (!rc) rc = balance(m, d, x, nq, map, rm);
    ns_sens_perturb(m, &P[k], 0.0);
    for (int i = 0; i < nq; i++) B[(size_t)k * nq + i] = -(rp[i] - rm[i]) / (2 * h);
  }
  if (rc) goto done;
  if (nq > 0) {
    lapack_int info = LAPACKE_dgesv(LAPACK_COL_MAJOR, nq, np, A, nq, piv, B, nq);
    if (info != 0) {
      rc = ns_error_set(&d->err, NS_ESOLVER, "sensitivity", 0.0,
                        "the equilibrium's stiffness matrix is singular (LAPACK dgesv info %d): ∂x0/∂p is undefined",
                        (int)info);
      goto done;
    }
  }
  for (int k = 0; k < np; k++)
    for (int j = 0; j < nq; j++) s0[(size_t)k * n + map[j]] = B[(size_t)k * nq + j];
  /* the continuous servo's start (derivative filters at the error) moves with the state */
  if (m->servo.mode == NS_SERVO_CONTINUOUS) {
    const int ns = n - m->servo.state0;
    double* zp = malloc((size_t)ns * sizeof(double) * 2);
    if (!zp) {
      rc = ns_error_set(&d->err, NS_ENOMEM, "sensitivity", 0.0, "out of memory in the equilibrium's sensitivities");
      goto done;
    }
    for (int k = 0; k < np && !rc; k++) {
      double* sk = s0 + (size_t)k * n;
      double mx = 1.0 / P[k].pbar;
      for (int j = 0; j < m->servo.state0; j++) mx = fmax(mx, fabs(sk[j]) / fmax(fabs(x0[j]), ns_state_scale(m, j)));
      double sg = DQ_EPS / mx;
      for (int sgn = 0; sgn < 2 && !rc; sgn++) {
        double h = sgn ? -sg : sg;
        for (int j = 0; j < n; j++) x[j] = x0[j] + h * sk[j];
        ns_sens_perturb(m, &P[k], h);
        ns_data_set_state(m, d, 0.0, x);
        rc = ns_servo_start(m, d, zp + (size_t)sgn * ns);
        ns_sens_perturb(m, &P[k], 0.0);
      }
      for (int j = 0; j < ns; j++) sk[m->servo.state0 + j] = (zp[j] - zp[ns + j]) / (2 * sg);
    }
    free(zp);
  }
done:
  free(held), free(map), free(x), free(rp), free(rm), free(A), free(B), free(piv);
  return rc;
}

/* ---- the run ------------------------------------------------------------------ */

typedef struct sens_ctx {
  ns_model* m;
  ns_data* d;
  int np, nsig, n;
  const ns_sens_param* P;
  const double* s0;
  double* de;                                 /* the output */
  N_Vector* yS;                               /* np sensitivities */
  double t_held;                              /* yS holds s(t_held) (the start, a restart): samples there read it */
  double *xp, *fp, *fm, *ML, *meas, *em, *sp; /* scratch */
  SUNNonlinearSolver nls;                     /* Adams: the sensitivities' fixed-point solver */
  long nrhs;                                  /* right-hand sides evaluated here */
} sens_ctx;

/* an evaluation at (t, x) with the parameters as perturbed: the right-hand
 * side (n values) or the recorded signals (nsig values) */
typedef int (*eval_fn)(sens_ctx* c, double t, const double* x, double* out);

static int eval_rhs(sens_ctx* c, double t, const double* x, double* out)
{
  c->nrhs++;
  return ns_rhs(c->m, c->d, t, x, out);
}

/* the signals (motion errors, measurement errors) at (t, x) */
static int eval_signals(sens_ctx* c, double t, const double* x, double* out)
{
  ns_data_set_state(c->m, c->d, t, x);
  ns_motion_errors(c->m, c->d, out);
  if (c->nsig == 6) return 0;
  int rc = ns_sensors_read(c->m, c->d, c->ML, c->meas, c->em);
  memcpy(out + 6, c->em, (size_t)(c->nsig - 6) * sizeof(double));
  return rc;
}

/* g at (x + h·s, p_k + hp), parameters restored */
static int eval_at(sens_ctx* c, eval_fn g, int k, double t, const double* x, const double* s, double h, double hp,
                   double* out)
{
  for (int j = 0; j < c->n; j++) c->xp[j] = x[j] + h * s[j];
  ns_sens_perturb(c->m, &c->P[k], hp);
  int rc = g(c, t, c->xp, out);
  ns_sens_perturb(c->m, &c->P[k], 0.0);
  return rc;
}

/* the simultaneous increment serves while the state's and the parameter's
 * ideal increments are within this factor of each other (CVODES' rhomax) */
#define RHO_MAX 10.0

/* out (nout values) = the derivative of g along (s, e_k) = ∂g/∂x·s + ∂g/∂p_k
 * by central differences: the state's increment σy makes σy·s eps of
 * each state's scale, the parameter's σp = eps·pbar; one pair of
 * evaluations along (σ s, σ) when they are close (σ the smaller), else a
 * pair for each part (the noise of one increment for both would reach the
 * tolerances of a parameter whose sensitivities are small) */
static int directional(sens_ctx* c, eval_fn g, int nout, int k, double t, const double* x, const double* s, double eps,
                       double* out)
{
  double mx = 0.0;
  for (int j = 0; j < c->n; j++) mx = fmax(mx, fabs(s[j]) / fmax(fabs(x[j]), ns_state_scale(c->m, j)));
  const double sp = eps * c->P[k].pbar, sy = mx > 0 ? eps / mx : INFINITY;
  /* the pairs of increments (of the state along s, of p_k) */
  double hy[2] = {0.0, 0.0}, hp[2] = {0.0, 0.0};
  int npair = 0;
  if (sy <= RHO_MAX * sp && sp <= RHO_MAX * sy) {
    hy[0] = hp[0] = fmin(sy, sp), npair = 1;
  } else {
    if (mx > 0) hy[npair++] = sy;
    hp[npair++] = sp;
  }
  for (int i = 0; i < nout; i++) out[i] = 0.0;
  for (int q = 0; q < npair; q++) {
    double h = hy[q] > 0 ? hy[q] : hp[q];
    int rc = eval_at(c, g, k, t, x, s, hy[q], hp[q], c->fp);
    if (!rc) rc = eval_at(c, g, k, t, x, s, -hy[q], -hp[q], c->fm);
    if (rc) return rc;
    for (int i = 0; i < nout; i++) out[i] += (c->fp[i] - c->fm[i]) / (2 * h);
  }
  return 0;
}

/* ṡ_k = J s_k + ∂f/∂p_k */
static int sens_rhs(int Ns, sunrealtype t, N_Vector y, N_Vector ydot, N_Vector* yS, N_Vector* ySdot, void* user,
                    N_Vector tmp1, N_Vector tmp2)
{
  (void)ydot, (void)tmp1, (void)tmp2;
  sens_ctx* c = ns_transient_hook_user(user);
  const double* x = N_VGetArrayPointer(y);
  for (int k = 0; k < Ns; k++) {
    int rc = directional(c, eval_rhs, c->n, k, t, x, N_VGetArrayPointer(yS[k]), DQ_EPS, N_VGetArrayPointer(ySdot[k]));
    if (rc) return rc;
  }
  return 0;
}

static int sens_fail(sens_ctx* c, const char* call, int flag, double t)
{
  return ns_error_set(&c->d->err, NS_ESOLVER, "sensitivity", t, "sensitivity: %s failed (%s) at t = %.9g s; %s", call,
                      CVodeGetReturnFlagName(flag), t, c->d->sun_msg);
}

static int hook_init(void* user, void* mem, void* y, int newton)
{
  sens_ctx* c = user;
  if (!(c->yS = N_VCloneVectorArray(c->np, y)))
    return ns_error_set(&c->d->err, NS_ENOMEM, "sensitivity", 0.0, "out of memory for the sensitivities");
  for (int k = 0; k < c->np; k++)
    memcpy(N_VGetArrayPointer(c->yS[k]), c->s0 + (size_t)k * c->n, (size_t)c->n * sizeof(double));
  c->t_held = 0.0;
  int flag = CVodeSensInit(mem, c->np, CV_STAGGERED, sens_rhs, c->yS);
  if (flag) return sens_fail(c, "CVodeSensInit", flag, 0.0);
  double pbar[NS_SENS_PARAMS_MAX];
  for (int k = 0; k < c->np; k++) pbar[k] = c->P[k].pbar;
  if ((flag = CVodeSetSensParams(mem, NULL, pbar, NULL))) return sens_fail(c, "CVodeSetSensParams", flag, 0.0);
  if ((flag = CVodeSensEEtolerances(mem))) return sens_fail(c, "CVodeSensEEtolerances", flag, 0.0);
  /* by default the state's error test sets the steps: with the sensitivities
   * in it, the near-zero ones (a symmetric stage's) failed it on difference
   * noise, 25× the steps on htype_reference; but where the state rests in a
   * mode the parameter excites (a symmetric nominal design) its steps do not
   * resolve the sensitivities, which then need the error test
   * (settings.sens_error_control; docs/SENSITIVITY.md) */
  if ((flag = CVodeSetSensErrCon(mem, c->m->settings.sens_error_control ? SUNTRUE : SUNFALSE)))
    return sens_fail(c, "CVodeSetSensErrCon", flag, 0.0);
  if (!newton) {
    /* Adams: fixed-point iteration for the sensitivities too (Newton's would need a linear solver) */
    if (!(c->nls = SUNNonlinSol_FixedPointSens(c->np, (N_Vector)y, 0, ((N_Vector)y)->sunctx)))
      return ns_error_set(&c->d->err, NS_ENOMEM, "sensitivity", 0.0, "out of memory for the sensitivities' solver");
    if ((flag = CVodeSetNonlinearSolverSensStg(mem, c->nls)))
      return sens_fail(c, "CVodeSetNonlinearSolverSensStg", flag, 0.0);
  }
  return 0;
}

/* s(t) into yS: held at the start and at a restart, else the interpolant */
static int sens_at(sens_ctx* c, void* mem, double t)
{
  if (t == c->t_held) return 0;
  int flag = CVodeGetSensDky(mem, t, 0, c->yS);
  if (flag) return sens_fail(c, "CVodeGetSensDky", flag, t);
  c->t_held = t;
  return 0;
}

static int hook_before_reinit(void* user, void* mem, double t) { return sens_at(user, mem, t); }

static int hook_after_reinit(void* user, void* mem, double t)
{
  sens_ctx* c = user;
  int flag = CVodeSensReInit(mem, CV_STAGGERED, c->yS);
  return flag ? sens_fail(c, "CVodeSensReInit", flag, t) : 0;
}

/* ∂(signal)/∂p_k at sample i */
static int hook_sample(void* user, void* mem, int i, double t, const double* x)
{
  sens_ctx* c = user;
  int rc = sens_at(c, mem, t);
  const int held = c->d->piece;
  c->d->piece = -1; /* as the recording reads a sample (transient.c: record) */
  for (int k = 0; k < c->np && !rc; k++)
    rc = directional(c, eval_signals, c->nsig, k, t, x, N_VGetArrayPointer(c->yS[k]), DQ_EPS_SIGNAL,
                     c->de + ((size_t)i * c->np + k) * c->nsig);
  c->d->piece = held;
  return rc;
}

int ns_sens_simulate(ns_model* m, ns_data* d, const double* x0, int np, const ns_sens_param* P, ns_recording* rec,
                     ns_run_stats* st, double* de)
{
  memset(st, 0, sizeof *st);
  rec->n = 0;
  ns_error_clear(&d->err);
  int rc = ns_sens_check(m, &d->err);
  if (rc) return rc;
  if (np < 1 || np > NS_SENS_PARAMS_MAX)
    return ns_error_set(&d->err, NS_EINVAL, "sensitivity", NAN, "sensitivity: %d parameters, expected 1 to %d", np,
                        NS_SENS_PARAMS_MAX);
  for (int k = 0; k < np; k++)
    if (!(P[k].pbar > 0) || !isfinite(P[k].pbar) || P[k].ntarget < 1 || P[k].ntarget > NS_SENS_TARGETS_MAX)
      return ns_error_set(&d->err, NS_EINVAL, P[k].name, NAN,
                          "sensitivity: parameter '%s' needs a finite scale > 0 and 1 to %d targets", P[k].name,
                          NS_SENS_TARGETS_MAX);
  const int n = m->nstate, nsig = ns_sens_nsignal(m);
  sens_ctx c = {m, d, np, nsig, n, P, NULL, de, NULL, 0.0, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, 0};
  double* s0 = malloc((size_t)np * (size_t)n * sizeof(double));
  c.xp = malloc((size_t)n * sizeof(double));
  c.fp = malloc((size_t)(n > nsig ? n : nsig) * sizeof(double));
  c.fm = malloc((size_t)(n > nsig ? n : nsig) * sizeof(double));
  c.ML = malloc((size_t)(m->nchannel + 1) * sizeof(double));
  c.meas = malloc((size_t)(nsig + 1) * sizeof(double));
  c.em = malloc((size_t)(nsig + 1) * sizeof(double));
  if (!s0 || !c.xp || !c.fp || !c.fm || !c.ML || !c.meas || !c.em) {
    rc = ns_error_set(&d->err, NS_ENOMEM, "sensitivity", 0.0, "out of memory for the sensitivities");
  } else if (!(rc = ns_sens_initial(m, d, x0, np, P, s0))) {
    c.s0 = s0;
    ns_transient_hook hook = {&c, hook_init, hook_before_reinit, hook_after_reinit, hook_sample};
    rc = ns_simulate_hooked(m, d, x0, rec, st, &hook);
    st->sens_rhs_evals = c.nrhs;
  }
  if (c.yS) N_VDestroyVectorArray(c.yS, np);
  SUNNonlinSolFree(c.nls);
  free(s0), free(c.xp), free(c.fp), free(c.fm), free(c.ML), free(c.meas), free(c.em);
  return rc;
}
