/* eos_isothermal.c -- P = c^2 rho; u is carried but does not enter.
 * Parameters {c}. */
#include "eos_def.h"

static const char *iso_check(const double *p) {
  return p[0] > 0 ? NULL : "the sound speed must be > 0";
}

static void iso_eval(const double *p, double rho, double u, double *P, double *c2, double *dPdrho,
                     double *dPdu) {
  (void)u;
  *P = p[0] * p[0] * rho;
  *c2 = p[0] * p[0];
  *dPdrho = *c2;
  *dPdu = 0.0;
}

static const char *const ISO_PARAMS[] = {"cs"};
const disph_eos_def disph_eos_isothermal = {"isothermal", 1, iso_check, iso_eval, 0, ISO_PARAMS};
