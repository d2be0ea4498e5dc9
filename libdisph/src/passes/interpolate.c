/* interpolate.c -- SPH interpolation of particle quantities at arbitrary
 * points (disph_interpolate), in the scatter form: each particle spreads
 * vol_j a_j W(|x - x_j|, h_j) with its own smoothing length.  Candidates come
 * from one cell walk per point with the cells' 2 hmax as reach; the sum runs
 * in the cells' (fixed) order, so the result does not depend on threads. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/disph_internal.h"

DISPH_API int disph_interpolate(disph_ctx *ctx, size_t npts, const double *x, const double *vol,
                                int nf, const double *values, double *out, double *den) {
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  if (ctx->n == 0)
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE, "no particles: call disph_set_particles first");
  if (nf < 0 || (nf > 0 && (!values || !out)) || !vol || !den || (npts && !x))
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG,
                            "interpolate: x, vol, den (and values, out for nf > 0) are required");
  if (ctx->tree_stale) {
    const int rc = disph_cells_build(ctx);
    if (rc) return rc;
  }
  const size_t n = ctx->n;
  for (size_t p = 0; p < npts; p++)
    for (int d = 0; d < 3; d++)
      if (!isfinite(x[3 * p + d]))
        return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "x[%zu][%d] = %g is not finite", p, d,
                                x[3 * p + d]);
  for (size_t i = 0; i < n; i++)
    if (!isfinite(vol[i]))
      return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "vol[%zu] = %g is not finite", i, vol[i]);
  disph_kernel_def kd;
  disph_kernel_init(&kd, disph_ctx_ipar(ctx, DISPH_PARAM_KERNEL), ctx->dim);
  int nomem = 0;
  const int nt = npts >= 256 && n >= DISPH_PAR_MIN_NGB ? DISPH_NTHREADS(ctx) : 1;
  (void)nt;
#pragma omp parallel num_threads(nt)
  {
    disph_range *rng = NULL;
    int nr = 0, cr = 0;
    double *acc = nf > 0 ? disph_malloc((size_t)nf * sizeof *acc) : NULL;
    if (nf > 0 && !acc) {
#pragma omp atomic write
      nomem = 1;
    }
#pragma omp for schedule(dynamic, 64)
    for (long long pl = 0; pl < (long long)npts; pl++) {
      const size_t p = (size_t)pl;
      if (nomem) continue;
      double xp[3] = {x[3 * p], x[3 * p + 1], x[3 * p + 2]};
      for (int d = ctx->dim; d < 3; d++) xp[d] = 0.0;
      for (int d = 0; d < ctx->dim; d++) /* into the periodic box */
        if (ctx->periodic[d]) {
          double y = fmod(xp[d] - ctx->box_lo[d], ctx->box_len[d]);
          if (y < 0) y += ctx->box_len[d];
          xp[d] = ctx->box_lo[d] + y;
        }
      nr = 0;
      if (disph_cells_walk(ctx, xp, xp, 0.0, 1, &rng, &nr, &cr)) {
#pragma omp atomic write
        nomem = 1;
        continue;
      }
      double dsum = 0;
      for (int f = 0; f < nf; f++) acc[f] = 0;
      for (int r = 0; r < nr; r++)
        for (int k = rng[r].start; k < rng[r].start + rng[r].count; k++) {
          double d2 = 0;
          for (int d = 0; d < 3; d++) {
            const double dx = xp[d] - (ctx->pos[3 * (size_t)k + d] + rng[r].shift[d]);
            d2 += dx * dx;
          }
          const double H = 2.0 * ctx->h[k];
          if (!(d2 < H * H)) continue;
          double w;
          disph_kernel_eval(&kd, sqrt(d2), ctx->h[k], &w, NULL, NULL);
          const size_t i = (size_t)ctx->order[k];
          const double vw = vol[i] * w;
          dsum += vw;
          for (int f = 0; f < nf; f++) acc[f] += vw * values[i * (size_t)nf + f];
        }
      den[p] = dsum;
      for (int f = 0; f < nf; f++) out[p * (size_t)nf + f] = acc[f];
    }
    free(rng);
    free(acc);
  }
  if (nomem) return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory in disph_interpolate");
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}
