/* scheme_ssph.c -- standard (density-energy) SPH.
 * Springel & Hernquist (2002) / Price (2012), SPEC 1.1 and 1.2:
 *   rho_i = sum_j m_j W(r_ij, h_i),  P_i = (gamma - 1) rho_i u_i
 *   dv_i/dt = - sum_j m_j [ f_i P_i/rho_i^2 grad_i W(h_i) + f_j P_j/rho_j^2 grad_i W(h_j) ]
 *   du_i/dt =   f_i P_i/rho_i^2 sum_j m_j v_ij . grad_i W(h_i)
 * (f = 1 and the kernel-averaged gradient without grad-h).  Ideal gas only;
 * no artificial conduction. */
#include <math.h>

#include "disph_internal.h"

static void ssph_weights(const disph_ctx *ctx, double *w) {
  for (size_t k = 0; k < ctx->n; k++) w[k] = ctx->mass[k];
}

static void ssph_finalise_density(disph_ctx *ctx, size_t k) {
  const double g = ctx->param[DISPH_PARAM_GAMMA];
  ctx->rho[k] = ctx->S[k];
  ctx->P[k] = (g - 1.0) * ctx->rho[k] * ctx->u[k];
  ctx->cs[k] = sqrt(g * (g - 1.0) * ctx->u[k]);
}

static void ssph_force_coeffs(const disph_ctx *ctx, size_t k, disph_coeffs *c) {
  const double pr = ctx->f[k] * ctx->P[k] / (ctx->rho[k] * ctx->rho[k]);
  c->A[k] = pr;
  c->B[k] = ctx->mass[k];
  c->C[k] = 1.0;
  c->D[k] = ctx->mass[k] * pr;
}

const disph_scheme_def disph_scheme_ssph = {"ssph", ssph_weights, ssph_finalise_density,
                                            ssph_force_coeffs};
