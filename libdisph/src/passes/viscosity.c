/* viscosity.c -- the per-particle viscosity switches (DISPH_PARAM_AV_SWITCH).
 *
 * Morris & Monaghan (1997, J. Comput. Phys. 136, 41): alpha relaxes to
 * AV_ALPHA_MIN on tau = 2h / (l c) and is driven towards AV_ALPHA_MAX by
 * compression, S = max(-div v, 0); integrated implicitly over the step
 * (unconditionally stable):
 *   alpha <- (alpha + dt amin / tau + S dt amax) / (1 + dt / tau + S dt).
 * Cullen & Dehnen (2010, MNRAS 408, 669): the shock indicator is the rate at
 * which the flow starts converging, A = xi max(-d(div v)/dt, 0), taken as the
 * change of div v over the step; alpha jumps up to
 *   alpha_loc = amax H^2 A / (v_sig^2 + H^2 A),  H = 2h,
 * and otherwise decays to it, alpha_loc + (alpha - alpha_loc) exp(-dt / tau),
 * tau = H / (l v_sig).  The limiter
 *   xi = |2 (1 - R)^4 div v|^2 / (|2 (1 - R)^4 div v|^2 + tr(S S^T))
 * (S the traceless symmetric part of grad v, R the mass-weighted mean sign
 * of the neighbours' div v from the previous pass) switches the indicator off
 * in shear flows, where div v is only noise next to the shear.
 * Both run after a step's density pass (div v at the new positions) and
 * before its forces, so that a particle entering a shock is viscous at once. */
#include <math.h>

#include "core/disph_internal.h"

/* alpha starts at AV_ALPHA (MORRIS, which raises alpha only on the
 * compression time scale) or AV_ALPHA_MIN (CULLEN, which raises it within one
 * step where the flow starts converging), unless the caller has set it. */
void disph_av_switch_start(disph_ctx *ctx) {
  const int sw = disph_ctx_ipar(ctx, DISPH_PARAM_AV_SWITCH);
  if (ctx->alpha_set || sw == DISPH_AV_SWITCH_NONE) return;
  const double a0 = ctx->param[sw == DISPH_AV_SWITCH_MORRIS ? DISPH_PARAM_AV_ALPHA
                                                             : DISPH_PARAM_AV_ALPHA_MIN];
  for (size_t k = 0; k < ctx->n; k++) ctx->alpha[k] = a0;
  disph_validate(ctx, DISPH_STALE_ALPHA);
}

static void update(disph_ctx *ctx, double dt1, const double *dts, const double *divv_old);

void disph_av_switch_update(disph_ctx *ctx, double dt, const double *divv_old) {
  update(ctx, dt, NULL, divv_old);
}

void disph_av_switch_update_each(disph_ctx *ctx, const double *dt, const double *divv_old) {
  update(ctx, 0.0, dt, divv_old);
}

static void update(disph_ctx *ctx, double dt1, const double *dts, const double *divv_old) {
  const int sw = disph_ctx_ipar(ctx, DISPH_PARAM_AV_SWITCH);
  if (sw == DISPH_AV_SWITCH_NONE) return;
  const double amin = ctx->param[DISPH_PARAM_AV_ALPHA_MIN], amax = ctx->param[DISPH_PARAM_AV_ALPHA_MAX];
  double l = ctx->param[DISPH_PARAM_AV_DECAY];
  if (!(l > 0)) l = sw == DISPH_AV_SWITCH_MORRIS ? 0.2 : 0.1;
  const size_t n = ctx->n;
  const int nt = DISPH_PAR_THREADS(ctx, n);
  (void)nt;
#pragma omp parallel for num_threads(nt) schedule(static)
  for (size_t k = 0; k < n; k++) {
    if (!ctx->active[k] || (ctx->flags[k] & DISPH_FLAG_FIXED)) continue;
    const double dt = dts ? dts[k] : dt1;
    const double H = 2.0 * ctx->h[k], dv = ctx->divv[k];
    double a = ctx->alpha[k];
    if (sw == DISPH_AV_SWITCH_MORRIS) {
      const double c = ctx->cs[k] > 0 ? ctx->cs[k] : 1e-300;
      const double itau = l * c / H, S = dv < 0 ? -dv : 0.0;
      a = (a + dt * amin * itau + S * dt * amax) / (1.0 + dt * itau + S * dt);
    } else {
      const double vs = ctx->vsig[k] > 0 ? ctx->vsig[k] : 2.0 * ctx->cs[k];
      const double r1 = 1.0 - ctx->Rdiv[k], r4 = r1 * r1 * r1 * r1;
      const double q = 2.0 * r4 * dv, q2 = q * q;
      const double xi = q2 + ctx->shear2[k] > 0 ? q2 / (q2 + ctx->shear2[k]) : 0.0;
      const double ddv = (dv - divv_old[k]) / dt;
      const double A = xi * (ddv < 0 ? -ddv : 0.0);
      const double aloc = amax * H * H * A / (vs * vs + H * H * A);
      if (a < aloc) a = aloc;
      else a = aloc + (a - aloc) * exp(-dt * l * vs / H);
    }
    if (a < amin) a = amin;
    if (a > amax) a = amax;
    ctx->alpha[k] = a;
  }
}
