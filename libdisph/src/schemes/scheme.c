/* scheme.c -- registry of formulations: DISPH_SCHEME_* -> phase functions.
 * Looked up once per pass; the pair loops in density.c and forces.c are the
 * same for every formulation, which enters only through per-particle weights
 * and force coefficients (see disph_coeffs in disph_internal.h). */
#include "core/disph_internal.h"

const disph_scheme_def *disph_scheme_get(int scheme) {
  switch (scheme) {
  case DISPH_SCHEME_SSPH: return &disph_scheme_ssph;
  case DISPH_SCHEME_DISPH: return &disph_scheme_disph;
  case DISPH_SCHEME_GDISPH: return &disph_scheme_gdisph;
  case DISPH_SCHEME_DISPH_EOS: return &disph_scheme_disph_eos;
  default: return 0;
  }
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
