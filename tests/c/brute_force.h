/* brute_force.h -- an O(N^2) reference implementation of libdisph's sums.
 *
 * Independent of the library: it uses only disph_kernel_eval() (kernel.h) and
 * the definitions written out in docs/equations.md:
 *   w_j = m_j (SSPH), U_j = m_j u_j (DISPH) or Z_j (GDISPH);  S_i = sum_j w_j W(r_ij, h_i)
 *   SSPH : rho = S, P = (g-1) rho u, q = rho u;  DISPH: q = S, P = (g-1) q, rho = q/u
 *   GDISPH: dV = Z/S, rho = m/dV, P = (g-1) m u/dV, q = P/(g-1); the force
 *   coefficients in their definitional form A = Z P f/(m S^2), B = Z, C = Z/m, D = Z P f/S^2
 *   f_i = 1 / (1 + h_i/(D S_i) dS_i/dh_i) with grad-h, else 1
 *   a_i = - sum_j (A_i B_j gi + C_i D_j gj)      (grad-h; gbar for both without)
 *   du_i/dt = A_i sum_j B_j v_ij.gi              (gbar without grad-h)
 *   + Monaghan (1997) signal-velocity AV with optional Balsara switch,
 *   + external acceleration.
 * Every sum also gets a "scale" (sum of the absolute values of its terms) so
 * that the comparison with the library can be relative to the round-off the
 * sum can have, not to a possibly cancelling total.
 */
#ifndef DISPH_TESTS_BRUTE_FORCE_H
#define DISPH_TESTS_BRUTE_FORCE_H

#include <stddef.h>

typedef struct bf_params {
  int dim, scheme, gradh, kernel; /* enum values of disph.h */
  double ngb;                     /* 0 = disph_kernel_default_ngb() */
  double gamma, alpha, beta;      /* adiabatic index, AV alpha (0 = off), beta */
  int balsara;
  double cfl;
  double box_min[3], box_max[3];
  int periodic[3];
  double ext_acc[3];
  double zeta;                    /* GDISPH zeta (bf uses it only via Z) */
  const double *Z;                /* GDISPH: Z per particle (caller order); NULL otherwise */
  int h_weight;                   /* DISPH_PARAM_H_WEIGHT for the library (bf: scheme's own) */
} bf_params;

/* Per-particle reference results (arrays of n, vectors n*3). */
typedef struct bf_result {
  size_t n;
  /* density pass */
  double *S, *dSdh, *dSdh_abs; /* weighted sum, its h derivative, sum |terms| of it */
  double *rho, *q, *P, *cs;
  double *f, *f_scale;         /* grad-h factor used (1 without), round-off scale of it */
  double *f_true;              /* the grad-h formula value even when grad-h is off */
  double *constraint;          /* C_D (2h)^D S / w  (the h equation's left side) */
  double *nngb;                /* count (self included) of r_ij < 2h_i */
  double *nngb_lo, *nngb_hi;   /* same with 2h_i (1 -+ 1e-12): a robust bracket */
  double *divv, *curl, *divv_scale, *curl_scale;
  double *balsara, *balsara_scale;
  /* force pass */
  double *acc, *acc_scale;     /* acc n*3; scale n (sum of |term| vector norms) */
  double *dudt, *dudt_scale;
  double *heat, *heat_scale;   /* the AV part of du/dt and its scale */
  double *vsig, *dt;
} bf_result;

/* The library defaults (as documented in disph.h). */
void bf_params_default(bf_params *p);

int bf_alloc(bf_result *r, size_t n);
void bf_free(bf_result *r);

/* Minimum-image separation x_i - x_j (components >= dim are 0); returns r. */
double bf_sep(const bf_params *p, const double *xi, const double *xj, double dx[3]);

/* Density pass for given h.  vel may be NULL (zero). */
void bf_density(const bf_params *p, size_t n, const double *pos, const double *vel,
                const double *mass, const double *u, const double *h, bf_result *r);
/* Force pass; requires bf_density(r) with the same inputs first. */
void bf_forces(const bf_params *p, size_t n, const double *pos, const double *vel,
               const double *mass, const double *u, const double *h, bf_result *r);

/* max_i max_c |a - b| / scale_i  over n entries of ncomp components; scale
 * NULL means |b| per entry (relative error).  *worst (may be NULL) gets i. */
double bf_maxdiff(size_t n, int ncomp, const double *a, const double *b,
                  const double *scale, size_t *worst);

#endif
