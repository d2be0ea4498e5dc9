/* test_gdisph.c -- generalised DISPH (DISPH_SCHEME_GDISPH, Z evolved; docs/equations.md):
 * 1. Library vs the O(N^2) brute force (which uses the definitional force
 *    coefficients Z P f / (m y^2), not the library's simplified ones), given
 *    random Z, 2D and 3D, grad-h on/off, AV and Balsara on/off: every density
 *    and force field to 1e-12 of its round-off scale.
 * 2. zeta = 1 with Z = (gamma - 1) m u is DISPH: h, rho, P, acc, du/dt equal
 *    the DISPH run to 1e-12.
 * 3. Conservation per evaluation with random Z: |sum m a| and
 *    |sum (m v.a + m du/dt)| <= 1e-13 of their scales, AV on and off.
 * 4. Z without DISPH_FIELD_Z: the first pass starts from the SSPH volume,
 *    Z = ((g-1) m u)^zeta (m / rho_SSPH)^(1-zeta) (checked against an SSPH run).
 * 5. Time evolution (disph_step, 3D perturbed lattice, random velocities):
 *    zeta = 1: Z stays (gamma - 1) m u to 1e-12 over 20 steps;
 *    zeta = 1/gamma, AV off, with and without grad-h: Z = P^(1/gamma) dV =
 *    (g-1)^(1/g) m A^(1/g) is an adiabatic invariant: over 20 steps Z changes
 *    by < 2 % (grad-h) or 10 % (without: du/dt then uses the kernel-averaged
 *    gradient, d ln dV/dt grad W(h_i)) of what u changes
 *    (the volume part of the update cancels the u part; with a wrong sign or
 *    factor it would double it); energy and momentum conserved.
 * 6. Errors: get_field(z) with another scheme is DISPH_ERR_STATE; z <= 0 is
 *    rejected; an active subset without z set is DISPH_ERR_STATE.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testlib.h"
#include "testutil.h"

static void random_set(tu_set *s, const bf_params *p, size_t n, uint64_t seed) {
  tu_rng rng;
  tu_rng_seed(&rng, seed);
  tu_set_alloc(s, n);
  const double a = tu_spacing(p, n);
  for (size_t i = 0; i < n; i++) {
    for (int d = 0; d < 3; d++) {
      const double L = p->box_max[d] - p->box_min[d];
      s->pos[3 * i + d] = d < p->dim ? p->box_min[d] + L * tu_uniform(&rng) : 0.0;
      s->vel[3 * i + d] = d < p->dim ? 2.0 * tu_uniform(&rng) - 1.0 : 0.0;
    }
    s->mass[i] = (0.5 + tu_uniform(&rng)) / n;
    s->u[i] = 0.5 + 3.0 * tu_uniform(&rng);
    s->h[i] = 1.3 * a;
  }
}

static double *random_z(const tu_set *s, const bf_params *p, uint64_t seed) {
  tu_rng rng;
  tu_rng_seed(&rng, seed);
  double *Z = malloc(s->n * sizeof *Z);
  const double V = 1.0 / s->n;
  for (size_t i = 0; i < s->n; i++)
    Z[i] = pow((p->gamma - 1.0) * s->mass[i] * s->u[i], p->zeta) *
           pow(V * (0.6 + 0.8 * tu_uniform(&rng)), 1.0 - p->zeta);
  return Z;
}

static bf_params base_params(int dim) {
  bf_params p;
  bf_params_default(&p);
  p.dim = dim;
  p.scheme = DISPH_SCHEME_GDISPH;
  p.zeta = 0.2;
  for (int d = 0; d < 3; d++) p.periodic[d] = d < dim;
  return p;
}

static void test_brute_force(void) {
  double worst = 0;
  for (int dim = 2; dim <= 3; dim++)
    for (int gradh = 0; gradh < 2; gradh++)
      for (int av = 0; av < 2; av++) {
        bf_params p = base_params(dim);
        p.gradh = gradh;
        p.alpha = av ? 1.0 : 0.0;
        p.balsara = av;
        tu_set s;
        random_set(&s, &p, dim == 2 ? 600 : 1500, 11 + dim);
        double *Z = random_z(&s, &p, 5 + dim);
        p.Z = Z;
        char label[96];
        snprintf(label, sizeof label, "gdisph vs brute force %dD gradh=%d av=%d", dim, gradh, av);
        disph_ctx *ctx = disph_ctx_create();
        double tol = 0;
        disph_ctx_get_param(ctx, DISPH_PARAM_H_TOL, &tol);
        const tu_cmp c = tu_compare(ctx, &p, &s, tol);
        CHECK(c.rc == 0, "%s: library call failed (%d)", label, c.rc);
        if (c.rc == 0) {
          tu_cmp_print(label, &c);
          CHECK(c.nngb_bad == 0, "%s: neighbour counts differ (%zu)", label, c.nngb_bad);
          CHECK(c.worst <= 1e-12, "%s: worst normalised difference %.2e", label, c.worst);
          CHECK(c.constraint_norm <= 2.0, "%s: h equation residual %.2f x tolerance", label,
                c.constraint_norm);
          worst = fmax(worst, c.worst);
        }
        disph_ctx_free(ctx);
        free(Z);
        tu_set_free(&s);
      }
  printf("gdisph vs brute force: worst %.1e\n", worst);
}

static void test_zeta1_is_disph(void) {
  for (int gradh = 0; gradh < 2; gradh++) {
    bf_params p = base_params(3);
    p.gradh = gradh;
    p.zeta = 1.0;
    tu_set s;
    random_set(&s, &p, 1200, 21);
    double *Z = malloc(s.n * sizeof *Z);
    for (size_t i = 0; i < s.n; i++) Z[i] = (p.gamma - 1.0) * s.mass[i] * s.u[i];
    p.Z = Z;
    enum { NF = 5 };
    const int ids[NF] = {DISPH_FIELD_H, DISPH_FIELD_RHO, DISPH_FIELD_P, DISPH_FIELD_ACC,
                         DISPH_FIELD_DUDT};
    double *out[2][NF];
    for (int run = 0; run < 2; run++) {
      bf_params q = p;
      q.scheme = run ? DISPH_SCHEME_DISPH : DISPH_SCHEME_GDISPH;
      disph_ctx *ctx = disph_ctx_create();
      const int rc = tu_run(ctx, &q, &s, 1);
      CHECK(rc == 0, "zeta = 1 run %d failed", run);
      for (int k = 0; k < NF; k++) out[run][k] = rc ? NULL : tu_field(ctx, ids[k], s.n);
      disph_ctx_free(ctx);
    }
    double worst = 0;
    for (int k = 0; k < NF; k++) {
      if (!out[0][k] || !out[1][k]) {
        CHECK(0, "zeta = 1: field %s missing", disph_field_name(ids[k]));
        continue;
      }
      const int nc = disph_field_components(ids[k]);
      double scale = 0;
      for (size_t i = 0; i < nc * s.n; i++) scale = fmax(scale, fabs(out[1][k][i]));
      for (size_t i = 0; i < nc * s.n; i++)
        worst = fmax(worst, fabs(out[0][k][i] - out[1][k][i]) / scale);
      free(out[0][k]);
      free(out[1][k]);
    }
    printf("gdisph zeta = 1 vs disph gradh=%d: max difference %.1e (of the field maximum)\n",
           gradh, worst);
    CHECK(worst <= 1e-12, "gdisph zeta = 1 differs from disph by %.2e (gradh %d)", worst, gradh);
    free(Z);
    tu_set_free(&s);
  }
}

static void test_conservation(void) {
  double wm = 0, we = 0;
  for (int gradh = 0; gradh < 2; gradh++)
    for (int av = 0; av < 2; av++) {
      bf_params p = base_params(3);
      p.gradh = gradh;
      p.alpha = av;
      tu_set s;
      random_set(&s, &p, 1500, 31);
      double *Z = random_z(&s, &p, 32);
      p.Z = Z;
      disph_ctx *ctx = disph_ctx_create();
      const int rc = tu_run(ctx, &p, &s, 1);
      CHECK(rc == 0, "conservation run failed");
      double *acc = rc ? NULL : tu_field(ctx, DISPH_FIELD_ACC, s.n);
      double *du = rc ? NULL : tu_field(ctx, DISPH_FIELD_DUDT, s.n);
      if (acc && du) {
        double sum[3] = {0, 0, 0}, sa[3] = {0, 0, 0}, e = 0, ea = 0;
        for (size_t i = 0; i < s.n; i++) {
          double va = 0;
          for (int d = 0; d < 3; d++) {
            sum[d] += s.mass[i] * acc[3 * i + d];
            sa[d] += fabs(s.mass[i] * acc[3 * i + d]);
            va += s.vel[3 * i + d] * acc[3 * i + d];
          }
          e += s.mass[i] * (va + du[i]);
          ea += fabs(s.mass[i] * va) + fabs(s.mass[i] * du[i]);
        }
        for (int d = 0; d < 3; d++) {
          CHECK(fabs(sum[d]) <= 1e-13 * sa[d], "gdisph momentum %c residual %.2e (gradh %d av %d)",
                "xyz"[d], fabs(sum[d]) / sa[d], gradh, av);
          wm = fmax(wm, fabs(sum[d]) / sa[d]);
        }
        CHECK(fabs(e) <= 1e-13 * ea, "gdisph energy residual %.2e (gradh %d av %d)", fabs(e) / ea,
              gradh, av);
        we = fmax(we, fabs(e) / ea);
      }
      free(acc), free(du), free(Z);
      disph_ctx_free(ctx);
      tu_set_free(&s);
    }
  printf("gdisph conservation: momentum %.1e energy %.1e\n", wm, we);
}

static void test_initial_z(void) {
  bf_params p = base_params(3);
  tu_set s;
  random_set(&s, &p, 1000, 41);
  disph_ctx *c1 = disph_ctx_create(), *c2 = disph_ctx_create();
  bf_params q = p;
  q.scheme = DISPH_SCHEME_SSPH;
  int rc = tu_run(c1, &q, &s, 0);
  CHECK(rc == 0, "ssph run");
  double *rho = rc ? NULL : tu_field(c1, DISPH_FIELD_RHO, s.n);
  rc = tu_run(c2, &p, &s, 0); /* p.Z = NULL: the library makes Z */
  CHECK(rc == 0, "gdisph run without z");
  double *Z = rc ? NULL : tu_field(c2, DISPH_FIELD_Z, s.n);
  if (rho && Z) {
    double worst = 0;
    for (size_t i = 0; i < s.n; i++) {
      const double want = pow((p.gamma - 1.0) * s.mass[i] * s.u[i], p.zeta) *
                          pow(s.mass[i] / rho[i], 1.0 - p.zeta);
      worst = fmax(worst, fabs(Z[i] / want - 1.0));
    }
    CHECK(worst <= 1e-13, "initial Z from the SSPH volume: deviation %.2e", worst);
  }
  /* z of another scheme, bad z, active subset without z */
  double *buf = malloc(s.n * sizeof *buf);
  CHECK(disph_get_field(c1, DISPH_FIELD_Z, s.n, buf) == DISPH_ERR_STATE, "z readable for ssph");
  for (size_t i = 0; i < s.n; i++) buf[i] = 1.0;
  buf[7] = -1.0;
  CHECK(disph_set_field(c2, DISPH_FIELD_Z, s.n, buf) == DISPH_ERR_INVALID_ARG, "z < 0 accepted");
  CHECK(strstr(disph_ctx_last_error(c2), "z[7]") != NULL, "message does not name z[7]: %s",
        disph_ctx_last_error(c2));
  disph_ctx *c3 = disph_ctx_create();
  tu_apply_params(c3, &p);
  disph_set_particles(c3, s.n, s.pos, s.vel, s.mass, s.u, s.h);
  const size_t idx[2] = {1, 2};
  disph_set_active(c3, 2, idx);
  CHECK(disph_compute_density(c3) == DISPH_ERR_STATE, "active subset without z not refused");
  free(buf), free(rho), free(Z);
  disph_ctx_free(c1), disph_ctx_free(c2), disph_ctx_free(c3);
  tu_set_free(&s);
}

static void test_evolution(void) {
  for (int mode = 0; mode < 3; mode++) { /* 0: zeta = 1; 1, 2: zeta = 1/gamma, no AV */
    bf_params p = base_params(3);
    p.gradh = mode != 2; /* mode 2: the no-grad-h force loops (div v with grad W(h_i)) */
    p.zeta = mode ? 1.0 / p.gamma : 1.0;
    p.alpha = mode ? 0.0 : 1.0;
    const int m = 10;
    tu_set s;
    tu_set_alloc(&s, (size_t)m * m * m);
    const int ns[3] = {m, m, m};
    const double lo[3] = {0.05, 0.05, 0.05}, sp[3] = {0.1, 0.1, 0.1};
    tu_lattice(s.pos, 3, ns, lo, sp);
    tu_rng rng;
    tu_rng_seed(&rng, 51);
    tu_perturb(s.pos, s.n, &p, 0.2, &rng);
    for (size_t i = 0; i < s.n; i++) {
      for (int d = 0; d < 3; d++) s.vel[3 * i + d] = 0.3 * (2.0 * tu_uniform(&rng) - 1.0);
      s.mass[i] = 1.0 / s.n;
      s.u[i] = 1.0 + 0.5 * tu_uniform(&rng);
      s.h[i] = 0.13;
    }
    double *Z0 = malloc(s.n * sizeof *Z0);
    for (size_t i = 0; i < s.n; i++)
      Z0[i] = pow((p.gamma - 1.0) * s.mass[i] * s.u[i], p.zeta) * pow(1.0 / s.n, 1.0 - p.zeta);
    p.Z = Z0;
    disph_ctx *ctx = disph_ctx_create();
    int rc = tu_run(ctx, &p, &s, 1);
    double e0 = 0, e1 = 0;
    disph_get_stat(ctx, DISPH_STAT_EKIN, &e0);
    double th = 0;
    disph_get_stat(ctx, DISPH_STAT_ETHERM, &th);
    e0 += th;
    for (int k = 0; k < 20 && !rc; k++) rc = disph_step(ctx, 1.0, NULL);
    CHECK(rc == 0, "gdisph steps failed: %s", disph_ctx_last_error(ctx));
    double *Z = rc ? NULL : tu_field(ctx, DISPH_FIELD_Z, s.n);
    double *u = rc ? NULL : tu_field(ctx, DISPH_FIELD_U, s.n);
    if (Z && u) {
      disph_get_stat(ctx, DISPH_STAT_EKIN, &e1);
      disph_get_stat(ctx, DISPH_STAT_ETHERM, &th);
      e1 += th;
      double dz = 0, du = 0, dev = 0;
      for (size_t i = 0; i < s.n; i++) {
        dz = fmax(dz, fabs(log(Z[i] / Z0[i])));
        du = fmax(du, fabs(log(u[i] / s.u[i])));
        dev = fmax(dev, fabs(Z[i] / ((p.gamma - 1.0) * s.mass[i] * u[i]) - 1.0));
      }
      if (mode == 0) {
        printf("gdisph zeta = 1: max |Z / ((g-1) m u) - 1| = %.1e after 20 steps (u changed by "
               "up to %.1f%%)\n", dev, 100 * (exp(du) - 1));
        CHECK(dev <= 1e-12, "zeta = 1: Z drifted from (g-1) m u by %.2e", dev);
      } else {
        printf("gdisph zeta = 1/gamma, no AV, gradh=%d: max |d ln Z| = %.2e against max |d ln u| "
               "= %.2e; energy drift %.1e\n", p.gradh, dz, du, fabs(e1 - e0) / e0);
        CHECK(du > 1e-3, "the flow did not change u (%.2e): test is void", du);
        /* with grad-h du/dt and d ln dV/dt use the same grad W(h_i): measured 1e-3 du.
         * Without, du/dt uses the kernel average and d ln dV/dt grad W(h_i); they
         * differ where h varies (measured 0.05 du).  A missing or wrong volume part
         * would leave d ln Z = d ln u / gamma = 0.6 du. */
        const double lim = p.gradh ? 0.02 : 0.1;
        CHECK(dz <= lim * du, "zeta = 1/gamma gradh=%d: Z not adiabatically invariant: %.2e vs %.2e",
              p.gradh, dz, du);
        CHECK(fabs(e1 - e0) <= 1e-3 * e0, "energy drift %.2e", fabs(e1 - e0) / e0);
      }
    }
    free(Z), free(u), free(Z0);
    disph_ctx_free(ctx);
    tu_set_free(&s);
  }
}

int main(void) {
  test_brute_force();
  test_zeta1_is_disph();
  test_conservation();
  test_initial_z();
  test_evolution();
  return TEST_SUMMARY("test_gdisph");
}
