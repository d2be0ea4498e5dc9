/* test_density.c
 * 1. Uniform periodic lattice, uniform u (uniform pressure), every kernel,
 *    D = 1, 2, 3, both schemes, grad-h on/off, with a bulk velocity:
 *    - rho (and q = rho u) equal the analytic lattice sum m sum_L W(|L|, h) over
 *      lattice vectors, evaluated with the h the library returns (1e-12);
 *    - NNGB equals the number of lattice vectors with |L| < 2h;
 *    - h solves the h equation, and is the same for every particle;
 *    - accelerations vanish: |a| < 1e-12 P / (rho h); du/dt = 0 (v_ij = 0);
 *    - grad-h factor: exactly 1 with GRADH = 0; with GRADH = 1 the lattice
 *      value 1/(1 + h/(D S) dS/dh) (which is not 1, except for the 1D
 *      cubic at its default N_ngb = 4, where it is exactly 1; the 1D cubic
 *      also runs at N_ngb = 5).
 * 2. DISPH equals SSPH when u is uniform (random particles, equal masses,
 *    random velocities, AV and Balsara on/off, grad-h on/off, 2D and 3D): h,
 *    rho, P, f, acc, du/dt, vsig agree to 1e-12 (acc, du/dt relative to the
 *    sum of |terms| from the brute force).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/kernel.h"
#include "testlib.h"
#include "testutil.h"

static const char *kname(int k) { return disph_kernel_name(k) ? disph_kernel_name(k) : "?"; }

/* lattice sums over the vectors a k, k in Z^D: S = m sum W, dS/dh, count */
static void lattice_sums(int kernel, int dim, double a, double m, double h, double *S,
                         double *dSdh, double *count) {
  disph_kernel_def k;
  disph_kernel_init(&k, kernel, dim);
  const int K = (int)ceil(2.0 * h / a) + 1;
  const int Ky = dim >= 2 ? K : 0, Kz = dim >= 3 ? K : 0;
  double s = 0, ds = 0, c = 0;
  for (int iz = -Kz; iz <= Kz; iz++)
    for (int iy = -Ky; iy <= Ky; iy++)
      for (int ix = -K; ix <= K; ix++) {
        const double r = a * sqrt((double)ix * ix + (double)iy * iy + (double)iz * iz);
        if (r >= 2.0 * h) continue;
        double W, dWdh;
        disph_kernel_eval(&k, r, h, &W, NULL, &dWdh);
        s += m * W;
        ds += m * dWdh;
        c += 1;
      }
  *S = s;
  *dSdh = ds;
  *count = c;
}

static void test_lattice(int dim, int kernel, int scheme, int gradh, double ngb_set) {
  bf_params p;
  bf_params_default(&p);
  p.dim = dim;
  p.kernel = kernel;
  p.scheme = scheme;
  p.gradh = gradh;
  p.gamma = 1.4;
  p.ngb = ngb_set;
  for (int d = 0; d < 3; d++) {
    p.box_min[d] = -0.5;
    p.box_max[d] = 0.5;
    p.periodic[d] = d < dim;
  }
  const int m = dim == 1 ? 128 : dim == 2 ? 32 : 16;
  const double a = 1.0 / m;
  int ns[3] = {m, m, m};
  const double lo[3] = {-0.5, -0.5, -0.5}, sp[3] = {a, a, a};
  size_t n = 1;
  for (int d = 0; d < dim; d++) n *= (size_t)m;
  tu_set s;
  tu_set_alloc(&s, n);
  tu_lattice(s.pos, dim, ns, lo, sp);
  const double mass = 1.0 / n, u0 = 1.5, v0[3] = {0.3, -0.2, 0.1};
  for (size_t i = 0; i < n; i++) {
    s.mass[i] = mass;
    s.u[i] = u0;
    s.h[i] = 1.1 * a;
    for (int d = 0; d < 3; d++) s.vel[3 * i + d] = v0[d];
  }
  char label[96];
  snprintf(label, sizeof label, "lattice %dD %-11s %-5s gradh=%d ngb=%g", dim, kname(kernel),
           disph_scheme_name(scheme), gradh, ngb_set);
  disph_ctx *ctx = disph_ctx_create();
  const int rc = tu_run(ctx, &p, &s, 1);
  CHECK(rc == 0, "%s: run failed %d", label, rc);
  double *h = NULL, *rho = NULL, *q = NULL, *P = NULL, *f = NULL, *nn = NULL, *acc = NULL,
         *dudt = NULL;
  if (rc == 0) {
    h = tu_field(ctx, DISPH_FIELD_H, n);
    rho = tu_field(ctx, DISPH_FIELD_RHO, n);
    q = tu_field(ctx, DISPH_FIELD_Q, n);
    P = tu_field(ctx, DISPH_FIELD_P, n);
    f = tu_field(ctx, DISPH_FIELD_GRADH, n);
    nn = tu_field(ctx, DISPH_FIELD_NNGB, n);
    acc = tu_field(ctx, DISPH_FIELD_ACC, n);
    dudt = tu_field(ctx, DISPH_FIELD_DUDT, n);
  }
  if (h && rho && q && P && f && nn && acc && dudt) {
    const double ngb = ngb_set > 0 ? ngb_set : disph_kernel_default_ngb(kernel, dim);
    double h_tol = 0;
    disph_ctx_get_param(ctx, DISPH_PARAM_H_TOL, &h_tol);
    const double CD = dim == 1 ? 2.0 : dim == 2 ? 3.14159265358979323846 : 4.18879020478639098;
    double e_rho = 0, e_q = 0, e_f = 0, e_h = 0, e_eq = 0, amax = 0, dumax = 0, f_lat = 0;
    size_t bad_nn = 0, bad_f1 = 0;
    for (size_t i = 0; i < n; i++) {
      double S, dS, cnt;
      lattice_sums(kernel, dim, a, mass, h[i], &S, &dS, &cnt);
      const double fl = 1.0 / (1.0 + h[i] / (dim * S) * dS);
      f_lat = fl;
      e_rho = fmax(e_rho, fabs(rho[i] / S - 1.0));
      e_q = fmax(e_q, fabs(q[i] / (S * u0) - 1.0));
      if (gradh) e_f = fmax(e_f, fabs(f[i] - fl) / fl);
      else if (f[i] != 1.0) bad_f1++;
      if (nn[i] != cnt) bad_nn++;
      e_h = fmax(e_h, fabs(h[i] / h[0] - 1.0));
      /* h equation with the lattice sum; D/|f| * H_TOL allowed (x2) */
      e_eq = fmax(e_eq, fabs(CD * pow(2.0 * h[i], dim) * S / mass / ngb - 1.0) /
                            (dim / fabs(fl) * h_tol));
      const double ascale = P[i] / (rho[i] * h[i]);
      double an = 0;
      for (int d = 0; d < 3; d++) an += acc[3 * i + d] * acc[3 * i + d];
      amax = fmax(amax, sqrt(an) / ascale);
      dumax = fmax(dumax, fabs(dudt[i]));
    }
    printf("%-44s h/a %.4f nngb %4.0f f %.6f |rho/lattice-1| %.1e |a|/(P/rho h) %.1e\n", label,
           h[0] / a, nn[0], f[0], e_rho, amax);
    CHECK(e_rho <= 1e-12, "%s: rho vs lattice sum %.2e", label, e_rho);
    CHECK(e_q <= 1e-12, "%s: q vs lattice sum u %.2e", label, e_q);
    CHECK(bad_nn == 0, "%s: %zu particles with NNGB != lattice count", label, bad_nn);
    CHECK(e_h <= 1e-10, "%s: h not uniform on the lattice (%.2e)", label, e_h);
    CHECK(e_eq <= 2.0, "%s: h equation residual %.2f x the tolerance", label, e_eq);
    CHECK(amax <= 1e-12, "%s: |a| = %.2e P/(rho h) on a uniform lattice", label, amax);
    CHECK(dumax == 0.0, "%s: du/dt = %.2e with v_ij = 0", label, dumax);
    if (gradh) {
      CHECK(e_f <= 1e-12, "%s: f vs lattice value %.2e", label, e_f);
      /* the cubic B-spline is a partition of unity on a 1D lattice when
       * 2h / a is an integer (the default N_ngb = 4: 2h = 2a), and there
       * f = 1; everywhere else f != 1 and the test is not trivial */
      if (dim == 1 && kernel == DISPH_KERNEL_CUBIC && ngb == 4.0)
        CHECK(fabs(f_lat - 1.0) < 1e-12, "%s: lattice f = %.15f: expected 1", label, f_lat);
      else
        CHECK(fabs(f_lat - 1.0) > 1e-6, "%s: lattice f = %.9f: expected != 1", label, f_lat);
    } else {
      CHECK(bad_f1 == 0, "%s: %zu particles with f != 1 without grad-h", label, bad_f1);
    }
  }
  free(h);
  free(rho);
  free(q);
  free(P);
  free(f);
  free(nn);
  free(acc);
  free(dudt);
  disph_ctx_free(ctx);
  tu_set_free(&s);
}

/* DISPH == SSPH for uniform u and equal masses */
static void test_uniform_u(int dim, int gradh, double alpha, int balsara, size_t n, double h_tol) {
  bf_params p;
  bf_params_default(&p);
  p.dim = dim;
  p.gradh = gradh;
  p.alpha = alpha;
  p.balsara = balsara;
  for (int d = 0; d < 3; d++) {
    p.box_min[d] = 0.0;
    p.box_max[d] = 1.0;
    p.periodic[d] = d < dim;
  }
  tu_rng rng;
  tu_rng_seed(&rng, 77 + dim);
  tu_set s;
  tu_set_alloc(&s, n);
  const double a = tu_spacing(&p, n);
  for (size_t i = 0; i < n; i++) {
    for (int d = 0; d < 3; d++) {
      s.pos[3 * i + d] = d < dim ? tu_uniform(&rng) : 0.0;
      s.vel[3 * i + d] = d < dim ? 2.0 * tu_uniform(&rng) - 1.0 : 0.0;
    }
    s.mass[i] = 1.0 / n;
    s.u[i] = 2.5;
    s.h[i] = 1.2 * a;
  }
  char label[96];
  snprintf(label, sizeof label, "uniform u %dD gradh=%d alpha=%g balsara=%d", dim, gradh, alpha,
           balsara);
  enum { NF = 9 };
  const int ids[NF] = {DISPH_FIELD_H,    DISPH_FIELD_RHO,  DISPH_FIELD_P,
                       DISPH_FIELD_GRADH, DISPH_FIELD_ACC, DISPH_FIELD_DUDT,
                       DISPH_FIELD_VSIG, DISPH_FIELD_CS,   DISPH_FIELD_BALSARA};
  double *out[2][NF];
  int ok = 1;
  for (int sc = 0; sc < 2; sc++) {
    p.scheme = sc;
    disph_ctx *ctx = disph_ctx_create();
    CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_H_TOL, h_tol) == 0, "H_TOL %g", h_tol);
    const int rc = tu_run(ctx, &p, &s, 1);
    CHECK(rc == 0, "%s %s: run failed %d", label, disph_scheme_name(sc), rc);
    for (int k = 0; k < NF; k++) {
      out[sc][k] = rc == 0 ? tu_field(ctx, ids[k], n) : NULL;
      if (!out[sc][k]) ok = 0;
    }
    disph_ctx_free(ctx);
  }
  if (ok) {
    /* scales from the SSPH brute force with the SSPH h */
    bf_result r;
    bf_alloc(&r, n);
    p.scheme = DISPH_SCHEME_SSPH;
    bf_density(&p, n, s.pos, s.vel, s.mass, s.u, out[0][0], &r);
    bf_forces(&p, n, s.pos, s.vel, s.mass, s.u, out[0][0], &r);
    const double eh = bf_maxdiff(n, 1, out[1][0], out[0][0], NULL, NULL);
    const double erho = bf_maxdiff(n, 1, out[1][1], out[0][1], NULL, NULL);
    const double eP = bf_maxdiff(n, 1, out[1][2], out[0][2], NULL, NULL);
    const double ef = bf_maxdiff(n, 1, out[1][3], out[0][3], r.f_scale, NULL);
    const double ea = bf_maxdiff(n, 3, out[1][4], out[0][4], r.acc_scale, NULL);
    const double edu = bf_maxdiff(n, 1, out[1][5], out[0][5], r.dudt_scale, NULL);
    const double ev = bf_maxdiff(n, 1, out[1][6], out[0][6], NULL, NULL);
    const double ec = bf_maxdiff(n, 1, out[1][7], out[0][7], NULL, NULL);
    const double eb = bf_maxdiff(n, 1, out[1][8], out[0][8], r.balsara_scale, NULL);
    /* and the SSPH result itself against the brute force (sanity of the scales) */
    const double ea_bf = bf_maxdiff(n, 3, out[0][4], r.acc, r.acc_scale, NULL);
    printf("%-44s disph-ssph: h %.0e rho %.0e P %.0e f %.0e acc %.0e dudt %.0e vsig %.0e "
           "bals %.0e (ssph-bf acc %.0e)\n",
           label, eh, erho, eP, ef, ea, edu, ev, eb, ea_bf);
    CHECK(eh <= 1e-12, "%s: h differs by %.2e", label, eh);
    CHECK(erho <= 1e-12 && eP <= 1e-12 && ec <= 1e-12, "%s: rho %.2e P %.2e cs %.2e", label,
          erho, eP, ec);
    CHECK(ef <= 1e-12, "%s: f differs by %.2e", label, ef);
    CHECK(ea <= 1e-12, "%s: acc differs by %.2e", label, ea);
    CHECK(edu <= 1e-12, "%s: du/dt differs by %.2e", label, edu);
    CHECK(ev <= 1e-12, "%s: vsig differs by %.2e", label, ev);
    CHECK(eb <= 1e-12, "%s: Balsara factor differs by %.2e", label, eb);
    CHECK(ea_bf <= 1e-12, "%s: SSPH acc vs brute force %.2e", label, ea_bf);
    bf_free(&r);
  }
  for (int sc = 0; sc < 2; sc++)
    for (int k = 0; k < NF; k++) free(out[sc][k]);
  tu_set_free(&s);
}

int main(void) {
  for (int dim = 1; dim <= 3; dim++)
    for (int kernel = 0; kernel < 4; kernel++)
      for (int scheme = 0; scheme < 2; scheme++)
        for (int gradh = 0; gradh < 2; gradh++) {
          test_lattice(dim, kernel, scheme, gradh, 0.0);
          if (dim == 1 && kernel == DISPH_KERNEL_CUBIC) test_lattice(dim, kernel, scheme, gradh, 5.0);
        }

  /* the tightest h tolerance the library allows (>= 1e-14) so that the two
   * h solves meet at the root */
  double lo = 1e-14, hi = 1;
  disph_param_bounds(DISPH_PARAM_H_TOL, &lo, &hi, NULL);
  const double h_tol = lo > 1e-14 ? lo : 1e-14;
  const size_t n3 = 2000, n2 = 1500;
  for (int gradh = 0; gradh < 2; gradh++) {
    test_uniform_u(3, gradh, 0.0, 0, n3, h_tol);
    test_uniform_u(3, gradh, 1.0, 0, n3, h_tol);
    test_uniform_u(2, gradh, 1.0, 1, n2, h_tol);
  }
  test_uniform_u(3, 1, 1.5, 1, n3, h_tol);
  return TEST_SUMMARY("test_density");
}
