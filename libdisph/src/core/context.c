/* context.c -- context lifetime, parameters, status strings, versions. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "disph_internal.h"

typedef struct param_def {
  const char *name;
  double def, lo, hi;
  int is_int;
} param_def;

/* Index = parameter id; entry 0 unused. */
static const param_def PARAMS[DISPH_NPARAM] = {
    {NULL, 0, 0, 0, 0},
    {"dim", 3, 1, 3, 1},
    {"scheme", DISPH_SCHEME_DISPH, 0, DISPH_NSCHEME - 1, 1},
    {"gradh", 1, 0, 1, 1},
    {"kernel", DISPH_KERNEL_CUBIC, 0, 3, 1},
    {"ngb", 0, 0, 1e4, 0},
    {"gamma", 5.0 / 3.0, 1.0 + 1e-12, 10, 0},
    {"av_alpha", 1, 0, 10, 0},
    {"av_beta", 3, 0, 10, 0},
    {"av_balsara", 0, 0, 1, 1},
    {"h_tol", 1e-6, 1e-14, 0.1, 0},
    {"h_max_iter", 100, 1, 10000, 1},
    {"cfl", 0.3, 1e-6, 1, 0},
    {"c_force", 0.25, 1e-6, 10, 0},
    {"num_threads", 0, 0, 1024, 1},
    {"box_min_x", 0, -1e300, 1e300, 0},
    {"box_min_y", 0, -1e300, 1e300, 0},
    {"box_min_z", 0, -1e300, 1e300, 0},
    {"box_max_x", 1, -1e300, 1e300, 0},
    {"box_max_y", 1, -1e300, 1e300, 0},
    {"box_max_z", 1, -1e300, 1e300, 0},
    {"periodic_x", 0, 0, 1, 1},
    {"periodic_y", 0, 0, 1, 1},
    {"periodic_z", 0, 0, 1, 1},
    {"ext_acc_x", 0, -1e300, 1e300, 0},
    {"ext_acc_y", 0, -1e300, 1e300, 0},
    {"ext_acc_z", 0, -1e300, 1e300, 0},
    {"c_energy", 0.3, 1e-6, 10, 0},
    {"u_floor", 0, 0, 1e300, 0},
    {"h_weight", DISPH_H_WEIGHT_NUMBER, 0, 1, 1},
    {"zeta", 0.1, 1e-3, 1, 0},
    {"p_floor", 0, -1e300, 1e300, 0},
    {"p_ref", 0, 0, 1e300, 0},
    {"av_switch", DISPH_AV_SWITCH_NONE, 0, 2, 1},
    {"av_alpha_min", 0.02, 0, 10, 0},
    {"av_alpha_max", 2, 0, 10, 0},
    {"av_decay", 0, 0, 10, 0},
    {"dt_min", 0, 0, 1e300, 0},
    {"dt_stall", 1e-9, 0, 1, 0},
    {"timesteps", DISPH_TIMESTEPS_GLOBAL, 0, 1, 1},
    {"timestep_limiter", 1, 0, 1, 1},
};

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

static int param_valid(int p) { return p >= 1 && p < DISPH_NPARAM; }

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

DISPH_API disph_ctx *disph_ctx_create(void) {
  disph_ctx *ctx = disph_calloc(1, sizeof *ctx);
  if (!ctx) return NULL;
  for (int p = 1; p < DISPH_NPARAM; p++) ctx->param[p] = PARAMS[p].def;
  disph_eos_init(ctx);
  return ctx;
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
  disph_cells_free(&ctx->tree);
}

DISPH_API void disph_ctx_free(disph_ctx *ctx) {
  if (!ctx) return;
  disph_ctx_free_state(ctx);
  free(ctx);
}

DISPH_API const char *disph_ctx_last_error(const disph_ctx *ctx) {
  return ctx ? ctx->err : "ctx is NULL";
}

DISPH_API int disph_ctx_set_param(disph_ctx *ctx, int param, double value) {
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  if (!param_valid(param))
    return disph_ctx_seterr(ctx, DISPH_ERR_PARAM, "unknown parameter id %d", param);
  const param_def *d = &PARAMS[param];
  if (!(value >= d->lo && value <= d->hi)) {
    /* a bound such as gamma's 1 + 1e-12 prints as 1 with %g: then show all digits */
    char lo[32], hi[32], v[32];
    snprintf(v, sizeof v, "%g", value);
    snprintf(lo, sizeof lo, "%g", d->lo);
    snprintf(hi, sizeof hi, "%g", d->hi);
    if (!strcmp(v, lo)) snprintf(lo, sizeof lo, "%.17g", d->lo);
    if (!strcmp(v, hi)) snprintf(hi, sizeof hi, "%.17g", d->hi);
    return disph_ctx_seterr(ctx, DISPH_ERR_PARAM, "parameter %s = %.17g is outside [%s, %s]",
                            d->name, value, lo, hi);
  }
  if (d->is_int && value != floor(value))
    return disph_ctx_seterr(ctx, DISPH_ERR_PARAM, "parameter %s = %g must be a whole number",
                            d->name, value);
  if (ctx->param[param] != value) {
    /* Z is made for the scheme's parameters: a preset fixes some (scheme.c) */
    if (param == DISPH_PARAM_SCHEME &&
        disph_scheme_restarts_weight((int)ctx->param[param], (int)value))
      ctx->z_set = 0;
    ctx->param[param] = value;
    /* Z = (P + P_REF)^zeta dV depends on zeta and P_REF, and the start of
     * an evolved weight on the scheme */
    if (param == DISPH_PARAM_ZETA || param == DISPH_PARAM_P_REF) ctx->z_set = 0;
    /* Invalidate what depends on the parameter: the time-step coefficients
     * other than CFL and the thread count leave computed fields valid. */
    if (param == DISPH_PARAM_AV_SWITCH) ctx->alpha_set = 0; /* restart alpha at AV_ALPHA */
    if (param == DISPH_PARAM_CFL || param == DISPH_PARAM_AV_ALPHA ||
        param == DISPH_PARAM_AV_BETA || param == DISPH_PARAM_EXT_ACC_X ||
        param == DISPH_PARAM_EXT_ACC_Y || param == DISPH_PARAM_EXT_ACC_Z) {
      ctx->have_forces = 0;
    } else if (param != DISPH_PARAM_NUM_THREADS && param != DISPH_PARAM_C_FORCE &&
               param != DISPH_PARAM_C_ENERGY && param != DISPH_PARAM_U_FLOOR &&
               param != DISPH_PARAM_AV_ALPHA_MIN && param != DISPH_PARAM_AV_ALPHA_MAX &&
               param != DISPH_PARAM_AV_DECAY && param != DISPH_PARAM_DT_MIN &&
               param != DISPH_PARAM_DT_STALL && param != DISPH_PARAM_TIMESTEPS &&
               param != DISPH_PARAM_TIMESTEP_LIMITER) {
      ctx->have_density = 0;
      ctx->have_forces = 0;
    }
  }
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

DISPH_API int disph_ctx_get_param(const disph_ctx *ctx_c, int param, double *value) {
  disph_ctx *ctx = (disph_ctx *)ctx_c; /* only the error message is written */
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  if (!value) return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "value is NULL");
  if (!param_valid(param))
    return disph_ctx_seterr(ctx, DISPH_ERR_PARAM, "unknown parameter id %d", param);
  *value = ctx->param[param];
  return DISPH_OK;
}

DISPH_API int disph_param_bounds(int param, double *lo, double *hi, int *is_integer) {
  if (!param_valid(param)) return DISPH_ERR_PARAM;
  if (lo) *lo = PARAMS[param].lo;
  if (hi) *hi = PARAMS[param].hi;
  if (is_integer) *is_integer = PARAMS[param].is_int;
  return DISPH_OK;
}

DISPH_API int disph_param_default(int param, double *value) {
  if (!param_valid(param)) return DISPH_ERR_PARAM;
  if (!value) return DISPH_ERR_INVALID_ARG;
  *value = PARAMS[param].def;
  return DISPH_OK;
}

DISPH_API const char *disph_param_name(int param) {
  return param_valid(param) ? PARAMS[param].name : NULL;
}

DISPH_API const char *disph_scheme_name(int scheme) {
  const disph_scheme_def *s = disph_scheme_get(scheme);
  return s ? s->name : NULL;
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

#ifndef DISPH_BUILD_FLAGS
#define DISPH_BUILD_FLAGS "unknown"
#endif
#ifndef DISPH_GIT_HASH
#define DISPH_GIT_HASH "unknown"
#endif
#ifdef _OPENMP
#define DISPH_OMP_STR "openmp=on"
#else
#define DISPH_OMP_STR "openmp=off"
#endif
#ifdef __VERSION__
#define DISPH_CC_STR __VERSION__
#else
#define DISPH_CC_STR "unknown compiler"
#endif

/* one static string per instruction-set level (the loops chosen when the
 * library was loaded, disph_scan_get_level) */
#define BUILD_INFO(SIMD)                                                                     \
  "libdisph " STR(DISPH_VERSION_MAJOR) "." STR(DISPH_VERSION_MINOR) "." STR(                 \
      DISPH_VERSION_PATCH) "; cc " DISPH_CC_STR "; flags " DISPH_BUILD_FLAGS "; " DISPH_OMP_STR \
                           "; simd " SIMD "; git " DISPH_GIT_HASH
DISPH_API const char *disph_build_info(void) {
  switch (disph_simd_level()) {
  case 1: return BUILD_INFO("avx2");
  case 2: return BUILD_INFO("avx2+avx512f");
  case 3: return BUILD_INFO("avx512f");
  default: return BUILD_INFO("portable");
  }
}
