/* checkpoint.c -- the whole state of a context as one byte buffer, for exact
 * restarts: a context loaded from a checkpoint continues bitwise as the saved
 * one would have.
 *
 * Layout (native byte order and doubles; a checkpoint is for the same build
 * family, not an archive format): a header (magic, version, ABI, the counts
 * of the field table and parameters, n, dim), the parameters, the materials
 * (callbacks are not saved: such materials come back undefined and must be set
 * again), the run clock and statistics, the box, then every per-particle
 * array of the field table (fields.h) in the internal (sorted) order with the
 * order itself, so that the rebuilt cells and every neighbour list are the
 * ones the saved context had. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "core/disph_internal.h"

#define CK_MAGIC "DISPHCK1"

typedef struct ck_header {
  char magic[8];
  uint32_t version, abi, ndouble, nint, nparam, nmat;
  uint64_t n;
  int32_t dim, pad;
} ck_header;

typedef struct ck_scalars {
  double time, last_dt, lib_seconds, e_clipped, dt_largest;
  int64_t steps, u_clips, p_floored, nactive;
  int32_t h_iter_max, have_density, have_forces, z_set, alpha_set, pad;
  double box_lo[3], box_len[3];
  int32_t periodic[3], pad2;
} ck_scalars;

typedef struct ck_material {
  int32_t eos, set, live_gamma, pad;
  double par[DISPH_EOS_MAX_PARAMS];
} ck_material;

static size_t arrays_bytes(size_t n) {
  size_t b = 0;
#define SZ_D(m, nc, id, name, kind, check, need, fill) b += (size_t)(nc) * n * sizeof(double);
#define SZ_I(m, id, name, kind) b += n * sizeof(int32_t);
  DISPH_DOUBLE_ARRAYS(SZ_D)
  DISPH_INT_ARRAYS(SZ_I)
#undef SZ_D
#undef SZ_I
  return b + n * sizeof(int32_t) /* order */ + n /* active */;
}

DISPH_API size_t disph_checkpoint_size(const disph_ctx *ctx) {
  if (!ctx) return 0;
  return sizeof(ck_header) + DISPH_NPARAM * sizeof(double) +
         DISPH_MAX_MATERIALS * sizeof(ck_material) + sizeof(ck_scalars) + arrays_bytes(ctx->n);
}

DISPH_API int disph_checkpoint_save(const disph_ctx *ctx_c, void *buf, size_t size) {
  disph_ctx *ctx = (disph_ctx *)ctx_c; /* only the error message is written */
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  if (!buf) return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "buf is NULL");
  if (ctx->n == 0)
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE, "no particles: nothing to save");
  const size_t need = disph_checkpoint_size(ctx), n = ctx->n;
  if (size < need)
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG,
                            "checkpoint buffer of %zu bytes, %zu needed (disph_checkpoint_size)",
                            size, need);
  unsigned char *p = buf;
  ck_header h;
  memset(&h, 0, sizeof h);
  memcpy(h.magic, CK_MAGIC, 8);
  h.version = DISPH_VERSION_NUMBER, h.abi = DISPH_ABI_VERSION;
  h.ndouble = DISPH_N_DOUBLE, h.nint = DISPH_N_INT, h.nparam = DISPH_NPARAM;
  h.nmat = DISPH_MAX_MATERIALS, h.n = n, h.dim = ctx->dim;
  memcpy(p, &h, sizeof h), p += sizeof h;
  memcpy(p, ctx->param, DISPH_NPARAM * sizeof(double)), p += DISPH_NPARAM * sizeof(double);
  for (int i = 0; i < DISPH_MAX_MATERIALS; i++) {
    ck_material m;
    memset(&m, 0, sizeof m);
    const disph_material *d = &ctx->mat_def[i];
    m.eos = d->eos, m.set = d->set && d->eos != DISPH_EOS_CALLBACK, m.live_gamma = d->live_gamma;
    memcpy(m.par, d->par, sizeof m.par);
    memcpy(p, &m, sizeof m), p += sizeof m;
  }
  ck_scalars s;
  memset(&s, 0, sizeof s);
  s.time = ctx->time, s.last_dt = ctx->last_dt, s.lib_seconds = ctx->lib_seconds;
  s.e_clipped = ctx->e_clipped, s.dt_largest = ctx->dt_largest;
  s.steps = ctx->steps, s.u_clips = ctx->u_clips, s.p_floored = ctx->p_floored;
  s.nactive = (int64_t)ctx->nactive, s.h_iter_max = ctx->h_iter_max;
  const unsigned valid = disph_validity(ctx);
  s.have_density = (valid & DISPH_STALE_DENSITY) != 0;
  s.have_forces = (valid & DISPH_STALE_FORCES) != 0;
  s.z_set = (valid & DISPH_STALE_Z) != 0, s.alpha_set = (valid & DISPH_STALE_ALPHA) != 0;
  for (int d = 0; d < 3; d++)
    s.box_lo[d] = ctx->box_lo[d], s.box_len[d] = ctx->box_len[d], s.periodic[d] = ctx->periodic[d];
  memcpy(p, &s, sizeof s), p += sizeof s;
  /* each array as get_field reads it (disph_array_saved: a derived one
   * computed, an optional one not allocated its fill value, fields.h; ACC
   * and DUDT without a current force pass their fill) */
#define PUT_D(m, nc, id, name, kind, check, need, fill)                           \
  if (ctx->m && DISPH_NEED_##need != DISPH_NEED_DERIVED &&                        \
      !disph_array_borrowed(ctx, ctx->m)) {                                       \
    memcpy(p, ctx->m, (size_t)(nc) * n * sizeof(double));                         \
  } else {                                                                        \
    for (size_t k = 0; k < n; k++)                                                \
      for (int c = 0; c < (nc); c++) {                                            \
        const double v = disph_array_saved(ctx, ctx->m, nc, DISPH_NEED_##need, fill, k, c); \
        memcpy(p + ((size_t)(nc) * k + (size_t)c) * sizeof v, &v, sizeof v);       \
      }                                                                           \
  }                                                                               \
  p += (size_t)(nc) * n * sizeof(double);
#define PUT_I(m, id, name, kind)              \
  memcpy(p, ctx->m, n * sizeof(int32_t));     \
  p += n * sizeof(int32_t);
  DISPH_DOUBLE_ARRAYS(PUT_D)
  DISPH_INT_ARRAYS(PUT_I)
#undef PUT_D
#undef PUT_I
  for (size_t k = 0; k < n; k++) {
    const int32_t o = ctx->order[k];
    memcpy(p, &o, sizeof o), p += sizeof o;
  }
  memcpy(p, ctx->active, n);
  return DISPH_OK;
}

/* 1 if the m doubles at p (unaligned) all are v, bit for bit (-0 is not 0) */
static int all_fill(const unsigned char *p, size_t m, double v) {
  for (size_t i = 0; i < m; i++)
    if (memcmp(p + i * sizeof v, &v, sizeof v)) return 0;
  return 1;
}

DISPH_API int disph_checkpoint_load(disph_ctx *ctx, const void *buf, size_t size) {
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  if (!buf) return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "buf is NULL");
  const unsigned char *p = buf;
  ck_header h;
  if (size < sizeof h) return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "not a checkpoint");
  memcpy(&h, p, sizeof h), p += sizeof h;
  if (memcmp(h.magic, CK_MAGIC, 8))
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "not a libdisph checkpoint");
  if (h.abi != DISPH_ABI_VERSION || h.ndouble != DISPH_N_DOUBLE || h.nint != DISPH_N_INT ||
      h.nparam != DISPH_NPARAM || h.nmat != DISPH_MAX_MATERIALS)
    return disph_ctx_seterr(ctx, DISPH_ERR_UNSUPPORTED,
                            "checkpoint of libdisph %u.%u.%u (ABI %u, %u + %u arrays, %u "
                            "parameters) cannot be loaded by %s (ABI %d, %d + %d, %d)",
                            h.version / 10000, h.version / 100 % 100, h.version % 100, h.abi,
                            h.ndouble, h.nint, h.nparam, disph_version_string(),
                            DISPH_ABI_VERSION, (int)DISPH_N_DOUBLE, (int)DISPH_N_INT,
                            DISPH_NPARAM);
  const size_t n = (size_t)h.n;
  if (n == 0 || n > (size_t)INT32_MAX / 4 || h.dim < 1 || h.dim > 3)
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "corrupt checkpoint (n = %zu, dim = %d)",
                            n, (int)h.dim);
  disph_ctx tmp;
  memset(&tmp, 0, sizeof tmp);
  tmp.n = n;
  if (size < disph_checkpoint_size(&tmp))
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG,
                            "checkpoint truncated: %zu bytes, %zu expected", size,
                            disph_checkpoint_size(&tmp));
  memcpy(tmp.param, p, DISPH_NPARAM * sizeof(double)), p += DISPH_NPARAM * sizeof(double);
  for (int i = 0; i < DISPH_MAX_MATERIALS; i++) {
    ck_material m;
    memcpy(&m, p, sizeof m), p += sizeof m;
    tmp.mat_def[i].eos = m.eos, tmp.mat_def[i].set = m.set, tmp.mat_def[i].live_gamma = m.live_gamma;
    memcpy(tmp.mat_def[i].par, m.par, sizeof m.par);
  }
  ck_scalars s;
  memcpy(&s, p, sizeof s), p += sizeof s;
  tmp.dim = h.dim;
  tmp.time = s.time, tmp.last_dt = s.last_dt, tmp.lib_seconds = s.lib_seconds;
  tmp.e_clipped = s.e_clipped, tmp.dt_largest = s.dt_largest;
  tmp.steps = (long)s.steps, tmp.u_clips = (long)s.u_clips, tmp.p_floored = (long)s.p_floored;
  tmp.nactive = (size_t)s.nactive, tmp.h_iter_max = s.h_iter_max;
  disph_set_validity(&tmp, (s.have_density ? (unsigned)DISPH_STALE_DENSITY : 0u) |
                               (s.have_forces ? (unsigned)DISPH_STALE_FORCES : 0u) |
                               (s.z_set ? (unsigned)DISPH_STALE_Z : 0u) |
                               (s.alpha_set ? (unsigned)DISPH_STALE_ALPHA : 0u));
  for (int d = 0; d < 3; d++)
    tmp.box_lo[d] = s.box_lo[d], tmp.box_len[d] = s.box_len[d], tmp.periodic[d] = s.periodic[d];
  int fail = 0;
  /* an optional array (fields.h) that the loaded configuration does not use
   * and that holds only its fill value stays unallocated; a derived one (dt)
   * is never held */
#define GET_D(m, nc, id, name, kind, check, need, fill)                                     \
  if (DISPH_NEED_##need != DISPH_NEED_DERIVED &&                                \
      (DISPH_NEED_##need == DISPH_NEED_ALWAYS || !all_fill(p, (size_t)(nc) * n, (fill)))) { \
    if ((tmp.m = disph_malloc((size_t)(nc) * n * sizeof(double))))              \
      memcpy(tmp.m, p, (size_t)(nc) * n * sizeof(double));                     \
    else                                                                        \
      fail = 1;                                                                 \
  }                                                                             \
  p += (size_t)(nc) * n * sizeof(double);
#define GET_I(m, id, name, kind)                                                \
  if ((tmp.m = disph_malloc(n * sizeof(int32_t)))) memcpy(tmp.m, p, n * sizeof(int32_t)); \
  else                                                                          \
    fail = 1;                                                                   \
  p += n * sizeof(int32_t);
  DISPH_DOUBLE_ARRAYS(GET_D)
  DISPH_INT_ARRAYS(GET_I)
#undef GET_D
#undef GET_I
  /* P of disph, where it is (gamma - 1) q throughout: not held (fields.h EOSP) */
  if (!fail && tmp.P) {
    const disph_scheme_def *sch = disph_scheme_get(disph_ctx_ipar(&tmp, DISPH_PARAM_SCHEME));
    if (sch && !sch->uses_eos) disph_P_unhold(&tmp);
  }
  tmp.order = disph_malloc(n * sizeof(int));
  tmp.rank = disph_malloc(n * sizeof(int));
  tmp.active = disph_malloc(n);
  if (!fail && disph_fields_ensure(&tmp)) fail = 1; /* what the parameters use */
  if (fail || !tmp.order || !tmp.rank || !tmp.active) {
    disph_ctx_free_state(&tmp);
    return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory loading %zu particles", n);
  }
  for (size_t k = 0; k < n; k++) {
    int32_t o;
    memcpy(&o, p, sizeof o), p += sizeof o;
    tmp.order[k] = o;
  }
  memcpy(tmp.active, p, n);
  /* the order must be a permutation */
  for (size_t i = 0; i < n; i++) tmp.rank[i] = -1;
  for (size_t k = 0; k < n; k++) {
    const int o = tmp.order[k];
    if (o < 0 || (size_t)o >= n || tmp.rank[o] != -1) {
      disph_ctx_free_state(&tmp);
      return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "corrupt checkpoint (particle order)");
    }
    tmp.rank[o] = (int)k;
  }
  /* the cells of the saved arrangement (a stable sort of sorted keys keeps it) */
  const unsigned keep = disph_validity(&tmp);
  const size_t na = tmp.nactive;
  tmp.nactive = 1; /* keep every result through the rebuild */
  int rc = disph_cells_build(&tmp);
  tmp.nactive = na;
  disph_set_validity(&tmp, keep);
  if (rc) {
    memcpy(ctx->err, tmp.err, sizeof ctx->err);
    disph_ctx_free_state(&tmp);
    return rc;
  }
  tmp.xfn = ctx->xfn, tmp.xuser = ctx->xuser; /* the exchange function stays */
  disph_ctx_free_state(ctx);
  *ctx = tmp;
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}
