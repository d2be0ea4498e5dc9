/* scheme_weighted.h -- what the formulations with an evolved volume weight
 * share (GDISPH's Z, DISPH_EOS's Y; internal, included by their files).
 *
 * Hopkins (2013) Lagrangian SPH with the volume weight x:
 *   y_i = sum_j x_j W(r_ij, h_i),  dV_i = x_i / y_i,  rho_i = m_i / dV_i,
 *   P_i = P_EOS(rho_i, u_i)
 *   m_i dv_i/dt = - sum_j x_i x_j ( P_i f_i / y_i^2 grad_i W(h_i) + P_j f_j / y_j^2 grad_i W(h_j) )
 *   m_i du_i/dt =   sum_j x_i x_j P_i f_i / y_i^2 v_ij . grad_i W(h_i)        (+ AV)
 * which conserves momentum and the energy sum (m v^2/2 + m u) for any x.
 * In the shared force loop's factored form:
 *   A = x P f / (m y^2) = (P/rho) f / y,  B = x,  C = x / m,  D = m (P/rho) f / y.
 * The weight x = (P + P_REF)^zeta dV is evolved, not solved (a lagged or iterated closure x <- (P(rho(x)) + P_REF)^zeta dV(x)
 * multiplies a particle-scale error of x by about zeta K / (P + P_REF) - 1
 * per evaluation, K = rho dP/drho, and diverges for a stiff EOS):
 *   d ln x = zeta [eu d ln u - ev d ln dV] + d ln dV,
 *   eu = u (dP/du)_rho / (P + P_REF),  ev = rho (dP/drho)_u / (P + P_REF)
 * (the ideal gas: eu = ev = 1, so d ln x = zeta d ln u + (1 - zeta) d ln dV),
 * with d ln dV/dt = f div v = -(du/dt)_hydro rho / P from the force pass. */
#ifndef DISPH_SCHEME_WEIGHTED_H
#define DISPH_SCHEME_WEIGHTED_H

#include <math.h>

#include "core/disph_internal.h"

static inline void weighted_weights(const disph_ctx *ctx, double *w) {
  for (size_t k = 0; k < ctx->n; k++) w[k] = ctx->Z[k];
}

static inline void weighted_finalise_density(disph_ctx *ctx, size_t k) {
  ctx->rho[k] = ctx->mass[k] * ctx->S[k] / ctx->Z[k]; /* m / dV */
}

static inline void weighted_force_coeffs(const disph_ctx *ctx, size_t k, disph_coeffs *c) {
  const double f = ctx->f ? ctx->f[k] : 1.0; /* absent where it is 1 (fields.h) */
  const double pr = ctx->prho[k];
  const double y = ctx->S[k], Z = ctx->Z[k], m = ctx->mass[k];
  c->A = pr * f / y;
  c->B = Z;
  c->C = Z / m;
  c->D = m * pr * f / y;
}

/* the field Q = rho u (ideal gas: P / (g-1)) = U y / x */
static inline double weighted_q_per_S(const disph_ctx *ctx, size_t k) {
  return ctx->mass[k] * ctx->u[k] / ctx->Z[k];
}

/* d ln dV/dt = f div v = -duh / (P/rho), for the weight update.  duh carries
 * the factor P/rho, so at a pressure floored to 0 the volume rate is not
 * known from it: the weight then keeps its volume part (0, not 0/0). */
static inline void weighted_end_forces(disph_ctx *ctx, size_t k, double duh) {
  ctx->dlnz[k] = ctx->prho[k] != 0 ? -duh / ctx->prho[k] : 0.0;
}

/* The volume part of the weight changes by at most a factor e^C_ENERGY per step. */
static inline double weighted_weight_dt(const disph_ctx *ctx, size_t k, double ce, double zeta) {
  if (ctx->dlnz[k] == 0) return INFINITY;
  return ce / (fabs(1.0 - zeta * ctx->ev[k]) * fabs(ctx->dlnz[k]) + 1e-300);
}

/* x over a kick from u_old to u_new of length t (the u part exactly). */
static inline double weighted_kick(const disph_ctx *ctx, size_t k, double x, double u_old,
                                   double u_new, double t, double zeta) {
  return x * pow(u_new / u_old, zeta * ctx->eu[k]) *
         exp((1.0 - zeta * ctx->ev[k]) * ctx->dlnz[k] * t);
}

/* x for the current parameters.  If the caller has not set it
 * (DISPH_FIELD_Z), one SSPH pass gives the volume m/rho and the EOS pressure
 * there, x = (P + P_REF)^zeta m / rho; for the ideal gas with P_REF = 0 the
 * same as ((g - 1) m u)^zeta (m / rho)^(1 - zeta).  The scene's own density,
 * where known, is the better start (the Python scenes set it). */
static inline int weighted_prepare(disph_ctx *ctx, double zeta, const char *name) {
  int rc = disph_eos_check(ctx, 0, name);
  if (rc || ctx->z_set) return rc;
  if (ctx->nactive)
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE,
                            "%s with an active subset needs z for every particle: set "
                            "DISPH_FIELD_Z first",
                            name);
  rc = disph_density_pass(ctx, &disph_scheme_ssph);
  if (rc) return rc;
  const double g = ctx->param[DISPH_PARAM_GAMMA], pref = ctx->param[DISPH_PARAM_P_REF];
  if (pref == 0 && disph_eos_all_ideal(ctx)) {
    for (size_t k = 0; k < ctx->n; k++) {
      const double m = ctx->mass[k];
      ctx->Z[k] = pow((g - 1.0) * m * ctx->u[k], zeta) * pow(m / ctx->rho[k], 1.0 - zeta);
    }
  } else {
    for (size_t k = 0; k < ctx->n; k++) {
      const double x = ctx->P[k] + pref;
      if (!(x > 0))
        return disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                                "particle %d starts with P + P_REF = %g <= 0 (material %d): "
                                "%s needs P_FLOOR > -P_REF",
                                ctx->order[k], x, ctx->mat[k], name);
      ctx->Z[k] = pow(x, zeta) * ctx->mass[k] / ctx->rho[k];
    }
  }
  ctx->z_set = 1;
  return DISPH_OK;
}

#endif
