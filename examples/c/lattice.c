/* lattice.c -- libdisph from plain C, no Python.
 *
 * Sets up a 3D periodic unit box filled with a cubic lattice of equal-mass
 * particles (total mass 1, so the exact density is 1) at uniform pressure,
 * displaces one particle, and runs one DISPH evaluation.  It prints what you
 * can check by hand:
 *   - the mean density (close to 1: SPH over-counts by the kernel's self term
 *     at the percent level for 48 neighbours),
 *   - the largest acceleration of the unperturbed particles far from the
 *     displaced one (zero by symmetry up to round-off),
 *   - the total momentum change sum m a, which pair antisymmetry makes zero.
 * Build: make examples;  run: build/examples/lattice */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "disph.h"

int main(void) {
  const int side = 16;
  const size_t n = (size_t)side * side * side;
  double *pos = malloc(3 * n * sizeof *pos), *mass = malloc(n * sizeof *mass);
  double *u = malloc(n * sizeof *u), *h = malloc(n * sizeof *h);
  double *acc = malloc(3 * n * sizeof *acc), *rho = malloc(n * sizeof *rho);
  if (!pos || !mass || !u || !h || !acc || !rho) return 1;
  const double dx = 1.0 / side;
  size_t p = 0;
  for (int i = 0; i < side; i++)
    for (int j = 0; j < side; j++)
      for (int k = 0; k < side; k++, p++) {
        pos[3 * p] = (i + 0.5) * dx;
        pos[3 * p + 1] = (j + 0.5) * dx;
        pos[3 * p + 2] = (k + 0.5) * dx;
        mass[p] = 1.0 / (double)n;
        u[p] = 1.5; /* P = (gamma - 1) rho u = 1 for gamma = 5/3 */
        h[p] = 1.2 * dx;
      }
  pos[0] += 0.25 * dx; /* displace particle 0 */

  disph_ctx *ctx = disph_ctx_create();
  if (!ctx) return 1;
  disph_ctx_set_param(ctx, DISPH_PARAM_SCHEME, DISPH_SCHEME_DISPH);
  disph_ctx_set_param(ctx, DISPH_PARAM_NGB, 48);
  for (int d = 0; d < 3; d++) disph_ctx_set_param(ctx, DISPH_PARAM_PERIODIC_X + d, 1);

  int rc = disph_set_particles(ctx, n, pos, NULL, mass, u, h);
  if (!rc) rc = disph_compute_density(ctx);
  if (!rc) rc = disph_compute_forces(ctx);
  if (!rc) rc = disph_get_field(ctx, DISPH_FIELD_ACC, n, acc);
  if (!rc) rc = disph_get_field(ctx, DISPH_FIELD_RHO, n, rho);
  if (rc) {
    fprintf(stderr, "libdisph: %s: %s\n", disph_status_string(rc), disph_ctx_last_error(ctx));
    disph_ctx_free(ctx);
    return 1;
  }
  double rho_mean = 0, far_acc = 0, mom[3] = {0, 0, 0}, mom_abs = 0;
  for (size_t i = 0; i < n; i++) {
    rho_mean += rho[i] / (double)n;
    const double *a = acc + 3 * i;
    for (int d = 0; d < 3; d++) mom[d] += mass[i] * a[d], mom_abs += fabs(mass[i] * a[d]);
    double r2 = 0;
    for (int d = 0; d < 3; d++) {
      double s = pos[3 * i + d] - pos[d];
      s -= round(s); /* minimum image in the unit box */
      r2 += s * s;
    }
    if (r2 > 0.45 * 0.45) far_acc = fmax(far_acc, sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]));
  }
  printf("libdisph %s, %zu particles, DISPH with grad-h\n", disph_version_string(), n);
  printf("mean density                 %.6f (exact 1)\n", rho_mean);
  printf("acceleration of particle 0   (%.4g, %.4g, %.4g)  (points back to its site: -x)\n",
         acc[0], acc[1], acc[2]);
  printf("max |a| far from particle 0  %.3g (zero up to round-off)\n", far_acc);
  printf("|sum m a| / sum |m a|        %.3g (zero up to round-off)\n",
         sqrt(mom[0] * mom[0] + mom[1] * mom[1] + mom[2] * mom[2]) / mom_abs);
  disph_ctx_free(ctx);
  free(pos), free(mass), free(u), free(h), free(acc), free(rho);
  return 0;
}
