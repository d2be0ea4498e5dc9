/* ghosts.c -- read-only ghost particles for distributed runs: the ghost
 * count, the records a ghost needs before each pass (pack / unpack into one
 * contiguous buffer per neighbour process), the whole-state records that
 * move particles between contexts, and the exchange points of disph_step. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/disph_internal.h"

enum { MAXF = 32 };

DISPH_API int disph_ctx_set_nghost(disph_ctx *ctx, size_t nghost) {
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  if (ctx->n == 0)
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE, "no particles: call disph_set_particles first");
  if (nghost >= ctx->n)
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG,
                            "nghost = %zu leaves no local particle (n = %zu): a process without "
                            "particles of its own needs no context",
                            nghost, ctx->n);
  ctx->nghost = nghost;
  for (size_t k = 0; k < ctx->n; k++) ctx->active[k] = (unsigned char)!disph_is_ghost(ctx, k);
  ctx->nactive = nghost ? ctx->n - nghost : 0;
  disph_invalidate(ctx, DISPH_STALE_DENSITY);
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

DISPH_API int disph_ctx_set_exchange(disph_ctx *ctx, disph_exchange_fn fn, void *user) {
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  ctx->xfn = fn;
  ctx->xuser = fn ? user : NULL;
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

/* The fields of a pass-0 / pass-1 record of ctx (the scheme's list, plus
 * the viscosity switch's div v and alpha); -1 for an unknown pass. */
static int field_list(const disph_ctx *ctx, int pass, int *f) {
  const disph_scheme_def *s = disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME));
  if (!s || (pass != DISPH_GHOST_DENSITY && pass != DISPH_GHOST_FORCE)) return -1;
  const int *list = pass == DISPH_GHOST_DENSITY ? s->ghost_density_fields : s->ghost_force_fields;
  int n = 0;
  for (; list[n] >= 0 && n < MAXF - 1; n++) f[n] = list[n];
  if (disph_ctx_ipar(ctx, DISPH_PARAM_AV_SWITCH) != DISPH_AV_SWITCH_NONE)
    f[n++] = pass == DISPH_GHOST_DENSITY ? DISPH_FIELD_DIVV : DISPH_FIELD_ALPHA;
  return n;
}

static int ncomp(int field) { return field == DISPH_FIELD_MATERIAL ? 1 : disph_field_components(field); }

/* doubles of a STATE record: the validity word, every double array of the
 * field table, every int32 array */
#define STATE_SIZE_D(m, nc, id, name, kind, check, need, fill) +(nc)
#define STATE_SIZE_I(m, id, name, kind) +1
enum { STATE_SIZE = 1 DISPH_DOUBLE_ARRAYS(STATE_SIZE_D) DISPH_INT_ARRAYS(STATE_SIZE_I) };
#undef STATE_SIZE_D
#undef STATE_SIZE_I

DISPH_API int disph_ghost_fields(const disph_ctx *ctx, int pass, int *fields, int max) {
  if (!ctx) return -1;
  int f[MAXF];
  const int n = field_list(ctx, pass, f);
  for (int i = 0; i < n && fields && i < max; i++) fields[i] = f[i];
  return n;
}

DISPH_API int disph_ghost_record_size(const disph_ctx *ctx, int pass) {
  if (!ctx) return -1;
  if (pass == DISPH_GHOST_STATE) return STATE_SIZE;
  int f[MAXF];
  const int n = field_list(ctx, pass, f);
  if (n < 0) return -1;
  int s = 0;
  for (int i = 0; i < n; i++) s += ncomp(f[i]);
  return s;
}

DISPH_API int disph_ghost_record_offset(const disph_ctx *ctx, int pass, int field) {
  if (!ctx) return -1;
  if (pass == DISPH_GHOST_STATE) {
    int off = 1;
#define OFF_D(m, nc, id, name, kind, check, need, fill) \
  if ((id) >= 0 && (id) == field) return off; \
  off += (nc);
#define OFF_I(m, id, name, kind) \
  if ((id) == field) return off; \
  off += 1;
    DISPH_DOUBLE_ARRAYS(OFF_D)
    DISPH_INT_ARRAYS(OFF_I)
#undef OFF_D
#undef OFF_I
    return -1;
  }
  int f[MAXF];
  const int n = field_list(ctx, pass, f);
  for (int i = 0, off = 0; i < n; off += ncomp(f[i]), i++)
    if (f[i] == field) return off;
  return -1;
}


/* Common argument checks of pack and unpack. */
static int check_args(disph_ctx *ctx, int pass, size_t nidx, const size_t *idx, const void *buf) {
  if (ctx->n == 0)
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE, "no particles: call disph_set_particles first");
  if (pass != DISPH_GHOST_DENSITY && pass != DISPH_GHOST_FORCE && pass != DISPH_GHOST_STATE)
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG,
                            "pass = %d is not DENSITY (0), FORCE (1) or STATE (2)", pass);
  if (!disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME)))
    return disph_ctx_seterr(ctx, DISPH_ERR_PARAM, "unknown scheme");
  if (nidx && !idx) return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "idx is NULL");
  if (nidx && !buf) return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "buf is NULL");
  for (size_t a = 0; a < nidx; a++)
    if (idx[a] >= ctx->n)
      return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "idx[%zu] = %zu is not < n = %zu", a,
                              idx[a], ctx->n);
  return DISPH_OK;
}

DISPH_API int disph_ghost_pack(const disph_ctx *ctx_c, int pass, size_t nidx, const size_t *idx,
                               double *buf) {
  disph_ctx *ctx = (disph_ctx *)ctx_c; /* only the error message is written */
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  int rc = check_args(ctx, pass, nidx, idx, buf);
  if (rc) return rc;
  const disph_scheme_def *sch = disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME));
  if (pass == DISPH_GHOST_STATE) {
    const double word = (double)disph_validity(ctx);
    for (size_t a = 0; a < nidx; a++) {
      const size_t k = (size_t)ctx->rank[idx[a]];
      double *o = buf + a * STATE_SIZE;
      *o++ = word;
#define PACK_D(m, nc, id, name, kind, check, need, fill) \
  for (int c = 0; c < (nc); c++)                         \
    *o++ = disph_array_saved(ctx, ctx->m, nc, DISPH_NEED_##need, fill, k, c);
#define PACK_I(m, id, name, kind) *o++ = (double)ctx->m[k];
      DISPH_DOUBLE_ARRAYS(PACK_D)
      DISPH_INT_ARRAYS(PACK_I)
#undef PACK_D
#undef PACK_I
    }
    disph_ctx_clear_error(ctx);
    return DISPH_OK;
  }
  if (pass == DISPH_GHOST_FORCE && !ctx->have_density && !ctx->in_exchange)
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE,
                            "the force-pass record holds density outputs: call "
                            "disph_compute_density first");
  int f[MAXF];
  const int nf = field_list(ctx, pass, f);
  const int rs = disph_ghost_record_size(ctx, pass);
  for (size_t a = 0; a < nidx; a++) {
    const size_t k = (size_t)ctx->rank[idx[a]];
    double *o = buf + a * (size_t)rs;
    for (int i = 0; i < nf; i++) {
      if (f[i] == DISPH_FIELD_MATERIAL) {
        *o++ = (double)ctx->mat[k];
      } else if (f[i] == DISPH_FIELD_Q) {
        *o++ = ctx->S[k] * sch->q_per_S(ctx, k);
      } else {
        const int nc = ncomp(f[i]);
        const double *src = disph_field_ptr(ctx, f[i]); /* NULL: not allocated */
        const double fv = disph_field_fill(f[i]);
        const int need = disph_field_need(f[i]);
        for (int c = 0; c < nc; c++) *o++ = disph_array_value(ctx, src, nc, need, fv, k, c);
      }
    }
  }
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

/* What a value of a field must be: 0 finite, 1 > 0, 2 >= 0, 3 a position. */
static int value_rule(int field) {
  switch (field) {
  case DISPH_FIELD_POS: return 3;
  case DISPH_FIELD_MASS: case DISPH_FIELD_U: case DISPH_FIELD_H: case DISPH_FIELD_Z:
  case DISPH_FIELD_RHO: case DISPH_FIELD_Q: case DISPH_FIELD_GRADH: return 1;
  case DISPH_FIELD_CS: return 2;
  default: return 0;
  }
}

static int check_finite(disph_ctx *ctx, size_t a, const char *name, int c, double x) {
  if (!isfinite(x))
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG,
                            "record %zu: %s[%d] = %g is not finite", a, name, c, x);
  return DISPH_OK;
}

static int check_value(disph_ctx *ctx, size_t a, int field, int c, double x) {
  const char *name = field == DISPH_FIELD_MATERIAL ? "material" : disph_field_name(field);
  if (check_finite(ctx, a, name, c, x)) return DISPH_ERR_INVALID_ARG;
  if (field == DISPH_FIELD_MATERIAL && !(x >= 0 && x < DISPH_MAX_MATERIALS && x == floor(x)))
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG,
                            "record %zu: material = %g is not an id in [0, %d)", a, x,
                            DISPH_MAX_MATERIALS);
  const int rule = value_rule(field);
  if (rule == 1 && !(x > 0))
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "record %zu: %s = %g must be > 0", a,
                            name, x);
  if (rule == 2 && !(x >= 0))
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "record %zu: %s = %g must be >= 0", a,
                            name, x);
  if (rule == 3 && c < ctx->dim && ctx->periodic[c] &&
      !(x >= ctx->box_lo[c] && x < ctx->box_lo[c] + ctx->box_len[c]))
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG,
                            "record %zu: pos[%d] = %.17g is outside the periodic box [%g, %g)", a,
                            c, x, ctx->box_lo[c], ctx->box_lo[c] + ctx->box_len[c]);
  return DISPH_OK;
}

static int same_bits(double a, double b) { return !memcmp(&a, &b, sizeof a); }

static int unpack_state(disph_ctx *ctx, size_t nidx, const size_t *idx, const double *buf) {
  const size_t n = ctx->n;
  if (nidx != n)
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG,
                            "a STATE unpack replaces every particle: nidx = %zu but n = %zu",
                            nidx, n);
  unsigned char *mark = disph_calloc(n, 1);
  if (!mark) return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory");
  int rc = DISPH_OK;
  unsigned all = DISPH_VALIDITY_BITS;
  for (size_t a = 0; a < n && !rc; a++) {
    if (mark[idx[a]]) {
      rc = disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "idx[%zu] = %zu is a duplicate", a, idx[a]);
      break;
    }
    mark[idx[a]] = 1;
    const double *r = buf + a * STATE_SIZE;
    const double w = r[0];
    if (!(w >= 0 && w <= 15 && w == floor(w))) {
      rc = disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG,
                            "record %zu: validity word %g is not a STATE record's", a, w);
      break;
    }
    all &= (unsigned)w;
    const double *o = r + 1;
  /* state fields by their rule (Z only when set), results by theirs when
   * the record says they are current, everything else finite */
  /* (a value that is only checked finite is named by its own field, or by
   * its member for an internal array; it was named divv, whose rule it
   * borrowed) */
#define CHECK_D(m, nc, id, name, kind, check, need, fill)                                 \
  for (int c = 0; c < (nc) && !rc; c++, o++) {                                         \
    const int cur = KIND_##kind == 1 ? !((id) == DISPH_FIELD_Z && !((unsigned)w & 4))   \
                                     : ((unsigned)w & (KIND_##kind == 2 ? 1u : 2u)) != 0; \
    rc = cur && (id) >= 0                                                              \
             ? check_value(ctx, a, id, c, *o)                                          \
             : check_finite(ctx, a, (id) >= 0 ? disph_field_name(id) : #m, c, *o);     \
  }
    enum { KIND_STATE = 1, KIND_DENS = 2, KIND_FORCE = 3 };
    DISPH_DOUBLE_ARRAYS(CHECK_D)
#undef CHECK_D
    if (!rc && !(o[0] >= 0 && o[0] <= DISPH_FLAG_FIXED && o[0] == floor(o[0])))
      rc = disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "record %zu: flags = %g has unknown bits",
                            a, o[0]);
    if (!rc) rc = check_value(ctx, a, DISPH_FIELD_MATERIAL, 0, o[1]);
  }
  free(mark);
  if (rc) return rc;
  /* the optional arrays (fields.h) the records fill with other values than
   * their fill, and those the configuration uses, before anything is written */
  if ((rc = disph_fields_ensure(ctx))) return rc;
  const int p_absent = !ctx->P;
  {
    size_t off = 1;
#define ALLOC_D(m, nc, id, name, kind, check, need, fill)                      \
  for (size_t a = 0; a < n && !rc && !ctx->m && DISPH_NEED_##need != DISPH_NEED_DERIVED; a++) \
    for (int c = 0; c < (nc); c++)                                             \
      if (!same_bits(buf[a * STATE_SIZE + off + (size_t)c], (fill))) {         \
        rc = disph_array_alloc(ctx, &ctx->m);                                  \
        break;                                                                 \
      }                                                                        \
  off += (nc);
    DISPH_DOUBLE_ARRAYS(ALLOC_D)
#undef ALLOC_D
    if (rc) return rc;
  }
  for (size_t a = 0; a < n; a++) {
    const size_t k = (size_t)ctx->rank[idx[a]];
    const double *o = buf + a * STATE_SIZE + 1;
#define WRITE_D(m, nc, id, name, kind, check, need, fill) \
  for (int c = 0; c < (nc); c++, o++)                     \
    if (ctx->m) ctx->m[(size_t)(nc) * k + c] = *o; /* else all are its fill */
#define WRITE_I(m, id, name, kind) ctx->m[k] = (int32_t)*o++;
    DISPH_DOUBLE_ARRAYS(WRITE_D)
    DISPH_INT_ARRAYS(WRITE_I)
#undef WRITE_D
#undef WRITE_I
  }
  for (size_t k = 0; k < n; k++) /* unused vector components are 0 */
    for (int c = ctx->dim; c < 3; c++) ctx->pos[3 * k + c] = ctx->vel[3 * k + c] = 0.0;
  if (p_absent) disph_P_unhold(ctx); /* disph's P, (gamma - 1) q throughout: not held */
  const size_t na = ctx->nactive;
  ctx->nactive = 1; /* keep every result through the re-sort */
  rc = disph_cells_build(ctx);
  ctx->nactive = na;
  if (rc) {
    disph_invalidate(ctx, DISPH_STALE_CELLS | DISPH_STALE_DENSITY);
    return rc;
  }
  disph_set_validity(ctx, all); /* the validity word's bits are enum disph_stale's */
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

DISPH_API int disph_ghost_unpack(disph_ctx *ctx, int pass, size_t nidx, const size_t *idx,
                                 const double *buf) {
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  int rc = check_args(ctx, pass, nidx, idx, buf);
  if (rc) return rc;
  if (pass == DISPH_GHOST_STATE) return unpack_state(ctx, nidx, idx, buf);
  const size_t first = ctx->n - ctx->nghost;
  for (size_t a = 0; a < nidx; a++)
    if (!ctx->nghost || idx[a] < first)
      return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG,
                              "idx[%zu] = %zu is not a ghost (the ghosts are [%zu, %zu)): a "
                              "record never overwrites a local particle",
                              a, idx[a], first, ctx->n);
  int f[MAXF];
  const int nf = field_list(ctx, pass, f);
  const size_t rs = (size_t)disph_ghost_record_size(ctx, pass);
  for (size_t a = 0; a < nidx; a++) {
    const double *o = buf + a * rs;
    for (int i = 0; i < nf; i++) {
      const int nc = ncomp(f[i]);
      for (int c = 0; c < nc; c++, o++) {
        if (nc == 3 && c >= ctx->dim) continue;
        if ((rc = check_value(ctx, a, f[i], c, *o))) return rc;
      }
    }
  }
  const disph_scheme_def *sch = disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME));
  int has_q = 0, has_rho = 0, has_h = 0;
  for (int i = 0; i < nf; i++) {
    has_q |= f[i] == DISPH_FIELD_Q;
    has_rho |= f[i] == DISPH_FIELD_RHO || f[i] == DISPH_FIELD_P;
    has_h |= f[i] == DISPH_FIELD_H;
  }
  /* the arrays written (and those the scheme's hooks read), before any
   * write: an optional one (fields.h) only if a record holds another value
   * than its fill */
  if ((rc = disph_fields_ensure(ctx))) return rc;
  {
    size_t off = 0;
    for (int i = 0; i < nf && !rc; i++) {
      const int nc = ncomp(f[i]);
      if (f[i] != DISPH_FIELD_MATERIAL && f[i] != DISPH_FIELD_Q && !disph_field_ptr(ctx, f[i])) {
        const double fv = disph_field_fill(f[i]);
        int other = 0;
        for (size_t a = 0; a < nidx && !other; a++)
          for (int c = 0; c < nc && !other; c++) {
            if (nc == 3 && c >= ctx->dim) continue;
            other = !same_bits(buf[a * rs + off + (size_t)c], fv);
          }
        if (other) rc = disph_array_alloc(ctx, disph_field_slot(ctx, f[i]));
      }
      off += (size_t)nc;
    }
  }
  if (!rc && has_rho) rc = disph_array_alloc(ctx, &ctx->prho);
  if (rc) return rc;
  for (size_t a = 0; a < nidx; a++) {
    const size_t k = (size_t)ctx->rank[idx[a]];
    const double *o = buf + a * rs;
    double q = 0;
    for (int i = 0; i < nf; i++) {
      const int nc = ncomp(f[i]);
      if (f[i] == DISPH_FIELD_MATERIAL) {
        ctx->mat[k] = (int32_t)*o++;
      } else if (f[i] == DISPH_FIELD_Q) {
        q = *o++; /* stored as S, after Z */
      } else {
        double *dst = disph_field_ptr(ctx, f[i]); /* NULL: every record holds its fill */
        for (int c = 0; c < nc; c++, o++)
          if (dst) dst[(size_t)nc * k + c] = (nc == 3 && c >= ctx->dim) ? 0.0 : *o;
      }
    }
    if (has_q) ctx->S[k] = q / sch->q_per_S(ctx, k);
    if (has_rho && ctx->rho[k] > 0) ctx->prho[k] = disph_eos_prho(ctx, k, disph_P(ctx, k));
  }
  if (pass == DISPH_GHOST_DENSITY) {
    /* new positions: the cells are rebuilt by the step (inside an exchange)
     * or by the next compute call */
    if (!ctx->in_exchange) disph_invalidate(ctx, DISPH_STALE_CELLS | DISPH_STALE_DENSITY);
  } else {
    if (has_h && !ctx->tree_stale) disph_cells_refresh_h(ctx);
    if (!ctx->in_exchange) disph_invalidate(ctx, DISPH_STALE_FORCES);
  }
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

int disph_exchange(disph_ctx *ctx, int stage, int status, double *value) {
  if (!ctx->xfn) return status;
  static const char *const NAME[] = {"density", "force", "dt", "end"};
  char msg[DISPH_ERRLEN];
  if (status) memcpy(msg, ctx->err, sizeof msg);
  ctx->in_exchange = 1;
  const int r = ctx->xfn(ctx->xuser, ctx, stage, status, value);
  ctx->in_exchange = 0;
  if (status) {
    memcpy(ctx->err, msg, sizeof msg);
    return status;
  }
  if (r)
    return disph_ctx_seterr(ctx, r >= DISPH_ERR_INVALID_ARG && r <= DISPH_ERR_NONPHYSICAL ? r : DISPH_ERR_STATE,
                            "the exchange function stopped the step at its %s stage (returned %d)",
                            NAME[stage], r);
  return DISPH_OK;
}
