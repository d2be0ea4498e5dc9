/* test_step.c -- the leapfrog integrator disph_step().
 *
 *  - free fall: on a uniform periodic lattice the hydro forces vanish, so with
 *    a constant external acceleration every particle must follow
 *    x = x0 + g t^2 / 2, v = g t (KDK leapfrog is exact for constant a);
 *  - energy: an inviscid 1D sound wave conserves E = sum (m v^2/2 + m u) to
 *    second order in dt: the drift must fall by ~4 when dt is halved;
 *  - fixed (wall) particles neither move nor change u;
 *  - a step that fails (h cannot converge) leaves the state as it was;
 *  - u stays positive in a violent double rarefaction (v = -+2, tiny u).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "disph.h"
#include "testlib.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static disph_ctx *ctx1d(int scheme, double L, double alpha) {
  disph_ctx *c = disph_ctx_create();
  disph_ctx_set_param(c, DISPH_PARAM_DIM, 1);
  disph_ctx_set_param(c, DISPH_PARAM_SCHEME, scheme);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_X, 1);
  disph_ctx_set_param(c, DISPH_PARAM_BOX_MAX_X, L);
  disph_ctx_set_param(c, DISPH_PARAM_AV_ALPHA, alpha);
  disph_ctx_set_param(c, DISPH_PARAM_GAMMA, 1.4);
  return c;
}

static double total_energy(const disph_ctx *c) {
  double ek, et;
  disph_get_stat(c, DISPH_STAT_EKIN, &ek);
  disph_get_stat(c, DISPH_STAT_ETHERM, &et);
  return ek + et;
}

static void test_free_fall(void) {
  const int side = 8;
  const size_t n = (size_t)side * side * side;
  double *pos = malloc(3 * n * sizeof *pos), *m = malloc(n * sizeof *m);
  double *u = malloc(n * sizeof *u), *h = malloc(n * sizeof *h);
  double *x = malloc(3 * n * sizeof *x), *v = malloc(3 * n * sizeof *v);
  size_t p = 0;
  for (int i = 0; i < side; i++)
    for (int j = 0; j < side; j++)
      for (int k = 0; k < side; k++, p++) {
        pos[3 * p] = (i + 0.5) / side, pos[3 * p + 1] = (j + 0.5) / side;
        pos[3 * p + 2] = (k + 0.5) / side;
        m[p] = 1.0 / n, u[p] = 1.0, h[p] = 1.2 / side;
      }
  disph_ctx *c = disph_ctx_create();
  for (int d = 0; d < 3; d++) disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_X + d, 1);
  const double g = -0.5;
  disph_ctx_set_param(c, DISPH_PARAM_EXT_ACC_Z, g);
  int rc = disph_set_particles(c, n, pos, NULL, m, u, h);
  CHECK(rc == 0, "free fall: set_particles %s", disph_ctx_last_error(c));
  double t = 0, dt = 0;
  for (int s = 0; s < 20 && rc == 0; s++) {
    rc = disph_step(c, 0.01, &dt);
    t += dt;
  }
  CHECK(rc == 0, "free fall: step failed: %s", disph_ctx_last_error(c));
  double tt;
  disph_get_stat(c, DISPH_STAT_TIME, &tt);
  CHECK(fabs(tt - t) <= 1e-15 * t, "free fall: DISPH_STAT_TIME %.17g != sum of steps %.17g", tt, t);
  disph_get_field(c, DISPH_FIELD_POS, n, x);
  disph_get_field(c, DISPH_FIELD_VEL, n, v);
  double ex = 0, ev = 0;
  for (size_t i = 0; i < n; i++) {
    double dz = x[3 * i + 2] - (pos[3 * i + 2] + 0.5 * g * t * t);
    dz -= round(dz); /* periodic unit box */
    ex = fmax(ex, fabs(dz));
    ev = fmax(ev, fabs(v[3 * i + 2] - g * t));
    ex = fmax(ex, fabs(x[3 * i] - pos[3 * i]) + fabs(x[3 * i + 1] - pos[3 * i + 1]));
  }
  printf("free fall: t = %.3f, max |x - x0 - g t^2/2| = %.2e, max |v - g t| = %.2e\n", t, ex, ev);
  CHECK(ex < 1e-12 && ev < 1e-12, "free fall: position error %.2e, velocity error %.2e", ex, ev);
  double pz;
  disph_get_stat(c, DISPH_STAT_MOM_Z, &pz);
  CHECK(fabs(pz - g * t) < 1e-12, "free fall: momentum %.15g, expected M g t = %.15g", pz, g * t);
  disph_ctx_free(c);
  free(pos), free(m), free(u), free(h), free(x), free(v);
}

/* Sound wave in a periodic 1D box; returns |E(t_end) - E(0)| / E(0). */
static double sound_wave_drift(int scheme, double dt_max, int *ok) {
  const size_t n = 200;
  const double L = 1.0, amp = 1e-2, gam = 1.4;
  double *x = malloc(n * 3 * sizeof *x), *v = calloc(n * 3, sizeof *v);
  double *m = malloc(n * sizeof *m), *u = malloc(n * sizeof *u), *h = malloc(n * sizeof *h);
  const double cs = sqrt(gam * (gam - 1.0) * 1.0);
  for (size_t i = 0; i < n; i++) {
    const double x0 = (i + 0.5) * L / n;
    /* Lagrangian displacement of a right-moving wave: rho ~ 1 + amp sin(kx) */
    x[3 * i] = x0 - amp / (2 * M_PI) * cos(2 * M_PI * x0);
    x[3 * i + 1] = x[3 * i + 2] = 0;
    v[3 * i] = amp * cs * sin(2 * M_PI * x0);
    m[i] = L / n;
    u[i] = 1.0 * pow(1.0 + amp * sin(2 * M_PI * x0), gam - 1.0); /* adiabatic */
    h[i] = 1.2 * L / n;
  }
  disph_ctx *c = ctx1d(scheme, L, 0.0);
  int rc = disph_set_particles(c, n, x, v, m, u, h);
  double E0 = total_energy(c), t = 0, dt;
  while (rc == 0 && t < 0.5 - 1e-12) {
    rc = disph_step(c, fmin(dt_max, 0.5 - t), &dt);
    t += dt;
  }
  *ok = rc == 0;
  if (rc) fprintf(stderr, "sound wave: %s\n", disph_ctx_last_error(c));
  const double drift = fabs(total_energy(c) - E0) / E0;
  disph_ctx_free(c);
  free(x), free(v), free(m), free(u), free(h);
  return drift;
}

static void test_energy(void) {
  for (int scheme = 0; scheme < 2; scheme++) {
    int ok1, ok2;
    const double d1 = sound_wave_drift(scheme, 2e-3, &ok1);
    const double d2 = sound_wave_drift(scheme, 1e-3, &ok2);
    printf("sound wave %s: |dE|/E = %.3e (dt 2e-3), %.3e (dt 1e-3), ratio %.2f\n",
           disph_scheme_name(scheme), d1, d2, d1 / d2);
    CHECK(ok1 && ok2, "sound wave %s: a step failed", disph_scheme_name(scheme));
    CHECK(d1 < 1e-7, "sound wave %s: energy drift %.3e too large", disph_scheme_name(scheme), d1);
    CHECK(d1 / d2 > 3.0, "sound wave %s: drift ratio %.2f is not second order (want ~4)",
          disph_scheme_name(scheme), d1 / d2);
  }
}

static void test_fixed_and_restore(void) {
  const size_t n = 120;
  double *x = calloc(3 * n, sizeof *x), *v = calloc(3 * n, sizeof *v);
  double *m = malloc(n * sizeof *m), *u = malloc(n * sizeof *u), *h = malloc(n * sizeof *h);
  int32_t *fl = calloc(n, sizeof *fl);
  for (size_t i = 0; i < n; i++) {
    x[3 * i] = (i + 0.5) / n;
    v[3 * i] = 0.3 * sin(6.0 * x[3 * i]);
    m[i] = 1.0 / n, u[i] = 1.0 + 0.5 * (i < n / 2), h[i] = 1.2 / n;
    fl[i] = (i % 7 == 0) ? DISPH_FLAG_FIXED : 0;
  }
  disph_ctx *c = ctx1d(DISPH_SCHEME_DISPH, 1.0, 1.0);
  disph_ctx_set_param(c, DISPH_PARAM_EXT_ACC_X, 2.0);
  int rc = disph_set_particles(c, n, x, v, m, u, h);
  if (!rc) rc = disph_set_field_i32(c, DISPH_FIELD_FLAGS, n, fl);
  for (int s = 0; s < 10 && !rc; s++) rc = disph_step(c, 1e-3, NULL);
  CHECK(rc == 0, "fixed: steps failed: %s", disph_ctx_last_error(c));
  double *x2 = malloc(3 * n * sizeof *x2), *v2 = malloc(3 * n * sizeof *v2);
  double *u2 = malloc(n * sizeof *u2), *h2 = malloc(n * sizeof *h2);
  disph_get_field(c, DISPH_FIELD_POS, n, x2);
  disph_get_field(c, DISPH_FIELD_VEL, n, v2);
  disph_get_field(c, DISPH_FIELD_U, n, u2);
  int bad = 0, moved = 0;
  for (size_t i = 0; i < n; i++) {
    if (fl[i]) bad += x2[3 * i] != x[3 * i] || v2[3 * i] != v[3 * i] || u2[i] != u[i];
    else moved += x2[3 * i] != x[3 * i];
  }
  CHECK(bad == 0, "fixed: %d wall particles moved or changed u", bad);
  CHECK(moved > 0, "fixed: no free particle moved");

  /* Failure restores the state: h cannot converge in one iteration after a move. */
  disph_get_field(c, DISPH_FIELD_H, n, h2);
  double t0, t1;
  disph_get_stat(c, DISPH_STAT_TIME, &t0);
  disph_ctx_set_param(c, DISPH_PARAM_H_MAX_ITER, 1);
  disph_ctx_set_param(c, DISPH_PARAM_H_TOL, 1e-14);
  rc = disph_step(c, 1e-2, NULL);
  CHECK(rc == DISPH_ERR_NOT_CONVERGED, "restore: expected NOT_CONVERGED, got %d", rc);
  CHECK(strstr(disph_ctx_last_error(c), "h[") != NULL, "restore: message '%s' names no particle",
        disph_ctx_last_error(c));
  double *x3 = malloc(3 * n * sizeof *x3), *v3 = malloc(3 * n * sizeof *v3);
  double *u3 = malloc(n * sizeof *u3), *h3 = malloc(n * sizeof *h3);
  disph_get_field(c, DISPH_FIELD_POS, n, x3);
  disph_get_field(c, DISPH_FIELD_VEL, n, v3);
  disph_get_field(c, DISPH_FIELD_U, n, u3);
  disph_get_field(c, DISPH_FIELD_H, n, h3);
  disph_get_stat(c, DISPH_STAT_TIME, &t1);
  CHECK(!memcmp(x2, x3, 3 * n * sizeof *x3) && !memcmp(v2, v3, 3 * n * sizeof *v3) &&
            !memcmp(u2, u3, n * sizeof *u3) && !memcmp(h2, h3, n * sizeof *h3) && t0 == t1,
        "restore: state changed by a failed step");
  disph_ctx_free(c);
  free(x), free(v), free(m), free(u), free(h), free(fl), free(x2), free(v2), free(u2), free(h2);
  free(x3), free(v3), free(u3), free(h3);
}

static void test_positive_u(void) {
  const size_t n = 400;
  double *x = calloc(3 * n, sizeof *x), *v = calloc(3 * n, sizeof *v);
  double *m = malloc(n * sizeof *m), *u = malloc(n * sizeof *u), *h = malloc(n * sizeof *h);
  for (size_t i = 0; i < n; i++) {
    x[3 * i] = -1.0 + 2.0 * (i + 0.5) / n;
    v[3 * i] = x[3 * i] < 0 ? -2.0 : 2.0; /* Toro's 123 problem */
    m[i] = 2.0 / n, u[i] = 0.4 / (0.4 * 1.0), h[i] = 1.2 * 2.0 / n;
  }
  for (int scheme = 0; scheme < 2; scheme++) {
    disph_ctx *c = ctx1d(scheme, 2.0, 1.0);
    disph_ctx_set_param(c, DISPH_PARAM_BOX_MIN_X, -1.0);
    disph_ctx_set_param(c, DISPH_PARAM_BOX_MAX_X, 1.0);
    int rc = disph_set_particles(c, n, x, v, m, u, h);
    double t = 0, dt;
    int steps = 0;
    while (!rc && t < 0.15 && steps < 20000) rc = disph_step(c, 1e-2, &dt), t += dt, steps++;
    CHECK(rc == 0, "123 %s: step failed at t = %g: %s", disph_scheme_name(scheme), t,
          disph_ctx_last_error(c));
    double *u2 = malloc(n * sizeof *u2), umin = INFINITY, clips;
    disph_get_field(c, DISPH_FIELD_U, n, u2);
    for (size_t i = 0; i < n; i++) umin = fmin(umin, u2[i]);
    disph_get_stat(c, DISPH_STAT_U_CLIPS, &clips);
    printf("123 problem %s: t = %.3f in %d steps, min u = %.3e (u0 = 1), clipped kicks %g\n",
           disph_scheme_name(scheme), t, steps, umin, clips);
    CHECK(umin > 0 && isfinite(umin), "123 %s: min u = %g", disph_scheme_name(scheme), umin);
    free(u2);
    disph_ctx_free(c);
  }
  free(x), free(v), free(m), free(u), free(h);
}

int main(void) {
  test_free_fall();
  test_energy();
  test_fixed_and_restore();
  test_positive_u();
  return TEST_SUMMARY("test_step");
}
