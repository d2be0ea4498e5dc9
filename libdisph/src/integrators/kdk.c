/* kdk.c -- the kick-drift-kick core shared by the integrators: the opening
 * passes and the clock, the evolved quantities, the time-step scan and its
 * messages, the backup, restore and commit (see kdk.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "integrators/kdk.h"

/* The doubles a particle of the global step's work buffer (DISPH_WS_STEP,
 * which global.c lays out): the
 * backup, the half-kicked state records and, with a viscosity switch, div v
 * at the start (caller order) and room for it in sorted order. */
static size_t ws_doubles(const disph_ctx *ctx) {
  const int sw = disph_ctx_ipar(ctx, DISPH_PARAM_AV_SWITCH) != DISPH_AV_SWITCH_NONE;
  return disph_kdk_backup_doubles(ctx) + disph_kdk_state_doubles(ctx) + (sw ? 2 : 0);
}
size_t disph_step_ws_bytes(const disph_ctx *ctx) {
  return ws_doubles(ctx) * ctx->n * sizeof(double);
}

/* Density and forces for the current state, unless they are current; with
 * an exchange function the ghosts are exchanged before each pass. */
static int opening_passes(disph_ctx *ctx) {
  int rc = DISPH_OK;
  if (!ctx->have_forces && !ctx->xfn) {
    if (!ctx->have_density && (rc = disph_density_run(ctx, disph_step_ws_bytes(ctx)))) return rc;
    disph_validate(ctx, DISPH_STALE_DENSITY);
    if ((rc = disph_forces_run(ctx))) return rc;
    disph_validate(ctx, DISPH_STALE_FORCES);
  } else if (!ctx->have_forces) {
    if (!ctx->have_density) {
      rc = disph_exchange(ctx, DISPH_EXCHANGE_DENSITY, DISPH_OK, NULL);
      if (!rc) rc = disph_cells_build(ctx);
      if (!rc) rc = disph_density_run(ctx, disph_step_ws_bytes(ctx));
      if (rc) disph_invalidate(ctx, DISPH_STALE_DENSITY);
      else disph_validate(ctx, DISPH_STALE_DENSITY);
    }
    rc = disph_exchange(ctx, DISPH_EXCHANGE_FORCE, rc, NULL);
    if (!rc) rc = disph_forces_run(ctx);
    if (rc) disph_invalidate(ctx, DISPH_STALE_FORCES);
    else disph_validate(ctx, DISPH_STALE_FORCES);
  }
  return rc;
}

int disph_kdk_run(disph_ctx *ctx, disph_integrator_fn integrate, double dt_max, double *dt_taken) {
  const double t0 = disph_wall_seconds();
  int rc = opening_passes(ctx);
  /* a failure without an exchange function stops here; with one, the
   * integrator still meets the other processes */
  if (!rc || ctx->xfn) rc = integrate(ctx, rc, dt_max, dt_taken);
  ctx->lib_seconds += disph_wall_seconds() - t0;
  if (!rc) disph_ctx_clear_error(ctx);
  return rc;
}

/* The configuration and its evolved quantities (kdk.h: how to add one). */
static void configure(disph_kdk *kd, disph_ctx *ctx) {
  memset(kd, 0, sizeof *kd);
  kd->ctx = ctx;
  kd->sch = disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME));
  kd->n = ctx->n;
  kd->dim = ctx->dim;
  kd->ufl = ctx->param[DISPH_PARAM_U_FLOOR];
  kd->sw = disph_ctx_ipar(ctx, DISPH_PARAM_AV_SWITCH) != DISPH_AV_SWITCH_NONE;
  /* kicked: u, then the weight of a scheme that evolves it */
  kd->qa[kd->nq++] = &ctx->u;
  kd->iz = -1;
  if (kd->sch && kd->sch->kick_weight) kd->iz = kd->nq, kd->qa[kd->nq++] = &ctx->Z;
  /* carried: the switched alpha */
  if (kd->sw) kd->ca[kd->nc++] = &ctx->alpha;
  kd->ns = DISPH_KS_Q + (size_t)kd->nq;
  kd->bk_c = DISPH_BK_Q + (size_t)kd->nq;
  kd->bstride = kd->bk_c + (size_t)kd->nc;
}

void disph_kdk_init(disph_kdk *kd, disph_ctx *ctx) {
  configure(kd, ctx);
  kd->clips = ctx->u_clips;
  kd->added = ctx->e_clipped;
  kd->nch = disph_nchunks(kd->n);
  kd->nt = DISPH_PAR_THREADS(ctx, kd->n);
  kd->cr = disph_malloc((kd->nch ? kd->nch : 1) * sizeof *kd->cr);
}

void disph_kdk_free(disph_kdk *kd) {
  free(kd->cr);
  kd->cr = NULL;
}

size_t disph_kdk_backup_doubles(const disph_ctx *ctx) {
  disph_kdk kd;
  configure(&kd, (disph_ctx *)ctx); /* reads ctx only */
  return kd.bstride;
}
size_t disph_kdk_state_doubles(const disph_ctx *ctx) {
  disph_kdk kd;
  configure(&kd, (disph_ctx *)ctx);
  return kd.ns;
}

/* ---- the time step --------------------------------------------------------- */
void disph_kdk_scan_dt(disph_kdk *kd, double x0, int every_particle, disph_dt_scan *s) {
  disph_ctx *ctx = kd->ctx;
  const size_t n = kd->n, nch = kd->nch;
  disph_chunk_res *cr = kd->cr;
#pragma omp parallel for num_threads(kd->nt) schedule(static)
  for (size_t c = 0; c < nch; c++) {
    disph_chunk_res r = {x0, n, 0, 0, 0.0, 0.0, n}; /* x2: the largest, k2: the first bad */
    const size_t k1 = disph_chunk_end(c, n);
    for (size_t k = c * DISPH_CHUNK; k < k1; k++) {
      if (!every_particle && ((ctx->flags[k] & DISPH_FLAG_FIXED) || !ctx->active[k]))
        continue; /* fixed or ghost */
      int w;
      const double d = disph_particle_dt(ctx, kd->sch, k, &w);
      if (d < r.x || !(d == d)) r.x = d, r.k = k, r.why = w;
      if (d > r.x2) r.x2 = d;
      if ((!(d > 0) || !isfinite(d)) && r.k2 == n) r.k2 = k;
    }
    cr[c] = r;
  }
  /* the serial rule over the chunks */
  s->dt = x0, s->k = n, s->why = 0, s->dmax = 0.0, s->kbad = n;
  for (size_t c = 0; c < nch; c++) {
    if (cr[c].x < s->dt || !(cr[c].x == cr[c].x)) s->dt = cr[c].x, s->k = cr[c].k, s->why = cr[c].why;
    if (cr[c].x2 > s->dmax) s->dmax = cr[c].x2;
    if (s->kbad == n && cr[c].k2 < n) s->kbad = cr[c].k2;
  }
}

/* the criterion `why` of disph_particle_dt */
static const char *why_name(const disph_kdk *kd, int why) {
  static const char *const WHY[3] = {"Courant CFL 2h/vsig", "acceleration C_FORCE sqrt(2h/|a|)",
                                     "energy C_ENERGY u/|du/dt|"};
  return why >= 0 && why < 3 ? WHY[why] : kd->sch->weight_dt_name;
}

int disph_kdk_dt_error(disph_kdk *kd, double dt, size_t k, int why) {
  disph_ctx *ctx = kd->ctx;
  if (k >= kd->n)
    return disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL, "time step %g is not positive", dt);
  return disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                          "time step %g is not positive: particle %d (u = %g, du/dt = %g, "
                          "h = %g, vsig = %g) by the %s criterion",
                          dt, ctx->order[k], ctx->u[k], ctx->dudt[k], ctx->h[k], ctx->vsig[k],
                          why_name(kd, why));
}

/* What the neighbours of particle k look like (for the stall message): the
 * count within 2h, the nearest one and the range of their u. */
static void describe_neighbours(disph_ctx *ctx, size_t k, char *buf, size_t len) {
  disph_range *rng = NULL;
  int nr = 0, cr = 0;
  const double *xi = ctx->pos + 3 * k, R = 2.0 * ctx->h[k];
  if (disph_cells_walk(ctx, xi, xi, R, 0, &rng, &nr, &cr)) {
    snprintf(buf, len, "neighbours unknown (out of memory)");
    free(rng);
    return;
  }
  int cnt = 0;
  long jmin = -1;
  double rmin = INFINITY, umin = INFINITY, umax = -INFINITY;
  for (int r = 0; r < nr; r++)
    for (int j = rng[r].start; j < rng[r].start + rng[r].count; j++) {
      if ((size_t)j == k) continue;
      double d2 = 0;
      for (int d = 0; d < 3; d++) {
        const double dx = xi[d] - (ctx->pos[3 * (size_t)j + d] + rng[r].shift[d]);
        d2 += dx * dx;
      }
      if (!(d2 < R * R)) continue;
      cnt++;
      if (d2 < rmin) rmin = d2, jmin = j;
      if (ctx->u[j] < umin) umin = ctx->u[j];
      if (ctx->u[j] > umax) umax = ctx->u[j];
    }
  free(rng);
  if (cnt == 0)
    snprintf(buf, len, "no neighbour within 2h = %g", R);
  else
    snprintf(buf, len,
             "%d neighbours within 2h = %g, the nearest %d at r = %g (%.2g h), their u in [%g, %g]",
             cnt, R, ctx->order[jmin], sqrt(rmin), sqrt(rmin) / ctx->h[k], umin, umax);
}

int disph_kdk_stall(disph_kdk *kd, double dt, size_t k, int why) {
  disph_ctx *ctx = kd->ctx;
  const double dmin = ctx->param[DISPH_PARAM_DT_MIN], frac = ctx->param[DISPH_PARAM_DT_STALL];
  const int below_min = dt < dmin, stalled = frac > 0 && dt < frac * ctx->dt_largest;
  if (!(below_min || stalled) || k >= kd->n) return DISPH_OK;
  char nb[200];
  describe_neighbours(ctx, k, nb, sizeof nb);
  const int clipped = why == 2 && ctx->u_clips > 0;
  return disph_ctx_seterr(
      ctx, DISPH_ERR_NONPHYSICAL,
      "time step %.3g is below %s %.3g: particle %d (u = %.3g, du/dt = %.3g, h = %.3g, "
      "vsig = %.3g, rho = %.3g) by the %s criterion%s; %s",
      dt, below_min ? "DT_MIN" : "DT_STALL times the run's largest step",
      below_min ? dmin : frac * ctx->dt_largest, ctx->order[k], ctx->u[k], ctx->dudt[k],
      ctx->h[k], ctx->vsig[k], ctx->rho[k], why_name(kd, why),
      clipped ? " (u collapsing: kicks were clipped, see DISPH_STAT_U_CLIPS)" : "", nb);
}

int disph_kdk_drift_error(disph_kdk *kd, size_t k, int d, double v, double t) {
  return disph_ctx_seterr(kd->ctx, DISPH_ERR_NONPHYSICAL,
                          "particle %d drifts to a non-finite position (axis %c: v = %g over dt = "
                          "%g overflows the double range)",
                          kd->ctx->order[k], "xyz"[d], v, t);
}

int disph_kdk_check_error(disph_kdk *kd, size_t k, int kind, double u0) {
  disph_ctx *ctx = kd->ctx;
  const size_t i = (size_t)ctx->order[k];
  if (kind == 1)
    return disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                            "u of particle %zu collapsed to %g (from %g at the step's start, "
                            "du/dt = %g): a particle cooling without bound; grad-h terms, "
                            "zeta < 1 (gdisph) or U_FLOOR stop it",
                            i, ctx->u[k], u0, ctx->dudt[k]);
  return disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                          "particle %zu has a non-finite velocity or energy after the step", i);
}

/* ---- backup, restore, commit ---------------------------------------------- */
void disph_kdk_backup(disph_kdk *kd, double *bk) {
  const disph_ctx *ctx = kd->ctx;
  const size_t n = kd->n, B = kd->bstride;
  kd->bk = bk;
#pragma omp parallel for num_threads(kd->nt) schedule(static)
  for (size_t k = 0; k < n; k++) {
    double *b = bk + B * (size_t)ctx->order[k];
    for (int d = 0; d < 3; d++)
      b[DISPH_BK_POS + d] = ctx->pos[3 * k + d], b[DISPH_BK_VEL + d] = ctx->vel[3 * k + d];
    b[DISPH_BK_H] = ctx->h[k];
    disph_kdk_q_get(kd, k, b + DISPH_BK_Q);
    for (int j = 0; j < kd->nc; j++) b[kd->bk_c + (size_t)j] = (*kd->ca[j])[k];
  }
}

void disph_kdk_restore(disph_kdk *kd) {
  disph_ctx *ctx = kd->ctx;
  for (size_t k = 0; k < kd->n; k++) {
    const double *b = disph_kdk_bk(kd, (size_t)ctx->order[k]);
    for (int d = 0; d < 3; d++)
      ctx->pos[3 * k + d] = b[DISPH_BK_POS + d], ctx->vel[3 * k + d] = b[DISPH_BK_VEL + d];
    ctx->h[k] = b[DISPH_BK_H];
    disph_kdk_q_set(kd, k, b + DISPH_BK_Q);
    for (int j = 0; j < kd->nc; j++) (*kd->ca[j])[k] = b[kd->bk_c + (size_t)j];
  }
  char msg[DISPH_ERRLEN];
  memcpy(msg, ctx->err, sizeof msg);
  disph_cells_build(ctx); /* same positions as before: cannot need more memory than then */
  memcpy(ctx->err, msg, sizeof msg);
  disph_invalidate(ctx, DISPH_STALE_DENSITY);
}

void disph_kdk_commit(disph_kdk *kd, double dt, long substeps, long updates, double *dt_taken) {
  disph_ctx *ctx = kd->ctx;
  ctx->u_clips = kd->clips;
  ctx->e_clipped = kd->added;
  if (dt > ctx->dt_largest) ctx->dt_largest = dt;
  ctx->time += dt;
  ctx->steps++;
  ctx->last_dt = dt;
  ctx->substeps = substeps, ctx->updates = updates;
  if (dt_taken) *dt_taken = dt;
  disph_validate(ctx, DISPH_STALE_DENSITY | DISPH_STALE_FORCES);
}
