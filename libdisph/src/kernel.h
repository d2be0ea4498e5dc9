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

/* Default target neighbour number for (type, dim). */
double disph_kernel_default_ngb(int type, int dim);

/* Reference (non-inline) evaluation used by tests and cold code:
 * W, dW/dr and dW/dh at distance r >= 0 for smoothing length h > 0. */
void disph_kernel_eval(const disph_kernel_def *k, double r, double h, double *w,
                       double *dwdr, double *dwdh);

/* Shape function w(s) and dw/ds for s >= 0; both are zero for s >= 1.
 * Branch-free (selects compile to blends), so loops over neighbours
 * vectorise; `type` and `dim` are meant to be compile-time constants at the
 * call sites in the pair loops (see DISPH_KERNEL_DISPATCH). */
static inline void disph_kernel_shape(int type, int dim, double s, double *w, double *dw) {
  double t = 1.0 - s;
  t = t > 0.0 ? t : 0.0;
  switch (type) {
  case 0: { /* cubic spline */
    const double inner_w = 1.0 - 6.0 * s * s + 6.0 * s * s * s;
    const double inner_d = -12.0 * s + 18.0 * s * s;
    const double outer_w = 2.0 * t * t * t, outer_d = -6.0 * t * t;
    const int in = s < 0.5;
    *w = in ? inner_w : outer_w;
    *dw = in ? inner_d : outer_d;
    return;
  }
  case 1: /* Wendland C2 */
    if (dim == 1) {
      const double t2 = t * t;
      *w = t2 * t * (1.0 + 3.0 * s);
      *dw = -12.0 * s * t2;
    } else {
      const double t3 = t * t * t;
      *w = t3 * t * (1.0 + 4.0 * s);
      *dw = -20.0 * s * t3;
    }
    return;
  case 2: /* Wendland C4 */
    if (dim == 1) {
      const double t4 = t * t * t * t;
      *w = t4 * t * (1.0 + 5.0 * s + 8.0 * s * s);
      *dw = -14.0 * s * t4 * (1.0 + 4.0 * s);
    } else {
      const double t5 = t * t * t * t * t;
      *w = t5 * t * (1.0 + 6.0 * s + (35.0 / 3.0) * s * s);
      *dw = -(56.0 / 3.0) * s * t5 * (1.0 + 5.0 * s);
    }
    return;
  default: /* Wendland C6 */
    if (dim == 1) {
      const double t6 = t * t * t * t * t * t;
      *w = t6 * t * (1.0 + 7.0 * s + 19.0 * s * s + 21.0 * s * s * s);
      *dw = -6.0 * s * t6 * (3.0 + 18.0 * s + 35.0 * s * s);
    } else {
      const double t7 = t * t * t * t * t * t * t;
      *w = t7 * t * (1.0 + 8.0 * s + 25.0 * s * s + 32.0 * s * s * s);
      *dw = -22.0 * s * t7 * (1.0 + 7.0 * s + 16.0 * s * s);
    }
    return;
  }
}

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
