/* scheme_disph.c -- density-independent SPH, zeta = 1 (Saitoh & Makino 2013,
 * ApJ 768, 44):
 *   q_i = sum_j U_j W(r_ij, h_i),  U = m u,  P_i = (gamma - 1) q_i
 *   m_i dv_i/dt = -(gamma-1) sum_j U_i U_j ( f_i/q_i grad_i W(h_i) + f_j/q_j grad_i W(h_j) )
 *   dU_i/dt     =  (gamma-1) f_i sum_j (U_i U_j / q_i) v_ij . grad_i W(h_i)
 * Without grad-h, f = 1 and both use the kernel average (grad W(h_i) + grad W(h_j))/2
 * (the seeds' energy equation writes grad W(r, h_ij); the kernel average is
 * used for both so that energy is conserved exactly).
 * The density reported and used by the viscosity is rho_i = q_i / u_i = m_i / dV_i.
 * Ideal gas only (every particle's material the ideal gas of DISPH_PARAM_GAMMA;
 * DISPH_EOS, GDISPH at zeta = 1, is the formulation for any EOS: scheme_gdisph.c);
 * no artificial conduction. */
#include <math.h>

#include "core/disph_internal.h"

static void disph_weights(const disph_ctx *ctx, double *w) {
  for (size_t k = 0; k < ctx->n; k++) w[k] = ctx->mass[k] * ctx->u[k];
}

/* P = (gamma - 1) q: not held (fields.h EOSP) but derived where read */
static double disph_pressure(const disph_ctx *ctx, size_t k) {
  return (ctx->param[DISPH_PARAM_GAMMA] - 1.0) * ctx->S[k];
}

static void disph_finalise_density(disph_ctx *ctx, size_t k) {
  const double g = ctx->param[DISPH_PARAM_GAMMA];
  if (ctx->P) ctx->P[k] = disph_pressure(ctx, k); /* held once written (set_field, ghosts) */
  ctx->rho[k] = ctx->S[k] / ctx->u[k];
  ctx->cs[k] = sqrt(g * (g - 1.0) * ctx->u[k]);
}

static void disph_force_coeffs(const disph_ctx *ctx, size_t k, disph_coeffs *c) {
  const double f = ctx->f ? ctx->f[k] : 1.0; /* absent where it is 1 (fields.h) */
  const double gm1u = (ctx->param[DISPH_PARAM_GAMMA] - 1.0) * ctx->u[k];
  const double U = ctx->mass[k] * ctx->u[k];
  c->A = gm1u * f / ctx->S[k];
  c->B = U;
  c->C = gm1u;
  c->D = U * f / ctx->S[k]; /* the pair loop forms B and D so: disph_pair_product */
}

/* B = m u and D = B f / q formed by the pair loop from u and S (forces.c):
 * force_coeffs' operations (f = 1 where absent, and U * 1.0 = U) */
static void disph_pair_product(const disph_ctx *ctx, const double **a, const double **b) {
  *a = ctx->u;
  *b = ctx->S;
}

static double disph_q_per_S(const disph_ctx *ctx, size_t k) {
  (void)ctx, (void)k;
  return 1.0; /* S = q */
}

static const int disph_ghost_density[] = {DISPH_FIELD_POS, DISPH_FIELD_VEL, DISPH_FIELD_MASS,
                                          DISPH_FIELD_U, DISPH_FIELD_H, -1};
static const int disph_ghost_force[] = {DISPH_FIELD_H, DISPH_FIELD_Q, DISPH_FIELD_RHO, DISPH_FIELD_CS,
                                        DISPH_FIELD_GRADH, DISPH_FIELD_GRADH_G,
                                        DISPH_FIELD_BALSARA, -1};

static const int disph_evolved[] = {DISPH_FIELD_POS, DISPH_FIELD_VEL, DISPH_FIELD_U, -1};

const disph_scheme_def disph_scheme_disph = {
    .name = "disph",
    .description = "Density-independent SPH (Saitoh & Makino 2013)",
    .zeta = 1.0,
    .evolved_fields = disph_evolved,
    .ideal_gas_only = 1,
    .weights = disph_weights,
    .finalise_density = disph_finalise_density,
    .force_coeffs = disph_force_coeffs,
    .pair_product = disph_pair_product,
    .q_per_S = disph_q_per_S,
    .pressure = disph_pressure,
    .ghost_density_fields = disph_ghost_density,
    .ghost_force_fields = disph_ghost_force,
};
