/* scheme_gdisph.c -- generalised DISPH (Saitoh & Makino 2013 sect. 3;
 * SPEC 1.4 with option (a), Z evolved), 0 < zeta <= 1:
 *   y_i = sum_j Z_j W(r_ij, h_i),  dV_i = Z_i / y_i,  Z ~ P^zeta dV
 *   P_i = (gamma - 1) m_i u_i / dV_i  (the ideal-gas pressure of u and dV)
 *   m_i dv_i/dt = - sum_j Z_i Z_j ( P_i f_i / y_i^2 grad_i W(h_i) + P_j f_j / y_j^2 grad_i W(h_j) )
 *   m_i du_i/dt =   sum_j Z_i Z_j P_i f_i / y_i^2 v_ij . grad_i W(h_i)        (+ AV)
 *   d ln Z_i/dt = zeta (du_i/dt) / u_i + (1 - zeta) d ln dV_i/dt
 * with d ln dV/dt = f div v = -(du/dt)_hydro / ((gamma - 1) u) (forces.c).
 * This is the Lagrangian (Hopkins 2013) form with the volume weight x = Z,
 * so momentum and the energy sum (m v^2/2 + m u) are conserved by the pair
 * terms for any Z.  P is taken from u and dV, not as y^(1/zeta): the latter
 * amplifies every error of y by 1/zeta, and its fixed point (SPEC 1.4
 * option (b)) diverges at strong jumps (measured on the Sedov blast).
 * zeta = 1 with Z = (gamma - 1) m u is DISPH exactly; zeta = 1/gamma keeps
 * Z = P^(1/gamma) dV constant in adiabatic flow (pressure-entropy SPH).
 * The density reported and used by the viscosity is rho_i = m_i / dV_i.
 * Ideal gas only. */
#include <math.h>

#include "disph_internal.h"

static void gdisph_weights(const disph_ctx *ctx, double *w) {
  for (size_t k = 0; k < ctx->n; k++) w[k] = ctx->Z[k];
}

static void gdisph_finalise_density(disph_ctx *ctx, size_t k) {
  const double g = ctx->param[DISPH_PARAM_GAMMA];
  const double rho = ctx->mass[k] * ctx->S[k] / ctx->Z[k]; /* m / dV */
  ctx->rho[k] = rho;
  ctx->P[k] = (g - 1.0) * rho * ctx->u[k];
  ctx->cs[k] = sqrt(g * (g - 1.0) * ctx->u[k]);
}

/* A = Z P f / (m y^2) = (g-1) u f / y,  B = Z,  C = Z / m,  D = Z P f / y^2 = (g-1) m u f / y */
static void gdisph_force_coeffs(const disph_ctx *ctx, size_t k, disph_coeffs *c) {
  const double gm1u = (ctx->param[DISPH_PARAM_GAMMA] - 1.0) * ctx->u[k];
  const double y = ctx->S[k], Z = ctx->Z[k], m = ctx->mass[k];
  c->A[k] = gm1u * ctx->f[k] / y;
  c->B[k] = Z;
  c->C[k] = Z / m;
  c->D[k] = m * gm1u * ctx->f[k] / y;
}

const disph_scheme_def disph_scheme_gdisph = {"gdisph", gdisph_weights, gdisph_finalise_density,
                                              gdisph_force_coeffs};
