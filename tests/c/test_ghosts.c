/* test_ghosts.c -- read-only ghosts (disph_ctx_set_nghost), the ghost
 * records (disph_ghost_pack / unpack) and the exchange points of disph_step.
 *
 * A periodic 2D problem (perturbed lattice, shear flow, u varying along x)
 * is split by hand into two halves x < 1/2 and x >= 1/2, each a context
 * whose ghosts are the other half's particles within 0.3 of its slab.  For
 * SSPH, DISPH and GDISPH, each with and without grad-h:
 *   (1) the halves' density and force passes (ghost density outputs taken
 *       from the whole problem's records) give the whole problem's
 *       accelerations and du/dt;
 *   (2) three disph_step calls on both halves, run in two threads that
 *       exchange their ghosts through the exchange function (a barrier
 *       stands in for MPI), follow the one-context run: positions,
 *       velocities and u, and the conserved sums (halves added);
 * both to 1e-13 of the field's largest magnitude.  They are not bitwise:
 * each half builds its own cells, so the neighbour sums run in another
 * order.  Then the refusals: records into local particles, a ghost in the
 * active list, no local particle, individual time steps, a NaN record, a
 * STATE unpack of a subset, and a failure on one side stopping both. */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "disph.h"
#include "testlib.h"
#include "testutil.h"

static const double PI = 3.14159265358979323846;
enum { SIDE = 24, N = SIDE * SIDE, NSTEP = 3 };

static double g_pos[3 * N], g_vel[3 * N], g_mass[N], g_u[N], g_h[N];

static void make_particles(void) {
  tu_rng r;
  tu_rng_seed(&r, 14);
  const double dx = 1.0 / SIDE;
  for (int i = 0; i < SIDE; i++)
    for (int j = 0; j < SIDE; j++) {
      const int k = i * SIDE + j;
      double x = (i + 0.5) * dx + 0.2 * dx * (tu_uniform(&r) - 0.5);
      double y = (j + 0.5) * dx + 0.2 * dx * (tu_uniform(&r) - 0.5);
      g_pos[3 * k] = x, g_pos[3 * k + 1] = y, g_pos[3 * k + 2] = 0;
      g_vel[3 * k] = 0.3 * sin(2 * PI * y) + 0.05 * (tu_uniform(&r) - 0.5);
      g_vel[3 * k + 1] = 0.1 * cos(2 * PI * x);
      g_vel[3 * k + 2] = 0;
      g_mass[k] = dx * dx;
      g_u[k] = 1.0 + 0.5 * sin(2 * PI * x);
      g_h[k] = 1.2 * dx;
    }
}

static disph_ctx *make_ctx(int scheme, int gradh) {
  disph_ctx *c = disph_ctx_create();
  disph_ctx_set_param(c, DISPH_PARAM_DIM, 2);
  disph_ctx_set_param(c, DISPH_PARAM_SCHEME, scheme);
  disph_ctx_set_param(c, DISPH_PARAM_GRADH, gradh);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_X, 1);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_Y, 1);
  disph_ctx_set_param(c, DISPH_PARAM_AV_BALSARA, 1);
  disph_ctx_set_param(c, DISPH_PARAM_NUM_THREADS, 1);
  return c;
}

/* One half: its local particles (whole-problem indices) and its ghosts. */
typedef struct half {
  size_t nloc, ng;
  size_t *glob;   /* glob[i]: whole-problem index of caller particle i (locals, then ghosts) */
  size_t *send;   /* caller indices (local) of this half's particles the other half holds
                     as ghosts, in the other half's ghost order */
  disph_ctx *ctx;
} half;

static double slab_dist(double x, double lo, double hi) { /* periodic [0,1) */
  if (x >= lo && x < hi) return 0;
  double a = fabs(x - lo), b = fabs(x - hi);
  a = fmin(a, 1 - a), b = fmin(b, 1 - b);
  return fmin(a, b);
}

static void split(half hv[2], const double *pos, double R) {
  int side[N];
  for (int k = 0; k < N; k++) side[k] = pos[3 * k] >= 0.5;
  for (int s = 0; s < 2; s++) {
    half *h = &hv[s];
    h->glob = malloc(N * sizeof *h->glob);
    h->nloc = h->ng = 0;
    for (int k = 0; k < N; k++)
      if (side[k] == s) h->glob[h->nloc++] = (size_t)k;
    const double lo = 0.5 * s, hi = lo + 0.5;
    for (int k = 0; k < N; k++)
      if (side[k] != s && slab_dist(pos[3 * k], lo, hi) < R) h->glob[h->nloc + h->ng++] = (size_t)k;
  }
  for (int s = 0; s < 2; s++) { /* what s sends: the other's ghosts, as s's caller indices */
    half *h = &hv[s], *o = &hv[1 - s];
    size_t *loc = malloc(N * sizeof *loc);
    for (size_t i = 0; i < h->nloc; i++) loc[h->glob[i]] = i;
    h->send = malloc((o->ng + 1) * sizeof *h->send);
    for (size_t g = 0; g < o->ng; g++) h->send[g] = loc[o->glob[o->nloc + g]];
    free(loc);
  }
}

/* A half's context from the whole problem's STATE records. */
static int build_half(half *h, disph_ctx *full, int scheme, int gradh) {
  const size_t n = h->nloc + h->ng;
  const int rs = disph_ghost_record_size(full, DISPH_GHOST_STATE);
  double *rec = malloc(n * (size_t)rs * sizeof *rec), *p = malloc(3 * n * sizeof *p);
  double *m = malloc(n * sizeof *m);
  size_t *all = malloc(n * sizeof *all);
  for (size_t i = 0; i < n; i++) {
    all[i] = i;
    for (int d = 0; d < 3; d++) p[3 * i + d] = g_pos[3 * h->glob[i] + d];
    m[i] = g_mass[h->glob[i]];
  }
  int rc = disph_ghost_pack(full, DISPH_GHOST_STATE, n, h->glob, rec);
  h->ctx = make_ctx(scheme, gradh);
  if (!rc) rc = disph_set_particles(h->ctx, n, p, NULL, m, m, m); /* replaced by the records */
  if (!rc) rc = disph_ctx_set_nghost(h->ctx, h->ng);
  if (!rc) rc = disph_ghost_unpack(h->ctx, DISPH_GHOST_STATE, n, all, rec);
  if (rc) fprintf(stderr, "build_half: %s / %s\n", disph_ctx_last_error(full), disph_ctx_last_error(h->ctx));
  free(rec), free(p), free(m), free(all);
  return rc;
}

static void free_half(half *h) {
  disph_ctx_free(h->ctx);
  free(h->glob), free(h->send);
}

/* largest |a_half - a_full| over the locals of both halves, over max |a_full| */
static double compare(half hv[2], disph_ctx *full, int field) {
  const int nc = disph_field_components(field);
  double *af = malloc((size_t)nc * N * sizeof *af);
  int rc = disph_get_field(full, field, N, af);
  CHECK(rc == DISPH_OK, "full %s: %s", disph_field_name(field), disph_ctx_last_error(full));
  double scale = 0, err = 0;
  for (int i = 0; i < nc * N; i++) scale = fmax(scale, fabs(af[i]));
  for (int s = 0; s < 2; s++) {
    const size_t n = hv[s].nloc + hv[s].ng;
    double *a = malloc((size_t)nc * n * sizeof *a);
    rc = disph_get_field(hv[s].ctx, field, n, a);
    CHECK(rc == DISPH_OK, "half %s: %s", disph_field_name(field), disph_ctx_last_error(hv[s].ctx));
    for (size_t i = 0; i < hv[s].nloc; i++)
      for (int c = 0; c < nc; c++)
        err = fmax(err, fabs(a[nc * i + c] - af[(size_t)nc * hv[s].glob[i] + c]));
    free(a);
  }
  free(af);
  return scale > 0 ? err / scale : err;
}

/* ---- the two-thread exchange ------------------------------------------- */
typedef struct shared {
  pthread_barrier_t bar;
  half *hv;
  double dt[2];
  int status[2];
  double *buf[2]; /* buf[s]: records for s's ghosts */
  int fail_side, fail_stage; /* inject a failure (-1: none) */
} shared;

typedef struct side_arg {
  shared *sh;
  int s;
  double dt_max;
  int rc[NSTEP];
  char msg[700]; /* the last error message after the steps */
} side_arg;

static int exchange(void *user, disph_ctx *ctx, int stage, int status, double *value) {
  side_arg *a = user;
  shared *sh = a->sh;
  const int s = a->s, o = 1 - s;
  if (sh->fail_side == s && sh->fail_stage == stage) status = DISPH_ERR_NONPHYSICAL;
  sh->status[s] = status;
  if (stage == DISPH_EXCHANGE_DT) sh->dt[s] = *value;
  pthread_barrier_wait(&sh->bar);
  const int st = sh->status[0] ? sh->status[0] : sh->status[1];
  const double dt = fmin(sh->dt[0], sh->dt[1]);
  pthread_barrier_wait(&sh->bar);
  if (st) return st;
  if (stage == DISPH_EXCHANGE_DT) *value = dt;
  if (stage == DISPH_EXCHANGE_DENSITY || stage == DISPH_EXCHANGE_FORCE) {
    const int pass = stage == DISPH_EXCHANGE_DENSITY ? DISPH_GHOST_DENSITY : DISPH_GHOST_FORCE;
    half *h = &sh->hv[s], *g = &sh->hv[o];
    int rc = disph_ghost_pack(ctx, pass, g->ng, h->send, sh->buf[o]);
    CHECK(rc == DISPH_OK, "pack: %s", disph_ctx_last_error(ctx));
    pthread_barrier_wait(&sh->bar);
    size_t *idx = malloc((h->ng + 1) * sizeof *idx);
    for (size_t i = 0; i < h->ng; i++) idx[i] = h->nloc + i;
    rc = disph_ghost_unpack(ctx, pass, h->ng, idx, sh->buf[s]);
    CHECK(rc == DISPH_OK, "unpack: %s", disph_ctx_last_error(ctx));
    free(idx);
  }
  return DISPH_OK;
}

static void *run_side(void *p) {
  side_arg *a = p;
  disph_ctx *ctx = a->sh->hv[a->s].ctx;
  disph_ctx_set_exchange(ctx, exchange, a);
  for (int k = 0; k < NSTEP; k++) a->rc[k] = disph_step(ctx, a->dt_max, NULL);
  snprintf(a->msg, sizeof a->msg, "%s", disph_ctx_last_error(ctx));
  return NULL;
}

static void run_pair(half hv[2], double dt_max, int fail_side, int fail_stage, side_arg arg[2]) {
  shared sh;
  memset(&sh, 0, sizeof sh);
  pthread_barrier_init(&sh.bar, NULL, 2);
  sh.hv = hv;
  sh.fail_side = fail_side, sh.fail_stage = fail_stage;
  for (int s = 0; s < 2; s++) {
    const int rs = disph_ghost_record_size(hv[s].ctx, DISPH_GHOST_FORCE) >
                           disph_ghost_record_size(hv[s].ctx, DISPH_GHOST_DENSITY)
                       ? disph_ghost_record_size(hv[s].ctx, DISPH_GHOST_FORCE)
                       : disph_ghost_record_size(hv[s].ctx, DISPH_GHOST_DENSITY);
    sh.buf[s] = malloc((hv[s].ng + 1) * (size_t)rs * sizeof(double));
  }
  pthread_t th[2];
  for (int s = 0; s < 2; s++) {
    arg[s].sh = &sh, arg[s].s = s, arg[s].dt_max = dt_max;
    pthread_create(&th[s], NULL, run_side, &arg[s]);
  }
  for (int s = 0; s < 2; s++) pthread_join(th[s], NULL);
  for (int s = 0; s < 2; s++) disph_ctx_set_exchange(hv[s].ctx, NULL, NULL), free(sh.buf[s]);
  pthread_barrier_destroy(&sh.bar);
}

static const char *SNAME[] = {"ssph", "disph", "gdisph"};

static void test_split(int scheme, int gradh) {
  char lab[64];
  snprintf(lab, sizeof lab, "%s gradh=%d", SNAME[scheme], gradh);
  disph_ctx *full = make_ctx(scheme, gradh);
  int rc = disph_set_particles(full, N, g_pos, g_vel, g_mass, g_u, g_h);
  if (!rc) rc = disph_compute_density(full);
  if (!rc) rc = disph_compute_forces(full);
  CHECK(rc == DISPH_OK, "%s full: %s", lab, disph_ctx_last_error(full));
  half hv[2];
  split(hv, g_pos, 0.3);
  for (int s = 0; s < 2; s++) CHECK(build_half(&hv[s], full, scheme, gradh) == 0, "%s build", lab);
  /* (1) the passes again on each half, ghosts' density outputs from their records */
  for (int s = 0; s < 2; s++) {
    rc = disph_compute_density(hv[s].ctx);
    if (!rc) rc = disph_compute_forces(hv[s].ctx);
    CHECK(rc == DISPH_OK, "%s half %d: %s", lab, s, disph_ctx_last_error(hv[s].ctx));
  }
  const double ea = compare(hv, full, DISPH_FIELD_ACC), eu = compare(hv, full, DISPH_FIELD_DUDT);
  const double er = compare(hv, full, DISPH_FIELD_RHO);
  printf("  %-16s passes: acc %.2e, du/dt %.2e, rho %.2e (of the largest value)\n", lab, ea, eu,
         er);
  CHECK(ea < 1e-13 && eu < 1e-13 && er < 1e-13, "%s passes: acc %g dudt %g rho %g", lab, ea, eu,
        er);
  { /* the ghosts' records matter: the density-pass record with the ghosts'
     * weight doubled (mass for SSPH and DISPH, Z for GDISPH) changes the
     * locals' forces */
    half *h = &hv[0];
    const int rs = disph_ghost_record_size(h->ctx, DISPH_GHOST_DENSITY);
    int f[32];
    disph_ghost_fields(h->ctx, DISPH_GHOST_DENSITY, f, 32);
    const int wf = scheme == DISPH_SCHEME_GDISPH ? DISPH_FIELD_Z : DISPH_FIELD_MASS;
    const int wi = scheme == DISPH_SCHEME_GDISPH ? 9 : 6; /* pos 3, vel 3, mass, u, h, z */
    CHECK(f[scheme == DISPH_SCHEME_GDISPH ? 5 : 2] == wf, "%s: the weight's place in the record", lab);
    double *rec = malloc(h->ng * (size_t)rs * sizeof *rec), *a0 = malloc(3 * N * sizeof *a0);
    size_t *idx = malloc(h->ng * sizeof *idx);
    for (size_t i = 0; i < h->ng; i++) idx[i] = h->nloc + i;
    rc = disph_ghost_pack(h->ctx, DISPH_GHOST_DENSITY, h->ng, idx, rec);
    for (size_t i = 0; i < h->ng; i++) rec[i * rs + wi] *= 2;
    if (!rc) rc = disph_ghost_unpack(h->ctx, DISPH_GHOST_DENSITY, h->ng, idx, rec);
    if (!rc) rc = disph_compute_density(h->ctx);
    if (!rc) rc = disph_compute_forces(h->ctx);
    CHECK(rc == DISPH_OK, "%s: doubled ghost u: %s", lab, disph_ctx_last_error(h->ctx));
    const double ed = compare(hv, full, DISPH_FIELD_ACC);
    CHECK(ed > 1e-3, "%s: the ghosts' weight does not reach the locals' forces (%g)", lab, ed);
    for (size_t i = 0; i < h->ng; i++) rec[i * rs + wi] /= 2;
    rc = disph_ghost_unpack(h->ctx, DISPH_GHOST_DENSITY, h->ng, idx, rec);
    if (!rc) rc = disph_compute_density(h->ctx);
    if (!rc) rc = disph_compute_forces(h->ctx);
    CHECK(rc == DISPH_OK && compare(hv, full, DISPH_FIELD_ACC) < 1e-13, "%s: restored: %s", lab,
          disph_ctx_last_error(h->ctx));
    free(rec), free(a0), free(idx);
  }
  /* the ghosts are left out of the statistics */
  double mf, m0, m1, nn;
  disph_get_stat(full, DISPH_STAT_MASS, &mf);
  disph_get_stat(hv[0].ctx, DISPH_STAT_MASS, &m0);
  disph_get_stat(hv[1].ctx, DISPH_STAT_MASS, &m1);
  disph_get_stat(hv[0].ctx, DISPH_STAT_N, &nn);
  CHECK(fabs(m0 + m1 - mf) < 1e-13 * mf, "%s mass %.17g + %.17g != %.17g", lab, m0, m1, mf);
  CHECK(nn == (double)hv[0].nloc, "%s stat N %g, %zu locals", lab, nn, hv[0].nloc);
  /* (2) three steps in two threads with the ghosts exchanged */
  double dtf;
  disph_get_field(full, DISPH_FIELD_DT, N, g_h); /* scratch */
  dtf = INFINITY;
  for (int k = 0; k < N; k++) dtf = fmin(dtf, g_h[k]);
  for (int k = 0; k < N; k++) g_h[k] = 1.2 / SIDE;
  const double dt_max = 0.8 * dtf;
  side_arg arg[2];
  run_pair(hv, dt_max, -1, -1, arg);
  for (int s = 0; s < 2; s++)
    for (int k = 0; k < NSTEP; k++)
      CHECK(arg[s].rc[k] == DISPH_OK, "%s side %d step %d: %s", lab, s, k,
            disph_ctx_last_error(hv[s].ctx));
  for (int k = 0; k < NSTEP; k++) {
    rc = disph_step(full, dt_max, NULL);
    CHECK(rc == DISPH_OK, "%s full step: %s", lab, disph_ctx_last_error(full));
  }
  double t0, tf;
  disph_get_stat(hv[0].ctx, DISPH_STAT_TIME, &t0);
  disph_get_stat(full, DISPH_STAT_TIME, &tf);
  CHECK(fabs(t0 - tf) <= 1e-15 * tf, "%s time %.17g vs %.17g", lab, t0, tf);
  /* positions: compare displacements (periodic wrap) through POS directly */
  const double ex = compare(hv, full, DISPH_FIELD_POS), ev = compare(hv, full, DISPH_FIELD_VEL);
  const double eU = compare(hv, full, DISPH_FIELD_U), ea2 = compare(hv, full, DISPH_FIELD_ACC);
  printf("  %-16s %d steps: pos %.2e, vel %.2e, u %.2e, acc %.2e\n", lab, NSTEP, ex, ev, eU, ea2);
  CHECK(ex < 1e-13 && ev < 1e-13 && eU < 1e-13 && ea2 < 1e-13,
        "%s steps: pos %g vel %g u %g acc %g", lab, ex, ev, eU, ea2);
  static const int ST[] = {DISPH_STAT_MOM_X, DISPH_STAT_MOM_Y, DISPH_STAT_EKIN, DISPH_STAT_ETHERM};
  double ek;
  disph_get_stat(full, DISPH_STAT_EKIN, &ek);
  for (int i = 0; i < 4; i++) {
    double a, b, c;
    disph_get_stat(full, ST[i], &a);
    disph_get_stat(hv[0].ctx, ST[i], &b);
    disph_get_stat(hv[1].ctx, ST[i], &c);
    CHECK(fabs(b + c - a) < 1e-13 * (ek + mf), "%s stat %d: %.17g + %.17g vs %.17g", lab, ST[i], b,
          c, a);
  }
  /* the ghosts were never integrated: each holds its owner's state as of
   * the last exchange (the drifted position) */
  {
    half *h = &hv[0], *o = &hv[1];
    const size_t n0 = h->nloc + h->ng, n1 = o->nloc + o->ng;
    double *p0 = malloc(3 * n0 * sizeof *p0), *p1 = malloc(3 * n1 * sizeof *p1);
    disph_get_field(h->ctx, DISPH_FIELD_POS, n0, p0);
    disph_get_field(o->ctx, DISPH_FIELD_POS, n1, p1);
    int same = 1;
    for (size_t g = 0; g < h->ng; g++)
      for (int d = 0; d < 2; d++) same &= p0[3 * (h->nloc + g) + d] == p1[3 * o->send[g] + d];
    CHECK(same, "%s ghosts hold their owners' positions", lab);
    free(p0), free(p1);
  }
  /* one side failing at a stage stops the step on both, and both keep
   * their state */
  if (scheme == DISPH_SCHEME_DISPH && gradh) {
    for (int stage = 0; stage <= DISPH_EXCHANGE_END; stage++) {
      double tb0, tb1, ta0, ta1;
      disph_get_stat(hv[0].ctx, DISPH_STAT_TIME, &tb0);
      disph_get_stat(hv[1].ctx, DISPH_STAT_TIME, &tb1);
      run_pair(hv, dt_max, 1, stage, arg);
      disph_get_stat(hv[0].ctx, DISPH_STAT_TIME, &ta0);
      disph_get_stat(hv[1].ctx, DISPH_STAT_TIME, &ta1);
      CHECK(arg[0].rc[0] != DISPH_OK && arg[1].rc[0] == DISPH_ERR_NONPHYSICAL,
            "stage %d failure on side 1: rc %d, %d", stage, arg[0].rc[0], arg[1].rc[0]);
      CHECK(ta0 == tb0 && ta1 == tb1, "stage %d failure: time moved", stage);
      CHECK(strstr(arg[0].msg, "exchange function") != NULL, "stage %d: message %s", stage,
            arg[0].msg);
    }
    /* a failed step leaves no results: the next one recomputes its opening
     * passes (with the ghosts exchanged); the full run does the same after
     * set_field(U) with its own u */
    double *uf = malloc(N * sizeof *uf);
    disph_get_field(full, DISPH_FIELD_U, N, uf);
    disph_set_field(full, DISPH_FIELD_U, N, uf);
    free(uf);
    run_pair(hv, dt_max, -1, -1, arg);
    for (int s = 0; s < 2; s++)
      for (int k = 0; k < NSTEP; k++) CHECK(arg[s].rc[k] == DISPH_OK, "after the failures: step");
    for (int k = 0; k < NSTEP; k++) disph_step(full, dt_max, NULL);
    const double e2 = compare(hv, full, DISPH_FIELD_VEL);
    CHECK(e2 < 1e-13, "after the failures: vel %g", e2);
  }
  for (int s = 0; s < 2; s++) free_half(&hv[s]);
  disph_ctx_free(full);
}

static void test_refusals(void) {
  disph_ctx *full = make_ctx(DISPH_SCHEME_DISPH, 1);
  int rc = disph_set_particles(full, N, g_pos, g_vel, g_mass, g_u, g_h);
  if (!rc) rc = disph_compute_density(full);
  if (!rc) rc = disph_compute_forces(full);
  CHECK(rc == 0, "full: %s", disph_ctx_last_error(full));
  half hv[2];
  split(hv, g_pos, 0.3);
  CHECK(build_half(&hv[0], full, DISPH_SCHEME_DISPH, 1) == 0, "build");
  disph_ctx *c = hv[0].ctx;
  const size_t n = hv[0].nloc + hv[0].ng;
  double acc0, *abuf = malloc(3 * n * sizeof *abuf);
  rc = disph_get_field(c, DISPH_FIELD_ACC, n, abuf);
  CHECK(rc == 0, "results current after a STATE unpack: %s", disph_ctx_last_error(c));
  acc0 = abuf[0];
  const int rs = disph_ghost_record_size(c, DISPH_GHOST_DENSITY);
  CHECK(rs == 3 + 3 + 1 + 1 + 1, "density record of disph: %d doubles", rs);
  CHECK(disph_ghost_record_offset(c, DISPH_GHOST_DENSITY, DISPH_FIELD_H) == 8 &&
            disph_ghost_record_offset(c, DISPH_GHOST_DENSITY, DISPH_FIELD_RHO) == -1 &&
            disph_ghost_record_offset(c, DISPH_GHOST_STATE, DISPH_FIELD_POS) == 1 &&
            disph_ghost_record_offset(c, DISPH_GHOST_STATE, DISPH_FIELD_VEL) == 4 &&
            disph_ghost_record_offset(c, DISPH_GHOST_STATE, DISPH_FIELD_FLAGS) ==
                disph_ghost_record_size(c, DISPH_GHOST_STATE) - 2,
        "record offsets");
  double rec[64];
  size_t idx = 0;
  rc = disph_ghost_pack(c, DISPH_GHOST_DENSITY, 1, &idx, rec);
  CHECK(rc == 0, "pack");
  rc = disph_ghost_unpack(c, DISPH_GHOST_DENSITY, 1, &idx, rec);
  CHECK(rc == DISPH_ERR_INVALID_ARG && strstr(disph_ctx_last_error(c), "not a ghost"),
        "unpack into a local: %d %s", rc, disph_ctx_last_error(c));
  idx = hv[0].nloc;
  rec[6] = NAN; /* mass */
  rc = disph_ghost_unpack(c, DISPH_GHOST_DENSITY, 1, &idx, rec);
  CHECK(rc == DISPH_ERR_INVALID_ARG && strstr(disph_ctx_last_error(c), "mass"),
        "NaN record: %d %s", rc, disph_ctx_last_error(c));
  rc = disph_get_field(c, DISPH_FIELD_ACC, n, abuf);
  CHECK(rc == 0 && abuf[0] == acc0, "a refused unpack changes nothing: %s", disph_ctx_last_error(c));
  rc = disph_ghost_unpack(c, DISPH_GHOST_STATE, 1, &idx, rec);
  CHECK(rc == DISPH_ERR_INVALID_ARG, "STATE unpack of one particle: %d", rc);
  idx = hv[0].nloc;
  rc = disph_set_active(c, 1, &idx);
  CHECK(rc == DISPH_ERR_INVALID_ARG, "a ghost in the active list: %d", rc);
  rc = disph_ctx_set_nghost(c, n);
  CHECK(rc == DISPH_ERR_INVALID_ARG, "no local particle: %d", rc);
  disph_ctx_set_param(c, DISPH_PARAM_TIMESTEPS, DISPH_TIMESTEPS_INDIVIDUAL);
  rc = disph_step(c, 1e-3, NULL);
  CHECK(rc == DISPH_ERR_UNSUPPORTED, "individual steps with ghosts: %d", rc);
  disph_ctx_set_param(c, DISPH_PARAM_TIMESTEPS, DISPH_TIMESTEPS_GLOBAL);
  CHECK(disph_ghost_record_size(c, 7) == -1 && disph_ghost_fields(c, 2, NULL, 0) == -1,
        "unknown pass");
  /* with a viscosity switch the records carry div v and alpha */
  int f[32];
  disph_ctx_set_param(c, DISPH_PARAM_AV_SWITCH, DISPH_AV_SWITCH_CULLEN);
  const int n0 = disph_ghost_fields(c, 0, f, 32);
  CHECK(n0 > 0 && f[n0 - 1] == DISPH_FIELD_DIVV, "switch: divv in pass 0");
  const int n1 = disph_ghost_fields(c, 1, f, 32);
  CHECK(n1 > 0 && f[n1 - 1] == DISPH_FIELD_ALPHA, "switch: alpha in pass 1");
  free(abuf);
  free_half(&hv[0]);
  free(hv[1].glob), free(hv[1].send);
  disph_ctx_free(full);
}

int main(void) {
  make_particles();
  for (int s = 0; s <= DISPH_SCHEME_GDISPH; s++)
    for (int g = 0; g <= 1; g++) test_split(s, g);
  test_refusals();
  return TEST_SUMMARY("test_ghosts");
}
