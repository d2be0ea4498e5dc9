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
 * Everything here is deterministic (stable radix sort, fixed walk order). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "disph_internal.h"

#define DISPH_LEAF_SIZE 8
#define DISPH_GROUP_SIZE 32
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

/* Stable LSD radix sort of (key, idx) pairs on the low `bits` bits. */
static int radix_sort(uint64_t *key, int *idx, size_t n, int bits) {
  uint64_t *k2 = malloc(n * sizeof *k2);
  int *i2 = malloc(n * sizeof *i2);
  if (!k2 || !i2) {
    free(k2);
    free(i2);
    return -1;
  }
  for (int shift = 0; shift < bits; shift += 8) {
    size_t count[257] = {0};
    for (size_t i = 0; i < n; i++) count[((key[i] >> shift) & 0xff) + 1]++;
    for (int b = 0; b < 256; b++) count[b + 1] += count[b];
    for (size_t i = 0; i < n; i++) {
      size_t d = count[(key[i] >> shift) & 0xff]++;
      k2[d] = key[i];
      i2[d] = idx[i];
    }
    memcpy(key, k2, n * sizeof *key);
    memcpy(idx, i2, n * sizeof *idx);
  }
  free(k2);
  free(i2);
  return 0;
}

static int permute_d(double **a, const int *perm, size_t n, int ncomp) {
  if (!*a) return 0;
  double *b = malloc(n * ncomp * sizeof *b);
  if (!b) return -1;
  for (size_t k = 0; k < n; k++)
    for (int c = 0; c < ncomp; c++) b[k * ncomp + c] = (*a)[(size_t)perm[k] * ncomp + c];
  free(*a);
  *a = b;
  return 0;
}

static int new_cell(disph_tree *t) {
  if (t->ncells == t->cap) {
    int cap = t->cap ? 2 * t->cap : 1024;
    disph_cell *c = realloc(t->cells, (size_t)cap * sizeof *c);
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

/* Bounding boxes and hmax bottom-up (children have larger indices). */
static void update_boxes(disph_ctx *ctx, int with_box) {
  disph_tree *t = &ctx->tree;
  for (int c = t->ncells - 1; c >= 0; c--) {
    disph_cell *cl = &t->cells[c];
    if (cl->left < 0) {
      double hm = 0, lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
      for (int k = cl->start; k < cl->start + cl->count; k++) {
        if (ctx->h[k] > hm) hm = ctx->h[k];
        for (int d = 0; d < 3; d++) {
          const double x = ctx->pos[3 * (size_t)k + d];
          if (x < lo[d]) lo[d] = x;
          if (x > hi[d]) hi[d] = x;
        }
      }
      cl->hmax = hm;
      if (with_box)
        for (int d = 0; d < 3; d++) cl->lo[d] = lo[d], cl->hi[d] = hi[d];
    } else {
      const disph_cell *a = &t->cells[cl->left], *b = &t->cells[cl->right];
      cl->hmax = a->hmax > b->hmax ? a->hmax : b->hmax;
      if (with_box)
        for (int d = 0; d < 3; d++) {
          cl->lo[d] = a->lo[d] < b->lo[d] ? a->lo[d] : b->lo[d];
          cl->hi[d] = a->hi[d] > b->hi[d] ? a->hi[d] : b->hi[d];
        }
    }
  }
}

void disph_cells_refresh_h(disph_ctx *ctx) { update_boxes(ctx, 0); }

void disph_cells_free(disph_tree *t) {
  free(t->cells);
  free(t->groups);
  memset(t, 0, sizeof *t);
}

int disph_cells_build(disph_ctx *ctx) {
  const size_t n = ctx->n;
  const int dim = ctx->dim;
  double lo[3] = {0, 0, 0}, scale[3] = {0, 0, 0};
  for (int d = 0; d < dim; d++) {
    double a, b;
    if (ctx->periodic[d]) {
      a = ctx->box_lo[d];
      b = a + ctx->box_len[d];
    } else {
      a = INFINITY;
      b = -INFINITY;
      for (size_t k = 0; k < n; k++) {
        const double x = ctx->pos[3 * k + d];
        a = x < a ? x : a;
        b = x > b ? x : b;
      }
    }
    lo[d] = a;
    scale[d] = b > a ? (double)(1u << KEY_BITS) / (b - a) : 0.0;
  }
  uint64_t *key = malloc(n * sizeof *key);
  int *perm = malloc(n * sizeof *perm);
  if (!key || !perm) {
    free(key);
    free(perm);
    return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory building cells (n = %zu)", n);
  }
  const double kmax = (double)((1u << KEY_BITS) - 1);
  for (size_t k = 0; k < n; k++) {
    uint64_t c[3] = {0, 0, 0};
    for (int d = 0; d < dim; d++) {
      double s = (ctx->pos[3 * k + d] - lo[d]) * scale[d];
      s = s < 0 ? 0 : (s > kmax ? kmax : s);
      c[d] = (uint64_t)s;
    }
    key[k] = dim == 3 ? (spread3(c[0]) | spread3(c[1]) << 1 | spread3(c[2]) << 2)
             : dim == 2 ? (spread2(c[0]) | spread2(c[1]) << 1)
                        : c[0];
    perm[k] = (int)k;
  }
  const int bits = KEY_BITS * dim;
  int rc = radix_sort(key, perm, n, bits);
  /* Apply the permutation to the particle state (state is already in the
   * previous internal order; perm maps new -> old internal index). */
  if (rc == 0) {
    int *order = malloc(n * sizeof *order);
    if (!order) rc = -1;
    else {
      for (size_t k = 0; k < n; k++) order[k] = ctx->order[perm[k]];
      free(ctx->order);
      ctx->order = order;
      for (size_t k = 0; k < n; k++) ctx->rank[order[k]] = (int)k;
    }
  }
  if (rc == 0) {
    /* Results follow the particles only if some of them will survive the
     * next pass (an active subset or caller-set ghost values); otherwise
     * every result is recomputed and is not worth moving. */
    const int keep = ctx->nactive > 0;
    double **d1[] = {&ctx->mass, &ctx->u, &ctx->h, &ctx->S, &ctx->rho, &ctx->P, &ctx->cs,
                     &ctx->f, &ctx->nngb, &ctx->divv, &ctx->curlv, &ctx->balsara,
                     &ctx->dudt, &ctx->vsig, &ctx->dt};
    double **d3[] = {&ctx->pos, &ctx->vel, &ctx->acc};
    const size_t n1 = keep ? sizeof d1 / sizeof d1[0] : 3, n3 = keep ? 3 : 2;
    for (size_t i = 0; rc == 0 && i < n1; i++) rc = permute_d(d1[i], perm, n, 1);
    for (size_t i = 0; rc == 0 && i < n3; i++) rc = permute_d(d3[i], perm, n, 3);
    if (!keep) ctx->have_density = ctx->have_forces = 0;
    if (rc == 0) {
      int32_t *fl = malloc(n * sizeof *fl);
      unsigned char *ac = malloc(n);
      if (!fl || !ac) rc = -1;
      else {
        for (size_t k = 0; k < n; k++) fl[k] = ctx->flags[perm[k]], ac[k] = ctx->active[perm[k]];
        free(ctx->flags);
        free(ctx->active);
        ctx->flags = fl;
        ctx->active = ac;
      }
      if (rc) free(fl), free(ac);
    }
  }
  if (rc != 0) {
    free(key);
    free(perm);
    return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory sorting particles (n = %zu)", n);
  }
  free(perm);

  disph_tree *t = &ctx->tree;
  t->ncells = 0;
  rc = build(t, key, 0, (int)n, bits - 1) < 0 ? -1 : 0;
  free(key);
  if (rc == 0) {
    free(t->groups);
    t->groups = malloc((size_t)t->ncells * sizeof *t->groups);
    if (!t->groups) rc = -1;
    else {
      /* Groups: the largest cells with at most DISPH_GROUP_SIZE particles. */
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
    }
  }
  if (rc != 0) return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory building cells");
  update_boxes(ctx, 1);
  double *pa[3] = {ctx->px, ctx->py, ctx->pz};
  for (int d = 0; d < 3; d++) {
    if (!pa[d]) pa[d] = malloc(n * sizeof(double));
    if (!pa[d]) {
      for (int e = 0; e < 3; e++) free(pa[e]);
      ctx->px = ctx->py = ctx->pz = NULL;
      return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory building cells");
    }
    for (size_t k = 0; k < n; k++) pa[d][k] = ctx->pos[3 * k + d];
  }
  ctx->px = pa[0], ctx->py = pa[1], ctx->pz = pa[2];
  return DISPH_OK;
}

/* Gap between intervals [a0,a1] and [b0,b1] on one axis.  On a periodic axis
 * of length L both lie in the box, and the gap between them on the circle is
 * the minimum-image distance of their centres less both half-widths (exact:
 * if the half-widths add up to L/2 or more, the arcs overlap). */
static inline double axis_gap(double a0, double a1, double b0, double b1, double L, int per) {
  double d = 0.5 * ((b0 + b1) - (a0 + a1));
  if (per) d = d > 0.5 * L ? d - L : (d < -0.5 * L ? d + L : d); /* centres are in the box */
  const double g = fabs(d) - 0.5 * ((a1 - a0) + (b1 - b0));
  return g > 0 ? g : 0.0;
}

static int push_range(disph_range **out, int *nout, int *cap, const disph_cell *c, int cell,
                      const double s[3]) {
  if (*nout == *cap) {
    int nc = *cap ? 2 * *cap : 256;
    disph_range *r = realloc(*out, (size_t)nc * sizeof *r);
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
  int stack[128], sp = 0;
  stack[sp++] = 0;
  while (sp) {
    const int ci = stack[--sp];
    const disph_cell *c = &t->cells[ci];
    double Reff = R;
    if (use_hmax && 2.0 * c->hmax > Reff) Reff = 2.0 * c->hmax;
    double d2 = 0;
    for (int d = 0; d < dim; d++) {
      const double g = axis_gap(lo[d], hi[d], c->lo[d], c->hi[d], ctx->box_len[d], ctx->periodic[d]);
      d2 += g * g;
    }
    if (!(d2 < Reff * Reff)) continue;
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
