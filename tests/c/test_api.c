/* test_api.c -- the public interface contract of disph.h:
 *   versions, status strings, names, parameter table (every id 1..30: name,
 *   bounds, default, get/set at the bounds, rejection outside them and of
 *   non-whole integer values, old value kept), unknown ids, invalid particle
 *   input (NULL ctx / arrays, n = 0, NaN / inf, non-positive m / u / h, outside
 *   a periodic box: DISPH_ERR_INVALID_ARG naming index and field, caller
 *   outputs untouched, previous particles kept), call order (DISPH_ERR_STATE),
 *   stale results after a parameter change, unknown fields, set_active errors
 *   and its semantics with read-only ghosts (all three schemes; GDISPH ghosts
 *   given Z), DISPH_ERR_NOT_CONVERGED naming the
 *   particle and leaving the state unchanged, unused vector components ignored
 *   on input and written as 0, set_field vs a fresh set_particles, run stats.
 */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testlib.h"
#include "testutil.h"

#define SENTINEL (-12345.678)

/* does msg contain the decimal number v not embedded in a longer number? */
static int has_number(const char *msg, long v) {
  char buf[32];
  snprintf(buf, sizeof buf, "%ld", v);
  const size_t L = strlen(buf);
  for (const char *p = strstr(msg, buf); p; p = strstr(p + 1, buf)) {
    const int before = p > msg && isdigit((unsigned char)p[-1]);
    const int after = isdigit((unsigned char)p[L]);
    if (!before && !after) return 1;
  }
  return 0;
}

static int all_sentinel(const double *a, size_t n) {
  for (size_t i = 0; i < n; i++)
    if (a[i] != SENTINEL) return 0;
  return 1;
}

static void fill_sentinel(double *a, size_t n) {
  for (size_t i = 0; i < n; i++) a[i] = SENTINEL;
}

/* A small valid 3D periodic set (perturbed 8^3 lattice). */
static void make_set(tu_set *s, bf_params *p, uint64_t seed) {
  bf_params_default(p);
  p->periodic[0] = p->periodic[1] = p->periodic[2] = 1;
  tu_rng rng;
  tu_rng_seed(&rng, seed);
  const int m = 8;
  tu_set_alloc(s, (size_t)m * m * m);
  const int ns[3] = {m, m, m};
  const double lo[3] = {0, 0, 0}, sp[3] = {1.0 / m, 1.0 / m, 1.0 / m};
  tu_lattice(s->pos, 3, ns, lo, sp);
  tu_perturb(s->pos, s->n, p, 0.3, &rng);
  for (size_t i = 0; i < s->n; i++) {
    s->mass[i] = (1.0 + tu_uniform(&rng)) / s->n;
    s->u[i] = 1.0 + tu_uniform(&rng);
    for (int d = 0; d < 3; d++) s->vel[3 * i + d] = tu_uniform(&rng) - 0.5;
    s->h[i] = 1.2 / m;
  }
}

/* ---- versions, status, names -------------------------------------------- */

static void test_static(void) {
  disph_ctx_free(NULL); /* no-op */
  CHECK(disph_version_number() == DISPH_VERSION_NUMBER, "version number %u vs %d",
        disph_version_number(), DISPH_VERSION_NUMBER);
  char v[32];
  snprintf(v, sizeof v, "%d.%d.%d", DISPH_VERSION_MAJOR, DISPH_VERSION_MINOR, DISPH_VERSION_PATCH);
  CHECK(disph_version_string() && strcmp(disph_version_string(), v) == 0,
        "version string '%s' vs '%s'", disph_version_string() ? disph_version_string() : "(null)",
        v);
  CHECK(disph_abi_version() == DISPH_ABI_VERSION, "abi %d vs %d", disph_abi_version(),
        DISPH_ABI_VERSION);
  const char *bi = disph_build_info();
  CHECK(bi && strlen(bi) > 0, "build info empty");
  CHECK(bi && (strstr(bi, "openmp") || strstr(bi, "OpenMP")), "build info does not state OpenMP: %s",
        bi ? bi : "");
  /* the instruction set of the loops in use, as the scan level says */
  {
    extern int disph_simd_level(void); /* internal (scan.c); the test links the static library */
    const char *want[4] = {"; simd portable;", "; simd avx2;", "; simd avx2+avx512f;",
                           "; simd avx512f;"};
    const int lv = disph_simd_level();
    CHECK(lv >= 0 && lv <= 3 && bi && strstr(bi, want[lv]), "build info '%s' vs simd level %d",
          bi ? bi : "", lv);
  }

  const char *st[8];
  for (int c = 0; c < 8; c++) {
    st[c] = disph_status_string(c);
    CHECK(st[c] && strlen(st[c]) > 0, "status string %d empty", c);
    for (int k = 0; k < c; k++)
      CHECK(st[c] && st[k] && strcmp(st[c], st[k]) != 0, "status %d and %d share a string", c,
            k);
  }
  const int unk[3] = {8, -1, 1000};
  for (int k = 0; k < 3; k++) {
    const char *s = disph_status_string(unk[k]);
    CHECK(s && strcmp(s, "unknown status") == 0, "status_string(%d) = '%s'", unk[k], s ? s : "");
  }

  CHECK(disph_scheme_name(DISPH_SCHEME_SSPH) && !strcmp(disph_scheme_name(0), "ssph"),
        "scheme 0 name");
  CHECK(disph_scheme_name(DISPH_SCHEME_DISPH) && !strcmp(disph_scheme_name(1), "disph"),
        "scheme 1 name");
  CHECK(disph_scheme_name(DISPH_SCHEME_GDISPH) && !strcmp(disph_scheme_name(2), "gdisph"),
        "scheme 2 name");
  CHECK(disph_scheme_name(DISPH_SCHEME_DISPH_EOS) &&
            !strcmp(disph_scheme_name(DISPH_SCHEME_DISPH_EOS), "disph_eos"),
        "scheme 3 name");
  CHECK(disph_scheme_name(disph_scheme_count()) == NULL && disph_scheme_name(-1) == NULL,
        "unknown scheme name");
  CHECK(disph_kernel_name(2) && !strcmp(disph_kernel_name(2), "wendland_c4"), "kernel 2 name");
  for (int k = 0; k < 4; k++) {
    CHECK(disph_kernel_name(k) && strlen(disph_kernel_name(k)) > 0, "kernel %d unnamed", k);
    for (int j = 0; j < k; j++)
      CHECK(disph_kernel_name(k) && disph_kernel_name(j) &&
                strcmp(disph_kernel_name(k), disph_kernel_name(j)) != 0,
            "kernels %d, %d share a name", j, k);
  }
  CHECK(disph_kernel_name(4) == NULL && disph_kernel_name(-1) == NULL, "unknown kernel name");
  CHECK(disph_field_name(DISPH_FIELD_ACC) && !strcmp(disph_field_name(DISPH_FIELD_ACC), "acc"),
        "field acc name");
  for (int f = 0; f <= DISPH_FIELD_ALPHA; f++) {
    const char *nm = disph_field_name(f);
    CHECK(nm && strlen(nm) > 0, "field %d unnamed", f);
    for (int g = 0; g < f; g++)
      CHECK(nm && disph_field_name(g) && strcmp(nm, disph_field_name(g)) != 0,
            "fields %d, %d share a name", g, f);
    const int want = (f == DISPH_FIELD_POS || f == DISPH_FIELD_VEL || f == DISPH_FIELD_ACC) ? 3 : 1;
    CHECK(disph_field_components(f) == want, "field %d components %d", f,
          disph_field_components(f));
  }
  CHECK(disph_field_name(DISPH_FIELD_ALPHA + 1) == NULL && disph_field_name(-1) == NULL,
        "unknown field name");
  CHECK(disph_field_components(DISPH_FIELD_ALPHA + 1) == 0 && disph_field_components(-1) == 0,
        "unknown field components");
  CHECK(disph_ctx_last_error(NULL) != NULL, "last_error(NULL) is NULL");
}

/* ---- parameters --------------------------------------------------------- */

static void test_params(void) {
  /* documented defaults (disph.h) */
  static const double doc_def[31] = {
      0,   3, DISPH_SCHEME_DISPH, 1, DISPH_KERNEL_CUBIC, 0,   5.0 / 3.0, 1, 3, 0,
      1e-6, 100, 0.3, 0.25, 0,   0,   0, 0, 1, 1,
      1,   0, 0, 0, 0, 0, 0, 0.3, 0, DISPH_H_WEIGHT_NUMBER, 0.1};
  disph_ctx *ctx = disph_ctx_create();
  CHECK(ctx != NULL, "ctx_create");
  if (!ctx) return;
  CHECK(strcmp(disph_ctx_last_error(ctx), "") == 0, "fresh ctx has an error message");
  const char *names[31] = {0};
  for (int id = 1; id <= 30; id++) {
    const char *nm = disph_param_name(id);
    names[id] = nm;
    CHECK(nm && strlen(nm) > 0, "param %d unnamed", id);
    for (int j = 1; j < id; j++)
      CHECK(nm && names[j] && strcmp(nm, names[j]) != 0, "params %d, %d share '%s'", j, id,
            nm ? nm : "");
    double lo = NAN, hi = NAN, def = NAN, cur = NAN;
    int isint = -1;
    CHECK(disph_param_bounds(id, &lo, &hi, &isint) == DISPH_OK, "bounds(%d)", id);
    CHECK(disph_param_bounds(id, &lo, &hi, NULL) == DISPH_OK, "bounds(%d, is_integer NULL)", id);
    CHECK(disph_param_default(id, &def) == DISPH_OK, "default(%d)", id);
    CHECK(disph_ctx_get_param(ctx, id, &cur) == DISPH_OK, "get(%d)", id);
    CHECK(lo <= hi, "param %s: lo %g > hi %g", nm, lo, hi);
    CHECK(isint == 0 || isint == 1, "param %s: is_integer %d", nm, isint);
    CHECK(def >= lo && def <= hi, "param %s: default %g outside [%g, %g]", nm, def, lo, hi);
    CHECK(!isint || def == floor(def), "param %s: integer default %g", nm, def);
    CHECK(cur == def, "param %s: fresh ctx has %g, default %g", nm, cur, def);
    CHECK(def == doc_def[id], "param %s: default %.17g, disph.h documents %.17g", nm, def,
          doc_def[id]);
    /* the bounds are a closed range: both ends accepted */
    const double ends[2] = {lo, hi};
    for (int e = 0; e < 2; e++) {
      if (!isfinite(ends[e])) continue;
      const int rc = disph_ctx_set_param(ctx, id, ends[e]);
      double got = NAN;
      disph_ctx_get_param(ctx, id, &got);
      CHECK(rc == DISPH_OK && got == ends[e], "param %s: set(%s bound %.17g) -> %d, get %.17g",
            nm, e ? "upper" : "lower", ends[e], rc, got);
    }
    CHECK(disph_ctx_set_param(ctx, id, def) == DISPH_OK, "param %s: restore default", nm);
    /* outside, NaN, non-whole */
    double bad[4];
    int nbad = 0;
    if (isfinite(lo) && lo > -1e300) bad[nbad++] = isint ? lo - 1 : lo - fmax(1e-9 * fabs(lo), 1e-300);
    if (isfinite(hi) && hi < 1e300) bad[nbad++] = isint ? hi + 1 : hi + fmax(1e-9 * fabs(hi), 1e-300);
    bad[nbad++] = NAN;
    if (isint && hi - lo >= 1) bad[nbad++] = lo + 0.5;
    for (int b = 0; b < nbad; b++) {
      const int rc = disph_ctx_set_param(ctx, id, bad[b]);
      double got = NAN;
      disph_ctx_get_param(ctx, id, &got);
      CHECK(rc == DISPH_ERR_PARAM, "param %s: set(%.17g) -> %d, want DISPH_ERR_PARAM", nm,
            bad[b], rc);
      CHECK(got == def, "param %s: value %.17g after a rejected set, want the old %.17g", nm, got,
            def);
      CHECK(rc == DISPH_OK || strlen(disph_ctx_last_error(ctx)) > 0,
            "param %s: no message after a rejected set", nm);
    }
  }
  /* the cases named in the brief */
  double g = 0;
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_GAMMA, 1.4) == DISPH_OK, "gamma 1.4");
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_GAMMA, 0.5) == DISPH_ERR_PARAM, "gamma 0.5 accepted");
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_GAMMA, 1.0) == DISPH_ERR_PARAM,
        "gamma 1 accepted (range is (1, 10])");
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_GAMMA, 10.0) == DISPH_OK, "gamma 10 rejected");
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_GAMMA, 1.4) == DISPH_OK, "gamma 1.4");
  disph_ctx_get_param(ctx, DISPH_PARAM_GAMMA, &g);
  CHECK(g == 1.4, "gamma %g", g);
  const char *msg = disph_ctx_last_error(ctx);
  CHECK(strcmp(msg, "") == 0, "last_error after a success is '%s'", msg);
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_GAMMA, 0.5) == DISPH_ERR_PARAM, "gamma 0.5");
  CHECK(strstr(disph_ctx_last_error(ctx), "gamma") != NULL, "message does not name gamma: '%s'",
        disph_ctx_last_error(ctx));
  disph_ctx_get_param(ctx, DISPH_PARAM_GAMMA, &g);
  CHECK(g == 1.4, "gamma changed to %g by a rejected set", g);
  double dim = 0;
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_DIM, 2) == DISPH_OK, "dim 2");
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_DIM, 4) == DISPH_ERR_PARAM, "dim 4 accepted");
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_DIM, 2.5) == DISPH_ERR_PARAM, "dim 2.5 accepted");
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_DIM, 0) == DISPH_ERR_PARAM, "dim 0 accepted");
  disph_ctx_get_param(ctx, DISPH_PARAM_DIM, &dim);
  CHECK(dim == 2, "dim %g after rejected sets, want 2", dim);
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_KERNEL, 4) == DISPH_ERR_PARAM, "kernel 4 accepted");
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_SCHEME, disph_scheme_count()) == DISPH_ERR_PARAM,
        "scheme %d (disph_scheme_count()) accepted", disph_scheme_count());
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_ZETA, 0) == DISPH_ERR_PARAM, "zeta 0 accepted");
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_ZETA, 1.5) == DISPH_ERR_PARAM, "zeta 1.5 accepted");
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_H_TOL, 0) == DISPH_ERR_PARAM, "h_tol 0 accepted");
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_AV_ALPHA, -1) == DISPH_ERR_PARAM, "alpha -1 accepted");
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_EXT_ACC_X, INFINITY) == DISPH_ERR_PARAM,
        "ext_acc inf accepted");

  /* unknown ids */
  const int unk[4] = {0, DISPH_PARAM_TIMESTEP_LIMITER + 1, 999, -1};
  for (int k = 0; k < 4; k++) {
    const int id = unk[k];
    double v = 42, lo = 42, hi = 42;
    CHECK(disph_ctx_set_param(ctx, id, 1.0) == DISPH_ERR_PARAM, "set_param(%d) not ERR_PARAM", id);
    msg = disph_ctx_last_error(ctx);
    CHECK(has_number(msg, id), "message for unknown param %d does not name it: '%s'", id, msg);
    CHECK(disph_ctx_get_param(ctx, id, &v) == DISPH_ERR_PARAM && v == 42, "get_param(%d)", id);
    CHECK(disph_param_bounds(id, &lo, &hi, NULL) == DISPH_ERR_PARAM && lo == 42 && hi == 42,
          "param_bounds(%d)", id);
    CHECK(disph_param_name(id) == NULL, "param_name(%d) not NULL", id);
    CHECK(disph_param_default(id, &v) == DISPH_ERR_PARAM && v == 42, "param_default(%d)", id);
  }
  CHECK(disph_ctx_set_param(NULL, DISPH_PARAM_GAMMA, 1.4) != DISPH_OK, "set_param(NULL ctx)");
  CHECK(disph_ctx_get_param(ctx, DISPH_PARAM_GAMMA, NULL) != DISPH_OK, "get_param(NULL value)");
  disph_ctx_free(ctx);
}

/* ---- invalid particle input -------------------------------------------- */

typedef struct bad_case {
  const char *what, *field;
  int array; /* 0 pos, 1 vel, 2 mass, 3 u, 4 h */
  int comp;
  double value;
} bad_case;

static void test_bad_particles(void) {
  tu_set s;
  bf_params p;
  make_set(&s, &p, 11);
  const size_t n = s.n, idx = 17;
  const bad_case cases[] = {
      {"pos NaN", "pos", 0, 1, NAN},          {"pos +inf", "pos", 0, 0, INFINITY},
      {"pos -inf", "pos", 0, 2, -INFINITY},   {"pos = BOX_MAX", "pos", 0, 0, 1.0},
      {"pos < BOX_MIN", "pos", 0, 1, -1e-300}, {"pos far outside", "pos", 0, 2, 7.5},
      {"vel NaN", "vel", 1, 0, NAN},          {"vel inf", "vel", 1, 2, INFINITY},
      {"mass 0", "mass", 2, 0, 0.0},          {"mass < 0", "mass", 2, 0, -1.0},
      {"mass NaN", "mass", 2, 0, NAN},        {"mass inf", "mass", 2, 0, INFINITY},
      {"u 0", "u", 3, 0, 0.0},                {"u < 0", "u", 3, 0, -0.1},
      {"u NaN", "u", 3, 0, NAN},              {"h 0", "h", 4, 0, 0.0},
      {"h < 0", "h", 4, 0, -0.1},             {"h inf", "h", 4, 0, INFINITY},
  };
  /* a context holding valid particles and a computed density: a failed call
   * must keep them (and the results) */
  disph_ctx *ref = disph_ctx_create();
  CHECK(tu_run(ref, &p, &s, 0) == 0, "reference run");
  double *rho0 = tu_field(ref, DISPH_FIELD_RHO, n), *pos0 = tu_field(ref, DISPH_FIELD_POS, n);
  double *buf = malloc(3 * n * sizeof *buf);
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    const bad_case *bc = &cases[c];
    tu_set t;
    tu_set_alloc(&t, n);
    memcpy(t.pos, s.pos, 3 * n * sizeof(double));
    memcpy(t.vel, s.vel, 3 * n * sizeof(double));
    memcpy(t.mass, s.mass, n * sizeof(double));
    memcpy(t.u, s.u, n * sizeof(double));
    memcpy(t.h, s.h, n * sizeof(double));
    double *arr[5] = {t.pos, t.vel, t.mass, t.u, t.h};
    const int nc = bc->array < 2 ? 3 : 1;
    arr[bc->array][nc * idx + bc->comp] = bc->value;
    /* fresh context */
    disph_ctx *ctx = disph_ctx_create();
    CHECK(tu_apply_params(ctx, &p) == 0, "params");
    int rc = disph_set_particles(ctx, n, t.pos, t.vel, t.mass, t.u, t.h);
    const char *msg = disph_ctx_last_error(ctx);
    CHECK(rc == DISPH_ERR_INVALID_ARG, "%s: set_particles -> %d, want INVALID_ARG", bc->what, rc);
    CHECK(has_number(msg, (long)idx), "%s: message does not name particle %zu: '%s'", bc->what,
          idx, msg);
    CHECK(strstr(msg, bc->field) != NULL, "%s: message does not name field %s: '%s'", bc->what,
          bc->field, msg);
    fill_sentinel(buf, 3 * n);
    CHECK(disph_get_field(ctx, DISPH_FIELD_POS, n, buf) != DISPH_OK && all_sentinel(buf, 3 * n),
          "%s: get_field(pos) after a failed set_particles wrote output or succeeded", bc->what);
    fill_sentinel(buf, 3 * n);
    CHECK(disph_compute_density(ctx) != DISPH_OK, "%s: density ran without particles", bc->what);
    CHECK(disph_get_field(ctx, DISPH_FIELD_RHO, n, buf) != DISPH_OK && all_sentinel(buf, n),
          "%s: get_field(rho) wrote output or succeeded", bc->what);
    disph_ctx_free(ctx);
    /* context with valid particles: keeps them, and its results */
    rc = disph_set_particles(ref, n, t.pos, t.vel, t.mass, t.u, t.h);
    CHECK(rc == DISPH_ERR_INVALID_ARG, "%s (2nd): set_particles -> %d", bc->what, rc);
    CHECK(has_number(disph_ctx_last_error(ref), (long)idx), "%s (2nd): message '%s'", bc->what,
          disph_ctx_last_error(ref));
    fill_sentinel(buf, 3 * n);
    rc = disph_get_field(ref, DISPH_FIELD_POS, n, buf);
    CHECK(rc == DISPH_OK && pos0 && memcmp(buf, pos0, 3 * n * sizeof(double)) == 0,
          "%s: previous positions not kept (rc %d)", bc->what, rc);
    fill_sentinel(buf, n);
    rc = disph_get_field(ref, DISPH_FIELD_RHO, n, buf);
    CHECK(rc == DISPH_OK && rho0 && memcmp(buf, rho0, n * sizeof(double)) == 0,
          "%s: previous density not kept after a failed set_particles (rc %d)", bc->what, rc);
    tu_set_free(&t);
  }
  /* NULL arrays, NULL ctx, n = 0 */
  {
    disph_ctx *ctx = disph_ctx_create();
    tu_apply_params(ctx, &p);
    struct {
      const char *name;
      const double *a[5];
    } nulls[4] = {{"pos", {NULL, s.vel, s.mass, s.u, s.h}},
                  {"mass", {s.pos, s.vel, NULL, s.u, s.h}},
                  {"u", {s.pos, s.vel, s.mass, NULL, s.h}},
                  {"h", {s.pos, s.vel, s.mass, s.u, NULL}}};
    for (int k = 0; k < 4; k++) {
      const int rc = disph_set_particles(ctx, n, nulls[k].a[0], nulls[k].a[1], nulls[k].a[2],
                                         nulls[k].a[3], nulls[k].a[4]);
      CHECK(rc == DISPH_ERR_INVALID_ARG, "NULL %s -> %d", nulls[k].name, rc);
      CHECK(strstr(disph_ctx_last_error(ctx), nulls[k].name) != NULL,
            "NULL %s: message '%s' does not name it", nulls[k].name, disph_ctx_last_error(ctx));
    }
    CHECK(disph_set_particles(ctx, 0, s.pos, s.vel, s.mass, s.u, s.h) == DISPH_ERR_INVALID_ARG,
          "n = 0 accepted");
    CHECK(disph_set_particles(NULL, n, s.pos, s.vel, s.mass, s.u, s.h) == DISPH_ERR_INVALID_ARG,
          "NULL ctx accepted");
    CHECK(disph_set_particles(ctx, n, s.pos, NULL, s.mass, s.u, s.h) == DISPH_OK,
          "vel = NULL rejected: %s", disph_ctx_last_error(ctx));
    fill_sentinel(buf, 3 * n);
    CHECK(disph_get_field(ctx, DISPH_FIELD_VEL, n, buf) == DISPH_OK, "get vel");
    int zero = 1;
    for (size_t i = 0; i < 3 * n; i++) zero &= buf[i] == 0.0;
    CHECK(zero, "vel = NULL does not give zero velocities");
    /* set_field with bad data: same checks, previous data kept */
    double *m2 = malloc(n * sizeof *m2);
    memcpy(m2, s.mass, n * sizeof *m2);
    m2[idx] = -3;
    CHECK(disph_set_field(ctx, DISPH_FIELD_MASS, n, m2) == DISPH_ERR_INVALID_ARG,
          "set_field(mass < 0) accepted");
    CHECK(has_number(disph_ctx_last_error(ctx), (long)idx), "set_field message '%s'",
          disph_ctx_last_error(ctx));
    fill_sentinel(buf, n);
    CHECK(disph_get_field(ctx, DISPH_FIELD_MASS, n, buf) == DISPH_OK &&
              memcmp(buf, s.mass, n * sizeof(double)) == 0,
          "mass changed by a rejected set_field");
    CHECK(disph_set_field(ctx, DISPH_FIELD_MASS, n - 1, s.mass) != DISPH_OK,
          "set_field with the wrong n accepted");
    CHECK(disph_set_field(ctx, DISPH_FIELD_MASS, n, NULL) != DISPH_OK, "set_field(NULL) accepted");
    CHECK(disph_set_field(ctx, DISPH_FIELD_ACC, n, s.vel) != DISPH_OK, "set_field(acc) accepted");
    CHECK(disph_set_field(ctx, 99, n, s.mass) != DISPH_OK, "set_field(99) accepted");
    free(m2);
    disph_ctx_free(ctx);
  }
  free(buf);
  free(rho0);
  free(pos0);
  disph_ctx_free(ref);
  tu_set_free(&s);
}

/* ---- call order and state ----------------------------------------------- */

static void test_state(void) {
  tu_set s;
  bf_params p;
  make_set(&s, &p, 12);
  const size_t n = s.n;
  double *buf = malloc(3 * n * sizeof *buf);
  disph_ctx *ctx = disph_ctx_create();
  tu_apply_params(ctx, &p);
  CHECK(disph_compute_density(ctx) == DISPH_ERR_STATE, "density without particles");
  CHECK(disph_compute_forces(ctx) == DISPH_ERR_STATE, "forces without particles");
  CHECK(disph_compute_density(NULL) != DISPH_OK && disph_compute_forces(NULL) != DISPH_OK,
        "compute(NULL)");
  fill_sentinel(buf, 3 * n);
  CHECK(disph_get_field(ctx, DISPH_FIELD_POS, n, buf) != DISPH_OK && all_sentinel(buf, 3 * n),
        "get_field without particles");
  CHECK(disph_set_particles(ctx, n, s.pos, s.vel, s.mass, s.u, s.h) == DISPH_OK, "set");
  CHECK(disph_compute_forces(ctx) == DISPH_ERR_STATE, "forces before density not ERR_STATE");
  CHECK(strlen(disph_ctx_last_error(ctx)) > 0, "no message for ERR_STATE");
  const int dens_fields[] = {DISPH_FIELD_RHO, DISPH_FIELD_Q,   DISPH_FIELD_P,   DISPH_FIELD_CS,
                             DISPH_FIELD_GRADH, DISPH_FIELD_NNGB, DISPH_FIELD_BALSARA};
  const int force_fields[] = {DISPH_FIELD_ACC, DISPH_FIELD_DUDT, DISPH_FIELD_VSIG, DISPH_FIELD_DT};
  for (size_t k = 0; k < sizeof dens_fields / sizeof dens_fields[0]; k++) {
    fill_sentinel(buf, n);
    CHECK(disph_get_field(ctx, dens_fields[k], n, buf) == DISPH_ERR_STATE && all_sentinel(buf, n),
          "get_field(%s) before density", disph_field_name(dens_fields[k]));
  }
  for (size_t k = 0; k < sizeof force_fields / sizeof force_fields[0]; k++) {
    fill_sentinel(buf, 3 * n);
    CHECK(disph_get_field(ctx, force_fields[k], n, buf) == DISPH_ERR_STATE &&
              all_sentinel(buf, 3 * n),
          "get_field(%s) before forces", disph_field_name(force_fields[k]));
  }
  CHECK(disph_get_field(ctx, DISPH_FIELD_POS, n, buf) == DISPH_OK, "pos readable after set");
  CHECK(disph_compute_density(ctx) == DISPH_OK, "density");
  for (size_t k = 0; k < sizeof force_fields / sizeof force_fields[0]; k++) {
    fill_sentinel(buf, 3 * n);
    CHECK(disph_get_field(ctx, force_fields[k], n, buf) == DISPH_ERR_STATE &&
              all_sentinel(buf, 3 * n),
          "get_field(%s) after density, before forces", disph_field_name(force_fields[k]));
  }
  CHECK(disph_get_field(ctx, DISPH_FIELD_RHO, n, buf) == DISPH_OK, "rho after density");
  CHECK(disph_compute_forces(ctx) == DISPH_OK, "forces");
  CHECK(strcmp(disph_ctx_last_error(ctx), "") == 0, "message after success: '%s'",
        disph_ctx_last_error(ctx));
  CHECK(disph_get_field(ctx, DISPH_FIELD_ACC, n, buf) == DISPH_OK, "acc after forces");
  /* unknown / unreadable fields, wrong n, NULL out */
  const int badf[] = {-1, DISPH_FIELD_GRADH_G + 1, 99, 1000};
  for (size_t k = 0; k < sizeof badf / sizeof badf[0]; k++) {
    fill_sentinel(buf, 3 * n);
    CHECK(disph_get_field(ctx, badf[k], n, buf) != DISPH_OK && all_sentinel(buf, 3 * n),
          "get_field(%d) succeeded or wrote", badf[k]);
    CHECK(has_number(disph_ctx_last_error(ctx), badf[k]), "get_field(%d) message '%s'", badf[k],
          disph_ctx_last_error(ctx));
  }
  fill_sentinel(buf, 3 * n);
  CHECK(disph_get_field(ctx, DISPH_FIELD_RHO, n - 1, buf) != DISPH_OK && all_sentinel(buf, n),
        "get_field with n - 1 succeeded or wrote");
  CHECK(disph_get_field(ctx, DISPH_FIELD_RHO, n + 1, buf) != DISPH_OK && all_sentinel(buf, n),
        "get_field with n + 1 succeeded or wrote");
  CHECK(disph_get_field(ctx, DISPH_FIELD_RHO, n, NULL) != DISPH_OK, "get_field(NULL out)");
  CHECK(disph_get_field(NULL, DISPH_FIELD_RHO, n, buf) != DISPH_OK, "get_field(NULL ctx)");

  /* a parameter change invalidates the results */
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_GAMMA, 1.4) == DISPH_OK, "gamma");
  fill_sentinel(buf, n);
  CHECK(disph_get_field(ctx, DISPH_FIELD_P, n, buf) == DISPH_ERR_STATE && all_sentinel(buf, n),
        "P readable after a gamma change");
  CHECK(disph_compute_forces(ctx) == DISPH_ERR_STATE, "forces after a gamma change");
  CHECK(disph_compute_density(ctx) == DISPH_OK && disph_compute_forces(ctx) == DISPH_OK,
        "recompute");
  /* CFL: the Courant step read back must not be stale (ERR_STATE or the new CFL) */
  double *dt1 = tu_field(ctx, DISPH_FIELD_DT, n);
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_CFL, 0.1) == DISPH_OK, "cfl 0.1");
  fill_sentinel(buf, n);
  const int rc = disph_get_field(ctx, DISPH_FIELD_DT, n, buf);
  if (rc == DISPH_OK && dt1) {
    double e = 0;
    for (size_t i = 0; i < n; i++) e = fmax(e, fabs(buf[i] / (dt1[i] * (0.1 / 0.3)) - 1));
    CHECK(e < 1e-12, "DT after CFL 0.3 -> 0.1 is stale: dt/dt_old = %.6f (want 1/3)",
          buf[0] / dt1[0]);
  } else {
    CHECK(rc == DISPH_ERR_STATE, "get_field(DT) after a CFL change -> %d", rc);
  }
  free(dt1);
  /* DIM / box change needs set_particles again */
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_DIM, 2) == DISPH_OK, "dim 2");
  CHECK(disph_compute_density(ctx) == DISPH_ERR_STATE, "density after a dim change");
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_DIM, 3) == DISPH_OK, "dim 3");
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_BOX_MAX_X, 2.0) == DISPH_OK, "box");
  CHECK(disph_compute_density(ctx) == DISPH_ERR_STATE, "density after a box change");
  CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_BOX_MAX_X, 1.0) == DISPH_OK, "box back");

  /* set_active errors */
  size_t idx[3] = {1, 5, 1};
  CHECK(disph_set_active(ctx, 3, idx) == DISPH_ERR_INVALID_ARG, "duplicate accepted");
  CHECK(has_number(disph_ctx_last_error(ctx), 1), "duplicate message '%s'",
        disph_ctx_last_error(ctx));
  idx[2] = n;
  CHECK(disph_set_active(ctx, 3, idx) == DISPH_ERR_INVALID_ARG, "index n accepted");
  CHECK(has_number(disph_ctx_last_error(ctx), (long)n), "out-of-range message '%s'",
        disph_ctx_last_error(ctx));
  idx[2] = (size_t)-1;
  CHECK(disph_set_active(ctx, 3, idx) == DISPH_ERR_INVALID_ARG, "index SIZE_MAX accepted");
  CHECK(disph_set_active(ctx, 2, NULL) == DISPH_ERR_INVALID_ARG, "idx NULL accepted");
  CHECK(disph_set_active(ctx, n + 1, idx) == DISPH_ERR_INVALID_ARG, "nactive > n accepted");
  CHECK(disph_set_active(ctx, 0, NULL) == DISPH_OK, "nactive 0 rejected");
  CHECK(disph_set_active(NULL, 0, NULL) != DISPH_OK, "set_active(NULL ctx)");
  free(buf);
  disph_ctx_free(ctx);
  tu_set_free(&s);
}

/* ---- the active list with read-only ghosts ------------------------------ */

static void test_active(void) {
  tu_set s;
  bf_params p;
  make_set(&s, &p, 13);
  p.balsara = 1;
  const size_t n = s.n;
  for (int run = 0; run < 6; run++) {
    const int scheme = run % 3;
    p.scheme = scheme;
    /* the last three: h from the number density, the pair grad-h term G of the
     * ghosts given like their other density outputs */
    p.h_weight = run < 3 ? DISPH_H_WEIGHT_SCHEME : DISPH_H_WEIGHT_NUMBER;
    disph_ctx *a = disph_ctx_create();
    CHECK(tu_run(a, &p, &s, 1) == 0, "full run");
    /* GDISPH: the ghosts need Z (state) before their Q (stored as y = Z q / U) */
    double *z = scheme == DISPH_SCHEME_GDISPH ? tu_field(a, DISPH_FIELD_Z, n) : NULL;
    enum { ND = 7 };
    const int dens[ND] = {DISPH_FIELD_RHO, DISPH_FIELD_Q, DISPH_FIELD_P, DISPH_FIELD_CS,
                          DISPH_FIELD_GRADH, DISPH_FIELD_GRADH_G, DISPH_FIELD_BALSARA};
    double *full[ND], *h = tu_field(a, DISPH_FIELD_H, n);
    for (int k = 0; k < ND; k++) full[k] = tu_field(a, dens[k], n);
    double *acc = tu_field(a, DISPH_FIELD_ACC, n), *dudt = tu_field(a, DISPH_FIELD_DUDT, n);
    disph_ctx_free(a);
    if (!h || !acc || !dudt) continue;
    /* every third particle active; the others are ghosts with given density */
    size_t na = 0, *idx = malloc(n * sizeof *idx);
    for (size_t i = 0; i < n; i += 3) idx[na++] = (i * 7) % n; /* unsorted on purpose */
    disph_ctx *b = disph_ctx_create();
    tu_apply_params(b, &p);
    /* set the particles at shifted positions first and move them to the real
     * ones after the ghosts' fields: the cell rebuild re-sorts the particles,
     * and every kept density output must follow them */
    double *shifted = malloc(3 * n * sizeof *shifted);
    for (size_t i = 0; i < 3 * n; i++) shifted[i] = fmod(s.pos[i] + 0.37, 1.0);
    CHECK(disph_set_particles(b, n, shifted, s.vel, s.mass, s.u, h) == DISPH_OK, "set");
    free(shifted);
    CHECK(disph_set_active(b, na, idx) == DISPH_OK, "set_active: %s", disph_ctx_last_error(b));
    if (z) CHECK(disph_set_field(b, DISPH_FIELD_Z, n, z) == DISPH_OK, "set_field(z)");
    p.Z = z; /* the brute force below uses the same Z */
    for (int k = 0; k < ND; k++)
      CHECK(full[k] && disph_set_field(b, dens[k], n, full[k]) == DISPH_OK,
            "set_field(%s) for ghosts: %s", disph_field_name(dens[k]), disph_ctx_last_error(b));
    CHECK(disph_set_field(b, DISPH_FIELD_POS, n, s.pos) == DISPH_OK, "set_field(pos): %s",
          disph_ctx_last_error(b));
    CHECK(disph_compute_density(b) == DISPH_OK, "active density: %s", disph_ctx_last_error(b));
    CHECK(disph_compute_forces(b) == DISPH_OK, "active forces: %s", disph_ctx_last_error(b));
    double *o_acc = malloc(3 * n * sizeof *o_acc), *o_du = malloc(n * sizeof *o_du),
           *o_rho = malloc(n * sizeof *o_rho);
    fill_sentinel(o_acc, 3 * n);
    fill_sentinel(o_du, n);
    fill_sentinel(o_rho, n);
    CHECK(disph_get_field(b, DISPH_FIELD_ACC, n, o_acc) == DISPH_OK, "acc");
    CHECK(disph_get_field(b, DISPH_FIELD_DUDT, n, o_du) == DISPH_OK, "dudt");
    CHECK(disph_get_field(b, DISPH_FIELD_RHO, n, o_rho) == DISPH_OK, "rho");
    unsigned char *is_act = calloc(n, 1);
    for (size_t k = 0; k < na; k++) is_act[idx[k]] = 1;
    /* brute-force scales */
    bf_result r;
    bf_alloc(&r, n);
    bf_density(&p, n, s.pos, s.vel, s.mass, s.u, h, &r);
    bf_forces(&p, n, s.pos, s.vel, s.mass, s.u, h, &r);
    double ea = 0, ed = 0, er = 0;
    size_t touched = 0;
    for (size_t i = 0; i < n; i++) {
      if (!is_act[i]) {
        touched += o_acc[3 * i] != SENTINEL || o_du[i] != SENTINEL || o_rho[i] != SENTINEL;
        continue;
      }
      for (int d = 0; d < 3; d++) ea = fmax(ea, fabs(o_acc[3 * i + d] - acc[3 * i + d]) / r.acc_scale[i]);
      ed = fmax(ed, fabs(o_du[i] - dudt[i]) / r.dudt_scale[i]);
      er = fmax(er, fabs(o_rho[i] / full[0][i] - 1));
    }
    printf("active list %s%s: %zu of %zu active, vs full run: acc %.1e dudt %.1e rho %.1e, "
           "inactive outputs written: %zu\n",
           disph_scheme_name(scheme), p.h_weight ? " (number-density h)" : "", na, n, ea, ed, er,
           touched);
    CHECK(ea <= 1e-10 && ed <= 1e-10 && er <= 1e-10,
          "%s: active-list results differ from the full run: acc %.2e dudt %.2e rho %.2e",
          disph_scheme_name(scheme), ea, ed, er);
    CHECK(touched == 0, "%s: %zu inactive entries of out were written", disph_scheme_name(scheme),
          touched);
    bf_free(&r);
    free(z);
    p.Z = NULL;
    free(is_act);
    free(o_acc);
    free(o_du);
    free(o_rho);
    free(idx);
    disph_ctx_free(b);
    for (int k = 0; k < ND; k++) free(full[k]);
    free(h);
    free(acc);
    free(dudt);
  }
  tu_set_free(&s);
}

/* ---- DISPH_ERR_NOT_CONVERGED -------------------------------------------- */

typedef struct snapshot {
  int rc[DISPH_FIELD_FLAGS];
  double *data[DISPH_FIELD_FLAGS];
} snapshot;

static void snap_take(const disph_ctx *ctx, size_t n, snapshot *s) {
  for (int f = 0; f < DISPH_FIELD_FLAGS; f++) {
    s->data[f] = malloc(3 * n * sizeof(double));
    fill_sentinel(s->data[f], 3 * n);
    s->rc[f] = disph_get_field(ctx, f, n, s->data[f]);
  }
}

static int snap_equal(const snapshot *a, const snapshot *b, size_t n, int *which) {
  for (int f = 0; f < DISPH_FIELD_FLAGS; f++)
    if (a->rc[f] != b->rc[f] || memcmp(a->data[f], b->data[f], 3 * n * sizeof(double))) {
      *which = f;
      return 0;
    }
  return 1;
}

static void snap_free(snapshot *s) {
  for (int f = 0; f < DISPH_FIELD_FLAGS; f++) free(s->data[f]);
}

static void test_not_converged(void) {
  tu_set s;
  bf_params p;
  make_set(&s, &p, 14);
  const size_t n = s.n;
  const double a = 1.0 / 8;
  /* (a) every h hopeless, one iteration */
  {
    disph_ctx *ctx = disph_ctx_create();
    tu_apply_params(ctx, &p);
    CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_H_MAX_ITER, 1) == DISPH_OK, "max_iter 1");
    double *hb = malloc(n * sizeof *hb);
    for (size_t i = 0; i < n; i++) hb[i] = 1e-6 * a;
    CHECK(disph_set_particles(ctx, n, s.pos, s.vel, s.mass, s.u, hb) == DISPH_OK, "set");
    const int rc = disph_compute_density(ctx);
    const char *msg = disph_ctx_last_error(ctx);
    CHECK(rc == DISPH_ERR_NOT_CONVERGED, "h_max_iter 1, h = 1e-6 a: density -> %d", rc);
    int names = 0;
    for (size_t i = 0; i < n && !names; i++) names = has_number(msg, (long)i);
    CHECK(names, "NOT_CONVERGED message names no particle: '%s'", msg);
    double *hh = tu_field(ctx, DISPH_FIELD_H, n);
    CHECK(hh && memcmp(hh, hb, n * sizeof *hb) == 0, "h changed by a failed density pass");
    CHECK(disph_compute_forces(ctx) == DISPH_ERR_STATE, "forces after a failed density");
    free(hh);
    free(hb);
    disph_ctx_free(ctx);
  }
  /* (b) one bad particle (37) among converged ones; the state is unchanged */
  {
    const size_t bad = 37;
    disph_ctx *ctx = disph_ctx_create();
    CHECK(tu_run(ctx, &p, &s, 1) == 0, "reference");
    double *hs = tu_field(ctx, DISPH_FIELD_H, n);
    CHECK(disph_ctx_set_param(ctx, DISPH_PARAM_H_MAX_ITER, 5) == DISPH_OK, "max_iter 5");
    CHECK(hs && disph_set_field(ctx, DISPH_FIELD_H, n, hs) == DISPH_OK, "set h");
    CHECK(disph_compute_density(ctx) == DISPH_OK && disph_compute_forces(ctx) == DISPH_OK,
          "converged h accepted with h_max_iter 5: %s", disph_ctx_last_error(ctx));
    snapshot good;
    snap_take(ctx, n, &good);
    double *hb = malloc(n * sizeof *hb);
    memcpy(hb, hs, n * sizeof *hb);
    hb[bad] = 1e-6 * a;
    CHECK(disph_set_field(ctx, DISPH_FIELD_H, n, hb) == DISPH_OK, "set bad h");
    snapshot before, after;
    snap_take(ctx, n, &before);
    const int rc = disph_compute_density(ctx);
    const char *msg = disph_ctx_last_error(ctx);
    CHECK(rc == DISPH_ERR_NOT_CONVERGED, "one bad h: density -> %d", rc);
    CHECK(has_number(msg, (long)bad), "NOT_CONVERGED message does not name particle %zu: '%s'",
          bad, msg);
    snap_take(ctx, n, &after);
    int which = -1;
    CHECK(snap_equal(&before, &after, n, &which),
          "a failed density pass changed field %s (rc %d -> %d)",
          which >= 0 ? disph_field_name(which) : "?", which >= 0 ? before.rc[which] : 0,
          which >= 0 ? after.rc[which] : 0);
    /* recovery: the good h again gives the same results as before */
    CHECK(disph_set_field(ctx, DISPH_FIELD_H, n, hs) == DISPH_OK, "set h back");
    CHECK(disph_compute_density(ctx) == DISPH_OK && disph_compute_forces(ctx) == DISPH_OK,
          "recovery");
    snapshot again;
    snap_take(ctx, n, &again);
    which = -1;
    CHECK(snap_equal(&good, &again, n, &which), "results after recovery differ in %s",
          which >= 0 ? disph_field_name(which) : "?");
    snap_free(&good);
    snap_free(&before);
    snap_free(&after);
    snap_free(&again);
    free(hb);
    free(hs);
    disph_ctx_free(ctx);
  }
  tu_set_free(&s);
}

/* ---- unused vector components ------------------------------------------- */

static void test_unused_components(void) {
  for (int dim = 1; dim <= 2; dim++) {
    bf_params p;
    bf_params_default(&p);
    p.dim = dim;
    p.balsara = dim == 2;
    p.ext_acc[2] = 5.0; /* z ignored */
    if (dim == 1) p.ext_acc[1] = -2.0;
    tu_rng rng;
    tu_rng_seed(&rng, 100 + dim);
    const size_t n = dim == 1 ? 200 : 600;
    tu_set s, t;
    tu_set_alloc(&s, n);
    tu_set_alloc(&t, n);
    for (size_t i = 0; i < n; i++) {
      for (int d = 0; d < 3; d++) {
        s.pos[3 * i + d] = d < dim ? tu_uniform(&rng) : 0.0;
        s.vel[3 * i + d] = d < dim ? tu_uniform(&rng) - 0.5 : 0.0;
        t.pos[3 * i + d] = d < dim ? s.pos[3 * i + d] : 1e6 * (tu_uniform(&rng) - 0.5);
        t.vel[3 * i + d] = d < dim ? s.vel[3 * i + d] : 1e6 * (tu_uniform(&rng) - 0.5);
      }
      t.mass[i] = s.mass[i] = (1 + tu_uniform(&rng)) / n;
      t.u[i] = s.u[i] = 1 + tu_uniform(&rng);
      t.h[i] = s.h[i] = dim == 1 ? 2.0 / n : 2.0 / sqrt((double)n);
    }
    disph_ctx *c1 = disph_ctx_create(), *c2 = disph_ctx_create();
    const int rc1 = tu_run(c1, &p, &s, 1), rc2 = tu_run(c2, &p, &t, 1);
    CHECK(rc1 == 0 && rc2 == 0, "%dD runs", dim);
    int ndiff = 0, nonzero = 0;
    for (int f = 0; f < DISPH_FIELD_FLAGS && rc1 == 0 && rc2 == 0; f++) {
      if (f == DISPH_FIELD_DIVV || f == DISPH_FIELD_CURLV) {
        if (dim < 2) continue;
      }
      double *a = tu_field(c1, f, n), *b = tu_field(c2, f, n);
      const int nc = disph_field_components(f);
      if (a && b) {
        if (memcmp(a, b, nc * n * sizeof(double))) {
          ndiff++;
          CHECK(0, "%dD: field %s depends on the unused vector components", dim,
                disph_field_name(f));
        }
        if (nc == 3)
          for (size_t i = 0; i < n; i++)
            for (int d = dim; d < 3; d++)
              if (b[3 * i + d] != 0.0) nonzero++;
      }
      free(a);
      free(b);
    }
    CHECK(nonzero == 0, "%dD: %d unused output components are not 0", dim, nonzero);
    printf("unused components %dD: %d fields differ, %d non-zero unused outputs\n", dim, ndiff,
           nonzero);
    disph_ctx_free(c1);
    disph_ctx_free(c2);
    tu_set_free(&s);
    tu_set_free(&t);
  }
}

/* ---- set_field == fresh set_particles; statistics ----------------------- */

static void test_set_field_and_stats(void) {
  tu_set s, t;
  bf_params p;
  make_set(&s, &p, 15);
  make_set(&t, &p, 16); /* a second, different state */
  p.balsara = 1;
  const size_t n = s.n;
  disph_ctx *c1 = disph_ctx_create(), *c2 = disph_ctx_create();
  /* a tight h tolerance so that both h solves end at the root to round-off */
  disph_ctx_set_param(c1, DISPH_PARAM_H_TOL, 1e-14);
  disph_ctx_set_param(c2, DISPH_PARAM_H_TOL, 1e-14);
  CHECK(tu_run(c1, &p, &s, 1) == 0, "run s");
  /* move c1 to state t field by field */
  CHECK(disph_set_field(c1, DISPH_FIELD_POS, n, t.pos) == DISPH_OK, "set pos");
  CHECK(disph_set_field(c1, DISPH_FIELD_VEL, n, t.vel) == DISPH_OK, "set vel");
  CHECK(disph_set_field(c1, DISPH_FIELD_MASS, n, t.mass) == DISPH_OK, "set mass");
  CHECK(disph_set_field(c1, DISPH_FIELD_U, n, t.u) == DISPH_OK, "set u");
  CHECK(disph_set_field(c1, DISPH_FIELD_H, n, t.h) == DISPH_OK, "set h");
  CHECK(disph_compute_forces(c1) == DISPH_ERR_STATE, "forces after set_field(pos) without density");
  CHECK(disph_compute_density(c1) == DISPH_OK && disph_compute_forces(c1) == DISPH_OK, "recompute");
  CHECK(tu_run(c2, &p, &t, 1) == 0, "run t");
  bf_result r;
  bf_alloc(&r, n);
  double *h2 = tu_field(c2, DISPH_FIELD_H, n);
  if (h2) {
    bf_density(&p, n, t.pos, t.vel, t.mass, t.u, h2, &r);
    bf_forces(&p, n, t.pos, t.vel, t.mass, t.u, h2, &r);
  }
  const int fields[] = {DISPH_FIELD_H, DISPH_FIELD_RHO, DISPH_FIELD_ACC, DISPH_FIELD_DUDT};
  const double *scales[] = {NULL, NULL, r.acc_scale, r.dudt_scale};
  for (int k = 0; k < 4 && h2; k++) {
    double *a = tu_field(c1, fields[k], n), *b = tu_field(c2, fields[k], n);
    const double e =
        a && b ? bf_maxdiff(n, disph_field_components(fields[k]), a, b, scales[k], NULL) : INFINITY;
    CHECK(e <= 1e-12, "set_field path vs set_particles: %s differs by %.2e",
          disph_field_name(fields[k]), e);
    free(a);
    free(b);
  }
  /* statistics of the current state */
  double mass = 0, eth = 0, ekin = 0, mom[3] = {0, 0, 0}, mabs = 0;
  for (size_t i = 0; i < n; i++) {
    mass += t.mass[i];
    eth += t.mass[i] * t.u[i];
    for (int d = 0; d < 3; d++) {
      ekin += 0.5 * t.mass[i] * t.vel[3 * i + d] * t.vel[3 * i + d];
      mom[d] += t.mass[i] * t.vel[3 * i + d];
      mabs += fabs(t.mass[i] * t.vel[3 * i + d]);
    }
  }
  const struct {
    int id;
    double want, scale;
  } st[] = {{DISPH_STAT_N, (double)n, 1},          {DISPH_STAT_MASS, mass, mass},
            {DISPH_STAT_ETHERM, eth, eth},         {DISPH_STAT_EKIN, ekin, ekin},
            {DISPH_STAT_MOM_X, mom[0], mabs},      {DISPH_STAT_MOM_Y, mom[1], mabs},
            {DISPH_STAT_MOM_Z, mom[2], mabs},  {DISPH_STAT_STEPS, 0, 1},
            {DISPH_STAT_TIME, 0, 1}};
  for (size_t k = 0; k < sizeof st / sizeof st[0]; k++) {
    double v = NAN;
    CHECK(disph_get_stat(c1, st[k].id, &v) == DISPH_OK, "get_stat(%d)", st[k].id);
    CHECK(fabs(v - st[k].want) <= 1e-13 * st[k].scale, "stat %d = %.17g, want %.17g", st[k].id, v,
          st[k].want);
  }
  double it = 0;
  CHECK(disph_get_stat(c1, DISPH_STAT_H_ITER_MAX, &it) == DISPH_OK && it >= 1 && it <= 100,
        "h iterations %g", it);
  double v = 0;
  CHECK(disph_get_stat(c1, 999, &v) != DISPH_OK, "get_stat(999) accepted");
  CHECK(disph_get_stat(c1, DISPH_STAT_N, NULL) != DISPH_OK, "get_stat(NULL) accepted");
  bf_free(&r);
  free(h2);
  disph_ctx_free(c1);
  disph_ctx_free(c2);
  tu_set_free(&s);
  tu_set_free(&t);
}

int main(void) {
  test_static();
  test_params();
  test_bad_particles();
  test_state();
  test_active();
  test_not_converged();
  test_unused_components();
  test_set_field_and_stats();
  return TEST_SUMMARY("test_api");
}
