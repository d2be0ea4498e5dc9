/* api.c -- the compute calls, disph_step (which dispatches to an integrator)
 * and run statistics. */
#include <math.h>

#include "core/disph_internal.h"
#include "integrators/kdk.h"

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
    disph_invalidate(ctx, DISPH_STALE_DENSITY);
  }
  /* the optional arrays (fields.h) that the parameters now call for */
  return disph_fields_ensure(ctx);
}

DISPH_API int disph_compute_density(disph_ctx *ctx) {
  int rc = check_ready(ctx);
  if (rc) return rc;
  const double t0 = disph_wall_seconds();
  rc = disph_density_run(ctx, disph_step_ws_bytes(ctx));
  ctx->lib_seconds += disph_wall_seconds() - t0;
  if (rc) return rc;
  disph_validate(ctx, DISPH_STALE_DENSITY);
  disph_invalidate(ctx, DISPH_STALE_FORCES);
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
  disph_validate(ctx, DISPH_STALE_FORCES);
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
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
  /* the integrators (integrators/): global.c and timebins.c, on the KDK core */
  return disph_kdk_run(ctx, individual ? disph_step_individual : disph_step_global, dt_max,
                       dt_taken);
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
