/* The erk8 integrator's pair (kernel/src/erk8.c) against the theory it
 * claims: every order condition Σ b_i Φ_i(t) = 1/γ(t) of the 200 rooted trees
 * t of order ≤ 8 (Butcher; Hairer–Nørsett–Wanner I, §II.2), those of order
 * ≤ 5 for the embedding d = b − e and at least one of order 6 failing (the
 * embedding is of order 5 exactly), the abscissae as row sums; the error
 * estimate sees a purely time-dependent right-hand side where ARKODE's
 * Fehlberg 7(8) pair is blind to it; and through ARKODE with fixed steps the
 * error on a nonlinear problem with a known solution falls as h^8. */
#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>

#include "check.h"
#include "ns_transient.h"

enum { NT = 200, ORDER = 8 };

typedef struct tree {
  int order, nchild, child[ORDER];
  double gamma;
} tree;

static tree T[NT];
static int nt;

/* the trees of order n: a root over every multiset of trees (indices ≥ min,
 * non-decreasing) whose orders sum to rem */
static void grow(int n, int rem, int min, int* ch, int nch, int before)
{
  if (rem == 0) {
    tree* t = &T[nt++];
    t->order = n, t->nchild = nch, t->gamma = n;
    for (int k = 0; k < nch; k++) t->child[k] = ch[k], t->gamma *= T[ch[k]].gamma;
    return;
  }
  for (int k = min; k < before; k++)
    if (T[k].order <= rem) {
      ch[nch] = k;
      grow(n, rem - T[k].order, k, ch, nch + 1, before);
    }
}

static void make_trees(void)
{
  int ch[ORDER];
  T[0] = (tree){1, 0, {0}, 1.0}, nt = 1;
  for (int n = 2; n <= ORDER; n++) grow(n, n - 1, 0, ch, 0, nt);
}

/* elementary weights Φ_i(t) of every tree, phi[t][i] */
static void weights(const ns_rk_table* rk, double phi[NT][NS_RK_STAGES_MAX])
{
  const int s = rk->stages;
  for (int t = 0; t < nt; t++)
    for (int i = 0; i < s; i++) {
      double p = 1.0;
      for (int k = 0; k < T[t].nchild; k++) {
        double sum = 0.0;
        for (int j = 0; j < i; j++) sum += rk->A[s * i + j] * phi[T[t].child[k]][j];
        p *= sum;
      }
      phi[t][i] = p;
    }
}

/* the largest |Σ w_i Φ_i(t) − 1/γ(t)| over the trees of order lo..hi */
static double defect(const double* w, int s, double phi[NT][NS_RK_STAGES_MAX], int lo, int hi)
{
  double worst = 0.0;
  for (int t = 0; t < nt; t++) {
    if (T[t].order < lo || T[t].order > hi) continue;
    double sum = 0.0;
    for (int i = 0; i < s; i++) sum += w[i] * phi[t][i];
    worst = fmax(worst, fabs(sum - 1.0 / T[t].gamma));
  }
  return worst;
}

static void test_order_conditions(void)
{
  const ns_rk_table* rk = ns_erk8_table();
  static double phi[NT][NS_RK_STAGES_MAX];
  const int s = rk->stages;
  int count[ORDER + 1] = {0};
  make_trees();
  for (int t = 0; t < nt; t++) count[T[t].order]++;
  /* the number of rooted trees of each order (OEIS A000081) */
  const int known[ORDER + 1] = {0, 1, 1, 2, 4, 9, 20, 48, 115};
  for (int n = 1; n <= ORDER; n++) CHECK_MSG(count[n] == known[n], "order %d: %d trees", n, count[n]);
  CHECK(nt == NT);
  CHECK(rk->stages == 13 && rk->q == 8 && rk->p == 5);
  for (int j = 0; j < s; j++) CHECK_MSG(rk->A[s * (s - 1) + j] == rk->b[j], "FSAL: A[12][%d] is not b[%d]", j, j);
  CHECK(rk->b[s - 1] == 0.0 && rk->e[s - 1] == 0.0 && rk->c[s - 1] == 1.0);
  for (int i = 0; i < s; i++) {
    double row = 0.0;
    for (int j = 0; j < s; j++) {
      row += rk->A[s * i + j];
      if (j >= i) CHECK_MSG(rk->A[s * i + j] == 0.0, "A[%d][%d] above the diagonal", i, j);
    }
    CHECK_MSG(fabs(row - rk->c[i]) <= 1e-14, "stage %d: row sum %.17g, c %.17g", i, row, rk->c[i]);
  }
  weights(rk, phi);
  double d[NS_RK_STAGES_MAX];
  for (int i = 0; i < s; i++) d[i] = rk->b[i] - rk->e[i];
  /* the published 30-digit decimals rounded to double: defects at round-off
   * (measured ≤ 4e-15); a wrong digit down to the 12th shows */
  double db = defect(rk->b, s, phi, 1, 8), dd = defect(d, s, phi, 1, 5), dd6 = defect(d, s, phi, 6, 6);
  printf("order conditions: b (order <= 8) %.2e, d (order <= 5) %.2e, d at order 6 %.2e\n", db, dd, dd6);
  CHECK_MSG(db <= 1e-13, "b: defect %.3e", db);
  CHECK_MSG(dd <= 1e-13, "d: defect %.3e", dd);
  CHECK_MSG(dd6 >= 1e-6, "d is of order 6 too? defect %.3e", dd6);
}

/* Σ (b_i − d_i) g(c_i h)/h-free: the error estimate of one step of y' = g(t) */
static double quadrature_estimate(const double* c, const double* b, const double* d, int s, double w)
{
  double e = 0.0;
  for (int i = 0; i < s; i++) e += (b[i] - d[i]) * cos(w * c[i]);
  return e;
}

static void test_time_dependent_estimate(SUNContext ctx)
{
  (void)ctx;
  const ns_rk_table* rk = ns_erk8_table();
  double d[NS_RK_STAGES_MAX];
  for (int i = 0; i < rk->stages; i++) d[i] = rk->b[i] - rk->e[i];
  ARKodeButcherTable F = ARKodeButcherTable_LoadERK(ARKODE_FEHLBERG_13_7_8);
  CHECK(F && F->d);
  for (double w = 0.5; w <= 4.0; w *= 2) {
    double e8 = quadrature_estimate(rk->c, rk->b, d, rk->stages, w);
    double ef = F ? quadrature_estimate(F->c, F->b, F->d, F->stages, w) : 0.0;
    printf("y' = cos(%g t), one unit step: estimate DP8(5) %.3e, Fehlberg 7(8) %.3e\n", w, e8, ef);
    CHECK_MSG(fabs(e8) >= 1e-9 * pow(w, 6), "DP8's estimate blind at w = %g: %.3e", w, e8);
    CHECK_MSG(fabs(ef) <= 1e-15, "Fehlberg's estimate not blind at w = %g: %.3e", w, ef);
  }
  ARKodeButcherTable_Free(F);
}

/* the limit cycle y' = (−y2 + y1 (1 − r²), y1 + y2 (1 − r²)): from (1, 0),
 * y = (cos t, sin t) */
static long ncycle; /* evaluations of cycle */

static int cycle(double t, N_Vector y, N_Vector yd, void* user)
{
  (void)t, (void)user;
  ncycle++;
  double* a = N_VGetArrayPointer(y);
  double* f = N_VGetArrayPointer(yd);
  double q = 1.0 - a[0] * a[0] - a[1] * a[1];
  f[0] = -a[1] + a[0] * q;
  f[1] = a[0] + a[1] * q;
  return 0;
}

static double fixed_step_error(SUNContext ctx, double h, long* steps)
{
  const ns_rk_table* rk = ns_erk8_table();
  double d[NS_RK_STAGES_MAX];
  for (int i = 0; i < rk->stages; i++) d[i] = rk->b[i] - rk->e[i];
  N_Vector y = N_VNew_Serial(2, ctx);
  N_VGetArrayPointer(y)[0] = 1.0, N_VGetArrayPointer(y)[1] = 0.0;
  void* mem = ERKStepCreate(cycle, 0.0, y, ctx);
  ARKodeButcherTable B =
      ARKodeButcherTable_Create(rk->stages, rk->q, rk->p, (double*)rk->c, (double*)rk->A, (double*)rk->b, d);
  CHECK(ERKStepSetTable(mem, B) == 0);
  CHECK(ERKStepSetFixedStep(mem, h) == 0);
  ERKStepSetStopTime(mem, 2.0);
  double t = 0.0;
  ncycle = 0;
  CHECK(ERKStepEvolve(mem, 2.0, y, &t, ARK_NORMAL) >= 0);
  ERKStepGetNumSteps(mem, steps);
  double* a = N_VGetArrayPointer(y);
  double err = hypot(a[0] - cos(2.0), a[1] - sin(2.0));
  ARKodeButcherTable_Free(B);
  ERKStepFree(&mem);
  N_VDestroy(y);
  return err;
}

static void test_convergence(SUNContext ctx)
{
  long s1, s2;
  double e1 = fixed_step_error(ctx, 0.2, &s1);
  long n1 = ncycle;
  double e2 = fixed_step_error(ctx, 0.1, &s2);
  /* first-same-as-last: 12 new evaluations a step (counted in cycle; ERKStep's
   * own counter counts stages it does not evaluate) */
  CHECK_MSG(ncycle - n1 == 12 * (s2 - s1), "%ld and %ld evaluations for %ld and %ld steps", n1, ncycle, s1, s2);
  double order = log2(e1 / e2);
  printf("fixed steps 0.2, 0.1 to t = 2: errors %.3e, %.3e, observed order %.2f\n", e1, e2, order);
  CHECK_MSG(order > 7.5 && order < 8.7, "observed order %.2f", order);
}

int main(void)
{
  SUNContext ctx;
  if (SUNContext_Create(NULL, &ctx)) return 1;
  test_order_conditions();
  test_time_dependent_estimate(ctx);
  test_convergence(ctx);
  SUNContext_Free(&ctx);
  return check_failures;
}
