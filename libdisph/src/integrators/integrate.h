/* integrate.h -- the per-particle arithmetic of the integrators (the u kick,
 * the periodic wrap, the step a particle asks for) and their fixed chunks;
 * internal, included through kdk.h by the global step (global.c) and the
 * individual time steps (timebins.c). */
#ifndef DISPH_INTEGRATE_H
#define DISPH_INTEGRATE_H

#include <math.h>

#include "core/disph_internal.h"

/* u + dudt dt, never below max(u_floor, u / 2); *added collects m (kept - kicked). */
static inline double disph_kick_u(double u, double dudt, double dt, double floor_, long *clips,
                            double m, double *added) {
  double un = u + dudt * dt;
  double lim = 0.5 * u > floor_ ? 0.5 * u : floor_;
  if (un < lim) {
    *added += m * (lim - un);
    un = lim;
    (*clips)++;
  }
  return un;
}

/* Fixed chunks of particles for the parallel loops of a step: per-chunk
 * results combined in chunk order do not depend on the thread count. */
#define DISPH_CHUNK 4096
static inline size_t disph_nchunks(size_t n) { return (n + DISPH_CHUNK - 1) / DISPH_CHUNK; }
static inline size_t disph_chunk_end(size_t c, size_t n) {
  return (c + 1) * DISPH_CHUNK < n ? (c + 1) * DISPH_CHUNK : n;
}
/* one chunk's result: a value, a particle (n: none), a reason, the
 * clipped-kick count and energy (disph_kick_u), and a second value and
 * particle (the time-step scan: the largest step, the first bad one) */
typedef struct disph_chunk_res {
  double x;
  size_t k;
  int why;
  long clips;
  double added;
  double x2;
  size_t k2;
} disph_chunk_res;

static inline double disph_wrap(double x, double lo, double len) {
  if (x >= lo && x < lo + len) return x;
  double y = lo + fmod(x - lo, len);
  if (y < lo) y += len;
  if (y >= lo + len) y -= len;
  if (y < lo) y = lo; /* rounding */
  return y;
}


/* The step particle k asks for and the criterion that sets it (0 Courant,
 * 1 acceleration, 2 energy, 3 the scheme's weight). */
static inline double disph_particle_dt(const disph_ctx *ctx, const disph_scheme_def *sch,
                                       size_t k, int *why) {
  const double cf = ctx->param[DISPH_PARAM_C_FORCE], ce = ctx->param[DISPH_PARAM_C_ENERGY];
  const double ufl = ctx->param[DISPH_PARAM_U_FLOOR];
  double d = disph_courant_dt(ctx, k);
  int w = 0;
  const double *a = ctx->acc + 3 * k;
  double amag = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  if (amag == INFINITY) { /* |a| > 1e154: the squares overflow, |a| does not (it gave dt = 0,
                             "not positive"; found by tests/fuzz): scale by the largest */
    const double s = fmax(fabs(a[0]), fmax(fabs(a[1]), fabs(a[2])));
    const double x = a[0] / s, y = a[1] / s, z = a[2] / s;
    amag = s * sqrt(x * x + y * y + z * z);
  }
  if (amag > 0) {
    const double da = cf * sqrt(2.0 * ctx->h[k] / amag);
    if (da < d) d = da, w = 1;
  }
  if (ctx->dudt[k] < 0 && !(ufl > 0 && ctx->u[k] <= ufl)) { /* not for one held at the floor */
    const double de = ce * ctx->u[k] / -ctx->dudt[k];
    if (de < d) d = de, w = 2;
  }
  if (sch->kick_weight) { /* the scheme's limit on the change of its weight */
    const double dz = sch->weight_dt(ctx, k, ce);
    if (dz < d) d = dz, w = 3;
  }
  *why = w;
  return d;
}

#endif
