/* eos_def.h -- one equation of state (internal): eos_<name>.c each define
 * one disph_eos_def, one row of eos.c's DISPH_EOS_BUILTINS. */
#ifndef DISPH_EOS_DEF_H
#define DISPH_EOS_DEF_H

#include <math.h>
#include <stddef.h>

typedef struct disph_eos_def {
  const char *name;
  int nparams;
  /* NULL if the parameters are valid, else why not */
  const char *(*check)(const double *params);
  /* P, c^2 (before any floor) and the partial derivatives at (rho, u) */
  void (*eval)(const double *params, double rho, double u, double *P, double *c2,
               double *dPdrho, double *dPdu);
  /* u dP/du = rho dP/drho = P identically (the ideal gas): the weight
   * exponents are exactly 1 */
  int log_derivs_one;
} disph_eos_def;

#endif
