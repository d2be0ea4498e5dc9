/* kernel.c -- normalisation constants and reference evaluation of the kernels.
 * Constants for support radius 1 (Dehnen & Aly 2012, Table 1, rescaled):
 *   cubic      : 4/3, 40/(7 pi), 8/pi
 *   Wendland C2: 5/4, 7/pi, 21/(2 pi)
 *   Wendland C4: 3/2, 9/pi, 495/(32 pi)
 *   Wendland C6: 55/32, 78/(7 pi), 1365/(64 pi)
 * tests/c/test_kernel.c checks each by quadrature. */
#include "disph.h"
#include "kernel.h"

int disph_kernel_init(disph_kernel_def *k, int type, int dim) {
  static const double sig[4][3] = {
      {4.0 / 3.0, 40.0 / (7.0 * M_PI), 8.0 / M_PI},
      {5.0 / 4.0, 7.0 / M_PI, 21.0 / (2.0 * M_PI)},
      {3.0 / 2.0, 9.0 / M_PI, 495.0 / (32.0 * M_PI)},
      {55.0 / 32.0, 78.0 / (7.0 * M_PI), 1365.0 / (64.0 * M_PI)},
  };
  if (type < 0 || type > 3 || dim < 1 || dim > 3) return -1;
  k->type = type;
  k->dim = dim;
  k->sigma = sig[type][dim - 1];
  return 0;
}

DISPH_API double disph_kernel_default_ngb(int type, int dim) {
  static const double ngb[4][3] = {
      {4.0, 20.0, 48.0}, {9.0, 28.0, 100.0}, {8.0, 40.0, 200.0}, {10.0, 56.0, 300.0}};
  if (type < 0 || type > 3 || dim < 1 || dim > 3) return 0.0;
  return ngb[type][dim - 1];
}

void disph_kernel_eval(const disph_kernel_def *k, double r, double h, double *w,
                       double *dwdr, double *dwdh) {
  const double H = 2.0 * h, iH = 1.0 / H;
  double norm = k->sigma;
  for (int d = 0; d < k->dim; d++) norm *= iH;
  double ws = 0, dws = 0;
  if (r < H) disph_kernel_shape(k->type, k->dim, r / H, &ws, &dws); /* exactly 0 beyond 2h */
  const double W = norm * ws, dW = norm * dws * iH;
  if (w) *w = W;
  if (dwdr) *dwdr = dW;
  if (dwdh) *dwdh = -(k->dim * W + r * dW) / h;
}

DISPH_API int disph_kernel_values(int kernel, int dim, size_t n, const double *r, const double *h,
                                  double *w, double *dwdr) {
  disph_kernel_def k;
  if (disph_kernel_init(&k, kernel, dim)) return DISPH_ERR_INVALID_ARG;
  if (n && (!r || !h || !w)) return DISPH_ERR_INVALID_ARG;
  for (size_t i = 0; i < n; i++)
    if (!(r[i] >= 0 && h[i] > 0 && isfinite(r[i]) && isfinite(h[i]))) return DISPH_ERR_INVALID_ARG;
  for (size_t i = 0; i < n; i++) disph_kernel_eval(&k, r[i], h[i], w + i, dwdr ? dwdr + i : NULL, NULL);
  return DISPH_OK;
}
