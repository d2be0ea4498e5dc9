/* bench_eval.c -- `make bench`: time one full evaluation (cells, h solve,
 * density, forces) of DISPH with grad-h and Balsara viscosity on a perturbed
 * lattice in a 3D periodic unit box, cubic spline, N_ngb = 48 (SWIFT's default
 * eta = 1.2348 gives 48 by the same weighted definition), on 1 and 2 threads.
 * h from the number density (the default, DISPH_H_WEIGHT_NUMBER) and, as
 * case "..._hscheme", from the U-weighted constraint.
 * Prints one machine-readable line per case:
 *   BENCH name=<case> n=<N> threads=<T> us_per_particle=<us> ngb=<mean neighbours>
 * Usage: bench_eval [max_side]   (default 128; sides 32, 64, 128). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "disph.h"

#include "bench_common.h"

int main(int argc, char **argv) {
  printf("# %s\n", disph_build_info()); /* which loops ran (the simd field) */
  int maxside = argc > 1 ? atoi(argv[1]) : 128;
  for (int side = 32; side <= maxside; side *= 2) {
    const size_t n = (size_t)side * side * side;
    double *pos = malloc(3 * n * sizeof *pos), *vel = malloc(3 * n * sizeof *vel);
    double *m = malloc(n * sizeof *m), *u = malloc(n * sizeof *u), *h = malloc(n * sizeof *h);
    double *nngb = malloc(n * sizeof *nngb);
    const double dx = 1.0 / side, ngb = 48.0;
    const double h0 = 0.5 * cbrt(3.0 * ngb / (4.0 * M_PI)) * dx;
    unsigned long long seed = 12345;
    size_t p = 0;
    for (int i = 0; i < side; i++)
      for (int j = 0; j < side; j++)
        for (int k = 0; k < side; k++, p++) {
          const int ijk[3] = {i, j, k};
          for (int d = 0; d < 3; d++) {
            double x = (ijk[d] + 0.5 + 0.2 * (urand(&seed) - 0.5)) * dx;
            pos[3 * p + d] = x;
            vel[3 * p + d] = 0.05 * (urand(&seed) - 0.5);
          }
          m[p] = 1.0 / n;
          u[p] = 1.0 + 0.1 * urand(&seed);
          h[p] = h0;
        }
    for (int run = 0; run < 4; run++) {
      const int threads = 1 + run % 2, hw = run / 2 ? DISPH_H_WEIGHT_SCHEME : DISPH_H_WEIGHT_NUMBER;
      disph_ctx *ctx = disph_ctx_create();
      CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_H_WEIGHT, hw));
      CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_DIM, 3));
      CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_SCHEME, DISPH_SCHEME_DISPH));
      CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_GRADH, 1));
      CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_KERNEL, DISPH_KERNEL_CUBIC));
      CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_NGB, ngb));
      CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_AV_BALSARA, 1));
      CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_NUM_THREADS, threads));
      for (int d = 0; d < 3; d++) CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_PERIODIC_X + d, 1));
      const int reps = side <= 32 ? 5 : (side <= 64 ? 3 : 1);
      double best = INFINITY;
      for (int r = 0; r < reps; r++) {
        const double t0 = now();
        CHECK(disph_set_particles(ctx, n, pos, vel, m, u, h));
        CHECK(disph_compute_density(ctx));
        CHECK(disph_compute_forces(ctx));
        const double t = now() - t0;
        if (t < best) best = t;
      }
      CHECK(disph_get_field(ctx, DISPH_FIELD_NNGB, n, nngb));
      double s = 0;
      for (size_t i = 0; i < n; i++) s += nngb[i];
      printf("BENCH name=disph_gradh_balsara_cubic%s n=%zu threads=%d us_per_particle=%.3f "
             "ngb=%.2f\n",
             hw == DISPH_H_WEIGHT_SCHEME ? "_hscheme" : "", n, threads, 1e6 * best / n, s / n);
      fflush(stdout);
      disph_ctx_free(ctx);
    }
    free(pos), free(vel), free(m), free(u), free(h), free(nngb);
  }
  return 0;
}
