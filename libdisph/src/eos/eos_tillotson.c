/* eos_tillotson.c -- the Tillotson (1962) EOS for rock, metal and ice
 * (Melosh 1989, Impact Cratering, appendix II; Benz & Asphaug 1999).
 * Parameters {rho0, a, b, A, B, u0, u_iv, u_cv, alpha, beta}; with
 * eta = rho/rho0, mu = eta - 1, nu = 1/eta - 1, omega = u / (u0 eta^2) + 1:
 *   condensed (eta >= 1 or u <= u_iv):
 *     P_c = (a + b/omega) rho u + A mu + B mu^2
 *   expanded  (eta < 1 and u >= u_cv):
 *     P_e = a rho u + [b rho u / omega + A mu e^(-beta nu)] e^(-alpha nu^2)
 *   hybrid    (eta < 1, u_iv < u < u_cv):
 *     P = [(u - u_iv) P_e + (u_cv - u) P_c] / (u_cv - u_iv)
 * ("cold expanded" states, eta < 1 and u <= u_iv, take P_c: tension).  The
 * partial derivatives are analytic on each branch (the blend's weights
 * depend on u only, which adds (P_e - P_c) / (u_cv - u_iv) to dP/du);
 * c^2 = dP/drho + P/rho^2 dP/du, floored at 0.01 A / rho0 (a tenth of the
 * bulk sound speed at rho0) where expanded or tension states make it small
 * or negative.  Standard parameter sets: disph_tillotson_params (eos.c). */
#include "eos_def.h"

static const char *till_check(const double *p) {
  if (!(p[0] > 0)) return "rho0 must be > 0";
  if (!(p[1] >= 0 && p[2] >= 0)) return "a and b must be >= 0";
  if (!(p[3] > 0)) return "A must be > 0";
  if (!(p[5] > 0)) return "u0 must be > 0";
  if (!(p[6] >= 0 && p[7] > p[6])) return "0 <= u_iv < u_cv is required";
  if (!(p[8] >= 0 && p[9] >= 0)) return "alpha and beta must be >= 0";
  return NULL;
}

static void till_eval(const double *p, double rho, double u, double *P, double *c2,
                      double *dPdrho, double *dPdu) {
  const double rho0 = p[0], a = p[1], b = p[2], A = p[3], B = p[4], u0 = p[5], uiv = p[6],
               ucv = p[7], alpha = p[8], beta = p[9];
  const double eta = rho / rho0, mu = eta - 1.0, nu = 1.0 / eta - 1.0;
  const double om = u / (u0 * eta * eta) + 1.0;
  /* d(u/omega)/du = 1/omega - (omega - 1)/omega^2; d omega/drho = -2 (omega - 1)/rho */
  const double duw = 1.0 / om - (om - 1.0) / (om * om);
  double Pc = 0, dPc_r = 0, dPc_u = 0, Pe = 0, dPe_r = 0, dPe_u = 0;
  const int cold = eta >= 1.0 || u <= uiv, hot = eta < 1.0 && u >= ucv;
  if (!hot) {
    Pc = (a + b / om) * rho * u + A * mu + B * mu * mu;
    dPc_u = rho * (a + b * duw);
    dPc_r = (a + b / om) * u + 2.0 * b * u * (om - 1.0) / (om * om) + (A + 2.0 * B * mu) / rho0;
  }
  if (!cold) {
    const double ea = exp(-alpha * nu * nu), eb = exp(-beta * nu);
    const double dnu = -rho0 / (rho * rho);
    const double brack = b * rho * u / om + A * mu * eb;
    Pe = a * rho * u + brack * ea;
    dPe_u = rho * (a + b * duw * ea);
    const double dbrack = b * u / om + 2.0 * b * u * (om - 1.0) / (om * om) + A * eb / rho0 -
                          beta * A * mu * eb * dnu;
    dPe_r = a * u + ea * dbrack - 2.0 * alpha * nu * dnu * brack * ea;
  }
  if (cold) {
    *P = Pc, *dPdrho = dPc_r, *dPdu = dPc_u;
  } else if (hot) {
    *P = Pe, *dPdrho = dPe_r, *dPdu = dPe_u;
  } else {
    const double w = 1.0 / (ucv - uiv);
    *P = ((u - uiv) * Pe + (ucv - u) * Pc) * w;
    *dPdrho = ((u - uiv) * dPe_r + (ucv - u) * dPc_r) * w;
    *dPdu = ((u - uiv) * dPe_u + (ucv - u) * dPc_u + Pe - Pc) * w;
  }
  const double c = *dPdrho + *P / (rho * rho) * *dPdu, cmin = 0.01 * A / rho0;
  *c2 = c > cmin ? c : cmin;
}

static const char *const TILL_PARAMS[] = {"rho0", "a",    "b",    "A",     "B",
                                          "u0",   "u_iv", "u_cv", "alpha", "beta"};
const disph_eos_def disph_eos_tillotson = {"tillotson", 10, till_check, till_eval, 0,
                                           TILL_PARAMS};
