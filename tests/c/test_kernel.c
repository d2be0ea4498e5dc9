/* test_kernel.c -- the SPH kernels of kernel.c, for every kernel and D = 1..3:
 *   - normalisation: integral of W over space = 1 (composite Gauss-Legendre in
 *     r, surface factor 2, 2 pi r, 4 pi r^2; the cubic's kink at s = 1/2 is a
 *     subinterval boundary), to 1e-10, for two values of h;
 *   - W >= 0, dW/dr <= 0 on [0, 2h), W = dW/dr = dW/dh = 0 for r >= 2h;
 *   - dW/dr and dW/dh against central finite differences (relative 1e-6);
 *   - W and dW/dr continuous at the cubic's s = 1/2;
 *   - disph_kernel_init rejects unknown kernels / dimensions, default N_ngb > 0;
 *   - 1D lattice with the default N_ngb: the summed density and
 *     Omega = 1 + (h / (D rho)) d rho / d h are within 1e-3 of the continuum
 *     values 1 and 1.  Without grad-h terms SPH's energy equation is off by
 *     Omega - 1, so Omega - 1 becomes a resolution-independent entropy error
 *     (Sod's star plateaus converge to a velocity ~ (Omega - 1) too high).  The
 *     cubic's 1D default was once 5 (Omega - 1 = 2.1e-2, a 0.7 % plateau error).
 */
#include <math.h>
#include <stdio.h>

#include "disph.h"
#include "core/kernel.h"
#include "testlib.h"

#define GL_N 12

/* M_PI is not in C99 / POSIX without XSI */
static const double PI_ = 3.14159265358979323846;

/* Gauss-Legendre nodes and weights on [-1, 1] by Newton on P_n. */
static void gauss_legendre(int n, double *x, double *w) {
  for (int i = 0; i < n; i++) {
    double z = cos(PI_ * (i + 0.75) / (n + 0.5)), dp = 0;
    for (int it = 0; it < 100; it++) {
      double p0 = 1, p1 = z;
      for (int k = 2; k <= n; k++) {
        const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (fabs(dz) < 1e-16) break;
    }
    x[i] = z;
    w[i] = 2.0 / ((1 - z * z) * dp * dp);
  }
}

static double surface(int dim, double r) {
  return dim == 1 ? 2.0 : dim == 2 ? 2.0 * PI_ * r : 4.0 * PI_ * r * r;
}

/* integral over all space of W(r, h): 2h split into nsub pieces (nsub even so
 * that r = h, s = 1/2, is a boundary). */
static double norm_integral(const disph_kernel_def *k, double h, int nsub) {
  double x[GL_N], w[GL_N];
  gauss_legendre(GL_N, x, w);
  double sum = 0, c = 0; /* Kahan */
  const double H = 2.0 * h, dr = H / nsub;
  for (int s = 0; s < nsub; s++) {
    const double a = s * dr, b = (s + 1) * dr;
    for (int q = 0; q < GL_N; q++) {
      const double r = 0.5 * (a + b) + 0.5 * (b - a) * x[q];
      double W;
      disph_kernel_eval(k, r, h, &W, NULL, NULL);
      const double y = 0.5 * (b - a) * w[q] * W * surface(k->dim, r) - c;
      const double t = sum + y;
      c = (t - sum) - y;
      sum = t;
    }
  }
  return sum;
}

/* Lattice sum S(h) = sum_j W(j dx, h) dx (dx = 1) and h d S / d h, with h
 * solved from 2 (2h) S = N_ngb by fixed-point iteration. */
static void lattice_1d(const disph_kernel_def *k, double ngb, double *bias, double *om1) {
  double h = ngb / 4.0;
  double S = 1, dS = 0;
  for (int it = 0; it < 400; it++) {
    S = 0;
    dS = 0;
    for (int j = -200; j <= 200; j++) {
      double W, dW, dWh;
      disph_kernel_eval(k, fabs((double)j), h, &W, &dW, &dWh);
      S += W;
      dS += dWh;
    }
    h = ngb / (4.0 * S);
  }
  *bias = S - 1.0;
  *om1 = h * dS / S;
}

int main(void) {
  static const char *names[4] = {"cubic", "wendland_c2", "wendland_c4", "wendland_c6"};
  double x[GL_N], w[GL_N];
  gauss_legendre(GL_N, x, w);
  double wsum = 0;
  for (int i = 0; i < GL_N; i++) wsum += w[i];
  CHECK(fabs(wsum - 2.0) < 1e-14, "Gauss-Legendre weights sum to %.17g", wsum);

  for (int type = 0; type < 4; type++) {
    for (int dim = 1; dim <= 3; dim++) {
      disph_kernel_def k;
      CHECK(disph_kernel_init(&k, type, dim) == 0, "init %s D=%d", names[type], dim);
      const double ngb = disph_kernel_default_ngb(type, dim);
      CHECK(ngb > 0, "default ngb %s D=%d = %g", names[type], dim, ngb);

      /* normalisation, two h values and two resolutions */
      double worst_norm = 0;
      const double hs[2] = {1.0, 0.0371};
      for (int ih = 0; ih < 2; ih++) {
        const double I1 = norm_integral(&k, hs[ih], 64), I2 = norm_integral(&k, hs[ih], 512);
        CHECK(fabs(I1 - 1.0) < 1e-10 && fabs(I2 - 1.0) < 1e-10,
              "%s D=%d h=%g: integral W dV = %.15f / %.15f (want 1)", names[type], dim, hs[ih],
              I1, I2);
        if (fabs(I1 - 1) > worst_norm) worst_norm = fabs(I1 - 1);
        if (fabs(I2 - 1) > worst_norm) worst_norm = fabs(I2 - 1);
      }

      /* sign, support, monotonicity and finite differences */
      const double h = 0.73;
      double W0, dW0, dWh0;
      disph_kernel_eval(&k, 0.0, h, &W0, &dW0, &dWh0);
      CHECK(W0 > 0 && dW0 == 0.0, "%s D=%d: W(0) = %g > 0 and dW/dr(0) = %g = 0", names[type],
            dim, W0, dW0);
      double max_dw = 0, max_dwh = 0;
      const int NS = 4000;
      int bad_sign = 0, bad_mono = 0;
      double prevW = W0;
      for (int s = 0; s <= NS; s++) {
        const double r = 2.0 * h * s / NS;
        double W, dW, dWh;
        disph_kernel_eval(&k, r, h, &W, &dW, &dWh);
        if (fabs(dW) > max_dw) max_dw = fabs(dW);
        if (fabs(dWh) > max_dwh) max_dwh = fabs(dWh);
        if (!(W >= 0)) bad_sign++;
        if (!(dW <= 0) || W > prevW) bad_mono++;
        prevW = W;
      }
      CHECK(bad_sign == 0, "%s D=%d: W < 0 at %d samples", names[type], dim, bad_sign);
      CHECK(bad_mono == 0, "%s D=%d: dW/dr > 0 or W increasing at %d samples", names[type], dim,
            bad_mono);
      int bad_outside = 0;
      const double rout[5] = {2.0 * h, 2.0 * h * (1 + 1e-15), 2.0 * h * 1.01, 3.0 * h, 1e3 * h};
      for (int s = 0; s < 5; s++) {
        double W = 1, dW = 1, dWh = 1;
        disph_kernel_eval(&k, rout[s], h, &W, &dW, &dWh);
        if (W != 0.0 || dW != 0.0 || dWh != 0.0) bad_outside++;
      }
      CHECK(bad_outside == 0, "%s D=%d: W, dW/dr, dW/dh not all 0 for r >= 2h (%d radii)",
            names[type], dim, bad_outside);

      /* central differences: step 1e-5 h; points near s = 1/2 (cubic kink)
       * and s = 1 are avoided by the sampling below */
      double worst_r = 0, worst_h = 0;
      const double eps = 1e-5 * h;
      for (int s = 1; s < 200; s++) {
        const double sr = s / 200.0 - 0.0013; /* never 1/2 or a multiple of 1/200 */
        if (type == 0 && fabs(sr - 0.5) < 1e-3) continue;
        const double r = 2.0 * h * sr;
        double W, dW, dWh, Wp, Wm;
        disph_kernel_eval(&k, r, h, &W, &dW, &dWh);
        disph_kernel_eval(&k, r + eps, h, &Wp, NULL, NULL);
        disph_kernel_eval(&k, r - eps, h, &Wm, NULL, NULL);
        const double fd_r = (Wp - Wm) / (2 * eps);
        disph_kernel_eval(&k, r, h + eps, &Wp, NULL, NULL);
        disph_kernel_eval(&k, r, h - eps, &Wm, NULL, NULL);
        const double fd_h = (Wp - Wm) / (2 * eps);
        /* relative 1e-6, with an absolute floor of 1e-9 of the largest value
         * for the tiny values near r = 2h (and the zero of dW/dh) */
        if (fabs(dW) > 1e-3 * max_dw && fabs(fd_r - dW) / fabs(dW) > worst_r)
          worst_r = fabs(fd_r - dW) / fabs(dW);
        if (fabs(dWh) > 1e-3 * max_dwh && fabs(fd_h - dWh) / fabs(dWh) > worst_h)
          worst_h = fabs(fd_h - dWh) / fabs(dWh);
        CHECK(fabs(fd_r - dW) <= 1e-6 * fabs(dW) + 1e-9 * max_dw,
              "%s D=%d r/2h=%.4f: dW/dr %.15g vs FD %.15g", names[type], dim, sr, dW, fd_r);
        CHECK(fabs(fd_h - dWh) <= 1e-6 * fabs(dWh) + 1e-9 * max_dwh,
              "%s D=%d r/2h=%.4f: dW/dh %.15g vs FD %.15g", names[type], dim, sr, dWh, fd_h);
      }
      /* the identity of kernel.h: dW/dh = -(D W + r dW/dr)/h, checked at r = 0.6h */
      {
        double W, dW, dWh;
        disph_kernel_eval(&k, 0.6 * h, h, &W, &dW, &dWh);
        const double id = -(dim * W + 0.6 * h * dW) / h;
        CHECK(fabs(id - dWh) <= 1e-14 * (fabs(dim * W / h) + fabs(0.6 * dW)),
              "%s D=%d: dW/dh identity %g vs %g", names[type], dim, dWh, id);
      }
      if (type == 0) {
        /* continuity at the cubic's kink s = 1/2 (r = h) */
        double Wl, dWl, Wr, dWr;
        disph_kernel_eval(&k, h * (1 - 1e-12), h, &Wl, &dWl, NULL);
        disph_kernel_eval(&k, h * (1 + 1e-12), h, &Wr, &dWr, NULL);
        CHECK(fabs(Wl - Wr) < 1e-10 * W0 && fabs(dWl - dWr) < 1e-10 * max_dw,
              "cubic D=%d: discontinuity at s=1/2: W %g/%g dW %g/%g", dim, Wl, Wr, dWl, dWr);
      }
      printf("kernel %-12s D=%d: |norm-1| = %.2e, FD rel err dW/dr %.1e dW/dh %.1e, N_ngb %g\n",
             names[type], dim, worst_norm, worst_r, worst_h, ngb);
    }
  }
  for (int type = 0; type < 4; type++) {
    disph_kernel_def k;
    disph_kernel_init(&k, type, 1);
    double bias, om1;
    lattice_1d(&k, disph_kernel_default_ngb(type, 1), &bias, &om1);
    CHECK(fabs(bias) < 1e-3 && fabs(om1) < 1e-3,
          "%s 1D lattice at default N_ngb %g: density bias %.2e, Omega - 1 %.2e (want < 1e-3)",
          names[type], disph_kernel_default_ngb(type, 1), bias, om1);
    printf("kernel %-12s 1D lattice, N_ngb %g: density bias %.1e, Omega - 1 %.1e\n", names[type],
           disph_kernel_default_ngb(type, 1), bias, om1);
  }
  disph_kernel_def k;
  CHECK(disph_kernel_init(&k, 4, 3) == -1, "unknown kernel 4 accepted");
  CHECK(disph_kernel_init(&k, -1, 3) == -1, "unknown kernel -1 accepted");
  CHECK(disph_kernel_init(&k, 0, 0) == -1, "dim 0 accepted");
  CHECK(disph_kernel_init(&k, 0, 4) == -1, "dim 4 accepted");
  CHECK(disph_kernel_default_ngb(0, 4) == 0.0, "default ngb for dim 4 not 0");
  return TEST_SUMMARY("test_kernel");
}
