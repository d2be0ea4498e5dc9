/* test_cells.c -- the library's neighbour search (linked cells, minimum image)
 * against the O(N^2) brute force.
 *
 * The library exposes no neighbour lists, so the sets are compared through
 * what they produce: after disph_compute_density/forces, h is read back and
 * the brute force evaluates, with that h, the neighbour count NNGB and every
 * density- and force-pass sum.  Identical counts and sums equal to round-off
 * (1e-12 of the sum of |terms|) mean identical neighbour sets.  Each case also
 * checks that the returned h solves C_D (2h)^D S / w = N_ngb to the tolerance.
 *
 * Cases: random, lattice and perturbed lattice in 1D/2D/3D; open boxes (with
 * particles far outside [BOX_MIN, BOX_MAX)), periodic boxes not starting at
 * 0, mixed periodicity, anisotropic boxes; lattice points exactly on cell
 * edges and on BOX_MIN, a particle just below BOX_MAX; h spread over two
 * orders of magnitude (1D/2D number-density contrasts of 100 / 10^4, a 3D
 * 1:1000 contrast, and 3D masses spread over 10^6); garbage in the unused
 * vector components; every kernel and scheme, AV with Balsara, external g;
 * and an h solve whose roots lie just below the periodic limit 2h < L/2.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/kernel.h"
#include "testlib.h"
#include "testutil.h"

static const double TOL = 1e-12;

static void run_case(const char *label, const bf_params *p, const tu_set *s, double h_tol) {
  disph_ctx *ctx = disph_ctx_create();
  CHECK(ctx != NULL, "%s: ctx_create", label);
  if (!ctx) return;
  if (h_tol > 0) CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_H_TOL, h_tol) == 0, "%s: H_TOL", label);
  double tol_used = 0;
  disph_ctx_get_param(ctx, DISPH_PARAM_H_TOL, &tol_used);
  const tu_cmp c = tu_compare(ctx, p, s, tol_used);
  CHECK(c.rc == 0, "%s: library call failed (%d)", label, c.rc);
  if (c.rc == 0) {
    tu_cmp_print(label, &c);
    CHECK(c.nngb_bad == 0, "%s: %zu particles with a different neighbour count", label, c.nngb_bad);
    CHECK(c.rho <= TOL && c.q <= TOL && c.P <= TOL && c.cs <= TOL,
          "%s: density fields differ: rho %.2e q %.2e P %.2e cs %.2e", label, c.rho, c.q, c.P,
          c.cs);
    CHECK(c.f <= TOL, "%s: grad-h factor differs by %.2e", label, c.f);
    CHECK(c.acc <= TOL, "%s: acceleration differs by %.2e", label, c.acc);
    CHECK(c.dudt <= TOL, "%s: du/dt differs by %.2e", label, c.dudt);
    CHECK(c.vsig <= TOL && c.dt <= TOL, "%s: vsig %.2e dt %.2e", label, c.vsig, c.dt);
    CHECK(c.balsara <= TOL && c.divv <= TOL && c.curl <= TOL,
          "%s: balsara %.2e divv %.2e curl %.2e", label, c.balsara, c.divv, c.curl);
    /* the h equation: |F/N - 1| <= (D/|f|) H_TOL, with a factor 2 margin */
    CHECK(c.constraint_norm <= 2.0, "%s: h equation residual %.3e = %.2f x (D/f) H_TOL", label,
          c.constraint, c.constraint_norm);
  }
  disph_ctx_free(ctx);
}

/* largest root over all particles of C_D (2h)^D S(h) / w = N_ngb, by bisection
 * on (0, hlim) with the brute-force sums (hlim if some root lies above it) */
static double max_root_h(const bf_params *p, const tu_set *s, double hlim) {
  disph_kernel_def k;
  disph_kernel_init(&k, p->kernel, p->dim);
  const double N = p->ngb > 0 ? p->ngb : disph_kernel_default_ngb(p->kernel, p->dim);
  const double CD = p->dim == 1 ? 2.0 : p->dim == 2 ? 3.14159265358979323846 : 4.18879020478639098;
  double hmax = 0;
  for (size_t i = 0; i < s->n; i++) {
    const double wi = p->scheme == DISPH_SCHEME_DISPH ? s->mass[i] * s->u[i] : s->mass[i];
    double a = 0, b = hlim;
    for (int it = 0; it < 50; it++) {
      const double h = 0.5 * (a + b);
      double S = 0;
      for (size_t j = 0; j < s->n; j++) {
        double dx[3], W;
        const double r = bf_sep(p, s->pos + 3 * i, s->pos + 3 * j, dx);
        disph_kernel_eval(&k, r, h, &W, NULL, NULL);
        S += (p->scheme == DISPH_SCHEME_DISPH ? s->mass[j] * s->u[j] : s->mass[j]) * W;
      }
      if (CD * pow(2 * h, p->dim) * S / wi < N) a = h;
      else b = h;
    }
    if (b > hmax) hmax = b;
  }
  return hmax;
}

/* uniform random positions in [lo, lo + L) on the first dim axes */
static void fill_random(tu_set *s, int dim, const double lo[3], const double L[3], tu_rng *rng) {
  for (size_t i = 0; i < s->n; i++)
    for (int d = 0; d < dim; d++) s->pos[3 * i + d] = lo[d] + L[d] * tu_uniform(rng);
}

/* mass, u, velocities and an initial h guess */
static void fill_state(tu_set *s, const bf_params *p, double mass_spread, double u_spread,
                       double vamp, tu_rng *rng) {
  const double a = tu_spacing(p, s->n);
  for (size_t i = 0; i < s->n; i++) {
    s->mass[i] = pow(mass_spread, tu_uniform(rng)) / (double)s->n;
    s->u[i] = pow(u_spread, tu_uniform(rng));
    for (int d = 0; d < 3; d++) s->vel[3 * i + d] = vamp * (2.0 * tu_uniform(rng) - 1.0);
    s->h[i] = 1.3 * a;
  }
}

/* garbage in the vector components a dim < 3 run must ignore */
static void fill_unused(tu_set *s, int dim, tu_rng *rng) {
  for (size_t i = 0; i < s->n; i++)
    for (int d = dim; d < 3; d++) {
      s->pos[3 * i + d] = 1e3 * (tu_uniform(rng) - 0.5);
      s->vel[3 * i + d] = 1e3 * (tu_uniform(rng) - 0.5);
    }
}

static void set_box(bf_params *p, double lo, double hi, int periodic) {
  for (int d = 0; d < 3; d++) {
    p->box_min[d] = lo;
    p->box_max[d] = hi;
    p->periodic[d] = d < p->dim ? periodic : 0;
  }
}

int main(void) {
  tu_rng rng;
  tu_rng_seed(&rng, 2024);
  char label[128];

  /* ---- 1D ---------------------------------------------------------------- */
  {
    /* random, open box, particles outside [0, 1): open axes ignore the box */
    bf_params p;
    bf_params_default(&p);
    p.dim = 1;
    p.scheme = DISPH_SCHEME_SSPH;
    tu_set s;
    tu_set_alloc(&s, 400);
    const double lo[3] = {-3.0, 0, 0}, L[3] = {8.0, 0, 0};
    fill_random(&s, 1, lo, L, &rng);
    fill_state(&s, &p, 10.0, 3.0, 1.0, &rng);
    for (size_t i = 0; i < s.n; i++) s.h[i] = 8.0 / s.n * 1.3;
    fill_unused(&s, 1, &rng);
    run_case("1D random open ssph cubic", &p, &s, 0);
    p.scheme = DISPH_SCHEME_DISPH;
    p.kernel = DISPH_KERNEL_WENDLAND_C4;
    run_case("1D random open disph c4", &p, &s, 0);
    tu_set_free(&s);
  }
  {
    /* exact lattice in the periodic box [-0.5, 0.5), points on BOX_MIN */
    bf_params p;
    bf_params_default(&p);
    p.dim = 1;
    set_box(&p, -0.5, 0.5, 1);
    tu_set s;
    tu_set_alloc(&s, 256);
    const int ns[3] = {256, 1, 1};
    const double lo[3] = {-0.5, 0, 0}, sp[3] = {1.0 / 256, 0, 0};
    tu_lattice(s.pos, 1, ns, lo, sp);
    fill_state(&s, &p, 1.0, 1.0, 0.3, &rng);
    run_case("1D lattice periodic [-.5,.5) disph", &p, &s, 0);
    p.gradh = 0;
    p.kernel = DISPH_KERNEL_WENDLAND_C6;
    run_case("1D lattice periodic wendland_c6 no-gradh", &p, &s, 0);
    tu_set_free(&s);
  }
  {
    /* number-density contrast 100 (h ratio 100), periodic [2, 6) */
    bf_params p;
    bf_params_default(&p);
    p.dim = 1;
    set_box(&p, 2.0, 6.0, 1);
    /* sparse: spacing 0.04 on [2, 6) except [5.24, 5.36); dense: 200 at
     * spacing 0.0004 on [5.26, 5.34) */
    tu_set s;
    tu_set_alloc(&s, 96 + 200);
    size_t k = 0;
    for (int i = 0; i < 100; i++) {
      const double x = 2.0 + i * 0.04;
      if (x > 5.23 && x < 5.37) continue;
      s.pos[3 * k++] = x;
    }
    const size_t nsp = k;
    for (int i = 0; i < 200; i++) s.pos[3 * k++] = 5.26 + i * 0.0004;
    CHECK(k == s.n, "1D contrast set has %zu particles, expected %zu", k, s.n);
    fill_state(&s, &p, 1.0, 2.0, 0.5, &rng);
    for (size_t i = 0; i < s.n; i++) s.mass[i] = 1.0;
    for (size_t i = 0; i < s.n; i++) s.h[i] = i < nsp ? 0.05 : 0.0005;
    for (int sc = 0; sc < 2; sc++) {
      p.scheme = sc;
      snprintf(label, sizeof label, "1D contrast 100 periodic [2,6) %s", disph_scheme_name(sc));
      run_case(label, &p, &s, 0);
    }
    tu_set_free(&s);
  }

  /* ---- 2D ---------------------------------------------------------------- */
  {
    /* random in the periodic box [-0.5, 0.5)^2, one particle just below BOX_MAX
     * and one exactly on BOX_MIN; garbage in z */
    bf_params p;
    bf_params_default(&p);
    p.dim = 2;
    set_box(&p, -0.5, 0.5, 1);
    tu_set s;
    tu_set_alloc(&s, 2000);
    const double lo[3] = {-0.5, -0.5, 0}, L[3] = {1, 1, 0};
    fill_random(&s, 2, lo, L, &rng);
    s.pos[0] = nextafter(0.5, 0.0);
    s.pos[1] = 0.1;
    s.pos[3] = -0.2;
    s.pos[4] = -0.5;
    s.pos[6] = -0.5;
    s.pos[7] = nextafter(0.5, 0.0);
    fill_state(&s, &p, 100.0, 10.0, 1.0, &rng);
    fill_unused(&s, 2, &rng);
    p.balsara = 1;
    run_case("2D random periodic disph balsara", &p, &s, 0);
    p.scheme = DISPH_SCHEME_SSPH;
    p.kernel = DISPH_KERNEL_WENDLAND_C2;
    p.ext_acc[0] = 0.3;
    p.ext_acc[1] = -1.0;
    p.ext_acc[2] = 7.0; /* z ignored in 2D */
    run_case("2D random periodic ssph c2 balsara ext-g", &p, &s, 0);
    tu_set_free(&s);
  }
  {
    /* exact lattice 32 x 32 in [-0.5, 0.5)^2: points on cell edges */
    bf_params p;
    bf_params_default(&p);
    p.dim = 2;
    set_box(&p, -0.5, 0.5, 1);
    tu_set s;
    tu_set_alloc(&s, 32 * 32);
    const int ns[3] = {32, 32, 1};
    const double lo[3] = {-0.5, -0.5, 0}, sp[3] = {1.0 / 32, 1.0 / 32, 0};
    tu_lattice(s.pos, 2, ns, lo, sp);
    fill_state(&s, &p, 1.0, 4.0, 0.2, &rng);
    run_case("2D lattice periodic disph", &p, &s, 0);
    p.scheme = DISPH_SCHEME_SSPH;
    p.kernel = DISPH_KERNEL_WENDLAND_C4;
    p.ngb = 33.0;
    run_case("2D lattice periodic ssph c4 ngb=33", &p, &s, 0);
    tu_set_free(&s);
  }
  {
    /* perturbed lattice, periodic in x only, anisotropic box [0,2) x open y */
    bf_params p;
    bf_params_default(&p);
    p.dim = 2;
    p.box_min[0] = 0.0;
    p.box_max[0] = 2.0;
    p.periodic[0] = 1;
    tu_set s;
    tu_set_alloc(&s, 64 * 20);
    const int ns[3] = {64, 20, 1};
    const double lo[3] = {0.0, -7.0, 0}, sp[3] = {2.0 / 64, 2.0 / 64, 0};
    tu_lattice(s.pos, 2, ns, lo, sp);
    bf_params pb = p; /* spacing of the lattice for the perturbation */
    pb.box_min[1] = -7.0;
    pb.box_max[1] = -7.0 + 20 * (2.0 / 64);
    tu_perturb(s.pos, s.n, &pb, 0.3, &rng);
    fill_state(&s, &pb, 5.0, 5.0, 1.0, &rng);
    p.balsara = 1;
    run_case("2D perturbed, periodic x / open y, disph", &p, &s, 0);
    p.gradh = 0;
    p.kernel = DISPH_KERNEL_WENDLAND_C6;
    run_case("2D perturbed, periodic x / open y, c6 nogradh", &p, &s, 0);
    tu_set_free(&s);
  }
  {
    /* number-density contrast 10^4 (h ratio 100): a 40 x 40 patch of spacing
     * a/100 inside one cell of a 20 x 20 lattice of spacing a = 0.05, open */
    bf_params p;
    bf_params_default(&p);
    p.dim = 2;
    const int nsp = 20, nde = 40;
    const double a = 0.05;
    tu_set s;
    tu_set_alloc(&s, (size_t)(nsp * nsp + nde * nde));
    const int n1[3] = {nsp, nsp, 1}, n2[3] = {nde, nde, 1};
    const double lo1[3] = {0, 0, 0}, sp1[3] = {a, a, 0};
    const double lo2[3] = {0.5 * nsp * a + 0.3 * a, 0.5 * nsp * a + 0.3 * a, 0},
                 sp2[3] = {a / 100, a / 100, 0};
    size_t k = tu_lattice(s.pos, 2, n1, lo1, sp1);
    tu_lattice(s.pos + 3 * k, 2, n2, lo2, sp2);
    fill_state(&s, &p, 1.0, 1.0, 0.1, &rng);
    for (size_t i = 0; i < s.n; i++) {
      s.mass[i] = 1.0;
      s.h[i] = i < k ? 0.7 * a : 0.7 * a / 100;
    }
    for (int sc = 0; sc < 2; sc++) {
      p.scheme = sc;
      snprintf(label, sizeof label, "2D contrast 1e4 (h ratio 100) %s", disph_scheme_name(sc));
      run_case(label, &p, &s, 0);
    }
    tu_set_free(&s);
  }

  /* ---- 3D ---------------------------------------------------------------- */
  {
    /* random, open, coordinates around [-2, 1) */
    bf_params p;
    bf_params_default(&p);
    tu_set s;
    tu_set_alloc(&s, 3000);
    const double lo[3] = {-2, -2, -2}, L[3] = {3, 3, 3};
    fill_random(&s, 3, lo, L, &rng);
    fill_state(&s, &p, 30.0, 10.0, 1.0, &rng);
    for (size_t i = 0; i < s.n; i++) s.h[i] = 1.3 * 3.0 / cbrt((double)s.n);
    p.balsara = 1;
    run_case("3D random open disph balsara", &p, &s, 0);
    p.scheme = DISPH_SCHEME_SSPH;
    p.gradh = 0;
    run_case("3D random open ssph nogradh balsara", &p, &s, 0);
    p.kernel = DISPH_KERNEL_WENDLAND_C2;
    p.gradh = 1;
    p.balsara = 0;
    run_case("3D random open ssph c2", &p, &s, 1e-12);
    tu_set_free(&s);
  }
  {
    /* exact lattice 16^3 in [-0.5, 0.5)^3 */
    bf_params p;
    bf_params_default(&p);
    set_box(&p, -0.5, 0.5, 1);
    const int m = 16;
    tu_set s;
    tu_set_alloc(&s, (size_t)m * m * m);
    const int ns[3] = {m, m, m};
    const double lo[3] = {-0.5, -0.5, -0.5}, sp[3] = {1.0 / m, 1.0 / m, 1.0 / m};
    tu_lattice(s.pos, 3, ns, lo, sp);
    fill_state(&s, &p, 1.0, 3.0, 0.5, &rng);
    run_case("3D lattice periodic disph", &p, &s, 0);
    p.kernel = DISPH_KERNEL_WENDLAND_C2;
    p.scheme = DISPH_SCHEME_SSPH;
    run_case("3D lattice periodic ssph c2", &p, &s, 0);
    tu_set_free(&s);
  }
  {
    /* perturbed lattice in the anisotropic periodic box [0,2) x [-1,0) x [0.25,1.25) */
    bf_params p;
    bf_params_default(&p);
    p.box_min[0] = 0;
    p.box_max[0] = 2;
    p.box_min[1] = -1;
    p.box_max[1] = 0;
    p.box_min[2] = 0.25;
    p.box_max[2] = 1.25;
    p.periodic[0] = p.periodic[1] = p.periodic[2] = 1;
    const int m = 12;
    tu_set s;
    tu_set_alloc(&s, (size_t)2 * m * m * m);
    const int ns[3] = {2 * m, m, m};
    const double lo[3] = {0, -1, 0.25}, sp[3] = {1.0 / m, 1.0 / m, 1.0 / m};
    tu_lattice(s.pos, 3, ns, lo, sp);
    tu_perturb(s.pos, s.n, &p, 0.4, &rng);
    fill_state(&s, &p, 3.0, 3.0, 1.0, &rng);
    p.balsara = 1;
    p.kernel = DISPH_KERNEL_WENDLAND_C4;
    run_case("3D perturbed anisotropic periodic disph c4", &p, &s, 0);
    tu_set_free(&s);
  }
  {
    /* 1:1000 density contrast: a 12^3 cube of spacing a/10 in a 10^3 periodic
     * lattice of spacing a = 0.1, equal masses (h ratio 10) */
    bf_params p;
    bf_params_default(&p);
    set_box(&p, 0.0, 1.0, 1);
    const int nsp = 10, nde = 12;
    tu_set s;
    tu_set_alloc(&s, (size_t)(nsp * nsp * nsp + nde * nde * nde));
    const int n1[3] = {nsp, nsp, nsp}, n2[3] = {nde, nde, nde};
    const double lo1[3] = {0, 0, 0}, sp1[3] = {0.1, 0.1, 0.1};
    const double lo2[3] = {0.43, 0.43, 0.43}, sp2[3] = {0.01, 0.01, 0.01};
    const size_t k = tu_lattice(s.pos, 3, n1, lo1, sp1);
    tu_lattice(s.pos + 3 * k, 3, n2, lo2, sp2);
    fill_state(&s, &p, 1.0, 2.0, 0.3, &rng);
    for (size_t i = 0; i < s.n; i++) {
      s.mass[i] = 1e-3;
      s.h[i] = i < k ? 0.12 : 0.012;
    }
    for (int sc = 0; sc < 2; sc++) {
      p.scheme = sc;
      snprintf(label, sizeof label, "3D contrast 1:1000 periodic %s", disph_scheme_name(sc));
      run_case(label, &p, &s, 0);
    }
    tu_set_free(&s);
  }
  {
    /* masses log-uniform over 10^6 at random positions (SSPH: h follows m) */
    bf_params p;
    bf_params_default(&p);
    p.scheme = DISPH_SCHEME_SSPH;
    set_box(&p, -0.5, 0.5, 1);
    tu_set s;
    tu_set_alloc(&s, 2500);
    const double lo[3] = {-0.5, -0.5, -0.5}, L[3] = {1, 1, 1};
    fill_random(&s, 3, lo, L, &rng);
    fill_state(&s, &p, 1e6, 1.0, 1.0, &rng);
    run_case("3D masses over 1e6 periodic ssph", &p, &s, 0);
    p.scheme = DISPH_SCHEME_DISPH;
    run_case("3D masses over 1e6 periodic disph", &p, &s, 0);
    tu_set_free(&s);
  }

  {
    /* h near the periodic limit: 6^3 perturbed lattice in the unit box with
     * N_ngb = 90, h guess a/2.  Every true root (brute-force bisection) has
     * 2h < 0.49 < L/2, so the solve must succeed even if an iterate overshoots
     * the limit on the way. */
    bf_params p;
    bf_params_default(&p);
    p.scheme = DISPH_SCHEME_SSPH;
    p.ngb = 90;
    set_box(&p, 0.0, 1.0, 1);
    tu_rng r2;
    tu_rng_seed(&r2, 1);
    const int m = 6;
    tu_set s;
    tu_set_alloc(&s, (size_t)m * m * m);
    const int ns[3] = {m, m, m};
    const double lo[3] = {0, 0, 0}, sp[3] = {1.0 / m, 1.0 / m, 1.0 / m};
    tu_lattice(s.pos, 3, ns, lo, sp);
    tu_perturb(s.pos, s.n, &p, 0.3, &r2);
    for (size_t i = 0; i < s.n; i++) {
      s.mass[i] = 1.0;
      s.u[i] = 1.0;
      s.h[i] = 0.5 / m;
    }
    const double hroot = max_root_h(&p, &s, 0.25);
    printf("near-limit case: largest true root h = %.4f (limit 0.25)\n", hroot);
    CHECK(hroot < 0.245, "near-limit case: test set needs h = %.4f, too close to the limit", hroot);
    run_case("3D h near the periodic limit (ngb 90)", &p, &s, 0);
    tu_set_free(&s);
  }
  return TEST_SUMMARY("test_cells");
}
