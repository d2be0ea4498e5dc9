/* eos_ideal.c -- the ideal gas: P = (gamma - 1) rho u, c^2 = gamma (gamma - 1) u.
 * Parameters {gamma}; u dP/du = rho dP/drho = P exactly. */
#include "eos_def.h"

static const char *ideal_check(const double *p) {
  return p[0] > 1 && p[0] <= 10 ? NULL : "gamma must be in (1, 10] (as DISPH_PARAM_GAMMA)";
}

static void ideal_eval(const double *p, double rho, double u, double *P, double *c2,
                       double *dPdrho, double *dPdu) {
  const double g = p[0];
  *P = (g - 1.0) * rho * u;
  *c2 = g * (g - 1.0) * u;
  *dPdrho = (g - 1.0) * u;
  *dPdu = (g - 1.0) * rho;
}

static const char *const IDEAL_PARAMS[] = {"gamma"};
const disph_eos_def disph_eos_ideal = {"ideal", 1, ideal_check, ideal_eval, 1, IDEAL_PARAMS};
