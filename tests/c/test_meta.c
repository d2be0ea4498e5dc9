/* test_meta.c -- the metadata queries against what the library does:
 *  - the field table: units in the documented form and dimensionally right
 *    (vel = pos / T, P = rho u, ...), a description, a unique snapshot name
 *    for every field written to snapshots (every state field is), and flags
 *    that match what get_field, get_field_i32 and set_field do;
 *  - the parameter table: every id from 1 up to the first unknown one has a
 *    name, bounds holding its default and a new context's value, and
 *    disph_param_invalidates() says exactly what a change makes stale
 *    (seen through the public calls: get_field's DISPH_ERR_STATE, the
 *    validity word of a STATE record, a compute call refused until
 *    disph_set_particles), SCHEME's rule for Z included; what it leaves
 *    current is what a context set up with the new value computes;
 *  - the EOS: the callback keeps id 4, every built-in's parameters are
 *    named (uniquely) and each name is the parameter of the EOS's formula. */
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
  const unsigned word =
      DISPH_STALE_DENSITY | DISPH_STALE_FORCES | DISPH_STALE_Z | DISPH_STALE_ALPHA;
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
      CHECK(tu_same_field(a, b, N, dens[k]), "%s %g -> %g keeps the density pass, but %s differs",
            disph_param_name(id), cur, v, disph_field_name(dens[k]));
    for (size_t k = 0; k < sizeof force / sizeof force[0] && !(bits & DISPH_STALE_FORCES); k++)
      CHECK(tu_same_field(a, b, N, force[k]), "%s %g -> %g keeps the force pass, but %s differs",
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

/* ---- fields ------------------------------------------------------------ */

static int nfields(void) {
  int f = 0;
  while (disph_field_name(f)) f++;
  return f;
}

/* The exponents of M, L, T of a units string in disph.h's form ("M L^-1
 * T^-2", "1"); 0 if it is not in that form (order, spacing, "X^1" and
 * "X^0" are refused: the form is canonical). */
static int parse_units(const char *s, int e[3]) {
  static const char SYM[3] = {'M', 'L', 'T'};
  e[0] = e[1] = e[2] = 0;
  if (!strcmp(s, "1")) return 1;
  int next = 0; /* the first symbol still allowed */
  const char *p = s;
  while (*p) {
    int k = next;
    while (k < 3 && *p != SYM[k]) k++;
    if (k == 3) return 0;
    p++;
    int x = 1;
    if (*p == '^') {
      char *end;
      const long v = strtol(p + 1, &end, 10);
      if (end == p + 1 || v == 0 || v == 1 || (p[1] == '+')) return 0;
      x = (int)v;
      p = end;
    }
    e[k] = x;
    next = k + 1;
    if (*p == ' ' && p[1]) p++;
    else if (*p) return 0;
  }
  return next > 0;
}

/* the dimension of field f (exponents of M, L, T), checked parseable */
static void dims(int f, int e[3]) {
  const char *u = disph_field_units(f);
  CHECK(u && parse_units(u, e), "%s: units '%s' not in the documented form", disph_field_name(f),
        u ? u : "(null)");
}

/* e = a + k b */
static int is_dim(const int e[3], const int a[3], int k, const int b[3]) {
  for (int i = 0; i < 3; i++)
    if (e[i] != a[i] + k * b[i]) return 0;
  return 1;
}

static void test_field_table(void) {
  const int nf = nfields();
  CHECK(nf == DISPH_FIELD_ALPHA + 1, "fields 0 .. %d named, the enum ends at %d", nf - 1,
        DISPH_FIELD_ALPHA);
  for (int f = 0; f < nf; f++) {
    const char *nm = disph_field_name(f), *u = disph_field_units(f);
    const char *d = disph_field_description(f), *sn = disph_field_snapshot_name(f);
    const int fl = disph_field_flags(f);
    CHECK(u != NULL, "%s: no units", nm);
    CHECK(d && strlen(d) > 10, "%s: no description", nm);
    CHECK(fl >= 0 && fl < 64, "%s: flags %d", nm, fl);
    CHECK(!!(fl & DISPH_FIELD_BIT_VECTOR) == (disph_field_components(f) == 3),
          "%s: vector bit %d, %d components", nm, fl, disph_field_components(f));
    CHECK(!((fl & DISPH_FIELD_BIT_DENSITY) && (fl & DISPH_FIELD_BIT_FORCE)),
          "%s: made by both passes", nm);
    if (fl & DISPH_FIELD_BIT_OUTPUT) {
      CHECK(sn && sn[0] >= 'A' && sn[0] <= 'Z', "%s: snapshot name '%s'", nm, sn ? sn : "(null)");
      for (const char *c = sn; c && *c; c++)
        CHECK((*c >= 'A' && *c <= 'Z') || (*c >= 'a' && *c <= 'z') || (*c >= '0' && *c <= '9'),
              "%s: snapshot name '%s' is not one word", nm, sn);
      for (int g = 0; g < f && sn; g++)
        CHECK(!disph_field_snapshot_name(g) || strcmp(sn, disph_field_snapshot_name(g)),
              "%s and %s share the snapshot name %s", disph_field_name(g), nm, sn);
    } else {
      CHECK(sn == NULL, "%s: not written to snapshots, yet named %s", nm, sn);
    }
    /* the dimension-dependent fields are the documented two */
    const int free_dim = f == DISPH_FIELD_Z || f == DISPH_FIELD_GRADH_G;
    CHECK(u && (u[0] == '\0') == free_dim, "%s: units '%s'", nm, u ? u : "");
  }
  /* what a restart from a snapshot needs is written */
  static const int state[] = {DISPH_FIELD_POS, DISPH_FIELD_VEL, DISPH_FIELD_MASS, DISPH_FIELD_U,
                              DISPH_FIELD_H, DISPH_FIELD_FLAGS, DISPH_FIELD_MATERIAL,
                              DISPH_FIELD_Z, DISPH_FIELD_ALPHA};
  for (size_t k = 0; k < sizeof state / sizeof state[0]; k++)
    CHECK(disph_field_flags(state[k]) & DISPH_FIELD_BIT_OUTPUT, "%s is not written to snapshots",
          disph_field_name(state[k]));
  const int unk[3] = {-1, nf, 1000};
  for (int k = 0; k < 3; k++)
    CHECK(!disph_field_units(unk[k]) && !disph_field_description(unk[k]) &&
              !disph_field_snapshot_name(unk[k]) && disph_field_flags(unk[k]) == -1,
          "unknown field %d answered", unk[k]);
  /* the units against physics, not against the table */
  int x[3], v[3], a[3], m[3], u[3], du[3], rho[3], p[3], e[3];
  static const int T[3] = {0, 0, 1}, ONE[3] = {0, 0, 0}, M[3] = {1, 0, 0}, L[3] = {0, 1, 0};
  dims(DISPH_FIELD_POS, x), dims(DISPH_FIELD_VEL, v), dims(DISPH_FIELD_ACC, a);
  dims(DISPH_FIELD_MASS, m), dims(DISPH_FIELD_U, u), dims(DISPH_FIELD_DUDT, du);
  dims(DISPH_FIELD_RHO, rho), dims(DISPH_FIELD_P, p);
  CHECK(is_dim(x, ONE, 1, L) && is_dim(m, ONE, 1, M), "pos, mass: L, M");
  CHECK(is_dim(v, x, -1, T) && is_dim(a, v, -1, T), "vel = pos / T, acc = vel / T");
  CHECK(is_dim(u, v, 1, v) && is_dim(du, u, -1, T), "u = vel^2, dudt = u / T");
  CHECK(is_dim(rho, m, -3, x), "rho = m / L^3");
  CHECK(is_dim(p, rho, 1, u), "P = rho u");
  dims(DISPH_FIELD_Q, e);
  CHECK(is_dim(e, p, 0, p), "q: the units of P");
  dims(DISPH_FIELD_CS, e);
  CHECK(is_dim(e, v, 0, v), "cs: a velocity");
  dims(DISPH_FIELD_VSIG, e);
  CHECK(is_dim(e, v, 0, v), "vsig: a velocity");
  dims(DISPH_FIELD_H, e);
  CHECK(is_dim(e, x, 0, x), "h: a length");
  dims(DISPH_FIELD_DT, e);
  CHECK(is_dim(e, T, 0, T), "dt: a time");
  dims(DISPH_FIELD_DIVV, e);
  CHECK(is_dim(e, v, -1, x), "div v = vel / L");
  dims(DISPH_FIELD_CURLV, e);
  CHECK(is_dim(e, v, -1, x), "curl v = vel / L");
  static const int dimless[] = {DISPH_FIELD_GRADH, DISPH_FIELD_NNGB, DISPH_FIELD_BALSARA,
                                DISPH_FIELD_FLAGS, DISPH_FIELD_MATERIAL, DISPH_FIELD_ALPHA};
  for (size_t k = 0; k < sizeof dimless / sizeof dimless[0]; k++) {
    dims(dimless[k], e);
    CHECK(is_dim(e, ONE, 0, ONE), "%s: dimensionless", disph_field_name(dimless[k]));
  }
  /* the parser refuses what the form excludes */
  static const char *bad[] = {"L M", "L^1", "L^0", "L  T^-1", "L T^-1 ", "", "x", "L^", "M^+2"};
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++)
    CHECK(!parse_units(bad[k], e), "parse_units accepts '%s'", bad[k]);
}

/* The flags against what the calls do: int32 fields read by get_field_i32
 * only, state fields readable before any pass, density-pass fields after
 * the density pass, force-pass fields after the force pass, and
 * disph_set_field accepting exactly the settable ones (for inactive
 * particles). */
static void test_field_flags(void) {
  static double pos[3 * N], vel[3 * N], m[N], u[N], h[N], z[N];
  tu_wavy_lattice(SIDE, pos, vel, m, u, h);
  disph_ctx *c = disph_ctx_create();
  disph_ctx_set_param(c, DISPH_PARAM_DIM, 2);
  disph_ctx_set_param(c, DISPH_PARAM_SCHEME, DISPH_SCHEME_GDISPH);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_X, 1);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_Y, 1);
  disph_ctx_set_param(c, DISPH_PARAM_AV_SWITCH, DISPH_AV_SWITCH_MORRIS);
  CHECK(disph_set_particles(c, N, pos, vel, m, u, h) == DISPH_OK, "set_particles");
  for (int i = 0; i < N; i++) z[i] = 0.1 + 0.01 * i;
  CHECK(disph_set_field(c, DISPH_FIELD_Z, N, z) == DISPH_OK, "set z: %s", disph_ctx_last_error(c));
  const int nf = nfields();
  double *val[64] = {0};
  int32_t *ival[64] = {0};
  for (int stage = 0; stage < 3; stage++) {
    if (stage == 1) CHECK(disph_compute_density(c) == DISPH_OK, "density");
    if (stage == 2) CHECK(disph_compute_forces(c) == DISPH_OK, "forces");
    for (int f = 0; f < nf; f++) {
      const int fl = disph_field_flags(f), nc = disph_field_components(f);
      double *buf = malloc((size_t)N * nc * sizeof *buf);
      int32_t ib[N];
      const int rd = disph_get_field(c, f, N, buf), ri = disph_get_field_i32(c, f, N, ib);
      if (fl & DISPH_FIELD_BIT_INT32) {
        CHECK(ri == DISPH_OK && rd == DISPH_ERR_INVALID_ARG, "%s (int32): i32 %d, double %d",
              disph_field_name(f), ri, rd);
        if (stage == 2) ival[f] = malloc(sizeof ib), memcpy(ival[f], ib, sizeof ib);
      } else {
        const int want = (fl & DISPH_FIELD_BIT_FORCE)     ? stage >= 2
                         : (fl & DISPH_FIELD_BIT_DENSITY) ? stage >= 1
                                                          : 1;
        CHECK(ri == DISPH_ERR_INVALID_ARG, "%s (double) read as int32", disph_field_name(f));
        CHECK((rd == DISPH_OK) == want && (rd == DISPH_OK || rd == DISPH_ERR_STATE),
              "%s (flags %d) after %s: get_field %d", disph_field_name(f), fl,
              stage == 0 ? "no pass" : stage == 1 ? "the density pass" : "the force pass", rd);
      }
      if (stage == 2 && rd == DISPH_OK) val[f] = buf;
      else free(buf);
    }
  }
  /* set every field back to its own values, for the inactive particles */
  size_t act[N / 2];
  for (size_t i = 0; i < N / 2; i++) act[i] = 2 * i;
  CHECK(disph_set_active(c, N / 2, act) == DISPH_OK, "set_active");
  for (int f = 0; f < nf; f++) {
    const int fl = disph_field_flags(f);
    const int rc = (fl & DISPH_FIELD_BIT_INT32) ? disph_set_field_i32(c, f, N, ival[f])
                                                : disph_set_field(c, f, N, val[f]);
    const int want = (fl & DISPH_FIELD_BIT_SETTABLE) ? DISPH_OK : DISPH_ERR_INVALID_ARG;
    CHECK(rc == want, "set_field(%s), flags %d: %d (%s)", disph_field_name(f), fl, rc,
          disph_ctx_last_error(c));
    free(val[f]), free(ival[f]);
  }
  disph_ctx_free(c);
}

/* ---- equations of state ------------------------------------------------ */

/* the callback keeps its id whatever built-ins are added */
typedef char callback_id_is_4[(DISPH_EOS_CALLBACK == 4) ? 1 : -1];

/* k of parameter `name` of eos, or -1 */
static int eos_param(int eos, const char *name) {
  for (int k = 0; k < disph_eos_nparams(eos); k++)
    if (disph_eos_param_name(eos, k) && !strcmp(disph_eos_param_name(eos, k), name)) return k;
  return -1;
}

/* P of material 1 = eos with parameters given by name, at (rho, u) */
static double eos_P(int eos, int np, const char *const *names, const double *vals, double rho,
                    double u) {
  double par[DISPH_EOS_MAX_PARAMS], P = NAN, cs = NAN;
  CHECK(disph_eos_nparams(eos) == np, "%s: %d parameters, want %d", disph_eos_name(eos),
        disph_eos_nparams(eos), np);
  for (int i = 0; i < np; i++) {
    const int k = eos_param(eos, names[i]);
    CHECK(k >= 0, "%s has no parameter %s", disph_eos_name(eos), names[i]);
    if (k >= 0) par[k] = vals[i];
  }
  disph_ctx *c = disph_ctx_create();
  CHECK(disph_ctx_set_material(c, 1, eos, par, np) == DISPH_OK, "set_material(%s): %s",
        disph_eos_name(eos), disph_ctx_last_error(c));
  CHECK(disph_eos_eval(c, 1, 1, &rho, &u, &P, &cs, NULL, NULL) == DISPH_OK, "eval(%s): %s",
        disph_eos_name(eos), disph_ctx_last_error(c));
  disph_ctx_free(c);
  return P;
}

static void test_eos_table(void) {
  int nbuiltin = 0;
  for (int eos = -1; eos < 32; eos++) {
    const char *nm = disph_eos_name(eos);
    const int np = disph_eos_nparams(eos);
    if (!nm) {
      CHECK(np == -1 && !disph_eos_param_name(eos, 0), "eos %d: unnamed, %d parameters", eos, np);
      continue;
    }
    CHECK(np >= 0 && np <= DISPH_EOS_MAX_PARAMS, "%s: %d parameters", nm, np);
    if (eos != DISPH_EOS_CALLBACK) nbuiltin++;
    for (int k = 0; k < np; k++) {
      const char *pk = disph_eos_param_name(eos, k);
      CHECK(pk && pk[0], "%s: parameter %d unnamed", nm, k);
      for (int j = 0; j < k && pk; j++)
        CHECK(strcmp(pk, disph_eos_param_name(eos, j)), "%s: two parameters %s", nm, pk);
    }
    CHECK(!disph_eos_param_name(eos, np) && !disph_eos_param_name(eos, -1),
          "%s: a parameter name outside 0 .. %d", nm, np - 1);
  }
  CHECK(nbuiltin == 4, "%d built-in EOS", nbuiltin);
  const char *cb = disph_eos_name(DISPH_EOS_CALLBACK);
  CHECK(cb && !strcmp(cb, "callback") && disph_eos_nparams(DISPH_EOS_CALLBACK) == 0,
        "the callback id");
  disph_ctx *c = disph_ctx_create();
  CHECK(disph_ctx_set_material(c, 1, DISPH_EOS_CALLBACK, NULL, 0) == DISPH_ERR_PARAM,
        "the callback id taken as a built-in");
  disph_ctx_free(c);
  /* each name is the parameter it says: P by the EOS's formula */
  const double rho = 1.3, u = 2.1;
  {
    static const char *const n[] = {"gamma"};
    const double v[] = {1.4};
    CHECK(rel_err(eos_P(DISPH_EOS_IDEAL, 1, n, v, rho, u), 0.4 * rho * u, 0.4 * rho * u) < 1e-14,
          "ideal: P by name");
  }
  {
    static const char *const n[] = {"cs"};
    const double v[] = {0.7};
    CHECK(rel_err(eos_P(DISPH_EOS_ISOTHERMAL, 1, n, v, rho, u), 0.49 * rho, 0.49 * rho) < 1e-14,
          "isothermal: P by name");
  }
  {
    static const char *const n[] = {"p_inf", "gamma"};
    const double v[] = {0.3, 4.4}, want = 3.4 * rho * u - 4.4 * 0.3;
    CHECK(rel_err(eos_P(DISPH_EOS_STIFFENED, 2, n, v, rho, u), want, want) < 1e-14,
          "stiffened: P by name");
  }
  /* Tillotson (granite, Melosh 1989, with B and beta changed so that no two
   * parameters are equal), given by name in another order: the compressed,
   * the expanded hot and the hybrid state by the formulas */
  static const char *const tn[] = {"beta", "alpha", "u_cv", "u_iv", "u0",
                                   "B",    "A",     "b",    "a",    "rho0"};
  const double tv[] = {3, 5, 1.8e7, 3.5e6, 1.6e7, 1.2e10, 1.8e10, 1.3, 0.5, 2680};
  const double rho0 = 2680, a = 0.5, b = 1.3, A = 1.8e10, B = 1.2e10, u0 = 1.6e7, uiv = 3.5e6,
               ucv = 1.8e7, alpha = 5, beta = 3;
  const double r1 = 1.1 * rho0, u1 = 1e6, e1 = r1 / rho0, m1 = e1 - 1;
  const double Pc1 = (a + b / (u1 / (u0 * e1 * e1) + 1)) * r1 * u1 + A * m1 + B * m1 * m1;
  CHECK(rel_err(eos_P(DISPH_EOS_TILLOTSON, 10, tn, tv, r1, u1), Pc1, Pc1) < 1e-12,
        "tillotson compressed: P by name");
  const double r2 = 0.8 * rho0, e2 = r2 / rho0, m2 = e2 - 1, nu = 1 / e2 - 1;
  const double Pe = a * r2 * 2 * ucv + (b * r2 * 2 * ucv / (2 * ucv / (u0 * e2 * e2) + 1) +
                                        A * m2 * exp(-beta * nu)) * exp(-alpha * nu * nu);
  CHECK(rel_err(eos_P(DISPH_EOS_TILLOTSON, 10, tn, tv, r2, 2 * ucv), Pe, fabs(Pe)) < 1e-12,
        "tillotson expanded: P by name");
  const double u3 = 0.5 * (uiv + ucv), w = (u3 - uiv) / (ucv - uiv);
  const double Pc3 = (a + b / (u3 / (u0 * e2 * e2) + 1)) * r2 * u3 + A * m2 + B * m2 * m2;
  const double Pe3 = a * r2 * u3 + (b * r2 * u3 / (u3 / (u0 * e2 * e2) + 1) +
                                    A * m2 * exp(-beta * nu)) * exp(-alpha * nu * nu);
  const double Ph = w * Pe3 + (1 - w) * Pc3;
  CHECK(rel_err(eos_P(DISPH_EOS_TILLOTSON, 10, tn, tv, r2, u3), Ph, fabs(Ph)) < 1e-12,
        "tillotson hybrid: P by name");
}

int main(void) {
  test_field_table();
  test_field_flags();
  test_param_table();
  test_param_invalidation();
  test_param_kept_results();
  test_param_particles();
  test_eos_table();
  return TEST_SUMMARY("test_meta");
}
