/* scheme_fields.c -- which of the optional arrays of fields.h the
 * configuration (the formulation and the viscosity switches) uses, and
 * DISPH's pressure held only where it differs from the derived one. */
#include <string.h>

#include "core/disph_internal.h"

/* The `need` column of fields.h: does the configuration of ctx use it? */
int disph_fields_needed(const disph_ctx *ctx, int need) {
  const disph_scheme_def *sch = disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME));
  const int sw = disph_ctx_ipar(ctx, DISPH_PARAM_AV_SWITCH);
  switch (need) {
  case DISPH_NEED_ALWAYS: return 1;
  case DISPH_NEED_WEIGHT: return sch && (sch->kick_weight || sch->eos_derivs);
  case DISPH_NEED_SWITCH: return sw != DISPH_AV_SWITCH_NONE;
  case DISPH_NEED_CULLEN: return sw == DISPH_AV_SWITCH_CULLEN;
  case DISPH_NEED_DIVCURL: /* the density pass's divcurl */
    return sw != DISPH_AV_SWITCH_NONE ||
           (disph_ctx_ipar(ctx, DISPH_PARAM_AV_BALSARA) && disph_ctx_ipar(ctx, DISPH_PARAM_DIM) >= 2);
  case DISPH_NEED_DERIVED: return 0; /* never held */
  case DISPH_NEED_EOSP: return sch && sch->uses_eos; /* else P = (gamma - 1) q: disph_P */
  case DISPH_NEED_GRADHF: /* f != 1: grad-h, h from the formulation's weights */
  case DISPH_NEED_GRADHG: /* G != 0: grad-h, a number-density h */
    return disph_ctx_ipar(ctx, DISPH_PARAM_GRADH) &&
           (disph_ctx_ipar(ctx, DISPH_PARAM_H_WEIGHT) == DISPH_H_WEIGHT_NUMBER) ==
               (need == DISPH_NEED_GRADHG);
  default: return 1;
  }
}

int disph_fields_ensure(disph_ctx *ctx) {
  int rc = DISPH_OK;
#define ROW_ENSURE(m, nc, id, name, kind, check, need, fill) \
  if (!rc && !ctx->m && disph_fields_needed(ctx, DISPH_NEED_##need)) rc = disph_array_alloc(ctx, &ctx->m);
  DISPH_DOUBLE_ARRAYS(ROW_ENSURE)
#undef ROW_ENSURE
  return rc;
}

void disph_P_unhold(disph_ctx *ctx) {
  double *P = ctx->P;
  if (!P) return;
  ctx->P = NULL; /* disph_P now derives it */
  for (size_t k = 0; k < ctx->n; k++) {
    const double d = disph_P(ctx, k);
    if (memcmp(&d, &P[k], sizeof d)) {
      ctx->P = P;
      return;
    }
  }
  free(P);
}
