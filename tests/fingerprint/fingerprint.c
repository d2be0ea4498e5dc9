/* fingerprint.c -- the bitwise safety net for refactors.
 *
 * Runs a fixed set of small configurations (every formulation, grad-h on and
 * off, both h weights, every kernel, the viscosity switches, individual time
 * steps with and without the limiter, active subsets, equations of state and
 * materials, walls and an external field, a checkpoint restart) and hashes,
 * after each, every field disph_get_field / disph_get_field_i32 can read, every
 * statistic but the wall clock, the time steps taken and every return code.
 * Each configuration runs at every SIMD level this CPU and build offer and on
 * 1 and 2 threads; all of those must give the same hash (the library's
 * promise), and the hash must equal the one in the baseline file.
 *
 *   fingerprint                 print "name hash" lines
 *   fingerprint --check FILE    compare with FILE; exit 1 on any difference
 *   fingerprint --write FILE    write FILE (only when results change on purpose:
 *                               say why in the commit)
 *
 * The hashes depend on nothing but the library's arithmetic (FNV-1a over the
 * bytes of the doubles), so the baseline holds on any x86-64 or other IEEE
 * machine whose libm gives the same sqrt/exp/log/pow bits.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "disph.h"
#include "core/disph_internal.h"

typedef struct hasher {
  uint64_t h;
} hasher;

/* --verbose: the first call of each configuration that does not return OK */
static int verbose = 0;
static char first_error[512];

static void hash_bytes(hasher *s, const void *p, size_t n) {
  const unsigned char *b = p;
  for (size_t i = 0; i < n; i++) {
    s->h ^= b[i];
    s->h *= 1099511628211ULL;
  }
}
static void hash_int(hasher *s, long long v) { hash_bytes(s, &v, sizeof v); }

/* ---- configurations ------------------------------------------------------ */
enum { EOS_IDEAL_ONLY, EOS_STIFFENED, EOS_MIXED, EOS_TILLOTSON, EOS_CALLBACK };
enum { ACT_NONE, ACT_HALF };

typedef struct config {
  char name[96];
  int dim, scheme, gradh, hweight, kernel;
  int balsara, avswitch, timesteps, limiter;
  int eos, active, walls, extacc, periodic, restart;
  double zeta;
  int steps;
} config;

#define MAXCFG 512
static config cfgs[MAXCFG];
static int ncfg = 0;

static const char *KERNEL[] = {"cubic", "wc2", "wc4", "wc6"};

static config *add(int dim, int scheme, int gradh, int hweight, int kernel) {
  if (ncfg == MAXCFG) {
    fprintf(stderr, "fingerprint: more than MAXCFG = %d configurations\n", MAXCFG);
    exit(2);
  }
  config *c = &cfgs[ncfg++];
  memset(c, 0, sizeof *c);
  c->dim = dim, c->scheme = scheme, c->gradh = gradh, c->hweight = hweight, c->kernel = kernel;
  c->periodic = 1, c->steps = 3, c->zeta = 0.1;
  return c;
}

static void name_config(config *c) {
  snprintf(c->name, sizeof c->name, "d%d_%s_gh%d_hw%d_%s_b%d_sw%d_ts%d%s_eos%d_act%d_w%d_g%d_p%d_r%d_z%g",
           c->dim, disph_scheme_name(c->scheme), c->gradh, c->hweight, KERNEL[c->kernel], c->balsara,
           c->avswitch, c->timesteps, c->limiter ? "l" : "", c->eos, c->active, c->walls,
           c->extacc, c->periodic, c->restart, c->zeta);
}

/* every formulation the library has (disph_scheme_count), each by its
 * name; what it takes from its flags (disph_scheme_flags) */
static void build_configs(void) {
  const int NS = disph_scheme_count();
  /* every formulation x grad-h x h weight x dimension */
  for (int d = 1; d <= 3; d++)
    for (int s = 0; s < NS; s++)
      for (int g = 0; g < 2; g++)
        for (int w = 0; w < 2; w++) add(d, s, g, w, DISPH_KERNEL_CUBIC);
  /* the Wendland kernels */
  for (int d = 2; d <= 3; d++)
    for (int s = 0; s < NS; s++)
      for (int k = 1; k < 4; k++) add(d, s, 1, 1, k);
  /* Balsara, Morris, Cullen (and Cullen with Balsara) */
  for (int d = 1; d <= 3; d++)
    for (int s = 0; s < NS; s++) {
      if (d > 1) add(d, s, 1, 1, 0)->balsara = 1;
      add(d, s, 1, 1, 0)->avswitch = DISPH_AV_SWITCH_MORRIS;
      add(d, s, 1, 1, 0)->avswitch = DISPH_AV_SWITCH_CULLEN;
      if (d > 1) {
        config *c = add(d, s, 0, 0, 1);
        c->avswitch = DISPH_AV_SWITCH_CULLEN, c->balsara = 1;
      }
    }
  /* individual time steps, with and without the limiter, with a switch */
  for (int d = 1; d <= 3; d++)
    for (int s = 0; s < NS; s++) {
      config *c = add(d, s, 1, 1, 0);
      c->timesteps = 1, c->limiter = 1, c->steps = 2;
      c = add(d, s, 1, 1, 0);
      c->timesteps = 1, c->limiter = 0, c->steps = 2;
      c = add(d, s, 0, 1, 1);
      c->timesteps = 1, c->limiter = 1, c->avswitch = DISPH_AV_SWITCH_CULLEN, c->steps = 2;
    }
  /* active subsets (explicit passes) */
  for (int d = 2; d <= 3; d++)
    for (int s = 0; s < NS; s++)
      for (int g = 0; g < 2; g++) add(d, s, g, 1, 0)->active = ACT_HALF;
  /* equations of state and materials (DISPH takes only the ideal gas) */
  for (int d = 2; d <= 3; d++)
    for (int s = 0; s < NS; s++) {
      if (disph_scheme_flags(s) & DISPH_SCHEME_FLAG_IDEAL_GAS_ONLY) continue;
      add(d, s, 1, 1, 0)->eos = EOS_STIFFENED;
      add(d, s, 1, 1, 0)->eos = EOS_MIXED;
      add(d, s, 0, 1, 0)->eos = EOS_CALLBACK;
      config *c = add(d, s, 1, 1, 0);
      c->eos = EOS_TILLOTSON, c->periodic = 0;
    }
  /* GDISPH (a formulation that reads DISPH_PARAM_ZETA) at other zeta */
  for (int d = 2; d <= 3; d++)
    for (int s = 0; s < NS; s++) {
      if (!(disph_scheme_flags(s) & DISPH_SCHEME_FLAG_USES_ZETA)) continue;
      add(d, s, 1, 1, 0)->zeta = 0.5;
      add(d, s, 1, 1, 0)->zeta = 1.0;
    }
  /* walls, an external field, open boundaries */
  for (int d = 2; d <= 3; d++)
    for (int s = 0; s < NS; s++) {
      config *c = add(d, s, 1, 1, 0);
      c->walls = 1, c->extacc = 1, c->periodic = 0;
      c = add(d, s, 1, 1, 0);
      c->walls = 1, c->extacc = 1, c->timesteps = 1, c->limiter = 1, c->steps = 2;
    }
  /* a checkpoint restart in the middle of the run */
  for (int s = 0; s < NS; s++) {
    add(3, s, 1, 1, 0)->restart = 1;
    config *c = add(2, s, 1, 1, 0);
    c->restart = 1, c->timesteps = 1, c->limiter = 1, c->avswitch = DISPH_AV_SWITCH_CULLEN;
  }
  for (int i = 0; i < ncfg; i++) name_config(&cfgs[i]);
}

/* ---- the scene ----------------------------------------------------------- */
typedef struct scene {
  size_t n;
  double *pos, *vel, *m, *u, *h;
  int32_t *flags, *mat;
  double L; /* box side */
} scene;

static uint64_t rng_state;
static double rnd(void) { /* splitmix64 -> [0, 1) */
  uint64_t z = (rng_state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

static int make_scene(const config *c, scene *sc) {
  const int side = c->dim == 1 ? 64 : c->dim == 2 ? 16 : 8;
  size_t n = 1;
  for (int d = 0; d < c->dim; d++) n *= (size_t)side;
  sc->n = n;
  sc->pos = calloc(3 * n, sizeof(double)), sc->vel = calloc(3 * n, sizeof(double));
  sc->m = calloc(n, sizeof(double)), sc->u = calloc(n, sizeof(double));
  sc->h = calloc(n, sizeof(double));
  sc->flags = calloc(n, sizeof(int32_t)), sc->mat = calloc(n, sizeof(int32_t));
  if (!sc->pos || !sc->vel || !sc->m || !sc->u || !sc->h || !sc->flags || !sc->mat) return 1;
  const int tillotson = c->eos == EOS_TILLOTSON;
  sc->L = tillotson ? 1e5 : 1.0;
  const double dx = sc->L / side, rho0 = tillotson ? 2700.0 : 1.0;
  const double umul = tillotson ? 1e6 : 1.0, vmul = tillotson ? 1e3 : 1.0;
  rng_state = 12345u + (uint64_t)c->dim;
  for (size_t i = 0; i < n; i++) {
    size_t k = i;
    double x[3] = {0, 0, 0};
    for (int d = 0; d < c->dim; d++) {
      const size_t a = k % (size_t)side;
      k /= (size_t)side;
      x[d] = (a + 0.5 + 0.2 * (rnd() - 0.5)) * dx;
    }
    for (int d = 0; d < 3; d++) sc->pos[3 * i + d] = x[d];
    const double xs = x[0] / sc->L, ys = x[1] / sc->L;
    sc->vel[3 * i] = vmul * (0.3 * sin(6.283185307179586 * ys) - 0.2 * (xs - 0.5));
    if (c->dim > 1) sc->vel[3 * i + 1] = vmul * (0.1 * cos(6.283185307179586 * xs));
    if (c->dim > 2) sc->vel[3 * i + 2] = vmul * 0.05 * (rnd() - 0.5);
    /* a contact: u jumps by 2.5 across x = L/2, a hot spot near a corner */
    double u = xs < 0.5 ? 1.0 : 2.5;
    if (xs < 0.2 && ys < 0.2) u *= 3.0;
    sc->u[i] = umul * u;
    double vol = 1;
    for (int d = 0; d < c->dim; d++) vol *= dx;
    sc->m[i] = rho0 * vol * (xs < 0.5 ? 1.0 : 0.4);
    sc->h[i] = 1.2 * dx;
    sc->flags[i] = c->walls && xs < 0.1 ? DISPH_FLAG_FIXED : 0;
    sc->mat[i] = c->eos == EOS_MIXED && ys > 0.5 ? 1 : 0;
  }
  return 0;
}

static void free_scene(scene *sc) {
  free(sc->pos), free(sc->vel), free(sc->m), free(sc->u), free(sc->h);
  free(sc->flags), free(sc->mat);
}

static int eos_cb(void *user, size_t n, const double *rho, const double *u, double *P,
                  double *cs, double *dP_drho, double *dP_du) {
  const double g = *(const double *)user;
  for (size_t i = 0; i < n; i++) {
    P[i] = (g - 1) * rho[i] * u[i];
    cs[i] = sqrt(g * (g - 1) * u[i]);
    if (dP_drho) dP_drho[i] = (g - 1) * u[i];
    if (dP_du) dP_du[i] = (g - 1) * rho[i];
  }
  return 0;
}
static double cb_gamma = 1.4;

static int setup(disph_ctx *ctx, const config *c, const scene *sc, hasher *hs) {
  int rc = 0;
#define P(id, v) hash_int(hs, rc = disph_ctx_set_param(ctx, id, v))
  P(DISPH_PARAM_DIM, c->dim);
  P(DISPH_PARAM_SCHEME, c->scheme);
  P(DISPH_PARAM_GRADH, c->gradh);
  P(DISPH_PARAM_H_WEIGHT, c->hweight);
  P(DISPH_PARAM_KERNEL, c->kernel);
  P(DISPH_PARAM_AV_BALSARA, c->balsara);
  P(DISPH_PARAM_AV_SWITCH, c->avswitch);
  P(DISPH_PARAM_TIMESTEPS, c->timesteps);
  P(DISPH_PARAM_TIMESTEP_LIMITER, c->limiter);
  if (disph_scheme_flags(c->scheme) & DISPH_SCHEME_FLAG_USES_ZETA) P(DISPH_PARAM_ZETA, c->zeta);
  P(DISPH_PARAM_GAMMA, 1.4);
  for (int d = 0; d < 3; d++) {
    P(DISPH_PARAM_BOX_MAX_X + d, sc->L);
    P(DISPH_PARAM_PERIODIC_X + d, c->periodic && d < c->dim);
  }
  if (c->extacc) P(DISPH_PARAM_EXT_ACC_Y, -0.5);
  /* the wide Wendland kernels' default neighbour numbers exceed this small box */
  if (c->dim == 3 && c->kernel >= DISPH_KERNEL_WENDLAND_C4) P(DISPH_PARAM_NGB, 80);
  /* pressures that may fall to or below zero: a positive floor */
  if (c->eos == EOS_STIFFENED || c->eos == EOS_MIXED) P(DISPH_PARAM_P_FLOOR, 0.01);
  if (c->eos == EOS_TILLOTSON) P(DISPH_PARAM_P_FLOOR, 1e5);
#undef P
  if (c->eos == EOS_STIFFENED || c->eos == EOS_MIXED) {
    const double st[2] = {2.0, 0.3};
    hash_int(hs, disph_ctx_set_material(ctx, c->eos == EOS_MIXED ? 1 : 0, DISPH_EOS_STIFFENED,
                                        st, 2));
  }
  if (c->eos == EOS_TILLOTSON) {
    double tp[DISPH_EOS_MAX_PARAMS];
    hash_int(hs, disph_tillotson_params(DISPH_TILLOTSON_GRANITE, tp, NULL));
    hash_int(hs, disph_ctx_set_material(ctx, 0, DISPH_EOS_TILLOTSON, tp,
                                        disph_eos_nparams(DISPH_EOS_TILLOTSON)));
  }
  if (c->eos == EOS_CALLBACK) hash_int(hs, disph_ctx_set_material_callback(ctx, 0, eos_cb, &cb_gamma));
  hash_int(hs, rc = disph_set_particles(ctx, sc->n, sc->pos, sc->vel, sc->m, sc->u, sc->h));
  if (rc) return rc;
  if (c->walls) hash_int(hs, disph_set_field_i32(ctx, DISPH_FIELD_FLAGS, sc->n, sc->flags));
  if (c->eos == EOS_MIXED) hash_int(hs, disph_set_field_i32(ctx, DISPH_FIELD_MATERIAL, sc->n, sc->mat));
  return 0;
}

#define NFIELDS_MAX 64
static void hash_state(disph_ctx *ctx, size_t n, hasher *hs, double *buf, int32_t *ibuf) {
  for (int f = 0; f < NFIELDS_MAX; f++) {
    const int nc = disph_field_components(f);
    if (nc <= 0) continue;
    memset(buf, 0, 3 * n * sizeof *buf);
    int rc = disph_get_field(ctx, f, n, buf);
    hash_int(hs, f), hash_int(hs, rc);
    if (rc == DISPH_OK) hash_bytes(hs, buf, (size_t)nc * n * sizeof *buf);
    memset(ibuf, 0, n * sizeof *ibuf);
    rc = disph_get_field_i32(ctx, f, n, ibuf);
    hash_int(hs, rc);
    if (rc == DISPH_OK) hash_bytes(hs, ibuf, n * sizeof *ibuf);
  }
  for (int s = 0; s < 64; s++) {
    if (s == DISPH_STAT_LIB_SECONDS) continue;
    double v = 0;
    const int rc = disph_get_stat(ctx, s, &v);
    hash_int(hs, rc);
    if (rc == DISPH_OK) hash_bytes(hs, &v, sizeof v);
  }
}

static uint64_t run_config(const config *c, int threads) {
  hasher hs = {1469598103934665603ULL};
  scene sc;
  memset(&sc, 0, sizeof sc);
  if (make_scene(c, &sc)) {
    free_scene(&sc);
    return 0;
  }
  const size_t n = sc.n;
  double *buf = malloc(3 * n * sizeof *buf);
  int32_t *ibuf = malloc(n * sizeof *ibuf);
  disph_ctx *ctx = disph_ctx_create();
  if (!buf || !ibuf || !ctx) goto done;
  hash_int(&hs, disph_ctx_set_param(ctx, DISPH_PARAM_NUM_THREADS, threads));
  if (setup(ctx, c, &sc, &hs)) goto done;
  if (c->active == ACT_HALF) {
    /* the explicit passes: all, then every other particle as the active set
     * after a change of u for them (their density and forces recomputed) */
    hash_int(&hs, disph_compute_density(ctx));
    hash_int(&hs, disph_compute_forces(ctx));
    hash_state(ctx, n, &hs, buf, ibuf);
    size_t *idx = malloc(n * sizeof *idx), na = 0;
    if (!idx) goto done;
    for (size_t i = 0; i < n; i += 2) idx[na++] = i;
    hash_int(&hs, disph_set_active(ctx, na, idx));
    for (size_t i = 0; i < n; i++) buf[i] = sc.u[i] * (1.0 + 0.1 * (double)(i % 3));
    hash_int(&hs, disph_set_field(ctx, DISPH_FIELD_U, n, buf));
    hash_int(&hs, disph_compute_density(ctx));
    hash_int(&hs, disph_compute_forces(ctx));
    hash_state(ctx, n, &hs, buf, ibuf);
    free(idx);
    goto done;
  }
  const double dt_max = c->eos == EOS_TILLOTSON ? 10.0 : 0.05;
  for (int s = 0; s < c->steps; s++) {
    double dt = 0;
    const int rc = disph_step(ctx, dt_max, &dt);
    hash_int(&hs, rc);
    if (rc && !first_error[0])
      snprintf(first_error, sizeof first_error, "step %d: %s", s, disph_ctx_last_error(ctx));
    hash_bytes(&hs, &dt, sizeof dt);
    if (c->restart && s == 0) {
      /* save, load into a fresh context, continue there */
      const size_t size = disph_checkpoint_size(ctx);
      void *cp = malloc(size ? size : 1);
      disph_ctx *b = disph_ctx_create();
      if (!cp || !b) {
        free(cp), disph_ctx_free(b);
        goto done;
      }
      hash_int(&hs, disph_checkpoint_save(ctx, cp, size));
      hash_int(&hs, disph_ctx_set_param(b, DISPH_PARAM_NUM_THREADS, threads));
      hash_int(&hs, disph_checkpoint_load(b, cp, size));
      free(cp);
      disph_ctx_free(ctx);
      ctx = b;
    }
  }
  hash_state(ctx, n, &hs, buf, ibuf);
done:
  disph_ctx_free(ctx);
  free(buf), free(ibuf);
  free_scene(&sc);
  return hs.h;
}

int main(int argc, char **argv) {
  const char *check = NULL, *write = NULL;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--check") && i + 1 < argc) check = argv[++i];
    else if (!strcmp(argv[i], "--write") && i + 1 < argc) write = argv[++i];
    else if (!strcmp(argv[i], "--verbose")) verbose = 1;
    else {
      fprintf(stderr, "usage: %s [--verbose] [--check FILE | --write FILE]\n", argv[0]);
      return 2;
    }
  }
  build_configs();
  const int def = disph_scan_get_level();
  int levels[3], nlev = 0;
  for (int l = 0; l <= 2; l++)
    if (disph_scan_set_level(l) == l) levels[nlev++] = l;
  disph_scan_set_level(def);
  uint64_t *got = calloc((size_t)ncfg, sizeof *got);
  if (!got) return 2;
  int bad = 0;
  for (int i = 0; i < ncfg; i++) {
    int first = 1;
    for (int li = 0; li < nlev; li++) {
      disph_scan_set_level(levels[li]);
      for (int t = 1; t <= 2; t++) {
        first_error[0] = 0;
        const uint64_t h = run_config(&cfgs[i], t);
        if (verbose && first && li == 0 && t == 1)
          printf("%s: %s\n", cfgs[i].name, first_error[0] ? first_error : "ok");
        if (first) got[i] = h, first = 0;
        else if (h != got[i]) {
          printf("DIFFERS %s: level %d, %d threads %016llx, first %016llx\n", cfgs[i].name,
                 levels[li], t, (unsigned long long)h, (unsigned long long)got[i]);
          bad = 1;
        }
      }
    }
  }
  disph_scan_set_level(def);
  printf("fingerprint: %d configurations, SIMD levels", ncfg);
  for (int li = 0; li < nlev; li++) printf(" %d", levels[li]);
  printf(", 1 and 2 threads: %s\n", bad ? "the runs differ" : "all runs agree");
  if (write) {
    FILE *f = fopen(write, "w");
    if (!f) return 2;
    fprintf(f, "# tests/fingerprint/fingerprint --write: configuration hash\n");
    for (int i = 0; i < ncfg; i++)
      fprintf(f, "%s %016llx\n", cfgs[i].name, (unsigned long long)got[i]);
    fclose(f);
  } else if (check) {
    FILE *f = fopen(check, "r");
    if (!f) {
      printf("fingerprint: cannot open %s\n", check);
      return 2;
    }
    char line[256], name[128];
    unsigned long long h;
    int seen = 0, diff = 0;
    while (fgets(line, sizeof line, f)) {
      if (line[0] == '#') continue;
      if (sscanf(line, "%127s %llx", name, &h) != 2) continue;
      int found = 0;
      for (int i = 0; i < ncfg; i++)
        if (!strcmp(cfgs[i].name, name)) {
          found = 1, seen++;
          if (got[i] != h) {
            printf("CHANGED %s: %016llx, baseline %016llx\n", name,
                   (unsigned long long)got[i], h);
            diff++;
          }
        }
      if (!found) printf("MISSING %s (in the baseline, not run)\n", name), diff++;
    }
    fclose(f);
    if (seen != ncfg) printf("fingerprint: %d configurations not in the baseline\n", ncfg - seen), diff++;
    printf("fingerprint: %d of %d configurations as in %s\n", seen - (diff > 0 ? diff : 0), ncfg,
           check);
    if (diff) bad = 1;
  } else {
    for (int i = 0; i < ncfg; i++) printf("%s %016llx\n", cfgs[i].name, (unsigned long long)got[i]);
  }
  free(got);
  return bad;
}
