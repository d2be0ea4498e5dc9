/* arrays.c -- the particle arrays of a context (fields.h): allocation with
 * their fill values, the member behind a field id, and the first bad value
 * of a pass's outputs. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "disph_internal.h"

/* One array of nc n doubles, every value fill (NULL when out of memory). */
double *disph_array_new(size_t n, int nc, double fill) {
  if (fill == 0.0) return disph_calloc((size_t)nc * n, sizeof(double));
  double *a = disph_malloc((size_t)nc * n * sizeof(double));
  if (a)
    for (size_t i = 0; i < (size_t)nc * n; i++) a[i] = fill;
  return a;
}

/* Allocate the array at *a (a member of ctx: a row of fields.h) if it is
 * NULL, holding its fill value. */
int disph_array_alloc(disph_ctx *ctx, double **a) {
  if (*a) return DISPH_OK;
#define ROW_ALLOC(m, nc, id, name, kind, check, need, fill) \
  if (a == &ctx->m) *a = disph_array_new(ctx->n, nc, fill);
  DISPH_DOUBLE_ARRAYS(ROW_ALLOC)
#undef ROW_ALLOC
  if (!*a)
    return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory for the arrays of %zu particles",
                            ctx->n);
  return DISPH_OK;
}

/* What an unallocated public double field reads as (fields.h, fill) */
double disph_field_fill(int field) {
  switch (field) {
#define CASE_FILL(m, nc, id, name, kind, check, need, fill) \
  case id: return fill;
    DISPH_PUBLIC_DOUBLE_ARRAYS(CASE_FILL)
#undef CASE_FILL
  default: return 0.0;
  }
}

int disph_field_need(int field) {
  switch (field) {
#define CASE_NEED(m, nc, id, name, kind, check, need, fill) \
  case id: return DISPH_NEED_##need;
    DISPH_PUBLIC_DOUBLE_ARRAYS(CASE_NEED)
#undef CASE_NEED
  default: return DISPH_NEED_ALWAYS;
  }
}

/* The member holding the array of a public double field (NULL for another id). */
double **disph_field_slot(disph_ctx *ctx, int field) {
  switch (field) {
#define CASE_SLOT(m, nc, id, name, kind, check, need, fill) \
  case id: return &ctx->m;
    DISPH_PUBLIC_DOUBLE_ARRAYS(CASE_SLOT)
#undef CASE_SLOT
  default: return NULL;
  }
}

/* The array behind a public double field (NULL for another id, or an
 * optional array not allocated: it reads as its fill value). */
double *disph_field_ptr(const disph_ctx *ctx, int field) {
  switch (field) {
#define CASE_PTR(m, nc, id, name, kind, check, need, fill) \
  case id: return ctx->m;
    DISPH_PUBLIC_DOUBLE_ARRAYS(CASE_PTR)
#undef CASE_PTR
  default: return NULL;
  }
}

size_t disph_first_bad(const disph_ctx *ctx,
                       int (*bad)(const disph_ctx *ctx, const void *user, const double *aux,
                                  size_t k),
                       const void *user, const double *aux) {
  const size_t n = ctx->n, nch = (n + DISPH_CHECK_CHUNK - 1) / DISPH_CHECK_CHUNK;
  size_t kbad = n;
  const int nt = DISPH_PAR_THREADS(ctx, n);
  (void)nt; /* unused without OpenMP */
#pragma omp parallel for num_threads(nt) schedule(static) reduction(min : kbad)
  for (size_t c = 0; c < nch; c++) {
    const size_t k1 = (c + 1) * DISPH_CHECK_CHUNK < n ? (c + 1) * DISPH_CHECK_CHUNK : n;
    for (size_t k = c * DISPH_CHECK_CHUNK; k < k1; k++)
      if (ctx->active[k] && bad(ctx, user, aux, k)) {
        if (k < kbad) kbad = k;
        break;
      }
  }
  return kbad;
}
