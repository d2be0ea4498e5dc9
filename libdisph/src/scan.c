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
 * -DDISPH_NO_SIMD_DISPATCH, the portable loop (SSE2 lanes or scalar) runs. */
#include <string.h>

#include "disph_internal.h"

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

#if defined(__x86_64__) && defined(__GNUC__) && !defined(DISPH_NO_SIMD_DISPATCH)
#define DISPH_X86_DISPATCH 1
#include <immintrin.h>

__attribute__((target("avx2"))) static uint64_t scan_r_avx2(
    const double *restrict bx, const double *restrict by, const double *restrict bz, int cnt,
    double x0, double y0, double z0, double R2, double *restrict d2) {
  const __m256d X = _mm256_set1_pd(x0), Y = _mm256_set1_pd(y0), Z = _mm256_set1_pd(z0),
                R = _mm256_set1_pd(R2);
  uint64_t word = 0;
  int m = 0;
  for (; m + 4 <= cnt; m += 4) {
    const __m256d dx = _mm256_sub_pd(_mm256_loadu_pd(bx + m), X);
    const __m256d dy = _mm256_sub_pd(_mm256_loadu_pd(by + m), Y);
    const __m256d dz = _mm256_sub_pd(_mm256_loadu_pd(bz + m), Z);
    const __m256d q = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                    _mm256_mul_pd(dz, dz));
    _mm256_storeu_pd(d2 + m, q);
    word |= (uint64_t)(unsigned)_mm256_movemask_pd(_mm256_cmp_pd(q, R, _CMP_LT_OQ)) << m;
  }
  for (; m < cnt; m++) {
    const double dx = bx[m] - x0, dy = by[m] - y0, dz = bz[m] - z0;
    const double q = dx * dx + dy * dy + dz * dz;
    d2[m] = q;
    word |= (uint64_t)(q < R2) << m;
  }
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
    const __m256d dx = _mm256_sub_pd(_mm256_loadu_pd(bx + m), X);
    const __m256d dy = _mm256_sub_pd(_mm256_loadu_pd(by + m), Y);
    const __m256d dz = _mm256_sub_pd(_mm256_loadu_pd(bz + m), Z);
    const __m256d q = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                    _mm256_mul_pd(dz, dz));
    _mm256_storeu_pd(d2 + m, q);
    const __m256d in = _mm256_and_pd(
        _mm256_or_pd(_mm256_cmp_pd(q, Hi, _CMP_LT_OQ),
                     _mm256_cmp_pd(q, _mm256_loadu_pd(H2 + m), _CMP_LT_OQ)),
        _mm256_cmp_pd(q, zero, _CMP_GT_OQ));
    word |= (uint64_t)(unsigned)_mm256_movemask_pd(in) << m;
  }
  for (; m < cnt; m++) {
    const double dx = bx[m] - x0, dy = by[m] - y0, dz = bz[m] - z0;
    const double q = dx * dx + dy * dy + dz * dz;
    d2[m] = q;
    word |= (uint64_t)(((q < Hi2) | (q < H2[m])) & (q > 0.0)) << m;
  }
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
    const __m512d dx = _mm512_sub_pd(_mm512_maskz_loadu_pd(ld, bx + m), X);
    const __m512d dy = _mm512_sub_pd(_mm512_maskz_loadu_pd(ld, by + m), Y);
    const __m512d dz = _mm512_sub_pd(_mm512_maskz_loadu_pd(ld, bz + m), Z);
    const __m512d q = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                    _mm512_mul_pd(dz, dz));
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
    const __m512d dx = _mm512_sub_pd(_mm512_maskz_loadu_pd(ld, bx + m), X);
    const __m512d dy = _mm512_sub_pd(_mm512_maskz_loadu_pd(ld, by + m), Y);
    const __m512d dz = _mm512_sub_pd(_mm512_maskz_loadu_pd(ld, bz + m), Z);
    const __m512d q = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                    _mm512_mul_pd(dz, dz));
    _mm512_mask_storeu_pd(d2 + m, ld, q);
    const __mmask8 in = (__mmask8)((_mm512_cmp_pd_mask(q, Hi, _CMP_LT_OQ) |
                                    _mm512_mask_cmp_pd_mask(ld, q, _mm512_maskz_loadu_pd(ld, H2 + m),
                                                            _CMP_LT_OQ)) &
                                   _mm512_cmp_pd_mask(q, zero, _CMP_GT_OQ) & ld);
    word |= (uint64_t)in << m;
  }
  return word;
}
#endif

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
#else
  level = 0;
#endif
  scan_level = level;
  return level;
}

int disph_scan_get_level(void) { return scan_level; }

#ifdef DISPH_X86_DISPATCH
/* AVX2 by default: on the Xeon (Sapphire Rapids) this was tuned on, the
 * AVX-512 scans ran the full step ~7% slower than the AVX2 ones (a lower
 * clock with 512-bit instructions, and the masks cost more to combine);
 * disph_scan_set_level(2) selects them (the tests do, to compare). */
__attribute__((constructor)) static void scan_init(void) { disph_scan_set_level(1); }
#endif
