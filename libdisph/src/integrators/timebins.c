/* timebins.c -- disph_step with individual time steps
 * (DISPH_PARAM_TIMESTEPS = DISPH_TIMESTEPS_INDIVIDUAL).
 *
 * One call advances every particle from t to t + dt_sys, dt_sys = min(dt_max,
 * the largest step any particle asks for).  Each particle gets a power-of-two
 * subdivision dt_sys / 2^b (its bin b <= DISPH_MAX_BIN) no longer than its
 * own step (disph_particle_dt: Courant, force, energy, weight); the call runs
 * 2^B substeps of dt_sys / 2^B, B the deepest bin.  Per particle the
 * integrator is the same kick-drift-kick as the global step: an opening half
 * kick at the start of its step, a drift of every particle every substep
 * with its half-kicked velocity, and at the end of its step a density and
 * force pass for the particles whose steps end there (their neighbours read
 * the predicted v, u and Z of everyone: v = v_half + a (t - t_mid), ...; the
 * density outputs of inactive neighbours are those of their last pass) and
 * the closing half kick.  A particle may move to a longer step only where
 * that step's grid allows (the bins stay nested).
 *
 * The Saitoh & Makino (2009) limiter (DISPH_PARAM_TIMESTEP_LIMITER, default
 * on): (1) a particle's bin is at least its neighbours' deepest bin minus 2
 * (steps within a factor 4 of each other), and (2) when a particle starts a
 * short step, every neighbour whose current step is more than 4 times longer
 * is woken: its step is cut to end at the next tick of the allowed grid, its
 * opening kick (and its drift since then) corrected to the shortened step.
 * Without (2) a cold particle with a long step is overrun by a shock that
 * arrives during its step (the point explosion then goes wrong).
 *
 * Energy: each particle's kick-drift-kick is time-reversible, but pair forces
 * evaluated at different times do not cancel exactly, so with individual
 * steps momentum and energy are conserved only to the integration error (not
 * to round-off as with the global step).  The per-call arrays are kept in the
 * caller's order so that they follow the particles through the re-sort of the
 * last substep; the cells are otherwise only refreshed (boxes, hmax) after
 * each drift.  The kicks, the drift, the checks, the backup and the end of
 * the call are the KDK core's (kdk.h), shared with the global step. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "integrators/kdk.h"

/* The limiter works at the granularity of the leaf cells, conservatively:
 * the "neighbours" of a leaf are every particle of the cells within reach of
 * it (2 hmax of the leaf or of the cell), a superset of the true neighbours
 * (a particle may get a shorter step than strictly needed, never a longer
 * one), for one cell walk per leaf and no distances. */
typedef struct nbiter {
  disph_range *rng;
  int nr, cr;
} nbiter;

/* The state of one call (per-particle arrays in caller order). */
typedef struct tstate {
  disph_kdk *kd;
  int64_t *S, *L;    /* step start and length in ticks */
  int64_t *tw;       /* the tick at which the step was last started or cut */
  int *bin, *nb;     /* bin; the new bin being chosen */
  double *r0, *rh;   /* state records (kd->ns doubles, DISPH_KS_*): at the step start, half-kicked */
  double *dv0, *dtk; /* div v before the pass, the particle's step (sorted scratch) */
  double dt_sys, tick;
  int B;             /* the deepest bin: 2^B substeps of tick = dt_sys / 2^B */
  int64_t TT;
  int limiter, nomem;
  long updates;      /* particle updates (DISPH_STAT_UPDATES) */
  nbiter it;
} tstate;

/* the arrays of s, and the backup in the context's step buffer */
static int talloc(tstate *s, size_t n) {
  const size_t ns = s->kd->ns;
  s->S = disph_malloc(n * sizeof *s->S), s->L = disph_malloc(n * sizeof *s->L);
  s->tw = disph_malloc(n * sizeof *s->tw);
  s->bin = disph_malloc(n * sizeof *s->bin), s->nb = disph_malloc(n * sizeof *s->nb);
  s->r0 = disph_malloc(ns * n * sizeof(double)), s->rh = disph_malloc(ns * n * sizeof(double));
  s->dv0 = disph_malloc(n * sizeof(double)), s->dtk = disph_malloc(n * sizeof(double));
  double *bk = disph_ws_take(s->kd->ctx, DISPH_WS_STEP, s->kd->bstride * n * sizeof(double));
  if (!s->S || !s->L || !s->tw || !s->bin || !s->nb || !s->r0 || !s->rh || !s->dv0 || !s->dtk ||
      !bk)
    return disph_ctx_seterr(s->kd->ctx, DISPH_ERR_NOMEM, "out of memory in disph_step");
  disph_kdk_backup(s->kd, bk);
  return DISPH_OK;
}

static void tfree(tstate *s) {
  free(s->S), free(s->L), free(s->tw), free(s->bin), free(s->nb), free(s->r0), free(s->rh);
  free(s->dv0), free(s->dtk), free(s->it.rng);
}

/* the ranges near leaf lf, or -1 when out of memory */
static int leaf_walk(const disph_ctx *ctx, const disph_cell *lf, nbiter *it) {
  double R = 0;
  for (int k = lf->start; k < lf->start + lf->count; k++)
    if (2.0 * ctx->h[k] > R) R = 2.0 * ctx->h[k];
  it->nr = 0;
  return disph_cells_walk(ctx, lf->lo, lf->hi, R, 1, &it->rng, &it->nr, &it->cr);
}

/* Rule (1): every selected particle's bin (bin[order[k]], or nb[] if given)
 * at least the deepest bin near its leaf minus 2.  Returns 1 if a bin
 * changed, -1 when out of memory. */
static int limit_bins(const disph_ctx *ctx, nbiter *it, const int *bin, int *out,
                      const unsigned char *sel) {
  int changed = 0;
  for (int c = 0; c < ctx->tree.ncells; c++) {
    const disph_cell *lf = &ctx->tree.cells[c];
    if (lf->left >= 0) continue;
    int any = 0;
    for (int k = lf->start; k < lf->start + lf->count && !any; k++) any = !sel || sel[k];
    if (!any) continue;
    if (leaf_walk(ctx, lf, it)) return -1;
    int bmax = 0;
    for (int r = 0; r < it->nr; r++)
      for (int j = it->rng[r].start; j < it->rng[r].start + it->rng[r].count; j++)
        if (bin[ctx->order[j]] > bmax) bmax = bin[ctx->order[j]];
    for (int k = lf->start; k < lf->start + lf->count; k++) {
      if (sel && !sel[k]) continue;
      int *b = out + ctx->order[k];
      if (bmax - 2 > *b) *b = bmax - 2, changed = 1;
    }
  }
  return changed;
}

static int bin_of(double dt_sys, double dt, int B) {
  if (!(dt < dt_sys)) return 0;
  int b = (int)ceil(log2(dt_sys / dt));
  while (b < B && ldexp(dt_sys, -b) > dt) b++; /* rounding of log2 */
  return b < 0 ? 0 : b > B ? B : b;
}

/* dt_sys = min(dt_max, the largest step a particle asks for, 2^DISPH_MAX_BIN
 * times the smallest); every particle's step must be positive and finite,
 * and the finest one not stall. */
static int choose_dt_sys(disph_kdk *kd, double dt_max, double *dt_sys) {
  disph_dt_scan s;
  disph_kdk_scan_dt(kd, INFINITY, 1, &s);
  if (s.kbad < kd->n) {
    int w;
    const double d = disph_particle_dt(kd->ctx, kd->sch, s.kbad, &w);
    return disph_kdk_dt_error(kd, d, s.kbad, w);
  }
  double t = dt_max < s.dmax ? dt_max : s.dmax;
  if (t > ldexp(s.dt, DISPH_MAX_BIN)) t = ldexp(s.dt, DISPH_MAX_BIN);
  *dt_sys = t;
  /* the finest step, and the particle that sets it unless dt_max does */
  return disph_kdk_stall(kd, s.dt < t ? s.dt : t, s.dt < dt_max ? s.k : kd->n, s.why);
}

/* The bins at the call's start, then the limiter's rule (1) to a fixed
 * point; the grid of substeps. */
static void first_bins(tstate *s) {
  disph_ctx *ctx = s->kd->ctx;
  int B = 0;
  for (size_t k = 0; k < s->kd->n; k++) {
    int w;
    const int b = bin_of(s->dt_sys, disph_particle_dt(ctx, s->kd->sch, k, &w), DISPH_MAX_BIN);
    s->bin[ctx->order[k]] = b;
    if (b > B) B = b;
  }
  if (s->limiter) {
    for (int r = 1; r > 0;) {
      r = limit_bins(ctx, &s->it, s->bin, s->bin, NULL);
      if (r < 0) s->nomem = 1;
    }
  }
  s->B = B;
  s->TT = (int64_t)1 << B;
  s->tick = ldexp(s->dt_sys, -B);
}

/* Particle k starts a step of its bin at tick T: the state records and the
 * opening half kick. */
static void start_step(tstate *s, size_t k, int64_t T) {
  disph_kdk *kd = s->kd;
  disph_ctx *ctx = kd->ctx;
  const size_t i = (size_t)ctx->order[k];
  s->S[i] = T, s->L[i] = s->TT >> s->bin[i], s->tw[i] = T;
  const double hl = 0.5 * (double)s->L[i] * s->tick;
  double *r0 = s->r0 + kd->ns * i, *rh = s->rh + kd->ns * i;
  for (int d = 0; d < 3; d++) r0[DISPH_KS_V + d] = rh[DISPH_KS_V + d] = ctx->vel[3 * k + d];
  disph_kdk_q_get(kd, k, r0 + DISPH_KS_Q);
  disph_kdk_q_get(kd, k, rh + DISPH_KS_Q);
  if (ctx->flags[k] & DISPH_FLAG_FIXED) return;
  disph_kdk_kick_v(kd, k, r0 + DISPH_KS_V, hl, rh + DISPH_KS_V);
  disph_kdk_kick_q(kd, k, r0 + DISPH_KS_Q, hl, rh + DISPH_KS_Q, &kd->clips, &kd->added);
}

/* To tick T1: every particle drifts with its half-kicked v, and v and the
 * kicked quantities are predicted at T1 (v = v_half + a (t - t_mid), ...);
 * the particles whose steps end at T1 are marked active.  Their count; the
 * first particle that drifted to a non-finite position to *kbad (and axis). */
static size_t drift_all(tstate *s, int64_t T1, size_t *kbad, int *dbad) {
  disph_kdk *kd = s->kd;
  disph_ctx *ctx = kd->ctx;
  const double t1 = (double)T1 * s->tick;
  size_t na = 0;
  for (size_t k = 0; k < kd->n; k++) {
    const size_t i = (size_t)ctx->order[k];
    const int ends = s->S[i] + s->L[i] == T1;
    ctx->active[k] = (unsigned char)ends;
    na += (size_t)ends;
    if (ctx->flags[k] & DISPH_FLAG_FIXED) continue;
    const double *rh = s->rh + kd->ns * i;
    const double tau = t1 - ((double)s->S[i] + 0.5 * (double)s->L[i]) * s->tick;
    const int ax = disph_kdk_drift(kd, k, rh + DISPH_KS_V, s->tick);
    if (ax >= 0 && *kbad == kd->n) *kbad = k, *dbad = ax;
    disph_kdk_kick_v(kd, k, rh + DISPH_KS_V, tau, ctx->vel + 3 * k);
    double q[DISPH_KDK_MAXQ], dummy = 0; /* the predictor's clip is not energy the run keeps */
    disph_kdk_kick_q(kd, k, rh + DISPH_KS_Q, tau, q, &kd->clips, &dummy);
    disph_kdk_q_set(kd, k, q);
  }
  return na;
}

/* The closing half kicks of the active particles (their steps end at T1)
 * and, unless the call ends there, the bins they ask for next (nb). */
static int close_steps(tstate *s, int64_t T1) {
  disph_kdk *kd = s->kd;
  disph_ctx *ctx = kd->ctx;
  for (size_t k = 0; k < kd->n; k++) {
    if (!ctx->active[k]) continue;
    const size_t i = (size_t)ctx->order[k];
    const double hl = 0.5 * (double)s->L[i] * s->tick;
    if (!(ctx->flags[k] & DISPH_FLAG_FIXED)) {
      const double *rh = s->rh + kd->ns * i;
      double q[DISPH_KDK_MAXQ];
      disph_kdk_kick_v(kd, k, rh + DISPH_KS_V, hl, ctx->vel + 3 * k);
      disph_kdk_kick_q(kd, k, rh + DISPH_KS_Q, hl, q, &kd->clips, &kd->added);
      disph_kdk_q_set(kd, k, q);
      const int bad = disph_kdk_check(kd, k);
      if (bad) return disph_kdk_check_error(kd, k, bad, s->r0[kd->ns * i + DISPH_KS_Q + DISPH_Q_U]);
    }
    if (T1 == s->TT) continue;
    int w;
    int b = bin_of(s->dt_sys, disph_particle_dt(ctx, kd->sch, k, &w), DISPH_MAX_BIN);
    if (b > s->B) b = s->B; /* B is the finest grid of this call */
    s->nb[i] = b;
  }
  return DISPH_OK;
}

/* The limiter's rule (2) at tick T1: wake neighbours with steps more than 4x
 * longer, repeated until no neighbour of a woken one needs waking either. */
static void wake(tstate *s, int64_t T1) {
  disph_kdk *kd = s->kd;
  disph_ctx *ctx = kd->ctx;
  const size_t ns = kd->ns;
  for (int changed = 1; changed && !s->nomem;) {
    changed = 0;
    for (int c = 0; c < ctx->tree.ncells && !s->nomem; c++) {
      const disph_cell *lf = &ctx->tree.cells[c];
      if (lf->left >= 0) continue;
      int bs = -1; /* the deepest bin of the leaf's sources (started or woken now) */
      for (int k = lf->start; k < lf->start + lf->count; k++)
        if (s->tw[ctx->order[k]] == T1 && s->bin[ctx->order[k]] > bs) bs = s->bin[ctx->order[k]];
      if (bs < 3) continue; /* nothing can be more than 4x longer than bin bs - 2 < 0 */
      if (leaf_walk(ctx, lf, &s->it)) {
        s->nomem = 1;
        break;
      }
      const int bn = bs - 2;
      const int64_t Ln = s->TT >> bn, E = (T1 / Ln + 1) * Ln;
      for (int r = 0; r < s->it.nr; r++)
        for (int j = s->it.rng[r].start; j < s->it.rng[r].start + s->it.rng[r].count; j++) {
          const size_t ij = (size_t)ctx->order[j];
          if (s->bin[ij] >= bn || s->tw[ij] == T1) continue;
          /* cut j's step to end at the next tick of the grid of bin bn */
          const int64_t D = E - s->S[ij];
          if (D >= s->L[ij]) continue;
          const double hd = 0.5 * (double)D * s->tick, since = (double)(T1 - s->S[ij]) * s->tick;
          if (!(ctx->flags[j] & DISPH_FLAG_FIXED)) {
            const double *r0 = s->r0 + ns * ij;
            double *rh = s->rh + ns * ij, *x = ctx->pos + 3 * (size_t)j, vnew[3];
            disph_kdk_kick_v(kd, (size_t)j, r0 + DISPH_KS_V, hd, vnew);
            for (int d = 0; d < kd->dim; d++) {
              x[d] += (vnew[d] - rh[DISPH_KS_V + d]) * since; /* the drift since S_j */
              if (ctx->periodic[d]) x[d] = disph_wrap(x[d], ctx->box_lo[d], ctx->box_len[d]);
              rh[DISPH_KS_V + d] = vnew[d];
            }
            double dummy = 0;
            disph_kdk_kick_q(kd, (size_t)j, r0 + DISPH_KS_Q, hd, rh + DISPH_KS_Q, &kd->clips,
                             &dummy);
          }
          s->bin[ij] = bn, s->L[ij] = D, s->tw[ij] = T1;
          changed = 1;
        }
    }
    if (changed) disph_cells_refresh_pos(ctx); /* the woken ones' drift was corrected */
  }
}

/* The substep to tick T1: the drift, the passes for the particles whose
 * steps end there, their closing kicks, new steps and opening kicks, and
 * the limiter's wake-up. */
static int substep(tstate *s, int64_t T1) {
  disph_kdk *kd = s->kd;
  disph_ctx *ctx = kd->ctx;
  const size_t n = kd->n;
  size_t kbad = n;
  int dbad = 0, rc;
  const size_t na = drift_all(s, T1, &kbad, &dbad);
  if (kbad < n) /* before any pass sees inf or NaN */
    return disph_kdk_drift_error(kd, kbad, dbad, s->rh[kd->ns * (size_t)ctx->order[kbad] + dbad],
                                 s->tick);
  s->updates += (long)na;
  ctx->nactive = na == n ? 0 : na;
  if (T1 == s->TT) { /* the last substep: every step ends, a fresh tree */
    for (size_t k = 0; k < n; k++) ctx->active[k] = 1;
    ctx->nactive = 0;
    if ((rc = disph_cells_build(ctx))) return rc;
  } else {
    disph_cells_refresh_pos(ctx);
  }
  if (na == 0) return DISPH_OK;
  for (size_t k = 0; k < n; k++) {
    s->dv0[k] = ctx->divv ? ctx->divv[k] : 0.0;
    s->dtk[k] = (double)s->L[ctx->order[k]] * s->tick;
  }
  if ((rc = disph_density_run(ctx, 0))) return rc; /* h: from the backup on failure */
  if (kd->sw) disph_av_switch_update_each(ctx, s->dtk, s->dv0);
  if ((rc = disph_forces_run(ctx))) return rc;
  if ((rc = close_steps(s, T1)) || T1 == s->TT) return rc;
  if (s->limiter && limit_bins(ctx, &s->it, s->bin, s->nb, ctx->active) < 0) s->nomem = 1;
  for (size_t k = 0; k < n; k++) {
    if (!ctx->active[k]) continue;
    const size_t i = (size_t)ctx->order[k];
    int b = s->nb[i];
    while (T1 % (s->TT >> b)) b++; /* a longer step only where its grid allows */
    s->bin[i] = b;
    start_step(s, k, T1);
  }
  if (s->limiter) wake(s, T1);
  return DISPH_OK;
}

int disph_step_individual(disph_ctx *ctx, int status, double dt_max, double *dt_taken) {
  if (status) return status; /* the opening passes failed (no exchange here) */
  disph_kdk kd;
  disph_kdk_init(&kd, ctx);
  tstate s;
  memset(&s, 0, sizeof s);
  s.kd = &kd;
  s.limiter = disph_ctx_ipar(ctx, DISPH_PARAM_TIMESTEP_LIMITER);
  int rc = kd.cr ? choose_dt_sys(&kd, dt_max, &s.dt_sys)
                 : disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory in disph_step");
  if (!rc) rc = talloc(&s, kd.n); /* and the backup */
  if (rc) {
    tfree(&s);
    disph_kdk_free(&kd);
    return rc;
  }
  first_bins(&s);
  for (size_t k = 0; k < kd.n && !s.nomem; k++) start_step(&s, k, 0);
  for (int64_t T = 0; T < s.TT && !rc && !s.nomem; T++) rc = substep(&s, T + 1);
  if (s.nomem && !rc) rc = disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory in disph_step");
  if (rc) { /* the state before the call */
    for (size_t k = 0; k < kd.n; k++) ctx->active[k] = 1;
    ctx->nactive = 0;
    disph_kdk_restore(&kd);
  } else {
    disph_kdk_commit(&kd, s.dt_sys, (long)s.TT, s.updates, dt_taken);
  }
  tfree(&s);
  disph_kdk_free(&kd);
  return rc;
}
