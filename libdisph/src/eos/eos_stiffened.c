/* eos_stiffened.c -- the stiffened gas (Harlow & Amsden 1971):
 * P = (gamma - 1) rho u - gamma P_inf, c^2 = gamma (P + P_inf) / rho, with u
 * including the P_inf / rho term (rho u = (P + gamma P_inf) / (gamma - 1)).
 * Parameters {gamma, P_inf}; water-like: gamma 4.4, P_inf 6e8 Pa. */
#include "eos_def.h"

static const char *stiff_check(const double *p) {
  if (!(p[0] > 1 && p[0] <= 100)) return "gamma must be in (1, 100]";
  return p[1] >= 0 ? NULL : "P_inf must be >= 0";
}

static void stiff_eval(const double *p, double rho, double u, double *P, double *c2,
                       double *dPdrho, double *dPdu) {
  const double g = p[0], pinf = p[1];
  *P = (g - 1.0) * rho * u - g * pinf;
  *dPdrho = (g - 1.0) * u;
  *dPdu = (g - 1.0) * rho;
  *c2 = g * (*P + pinf) / rho;
}

static const char *const STIFF_PARAMS[] = {"gamma", "p_inf"};
const disph_eos_def disph_eos_stiffened = {"stiffened", 2, stiff_check, stiff_eval, 0,
                                           STIFF_PARAMS};
