/* bench_common.h -- what both benchmarks use: a monotonic clock, a small
 * deterministic random generator (the lattice perturbations) and CHECK, which
 * stops the program with the library's message when a call fails (it names
 * the context `ctx` of the calling scope). */
#ifndef BENCH_COMMON_H
#define BENCH_COMMON_H

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "disph.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static inline double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static inline double urand(unsigned long long *s) {
  *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(*s >> 11) / 9007199254740992.0;
}

#define CHECK(x)                                                                         \
  do {                                                                                   \
    int rc_ = (x);                                                                       \
    if (rc_) {                                                                           \
      fprintf(stderr, "%s failed: %s (%s)\n", #x, disph_status_string(rc_),              \
              disph_ctx_last_error(ctx));                                                \
      exit(1);                                                                           \
    }                                                                                    \
  } while (0)

#endif
