/* neighbours.c -- the neighbour loop shared by the density and force passes.
 *
 * One cell walk per group (disph_cells_walk) gives candidate ranges, whose
 * particles near the group are gathered once into a flat buffer
 * (disph_cand_fill); each leaf of the group takes from it those near its own
 * box (disph_cand_select) and hands them to the pass, which compacts each
 * particle's list from them.  Groups are shared out dynamically between
 * threads; each particle's sums depend only on its own list, so results do
 * not depend on the thread count. */
#include <stdlib.h>
#include <string.h>

#include "core/disph_internal.h"

int disph_ngb_run(const disph_ctx *ctx, const disph_ngb_loop *lp) {
  int nomem = 0;
  const double M2 = lp->margin * 2.0;
  /* Small problems run on one thread: a parallel region costs a thread
   * wake-up, which on a loaded machine (threads asleep, cores busy) takes
   * milliseconds -- more than the whole pass below a few thousand particles.
   * The results do not depend on the thread count either way. */
  const int nt = ctx->n >= DISPH_PAR_MIN_NGB ? DISPH_NTHREADS(ctx) : 1;
  (void)nt;
#pragma omp parallel num_threads(nt)
  {
    disph_range *rng = NULL;
    int nr = 0, cr = 0;
    disph_cand gb, cb; /* the group's candidates, a leaf's */
    memset(&gb, 0, sizeof gb);
    memset(&cb, 0, sizeof cb);
    void *tls = lp->tls_size ? disph_calloc(1, lp->tls_size) : NULL;
    int fail = lp->tls_size && !tls;
#pragma omp for schedule(dynamic, 1)
    for (int l = 0; l < ctx->tree.ngroups; l++) {
      if (fail) continue;
      const int gi = ctx->tree.groups[l];
      const disph_cell *c = &ctx->tree.cells[gi];
      const int gend = c->start + c->count;
      double Rg = 0;
      for (int k = c->start; k < gend; k++) {
        if (lp->visit) lp->visit(lp->user, k);
        if (ctx->active[k] && M2 * ctx->h[k] > Rg) Rg = M2 * ctx->h[k];
      }
      if (Rg == 0) continue;
      nr = 0;
      int bad = disph_cells_walk(ctx, c->lo, c->hi, Rg, lp->use_reach, &rng, &nr, &cr) ||
                disph_cand_fill(ctx, &gb, rng, nr, c->lo, c->hi, Rg, lp->use_reach, lp->aux);
      /* the leaves of the group follow it in the cell array (preorder);
       * each takes from the group's candidates those near its own box */
      for (int lc = gi; !bad && lc < ctx->tree.ncells && ctx->tree.cells[lc].start < gend; lc++) {
        const disph_cell *lf = &ctx->tree.cells[lc];
        if (lf->left >= 0) continue;
        double Rl = 0;
        for (int k = lf->start; k < lf->start + lf->count; k++)
          if (ctx->active[k] && M2 * ctx->h[k] > Rl) Rl = M2 * ctx->h[k];
        if (Rl == 0) continue;
        if (disph_cand_select(&gb, &cb, lf->lo, lf->hi, Rl, lp->use_reach) ||
            (lp->use_reach && disph_cand_append(ctx, &cb, lf->start, lf->count, lp->aux)) ||
            lp->leaf(lp->user, tls, &cb, lf, Rl))
          bad = 1;
      }
      if (bad) fail = 1;
    }
    if (fail) {
#pragma omp atomic write
      nomem = 1;
    }
    if (lp->fini && tls) lp->fini(lp->user, tls);
    free(tls);
    free(rng);
    disph_cand_free(&gb);
    disph_cand_free(&cb);
  }
  return nomem ? -1 : 0;
}
