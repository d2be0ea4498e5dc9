/* kernel.h -- SPH kernels (internal).  Support radius H = 2h for every kernel.
 *
 * W(r, h) = sigma_D / H^D * w(s),  s = r / H,  H = 2h.
 * Cubic spline (M4) and Wendland C2, C4, C6 (Wendland 1995; normalisations as
 * in Dehnen & Aly 2012, MNRAS 425, 1068, written for the support radius).
 * dW/dh = -(D W + r dW/dr) / h, valid for any W = h^-D w(r / h).
 */
#ifndef DISPH_KERNEL_H
#define DISPH_KERNEL_H

#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

typedef struct disph_kernel_def {
  int type;     /* enum disph_kernel */
  int dim;      /* 1, 2, 3 */
  double sigma; /* normalisation for support radius 1 */
} disph_kernel_def;

/* Fill k for (type, dim); returns 0, or -1 for an unknown kernel/dimension. */
int disph_kernel_init(disph_kernel_def *k, int type, int dim);

/* The default target neighbour number: disph_kernel_default_ngb (disph.h). */

/* Reference (non-inline) evaluation used by tests and cold code:
 * W, dW/dr and dW/dh at distance r >= 0 for smoothing length h > 0. */
void disph_kernel_eval(const disph_kernel_def *k, double r, double h, double *w,
                       double *dwdr, double *dwdh);

/* The shape functions, written once for scalars and for SIMD lanes:
 * POS(t) = max(t, 0), SEL(c, a, b) = c ? a : b lane by lane.  Scalar and
 * vector code perform the same IEEE operations in the same order, so every
 * build gives the same bits. */
#define DISPH_SHAPE_BODY(T, POS, SEL, type, dim, s, w, dw)                         \
  do {                                                                           \
    const T t = POS(1.0 - (s));                                                  \
    switch (type) {                                                              \
    case 0: { /* cubic spline */                                                 \
      const T inner_w = 1.0 - 6.0 * (s) * (s) + 6.0 * (s) * (s) * (s);           \
      const T inner_d = -12.0 * (s) + 18.0 * (s) * (s);                          \
      const T outer_w = 2.0 * t * t * t, outer_d = -6.0 * t * t;                 \
      *(w) = SEL((s) < 0.5, inner_w, outer_w);                                   \
      *(dw) = SEL((s) < 0.5, inner_d, outer_d);                                  \
      break;                                                                     \
    }                                                                            \
    case 1: /* Wendland C2 */                                                    \
      if ((dim) == 1) {                                                          \
        const T t2 = t * t;                                                      \
        *(w) = t2 * t * (1.0 + 3.0 * (s));                                       \
        *(dw) = -12.0 * (s) * t2;                                                \
      } else {                                                                   \
        const T t3 = t * t * t;                                                  \
        *(w) = t3 * t * (1.0 + 4.0 * (s));                                       \
        *(dw) = -20.0 * (s) * t3;                                                \
      }                                                                          \
      break;                                                                     \
    case 2: /* Wendland C4 */                                                    \
      if ((dim) == 1) {                                                          \
        const T t4 = t * t * t * t;                                              \
        *(w) = t4 * t * (1.0 + 5.0 * (s) + 8.0 * (s) * (s));                     \
        *(dw) = -14.0 * (s) * t4 * (1.0 + 4.0 * (s));                            \
      } else {                                                                   \
        const T t5 = t * t * t * t * t;                                          \
        *(w) = t5 * t * (1.0 + 6.0 * (s) + (35.0 / 3.0) * (s) * (s));            \
        *(dw) = -(56.0 / 3.0) * (s) * t5 * (1.0 + 5.0 * (s));                    \
      }                                                                          \
      break;                                                                     \
    default: /* Wendland C6 */                                                   \
      if ((dim) == 1) {                                                          \
        const T t6 = t * t * t * t * t * t;                                      \
        *(w) = t6 * t * (1.0 + 7.0 * (s) + 19.0 * (s) * (s) + 21.0 * (s) * (s) * (s)); \
        *(dw) = -6.0 * (s) * t6 * (3.0 + 18.0 * (s) + 35.0 * (s) * (s));         \
      } else {                                                                   \
        const T t7 = t * t * t * t * t * t * t;                                  \
        *(w) = t7 * t * (1.0 + 8.0 * (s) + 25.0 * (s) * (s) + 32.0 * (s) * (s) * (s)); \
        *(dw) = -22.0 * (s) * t7 * (1.0 + 7.0 * (s) + 16.0 * (s) * (s));         \
      }                                                                          \
      break;                                                                     \
    }                                                                            \
  } while (0)

#define DISPH_POS1(t) ((t) > 0.0 ? (t) : 0.0)
#define DISPH_SEL1(c, a, b) ((c) ? (a) : (b))

/* Shape function w(s) and dw/ds for s >= 0; both are zero for s >= 1.
 * `type` and `dim` are meant to be compile-time constants at the call sites
 * in the pair loops (see DISPH_KERNEL_DISPATCH). */
static inline void disph_kernel_shape(int type, int dim, double s, double *w, double *dw) {
  DISPH_SHAPE_BODY(double, DISPH_POS1, DISPH_SEL1, type, dim, s, w, dw);
}

/* ---- SIMD lanes ----------------------------------------------------------
 * The pair loops work on DISPH_LANES = 2 entries at a time with one partial
 * sum per lane, combined in a fixed order: the result depends only on the
 * order of a particle's list.  With GCC/Clang vector extensions a disph_v2d
 * holds the lanes (one SSE2/NEON register); DISPH_NO_SIMD (or another
 * compiler) selects scalar code that does the same per lane, bit for bit. */
#define DISPH_LANES 2 /* the pair loops assume 2 (lane sums are added as [0] + [1]) */
#if defined(__GNUC__) && !defined(DISPH_NO_SIMD)
#define DISPH_SIMD 1
#include <string.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
typedef double disph_v2d __attribute__((vector_size(16)));
typedef long long disph_v2i __attribute__((vector_size(16)));

#define DISPH_V2_LOAD(v, p) memcpy(&(v), (p), sizeof(disph_v2d)) /* unaligned */
#define DISPH_V2_STORE(p, v) memcpy((p), &(v), sizeof(disph_v2d))
#define DISPH_V2_SET1(a) ((disph_v2d){(a), (a)})
#define DISPH_V2_SEL(m, a, b) ((disph_v2d)(((disph_v2i)(a) & (m)) | ((disph_v2i)(b) & ~(m))))
/* lane-wise max(t, 0) and c ? a : b */
#define DISPH_POS2(t) DISPH_V2_SEL((disph_v2i)((t) > 0.0), (t), DISPH_V2_SET1(0.0))
#define DISPH_SEL2(c, a, b) DISPH_V2_SEL((disph_v2i)(c), (a), (b))

/* bit l of the result = (a[l] < b[l]) */
static inline unsigned disph_v2_ltbits(disph_v2d a, disph_v2d b) {
#if defined(__SSE2__)
  return (unsigned)_mm_movemask_pd(_mm_cmplt_pd((__m128d)a, (__m128d)b));
#else
  return (unsigned)(a[0] < b[0]) | (unsigned)(a[1] < b[1]) << 1;
#endif
}

static inline disph_v2d disph_v2_sqrt(disph_v2d a) { /* correctly rounded */
#if defined(__SSE2__)
  return (disph_v2d)_mm_sqrt_pd((__m128d)a);
#else
  return (disph_v2d){sqrt(a[0]), sqrt(a[1])};
#endif
}

static inline void disph_kernel_shape2(int type, int dim, disph_v2d s, disph_v2d *w,
                                       disph_v2d *dw) {
  DISPH_SHAPE_BODY(disph_v2d, DISPH_POS2, DISPH_SEL2, type, dim, s, w, dw);
}

/* Eight entries at once (the AVX-512F paths, in functions compiled for it):
 * the values are computed eight wide and added into the two lanes in the
 * same order, entry m into lane m mod 2 after entry m - 2, so that the sums
 * are bit for bit those of the two-lane loops. */
typedef double disph_v8d __attribute__((vector_size(64)));
typedef long long disph_v8i __attribute__((vector_size(64)));
#define V8_SEL(c, a, b) ((disph_v8d)(((disph_v8i)(a) & (disph_v8i)(c)) | ((disph_v8i)(b) & ~(disph_v8i)(c))))
#define V8_POS(t) V8_SEL((t) > 0.0, (t), (disph_v8d){0})
/* acc OP= v[0..1], v[2..3], v[4..5], v[6..7] in turn (OP: += or -=) */
#define V8_INTO2(acc, v, OP)                                                            \
  do {                                                                                  \
    acc OP(disph_v2d){(v)[0], (v)[1]};                                                  \
    acc OP(disph_v2d){(v)[2], (v)[3]};                                                  \
    acc OP(disph_v2d){(v)[4], (v)[5]};                                                  \
    acc OP(disph_v2d){(v)[6], (v)[7]};                                                  \
  } while (0)

/* Four entries at once (the AVX2 paths), added into the two lanes in the
 * same way: v[0..1] then v[2..3]. */
typedef double disph_v4d __attribute__((vector_size(32)));
typedef long long disph_v4i __attribute__((vector_size(32)));
#define V4_SEL(c, a, b) ((disph_v4d)(((disph_v4i)(a) & (disph_v4i)(c)) | ((disph_v4i)(b) & ~(disph_v4i)(c))))
#define V4_POS(t) V4_SEL((t) > 0.0, (t), (disph_v4d){0})
#define V4_INTO2(acc, v, OP)                                                            \
  do {                                                                                  \
    acc OP(disph_v2d){(v)[0], (v)[1]};                                                  \
    acc OP(disph_v2d){(v)[2], (v)[3]};                                                  \
  } while (0)
#endif

/* Instantiate STMT(TYPE, DIM1) with compile-time kernel type and a flag for
 * D = 1 (the only dimension the Wendland shapes depend on). */
#define DISPH_KERNEL_DISPATCH(type, dim, STMT)                                   \
  do {                                                                           \
    switch ((type) * 2 + ((dim) == 1)) {                                         \
    case 0: STMT(0, 2); break;                                                   \
    case 1: STMT(0, 1); break;                                                   \
    case 2: STMT(1, 2); break;                                                   \
    case 3: STMT(1, 1); break;                                                   \
    case 4: STMT(2, 2); break;                                                   \
    case 5: STMT(2, 1); break;                                                   \
    case 6: STMT(3, 2); break;                                                   \
    default: STMT(3, 1); break;                                                  \
    }                                                                            \
  } while (0)

#endif
