/* A tiny assertion kit for the kernel tests: failures are counted and the
 * test's exit status is their number. */
#ifndef NS_TEST_CHECK_H
#define NS_TEST_CHECK_H

#include <math.h>
#include <stdio.h>

static int check_failures;

#define CHECK(cond)                                                                                                    \
  do {                                                                                                                 \
    if (!(cond)) {                                                                                                     \
      fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);                                         \
      check_failures++;                                                                                                \
    }                                                                                                                  \
  } while (0)

/* like CHECK, with a printf-style message after the condition */
#define CHECK_MSG(cond, ...)                                                                                           \
  do {                                                                                                                 \
    if (!(cond)) {                                                                                                     \
      fprintf(stderr, "%s:%d: CHECK failed: %s: ", __FILE__, __LINE__, #cond);                                         \
      fprintf(stderr, __VA_ARGS__);                                                                                    \
      fputc('\n', stderr);                                                                                             \
      check_failures++;                                                                                                \
    }                                                                                                                  \
  } while (0)

/* |x − y| ≤ tol */
#define CHECK_NEAR(x, y, tol)                                                                                          \
  do {                                                                                                                 \
    double x_ = (x), y_ = (y), t_ = (tol);                                                                             \
    if (!(fabs(x_ - y_) <= t_)) {                                                                                      \
      fprintf(stderr, "%s:%d: CHECK_NEAR failed: %s = %.17g, %s = %.17g, tol %g\n", __FILE__, __LINE__, #x, x_, #y,    \
              y_, t_);                                                                                                 \
      check_failures++;                                                                                                \
    }                                                                                                                  \
  } while (0)

/* |x − y| ≤ rel·|y| */
#define CHECK_REL(x, y, rel) CHECK_NEAR(x, y, (rel)*fabs((double)(y)))

/* reports the number of failed checks on stderr and returns the exit status */
#define CHECK_DONE()                                                                                                   \
  do {                                                                                                                 \
    if (check_failures) fprintf(stderr, "%d check(s) failed\n", check_failures);                                       \
    return check_failures ? 1 : 0;                                                                                     \
  } while (0)

#endif
