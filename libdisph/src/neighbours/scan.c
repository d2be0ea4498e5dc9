/* scan.c -- the candidate scans of the pair loops, with runtime dispatch.
 *
 * A scan computes the squared distances from one particle to a run of at
 * most 64 candidates and a bit mask of those inside the search radius.  The
 * distances are formed with the same IEEE operations in the same order in
 * every variant (dx = x_j - x_i, ((dx dx + dy dy) + dz dz), separate
 * multiplies and adds, never an FMA), and a mask bit is an exact comparison,
 * so every variant gives the same bits: the choice of instruction set never
 * changes a result.  On x86-64 with GCC or Clang the AVX2 variant (4
 * candidates an instruction) is chosen at load time when the CPU has it,
 * an AVX-512F one (8) on request; elsewhere, or built with
 * -DDISPH_NO_SIMD_DISPATCH, the portable loop (SSE2 lanes or scalar) runs.
 * The lists and the compaction store the kept entries in order: with
 * AVX-512F by vcompress, with AVX2 by a permute from a table (PACK4). */
#include <string.h>

#include "core/disph_internal.h"

/* bit m of the result: d2[m] < R2 (density lists) */
static uint64_t scan_r_c(const double *restrict bx, const double *restrict by,
                         const double *restrict bz, int cnt, double x0, double y0, double z0,
                         double R2, double *restrict d2) {
  uint64_t word = 0;
  int m = 0;
#ifdef DISPH_SIMD
  for (; m + 2 <= cnt; m += 2) {
    disph_v2d dx, dy, dz;
    DISPH_V2_LOAD(dx, bx + m);
    DISPH_V2_LOAD(dy, by + m);
    DISPH_V2_LOAD(dz, bz + m);
    dx -= x0, dy -= y0, dz -= z0;
    const disph_v2d q = dx * dx + dy * dy + dz * dz;
    DISPH_V2_STORE(d2 + m, q);
    word |= (uint64_t)disph_v2_ltbits(q, DISPH_V2_SET1(R2)) << m;
  }
#endif
  for (; m < cnt; m++) {
    const double dx = bx[m] - x0, dy = by[m] - y0, dz = bz[m] - z0;
    const double q = dx * dx + dy * dy + dz * dz;
    d2[m] = q;
    word |= (uint64_t)(q < R2) << m;
  }
  return word;
}

/* bit m: 0 < d2[m] < max(Hi2, H2[m]) (force lists: both supports) */
static uint64_t scan_f_c(const double *restrict bx, const double *restrict by,
                         const double *restrict bz, const double *restrict H2, int cnt, double x0,
                         double y0, double z0, double Hi2, double *restrict d2) {
  uint64_t word = 0;
  int m = 0;
#ifdef DISPH_SIMD
  for (; m + 2 <= cnt; m += 2) {
    disph_v2d dx, dy, dz, hj2;
    DISPH_V2_LOAD(dx, bx + m);
    DISPH_V2_LOAD(dy, by + m);
    DISPH_V2_LOAD(dz, bz + m);
    DISPH_V2_LOAD(hj2, H2 + m);
    dx -= x0, dy -= y0, dz -= z0;
    const disph_v2d q = dx * dx + dy * dy + dz * dz;
    DISPH_V2_STORE(d2 + m, q);
    const unsigned in = (disph_v2_ltbits(q, DISPH_V2_SET1(Hi2)) | disph_v2_ltbits(q, hj2)) &
                        disph_v2_ltbits(DISPH_V2_SET1(0.0), q);
    word |= (uint64_t)in << m;
  }
#endif
  for (; m < cnt; m++) {
    const double dx = bx[m] - x0, dy = by[m] - y0, dz = bz[m] - z0;
    const double q = dx * dx + dy * dy + dz * dz;
    d2[m] = q;
    word |= (uint64_t)(((q < Hi2) | (q < H2[m])) & (q > 0.0)) << m;
  }
  return word;
}

/* bit m: boxdist2(candidate m, [lo, hi]) < max(R2, use_a ? A_SLACK a[m] : 0) */
#define A_SLACK (1.0 + 1e-9)
static uint64_t scan_box_c(const double *restrict bx, const double *restrict by,
                           const double *restrict bz, const double *restrict a, int cnt,
                           const double lo[3], const double hi[3], double R2, int use_a) {
  uint64_t word = 0;
  for (int m = 0; m < cnt; m++) {
    const double ax = lo[0] - bx[m], cx = bx[m] - hi[0], ay = lo[1] - by[m], cy = by[m] - hi[1];
    const double az = lo[2] - bz[m], cz = bz[m] - hi[2];
    double gx = ax > cx ? ax : cx, gy = ay > cy ? ay : cy, gz = az > cz ? az : cz;
    gx = gx > 0 ? gx : 0.0, gy = gy > 0 ? gy : 0.0, gz = gz > 0 ? gz : 0.0;
    const double q = gx * gx + gy * gy + gz * gz;
    const double am = use_a ? A_SLACK * a[m] : 0.0;
    word |= (uint64_t)((q < R2) | (q < am)) << m;
  }
  return word;
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(DISPH_NO_SIMD_DISPATCH)
#define DISPH_X86_DISPATCH 1
#include <immintrin.h>

/* the squared distances of the four candidates at bx, by, bz */
__attribute__((target("avx2"))) static inline __m256d dist2_avx2(const double *bx,
                                                                 const double *by,
                                                                 const double *bz, __m256d X,
                                                                 __m256d Y, __m256d Z) {
  const __m256d dx = _mm256_sub_pd(_mm256_loadu_pd(bx), X);
  const __m256d dy = _mm256_sub_pd(_mm256_loadu_pd(by), Y);
  const __m256d dz = _mm256_sub_pd(_mm256_loadu_pd(bz), Z);
  return _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                       _mm256_mul_pd(dz, dz));
}

/* the squared distances of the (up to) eight candidates ld selects */
__attribute__((target("avx512f"))) static inline __m512d dist2_avx512(
    const double *bx, const double *by, const double *bz, __mmask8 ld, __m512d X, __m512d Y,
    __m512d Z) {
  const __m512d dx = _mm512_sub_pd(_mm512_maskz_loadu_pd(ld, bx), X);
  const __m512d dy = _mm512_sub_pd(_mm512_maskz_loadu_pd(ld, by), Y);
  const __m512d dz = _mm512_sub_pd(_mm512_maskz_loadu_pd(ld, bz), Z);
  return _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                       _mm512_mul_pd(dz, dz));
}

__attribute__((target("avx2"))) static uint64_t scan_r_avx2(
    const double *restrict bx, const double *restrict by, const double *restrict bz, int cnt,
    double x0, double y0, double z0, double R2, double *restrict d2) {
  const __m256d X = _mm256_set1_pd(x0), Y = _mm256_set1_pd(y0), Z = _mm256_set1_pd(z0),
                R = _mm256_set1_pd(R2);
  uint64_t word = 0;
  int m = 0;
  for (; m + 4 <= cnt; m += 4) {
    const __m256d q = dist2_avx2(bx + m, by + m, bz + m, X, Y, Z);
    _mm256_storeu_pd(d2 + m, q);
    word |= (uint64_t)(unsigned)_mm256_movemask_pd(_mm256_cmp_pd(q, R, _CMP_LT_OQ)) << m;
  }
  /* the last 0-3 candidates: the portable loop, the same operations */
  if (m < cnt) word |= scan_r_c(bx + m, by + m, bz + m, cnt - m, x0, y0, z0, R2, d2 + m) << m;
  return word;
}

__attribute__((target("avx2"))) static uint64_t scan_f_avx2(
    const double *restrict bx, const double *restrict by, const double *restrict bz,
    const double *restrict H2, int cnt, double x0, double y0, double z0, double Hi2,
    double *restrict d2) {
  const __m256d X = _mm256_set1_pd(x0), Y = _mm256_set1_pd(y0), Z = _mm256_set1_pd(z0),
                Hi = _mm256_set1_pd(Hi2), zero = _mm256_setzero_pd();
  uint64_t word = 0;
  int m = 0;
  for (; m + 4 <= cnt; m += 4) {
    const __m256d q = dist2_avx2(bx + m, by + m, bz + m, X, Y, Z);
    _mm256_storeu_pd(d2 + m, q);
    const __m256d in = _mm256_and_pd(
        _mm256_or_pd(_mm256_cmp_pd(q, Hi, _CMP_LT_OQ),
                     _mm256_cmp_pd(q, _mm256_loadu_pd(H2 + m), _CMP_LT_OQ)),
        _mm256_cmp_pd(q, zero, _CMP_GT_OQ));
    word |= (uint64_t)(unsigned)_mm256_movemask_pd(in) << m;
  }
  if (m < cnt)
    word |= scan_f_c(bx + m, by + m, bz + m, H2 + m, cnt - m, x0, y0, z0, Hi2, d2 + m) << m;
  return word;
}

__attribute__((target("avx512f"))) static uint64_t scan_r_avx512(
    const double *restrict bx, const double *restrict by, const double *restrict bz, int cnt,
    double x0, double y0, double z0, double R2, double *restrict d2) {
  const __m512d X = _mm512_set1_pd(x0), Y = _mm512_set1_pd(y0), Z = _mm512_set1_pd(z0),
                R = _mm512_set1_pd(R2);
  uint64_t word = 0;
  for (int m = 0; m < cnt; m += 8) {
    const __mmask8 ld = cnt - m >= 8 ? (__mmask8)0xff : (__mmask8)((1u << (cnt - m)) - 1u);
    const __m512d q = dist2_avx512(bx + m, by + m, bz + m, ld, X, Y, Z);
    _mm512_mask_storeu_pd(d2 + m, ld, q);
    word |= (uint64_t)(_mm512_cmp_pd_mask(q, R, _CMP_LT_OQ) & ld) << m;
  }
  return word;
}

__attribute__((target("avx512f"))) static uint64_t scan_f_avx512(
    const double *restrict bx, const double *restrict by, const double *restrict bz,
    const double *restrict H2, int cnt, double x0, double y0, double z0, double Hi2,
    double *restrict d2) {
  const __m512d X = _mm512_set1_pd(x0), Y = _mm512_set1_pd(y0), Z = _mm512_set1_pd(z0),
                Hi = _mm512_set1_pd(Hi2), zero = _mm512_setzero_pd();
  uint64_t word = 0;
  for (int m = 0; m < cnt; m += 8) {
    const __mmask8 ld = cnt - m >= 8 ? (__mmask8)0xff : (__mmask8)((1u << (cnt - m)) - 1u);
    const __m512d q = dist2_avx512(bx + m, by + m, bz + m, ld, X, Y, Z);
    _mm512_mask_storeu_pd(d2 + m, ld, q);
    const __mmask8 in = (__mmask8)((_mm512_cmp_pd_mask(q, Hi, _CMP_LT_OQ) |
                                    _mm512_mask_cmp_pd_mask(ld, q, _mm512_maskz_loadu_pd(ld, H2 + m),
                                                            _CMP_LT_OQ)) &
                                   _mm512_cmp_pd_mask(q, zero, _CMP_GT_OQ) & ld);
    word |= (uint64_t)in << m;
  }
  return word;
}

/* the box test of scan_box_c for four candidates: the constants of one box
 * (set once per scan), and the mask of x, y, z (with their a) inside */
typedef struct box4 {
  __m256d L0, L1, L2, H0, H1, H2, R, S;
} box4;
__attribute__((target("avx2"))) static inline box4 box4_set(const double lo[3], const double hi[3],
                                                           double R2, int use_a) {
  box4 b;
  b.L0 = _mm256_set1_pd(lo[0]), b.L1 = _mm256_set1_pd(lo[1]), b.L2 = _mm256_set1_pd(lo[2]);
  b.H0 = _mm256_set1_pd(hi[0]), b.H1 = _mm256_set1_pd(hi[1]), b.H2 = _mm256_set1_pd(hi[2]);
  b.R = _mm256_set1_pd(R2), b.S = _mm256_set1_pd(use_a ? A_SLACK : 0.0);
  return b;
}
__attribute__((target("avx2"))) static inline unsigned box4_in(const box4 *b, __m256d x,
                                                              __m256d y, __m256d z,
                                                              __m256d av) {
  const __m256d zero = _mm256_setzero_pd();
  /* max(max(lo - x, x - hi), 0) per axis: max_pd(a, b) is a > b ? a : b,
   * the ternaries of scan_box_c */
  const __m256d gx = _mm256_max_pd(_mm256_max_pd(_mm256_sub_pd(b->L0, x), _mm256_sub_pd(x, b->H0)), zero);
  const __m256d gy = _mm256_max_pd(_mm256_max_pd(_mm256_sub_pd(b->L1, y), _mm256_sub_pd(y, b->H1)), zero);
  const __m256d gz = _mm256_max_pd(_mm256_max_pd(_mm256_sub_pd(b->L2, z), _mm256_sub_pd(z, b->H2)), zero);
  const __m256d q = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(gx, gx), _mm256_mul_pd(gy, gy)),
                                  _mm256_mul_pd(gz, gz));
  const __m256d am = _mm256_mul_pd(b->S, av);
  return (unsigned)_mm256_movemask_pd(
      _mm256_or_pd(_mm256_cmp_pd(q, b->R, _CMP_LT_OQ), _mm256_cmp_pd(q, am, _CMP_LT_OQ)));
}

__attribute__((target("avx2"))) static uint64_t scan_box_avx2(
    const double *restrict bx, const double *restrict by, const double *restrict bz,
    const double *restrict a, int cnt, const double lo[3], const double hi[3], double R2,
    int use_a) {
  const box4 bc = box4_set(lo, hi, R2, use_a);
  uint64_t word = 0;
  int m = 0;
  for (; m + 4 <= cnt; m += 4) {
    const __m256d av = use_a ? _mm256_loadu_pd(a + m) : _mm256_setzero_pd();
    word |= (uint64_t)box4_in(&bc, _mm256_loadu_pd(bx + m), _mm256_loadu_pd(by + m),
                              _mm256_loadu_pd(bz + m), av)
            << m;
  }
  if (m < cnt) word |= scan_box_c(bx + m, by + m, bz + m, a + m, cnt - m, lo, hi, R2, use_a) << m;
  return word;
}

/* disph_cand_compact with AVX-512F: eight candidates a step, the kept ones
 * stored with vcompress (in place too: a block is loaded before anything is
 * stored over it) */
__attribute__((target("avx512f"))) static int cand_compact_avx512(
    const double *bx, const double *by, const double *bz, const double *a, const int *j, int n,
    double *ox, double *oy, double *oz, double *oa, int *oj, const double lo[3],
    const double hi[3], double R2, int use_a) {
  const __m512d L0 = _mm512_set1_pd(lo[0]), L1 = _mm512_set1_pd(lo[1]), L2 = _mm512_set1_pd(lo[2]);
  const __m512d H0 = _mm512_set1_pd(hi[0]), H1 = _mm512_set1_pd(hi[1]), H2 = _mm512_set1_pd(hi[2]);
  const __m512d R = _mm512_set1_pd(R2), S = _mm512_set1_pd(use_a ? A_SLACK : 0.0),
                zero = _mm512_setzero_pd();
  int w = 0;
  for (int m = 0; m < n; m += 8) {
    const __mmask8 ld = n - m >= 8 ? (__mmask8)0xff : (__mmask8)((1u << (n - m)) - 1u);
    const __m512d x = _mm512_maskz_loadu_pd(ld, bx + m), y = _mm512_maskz_loadu_pd(ld, by + m),
                  z = _mm512_maskz_loadu_pd(ld, bz + m), av = _mm512_maskz_loadu_pd(ld, a + m);
    const __m512i jv = _mm512_maskz_loadu_epi32((__mmask16)ld, j + m);
    const __m512d gx = _mm512_max_pd(_mm512_max_pd(_mm512_sub_pd(L0, x), _mm512_sub_pd(x, H0)), zero);
    const __m512d gy = _mm512_max_pd(_mm512_max_pd(_mm512_sub_pd(L1, y), _mm512_sub_pd(y, H1)), zero);
    const __m512d gz = _mm512_max_pd(_mm512_max_pd(_mm512_sub_pd(L2, z), _mm512_sub_pd(z, H2)), zero);
    const __m512d q = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(gx, gx), _mm512_mul_pd(gy, gy)),
                                    _mm512_mul_pd(gz, gz));
    const __mmask8 in = (__mmask8)((_mm512_cmp_pd_mask(q, R, _CMP_LT_OQ) |
                                    _mm512_cmp_pd_mask(q, _mm512_mul_pd(S, av), _CMP_LT_OQ)) & ld);
    _mm512_mask_compressstoreu_pd(ox + w, in, x);
    _mm512_mask_compressstoreu_pd(oy + w, in, y);
    _mm512_mask_compressstoreu_pd(oz + w, in, z);
    _mm512_mask_compressstoreu_pd(oa + w, in, av);
    _mm512_mask_compressstoreu_epi32(oj + w, (__mmask16)in, jv);
    w += __builtin_popcount((unsigned)in);
  }
  return w;
}


/* AVX2 has no compressed store: a table gives, for each 4-bit mask, the
 * positions of its set bits in order (then zeros), and a permute moves the
 * kept entries to the front.  A block stores four entries at o + w, w <= m,
 * so nothing past the block just loaded is written (in place is safe), and
 * the count advances by the kept ones only. */
static const int32_t PACK4[16][4] = {
    {0, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}, {2, 0, 0, 0}, {0, 2, 0, 0},
    {1, 2, 0, 0}, {0, 1, 2, 0}, {3, 0, 0, 0}, {0, 3, 0, 0}, {1, 3, 0, 0}, {0, 1, 3, 0},
    {2, 3, 0, 0}, {0, 2, 3, 0}, {1, 2, 3, 0}, {0, 1, 2, 3}};

/* the same as a permute of four doubles taken as eight 32-bit halves:
 * entry k -> halves 2k, 2k + 1 */
static const int32_t PACK4_PD[16][8] = {
    {0, 1, 0, 1, 0, 1, 0, 1},
    {0, 1, 0, 1, 0, 1, 0, 1},
    {2, 3, 0, 1, 0, 1, 0, 1},
    {0, 1, 2, 3, 0, 1, 0, 1},
    {4, 5, 0, 1, 0, 1, 0, 1},
    {0, 1, 4, 5, 0, 1, 0, 1},
    {2, 3, 4, 5, 0, 1, 0, 1},
    {0, 1, 2, 3, 4, 5, 0, 1},
    {6, 7, 0, 1, 0, 1, 0, 1},
    {0, 1, 6, 7, 0, 1, 0, 1},
    {2, 3, 6, 7, 0, 1, 0, 1},
    {0, 1, 2, 3, 6, 7, 0, 1},
    {4, 5, 6, 7, 0, 1, 0, 1},
    {0, 1, 4, 5, 6, 7, 0, 1},
    {2, 3, 4, 5, 6, 7, 0, 1},
    {0, 1, 2, 3, 4, 5, 6, 7}};

__attribute__((target("avx2"))) static inline __m256i pack4_pd(unsigned mask) {
  return _mm256_loadu_si256((const __m256i *)PACK4_PD[mask]);
}

__attribute__((target("avx2"))) static inline void store4_pd(double *o, __m256d v, __m256i perm) {
  _mm256_storeu_pd(o, _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(v), perm)));
}

__attribute__((target("avx2"))) static int cand_compact_avx2(
    const double *bx, const double *by, const double *bz, const double *a, const int *j, int n,
    double *ox, double *oy, double *oz, double *oa, int *oj, const double lo[3],
    const double hi[3], double R2, int use_a) {
  const box4 bc = box4_set(lo, hi, R2, use_a);
  int w = 0, m = 0;
  for (; m + 4 <= n; m += 4) {
    const __m256d x = _mm256_loadu_pd(bx + m), y = _mm256_loadu_pd(by + m),
                  z = _mm256_loadu_pd(bz + m), av = _mm256_loadu_pd(a + m);
    const __m128i jv = _mm_loadu_si128((const __m128i *)(j + m));
    const unsigned in = box4_in(&bc, x, y, z, use_a ? av : _mm256_setzero_pd());
    if (!in) continue;
    const __m256i perm = pack4_pd(in);
    store4_pd(ox + w, x, perm);
    store4_pd(oy + w, y, perm);
    store4_pd(oz + w, z, perm);
    store4_pd(oa + w, av, perm);
    const __m128 jp = _mm_permutevar_ps(_mm_castsi128_ps(jv),
                                        _mm_loadu_si128((const __m128i *)PACK4[in]));
    _mm_storeu_si128((__m128i *)(oj + w), _mm_castps_si128(jp));
    w += __builtin_popcount(in);
  }
  for (; m < n; m++) { /* the last 0-3: the portable test */
    const uint64_t in = scan_box_c(bx + m, by + m, bz + m, a + m, 1, lo, hi, R2, use_a);
    if (in) ox[w] = bx[m], oy[w] = by[m], oz[w] = bz[m], oa[w] = a[m], oj[w] = j[m], w++;
  }
  return w;
}

/* the entries of block m (distances q) whose bits `in` sets, appended to the
 * list at nl in order; returns the new length */
__attribute__((target("avx2"))) static inline int list_pack4(double *rl, int *il, int nl,
                                                            __m256d q, unsigned in, int m) {
  store4_pd(rl + nl, q, pack4_pd(in));
  _mm_storeu_si128((__m128i *)(il + nl),
                   _mm_add_epi32(_mm_loadu_si128((const __m128i *)PACK4[in]), _mm_set1_epi32(m)));
  return nl + __builtin_popcount(in);
}

/* disph_list_r / disph_list_f with AVX2: the scans' distances and masks,
 * the kept entries packed to the front with PACK4 */
__attribute__((target("avx2"))) static int list_r_avx2(
    const double *restrict bx, const double *restrict by, const double *restrict bz, int n,
    double x0, double y0, double z0, double R2, double *restrict rl, int *restrict il,
    double *restrict scratch) {
  const __m256d X = _mm256_set1_pd(x0), Y = _mm256_set1_pd(y0), Z = _mm256_set1_pd(z0),
                R = _mm256_set1_pd(R2);
  int nl = 0, m = 0;
  for (; m + 4 <= n; m += 4) {
    const __m256d q = dist2_avx2(bx + m, by + m, bz + m, X, Y, Z);
    const unsigned in = (unsigned)_mm256_movemask_pd(_mm256_cmp_pd(q, R, _CMP_LT_OQ));
    nl = list_pack4(rl, il, nl, q, in, m);
  }
  if (m < n) {
    const uint64_t word = scan_r_c(bx + m, by + m, bz + m, n - m, x0, y0, z0, R2, scratch + m);
    nl = disph_mask_append(word, m, scratch, rl, il, nl);
  }
  return nl;
}

__attribute__((target("avx2"))) static int list_f_avx2(
    const double *restrict bx, const double *restrict by, const double *restrict bz,
    const double *restrict H2, int n, double x0, double y0, double z0, double Hi2,
    double *restrict rl, int *restrict il, double *restrict scratch) {
  const __m256d X = _mm256_set1_pd(x0), Y = _mm256_set1_pd(y0), Z = _mm256_set1_pd(z0),
                Hi = _mm256_set1_pd(Hi2), zero = _mm256_setzero_pd();
  int nl = 0, m = 0;
  for (; m + 4 <= n; m += 4) {
    const __m256d q = dist2_avx2(bx + m, by + m, bz + m, X, Y, Z);
    const unsigned in = (unsigned)_mm256_movemask_pd(_mm256_and_pd(
        _mm256_or_pd(_mm256_cmp_pd(q, Hi, _CMP_LT_OQ),
                     _mm256_cmp_pd(q, _mm256_loadu_pd(H2 + m), _CMP_LT_OQ)),
        _mm256_cmp_pd(q, zero, _CMP_GT_OQ)));
    nl = list_pack4(rl, il, nl, q, in, m);
  }
  if (m < n) {
    const uint64_t word =
        scan_f_c(bx + m, by + m, bz + m, H2 + m, n - m, x0, y0, z0, Hi2, scratch + m);
    nl = disph_mask_append(word, m, scratch, rl, il, nl);
  }
  return nl;
}

/* disph_list_r / disph_list_f with AVX-512F: the distances and the mask of
 * the scans above, and the set entries stored with vcompress (the same
 * values in the same order as the portable lists) */
__attribute__((target("avx512f"))) static int list_r_avx512(
    const double *restrict bx, const double *restrict by, const double *restrict bz, int n,
    double x0, double y0, double z0, double R2, double *restrict rl, int *restrict il,
    double *restrict scratch) {
  (void)scratch;
  const __m512d X = _mm512_set1_pd(x0), Y = _mm512_set1_pd(y0), Z = _mm512_set1_pd(z0),
                R = _mm512_set1_pd(R2);
  const __m512i step = _mm512_set1_epi32(8);
  __m512i idx = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 0, 0, 0, 0, 0, 0, 0, 0);
  int nl = 0;
  for (int m = 0; m < n; m += 8) {
    const __mmask8 ld = n - m >= 8 ? (__mmask8)0xff : (__mmask8)((1u << (n - m)) - 1u);
    const __m512d q = dist2_avx512(bx + m, by + m, bz + m, ld, X, Y, Z);
    const __mmask8 in = (__mmask8)(_mm512_cmp_pd_mask(q, R, _CMP_LT_OQ) & ld);
    _mm512_mask_compressstoreu_pd(rl + nl, in, q);
    _mm512_mask_compressstoreu_epi32(il + nl, (__mmask16)in, idx);
    nl += __builtin_popcount((unsigned)in);
    idx = _mm512_add_epi32(idx, step);
  }
  return nl;
}

__attribute__((target("avx512f"))) static int list_f_avx512(
    const double *restrict bx, const double *restrict by, const double *restrict bz,
    const double *restrict H2, int n, double x0, double y0, double z0, double Hi2,
    double *restrict rl, int *restrict il, double *restrict scratch) {
  (void)scratch;
  const __m512d X = _mm512_set1_pd(x0), Y = _mm512_set1_pd(y0), Z = _mm512_set1_pd(z0),
                Hi = _mm512_set1_pd(Hi2), zero = _mm512_setzero_pd();
  const __m512i step = _mm512_set1_epi32(8);
  __m512i idx = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 0, 0, 0, 0, 0, 0, 0, 0);
  int nl = 0;
  for (int m = 0; m < n; m += 8) {
    const __mmask8 ld = n - m >= 8 ? (__mmask8)0xff : (__mmask8)((1u << (n - m)) - 1u);
    const __m512d q = dist2_avx512(bx + m, by + m, bz + m, ld, X, Y, Z);
    const __mmask8 in = (__mmask8)((_mm512_cmp_pd_mask(q, Hi, _CMP_LT_OQ) |
                                    _mm512_mask_cmp_pd_mask(ld, q, _mm512_maskz_loadu_pd(ld, H2 + m),
                                                            _CMP_LT_OQ)) &
                                   _mm512_cmp_pd_mask(q, zero, _CMP_GT_OQ) & ld);
    _mm512_mask_compressstoreu_pd(rl + nl, in, q);
    _mm512_mask_compressstoreu_epi32(il + nl, (__mmask16)in, idx);
    nl += __builtin_popcount((unsigned)in);
    idx = _mm512_add_epi32(idx, step);
  }
  return nl;
}
#endif

/* the portable lists: the scans 64 candidates at a time (distances into
 * scratch), then the set bits in order */
static int list_r_c(const double *restrict bx, const double *restrict by,
                    const double *restrict bz, int n, double x0, double y0, double z0, double R2,
                    double *restrict rl, int *restrict il, double *restrict scratch) {
  int nl = 0;
  for (int base = 0; base < n; base += 64) {
    const int cnt = n - base < 64 ? n - base : 64;
    const uint64_t word =
        disph_scan_r(bx + base, by + base, bz + base, cnt, x0, y0, z0, R2, scratch + base);
    nl = disph_mask_append(word, base, scratch, rl, il, nl);
  }
  return nl;
}

static int list_f_c(const double *restrict bx, const double *restrict by,
                    const double *restrict bz, const double *restrict H2, int n, double x0,
                    double y0, double z0, double Hi2, double *restrict rl, int *restrict il,
                    double *restrict scratch) {
  int nl = 0;
  for (int base = 0; base < n; base += 64) {
    const int cnt = n - base < 64 ? n - base : 64;
    const uint64_t word = disph_scan_f(bx + base, by + base, bz + base, H2 + base, cnt, x0, y0,
                                       z0, Hi2, scratch + base);
    nl = disph_mask_append(word, base, scratch, rl, il, nl);
  }
  return nl;
}

disph_list_r_fn disph_list_r = list_r_c;
disph_list_f_fn disph_list_f = list_f_c;

static int cand_compact_c(const double *bx, const double *by, const double *bz, const double *a,
                          const int *j, int n, double *ox, double *oy, double *oz, double *oa,
                          int *oj, const double lo[3], const double hi[3], double R2,
                          int use_a) {
  int w = 0;
  for (int base = 0; base < n; base += 64) {
    const int cnt = n - base < 64 ? n - base : 64;
    uint64_t word = disph_scan_box(bx + base, by + base, bz + base, a + base, cnt, lo, hi, R2,
                                   use_a);
    while (word) {
      const int m = base + DISPH_CTZ64(word);
      word &= word - 1;
      ox[w] = bx[m], oy[w] = by[m], oz[w] = bz[m], oa[w] = a[m], oj[w] = j[m];
      w++;
    }
  }
  return w;
}

disph_cand_compact_fn disph_cand_compact = cand_compact_c;
int disph_wide_sums = 0;
disph_scan_box_fn disph_scan_box = scan_box_c;
disph_scan_r_fn disph_scan_r = scan_r_c;
disph_scan_f_fn disph_scan_f = scan_f_c;
static int scan_level = 0;

int disph_scan_set_level(int level) {
#ifdef DISPH_X86_DISPATCH
  __builtin_cpu_init();
  if (level >= 2 && !__builtin_cpu_supports("avx512f")) level = 1;
  if (level >= 1 && !__builtin_cpu_supports("avx2")) level = 0;
  if (level < 0) level = 0;
  if (level > 2) level = 2;
  disph_scan_r = level == 2 ? scan_r_avx512 : level == 1 ? scan_r_avx2 : scan_r_c;
  disph_scan_f = level == 2 ? scan_f_avx512 : level == 1 ? scan_f_avx2 : scan_f_c;
  disph_scan_box = level >= 1 ? scan_box_avx2 : scan_box_c;
  /* 2: AVX-512F (eight wide), 1: AVX2 (four wide), 0: two lanes */
  disph_wide_sums = level >= 1 ? (__builtin_cpu_supports("avx512f") ? 2 : 1) : 0;
  /* the lists with vcompress whenever the CPU has AVX-512F (level >= 1) */
  disph_list_r = disph_wide_sums == 2 ? list_r_avx512 : level >= 1 ? list_r_avx2 : list_r_c;
  disph_list_f = disph_wide_sums == 2 ? list_f_avx512 : level >= 1 ? list_f_avx2 : list_f_c;
  /* the compaction has no AVX2 form: AVX-512F whenever the CPU has it */
  disph_cand_compact = __builtin_cpu_supports("avx512f") && level >= 1 ? cand_compact_avx512
                       : level >= 1                                      ? cand_compact_avx2
                                                                         : cand_compact_c;
#else
  level = 0;
#endif
  scan_level = level;
  return level;
}

int disph_scan_get_level(void) { return scan_level; }

int disph_simd_level(void) {
  if (scan_level == 2) return 3;
  return scan_level == 1 ? (disph_wide_sums == 2 ? 2 : 1) : 0;
}

#ifdef DISPH_X86_DISPATCH
/* AVX2 by default: on the Xeon (Sapphire Rapids) this was tuned on, the
 * AVX-512 scans ran the full step ~7% slower than the AVX2 ones (a lower
 * clock with 512-bit instructions, and the masks cost more to combine);
 * disph_scan_set_level(2) selects them (the tests do, to compare). */
__attribute__((constructor)) static void scan_init(void) { disph_scan_set_level(1); }
#endif
