/* forces.c -- the force pass: accelerations, du/dt, signal velocities.
 *
 * Every formulation enters through per-particle coefficients (scheme_*.c):
 *   a_i     = - sum_j (A_i B_j grad_i W(h_i) + C_i D_j grad_i W(h_j))      (grad-h)
 *   a_i     = - sum_j (A_i B_j + C_i D_j) gbar_ij                          (no grad-h)
 *   du_i/dt =   A_i sum_j B_j v_ij . grad_i W(h_i)   (or . gbar_ij)
 * with m_i C_i D_j = m_j A_j B_i, which makes pair forces antisymmetric and
 * the energy equation its exact partner.  Artificial viscosity (Monaghan
 * 1997, signal-velocity form, SPEC 3.2) with the kernel-averaged gradient
 * gbar = (grad W(h_i) + grad W(h_j)) / 2:
 *   w = v_ij . e_ij < 0:  Pi_ij = -(alpha/2) Fbar (c_i + c_j - beta w) w / rhobar
 *   a_i -= m_j Pi_ij gbar,   du_i/dt += 1/2 m_j Pi_ij v_ij . gbar
 * Pairs are all j != i with r_ij < max(2h_i, 2h_j) (gather over both
 * supports, so results do not depend on the order of i and j or on threads). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "disph_internal.h"

/* What the pair loop reads of a neighbour, packed into one 128-byte record
 * (two cache lines, one page) instead of fifteen separate arrays. */
typedef struct jrec {
  double x, y, z, vx, vy, vz;
  double i2h, nrm; /* 1/(2h) and sigma/(2h)^(D+1): dW/dr = nrm w'(r i2h) */
  double B, D, cs, rho, F, mass, A, C;
} jrec;

typedef struct fdata {
  const jrec *J;
  const double *pos, *H2;
  int ktype, dim;
  double alpha, beta;
} fdata;

typedef struct fout {
  double *acc, *dudt, *vsig;
} fout;

typedef struct flist {
  int *j, *ra;
  double *r2;
  int cap;
} flist;

static int flist_grow(flist *l, int need) {
  if (need <= l->cap) return 0;
  int c = l->cap ? l->cap : 512;
  while (c < need) c *= 2;
  int *j = realloc(l->j, (size_t)c * sizeof *j);
  if (j) l->j = j;
  int *ra = realloc(l->ra, (size_t)c * sizeof *ra);
  if (ra) l->ra = ra;
  double *r2 = realloc(l->r2, (size_t)c * sizeof *r2);
  if (r2) l->r2 = r2;
  if (!j || !ra || !r2) return -1;
  l->cap = c;
  return 0;
}

/* Pairs of particle k: j != i with r_ij < max(2h_i, 2h_j), compacted
 * branch-free from the candidate ranges. */
static int force_list(const fdata *fd, const disph_ctx *ctx, const disph_range *rng, int nr,
                      size_t k, flist *l) {
  const double *xi = fd->pos + 3 * k;
  const double Hi2 = fd->H2[k], Hi = sqrt(Hi2);
  int nl = 0;
  for (int a = 0; a < nr; a++) {
    const disph_range *rg = &rng[a];
    const double Rc = rg->reach > Hi ? rg->reach : Hi;
    if (disph_range_dist2(rg, xi) >= Rc * Rc) continue;
    if (flist_grow(l, nl + rg->count)) return -1;
    double *restrict r2 = l->r2 + nl;
    disph_dist2_run(ctx, rg->start, rg->count, xi[0] - rg->shift[0], xi[1] - rg->shift[1],
                    xi[2] - rg->shift[2], r2);
    int *restrict jl = l->j, *restrict ral = l->ra;
    double *restrict rl = l->r2;
    const double *restrict H2 = fd->H2 + rg->start;
    for (int m = 0; m < rg->count; m++) { /* branch-free compaction, in place */
      const double d2 = r2[m], Hj2 = H2[m];
      rl[nl] = d2;
      jl[nl] = rg->start + m;
      ral[nl] = a;
      nl += (d2 < (Hi2 > Hj2 ? Hi2 : Hj2)) & (d2 > 0.0);
    }
  }
  return nl;
}

#define FORCE_LOOP(KT, KD)                                                                     \
  for (int m = 0; m < nl; m++) {                                                              \
    const jrec *pj = J + l->j[m];                                                             \
    const double *sh = rng[l->ra[m]].shift;                                                   \
    const double dx = xs - sh[0] - pj->x;                                                     \
    const double dy = ys - sh[1] - pj->y;                                                     \
    const double dz = zs - sh[2] - pj->z;                                                     \
    const double r = sqrt(l->r2[m]), ir = 1.0 / r;                                            \
    double w_, dwi, dwj;                                                                      \
    disph_kernel_shape(KT, KD, r * i2hi, &w_, &dwi);                                          \
    disph_kernel_shape(KT, KD, r * pj->i2h, &w_, &dwj);                                       \
    const double gi = nrmi * dwi * ir, gj = pj->nrm * dwj * ir; /* dW/dr / r */              \
    const double vx = vxi - pj->vx, vy = vyi - pj->vy, vz = vzi - pj->vz;                     \
    const double vdx = vx * dx + vy * dy + vz * dz;                                           \
    const double AB = Ai * pj->B;                                                             \
    const double gbar = 0.5 * (gi + gj);                                                      \
    double coef;                                                                              \
    if (GRADH) {                                                                              \
      coef = AB * gi + Ci * pj->D * gj;                                                       \
      du += AB * gi * vdx;                                                                    \
    } else {                                                                                  \
      coef = (AB + Ci * pj->D) * gbar;                                                        \
      du += AB * gbar * vdx;                                                                  \
    }                                                                                         \
    const double w = vdx * ir;                                                                \
    const double wneg = w < 0.0 ? w : 0.0;                                                    \
    const double vs = ci + pj->cs - beta * wneg;                                              \
    vsig = vs > vsig ? vs : vsig;                                                             \
    if (AV) { /* Pi_ij vanishes for receding pairs through wneg = 0 */                        \
      const double Pi = -half_alpha * 0.5 * (Fi + pj->F) * vs * wneg / (0.5 * (rhoi + pj->rho)); \
      const double mPi = pj->mass * Pi * gbar;                                                \
      coef += mPi;                                                                            \
      du += 0.5 * mPi * vdx;                                                                  \
    }                                                                                         \
    ax -= coef * dx;                                                                          \
    ay -= coef * dy;                                                                          \
    az -= coef * dz;                                                                          \
  }

static inline int force_one(const fdata *fd, const disph_ctx *ctx, const disph_range *rng, int nr,
                            size_t k, fout *o, flist *l, const int GRADH, const int AV) {
  const int nl = force_list(fd, ctx, rng, nr, k, l);
  if (nl < 0) return -1;
  const jrec *J = fd->J, *pi = J + k;
  const double xs = pi->x, ys = pi->y, zs = pi->z, vxi = pi->vx, vyi = pi->vy, vzi = pi->vz;
  const double i2hi = pi->i2h, nrmi = pi->nrm;
  const double Ai = pi->A, Ci = pi->C, ci = pi->cs, rhoi = pi->rho, Fi = pi->F;
  const double half_alpha = 0.5 * fd->alpha, beta = fd->beta;
  double ax = 0, ay = 0, az = 0, du = 0, vsig = 2.0 * ci;
  DISPH_KERNEL_DISPATCH(fd->ktype, fd->dim, FORCE_LOOP);
  o->acc[3 * k] = ax;
  o->acc[3 * k + 1] = ay;
  o->acc[3 * k + 2] = az;
  o->dudt[k] = du;
  o->vsig[k] = vsig;
  return 0;
}

#define FORCE_VARIANT(name, G, A)                                                             \
  static int name(const fdata *f, const disph_ctx *c, const disph_range *r, int nr, size_t k, \
                  fout *o, flist *l) {                                                        \
    return force_one(f, c, r, nr, k, o, l, G, A);                                             \
  }
FORCE_VARIANT(force_gradh_av, 1, 1)
FORCE_VARIANT(force_gradh, 1, 0)
FORCE_VARIANT(force_avg_av, 0, 1)
FORCE_VARIANT(force_avg, 0, 0)

int disph_forces_run(disph_ctx *ctx) {
  const size_t n = ctx->n;
  const int dim = ctx->dim;
  const disph_scheme_def *sch = disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME));
  disph_kernel_def kd;
  disph_kernel_init(&kd, disph_ctx_ipar(ctx, DISPH_PARAM_KERNEL), dim);
  fdata fd;
  fd.pos = ctx->pos;
  fd.ktype = kd.type, fd.dim = dim;
  fd.alpha = ctx->param[DISPH_PARAM_AV_ALPHA];
  fd.beta = ctx->param[DISPH_PARAM_AV_BETA];
  const int gradh = disph_ctx_ipar(ctx, DISPH_PARAM_GRADH);
  const int av = fd.alpha > 0;
  jrec *J = malloc(n * sizeof *J);
  double *buf = malloc(5 * n * sizeof(double));
  fout o;
  o.acc = malloc(3 * n * sizeof(double));
  o.dudt = malloc(n * sizeof(double));
  o.vsig = malloc(n * sizeof(double));
  double *dt = malloc(n * sizeof(double));
  if (!J || !buf || !o.acc || !o.dudt || !o.vsig || !dt) {
    free(J), free(buf), free(o.acc), free(o.dudt), free(o.vsig), free(dt);
    return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory in the force pass");
  }
  double *H2 = buf;
  fd.H2 = H2, fd.J = J;
  disph_coeffs cf = {buf + n, buf + 2 * n, buf + 3 * n, buf + 4 * n};
  for (size_t k = 0; k < n; k++) {
    const double ih = 0.5 / ctx->h[k];
    double nr = kd.sigma * ih;
    for (int d = 0; d < dim; d++) nr *= ih;
    H2[k] = 4.0 * ctx->h[k] * ctx->h[k];
    sch->force_coeffs(ctx, k, &cf);
    jrec *r = J + k;
    r->x = ctx->pos[3 * k], r->y = ctx->pos[3 * k + 1], r->z = ctx->pos[3 * k + 2];
    r->vx = ctx->vel[3 * k], r->vy = ctx->vel[3 * k + 1], r->vz = ctx->vel[3 * k + 2];
    r->i2h = ih;
    r->nrm = nr;
    r->A = cf.A[k], r->B = cf.B[k], r->C = cf.C[k], r->D = cf.D[k];
    r->cs = ctx->cs[k], r->rho = ctx->rho[k], r->F = ctx->balsara[k], r->mass = ctx->mass[k];
  }
  memcpy(o.acc, ctx->acc, 3 * n * sizeof(double));
  memcpy(o.dudt, ctx->dudt, n * sizeof(double));
  memcpy(o.vsig, ctx->vsig, n * sizeof(double));
  memcpy(dt, ctx->dt, n * sizeof(double));
  int (*fn)(const fdata *, const disph_ctx *, const disph_range *, int, size_t, fout *, flist *) =
      gradh ? (av ? force_gradh_av : force_gradh) : (av ? force_avg_av : force_avg);
  const double g[3] = {ctx->param[DISPH_PARAM_EXT_ACC_X], dim > 1 ? ctx->param[DISPH_PARAM_EXT_ACC_Y] : 0,
                       dim > 2 ? ctx->param[DISPH_PARAM_EXT_ACC_Z] : 0};
  const double cfl = ctx->param[DISPH_PARAM_CFL];
  int nomem = 0;
#pragma omp parallel num_threads(DISPH_NTHREADS(ctx))
  {
    disph_range *rng = NULL;
    int nr = 0, cr = 0;
    flist fl = {NULL, NULL, NULL, 0};
#pragma omp for schedule(dynamic, 4)
    for (int l = 0; l < ctx->tree.ngroups; l++) {
      const disph_cell *c = &ctx->tree.cells[ctx->tree.groups[l]];
      double Rg = 0;
      for (int k = c->start; k < c->start + c->count; k++)
        if (ctx->active[k] && 2.0 * ctx->h[k] > Rg) Rg = 2.0 * ctx->h[k];
      if (Rg == 0) continue;
      nr = 0;
      if (disph_cells_walk(ctx, c->lo, c->hi, Rg, 1, &rng, &nr, &cr)) {
#pragma omp atomic write
        nomem = 1;
        continue;
      }
      for (int k = c->start; k < c->start + c->count; k++) {
        if (!ctx->active[k]) continue;
        if (ctx->flags[k] & DISPH_FLAG_FIXED) {
          o.acc[3 * (size_t)k] = o.acc[3 * (size_t)k + 1] = o.acc[3 * (size_t)k + 2] = 0.0;
          o.dudt[k] = 0.0;
          o.vsig[k] = 2.0 * ctx->cs[k];
        } else {
          if (fn(&fd, ctx, rng, nr, (size_t)k, &o, &fl)) {
#pragma omp atomic write
            nomem = 1;
            break;
          }
          for (int d = 0; d < 3; d++) o.acc[3 * (size_t)k + d] += g[d];
        }
        dt[k] = cfl * 2.0 * ctx->h[k] / o.vsig[k];
      }
    }
    free(rng), free(fl.j), free(fl.ra), free(fl.r2);
  }
  free(buf);
  free(J);
  if (nomem) {
    free(o.acc), free(o.dudt), free(o.vsig), free(dt);
    return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory in the force pass");
  }
  free(ctx->acc), free(ctx->dudt), free(ctx->vsig), free(ctx->dt);
  ctx->acc = o.acc, ctx->dudt = o.dudt, ctx->vsig = o.vsig, ctx->dt = dt;
  return DISPH_OK;
}
