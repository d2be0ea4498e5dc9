/* scheme_gdisph.c -- generalised DISPH (Saitoh & Makino 2013 sect. 3;
 * Z evolved in time), 0 < zeta <= 1: the weighted
 * Lagrangian form of scheme_weighted.h with x = Z = (P + P_REF)^zeta dV, so
 *   y_i = sum_j Z_j W(r_ij, h_i),  dV_i = Z_i / y_i,  P_i = P_EOS(m_i / dV_i, u_i)
 *   d ln Z_i/dt = zeta [eu (du_i/dt) / u_i - ev d ln dV_i/dt] + d ln dV_i/dt
 * (ideal gas: zeta (du/dt)/u + (1 - zeta) d ln dV/dt).  P is taken from the
 * EOS at m/dV, not as y^(1/zeta) - P_REF: the latter amplifies every error of
 * y by 1/zeta, and its fixed point Z <- (P(Z) + P_REF)^zeta dV(Z) diverges at strong
 * jumps (measured on the Sedov blast).  zeta = 1 with Z = (gamma - 1) m u is
 * DISPH exactly; zeta = 1/gamma keeps Z = P^(1/gamma) dV constant in
 * adiabatic flow of an ideal gas (pressure-entropy SPH).  The density
 * reported and used by the viscosity is rho_i = m_i / dV_i.  Any EOS. */
#include "scheme_weighted.h"

static double zeta_of(const disph_ctx *ctx) { return ctx->param[DISPH_PARAM_ZETA]; }

static int gdisph_prepare(disph_ctx *ctx) { return weighted_prepare(ctx, zeta_of(ctx), "gdisph"); }

static double gdisph_weight_dt(const disph_ctx *ctx, size_t k, double ce) {
  return weighted_weight_dt(ctx, k, ce, zeta_of(ctx));
}

static double gdisph_kick(const disph_ctx *ctx, size_t k, double z, double u_old, double u_new,
                          double t) {
  return weighted_kick(ctx, k, z, u_old, u_new, t, zeta_of(ctx));
}

static const int gdisph_ghost_density[] = {DISPH_FIELD_POS, DISPH_FIELD_VEL, DISPH_FIELD_MASS,
                                           DISPH_FIELD_U, DISPH_FIELD_H, DISPH_FIELD_Z,
                                           DISPH_FIELD_MATERIAL, -1};
static const int gdisph_ghost_force[] = {DISPH_FIELD_H, DISPH_FIELD_Q, DISPH_FIELD_RHO,
                                         DISPH_FIELD_P, DISPH_FIELD_CS, DISPH_FIELD_GRADH,
                                         DISPH_FIELD_GRADH_G, DISPH_FIELD_BALSARA, -1};

const disph_scheme_def disph_scheme_gdisph = {
    .name = "gdisph",
    .weights = weighted_weights,
    .prepare = gdisph_prepare,
    .finalise_density = weighted_finalise_density,
    .uses_eos = 1,
    .eos_derivs = 1,
    .force_coeffs = weighted_force_coeffs,
    .q_per_S = weighted_q_per_S,
    .needs_vrate = 1,
    .end_forces = weighted_end_forces,
    .weight_dt = gdisph_weight_dt,
    .weight_dt_name = "GDISPH volume C_ENERGY/|dlnV/dt|",
    .kick_weight = gdisph_kick,
    .ghost_density_fields = gdisph_ghost_density,
    .ghost_force_fields = gdisph_ghost_force,
};
