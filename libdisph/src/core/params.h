/* params.h -- the one table of parameters (internal).
 *
 * Every DISPH_PARAM_* is one row.  The rows give the parameter count, the
 * defaults a new context starts from (disph_ctx_create), what
 * disph_ctx_set_param accepts and what a change makes stale, and the
 * queries disph_param_name / _bounds / _default / _invalidates (context.c).
 * Adding a parameter is one row (plus its enum value and its line of
 * documentation in disph.h); the ids must run 1 .. DISPH_NPARAM - 1 without
 * a gap (checked at compile time in context.c).
 *
 * DISPH_PARAMS(X): X(id, name, default, lo, hi, integer, stale, rule)
 *   lo, hi   the closed range of valid values
 *   integer  1 if the value must be a whole number
 *   stale    what a change makes stale (enum disph_stale bits, disph.h):
 *            DENSITY (the density-pass results, and with them the forces),
 *            FORCES, Z (the evolved weight starts again), ALPHA (the
 *            switched alpha starts again), PARTICLES (the compute calls
 *            refuse until disph_set_particles: the geometry is fixed there);
 *            0: nothing (coefficients the integrator reads when it steps)
 *   rule     NULL, or the name of a function of api/params.c,
 *            unsigned rule(double old, double value, unsigned stale), giving
 *            the part of `stale` a change from old to value makes stale
 *            (SCHEME: Z only where the registry says the weight restarts,
 *            disph_scheme_restarts_weight)
 */
#ifndef DISPH_PARAMS_H
#define DISPH_PARAMS_H

#include "disph.h"

#define DISPH_STALE_DF (DISPH_STALE_DENSITY | DISPH_STALE_FORCES)
#define DISPH_STALE_GEOMETRY (DISPH_STALE_DF | DISPH_STALE_PARTICLES)

/* clang-format off */
#define DISPH_PARAMS(X)                                                                           \
  X(DISPH_PARAM_DIM, "dim", 3, 1, 3, 1, DISPH_STALE_GEOMETRY, NULL)                               \
  X(DISPH_PARAM_SCHEME, "scheme", DISPH_SCHEME_DISPH, 0, DISPH_NSCHEME - 1, 1, DISPH_STALE_DF | DISPH_STALE_Z,     \
    disph_param_rule_scheme)                                                                      \
  X(DISPH_PARAM_GRADH, "gradh", 1, 0, 1, 1, DISPH_STALE_DF, NULL)                                 \
  X(DISPH_PARAM_KERNEL, "kernel", DISPH_KERNEL_CUBIC, 0, 3, 1, DISPH_STALE_DF, NULL)              \
  X(DISPH_PARAM_NGB, "ngb", 0, 0, 1e4, 0, DISPH_STALE_DF, NULL)                                   \
  X(DISPH_PARAM_GAMMA, "gamma", 5.0 / 3.0, 1.0 + 1e-12, 10, 0, DISPH_STALE_DF, NULL)              \
  X(DISPH_PARAM_AV_ALPHA, "av_alpha", 1, 0, 10, 0, DISPH_STALE_FORCES, NULL)                      \
  X(DISPH_PARAM_AV_BETA, "av_beta", 3, 0, 10, 0, DISPH_STALE_FORCES, NULL)                        \
  X(DISPH_PARAM_AV_BALSARA, "av_balsara", 0, 0, 1, 1, DISPH_STALE_DF, NULL)                       \
  X(DISPH_PARAM_H_TOL, "h_tol", 1e-6, 1e-14, 0.1, 0, DISPH_STALE_DF, NULL)                        \
  X(DISPH_PARAM_H_MAX_ITER, "h_max_iter", 100, 1, 10000, 1, DISPH_STALE_DF, NULL)                 \
  X(DISPH_PARAM_CFL, "cfl", 0.3, 1e-6, 1, 0, DISPH_STALE_FORCES, NULL)                            \
  X(DISPH_PARAM_C_FORCE, "c_force", 0.25, 1e-6, 10, 0, 0, NULL)                                   \
  X(DISPH_PARAM_NUM_THREADS, "num_threads", 0, 0, 1024, 1, 0, NULL)                               \
  X(DISPH_PARAM_BOX_MIN_X, "box_min_x", 0, -1e300, 1e300, 0, DISPH_STALE_GEOMETRY, NULL)          \
  X(DISPH_PARAM_BOX_MIN_Y, "box_min_y", 0, -1e300, 1e300, 0, DISPH_STALE_GEOMETRY, NULL)          \
  X(DISPH_PARAM_BOX_MIN_Z, "box_min_z", 0, -1e300, 1e300, 0, DISPH_STALE_GEOMETRY, NULL)          \
  X(DISPH_PARAM_BOX_MAX_X, "box_max_x", 1, -1e300, 1e300, 0, DISPH_STALE_GEOMETRY, NULL)          \
  X(DISPH_PARAM_BOX_MAX_Y, "box_max_y", 1, -1e300, 1e300, 0, DISPH_STALE_GEOMETRY, NULL)          \
  X(DISPH_PARAM_BOX_MAX_Z, "box_max_z", 1, -1e300, 1e300, 0, DISPH_STALE_GEOMETRY, NULL)          \
  X(DISPH_PARAM_PERIODIC_X, "periodic_x", 0, 0, 1, 1, DISPH_STALE_GEOMETRY, NULL)                 \
  X(DISPH_PARAM_PERIODIC_Y, "periodic_y", 0, 0, 1, 1, DISPH_STALE_GEOMETRY, NULL)                 \
  X(DISPH_PARAM_PERIODIC_Z, "periodic_z", 0, 0, 1, 1, DISPH_STALE_GEOMETRY, NULL)                 \
  X(DISPH_PARAM_EXT_ACC_X, "ext_acc_x", 0, -1e300, 1e300, 0, DISPH_STALE_FORCES, NULL)            \
  X(DISPH_PARAM_EXT_ACC_Y, "ext_acc_y", 0, -1e300, 1e300, 0, DISPH_STALE_FORCES, NULL)            \
  X(DISPH_PARAM_EXT_ACC_Z, "ext_acc_z", 0, -1e300, 1e300, 0, DISPH_STALE_FORCES, NULL)            \
  X(DISPH_PARAM_C_ENERGY, "c_energy", 0.3, 1e-6, 10, 0, 0, NULL)                                  \
  X(DISPH_PARAM_U_FLOOR, "u_floor", 0, 0, 1e300, 0, 0, NULL)                                      \
  X(DISPH_PARAM_H_WEIGHT, "h_weight", DISPH_H_WEIGHT_NUMBER, 0, 1, 1, DISPH_STALE_DF, NULL)       \
  X(DISPH_PARAM_ZETA, "zeta", 0.1, 1e-3, 1, 0, DISPH_STALE_DF | DISPH_STALE_Z, NULL)              \
  X(DISPH_PARAM_P_FLOOR, "p_floor", 0, -1e300, 1e300, 0, DISPH_STALE_DF, NULL)                    \
  X(DISPH_PARAM_P_REF, "p_ref", 0, 0, 1e300, 0, DISPH_STALE_DF | DISPH_STALE_Z, NULL)             \
  X(DISPH_PARAM_AV_SWITCH, "av_switch", DISPH_AV_SWITCH_NONE, 0, 2, 1,                            \
    DISPH_STALE_DF | DISPH_STALE_ALPHA, NULL)                                                     \
  X(DISPH_PARAM_AV_ALPHA_MIN, "av_alpha_min", 0.02, 0, 10, 0, 0, NULL)                            \
  X(DISPH_PARAM_AV_ALPHA_MAX, "av_alpha_max", 2, 0, 10, 0, 0, NULL)                               \
  X(DISPH_PARAM_AV_DECAY, "av_decay", 0, 0, 10, 0, 0, NULL)                                       \
  X(DISPH_PARAM_DT_MIN, "dt_min", 0, 0, 1e300, 0, 0, NULL)                                        \
  X(DISPH_PARAM_DT_STALL, "dt_stall", 1e-9, 0, 1, 0, 0, NULL)                                     \
  X(DISPH_PARAM_TIMESTEPS, "timesteps", DISPH_TIMESTEPS_GLOBAL, 0, 1, 1, 0, NULL)                 \
  X(DISPH_PARAM_TIMESTEP_LIMITER, "timestep_limiter", 1, 0, 1, 1, 0, NULL)
/* clang-format on */

/* The parameter count: ids are 1 .. DISPH_NPARAM - 1 (0 is unused). */
#define DISPH_COUNT_P(id, name, def, lo, hi, is_int, stale, rule) +1
enum { DISPH_NPARAM = 1 DISPH_PARAMS(DISPH_COUNT_P) };

#endif
