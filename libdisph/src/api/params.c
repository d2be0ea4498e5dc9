/* params.c -- the parameters: their table (core/params.h: name, default,
 * bounds, what a change makes stale), set and get on a context, and the
 * queries that take no context.  A rule of the table (a parameter whose
 * stale set depends on its old and new value) may ask any lower layer:
 * SCHEME asks the formulation registry whether Z starts again. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/disph_internal.h"

/* Z is GDISPH's (P + P_REF)^zeta dV or DISPH_EOS's Y = (P + P_REF) dV: a
 * switch between the two restarts it (the rule of SCHEME, params.h). */
static unsigned disph_param_rule_scheme(double old, double value, unsigned stale) {
  return disph_scheme_restarts_weight((int)old, (int)value) ? stale
                                                             : stale & ~(unsigned)DISPH_STALE_Z;
}

typedef struct param_def {
  const char *name;
  double def, lo, hi;
  int is_int;
  unsigned stale; /* enum disph_stale bits */
  unsigned (*rule)(double old, double value, unsigned stale);
} param_def;

/* The rows of params.h are in id order from 1, without a gap: row k (from
 * 1) has id k, so every id 1 .. DISPH_NPARAM - 1 has exactly one row. */
#define PARAM_AT(id, name, def, lo, hi, is_int, stale, rule) param_at_##id,
enum { param_at_none = 0, DISPH_PARAMS(PARAM_AT) };
#undef PARAM_AT
#define PARAM_IN_ORDER(id, name, def, lo, hi, is_int, stale, rule) \
  DISPH_STATIC_ASSERT((int)param_at_##id == (int)(id), param_row_##id);
DISPH_PARAMS(PARAM_IN_ORDER)
#undef PARAM_IN_ORDER

/* Index = parameter id; entry 0 unused. */
#define PARAM_ROW(id, name, def, lo, hi, is_int, stale, rule) \
  [id] = {name, def, lo, hi, is_int, (unsigned)(stale), rule},
static const param_def PARAMS[DISPH_NPARAM] = {DISPH_PARAMS(PARAM_ROW)};
#undef PARAM_ROW

static int param_valid(int p) { return p >= 1 && p < DISPH_NPARAM; }

void disph_param_defaults(disph_ctx *ctx) {
  for (int p = 1; p < DISPH_NPARAM; p++) ctx->param[p] = PARAMS[p].def;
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
    const double old = ctx->param[param];
    ctx->param[param] = value;
    disph_invalidate(ctx, d->rule ? d->rule(old, value, d->stale) : d->stale);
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

DISPH_API int disph_param_invalidates(int param) {
  return param_valid(param) ? (int)PARAMS[param].stale : -1;
}
