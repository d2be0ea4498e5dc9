/* disph_internal.h -- the context and internal prototypes (never installed). */
#ifndef DISPH_INTERNAL_H
#define DISPH_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "disph.h"
#include "kernel.h"

#ifdef _OPENMP
#include <omp.h>
static inline int disph_omp_max_threads(void) { return omp_get_max_threads(); }
static inline int disph_omp_thread(void) { return omp_get_thread_num(); }
static inline int disph_omp_nthreads(void) { return omp_get_num_threads(); }
#else
static inline int disph_omp_max_threads(void) { return 1; }
static inline int disph_omp_thread(void) { return 0; }
static inline int disph_omp_nthreads(void) { return 1; }
#endif
/* Threads for a parallel region: DISPH_PARAM_NUM_THREADS, 0 = OpenMP default. */
#define DISPH_NTHREADS(ctx)                                                                \
  ((int)(ctx)->param[DISPH_PARAM_NUM_THREADS] > 0 ? (int)(ctx)->param[DISPH_PARAM_NUM_THREADS] \
                                                  : disph_omp_max_threads())

/* O(n) loops run in parallel only above this size (thread start-up costs
 * more than the loop below it). */
#define DISPH_PAR_MIN 16384
#define DISPH_PAR_THREADS(ctx, n) ((n) >= DISPH_PAR_MIN ? DISPH_NTHREADS(ctx) : 1)

#define DISPH_NPARAM 31      /* parameter ids are 1 .. DISPH_NPARAM - 1 */
#define DISPH_NFIELD 21      /* field ids are 0 .. DISPH_NFIELD - 1     */
#define DISPH_ERRLEN 256

/* Linked-cell hierarchy: particles sorted along a Morton curve, cells split
 * by key bits (an adaptive octree of cells), leaf cells hold at most
 * DISPH_LEAF_SIZE particles.  Cells are numbered in preorder, so a cell's
 * subtree follows it in the array.  The pair loops walk the tree once per
 * group (a cell of at most DISPH_GROUP_SIZE particles) and gather the
 * candidates of each of its leaves into a flat buffer (disph_cand). */
typedef struct disph_cell {
  double lo[3], hi[3]; /* tight bounding box of the particles in the cell */
  double hmax;         /* largest smoothing length in the cell            */
  int start, count;    /* particle range in sorted order                   */
  int left, right;     /* children, -1 for a leaf                          */
} disph_cell;

typedef struct disph_tree {
  disph_cell *cells;
  int ncells, cap;
  int *groups; /* cells the pair loops run over (<= DISPH_GROUP_SIZE particles
                  or a leaf), in curve order; they tile the particles */
  int ngroups;
} disph_tree;

/* One candidate range found by a cell walk: sorted particles
 * [start, start+count) seen through periodic image shift `shift`. */
typedef struct disph_range {
  int start, count, cell;
  double shift[3];
  double lo[3], hi[3]; /* the cell's box seen through shift */
  double reach;        /* 2 hmax of the cell */
} disph_range;

struct disph_ctx {
  double param[DISPH_NPARAM];
  char err[DISPH_ERRLEN];

  /* particles, all in internal (sorted) order */
  size_t n;
  int *order;   /* order[k] = caller index of sorted particle k */
  int *rank;    /* rank[i]  = sorted position of caller particle i */
  double *pos, *vel, *mass, *u, *h;
  double *px, *py, *pz; /* positions again, one array per axis (pair loops) */
  int32_t *flags;
  unsigned char *active; /* 1 if computed this pass */
  size_t nactive;        /* 0 = all */

  /* density-pass results */
  double *S;    /* the smoothed sum: rho (SSPH) or q (DISPH) */
  double *rho, *P, *cs, *f, *nngb, *divv, *curlv, *balsara;
  double *G; /* pair grad-h term of a number-density h (f_ij = 1 - G_i / w_j), else 0 */
  /* force-pass results */
  double *acc, *dudt, *vsig, *dt;

  disph_tree tree;
  double box_lo[3], box_len[3];
  int periodic[3];
  int dim;

  int have_density, have_forces; /* results valid for the current state */
  double *Z;    /* GDISPH: Z = P^zeta dV (state, evolved by disph_step) */
  double *dlnz; /* GDISPH: d ln dV / dt = f div v of the last force pass (Z update) */
  int z_set;    /* Z holds values for the current zeta (set or initialised) */
  int h_iter_max;
  /* integrator */
  double time, last_dt, lib_seconds;
  long steps, u_clips;
};

/* context.c */
int disph_ctx_seterr(disph_ctx *ctx, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
void disph_ctx_clear_error(disph_ctx *ctx);
void disph_ctx_free_state(disph_ctx *ctx); /* particle arrays and cells */
int disph_ctx_ipar(const disph_ctx *ctx, int p);
double disph_ctx_ngb(const disph_ctx *ctx);
double disph_wall_seconds(void);

/* cells.c */
int disph_cells_build(disph_ctx *ctx);
void disph_cells_refresh_h(disph_ctx *ctx);
void disph_cells_free(disph_tree *t);
/* Candidate ranges for a box [lo, hi] and search radius R: cells whose box
 * is closer than max(R, use_hmax ? 2 hmax : 0).  Appends to *out (grown). */
int disph_cells_walk(const disph_ctx *ctx, const double lo[3], const double hi[3], double R,
                     int use_hmax, disph_range **out, int *nout, int *cap);

/* A flat candidate buffer: the particles of the ranges near one leaf cell,
 * positions already shifted into the right periodic image, one array per
 * quantity so that the per-particle distance loops are contiguous and
 * vectorise.  `a` carries one per-particle value chosen by the caller (a
 * weight, or (2h)^2). */
typedef struct disph_cand {
  double *x, *y, *z, *a;
  int *j; /* sorted particle index */
  int n, cap; /* n is a multiple of DISPH_LANES: padded with entries at
                 infinity (a = 0, j = the last real one) */
} disph_cand;

void disph_cand_free(disph_cand *b);
/* Fill b (replacing its content) with the particles of the ranges whose
 * shifted box is closer to [lo, hi] than max(R, use_reach ? reach : 0);
 * a[m] = aux[j]; padded (see above).  Returns 0, or -1 when out of memory. */
int disph_cand_fill(const disph_ctx *ctx, disph_cand *b, const disph_range *rng, int nr,
                    const double lo[3], const double hi[3], double R, int use_reach,
                    const double *aux);

/* Store the particles [start, start+count) unshifted after the b->n
 * candidates (b->n is unchanged): a particle's own entry for padding. */
int disph_cand_append(const disph_ctx *ctx, disph_cand *b, int start, int count,
                      const double *aux);

/* Bit iteration for the list compactions. */
#if defined(__GNUC__)
#define DISPH_CTZ64(x) __builtin_ctzll(x)
#else
static inline int DISPH_CTZ64(uint64_t x) {
  int n = 0;
  while (!(x & 1)) x >>= 1, n++;
  return n;
}
#endif

/* Append the candidates whose bits are set in `word` (bit b is candidate
 * base + b) in ascending order: squared distance to rl, index to il.
 * Returns the new list length. */
static inline int disph_mask_append(uint64_t word, int base, const double *restrict d2,
                                    double *restrict rl, int *restrict il, int nl) {
  while (word) {
    const int m = base + DISPH_CTZ64(word);
    word &= word - 1;
    rl[nl] = d2[m];
    il[nl] = m;
    nl++;
  }
  return nl;
}

/* Squared distance from point x to the (shifted) box of range r; unused
 * axes are 0 for particles and boxes alike. */
static inline double disph_range_dist2(const disph_range *r, const double *x) {
  double d2 = 0;
  for (int d = 0; d < 3; d++) {
    const double a = r->lo[d] - x[d], b = x[d] - r->hi[d];
    const double g = a > 0 ? a : (b > 0 ? b : 0.0);
    d2 += g * g;
  }
  return d2;
}

/* Squared distances from (sx, sy, sz) to the particles [start, start+count)
 * into r2 (contiguous per-axis arrays, so the loop vectorises). */
static inline void disph_dist2_run(const disph_ctx *ctx, int start, int count, double sx, double sy,
                                   double sz, double *restrict r2) {
  const double *restrict x = ctx->px + start, *restrict y = ctx->py + start,
                         *restrict z = ctx->pz + start;
  for (int m = 0; m < count; m++) {
    const double dx = sx - x[m], dy = sy - y[m], dz = sz - z[m];
    r2[m] = dx * dx + dy * dy + dz * dz;
  }
}

/* density.c, forces.c */
int disph_density_run(disph_ctx *ctx);
int disph_forces_run(disph_ctx *ctx);

/* scheme.c: the per-formulation pieces of the pair loops. */
typedef struct disph_coeffs {
  /* a_i = - sum_j (A_i B_j gi + C_i D_j gj),  du_i/dt = A_i sum_j B_j v_ij.gi */
  double *A, *B, *C, *D;
  double *E; /* C / B, for the pair grad-h factor of a number-density h */
} disph_coeffs;
typedef struct disph_scheme_def {
  const char *name;
  /* weight w_j of the smoothed sum S_i = sum_j w_j W(r_ij, h_i) */
  void (*weights)(const disph_ctx *ctx, double *w);
  /* from S_i (and f_i): rho, P, cs of particle k */
  void (*finalise_density)(disph_ctx *ctx, size_t k);
  /* force coefficients of particle k */
  void (*force_coeffs)(const disph_ctx *ctx, size_t k, disph_coeffs *c);
} disph_scheme_def;
const disph_scheme_def *disph_scheme_get(int scheme);

#endif
