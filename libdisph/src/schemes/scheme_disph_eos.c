/* scheme_disph_eos.c -- DISPH for a general equation of state (Hosono,
 * Saitoh & Makino 2013, PASJ 65, 108): the pressure-weighted volume element
 *   Y_i = (P_i + P_REF) dV_i,  y_i = sum_j Y_j W(r_ij, h_i),  dV_i = Y_i / y_i,
 *   rho_i = m_i y_i / Y_i,     P_i = P_EOS(rho_i, u_i)          (any EOS, eos.c)
 * with the forces of the weighted Lagrangian form (scheme_weighted.h, x = Y):
 *   m_i dv_i/dt = - sum_j Y_i Y_j ( P_i f_i / y_i^2 grad_i W(h_i) + P_j f_j / y_j^2 grad_i W(h_j) )
 * (for an ideal gas with P_REF = 0, Y = (gamma-1) m u and y = P: DISPH).
 * Closure of the implicit Y - rho coupling: Y is integrated in time,
 *   d ln Y = eu d ln u + (1 - ev) d ln dV,  eu = u P_u / (P + P_REF),
 *   ev = rho P_rho / (P + P_REF),
 * exact for the ideal gas (Y stays (gamma-1) m u to rounding).  The lagged
 * closure Y <- (P_EOS(m y / Y_old) + P_REF) m / rho multiplies a particle-
 * scale error of Y by about K / (P + P_REF) - 1 per evaluation (K = rho
 * P_rho: 20-1000 for rock near zero pressure), so it is not used.  P_REF
 * (> 0 for stiff materials, e.g. of the order of Tillotson's A) keeps
 * K / (P + P_REF) moderate and Y > 0 under tension; pressures below P_FLOOR
 * are raised to it and counted (DISPH_STAT_P_FLOORED); P + P_REF <= 0 is an
 * error naming the particle.  No artificial conduction. */
#include "scheme_weighted.h"

static int deos_prepare(disph_ctx *ctx) { return weighted_prepare(ctx, 1.0, "disph_eos"); }

static double deos_weight_dt(const disph_ctx *ctx, size_t k, double ce) {
  return weighted_weight_dt(ctx, k, ce, 1.0);
}

static double deos_kick(const disph_ctx *ctx, size_t k, double y, double u_old, double u_new,
                        double t) {
  return weighted_kick(ctx, k, y, u_old, u_new, t, 1.0);
}

static const int deos_ghost_density[] = {DISPH_FIELD_POS, DISPH_FIELD_VEL, DISPH_FIELD_MASS,
                                         DISPH_FIELD_U, DISPH_FIELD_H, DISPH_FIELD_Z,
                                         DISPH_FIELD_MATERIAL, -1};
static const int deos_ghost_force[] = {DISPH_FIELD_H, DISPH_FIELD_Q, DISPH_FIELD_RHO,
                                       DISPH_FIELD_P, DISPH_FIELD_CS, DISPH_FIELD_GRADH,
                                       DISPH_FIELD_GRADH_G, DISPH_FIELD_BALSARA, -1};

const disph_scheme_def disph_scheme_disph_eos = {
    .name = "disph_eos",
    .weights = weighted_weights,
    .prepare = deos_prepare,
    .finalise_density = weighted_finalise_density,
    .uses_eos = 1,
    .eos_derivs = 1,
    .force_coeffs = weighted_force_coeffs,
    .q_per_S = weighted_q_per_S,
    .needs_vrate = 1,
    .end_forces = weighted_end_forces,
    .weight_dt = deos_weight_dt,
    .weight_dt_name = "DISPH_EOS volume C_ENERGY/|(1 - ev) dlnV/dt|",
    .kick_weight = deos_kick,
    .ghost_density_fields = deos_ghost_density,
    .ghost_force_fields = deos_ghost_force,
};
