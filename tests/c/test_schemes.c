/* test_schemes.c -- what the formulations are (schemes/, disph_scheme_*):
 * 1. DISPH_EOS is GDISPH at zeta = 1: the two give bit for bit the same
 *    state (pos, vel, u, Z, P and every other field disph_get_field reads),
 *    the same time steps, return codes and statistics over several steps, for
 *    the ideal gas, a stiffened gas and a mixture of the two, with and without
 *    grad-h, both h weights, P_REF > 0, a viscosity switch, and individual
 *    time steps with the limiter; DISPH_PARAM_ZETA does not change DISPH_EOS.
 *    The comparison can fail: GDISPH at zeta = 0.5 differs from DISPH_EOS.
 * 2. A formulation's pair_product (B and D of a neighbour formed in the pair
 *    loop from two arrays it names) gives its force_coeffs' B and D bit for
 *    bit for every particle, with and without grad-h, for both h weights,
 *    in 2D and 3D; the force pass gives the same bits through it and through
 *    the buffer of force_coeffs' values (DISPH with a held grad-h factor).
 * 3. The formulation queries (disph_scheme_count, _flags, _query,
 *    _evolved_fields, _description): the values of the four formulations;
 *    unknown ids and items refused; and for every formulation the library
 *    has, what the answers say checked against what it does: a stiffened gas
 *    runs (TAKES_EOS) or is refused (IDEAL_GAS_ONLY), a callback EOS is asked
 *    for derivatives (EOS_DERIVATIVES), ZETA and P_REF change the results
 *    (USES_ZETA, USES_P_REF) or leave their bits, Z is evolved and a ghost
 *    needs it (EVOLVED_WEIGHT), a preset runs as its base with the parameter
 *    it fixes, and a formulation without an EOS derives its pressure.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/disph_internal.h"
#include "disph.h"
#include "testlib.h"

/* ---- a small scene: a perturbed lattice with a contact and a shear ------- */
typedef struct scene {
  int dim;
  size_t n;
  double *pos, *vel, *m, *u, *h;
  int32_t *mat;
} scene;

static uint64_t rng;
static double rnd(void) { /* splitmix64 -> [0, 1) */
  uint64_t z = (rng += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

static void scene_make(scene *s, int dim) {
  const int side = dim == 2 ? 16 : 8;
  size_t n = 1;
  for (int d = 0; d < dim; d++) n *= (size_t)side;
  s->dim = dim, s->n = n;
  s->pos = calloc(3 * n, sizeof(double)), s->vel = calloc(3 * n, sizeof(double));
  s->m = calloc(n, sizeof(double)), s->u = calloc(n, sizeof(double));
  s->h = calloc(n, sizeof(double)), s->mat = calloc(n, sizeof(int32_t));
  rng = 777u + (uint64_t)dim;
  const double dx = 1.0 / side;
  for (size_t i = 0; i < n; i++) {
    size_t k = i;
    double x[3] = {0, 0, 0}, vol = 1;
    for (int d = 0; d < dim; d++) {
      x[d] = ((double)(k % (size_t)side) + 0.5 + 0.2 * (rnd() - 0.5)) * dx;
      k /= (size_t)side;
      vol *= dx;
    }
    for (int d = 0; d < 3; d++) s->pos[3 * i + d] = x[d];
    s->vel[3 * i] = 0.3 * sin(6.283185307179586 * x[1]) - 0.2 * (x[0] - 0.5);
    s->vel[3 * i + 1] = 0.1 * cos(6.283185307179586 * x[0]);
    if (dim > 2) s->vel[3 * i + 2] = 0.05 * (rnd() - 0.5);
    s->u[i] = (x[0] < 0.5 ? 1.0 : 2.5) * (x[0] < 0.2 && x[1] < 0.2 ? 3.0 : 1.0);
    s->m[i] = vol * (x[0] < 0.5 ? 1.0 : 0.4);
    s->h[i] = 1.2 * dx;
    s->mat[i] = x[1] > 0.5;
  }
}

static void scene_free(scene *s) {
  free(s->pos), free(s->vel), free(s->m), free(s->u), free(s->h), free(s->mat);
}

/* ---- 1. DISPH_EOS = GDISPH at zeta = 1 ----------------------------------- */
enum { EOS_IDEAL, EOS_STIFFENED, EOS_MIXED };

typedef struct config {
  int dim, gradh, hweight, eos, avswitch, timesteps;
  double p_ref;
} config;

/* a context of scheme for c and s (zeta set only when zeta > 0) */
static disph_ctx *make(const config *c, const scene *s, int scheme, double zeta) {
  disph_ctx *x = disph_ctx_create();
  int rc = 0;
  rc |= disph_ctx_set_param(x, DISPH_PARAM_DIM, c->dim);
  rc |= disph_ctx_set_param(x, DISPH_PARAM_SCHEME, scheme);
  if (zeta > 0) rc |= disph_ctx_set_param(x, DISPH_PARAM_ZETA, zeta);
  rc |= disph_ctx_set_param(x, DISPH_PARAM_GRADH, c->gradh);
  rc |= disph_ctx_set_param(x, DISPH_PARAM_H_WEIGHT, c->hweight);
  rc |= disph_ctx_set_param(x, DISPH_PARAM_AV_SWITCH, c->avswitch);
  rc |= disph_ctx_set_param(x, DISPH_PARAM_TIMESTEPS, c->timesteps);
  rc |= disph_ctx_set_param(x, DISPH_PARAM_GAMMA, 1.4);
  rc |= disph_ctx_set_param(x, DISPH_PARAM_P_REF, c->p_ref);
  for (int d = 0; d < c->dim; d++) rc |= disph_ctx_set_param(x, DISPH_PARAM_PERIODIC_X + d, 1);
  if (c->eos != EOS_IDEAL) {
    const double st[2] = {2.0, 0.3};
    rc |= disph_ctx_set_param(x, DISPH_PARAM_P_FLOOR, 0.01);
    rc |= disph_ctx_set_material(x, c->eos == EOS_MIXED ? 1 : 0, DISPH_EOS_STIFFENED, st, 2);
  }
  rc |= disph_set_particles(x, s->n, s->pos, s->vel, s->m, s->u, s->h);
  if (c->eos == EOS_MIXED) rc |= disph_set_field_i32(x, DISPH_FIELD_MATERIAL, s->n, s->mat);
  CHECK(rc == 0, "set-up of %s: %s", disph_scheme_name(scheme), disph_ctx_last_error(x));
  return x;
}

/* Every double and int32 field (return code and bytes) and every statistic
 * but the wall clock of a and b the same?  The first difference goes to why. */
static int same_state(disph_ctx *a, disph_ctx *b, size_t n, char *why, size_t nwhy) {
  double *fa = malloc(3 * n * sizeof *fa), *fb = malloc(3 * n * sizeof *fb);
  int32_t *ia = malloc(n * sizeof *ia), *ib = malloc(n * sizeof *ib);
  int same = fa && fb && ia && ib;
  for (int f = 0; same && f < 64; f++) {
    const int nc = disph_field_components(f);
    if (nc <= 0) continue;
    const int ra = disph_get_field(a, f, n, fa), rb = disph_get_field(b, f, n, fb);
    if (ra != rb || (ra == DISPH_OK && memcmp(fa, fb, (size_t)nc * n * sizeof *fa))) {
      snprintf(why, nwhy, "field %s (rc %d, %d)", disph_field_name(f), ra, rb);
      same = 0;
    }
    const int qa = disph_get_field_i32(a, f, n, ia), qb = disph_get_field_i32(b, f, n, ib);
    if (same && (qa != qb || (qa == DISPH_OK && memcmp(ia, ib, n * sizeof *ia)))) {
      snprintf(why, nwhy, "int field %s", disph_field_name(f));
      same = 0;
    }
  }
  for (int st = 0; same && st < 64; st++) {
    if (st == DISPH_STAT_LIB_SECONDS) continue;
    double va = 0, vb = 0;
    const int ra = disph_get_stat(a, st, &va), rb = disph_get_stat(b, st, &vb);
    if (ra != rb || memcmp(&va, &vb, sizeof va)) {
      snprintf(why, nwhy, "statistic %d (%g, %g)", st, va, vb);
      same = 0;
    }
  }
  free(fa), free(fb), free(ia), free(ib);
  return same;
}

/* steps of a and b side by side: 1 while every step's return code, dt and
 * the state after it agree (why: the first difference) */
static int same_run(disph_ctx *a, disph_ctx *b, size_t n, int steps, char *why, size_t nwhy) {
  for (int s = 0; s < steps; s++) {
    double da = 0, db = 0;
    const int ra = disph_step(a, 0.02, &da), rb = disph_step(b, 0.02, &db);
    if (ra != rb || memcmp(&da, &db, sizeof da)) {
      snprintf(why, nwhy, "step %d: rc %d, %d, dt %g, %g", s, ra, rb, da, db);
      return 0;
    }
    if (ra != DISPH_OK) {
      snprintf(why, nwhy, "step %d failed: %s", s, disph_ctx_last_error(a));
      return 0;
    }
    if (!same_state(a, b, n, why, nwhy)) return 0;
  }
  return 1;
}

static void test_preset(void) {
  static const config cfgs[] = {
      {2, 1, DISPH_H_WEIGHT_NUMBER, EOS_IDEAL, DISPH_AV_SWITCH_NONE, DISPH_TIMESTEPS_GLOBAL, 0},
      {2, 0, DISPH_H_WEIGHT_NUMBER, EOS_IDEAL, DISPH_AV_SWITCH_NONE, DISPH_TIMESTEPS_GLOBAL, 0},
      {2, 1, DISPH_H_WEIGHT_SCHEME, EOS_IDEAL, DISPH_AV_SWITCH_NONE, DISPH_TIMESTEPS_GLOBAL, 0},
      {2, 0, DISPH_H_WEIGHT_SCHEME, EOS_IDEAL, DISPH_AV_SWITCH_CULLEN, DISPH_TIMESTEPS_GLOBAL, 0},
      {2, 1, DISPH_H_WEIGHT_NUMBER, EOS_STIFFENED, DISPH_AV_SWITCH_NONE, DISPH_TIMESTEPS_GLOBAL,
       0},
      {2, 0, DISPH_H_WEIGHT_NUMBER, EOS_STIFFENED, DISPH_AV_SWITCH_NONE, DISPH_TIMESTEPS_GLOBAL,
       0.5},
      {2, 1, DISPH_H_WEIGHT_NUMBER, EOS_MIXED, DISPH_AV_SWITCH_MORRIS, DISPH_TIMESTEPS_GLOBAL,
       0.2},
      {2, 1, DISPH_H_WEIGHT_NUMBER, EOS_IDEAL, DISPH_AV_SWITCH_NONE, DISPH_TIMESTEPS_INDIVIDUAL,
       0},
      {2, 0, DISPH_H_WEIGHT_NUMBER, EOS_STIFFENED, DISPH_AV_SWITCH_CULLEN,
       DISPH_TIMESTEPS_INDIVIDUAL, 0},
      {3, 1, DISPH_H_WEIGHT_NUMBER, EOS_IDEAL, DISPH_AV_SWITCH_NONE, DISPH_TIMESTEPS_GLOBAL, 0},
      {3, 0, DISPH_H_WEIGHT_SCHEME, EOS_MIXED, DISPH_AV_SWITCH_NONE, DISPH_TIMESTEPS_INDIVIDUAL,
       0},
  };
  const int ncfg = (int)(sizeof cfgs / sizeof cfgs[0]);
  scene sc[4];
  scene_make(&sc[2], 2), scene_make(&sc[3], 3);
  char why[256];
  for (int i = 0; i < ncfg; i++) {
    const config *c = &cfgs[i];
    const scene *s = &sc[c->dim];
    char lab[160];
    snprintf(lab, sizeof lab, "%dD gradh %d h_weight %d eos %d switch %d timesteps %d p_ref %g",
             c->dim, c->gradh, c->hweight, c->eos, c->avswitch, c->timesteps, c->p_ref);
    /* DISPH_EOS keeps the default zeta (0.1, unused) in one run and 0.3 in the other */
    disph_ctx *e = make(c, s, DISPH_SCHEME_DISPH_EOS, i % 2 ? 0.3 : 0);
    disph_ctx *g = make(c, s, DISPH_SCHEME_GDISPH, 1.0);
    why[0] = 0;
    const int same = same_run(e, g, s->n, 6, why, sizeof why);
    CHECK(same, "%s: disph_eos and gdisph at zeta = 1 differ: %s", lab, why);
    printf("  preset %s: %s\n", lab, same ? "bitwise equal" : why);
    disph_ctx_free(e), disph_ctx_free(g);
  }
  /* the comparison sees a difference where there is one */
  disph_ctx *e = make(&cfgs[0], &sc[2], DISPH_SCHEME_DISPH_EOS, 0);
  disph_ctx *g = make(&cfgs[0], &sc[2], DISPH_SCHEME_GDISPH, 0.5);
  CHECK(!same_run(e, g, sc[2].n, 2, why, sizeof why),
        "gdisph at zeta = 0.5 gives disph_eos's bits");
  disph_ctx_free(e), disph_ctx_free(g);
  scene_free(&sc[2]), scene_free(&sc[3]);
}

/* ---- 2. the pair loop's product form = force_coeffs ---------------------- */
static void test_pair_product(void) {
  scene sc[4];
  scene_make(&sc[2], 2), scene_make(&sc[3], 3);
  int tested = 0;
  for (int s = 0; s < (int)DISPH_NSCHEME; s++) {
    const disph_scheme_def *def = disph_scheme_get(s);
    if (!def->pair_product) continue;
    for (int dim = 2; dim <= 3; dim++)
      for (int gradh = 0; gradh < 2; gradh++)
        for (int hw = 0; hw < 2; hw++) {
          const config c = {dim, gradh, hw, EOS_IDEAL, DISPH_AV_SWITCH_NONE,
                            DISPH_TIMESTEPS_GLOBAL, 0};
          disph_ctx *x = make(&c, &sc[dim], s, 0);
          CHECK(disph_compute_density(x) == DISPH_OK, "%s", disph_ctx_last_error(x));
          const double *a = NULL, *b = NULL;
          def->pair_product(x, &a, &b);
          /* the loop's f: grad-h's f (GRADH 1), else 1 (f absent: forces.c) */
          const int gradh1 = gradh && hw == DISPH_H_WEIGHT_SCHEME;
          size_t bad = 0;
          for (size_t k = 0; k < x->n; k++) {
            disph_coeffs cf;
            def->force_coeffs(x, k, &cf);
            const double B = x->mass[k] * a[k];
            const double D = (gradh1 ? B * x->f[k] : B) / b[k];
            bad += memcmp(&B, &cf.B, sizeof B) || memcmp(&D, &cf.D, sizeof D);
          }
          CHECK(bad == 0, "%s %dD gradh %d h_weight %d: %zu particles' B, D differ from "
                "force_coeffs'", def->name, dim, gradh, hw, bad);
          tested++;
          disph_ctx_free(x);
        }
  }
  CHECK(tested > 0, "no formulation with a pair product");
  /* DISPH, grad-h with a number-density h: f absent, the product form; with
   * f held (allocated by a pass with the formulation's h weight, then 1
   * everywhere) the force pass reads force_coeffs' buffer instead; both
   * start the h solve from the same h */
  const config c = {2, 1, DISPH_H_WEIGHT_NUMBER, EOS_IDEAL, DISPH_AV_SWITCH_NONE,
                    DISPH_TIMESTEPS_GLOBAL, 0};
  disph_ctx *p = make(&c, &sc[2], DISPH_SCHEME_DISPH, 0), *q = make(&c, &sc[2], DISPH_SCHEME_DISPH, 0);
  CHECK(disph_ctx_set_param(q, DISPH_PARAM_H_WEIGHT, DISPH_H_WEIGHT_SCHEME) == DISPH_OK &&
            disph_compute_density(q) == DISPH_OK &&
            disph_ctx_set_param(q, DISPH_PARAM_H_WEIGHT, DISPH_H_WEIGHT_NUMBER) == DISPH_OK &&
            disph_set_field(q, DISPH_FIELD_H, sc[2].n, sc[2].h) == DISPH_OK,
        "%s", disph_ctx_last_error(q));
  CHECK(p->f == NULL && q->f != NULL, "f held in one context only");
  char why[256] = "";
  CHECK(disph_compute_density(p) == DISPH_OK && disph_compute_forces(p) == DISPH_OK &&
            disph_compute_density(q) == DISPH_OK && disph_compute_forces(q) == DISPH_OK,
        "passes: %s %s", disph_ctx_last_error(p), disph_ctx_last_error(q));
  CHECK(same_state(p, q, sc[2].n, why, sizeof why),
        "disph forces through the pair product and through the buffer differ: %s", why);
  disph_ctx_free(p), disph_ctx_free(q);
  scene_free(&sc[2]), scene_free(&sc[3]);
}

/* ---- 3. the formulation queries ------------------------------------------ */
static int has(const int *f, int n, int field) {
  for (int i = 0; i < n; i++)
    if (f[i] == field) return 1;
  return 0;
}

static void test_query_values(void) {
  const int N = disph_scheme_count();
  CHECK(N >= DISPH_SCHEME_DISPH_EOS + 1, "disph_scheme_count() = %d", N);
  for (int s = 0; s < N; s++) {
    const char *d = disph_scheme_description(s);
    CHECK(disph_scheme_name(s) && d && strlen(d) > 10, "formulation %d: name or description", s);
    CHECK(disph_scheme_get(s) != NULL, "formulation %d is not in the table", s);
  }
  double v = 42;
  CHECK(!disph_scheme_name(N) && !disph_scheme_name(-1) && !disph_scheme_description(N) &&
            disph_scheme_flags(N) == -1 && disph_scheme_flags(-1) == -1 &&
            disph_scheme_evolved_fields(N, NULL, 0) == -1 &&
            disph_scheme_query(N, DISPH_SCHEME_INFO_ZETA, &v) == DISPH_ERR_PARAM &&
            disph_scheme_query(-1, DISPH_SCHEME_INFO_ZETA, &v) == DISPH_ERR_PARAM && v == 42,
        "an unknown formulation id is refused");
  CHECK(disph_scheme_query(0, 0, &v) == DISPH_ERR_PARAM &&
            disph_scheme_query(0, DISPH_SCHEME_INFO_PRESET_VALUE + 1, &v) == DISPH_ERR_PARAM &&
            disph_scheme_query(0, DISPH_SCHEME_INFO_ZETA, NULL) == DISPH_ERR_INVALID_ARG && v == 42,
        "an unknown item or a NULL value is refused, *value untouched");
  /* the four formulations of 0.3 */
  const int T = DISPH_SCHEME_FLAG_TAKES_EOS, I = DISPH_SCHEME_FLAG_IDEAL_GAS_ONLY,
            W = DISPH_SCHEME_FLAG_EVOLVED_WEIGHT, E = DISPH_SCHEME_FLAG_EOS_DERIVATIVES,
            Zf = DISPH_SCHEME_FLAG_USES_ZETA, R = DISPH_SCHEME_FLAG_USES_P_REF;
  static const struct {
    int scheme, flags;
    double zeta, preset_of, preset_param, preset_value;
    int nevolved;
  } want[] = {
      {DISPH_SCHEME_SSPH, 1, -1, -1, -1, 0, 3},
      {DISPH_SCHEME_DISPH, 2, 1, -1, -1, 0, 3},
      {DISPH_SCHEME_GDISPH, 1 | 4 | 8 | 16 | 32, -1, -1, -1, 0, 4},
      {DISPH_SCHEME_DISPH_EOS, 1 | 4 | 8 | 32, 1, DISPH_SCHEME_GDISPH, DISPH_PARAM_ZETA, 1, 4},
  };
  CHECK(T == 1 && I == 2 && W == 4 && E == 8 && Zf == 16 && R == 32, "flag values pinned");
  CHECK(DISPH_SCHEME_INFO_ZETA == 1 && DISPH_SCHEME_INFO_PRESET_OF == 2 &&
            DISPH_SCHEME_INFO_PRESET_PARAM == 3 && DISPH_SCHEME_INFO_PRESET_VALUE == 4,
        "item values pinned");
  for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
    const int s = want[i].scheme;
    const char *nm = disph_scheme_name(s);
    double z = 0, po = 0, pp = 0, pv = 0;
    CHECK(disph_scheme_query(s, DISPH_SCHEME_INFO_ZETA, &z) == DISPH_OK &&
              disph_scheme_query(s, DISPH_SCHEME_INFO_PRESET_OF, &po) == DISPH_OK &&
              disph_scheme_query(s, DISPH_SCHEME_INFO_PRESET_PARAM, &pp) == DISPH_OK &&
              disph_scheme_query(s, DISPH_SCHEME_INFO_PRESET_VALUE, &pv) == DISPH_OK,
          "%s: queries", nm);
    CHECK(disph_scheme_flags(s) == want[i].flags, "%s: flags %d, want %d", nm,
          disph_scheme_flags(s), want[i].flags);
    CHECK(z == want[i].zeta && po == want[i].preset_of && pp == want[i].preset_param &&
              pv == want[i].preset_value,
          "%s: zeta %g, preset of %g, param %g = %g", nm, z, po, pp, pv);
    int f[8];
    const int ne = disph_scheme_evolved_fields(s, f, 8);
    CHECK(ne == want[i].nevolved && f[0] == DISPH_FIELD_POS && f[1] == DISPH_FIELD_VEL &&
              f[2] == DISPH_FIELD_U && (ne == 3 || f[3] == DISPH_FIELD_Z),
          "%s: %d evolved fields", nm, ne);
    CHECK(disph_scheme_evolved_fields(s, NULL, 0) == ne && disph_scheme_evolved_fields(s, f, 1) == ne,
          "%s: evolved fields counted without room", nm);
  }
}

/* a callback EOS (the ideal gas of gamma 1.4) that notes whether it was asked
 * for the derivatives */
static int cb_asked;
static int cb_eos(void *user, size_t n, const double *rho, const double *u, double *P,
                  double *cs, double *dP_drho, double *dP_du) {
  (void)user;
  if (dP_drho && dP_du) cb_asked = 1;
  for (size_t i = 0; i < n; i++) {
    P[i] = 0.4 * rho[i] * u[i], cs[i] = sqrt(1.4 * 0.4 * u[i]);
    if (dP_drho) dP_drho[i] = 0.4 * u[i];
    if (dP_du) dP_du[i] = 0.4 * rho[i];
  }
  return 0;
}

/* two contexts differing in parameter `param` (a, b) after two steps: the
 * same state? */
static int param_matters(const scene *sc, int s, int param, double a, double b) {
  const config c = {2, 1, DISPH_H_WEIGHT_NUMBER, EOS_IDEAL, DISPH_AV_SWITCH_NONE,
                    DISPH_TIMESTEPS_GLOBAL, 0};
  disph_ctx *x = make(&c, sc, s, 0), *y = make(&c, sc, s, 0);
  CHECK(disph_ctx_set_param(x, param, a) == DISPH_OK && disph_ctx_set_param(y, param, b) == DISPH_OK,
        "set %s", disph_param_name(param));
  char why[256];
  const int same = same_run(x, y, sc->n, 2, why, sizeof why);
  disph_ctx_free(x), disph_ctx_free(y);
  return !same;
}

static void test_query_behaviour(void) {
  scene sc;
  scene_make(&sc, 2);
  const int N = disph_scheme_count();
  for (int s = 0; s < N; s++) {
    const char *nm = disph_scheme_name(s);
    const int fl = disph_scheme_flags(s);
    const disph_scheme_def *def = disph_scheme_get(s);
    /* an EOS of another material: run or refused */
    config c = {2, 1, DISPH_H_WEIGHT_NUMBER, EOS_STIFFENED, DISPH_AV_SWITCH_NONE,
                DISPH_TIMESTEPS_GLOBAL, 0};
    disph_ctx *x = make(&c, &sc, s, 0);
    const int rc = disph_compute_density(x);
    if (fl & DISPH_SCHEME_FLAG_IDEAL_GAS_ONLY)
      CHECK(rc == DISPH_ERR_UNSUPPORTED, "%s: a stiffened gas gives %d", nm, rc);
    if (fl & DISPH_SCHEME_FLAG_TAKES_EOS)
      CHECK(rc == DISPH_OK, "%s: a stiffened gas: %s", nm, disph_ctx_last_error(x));
    CHECK(!(fl & DISPH_SCHEME_FLAG_TAKES_EOS) != !(fl & DISPH_SCHEME_FLAG_IDEAL_GAS_ONLY),
          "%s: takes an EOS or only the ideal gas", nm);
    disph_ctx_free(x);
    /* a callback EOS: asked for the derivatives? */
    c.eos = EOS_IDEAL;
    x = make(&c, &sc, s, 0);
    CHECK(disph_ctx_set_material_callback(x, 0, cb_eos, NULL) == DISPH_OK, "callback");
    cb_asked = 0;
    const int rcb = disph_compute_density(x);
    if (fl & DISPH_SCHEME_FLAG_TAKES_EOS)
      CHECK(rcb == DISPH_OK && cb_asked == !!(fl & DISPH_SCHEME_FLAG_EOS_DERIVATIVES),
            "%s: callback rc %d, asked for derivatives %d", nm, rcb, cb_asked);
    disph_ctx_free(x);
    /* the parameters it reads */
    const int mz = param_matters(&sc, s, DISPH_PARAM_ZETA, 0.3, 0.6);
    const int mp = param_matters(&sc, s, DISPH_PARAM_P_REF, 0, 0.5);
    CHECK(mz == !!(fl & DISPH_SCHEME_FLAG_USES_ZETA), "%s: ZETA changes the results: %d, flag %d",
          nm, mz, !!(fl & DISPH_SCHEME_FLAG_USES_ZETA));
    CHECK(mp == !!(fl & DISPH_SCHEME_FLAG_USES_P_REF), "%s: P_REF changes the results: %d, flag %d",
          nm, mp, !!(fl & DISPH_SCHEME_FLAG_USES_P_REF));
    /* the evolved weight: evolved, and needed by a ghost */
    int ev[16], gd[32];
    const int ne = disph_scheme_evolved_fields(s, ev, 16), ng = disph_scheme_ghost_fields(s, 0, gd, 32);
    const int w = !!(fl & DISPH_SCHEME_FLAG_EVOLVED_WEIGHT);
    CHECK(has(ev, ne, DISPH_FIELD_Z) == w && has(gd, ng, DISPH_FIELD_Z) == w &&
              (def->kick_weight != NULL) == w,
          "%s: Z evolved %d, a ghost's %d, flag %d", nm, has(ev, ne, DISPH_FIELD_Z),
          has(gd, ng, DISPH_FIELD_Z), w);
    for (int i = 0; i < ne; i++)
      CHECK(has(gd, ng, ev[i]), "%s: a ghost lacks the evolved %s", nm, disph_field_name(ev[i]));
    /* a formulation without an EOS derives its pressure */
    CHECK((def->pressure != NULL) == !(fl & DISPH_SCHEME_FLAG_TAKES_EOS),
          "%s: pressure hook", nm);
    /* a preset runs as its base with the parameter it fixes */
    double po = -1, pp = -1, pv = 0, z = 0;
    disph_scheme_query(s, DISPH_SCHEME_INFO_PRESET_OF, &po);
    disph_scheme_query(s, DISPH_SCHEME_INFO_PRESET_PARAM, &pp);
    disph_scheme_query(s, DISPH_SCHEME_INFO_PRESET_VALUE, &pv);
    disph_scheme_query(s, DISPH_SCHEME_INFO_ZETA, &z);
    CHECK((po >= 0) == (def->preset_of != NULL) && (po < 0 || (pp > 0 && po != s)),
          "%s: preset of %g, parameter %g", nm, po, pp);
    if (pp == DISPH_PARAM_ZETA) CHECK(z == pv, "%s: fixes zeta = %g, says zeta %g", nm, pv, z);
    if (po >= 0) {
      const config c2 = {2, 1, DISPH_H_WEIGHT_NUMBER, EOS_IDEAL, DISPH_AV_SWITCH_CULLEN,
                         DISPH_TIMESTEPS_INDIVIDUAL, 0};
      disph_ctx *p = make(&c2, &sc, s, 0), *b = make(&c2, &sc, (int)po, 0);
      CHECK(disph_ctx_set_param(b, (int)pp, pv) == DISPH_OK, "set the preset's parameter");
      char why[256] = "";
      CHECK(same_run(p, b, sc.n, 3, why, sizeof why), "%s and %s at %s = %g differ: %s", nm,
            disph_scheme_name((int)po), disph_param_name((int)pp), pv, why);
      disph_ctx_free(p), disph_ctx_free(b);
    }
  }
  scene_free(&sc);
}

int main(void) {
  test_preset();
  test_pair_product();
  test_query_values();
  test_query_behaviour();
  return TEST_SUMMARY("test_schemes");
}
