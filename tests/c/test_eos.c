/* test_eos.c -- equations of state and DISPH for a general EOS.
 * 1. Tillotson (granite) P on every branch against values worked out here by
 *    hand from the formulas (compressed, expanded hot, hybrid, cold expanded);
 *    dP/drho, dP/du and c^2 = dP/drho + P/rho^2 dP/du against central finite
 *    differences of P on every branch; stiffened gas, isothermal and ideal
 *    against their closed forms.
 * 2. The ideal gas through the general path: DISPH_EOS with Y = (g-1) m u
 *    gives DISPH's h, rho, P, acc, du/dt to round-off (2D and 3D, grad-h on
 *    and off, unequal masses, random u).
 * 3. A callback EOS equal to the built-in one it mimics (stiffened gas):
 *    bitwise equal density and forces, for SSPH and DISPH_EOS.
 * 4. Conservation per evaluation with two Tillotson materials (granite and
 *    iron, density ratio 2.9, P_REF = A of granite), AV off: |sum m a| and
 *    |sum (m v.a + m du/dt)| <= 1e-12 of their scales for SSPH, GDISPH and
 *    DISPH_EOS.
 * 5. Errors and floors: DISPH with a Tillotson material is UNSUPPORTED; an
 *    undefined material is STATE; P + P_REF <= 0 under DISPH_EOS is
 *    NONPHYSICAL naming the particle; a floored pressure is counted in
 *    DISPH_STAT_P_FLOORED; bad parameters name themselves.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "disph.h"
#include "testlib.h"

/* ---- 1. EOS values ------------------------------------------------------- */
static double eos_P(disph_ctx *c, int m, double rho, double u) {
  double P, cs;
  disph_eos_eval(c, m, 1, &rho, &u, &P, &cs, NULL, NULL);
  return P;
}

static void test_values(void) {
  disph_ctx *c = disph_ctx_create();
  double tp[10];
  const char *name = NULL;
  CHECK(disph_tillotson_params(DISPH_TILLOTSON_GRANITE, tp, &name) == DISPH_OK &&
            strcmp(name, "granite") == 0,
        "granite preset");
  CHECK(disph_ctx_set_material(c, 1, DISPH_EOS_TILLOTSON, tp, 10) == DISPH_OK, "%s",
        disph_ctx_last_error(c));
  const double r0 = 2680, a = 0.5, b = 1.3, A = 1.8e10, B = 1.8e10, u0 = 1.6e7, uiv = 3.5e6,
               ucv = 1.8e7, al = 5, be = 5;
  /* compressed: eta = 1.2, u = 1e6 */
  {
    const double eta = 1.2, u = 1e6, rho = eta * r0, mu = 0.2;
    const double om = u / (u0 * 1.44) + 1.0;
    const double want = (a + b / om) * rho * u + A * mu + B * mu * mu;
    CHECK(rel_err(eos_P(c, 1, rho, u), want, fabs(want)) < 1e-14, "compressed P %g vs %g",
          eos_P(c, 1, rho, u), want);
  }
  /* expanded hot: eta = 0.5, u = 3e7 (> u_cv) */
  {
    const double eta = 0.5, u = 3e7, rho = eta * r0, mu = -0.5, nu = 1.0;
    const double om = u / (u0 * 0.25) + 1.0;
    const double want = a * rho * u + (b * rho * u / om + A * mu * exp(-be * nu)) * exp(-al * nu * nu);
    CHECK(rel_err(eos_P(c, 1, rho, u), want, fabs(want)) < 1e-14, "expanded P %g vs %g",
          eos_P(c, 1, rho, u), want);
  }
  /* hybrid: eta = 0.8, u = 1e7 (u_iv < u < u_cv) */
  {
    const double eta = 0.8, u = 1e7, rho = eta * r0, mu = -0.2, nu = 0.25;
    const double om = u / (u0 * 0.64) + 1.0;
    const double Pc = (a + b / om) * rho * u + A * mu + B * mu * mu;
    const double Pe = a * rho * u + (b * rho * u / om + A * mu * exp(-be * nu)) * exp(-al * nu * nu);
    const double want = ((u - uiv) * Pe + (ucv - u) * Pc) / (ucv - uiv);
    CHECK(rel_err(eos_P(c, 1, rho, u), want, fabs(want)) < 1e-13, "hybrid P %g vs %g",
          eos_P(c, 1, rho, u), want);
  }
  /* cold expanded: eta = 0.9, u = 1e5 (< u_iv): the condensed form, tension */
  {
    const double eta = 0.9, u = 1e5, rho = eta * r0, mu = -0.1;
    const double om = u / (u0 * 0.81) + 1.0;
    const double want = (a + b / om) * rho * u + A * mu + B * mu * mu;
    CHECK(want < 0 && rel_err(eos_P(c, 1, rho, u), want, fabs(want)) < 1e-13,
          "cold expanded P %g vs %g", eos_P(c, 1, rho, u), want);
  }
  /* derivatives and c^2 by central differences, every branch */
  const double states[4][2] = {{1.2, 1e6}, {0.5, 3e7}, {0.8, 1e7}, {0.9, 1e5}};
  for (int s = 0; s < 4; s++) {
    const double rho = states[s][0] * r0, u = states[s][1];
    double P, cs, dr, du;
    disph_eos_eval(c, 1, 1, &rho, &u, &P, &cs, &dr, &du);
    const double er = 1e-6 * rho, eu = 1e-6 * u;
    const double fr = (eos_P(c, 1, rho + er, u) - eos_P(c, 1, rho - er, u)) / (2 * er);
    const double fu = (eos_P(c, 1, rho, u + eu) - eos_P(c, 1, rho, u - eu)) / (2 * eu);
    CHECK(rel_err(dr, fr, fabs(fr)) < 1e-6, "branch %d dP/drho %g vs FD %g", s, dr, fr);
    CHECK(rel_err(du, fu, fabs(fu)) < 1e-6, "branch %d dP/du %g vs FD %g", s, du, fu);
    const double c2 = fr + P / (rho * rho) * fu, cmin = 0.01 * A / r0;
    const double want = c2 > cmin ? c2 : cmin;
    CHECK(rel_err(cs * cs, want, want) < 1e-6, "branch %d c^2 %g vs %g", s, cs * cs, want);
  }
  /* stiffened gas, isothermal, ideal */
  const double sp[2] = {4.4, 6e8}, ip[1] = {2.0}, gp[1] = {1.4};
  CHECK(disph_ctx_set_material(c, 2, DISPH_EOS_STIFFENED, sp, 2) == DISPH_OK, "stiffened");
  CHECK(disph_ctx_set_material(c, 3, DISPH_EOS_ISOTHERMAL, ip, 1) == DISPH_OK, "isothermal");
  CHECK(disph_ctx_set_material(c, 4, DISPH_EOS_IDEAL, gp, 1) == DISPH_OK, "ideal");
  {
    const double rho = 1100, u = 1.5e6;
    double P, cs;
    disph_eos_eval(c, 2, 1, &rho, &u, &P, &cs, NULL, NULL);
    const double want = 3.4 * rho * u - 4.4 * 6e8;
    CHECK(rel_err(P, want, want) < 1e-15 && rel_err(cs * cs, 4.4 * (want + 6e8) / rho, 4.4 * (want + 6e8) / rho) < 1e-14,
          "stiffened P %g cs %g", P, cs);
    disph_eos_eval(c, 3, 1, &rho, &u, &P, &cs, NULL, NULL);
    CHECK(P == 4.0 * rho && cs == 2.0, "isothermal P %g cs %g", P, cs);
    disph_eos_eval(c, 4, 1, &rho, &u, &P, &cs, NULL, NULL);
    CHECK(rel_err(P, 0.4 * rho * u, P) < 1e-15 && rel_err(cs, sqrt(1.4 * 0.4 * u), cs) < 1e-15,
          "ideal P %g cs %g", P, cs);
  }
  /* parameter checks name the problem */
  const double bad[10] = {2680, 0.5, 1.3, 1.8e10, 1.8e10, 1.6e7, 2e7, 1.8e7, 5, 5};
  CHECK(disph_ctx_set_material(c, 5, DISPH_EOS_TILLOTSON, bad, 10) == DISPH_ERR_PARAM &&
            strstr(disph_ctx_last_error(c), "u_iv < u_cv"),
        "u_iv > u_cv refused: %s", disph_ctx_last_error(c));
  CHECK(disph_ctx_set_material(c, 5, DISPH_EOS_TILLOTSON, tp, 9) == DISPH_ERR_PARAM,
        "wrong count refused");
  CHECK(disph_ctx_set_material(c, DISPH_MAX_MATERIALS, DISPH_EOS_IDEAL, gp, 1) ==
            DISPH_ERR_INVALID_ARG,
        "material id out of range refused");
  disph_ctx_free(c);
}

/* ---- particle sets --------------------------------------------------------- */
typedef struct pset {
  size_t n;
  double *pos, *vel, *mass, *u, *h;
  int32_t *mat;
} pset;

static uint64_t rng_state = 88172645463325252ull;
static double urand(void) {
  rng_state ^= rng_state << 13, rng_state ^= rng_state >> 7, rng_state ^= rng_state << 17;
  return (double)(rng_state >> 11) * (1.0 / 9007199254740992.0);
}

/* A perturbed lattice in the periodic unit box; the lower half (x < 1/2)
 * material 1, the upper material 2 (masses from rho1, rho2), u from u1, u2
 * with +-20% noise, random velocities of size vamp. */
static void make_set(pset *s, int dim, int side, double rho1, double rho2, double u1, double u2,
                     double vamp) {
  size_t n = 1;
  for (int d = 0; d < dim; d++) n *= (size_t)side;
  s->n = n;
  s->pos = calloc(3 * n, sizeof(double)), s->vel = calloc(3 * n, sizeof(double));
  s->mass = malloc(n * sizeof(double)), s->u = malloc(n * sizeof(double));
  s->h = malloc(n * sizeof(double)), s->mat = malloc(n * sizeof(int32_t));
  const double dx = 1.0 / side;
  for (size_t i = 0; i < n; i++) {
    size_t r = i;
    for (int d = 0; d < dim; d++) {
      double x = ((double)(r % (size_t)side) + 0.5 + 0.3 * (urand() - 0.5)) * dx;
      r /= (size_t)side;
      s->pos[3 * i + d] = x;
      s->vel[3 * i + d] = vamp * (urand() - 0.5);
    }
    const int lower = s->pos[3 * i] < 0.5;
    s->mat[i] = lower ? 1 : 2;
    s->mass[i] = (lower ? rho1 : rho2) * pow(dx, dim) * (1.0 + 0.2 * (urand() - 0.5));
    s->u[i] = (lower ? u1 : u2) * (1.0 + 0.4 * (urand() - 0.5));
    s->h[i] = 1.2 * dx;
  }
}

static void free_set(pset *s) {
  free(s->pos), free(s->vel), free(s->mass), free(s->u), free(s->h), free(s->mat);
}

static disph_ctx *make_ctx(int dim, int scheme, int gradh, double alpha) {
  disph_ctx *c = disph_ctx_create();
  disph_ctx_set_param(c, DISPH_PARAM_DIM, dim);
  disph_ctx_set_param(c, DISPH_PARAM_SCHEME, scheme);
  disph_ctx_set_param(c, DISPH_PARAM_GRADH, gradh);
  disph_ctx_set_param(c, DISPH_PARAM_AV_ALPHA, alpha);
  for (int d = 0; d < dim; d++) disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_X + d, 1);
  return c;
}

static double *get(disph_ctx *c, int f, size_t n) {
  double *a = malloc(3 * n * sizeof(double));
  const int rc = disph_get_field(c, f, n, a);
  CHECK(rc == DISPH_OK, "get_field %s: %s", disph_field_name(f), disph_ctx_last_error(c));
  return a;
}

static double maxrel(const double *a, const double *b, size_t m) {
  double d = 0, s = 0;
  for (size_t i = 0; i < m; i++) {
    if (fabs(a[i] - b[i]) > d) d = fabs(a[i] - b[i]);
    if (fabs(b[i]) > s) s = fabs(b[i]);
  }
  return s > 0 ? d / s : d;
}

/* ---- 2. ideal gas through DISPH_EOS = DISPH ----------------------------- */
static void test_ideal_equals_disph(void) {
  for (int dim = 2; dim <= 3; dim++)
    for (int gradh = 0; gradh <= 1; gradh++) {
      pset s;
      make_set(&s, dim, dim == 2 ? 24 : 10, 1.0, 3.0, 1.0, 0.4, 0.5);
      disph_ctx *cd = make_ctx(dim, DISPH_SCHEME_DISPH, gradh, 1.0);
      disph_ctx *ce = make_ctx(dim, DISPH_SCHEME_DISPH_EOS, gradh, 1.0);
      disph_set_particles(cd, s.n, s.pos, s.vel, s.mass, s.u, s.h);
      disph_set_particles(ce, s.n, s.pos, s.vel, s.mass, s.u, s.h);
      double *Y = malloc(s.n * sizeof(double));
      const double g = 5.0 / 3.0;
      for (size_t i = 0; i < s.n; i++) Y[i] = (g - 1.0) * s.mass[i] * s.u[i];
      CHECK(disph_set_field(ce, DISPH_FIELD_Z, s.n, Y) == DISPH_OK, "set Y");
      int rc = disph_compute_density(cd) || disph_compute_forces(cd) ||
               disph_compute_density(ce) || disph_compute_forces(ce);
      CHECK(!rc, "passes: %s / %s", disph_ctx_last_error(cd), disph_ctx_last_error(ce));
      const int fields[5] = {DISPH_FIELD_H, DISPH_FIELD_RHO, DISPH_FIELD_P, DISPH_FIELD_ACC,
                             DISPH_FIELD_DUDT};
      for (int f = 0; f < 5; f++) {
        double *a = get(cd, fields[f], s.n), *b = get(ce, fields[f], s.n);
        const size_t m = s.n * (size_t)disph_field_components(fields[f]);
        const double e = maxrel(b, a, m);
        CHECK(e < 1e-12, "%dD gradh %d: disph_eos %s differs from disph by %.2e", dim, gradh,
              disph_field_name(fields[f]), e);
        free(a), free(b);
      }
      /* and without setting Y: started from the SSPH volume, 5 steps */
      disph_ctx *cs = make_ctx(dim, DISPH_SCHEME_DISPH_EOS, gradh, 1.0);
      disph_ctx *cd2 = make_ctx(dim, DISPH_SCHEME_DISPH, gradh, 1.0);
      disph_set_particles(cs, s.n, s.pos, s.vel, s.mass, s.u, s.h);
      disph_set_particles(cd2, s.n, s.pos, s.vel, s.mass, s.u, s.h);
      for (int k = 0; k < 5 && !rc; k++) rc = disph_step(cs, 1e-3, NULL) || disph_step(cd2, 1e-3, NULL);
      CHECK(!rc, "steps: %s", disph_ctx_last_error(cs));
      double *a = get(cd2, DISPH_FIELD_ACC, s.n), *b = get(cs, DISPH_FIELD_ACC, s.n);
      const double e = maxrel(b, a, 3 * s.n);
      CHECK(e < 1e-11, "%dD gradh %d: 5 steps of disph_eos vs disph, acc differs by %.2e", dim,
            gradh, e);
      printf("ideal gas via disph_eos, %dD gradh %d: 5 steps, acc differs from disph by %.1e\n",
             dim, gradh, e);
      free(a), free(b), free(Y);
      disph_ctx_free(cd), disph_ctx_free(ce), disph_ctx_free(cs), disph_ctx_free(cd2);
      free_set(&s);
    }
}

/* ---- 3. callback = built-in ---------------------------------------------- */
typedef struct sg {
  double g, pinf;
  int calls;
} sg;
static int sg_eos(void *user, size_t n, const double *rho, const double *u, double *P, double *cs,
                  double *dr, double *du) {
  sg *s = user;
  s->calls++;
  for (size_t i = 0; i < n; i++) {
    P[i] = (s->g - 1.0) * rho[i] * u[i] - s->g * s->pinf;
    const double c2 = s->g * (P[i] + s->pinf) / rho[i];
    cs[i] = sqrt(c2 > 0 ? c2 : 0.0);
    if (dr) dr[i] = (s->g - 1.0) * u[i];
    if (du) du[i] = (s->g - 1.0) * rho[i];
  }
  return 0;
}

static void test_callback(void) {
  const int schemes[3] = {DISPH_SCHEME_SSPH, DISPH_SCHEME_GDISPH, DISPH_SCHEME_DISPH_EOS};
  for (int si = 0; si < 3; si++) {
    pset s;
    make_set(&s, 2, 20, 1.0, 1.3, 3.0, 2.5, 0.3);
    sg user = {4.4, 1.0, 0};
    const double par[2] = {4.4, 1.0};
    disph_ctx *cb = make_ctx(2, schemes[si], 1, 1.0), *bi = make_ctx(2, schemes[si], 1, 1.0);
    disph_set_particles(cb, s.n, s.pos, s.vel, s.mass, s.u, s.h);
    disph_set_particles(bi, s.n, s.pos, s.vel, s.mass, s.u, s.h);
    disph_set_field_i32(cb, DISPH_FIELD_MATERIAL, s.n, s.mat);
    disph_set_field_i32(bi, DISPH_FIELD_MATERIAL, s.n, s.mat);
    for (int m = 1; m <= 2; m++) {
      disph_ctx_set_material_callback(cb, m, sg_eos, &user);
      disph_ctx_set_material(bi, m, DISPH_EOS_STIFFENED, par, 2);
    }
    disph_ctx_set_param(cb, DISPH_PARAM_P_REF, 1.0);
    disph_ctx_set_param(bi, DISPH_PARAM_P_REF, 1.0);
    int rc = disph_compute_density(cb) || disph_compute_forces(cb);
    CHECK(!rc, "callback run: %s", disph_ctx_last_error(cb));
    rc = disph_compute_density(bi) || disph_compute_forces(bi);
    CHECK(!rc, "built-in run: %s", disph_ctx_last_error(bi));
    const int fields[4] = {DISPH_FIELD_P, DISPH_FIELD_CS, DISPH_FIELD_ACC, DISPH_FIELD_DUDT};
    for (int f = 0; f < 4; f++) {
      double *a = get(cb, fields[f], s.n), *b = get(bi, fields[f], s.n);
      const size_t m = s.n * (size_t)disph_field_components(fields[f]);
      CHECK(memcmp(a, b, m * sizeof(double)) == 0, "%s: callback %s differs from built-in (%.2e)",
            disph_scheme_name(schemes[si]), disph_field_name(fields[f]), maxrel(a, b, m));
      free(a), free(b);
    }
    /* one call per material per density pass (plus the SSPH start of the weight) */
    const int want = schemes[si] == DISPH_SCHEME_SSPH ? 2 : 4;
    CHECK(user.calls == want, "%s: %d callback calls, want %d", disph_scheme_name(schemes[si]),
          user.calls, want);
    int32_t back[4];
    int32_t *all = malloc(s.n * sizeof *all);
    CHECK(disph_get_field_i32(cb, DISPH_FIELD_MATERIAL, s.n, all) == DISPH_OK &&
              memcmp(all, s.mat, s.n * sizeof *all) == 0,
          "material ids read back in caller order");
    (void)back;
    free(all);
    disph_ctx_free(cb), disph_ctx_free(bi);
    free_set(&s);
  }
}

/* ---- 4. conservation with two Tillotson materials ------------------------ */
static void test_conservation(void) {
  const int schemes[3] = {DISPH_SCHEME_SSPH, DISPH_SCHEME_GDISPH, DISPH_SCHEME_DISPH_EOS};
  double gr[10], fe[10];
  disph_tillotson_params(DISPH_TILLOTSON_GRANITE, gr, NULL);
  disph_tillotson_params(DISPH_TILLOTSON_IRON, fe, NULL);
  for (int si = 0; si < 3; si++)
    for (int gradh = 0; gradh <= 1; gradh++) {
      pset s;
      make_set(&s, 2, 24, 2680.0 * 1.05, 7800.0 * 1.05, 1e6, 1e6, 300.0);
      disph_ctx *c = make_ctx(2, schemes[si], gradh, 0.0);
      disph_set_particles(c, s.n, s.pos, s.vel, s.mass, s.u, s.h);
      disph_set_field_i32(c, DISPH_FIELD_MATERIAL, s.n, s.mat);
      disph_ctx_set_material(c, 1, DISPH_EOS_TILLOTSON, gr, 10);
      disph_ctx_set_material(c, 2, DISPH_EOS_TILLOTSON, fe, 10);
      disph_ctx_set_param(c, DISPH_PARAM_P_REF, 1.8e10);
      int rc = disph_compute_density(c) || disph_compute_forces(c);
      CHECK(!rc, "%s: %s", disph_scheme_name(schemes[si]), disph_ctx_last_error(c));
      double *a = get(c, DISPH_FIELD_ACC, s.n), *du = get(c, DISPH_FIELD_DUDT, s.n);
      double mom[3] = {0, 0, 0}, msc = 0, e = 0, esc = 0;
      for (size_t i = 0; i < s.n; i++) {
        for (int d = 0; d < 3; d++) {
          mom[d] += s.mass[i] * a[3 * i + d];
          msc += fabs(s.mass[i] * a[3 * i + d]);
          e += s.mass[i] * s.vel[3 * i + d] * a[3 * i + d];
          esc += fabs(s.mass[i] * s.vel[3 * i + d] * a[3 * i + d]);
        }
        e += s.mass[i] * du[i];
        esc += fabs(s.mass[i] * du[i]);
      }
      const double em = sqrt(mom[0] * mom[0] + mom[1] * mom[1]) / msc, ee = fabs(e) / esc;
      CHECK(em < 1e-12 && ee < 1e-12, "%s gradh %d, granite/iron: |sum m a| %.1e, energy %.1e",
            disph_scheme_name(schemes[si]), gradh, em, ee);
      printf("granite/iron %-9s gradh %d: |sum m a| / scale %.1e, |dE/dt| / scale %.1e\n",
             disph_scheme_name(schemes[si]), gradh, em, ee);
      free(a), free(du);
      disph_ctx_free(c);
      free_set(&s);
    }
}

/* ---- 5. errors and floors -------------------------------------------------- */
static void test_errors(void) {
  pset s;
  make_set(&s, 2, 16, 2680.0, 2680.0, 1e5, 1e5, 0.0);
  double gr[10];
  disph_tillotson_params(DISPH_TILLOTSON_GRANITE, gr, NULL);
  /* DISPH is the ideal-gas formulation */
  disph_ctx *c = make_ctx(2, DISPH_SCHEME_DISPH, 1, 1.0);
  disph_set_particles(c, s.n, s.pos, s.vel, s.mass, s.u, s.h);
  disph_set_field_i32(c, DISPH_FIELD_MATERIAL, s.n, s.mat);
  CHECK(disph_compute_density(c) == DISPH_ERR_STATE &&
            strstr(disph_ctx_last_error(c), "not defined"),
        "undefined material: %s", disph_ctx_last_error(c));
  disph_ctx_set_material(c, 1, DISPH_EOS_TILLOTSON, gr, 10);
  disph_ctx_set_material(c, 2, DISPH_EOS_TILLOTSON, gr, 10);
  CHECK(disph_compute_density(c) == DISPH_ERR_UNSUPPORTED &&
            strstr(disph_ctx_last_error(c), "disph_eos"),
        "disph with tillotson: %s", disph_ctx_last_error(c));
  /* DISPH_EOS with tiny u, the lattice expanded to 0.8 rho0: tension everywhere. */
  for (size_t i = 0; i < s.n; i++) s.mass[i] *= 0.8;
  disph_ctx_free(c);
  c = make_ctx(2, DISPH_SCHEME_DISPH_EOS, 1, 1.0);
  disph_set_particles(c, s.n, s.pos, s.vel, s.mass, s.u, s.h);
  disph_set_field_i32(c, DISPH_FIELD_MATERIAL, s.n, s.mat);
  disph_ctx_set_material(c, 1, DISPH_EOS_TILLOTSON, gr, 10);
  disph_ctx_set_material(c, 2, DISPH_EOS_TILLOTSON, gr, 10);
  disph_ctx_set_param(c, DISPH_PARAM_P_FLOOR, -1e300);
  int rc = disph_compute_density(c);
  CHECK(rc == DISPH_ERR_NONPHYSICAL && strstr(disph_ctx_last_error(c), "particle") &&
            strstr(disph_ctx_last_error(c), "P_REF"),
        "tension without floor: rc %d %s", rc, disph_ctx_last_error(c));
  disph_ctx_set_param(c, DISPH_PARAM_P_FLOOR, 1e5);
  rc = disph_compute_density(c);
  double nf = 0;
  disph_get_stat(c, DISPH_STAT_P_FLOORED, &nf);
  double *P = get(c, DISPH_FIELD_P, s.n), *rho = get(c, DISPH_FIELD_RHO, s.n);
  double *Pe = malloc(s.n * sizeof(double)), *ce = malloc(s.n * sizeof(double));
  disph_eos_eval(c, 1, s.n, rho, s.u, Pe, ce, NULL, NULL);
  size_t below = 0, right = 0;
  for (size_t i = 0; i < s.n; i++) {
    below += Pe[i] < 1e5;
    right += Pe[i] < 1e5 ? P[i] == 1e5 : P[i] == Pe[i];
  }
  CHECK(rc == DISPH_OK && nf == (double)below && below > s.n / 2 && right == s.n,
        "floor: rc %d (%s), %g counted, %zu below the floor, %zu of %zu right", rc,
        disph_ctx_last_error(c), nf, below, right, s.n);
  free(P), free(rho), free(Pe), free(ce);
  /* with P_REF = A the tension is carried */
  disph_ctx_set_param(c, DISPH_PARAM_P_FLOOR, -1e300);
  disph_ctx_set_param(c, DISPH_PARAM_P_REF, 1.8e10);
  rc = disph_compute_density(c) || disph_compute_forces(c);
  disph_get_stat(c, DISPH_STAT_P_FLOORED, &nf);
  CHECK(rc == DISPH_OK && nf == 0, "P_REF carries tension: rc %d (%s), floored %g", rc,
        disph_ctx_last_error(c), nf);
  const int32_t badm[1] = {DISPH_MAX_MATERIALS};
  disph_ctx *one = make_ctx(2, DISPH_SCHEME_SSPH, 1, 1.0);
  disph_set_particles(one, 1, s.pos, s.vel, s.mass, s.u, s.h);
  CHECK(disph_set_field_i32(one, DISPH_FIELD_MATERIAL, 1, badm) == DISPH_ERR_INVALID_ARG,
        "material id out of range: %s", disph_ctx_last_error(one));
  disph_ctx_free(one);
  disph_ctx_free(c);
  free_set(&s);
}

/* ---- 6. ghost field lists ------------------------------------------------- */
static void test_ghost_fields(void) {
  for (int sc = 0; sc < disph_scheme_count(); sc++) {
    int f[32];
    const int nd = disph_scheme_ghost_fields(sc, 0, f, 32);
    int has_pos = 0, has_z = 0;
    for (int i = 0; i < nd; i++) has_pos |= f[i] == DISPH_FIELD_POS, has_z |= f[i] == DISPH_FIELD_Z;
    const int weighted = (disph_scheme_flags(sc) & DISPH_SCHEME_FLAG_EVOLVED_WEIGHT) != 0;
    CHECK(nd >= 5 && has_pos && has_z == weighted, "%s density ghost fields: %d, z %d",
          disph_scheme_name(sc), nd, has_z);
    const int nf = disph_scheme_ghost_fields(sc, 1, NULL, 0);
    CHECK(nf >= 5, "%s force ghost fields: %d", disph_scheme_name(sc), nf);
  }
  CHECK(disph_scheme_ghost_fields(99, 0, NULL, 0) == -1 &&
            disph_scheme_ghost_fields(0, 2, NULL, 0) == -1,
        "unknown scheme or pass");
}

int main(void) {
  test_ghost_fields();
  test_values();
  test_ideal_equals_disph();
  test_callback();
  test_conservation();
  test_errors();
  return TEST_SUMMARY("test_eos");
}
