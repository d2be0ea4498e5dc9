/* scheme_ssph.c -- standard (density-energy) SPH.
 * Springel & Hernquist (2002) / Price (2012):
 *   rho_i = sum_j m_j W(r_ij, h_i),  P_i = (gamma - 1) rho_i u_i
 *   dv_i/dt = - sum_j m_j [ f_i P_i/rho_i^2 grad_i W(h_i) + f_j P_j/rho_j^2 grad_i W(h_j) ]
 *   du_i/dt =   f_i P_i/rho_i^2 sum_j m_j v_ij . grad_i W(h_i)
 * (f = 1 and the kernel-averaged gradient without grad-h).  P and c_s from
 * each particle's EOS (eos.c); no artificial conduction. */
#include <math.h>

#include "core/disph_internal.h"

static void ssph_weights(const disph_ctx *ctx, double *w) {
  for (size_t k = 0; k < ctx->n; k++) w[k] = ctx->mass[k];
}

static void ssph_finalise_density(disph_ctx *ctx, size_t k) { ctx->rho[k] = ctx->S[k]; }

static void ssph_force_coeffs(const disph_ctx *ctx, size_t k, disph_coeffs *c) {
  const double f = ctx->f ? ctx->f[k] : 1.0; /* absent where it is 1 (fields.h) */
  const double pr = f * ctx->P[k] / (ctx->rho[k] * ctx->rho[k]);
  c->A = pr;
  c->B = ctx->mass[k];
  c->C = 1.0;
  c->D = ctx->mass[k] * pr;
}

static double ssph_q_per_S(const disph_ctx *ctx, size_t k) { return ctx->u[k]; } /* q = rho u */

/* A ghost reads pos, vel, mass and h in the density pass (h only as a
 * neighbour's support in the force pass), and in the force pass the density
 * outputs its force coefficients are made of. */
static const int ssph_ghost_density[] = {DISPH_FIELD_POS, DISPH_FIELD_VEL, DISPH_FIELD_MASS,
                                         DISPH_FIELD_U, DISPH_FIELD_H, -1};
static const int ssph_ghost_force[] = {DISPH_FIELD_H, DISPH_FIELD_RHO, DISPH_FIELD_P, DISPH_FIELD_CS,
                                       DISPH_FIELD_GRADH, DISPH_FIELD_GRADH_G,
                                       DISPH_FIELD_BALSARA, -1};

static const int ssph_evolved[] = {DISPH_FIELD_POS, DISPH_FIELD_VEL, DISPH_FIELD_U, -1};

const disph_scheme_def disph_scheme_ssph = {
    .name = "ssph",
    .description = "Standard density-energy SPH (Springel & Hernquist 2002; Price 2012)",
    .evolved_fields = ssph_evolved,
    .weights = ssph_weights,
    .finalise_density = ssph_finalise_density,
    .uses_eos = 1,
    .force_coeffs = ssph_force_coeffs,
    .q_per_S = ssph_q_per_S,
    .ghost_density_fields = ssph_ghost_density,
    .ghost_force_fields = ssph_ghost_force,
};
