/* cells.c -- the linked-cell hierarchy ("plan").
 *
 * Particles are sorted along a Morton (Z-order) curve and stored in that
 * order, so every cell is a contiguous index range and neighbours are close in
 * memory.  Cells are split on key bits until they hold at most DISPH_LEAF_SIZE
 * particles, which gives an adaptive cell hierarchy: cell size follows the
 * local particle spacing, not the largest h in the scene.  Each cell keeps its
 * tight bounding box and its largest h, so a walk finds, for a group of
 * particles, exactly the cells that can hold a neighbour within
 * max(2 h_i, 2 h_j) -- efficient when h varies by orders of magnitude.
 * Everything here is deterministic (stable radix sort, fixed walk order);
 * the O(n) steps run in parallel and give the same result on any number of
 * threads. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/disph_internal.h"

/* Leaves of at most 16 and groups of at most 256 particles.  With leaves of
 * 8 and groups of 64, a perturbed lattice whose spacing does not divide the
 * key cells (bench_step's Sod case, 48 x 48 x 32 in 1.5 x 1.5 x 1) had leaves
 * of 4.5 particles on average, and the cell walks and candidate gathering
 * took ~35% of a step; a lattice aligned with the key cells (side 2^k in a
 * unit box) had full leaves of 8.  Leaves of <= 32 suit the first case best
 * and cost the second 15% (longer scans); 16 / 256 is within a few per cent
 * of the best for both (the scans are vectorised, scan.c). */
#ifndef DISPH_LEAF_SIZE
#define DISPH_LEAF_SIZE 32
#endif
#ifndef DISPH_GROUP_SIZE
#define DISPH_GROUP_SIZE 256
#endif
#define KEY_BITS 21

/* Spread the low 21 bits of x so that they occupy every third bit. */
static uint64_t spread3(uint64_t x) {
  x &= 0x1fffffULL;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}
static uint64_t spread2(uint64_t x) {
  x &= 0xffffffffULL;
  x = (x | x << 16) & 0x0000ffff0000ffffULL;
  x = (x | x << 8) & 0x00ff00ff00ff00ffULL;
  x = (x | x << 4) & 0x0f0f0f0f0f0f0f0fULL;
  x = (x | x << 2) & 0x3333333333333333ULL;
  x = (x | x << 1) & 0x5555555555555555ULL;
  return x;
}

/* Stable LSD radix sort of (key, idx) pairs on the low `bits` bits, 8 bits a
 * pass, with tk/ti as scratch; the result is in key/idx.  Passes whose digit
 * is the same for every key are skipped. */
static void lsd_sort(uint64_t *key, int *idx, uint64_t *tk, int *ti, size_t n, int bits) {
  uint64_t *ks = key, *kd = tk;
  int *is = idx, *id = ti;
  for (int shift = 0; shift < bits; shift += 8) {
    size_t count[256] = {0};
    for (size_t i = 0; i < n; i++) count[(ks[i] >> shift) & 0xff]++;
    size_t off = 0;
    int skip = 0;
    for (int d = 0; d < 256; d++) {
      const size_t c = count[d];
      if (c == n) skip = 1;
      count[d] = off;
      off += c;
    }
    if (skip) continue;
    for (size_t i = 0; i < n; i++) {
      const size_t dst = count[(ks[i] >> shift) & 0xff]++;
      kd[dst] = ks[i];
      id[dst] = is[i];
    }
    uint64_t *kt = ks;
    int *it = is;
    ks = kd, kd = kt;
    is = id, id = it;
  }
  if (ks != key) {
    memcpy(key, ks, n * sizeof *key);
    memcpy(idx, is, n * sizeof *idx);
  }
}

/* Morton keys of the particles [a, b) (idx = identity).  An axis whose
 * extent b - a overflows (coordinates near +-1e308) is keyed in halves:
 * s = (x/2 - lo/2) * scale with scale = 2^21 / (b/2 - a/2) (half = 0.5);
 * otherwise half = 1 and s = (x - lo) * scale as always. */
typedef struct keyspec {
  double lo[3], scale[3], half[3];
  int dim;
} keyspec;
static void make_keys(const disph_ctx *ctx, const keyspec *ks, uint64_t *key, int *idx, size_t a,
                      size_t b) {
  const double kmax = (double)((1u << KEY_BITS) - 1);
  const int dim = ks->dim;
  for (size_t k = a; k < b; k++) {
    uint64_t c[3] = {0, 0, 0};
    for (int d = 0; d < dim; d++) {
      const double hf = ks->half[d];
      double s = (ctx->pos[3 * k + d] * hf - ks->lo[d] * hf) * ks->scale[d];
      /* NaN-safe clamp: an extent below ~1e-317 makes scale infinite, and
       * x = lo then gives 0 * inf = NaN, which must not reach the integer
       * conversion (undefined behaviour; found by tests/fuzz).  The same
       * value as s < 0 ? 0 : min(s, kmax) for every other s. */
      s = s > 0 ? (s < kmax ? s : kmax) : 0.0;
      c[d] = (uint64_t)s;
    }
    key[k] = dim == 3 ? (spread3(c[0]) | spread3(c[1]) << 1 | spread3(c[2]) << 2)
             : dim == 2 ? (spread2(c[0]) | spread2(c[1]) << 1)
                        : c[0];
    idx[k] = (int)k;
  }
}

/* Morton keys of all particles, sorted with their indices: one parallel
 * region computes the keys of each thread's slice and splits them on the top
 * 8 bits (each thread counts and scatters its own slice; bucket offsets are
 * laid out digit by digit, thread by thread), then sorts each bucket on the
 * remaining bits on its own, in cache.  The result is the unique stable
 * order, whatever the thread count. */
static int sorted_keys(const disph_ctx *ctx, const keyspec *ks, uint64_t *key, int *idx,
                       uint64_t *k2, int *i2, size_t n, int bits, int nt) {
  size_t *count = disph_malloc(((size_t)nt * 256 + 257) * sizeof *count);
  if (!count) return -1;
  if (n < 4096 || bits <= 8) {
    make_keys(ctx, ks, key, idx, 0, n);
    lsd_sort(key, idx, k2, i2, n, bits);
  } else {
    const int top = bits - 8;
    size_t *bstart = count + (size_t)nt * 256; /* 257 bucket offsets */
#pragma omp parallel num_threads(nt)
    {
      const int t = disph_omp_thread(), T = disph_omp_nthreads();
      const size_t a = n * (size_t)t / (size_t)T, b = n * (size_t)(t + 1) / (size_t)T;
      make_keys(ctx, ks, key, idx, a, b);
      size_t *c = count + 256 * (size_t)t;
      for (int d = 0; d < 256; d++) c[d] = 0;
      for (size_t i = a; i < b; i++) c[(key[i] >> top) & 0xff]++;
#pragma omp barrier
#pragma omp single
      {
        size_t off = 0;
        for (int d = 0; d < 256; d++) {
          bstart[d] = off;
          for (int u = 0; u < T; u++) {
            const size_t cu = count[256 * (size_t)u + d];
            count[256 * (size_t)u + d] = off;
            off += cu;
          }
        }
        bstart[256] = off;
      }
      for (size_t i = a; i < b; i++) {
        const size_t dst = c[(key[i] >> top) & 0xff]++;
        k2[dst] = key[i];
        i2[dst] = idx[i];
      }
#pragma omp barrier
#pragma omp for schedule(dynamic, 1)
      for (int d = 0; d < 256; d++) {
        const size_t o = bstart[d], m = bstart[d + 1] - o;
        if (m == 0) continue;
        lsd_sort(k2 + o, i2 + o, key + o, idx + o, m, top);
        memcpy(key + o, k2 + o, m * sizeof *key);
        memcpy(idx + o, i2 + o, m * sizeof *idx);
      }
    }
  }
  free(count);
  return 0;
}

static int new_cell(disph_tree *t) {
  if (t->ncells == t->cap) {
    int cap = t->cap ? 2 * t->cap : 1024;
    disph_cell *c = disph_realloc(t->cells, (size_t)cap * sizeof *c);
    if (!c) return -1;
    t->cells = c;
    t->cap = cap;
  }
  return t->ncells++;
}

/* Build the cells over [start, end) whose keys agree above bit `bit`. */
static int build(disph_tree *t, const uint64_t *key, int start, int end, int bit) {
  int c = new_cell(t);
  if (c < 0) return -1;
  t->cells[c].start = start;
  t->cells[c].count = end - start;
  t->cells[c].left = t->cells[c].right = -1;
  if (end - start <= DISPH_LEAF_SIZE) return c;
  for (; bit >= 0; bit--) {
    const uint64_t m = 1ULL << bit;
    if ((key[start] & m) == (key[end - 1] & m)) continue; /* all on one side */
    int lo = start, hi = end - 1;                          /* first with bit set */
    while (lo < hi) {
      int mid = lo + (hi - lo) / 2;
      if (key[mid] & m) hi = mid;
      else lo = mid + 1;
    }
    int l = build(t, key, start, lo, bit - 1);
    if (l < 0) return -1;
    int r = build(t, key, lo, end, bit - 1);
    if (r < 0) return -1;
    t->cells[c].left = l;
    t->cells[c].right = r;
    return c;
  }
  return c; /* identical keys: a leaf larger than DISPH_LEAF_SIZE */
}

/* Bounding boxes and hmax: the leaves in parallel, then the other cells
 * bottom-up (children have larger indices). */
static void update_boxes(disph_ctx *ctx, int with_box) {
  disph_tree *t = &ctx->tree;
  const int nt = DISPH_PAR_THREADS(ctx, ctx->n);
  (void)nt; /* unused without OpenMP */
#pragma omp parallel for num_threads(nt) schedule(static, 256)
  for (int c = 0; c < t->ncells; c++) {
    disph_cell *cl = &t->cells[c];
    if (cl->left >= 0) continue;
    double hm = 0, lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int k = cl->start; k < cl->start + cl->count; k++) {
      if (ctx->h[k] > hm) hm = ctx->h[k];
      if (with_box)
        for (int d = 0; d < 3; d++) {
          const double x = ctx->pos[3 * (size_t)k + d];
          if (x < lo[d]) lo[d] = x;
          if (x > hi[d]) hi[d] = x;
        }
    }
    cl->hmax = hm;
    if (with_box)
      for (int d = 0; d < 3; d++) cl->lo[d] = lo[d], cl->hi[d] = hi[d];
  }
  for (int c = t->ncells - 1; c >= 0; c--) {
    disph_cell *cl = &t->cells[c];
    if (cl->left < 0) continue;
    const disph_cell *a = &t->cells[cl->left], *b = &t->cells[cl->right];
    cl->hmax = a->hmax > b->hmax ? a->hmax : b->hmax;
    if (with_box)
      for (int d = 0; d < 3; d++) {
        cl->lo[d] = a->lo[d] < b->lo[d] ? a->lo[d] : b->lo[d];
        cl->hi[d] = a->hi[d] > b->hi[d] ? a->hi[d] : b->hi[d];
      }
  }
}

void disph_cells_refresh_h(disph_ctx *ctx) { update_boxes(ctx, 0); }

/* After a drift without a re-sort: every cell's box and hmax from the
 * current positions (the tree stays valid, its boxes only looser than a
 * fresh build's). */
void disph_cells_refresh_pos(disph_ctx *ctx) { update_boxes(ctx, 1); }

/* On failure the cells no longer match the positions (tree_stale): the next
 * compute call rebuilds them (api.c), so that no pass ever walks a stale or
 * half-built tree. */
static int cells_build(disph_ctx *ctx);
int disph_cells_build(disph_ctx *ctx) {
  disph_invalidate(ctx, DISPH_STALE_CELLS);
  const int rc = cells_build(ctx);
  if (!rc) disph_validate(ctx, DISPH_STALE_CELLS);
  return rc;
}

/* The key space: on each axis the periodic box or the particles' extent. */
static void key_space(const disph_ctx *ctx, keyspec *ks, int nt) {
  const size_t n = ctx->n;
  const int dim = ctx->dim;
  ks->dim = dim;
  for (int d = 0; d < 3; d++) ks->lo[d] = ks->scale[d] = 0, ks->half[d] = 1.0;
  for (int d = 0; d < dim; d++) {
    double a, b;
    if (ctx->periodic[d]) {
      a = ctx->box_lo[d];
      b = a + ctx->box_len[d];
    } else {
      double mn = INFINITY, mx = -INFINITY;
      const double *restrict ps = ctx->pos;
#pragma omp parallel for num_threads(nt) reduction(min : mn) reduction(max : mx)
      for (size_t k = 0; k < n; k++) {
        const double x = ps[3 * k + d];
        mn = x < mn ? x : mn;
        mx = x > mx ? x : mx;
      }
      a = mn;
      b = mx;
    }
    ks->lo[d] = a;
    ks->scale[d] = b > a ? (double)(1u << KEY_BITS) / (b - a) : 0.0;
    if (b > a && !isfinite(b - a)) { /* the extent overflows: key the halves */
      ks->half[d] = 0.5;
      ks->scale[d] = (double)(1u << KEY_BITS) / (0.5 * b - 0.5 * a);
    }
  }
}

/* Apply the permutation (perm maps new -> old internal index) to the
 * particle state, and to the results if kept (they are not worth moving
 * otherwise).  The arrays are gathered into one scratch buffer (2 doubles a
 * particle) and copied back, two components at a time: the re-sort holds
 * that much extra memory, not a second copy of the state.  The scratch is
 * allocated before anything moves, so that running out of memory leaves the
 * state as it was. */
static void permute_particles(disph_ctx *ctx, const int *restrict pm, double *restrict scr,
                              int keep, int nt) {
  const size_t n = ctx->n;
  /* every double array of the field table (fields.h): state always,
   * results only when kept */
#define LIST_D(m, nc, id, name, kind, check, need, fill) {&ctx->m, nc, KIND_##kind == KIND_STATE},
  enum { KIND_STATE = 1, KIND_DENS = 2, KIND_FORCE = 3 };
  const struct {
    double **a;
    int nc, state;
  } arr[] = {DISPH_DOUBLE_ARRAYS(LIST_D)};
#undef LIST_D
  enum { NA = sizeof arr / sizeof arr[0] };
  /* The Cullen & Dehnen switch reads two results of the last passes after
   * the re-sort: div v (its R, at the start of the density pass) and vsig
   * (its alpha update, between the density and the force pass of a step).
   * Both move with the particles then, like the state.  (Left in place they
   * gave a particle the values of whichever particle had held its slot
   * before, so alpha depended on the order in memory.) */
  const int cullen = disph_ctx_ipar(ctx, DISPH_PARAM_AV_SWITCH) == DISPH_AV_SWITCH_CULLEN;
#define MOVES(i) (keep || arr[i].state || (cullen && (arr[i].a == &ctx->vsig || arr[i].a == &ctx->divv)))
  int32_t **iarr[] = {
#define LIST_I(m, id, name, kind) &ctx->m,
      DISPH_INT_ARRAYS(LIST_I)
#undef LIST_I
  };
  enum { NI = sizeof iarr / sizeof iarr[0] };
  /* the scratch (2 doubles a particle) holds order, the int arrays and the
   * active marks (a division by zero here fails the build) */
  enum { SCRATCH_FITS = 1 / ((NI + 1) * 4 + 1 <= 2 * 8) };
  /* the int arrays (order, and rank from it; flags, material) and the
   * active marks: gathered into the scratch, then copied back */
  {
    int32_t *restrict io = (int32_t *)scr; /* order, then the int arrays: n each */
    unsigned char *restrict ac = (unsigned char *)(io + (size_t)(NI + 1) * n);
    const int *restrict o0 = ctx->order;
    int *restrict rank = ctx->rank;
    const unsigned char *restrict a0 = ctx->active;
    int32_t *isrc[NI];
    for (int i = 0; i < NI; i++) isrc[i] = *iarr[i];
#pragma omp parallel num_threads(nt)
    {
#pragma omp for schedule(static)
      for (size_t k = 0; k < n; k++) {
        const size_t q = (size_t)pm[k];
        const int ci = o0[q];
        io[k] = ci;
        rank[ci] = (int)k;
        for (int i = 0; i < NI; i++) io[(size_t)(i + 1) * n + k] = isrc[i][q];
        ac[k] = a0[q];
      }
#pragma omp for schedule(static)
      for (size_t k = 0; k < n; k++) {
        ctx->order[k] = io[k];
        for (int i = 0; i < NI; i++) isrc[i][k] = io[(size_t)(i + 1) * n + k];
        ctx->active[k] = ac[k];
      }
    }
  }
  /* the double arrays that move, two components (columns) at a time,
   * each column gathered into its half of the scratch and then copied back
   * (a column of a 3-vector alone changes, so the copy back in place is
   * safe) */
  int i = 0, c0 = 0; /* the next column: component c0 of arr[i] */
  while (i < NA) {
    double *ga[2];
    int gc[2], go[2], ng = 0;
    for (; i < NA && ng < 2; i++, c0 = 0) {
      double *a = *arr[i].a;
      if (!a || !MOVES(i)) continue;
      for (; c0 < arr[i].nc && ng < 2; c0++) ga[ng] = a, gc[ng] = arr[i].nc, go[ng] = c0, ng++;
      if (c0 < arr[i].nc) break; /* the rest of arr[i] in the next group */
    }
    if (ng == 0) continue;
#pragma omp parallel num_threads(nt)
    {
#pragma omp for schedule(static)
      for (size_t k = 0; k < n; k++) {
        const size_t q = (size_t)pm[k];
        for (int g = 0; g < ng; g++) scr[(size_t)g * n + k] = ga[g][(size_t)gc[g] * q + go[g]];
      }
#pragma omp for schedule(static)
      for (size_t k = 0; k < n; k++)
        for (int g = 0; g < ng; g++) ga[g][(size_t)gc[g] * k + go[g]] = scr[(size_t)g * n + k];
    }
  }
#undef MOVES
}

/* The tree over the sorted keys, and its groups: the largest cells with at
 * most DISPH_GROUP_SIZE particles.  -1 when out of memory. */
static int build_tree(disph_tree *t, const uint64_t *key, size_t n, int bits) {
  t->ncells = 0;
  if (build(t, key, 0, (int)n, bits - 1) < 0) return -1;
  free(t->groups);
  t->groups = disph_malloc((size_t)t->ncells * sizeof *t->groups);
  if (!t->groups) return -1;
  int stack[128], sp = 0;
  t->ngroups = 0;
  stack[sp++] = 0;
  while (sp) {
    const disph_cell *c = &t->cells[stack[--sp]];
    if (c->count <= DISPH_GROUP_SIZE || c->left < 0) {
      t->groups[t->ngroups++] = (int)(c - t->cells);
    } else {
      stack[sp++] = c->right;
      stack[sp++] = c->left;
    }
  }
  return 0;
}

static int cells_build(disph_ctx *ctx) {
  const size_t n = ctx->n;
  const int nt = DISPH_PAR_THREADS(ctx, n);
  keyspec ks;
  key_space(ctx, &ks, nt);
  /* Results follow the particles through the re-sort only if some of them
   * will survive the next pass (an active subset or caller-set ghost
   * values); otherwise every result is recomputed (below). */
  const int keep = ctx->nactive > 0;
  /* 28 bytes a particle of scratch: the keys, 2 doubles a particle that
   * first hold the sort's second key and index arrays, then the re-sort's
   * scratch (below), and the permutation.  When no result is kept, ACC (3
   * doubles a particle: the keys and the 2 doubles) and DUDT (the
   * permutation) hold it: they do not move, the next force pass overwrites
   * them, and nothing reads them before (so the sort adds nothing to the
   * step's peak memory).  Otherwise the context's pass buffer (kept between
   * calls) holds it. */
  uint64_t *key;
  double *scr;
  int *perm;
  if (!keep && ctx->acc && ctx->dudt) {
    disph_invalidate(ctx, DISPH_STALE_FORCES); /* from here, whatever happens */
    key = (uint64_t *)ctx->acc, scr = ctx->acc + n, perm = (int *)ctx->dudt;
  } else {
    key = disph_ws_take(ctx, DISPH_WS_PASS, n * (3 * sizeof(double) + sizeof(int)));
    if (!key) return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory sorting particles (n = %zu)", n);
    scr = (double *)(key + n);
    perm = (int *)(scr + 2 * n);
  }
  const int bits = KEY_BITS * ctx->dim;
  if (sorted_keys(ctx, &ks, key, perm, (uint64_t *)scr, (int *)(scr + n), n, bits, nt))
    return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory sorting particles (n = %zu)", n);
  permute_particles(ctx, perm, scr, keep, nt);
  if (!keep) disph_invalidate(ctx, DISPH_STALE_DENSITY);
  if (build_tree(&ctx->tree, key, n, bits) != 0)
    return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory building cells");
  update_boxes(ctx, 1);
  return DISPH_OK;
}

static int push_range(disph_range **out, int *nout, int *cap, const disph_cell *c, int cell,
                      const double s[3]) {
  if (*nout == *cap) {
    int nc = *cap ? 2 * *cap : 256;
    disph_range *r = disph_realloc(*out, (size_t)nc * sizeof *r);
    if (!r) return -1;
    *out = r;
    *cap = nc;
  }
  disph_range *r = &(*out)[(*nout)++];
  r->start = c->start;
  r->count = c->count;
  r->cell = cell;
  for (int d = 0; d < 3; d++) {
    r->shift[d] = s[d];
    r->lo[d] = c->lo[d] + s[d];
    r->hi[d] = c->hi[d] + s[d];
  }
  r->reach = 2.0 * c->hmax;
  return 0;
}

int disph_cells_walk(const disph_ctx *ctx, const double lo[3], const double hi[3], double R,
                     int use_hmax, disph_range **out, int *nout, int *cap) {
  const disph_tree *t = &ctx->tree;
  const int dim = ctx->dim;
  /* The box test of axis_gap in doubled units (centre sums and extents, so
   * nothing is halved: every decision is the same bit for bit), over all
   * three axes (unused ones are 0 for boxes and particles alike); a
   * non-periodic axis never wraps (wrap limit +inf). */
  double gs[3], ge[3], wl[3], wL[3];
  for (int d = 0; d < 3; d++) {
    gs[d] = lo[d] + hi[d];
    ge[d] = hi[d] - lo[d];
    const int per = d < dim && ctx->periodic[d];
    wl[d] = per ? ctx->box_len[d] : INFINITY;
    wL[d] = per ? 2.0 * ctx->box_len[d] : 0.0;
  }
  const double R4 = 4.0 * R * R;
  int stack[128], sp = 0;
  stack[sp++] = 0;
  while (sp) {
    const int ci = stack[--sp];
    const disph_cell *c = &t->cells[ci];
    double Reff = R;
    if (use_hmax && 2.0 * c->hmax > Reff) Reff = 2.0 * c->hmax;
    double d2 = 0;
    for (int d = 0; d < 3; d++) {
      double dd = (c->lo[d] + c->hi[d]) - gs[d];
      dd = dd > wl[d] ? dd - wL[d] : (dd < -wl[d] ? dd + wL[d] : dd); /* centres are in the box */
      double g = fabs(dd) - ((c->hi[d] - c->lo[d]) + ge[d]);
      g = g > 0 ? g : 0.0;
      d2 += g * g;
    }
    if (!(d2 < (use_hmax ? 4.0 * Reff * Reff : R4))) continue;
    if (c->left >= 0) {
      stack[sp++] = c->right; /* left is popped first: curve order */
      stack[sp++] = c->left;
      continue;
    }
    /* Leaf: add every periodic image that is within reach.  Images are
     * enumerated per axis; with 2h < L/2 a particle pair meets the distance
     * test through at most one of them. */
    double shifts[3][3];
    int ns[3] = {1, 1, 1};
    for (int d = 0; d < 3; d++) shifts[d][0] = 0;
    for (int d = 0; d < dim; d++) {
      if (!ctx->periodic[d]) continue;
      ns[d] = 0;
      const double L = ctx->box_len[d];
      for (int im = -1; im <= 1; im++) {
        double s = im * L, g = 0;
        if (c->lo[d] + s > hi[d]) g = c->lo[d] + s - hi[d];
        else if (lo[d] > c->hi[d] + s) g = lo[d] - (c->hi[d] + s);
        if (g < Reff) shifts[d][ns[d]++] = s;
      }
    }
    for (int a = 0; a < ns[0]; a++)
      for (int b = 0; b < ns[1]; b++)
        for (int e = 0; e < ns[2]; e++) {
          const double s[3] = {shifts[0][a], shifts[1][b], shifts[2][e]};
          if (push_range(out, nout, cap, c, ci, s)) return -1;
        }
  }
  return 0;
}

void disph_cand_free(disph_cand *b) {
  free(b->x), free(b->y), free(b->z), free(b->a), free(b->j);
  memset(b, 0, sizeof *b);
}

static int cand_reserve(disph_cand *b, int need) {
  if (need <= b->cap) return 0;
  int c = b->cap ? b->cap : 512;
  while (c < need) c *= 2;
  double *p[4] = {b->x, b->y, b->z, b->a};
  int fail = 0;
  for (int q = 0; q < 4; q++) {
    double *r = disph_realloc(p[q], (size_t)c * sizeof *r);
    if (r) p[q] = r;
    else fail = 1;
  }
  b->x = p[0], b->y = p[1], b->z = p[2], b->a = p[3];
  int *j = disph_realloc(b->j, (size_t)c * sizeof *j);
  if (j) b->j = j;
  else fail = 1;
  if (fail) return -1;
  b->cap = c;
  return 0;
}

/* n candidates in b (room for CAND_PAD more): pad to a multiple of
 * CAND_PAD with entries at infinity, which no list or compaction takes (the
 * AVX2 lists then have no tail) */
#define CAND_PAD 4
static void cand_pad(disph_cand *b, int n) {
  for (; n % CAND_PAD; n++) {
    b->x[n] = b->y[n] = b->z[n] = INFINITY;
    b->a[n] = 0.0;
    b->j[n] = n > 0 ? b->j[n - 1] : 0;
  }
  b->n = n;
}

/* a[m] of the particles [st, st+cnt): aux, or without it (2h)^2 as the
 * force pass computed it (4 h h) */
static void cand_aux(const disph_ctx *ctx, const double *aux, int st, int cnt,
                     double *restrict a) {
  if (aux) {
    memcpy(a, aux + st, (size_t)cnt * sizeof *a);
  } else {
    const double *restrict h = ctx->h + st;
    for (int m = 0; m < cnt; m++) a[m] = 4.0 * h[m] * h[m];
  }
}

int disph_cand_fill(const disph_ctx *ctx, disph_cand *b, const disph_range *rng, int nr,
                    const double lo[3], const double hi[3], double R, int use_reach,
                    const double *aux) {
  int tot = 0;
  for (int a = 0; a < nr; a++) tot += rng[a].count;
  if (cand_reserve(b, tot + CAND_PAD)) return -1; /* enough for every range */
  int n = 0;
  for (int a = 0; a < nr; a++) {
    const disph_range *rg = &rng[a];
    double d2 = 0;
    for (int d = 0; d < 3; d++) {
      const double u = rg->lo[d] - hi[d], v = lo[d] - rg->hi[d];
      const double g = u > v ? u : v;
      d2 += g > 0 ? g * g : 0.0;
    }
    const double Rc = use_reach && rg->reach > R ? rg->reach : R;
    if (!(d2 < Rc * Rc)) continue;
    const int cnt = rg->count, st = rg->start;
    const double sx = rg->shift[0], sy = rg->shift[1], sz = rg->shift[2];
    const double *restrict p = ctx->pos + 3 * (size_t)st;
    double *restrict x = b->x + n, *restrict y = b->y + n, *restrict z = b->z + n,
                     *restrict ba = b->a + n;
    int *restrict j = b->j + n;
    for (int m = 0; m < cnt; m++) {
      x[m] = p[3 * m] + sx;
      y[m] = p[3 * m + 1] + sy;
      z[m] = p[3 * m + 2] + sz;
      j[m] = st + m;
    }
    cand_aux(ctx, aux, st, cnt, ba);
    n += cnt;
  }
  /* Keep only the candidates nearer to [lo, hi] than R (with use_reach:
   * than max(R, 2h_j), 2h_j from aux = (2h_j)^2): most particles of a range
   * near the box lie beyond it.  One left out is farther than R from every
   * point of [lo, hi], so it is in no list the caller builds from the
   * buffer (rounding is monotonic: for x_i in [lo, hi] the computed box
   * distance never exceeds the computed pair distance); the rest keep their
   * order, so no result changes.  It cuts the candidates each particle of
   * the leaf scans by about 2/3. */
  n = disph_cand_compact(b->x, b->y, b->z, b->a, b->j, n, b->x, b->y, b->z, b->a, b->j, lo, hi,
                         R * R, use_reach);
  if (cand_reserve(b, n + CAND_PAD)) return -1;
  cand_pad(b, n);
  return 0;
}

int disph_cand_select(const disph_cand *src, disph_cand *b, const double lo[3],
                      const double hi[3], double R, int use_reach) {
  if (cand_reserve(b, src->n + CAND_PAD)) return -1;
  int n = disph_cand_compact(src->x, src->y, src->z, src->a, src->j, src->n, b->x, b->y, b->z,
                             b->a, b->j, lo, hi, R * R, use_reach);
  cand_pad(b, n);
  return 0;
}

int disph_cand_append(const disph_ctx *ctx, disph_cand *b, int start, int count,
                      const double *aux) {
  if (cand_reserve(b, b->n + count)) return -1;
  for (int m = 0; m < count; m++) {
    const int k = start + m, e = b->n + m;
    b->x[e] = ctx->pos[3 * (size_t)k], b->y[e] = ctx->pos[3 * (size_t)k + 1],
    b->z[e] = ctx->pos[3 * (size_t)k + 2];
    b->j[e] = k;
  }
  cand_aux(ctx, aux, start, count, b->a + b->n);
  return 0;
}
