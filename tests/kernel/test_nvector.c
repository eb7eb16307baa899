/* The kernel's vector arithmetic (nvector.c) against SUNDIALS' serial
 * N_Vector: every replaced operation, on random vectors of several lengths
 * and magnitudes, with the coefficients of each special case the serial code
 * distinguishes (1, −1, a = b, a = −b, others) and each aliasing of the
 * output with an input, gives bit for bit the serial result (memcmp of
 * every vector written and of every scalar returned). */
#include <nvector/nvector_serial.h>
#include <stdlib.h>
#include <string.h>
#include <sundials/sundials_context.h>

#include "check.h"
#include "ns_nvector.h"

#define NV 6 /* vectors per family */

typedef struct family {
  N_Vector v[NV];
} family;

static unsigned long long rng = 88172645463325252ULL;
static double uniform(void)
{
  rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
  return (double)(rng >> 11) / 9007199254740992.0;
}

/* values over 20 decades, both signs, a few exact zeros (N_VInvTest, masks) */
static void fill(family* f, family* g, sunindextype n)
{
  for (int k = 0; k < NV; k++) {
    double* a = N_VGetArrayPointer(f->v[k]);
    for (sunindextype i = 0; i < n; i++) {
      double u = uniform();
      a[i] = u < 0.05 ? 0.0 : (u < 0.5 ? -1 : 1) * pow(10.0, 20 * uniform() - 12);
    }
    memcpy(N_VGetArrayPointer(g->v[k]), a, (size_t)n * sizeof(double));
  }
}

/* operation op with coefficients a, b on family f (alias: which output
 * aliases which input); returns a scalar result or 0 */
static double run(int op, double a, double b, int alias, family* f)
{
  N_Vector* v = f->v;
  N_Vector z = alias == 1 ? v[0] : alias == 2 ? v[1] : v[2];
  double c[5] = {a, b, 0.25, -3.0, 1.0}, r[5] = {0, 0, 0, 0, 0};
  switch (op) {
  case 0:
    N_VLinearSum(a, v[0], b, v[1], z);
    return 0;
  case 1:
    N_VConst(a, v[2]);
    return 0;
  case 2:
    N_VProd(v[0], v[1], z);
    return 0;
  case 3:
    N_VDiv(v[0], v[1], z);
    return 0;
  case 4:
    N_VScale(a, v[0], alias ? v[0] : v[2]);
    return 0;
  case 5:
    N_VAbs(v[0], z);
    return 0;
  case 6:
    N_VInv(v[0], alias ? v[0] : v[2]);
    return 0;
  case 7:
    N_VAddConst(v[0], a, z);
    return 0;
  case 8:
    return N_VDotProd(v[0], v[1]);
  case 9:
    return N_VMaxNorm(v[0]);
  case 10:
    return N_VWrmsNorm(v[0], v[1]);
  case 11:
    return N_VWrmsNormMask(v[0], v[1], v[3]);
  case 12:
    return N_VMin(v[0]);
  case 13:
    N_VCompare(fabs(a), v[0], z);
    return 0;
  case 14:
    return N_VInvTest(v[0], v[2]);
  case 15: { /* 1 to 5 terms, z may be the first */
    int nv = 1 + alias % 5;
    N_Vector X[5] = {alias >= 5 ? v[2] : v[0], v[1], v[3], v[4], v[5]};
    N_VLinearCombination(nv, c, X, v[2]);
    return 0;
  }
  case 16: { /* Z = Y, or distinct */
    int nv = 1 + alias % 3;
    N_Vector Y[3] = {v[1], v[3], v[4]}, Z[3] = {v[2], v[5], v[0]};
    N_VScaleAddMulti(nv, c, v[0], Y, alias >= 3 ? Y : Z);
    return 0;
  }
  case 17: {
    N_Vector Y[3] = {v[1], v[3], v[4]};
    N_VDotProdMulti(1 + alias % 3, v[0], Y, r);
    return r[0] + 2 * r[1] + 4 * r[2];
  }
  case 18: {
    N_Vector X[3] = {v[0], v[1], v[3]}, W[3] = {v[1], v[4], v[5]};
    N_VWrmsNormVectorArray(1 + alias % 3, X, W, r);
    return r[0] + 2 * r[1] + 4 * r[2];
  }
  case 19: {
    N_Vector X[3] = {v[0], v[1], v[3]}, W[3] = {v[1], v[4], v[5]};
    N_VWrmsNormMaskVectorArray(1 + alias % 3, X, W, v[2], r);
    return r[0] + 2 * r[1] + 4 * r[2];
  }
  case 20: {
    N_Vector Z[3] = {v[2], v[4], v[5]};
    N_VConstVectorArray(1 + alias % 3, a, Z);
    return 0;
  }
  case 21: {
    N_Vector X[3] = {v[0], v[1], v[3]}, Z[3] = {v[2], v[4], v[5]};
    N_VScaleVectorArray(1 + alias % 3, c, X, alias >= 3 ? X : Z);
    return 0;
  }
  }
  return 0;
}
#define NOPS 22

int main(void)
{
  SUNContext ctx;
  CHECK(SUNContext_Create(NULL, &ctx) == 0);
  static const sunindextype lengths[] = {1, 2, 7, 36, 101};
  /* the coefficient pairs the serial code tells apart */
  static const double ab[][2] = {{1, 1},  {1, -1}, {-1, 1},     {1, 0.3},    {0.3, 1},  {-1, 0.3}, {0.3, -1},
                                 {2, 2},  {2, -2}, {0.7, -0.2}, {0, 0.5},    {0.5, 0},  {-1, -1},  {0, 0},
                                 {-2, 2}, {1, 0},  {0, 1},      {1e-300, 3}, {-0.0, 1}, {1, -0.0}};
  const int nab = (int)(sizeof ab / sizeof ab[0]);
  long compared = 0;
  for (size_t L = 0; L < sizeof lengths / sizeof lengths[0]; L++) {
    sunindextype n = lengths[L];
    family ref, own;
    for (int k = 0; k < NV; k++) {
      ref.v[k] = N_VNew_Serial(n, ctx);
      own.v[k] = N_VNew_Serial(n, ctx);
      N_VEnableFusedOps_Serial(ref.v[k], SUNTRUE);
      N_VEnableFusedOps_Serial(own.v[k], SUNTRUE);
      ns_nvector_fast_ops(own.v[k]);
    }
    /* the ops really are the kernel's (the test compares two implementations) */
    CHECK(own.v[0]->ops->nvlinearsum != ref.v[0]->ops->nvlinearsum);
    for (int op = 0; op < NOPS; op++)
      for (int k = 0; k < nab; k++)
        for (int alias = 0; alias < 10; alias++) {
          fill(&ref, &own, n);
          double sr = run(op, ab[k][0], ab[k][1], alias, &ref);
          double so = run(op, ab[k][0], ab[k][1], alias, &own);
          CHECK_MSG(memcmp(&sr, &so, sizeof sr) == 0, "op %d, n %ld, a %g, b %g, alias %d: %.17g against %.17g", op,
                    (long)n, ab[k][0], ab[k][1], alias, so, sr);
          for (int j = 0; j < NV; j++)
            CHECK_MSG(
                memcmp(N_VGetArrayPointer(ref.v[j]), N_VGetArrayPointer(own.v[j]), (size_t)n * sizeof(double)) == 0,
                "op %d, n %ld, a %g, b %g, alias %d: vector %d differs", op, (long)n, ab[k][0], ab[k][1], alias, j);
          compared++;
        }
    for (int k = 0; k < NV; k++) N_VDestroy(ref.v[k]), N_VDestroy(own.v[k]);
  }
  CHECK(compared == (long)(sizeof lengths / sizeof lengths[0]) * NOPS * nab * 10);
  SUNContext_Free(&ctx);
  CHECK_DONE();
}
