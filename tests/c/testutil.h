/* testutil.h -- particle set generators and library drivers shared by the
 * C unit tests (linked into every test binary). */
#ifndef DISPH_TESTS_TESTUTIL_H
#define DISPH_TESTS_TESTUTIL_H

#include <stddef.h>
#include <stdint.h>

#include "brute_force.h"
#include "disph.h"

/* Deterministic RNG (splitmix64). */
typedef struct tu_rng {
  uint64_t s;
} tu_rng;
void tu_rng_seed(tu_rng *r, uint64_t seed);
double tu_uniform(tu_rng *r); /* [0, 1) */

typedef struct tu_set {
  size_t n;
  double *pos, *vel, *mass, *u, *h; /* pos, vel n*3 */
} tu_set;

int tu_set_alloc(tu_set *s, size_t n);
void tu_set_free(tu_set *s);

/* Lattice of nside[0] x nside[1] x nside[2] points (only the first dim
 * counts are used) at lo[d] + i*spacing[d], exactly.  Returns the count. */
size_t tu_lattice(double *pos, int dim, const int nside[3], const double lo[3],
                  const double spacing[3]);
/* Perturb the first dim components of n positions by uniform(-amp, amp)*spacing
 * and wrap them into [lo, hi) on periodic axes. */
void tu_perturb(double *pos, size_t n, const bf_params *p, double amp, tu_rng *rng);
/* Wrap the positions into the periodic box of p. */
void tu_wrap(double *pos, size_t n, const bf_params *p);

/* Apply every field of p to ctx; returns the first non-zero return code. */
int tu_apply_params(disph_ctx *ctx, const bf_params *p);
/* set params + particles, compute density (and forces if forces != 0).
 * Returns the first failing return code (with the message printed), else 0. */
int tu_run(disph_ctx *ctx, const bf_params *p, const tu_set *s, int forces);
/* malloc'ed copy of a library field (n * components); NULL on error (printed). */
double *tu_field(const disph_ctx *ctx, int field, size_t n);

/* Library vs brute force for one configuration: run the library (density and
 * forces), read h back, evaluate the brute force with that h, and report the
 * largest deviations, each normalised by the round-off scale of its sum. */
typedef struct tu_cmp {
  int rc;                        /* first library error, 0 if none */
  double rho, q, P, cs, f, acc, dudt, vsig, dt, balsara, divv, curl;
  size_t nngb_bad;               /* particles whose NNGB is outside the bracket */
  double nngb_mean, h_min, h_max;
  double constraint;             /* max |C_D (2h)^D S / w / N_ngb - 1| */
  double constraint_norm;        /* same divided by the allowed D / |f| * H_TOL */
  double worst;                  /* max of all normalised sum errors above */
} tu_cmp;
tu_cmp tu_compare(disph_ctx *ctx, const bf_params *p, const tu_set *s, double h_tol);
void tu_cmp_print(const char *label, const tu_cmp *c);

/* 1 if field f of the n particles reads without error and the same, bit
 * for bit, from contexts a and b. */
int tu_same_field(disph_ctx *a, disph_ctx *b, size_t n, int f);

/* Mean inter-particle spacing of n particles in the box volume of p. */
double tu_spacing(const bf_params *p, size_t n);

/* A 2D side x side lattice in the unit box, each point moved by a fixed
 * wave (+-1/4 spacing), with a shear flow, m = 1/N, u in [1, 2] and
 * h = 1.3 spacings (the checkpoint and field-table tests). */
void tu_wavy_lattice(int side, double *pos, double *vel, double *m, double *u, double *h);

#endif
