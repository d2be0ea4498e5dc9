/* forces.c -- the force pass: accelerations, du/dt, signal velocities.
 *
 * Every formulation enters through per-particle coefficients (scheme_*.c):
 *   a_i     = - sum_j (A_i B_j grad_i W(h_i) + C_i D_j grad_i W(h_j))      (grad-h)
 *   a_i     = - sum_j (A_i B_j + C_i D_j) gbar_ij                          (no grad-h)
 *   du_i/dt =   A_i sum_j B_j v_ij . grad_i W(h_i)   (or . gbar_ij)
 * with m_i C_i D_j = m_j A_j B_i, which makes pair forces antisymmetric and
 * the energy equation its exact partner.  With grad-h and a number-density h
 * the factor is per pair, f_ij = 1 - G_i / B_j (Hopkins 2013, B = the
 * weight), and the pair term becomes
 *   A_i (B_j - G_i) grad_i W(h_i) + D_j (C_i - E_i G_j) grad_i W(h_j),  E = C / B,
 * which keeps both properties (f then stays out of A and D).  Artificial viscosity (Monaghan
 * 1997, signal-velocity form) with the kernel-averaged gradient
 * gbar = (grad W(h_i) + grad W(h_j)) / 2:
 *   w = v_ij . e_ij < 0:  Pi_ij = -(alpha/2) Fbar (c_i + c_j - beta w) w / rhobar
 *   a_i -= m_j Pi_ij gbar,   du_i/dt += 1/2 m_j Pi_ij v_ij . gbar
 * Pairs are all j != i with r_ij < max(2h_i, 2h_j) (gather over both
 * supports, so results do not depend on the order of i and j or on threads).
 * As in the density pass, one walk per group gives candidate ranges (with
 * the cells' hmax), each leaf gathers its candidates into a flat buffer and
 * each particle compacts its pair list from it; the pair terms run two pairs
 * at a time (SIMD lanes, one partial sum per lane, added in a fixed order). */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/disph_internal.h"

#if defined(DISPH_SIMD) && defined(__x86_64__) && defined(__GNUC__) && \
    !defined(DISPH_NO_SIMD_DISPATCH)
#define DISPH_WIDE_FORCES 1
#endif

/* What the pair loop reads of a particle: one array per quantity (a run of
 * eight neighbours shares a cache line in each). */
typedef struct fdata {
  /* h: the pair loop forms 1/(2h) and the gradient norm sigma / (2h)^(D+1)
   * (dW/dr = nrm w'(r / 2h)) of both particles from it, with the operations
   * the pass's setup used when it held them (so the same bits) */
  const double *pos, *vel, *h;
  const double *B, *D, *G, *cs, *rho, *F, *mass;
  /* with the scheme's pair_product (PROD): B = m a and D = B f / b of a
   * neighbour formed from the arrays a, b it names (f only with grad-h's f,
   * GRADH 1), the operations of its force_coeffs, instead of read from B
   * and D */
  const double *pa, *pb, *f;
  /* A_i, C_i (and E_i = C_i / B_i) of the particle whose pairs are summed:
   * its coefficients again (the same bits as the setup's) */
  const disph_ctx *ctx;
  void (*coeffs)(const disph_ctx *ctx, size_t k, disph_coeffs *c);
  int ktype, dim;
  double sigma;
  double alpha, beta;
} fdata;

typedef struct fout {
  double *acc, *dudt, *vsig;
  double *duh; /* -(g-1) u f div v, div v with grad W(h_i) (= the hydrodynamic du/dt with
                  grad-h), or NULL */
} fout;

typedef struct flist {
  int *ix;    /* index into the candidate buffer */
  double *r2; /* squared distance */
  int cap;
} flist;

static int flist_grow(flist *l, int need) {
  if (need <= l->cap) return 0;
  int c = l->cap ? l->cap : 512;
  while (c < need) c *= 2;
  int *ix = disph_realloc(l->ix, (size_t)c * sizeof *ix);
  if (ix) l->ix = ix;
  double *r2 = disph_realloc(l->r2, (size_t)c * sizeof *r2);
  if (r2) l->r2 = r2;
  if (!ix || !r2) return -1;
  l->cap = c;
  return 0;
}

/* Pairs of particle k: j != i with r_ij < max(2h_i, 2h_j) among the
 * candidates b (distances of 64 candidates at a time with a bit mask of the
 * pairs, whose set bits are then stored in ascending order), padded up to
 * DISPH_LANES with entries that contribute nothing: particle i itself
 * (buffer entry `self`, at zero separation) seen at r = 2 H_i, where both
 * kernels vanish.  Returns the padded length. */
static int force_list(const disph_cand *b, double x0, double y0, double z0, double Hi2, int self,
                      flist *l, int *nlp) {
  const int nb = b->n;
  if (flist_grow(l, 2 * nb + DISPH_LANES)) return -1;
  const double *restrict bx = b->x, *restrict by = b->y, *restrict bz = b->z;
  const double *restrict H2 = b->a;
  double *restrict d2 = l->r2 + nb + DISPH_LANES; /* scratch */
  double *restrict rl = l->r2;
  int *restrict il = l->ix;
  int nl = disph_list_f(bx, by, bz, H2, nb, x0, y0, z0, Hi2, rl, il, d2);
  *nlp = nl;
  for (; nl % DISPH_LANES; nl++) rl[nl] = 4.0 * Hi2, il[nl] = self;
  return nl;
}

/* The pair terms, written once for scalars and SIMD lanes (T, SEL, SQRT,
 * SHAPE, ZERO); r2, dx, dy, dz, vx, vy, vz (v_ij), and the neighbour's
 * i2hj, nrmj, Bj, Dj, Gj, csj, rhoj, Fj, mj are in scope (GRADH: 1 the
 * formulation's h, 2 a number-density h with the pair factor); AX .. VS accumulate (DU the
 * hydrodynamic du/dt, DV the viscous heating, DZ (ZDIV: a scheme with an evolved
 * weight, needs_vrate, without grad-h) the hydrodynamic du/dt with grad W(h_i) alone,
 * which gives the volume rate d ln dV/dt of the weight update
 * rate). */
#define PAIR_TERMS(T, SEL, SQRT, SHAPE, ZERO, KT, KD, AX, AY, AZ, DU, DV, DZ, VS)                   \
  do {                                                                                        \
    const T r = SQRT(r2), ir = 1.0 / r;                                                       \
    T w_, dwi, dwj;                                                                           \
    SHAPE(KT, KD, r * i2hi, &w_, &dwi);                                                       \
    SHAPE(KT, KD, r * i2hj, &w_, &dwj);                                                       \
    const T gi = nrmi * dwi * ir, gj = nrmj * dwj * ir; /* dW/dr / r */                      \
    const T vdx = vx * dx + vy * dy + vz * dz;                                                \
    const T AB = Ai * Bj;                                                                     \
    const T gbar = 0.5 * (gi + gj);                                                           \
    T coef;                                                                                   \
    if (GRADH == 2) {                                                                         \
      const T ABf = Ai * (Bj - Gi);                                                           \
      coef = ABf * gi + Dj * (Ci - Ei * Gj) * gj;                                             \
      DU += ABf * gi * vdx;                                                                   \
    } else if (GRADH) {                                                                       \
      coef = AB * gi + Ci * Dj * gj;                                                          \
      DU += AB * gi * vdx;                                                                    \
    } else {                                                                                  \
      coef = (AB + Ci * Dj) * gbar;                                                           \
      DU += AB * gbar * vdx;                                                                  \
      if (ZDIV) DZ += AB * gi * vdx;                                                          \
    }                                                                                         \
    const T w = vdx * ir;                                                                     \
    const T wneg = SEL(w < 0.0, w, ZERO);                                                     \
    const T vs = ci + csj - beta * wneg;                                                      \
    VS = SEL(vs > VS, vs, VS);                                                                \
    if (AV) { /* Pi_ij vanishes for receding pairs through wneg = 0 */                        \
      const T Pi = -half_alpha * 0.5 * (Fi + Fj) * vs * wneg / (0.5 * (rhoi + rhoj));         \
      const T mPi = mj * Pi * gbar;                                                           \
      coef += mPi;                                                                            \
      DV += 0.5 * mPi * vdx;                                                                  \
    }                                                                                         \
    AX -= coef * dx;                                                                          \
    AY -= coef * dy;                                                                          \
    AZ -= coef * dz;                                                                          \
  } while (0)

#define SQRT1(x) sqrt(x)
/* What the pair terms read of the neighbour (or of T's lanes), with GV(f)
 * gathering array fd->f for it and ZERO of type T: its mass, B and D (with
 * PROD formed from m, a, f and b as the scheme's force_coeffs forms them),
 * c_s, rho, the Balsara factor and G.  One list for the scalar, two- and
 * four-wide loops. */
#define PAIR_FIELDS(T, GV, ZERO)                                                              \
  const T mj = GV(mass);                                                                      \
  const T Bj = PROD ? mj * GV(pa) : GV(B);                                                    \
  const T Dj = PROD ? (GRADH == 1 ? Bj * GV(f) : Bj) / GV(pb) : GV(D);                        \
  const T csj = GV(cs), rhoj = GV(rho), Fj = GV(F);                                           \
  const T Gj = GRADH == 2 ? GV(G) : ZERO
/* 1/(2h) and the gradient norm sigma / (2h)^(D+1) of a particle (or of T's
 * lanes) from its h, with sigma and dimc in scope: the operations the pass's
 * setup used when it held them (so the same bits) */
#define PAIR_NORMS(T, I2H, NRM, HV)                                                           \
  const T I2H = 0.5 / (HV);                                                                   \
  T NRM = sigma * I2H;                                                                        \
  for (int d_ = 0; d_ < dimc; d_++) NRM *= I2H
#ifdef DISPH_SIMD
#define G2(f) ((disph_v2d){fd->f[j0], fd->f[j1]})
#define FORCE_BODY2(KT, KD)                                                                    \
    const int b0 = l->ix[m], b1 = l->ix[m + 1];                                               \
    const size_t j0 = (size_t)bj[b0], j1 = (size_t)bj[b1];                                    \
    disph_v2d r2;                                                                             \
    DISPH_V2_LOAD(r2, l->r2 + m);                                                             \
    const disph_v2d dx = xs - (disph_v2d){bx[b0], bx[b1]};                                    \
    const disph_v2d dy = ys - (disph_v2d){by[b0], by[b1]};                                    \
    const disph_v2d dz = zs - (disph_v2d){bz[b0], bz[b1]};                                    \
    const disph_v2d vx = vxi - (disph_v2d){vel[3 * j0], vel[3 * j1]};                         \
    const disph_v2d vy = vyi - (disph_v2d){vel[3 * j0 + 1], vel[3 * j1 + 1]};                 \
    const disph_v2d vz = vzi - (disph_v2d){vel[3 * j0 + 2], vel[3 * j1 + 2]};                 \
    PAIR_NORMS(disph_v2d, i2hj, nrmj, G2(h));                                                \
    PAIR_FIELDS(disph_v2d, G2, zero);                                                         \
    PAIR_TERMS(disph_v2d, DISPH_SEL2, disph_v2_sqrt, disph_kernel_shape2, zero, KT, KD, ax,   \
               ay, az, du, dv, dvz, vsig);
#define FORCE_LOOP(KT, KD)                                                                     \
  for (int m = 0; m < nl; m += 2) {                                                           \
    FORCE_BODY2(KT, KD)                                                                       \
  }
#ifdef DISPH_WIDE_FORCES
/* Four pairs at a time (AVX2): the pair terms of four entries at once, each
 * added into the lane of the two-lane loop in the same order (entries m,
 * m + 1 into lanes 0, 1, then m + 2, m + 3), so the same bits.  The terms go
 * through zeroed temporaries: t -= p gives -p (or +0), and acc + (-p) is
 * acc - p; an accumulator that starts at +0 is never -0, so a +0 for -0
 * changes nothing.  The last two entries (nl = 2 mod 4) run two wide. */
#define G4(f) ((disph_v4d){fd->f[j0], fd->f[j1], fd->f[j2], fd->f[j3]})
#define C4(a) ((disph_v4d){(a)[b0], (a)[b1], (a)[b2], (a)[b3]})
/* two correctly rounded halves (the compiler merges the repeated roots) */
#define V4_SQRT(x)                                                                            \
  ((disph_v4d){disph_v2_sqrt((disph_v2d){(x)[0], (x)[1]})[0],                                 \
               disph_v2_sqrt((disph_v2d){(x)[0], (x)[1]})[1],                                 \
               disph_v2_sqrt((disph_v2d){(x)[2], (x)[3]})[0],                                 \
               disph_v2_sqrt((disph_v2d){(x)[2], (x)[3]})[1]})
#define V4_SHAPE(type, dim, q, w, dw) DISPH_SHAPE_BODY(disph_v4d, V4_POS, V4_SEL, type, dim, q, w, dw)
#define V4_MAX_INTO2(acc, v)                                                                  \
  do {                                                                                        \
    const disph_v2d lo_ = {(v)[0], (v)[1]}, hi_ = {(v)[2], (v)[3]};                           \
    acc = DISPH_SEL2(lo_ > acc, lo_, acc);                                                    \
    acc = DISPH_SEL2(hi_ > acc, hi_, acc);                                                    \
  } while (0)
#define FORCE_LOOP4(KT, KD)                                                                    \
  {                                                                                           \
  int m = 0;                                                                                  \
  for (; m + 4 <= nl; m += 4) {                                                               \
    const int b0 = l->ix[m], b1 = l->ix[m + 1], b2 = l->ix[m + 2], b3 = l->ix[m + 3];         \
    const size_t j0 = (size_t)bj[b0], j1 = (size_t)bj[b1], j2 = (size_t)bj[b2],               \
                 j3 = (size_t)bj[b3];                                                         \
    disph_v4d r2;                                                                             \
    memcpy(&r2, l->r2 + m, sizeof r2);                                                        \
    const disph_v4d dx = xs - C4(bx), dy = ys - C4(by), dz = zs - C4(bz);                     \
    const disph_v4d vx = vxi - (disph_v4d){vel[3 * j0], vel[3 * j1], vel[3 * j2], vel[3 * j3]}; \
    const disph_v4d vy =                                                                      \
        vyi - (disph_v4d){vel[3 * j0 + 1], vel[3 * j1 + 1], vel[3 * j2 + 1], vel[3 * j3 + 1]}; \
    const disph_v4d vz =                                                                      \
        vzi - (disph_v4d){vel[3 * j0 + 2], vel[3 * j1 + 2], vel[3 * j2 + 2], vel[3 * j3 + 2]}; \
    PAIR_NORMS(disph_v4d, i2hj, nrmj, G4(h));                                                \
    PAIR_FIELDS(disph_v4d, G4, zero4);                                                        \
    disph_v4d tax = zero4, tay = zero4, taz = zero4, tdu = zero4, tdv = zero4, tdz = zero4,   \
              tvs = (disph_v4d){-INFINITY, -INFINITY, -INFINITY, -INFINITY};                  \
    PAIR_TERMS(disph_v4d, V4_SEL, V4_SQRT, V4_SHAPE, zero4, KT, KD, tax, tay, taz, tdu, tdv,  \
               tdz, tvs);                                                                     \
    V4_INTO2(ax, tax, +=);                                                                    \
    V4_INTO2(ay, tay, +=);                                                                    \
    V4_INTO2(az, taz, +=);                                                                    \
    V4_INTO2(du, tdu, +=);                                                                    \
    if (AV) V4_INTO2(dv, tdv, +=);                                                            \
    if (ZDIV) V4_INTO2(dvz, tdz, +=);                                                         \
    V4_MAX_INTO2(vsig, tvs);                                                                  \
  }                                                                                           \
  for (; m < nl; m += 2) {                                                                    \
    FORCE_BODY2(KT, KD)                                                                       \
  }                                                                                           \
  }
#endif
#else
#define G1(f) (fd->f[j])
#define FORCE_LOOP(KT, KD)                                                                     \
  for (int m = 0; m < nl; m += DISPH_LANES)                                                   \
    for (int q = 0; q < DISPH_LANES; q++) {                                                   \
      const int bm = l->ix[m + q];                                                            \
      const size_t j = (size_t)bj[bm];                                                        \
      const double r2 = l->r2[m + q];                                                         \
      const double dx = xs - bx[bm], dy = ys - by[bm], dz = zs - bz[bm];                      \
      const double vx = vxi - vel[3 * j], vy = vyi - vel[3 * j + 1], vz = vzi - vel[3 * j + 2]; \
      PAIR_NORMS(double, i2hj, nrmj, fd->h[j]);                                               \
      PAIR_FIELDS(double, G1, 0.0);                                                           \
      PAIR_TERMS(double, DISPH_SEL1, SQRT1, disph_kernel_shape, 0.0, KT, KD, ax[q], ay[q],    \
                 az[q], du[q], dv[q], dvz[q], vsig[q]);                                        \
    }
#endif

static inline __attribute__((always_inline)) int force_one(const fdata *fd, const disph_cand *b, size_t k, int self, fout *o,
                            flist *l, const int GRADH, const int AV, const int ZDIV,
                            const int WIDE, const int PROD) {
  const double *xi = fd->pos + 3 * k, *vi = fd->vel + 3 * k, *restrict vel = fd->vel;
  int nreal;
  disph_coeffs cf;
  fd->coeffs(fd->ctx, k, &cf);
  const double Hi2 = 4.0 * fd->h[k] * fd->h[k]; /* (2h_i)^2 */
  const int nl = force_list(b, xi[0], xi[1], xi[2], Hi2, self, l, &nreal);
  if (nl < 0) return -1;
  const double *restrict bx = b->x, *restrict by = b->y, *restrict bz = b->z;
  const int *restrict bj = b->j;
  const double xs = xi[0], ys = xi[1], zs = xi[2], vxi = vi[0], vyi = vi[1], vzi = vi[2];
  const double sigma = fd->sigma;
  const int dimc = fd->dim;
  PAIR_NORMS(double, i2hi, nrmi, fd->h[k]);
  const double Ai = cf.A, Ci = cf.C, ci = fd->cs[k], rhoi = fd->rho[k], Fi = fd->F[k];
  const double Ei = GRADH == 2 ? cf.C / cf.B : 0.0, Gi = GRADH == 2 ? fd->G[k] : 0.0;
  const double half_alpha = 0.5 * fd->alpha, beta = fd->beta;
#ifdef DISPH_SIMD
  const disph_v2d zero = DISPH_V2_SET1(0.0);
  disph_v2d ax = zero, ay = zero, az = zero, du = zero, dv = zero, dvz = zero,
            vsig = DISPH_V2_SET1(2.0 * ci);
#else
  double ax[DISPH_LANES] = {0}, ay[DISPH_LANES] = {0}, az[DISPH_LANES] = {0},
         du[DISPH_LANES] = {0}, dv[DISPH_LANES] = {0}, dvz[DISPH_LANES] = {0},
         vsig[DISPH_LANES];
  for (int q = 0; q < DISPH_LANES; q++) vsig[q] = 2.0 * ci;
#endif
#ifdef DISPH_WIDE_FORCES
  const disph_v4d zero4 = {0.0, 0.0, 0.0, 0.0};
  if (WIDE) DISPH_KERNEL_DISPATCH(fd->ktype, fd->dim, FORCE_LOOP4);
  else
#else
  (void)WIDE;
#endif
    DISPH_KERNEL_DISPATCH(fd->ktype, fd->dim, FORCE_LOOP);
  o->acc[3 * k] = ax[0] + ax[1];
  o->acc[3 * k + 1] = ay[0] + ay[1];
  o->acc[3 * k + 2] = az[0] + az[1];
  const double duh = du[0] + du[1];
  o->dudt[k] = duh + (dv[0] + dv[1]);
  if (o->duh) o->duh[k] = ZDIV ? dvz[0] + dvz[1] : duh;
  o->vsig[k] = vsig[0] > vsig[1] ? vsig[0] : vsig[1];
  return 0;
}

#define FORCE_VARIANT(name, G, A, Z, W, M)                                                    \
  static int name(const fdata *f, const disph_cand *b, size_t k, int self, fout *o,         \
                  flist *l) {                                                                 \
    return force_one(f, b, k, self, o, l, G, A, Z, W, M);                                     \
  }
/* the six loops of a coefficient source: MS empty (B, D from the buffer)
 * or _prod (formed in the pair loop, the scheme's pair_product) */
#define FORCE_VARIANTS6(SFX, ATTR, W, M, MS)                                                     \
  ATTR FORCE_VARIANT(force_gradh_av##MS##SFX, 1, 1, 0, W, M)                                     \
  ATTR FORCE_VARIANT(force_gradh##MS##SFX, 1, 0, 0, W, M)                                        \
  /* grad-h with a number-density h: the pair factor f_ij = 1 - G_i / B_j */                 \
  ATTR FORCE_VARIANT(force_gradhn_av##MS##SFX, 2, 1, 0, W, M)                                    \
  ATTR FORCE_VARIANT(force_gradhn##MS##SFX, 2, 0, 0, W, M)                                       \
  ATTR FORCE_VARIANT(force_avg_av##MS##SFX, 0, 1, 0, W, M)                                       \
  ATTR FORCE_VARIANT(force_avg##MS##SFX, 0, 0, 0, W, M)
#define FORCE_VARIANTS(SFX, ATTR, W)                                                             \
  FORCE_VARIANTS6(SFX, ATTR, W, 0, )                                                           \
  FORCE_VARIANTS6(SFX, ATTR, W, 1, _prod)                                                      \
  /* an evolved weight without grad-h also needs div v with grad W(h_i) alone */             \
  ATTR FORCE_VARIANT(force_avg_av_zdiv##SFX, 0, 1, 1, W, 0)                                      \
  ATTR FORCE_VARIANT(force_avg_zdiv##SFX, 0, 0, 1, W, 0)
FORCE_VARIANTS(, , 0)
#ifdef DISPH_WIDE_FORCES
/* the same loops compiled for AVX2 (VEX encoding, 16 named registers for
 * fewer spills): the same operations, so the same bits */
FORCE_VARIANTS(_avx2, __attribute__((target("avx2"))), 1)
#endif

/* What the leaves of one force pass share. */
typedef struct fpass {
  const disph_ctx *ctx;
  fdata fd;
  fout o;
  double g[3];
  int (*fn)(const fdata *, const disph_cand *, size_t, int, fout *, flist *);
} fpass;

static void force_fini(void *user, void *tls) {
  (void)user;
  flist *fl = tls;
  free(fl->ix), free(fl->r2);
}

static int force_leaf(void *user, void *tls, const disph_cand *cb, const disph_cell *lf,
                      double Rl) {
  (void)Rl;
  fpass *p = user;
  const disph_ctx *ctx = p->ctx;
  fout *o = &p->o;
  const int ls = lf->start, le = lf->start + lf->count;
  for (int k = ls; k < le; k++) {
    if (!ctx->active[k]) continue;
    if (ctx->flags[k] & DISPH_FLAG_FIXED) {
      o->acc[3 * (size_t)k] = o->acc[3 * (size_t)k + 1] = o->acc[3 * (size_t)k + 2] = 0.0;
      o->dudt[k] = 0.0;
      if (o->duh) o->duh[k] = 0.0;
      o->vsig[k] = 2.0 * ctx->cs[k];
    } else {
      if (p->fn(&p->fd, cb, (size_t)k, cb->n + (k - ls), o, tls)) return -1;
      for (int d = 0; d < 3; d++) o->acc[3 * (size_t)k + d] += p->g[d];
    }
    /* the Courant step CFL 2h/vsig is derived from h and vsig where read
     * (disph_courant_dt; vsig = 0, a zero sound speed, e.g. a callback EOS
     * or a stiffened gas in tension, and no approaching neighbour: no
     * Courant limit, DBL_MAX rather than inf, never DISPH_OK with a
     * non-finite output; found by tests/fuzz) */
  }
  return 0;
}

/* a non-finite output of active particle k */
static int force_bad(const disph_ctx *ctx, const void *user, const double *aux, size_t k) {
  (void)aux;
  const fout *o = user;
  const double *a = o->acc + 3 * k;
  return !(isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]) && isfinite(o->dudt[k]) &&
           o->vsig[k] >= 0 && isfinite(o->vsig[k]) && isfinite(disph_courant_dt(ctx, k)));
}

int disph_forces_run(disph_ctx *ctx) {
  const size_t n = ctx->n;
  const int dim = ctx->dim;
  const disph_scheme_def *sch = disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME));
  disph_kernel_def kd;
  disph_kernel_init(&kd, disph_ctx_ipar(ctx, DISPH_PARAM_KERNEL), dim);
  fpass P;
  memset(&P, 0, sizeof P);
  P.ctx = ctx;
  fdata fd;
  fd.ktype = kd.type, fd.dim = dim, fd.sigma = kd.sigma;
  fd.alpha = ctx->param[DISPH_PARAM_AV_ALPHA];
  fd.beta = ctx->param[DISPH_PARAM_AV_BETA];
  const int gradh = disph_ctx_ipar(ctx, DISPH_PARAM_GRADH);
  const int avsw = disph_ctx_ipar(ctx, DISPH_PARAM_AV_SWITCH) != DISPH_AV_SWITCH_NONE;
  if (avsw) fd.alpha = 1.0; /* alpha_i enters through F' = alpha_i F_i */
  const int av = fd.alpha > 0;
  const int gradhn = gradh && disph_ctx_ipar(ctx, DISPH_PARAM_H_WEIGHT) == DISPH_H_WEIGHT_NUMBER;
  /* B and D formed in the pair loop (the scheme's pair_product) where f is
   * what the loop assumes: held with grad-h's f (GRADH 1), absent (1)
   * otherwise */
  const int prod = sch->pair_product && !sch->needs_vrate &&
                   (gradh && !gradhn ? ctx->f != NULL : ctx->f == NULL);
  /* the coefficient buffer: B, D (unless prod), and alpha F (a viscosity
   * switch) only when used: what the pair terms read of a neighbour beyond
   * the particle arrays (A, C, C / B of the particle itself, (2h)^2, 1/(2h)
   * and the gradient norm are computed again where needed) */
  const size_t nbuf = (prod ? 0 : 2) + (avsw ? 1 : 0);
  const int ew = sch->end_forces != NULL; /* the scheme reads the hydrodynamic du/dt */
  /* in the context's pass buffer (kept between passes): the coefficients,
   * then the hydrodynamic du/dt; none at all for a pair_product scheme
   * (disph) without a switch */
  const size_t nb = nbuf + (ew ? 1 : 0);
  double *buf = nb ? disph_ws_take(ctx, DISPH_WS_PASS, nb * n * sizeof(double)) : NULL;
  if (nb && !buf) return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory in the force pass");
  double *duh = ew ? buf + nbuf * n : NULL;
  /* The outputs are written in place (an active particle's by the thread of
   * its leaf; the pair loop reads none of them): from here until the pass
   * succeeds they are not valid, and a failed pass leaves them invalid
   * (disph_compute_forces then reports DISPH_ERR_STATE for them).  Inactive
   * particles keep their values. */
  disph_invalidate(ctx, DISPH_STALE_FORCES);
  fout o;
  o.acc = ctx->acc, o.dudt = ctx->dudt, o.vsig = ctx->vsig, o.duh = duh;
  double *B = prod ? NULL : buf, *D = prod ? NULL : buf + n;
  fd.pos = ctx->pos, fd.vel = ctx->vel, fd.h = ctx->h;
  fd.B = B, fd.D = D, fd.G = ctx->G;
  fd.pa = fd.pb = NULL, fd.f = ctx->f;
  if (prod) sch->pair_product(ctx, &fd.pa, &fd.pb);
  fd.ctx = ctx, fd.coeffs = sch->force_coeffs;
  fd.cs = ctx->cs, fd.rho = ctx->rho, fd.F = ctx->balsara, fd.mass = ctx->mass;
  double *Fa = avsw ? buf + (nbuf - 1) * n : NULL; /* alpha_i F_i with a switch */
  if (Fa) fd.F = Fa;
  const int nt = DISPH_PAR_THREADS(ctx, n);
  (void)nt; /* unused without OpenMP */
  if (!prod || Fa) {
#pragma omp parallel for num_threads(nt) schedule(static)
    for (size_t k = 0; k < n; k++) {
      if (!prod) {
        disph_coeffs cf;
        sch->force_coeffs(ctx, k, &cf);
        B[k] = cf.B, D[k] = cf.D;
      }
      if (Fa) Fa[k] = ctx->alpha[k] * ctx->balsara[k];
    }
  }
  const int vr = sch->needs_vrate;
#define FORCE_PICK6(MS, SFX)                                                                  \
  (gradhn  ? (av ? force_gradhn_av##MS##SFX : force_gradhn##MS##SFX)                          \
   : gradh ? (av ? force_gradh_av##MS##SFX : force_gradh##MS##SFX)                            \
           : (av ? force_avg_av##MS##SFX : force_avg##MS##SFX))
#define FORCE_PICK(SFX)                                                                       \
  (prod ? FORCE_PICK6(_prod, SFX)                                                             \
   : !gradh && vr ? (av ? force_avg_av_zdiv##SFX : force_avg_zdiv##SFX) : FORCE_PICK6(, SFX))
#ifdef DISPH_WIDE_FORCES
  P.fn = disph_scan_get_level() >= 1 ? FORCE_PICK(_avx2) : FORCE_PICK();
#else
  P.fn = FORCE_PICK();
#endif
#undef FORCE_PICK
#undef FORCE_PICK6
  P.g[0] = ctx->param[DISPH_PARAM_EXT_ACC_X];
  P.g[1] = dim > 1 ? ctx->param[DISPH_PARAM_EXT_ACC_Y] : 0;
  P.g[2] = dim > 2 ? ctx->param[DISPH_PARAM_EXT_ACC_Z] : 0;
  P.fd = fd;
  P.o = o;
  disph_ngb_loop lp;
  memset(&lp, 0, sizeof lp);
  lp.margin = 1.0;
  lp.use_reach = 1;
  lp.aux = NULL; /* the candidates carry (2h)^2 */
  lp.tls_size = sizeof(flist);
  lp.user = &P;
  lp.visit = NULL; /* inactive particles keep their outputs in place */
  lp.leaf = force_leaf;
  lp.fini = force_fini;
  const int nomem = disph_ngb_run(ctx, &lp);
  if (nomem) return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory in the force pass");
  if (ew) {
#pragma omp parallel for num_threads(nt) schedule(static)
    for (size_t k = 0; k < n; k++)
      if (ctx->active[k]) sch->end_forces(ctx, k, duh[k]);
  }
  /* never OK with a non-finite output: the first such particle is named */
  const size_t kbad = disph_first_bad(ctx, force_bad, &o, NULL);
  if (kbad < n) {
    const size_t k = kbad;
    const double *a = o.acc + 3 * k;
    const char *bad = !(isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2])) ? "acceleration"
                      : !isfinite(o.dudt[k])                               ? "du/dt"
                      : !(o.vsig[k] >= 0 && isfinite(o.vsig[k]))           ? "signal velocity"
                                                                           : "Courant time step";
    return disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                            "particle %d has a non-finite %s after the force pass (a = "
                            "(%g, %g, %g), du/dt = %g; rho = %g, P = %g, h = %g, |v| "
                            "large or values beyond the double range?)",
                            ctx->order[k], bad, a[0], a[1], a[2], o.dudt[k], ctx->rho[k],
                            disph_P(ctx, k), ctx->h[k]);
  }
  return DISPH_OK;
}
