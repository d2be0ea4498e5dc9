/* timebins.c -- disph_step with individual time steps
 * (DISPH_PARAM_TIMESTEPS = DISPH_TIMESTEPS_INDIVIDUAL).
 *
 * One call advances every particle from t to t + dt_sys, dt_sys = min(dt_max,
 * the largest step any particle asks for).  Each particle gets a power-of-two
 * subdivision dt_sys / 2^b (its bin b <= DISPH_MAX_BIN) no longer than its
 * own step (disph_particle_dt: Courant, force, energy, weight); the call runs
 * 2^B substeps of dt_sys / 2^B, B the deepest bin.  Per particle the
 * integrator is the same kick-drift-kick as the global step: an opening half
 * kick at the start of its step, a drift of every particle every substep
 * with its half-kicked velocity, and at the end of its step a density and
 * force pass for the particles whose steps end there (their neighbours read
 * the predicted v, u and Z of everyone: v = v_half + a (t - t_mid), ...; the
 * density outputs of inactive neighbours are those of their last pass) and
 * the closing half kick.  A particle may move to a longer step only where
 * that step's grid allows (the bins stay nested).
 *
 * The Saitoh & Makino (2009) limiter (DISPH_PARAM_TIMESTEP_LIMITER, default
 * on): (1) a particle's bin is at least its neighbours' deepest bin minus 2
 * (steps within a factor 4 of each other), and (2) when a particle starts a
 * short step, every neighbour whose current step is more than 4 times longer
 * is woken: its step is cut to end at the next tick of the allowed grid, its
 * opening kick (and its drift since then) corrected to the shortened step.
 * Without (2) a cold particle with a long step is overrun by a shock that
 * arrives during its step (the point explosion then goes wrong).
 *
 * Energy: each particle's kick-drift-kick is time-reversible, but pair forces
 * evaluated at different times do not cancel exactly, so with individual
 * steps momentum and energy are conserved only to the integration error (not
 * to round-off as with the global step).  The per-call arrays are kept in the
 * caller's order so that they follow the particles through the re-sort of the
 * last substep; the cells are otherwise only refreshed (boxes, hmax) after
 * each drift. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "integrators/kdk.h"

typedef struct tstate {
  int64_t *S, *L;   /* step start and length in ticks */
  int64_t *tw;      /* the tick at which the step was last started or cut */
  int *bin, *nb;    /* bin; the new bin being chosen */
  double *v0, *vh;  /* (n,3): velocity at the step start, half-kicked */
  double *u0, *uh, *z0, *zh;
  double *dv0, *dtk; /* div v before the pass, the particle's step (sorted scratch) */
  double *bk;       /* backup: pos (3), vel (3), u, h, Z, alpha in caller order */
} tstate;

static void tfree(tstate *s) {
  free(s->S), free(s->L), free(s->tw), free(s->bin), free(s->nb), free(s->v0), free(s->vh), free(s->u0), free(s->uh);
  free(s->z0), free(s->zh), free(s->dv0), free(s->dtk), free(s->bk);
}

/* The limiter works at the granularity of the leaf cells, conservatively:
 * the "neighbours" of a leaf are every particle of the cells within reach of
 * it (2 hmax of the leaf or of the cell), a superset of the true neighbours
 * (a particle may get a shorter step than strictly needed, never a longer
 * one), for one cell walk per leaf and no distances. */
typedef struct nbiter {
  disph_range *rng;
  int nr, cr;
} nbiter;

/* the ranges near leaf lf, or -1 when out of memory */
static int leaf_walk(const disph_ctx *ctx, const disph_cell *lf, nbiter *it) {
  double R = 0;
  for (int k = lf->start; k < lf->start + lf->count; k++)
    if (2.0 * ctx->h[k] > R) R = 2.0 * ctx->h[k];
  it->nr = 0;
  return disph_cells_walk(ctx, lf->lo, lf->hi, R, 1, &it->rng, &it->nr, &it->cr);
}

/* Rule (1): every selected particle's bin (bin[order[k]], or nb[] if given)
 * at least the deepest bin near its leaf minus 2.  Returns 1 if a bin
 * changed, -1 when out of memory. */
static int limit_bins(const disph_ctx *ctx, nbiter *it, const int *bin, int *out,
                      const unsigned char *sel) {
  int changed = 0;
  for (int c = 0; c < ctx->tree.ncells; c++) {
    const disph_cell *lf = &ctx->tree.cells[c];
    if (lf->left >= 0) continue;
    int any = 0;
    for (int k = lf->start; k < lf->start + lf->count && !any; k++) any = !sel || sel[k];
    if (!any) continue;
    if (leaf_walk(ctx, lf, it)) return -1;
    int bmax = 0;
    for (int r = 0; r < it->nr; r++)
      for (int j = it->rng[r].start; j < it->rng[r].start + it->rng[r].count; j++)
        if (bin[ctx->order[j]] > bmax) bmax = bin[ctx->order[j]];
    for (int k = lf->start; k < lf->start + lf->count; k++) {
      if (sel && !sel[k]) continue;
      int *b = out + ctx->order[k];
      if (bmax - 2 > *b) *b = bmax - 2, changed = 1;
    }
  }
  return changed;
}

static int bin_of(double dt_sys, double dt, int B) {
  if (!(dt < dt_sys)) return 0;
  int b = (int)ceil(log2(dt_sys / dt));
  while (b < B && ldexp(dt_sys, -b) > dt) b++; /* rounding of log2 */
  return b < 0 ? 0 : b > B ? B : b;
}

int disph_step_individual(disph_ctx *ctx, int status, double dt_max, double *dt_taken) {
  if (status) return status; /* the opening passes failed (no exchange here) */
  const size_t n = ctx->n;
  const int dim = ctx->dim;
  const disph_scheme_def *sch = disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME));
  const int gd = sch->kick_weight != NULL;
  const int sw = disph_ctx_ipar(ctx, DISPH_PARAM_AV_SWITCH) != DISPH_AV_SWITCH_NONE;
  const int limiter = disph_ctx_ipar(ctx, DISPH_PARAM_TIMESTEP_LIMITER);
  const double ufl = ctx->param[DISPH_PARAM_U_FLOOR];
  int rc = DISPH_OK, nomem = 0;
  static const char *const WHY[4] = {"Courant CFL 2h/vsig", "acceleration C_FORCE sqrt(2h/|a|)",
                                     "energy C_ENERGY u/|du/dt|", "the scheme's weight"};

  /* the steps the particles ask for */
  double dmin = INFINITY, dmaxp = 0;
  size_t kmin = n;
  int why = 0;
  for (size_t k = 0; k < n; k++) {
    int w;
    const double d = disph_particle_dt(ctx, sch, k, &w);
    if (!(d > 0) || !isfinite(d)) {
      return disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                              "time step %g is not positive: particle %d (u = %g, du/dt = %g, "
                              "h = %g, vsig = %g) by the %s criterion",
                              d, ctx->order[k], ctx->u[k], ctx->dudt[k], ctx->h[k], ctx->vsig[k],
                              WHY[w]);
    }
    if (d < dmin) dmin = d, kmin = k, why = w;
    if (d > dmaxp) dmaxp = d;
  }
  double dt_sys = dt_max < dmaxp ? dt_max : dmaxp;
  if (dt_sys > ldexp(dmin, DISPH_MAX_BIN)) dt_sys = ldexp(dmin, DISPH_MAX_BIN);
  {
    const double dlo = ctx->param[DISPH_PARAM_DT_MIN], frac = ctx->param[DISPH_PARAM_DT_STALL];
    const double fine = dmin < dt_sys ? dmin : dt_sys;
    if (fine < dlo || (frac > 0 && fine < frac * ctx->dt_largest))
      return disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                              "time step %.3g is below %s: particle %d (u = %.3g, du/dt = %.3g, "
                              "h = %.3g, vsig = %.3g) by the %s criterion",
                              fine, fine < dlo ? "DT_MIN" : "DT_STALL times the run's largest step",
                              ctx->order[kmin], ctx->u[kmin], ctx->dudt[kmin], ctx->h[kmin],
                              ctx->vsig[kmin], WHY[why]);
  }

  tstate s;
  memset(&s, 0, sizeof s);
  s.S = disph_malloc(n * sizeof *s.S), s.L = disph_malloc(n * sizeof *s.L);
  s.tw = disph_malloc(n * sizeof *s.tw);
  s.bin = disph_malloc(n * sizeof *s.bin), s.nb = disph_malloc(n * sizeof *s.nb);
  s.v0 = disph_malloc(3 * n * sizeof(double)), s.vh = disph_malloc(3 * n * sizeof(double));
  s.u0 = disph_malloc(n * sizeof(double)), s.uh = disph_malloc(n * sizeof(double));
  s.z0 = disph_malloc(n * sizeof(double)), s.zh = disph_malloc(n * sizeof(double));
  s.dv0 = disph_malloc(n * sizeof(double)), s.dtk = disph_malloc(n * sizeof(double));
  s.bk = disph_malloc(10 * n * sizeof(double));
  nbiter it = {NULL, 0, 0};
  if (!s.S || !s.L || !s.tw || !s.bin || !s.nb || !s.v0 || !s.vh || !s.u0 || !s.uh || !s.z0 || !s.zh || !s.dv0 ||
      !s.dtk || !s.bk) {
    tfree(&s);
    return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory in disph_step");
  }
  for (size_t k = 0; k < n; k++) { /* backup, caller order */
    const size_t i = (size_t)ctx->order[k];
    double *b = s.bk + 10 * i;
    for (int d = 0; d < 3; d++) b[d] = ctx->pos[3 * k + d], b[3 + d] = ctx->vel[3 * k + d];
    b[6] = ctx->u[k], b[7] = ctx->h[k], b[8] = gd ? ctx->Z[k] : 0.0, b[9] = ctx->alpha ? ctx->alpha[k] : 0.0;
  }

  /* bins (caller order), then the limiter's rule (1) to a fixed point */
  int B = 0;
  for (size_t k = 0; k < n; k++) {
    int w;
    const int b = bin_of(dt_sys, disph_particle_dt(ctx, sch, k, &w), DISPH_MAX_BIN);
    s.bin[ctx->order[k]] = b;
    if (b > B) B = b;
  }
  if (limiter) {
    for (int r = 1; r > 0;) {
      r = limit_bins(ctx, &it, s.bin, s.bin, NULL);
      if (r < 0) nomem = 1;
    }
  }
  const int64_t TT = (int64_t)1 << B;
  const double tick = ldexp(dt_sys, -B);
  long clips = ctx->u_clips;
  double added = ctx->e_clipped, dummy = 0;
  long updates = 0;
  /* opening half kicks */
  for (size_t k = 0; k < n && !nomem; k++) {
    const size_t i = (size_t)ctx->order[k];
    s.S[i] = 0, s.L[i] = TT >> s.bin[i], s.tw[i] = 0;
    const double hl = 0.5 * (double)s.L[i] * tick;
    for (int d = 0; d < 3; d++)
      s.v0[3 * i + d] = ctx->vel[3 * k + d], s.vh[3 * i + d] = ctx->vel[3 * k + d];
    s.u0[i] = s.uh[i] = ctx->u[k];
    s.z0[i] = s.zh[i] = gd ? ctx->Z[k] : 0.0;
    if (ctx->flags[k] & DISPH_FLAG_FIXED) continue;
    for (int d = 0; d < dim; d++) s.vh[3 * i + d] += ctx->acc[3 * k + d] * hl;
    s.uh[i] = disph_kick_u(ctx->u[k], ctx->dudt[k], hl, ufl, &clips, ctx->mass[k], &added);
    if (gd) s.zh[i] = sch->kick_weight(ctx, k, s.z0[i], s.u0[i], s.uh[i], hl);
  }

  for (int64_t T = 0; T < TT && !rc && !nomem; T++) {
    const int64_t T1 = T + 1;
    const double t1 = (double)T1 * tick;
    /* drift everyone, predict v, u, Z */
    size_t na = 0;
    for (size_t k = 0; k < n; k++) {
      const size_t i = (size_t)ctx->order[k];
      const int ends = s.S[i] + s.L[i] == T1;
      ctx->active[k] = (unsigned char)ends;
      na += (size_t)ends;
      if (ctx->flags[k] & DISPH_FLAG_FIXED) continue;
      double *x = ctx->pos + 3 * k, *v = ctx->vel + 3 * k;
      const double tau = t1 - ((double)s.S[i] + 0.5 * (double)s.L[i]) * tick;
      for (int d = 0; d < dim; d++) {
        x[d] += s.vh[3 * i + d] * tick;
        if (ctx->periodic[d]) x[d] = disph_wrap(x[d], ctx->box_lo[d], ctx->box_len[d]);
        v[d] = s.vh[3 * i + d] + ctx->acc[3 * k + d] * tau;
      }
      ctx->u[k] = disph_kick_u(s.uh[i], ctx->dudt[k], tau, ufl, &clips, ctx->mass[k], &dummy);
      if (gd) ctx->Z[k] = sch->kick_weight(ctx, k, s.zh[i], s.uh[i], ctx->u[k], tau);
    }
    updates += (long)na;
    ctx->nactive = na == n ? 0 : na;
    if (T1 == TT) { /* the last substep: every step ends, a fresh tree */
      for (size_t k = 0; k < n; k++) ctx->active[k] = 1;
      ctx->nactive = 0;
      if ((rc = disph_cells_build(ctx))) break;
    } else {
      disph_cells_refresh_pos(ctx);
    }
    if (na == 0) continue;
    for (size_t k = 0; k < n; k++) {
      s.dv0[k] = ctx->divv ? ctx->divv[k] : 0.0;
      s.dtk[k] = (double)s.L[ctx->order[k]] * tick;
    }
    if ((rc = disph_density_run(ctx, 0))) break; /* h: from bk on failure */
    if (sw) disph_av_switch_update_each(ctx, s.dtk, s.dv0);
    if ((rc = disph_forces_run(ctx))) break;
    /* closing half kicks, new steps, opening half kicks */
    for (size_t k = 0; k < n; k++) {
      if (!ctx->active[k]) continue;
      const size_t i = (size_t)ctx->order[k];
      const double hl = 0.5 * (double)s.L[i] * tick;
      if (!(ctx->flags[k] & DISPH_FLAG_FIXED)) {
        double *v = ctx->vel + 3 * k;
        for (int d = 0; d < dim; d++) v[d] = s.vh[3 * i + d] + ctx->acc[3 * k + d] * hl;
        ctx->u[k] = disph_kick_u(s.uh[i], ctx->dudt[k], hl, ufl, &clips, ctx->mass[k], &added);
        if (gd) ctx->Z[k] = sch->kick_weight(ctx, k, s.zh[i], s.uh[i], ctx->u[k], hl);
        if (!isfinite(ctx->u[k]) || !isfinite(v[0]) || !isfinite(v[1]) || !isfinite(v[2])) {
          rc = disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                                "particle %zu has a non-finite velocity or energy after its step",
                                i);
          break;
        }
      }
      if (T1 == TT) continue;
      int w;
      int b = bin_of(dt_sys, disph_particle_dt(ctx, sch, k, &w), DISPH_MAX_BIN);
      if (b > B) b = B; /* B is the finest grid of this call */
      s.nb[i] = b;
    }
    if (rc) break;
    if (T1 < TT && limiter && limit_bins(ctx, &it, s.bin, s.nb, ctx->active) < 0) nomem = 1;
    for (size_t k = 0; k < n && T1 < TT; k++) {
      if (!ctx->active[k]) continue;
      const size_t i = (size_t)ctx->order[k];
      int b = s.nb[i];
      while (T1 % (TT >> b)) b++; /* a longer step only where its grid allows */
      s.bin[i] = b, s.S[i] = T1, s.L[i] = TT >> b, s.tw[i] = T1;
      const double hn = 0.5 * (double)s.L[i] * tick;
      for (int d = 0; d < 3; d++) s.v0[3 * i + d] = s.vh[3 * i + d] = ctx->vel[3 * k + d];
      s.u0[i] = ctx->u[k];
      s.z0[i] = gd ? ctx->Z[k] : 0.0;
      s.uh[i] = s.u0[i], s.zh[i] = s.z0[i];
      if (ctx->flags[k] & DISPH_FLAG_FIXED) continue;
      for (int d = 0; d < dim; d++) s.vh[3 * i + d] += ctx->acc[3 * k + d] * hn;
      s.uh[i] = disph_kick_u(s.u0[i], ctx->dudt[k], hn, ufl, &clips, ctx->mass[k], &added);
      if (gd) s.zh[i] = sch->kick_weight(ctx, k, s.z0[i], s.u0[i], s.uh[i], hn);
    }
    if (rc || T1 == TT || !limiter) continue;
    /* the limiter's rule (2): wake neighbours with steps more than 4x longer,
     * repeated until no neighbour of a woken one needs waking either */
    for (int changed = 1; changed && !nomem;) {
      changed = 0;
      for (int c = 0; c < ctx->tree.ncells && !nomem; c++) {
        const disph_cell *lf = &ctx->tree.cells[c];
        if (lf->left >= 0) continue;
        int bs = -1; /* the deepest bin of the leaf's sources (started or woken now) */
        for (int k = lf->start; k < lf->start + lf->count; k++)
          if (s.tw[ctx->order[k]] == T1 && s.bin[ctx->order[k]] > bs) bs = s.bin[ctx->order[k]];
        if (bs < 3) continue; /* nothing can be more than 4x longer than bin bs - 2 < 0 */
        if (leaf_walk(ctx, lf, &it)) {
          nomem = 1;
          break;
        }
        const int bn = bs - 2;
        const int64_t Ln = TT >> bn, E = (T1 / Ln + 1) * Ln;
        for (int r = 0; r < it.nr; r++)
          for (int j = it.rng[r].start; j < it.rng[r].start + it.rng[r].count; j++) {
            const size_t ij = (size_t)ctx->order[j];
            if (s.bin[ij] >= bn || s.tw[ij] == T1) continue;
            /* cut j's step to end at the next tick of the grid of bin bn */
            const int64_t D = E - s.S[ij];
            if (D >= s.L[ij]) continue;
            const double hd = 0.5 * (double)D * tick, since = (double)(T1 - s.S[ij]) * tick;
            if (!(ctx->flags[j] & DISPH_FLAG_FIXED)) {
              double *x = ctx->pos + 3 * (size_t)j;
              for (int d = 0; d < dim; d++) {
                const double vnew = s.v0[3 * ij + d] + ctx->acc[3 * (size_t)j + d] * hd;
                x[d] += (vnew - s.vh[3 * ij + d]) * since; /* the drift since S_j */
                if (ctx->periodic[d]) x[d] = disph_wrap(x[d], ctx->box_lo[d], ctx->box_len[d]);
                s.vh[3 * ij + d] = vnew;
              }
              s.uh[ij] = disph_kick_u(s.u0[ij], ctx->dudt[j], hd, ufl, &clips, ctx->mass[j], &dummy);
              if (gd) s.zh[ij] = sch->kick_weight(ctx, (size_t)j, s.z0[ij], s.u0[ij], s.uh[ij], hd);
            }
            s.bin[ij] = bn, s.L[ij] = D, s.tw[ij] = T1;
            changed = 1;
          }
      }
      if (changed) disph_cells_refresh_pos(ctx); /* the woken ones' drift was corrected */
    }
  }
  if (nomem && !rc) rc = disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory in disph_step");
  free(it.rng);
  if (rc) { /* the state before the call */
    for (size_t k = 0; k < n; k++) {
      const size_t i = (size_t)ctx->order[k];
      const double *b = s.bk + 10 * i;
      for (int d = 0; d < 3; d++) ctx->pos[3 * k + d] = b[d], ctx->vel[3 * k + d] = b[3 + d];
      ctx->u[k] = b[6], ctx->h[k] = b[7];
      if (gd) ctx->Z[k] = b[8];
      if (ctx->alpha) ctx->alpha[k] = b[9];
      ctx->active[k] = 1;
    }
    ctx->nactive = 0;
    char msg[DISPH_ERRLEN];
    memcpy(msg, ctx->err, sizeof msg);
    disph_cells_build(ctx); /* on failure the next compute call rebuilds */
    memcpy(ctx->err, msg, sizeof msg);
    ctx->have_density = ctx->have_forces = 0;
  } else {
    ctx->u_clips = clips;
    ctx->e_clipped = added;
    if (dt_sys > ctx->dt_largest) ctx->dt_largest = dt_sys;
    ctx->time += dt_sys;
    ctx->steps++;
    ctx->last_dt = dt_sys;
    ctx->substeps = (long)TT;
    ctx->updates = updates;
    if (dt_taken) *dt_taken = dt_sys;
    ctx->have_density = ctx->have_forces = 1;
  }
  tfree(&s);
  return rc;
}
