/* bench_step.c -- `make bench`: the cost of a full disph_step per particle.
 *
 * Case fullstep_sod73728_<scheme>: 48 x 48 x 32 = 73,728 particles on a
 * lattice of spacing 1/32 in a 1.5 x 1.5 x 1 periodic box, positions
 * perturbed by +-0.05 spacing, rho = 1, P = 1 for z < 1/2 and 0.1 above,
 * gamma 5/3, cubic spline, 48 neighbours, grad-h, Balsara, alpha 0.8, a fixed
 * dt = 1e-3 (below every particle's own limit), every particle active, 128
 * steps; run 3 times, min and median reported, on 1 and 2 threads.
 * Case scaling_<side>: the same gas on cubic lattices of side^3 particles
 * (sides 32, 64, 128, 160 by default; 8 steps each, each step timed on its
 * own, min and median over the 8 reported), so that the growth of the cost
 * with N is visible.  With --memory SIDE the program runs one step at
 * SIDE^3 and prints the peak resident memory per particle (run it in its own
 * process: the peak is the process's).
 *   BENCH name=<case> n=<N> threads=<T> steps=<S> us_per_particle=<min us per
 *         particle-step> us_per_particle_median=<median>
 *   BENCH name=memory_<side> n=<N> bytes_per_particle=<peak RSS / N>
 * Usage: bench_step [--quick] | bench_step --memory SIDE */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "disph.h"

#include "bench_common.h"

typedef struct gas {
  size_t n;
  double *pos, *m, *u, *h;
  double L[3];
} gas;

/* nx x ny x nz lattice of spacing dx, perturbed, P = 1 / 0.1 below / above half height */
static gas make_gas(int nx, int ny, int nz, double dx) {
  gas g;
  g.n = (size_t)nx * ny * nz;
  g.pos = malloc(3 * g.n * sizeof(double));
  g.m = malloc(g.n * sizeof(double)), g.u = malloc(g.n * sizeof(double));
  g.h = malloc(g.n * sizeof(double));
  g.L[0] = nx * dx, g.L[1] = ny * dx, g.L[2] = nz * dx;
  unsigned long long seed = 2024;
  size_t p = 0;
  const double h0 = 0.5 * cbrt(3.0 * 48.0 / (4.0 * M_PI)) * dx;
  for (int i = 0; i < nx; i++)
    for (int j = 0; j < ny; j++)
      for (int k = 0; k < nz; k++, p++) {
        const int ijk[3] = {i, j, k};
        for (int d = 0; d < 3; d++) {
          double x = (ijk[d] + 0.5 + 0.1 * (urand(&seed) - 0.5)) * dx;
          if (x >= g.L[d]) x -= g.L[d];
          if (x < 0) x += g.L[d];
          g.pos[3 * p + d] = x;
        }
        g.m[p] = dx * dx * dx; /* rho = 1 */
        const double P = g.pos[3 * p + 2] < 0.5 * g.L[2] ? 1.0 : 0.1;
        g.u[p] = P / ((5.0 / 3.0 - 1.0) * 1.0);
        g.h[p] = h0;
      }
  return g;
}

static disph_ctx *make_ctx(const gas *g, int scheme, int threads) {
  disph_ctx *ctx = disph_ctx_create();
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_DIM, 3));
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_SCHEME, scheme));
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_GRADH, 1));
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_KERNEL, DISPH_KERNEL_CUBIC));
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_NGB, 48));
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_GAMMA, 5.0 / 3.0));
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_AV_BALSARA, 1));
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_AV_ALPHA, 0.8));
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_NUM_THREADS, threads));
  for (int d = 0; d < 3; d++) {
    CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_PERIODIC_X + d, 1));
    CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_BOX_MIN_X + d, 0.0));
    CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_BOX_MAX_X + d, g->L[d]));
  }
  CHECK(disph_set_particles(ctx, g->n, g->pos, NULL, g->m, g->u, g->h));
  return ctx;
}

/* seconds per step of `steps` steps at dt = 1e-3 (after a first evaluation);
 * with per, also the time of each step */
static double time_steps(const gas *g, int scheme, int threads, int steps, double *per) {
  disph_ctx *ctx = make_ctx(g, scheme, threads);
  CHECK(disph_compute_density(ctx));
  CHECK(disph_compute_forces(ctx));
  double dt = 0;
  const double t0 = now();
  for (int s = 0; s < steps; s++) {
    const double ts = now();
    CHECK(disph_step(ctx, 1e-3, &dt));
    if (per) per[s] = now() - ts;
    if (dt != 1e-3) {
      fprintf(stderr, "bench_step: dt = %g, not the fixed 1e-3\n", dt);
      exit(1);
    }
  }
  const double t = (now() - t0) / steps;
  disph_ctx_free(ctx);
  return t;
}

static int cmp(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* sort t[0..n) and return its median (the mean of the middle two for even n) */
static double sort_median(double *t, int n) {
  qsort(t, (size_t)n, sizeof t[0], cmp);
  return 0.5 * (t[(n - 1) / 2] + t[n / 2]);
}

int main(int argc, char **argv) {
  printf("# %s\n", disph_build_info()); /* which loops ran (the simd field) */
  if (argc > 2 && !strcmp(argv[1], "--memory")) {
    const int side = atoi(argv[2]);
    gas g = make_gas(side, side, side, 1.0 / side);
    disph_ctx *ctx = make_ctx(&g, DISPH_SCHEME_DISPH, 0);
    free(g.pos), free(g.m), free(g.u), free(g.h); /* the library holds its own copy */
    CHECK(disph_step(ctx, 1e-3, NULL));
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    printf("BENCH name=memory_%d n=%zu bytes_per_particle=%.0f\n", side, g.n,
           1024.0 * (double)ru.ru_maxrss / (double)g.n);
    disph_ctx_free(ctx);
    return 0;
  }
  const int quick = argc > 1 && !strcmp(argv[1], "--quick");
  gas g = make_gas(48, 48, 32, 1.0 / 32);
  const int schemes[2] = {DISPH_SCHEME_DISPH, DISPH_SCHEME_SSPH};
  const int steps = quick ? 8 : 128, reps = quick ? 1 : 3;
  for (int s = 0; s < 2; s++)
    for (int threads = 1; threads <= 2; threads++) {
      double t[3];
      for (int r = 0; r < reps; r++) t[r] = time_steps(&g, schemes[s], threads, steps, NULL);
      const double med = sort_median(t, reps);
      printf("BENCH name=fullstep_sod73728_%s n=%zu threads=%d steps=%d us_per_particle=%.3f "
             "us_per_particle_median=%.3f\n",
             disph_scheme_name(schemes[s]), g.n, threads, steps, 1e6 * t[0] / g.n,
             1e6 * med / g.n);
      fflush(stdout);
    }
  free(g.pos), free(g.m), free(g.u), free(g.h);
  const int sides[4] = {32, 64, 128, 160};
  for (int i = 0; i < (quick ? 1 : 4); i++) {
    gas c = make_gas(sides[i], sides[i], sides[i], 1.0 / sides[i]);
    const int ns = quick ? 2 : 8;
    double per[8];
    time_steps(&c, DISPH_SCHEME_DISPH, 1, ns, per);
    const double med = sort_median(per, ns);
    printf("BENCH name=scaling_%d n=%zu threads=1 steps=%d us_per_particle=%.3f "
           "us_per_particle_median=%.3f\n",
           sides[i], c.n, ns, 1e6 * per[0] / c.n, 1e6 * med / c.n);
    fflush(stdout);
    free(c.pos), free(c.m), free(c.u), free(c.h);
  }
  return 0;
}
