/* disph_internal.h -- the context and internal prototypes (never installed). */
#ifndef DISPH_INTERNAL_H
#define DISPH_INTERNAL_H

#include <stddef.h>
#include <stdint.h>
#include <float.h>
#include <stdlib.h>

#include "disph.h"
#include "fields.h"
#include "kernel.h"
#include "params.h"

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
/* The final checks of a pass look at chunks of this many particles in
 * parallel (the first bad particle is named whatever the thread count). */
#define DISPH_CHECK_CHUNK 4096
/* The neighbour loops run in parallel from this many particles. */
#define DISPH_PAR_MIN_NGB 4096

#define DISPH_NFIELD 23      /* field ids are 0 .. DISPH_NFIELD - 1     */
#define DISPH_ERRLEN 640
/* disph_step stops with "u collapsed" below this specific energy (any unit
 * system keeps u far above it; products such as m u and sums q stay in the
 * double range) */
#define DISPH_U_COLLAPSE 1e-280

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

/* One material: its EOS and parameters (eos.c). */
typedef struct disph_material {
  int eos;   /* enum disph_eos */
  int set;   /* defined (material 0 always is) */
  int live_gamma; /* material 0 before any disph_ctx_set_material: gamma = DISPH_PARAM_GAMMA */
  double par[DISPH_EOS_MAX_PARAMS];
  disph_eos_fn fn;
  void *user;
} disph_material;

struct disph_ctx {
  double param[DISPH_NPARAM];
  disph_material mat_def[DISPH_MAX_MATERIALS];
  char err[DISPH_ERRLEN];

  /* particles, all in internal (sorted) order */
  size_t n;
  int *order;   /* order[k] = caller index of sorted particle k */
  int *rank;    /* rank[i]  = sorted position of caller particle i */
  unsigned char *active; /* 1 if computed this pass */
  size_t nactive;        /* 0 = all */
  /* the per-particle arrays of fields.h: state (pos, vel, mass, u, h, Z,
   * flags), density-pass results (S = the smoothed sum rho, q or y; rho, P,
   * cs, f, G = the pair grad-h term of a number-density h, ...), force-pass
   * results (acc, dudt, vsig, dlnz = d ln dV/dt for the weight update; dt
   * is derived from h and vsig where read, and disph's P from S) */
#define DISPH_DECL_D(m, nc, id, name, kind, check, need, fill) double *m;
#define DISPH_DECL_I(m, id, name, kind) int32_t *m;
  DISPH_DOUBLE_ARRAYS(DISPH_DECL_D)
  DISPH_INT_ARRAYS(DISPH_DECL_I)
#undef DISPH_DECL_D
#undef DISPH_DECL_I

  disph_tree tree;
  double box_lo[3], box_len[3];
  int periodic[3];
  int dim;

  int have_density, have_forces; /* results valid for the current state */
  /* work buffers kept between calls (disph_ws_take): a fresh multi-MB
   * allocation per pass costs page faults, serialised in the kernel */
  void *ws[2];
  size_t ws_cap[2];
  int tree_stale; /* the cells do not match the positions (a rebuild ran out of memory):
                     the next compute call rebuilds them first */
  int alpha_set; /* alpha holds values (set, or started at AV_ALPHA) */
  int z_set;    /* Z holds values for the current scheme parameters (set or initialised) */
  int h_iter_max;
  /* integrator */
  double time, last_dt, lib_seconds;
  long steps, u_clips;
  double e_clipped;   /* energy added by clipped kicks */
  double dt_largest;  /* largest step since disph_set_particles (stall detector) */
  long substeps, updates; /* individual steps: substeps and particle updates of the last call */
  long p_floored; /* EOS pressures raised to P_FLOOR in the last density pass */
  /* ghosts (ghosts.c): the caller's particles [n - nghost, n) are read-only
   * copies owned elsewhere; the exchange function disph_step calls */
  size_t nghost;
  disph_exchange_fn xfn;
  void *xuser;
  int in_exchange; /* inside xfn: unpack leaves the cells and validity to the step */
};

/* What the context holds as current, changed only through the four calls
 * below: the bits are those of enum disph_stale (disph.h), which are also
 * the validity word of a DISPH_GHOST_STATE record -- DENSITY the results of
 * the density pass (have_density), FORCES those of the force pass
 * (have_forces; made from the density pass's, never current without them),
 * Z the evolved weight (z_set), ALPHA the switched alpha (alpha_set) -- and,
 * internal, DISPH_STALE_CELLS: the cells do not match the positions
 * (tree_stale; the next compute call rebuilds them).  DISPH_STALE_PARTICLES
 * has no flag: the compute calls compare the geometry with the particles'. */
#define DISPH_STALE_CELLS 256u
#define DISPH_VALIDITY_BITS \
  ((unsigned)(DISPH_STALE_DENSITY | DISPH_STALE_FORCES | DISPH_STALE_Z | DISPH_STALE_ALPHA))
/* the DISPH_STALE_* bits of what is current (DENSITY, FORCES, Z, ALPHA) */
static inline unsigned disph_validity(const disph_ctx *ctx) {
  return (ctx->have_density ? (unsigned)DISPH_STALE_DENSITY : 0u) |
         (ctx->have_forces ? (unsigned)DISPH_STALE_FORCES : 0u) |
         (ctx->z_set ? (unsigned)DISPH_STALE_Z : 0u) |
         (ctx->alpha_set ? (unsigned)DISPH_STALE_ALPHA : 0u);
}
/* `what` is no longer current (DENSITY takes FORCES with it) */
static inline void disph_invalidate(disph_ctx *ctx, unsigned what) {
  if (what & DISPH_STALE_DENSITY) ctx->have_density = 0, ctx->have_forces = 0;
  if (what & DISPH_STALE_FORCES) ctx->have_forces = 0;
  if (what & DISPH_STALE_Z) ctx->z_set = 0;
  if (what & DISPH_STALE_ALPHA) ctx->alpha_set = 0;
  if (what & DISPH_STALE_CELLS) ctx->tree_stale = 1;
}
/* `what` has just been computed or set: it is current */
static inline void disph_validate(disph_ctx *ctx, unsigned what) {
  if (what & DISPH_STALE_DENSITY) ctx->have_density = 1;
  if (what & DISPH_STALE_FORCES) ctx->have_forces = 1;
  if (what & DISPH_STALE_Z) ctx->z_set = 1;
  if (what & DISPH_STALE_ALPHA) ctx->alpha_set = 1;
  if (what & DISPH_STALE_CELLS) ctx->tree_stale = 0;
}
/* exactly the DENSITY, FORCES, Z and ALPHA bits of `word` are current (a
 * state restored from a checkpoint or records; FORCES only with DENSITY) */
static inline void disph_set_validity(disph_ctx *ctx, unsigned word) {
  if (!(word & DISPH_STALE_DENSITY)) word &= ~(unsigned)DISPH_STALE_FORCES;
  disph_invalidate(ctx, DISPH_VALIDITY_BITS & ~word);
  disph_validate(ctx, word & DISPH_VALIDITY_BITS);
}

/* ghosts.c */
/* 1 if sorted particle k is a ghost */
static inline int disph_is_ghost(const disph_ctx *ctx, size_t k) {
  return ctx->nghost && (size_t)ctx->order[k] >= ctx->n - ctx->nghost;
}
/* call the exchange function (if any) at `stage` with the local status;
 * returns the local status if nonzero, else the function's answer (with a
 * message) */
int disph_exchange(disph_ctx *ctx, int stage, int status, double *value);

/* viscosity.c: the per-particle viscosity switches */
void disph_av_switch_start(disph_ctx *ctx); /* alpha = AV_ALPHA if not set */
/* alpha over a step of dt from the new density pass; divv_old (sorted order)
 * the div v at the start of the step */
void disph_av_switch_update(disph_ctx *ctx, double dt, const double *divv_old);
/* the same with a step per particle (individual time steps; dt[k] > 0) */
void disph_av_switch_update_each(disph_ctx *ctx, const double *dt, const double *divv_old);

/* integrators/: the integrators and their KDK core are declared in
 * integrators/kdk.h (disph_step_global, disph_step_individual) */

/* eos.c */
void disph_eos_init(disph_ctx *ctx); /* material 0 = live ideal gas */
/* Check that every particle's material is defined; for the ideal-gas-only
 * DISPH also that every one is ideal with gamma = DISPH_PARAM_GAMMA. */
int disph_eos_check(disph_ctx *ctx, int ideal_only, const char *scheme);
/* 1 if every particle's material is the ideal gas of DISPH_PARAM_GAMMA */
int disph_eos_all_ideal(const disph_ctx *ctx);
/* P, cs (and with derivs the log-derivatives eu = u dP/du / (P + P_REF),
 * ev = rho dP/drho / (P + P_REF), and prho = P / rho) of every active
 * particle from its rho and u; P floored at P_FLOOR (counted); with
 * positive_ref P + P_REF must stay > 0 (else DISPH_ERR_NONPHYSICAL). */
int disph_eos_apply(disph_ctx *ctx, int derivs, int positive_ref);
/* P / rho of particle k from its pressure P (disph_P) and rho (the ideal
 * gas: (g-1) u), for a ghost whose density outputs the caller sets */
double disph_eos_prho(const disph_ctx *ctx, size_t k, double P);

/* context.c: allocation goes through these, so that the tests can make an
 * allocation fail (disph_test_alloc_fail_after(k, persist): the one after k
 * successful ones, and with persist all later ones; k = -1 = never, the
 * default). */
void *disph_malloc(size_t size);
/* context.c: the work buffer `slot` of ctx with room for at least `bytes`
 * (its content undefined), or NULL when out of memory.  It stays with the
 * context (freed with it), so a pass reuses the last one's pages.  Slots:
 * DISPH_WS_STEP (disph_step's backup, held across its passes) and
 * DISPH_WS_PASS (one pass at a time: the density or the force pass); a
 * caller never holds a slot across a call that takes the same slot. */
enum { DISPH_WS_STEP = 0, DISPH_WS_PASS = 1 };
void *disph_ws_take(disph_ctx *ctx, int slot, size_t bytes);
/* integrators/kdk.c: the bytes disph_step takes of DISPH_WS_STEP in the current
 * configuration (a pass that borrows the slot before a step takes as much,
 * so that the step reuses it instead of freeing it to the heap) */
size_t disph_step_ws_bytes(const disph_ctx *ctx);
void *disph_calloc(size_t n, size_t size);
void *disph_realloc(void *p, size_t size);
void disph_test_alloc_fail_after(long k, int persist);

/* context.c */
int disph_ctx_seterr(disph_ctx *ctx, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
void disph_ctx_clear_error(disph_ctx *ctx);
void disph_ctx_free_state(disph_ctx *ctx); /* particle arrays and cells */
/* every parameter at its default (the table, params.h): a new context */
void disph_param_defaults(disph_ctx *ctx);
int disph_ctx_ipar(const disph_ctx *ctx, int p);
double disph_ctx_ngb(const disph_ctx *ctx);
double disph_wall_seconds(void);

/* cells.c */
int disph_cells_build(disph_ctx *ctx);
void disph_cells_refresh_h(disph_ctx *ctx);
void disph_cells_refresh_pos(disph_ctx *ctx);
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
 * a[m] = aux[j] (aux NULL: (2h_j)^2, computed as 4 h_j h_j); padded (see
 * above).  Returns 0, or -1 when out of memory. */
int disph_cand_fill(const disph_ctx *ctx, disph_cand *b, const disph_range *rng, int nr,
                    const double lo[3], const double hi[3], double R, int use_reach,
                    const double *aux);

/* Fill b with the candidates of src nearer than R to [lo, hi] (with
 * use_reach: than max(R, 2h_j), src->a = (2h_j)^2), in src's order; padded.
 * The set and order are those disph_cand_fill gives for [lo, hi] from the
 * ranges src was filled from, when those cover [lo, hi] within R.
 * Returns 0, or -1 when out of memory. */
int disph_cand_select(const disph_cand *src, disph_cand *b, const double lo[3],
                      const double hi[3], double R, int use_reach);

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

/* scan.c: squared distances from (x0, y0, z0) to cnt <= 64 candidates into
 * d2, and the mask of those inside: bit m = d2[m] < R2 (scan_r), or
 * 0 < d2[m] < max(Hi2, H2[m]) (scan_f).  The variant (portable, AVX2,
 * AVX-512F) is chosen at load time from the CPU; every variant gives the
 * same bits.  disph_scan_set_level(0 portable, 1 AVX2, 2 AVX-512F; capped by
 * the CPU) returns the level set (the tests compare them). */
typedef uint64_t (*disph_scan_r_fn)(const double *bx, const double *by, const double *bz, int cnt,
                                    double x0, double y0, double z0, double R2, double *d2);
typedef uint64_t (*disph_scan_f_fn)(const double *bx, const double *by, const double *bz,
                                    const double *H2, int cnt, double x0, double y0, double z0,
                                    double Hi2, double *d2);
/* bit m: the squared distance from candidate m to the box [lo, hi] is
 * below R2 (use_a: below max(R2, (1 + 1e-9) a[m])), for disph_cand_fill */
typedef uint64_t (*disph_scan_box_fn)(const double *bx, const double *by, const double *bz,
                                      const double *a, int cnt, const double lo[3],
                                      const double hi[3], double R2, int use_a);
extern disph_scan_box_fn disph_scan_box;
/* copy (in order) the candidates whose bit scan_box sets to o*; returns
 * how many (in place, o* = the inputs, too) */
typedef int (*disph_cand_compact_fn)(const double *bx, const double *by, const double *bz,
                                     const double *a, const int *j, int n, double *ox,
                                     double *oy, double *oz, double *oa, int *oj,
                                     const double lo[3], const double hi[3], double R2,
                                     int use_a);
extern disph_cand_compact_fn disph_cand_compact;
/* the lists the scans give for n candidates: squared distances to rl and
 * indices to il, ascending, for those inside (as disph_scan_r / _f);
 * scratch holds n distances.  Returns the count. */
typedef int (*disph_list_r_fn)(const double *bx, const double *by, const double *bz, int n,
                               double x0, double y0, double z0, double R2, double *rl, int *il,
                               double *scratch);
typedef int (*disph_list_f_fn)(const double *bx, const double *by, const double *bz,
                               const double *H2, int n, double x0, double y0, double z0,
                               double Hi2, double *rl, int *il, double *scratch);
extern disph_list_r_fn disph_list_r;
extern disph_list_f_fn disph_list_f;
extern disph_scan_r_fn disph_scan_r;
extern disph_scan_f_fn disph_scan_f;
int disph_scan_set_level(int level);
/* the density sums run eight entries wide (2: AVX-512F) or four (1: AVX2),
 * with the same bits as two lanes (0): set with the scan level (>= 1) */
extern int disph_wide_sums;
int disph_scan_get_level(void);
/* what disph_build_info names: 0 portable (SSE2 lanes or scalar), 1 AVX2,
 * 2 AVX2 with AVX-512F lists, compaction and sums, 3 AVX-512F scans too */
int disph_simd_level(void);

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

/* The Courant step of particle k, CFL 2h/vsig (DBL_MAX at vsig = 0: no
 * Courant limit), the force pass's expression: the field dt is derived on
 * read, not held.  While the forces are valid it gives the bits that pass
 * would have stored for every particle it computed: their h and vsig, and
 * CFL, change only through calls that invalidate the forces first (a
 * density pass, set_field, set_param, a failed step's restore).  An
 * inactive particle, never read by get_field, follows its current h. */
static inline double disph_courant_dt(const disph_ctx *ctx, size_t k) {
  const double vs = ctx->vsig[k];
  return vs > 0 ? ctx->param[DISPH_PARAM_CFL] * 2.0 * ctx->h[k] / vs : DBL_MAX;
}

/* The pressure of particle k: the array where held (fields.h need EOSP);
 * absent (a formulation that takes no EOS, disph, whose density pass gives P
 * from its outputs), the formulation's expression (its pressure hook,
 * schemes/scheme.c), as the pass computes it: while the density is valid
 * gamma and the S of every particle the pass computed are those it used
 * (a change invalidates the density first).  An inactive particle, never
 * read by get_field, follows its current S (set_field of q). */
double disph_scheme_pressure(const disph_ctx *ctx, size_t k);
static inline double disph_P(const disph_ctx *ctx, size_t k) {
  return ctx->P ? ctx->P[k] : disph_scheme_pressure(ctx, k);
}

/* What component c of particle k of a double array of fields.h (a, with nc
 * components, its need and fill) reads as wherever the context is read out
 * (get_field, checkpoints, ghost records): a derived field (dt) computed, a
 * held array its value, an absent P (disph) computed, another absent array
 * its fill. */
static inline double disph_array_value(const disph_ctx *ctx, const double *a, int nc, int need,
                                       double fill, size_t k, int c) {
  if (need == DISPH_NEED_DERIVED) return disph_courant_dt(ctx, k);
  if (a) return a[(size_t)nc * k + c];
  return need == DISPH_NEED_EOSP ? disph_P(ctx, k) : fill;
}

/* What checkpoints and STATE records hold of an array: as disph_array_value,
 * except that ACC and DUDT hold their fill while no force pass is current
 * (have_forces 0): the re-sort and the density pass borrow them for scratch
 * then (cells.c, density.c), and their values are unreadable anyway. */
static inline int disph_array_borrowed(const disph_ctx *ctx, const double *a) {
  return !ctx->have_forces && a && (a == ctx->acc || a == ctx->dudt);
}
static inline double disph_array_saved(const disph_ctx *ctx, const double *a, int nc, int need,
                                       double fill, size_t k, int c) {
  if (disph_array_borrowed(ctx, a)) return fill;
  return disph_array_value(ctx, a, nc, need, fill, k, c);
}

/* density.c, forces.c */
struct disph_scheme_def;
/* restore_bytes > 0: a failed pass restores h from a copy it keeps in the
 * DISPH_WS_STEP buffer, taken at that size (at least n doubles: the step's
 * size, disph_step_ws_bytes, so that a step reuses the buffer); 0: the
 * caller restores h itself */
int disph_density_run(disph_ctx *ctx, size_t restore_bytes);
/* One density pass with the given formulation (the pass a scheme's prepare
 * hook is handed, e.g. for GDISPH's start from the SSPH volume). */
typedef int (*disph_density_pass_fn)(disph_ctx *ctx, const struct disph_scheme_def *sch);
int disph_density_pass(disph_ctx *ctx, const struct disph_scheme_def *sch);
int disph_forces_run(disph_ctx *ctx);

/* neighbours.c: the neighbour loop that the density and force passes share.
 * For each group (in parallel, dynamic schedule) every particle is visited
 * (visit), the cells within the group's search radius are walked once, and
 * for each leaf of the group with active particles the candidates are
 * gathered into a flat buffer and handed to leaf().  The search radius of a
 * particle is margin 2h; with use_reach the cells' own 2 hmax is included
 * (pairs over both supports) and the leaf's own particles are appended after
 * the candidates (disph_cand_append).  tls is zeroed per thread, handed to
 * leaf() and to fini() at the end of the thread.  Returns 0, or -1 when out
 * of memory (the walk, the buffer, or leaf() returning -1). */
typedef struct disph_ngb_loop {
  double margin;
  int use_reach;
  const double *aux; /* the per-particle value the candidates carry (a; NULL: (2h)^2) */
  size_t tls_size;
  void *user;
  void (*visit)(void *user, int k);
  int (*leaf)(void *user, void *tls, const disph_cand *cb, const disph_cell *leaf, double Rl);
  void (*fini)(void *user, void *tls);
} disph_ngb_loop;
int disph_ngb_run(const disph_ctx *ctx, const disph_ngb_loop *loop);

/* scheme.c: the formulations.  Each scheme_*.c defines one disph_scheme_def:
 * its pair physics in factored form (the weight of its smoothed sum and its
 * per-particle force coefficients, which the shared pair loops combine) and
 * its per-particle hooks. */
typedef struct disph_coeffs {
  /* a_i = - sum_j (A_i B_j gi + C_i D_j gj),  du_i/dt = A_i sum_j B_j v_ij.gi
   * (the force pass holds B and D of every particle, and computes A and C of
   * a particle again when it sums that particle's pairs) */
  double A, B, C, D;
} disph_coeffs;
typedef struct disph_scheme_def {
  const char *name;        /* disph_scheme_name */
  const char *description; /* disph_scheme_description: one line, with the reference */
  /* the exponent zeta of (P + P_REF)^zeta dV it fixes (0: none, or with
   * uses_zeta DISPH_PARAM_ZETA's) */
  double zeta;
  int uses_zeta;
  /* the fields disph_step integrates in time (terminated by -1) */
  const int *evolved_fields;
  /* a preset: the formulation preset_of with parameter preset_param fixed
   * at preset_value (its hooks are preset_of's with that value; NULL, 0:
   * a formulation of its own) */
  const struct disph_scheme_def *preset_of;
  int preset_param;
  double preset_value;
  /* every particle's material must be the ideal gas of DISPH_PARAM_GAMMA
   * (checked before each density pass, with the materials being defined) */
  int ideal_gas_only;
  /* weight w_j of the smoothed sum S_i = sum_j w_j W(r_ij, h_i) */
  void (*weights)(const disph_ctx *ctx, double *w);
  /* before a density pass, after the materials are checked (NULL:
   * nothing): e.g. initialise an evolved weight, for which it may run a
   * density pass of another formulation with `pass` (the schemes sit below
   * the passes: the density pass hands itself to its formulation) */
  int (*prepare)(disph_ctx *ctx, disph_density_pass_fn pass);
  /* from S_i (and f_i): rho of particle k (and P where held, cs unless
   * uses_eos) */
  void (*finalise_density)(disph_ctx *ctx, size_t k);
  /* P and cs come from the particles' EOS (eos.c) after finalise_density;
   * eos_derivs: also P/rho and the log-derivatives of P (+ P_REF > 0) */
  int uses_eos, eos_derivs;
  /* force coefficients of particle k (a function of its state and density
   * outputs alone: called more than once per pass, it gives the same bits) */
  void (*force_coeffs)(const disph_ctx *ctx, size_t k, disph_coeffs *c);
  /* Optional (NULL: none): B and D of a neighbour formed in the pair loop
   * from two particle arrays a and b that this names, B_j = m_j a_j and
   * D_j = B_j f_j / b_j (f_j with grad-h's f, absent = 1 otherwise), instead
   * of read from a buffer that force_coeffs filled (16 bytes a particle
   * less at the peak of a step).  force_coeffs must give B and D with
   * exactly these operations (tests/c/test_schemes.c checks it). */
  void (*pair_product)(const disph_ctx *ctx, const double **a, const double **b);
  /* the field Q (energy density q) of particle k is S_k times this */
  double (*q_per_S)(const disph_ctx *ctx, size_t k);
  /* without uses_eos, the pressure of particle k from its density outputs:
   * P is then not held (fields.h EOSP) but derived where read (disph_P) */
  double (*pressure)(const disph_ctx *ctx, size_t k);
  /* Evolved weight (Z; NULL for schemes without one).  The force pass hands
   * each active particle its hydrodynamic du/dt (with grad W(h_i) alone
   * without grad-h, needs_vrate) to end_forces; disph_step asks weight_dt
   * for a time-step limit (INFINITY: none) and kicks the weight with
   * kick_weight from u_old to u_new over a time t. */
  int needs_vrate;
  void (*end_forces)(disph_ctx *ctx, size_t k, double duh);
  double (*weight_dt)(const disph_ctx *ctx, size_t k, double c_energy);
  const char *weight_dt_name;
  double (*kick_weight)(const disph_ctx *ctx, size_t k, double x, double u_old, double u_new,
                        double t);
  /* The fields a read-only ghost needs before the density pass and before
   * the force pass (terminated by -1). */
  const int *ghost_density_fields, *ghost_force_fields;
} disph_scheme_def;
/* The registry: one row per formulation, X(its enum disph_scheme value, the
 * disph_scheme_def its schemes/scheme_*.c defines).  It gives the lookup
 * (scheme.c), the declarations below and DISPH_NSCHEME (the range of
 * DISPH_PARAM_SCHEME); the ids are 0 .. DISPH_NSCHEME - 1 (checked in
 * scheme.c).  Adding a formulation: docs/adding_a_formulation.md. */
#define DISPH_SCHEMES(X)                            \
  X(DISPH_SCHEME_SSPH, disph_scheme_ssph)           \
  X(DISPH_SCHEME_DISPH, disph_scheme_disph)         \
  X(DISPH_SCHEME_GDISPH, disph_scheme_gdisph)       \
  X(DISPH_SCHEME_DISPH_EOS, disph_scheme_disph_eos)
#define DISPH_SCHEME_DECL(id, def) extern const disph_scheme_def def;
DISPH_SCHEMES(DISPH_SCHEME_DECL)
#undef DISPH_SCHEME_DECL
#define DISPH_SCHEME_COUNT(id, def) +1
enum { DISPH_NSCHEME = 0 DISPH_SCHEMES(DISPH_SCHEME_COUNT) };
#undef DISPH_SCHEME_COUNT
/* the formulation of an enum disph_scheme value, or NULL */
const disph_scheme_def *disph_scheme_get(int scheme);
/* 1 if Z must start again when DISPH_PARAM_SCHEME goes from `from` to `to` */
int disph_scheme_restarts_weight(int from, int to);

/* particles.c: the first active particle k (sorted order) with bad(ctx,
 * user, aux, k) != 0, or n; looked for in parallel over chunks of
 * DISPH_CHECK_CHUNK, so the answer does not depend on the thread count */
size_t disph_first_bad(const disph_ctx *ctx,
                       int (*bad)(const disph_ctx *ctx, const void *user, const double *aux,
                                  size_t k),
                       const void *user, const double *aux);

/* arrays.c: the array behind a public double field id, or NULL (another
 * id, or an optional array of fields.h not allocated: it reads as its fill
 * value); the member holding it */
double *disph_field_ptr(const disph_ctx *ctx, int field);
/* what such a field reads as while its array is not allocated (fill), and
 * its need (fields.h) */
double disph_field_fill(int field);
int disph_field_need(int field);
double **disph_field_slot(disph_ctx *ctx, int field);
/* A new array of nc n doubles, every value fill (NULL when out of memory). */
double *disph_array_new(size_t n, int nc, double fill);
/* Allocate the array at *a (&ctx->member of a row of fields.h) if it is
 * NULL, holding its fill value (a write to an optional array first calls
 * this); DISPH_OK or DISPH_ERR_NOMEM. */
int disph_array_alloc(disph_ctx *ctx, double **a);

/* schemes/scheme_fields.c: does the configuration of ctx use an optional
 * array whose need (fields.h) is `need`? */
int disph_fields_needed(const disph_ctx *ctx, int need);
/* Free a held P (fields.h EOSP) that reads for every particle as the one
 * derived from S (disph_P without it): the caller knows the scheme's P is
 * not the EOS's. */
void disph_P_unhold(disph_ctx *ctx);
/* Allocate the optional arrays of fields.h that the configuration of ctx
 * uses and are not yet allocated (each holding its fill value); DISPH_OK or
 * DISPH_ERR_NOMEM (with the message).  Every compute call starts with it. */
int disph_fields_ensure(disph_ctx *ctx);

#endif
