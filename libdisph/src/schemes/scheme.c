/* scheme.c -- registry of formulations: DISPH_SCHEME_* -> phase functions.
 * The rows are DISPH_SCHEMES (core/disph_internal.h); each formulation is
 * its own schemes/scheme_*.c.  Looked up once per pass; the pair loops in
 * density.c and forces.c are the same for every formulation, which enters
 * only through per-particle weights and force coefficients (see
 * disph_coeffs in disph_internal.h). */
#include "core/disph_internal.h"

/* every row's id in [0, DISPH_NSCHEME) and, as the rows are DISPH_NSCHEME,
 * none twice (a repeated index of the table below warns, -Woverride-init in
 * -Wextra, and leaves a hole: test_schemes checks that every id below
 * DISPH_NSCHEME has a formulation), so the ids are 0 .. DISPH_NSCHEME - 1 */
#define ROW_IN_RANGE(id, def) \
  DISPH_STATIC_ASSERT((int)(id) >= 0 && (int)(id) < (int)DISPH_NSCHEME, def##_id);
DISPH_SCHEMES(ROW_IN_RANGE)
#undef ROW_IN_RANGE

#define ROW_ENTRY(id, def) [id] = &def,
static const disph_scheme_def *const TABLE[DISPH_NSCHEME] = {DISPH_SCHEMES(ROW_ENTRY)};
#undef ROW_ENTRY

const disph_scheme_def *disph_scheme_get(int scheme) {
  return scheme >= 0 && scheme < (int)DISPH_NSCHEME ? TABLE[scheme] : 0;
}

DISPH_API int disph_scheme_ghost_fields(int scheme, int pass, int *fields, int max) {
  const disph_scheme_def *s = disph_scheme_get(scheme);
  if (!s || (pass != 0 && pass != 1)) return -1;
  const int *list = pass == 0 ? s->ghost_density_fields : s->ghost_force_fields;
  int n = 0;
  for (; list[n] >= 0; n++)
    if (fields && n < max) fields[n] = list[n];
  return n;
}

/* Z holds the weight made for the scheme's parameters, so a change of ZETA
 * or P_REF restarts it (context.c); a preset fixes some of them (DISPH_EOS:
 * zeta = 1), so a switch to or from a preset restarts it too.  Between the
 * other formulations Z is kept (it is GDISPH's, unused by SSPH and DISPH). */
int disph_scheme_restarts_weight(int from, int to) {
  const disph_scheme_def *a = disph_scheme_get(from), *b = disph_scheme_get(to);
  return (a && a->preset_of) || (b && b->preset_of);
}

/* An absent P (disph_P): the derived pressure of the current formulation.
 * P is held for every formulation that takes an EOS once a compute call has
 * run with it (disph_fields_ensure); between a switch to one and that call
 * the absent P is still the one the last formulation without an EOS
 * derived: that of the first row that derives one (only disph does). */
double disph_scheme_pressure(const disph_ctx *ctx, size_t k) {
  const disph_scheme_def *s = disph_scheme_get(disph_ctx_ipar(ctx, DISPH_PARAM_SCHEME));
  for (int i = 0; !(s && s->pressure) && i < (int)DISPH_NSCHEME; i++) s = TABLE[i];
  return s && s->pressure ? s->pressure(ctx, k) : 0.0; /* (none: P's fill) */
}

/* ---- the formulation queries of disph.h ------------------------------------ */
DISPH_API int disph_scheme_count(void) { return (int)DISPH_NSCHEME; }

DISPH_API const char *disph_scheme_name(int scheme) {
  const disph_scheme_def *s = disph_scheme_get(scheme);
  return s ? s->name : NULL;
}

DISPH_API int disph_scheme_flags(int scheme) {
  const disph_scheme_def *s = disph_scheme_get(scheme);
  if (!s) return -1;
  /* P_REF enters every EOS evaluation that gives the derivatives (density.c) */
  return (s->uses_eos ? DISPH_SCHEME_FLAG_TAKES_EOS : 0) |
         (s->ideal_gas_only ? DISPH_SCHEME_FLAG_IDEAL_GAS_ONLY : 0) |
         (s->kick_weight ? DISPH_SCHEME_FLAG_EVOLVED_WEIGHT : 0) |
         (s->eos_derivs ? DISPH_SCHEME_FLAG_EOS_DERIVATIVES | DISPH_SCHEME_FLAG_USES_P_REF : 0) |
         (s->uses_zeta ? DISPH_SCHEME_FLAG_USES_ZETA : 0);
}

/* the id of a formulation of the table */
static int scheme_id(const disph_scheme_def *s) {
  for (int i = 0; i < (int)DISPH_NSCHEME; i++)
    if (TABLE[i] == s) return i;
  return -1;
}

DISPH_API int disph_scheme_query(int scheme, int what, double *value) {
  const disph_scheme_def *s = disph_scheme_get(scheme);
  if (!s) return DISPH_ERR_PARAM;
  double v;
  switch (what) {
  case DISPH_SCHEME_INFO_ZETA: v = s->zeta > 0 ? s->zeta : -1.0; break;
  case DISPH_SCHEME_INFO_PRESET_OF: v = s->preset_of ? scheme_id(s->preset_of) : -1; break;
  case DISPH_SCHEME_INFO_PRESET_PARAM: v = s->preset_of ? s->preset_param : -1; break;
  case DISPH_SCHEME_INFO_PRESET_VALUE: v = s->preset_of ? s->preset_value : 0.0; break;
  default: return DISPH_ERR_PARAM;
  }
  if (!value) return DISPH_ERR_INVALID_ARG;
  *value = v;
  return DISPH_OK;
}

DISPH_API int disph_scheme_evolved_fields(int scheme, int *fields, int max) {
  const disph_scheme_def *s = disph_scheme_get(scheme);
  if (!s) return -1;
  int n = 0;
  for (; s->evolved_fields[n] >= 0; n++)
    if (fields && n < max) fields[n] = s->evolved_fields[n];
  return n;
}

DISPH_API const char *disph_scheme_description(int scheme) {
  const disph_scheme_def *s = disph_scheme_get(scheme);
  return s ? s->description : NULL;
}
