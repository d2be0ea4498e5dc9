/* test_hweight.c -- DISPH_PARAM_H_WEIGHT = DISPH_H_WEIGHT_NUMBER.
 *
 * With h from the number density, h_i must solve C_D (2h)^D sum_j W(r_ij, h_i)
 * = N_ngb (checked by brute force), q_i must still be sum_j U_j W(r_ij, h_i),
 * h must equal the SSPH (mass-weighted) h for equal masses, the neighbour
 * counts must stay bounded across a 10^4 jump in u where the default
 * U-weighted constraint lets them spread, and with grad-h the pair term G_i
 * must match its definition while forces conserve momentum and energy.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "disph.h"
#include "core/kernel.h"
#include "testlib.h"

#define NP 600

static double pos[3 * NP], mass[NP], u[NP], h[NP];

static double urand(unsigned long long *s) {
  *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(*s >> 11) / 9007199254740992.0;
}

static disph_ctx *make(int scheme, int hw, int gradh) {
  disph_ctx *c = disph_ctx_create();
  disph_ctx_set_param(c, DISPH_PARAM_DIM, 2);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_X, 1);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_Y, 1);
  disph_ctx_set_param(c, DISPH_PARAM_SCHEME, scheme);
  disph_ctx_set_param(c, DISPH_PARAM_GRADH, gradh);
  disph_ctx_set_param(c, DISPH_PARAM_H_WEIGHT, hw);
  disph_ctx_set_param(c, DISPH_PARAM_H_TOL, 1e-10);
  return c;
}

static void range(const double *a, double *lo, double *hi) {
  *lo = INFINITY, *hi = -INFINITY;
  for (int i = 0; i < NP; i++) *lo = fmin(*lo, a[i]), *hi = fmax(*hi, a[i]);
}

int main(void) {
  unsigned long long seed = 7;
  for (int i = 0; i < NP; i++) {
    pos[3 * i] = urand(&seed), pos[3 * i + 1] = urand(&seed), pos[3 * i + 2] = 0;
    mass[i] = 1.0 / NP;
    u[i] = pos[3 * i] < 0.5 ? 1.0 : 1e4; /* hot half, cold half */
    h[i] = 0.05;
  }
  const double ngb = disph_kernel_default_ngb(DISPH_KERNEL_CUBIC, 2);
  disph_kernel_def kd;
  disph_kernel_init(&kd, DISPH_KERNEL_CUBIC, 2);

  disph_ctx *c = make(DISPH_SCHEME_DISPH, DISPH_H_WEIGHT_NUMBER, 0);
  int rc = disph_set_particles(c, NP, pos, NULL, mass, u, h);
  if (!rc) rc = disph_compute_density(c);
  CHECK(rc == 0, "number-density h: %s", disph_ctx_last_error(c));
  double hn[NP], q[NP], nn[NP];
  disph_get_field(c, DISPH_FIELD_H, NP, hn);
  disph_get_field(c, DISPH_FIELD_Q, NP, q);
  disph_get_field(c, DISPH_FIELD_NNGB, NP, nn);
  double e_con = 0, e_q = 0;
  for (int i = 0; i < NP; i++) {
    double nsum = 0, qs = 0, qa = 0;
    for (int j = 0; j < NP; j++) {
      double dx = pos[3 * i] - pos[3 * j], dy = pos[3 * i + 1] - pos[3 * j + 1];
      dx -= round(dx), dy -= round(dy);
      double w;
      disph_kernel_eval(&kd, sqrt(dx * dx + dy * dy), hn[i], &w, NULL, NULL);
      nsum += w;
      qs += mass[j] * u[j] * w;
      qa += fabs(mass[j] * u[j] * w);
    }
    e_con = fmax(e_con, fabs(M_PI * 4.0 * hn[i] * hn[i] * nsum / ngb - 1.0));
    e_q = fmax(e_q, fabs(q[i] - qs) / qa);
  }
  printf("h_weight number: max |C (2h)^2 n / N - 1| = %.2e, max |q - brute| = %.2e\n", e_con, e_q);
  CHECK(e_con < 1e-8, "number-density constraint residual %.3e", e_con);
  CHECK(e_q < 1e-12, "q differs from the brute-force sum by %.3e", e_q);
  disph_ctx_free(c);

  /* equal masses: the SSPH (mass-weighted) h is the number-density h */
  c = make(DISPH_SCHEME_SSPH, DISPH_H_WEIGHT_SCHEME, 0);
  rc = disph_set_particles(c, NP, pos, NULL, mass, u, h);
  if (!rc) rc = disph_compute_density(c);
  double hs[NP], eh = 0;
  disph_get_field(c, DISPH_FIELD_H, NP, hs);
  for (int i = 0; i < NP; i++) eh = fmax(eh, fabs(hs[i] / hn[i] - 1.0));
  CHECK(rc == 0 && eh < 1e-9, "SSPH h vs DISPH number-density h: %.3e (rc %d)", eh, rc);
  disph_ctx_free(c);

  /* the default U-weighted constraint spreads the neighbour counts across the
   * jump in u; the number density keeps them together */
  c = make(DISPH_SCHEME_DISPH, DISPH_H_WEIGHT_SCHEME, 0);
  rc = disph_set_particles(c, NP, pos, NULL, mass, u, h);
  if (!rc) rc = disph_compute_density(c);
  double nu[NP], lo_n, hi_n, lo_u, hi_u;
  disph_get_field(c, DISPH_FIELD_NNGB, NP, nu);
  range(nn, &lo_n, &hi_n);
  range(nu, &lo_u, &hi_u);
  printf("neighbour counts: number-density h %g..%g, U-weighted h %g..%g\n", lo_n, hi_n, lo_u,
         hi_u);
  CHECK(rc == 0 && hi_n / lo_n < 0.5 * hi_u / lo_u,
        "number-density h does not narrow the neighbour counts (%g..%g vs %g..%g)", lo_n, hi_n,
        lo_u, hi_u);
  disph_ctx_free(c);

  /* grad-h with the number-density h: G_i against its definition
   * (h/(D n)) dq/dh / (1 + (h/(D n)) dn/dh), and the pair forces conserve
   * momentum and energy (random velocities, unequal masses, AV on) */
  for (int i = 0; i < NP; i++) mass[i] = (0.5 + urand(&seed)) / NP;
  double vel[3 * NP];
  for (int i = 0; i < NP; i++)
    vel[3 * i] = urand(&seed) - 0.5, vel[3 * i + 1] = urand(&seed) - 0.5, vel[3 * i + 2] = 0;
  const int schemes[3] = {DISPH_SCHEME_SSPH, DISPH_SCHEME_DISPH, DISPH_SCHEME_GDISPH};
  for (int sc = 0; sc < 3; sc++) {
    c = make(schemes[sc], DISPH_H_WEIGHT_NUMBER, 1);
    rc = disph_set_particles(c, NP, pos, vel, mass, u, h);
    if (!rc) rc = disph_compute_density(c);
    if (!rc) rc = disph_compute_forces(c);
    CHECK(rc == 0, "grad-h with number-density h, scheme %d: %s", schemes[sc],
          disph_ctx_last_error(c));
    if (rc) {
      disph_ctx_free(c);
      continue;
    }
    double hh[NP], G[NP], f[NP], acc[3 * NP], dudt[NP], w8[NP];
    disph_get_field(c, DISPH_FIELD_H, NP, hh);
    disph_get_field(c, DISPH_FIELD_GRADH_G, NP, G);
    disph_get_field(c, DISPH_FIELD_GRADH, NP, f);
    disph_get_field(c, DISPH_FIELD_ACC, NP, acc);
    disph_get_field(c, DISPH_FIELD_DUDT, NP, dudt);
    if (schemes[sc] == DISPH_SCHEME_GDISPH) disph_get_field(c, DISPH_FIELD_Z, NP, w8);
    else
      for (int i = 0; i < NP; i++) w8[i] = schemes[sc] == DISPH_SCHEME_SSPH ? mass[i] : mass[i] * u[i];
    double eg = 0, ef = 0, px = 0, py = 0, pa = 0, de = 0, da = 0;
    for (int i = 0; i < NP; i++) {
      double n = 0, dn = 0, S = 0, dS = 0, sg = 0;
      for (int j = 0; j < NP; j++) {
        double dx = pos[3 * i] - pos[3 * j], dy = pos[3 * i + 1] - pos[3 * j + 1];
        dx -= round(dx), dy -= round(dy);
        double w, dwdh;
        disph_kernel_eval(&kd, sqrt(dx * dx + dy * dy), hh[i], &w, NULL, &dwdh);
        n += w, dn += dwdh, S += w8[j] * w, dS += w8[j] * dwdh, sg += fabs(w8[j] * dwdh);
      }
      const double a = hh[i] / (2.0 * n);
      const double Gb = a * dS / (1.0 + a * dn);
      eg = fmax(eg, fabs(G[i] - Gb) / (a * sg / (1.0 + a * dn)));
      ef = fmax(ef, fabs(f[i] - 1.0));
      px += mass[i] * acc[3 * i], py += mass[i] * acc[3 * i + 1];
      pa += mass[i] * (fabs(acc[3 * i]) + fabs(acc[3 * i + 1]));
      const double e = mass[i] * (vel[3 * i] * acc[3 * i] + vel[3 * i + 1] * acc[3 * i + 1]);
      de += e + mass[i] * dudt[i];
      da += fabs(e) + fabs(mass[i] * dudt[i]);
    }
    const double ep = sqrt(px * px + py * py) / pa, ee = fabs(de) / da;
    printf("grad-h, number-density h, %s: G vs definition %.1e, f = 1 to %.0e, momentum %.1e, "
           "energy %.1e\n",
           disph_scheme_name(schemes[sc]), eg, ef, ep, ee);
    CHECK(eg < 1e-10, "G differs from its definition by %.3e", eg);
    CHECK(ef == 0, "GRADH is not 1 with a number-density h (%.3e)", ef);
    CHECK(ep < 1e-13, "momentum not conserved: %.3e", ep);
    CHECK(ee < 1e-13, "energy not conserved: %.3e", ee);
    disph_ctx_free(c);
  }
  return TEST_SUMMARY("test_hweight");
}
