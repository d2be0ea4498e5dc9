/* global.c -- disph_step with one time step for every particle
 * (DISPH_PARAM_TIMESTEPS = DISPH_TIMESTEPS_GLOBAL).
 *
 * The kick-drift-kick leapfrog over dt = min(dt_max, the steps the
 * particles ask for): the opening half kick of v and of every kicked
 * quantity (kdk.h), the drift of x over dt with the half-kicked v, the
 * density and force passes at the new positions (with the predicted v + a
 * dt, u + du/dt dt, ...: GADGET-style), and the closing half kick.  The
 * half-kicked state is kept in the caller's order so that it follows the
 * particles through the re-sort.  With ghosts every process meets the
 * others at each exchange stage (DT, DENSITY, FORCE, END) whatever happened
 * locally, so a failure travels there instead of returning at once. */
#include <math.h>

#include "integrators/kdk.h"


/* the step: dt_max, or less where a moving particle asks for less */
static int choose_dt(disph_kdk *kd, double dt_max, double *dt) {
  disph_dt_scan s;
  disph_kdk_scan_dt(kd, dt_max, 0, &s);
  *dt = s.dt;
  if (!(s.dt > 0) || !isfinite(s.dt)) return disph_kdk_dt_error(kd, s.dt, s.k, s.why);
  return disph_kdk_stall(kd, s.dt, s.k, s.why);
}

/* The opening half kicks into the records vh (caller order), the drift over
 * dt with them, and the predicted v and kicked quantities the passes read. */
static int open_and_drift(disph_kdk *kd, double *vh, double dt) {
  disph_ctx *ctx = kd->ctx;
  const size_t n = kd->n, ns = kd->ns;
  const double hdt = 0.5 * dt;
  disph_chunk_res *cr = kd->cr;
#pragma omp parallel for num_threads(kd->nt) schedule(static)
  for (size_t c = 0; c < kd->nch; c++) {
    disph_chunk_res r = {0.0, n, 0, 0, 0.0, 0.0, n}; /* k: the first non-finite drift */
    const size_t k1 = disph_chunk_end(c, n);
    for (size_t k = c * DISPH_CHUNK; k < k1; k++) {
      if ((ctx->flags[k] & DISPH_FLAG_FIXED) || !ctx->active[k]) continue; /* no kick, no drift */
      double *v = ctx->vel + 3 * k, *hk = vh + ns * (size_t)ctx->order[k];
      double q0[DISPH_KDK_MAXQ], q[DISPH_KDK_MAXQ];
      disph_kdk_kick_v(kd, k, v, hdt, hk + DISPH_KS_V);
      const int ax = disph_kdk_drift(kd, k, hk + DISPH_KS_V, dt);
      if (ax >= 0 && r.k == n) r.k = k, r.why = ax, r.x = hk[DISPH_KS_V + ax];
      disph_kdk_kick_v(kd, k, v, dt, v); /* the predicted velocity */
      double dummy = 0; /* the predictor's clip is not energy the run keeps */
      disph_kdk_q_get(kd, k, q0);
      disph_kdk_kick_q(kd, k, q0, hdt, hk + DISPH_KS_Q, &r.clips, &r.added);
      disph_kdk_kick_q(kd, k, q0, dt, q, &r.clips, &dummy);
      disph_kdk_q_set(kd, k, q); /* predicted */
    }
    cr[c] = r;
  }
  size_t kdrift = n;
  int ddrift = 0;
  double vdrift = 0;
  for (size_t c = 0; c < kd->nch; c++) {
    kd->clips += cr[c].clips;
    kd->added += cr[c].added;
    if (kdrift == n && cr[c].k < n) kdrift = cr[c].k, ddrift = cr[c].why, vdrift = cr[c].x;
  }
  /* stop with the particle before any pass sees inf or NaN */
  if (kdrift < n) return disph_kdk_drift_error(kd, kdrift, ddrift, vdrift, dt);
  return DISPH_OK;
}

/* The passes at the drifted positions (the ghosts' state exchanged before
 * each); with a switch, alpha over the step from the new div v and dv0, div
 * v at the start (caller order; dvs: room for it in sorted order). */
static int step_passes(disph_kdk *kd, const double *dv0, double *dvs, double dt, int rc) {
  disph_ctx *ctx = kd->ctx;
  rc = disph_exchange(ctx, DISPH_EXCHANGE_DENSITY, rc, NULL); /* the ghosts' drifted state */
  if (!rc) rc = disph_cells_build(ctx);
  if (!rc) rc = disph_density_run(ctx, 0); /* a failure restores h from the backup */
  if (!rc && kd->sw) {
    for (size_t k = 0; k < kd->n; k++) dvs[k] = dv0[ctx->order[k]];
    disph_av_switch_update(ctx, dt, dvs);
  }
  rc = disph_exchange(ctx, DISPH_EXCHANGE_FORCE, rc, NULL); /* the ghosts' density outputs */
  if (!rc) rc = disph_forces_run(ctx);
  return rc;
}

/* The closing half kicks from the records vh.  A chunk stops at its first
 * failure (disph_kdk_check), the first over all chunks is reported (the
 * state is restored from the backup either way). */
static int close_kicks(disph_kdk *kd, const double *vh, double dt) {
  disph_ctx *ctx = kd->ctx;
  const size_t n = kd->n, ns = kd->ns;
  const double hdt = 0.5 * dt;
  disph_chunk_res *cr = kd->cr;
#pragma omp parallel for num_threads(kd->nt) schedule(static)
  for (size_t c = 0; c < kd->nch; c++) {
    disph_chunk_res r = {0.0, n, 0, 0, 0.0, 0.0, n};
    const size_t k1 = disph_chunk_end(c, n);
    for (size_t k = c * DISPH_CHUNK; k < k1; k++) {
      if ((ctx->flags[k] & DISPH_FLAG_FIXED) || !ctx->active[k]) continue;
      const double *hk = vh + ns * (size_t)ctx->order[k];
      double q[DISPH_KDK_MAXQ];
      disph_kdk_kick_v(kd, k, hk + DISPH_KS_V, hdt, ctx->vel + 3 * k);
      disph_kdk_kick_q(kd, k, hk + DISPH_KS_Q, hdt, q, &r.clips, &r.added);
      disph_kdk_q_set(kd, k, q);
      const int bad = disph_kdk_check(kd, k);
      if (bad) {
        r.k = k, r.why = bad;
        break;
      }
    }
    cr[c] = r;
  }
  size_t kf = n;
  int kind = 0;
  for (size_t c = 0; c < kd->nch; c++) {
    kd->clips += cr[c].clips;
    kd->added += cr[c].added;
    if (kf == n && cr[c].k < n) kf = cr[c].k, kind = cr[c].why;
  }
  if (kf == n) return DISPH_OK;
  const double u0 = disph_kdk_bk(kd, (size_t)ctx->order[kf])[DISPH_BK_Q + DISPH_Q_U];
  return disph_kdk_check_error(kd, kf, kind, u0);
}

int disph_step_global(disph_ctx *ctx, int rc, double dt_max, double *dt_taken) {
  disph_kdk kd;
  disph_kdk_init(&kd, ctx);
  const size_t n = kd.n;
  double dt = dt_max;
  /* a failure before the step still meets the other processes at DT */
  if (!kd.cr && !rc) rc = disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory in disph_step");
  if (!rc) rc = choose_dt(&kd, dt_max, &dt);
  /* every process agrees on the step (and on stopping) */
  rc = disph_exchange(ctx, DISPH_EXCHANGE_DT, rc, &dt);
  if (!rc && !(dt > 0 && dt <= dt_max))
    rc = disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                          "the exchange function returned the time step %g (must be in (0, %g])",
                          dt, dt_max);
  /* in the context's step buffer (kept between steps): the backup, the
   * half-kicked records vh and with a switch div v (dv0, dvs) */
  double *bk = rc ? NULL : disph_ws_take(ctx, DISPH_WS_STEP, disph_step_ws_bytes(ctx));
  if (!rc && !bk) rc = disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory in disph_step");
  if (rc) {
    disph_kdk_free(&kd);
    return rc;
  }
  double *vh = bk + kd.bstride * n;
  double *dv0 = kd.sw ? vh + kd.ns * n : NULL, *dvs = dv0 ? dv0 + n : NULL;
  disph_kdk_backup(&kd, bk);
  if (kd.sw) {
#pragma omp parallel for num_threads(kd.nt) schedule(static)
    for (size_t k = 0; k < n; k++) dv0[ctx->order[k]] = ctx->divv[k];
  }
  rc = open_and_drift(&kd, vh, dt);
  rc = step_passes(&kd, dv0, dvs, dt, rc);
  if (!rc) rc = close_kicks(&kd, vh, dt);
  disph_kdk_free(&kd);
  rc = disph_exchange(ctx, DISPH_EXCHANGE_END, rc, &dt);
  if (rc)
    disph_kdk_restore(&kd);
  else
    disph_kdk_commit(&kd, dt, 1, (long)(n - ctx->nghost), dt_taken);
  return rc;
}
