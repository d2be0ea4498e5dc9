/* context.c -- context memory, messages, field and kernel names, status
 * strings, versions (the parameter table: api/params.c). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "disph_internal.h"

static long alloc_countdown = -1;
static int alloc_persist = 0;

/* Tests only (single-threaded set-up): the allocation after k successful
 * ones fails, and with persist every later one too; k < 0 switches it off. */
void disph_test_alloc_fail_after(long k, int persist) {
  alloc_persist = persist;
  alloc_countdown = k;
}

/* 1 if this allocation must fail (the test hook) */
static int alloc_fails(void) {
  long c;
#pragma omp atomic read
  c = alloc_countdown;
  if (c < 0) return 0;
  if (c == 0 && alloc_persist) return 1;
#pragma omp atomic capture
  c = alloc_countdown--;
  if (c <= 0 && alloc_persist) {
#pragma omp atomic write
    alloc_countdown = 0;
  }
  return c == 0 || (c < 0 && alloc_persist);
}

void *disph_malloc(size_t size) { return alloc_fails() ? NULL : malloc(size); }
void *disph_calloc(size_t n, size_t size) { return alloc_fails() ? NULL : calloc(n, size); }
void *disph_realloc(void *p, size_t size) { return alloc_fails() ? NULL : realloc(p, size); }

int disph_ctx_seterr(disph_ctx *ctx, int code, const char *fmt, ...) {
  if (ctx) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(ctx->err, DISPH_ERRLEN, fmt, ap);
    va_end(ap);
  }
  return code;
}

void disph_ctx_clear_error(disph_ctx *ctx) { ctx->err[0] = '\0'; }

int disph_ctx_ipar(const disph_ctx *ctx, int p) { return (int)ctx->param[p]; }

double disph_ctx_ngb(const disph_ctx *ctx) {
  double v = ctx->param[DISPH_PARAM_NGB];
  if (v > 0) return v;
  return disph_kernel_default_ngb(disph_ctx_ipar(ctx, DISPH_PARAM_KERNEL),
                                  disph_ctx_ipar(ctx, DISPH_PARAM_DIM));
}

double disph_wall_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void *disph_ws_take(disph_ctx *ctx, int slot, size_t bytes) {
  if (bytes > ctx->ws_cap[slot] || !ctx->ws[slot]) {
    free(ctx->ws[slot]);
    ctx->ws[slot] = disph_malloc(bytes ? bytes : 1);
    ctx->ws_cap[slot] = ctx->ws[slot] ? bytes : 0;
  }
  return ctx->ws[slot];
}

void disph_ctx_free_state(disph_ctx *ctx) {
  for (int s = 0; s < 2; s++) free(ctx->ws[s]), ctx->ws[s] = NULL, ctx->ws_cap[s] = 0;
  void *arrays[] = {ctx->order, ctx->rank, ctx->active};
  for (size_t i = 0; i < sizeof arrays / sizeof arrays[0]; i++) free(arrays[i]);
#define FREE_D(m, nc, id, name, kind, check, need, fill) free(ctx->m);
#define FREE_I(m, id, name, kind) free(ctx->m);
  DISPH_DOUBLE_ARRAYS(FREE_D)
  DISPH_INT_ARRAYS(FREE_I)
#undef FREE_D
#undef FREE_I
  /* the tree's memory is the context's (neighbours/ builds it) */
  free(ctx->tree.cells);
  free(ctx->tree.groups);
  memset(&ctx->tree, 0, sizeof ctx->tree);
}

DISPH_API void disph_ctx_free(disph_ctx *ctx) {
  if (!ctx) return;
  disph_ctx_free_state(ctx);
  free(ctx);
}

DISPH_API const char *disph_ctx_last_error(const disph_ctx *ctx) {
  return ctx ? ctx->err : "ctx is NULL";
}

DISPH_API const char *disph_kernel_name(int kernel) {
  static const char *names[] = {"cubic", "wendland_c2", "wendland_c4", "wendland_c6"};
  return (kernel >= 0 && kernel < 4) ? names[kernel] : NULL;
}

/* Names and components from the field table (fields.h); every id below
 * DISPH_NFIELD has exactly one row. */
DISPH_STATIC_ASSERT(DISPH_N_PUBLIC_DOUBLE + DISPH_N_INT == DISPH_NFIELD, field_table_count);
#define NAME_D(m, nc, id, name, kind, check, need, fill) [id] = name,
#define NAME_I(m, id, name, kind) [id] = name,
static const char *FIELD_NAMES[DISPH_NFIELD] = {DISPH_PUBLIC_DOUBLE_ARRAYS(NAME_D)
                                                    DISPH_INT_ARRAYS(NAME_I)};
#undef NAME_D
#undef NAME_I
#define NC_D(m, nc, id, name, kind, check, need, fill) [id] = nc,
#define NC_I(m, id, name, kind) [id] = 1,
static const int FIELD_NC[DISPH_NFIELD] = {DISPH_PUBLIC_DOUBLE_ARRAYS(NC_D)
                                               DISPH_INT_ARRAYS(NC_I)};
#undef NC_D
#undef NC_I

DISPH_API const char *disph_field_name(int field) {
  return (field >= 0 && field < DISPH_NFIELD) ? FIELD_NAMES[field] : NULL;
}

DISPH_API int disph_field_components(int field) {
  if (field < 0 || field >= DISPH_NFIELD) return 0;
  return FIELD_NC[field];
}

/* The metadata rows of fields.h, in id order from 0 without a gap (row k
 * has id k), one per field. */
DISPH_STATIC_ASSERT(DISPH_N_META == DISPH_NFIELD, field_meta_count);
#define META_AT(id, units, snap, output, desc) field_meta_at_##id,
enum { DISPH_FIELD_META(META_AT) field_meta_end };
#undef META_AT
#define META_IN_ORDER(id, units, snap, output, desc) \
  DISPH_STATIC_ASSERT((int)field_meta_at_##id == (int)(id), field_meta_row_##id);
DISPH_FIELD_META(META_IN_ORDER)
#undef META_IN_ORDER

typedef struct field_meta {
  const char *units, *snapshot, *description;
  int output;
} field_meta;
enum { META_OUTPUT = 1, META_NOOUTPUT = 0 };
#define META_ROW(id, units, snap, output, desc) [id] = {units, snap, desc, META_##output},
static const field_meta FIELD_META[DISPH_NFIELD] = {DISPH_FIELD_META(META_ROW)};
#undef META_ROW

/* The other bits of disph_field_flags, from the storage rows: vector,
 * int32, settable (what disph_set_field's check accepts), made by the
 * density or the force pass. */
enum {
  BITS_KIND_STATE = 0,
  BITS_KIND_DENS = DISPH_FIELD_BIT_DENSITY,
  BITS_KIND_FORCE = DISPH_FIELD_BIT_FORCE,
  BITS_CHECK_NOSET = 0,
  BITS_CHECK_FINITE = DISPH_FIELD_BIT_SETTABLE,
  BITS_CHECK_POSITIVE = DISPH_FIELD_BIT_SETTABLE,
  BITS_CHECK_POSITION = DISPH_FIELD_BIT_SETTABLE
};
#define BITS_D(m, nc, id, name, kind, check, need, fill) \
  [id] = ((nc) == 3 ? DISPH_FIELD_BIT_VECTOR : 0) | BITS_KIND_##kind | BITS_CHECK_##check,
#define BITS_I(m, id, name, kind) \
  [id] = DISPH_FIELD_BIT_INT32 | DISPH_FIELD_BIT_SETTABLE | BITS_KIND_##kind,
static const int FIELD_BITS[DISPH_NFIELD] = {DISPH_PUBLIC_DOUBLE_ARRAYS(BITS_D)
                                                 DISPH_INT_ARRAYS(BITS_I)};
#undef BITS_D
#undef BITS_I

static int field_valid(int field) { return field >= 0 && field < DISPH_NFIELD; }

DISPH_API const char *disph_field_units(int field) {
  return field_valid(field) ? FIELD_META[field].units : NULL;
}

DISPH_API const char *disph_field_description(int field) {
  return field_valid(field) ? FIELD_META[field].description : NULL;
}

DISPH_API const char *disph_field_snapshot_name(int field) {
  return field_valid(field) && FIELD_META[field].output ? FIELD_META[field].snapshot : NULL;
}

DISPH_API int disph_field_flags(int field) {
  if (!field_valid(field)) return -1;
  return FIELD_BITS[field] | (FIELD_META[field].output ? DISPH_FIELD_BIT_OUTPUT : 0);
}

DISPH_API const char *disph_status_string(int code) {
  switch (code) {
  case DISPH_OK: return "ok";
  case DISPH_ERR_INVALID_ARG: return "invalid argument";
  case DISPH_ERR_NOMEM: return "out of memory";
  case DISPH_ERR_NOT_CONVERGED: return "smoothing length did not converge";
  case DISPH_ERR_STATE: return "invalid call order or state";
  case DISPH_ERR_PARAM: return "unknown parameter or value out of range";
  case DISPH_ERR_UNSUPPORTED: return "unsupported";
  case DISPH_ERR_NONPHYSICAL: return "non-physical state";
  default: return "unknown status";
  }
}

#define STR2(x) #x
#define STR(x) STR2(x)

DISPH_API unsigned disph_version_number(void) { return DISPH_VERSION_NUMBER; }
DISPH_API const char *disph_version_string(void) {
  return STR(DISPH_VERSION_MAJOR) "." STR(DISPH_VERSION_MINOR) "." STR(DISPH_VERSION_PATCH);
}
DISPH_API int disph_abi_version(void) { return DISPH_ABI_VERSION; }

