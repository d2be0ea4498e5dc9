/* particles.c -- copying particle data in and results out, validation. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/disph_internal.h"

static const char *AXIS = "xyz";

/* Geometry from the parameters; checks the periodic box. */
static int read_geometry(disph_ctx *ctx, int *dim, double lo[3], double len[3], int per[3]) {
  *dim = disph_ctx_ipar(ctx, DISPH_PARAM_DIM);
  for (int d = 0; d < 3; d++) {
    lo[d] = ctx->param[DISPH_PARAM_BOX_MIN_X + d];
    len[d] = ctx->param[DISPH_PARAM_BOX_MAX_X + d] - lo[d];
    per[d] = d < *dim ? disph_ctx_ipar(ctx, DISPH_PARAM_PERIODIC_X + d) : 0;
    if (per[d] && !(len[d] > 0 && isfinite(len[d])))
      return disph_ctx_seterr(ctx, DISPH_ERR_PARAM,
                              "periodic axis %c needs box_max_%c > box_min_%c (got %g, %g)",
                              AXIS[d], AXIS[d], AXIS[d], lo[d], lo[d] + len[d]);
  }
  return DISPH_OK;
}

/* Validate a caller array of field `field`; kind: 0 finite, 1 finite > 0,
 * 2 position (finite, inside periodic box). */
static int check_array(disph_ctx *ctx, int field, const double *a, size_t n, int ncomp, int kind,
                       int dim, const double lo[3], const double len[3], const int per[3]) {
  const char *name = disph_field_name(field);
  if (!a) return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "%s is NULL", name);
  for (size_t i = 0; i < n; i++) {
    for (int c = 0; c < ncomp; c++) {
      const double x = a[i * ncomp + c];
      if (ncomp == 3 && c >= dim) continue; /* unused components are ignored */
      if (!isfinite(x)) {
        if (ncomp == 3)
          return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "%s[%zu][%d] = %g is not finite",
                                  name, i, c, x);
        return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "%s[%zu] = %g is not finite", name,
                                i, x);
      }
      if (kind == 1 && !(x > 0))
        return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "%s[%zu] = %g must be > 0", name,
                                i, x);
      if (kind == 2 && per[c] && !(x >= lo[c] && x < lo[c] + len[c]))
        return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG,
                                "pos[%zu][%d] = %.17g is outside the periodic box [%g, %g)", i,
                                c, x, lo[c], lo[c] + len[c]);
    }
  }
  return DISPH_OK;
}

/* What disph_set_field accepts for a double field (check_array's kind):
 * 0 finite, 1 finite > 0, 2 position; -1 read only or unknown. */
enum { CHECK_FINITE = 0, CHECK_POSITIVE = 1, CHECK_POSITION = 2, CHECK_NOSET = -1 };
enum { KIND_STATE = 1, KIND_DENS = 2, KIND_FORCE = 3 };
static int field_kind(int field) {
  switch (field) {
#define CASE_KIND(m, nc, id, name, kind, check, need, fill) \
  case id: return CHECK_##check;
    DISPH_PUBLIC_DOUBLE_ARRAYS(CASE_KIND)
#undef CASE_KIND
  default: return -1;
  }
}

/* State fields (inputs, kept for every particle, valid without a density
 * pass): pos .. h and the evolved weight Z; every other field is a computed output. */
static int is_state_field(int field) {
  switch (field) {
#define CASE_STATE(m, nc, id, name, kind, check, need, fill) \
  case id: return KIND_##kind == KIND_STATE;
    DISPH_PUBLIC_DOUBLE_ARRAYS(CASE_STATE)
#undef CASE_STATE
  default: return 0;
  }
}

static int is_force_field(int field) {
  switch (field) {
#define CASE_FORCE(m, nc, id, name, kind, check, need, fill) \
  case id: return KIND_##kind == KIND_FORCE;
    DISPH_PUBLIC_DOUBLE_ARRAYS(CASE_FORCE)
#undef CASE_FORCE
  default: return 0;
  }
}

/* 1 for a public double field id */
static int is_double_field(int field) {
  switch (field) {
#define CASE_D(m, nc, id, name, kind, check, need, fill) \
  case id: return 1;
    DISPH_PUBLIC_DOUBLE_ARRAYS(CASE_D)
#undef CASE_D
  default: return 0;
  }
}

DISPH_API int disph_set_particles(disph_ctx *ctx, size_t n, const double *pos, const double *vel,
                                  const double *mass, const double *u, const double *h) {
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  if (n == 0) return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "n = 0: no particles");
  if (n > (size_t)INT32_MAX / 4)
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "n = %zu is too large", n);
  int dim, per[3];
  double lo[3], len[3];
  int rc = read_geometry(ctx, &dim, lo, len, per);
  if (rc) return rc;
  if ((rc = check_array(ctx, DISPH_FIELD_POS, pos, n, 3, 2, dim, lo, len, per))) return rc;
  if (vel && (rc = check_array(ctx, DISPH_FIELD_VEL, vel, n, 3, 0, dim, lo, len, per))) return rc;
  if ((rc = check_array(ctx, DISPH_FIELD_MASS, mass, n, 1, 1, dim, lo, len, per))) return rc;
  if ((rc = check_array(ctx, DISPH_FIELD_U, u, n, 1, 1, dim, lo, len, per))) return rc;
  if ((rc = check_array(ctx, DISPH_FIELD_H, h, n, 1, 1, dim, lo, len, per))) return rc;

  /* Build the new state in a scratch context so failure leaves ctx as it was. */
  disph_ctx tmp;
  memset(&tmp, 0, sizeof tmp);
  memcpy(tmp.param, ctx->param, sizeof tmp.param);
  memcpy(tmp.mat_def, ctx->mat_def, sizeof tmp.mat_def);
  tmp.n = n;
  tmp.dim = dim;
  for (int d = 0; d < 3; d++) tmp.box_lo[d] = lo[d], tmp.box_len[d] = len[d], tmp.periodic[d] = per[d];
  int fail = 0;
  /* the arrays of fields.h that the configuration uses (the others follow
   * when needed: disph_fields_ensure) */
#define ALLOC_D(m, nc, id, name, kind, check, need, fill) \
  if (disph_fields_needed(&tmp, DISPH_NEED_##need)) fail |= !(tmp.m = disph_array_new(n, nc, fill));
#define ALLOC_I(m, id, name, kind) fail |= !(tmp.m = disph_calloc(n, sizeof(int32_t)));
  DISPH_DOUBLE_ARRAYS(ALLOC_D)
  DISPH_INT_ARRAYS(ALLOC_I)
#undef ALLOC_D
#undef ALLOC_I
  tmp.order = disph_malloc(n * sizeof(int));
  tmp.rank = disph_malloc(n * sizeof(int));
  tmp.active = disph_malloc(n);
  fail |= !tmp.order || !tmp.rank || !tmp.active;
  if (!fail) {
    for (size_t i = 0; i < n; i++) {
      tmp.order[i] = (int)i;
      tmp.active[i] = 1;
      tmp.mass[i] = mass[i];
      tmp.u[i] = u[i];
      tmp.h[i] = h[i];
      for (int d = 0; d < 3; d++) {
        tmp.pos[3 * i + d] = d < dim ? pos[3 * i + d] : 0.0;
        tmp.vel[3 * i + d] = (vel && d < dim) ? vel[3 * i + d] : 0.0;
      }
    }
    rc = disph_cells_build(&tmp);
    if (rc) memcpy(ctx->err, tmp.err, sizeof ctx->err);
  } else {
    rc = disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory for %zu particles", n);
  }
  if (rc) {
    disph_ctx_free_state(&tmp);
    return rc;
  }
  /* Swap in the new state; parameters are already copied. */
  tmp.xfn = ctx->xfn, tmp.xuser = ctx->xuser; /* the exchange function stays */
  disph_ctx_free_state(ctx);
  *ctx = tmp;
  ctx->nactive = 0;
  disph_invalidate(ctx, DISPH_STALE_DENSITY);
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

static int need_particles(disph_ctx *ctx, size_t n) {
  if (ctx->n == 0)
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE, "no particles: call disph_set_particles first");
  if (n != ctx->n)
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "n = %zu but the context holds %zu particles",
                            n, ctx->n);
  return DISPH_OK;
}

DISPH_API int disph_set_field(disph_ctx *ctx, int field, size_t n, const double *data) {
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  int rc = need_particles(ctx, n);
  if (rc) return rc;
  const int kind = field_kind(field);
  if (kind < 0)
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "field %d (%s) cannot be set", field,
                            disph_field_name(field) ? disph_field_name(field) : "unknown");
  const int nc = disph_field_components(field);
  int dim, per[3];
  double lo[3], len[3];
  if ((rc = read_geometry(ctx, &dim, lo, len, per))) return rc;
  if (dim != ctx->dim || memcmp(per, ctx->periodic, sizeof per))
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE,
                            "dimension or periodicity changed: call disph_set_particles again");
  if ((rc = check_array(ctx, field, data, n, nc, kind, dim, lo, len, per))) return rc;
  const int is_input = is_state_field(field);
  if (!is_input && ctx->nactive == 0)
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE,
                            "%s is computed for every active particle, and with no active list "
                            "all are active: set an active list (disph_set_active) first",
                            disph_field_name(field));
  /* the arrays this call writes or its scheme hooks read (fields.h: an
   * optional array is allocated when first written), before anything changes */
  if ((rc = disph_fields_ensure(ctx))) return rc;
  if ((rc = disph_array_alloc(ctx, disph_field_slot(ctx, field)))) return rc;
  if ((field == DISPH_FIELD_RHO || field == DISPH_FIELD_P) && (rc = disph_array_alloc(ctx, &ctx->prho)))
    return rc;
  double *dst = disph_field_ptr(ctx, field);
  double *old_pos = NULL; /* POS: kept in caller order until the cells are rebuilt */
  if (field == DISPH_FIELD_POS) {
    old_pos = disph_malloc(3 * n * sizeof *old_pos);
    if (!old_pos)
      return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory setting %zu positions", n);
    for (size_t k = 0; k < n; k++)
      for (int c = 0; c < 3; c++) old_pos[3 * (size_t)ctx->order[k] + c] = ctx->pos[3 * k + c];
  }
  const disph_scheme_def *sch0 = disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME));
  const int rescale_z = field == DISPH_FIELD_U && sch0 && sch0->kick_weight && ctx->z_set;
  int active_changed = 0; /* H: did an active particle's value change? */
  for (size_t i = 0; i < n; i++) {
    const size_t k = (size_t)ctx->rank[i];
    if (!is_input && ctx->active[k]) continue; /* active ones are computed */
    if (field == DISPH_FIELD_H && ctx->active[k] && data[i] != ctx->h[k]) active_changed = 1;
    if (rescale_z && data[i] != ctx->u[k]) /* the u part of the weight's kick */
      ctx->Z[k] = sch0->kick_weight(ctx, k, ctx->Z[k], ctx->u[k], data[i], 0.0);
    for (int c = 0; c < nc; c++) dst[k * nc + c] = (nc == 3 && c >= dim) ? 0.0 : data[i * nc + c];
  }
  if (field == DISPH_FIELD_Q) { /* stored as S (GDISPH: set Z first) */
    const disph_scheme_def *sch = disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME));
    for (size_t k = 0; k < n; k++)
      if (!ctx->active[k]) ctx->S[k] /= sch->q_per_S(ctx, k);
  }
  if (field == DISPH_FIELD_Z) disph_validate(ctx, DISPH_STALE_Z);
  if (field == DISPH_FIELD_ALPHA) disph_validate(ctx, DISPH_STALE_ALPHA);
  if (field == DISPH_FIELD_RHO || field == DISPH_FIELD_P) { /* P/rho of the ghosts */
    for (size_t k = 0; k < n; k++)
      if (!ctx->active[k] && ctx->rho[k] > 0) ctx->prho[k] = disph_eos_prho(ctx, k, disph_P(ctx, k));
  }
  if (field == DISPH_FIELD_POS) {
    rc = disph_cells_build(ctx);
    if (rc) { /* the previous positions again (the cells follow at the next compute call) */
      for (size_t k = 0; k < n; k++)
        for (int c = 0; c < 3; c++) ctx->pos[3 * k + c] = old_pos[3 * (size_t)ctx->order[k] + c];
      free(old_pos);
      disph_invalidate(ctx, DISPH_STALE_DENSITY);
      return rc;
    }
    free(old_pos);
  }
  if (field == DISPH_FIELD_H && ctx->nactive && !active_changed) {
    /* only ghosts' h: the active particles' density sums use their own h,
     * so they stay valid; the cells' reach follows the new h */
    disph_cells_refresh_h(ctx);
    disph_invalidate(ctx, DISPH_STALE_FORCES);
  } else {
    disph_invalidate(ctx, is_input ? DISPH_STALE_DENSITY : DISPH_STALE_FORCES);
  }
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

DISPH_API int disph_set_field_i32(disph_ctx *ctx, int field, size_t n, const int32_t *data) {
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  int rc = need_particles(ctx, n);
  if (rc) return rc;
  if (field != DISPH_FIELD_FLAGS && field != DISPH_FIELD_MATERIAL)
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "field %d is not an int32 field", field);
  const char *name = disph_field_name(field);
  if (!data) return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "%s is NULL", name);
  for (size_t i = 0; i < n; i++) {
    if (field == DISPH_FIELD_FLAGS && (data[i] & ~(int32_t)DISPH_FLAG_FIXED))
      return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "flags[%zu] = %d has unknown bits", i,
                              (int)data[i]);
    if (field == DISPH_FIELD_MATERIAL && !(data[i] >= 0 && data[i] < DISPH_MAX_MATERIALS))
      return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "material[%zu] = %d is not in [0, %d)",
                              i, (int)data[i], DISPH_MAX_MATERIALS);
  }
  int32_t *dst = field == DISPH_FIELD_FLAGS ? ctx->flags : ctx->mat;
  for (size_t i = 0; i < n; i++) dst[ctx->rank[i]] = data[i];
  disph_invalidate(ctx, field == DISPH_FIELD_MATERIAL ? DISPH_STALE_DENSITY | DISPH_STALE_Z
                                                     : DISPH_STALE_FORCES);
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

DISPH_API int disph_get_field_i32(const disph_ctx *ctx_c, int field, size_t n, int32_t *out) {
  disph_ctx *ctx = (disph_ctx *)ctx_c; /* only the error message is written */
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  int rc = need_particles(ctx, n);
  if (rc) return rc;
  if (field != DISPH_FIELD_FLAGS && field != DISPH_FIELD_MATERIAL)
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "field %d is not an int32 field", field);
  if (!out) return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "out is NULL");
  const int32_t *src = field == DISPH_FIELD_FLAGS ? ctx->flags : ctx->mat;
  for (size_t k = 0; k < n; k++) out[ctx->order[k]] = src[k];
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

DISPH_API int disph_set_active(disph_ctx *ctx, size_t nactive, const size_t *idx) {
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  int rc = need_particles(ctx, ctx->n);
  if (rc) return rc;
  if (nactive > 0 && !idx) return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "idx is NULL");
  if (nactive > ctx->n)
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "nactive = %zu exceeds n = %zu", nactive,
                            ctx->n);
  unsigned char *mark = disph_calloc(ctx->n, 1);
  if (!mark) return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory");
  for (size_t a = 0; a < nactive; a++) {
    if (idx[a] >= ctx->n) {
      free(mark);
      return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "idx[%zu] = %zu is not < n = %zu", a,
                              idx[a], ctx->n);
    }
    if (mark[idx[a]]) {
      free(mark);
      return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "idx[%zu] = %zu is a duplicate", a,
                              idx[a]);
    }
    if (ctx->nghost && idx[a] >= ctx->n - ctx->nghost) {
      free(mark);
      return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG,
                              "idx[%zu] = %zu is a ghost (ghosts are never active)", a, idx[a]);
    }
    mark[idx[a]] = 1;
  }
  /* with ghosts, "all" means every local particle */
  const size_t nloc = ctx->n - ctx->nghost;
  for (size_t i = 0; i < ctx->n; i++)
    ctx->active[ctx->rank[i]] = nactive ? mark[i] : (unsigned char)(i < nloc);
  free(mark);
  ctx->nactive = nactive ? nactive : (ctx->nghost ? nloc : 0);
  disph_invalidate(ctx, DISPH_STALE_DENSITY);
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

DISPH_API int disph_get_field(const disph_ctx *ctx_c, int field, size_t n, double *out) {
  disph_ctx *ctx = (disph_ctx *)ctx_c; /* only the error message is written */
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  int rc = need_particles(ctx, n);
  if (rc) return rc;
  if (!out) return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "out is NULL");
  if (!is_double_field(field))
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "field %d cannot be read as double", field);
  const int is_force = is_force_field(field);
  const int is_density = !is_state_field(field) && !is_force;
  const disph_scheme_def *sch = disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME));
  if (field == DISPH_FIELD_Z && !(sch && sch->kick_weight && ctx->z_set))
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE,
                            "z is the evolved weight of gdisph (Z) and disph_eos (Y): set that "
                            "scheme and set z or run a density pass first");
  if (is_force && !ctx->have_forces)
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE, "%s is not computed for the current state (none yet, "
                            "or the last pass failed): call disph_compute_forces",
                            disph_field_name(field));
  if (is_density && !ctx->have_density)
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE,
                            "%s is not computed for the current state (none yet, "
                            "or the last pass failed): call disph_compute_density",
                            disph_field_name(field));
  const int nc = disph_field_components(field);
  const double *src = disph_field_ptr(ctx, field);
  const int is_q = field == DISPH_FIELD_Q;
  const int all = is_state_field(field) || ctx->nactive == 0;
  /* an array not allocated, or derived (fields.h) */
  const double fill = disph_field_fill(field);
  const int need = disph_field_need(field);
  for (size_t k = 0; k < n; k++) {
    if (!all && !ctx->active[k]) continue;
    const size_t i = (size_t)ctx->order[k];
    for (int c = 0; c < nc; c++) out[i * nc + c] = disph_array_value(ctx, src, nc, need, fill, k, c);
    if (is_q) out[i] *= sch->q_per_S(ctx, k);
  }
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

