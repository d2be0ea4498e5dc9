/* density.c -- the density pass: smoothing lengths and smoothed sums.
 *
 * For each active particle i, h_i solves the constraint of its formulation
 *     G(h) = C_D (2h)^D S_i(h) / w_i = N_ngb,   S_i = sum_j w_j W(r_ij, h)
 * (SSPH: w = m, S = rho; DISPH: w = U = m u, S = q; the seeds' volume
 * constraint).  With s = r / 2h, (2h)^D W = sigma w(s), so
 *     G = C_D sigma X / w_i,    X = sum_j w_j w(s_j),
 *     h dG/dh = C_D sigma Y / w_i,  Y = - sum_j w_j s_j w'(s_j) >= 0,
 * and the grad-h factor is f = (1 + h/(D S) dS/dh)^-1 = D X / Y.  With h
 * from the number density (DISPH_H_WEIGHT_NUMBER: w = 1 in the constraint)
 * the formulation's S takes its weights at that h, and the grad-h
 * correction is the pair factor f_ij = 1 - G_i / w_j (Hopkins 2013)
 * with G_i = (h/(D n)) dS/dh / (1 + (h/(D n)) dn/dh), kept in ctx->G.
 * G is non-decreasing in h, so a bracket [lo, hi] is kept and Newton steps in
 * log h (exact for uniform density) fall back to bisection when they leave it.
 *
 * Neighbours: one cell walk per group (disph_cells_walk) gives candidate
 * ranges; each leaf of the group gathers the particles of the ranges near it
 * into a flat buffer (disph_cand_fill), and each particle compacts its list
 * from that buffer (distances two at a time, a bit mask, its set bits in
 * order).  The sums run over the list two entries at a time (SIMD lanes, one
 * partial sum per lane, added in a fixed order), so results depend only on
 * the list order, never on threads or the vector width; the velocity
 * divergence and curl reuse w'(s) of the converged sums. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/disph_internal.h"

/* A leaf's candidates are the particles within H_MARGIN 2 hmax of its box; a
 * particle's list holds those within L_MARGIN 2 h.  The list is rebuilt from
 * the leaf's candidates when h leaves it (cheap: no walk), so its margin is
 * small; only a particle whose h outgrows the leaf's candidates walks on its
 * own. */
#define H_MARGIN 1.1
#define L_MARGIN 1.02

typedef struct scratch {
  disph_range *own; /* ranges of a particle's own walk */
  int no, co;
  disph_cand ob; /* candidates of a particle's own walk */
  double *r, *w, *dw; /* list: distance, weight, w'(s) of the last sums */
  double *w2;         /* list: the formulation's weights (h from the number density) */
  int *ix;            /* list: index into the candidate buffer */
  int nl, nlp, cl;    /* list length, padded to DISPH_LANES, capacity */
} scratch;

static int grow_list(scratch *s, int need) {
  if (need <= s->cl) return 0;
  int c = s->cl ? s->cl : 256;
  while (c < need) c *= 2;
  double *r = disph_realloc(s->r, (size_t)c * sizeof *r);
  if (r) s->r = r;
  double *w = disph_realloc(s->w, (size_t)c * sizeof *w);
  if (w) s->w = w;
  double *dw = disph_realloc(s->dw, (size_t)c * sizeof *dw);
  if (dw) s->dw = dw;
  int *ix = disph_realloc(s->ix, (size_t)c * sizeof *ix);
  if (ix) s->ix = ix;
  double *w2 = disph_realloc(s->w2, (size_t)c * sizeof *w2);
  if (w2) s->w2 = w2;
  if (!r || !w || !dw || !ix || !w2) return -1;
  s->cl = c;
  return 0;
}

#if defined(DISPH_SIMD) && defined(__x86_64__) && defined(__GNUC__) && \
    !defined(DISPH_NO_SIMD_DISPATCH)
#define DISPH_WIDE_LISTS 1
#include <immintrin.h>
/* The end of build_list eight entries at a time with AVX-512F: the weights
 * gathered (0 for the padding), the distances' square roots (correctly
 * rounded: the same bits as two at a time). */
__attribute__((target("avx512f"))) static void list_tail_wide(scratch *s, const disph_cand *b,
                                                              const double *sw) {
  const int nl = s->nl, nlp = s->nlp;
  const __m512d zero = _mm512_setzero_pd();
  for (int m = 0; m < nlp; m += 8) {
    const __mmask8 ld = nlp - m >= 8 ? (__mmask8)0xff : (__mmask8)((1u << (nlp - m)) - 1u);
    const __mmask8 re = nl - m >= 8 ? (__mmask8)0xff
                        : nl > m    ? (__mmask8)((1u << (nl - m)) - 1u)
                                    : (__mmask8)0;
    const __m512i ix = _mm512_maskz_loadu_epi32((__mmask16)re, s->ix + m);
    const __m512d w = _mm512_mask_i32gather_pd(zero, re, _mm512_castsi512_si256(ix), b->a, 8);
    _mm512_mask_storeu_pd(s->w + m, ld, w);
    if (sw) {
      const __m512i j = _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), (__mmask16)re, ix,
                                                    b->j, 4);
      const __m512d w2 = _mm512_mask_i32gather_pd(zero, re, _mm512_castsi512_si256(j), sw, 8);
      _mm512_mask_storeu_pd(s->w2 + m, ld, w2);
    }
    _mm512_mask_storeu_pd(s->r + m, ld, _mm512_sqrt_pd(_mm512_maskz_loadu_pd(ld, s->r + m)));
  }
}

/* The same four entries at a time with AVX2 (the roots correctly rounded:
 * the same bits), for the real entries in blocks of four; returns how many
 * it did (build_list does the rest and the padding). */
__attribute__((target("avx2"))) static int list_tail4(scratch *s, const disph_cand *b,
                                                      const double *sw) {
  const int nl = s->nl;
  int m = 0;
  for (; m + 4 <= nl; m += 4) {
    const int *ix = s->ix + m;
    s->w[m] = b->a[ix[0]], s->w[m + 1] = b->a[ix[1]], s->w[m + 2] = b->a[ix[2]],
    s->w[m + 3] = b->a[ix[3]];
    if (sw)
      s->w2[m] = sw[b->j[ix[0]]], s->w2[m + 1] = sw[b->j[ix[1]]], s->w2[m + 2] = sw[b->j[ix[2]]],
      s->w2[m + 3] = sw[b->j[ix[3]]];
    _mm256_storeu_pd(s->r + m, _mm256_sqrt_pd(_mm256_loadu_pd(s->r + m)));
  }
  return m;
}
#endif

/* Neighbour list of the particle at xi within radius R from the candidates
 * b: distances of 64 candidates at a time with a bit mask of those inside,
 * whose set bits are then stored in ascending order; padded with
 * zero-weight entries at r = 2R up to DISPH_LANES.  The weights are the
 * candidates' (b->a), and with sw also sw_j in w2. */
static int build_list(scratch *s, const disph_cand *b, const double *xi, double R,
                      const double *sw) {
  const int nb = b->n;
  if (grow_list(s, nb + DISPH_LANES)) return -1;
  const double R2 = R * R, x0 = xi[0], y0 = xi[1], z0 = xi[2];
  double *restrict d2 = s->dw; /* scratch for the distances */
  const double *restrict bx = b->x, *restrict by = b->y, *restrict bz = b->z;
  double *restrict rl = s->r;
  int *restrict il = s->ix;
  const int nl = disph_list_r(bx, by, bz, nb, x0, y0, z0, R2, rl, il, d2);
  int nlp = nl;
  for (; nlp % DISPH_LANES; nlp++) rl[nlp] = 4.0 * R2, il[nlp] = 0; /* r = 2R, w = 0 */
  s->nl = nl;
  s->nlp = nlp;
  int m0 = 0; /* entries whose weights and roots are done (a multiple of 4) */
#ifdef DISPH_WIDE_LISTS
  if (disph_wide_sums == 2) {
    list_tail_wide(s, b, sw);
    return 0;
  }
  if (disph_wide_sums == 1) m0 = list_tail4(s, b, sw);
#endif
  const double *restrict ba = b->a;
  double *restrict wl = s->w;
  for (int m = m0; m < nlp; m++) wl[m] = m < nl ? ba[il[m]] : 0.0;
  if (sw) {
    const int *restrict bj = b->j;
    double *restrict w2 = s->w2;
    for (int m = m0; m < nl; m++) w2[m] = sw[bj[il[m]]];
    for (int m = nl; m < nlp; m++) w2[m] = 0.0;
  }
#ifdef DISPH_SIMD
  for (int m = m0; m < nlp; m += DISPH_LANES) {
    disph_v2d v;
    DISPH_V2_LOAD(v, rl + m);
    v = disph_v2_sqrt(v);
    DISPH_V2_STORE(rl + m, v);
  }
#else
  for (int m = m0; m < nlp; m++) rl[m] = sqrt(rl[m]);
#endif
  return 0;
}

/* X = sum w ws(s), Y = - sum w s ws'(s), count of s < 1, at smoothing length
 * h; w'(s) of every entry is kept in s->dw.  One partial sum per lane
 * (entry m goes to lane m mod DISPH_LANES), added in a fixed order.  With
 * TWO (sums2) the same loop also gives X2 = sum w2 ws(s), Y2 = - sum w2 s
 * ws'(s): the formulation's sum S at the h that the number density fixes,
 * bit for bit what sums() gives with w2 as the weights. */
#ifdef DISPH_SIMD
#define SUMS_BODY(T, D1, TWO)                                                             \
  for (int m = m0; m < nlp; m += DISPH_LANES) {                                          \
    disph_v2d q, wv, ws, dws;                                                            \
    DISPH_V2_LOAD(q, r + m);                                                             \
    DISPH_V2_LOAD(wv, w + m);                                                            \
    q = q * i2h;                                                                         \
    disph_kernel_shape2(T, D1, q, &ws, &dws);                                           \
    DISPH_V2_STORE(dwl + m, dws);                                                        \
    x += wv * ws;                                                                        \
    y -= wv * q * dws;                                                                   \
    if (TWO) {                                                                           \
      disph_v2d wv2;                                                                     \
      DISPH_V2_LOAD(wv2, w2 + m);                                                        \
      x2 += wv2 * ws;                                                                    \
      y2 -= wv2 * q * dws;                                                               \
    }                                                                                    \
    c -= (disph_v2i)(q < 1.0);                                                           \
  }
#else
#define SUMS_BODY(T, D1, TWO)                                                             \
  for (int m = m0; m < nlp; m += DISPH_LANES)                                            \
    for (int l = 0; l < DISPH_LANES; l++) {                                              \
      const double q = r[m + l] * i2h;                                                   \
      double ws, dws;                                                                    \
      disph_kernel_shape(T, D1, q, &ws, &dws);                                           \
      dwl[m + l] = dws;                                                                  \
      x[l] += w[m + l] * ws;                                                             \
      y[l] -= w[m + l] * q * dws;                                                        \
      if (TWO) {                                                                         \
        x2[l] += w2[m + l] * ws;                                                         \
        y2[l] -= w2[m + l] * q * dws;                                                    \
      }                                                                                  \
      c[l] += q < 1.0;                                                                   \
    }
#endif
#define SUMS_LOOP1(T, D1) SUMS_BODY(T, D1, 0)
#define SUMS_LOOP2(T, D1) SUMS_BODY(T, D1, 1)
static inline void sums_impl(scratch *s, int type, int dim, double h, double *X, double *Y,
                             int *cnt, double *X2, double *Y2, const int TWO) {
  const double i2h = 0.5 / h;
  const double *restrict r = s->r, *restrict w = s->w, *restrict w2 = s->w2;
  double *restrict dwl = s->dw;
  const int nlp = s->nlp;
#ifdef DISPH_SIMD
  disph_v2d x = DISPH_V2_SET1(0.0), y = DISPH_V2_SET1(0.0), x2 = x, y2 = y;
  disph_v2i c = {0, 0};
#else
  double x[DISPH_LANES] = {0}, y[DISPH_LANES] = {0}, x2[DISPH_LANES] = {0}, y2[DISPH_LANES] = {0};
  long long c[DISPH_LANES] = {0};
#endif
  const int m0 = 0; /* the first entry (SUMS_BODY) */
  if (TWO) DISPH_KERNEL_DISPATCH(type, dim, SUMS_LOOP2);
  else DISPH_KERNEL_DISPATCH(type, dim, SUMS_LOOP1);
  *X = x[0] + x[1];
  *Y = y[0] + y[1];
  if (TWO) *X2 = x2[0] + x2[1], *Y2 = y2[0] + y2[1];
  *cnt = (int)(c[0] + c[1]);
}

#if defined(DISPH_SIMD) && defined(__x86_64__) && defined(__GNUC__) && \
    !defined(DISPH_NO_SIMD_DISPATCH)
#define DISPH_WIDE_SUMS 1
/* sums_impl computed eight entries at a time with AVX-512F and added into
 * the two lanes in the same order: entry m still goes to lane m mod 2, after
 * entry m - 2.  Every product is the same IEEE operation on the same
 * operands, so the sums are bit for bit those of sums_impl; only the kernel
 * and the products run four times wider. */
#define WIDE_BODY(VT, VI, NW, POS, SEL, INTO2, T, D1, TWO)                             \
  do {                                                                                  \
  int mw = 0;                                                                           \
  for (; mw + NW <= nlp; mw += NW) {                                                    \
    const int m = mw;                                                                   \
    VT q, wv, ws, dws;                                                                  \
    memcpy(&q, r + m, sizeof q);                                                        \
    memcpy(&wv, w + m, sizeof wv);                                                      \
    q = q * i2h;                                                                        \
    DISPH_SHAPE_BODY(VT, POS, SEL, T, D1, q, &ws, &dws);                                \
    memcpy(dwl + m, &dws, sizeof dws);                                                  \
    const VT px = wv * ws, py = wv * q * dws;                                           \
    INTO2(x, px, +=);                                                                   \
    INTO2(y, py, -=);                                                                   \
    if (TWO) {                                                                          \
      VT wv2;                                                                           \
      memcpy(&wv2, w2 + m, sizeof wv2);                                                 \
      const VT px2 = wv2 * ws, py2 = wv2 * q * dws;                                     \
      INTO2(x2, px2, +=);                                                               \
      INTO2(y2, py2, -=);                                                               \
    }                                                                                   \
    cw -= (VI)(q < 1.0);                                                                \
  }                                                                                     \
  const int m0 = mw; /* the last entries two at a time */                              \
  SUMS_BODY(T, D1, TWO)                                                                 \
  } while (0)
#define WIDE8_LOOP1(T, D1) WIDE_BODY(disph_v8d, disph_v8i, 8, V8_POS, V8_SEL, V8_INTO2, T, D1, 0)
#define WIDE8_LOOP2(T, D1) WIDE_BODY(disph_v8d, disph_v8i, 8, V8_POS, V8_SEL, V8_INTO2, T, D1, 1)
#define WIDE4_LOOP1(T, D1) WIDE_BODY(disph_v4d, disph_v4i, 4, V4_POS, V4_SEL, V4_INTO2, T, D1, 0)
#define WIDE4_LOOP2(T, D1) WIDE_BODY(disph_v4d, disph_v4i, 4, V4_POS, V4_SEL, V4_INTO2, T, D1, 1)
/* the function, for one width (VI the counts' vector, L1 / L2 the loops) */
#define SUMS_WIDE_FN(NAME, TARGET, VI, NW, L1, L2)                                      \
  __attribute__((target(TARGET))) static void NAME(scratch *s, int type, int dim, double h, \
                                                   double *X, double *Y, int *cnt,      \
                                                   double *X2, double *Y2, const int TWO) { \
    const double i2h = 0.5 / h;                                                         \
    const double *restrict r = s->r, *restrict w = s->w, *restrict w2 = s->w2;          \
    double *restrict dwl = s->dw;                                                       \
    const int nlp = s->nlp;                                                             \
    disph_v2d x = DISPH_V2_SET1(0.0), y = DISPH_V2_SET1(0.0), x2 = x, y2 = y;           \
    disph_v2i c = {0, 0};                                                               \
    VI cw = {0};                                                                        \
    if (TWO) DISPH_KERNEL_DISPATCH(type, dim, L2);                                      \
    else DISPH_KERNEL_DISPATCH(type, dim, L1);                                          \
    *X = x[0] + x[1];                                                                   \
    *Y = y[0] + y[1];                                                                   \
    if (TWO) *X2 = x2[0] + x2[1], *Y2 = y2[0] + y2[1];                                  \
    long long ct = c[0] + c[1];                                                         \
    for (int l = 0; l < NW; l++) ct += cw[l];                                           \
    *cnt = (int)ct;                                                                     \
  }
SUMS_WIDE_FN(sums_wide, "avx512f", disph_v8i, 8, WIDE8_LOOP1, WIDE8_LOOP2)
SUMS_WIDE_FN(sums_wide4, "avx2", disph_v4i, 4, WIDE4_LOOP1, WIDE4_LOOP2)
#endif

/* sums (TWO = 0) or sums2 (TWO = 1): eight wide where the CPU allows */
static void sums_any(scratch *s, int type, int dim, double h, double *X, double *Y, int *cnt,
                     double *X2, double *Y2, int TWO) {
#ifdef DISPH_WIDE_SUMS
  if (disph_wide_sums == 2) {
    if (TWO) sums_wide(s, type, dim, h, X, Y, cnt, X2, Y2, 1);
    else sums_wide(s, type, dim, h, X, Y, cnt, NULL, NULL, 0);
    return;
  }
  if (disph_wide_sums == 1) {
    if (TWO) sums_wide4(s, type, dim, h, X, Y, cnt, X2, Y2, 1);
    else sums_wide4(s, type, dim, h, X, Y, cnt, NULL, NULL, 0);
    return;
  }
#endif
  if (TWO) sums_impl(s, type, dim, h, X, Y, cnt, X2, Y2, 1);
  else sums_impl(s, type, dim, h, X, Y, cnt, NULL, NULL, 0);
}
#define sums(s, type, dim, h, X, Y, cnt) sums_any(s, type, dim, h, X, Y, cnt, NULL, NULL, 0)
#define sums2(s, type, dim, h, X, Y, cnt, X2, Y2) sums_any(s, type, dim, h, X, Y, cnt, X2, Y2, 1)

/* Velocity divergence and curl sums of particle k from the list and the w'(s)
 * of its last sums (zero for s >= 1 and for the padding; the self term,
 * r = 0, is skipped): sum_j w_j w'(s)/r (v_ij . x_ij) and the curl's
 * components, one partial sum per lane. */
#ifdef DISPH_SIMD
#define V2_GATHER(v, a, i0, i1) ((v) = (disph_v2d){(a)[i0], (a)[i1]})
#endif
static void divcurl(const disph_ctx *ctx, const scratch *s, const disph_cand *b, size_t k,
                    double out[4]) {
  const double *xi = ctx->pos + 3 * k, *vi = ctx->vel + 3 * k;
  const double *restrict bx = b->x, *restrict by = b->y, *restrict bz = b->z;
  const int *restrict bj = b->j, *restrict ix = s->ix;
  const double *restrict vel = ctx->vel, *restrict r = s->r, *restrict w = s->w,
                         *restrict dw = s->dw;
  const int nlp = s->nlp;
#ifdef DISPH_SIMD
  const disph_v2d zero = DISPH_V2_SET1(0.0);
  disph_v2d dv = zero, cx = zero, cy = zero, cz = zero;
  for (int m = 0; m < nlp; m += DISPH_LANES) {
    disph_v2d rm, wm, dwm, ex, ey, ez, vx, vy, vz;
    DISPH_V2_LOAD(rm, r + m);
    DISPH_V2_LOAD(wm, w + m);
    DISPH_V2_LOAD(dwm, dw + m);
    const int b0 = ix[m], b1 = ix[m + 1];
    const size_t j0 = 3 * (size_t)bj[b0], j1 = 3 * (size_t)bj[b1];
    V2_GATHER(ex, bx, b0, b1);
    V2_GATHER(ey, by, b0, b1);
    V2_GATHER(ez, bz, b0, b1);
    V2_GATHER(vx, vel, j0, j1);
    V2_GATHER(vy, vel + 1, j0, j1);
    V2_GATHER(vz, vel + 2, j0, j1);
    ex = xi[0] - ex, ey = xi[1] - ey, ez = xi[2] - ez;
    vx = vi[0] - vx, vy = vi[1] - vy, vz = vi[2] - vz;
    const disph_v2d g = DISPH_SEL2(rm > 0.0, wm * dwm / rm, zero);
    dv += g * (vx * ex + vy * ey + vz * ez);
    cx += g * (vy * ez - vz * ey);
    cy += g * (vz * ex - vx * ez);
    cz += g * (vx * ey - vy * ex);
  }
#else
  double dv[DISPH_LANES] = {0}, cx[DISPH_LANES] = {0}, cy[DISPH_LANES] = {0},
         cz[DISPH_LANES] = {0};
  for (int m = 0; m < nlp; m += DISPH_LANES)
    for (int l = 0; l < DISPH_LANES; l++) {
      const int bm = ix[m + l];
      const double *vj = vel + 3 * (size_t)bj[bm];
      const double ex = xi[0] - bx[bm], ey = xi[1] - by[bm], ez = xi[2] - bz[bm];
      const double vx = vi[0] - vj[0], vy = vi[1] - vj[1], vz = vi[2] - vj[2];
      const double g = r[m + l] > 0.0 ? w[m + l] * dw[m + l] / r[m + l] : 0.0;
      dv[l] += g * (vx * ex + vy * ey + vz * ez);
      cx[l] += g * (vy * ez - vz * ey);
      cy[l] += g * (vz * ex - vx * ez);
      cz[l] += g * (vx * ey - vy * ex);
    }
#endif
  out[0] = dv[0] + dv[1];
  out[1] = cx[0] + cx[1];
  out[2] = cy[0] + cy[1];
  out[3] = cz[0] + cz[1];
}

/* The velocity gradient of particle k (unscaled, like divcurl's sums):
 * g_ab = sum_j w_j w'(s)/r (v_ij)_a (x_ij)_b, for the Cullen & Dehnen
 * shear limiter (scalar code: it runs only with that switch). */
static void velgrad(const disph_ctx *ctx, const scratch *s, const disph_cand *b, size_t k,
                    double g[9]) {
  const double *xi = ctx->pos + 3 * k, *vi = ctx->vel + 3 * k;
  for (int c = 0; c < 9; c++) g[c] = 0.0;
  for (int m = 0; m < s->nlp; m++) {
    if (!(s->r[m] > 0.0)) continue;
    const int bm = s->ix[m];
    const double *vj = ctx->vel + 3 * (size_t)b->j[bm];
    const double x[3] = {xi[0] - b->x[bm], xi[1] - b->y[bm], xi[2] - b->z[bm]};
    const double w = s->w[m] * s->dw[m] / s->r[m];
    for (int a = 0; a < 3; a++)
      for (int c = 0; c < 3; c++) g[3 * a + c] += w * (vi[a] - vj[a]) * x[c];
  }
}

typedef struct dens_out {
  double *h, *S, *f, *G, *nngb, *divv, *curlv;
} dens_out;

/* What the leaves of one density pass share. */
typedef struct dpass {
  disph_ctx *ctx;
  dens_out o;
  const double *wts, *sw; /* weights of the h constraint, of the smoothed sum S */
  disph_kernel_def kd;
  int dim, ktype, gradh, balsara, hnum, maxit;
  int divcurl; /* div v and curl v: Balsara or a viscosity switch */
  int cullen;  /* the Cullen & Dehnen switch: shear and R too */
  const double *sgnm, *mw; /* sign(div v_j) m_j and m_j of the last pass (cullen) */
  double tol, N, hlim;
  long bad; /* caller index of the failing particle with the smallest index */
  int bad_code;
  char bad_msg[DISPH_ERRLEN];
  int itmax_all;
} dpass;

typedef struct dtls {
  scratch s;
  int itmax;
} dtls;

static const double CD[4] = {0, 2.0, M_PI, 4.0 * M_PI / 3.0};

static void dens_fini(void *user, void *tls) {
  dpass *p = user;
  dtls *t = tls;
#pragma omp critical
  if (t->itmax > p->itmax_all) p->itmax_all = t->itmax;
  scratch *s = &t->s;
  free(s->own), free(s->r), free(s->w), free(s->dw), free(s->ix), free(s->w2);
  disph_cand_free(&s->ob);
}

/* Record the failure of particle k's h solve (the lowest caller index wins,
 * so the message does not depend on the thread count). */
static void dens_failure(dpass *p, const scratch *sp, int k, int nonphys, const char *why, int it,
                         double h, double wi) {
  const disph_ctx *ctx = p->ctx;
  const int maxit = p->maxit;
  const double N = p->N;
#pragma omp critical
  {
    const long ci = ctx->order[k];
    if (p->bad < 0 || ci < p->bad) {
      p->bad = ci;
      p->bad_code = nonphys ? DISPH_ERR_NONPHYSICAL : DISPH_ERR_NOT_CONVERGED;
      if (nonphys)
        snprintf(p->bad_msg, sizeof p->bad_msg,
                 "particle %ld %s: m u = %g (u = %g); a cold particle among hot ones "
                 "(DISPH weights h by U = m u)",
                 ci, why, wi, ctx->u[k]);
      else {
        /* name the cause where the list shows it: a particle alone, or on
         * top of another one (no h can then reach N_ngb) */
        int zeros = 0;
        for (int m = 0; m < sp->nl; m++) zeros += sp->r[m] == 0.0;
        const char *cause = sp->nl <= 1 ? "; it has no neighbour: a particle alone"
                            : zeros >= 2 ? "; it coincides with another particle (r = 0)"
                                         : "";
        snprintf(p->bad_msg, sizeof p->bad_msg,
                 "h[%ld] %s after %d iterations (h = %g, initial %g, ngb = %g)%s", ci, why,
                 it > maxit ? maxit : it, h, ctx->h[k], N, cause);
      }
    }
  }
}

/* div v, |curl v| and, for the Cullen & Dehnen switch, the shear and R of
 * active particle k at its solved h (norm, i2h: its kernel scales). */
static void dens_velocity(dpass *p, scratch *sp, const disph_cand *cur, int k, double h,
                          double norm, double i2h) {
  const disph_ctx *ctx = p->ctx;
  dens_out *op = &p->o;
  const int dim = p->dim, ktype = p->ktype;
  double dc[4];
  divcurl(ctx, sp, cur, (size_t)k, dc);
  const double dv = dc[0], cx = dc[1], cy = dc[2], cz = dc[3];
  const double iS = norm * i2h / op->S[k]; /* dW/dr = norm i2h w'(s) */
  op->divv[k] = -dv * iS;
  op->curlv[k] = sqrt(cx * cx + cy * cy + cz * cz) * iS;
  if (p->cullen) {
    double g[9];
    velgrad(ctx, sp, cur, (size_t)k, g);
    double tr = 0, s2 = 0;
    for (int d = 0; d < dim; d++) tr += -g[4 * d] * iS;
    for (int a2 = 0; a2 < dim; a2++)
      for (int c2 = 0; c2 < dim; c2++) {
        const double sab = -0.5 * (g[3 * a2 + c2] + g[3 * c2 + a2]) * iS -
                           (a2 == c2 ? tr / (double)dim : 0.0);
        s2 += sab * sab;
      }
    ctx->shear2[k] = s2;
    /* R = sum sign(div v_j) m_j W / sum m_j W, div v of the last pass */
    double xr, yr, xm, ym;
    int cr;
    for (int m = 0; m < sp->nl; m++) sp->w[m] = p->sgnm[cur->j[sp->ix[m]]];
    sums(sp, ktype, dim, h, &xr, &yr, &cr);
    for (int m = 0; m < sp->nl; m++) sp->w[m] = p->mw[cur->j[sp->ix[m]]];
    sums(sp, ktype, dim, h, &xm, &ym, &cr);
    ctx->Rdiv[k] = xm > 0 ? xr / xm : 0.0;
  }
}

static int dens_leaf(void *user, void *tls, const disph_cand *lb, const disph_cell *lf, double Rl) {
  dpass *p = user;
  const disph_ctx *ctx = p->ctx;
  dtls *t = tls;
  scratch *sp = &t->s;
  dens_out *op = &p->o;
  const double *wts = p->wts, *sw = p->sw;
  const int dim = p->dim, ktype = p->ktype, gradh = p->gradh,
        hnum = p->hnum, maxit = p->maxit;
  const double tol = p->tol, N = p->N, hlim = p->hlim;
  const disph_kernel_def kd = p->kd;
  int fail = 0;
  for (int k = lf->start; !fail && k < lf->start + lf->count; k++) {
    if (!ctx->active[k]) continue;
    const double wi = wts[k];
    const double *xi = ctx->pos + 3 * (size_t)k;
    double h = ctx->h[k], R = L_MARGIN * 2.0 * h;
    if (R > Rl) R = Rl;
    const disph_cand *cur = lb; /* candidates the list was built from */
    if (build_list(sp, cur, xi, R, hnum ? sw : NULL)) {
      fail = 1;
      break;
    }
    double lo = 0, hi = INFINITY, X = 0, Y = 0, xs = 0, ys = 0;
    int cnt = 0, it, ok = 0, nonphys = 0;
    const char *why = "did not converge";
    for (it = 1; it <= maxit; it++) {
      /* with h from the number density, S's sums ride along (those of the
       * last iteration, at the h accepted, are S's) */
      if (hnum) sums2(sp, ktype, dim, h, &X, &Y, &cnt, &xs, &ys);
      else sums(sp, ktype, dim, h, &X, &Y, &cnt);
      const double G = CD[dim] * kd.sigma * X / wi;
      if (!isfinite(G)) { /* w_i negligible next to its neighbours' weights */
        why = "has a constraint weight too small against its neighbours' (u collapsed?)";
        nonphys = 1;
        break;
      }
      if (G < N) lo = h;
      else hi = h;
      double hn;
      if (Y > 0) hn = h * exp(log(N / G) * X / Y);
      else hn = hi < INFINITY ? sqrt(h * hi) : 2.0 * h; /* no neighbour yet */
      /* Until the root is bracketed, grow by at most 2 per step (the list
       * radius follows) and shrink by at most 1024; once it is, the
       * bracket alone bounds the step (a cap there would crawl back from
       * an overshoot at 2x per iteration). */
      if (hi == INFINITY && hn > 2.0 * h) hn = 2.0 * h;
      if (lo == 0 && hn < h / 1024.0) hn = h / 1024.0;
      if (fabs(hn - h) <= tol * h && Y > 0) {
        ok = 1;
        break;
      }
      if (!(hn > lo && hn < hi)) { /* Newton left the bracket: bisect in log h */
        if (hi < INFINITY) hn = lo > 0 ? sqrt(lo * hi) : 0.5 * hi;
        else hn = 2.0 * lo;
      }
      if (2.0 * hn >= hlim) { /* approach the periodic limit, never cross it */
        const double hmax = 0.5 * hlim * (1.0 - 1e-12);
        if (lo >= hmax * (1.0 - tol)) {
          /* hlim = inf on open axes: h itself overflowed (before: the
           * periodic message there too; seen in the fuzzer's refusals) */
          why = hlim < INFINITY ? "needs 2h above half the periodic box"
                                : "grows without bound: no neighbour within any finite 2h "
                                  "(coinciding particles, or distances beyond ~1e154 whose "
                                  "squares overflow)";
          break;
        }
        hn = 0.5 * ((lo > h ? lo : h) + hmax);
      }
      h = hn;
      if (2.0 * h > R) { /* outside the list: rebuild it */
        R = L_MARGIN * 2.0 * h;
        if (R <= Rl) { /* still inside the leaf's candidates */
          cur = lb;
        } else { /* walk again for this particle */
          R = H_MARGIN * 2.0 * h;
          sp->no = 0;
          if (disph_cells_walk(ctx, xi, xi, R, 0, &sp->own, &sp->no, &sp->co) ||
              disph_cand_fill(ctx, &sp->ob, sp->own, sp->no, xi, xi, R, 0, wts)) {
            fail = 1;
            break;
          }
          cur = &sp->ob;
        }
        if (build_list(sp, cur, xi, R, hnum ? sw : NULL)) {
          fail = 1;
          break;
        }
      } else if (4.0 * L_MARGIN * h < R) { /* list far too long: shorten it */
        R = L_MARGIN * 2.0 * h;
        if (build_list(sp, cur, xi, R, hnum ? sw : NULL)) {
          fail = 1;
          break;
        }
      }
    }
    if (fail) break;
    if (it > t->itmax) t->itmax = it;
    if (!ok) {
      dens_failure(p, sp, k, nonphys, why, it, h, wi);
      continue;
    }
    const double i2h = 0.5 / h;
    double norm = kd.sigma;
    for (int d = 0; d < dim; d++) norm *= i2h;
    double G = 0.0;
    if (hnum) { /* S with the formulation's weights at the solved h */
      /* the list's weights become the formulation's (div v, curl v below) */
      double *wsw = sp->w;
      sp->w = sp->w2, sp->w2 = wsw;
      /* Hopkins (2013): with n = sum W fixing h and S = sum w W,
       * G = (h/(D n)) dS/dh / (1 + (h/(D n)) dn/dh) = (Ys - D Xs) / Y */
      if (gradh) G = (ys - (double)dim * xs) / Y;
      X = xs;
    }
    op->h[k] = h;
    op->S[k] = norm * X;
    if (op->f) op->f[k] = gradh && !hnum ? (double)dim * X / Y : 1.0; /* absent: 1 */
    if (op->G) op->G[k] = G;                                          /* absent: 0 */
    op->nngb[k] = cnt;
    if (p->divcurl) dens_velocity(p, sp, cur, k, h, norm, i2h);
  }
  return fail ? -1 : 0;
}

/* a non-finite output of active particle k */
static int dens_bad(const disph_ctx *ctx, const void *user, const double *aux, size_t k) {
  (void)user, (void)aux;
  return !(isfinite(ctx->S[k]) && isfinite(ctx->rho[k]) && isfinite(disph_P(ctx, k)) &&
           isfinite(ctx->cs[k]) && (!ctx->divv || isfinite(ctx->divv[k])) &&
           (!ctx->curlv || isfinite(ctx->curlv[k])) &&
           (!ctx->f || isfinite(ctx->f[k])) && (!ctx->G || isfinite(ctx->G[k])) &&
           isfinite(ctx->balsara[k]) &&
           isfinite(ctx->h[k]));
}

int disph_density_pass(disph_ctx *ctx, const disph_scheme_def *sch) {
  const size_t n = ctx->n;
  dpass P;
  memset(&P, 0, sizeof P);
  dpass *p = &P;
  p->ctx = ctx;
  const int dim = p->dim = ctx->dim;
  const int avsw = disph_ctx_ipar(ctx, DISPH_PARAM_AV_SWITCH);
  p->ktype = disph_ctx_ipar(ctx, DISPH_PARAM_KERNEL);
  p->gradh = disph_ctx_ipar(ctx, DISPH_PARAM_GRADH);
  p->balsara = disph_ctx_ipar(ctx, DISPH_PARAM_AV_BALSARA) && dim >= 2;
  p->tol = ctx->param[DISPH_PARAM_H_TOL];
  p->maxit = disph_ctx_ipar(ctx, DISPH_PARAM_H_MAX_ITER);
  const double N = p->N = disph_ctx_ngb(ctx);
  const int balsara = p->balsara;
  p->divcurl = balsara || avsw != DISPH_AV_SWITCH_NONE;
  p->cullen = avsw == DISPH_AV_SWITCH_CULLEN;
  disph_kernel_init(&p->kd, p->ktype, dim);
  const double G0 = CD[dim] * p->kd.sigma; /* G of the self term alone */
  if (!(N > G0 * (1.0 + 1e-6)))
    return disph_ctx_seterr(ctx, DISPH_ERR_PARAM,
                            "ngb = %g is too small: the particle itself counts %g for kernel %s "
                            "in %dD",
                            N, G0, disph_kernel_name(p->ktype), dim);
  /* 2h must stay below half the shortest periodic box length (minimum image). */
  double hlim = INFINITY;
  for (int d = 0; d < dim; d++)
    if (ctx->periodic[d] && 0.5 * ctx->box_len[d] < hlim) hlim = 0.5 * ctx->box_len[d];
  p->hlim = hlim;

  const int hnum = p->hnum = disph_ctx_ipar(ctx, DISPH_PARAM_H_WEIGHT) == DISPH_H_WEIGHT_NUMBER;
  /* wts: weights of the h constraint; sw: of the smoothed sum S (the same
   * unless h comes from the number density). */
  /* with sign(div v) m of the last pass for the Cullen & Dehnen switch; in
   * ACC (3 doubles a particle) when every particle is active: the force pass
   * that follows overwrites it, and nothing reads it before (the callers
   * have invalidated the forces), so the pass adds nothing to the peak
   * memory of a step; otherwise (inactive particles keep their
   * accelerations) in the context's pass buffer (kept between passes) */
  const size_t nws = (hnum ? 2 : 1) + (p->cullen ? 1 : 0);
  double *wts = ctx->nactive == 0 && ctx->acc && nws <= 3
                    ? ctx->acc
                    : disph_ws_take(ctx, DISPH_WS_PASS, nws * n * sizeof *wts);
  if (!wts) return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory in the density pass");
  double *sw = hnum ? wts + n : wts;
  /* The outputs are written in place, an active particle's by the thread of
   * its leaf: the neighbour loop reads a particle's own h only (its leaf's
   * search radius, before the leaf runs), the neighbours' weights from wts
   * and their v and positions, none of which the pass writes.  Inactive
   * particles (and div v, curl v when not computed) keep their values.  The
   * callers have invalidated the density fields; disph_density_run restores h
   * on failure. */
  dens_out o;
  o.h = ctx->h, o.S = ctx->S, o.f = ctx->f, o.G = ctx->G, o.nngb = ctx->nngb;
  o.divv = ctx->divv, o.curlv = ctx->curlv;
  sch->weights(ctx, sw);
  double *sgnm = NULL;
  if (p->cullen) {
    sgnm = wts + (nws - 1) * n;
    for (size_t k = 0; k < n; k++)
      sgnm[k] = ctx->divv[k] > 0 ? ctx->mass[k] : ctx->divv[k] < 0 ? -ctx->mass[k] : 0.0;
  }
  p->sgnm = sgnm, p->mw = ctx->mass;
  if (hnum)
    for (size_t k = 0; k < n; k++) wts[k] = 1.0;
  p->o = o;
  p->wts = wts, p->sw = sw;
  p->bad = -1;
  p->bad_code = DISPH_OK;

  disph_ngb_loop lp;
  memset(&lp, 0, sizeof lp);
  lp.margin = H_MARGIN;
  lp.use_reach = 0;
  lp.aux = wts;
  lp.tls_size = sizeof(dtls);
  lp.user = p;
  lp.visit = NULL; /* what the pass does not compute keeps its value in place */
  lp.leaf = dens_leaf;
  lp.fini = dens_fini;
  if (disph_ngb_run(ctx, &lp)) {
    p->bad_code = DISPH_ERR_NOMEM;
    snprintf(p->bad_msg, sizeof p->bad_msg, "out of memory in the density pass");
  }
  if (p->bad_code != DISPH_OK) return disph_ctx_seterr(ctx, p->bad_code, "%s", p->bad_msg);
  const int nt = DISPH_PAR_THREADS(ctx, n);
  (void)nt; /* unused without OpenMP */
#pragma omp parallel for num_threads(nt) schedule(static)
  for (size_t k = 0; k < n; k++)
    if (ctx->active[k]) sch->finalise_density(ctx, k);
  if (sch->uses_eos) {
    int rc = disph_eos_apply(ctx, sch->eos_derivs, sch->eos_derivs);
    if (rc) return rc;
  }
#pragma omp parallel for num_threads(nt) schedule(static)
  for (size_t k = 0; k < n; k++) {
    if (!ctx->active[k]) continue;
    if (balsara) {
      const double a = fabs(ctx->divv[k]);
      ctx->balsara[k] = a / (a + ctx->curlv[k] + 1e-4 * ctx->cs[k] / ctx->h[k]);
    } else {
      ctx->balsara[k] = 1.0;
    }
  }
  ctx->h_iter_max = p->itmax_all;
  if (!p->divcurl && (ctx->divv || ctx->curlv)) {
    /* div v and curl v of an earlier configuration (Balsara or a switch
     * since turned off): no longer computed, and not moved by the re-sort,
     * so they would belong to other particles; released, they read as zeros
     * like arrays never computed (fields.h) */
    free(ctx->divv), free(ctx->curlv);
    ctx->divv = ctx->curlv = NULL;
  }
  disph_cells_refresh_h(ctx);
  /* never OK with a non-finite output: every field the pass writes (curl v,
   * f, G and the Balsara factor too: tests/fuzz found curl v = inf with
   * DISPH_OK); the first such particle is named */
  const size_t kbad = disph_first_bad(ctx, dens_bad, NULL, NULL);
  if (kbad < n) {
    const size_t k = kbad;
    /* div v, curl v: absent (fields.h) without the Balsara factor or a switch */
    const double dvk = ctx->divv ? ctx->divv[k] : 0.0, cvk = ctx->curlv ? ctx->curlv[k] : 0.0;
    /* f, G: absent where they are 1 and 0 (fields.h) */
    const double fk = ctx->f ? ctx->f[k] : 1.0, Gk = ctx->G ? ctx->G[k] : 0.0;
    const double v[10] = {ctx->S[k], ctx->rho[k], disph_P(ctx, k), ctx->cs[k], dvk,
                          cvk, fk, Gk, ctx->balsara[k], ctx->h[k]};
    static const char *const what[10] = {"smoothed sum", "density", "pressure", "sound speed",
                                         "velocity divergence", "velocity curl",
                                         "grad-h factor f", "grad-h term G", "Balsara factor",
                                         "smoothing length"};
    for (int q = 0; q < 10; q++)
      if (!isfinite(v[q]))
        return disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                                "particle %d has a non-finite %s (%g) after the density pass "
                                "(m = %g, u = %g, h = %g)",
                                ctx->order[k], what[q], v[q], ctx->mass[k], ctx->u[k], ctx->h[k]);
  }
  return DISPH_OK;
}

static int density_run(disph_ctx *ctx) {
  const disph_scheme_def *sch = disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME));
  disph_av_switch_start(ctx);
  int rc = disph_eos_check(ctx, sch->ideal_gas_only, sch->name);
  if (!rc && sch->prepare) rc = sch->prepare(ctx, disph_density_pass);
  return rc ? rc : disph_density_pass(ctx, sch);
}

/* A failed pass leaves h as it was (with restore_bytes; a caller that restores
 * h itself on failure, e.g. disph_step from its backup, saves the copy): the
 * SSPH start of GDISPH / DISPH_EOS (prepare) and the final checks of a pass
 * run after h is written (found by tests/fuzz: DISPH_EOS with m = 2.4e-308,
 * rho underflowing to 0). */
int disph_density_run(disph_ctx *ctx, size_t restore_bytes) {
  const size_t n = ctx->n;
  /* the pass writes its outputs in place: until it succeeds none of them is
   * valid (tests/fuzz: a failed pass after a stalled step left div v = inf
   * readable with DISPH_OK); the callers set the flags again on success */
  disph_invalidate(ctx, DISPH_STALE_DENSITY);
  double *h0 = NULL;
  if (restore_bytes) {
    /* in the step's work buffer, at the step's size: the callers that restore
     * h here (disph_compute_density, the opening passes of a step) hold no
     * backup in it, and a step then reuses it.  (A buffer of its own, or a
     * smaller slot that the step frees again, left its pages in the heap,
     * resident: 8 bytes a particle on top of a step's peak.  The pages
     * beyond h0 stay untouched until a step; the step's buffer holds at
     * least 12 doubles a particle.) */
    h0 = disph_ws_take(ctx, DISPH_WS_STEP, restore_bytes);
    if (!h0) return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory in the density pass");
    memcpy(h0, ctx->h, n * sizeof *h0);
  }
  const int rc = density_run(ctx);
  if (rc && h0) {
    memcpy(ctx->h, h0, n * sizeof *h0);
    disph_cells_refresh_h(ctx);
  }
  return rc;
}
