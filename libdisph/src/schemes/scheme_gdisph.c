/* scheme_gdisph.c -- generalised DISPH (Saitoh & Makino 2013 sect. 3; Z
 * evolved in time), 0 < zeta <= 1, and its preset DISPH_EOS (zeta = 1).
 *
 * Hopkins (2013) Lagrangian SPH with the volume weight x = Z:
 *   y_i = sum_j x_j W(r_ij, h_i),  dV_i = x_i / y_i,  rho_i = m_i / dV_i,
 *   P_i = P_EOS(rho_i, u_i)                                          (any EOS)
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
 * with d ln dV/dt = f div v = -(du/dt)_hydro rho / P from the force pass.
 * P is taken from the EOS at m/dV, not as y^(1/zeta) - P_REF: the latter
 * amplifies every error of y by 1/zeta, and its fixed point Z <- (P(Z) +
 * P_REF)^zeta dV(Z) diverges at strong jumps (measured on the Sedov blast).
 * zeta = 1 with Z = (gamma - 1) m u is DISPH exactly; zeta = 1/gamma keeps
 * Z = P^(1/gamma) dV constant in adiabatic flow of an ideal gas
 * (pressure-entropy SPH).  The density reported and used by the viscosity is
 * rho_i = m_i / dV_i.
 *
 * DISPH_EOS, DISPH for a general equation of state (Hosono, Saitoh & Makino
 * 2013, PASJ 65, 108), is this formulation with zeta fixed at 1: the
 * pressure-weighted volume element Y = (P + P_REF) dV, y = sum_j Y_j W,
 * rho = m y / Y, P = P_EOS(rho, u) (for an ideal gas with P_REF = 0,
 * Y = (gamma-1) m u and y = P: DISPH), with Y integrated in time,
 * d ln Y = eu d ln u + (1 - ev) d ln dV, exact for the ideal gas (Y stays
 * (gamma-1) m u to rounding).  Its hooks are GDISPH's with the constant 1
 * for zeta, so its results are GDISPH's at DISPH_PARAM_ZETA = 1 bit for bit
 * (tests/c/test_schemes.c); DISPH_PARAM_ZETA does not enter it.  The lagged
 * closure Y <- (P_EOS(m y / Y_old) + P_REF) m / rho multiplies a particle-
 * scale error of Y by about K / (P + P_REF) - 1 per evaluation (K = rho
 * P_rho: 20-1000 for rock near zero pressure), so it is not used.  P_REF
 * (> 0 for stiff materials, e.g. of the order of Tillotson's A) keeps
 * K / (P + P_REF) moderate and Y > 0 under tension; pressures below P_FLOOR
 * are raised to it and counted (DISPH_STAT_P_FLOORED); P + P_REF <= 0 is an
 * error naming the particle.  No artificial conduction. */
#include <math.h>

#include "core/disph_internal.h"

static void weighted_weights(const disph_ctx *ctx, double *w) {
  for (size_t k = 0; k < ctx->n; k++) w[k] = ctx->Z[k];
}

static void weighted_finalise_density(disph_ctx *ctx, size_t k) {
  ctx->rho[k] = ctx->mass[k] * ctx->S[k] / ctx->Z[k]; /* m / dV */
}

static void weighted_force_coeffs(const disph_ctx *ctx, size_t k, disph_coeffs *c) {
  const double f = ctx->f ? ctx->f[k] : 1.0; /* absent where it is 1 (fields.h) */
  const double pr = ctx->prho[k];
  const double y = ctx->S[k], Z = ctx->Z[k], m = ctx->mass[k];
  c->A = pr * f / y;
  c->B = Z;
  c->C = Z / m;
  c->D = m * pr * f / y;
}

/* the field Q = rho u (ideal gas: P / (g-1)) = U y / x */
static double weighted_q_per_S(const disph_ctx *ctx, size_t k) {
  return ctx->mass[k] * ctx->u[k] / ctx->Z[k];
}

/* d ln dV/dt = f div v = -duh / (P/rho), for the weight update.  duh carries
 * the factor P/rho, so at a pressure floored to 0 the volume rate is not
 * known from it: the weight then keeps its volume part (0, not 0/0). */
static void weighted_end_forces(disph_ctx *ctx, size_t k, double duh) {
  ctx->dlnz[k] = ctx->prho[k] != 0 ? -duh / ctx->prho[k] : 0.0;
}

/* The volume part of the weight changes by at most a factor e^C_ENERGY per step. */
static double weighted_weight_dt(const disph_ctx *ctx, size_t k, double ce, double zeta) {
  if (ctx->dlnz[k] == 0) return INFINITY;
  return ce / (fabs(1.0 - zeta * ctx->ev[k]) * fabs(ctx->dlnz[k]) + 1e-300);
}

/* x over a kick from u_old to u_new of length t (the u part exactly). */
static double weighted_kick(const disph_ctx *ctx, size_t k, double x, double u_old, double u_new,
                            double t, double zeta) {
  return x * pow(u_new / u_old, zeta * ctx->eu[k]) *
         exp((1.0 - zeta * ctx->ev[k]) * ctx->dlnz[k] * t);
}

/* x for the current parameters.  If the caller has not set it
 * (DISPH_FIELD_Z), one SSPH pass gives the volume m/rho and the EOS pressure
 * there, x = (P + P_REF)^zeta m / rho; for the ideal gas with P_REF = 0 the
 * same as ((g - 1) m u)^zeta (m / rho)^(1 - zeta).  The scene's own density,
 * where known, is the better start (the Python scenes set it).  (The
 * materials were checked before: density.c.) */
static int weighted_prepare(disph_ctx *ctx, disph_density_pass_fn pass, double zeta,
                            const char *name) {
  if (ctx->z_set) return DISPH_OK;
  if (ctx->nactive)
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE,
                            "%s with an active subset needs z for every particle: set "
                            "DISPH_FIELD_Z first",
                            name);
  int rc = pass(ctx, &disph_scheme_ssph);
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

/* ---- GDISPH: zeta = DISPH_PARAM_ZETA --------------------------------------- */
static double zeta_of(const disph_ctx *ctx) { return ctx->param[DISPH_PARAM_ZETA]; }

static int gdisph_prepare(disph_ctx *ctx, disph_density_pass_fn pass) {
  return weighted_prepare(ctx, pass, zeta_of(ctx), "gdisph");
}

static double gdisph_weight_dt(const disph_ctx *ctx, size_t k, double ce) {
  return weighted_weight_dt(ctx, k, ce, zeta_of(ctx));
}

static double gdisph_kick(const disph_ctx *ctx, size_t k, double z, double u_old, double u_new,
                          double t) {
  return weighted_kick(ctx, k, z, u_old, u_new, t, zeta_of(ctx));
}

/* ---- DISPH_EOS: the same at zeta = 1 ---------------------------------------- */
static int deos_prepare(disph_ctx *ctx, disph_density_pass_fn pass) {
  return weighted_prepare(ctx, pass, 1.0, "disph_eos");
}

static double deos_weight_dt(const disph_ctx *ctx, size_t k, double ce) {
  return weighted_weight_dt(ctx, k, ce, 1.0);
}

static double deos_kick(const disph_ctx *ctx, size_t k, double y, double u_old, double u_new,
                        double t) {
  return weighted_kick(ctx, k, y, u_old, u_new, t, 1.0);
}

/* what a ghost needs: the state the weight and the EOS are made of before
 * the density pass, the density outputs of its force coefficients after */
static const int gdisph_ghost_density[] = {DISPH_FIELD_POS, DISPH_FIELD_VEL, DISPH_FIELD_MASS,
                                           DISPH_FIELD_U, DISPH_FIELD_H, DISPH_FIELD_Z,
                                           DISPH_FIELD_MATERIAL, -1};
static const int gdisph_ghost_force[] = {DISPH_FIELD_H, DISPH_FIELD_Q, DISPH_FIELD_RHO,
                                         DISPH_FIELD_P, DISPH_FIELD_CS, DISPH_FIELD_GRADH,
                                         DISPH_FIELD_GRADH_G, DISPH_FIELD_BALSARA, -1};

static const int gdisph_evolved[] = {DISPH_FIELD_POS, DISPH_FIELD_VEL, DISPH_FIELD_U,
                                     DISPH_FIELD_Z, -1};

/* What GDISPH and its preset DISPH_EOS share: every hook but the ones that
 * read zeta (prepare, weight_dt, kick_weight), the evolved fields and the
 * ghosts' fields. */
#define WEIGHTED_HOOKS                                                                   \
  .evolved_fields = gdisph_evolved, .weights = weighted_weights,                        \
  .finalise_density = weighted_finalise_density, .uses_eos = 1, .eos_derivs = 1,        \
  .force_coeffs = weighted_force_coeffs, .q_per_S = weighted_q_per_S, .needs_vrate = 1, \
  .end_forces = weighted_end_forces, .ghost_density_fields = gdisph_ghost_density,      \
  .ghost_force_fields = gdisph_ghost_force

const disph_scheme_def disph_scheme_gdisph = {
    .name = "gdisph",
    .description = "Generalised DISPH, y = sum Z W, Z = (P + P_REF)^zeta dV evolved "
                   "(Saitoh & Makino 2013 sect. 3)",
    .uses_zeta = 1,
    WEIGHTED_HOOKS,
    .prepare = gdisph_prepare,
    .weight_dt = gdisph_weight_dt,
    .weight_dt_name = "GDISPH volume C_ENERGY/|dlnV/dt|",
    .kick_weight = gdisph_kick,
};

const disph_scheme_def disph_scheme_disph_eos = {
    .name = "disph_eos",
    .description = "DISPH for any EOS, Y = (P + P_REF) dV evolved (Hosono, Saitoh & Makino "
                   "2013): GDISPH at zeta = 1",
    .zeta = 1.0,
    .preset_of = &disph_scheme_gdisph,
    .preset_param = DISPH_PARAM_ZETA,
    .preset_value = 1.0,
    WEIGHTED_HOOKS,
    .prepare = deos_prepare,
    .weight_dt = deos_weight_dt,
    .weight_dt_name = "DISPH_EOS volume C_ENERGY/|(1 - ev) dlnV/dt|",
    .kick_weight = deos_kick,
};
