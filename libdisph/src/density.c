/* density.c -- the density pass: smoothing lengths and smoothed sums.
 *
 * For each active particle i, h_i solves the constraint of its formulation
 *     G(h) = C_D (2h)^D S_i(h) / w_i = N_ngb,   S_i = sum_j w_j W(r_ij, h)
 * (SSPH: w = m, S = rho; DISPH: w = U = m u, S = q; the seeds' volume
 * constraint).  With s = r / 2h, (2h)^D W = sigma w(s), so
 *     G = C_D sigma X / w_i,    X = sum_j w_j w(s_j),
 *     h dG/dh = C_D sigma Y / w_i,  Y = - sum_j w_j s_j w'(s_j) >= 0,
 * and the grad-h factor is f = (1 + h/(D S) dS/dh)^-1 = D X / Y.
 * G is non-decreasing in h, so a bracket [lo, hi] is kept and Newton steps in
 * log h (exact for uniform density) fall back to bisection when they leave it.
 * Neighbour candidates come from one cell walk per leaf cell with a margin;
 * a particle whose h leaves the margin walks again on its own. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "disph_internal.h"

#define H_MARGIN 1.1

typedef struct scratch {
  disph_range *rng, *own; /* ranges of the group walk, of a particle's own walk */
  int nr, cr, no, co;
  double *r, *w;
  int *j, *ra; /* neighbour index, and the range it came from (image shift) */
  int nl, cl;
} scratch;

static int grow_list(scratch *s, int need) {
  if (need <= s->cl) return 0;
  int c = s->cl ? s->cl : 256;
  while (c < need) c *= 2;
  double *r = realloc(s->r, (size_t)c * sizeof *r);
  if (r) s->r = r;
  double *w = realloc(s->w, (size_t)c * sizeof *w);
  if (w) s->w = w;
  int *ra = realloc(s->ra, (size_t)c * sizeof *ra);
  if (ra) s->ra = ra;
  int *j = realloc(s->j, (size_t)c * sizeof *j);
  if (j) s->j = j;
  if (!r || !w || !ra || !j) return -1;
  s->cl = c;
  return 0;
}

/* Neighbour list of particle k within radius R from the ranges in s
 * (branch-free compaction: every candidate is stored, the count advances only
 * for those inside R). */
static int build_list(const disph_ctx *ctx, scratch *s, const disph_range *rng, int nr, size_t k,
                      double R, const double *wts) {
  const double *xi = ctx->pos + 3 * k;
  const double R2 = R * R;
  int nl = 0;
  for (int a = 0; a < nr; a++) {
    const disph_range *rg = &rng[a];
    if (disph_range_dist2(rg, xi) >= R2) continue;
    if (grow_list(s, nl + rg->count)) return -1;
    double *restrict r2 = s->r + nl; /* distances land after the kept entries */
    disph_dist2_run(ctx, rg->start, rg->count, xi[0] - rg->shift[0], xi[1] - rg->shift[1],
                    xi[2] - rg->shift[2], r2);
    int *restrict jl = s->j, *restrict ral = s->ra;
    double *restrict rl = s->r;
    for (int m = 0; m < rg->count; m++) { /* branch-free compaction, in place */
      const double d2 = r2[m];
      rl[nl] = d2;
      jl[nl] = rg->start + m;
      ral[nl] = a;
      nl += d2 < R2;
    }
  }
  for (int m = 0; m < nl; m++) {
    s->r[m] = sqrt(s->r[m]);
    s->w[m] = wts[s->j[m]];
  }
  s->nl = nl;
  return 0;
}

/* X = sum w ws(s), Y = - sum w s ws'(s), count of s < 1, at smoothing length h. */
#define SUMS_LOOP(T, D1)                                                                  \
  for (int m = 0; m < nl; m++) {                                                         \
    const double q = r[m] * i2h;                                                         \
    double ws, dws;                                                                      \
    disph_kernel_shape(T, D1, q, &ws, &dws);                                             \
    x += w[m] * ws;                                                                      \
    y -= w[m] * q * dws;                                                                 \
    c += q < 1.0;                                                                        \
  }
static void sums(const scratch *s, int type, int dim, double h, double *X, double *Y, int *cnt) {
  const double i2h = 0.5 / h;
  const double *restrict r = s->r, *restrict w = s->w;
  const int nl = s->nl;
  double x = 0, y = 0;
  int c = 0;
  DISPH_KERNEL_DISPATCH(type, dim, SUMS_LOOP);
  *X = x;
  *Y = y;
  *cnt = c;
}

typedef struct dens_out {
  double *h, *S, *f, *nngb, *divv, *curlv;
} dens_out;

int disph_density_run(disph_ctx *ctx) {
  const size_t n = ctx->n;
  const int dim = ctx->dim;
  const int ktype = disph_ctx_ipar(ctx, DISPH_PARAM_KERNEL);
  const int gradh = disph_ctx_ipar(ctx, DISPH_PARAM_GRADH);
  const int balsara = disph_ctx_ipar(ctx, DISPH_PARAM_AV_BALSARA) && dim >= 2;
  const double tol = ctx->param[DISPH_PARAM_H_TOL];
  const int maxit = disph_ctx_ipar(ctx, DISPH_PARAM_H_MAX_ITER);
  const double N = disph_ctx_ngb(ctx);
  const disph_scheme_def *sch = disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME));
  disph_kernel_def kd;
  disph_kernel_init(&kd, ktype, dim);
  static const double CD[4] = {0, 2.0, M_PI, 4.0 * M_PI / 3.0};
  const double G0 = CD[dim] * kd.sigma; /* G of the self term alone */
  if (!(N > G0 * (1.0 + 1e-6)))
    return disph_ctx_seterr(ctx, DISPH_ERR_PARAM,
                            "ngb = %g is too small: the particle itself counts %g for kernel %s "
                            "in %dD",
                            N, G0, disph_kernel_name(ktype), dim);
  /* 2h must stay below half the shortest periodic box length (minimum image). */
  double hlim = INFINITY;
  for (int d = 0; d < dim; d++)
    if (ctx->periodic[d] && 0.5 * ctx->box_len[d] < hlim) hlim = 0.5 * ctx->box_len[d];

  double *wts = malloc(n * sizeof *wts);
  dens_out o;
  o.h = malloc(n * sizeof(double));
  o.S = malloc(n * sizeof(double));
  o.f = malloc(n * sizeof(double));
  o.nngb = malloc(n * sizeof(double));
  o.divv = malloc(n * sizeof(double));
  o.curlv = malloc(n * sizeof(double));
  if (!wts || !o.h || !o.S || !o.f || !o.nngb || !o.divv || !o.curlv) {
    free(wts), free(o.h), free(o.S), free(o.f), free(o.nngb), free(o.divv),
        free(o.curlv);
    return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory in the density pass");
  }
  sch->weights(ctx, wts);
  memcpy(o.h, ctx->h, n * sizeof(double));
  memcpy(o.S, ctx->S, n * sizeof(double));
  memcpy(o.f, ctx->f, n * sizeof(double));
  memcpy(o.nngb, ctx->nngb, n * sizeof(double));
  memcpy(o.divv, ctx->divv, n * sizeof(double));
  memcpy(o.curlv, ctx->curlv, n * sizeof(double));

  long bad = -1; /* caller index of the failing particle with the smallest index */
  int bad_code = DISPH_OK;
  char bad_msg[DISPH_ERRLEN] = "";
  int itmax_all = 0;
#pragma omp parallel num_threads(DISPH_NTHREADS(ctx))
  {
    scratch s;
    memset(&s, 0, sizeof s);
    int itmax = 0;
#pragma omp for schedule(dynamic, 4)
    for (int l = 0; l < ctx->tree.ngroups; l++) {
      const disph_cell *c = &ctx->tree.cells[ctx->tree.groups[l]];
      double Rg = 0;
      for (int k = c->start; k < c->start + c->count; k++)
        if (ctx->active[k] && H_MARGIN * 2.0 * ctx->h[k] > Rg) Rg = H_MARGIN * 2.0 * ctx->h[k];
      if (Rg == 0) continue;
      s.nr = 0;
      int fail = disph_cells_walk(ctx, c->lo, c->hi, Rg, 0, &s.rng, &s.nr, &s.cr);
      for (int k = c->start; !fail && k < c->start + c->count; k++) {
        if (!ctx->active[k]) continue;
        const double wi = wts[k];
        double h = ctx->h[k], R = H_MARGIN * 2.0 * h;
        const disph_range *cur = s.rng; /* ranges the list was built from */
        if (build_list(ctx, &s, cur, s.nr, (size_t)k, R, wts)) {
          fail = 1;
          break;
        }
        double lo = 0, hi = INFINITY, X = 0, Y = 0;
        int cnt = 0, it, ok = 0;
        const char *why = "did not converge";
        for (it = 1; it <= maxit; it++) {
          sums(&s, ktype, dim, h, &X, &Y, &cnt);
          const double G = CD[dim] * kd.sigma * X / wi;
          if (G < N) lo = h;
          else hi = h;
          double hn;
          if (Y > 0) hn = h * exp(log(N / G) * X / Y);
          else hn = hi < INFINITY ? sqrt(h * hi) : 2.0 * h; /* no neighbour yet */
          /* Grow by at most 2 per step (the list radius follows); shrink by at
           * most 1024 (a far overshoot only costs bisection steps). */
          hn = hn > 2.0 * h ? 2.0 * h : (hn < h / 1024.0 ? h / 1024.0 : hn);
          if (fabs(hn - h) <= tol * h && Y > 0) {
            ok = 1;
            break;
          }
          if (!(hn > lo && hn < hi)) { /* Newton left the bracket: bisect in log h */
            if (hi < INFINITY) hn = lo > 0 ? sqrt(lo * hi) : 0.5 * hi;
            else hn = 2.0 * lo;
          }
          if (2.0 * hn >= hlim) { /* approach the periodic limit, never cross it */
            const double hmax = 0.5 * hlim * (1.0 - 1e-12);
            if (lo >= hmax * (1.0 - tol)) {
              why = "needs 2h above half the periodic box";
              break;
            }
            hn = 0.5 * ((lo > h ? lo : h) + hmax);
          }
          h = hn;
          if (2.0 * h > R) { /* outside the list: walk again for this particle */
            R = H_MARGIN * 2.0 * h;
            s.no = 0;
            const double *x = ctx->pos + 3 * (size_t)k;
            if (disph_cells_walk(ctx, x, x, R, 0, &s.own, &s.no, &s.co) ||
                build_list(ctx, &s, s.own, s.no, (size_t)k, R, wts)) {
              fail = 1;
              break;
            }
            cur = s.own;
          }
        }
        if (fail) break;
        if (it > itmax) itmax = it;
        if (!ok) {
#pragma omp critical
          {
            const long ci = ctx->order[k];
            if (bad < 0 || ci < bad) {
              bad = ci;
              bad_code = DISPH_ERR_NOT_CONVERGED;
              snprintf(bad_msg, sizeof bad_msg,
                       "h[%ld] %s after %d iterations (h = %g, initial %g, ngb = %g)", ci, why,
                       it > maxit ? maxit : it, h, ctx->h[k], N);
            }
          }
          continue;
        }
        const double i2h = 0.5 / h;
        double norm = kd.sigma;
        for (int d = 0; d < dim; d++) norm *= i2h;
        o.h[k] = h;
        o.S[k] = norm * X;
        o.f[k] = gradh ? (double)dim * X / Y : 1.0;
        o.nngb[k] = cnt;
        if (balsara) {
          const double *vi = ctx->vel + 3 * (size_t)k;
          double dv = 0, cx = 0, cy = 0, cz = 0;
          for (int m = 0; m < s.nl; m++) {
            const double q = s.r[m] * i2h;
            if (q >= 1.0 || s.r[m] == 0.0) continue;
            double ws, dws;
            disph_kernel_shape(ktype, dim, q, &ws, &dws);
            const double g = s.w[m] * norm * dws * i2h / s.r[m]; /* w_j dW/dr / r */
            const double *vj = ctx->vel + 3 * (size_t)s.j[m];
            const double vx = vi[0] - vj[0], vy = vi[1] - vj[1], vz = vi[2] - vj[2];
            const double *sh = cur[s.ra[m]].shift, *xj = ctx->pos + 3 * (size_t)s.j[m];
            const double ex = ctx->pos[3 * (size_t)k] - xj[0] - sh[0];
            const double ey = ctx->pos[3 * (size_t)k + 1] - xj[1] - sh[1];
            const double ez = ctx->pos[3 * (size_t)k + 2] - xj[2] - sh[2];
            dv += g * (vx * ex + vy * ey + vz * ez);
            cx += g * (vy * ez - vz * ey);
            cy += g * (vz * ex - vx * ez);
            cz += g * (vx * ey - vy * ex);
          }
          const double iS = 1.0 / o.S[k];
          o.divv[k] = -dv * iS;
          o.curlv[k] = sqrt(cx * cx + cy * cy + cz * cz) * iS;
        }
      }
      if (fail) {
#pragma omp critical
        {
          bad_code = DISPH_ERR_NOMEM;
          snprintf(bad_msg, sizeof bad_msg, "out of memory in the density pass");
        }
      }
    }
#pragma omp critical
    if (itmax > itmax_all) itmax_all = itmax;
    free(s.rng), free(s.own), free(s.r), free(s.w), free(s.ra), free(s.j);
  }
  free(wts);
  if (bad_code != DISPH_OK) {
    free(o.h), free(o.S), free(o.f), free(o.nngb), free(o.divv), free(o.curlv);
    return disph_ctx_seterr(ctx, bad_code, "%s", bad_msg);
  }
  free(ctx->h), free(ctx->S), free(ctx->f), free(ctx->nngb), free(ctx->divv), free(ctx->curlv);
  ctx->h = o.h, ctx->S = o.S, ctx->f = o.f, ctx->nngb = o.nngb, ctx->divv = o.divv,
  ctx->curlv = o.curlv;
  for (size_t k = 0; k < n; k++) {
    if (!ctx->active[k]) continue;
    sch->finalise_density(ctx, k);
    if (balsara) {
      const double a = fabs(ctx->divv[k]);
      ctx->balsara[k] = a / (a + ctx->curlv[k] + 1e-4 * ctx->cs[k] / ctx->h[k]);
    } else {
      ctx->balsara[k] = 1.0;
    }
  }
  ctx->h_iter_max = itmax_all;
  disph_cells_refresh_h(ctx);
  return DISPH_OK;
}
