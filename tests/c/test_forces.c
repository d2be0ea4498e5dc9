/* test_forces.c
 * 1. Static 1:4 contact at equal pressure, 2D periodic slab:
 *    (a) equal masses, lattice spacing ratio 2: the library agrees with the
 *        brute force; DISPH's max |P/P0 - 1| < 12% and >= 5x smaller than
 *        SSPH's (> 40%); DISPH's max |a| >= 4x smaller than SSPH's;
 *    (b) one lattice, masses 4:1: DISPH's |a| < 1e-12 P/(rho h) (U uniform),
 *        SSPH's >= 0.1: ratio >= 10 in |a| and in the pressure deviation.
 *    Grad-h on and off; the measured factors are printed.
 * 2. Conservation per evaluation, every scheme x grad-h x kernel, 3D perturbed
 *    periodic lattice and 2D random open set, random v, u and masses:
 *    |sum m a| <= 1e-13 sum |m a| per component; with AV off
 *    |sum (m v.a + m du/dt)| <= 1e-13 sum (|m v.a| + |m du/dt|); with AV on
 *    the same, the AV heating du/dt(AV) - du/dt(no AV) >= 0 per particle and
 *    equal to the brute-force heating, and the kinetic-energy rate drops by
 *    exactly the total heating.
 * 3. Determinism: 1 and 2 threads (DISPH, 20000 particles) and 1, 2, 3 threads
 *    (SSPH and GDISPH, 5000) give bitwise identical output fields (3D, clustered so that
 *    h varies over two decades; fewer particles without OpenMP).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "testlib.h"
#include "testutil.h"

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* ---- 1. contact discontinuity ------------------------------------------- */

typedef struct contact_result {
  double dP_max, a_max, bf_err;
} contact_result;

/* 2D periodic unit box, x < 1/2 dense (rho 1), x >= 1/2 sparse (rho 1/4), P = 1.
 * mode 0: equal masses, lattice spacing 1/64 and 1/32;
 * mode 1: one lattice of spacing 1/64, masses 4:1 (U = m u uniform).
 * dP_max = max |P/P0 - 1|, a_max = max |a| in units of P0/(rho_dense h_dense). */
static contact_result contact_run(int scheme, int gradh, int kernel, int mode) {
  contact_result res = {INFINITY, INFINITY, INFINITY};
  bf_params p;
  bf_params_default(&p);
  p.dim = 2;
  p.scheme = scheme;
  p.gradh = gradh;
  p.kernel = kernel;
  p.periodic[0] = p.periodic[1] = 1;
  const int nd = 64, nsp = mode == 0 ? 32 : 64;
  const size_t n = (size_t)(nd / 2) * nd + (size_t)(nsp / 2) * nsp;
  tu_set s;
  tu_set_alloc(&s, n);
  const double m = 1.0 / (nd * nd), P0 = 1.0, g = p.gamma;
  const double rho_d = 1.0, rho_s = 0.25;
  size_t k = 0;
  for (int j = 0; j < nd; j++)
    for (int i = 0; i < nd / 2; i++, k++) {
      s.pos[3 * k] = (i + 0.5) / nd;
      s.pos[3 * k + 1] = (j + 0.5) / nd;
      s.mass[k] = m;
      s.u[k] = P0 / ((g - 1) * rho_d);
      s.h[k] = 1.2 / nd;
    }
  for (int j = 0; j < nsp; j++)
    for (int i = 0; i < nsp / 2; i++, k++) {
      s.pos[3 * k] = 0.5 + (i + 0.5) / nsp;
      s.pos[3 * k + 1] = (j + 0.5) / nsp;
      s.mass[k] = mode == 0 ? m : m * rho_s / rho_d;
      s.u[k] = P0 / ((g - 1) * rho_s);
      s.h[k] = 1.2 / nsp;
    }
  disph_ctx *ctx = disph_ctx_create();
  const int rc = tu_run(ctx, &p, &s, 1);
  CHECK(rc == 0, "contact %s gradh=%d: run failed %d", disph_scheme_name(scheme), gradh, rc);
  double *P = rc ? NULL : tu_field(ctx, DISPH_FIELD_P, n);
  double *acc = rc ? NULL : tu_field(ctx, DISPH_FIELD_ACC, n);
  double *h = rc ? NULL : tu_field(ctx, DISPH_FIELD_H, n);
  if (P && acc && h) {
    res.dP_max = res.a_max = 0;
    double hd = h[0];
    for (size_t i = 0; i < n; i++) {
      res.dP_max = fmax(res.dP_max, fabs(P[i] / P0 - 1.0));
      res.a_max = fmax(res.a_max, hypot(acc[3 * i], acc[3 * i + 1]));
    }
    res.a_max /= P0 / (rho_d * hd);
    if (mode == 0) { /* the numbers are the library's: check it against the brute force */
      bf_result r;
      bf_alloc(&r, n);
      bf_density(&p, n, s.pos, s.vel, s.mass, s.u, h, &r);
      bf_forces(&p, n, s.pos, s.vel, s.mass, s.u, h, &r);
      res.bf_err = fmax(bf_maxdiff(n, 1, P, r.P, NULL, NULL),
                        bf_maxdiff(n, 3, acc, r.acc, r.acc_scale, NULL));
      bf_free(&r);
    } else {
      res.bf_err = 0;
    }
  }
  free(P);
  free(acc);
  free(h);
  disph_ctx_free(ctx);
  tu_set_free(&s);
  return res;
}

static void test_contact(void) {
  /* equal masses, spacing ratio 2: DISPH's q is continuous in the continuum
   * limit, so its pressure error is only the kernel's sampling error of the
   * coarse side, while SSPH's P jumps with rho u.  The forces at the contact
   * are dominated in both by the h jump across it (E0-type error), so the
   * force ratio is a few, not orders of magnitude (measured 4.5 - 7.4). */
  for (int kernel = 0; kernel < 2; kernel++)
    for (int gradh = 1; gradh >= 0; gradh--) {
      const contact_result d = contact_run(DISPH_SCHEME_DISPH, gradh, kernel, 0);
      const contact_result s = contact_run(DISPH_SCHEME_SSPH, gradh, kernel, 0);
      const double fa = s.a_max / d.a_max, fp = s.dP_max / d.dP_max;
      printf("contact 1:4 equal m %-11s gradh=%d: max|P/P0-1| disph %.2e ssph %.2e (x%.1f); "
             "max|a|/(P/rho h) disph %.2e ssph %.2e (ssph/disph = %.1f)\n",
             disph_kernel_name(kernel), gradh, d.dP_max, s.dP_max, fp, d.a_max, s.a_max, fa);
      CHECK(d.bf_err <= 1e-12 && s.bf_err <= 1e-12, "contact: library vs brute force %.2e / %.2e",
            d.bf_err, s.bf_err);
      CHECK(d.dP_max < 0.12, "contact gradh=%d: DISPH max |P/P0 - 1| = %.3e >= 12%%", gradh,
            d.dP_max);
      CHECK(s.dP_max > 0.4, "contact gradh=%d: SSPH max |P/P0 - 1| = %.3e: expected a blip > 40%%",
            gradh, s.dP_max);
      CHECK(fp >= 5.0, "contact gradh=%d: SSPH/DISPH pressure deviation ratio %.2f < 5", gradh, fp);
      CHECK(fa >= 4.0, "contact gradh=%d: SSPH/DISPH max |a| ratio %.2f < 4", gradh, fa);
    }
  /* one lattice, masses 4:1: U = m u is uniform, so DISPH's q, P and h are
   * exactly uniform and the forces vanish; SSPH's do not */
  for (int kernel = 0; kernel < 4; kernel++)
    for (int gradh = 1; gradh >= 0; gradh--) {
      const contact_result d = contact_run(DISPH_SCHEME_DISPH, gradh, kernel, 1);
      const contact_result s = contact_run(DISPH_SCHEME_SSPH, gradh, kernel, 1);
      /* P0 vs the lattice sum: measure DISPH's spread instead of |P/P0 - 1| */
      printf("contact 1:4 equal h %-11s gradh=%d: max|a|/(P/rho h) disph %.2e ssph %.2e "
             "(ssph/disph = %.1e); max|P/P0-1| disph %.2e ssph %.2e\n",
             disph_kernel_name(kernel), gradh, d.a_max, s.a_max, s.a_max / d.a_max, d.dP_max,
             s.dP_max);
      CHECK(d.a_max <= 1e-12, "contact (mass ratio) gradh=%d %s: DISPH |a| = %.2e P/(rho h)", gradh,
            disph_kernel_name(kernel), d.a_max);
      CHECK(s.a_max >= 0.1, "contact (mass ratio) gradh=%d %s: SSPH |a| = %.2e P/(rho h)", gradh,
            disph_kernel_name(kernel), s.a_max);
      CHECK(s.a_max >= 10.0 * d.a_max, "contact (mass ratio): ratio %.2e < 10", s.a_max / d.a_max);
      CHECK(s.dP_max >= 10.0 * d.dP_max, "contact (mass ratio): P deviation ratio %.2e < 10",
            s.dP_max / d.dP_max);
    }
}

/* ---- 2. conservation ---------------------------------------------------- */

typedef struct cons_out {
  double mom[3], ene; /* normalised residuals */
  double *acc, *dudt, *h;
} cons_out;

static int cons_run(const bf_params *p, const tu_set *s, cons_out *o) {
  const size_t n = s->n;
  disph_ctx *ctx = disph_ctx_create();
  int rc = tu_run(ctx, p, s, 1);
  o->acc = rc ? NULL : tu_field(ctx, DISPH_FIELD_ACC, n);
  o->dudt = rc ? NULL : tu_field(ctx, DISPH_FIELD_DUDT, n);
  o->h = rc ? NULL : tu_field(ctx, DISPH_FIELD_H, n);
  disph_ctx_free(ctx);
  if (rc || !o->acc || !o->dudt || !o->h) return rc ? rc : -1;
  double sum[3] = {0, 0, 0}, abs_[3] = {0, 0, 0}, e = 0, ea = 0;
  for (size_t i = 0; i < n; i++) {
    double va = 0;
    for (int d = 0; d < 3; d++) {
      sum[d] += s->mass[i] * o->acc[3 * i + d];
      abs_[d] += fabs(s->mass[i] * o->acc[3 * i + d]);
      if (d < p->dim) va += s->vel[3 * i + d] * o->acc[3 * i + d];
    }
    e += s->mass[i] * (va + o->dudt[i]);
    ea += fabs(s->mass[i] * va) + fabs(s->mass[i] * o->dudt[i]);
  }
  for (int d = 0; d < 3; d++) o->mom[d] = abs_[d] > 0 ? fabs(sum[d]) / abs_[d] : fabs(sum[d]);
  o->ene = fabs(e) / ea;
  return 0;
}

static void cons_free(cons_out *o) {
  free(o->acc);
  free(o->dudt);
  free(o->h);
}

static void test_conservation_set(const char *setname, bf_params base, const tu_set *s) {
  const size_t n = s->n;
  double worst_mom = 0, worst_e = 0, worst_heat = 0, worst_heat_bf = 0, worst_ke = 0;
  for (int scheme = 0; scheme < 2; scheme++)
    for (int gradh = 0; gradh < 2; gradh++)
      for (int kernel = 0; kernel < 4; kernel++) {
        bf_params p = base;
        p.scheme = scheme;
        p.gradh = gradh;
        p.kernel = kernel;
        p.balsara = (kernel & 1) && p.dim >= 2;
        char label[96];
        snprintf(label, sizeof label, "%s %s gradh=%d %s", setname, disph_scheme_name(scheme),
                 gradh, disph_kernel_name(kernel));
        cons_out off, on;
        p.alpha = 0.0;
        const int rc1 = cons_run(&p, s, &off);
        p.alpha = 1.0;
        const int rc2 = cons_run(&p, s, &on);
        CHECK(rc1 == 0 && rc2 == 0, "%s: run failed (%d, %d)", label, rc1, rc2);
        if (rc1 == 0 && rc2 == 0) {
          for (int d = 0; d < p.dim; d++) {
            CHECK(off.mom[d] <= 1e-13 && on.mom[d] <= 1e-13,
                  "%s: momentum %c residual %.2e (AV off) %.2e (AV on)", label, "xyz"[d],
                  off.mom[d], on.mom[d]);
            worst_mom = fmax(worst_mom, fmax(off.mom[d], on.mom[d]));
          }
          CHECK(off.ene <= 1e-13, "%s: energy residual %.2e (AV off)", label, off.ene);
          CHECK(on.ene <= 1e-13, "%s: energy residual %.2e (AV on)", label, on.ene);
          worst_e = fmax(worst_e, fmax(off.ene, on.ene));
          CHECK(memcmp(off.h, on.h, n * sizeof(double)) == 0, "%s: h depends on alpha", label);
          /* heating per particle, against the brute force */
          bf_result r;
          bf_alloc(&r, n);
          bf_density(&p, n, s->pos, s->vel, s->mass, s->u, on.h, &r);
          bf_forces(&p, n, s->pos, s->vel, s->mass, s->u, on.h, &r);
          double neg = 0, dev = 0, heat_tot = 0, heat_abs = 0, ke_on = 0, ke_off = 0, ke_abs = 0;
          size_t nheated = 0;
          for (size_t i = 0; i < n; i++) {
            const double heat = on.dudt[i] - off.dudt[i];
            const double sc = r.dudt_scale[i] + r.heat_scale[i];
            if (sc > 0) {
              neg = fmax(neg, -heat / sc);
              dev = fmax(dev, fabs(heat - r.heat[i]) / sc);
            }
            if (r.heat[i] > 0) nheated++;
            heat_tot += s->mass[i] * heat;
            heat_abs += s->mass[i] * sc;
            for (int d = 0; d < p.dim; d++) {
              ke_on += s->mass[i] * s->vel[3 * i + d] * on.acc[3 * i + d];
              ke_off += s->mass[i] * s->vel[3 * i + d] * off.acc[3 * i + d];
              ke_abs += fabs(s->mass[i] * s->vel[3 * i + d] * on.acc[3 * i + d]) +
                        fabs(s->mass[i] * s->vel[3 * i + d] * off.acc[3 * i + d]);
            }
          }
          CHECK(neg <= 1e-14, "%s: AV heating negative: %.2e of the du/dt scale", label, neg);
          CHECK(dev <= 1e-12, "%s: AV heating vs brute force %.2e", label, dev);
          CHECK(nheated > n / 4, "%s: only %zu of %zu particles heated", label, nheated, n);
          CHECK(heat_tot > 1e-3 * heat_abs, "%s: total heating %.3e not positive", label, heat_tot);
          const double ke = fabs((ke_on - ke_off) + heat_tot) / (ke_abs + heat_abs);
          CHECK(ke <= 1e-13, "%s: KE rate change %.6e != -heating %.6e (%.1e)", label,
                ke_on - ke_off, heat_tot, ke);
          worst_heat = fmax(worst_heat, neg);
          worst_heat_bf = fmax(worst_heat_bf, dev);
          worst_ke = fmax(worst_ke, ke);
          bf_free(&r);
        }
        cons_free(&off);
        cons_free(&on);
      }
  printf("conservation %-22s (16 configs x AV off/on): max |sum m a|/sum|m a| %.1e, energy "
         "%.1e, heating min %.1e, vs bf %.1e, KE/heat balance %.1e\n",
         setname, worst_mom, worst_e, -worst_heat, worst_heat_bf, worst_ke);
}

static void test_conservation(void) {
  tu_rng rng;
  tu_rng_seed(&rng, 99);
  {
    /* 3D perturbed lattice in an open box (no periodic limit on h) */
    bf_params p;
    bf_params_default(&p);
    const int m = 10;
    tu_set s;
    tu_set_alloc(&s, (size_t)m * m * m);
    const int ns[3] = {m, m, m};
    const double lo[3] = {-0.5, -0.5, -0.5}, sp[3] = {1.0 / m, 1.0 / m, 1.0 / m};
    tu_lattice(s.pos, 3, ns, lo, sp);
    tu_perturb(s.pos, s.n, &p, 0.35, &rng);
    for (size_t i = 0; i < s.n; i++) {
      s.mass[i] = (0.5 + 2.0 * tu_uniform(&rng)) / s.n;
      s.u[i] = 0.2 + 3.0 * tu_uniform(&rng);
      for (int d = 0; d < 3; d++) s.vel[3 * i + d] = 2.0 * tu_uniform(&rng) - 1.0;
      s.h[i] = 1.2 / m;
    }
    test_conservation_set("3D perturbed open", p, &s);
    tu_set_free(&s);
  }
  {
    /* 2D random in the periodic box [-1, 1) x [0, 1) */
    bf_params p;
    bf_params_default(&p);
    p.dim = 2;
    p.box_min[0] = -1.0;
    p.box_max[0] = 1.0;
    p.periodic[0] = p.periodic[1] = 1;
    tu_set s;
    tu_set_alloc(&s, 1000);
    for (size_t i = 0; i < s.n; i++) {
      s.pos[3 * i] = 2.0 * tu_uniform(&rng) - 1.0;
      s.pos[3 * i + 1] = tu_uniform(&rng);
      s.mass[i] = (0.5 + tu_uniform(&rng)) / s.n;
      s.u[i] = 0.5 + tu_uniform(&rng);
      for (int d = 0; d < 2; d++) s.vel[3 * i + d] = 2.0 * tu_uniform(&rng) - 1.0;
      s.h[i] = 0.06;
    }
    test_conservation_set("2D random periodic", p, &s);
    tu_set_free(&s);
  }
  {
    /* 2D random, open, masses and u over a decade */
    bf_params p;
    bf_params_default(&p);
    p.dim = 2;
    tu_set s;
    tu_set_alloc(&s, 600);
    for (size_t i = 0; i < s.n; i++) {
      s.pos[3 * i] = 3.0 * tu_uniform(&rng) - 1.0;
      s.pos[3 * i + 1] = 2.0 * tu_uniform(&rng);
      s.mass[i] = pow(10.0, tu_uniform(&rng));
      s.u[i] = pow(10.0, tu_uniform(&rng));
      for (int d = 0; d < 2; d++) s.vel[3 * i + d] = 2.0 * tu_uniform(&rng) - 1.0;
      s.h[i] = 0.15;
    }
    test_conservation_set("2D random open", p, &s);
    tu_set_free(&s);
  }
}

/* ---- 3. determinism ----------------------------------------------------- */

/* n particles, formulation `scheme`, thread counts threads[0..nt); after
 * the passes, `steps` calls of disph_step (whose per-particle loops run
 * over fixed chunks in parallel from 16384 particles) */
static void determinism_run(size_t n, int scheme, const int *threads, int nt, int steps) {
  bf_params p;
  bf_params_default(&p);
  p.balsara = 1;
  for (int d = 0; d < 3; d++) {
    p.box_min[d] = -1.0;
    p.box_max[d] = 1.0;
    p.periodic[d] = 1;
  }
  tu_rng rng;
  tu_rng_seed(&rng, 4242);
  tu_set s;
  tu_set_alloc(&s, n);
  /* half uniform, half a Gaussian clump of width 0.1: h varies 20-150x */
  for (size_t i = 0; i < n; i++) {
    for (int d = 0; d < 3; d++) {
      double x;
      if (i % 2) {
        x = 2.0 * tu_uniform(&rng) - 1.0;
      } else {
        const double u1 = tu_uniform(&rng) + 1e-300, u2 = tu_uniform(&rng);
        x = 0.1 * sqrt(-2.0 * log(u1)) * cos(2.0 * 3.14159265358979323846 * u2);
      }
      s.pos[3 * i + d] = x;
      s.vel[3 * i + d] = 2.0 * tu_uniform(&rng) - 1.0;
    }
    s.mass[i] = (0.5 + tu_uniform(&rng)) / n;
    s.u[i] = 0.5 + tu_uniform(&rng);
    s.h[i] = 0.1;
  }
  tu_wrap(s.pos, n, &p);
  enum { NF = 16 };
  const int ids[NF] = {DISPH_FIELD_POS,   DISPH_FIELD_VEL,  DISPH_FIELD_H,     DISPH_FIELD_RHO,
                       DISPH_FIELD_Q,     DISPH_FIELD_P,    DISPH_FIELD_CS,    DISPH_FIELD_GRADH,
                       DISPH_FIELD_NNGB,  DISPH_FIELD_VSIG, DISPH_FIELD_DT,    DISPH_FIELD_BALSARA,
                       DISPH_FIELD_DIVV,  DISPH_FIELD_CURLV, DISPH_FIELD_ACC,  DISPH_FIELD_DUDT};
  double *ref[NF] = {0};
  p.scheme = scheme;
  for (int t = 0; t < nt; t++) {
    disph_ctx *ctx = disph_ctx_create();
    CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_NUM_THREADS, threads[t]) == 0, "threads %d",
          threads[t]);
    int rc = tu_run(ctx, &p, &s, 1);
    for (int st = 0; st < steps && rc == 0; st++) rc = disph_step(ctx, 1e-4, NULL);
    CHECK(rc == 0, "determinism %s threads=%d: run failed %d", disph_scheme_name(scheme),
          threads[t], rc);
    int ndiff = 0;
    for (int k = 0; k < NF && rc == 0; k++) {
      double *f = tu_field(ctx, ids[k], n);
      CHECK(f != NULL, "determinism: field %d", ids[k]);
      if (!f) continue;
      if (t == 0) {
        ref[k] = f;
        continue;
      }
      const size_t bytes = n * disph_field_components(ids[k]) * sizeof(double);
      const int same = ref[k] && memcmp(ref[k], f, bytes) == 0;
      CHECK(same, "determinism %s: field %s differs between 1 and %d threads",
            disph_scheme_name(scheme), disph_field_name(ids[k]), threads[t]);
      ndiff += !same;
      free(f);
    }
    if (t == 0 && rc == 0) {
      double hmin = INFINITY, hmax = 0;
      for (size_t i = 0; i < n; i++) {
        hmin = fmin(hmin, ref[2][i]);
        hmax = fmax(hmax, ref[2][i]);
      }
      printf("determinism %s N=%zu, %d steps, h %.3g..%.3g (ratio %.1f):",
             disph_scheme_name(scheme), n, steps, hmin, hmax, hmax / hmin);
    } else if (rc == 0) {
      printf(" %d threads: %d/%d fields differ;", threads[t], ndiff, NF);
    }
    disph_ctx_free(ctx);
  }
  printf("\n");
  for (int k = 0; k < NF; k++) free(ref[k]);
  tu_set_free(&s);
}

static void test_determinism(void) {
#ifdef _OPENMP
  const size_t n = 20000;
#else
  const size_t n = 3000;
#endif
  const int t12[2] = {1, 2}, t123[3] = {1, 2, 3};
  determinism_run(n, DISPH_SCHEME_DISPH, t12, 2, 0);
  determinism_run(n / 4, DISPH_SCHEME_SSPH, t123, 3, 0);
  determinism_run(n / 4, DISPH_SCHEME_GDISPH, t123, 3, 0);
  /* stepping: above the parallel threshold, several chunks */
  determinism_run(n, DISPH_SCHEME_GDISPH, t12, 2, 2);
}

int main(void) {
  double t0 = now();
  test_contact();
  printf("  (contact %.1f s)\n", now() - t0);
  t0 = now();
  test_conservation();
  printf("  (conservation %.1f s)\n", now() - t0);
  t0 = now();
  test_determinism();
  printf("  (determinism %.1f s)\n", now() - t0);
  return TEST_SUMMARY("test_forces");
}
