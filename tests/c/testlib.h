/* testlib.h -- a minimal test harness for the libdisph C unit tests.
 *
 *   CHECK(cond, fmt, ...)  records a failure with file:line and the message,
 *                          then continues (fmt is mandatory, printf-style).
 *   TEST_SUMMARY(name)     prints "name: N checks, M failed" and evaluates to
 *                          the process exit code (0 iff nothing failed):
 *                          end main() with  return TEST_SUMMARY("test_x");
 *   rel_err(a, b, scale)   |a - b| / scale (scale 0 gives |a - b|).
 * Include it only from test_*.c files (each has its own main()).
 */
#ifndef DISPH_TESTLIB_H
#define DISPH_TESTLIB_H

#include <math.h>
#include <stdio.h>

static int testlib_checks = 0;
static int testlib_failed = 0;

#define CHECK(cond, ...)                                                         \
  do {                                                                           \
    testlib_checks++;                                                            \
    if (!(cond)) {                                                               \
      testlib_failed++;                                                          \
      fprintf(stderr, "%s:%d: FAILED (%s): ", __FILE__, __LINE__, #cond);        \
      fprintf(stderr, __VA_ARGS__);                                              \
      fputc('\n', stderr);                                                       \
      fflush(stderr);                                                            \
    }                                                                            \
  } while (0)

/* Evaluates to the exit status; prints one summary line. */
#define TEST_SUMMARY(name)                                                       \
  (printf("%s: %d checks, %d failed -> %s\n", (name), testlib_checks,            \
          testlib_failed, testlib_failed ? "FAIL" : "ok"),                       \
   fflush(stdout), testlib_failed ? 1 : 0)

static inline double rel_err(double a, double b, double scale) {
  const double d = fabs(a - b);
  return scale > 0.0 ? d / scale : d;
}

#endif
