/* test_meta.c -- the metadata queries against what the library does:
 *  - the parameter table: every id from 1 up to the first unknown one has a
 *    name, bounds holding its default and a new context's value, and
 *    disph_param_invalidates() says exactly what a change makes stale
 *    (seen through the public calls: get_field's DISPH_ERR_STATE, the
 *    validity word of a STATE record, a compute call refused until
 *    disph_set_particles), SCHEME's rule for Z included; what it leaves
 *    current is what a context set up with the new value computes. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "disph.h"
#include "testlib.h"
#include "testutil.h"

enum { SIDE = 8, N = SIDE * SIDE };

/* a 2D periodic context of `scheme` with the Morris switch and an
 * external field (and parameter `id` = v unless id is 0), every result
 * current (density, forces, Z for gdisph and disph_eos, alpha) */
static disph_ctx *current_ctx_with(int scheme, int id, double v) {
  static double pos[3 * N], vel[3 * N], m[N], u[N], h[N];
  tu_wavy_lattice(SIDE, pos, vel, m, u, h);
  disph_ctx *c = disph_ctx_create();
  disph_ctx_set_param(c, DISPH_PARAM_DIM, 2);
  disph_ctx_set_param(c, DISPH_PARAM_SCHEME, scheme);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_X, 1);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_Y, 1);
  disph_ctx_set_param(c, DISPH_PARAM_AV_SWITCH, DISPH_AV_SWITCH_MORRIS);
  disph_ctx_set_param(c, DISPH_PARAM_EXT_ACC_Y, -0.5);
  if (id) CHECK(disph_ctx_set_param(c, id, v) == DISPH_OK, "set %s = %g: %s", disph_param_name(id),
                v, disph_ctx_last_error(c));
  int rc = disph_set_particles(c, N, pos, vel, m, u, h);
  if (!rc) rc = disph_compute_density(c);
  if (!rc) rc = disph_compute_forces(c);
  CHECK(rc == DISPH_OK, "set-up: %s", disph_ctx_last_error(c));
  return c;
}
static disph_ctx *current_ctx(int scheme) { return current_ctx_with(scheme, 0, 0.0); }

/* the enum disph_stale bits of what is current: the validity word of a
 * STATE record (density, forces, Z, alpha), checked against get_field */
static unsigned current(disph_ctx *c) {
  const int rs = disph_ghost_record_size(c, DISPH_GHOST_STATE);
  double *rec = malloc((size_t)rs * sizeof *rec), rho[N], acc[3 * N];
  const size_t idx0 = 0;
  CHECK(disph_ghost_pack(c, DISPH_GHOST_STATE, 1, &idx0, rec) == DISPH_OK, "pack: %s",
        disph_ctx_last_error(c));
  const unsigned w = (unsigned)rec[0];
  free(rec);
  const int d = disph_get_field(c, DISPH_FIELD_RHO, N, rho) == DISPH_OK;
  const int f = disph_get_field(c, DISPH_FIELD_ACC, N, acc) == DISPH_OK;
  CHECK(d == !!(w & DISPH_STALE_DENSITY) && f == !!(w & DISPH_STALE_FORCES),
        "validity word %u, but get_field(rho) %d, get_field(acc) %d", w, d, f);
  return w;
}

/* a valid value other than cur */
static double other_value(double cur, double lo, double hi, int isint) {
  if (isint) return cur + 1 <= hi ? cur + 1 : cur - 1;
  if (cur == 0) return 0.5 <= hi && 0.5 >= lo ? 0.5 : 0.5 * (lo + hi);
  if (cur * 1.5 <= hi && cur * 1.5 >= lo) return cur * 1.5;
  return 0.5 * (cur + lo);
}

static int nparams(void) {
  int id = 1;
  while (disph_param_name(id)) id++;
  return id;
}

static void test_param_table(void) {
  const int np = nparams();
  CHECK(np == DISPH_PARAM_TIMESTEP_LIMITER + 1, "parameters 1 .. %d named, the enum ends at %d",
        np - 1, DISPH_PARAM_TIMESTEP_LIMITER);
  disph_ctx *fresh = disph_ctx_create();
  const unsigned known = DISPH_STALE_DENSITY | DISPH_STALE_FORCES | DISPH_STALE_Z |
                         DISPH_STALE_ALPHA | DISPH_STALE_PARTICLES;
  for (int id = 1; id < np; id++) {
    const char *nm = disph_param_name(id);
    double lo, hi, def, cur;
    int isint;
    CHECK(disph_param_bounds(id, &lo, &hi, &isint) == DISPH_OK, "bounds(%s)", nm);
    CHECK(disph_param_default(id, &def) == DISPH_OK, "default(%s)", nm);
    CHECK(def >= lo && def <= hi && (!isint || def == floor(def)), "%s: default %g, [%g, %g]", nm,
          def, lo, hi);
    CHECK(disph_ctx_get_param(fresh, id, &cur) == DISPH_OK && cur == def, "%s: new ctx %g", nm,
          cur);
    for (int j = 1; j < id; j++) CHECK(strcmp(nm, disph_param_name(j)), "%s twice", nm);
    const int bits = disph_param_invalidates(id);
    CHECK(bits >= 0 && !((unsigned)bits & ~known), "%s: invalidates %d", nm, bits);
    CHECK(!(bits & DISPH_STALE_DENSITY) || (bits & DISPH_STALE_FORCES),
          "%s: invalidates the density but not the forces", nm);
  }
  CHECK(disph_param_invalidates(0) == -1 && disph_param_invalidates(np) == -1 &&
            disph_param_invalidates(-1) == -1,
        "invalidates of an unknown id");
  disph_ctx_free(fresh);
}

/* every parameter, changed on a context whose results are all current,
 * makes stale exactly what the table says */
static void test_param_invalidation(void) {
  const unsigned word = DISPH_STALE_DENSITY | DISPH_STALE_FORCES | DISPH_STALE_Z | DISPH_STALE_ALPHA;
  for (int id = 1; id < nparams(); id++) {
    disph_ctx *c = current_ctx(DISPH_SCHEME_GDISPH);
    CHECK(current(c) == word, "set-up for %s: not everything current", disph_param_name(id));
    double lo, hi, cur;
    int isint;
    disph_param_bounds(id, &lo, &hi, &isint);
    disph_ctx_get_param(c, id, &cur);
    const double v = other_value(cur, lo, hi, isint);
    CHECK(disph_ctx_set_param(c, id, v) == DISPH_OK, "set %s = %g: %s", disph_param_name(id), v,
          disph_ctx_last_error(c));
    const unsigned stale = word & ~current(c);
    const unsigned want = (unsigned)disph_param_invalidates(id) & word;
    CHECK(stale == want, "%s %g -> %g made %u stale, the table says %u", disph_param_name(id), cur,
          v, stale, want);
    /* setting the same value again changes nothing */
    disph_ctx_free(c);
    c = current_ctx(DISPH_SCHEME_GDISPH);
    CHECK(disph_ctx_set_param(c, id, cur) == DISPH_OK && current(c) == word,
          "%s set to its value: something went stale", disph_param_name(id));
    disph_ctx_free(c);
  }
  /* SCHEME's rule: Z holds another quantity in DISPH_EOS only */
  const int to[3] = {DISPH_SCHEME_SSPH, DISPH_SCHEME_DISPH, DISPH_SCHEME_DISPH_EOS};
  for (int k = 0; k < 3; k++) {
    disph_ctx *c = current_ctx(DISPH_SCHEME_GDISPH);
    disph_ctx_set_param(c, DISPH_PARAM_SCHEME, to[k]);
    const unsigned stale = word & ~current(c);
    const unsigned want = DISPH_STALE_DENSITY | DISPH_STALE_FORCES |
                          (to[k] == DISPH_SCHEME_DISPH_EOS ? DISPH_STALE_Z : 0u);
    CHECK(stale == want, "gdisph -> %s made %u stale, want %u", disph_scheme_name(to[k]), stale,
          want);
    disph_ctx_free(c);
  }
  {
    disph_ctx *c = current_ctx(DISPH_SCHEME_DISPH_EOS);
    disph_ctx_set_param(c, DISPH_PARAM_SCHEME, DISPH_SCHEME_GDISPH);
    const unsigned stale = word & ~current(c);
    CHECK(stale == word - DISPH_STALE_ALPHA, "disph_eos -> gdisph made %u stale", stale);
    disph_ctx_free(c);
  }
}

/* 1 if field f reads the same, bit for bit, from a and b */
static int same_field(disph_ctx *a, disph_ctx *b, int f) {
  const size_t m = (size_t)N * (size_t)disph_field_components(f);
  double *x = malloc(m * sizeof *x), *y = malloc(m * sizeof *y);
  const int ra = disph_get_field(a, f, N, x), rb = disph_get_field(b, f, N, y);
  const int same = ra == DISPH_OK && rb == DISPH_OK && memcmp(x, y, m * sizeof *x) == 0;
  free(x), free(y);
  return same;
}

/* What the table leaves current after a change is what a context set up
 * with the new value computes: a parameter the results depend on cannot be
 * marked as leaving them current. */
static void test_param_kept_results(void) {
  static const int dens[] = {DISPH_FIELD_H, DISPH_FIELD_RHO, DISPH_FIELD_Q, DISPH_FIELD_P,
                             DISPH_FIELD_CS, DISPH_FIELD_GRADH, DISPH_FIELD_NNGB,
                             DISPH_FIELD_BALSARA, DISPH_FIELD_DIVV, DISPH_FIELD_CURLV,
                             DISPH_FIELD_GRADH_G};
  static const int force[] = {DISPH_FIELD_ACC, DISPH_FIELD_DUDT, DISPH_FIELD_VSIG, DISPH_FIELD_DT};
  int kept = 0;
  for (int id = 1; id < nparams(); id++) {
    const int bits = disph_param_invalidates(id);
    if (bits & DISPH_STALE_DENSITY) continue;
    kept++;
    disph_ctx *a = current_ctx(DISPH_SCHEME_GDISPH);
    double lo, hi, cur;
    int isint;
    disph_param_bounds(id, &lo, &hi, &isint);
    disph_ctx_get_param(a, id, &cur);
    const double v = other_value(cur, lo, hi, isint);
    disph_ctx_set_param(a, id, v);
    disph_ctx *b = current_ctx_with(DISPH_SCHEME_GDISPH, id, v);
    for (size_t k = 0; k < sizeof dens / sizeof dens[0]; k++)
      CHECK(same_field(a, b, dens[k]), "%s %g -> %g keeps the density pass, but %s differs",
            disph_param_name(id), cur, v, disph_field_name(dens[k]));
    for (size_t k = 0; k < sizeof force / sizeof force[0] && !(bits & DISPH_STALE_FORCES); k++)
      CHECK(same_field(a, b, force[k]), "%s %g -> %g keeps the force pass, but %s differs",
            disph_param_name(id), cur, v, disph_field_name(force[k]));
    disph_ctx_free(a);
    disph_ctx_free(b);
  }
  CHECK(kept >= 10, "only %d parameters keep the density pass", kept);
}

/* DISPH_STALE_PARTICLES: the compute calls refuse (DISPH_ERR_STATE) until
 * the particles are set again; in 3D with every axis periodic, so that every
 * axis is in use */
static void test_param_particles(void) {
  enum { S3 = 5, N3 = S3 * S3 * S3 };
  static double pos[3 * N3], m[N3], u[N3], h[N3];
  const int nside[3] = {S3, S3, S3};
  const double lo[3] = {0.1 / S3, 0.1 / S3, 0.1 / S3}, dx[3] = {1.0 / S3, 1.0 / S3, 1.0 / S3};
  tu_lattice(pos, 3, nside, lo, dx);
  for (int i = 0; i < N3; i++) m[i] = 1.0 / N3, u[i] = 1, h[i] = 1.2 / S3;
  for (int id = 1; id < nparams(); id++) {
    disph_ctx *c = disph_ctx_create();
    for (int d = 0; d < 3; d++) disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_X + d, 1);
    CHECK(disph_set_particles(c, N3, pos, NULL, m, u, h) == DISPH_OK, "set_particles: %s",
          disph_ctx_last_error(c));
    double plo, phi, cur;
    int isint;
    disph_param_bounds(id, &plo, &phi, &isint);
    disph_ctx_get_param(c, id, &cur);
    disph_ctx_set_param(c, id, other_value(cur, plo, phi, isint));
    const int rc = disph_compute_density(c);
    const int want = (disph_param_invalidates(id) & DISPH_STALE_PARTICLES) != 0;
    CHECK((rc == DISPH_ERR_STATE) == want, "%s changed: compute_density -> %d (%s), the table %s",
          disph_param_name(id), rc, disph_ctx_last_error(c),
          want ? "wants DISPH_ERR_STATE" : "says the particles stand");
    disph_ctx_free(c);
  }
}

int main(void) {
  test_param_table();
  test_param_invalidation();
  test_param_kept_results();
  test_param_particles();
  return TEST_SUMMARY("test_meta");
}
