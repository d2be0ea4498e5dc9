/* brute_force.c -- O(N^2) reference sums; see brute_force.h.  Uses nothing of
 * the library but disph_kernel_init() / disph_kernel_eval() (kernel.h). */
#include "brute_force.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "disph.h"
#include "core/kernel.h"

/* M_PI is not in C99 / POSIX without XSI */
static const double PI_ = 3.14159265358979323846;

void bf_params_default(bf_params *p) {
  memset(p, 0, sizeof *p);
  p->dim = 3;
  p->scheme = DISPH_SCHEME_DISPH;
  p->gradh = 1;
  p->kernel = DISPH_KERNEL_CUBIC;
  p->ngb = 0.0;
  p->gamma = 5.0 / 3.0;
  p->alpha = 1.0;
  p->beta = 3.0;
  p->balsara = 0;
  p->cfl = 0.3;
  p->zeta = 0.1;
  p->Z = NULL;
  for (int d = 0; d < 3; d++) {
    p->box_min[d] = 0.0;
    p->box_max[d] = 1.0;
  }
}

/* every n-sized member of bf_result (acc is 3n and handled apart) */
#define BF_SCALARS(X)                                                                    \
  X(S) X(dSdh) X(dSdh_abs) X(rho) X(q) X(P) X(cs) X(f) X(f_scale) X(f_true) X(constraint) \
  X(nngb) X(nngb_lo) X(nngb_hi) X(divv) X(curl) X(divv_scale) X(curl_scale) X(balsara)   \
  X(balsara_scale) X(acc_scale) X(dudt) X(dudt_scale) X(heat) X(heat_scale) X(vsig) X(dt)

int bf_alloc(bf_result *r, size_t n) {
  memset(r, 0, sizeof *r);
  r->n = n;
  const size_t m = n ? n : 1;
  int ok = 1;
#define BF_ALLOC(name) ok &= (r->name = calloc(m, sizeof(double))) != NULL;
  BF_SCALARS(BF_ALLOC)
#undef BF_ALLOC
  ok &= (r->acc = calloc(3 * m, sizeof(double))) != NULL;
  return ok ? 0 : -1;
}

void bf_free(bf_result *r) {
#define BF_FREE(name) free(r->name);
  BF_SCALARS(BF_FREE)
#undef BF_FREE
  free(r->acc);
  memset(r, 0, sizeof *r);
}

double bf_sep(const bf_params *p, const double *xi, const double *xj, double dx[3]) {
  double r2 = 0.0;
  for (int d = 0; d < 3; d++) {
    if (d >= p->dim) {
      dx[d] = 0.0;
      continue;
    }
    double x = xi[d] - xj[d];
    if (p->periodic[d]) {
      const double L = p->box_max[d] - p->box_min[d];
      if (x > 0.5 * L) x -= L;
      else if (x < -0.5 * L) x += L;
    }
    dx[d] = x;
    r2 += x * x;
  }
  return sqrt(r2);
}

static double weight(const bf_params *p, double m, double u, size_t j) {
  if (p->scheme == DISPH_SCHEME_GDISPH) return p->Z[j];
  return p->scheme == DISPH_SCHEME_DISPH ? m * u : m;
}

static double c_dim(int dim) { return dim == 1 ? 2.0 : dim == 2 ? PI_ : 4.0 * PI_ / 3.0; }

static void vel_of(const bf_params *p, const double *vel, size_t i, double v[3]) {
  for (int d = 0; d < 3; d++) v[d] = (vel && d < p->dim) ? vel[3 * i + d] : 0.0;
}

void bf_density(const bf_params *p, size_t n, const double *pos, const double *vel,
                const double *mass, const double *u, const double *h, bf_result *r) {
  disph_kernel_def k;
  disph_kernel_init(&k, p->kernel, p->dim);
  const double g = p->gamma;
  const int D = p->dim;
  for (size_t i = 0; i < n; i++) {
    const double H = 2.0 * h[i];
    const double Hlo = H * (1.0 - 1e-12), Hhi = H * (1.0 + 1e-12);
    double S = 0, dS = 0, dSa = 0, nn = 0, nlo = 0, nhi = 0;
    double div = 0, diva = 0, curl[3] = {0, 0, 0}, curla = 0;
    double vi[3];
    vel_of(p, vel, i, vi);
    for (size_t j = 0; j < n; j++) {
      double dx[3];
      const double rr = bf_sep(p, pos + 3 * i, pos + 3 * j, dx);
      if (rr >= Hhi) continue;
      nhi += 1;
      if (rr < H) nn += 1;
      if (rr < Hlo) nlo += 1;
      double W, dWdr, dWdh;
      disph_kernel_eval(&k, rr, h[i], &W, &dWdr, &dWdh);
      const double wj = weight(p, mass[j], u[j], j);
      S += wj * W;
      dS += wj * dWdh;
      dSa += fabs(wj * dWdh);
      if (j != i && rr > 0) {
        double vj[3], vij[3], gi[3];
        vel_of(p, vel, j, vj);
        for (int d = 0; d < 3; d++) {
          vij[d] = vi[d] - vj[d];
          gi[d] = dWdr * dx[d] / rr;
        }
        const double vg = vij[0] * gi[0] + vij[1] * gi[1] + vij[2] * gi[2];
        div += wj * vg;
        diva += fabs(wj * vg);
        const double cr[3] = {vij[1] * gi[2] - vij[2] * gi[1], vij[2] * gi[0] - vij[0] * gi[2],
                              vij[0] * gi[1] - vij[1] * gi[0]};
        for (int d = 0; d < 3; d++) curl[d] += wj * cr[d];
        curla += fabs(wj) * sqrt(vij[0] * vij[0] + vij[1] * vij[1] + vij[2] * vij[2]) *
                 sqrt(gi[0] * gi[0] + gi[1] * gi[1] + gi[2] * gi[2]);
      }
    }
    r->S[i] = S;
    r->dSdh[i] = dS;
    r->dSdh_abs[i] = dSa;
    r->nngb[i] = nn;
    r->nngb_lo[i] = nlo;
    r->nngb_hi[i] = nhi;
    const double wi = weight(p, mass[i], u[i], i);
    r->constraint[i] = c_dim(D) * pow(H, D) * S / wi;
    const double x = h[i] / (D * S) * dS;
    r->f_true[i] = 1.0 / (1.0 + x);
    if (p->gradh) {
      r->f[i] = r->f_true[i];
      r->f_scale[i] = fabs(r->f[i]) + r->f[i] * r->f[i] * h[i] / (D * S) * dSa;
    } else {
      r->f[i] = 1.0;
      r->f_scale[i] = 1.0;
    }
    if (p->scheme == DISPH_SCHEME_DISPH) {
      r->q[i] = S;
      r->P[i] = (g - 1.0) * S;
      r->rho[i] = S / u[i];
    } else if (p->scheme == DISPH_SCHEME_GDISPH) {
      const double dV = p->Z[i] / S;
      r->rho[i] = mass[i] / dV;
      r->P[i] = (g - 1.0) * mass[i] * u[i] / dV;
      r->q[i] = r->P[i] / (g - 1.0);
    } else {
      r->rho[i] = S;
      r->P[i] = (g - 1.0) * S * u[i];
      r->q[i] = S * u[i];
    }
    r->cs[i] = sqrt(g * (g - 1.0) * u[i]);
    r->divv[i] = -div / S;
    r->divv_scale[i] = diva / S;
    r->curl[i] = sqrt(curl[0] * curl[0] + curl[1] * curl[1] + curl[2] * curl[2]) / S;
    r->curl_scale[i] = curla / S;
    if (p->balsara && D >= 2) {
      const double a = fabs(r->divv[i]), b = r->curl[i], c = 1e-4 * r->cs[i] / h[i];
      r->balsara[i] = a / (a + b + c);
      r->balsara_scale[i] = 1.0 + (r->divv_scale[i] + r->curl_scale[i]) / (a + b + c);
    } else {
      r->balsara[i] = 1.0;
      r->balsara_scale[i] = 1.0;
    }
  }
}

void bf_forces(const bf_params *p, size_t n, const double *pos, const double *vel,
               const double *mass, const double *u, const double *h, bf_result *r) {
  disph_kernel_def k;
  disph_kernel_init(&k, p->kernel, p->dim);
  const double g = p->gamma;
  const int disph = p->scheme == DISPH_SCHEME_DISPH;
  /* per-particle coefficients (brief): a_i = -sum (A_i B_j gi + C_i D_j gj) */
  double *A = malloc(n * sizeof *A), *B = malloc(n * sizeof *B);
  double *C = malloc(n * sizeof *C), *Dc = malloc(n * sizeof *Dc);
  for (size_t i = 0; i < n; i++) {
    if (p->scheme == DISPH_SCHEME_GDISPH) {
      const double Z = p->Z[i], S = r->S[i], Pf = r->P[i] * r->f[i];
      A[i] = Z * Pf / (mass[i] * S * S);
      B[i] = Z;
      C[i] = Z / mass[i];
      Dc[i] = Z * Pf / (S * S);
    } else if (disph) {
      A[i] = (g - 1.0) * u[i] * r->f[i] / r->q[i];
      B[i] = mass[i] * u[i];
      C[i] = (g - 1.0) * u[i];
      Dc[i] = mass[i] * u[i] * r->f[i] / r->q[i];
    } else {
      A[i] = r->f[i] * r->P[i] / (r->rho[i] * r->rho[i]);
      B[i] = mass[i];
      C[i] = 1.0;
      Dc[i] = mass[i] * r->f[i] * r->P[i] / (r->rho[i] * r->rho[i]);
    }
  }
  for (size_t i = 0; i < n; i++) {
    double a[3] = {0, 0, 0}, as = 0, du = 0, dus = 0, ht = 0, hts = 0;
    double vs = 2.0 * r->cs[i];
    double vi[3];
    vel_of(p, vel, i, vi);
    const double Hi = 2.0 * h[i];
    for (size_t j = 0; j < n; j++) {
      if (j == i) continue;
      double dx[3];
      const double rr = bf_sep(p, pos + 3 * i, pos + 3 * j, dx);
      const double Hj = 2.0 * h[j];
      if (!(rr < Hi || rr < Hj) || rr == 0.0) continue;
      double dWi, dWj;
      disph_kernel_eval(&k, rr, h[i], NULL, &dWi, NULL);
      disph_kernel_eval(&k, rr, h[j], NULL, &dWj, NULL);
      double e[3], vj[3], vij[3];
      vel_of(p, vel, j, vj);
      for (int d = 0; d < 3; d++) {
        e[d] = dx[d] / rr;
        vij[d] = vi[d] - vj[d];
      }
      const double w = vij[0] * e[0] + vij[1] * e[1] + vij[2] * e[2];
      const double dWbar = 0.5 * (dWi + dWj);
      /* pressure part: gi = dWi e, gj = dWj e, gbar = dWbar e */
      double coef, dcoef;
      if (p->gradh) {
        coef = A[i] * B[j] * dWi + C[i] * Dc[j] * dWj;
        as += fabs(A[i] * B[j] * dWi) + fabs(C[i] * Dc[j] * dWj);
        dcoef = A[i] * B[j] * dWi;
      } else {
        coef = (A[i] * B[j] + C[i] * Dc[j]) * dWbar;
        as += fabs(A[i] * B[j] * dWbar) + fabs(C[i] * Dc[j] * dWbar);
        dcoef = A[i] * B[j] * dWbar;
      }
      for (int d = 0; d < 3; d++) a[d] -= coef * e[d];
      du += dcoef * w;
      dus += fabs(dcoef * w);
      /* artificial viscosity */
      const double vsij = r->cs[i] + r->cs[j] - p->beta * (w < 0 ? w : 0.0);
      if (vsij > vs) vs = vsij;
      if (p->alpha > 0 && w < 0) {
        const double rhobar = 0.5 * (r->rho[i] + r->rho[j]);
        const double Fbar = 0.5 * (r->balsara[i] + r->balsara[j]);
        const double Pi = -0.5 * p->alpha * Fbar * vsij * w / rhobar;
        const double t = mass[j] * Pi * dWbar;
        for (int d = 0; d < 3; d++) a[d] -= t * e[d];
        as += fabs(t);
        ht += 0.5 * t * w;
        hts += fabs(0.5 * t * w);
      }
    }
    for (int d = 0; d < 3; d++) {
      const double ext = d < p->dim ? p->ext_acc[d] : 0.0;
      r->acc[3 * i + d] = d < p->dim ? a[d] + ext : 0.0;
      as += fabs(ext);
    }
    r->acc_scale[i] = as;
    r->dudt[i] = du + ht;
    r->dudt_scale[i] = dus + hts;
    r->heat[i] = ht;
    r->heat_scale[i] = hts;
    r->vsig[i] = vs;
    r->dt[i] = p->cfl * 2.0 * h[i] / vs;
  }
  free(A);
  free(B);
  free(C);
  free(Dc);
}

double bf_maxdiff(size_t n, int ncomp, const double *a, const double *b, const double *scale,
                  size_t *worst) {
  double m = 0.0;
  size_t wi = 0;
  for (size_t i = 0; i < n; i++) {
    for (int c = 0; c < ncomp; c++) {
      const double x = a[ncomp * i + c], y = b[ncomp * i + c];
      const double s = scale ? scale[i] : fabs(y);
      double e = fabs(x - y);
      if (s > 0) e /= s;
      if (!(e <= m)) { /* also catches NaN */
        m = isnan(e) ? INFINITY : e;
        wi = i;
      }
    }
  }
  if (worst) *worst = wi;
  return m;
}
