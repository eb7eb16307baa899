/* Linear analysis (docs/MODEL.md §7): central-difference linearization at the
 * equilibrium, undamped and damped modes with LAPACK, frequency responses. */
#include "ns_linear.h"

#include <complex.h>
#include <lapacke.h>
#include <stdlib.h>
#include <string.h>

#include "ns_sim.h"

#define NQ NS_LINEAR_DOFS

void ns_linear_opts_default(ns_linear_opts* o)
{
  memset(o, 0, sizeof *o);
  o->step_pos_m = 1e-9;
  o->step_ang_rad = 1e-9;
  o->step_vel_mps = 1e-6;
  o->step_omega_radps = 1e-6;
  o->richardson = 1;
  o->analytic = 0;
}

void ns_linear_free(ns_linear* lin)
{
  if (!lin) return;
  free(lin->x0), free(lin->M), free(lin->C), free(lin->K), free(lin->A), free(lin->Y);
  lin->x0 = lin->M = lin->C = lin->K = lin->A = lin->Y = NULL;
}

void ns_modes_free(ns_modes* o)
{
  if (!o) return;
  free(o->mode), free(o->shape), free(o->energy), free(o->eig_re), free(o->eig_im);
  o->mode = NULL;
  o->shape = o->energy = o->eig_re = o->eig_im = NULL;
}

const char* ns_linear_dof_name(int k)
{
  static const char* const names[6] = {"x", "y", "z", "thx", "thy", "thz"};
  return k >= 0 && k < 6 ? names[k] : "?";
}

/* state index of generalized coordinate j (q) and of velocity j (u) */
static int q_state(int j) { return NS_BODY_STATES * (j / NQ) + j % NQ; }
static int u_state(int j) { return NS_BODY_STATES * (j / NQ) + 6 + j % NQ; }

/* the block-diagonal map E' = blockdiag(I, E_i) of every body, nq×nq */
static void build_Ep(const ns_linear* lin, double* Ep)
{
  const int nq = lin->nq;
  memset(Ep, 0, (size_t)nq * (size_t)nq * sizeof(double));
  for (int i = 0; i < lin->nbody; i++) {
    double E[9];
    ns_cardan_E(E, lin->x0 + NS_BODY_STATES * i + 3);
    for (int r = 0; r < 3; r++) {
      Ep[(size_t)(NQ * i + r) * (size_t)nq + (size_t)(NQ * i + r)] = 1.0;
      for (int c = 0; c < 3; c++) Ep[(size_t)(NQ * i + 3 + r) * (size_t)nq + (size_t)(NQ * i + 3 + c)] = E[3 * r + c];
    }
  }
}

/* O = Aᵀ B (transpose) or A B, n×n row-major */
static void matmul(double* O, const double* A, const double* B, int n, int transA)
{
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      double s = 0.0;
      for (int k = 0; k < n; k++) s += (transA ? A[(size_t)k * n + i] : A[(size_t)i * n + k]) * B[(size_t)k * n + j];
      O[(size_t)i * n + j] = s;
    }
}

/* generalized forces per body [ΣF (W); ΣM (body) − ω × Jω] at state x, of
 * every element not in skip */
static int gen_forces(const ns_model* m, ns_data* d, const double* x, const unsigned char* skip, double* F)
{
  ns_data_set_state(m, d, 0.0, x);
  memset(d->force, 0, 3 * (size_t)m->nbody * sizeof(double));
  memset(d->moment, 0, 3 * (size_t)m->nbody * sizeof(double));
  int rc = ns_data_steps(m, d, NULL, NULL);
  if (rc) return rc;
  for (int k = 0; k < m->nelement; k++) {
    const ns_element* e = &m->element[k];
    if (skip[k]) continue;
    d->current = k;
    d->magnitude[k] = 0.0;
    if ((rc = e->ops->force(m, d, e))) return rc;
  }
  for (int i = 0; i < m->nbody; i++) {
    const ns_body_state* s = &d->bs[i];
    double Mb[3], Jw[3], gyr[3];
    ns_m3_mul_tv(Mb, s->T.R, d->moment + 3 * i);
    ns_m3_mul_v(Jw, m->body[i].J, s->wb);
    ns_v3_cross(gyr, s->wb, Jw);
    ns_v3_sub(Mb, Mb, gyr);
    ns_v3_copy(F + NQ * i, d->force + 3 * i);
    ns_v3_copy(F + NQ * i + 3, Mb);
  }
  for (int j = 0; j < NQ * m->nbody; j++)
    if (!isfinite(F[j]))
      return ns_error_set(&d->err, NS_ENONFINITE, ns_model_body_name(m, j / NQ), 0.0,
                          "linearization: non-finite generalized force on body '%s'", ns_model_body_name(m, j / NQ));
  return 0;
}

/* central difference of g (n outputs) along state index s with step h;
 * Richardson-extrapolated from steps h and 2h when rich */
typedef int (*eval_fn)(const ns_model* m, ns_data* d, const double* x, const unsigned char* skip, double* out);

static int difference(const ns_model* m, ns_data* d, double* x, int s, double h, int rich, eval_fn g,
                      const unsigned char* skip, int n, double* out, double* tmp)
{
  const double x0 = x[s];
  double* fp = tmp;
  double* fm = tmp + n;
  int nlev = rich ? 2 : 1;
  for (int lev = 0; lev < nlev; lev++) {
    double step = lev ? 2.0 * h : h;
    x[s] = x0 + step;
    int rc = g(m, d, x, skip, fp);
    x[s] = x0 - step;
    if (!rc) rc = g(m, d, x, skip, fm);
    x[s] = x0;
    if (rc) return rc;
    for (int k = 0; k < n; k++) {
      double D = (fp[k] - fm[k]) / (2.0 * step);
      if (lev == 0) out[k] = D;
      else out[k] = (4.0 * out[k] - D) / 3.0;
    }
  }
  return 0;
}

static int motion_errors(const ns_model* m, ns_data* d, const double* x, const unsigned char* skip, double* e)
{
  (void)skip;
  ns_data_set_state(m, d, 0.0, x);
  ns_motion_errors(m, d, e);
  for (int i = 0; i < 6; i++)
    if (m->op_marker < 0) e[i] = 0.0; /* no operating point: no outputs */
  return 0;
}

int ns_linearize(const ns_model* m, ns_data* d, const double* x0, const ns_linear_opts* opts, ns_linear* lin)
{
  ns_linear_opts def;
  if (!opts) {
    ns_linear_opts_default(&def);
    opts = &def;
  }
  memset(lin, 0, sizeof *lin);
  ns_error_clear(&d->err);
  const int nb = m->nbody, nq = NQ * nb, nx = NS_BODY_STATES * nb;
  const size_t qq = (size_t)nq * (size_t)nq;
  lin->nbody = nb, lin->nq = nq, lin->nx = nx;
  if (nb == 0) return ns_error_set(&d->err, NS_EINVAL, "linearization", NAN, "linearization: the model has no bodies");
  lin->x0 = malloc((size_t)nx * sizeof(double));
  lin->M = calloc(qq, sizeof(double));
  lin->C = calloc(qq, sizeof(double));
  lin->K = calloc(qq, sizeof(double));
  lin->A = calloc((size_t)nx * (size_t)nx, sizeof(double));
  lin->Y = calloc(6 * (size_t)nq, sizeof(double));
  double* Kq = calloc(qq, sizeof(double));
  double* Cu = calloc(qq, sizeof(double));
  double* Ep = calloc(qq, sizeof(double));
  double* T = calloc(qq, sizeof(double));
  double* x = malloc((size_t)nx * sizeof(double));
  double* col = malloc((size_t)nq * sizeof(double));
  double* tmp = malloc(2 * (size_t)nq * sizeof(double));
  unsigned char* skip = calloc((size_t)(m->nelement > 0 ? m->nelement : 1), 1);
  ns_element_jacobian_fn* jac = calloc((size_t)(m->nelement > 0 ? m->nelement : 1), sizeof *jac);
  int rc = NS_OK, saved_eq = d->equilibrium;
  if (!lin->x0 || !lin->M || !lin->C || !lin->K || !lin->A || !lin->Y || !Kq || !Cu || !Ep || !T || !x || !col ||
      !tmp || !skip || !jac) {
    rc = ns_error_set(&d->err, NS_ENOMEM, "linearization", NAN, "out of memory in the linearization");
    goto done;
  }
  memcpy(lin->x0, x0, (size_t)nx * sizeof(double));
  memcpy(x, x0, (size_t)nx * sizeof(double));
  d->equilibrium = 1;

  /* elements with an analytic Jacobian stay out of the differences */
  for (int k = 0; k < m->nelement; k++) {
    jac[k] = opts->analytic ? m->element[k].ops->jacobian : NULL;
    skip[k] = jac[k] != NULL;
  }

  /* K = −∂F/∂q, C = −∂F/∂u by central differences, column by column */
  for (int j = 0; j < nq; j++) {
    int ang = j % NQ >= 3;
    rc = difference(m, d, x, q_state(j), ang ? opts->step_ang_rad : opts->step_pos_m, opts->richardson, gen_forces,
                    skip, nq, col, tmp);
    if (rc) goto done;
    for (int r = 0; r < nq; r++) Kq[(size_t)r * nq + j] = -col[r];
    rc = difference(m, d, x, u_state(j), ang ? opts->step_omega_radps : opts->step_vel_mps, opts->richardson,
                    gen_forces, skip, nq, col, tmp);
    if (rc) goto done;
    for (int r = 0; r < nq; r++) Cu[(size_t)r * nq + j] = -col[r];
    rc = difference(m, d, x, q_state(j), ang ? opts->step_ang_rad : opts->step_pos_m, opts->richardson, motion_errors,
                    skip, 6, col, tmp);
    if (rc) goto done;
    for (int r = 0; r < 6; r++) lin->Y[(size_t)r * nq + j] = col[r];
  }

  /* the analytic contributions, at x0 */
  ns_data_set_state(m, d, 0.0, x0);
  for (int k = 0; k < m->nelement; k++) {
    if (!jac[k]) continue;
    rc = jac[k](m, d, &m->element[k], nq, Kq, Cu);
    if (rc) goto done;
    lin->analytic++;
  }

  /* mass matrix blockdiag(m I, J) */
  double* M0 = T;
  memset(M0, 0, qq * sizeof(double));
  for (int i = 0; i < nb; i++) {
    const ns_body* b = &m->body[i];
    for (int r = 0; r < 3; r++) {
      M0[(size_t)(NQ * i + r) * nq + (size_t)(NQ * i + r)] = b->mass_kg;
      for (int c = 0; c < 3; c++) M0[(size_t)(NQ * i + 3 + r) * nq + (size_t)(NQ * i + 3 + c)] = b->J[3 * r + c];
    }
  }

  /* A in the state's coordinates: δṙ = δv, θ̇ = E⁻¹ω, u̇ = −M⁻¹(K Δq + C Δu) */
  for (int i = 0; i < nb; i++) {
    const ns_body* b = &m->body[i];
    double E[9], Einv[9];
    ns_cardan_E(E, x0 + NS_BODY_STATES * i + 3);
    double det = E[4] * E[8] - E[5] * E[7]; /* E is upper block triangular in its first column */
    /* inverse of [[1, 0, e02], [0, e11, e12], [0, e21, e22]] */
    Einv[0] = 1, Einv[3] = 0, Einv[6] = 0;
    Einv[4] = E[8] / det, Einv[5] = -E[5] / det, Einv[7] = -E[7] / det, Einv[8] = E[4] / det;
    Einv[1] = -E[2] * Einv[7], Einv[2] = -E[2] * Einv[8];
    for (int r = 0; r < 3; r++) {
      lin->A[(size_t)(NS_BODY_STATES * i + r) * nx + (size_t)(NS_BODY_STATES * i + 6 + r)] = 1.0;
      for (int c = 0; c < 3; c++)
        lin->A[(size_t)(NS_BODY_STATES * i + 3 + r) * nx + (size_t)(NS_BODY_STATES * i + 9 + c)] = Einv[3 * r + c];
    }
    for (int r = 0; r < NQ; r++) {
      const size_t row = (size_t)u_state(NQ * i + r) * nx;
      for (int j = 0; j < nq; j++) {
        double kq, cu;
        if (r < 3) {
          kq = Kq[(size_t)(NQ * i + r) * nq + j] / b->mass_kg;
          cu = Cu[(size_t)(NQ * i + r) * nq + j] / b->mass_kg;
        } else {
          kq = cu = 0.0;
          for (int c = 0; c < 3; c++) {
            kq += b->Jinv[3 * (r - 3) + c] * Kq[(size_t)(NQ * i + 3 + c) * nq + j];
            cu += b->Jinv[3 * (r - 3) + c] * Cu[(size_t)(NQ * i + 3 + c) * nq + j];
          }
        }
        lin->A[row + (size_t)q_state(j)] = -kq;
        lin->A[row + (size_t)u_state(j)] = -cu;
      }
    }
  }

  /* into the coordinates q: K ← E'ᵀ K, C ← E'ᵀ C E', M ← E'ᵀ M E' */
  build_Ep(lin, Ep);
  double* W = calloc(qq, sizeof(double));
  if (!W) {
    rc = ns_error_set(&d->err, NS_ENOMEM, "linearization", NAN, "out of memory in the linearization");
    goto done;
  }
  matmul(lin->K, Ep, Kq, nq, 1);
  matmul(W, Ep, Cu, nq, 1);
  matmul(lin->C, W, Ep, nq, 0);
  matmul(W, Ep, M0, nq, 1);
  matmul(lin->M, W, Ep, nq, 0);
  free(W);
  for (size_t i = 0; i < (size_t)nq; i++)
    for (size_t j = 0; j < i; j++) { /* M exactly symmetric */
      double s = 0.5 * (lin->M[i * nq + j] + lin->M[j * nq + i]);
      lin->M[i * nq + j] = lin->M[j * nq + i] = s;
    }

  /* asymmetry of K */
  double kmax = 0.0, amax = 0.0;
  for (size_t i = 0; i < (size_t)nq; i++)
    for (size_t j = 0; j < (size_t)nq; j++) {
      kmax = fmax(kmax, fabs(lin->K[i * nq + j]));
      amax = fmax(amax, fabs(lin->K[i * nq + j] - lin->K[j * nq + i]));
    }
  lin->asymmetry = kmax > 0 ? amax / kmax : 0.0;

done:
  d->equilibrium = saved_eq;
  if (lin->x0) ns_data_set_state(m, d, 0.0, lin->x0);
  free(Kq), free(Cu), free(Ep), free(T), free(x), free(col), free(tmp), free(skip), free(jac);
  return rc;
}

void ns_linear_point_force(const ns_model* m, const ns_data* d, const ns_linear* lin, int body, int react,
                           const double p[3], const double f_dir[3], double* b)
{
  const int nq = lin->nq;
  double* g = b;
  memset(g, 0, (size_t)nq * sizeof(double));
  double raw[NQ * 2];
  int who[2] = {body, react};
  for (int s = 0; s < 2; s++) {
    int i = who[s];
    if (i == NS_GROUND || i < 0 || i >= m->nbody) continue;
    const ns_body_state* st = &d->bs[i];
    double f[3], r[3], mo[3];
    ns_v3_scale(f, f_dir, s ? -1.0 : 1.0);
    ns_v3_sub(r, p, st->T.p);
    ns_v3_cross(mo, r, f);
    ns_v3_copy(raw, f);
    ns_m3_mul_tv(raw + 3, st->T.R, mo);
    /* rotational rows premultiplied by Eᵀ */
    double E[9];
    ns_cardan_E(E, lin->x0 + NS_BODY_STATES * i + 3);
    double t[3];
    ns_m3_mul_tv(t, E, raw + 3);
    for (int k = 0; k < 3; k++) g[NQ * i + k] += raw[k], g[NQ * i + 3 + k] += t[k];
  }
}

int ns_linear_actuator_input(const ns_model* m, ns_data* d, const ns_linear* lin, int k, double* b, ns_error* err)
{
  if (k < 0 || k >= m->nelement || !ns_element_motor(&m->element[k], NULL))
    return ns_error_set(err, NS_EINVAL, "frf", NAN, "element %d is not an actuator", k);
  const ns_element* e = &m->element[k];
  double dir[3], p[3];
  ns_data_set_state(m, d, 0.0, lin->x0);
  e->ops->motor_line(m, d, e, p, dir);
  ns_linear_point_force(m, d, lin, e->a, e->b, p, dir, b);
  return NS_OK;
}

/* x ᵀ M y for n-vectors (M n×n) */
static double mdot(const double* M, const double* x, const double* y, int n)
{
  double s = 0.0;
  for (int i = 0; i < n; i++) {
    double r = 0.0;
    for (int j = 0; j < n; j++) r += M[(size_t)i * n + j] * y[j];
    s += x[i] * r;
  }
  return s;
}

/* aligns the rigid-body subspace (columns idx of Phi, M-orthonormal) with
 * the motion axes (their motors' inputs) and then with single coordinates,
 * by M-Gram–Schmidt; axis[r] gets the axis of each new vector (−1: none) */
static int align_rigid(const ns_model* m, ns_data* d, const ns_linear* lin, double* Phi, const int* idx, int nr,
                       int* axis, ns_error* err)
{
  const int nq = lin->nq, ncand = 2 + nq;
  double* basis = malloc((size_t)nr * (size_t)nq * sizeof(double));
  double* c = malloc((size_t)nq * sizeof(double));
  double* w = malloc((size_t)nq * sizeof(double));
  double* bk = malloc((size_t)nq * sizeof(double));
  double* coef = malloc((size_t)nr * sizeof(double));
  if (!basis || !c || !w || !bk || !coef) {
    free(basis), free(c), free(w), free(bk), free(coef);
    return ns_error_set(err, NS_ENOMEM, "modes", NAN, "out of memory in the modes");
  }
  int got = 0;
  for (int cand = 0; cand < ncand && got < nr; cand++) {
    double ref; /* the candidate's size in the matching norm */
    memset(c, 0, (size_t)nq * sizeof(double));
    if (cand < 2) {
      /* a motion axis: the sum of its motors' inputs; coefficients φᵀ b */
      int any = 0;
      for (int k = 0; k < m->nelement; k++) {
        ns_motor mo;
        if (!ns_element_motor(&m->element[k], &mo) || mo.axis != cand) continue;
        ns_linear_actuator_input(m, d, lin, k, bk, err);
        for (int j = 0; j < nq; j++) c[j] += bk[j];
        any = 1;
      }
      if (!any) continue;
      /* ‖b‖ in M⁻¹: with M's diagonal as an estimate (only a threshold) */
      ref = 0.0;
      for (int j = 0; j < nq; j++) ref += c[j] * c[j] / lin->M[(size_t)j * nq + j];
      ref = sqrt(ref);
      for (int r = 0; r < nr; r++) {
        coef[r] = 0.0;
        for (int j = 0; j < nq; j++) coef[r] += Phi[(size_t)j * nq + idx[r]] * c[j];
      }
    } else {
      /* a single coordinate e_j: coefficients φᵀ M e_j */
      int j0 = cand - 2;
      ref = sqrt(lin->M[(size_t)j0 * nq + j0]);
      for (int r = 0; r < nr; r++) {
        coef[r] = 0.0;
        for (int j = 0; j < nq; j++) coef[r] += Phi[(size_t)j * nq + idx[r]] * lin->M[(size_t)j * nq + j0];
      }
    }
    double nb = 0.0;
    for (int r = 0; r < nr; r++) nb += coef[r] * coef[r];
    nb = sqrt(nb);
    if (!(nb > 1e-3 * ref)) continue;
    for (int j = 0; j < nq; j++) {
      w[j] = 0.0;
      for (int r = 0; r < nr; r++) w[j] += Phi[(size_t)j * nq + idx[r]] * coef[r];
    }
    /* M-orthogonal to the vectors already taken */
    for (int g = 0; g < got; g++) {
      double s = mdot(lin->M, basis + (size_t)g * nq, w, nq);
      for (int j = 0; j < nq; j++) w[j] -= s * basis[(size_t)g * nq + j];
    }
    double na = sqrt(fmax(mdot(lin->M, w, w, nq), 0.0));
    if (!(na > 1e-3 * nb)) continue;
    for (int j = 0; j < nq; j++) basis[(size_t)got * nq + j] = w[j] / na;
    axis[got++] = cand < 2 ? cand : -1;
  }
  if (got == nr) {
    for (int r = 0; r < nr; r++)
      for (int j = 0; j < nq; j++) Phi[(size_t)j * nq + idx[r]] = basis[(size_t)r * nq + j];
  } else {
    for (int r = 0; r < nr; r++) axis[r] = -1;
  }
  free(basis), free(c), free(w), free(bk), free(coef);
  return NS_OK;
}

int ns_modes_compute(const ns_model* m, ns_data* d, const ns_linear* lin, double rigid_tol, ns_modes* out,
                     ns_error* err)
{
  memset(out, 0, sizeof *out);
  const int nq = lin->nq, nx = lin->nx;
  const size_t qq = (size_t)nq * (size_t)nq;
  if (!(rigid_tol > 0)) rigid_tol = 1e-10;
  out->n = nq, out->nq = nq, out->nx = nx;
  out->mode = calloc((size_t)nq, sizeof *out->mode);
  out->shape = calloc(qq, sizeof(double));
  out->energy = calloc(qq, sizeof(double));
  out->eig_re = calloc((size_t)nx, sizeof(double));
  out->eig_im = calloc((size_t)nx, sizeof(double));
  double* Phi = malloc(qq * sizeof(double));
  double* Mc = malloc(qq * sizeof(double));
  double* w2 = malloc((size_t)nq * sizeof(double));
  double* Ac = malloc((size_t)nx * (size_t)nx * sizeof(double));
  double* VR = malloc((size_t)nx * (size_t)nx * sizeof(double));
  double* Mphi = malloc((size_t)nq * sizeof(double));
  int* order = malloc((size_t)nq * sizeof(int));
  int* rig = malloc((size_t)nq * sizeof(int));
  int* axis = malloc((size_t)nq * sizeof(int));
  unsigned char* used = calloc((size_t)nx, 1);
  int rc = NS_OK;
  if (!out->mode || !out->shape || !out->energy || !out->eig_re || !out->eig_im || !Phi || !Mc || !w2 || !Ac || !VR ||
      !Mphi || !order || !rig || !axis || !used) {
    rc = ns_error_set(err, NS_ENOMEM, "modes", NAN, "out of memory in the modes");
    goto done;
  }

  /* undamped: (K + Kᵀ)/2 φ = ω² M φ */
  for (size_t i = 0; i < (size_t)nq; i++)
    for (size_t j = 0; j < (size_t)nq; j++) Phi[i * nq + j] = 0.5 * (lin->K[i * nq + j] + lin->K[j * nq + i]);
  memcpy(Mc, lin->M, qq * sizeof(double));
  lapack_int info = LAPACKE_dsygv(LAPACK_ROW_MAJOR, 1, 'V', 'U', nq, Phi, nq, Mc, nq, w2);
  if (info != 0) {
    rc = ns_error_set(err, NS_ESOLVER, "modes", NAN, "undamped eigenproblem failed (LAPACK dsygv info %d)%s", (int)info,
                      info > nq ? ": the mass matrix is not positive definite" : "");
    goto done;
  }
  double wmax = 0.0;
  for (int k = 0; k < nq; k++) wmax = fmax(wmax, fabs(w2[k]));
  int nr = 0;
  for (int k = 0; k < nq; k++)
    if (!(w2[k] > rigid_tol * wmax)) rig[nr++] = k;
  for (int k = 0; k < nq; k++) axis[k] = -1;
  if (nr > 0) {
    rc = align_rigid(m, d, lin, Phi, rig, nr, axis, err);
    if (rc) goto done;
  }
  out->nrigid = nr;

  /* damped: eigenvalues and right eigenvectors of A */
  memcpy(Ac, lin->A, (size_t)nx * (size_t)nx * sizeof(double));
  info = LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'V', nx, Ac, nx, out->eig_re, out->eig_im, NULL, 1, VR, nx);
  if (info != 0) {
    rc = ns_error_set(err, NS_ESOLVER, "modes", NAN, "eigenvalues of A failed (LAPACK dgeev info %d)", (int)info);
    goto done;
  }

  /* order: rigid (as aligned), then elastic ascending (dsygv's order) */
  int n = 0;
  for (int r = 0; r < nr; r++) order[n++] = rig[r];
  for (int k = 0; k < nq; k++) {
    int isr = 0;
    for (int r = 0; r < nr; r++) isr |= rig[r] == k;
    if (!isr) order[n++] = k;
  }
  for (int o = 0; o < nq; o++) {
    int k = order[o];
    ns_mode* md = &out->mode[o];
    double* sh = out->shape + (size_t)o * nq;
    double* en = out->energy + (size_t)o * nq;
    for (int j = 0; j < nq; j++) sh[j] = Phi[(size_t)j * nq + k];
    for (int j = 0; j < nq; j++) {
      Mphi[j] = 0.0;
      for (int i = 0; i < nq; i++) Mphi[j] += lin->M[(size_t)j * nq + i] * sh[i];
    }
    double mm = 0.0;
    for (int j = 0; j < nq; j++) mm += sh[j] * Mphi[j];
    int best = 0;
    for (int j = 0; j < nq; j++) {
      en[j] = mm > 0 ? sh[j] * Mphi[j] / mm : 0.0;
      if (en[j] > en[best]) best = j;
    }
    md->body = best / NQ, md->dof = best % NQ;
    /* largest component +1 */
    int big = 0;
    for (int j = 0; j < nq; j++)
      if (fabs(sh[j]) > fabs(sh[big])) big = j;
    double s = sh[big] != 0 ? 1.0 / sh[big] : 1.0;
    for (int j = 0; j < nq; j++) sh[j] *= s;
    md->axis = o < nr ? axis[o] : -1;
    md->lambda_re = md->lambda_im = NAN;
    md->natural_hz = md->damped_hz = md->damping_ratio = md->mac = 0.0;
    if (o < nr) {
      md->kind = NS_MODE_RIGID;
      md->undamped_hz = 0.0;
      continue;
    }
    md->kind = NS_MODE_ELASTIC;
    double wn = sqrt(w2[k]);
    md->undamped_hz = wn / (2 * NS_PI);

    /* the eigenvalue of A whose position part matches φ best */
    int jbest = -1;
    double macbest = -1.0;
    for (int j = 0; j < nx; j++) {
      if (used[j] || out->eig_im[j] < 0) continue;
      int cplx = out->eig_im[j] > 0 && j + 1 < nx;
      double pr = 0, pi = 0, pp = 0;
      for (int a = 0; a < nq; a++) {
        double mr = 0, mi = 0;
        for (int b = 0; b < nq; b++) {
          double vr = VR[(size_t)q_state(b) * nx + j], vi = cplx ? VR[(size_t)q_state(b) * nx + j + 1] : 0.0;
          mr += lin->M[(size_t)a * nq + b] * vr;
          mi += lin->M[(size_t)a * nq + b] * vi;
        }
        double vr = VR[(size_t)q_state(a) * nx + j], vi = cplx ? VR[(size_t)q_state(a) * nx + j + 1] : 0.0;
        pr += Mphi[a] * vr;
        pi += Mphi[a] * vi;
        pp += vr * mr + vi * mi;
      }
      /* φᵀMψ with the unnormalized φ (Mphi was computed before scaling) */
      double mac = pp > 0 && mm > 0 ? (pr * pr + pi * pi) / (mm * pp) : 0.0;
      if (mac > macbest) macbest = mac, jbest = j;
    }
    if (jbest >= 0) {
      used[jbest] = 1;
      double lr = out->eig_re[jbest], li = out->eig_im[jbest], ab = hypot(lr, li);
      md->lambda_re = lr, md->lambda_im = li, md->mac = macbest;
      md->natural_hz = ab / (2 * NS_PI);
      md->damped_hz = fabs(li) / (2 * NS_PI);
      md->overdamped = li == 0.0;
      if (!md->overdamped) md->damping_ratio = ab > 0 ? -lr / ab : 0.0;
    }
    if (jbest < 0 || md->overdamped) {
      /* modal damping of the undamped shape: φᵀCφ / (2 ω φᵀMφ) */
      double cc = mdot(lin->C, sh, sh, nq), ms = mdot(lin->M, sh, sh, nq);
      md->damping_ratio = wn > 0 && ms > 0 ? cc / (2 * wn * ms) : 0.0;
    }
  }

done:
  free(Phi), free(Mc), free(w2), free(Ac), free(VR), free(Mphi), free(order), free(rig), free(axis), free(used);
  return rc;
}

int ns_frf(const ns_linear* lin, const double* b, const double* Y, int nout, const double* f_hz, int nf, double* re,
           double* im, ns_error* err)
{
  const int nq = lin->nq;
  lapack_complex_double* Z = malloc((size_t)nq * (size_t)nq * sizeof *Z);
  lapack_complex_double* q = malloc((size_t)nq * sizeof *q);
  lapack_int* piv = malloc((size_t)nq * sizeof *piv);
  int rc = NS_OK;
  if (!Z || !q || !piv) {
    rc = ns_error_set(err, NS_ENOMEM, "frf", NAN, "out of memory in the frequency response");
    goto done;
  }
  for (int f = 0; f < nf; f++) {
    const double w = 2 * NS_PI * f_hz[f];
    for (size_t i = 0; i < (size_t)nq * (size_t)nq; i++) Z[i] = (lin->K[i] - w * w * lin->M[i]) + I * (w * lin->C[i]);
    for (int i = 0; i < nq; i++) q[i] = b[i];
    lapack_int info = LAPACKE_zgesv(LAPACK_ROW_MAJOR, nq, 1, Z, nq, piv, q, 1);
    if (info != 0) {
      rc = ns_error_set(err, NS_EINVAL, "frf", NAN,
                        "frequency response at %.6g Hz: the dynamic stiffness is singular (LAPACK zgesv info %d)%s",
                        f_hz[f], (int)info,
                        f_hz[f] == 0 ? "; a model with rigid-body modes has no static compliance" : "");
      goto done;
    }
    for (int o = 0; o < nout; o++) {
      double complex y = 0;
      for (int j = 0; j < nq; j++) y += Y[(size_t)o * nq + j] * q[j];
      re[(size_t)f * nout + o] = creal(y);
      im[(size_t)f * nout + o] = cimag(y);
    }
  }
done:
  free(Z), free(q), free(piv);
  return rc;
}
