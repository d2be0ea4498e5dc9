/* ctx.c -- the public entry points that set up a context across the
 * layers: creation (parameters from their table, materials from the EOS
 * layer) and the build description (the instruction set the neighbour scans
 * chose at load). */
#include "core/disph_internal.h"

DISPH_API disph_ctx *disph_ctx_create(void) {
  disph_ctx *ctx = disph_calloc(1, sizeof *ctx);
  if (!ctx) return NULL;
  disph_param_defaults(ctx);
  disph_eos_init(ctx);
  return ctx;
}

#define STR2(x) #x
#define STR(x) STR2(x)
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
