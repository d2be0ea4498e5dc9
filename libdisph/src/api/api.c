/* api.c -- the compute calls, the leapfrog integrator and run statistics. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/disph_internal.h"
#include "integrators/integrate.h"

static int check_ready(disph_ctx *ctx) {
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  if (ctx->n == 0)
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE, "no particles: call disph_set_particles first");
  if (disph_ctx_ipar(ctx, DISPH_PARAM_DIM) != ctx->dim)
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE,
                            "dim changed since disph_set_particles: set the particles again");
  for (int d = 0; d < ctx->dim; d++) {
    const int per = disph_ctx_ipar(ctx, DISPH_PARAM_PERIODIC_X + d);
    const double lo = ctx->param[DISPH_PARAM_BOX_MIN_X + d];
    const double len = ctx->param[DISPH_PARAM_BOX_MAX_X + d] - lo;
    if (per != ctx->periodic[d] || (per && (lo != ctx->box_lo[d] || len != ctx->box_len[d])))
      return disph_ctx_seterr(ctx, DISPH_ERR_STATE,
                              "box or periodicity changed since disph_set_particles: set the "
                              "particles again");
  }
  if (!disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME)))
    return disph_ctx_seterr(ctx, DISPH_ERR_PARAM, "unknown scheme");
  if (ctx->tree_stale) { /* an earlier rebuild ran out of memory */
    const int rc = disph_cells_build(ctx);
    if (rc) return rc;
    ctx->have_density = ctx->have_forces = 0;
  }
  /* the optional arrays (fields.h) that the parameters now call for */
  return disph_fields_ensure(ctx);
}

DISPH_API int disph_compute_density(disph_ctx *ctx) {
  int rc = check_ready(ctx);
  if (rc) return rc;
  const double t0 = disph_wall_seconds();
  rc = disph_density_run(ctx, 1);
  ctx->lib_seconds += disph_wall_seconds() - t0;
  if (rc) return rc;
  ctx->have_density = 1;
  ctx->have_forces = 0;
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

DISPH_API int disph_compute_forces(disph_ctx *ctx) {
  int rc = check_ready(ctx);
  if (rc) return rc;
  if (!ctx->have_density)
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE,
                            "no density for the current particles and parameters: call "
                            "disph_compute_density first");
  const double t0 = disph_wall_seconds();
  rc = disph_forces_run(ctx);
  ctx->lib_seconds += disph_wall_seconds() - t0;
  if (rc) return rc;
  ctx->have_forces = 1;
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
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

/* The size of disph_step's work buffer (DISPH_WS_STEP): the backup of pos,
 * vel, u, h (and Z, and alpha with a viscosity switch) in the caller's order,
 * the half-kicked v, u (and Z), and with a switch div v twice. */
static size_t step_ws_doubles(const disph_ctx *ctx, size_t *NBp, size_t *NVp) {
  const disph_scheme_def *sch = disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME));
  const int gd = sch && sch->kick_weight != NULL; /* the scheme evolves its weight Z */
  const int sw = disph_ctx_ipar(ctx, DISPH_PARAM_AV_SWITCH) != DISPH_AV_SWITCH_NONE;
  const size_t NB = gd ? 9 : 8, NV = gd ? 5 : 4;
  if (NBp) *NBp = NB;
  if (NVp) *NVp = NV;
  return NB + (sw ? 1 : 0) + NV + (sw ? 2 : 0);
}
size_t disph_step_ws_bytes(const disph_ctx *ctx) {
  return step_ws_doubles(ctx, NULL, NULL) * ctx->n * sizeof(double);
}

DISPH_API int disph_step(disph_ctx *ctx, double dt_max, double *dt_taken) {
  int rc = check_ready(ctx);
  if (rc) return rc;
  if (!(dt_max > 0))
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "dt_max = %g must be > 0", dt_max);
  if (ctx->nactive && ctx->nactive != ctx->n - ctx->nghost)
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE,
                            "disph_step advances every particle: clear the active list first");
  const int individual = disph_ctx_ipar(ctx, DISPH_PARAM_TIMESTEPS) == DISPH_TIMESTEPS_INDIVIDUAL;
  if (individual && (ctx->nghost || ctx->xfn))
    return disph_ctx_seterr(ctx, DISPH_ERR_UNSUPPORTED,
                            "individual time steps with ghosts or an exchange function: the "
                            "ghosts would need an exchange per substep; use "
                            "DISPH_TIMESTEPS_GLOBAL");
  const double t0 = disph_wall_seconds();
  if (!ctx->have_forces && !ctx->xfn) {
    if (!ctx->have_density && (rc = disph_density_run(ctx, 1))) goto out;
    ctx->have_density = 1;
    if ((rc = disph_forces_run(ctx))) goto out;
    ctx->have_forces = 1;
  } else if (!ctx->have_forces) { /* the opening passes, with the ghosts exchanged */
    if (!ctx->have_density) {
      rc = disph_exchange(ctx, DISPH_EXCHANGE_DENSITY, DISPH_OK, NULL);
      if (!rc) rc = disph_cells_build(ctx);
      if (!rc) rc = disph_density_run(ctx, 1);
      ctx->have_density = !rc;
    }
    rc = disph_exchange(ctx, DISPH_EXCHANGE_FORCE, rc, NULL);
    if (!rc) rc = disph_forces_run(ctx);
    ctx->have_forces = !rc;
  }
  if (individual) {
    rc = disph_step_individual(ctx, dt_max, dt_taken);
    goto out;
  }
  const size_t n = ctx->n;
  const int dim = ctx->dim;
  const double ufl = ctx->param[DISPH_PARAM_U_FLOOR];
  const disph_scheme_def *sch = disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME));
  const int gd = sch->kick_weight != NULL; /* the scheme evolves its weight Z */
  /* backup: pos, vel, u, h (and Z); half step: v, u (and Z) */
  size_t NB, NV;
  const size_t nws = step_ws_doubles(ctx, &NB, &NV);
  double dt = dt_max;
  size_t kmin = n; /* the particle that sets dt, and by which criterion */
  int why = 0;
  const char *const WHY[4] = {"Courant CFL 2h/vsig", "acceleration C_FORCE sqrt(2h/|a|)",
                              "energy C_ENERGY u/|du/dt|",
                              gd ? sch->weight_dt_name : ""};
  /* The per-particle work of the step runs in parallel over fixed chunks of
   * DISPH_CHUNK particles whose results are combined in chunk order, so
   * that every outcome (the particle that sets dt, the first failure, the
   * clipped energy's sum) is the same for any thread count. */
  const size_t nch = disph_nchunks(n);
  const int nt = DISPH_PAR_THREADS(ctx, n);
  (void)nt; /* unused without OpenMP */
  disph_chunk_res *cr = disph_malloc((nch ? nch : 1) * sizeof *cr);
  /* a failure here still meets the other processes at DT (no goto) */
  if (!cr && !rc) rc = disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory in disph_step");
  if (!rc) {
#pragma omp parallel for num_threads(nt) schedule(static)
    for (size_t c = 0; c < nch; c++) {
      disph_chunk_res r = {dt_max, n, 0, 0, 0.0};
      const size_t k1 = disph_chunk_end(c, n);
      for (size_t k = c * DISPH_CHUNK; k < k1; k++) {
        if ((ctx->flags[k] & DISPH_FLAG_FIXED) || !ctx->active[k]) continue; /* fixed or ghost */
        int w;
        const double d = disph_particle_dt(ctx, sch, k, &w);
        if (d < r.x || !(d == d)) r.x = d, r.k = k, r.why = w;
      }
      cr[c] = r;
    }
    /* the serial rule (the first smallest, the last NaN) over the chunks */
    for (size_t c = 0; c < nch; c++)
      if (cr[c].x < dt || !(cr[c].x == cr[c].x)) dt = cr[c].x, kmin = cr[c].k, why = cr[c].why;
  }
  if (rc) {
    /* the opening passes failed: the other processes still meet us at DT */
  } else if (!(dt > 0) || !isfinite(dt)) {
    if (kmin < n)
      rc = disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                            "time step %g is not positive: particle %d (u = %g, du/dt = %g, "
                            "h = %g, vsig = %g) by the %s criterion",
                            dt, ctx->order[kmin], ctx->u[kmin], ctx->dudt[kmin], ctx->h[kmin],
                            ctx->vsig[kmin], WHY[why]);
    else
      rc = disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL, "time step %g is not positive", dt);
  }
  if (!rc) { /* the stall detector */
    const double dmin = ctx->param[DISPH_PARAM_DT_MIN], frac = ctx->param[DISPH_PARAM_DT_STALL];
    const int below_min = dt < dmin, stalled = frac > 0 && dt < frac * ctx->dt_largest;
    if ((below_min || stalled) && kmin < n) {
      char nb[200];
      describe_neighbours(ctx, kmin, nb, sizeof nb);
      const int clipped = why == 2 && ctx->u_clips > 0;
      rc = disph_ctx_seterr(
          ctx, DISPH_ERR_NONPHYSICAL,
          "time step %.3g is below %s %.3g%s: particle %d (u = %.3g, du/dt = %.3g, h = %.3g, "
          "vsig = %.3g, rho = %.3g) by the %s criterion%s; %s",
          dt, below_min ? "DT_MIN" : "DT_STALL times the run's largest step",
          below_min ? dmin : frac * ctx->dt_largest, below_min ? "" : "",
          ctx->order[kmin], ctx->u[kmin], ctx->dudt[kmin], ctx->h[kmin], ctx->vsig[kmin],
          ctx->rho[kmin], WHY[why],
          clipped ? " (u collapsing: kicks were clipped, see DISPH_STAT_U_CLIPS)" : "", nb);
    }
  }
  /* every process agrees on the step (and on stopping) */
  if ((rc = disph_exchange(ctx, DISPH_EXCHANGE_DT, rc, &dt))) {
    free(cr);
    goto out;
  }
  if (!(dt > 0 && dt <= dt_max)) {
    free(cr);
    rc = disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                          "the exchange function returned the time step %g (must be in (0, %g])",
                          dt, dt_max);
    goto out;
  }
  /* Keep the state in the caller's order so a failure can restore it; the
   * half-kicked v and u (vh) are kept in the caller's order too, so that they
   * follow the particles through the re-sort. */
  const int sw = disph_ctx_ipar(ctx, DISPH_PARAM_AV_SWITCH) != DISPH_AV_SWITCH_NONE;
  /* with a viscosity switch also alpha and div v (caller order), and room
   * for div v in sorted order */
  /* in the context's step buffer (kept between steps): bk, vh, dv0, al0 */
  const size_t nbk = NB + (sw ? 1 : 0);
  double *bk = disph_ws_take(ctx, DISPH_WS_STEP, nws * n * sizeof *bk);
  if (!bk) {
    free(cr);
    rc = disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory in disph_step");
    goto out;
  }
  double *vh = bk + nbk * n;
  double *dv0 = sw ? vh + NV * n : NULL, *al0 = dv0 ? dv0 + n : NULL;
#pragma omp parallel for num_threads(nt) schedule(static)
  for (size_t k = 0; k < n; k++) {
    const size_t i = (size_t)ctx->order[k];
    for (int d = 0; d < 3; d++) bk[NB * i + d] = ctx->pos[3 * k + d], bk[NB * i + 3 + d] = ctx->vel[3 * k + d];
    bk[NB * i + 6] = ctx->u[k];
    bk[NB * i + 7] = ctx->h[k];
    if (gd) bk[NB * i + 8] = ctx->Z[k];
    if (sw) dv0[i] = ctx->divv[k], al0[i] = ctx->alpha[k];
  }
  long clips = ctx->u_clips;
  double added = ctx->e_clipped;
  const double hdt = 0.5 * dt;
  size_t kdrift = n; /* the first particle that drifts to a non-finite position */
  int ddrift = 0;
  double vdrift = 0;
#pragma omp parallel for num_threads(nt) schedule(static)
  for (size_t c = 0; c < nch; c++) {
    disph_chunk_res r = {0.0, n, 0, 0, 0.0};
    const size_t k1 = disph_chunk_end(c, n);
    for (size_t k = c * DISPH_CHUNK; k < k1; k++) {
      if ((ctx->flags[k] & DISPH_FLAG_FIXED) || !ctx->active[k]) continue; /* no kick, no drift */
      double *x = ctx->pos + 3 * k, *v = ctx->vel + 3 * k, *hk = vh + NV * (size_t)ctx->order[k];
      const double *a = ctx->acc + 3 * k;
      for (int d = 0; d < dim; d++) {
        hk[d] = v[d] + a[d] * hdt;
        x[d] += hk[d] * dt;
        if (ctx->periodic[d]) x[d] = disph_wrap(x[d], ctx->box_lo[d], ctx->box_len[d]);
        if (!isfinite(x[d]) && r.k == n) r.k = k, r.why = d, r.x = hk[d];
        v[d] += a[d] * dt; /* predicted velocity for the force evaluation */
      }
      double dummy = 0; /* the predictor's clip is not energy the run keeps */
      hk[3] = disph_kick_u(ctx->u[k], ctx->dudt[k], hdt, ufl, &r.clips, ctx->mass[k], &r.added);
      ctx->u[k] = disph_kick_u(ctx->u[k], ctx->dudt[k], dt, ufl, &r.clips, ctx->mass[k], &dummy);
      if (gd) {
        const double u0 = bk[NB * (size_t)ctx->order[k] + 6], z0 = ctx->Z[k];
        hk[4] = sch->kick_weight(ctx, k, z0, u0, hk[3], hdt);
        ctx->Z[k] = sch->kick_weight(ctx, k, z0, u0, ctx->u[k], dt); /* predicted */
      }
    }
    cr[c] = r;
  }
  for (size_t c = 0; c < nch; c++) {
    clips += cr[c].clips;
    added += cr[c].added;
    if (kdrift == n && cr[c].k < n) kdrift = cr[c].k, ddrift = cr[c].why, vdrift = cr[c].x;
  }
  /* v dt beyond the double range (|v| ~ 1e300 with a long step; found by
   * tests/fuzz): stop with the particle, before any pass sees inf or NaN */
  if (kdrift < n)
    rc = disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                          "particle %d drifts to a non-finite position (axis %c: v = %g over dt = "
                          "%g overflows the double range)",
                          ctx->order[kdrift], "xyz"[ddrift], vdrift, dt);
  rc = disph_exchange(ctx, DISPH_EXCHANGE_DENSITY, rc, NULL); /* the ghosts' drifted state */
  if (!rc) rc = disph_cells_build(ctx);
  if (!rc) rc = disph_density_run(ctx, 0); /* a failure restores h from bk */
  if (!rc && sw) { /* alpha over the step, from the new div v (sorted order again) */
    for (size_t k = 0; k < n; k++) bk[NB * n + k] = dv0[ctx->order[k]];
    disph_av_switch_update(ctx, dt, bk + NB * n);
  }
  rc = disph_exchange(ctx, DISPH_EXCHANGE_FORCE, rc, NULL); /* the ghosts' density outputs */
  if (!rc) rc = disph_forces_run(ctx);
  if (!rc) {
    /* closing kicks; a chunk stops at its first failure (1: u collapsed,
     * 2: non-finite), the first over all chunks is reported (the state is
     * restored from the backup either way) */
#pragma omp parallel for num_threads(nt) schedule(static)
    for (size_t c = 0; c < nch; c++) {
      disph_chunk_res r = {0.0, n, 0, 0, 0.0};
      const size_t k1 = disph_chunk_end(c, n);
      for (size_t k = c * DISPH_CHUNK; k < k1; k++) {
        const size_t i = (size_t)ctx->order[k];
        if ((ctx->flags[k] & DISPH_FLAG_FIXED) || !ctx->active[k]) continue;
        double *v = ctx->vel + 3 * k;
        const double *a = ctx->acc + 3 * k;
        for (int d = 0; d < dim; d++) v[d] = vh[NV * i + d] + a[d] * hdt;
        ctx->u[k] = disph_kick_u(vh[NV * i + 3], ctx->dudt[k], hdt, ufl, &r.clips, ctx->mass[k],
                                 &r.added);
        if (gd) ctx->Z[k] = sch->kick_weight(ctx, k, vh[NV * i + 4], vh[NV * i + 3], ctx->u[k], hdt);
        if (ctx->u[k] < DISPH_U_COLLAPSE) { /* before q/u or m u leave the double range */
          r.k = k, r.why = 1;
          break;
        }
        if (!isfinite(ctx->u[k]) || (gd && !(ctx->Z[k] > 0 && isfinite(ctx->Z[k]))) ||
            !isfinite(v[0]) || !isfinite(v[1]) || !isfinite(v[2])) {
          r.k = k, r.why = 2;
          break;
        }
      }
      cr[c] = r;
    }
    size_t kf = n;
    int kind = 0;
    for (size_t c = 0; c < nch; c++) {
      clips += cr[c].clips;
      added += cr[c].added;
      if (kf == n && cr[c].k < n) kf = cr[c].k, kind = cr[c].why;
    }
    if (kf < n) {
      const size_t i = (size_t)ctx->order[kf];
      if (kind == 1)
        rc = disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                              "u of particle %zu collapsed to %g (from %g at the step's start, "
                              "du/dt = %g): a particle cooling without bound; grad-h terms, "
                              "zeta < 1 (gdisph) or U_FLOOR stop it",
                              i, ctx->u[kf], bk[NB * i + 6], ctx->dudt[kf]);
      else
        rc = disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                              "particle %zu has a non-finite velocity or energy after the step", i);
    }
  }
  free(cr);
  rc = disph_exchange(ctx, DISPH_EXCHANGE_END, rc, &dt);
  if (rc) { /* restore the state before the step */
    for (size_t k = 0; k < n; k++) {
      const size_t i = (size_t)ctx->order[k];
      for (int d = 0; d < 3; d++) ctx->pos[3 * k + d] = bk[NB * i + d], ctx->vel[3 * k + d] = bk[NB * i + 3 + d];
      ctx->u[k] = bk[NB * i + 6];
      ctx->h[k] = bk[NB * i + 7];
      if (gd) ctx->Z[k] = bk[NB * i + 8];
      if (sw) ctx->alpha[k] = al0[i];
    }
    char msg[DISPH_ERRLEN];
    memcpy(msg, ctx->err, sizeof msg);
    disph_cells_build(ctx); /* same positions as before: cannot need more memory than then */
    memcpy(ctx->err, msg, sizeof msg);
    ctx->have_density = ctx->have_forces = 0;
  } else {
    ctx->u_clips = clips;
    ctx->e_clipped = added;
    if (dt > ctx->dt_largest) ctx->dt_largest = dt;
    ctx->time += dt;
    ctx->steps++;
    ctx->last_dt = dt;
    ctx->substeps = 1, ctx->updates = (long)(n - ctx->nghost);
    if (dt_taken) *dt_taken = dt;
    ctx->have_density = ctx->have_forces = 1;
  }
out:
  ctx->lib_seconds += disph_wall_seconds() - t0;
  if (!rc) disph_ctx_clear_error(ctx);
  return rc;
}

DISPH_API int disph_set_stat(disph_ctx *ctx, int stat, double value) {
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  if (stat == DISPH_STAT_TIME) {
    if (!isfinite(value))
      return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "time = %g must be finite", value);
    ctx->time = value;
  } else if (stat == DISPH_STAT_STEPS) {
    if (!(value >= 0 && value == floor(value) && value < 9.007199254740992e15))
      return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG,
                              "steps = %g must be a whole number >= 0", value);
    ctx->steps = (long)value;
  } else if (stat == DISPH_STAT_LAST_DT) {
    if (!(value >= 0 && isfinite(value)))
      return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "last_dt = %g must be >= 0", value);
    ctx->last_dt = value;
  } else {
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG,
                            "statistic %d cannot be set (only TIME, STEPS and LAST_DT)", stat);
  }
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

DISPH_API int disph_get_stat(const disph_ctx *ctx_c, int stat, double *value) {
  disph_ctx *ctx = (disph_ctx *)ctx_c; /* only the error message is written */
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  if (!value) return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "value is NULL");
  double s = 0, m3[3] = {0, 0, 0};
  const size_t n = ctx->n;
  switch (stat) {
  case DISPH_STAT_TIME: s = ctx->time; break;
  case DISPH_STAT_STEPS: s = (double)ctx->steps; break;
  case DISPH_STAT_LIB_SECONDS: s = ctx->lib_seconds; break;
  case DISPH_STAT_LAST_DT: s = ctx->last_dt; break;
  case DISPH_STAT_N: s = (double)(n - ctx->nghost); break;
  case DISPH_STAT_H_ITER_MAX: s = ctx->h_iter_max; break;
  case DISPH_STAT_U_CLIPS: s = (double)ctx->u_clips; break;
  case DISPH_STAT_P_FLOORED: s = (double)ctx->p_floored; break;
  case DISPH_STAT_E_CLIPPED: s = ctx->e_clipped; break;
  case DISPH_STAT_SUBSTEPS: s = (double)ctx->substeps; break;
  case DISPH_STAT_UPDATES: s = (double)ctx->updates; break;
  case DISPH_STAT_EKIN:
    for (size_t k = 0; k < n; k++) {
      if (disph_is_ghost(ctx, k)) continue;
      const double *v = ctx->vel + 3 * k;
      s += 0.5 * ctx->mass[k] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }
    break;
  case DISPH_STAT_ETHERM:
    for (size_t k = 0; k < n; k++)
      if (!disph_is_ghost(ctx, k)) s += ctx->mass[k] * ctx->u[k];
    break;
  case DISPH_STAT_MASS:
    for (size_t k = 0; k < n; k++)
      if (!disph_is_ghost(ctx, k)) s += ctx->mass[k];
    break;
  case DISPH_STAT_MOM_X:
  case DISPH_STAT_MOM_Y:
  case DISPH_STAT_MOM_Z:
    for (size_t k = 0; k < n; k++)
      for (int d = 0; d < 3 && !disph_is_ghost(ctx, k); d++) m3[d] += ctx->mass[k] * ctx->vel[3 * k + d];
    s = m3[stat - DISPH_STAT_MOM_X];
    break;
  case DISPH_STAT_EPOT_EXT:
    for (size_t k = 0; k < n; k++)
      for (int d = 0; d < 3 && !disph_is_ghost(ctx, k); d++)
        s -= ctx->mass[k] * ctx->param[DISPH_PARAM_EXT_ACC_X + d] * ctx->pos[3 * k + d];
    break;
  default: return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "unknown statistic id %d", stat);
  }
  /* A sum over a valid state can still overflow (|v| or m u near 1e154 ..
   * 1e308; found by tests/fuzz): never DISPH_OK with inf or NaN. */
  if (!isfinite(s)) {
    static const char *const NAME[] = {"time", "steps", "lib_seconds", "ekin", "etherm",
                                       "mom_x", "mom_y", "mom_z", "mass", "last_dt", "n",
                                       "h_iter_max", "epot_ext", "u_clips", "p_floored",
                                       "e_clipped"};
    return disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                            "statistic %d (%s) = %g: the sum overflows the double range", stat,
                            stat >= 0 && stat < (int)(sizeof NAME / sizeof NAME[0]) ? NAME[stat] : "?",
                            s);
  }
  *value = s;
  return DISPH_OK;
}
