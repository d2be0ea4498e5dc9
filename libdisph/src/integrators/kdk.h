/* kdk.h -- the kick-drift-kick core the integrators are built from (internal).
 *
 * disph_step (api.c) validates its arguments and hands one of the
 * integrators to disph_kdk_run, which brings density and forces up to date
 * (the opening passes), calls the integrator and keeps the clock:
 *   disph_step_global      (global.c)    one step dt for every particle;
 *   disph_step_individual  (timebins.c)  power-of-two steps per particle.
 * Both use the pieces below: the configuration and the evolved quantities
 * (disph_kdk_init), the steps the particles ask for (disph_kdk_scan_dt) and
 * the messages when one is not positive or stalls, the backup of the state
 * in a named layout, the per-particle kick, drift and check, and the two
 * ends of a step: disph_kdk_restore on failure, disph_kdk_commit (the run's
 * statistics) on success. */
#ifndef DISPH_KDK_H
#define DISPH_KDK_H

#include <math.h>

#include "core/disph_internal.h"
#include "integrators/integrate.h"

/* ---- The evolved quantities ----------------------------------------------
 * Besides x and v a particle carries the quantities the integrator evolves:
 *  - kicked ones, q(t) from q(0) and the rate of the last force pass: u
 *    (always, at offset DISPH_Q_U) and the weight Z of a scheme that evolves
 *    it (sch->kick_weight; after u, its kick reads u's);
 *  - carried ones, changed by a pass of the step instead of a kick, which a
 *    failed step must restore: the switched alpha (disph_av_switch_update,
 *    after the step's density pass).
 * The kicked ones of particle k are handled as a record q[0 .. nq) (offsets
 * DISPH_Q_U, kd->iz, ...); an integrator keeps such records (after v, see
 * DISPH_KS_*) for the state at the start of a step and the half-kicked one.
 * The backup holds both kinds.  A new quantity (a material's damage or
 * deviatoric stress, ...) is added in three places, then the backup, the
 * restore and both integrators carry it:
 *   1. disph_kdk_init: its array in kd->qa (kicked, with its offset) or
 *      kd->ca (carried), when the configuration evolves it;
 *   2. disph_kdk_kick_q: its kick (kicked ones);
 *   3. disph_kdk_check: what a valid value is after the closing kick.
 * (Self-gravity adds none: it adds to acc, which the kicks of v read.) */
enum { DISPH_Q_U = 0 };
#define DISPH_KDK_MAXQ 4 /* kicked quantities at most */
#define DISPH_KDK_MAXC 2 /* carried quantities at most */

/* An integrator's per-particle state record: v (3), then the kicked
 * quantities (kd->nq): kd->ns = DISPH_KS_Q + kd->nq doubles. */
enum { DISPH_KS_V = 0, DISPH_KS_Q = 3 };

/* The backup record of a particle (caller order, kd->bstride doubles): pos,
 * vel, h, the kicked quantities (kd->nq, as in q) and the carried ones
 * (kd->nc) from offset kd->bk_c. */
enum { DISPH_BK_POS = 0, DISPH_BK_VEL = 3, DISPH_BK_H = 6, DISPH_BK_Q = 7 };

typedef struct disph_kdk {
  disph_ctx *ctx;
  const disph_scheme_def *sch;
  size_t n;
  int dim;
  double ufl;            /* DISPH_PARAM_U_FLOOR */
  int sw;                /* a viscosity switch evolves alpha */
  int nq, iz;            /* kicked quantities; the offset of Z in q (-1: not evolved) */
  double **qa[DISPH_KDK_MAXQ]; /* their arrays in the context (offset order) */
  int nc;                /* carried quantities */
  double **ca[DISPH_KDK_MAXC];
  size_t ns;             /* doubles of a state record (DISPH_KS_*) */
  size_t bstride, bk_c;  /* doubles of a backup record; offset of the carried ones */
  double *bk;            /* the backup (disph_kdk_backup), n records */
  long clips;            /* u_clips and e_clipped of the run so far, committed on success */
  double added;
  /* the per-particle work runs in parallel over fixed chunks of DISPH_CHUNK
   * particles whose results are combined in chunk order (cr: nch of them),
   * so that every outcome is the same for any thread count */
  size_t nch;
  int nt;
  disph_chunk_res *cr;
} disph_kdk;

/* An integrator: advances ctx by at most dt_max (the step taken to
 * *dt_taken, may be NULL).  status is the result of the opening passes:
 * nonzero only with an exchange function, where the integrator must still
 * meet the other processes at DISPH_EXCHANGE_DT (and then return it). */
typedef int (*disph_integrator_fn)(disph_ctx *ctx, int status, double dt_max, double *dt_taken);
int disph_step_global(disph_ctx *ctx, int status, double dt_max, double *dt_taken);
int disph_step_individual(disph_ctx *ctx, int status, double dt_max, double *dt_taken);

/* The opening passes, the integrator and the clock (DISPH_STAT_LIB_SECONDS);
 * clears the error on success. */
int disph_kdk_run(disph_ctx *ctx, disph_integrator_fn integrate, double dt_max, double *dt_taken);

/* The configuration of a step, with kd->cr allocated (kd->cr NULL when out of
 * memory: the caller reports it).  disph_kdk_free frees cr. */
void disph_kdk_init(disph_kdk *kd, disph_ctx *ctx);
void disph_kdk_free(disph_kdk *kd);
/* doubles a particle of the backup and of a state record in ctx's current
 * configuration (for the size of a work buffer before a step) */
size_t disph_kdk_backup_doubles(const disph_ctx *ctx);
size_t disph_kdk_state_doubles(const disph_ctx *ctx);

/* The steps the particles ask for (disph_particle_dt): the smallest, min(x0,
 * ...) with the first smallest (the last NaN) winning, the particle that set
 * it (n: x0) and its criterion; the largest; the first particle whose step
 * is not positive or not finite (n: none).  With every_particle also the
 * fixed and inactive ones.  Uses kd->cr. */
typedef struct disph_dt_scan {
  double dt, dmax;
  size_t k, kbad;
  int why;
} disph_dt_scan;
void disph_kdk_scan_dt(disph_kdk *kd, double x0, int every_particle, disph_dt_scan *s);
/* DISPH_ERR_NONPHYSICAL for the step dt that is not positive (or finite),
 * naming particle k (n: none) and the criterion why */
int disph_kdk_dt_error(disph_kdk *kd, double dt, size_t k, int why);
/* DISPH_OK, or DISPH_ERR_NONPHYSICAL if the step dt that particle k (n:
 * none, no error) set by criterion why is below DT_MIN or DT_STALL times the
 * run's largest step: the message names the particle, the criterion and its
 * neighbours */
int disph_kdk_stall(disph_kdk *kd, double dt, size_t k, int why);

/* The backup: the state of every particle into bk (n records of
 * kd->bstride doubles, caller order); kd->bk = bk. */
void disph_kdk_backup(disph_kdk *kd, double *bk);
/* The backup record of the particle with caller index i. */
static inline const double *disph_kdk_bk(const disph_kdk *kd, size_t i) {
  return kd->bk + kd->bstride * i;
}
/* On failure: the state from the backup, the cells for it (keeping the
 * error message), no valid density or forces. */
void disph_kdk_restore(disph_kdk *kd);
/* On success: the run's statistics and clock after a step of dt (substeps
 * and particle updates for DISPH_STAT_SUBSTEPS, _UPDATES), dt to *dt_taken. */
void disph_kdk_commit(disph_kdk *kd, double dt, long substeps, long updates, double *dt_taken);

/* ---- Per particle (sorted index k) ---------------------------------------- */
/* the kicked quantities of particle k from the context into q, and back */
static inline void disph_kdk_q_get(const disph_kdk *kd, size_t k, double *q) {
  for (int j = 0; j < kd->nq; j++) q[j] = (*kd->qa[j])[k];
}
static inline void disph_kdk_q_set(const disph_kdk *kd, size_t k, const double *q) {
  for (int j = 0; j < kd->nq; j++) (*kd->qa[j])[k] = q[j];
}

/* v = v0 + a t (the dim components; v may be v0) */
static inline void disph_kdk_kick_v(const disph_kdk *kd, size_t k, const double *v0, double t,
                                    double *v) {
  const double *a = kd->ctx->acc + 3 * k;
  for (int d = 0; d < kd->dim; d++) v[d] = v0[d] + a[d] * t;
}

/* Every kicked quantity of particle k over a time t: q from q0 and the rates
 * of the last force pass (q may not be q0).  u never drops below
 * max(U_FLOOR, u/2): such clips count in *clips, the energy they add goes
 * to *added.  A new quantity's kick goes here, after those it reads. */
static inline void disph_kdk_kick_q(const disph_kdk *kd, size_t k, const double *q0, double t,
                                    double *q, long *clips, double *added) {
  const disph_ctx *ctx = kd->ctx;
  q[DISPH_Q_U] =
      disph_kick_u(q0[DISPH_Q_U], ctx->dudt[k], t, kd->ufl, clips, ctx->mass[k], added);
  if (kd->iz >= 0) /* the weight, from u0 to the kicked u */
    q[kd->iz] = kd->sch->kick_weight(ctx, k, q0[kd->iz], q0[DISPH_Q_U], q[DISPH_Q_U], t);
}

/* x += vh t, wrapped into a periodic box; the first axis on which x left
 * the double range (v t overflows; found by tests/fuzz), or -1. */
static inline int disph_kdk_drift(const disph_kdk *kd, size_t k, const double *vh, double t) {
  disph_ctx *ctx = kd->ctx;
  double *x = ctx->pos + 3 * k;
  int bad = -1;
  for (int d = 0; d < kd->dim; d++) {
    x[d] += vh[d] * t;
    if (ctx->periodic[d]) x[d] = disph_wrap(x[d], ctx->box_lo[d], ctx->box_len[d]);
    if (!isfinite(x[d]) && bad < 0) bad = d;
  }
  return bad;
}
/* DISPH_ERR_NONPHYSICAL: particle k drifted to a non-finite position on axis
 * d with the velocity v over t */
int disph_kdk_drift_error(disph_kdk *kd, size_t k, int d, double v, double t);

/* Particle k after its closing kick: 0 valid, 1 u collapsed (below
 * DISPH_U_COLLAPSE, before q/u or m u leave the double range), 2 a
 * non-finite v or kicked quantity (or a weight not > 0). */
static inline int disph_kdk_check(const disph_kdk *kd, size_t k) {
  const disph_ctx *ctx = kd->ctx;
  const double *v = ctx->vel + 3 * k;
  if (ctx->u[k] < DISPH_U_COLLAPSE) return 1;
  if (!isfinite(ctx->u[k]) || (kd->iz >= 0 && !(ctx->Z[k] > 0 && isfinite(ctx->Z[k]))) ||
      !isfinite(v[0]) || !isfinite(v[1]) || !isfinite(v[2]))
    return 2;
  return 0;
}
/* DISPH_ERR_NONPHYSICAL for the failed check `kind` of particle k, whose u
 * was u0 at the start of its step */
int disph_kdk_check_error(disph_kdk *kd, size_t k, int kind, double u0);

#endif
