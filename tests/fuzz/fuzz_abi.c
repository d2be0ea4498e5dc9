/* fuzz_abi.c -- a libFuzzer harness over libdisph's C ABI (make fuzz).
 *
 * Each input is decoded into a context's parameters, a set of particles
 * (positions, velocities, masses, u, h drawn from the bytes, from ordinary
 * values to 1e+-300, subnormals, exact duplicates and every particle at one
 * point), optional materials, wall flags and an active list, then a short
 * sequence of calls (density, forces, steps, set_field of inputs and of
 * ghost density outputs, set_param with any id and value, set_active,
 * materials, set_stat, eos_eval).  After every call the harness checks what
 * disph.h promises:
 *   - the return code is one of enum disph_status;
 *   - a failed call leaves a non-empty disph_ctx_last_error, a successful
 *     one of the calls that clear it leaves "";
 *   - no array the caller passed in is modified (compared with a copy);
 *   - a failed get_field writes nothing; a successful one writes exactly the
 *     entries it documents (the active ones for computed fields under an
 *     active list), every one finite, and 0 in the unused components of a
 *     vector in 1D and 2D;
 *   - a failed set_particles / set_field / set_field_i32 / set_param /
 *     set_material / set_active / disph_step leaves the particle state
 *     (pos, vel, mass, u, h, flags, material, Z, alpha) and the parameters as
 *     they were; a failed compute_density leaves pos, vel, mass, u and h;
 *   - DISPH_OK never comes with a non-finite output: fields (above), run
 *     statistics, dt_taken (also 0 < dt <= dt_max), eos_eval's P and c_s;
 * and ASan/UBSan (with float-cast-overflow) catch memory errors and
 * undefined behaviour.  A violation prints "FINDING: ..." and traps, so
 * libFuzzer saves the input; FUZZ_VERBOSE=1 prints every decoded call
 * (run the saved input again with it to see what happened).
 *
 * Work per input is capped (n <= 64, at most 8 calls, at most 3 steps a
 * call) to keep the rate high.  No OpenMP: with n <= 64 every loop of the
 * library runs on one thread anyway (DISPH_PAR_MIN_NGB = 4096), and the
 * threaded build would need clang's libomp besides.
 */
#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "disph.h"

/* the size of the library's message buffer (DISPH_ERRLEN in libdisph/src/disph_internal.h) */
#define ERRLEN 640

enum { NMAX = 64, MAXOPS = 8, NFIELD = 23, NSTAT = 16, NPARAM = 39 };

/* ---- reading the bytes (zeros once they run out) ------------------------ */
typedef struct rd {
  const uint8_t *p;
  size_t n, i;
} rd;
static unsigned u8(rd *r) { return r->i < r->n ? r->p[r->i++] : 0u; }
static unsigned u16(rd *r) {
  const unsigned a = u8(r);
  return a | u8(r) << 8;
}
static uint64_t u64(rd *r) {
  uint64_t v = 0;
  for (int b = 0; b < 8; b++) v |= (uint64_t)u8(r) << (8 * b);
  return v;
}
static unsigned pick(rd *r, unsigned k) { return u8(r) % k; }
static double unit(rd *r) { return u16(r) / 65536.0; } /* [0, 1) */
static double sgn(rd *r) { return (u8(r) & 1) ? -1.0 : 1.0; }

/* Any double: zero, subnormals, the ends of the range, a random decade in
 * [1e-300, 1e300], raw bits (NaN and inf included), or ordinary values. */
static double any_double(rd *r) {
  switch (u8(r) % 16) {
  case 0: return 0.0;
  case 1: return sgn(r) * ldexp(1.0 + u16(r), -1074); /* subnormal */
  case 2: return sgn(r) * DBL_MAX;
  case 3: return sgn(r) * 1e308;
  case 4: return sgn(r) * (1.0 + unit(r)) * pow(10.0, (double)pick(r, 201) + 100.0); /* 1e100..1e300 */
  case 5: return sgn(r) * (1.0 + unit(r)) * pow(10.0, -(double)pick(r, 201) - 100.0); /* 1e-300..1e-100 */
  case 6: return sgn(r) * DBL_MIN * (1.0 + unit(r));
  case 7: {
    const uint64_t b = u64(r);
    double d;
    memcpy(&d, &b, sizeof d);
    return d;
  }
  case 8: return sgn(r) * (1.0 + unit(r)) * pow(10.0, (double)pick(r, 601) - 300.0);
  case 9: return sgn(r) * 1e300;
  case 10: return sgn(r) * 1e-300;
  default: return sgn(r) * 4.0 * unit(r);
  }
}

/* A positive quantity of typical size `typ`: mostly typ times a factor in
 * [0.25, 4), sometimes any double (non-positive and non-finite included). */
static double pos_value(rd *r, double typ, unsigned wild) {
  const unsigned c = u8(r);
  if (wild && c % 16 < wild) return any_double(r);
  if (c % 16 == 15) return typ * pow(10.0, (double)pick(r, 21) - 10.0); /* 1e-10 .. 1e10 typ */
  return typ * (0.25 + 3.75 * unit(r));
}

/* ---- tracing and findings ----------------------------------------------- */
static int verbose = -1;
static int cur_op = -1;
static void trace(const char *fmt, ...) {
  if (!verbose) return;
  va_list ap;
  va_start(ap, fmt);
  fputs("  ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}
static void trace_arr(const char *name, const double *a, size_t n, int nc) {
  if (!verbose) return;
  fprintf(stderr, "    %s:", name);
  for (size_t i = 0; i < n * (size_t)nc; i++)
    fprintf(stderr, "%s%.17g", i % (size_t)nc == 0 ? (i ? " | " : " ") : ",", a[i]);
  fputc('\n', stderr);
}
/* FUZZ_SURVEY=1: a finding does not stop the run; each distinct kind
 * (format string) is printed once with the input that found it
 * (survey-<k> in the working directory), and the input is abandoned.  For
 * surveying what the fuzzer finds; make fuzz stops at the first. */
static int survey = -1;
static jmp_buf survey_jmp;
static const uint8_t *cur_data;
static size_t cur_size;
enum { NKINDS = 256 };
static const char *kinds[NKINDS];
static long kind_count[NKINDS];
static int nkinds;
static void survey_report(void) {
  for (int k = 0; k < nkinds; k++) fprintf(stderr, "SURVEY kind %d: %ld inputs: %s\n", k, kind_count[k], kinds[k]);
}
static void finding(const char *fmt, ...) {
  va_list ap;
  if (survey == 1) {
    int k = 0;
    while (k < nkinds && kinds[k] != fmt) k++;
    if (k == nkinds && nkinds < NKINDS) {
      kinds[nkinds++] = fmt;
      char name[32];
      snprintf(name, sizeof name, "survey-%d", k);
      FILE *f = fopen(name, "wb");
      if (f) fwrite(cur_data, 1, cur_size, f), fclose(f);
      va_start(ap, fmt);
      fprintf(stderr, "SURVEY new kind %d (call %d): ", k, cur_op);
      vfprintf(stderr, fmt, ap);
      fputc('\n', stderr);
      va_end(ap);
    }
    if (k < NKINDS) kind_count[k]++;
    longjmp(survey_jmp, 1);
  }
  va_start(ap, fmt);
  fprintf(stderr, "FINDING (call %d): ", cur_op);
  vfprintf(stderr, fmt, ap);
  fputs("\n(run the input again with FUZZ_VERBOSE=1 to see the decoded calls)\n", stderr);
  va_end(ap);
  fflush(stderr);
  __builtin_trap();
}

/* ---- the harness's view of the context ---------------------------------- */
typedef struct hstate {
  disph_ctx *ctx;
  size_t n;                  /* particles held (0 = none) */
  int dim;                   /* DIM at the last successful set_particles */
  unsigned char act[NMAX];   /* 1 if active (all when nact == 0) */
  size_t nact;
  size_t ng;                 /* ghosts: the last ng particles (disph_ctx_set_nghost) */
  unsigned wild;             /* how often values are drawn from any_double */
  uint64_t callback_mats;    /* materials whose EOS is the callback */
} hstate;

static const char *last_error(const hstate *s) { return disph_ctx_last_error(s->ctx); }

/* Refusals of valid-looking input are counted by kind and printed at exit
 * (their message with the numbers blanked): DISPH_ERR_NONPHYSICAL and
 * NOT_CONVERGED are where the open limits of the double range show (e.g.
 * SSPH's P / rho^2 at rho ~ 1e-170, r^2 beyond 1e154), so they stay visible
 * in every run instead of passing silently. */
enum { NREFUSE = 96, REFUSE_LEN = 90 };
static char refuse_kind[NREFUSE][REFUSE_LEN];
static long refuse_count[NREFUSE], refuse_other;
static int nrefuse;
static void refuse_report(void) {
  fprintf(stderr, "fuzz_abi: refusals by kind (DISPH_ERR_NONPHYSICAL / NOT_CONVERGED, numbers as #):\n");
  for (int a = 0; a < nrefuse; a++) { /* most frequent first */
    int b = a;
    for (int c = a + 1; c < nrefuse; c++)
      if (refuse_count[c] > refuse_count[b]) b = c;
    char t[REFUSE_LEN];
    const long tc = refuse_count[a];
    memcpy(t, refuse_kind[a], REFUSE_LEN), memcpy(refuse_kind[a], refuse_kind[b], REFUSE_LEN),
        memcpy(refuse_kind[b], t, REFUSE_LEN);
    refuse_count[a] = refuse_count[b], refuse_count[b] = tc;
    fprintf(stderr, "  %9ld  %s\n", refuse_count[a], refuse_kind[a]);
  }
  if (refuse_other) fprintf(stderr, "  %9ld  (other kinds)\n", refuse_other);
}
static void count_refusal(int rc, const char *call, const char *msg) {
  if (rc != DISPH_ERR_NONPHYSICAL && rc != DISPH_ERR_NOT_CONVERGED) return;
  static int registered;
  if (!registered) registered = 1, atexit(refuse_report);
  char k[REFUSE_LEN];
  size_t o = (size_t)snprintf(k, sizeof k, "%s: ", call);
  for (const char *m = msg; *m && o + 1 < sizeof k; m++) {
    const int num = (*m >= '0' && *m <= '9') || ((*m == '-' || *m == '+' || *m == '.') && m[1] >= '0' && m[1] <= '9');
    if (num) {
      while (*m && strchr("0123456789.e+-", *m)) m++;
      m--;
      if (!(o > 0 && k[o - 1] == '#')) k[o++] = '#';
    } else if (!strncmp(m, "nan", 3) || !strncmp(m, "inf", 3) || !strncmp(m, "-nan", 4) ||
               !strncmp(m, "-inf", 4)) {
      m += *m == '-' ? 3 : 2;
      if (!(o > 0 && k[o - 1] == '#')) k[o++] = '#';
    } else {
      k[o++] = *m;
    }
  }
  k[o] = 0;
  for (int a = 0; a < nrefuse; a++)
    if (!strcmp(refuse_kind[a], k)) {
      refuse_count[a]++;
      return;
    }
  if (nrefuse < NREFUSE) {
    memcpy(refuse_kind[nrefuse], k, sizeof k);
    refuse_count[nrefuse++] = 1;
  } else {
    refuse_other++;
  }
}

static void check_rc(const hstate *s, const char *call, int rc, int clears) {
  if (rc < DISPH_OK || rc > DISPH_ERR_NONPHYSICAL) finding("%s returned %d, not a disph_status", call, rc);
  const char *e = last_error(s);
  if (!e) finding("%s: last_error is NULL", call);
  if (memchr(e, 0, ERRLEN) == NULL)
    finding("%s: last_error is not terminated within %d bytes", call, ERRLEN);
  if (rc != DISPH_OK && e[0] == 0) finding("%s failed with %d (%s) and an empty last_error", call, rc,
                                           disph_status_string(rc));
  if (rc == DISPH_OK && clears && e[0] != 0)
    finding("%s succeeded but last_error is '%s' (documented: \"\" after a success)", call, e);
  trace("-> %s: %d %s%s%s", call, rc, disph_status_string(rc), rc ? ": " : "", rc ? e : "");
  count_refusal(rc, call, e);
}

static void check_same(const char *call, const char *what, const void *a, const void *b, size_t len) {
  if (len && memcmp(a, b, len)) finding("%s modified the caller's input array %s", call, what);
}

/* The particle state and parameters, for "failure leaves the state". */
typedef struct snap {
  int ok[7];
  double f[7][3 * NMAX];
  int32_t flags[NMAX], mat[NMAX];
  double par[NPARAM];
} snap;
static const int SNAP_FIELDS[7] = {DISPH_FIELD_POS, DISPH_FIELD_VEL, DISPH_FIELD_MASS, DISPH_FIELD_U,
                                   DISPH_FIELD_H, DISPH_FIELD_Z, DISPH_FIELD_ALPHA};

static void take_snap(const hstate *s, snap *sn) {
  memset(sn, 0, sizeof *sn);
  if (s->n) {
    for (int q = 0; q < 7; q++)
      sn->ok[q] = disph_get_field(s->ctx, SNAP_FIELDS[q], s->n, sn->f[q]) == DISPH_OK;
    disph_get_field_i32(s->ctx, DISPH_FIELD_FLAGS, s->n, sn->flags);
    disph_get_field_i32(s->ctx, DISPH_FIELD_MATERIAL, s->n, sn->mat);
  }
  for (int p = 1; p < NPARAM; p++) disph_ctx_get_param(s->ctx, p, &sn->par[p]);
}

/* mask: which of SNAP_FIELDS to compare (bit q) */
enum { ALL_STATE = 0x7f, NO_SOLVED = 0x0f /* pos, vel, mass, u: not h, Z, alpha */ };
static void compare_snap(const hstate *s, const snap *a, const char *call, int mask, int ints) {
  snap b;
  take_snap(s, &b);
  for (int q = 0; q < 7; q++)
    if ((mask >> q & 1) && a->ok[q] && b.ok[q] &&
        memcmp(a->f[q], b.f[q], s->n * (size_t)disph_field_components(SNAP_FIELDS[q]) * sizeof(double)))
      finding("%s failed but changed the context's %s", call, disph_field_name(SNAP_FIELDS[q]));
  if (ints && (memcmp(a->flags, b.flags, sizeof b.flags) || memcmp(a->mat, b.mat, sizeof b.mat)))
    finding("%s failed but changed the context's flags or materials", call);
  if (memcmp(a->par, b.par, sizeof b.par)) finding("%s failed but changed a parameter", call);
}

static int is_state_field(int f) {
  return f <= DISPH_FIELD_H || f == DISPH_FIELD_Z || f == DISPH_FIELD_ALPHA;
}

#define SENTINEL_BITS 0x7ff4dead5ee1f00dULL /* a signalling-NaN pattern */
static double sentinel(void) {
  const uint64_t b = SENTINEL_BITS;
  double d;
  memcpy(&d, &b, sizeof d);
  return d;
}
static int is_sentinel(double d) {
  uint64_t b;
  memcpy(&b, &d, sizeof b);
  return b == SENTINEL_BITS;
}

/* Every readable field: written entries finite, the others untouched. */
static void check_outputs(const hstate *s, const char *after) {
  if (!s->n) return;
  static double out[3 * NMAX];
  for (int f = 0; f < NFIELD; f++) {
    if (f == DISPH_FIELD_FLAGS || f == DISPH_FIELD_MATERIAL) continue;
    const int nc = disph_field_components(f);
    for (size_t i = 0; i < 3 * NMAX; i++) out[i] = sentinel();
    const int rc = disph_get_field(s->ctx, f, s->n, out);
    if (rc < DISPH_OK || rc > DISPH_ERR_NONPHYSICAL) finding("get_field(%d) returned %d", f, rc);
    if (rc != DISPH_OK) {
      if (!last_error(s)[0]) finding("get_field(%s) failed with %d and no message", disph_field_name(f), rc);
      for (size_t i = 0; i < 3 * NMAX; i++)
        if (!is_sentinel(out[i])) finding("get_field(%s) failed but wrote out[%zu]", disph_field_name(f), i);
      continue;
    }
    if (last_error(s)[0]) finding("get_field(%s) succeeded with last_error '%s'", disph_field_name(f), last_error(s));
    const int all = is_state_field(f) || s->nact == 0;
    for (size_t i = 0; i < s->n; i++) {
      const int written = all || s->act[i];
      for (int c = 0; c < nc; c++) {
        const double v = out[i * (size_t)nc + (size_t)c];
        if (!written) {
          if (!is_sentinel(v))
            finding("get_field(%s) wrote the entry of inactive particle %zu", disph_field_name(f), i);
          continue;
        }
        if (is_sentinel(v)) finding("get_field(%s) did not write particle %zu", disph_field_name(f), i);
        if (!isfinite(v))
          finding("after %s: DISPH_OK and get_field(%s)[%zu][%d] = %g is not finite",
                  after, disph_field_name(f), i, c, v);
        if (nc == 3 && c >= s->dim && v != 0.0)
          finding("get_field(%s)[%zu][%d] = %g: an unused component in %dD is not 0",
                  disph_field_name(f), i, c, v, s->dim);
      }
    }
    for (size_t i = (size_t)nc * s->n; i < 3 * NMAX; i++)
      if (!is_sentinel(out[i])) finding("get_field(%s) wrote past n entries", disph_field_name(f));
  }
  for (int st = 0; st < NSTAT; st++) {
    double v = sentinel();
    const int rc = disph_get_stat(s->ctx, st, &v);
    /* a sum that overflows is refused (DISPH_ERR_NONPHYSICAL), leaving v */
    if (rc != DISPH_OK && !(rc == DISPH_ERR_NONPHYSICAL && last_error(s)[0] && is_sentinel(v)))
      finding("get_stat(%d) failed (%d): %s", st, rc, last_error(s));
    if (rc == DISPH_OK && !isfinite(v))
      finding("after %s: get_stat(%d) = %g is DISPH_OK but not finite", after, st, v);
  }
}

/* ---- generating particles ----------------------------------------------- */
typedef struct pset {
  size_t n;
  double pos[3 * NMAX], vel[3 * NMAX], mass[NMAX], u[NMAX], h[NMAX];
  int vel_null;
} pset;

static void box_of(const hstate *s, int dim, int per[3], double lo[3], double hi[3]) {
  for (int d = 0; d < 3; d++) {
    double v = 0;
    disph_ctx_get_param(s->ctx, DISPH_PARAM_PERIODIC_X + d, &v);
    per[d] = d < dim && v == 1.0;
    disph_ctx_get_param(s->ctx, DISPH_PARAM_BOX_MIN_X + d, &lo[d]);
    disph_ctx_get_param(s->ctx, DISPH_PARAM_BOX_MAX_X + d, &hi[d]);
    if (!per[d] || !(hi[d] > lo[d]) || !isfinite(hi[d] - lo[d])) lo[d] = 0, hi[d] = 1;
  }
}

static void gen_positions(rd *r, const hstate *s, int dim, size_t n, double *pos) {
  int per[3];
  double lo[3], hi[3];
  box_of(s, dim, per, lo, hi);
  const unsigned mode = pick(r, 8);
  size_t side = 1;
  while (side < 64 && (dim == 1 ? side : dim == 2 ? side * side : side * side * side) < n) side++;
  double c0[3];
  for (int d = 0; d < 3; d++) c0[d] = lo[d] + (hi[d] - lo[d]) * unit(r);
  double span = 1.0;
  if (mode == 4) span = pow(10.0, -(double)pick(r, 330)); /* a cluster down to subnormal size */
  for (size_t i = 0; i < n; i++) {
    size_t ix[3] = {i % side, (i / side) % side, i / (side * side)};
    for (int d = 0; d < 3; d++) {
      double x;
      const double L = hi[d] - lo[d];
      switch (mode) {
      case 0: case 1: /* lattice with jitter */
        x = lo[d] + L * (((double)ix[d] + 0.5 + 0.3 * (unit(r) - 0.5)) / (double)side);
        break;
      case 2: case 3: x = lo[d] + L * unit(r); break;          /* uniform */
      case 4: x = c0[d] + span * (unit(r) - 0.5); break;       /* tiny cluster */
      case 5: x = c0[d]; break;                                /* all at one point */
      case 6:                                                  /* exact duplicates */
        x = (i > 0 && (u8(r) & 3) == 0) ? pos[3 * (i - 1 - pick(r, (unsigned)i)) + d]
                                        : lo[d] + L * unit(r);
        break;
      default: x = any_double(r); break; /* any magnitude */
      }
      if (d >= dim) x = (u8(r) & 7) == 0 ? any_double(r) : 0.0; /* ignored by the library */
      pos[3 * i + d] = x;
    }
    if (s->wild && pick(r, 16) < s->wild) pos[3 * i + pick(r, (unsigned)dim)] = any_double(r);
  }
  if (mode == 6) /* the copies above may come from a later coordinate draw: copy whole points */
    for (size_t i = 1; i < n; i++)
      if ((u8(r) & 3) == 0) memcpy(pos + 3 * i, pos + 3 * pick(r, (unsigned)i), 3 * sizeof(double));
}

static void gen_particles(rd *r, const hstate *s, int dim, pset *p) {
  const size_t n = p->n = NMAX - pick(r, NMAX);
  gen_positions(r, s, dim, n, p->pos);
  const double sp = pow(1.0 / (double)n, 1.0 / dim); /* mean spacing in a unit box */
  const unsigned vm = pick(r, 6), mm = pick(r, 4), um = pick(r, 6), hm = pick(r, 5);
  p->vel_null = vm == 0;
  const double vbig = vm == 4 ? 1e300 : 1.0;
  for (size_t i = 0; i < n; i++) {
    for (int d = 0; d < 3; d++) {
      double v = 0;
      if (vm == 1 || vm == 2) v = unit(r) - 0.5;
      else if (vm == 3) v = 10.0 * (unit(r) - 0.5);
      else if (vm == 4) v = vbig * (unit(r) - 0.5); /* drifts past the double range */
      else if (vm == 5) v = any_double(r);
      p->vel[3 * i + d] = v;
    }
    p->mass[i] = mm == 0 ? 1.0 / (double)n : mm == 3 ? pos_value(r, 1.0, 16) : pos_value(r, 1.0 / (double)n, s->wild);
    p->u[i] = um == 0 ? 1.0
              : um == 1 ? (u8(r) % 4 ? 1.0 : 1e-8) /* cold particles among hot ones */
              : um == 5 ? pos_value(r, 1.0, 16)
                        : pos_value(r, 1.0, s->wild);
    p->h[i] = hm == 0 ? 1.3 * sp : hm == 4 ? pos_value(r, 1.0, 16) : pos_value(r, 1.2 * sp, s->wild);
  }
  if (hm == 3) /* huge h for everyone */
    for (size_t i = 0; i < n; i++) p->h[i] = 1e300;
}

/* ---- the calls, each checked ---------------------------------------------- */
static int call_set_particles(hstate *s, rd *r) {
  static pset p, c;
  double dd = 3;
  disph_ctx_get_param(s->ctx, DISPH_PARAM_DIM, &dd);
  const int dim = (int)dd;
  gen_particles(r, s, dim, &p);
  c = p;
  trace("set_particles n=%zu dim=%d%s", p.n, dim, p.vel_null ? " vel=NULL" : "");
  trace_arr("pos", p.pos, p.n, 3);
  trace_arr("vel", p.vel, p.n, 3);
  trace_arr("mass", p.mass, p.n, 1);
  trace_arr("u", p.u, p.n, 1);
  trace_arr("h", p.h, p.n, 1);
  snap sn;
  take_snap(s, &sn);
  const int rc = disph_set_particles(s->ctx, p.n, p.pos, p.vel_null ? NULL : p.vel, p.mass, p.u, p.h);
  check_rc(s, "set_particles", rc, 1);
  check_same("set_particles", "pos", p.pos, c.pos, sizeof p.pos);
  check_same("set_particles", "vel", p.vel, c.vel, sizeof p.vel);
  check_same("set_particles", "mass", p.mass, c.mass, sizeof p.mass);
  check_same("set_particles", "u", p.u, c.u, sizeof p.u);
  check_same("set_particles", "h", p.h, c.h, sizeof p.h);
  if (rc == DISPH_OK) {
    s->n = p.n;
    s->dim = dim;
    s->nact = 0;
    s->ng = 0;
    memset(s->act, 1, sizeof s->act);
  } else {
    compare_snap(s, &sn, "set_particles", ALL_STATE, 1);
  }
  return rc;
}

static const double PARAM_TYPICAL[NPARAM] = {
    [DISPH_PARAM_GAMMA] = 1.4, [DISPH_PARAM_AV_ALPHA] = 1, [DISPH_PARAM_AV_BETA] = 2,
    [DISPH_PARAM_ZETA] = 0.5,  [DISPH_PARAM_P_FLOOR] = 0.01, [DISPH_PARAM_P_REF] = 1,
    [DISPH_PARAM_U_FLOOR] = 0.01, [DISPH_PARAM_NGB] = 20, [DISPH_PARAM_H_TOL] = 1e-4,
    [DISPH_PARAM_CFL] = 0.2, [DISPH_PARAM_C_FORCE] = 0.2, [DISPH_PARAM_C_ENERGY] = 0.2,
    [DISPH_PARAM_EXT_ACC_X] = -1, [DISPH_PARAM_EXT_ACC_Y] = -1, [DISPH_PARAM_EXT_ACC_Z] = -1,
    [DISPH_PARAM_DT_MIN] = 1e-6, [DISPH_PARAM_DT_STALL] = 1e-3, [DISPH_PARAM_AV_ALPHA_MIN] = 0.1,
    [DISPH_PARAM_AV_ALPHA_MAX] = 1.5, [DISPH_PARAM_AV_DECAY] = 0.3, [DISPH_PARAM_H_MAX_ITER] = 30,
};

/* A value for parameter p: the default, a typical one, one in bounds, a bound, or any. */
static double param_value(rd *r, int p) {
  double lo = 0, hi = 0, def = 0;
  int isint = 0;
  if (disph_param_bounds(p, &lo, &hi, &isint) != DISPH_OK) return any_double(r);
  disph_param_default(p, &def);
  switch (pick(r, 8)) {
  case 0: return def;
  case 1: case 2: return p < NPARAM && PARAM_TYPICAL[p] != 0 ? PARAM_TYPICAL[p] * (0.5 + unit(r)) : def;
  case 3: case 4: {
    const double v = lo + (hi - lo) * unit(r);
    if (isint) return floor(v + 0.5 > hi ? hi : v + 0.5);
    if (hi - lo > 1e10) return (lo < 0 ? sgn(r) : 1.0) * pow(10.0, (double)pick(r, 601) - 300.0);
    return v;
  }
  case 5: return (u8(r) & 1) ? lo : hi;
  default: return any_double(r);
  }
}

static int call_set_param(hstate *s, int p, double v) {
  trace("set_param(%d %s, %.17g)", p, disph_param_name(p) ? disph_param_name(p) : "?", v);
  snap sn;
  take_snap(s, &sn);
  const int rc = disph_ctx_set_param(s->ctx, p, v);
  check_rc(s, "set_param", rc, 1);
  if (rc) compare_snap(s, &sn, "set_param", ALL_STATE, 1);
  return rc;
}

/* The EOS callback: an ideal gas of gamma 5/3, or (by mode) wrong answers. */
typedef struct cbuser {
  int mode;
} cbuser;
static int cb_eos(void *user, size_t n, const double *rho, const double *u, double *P, double *cs,
                  double *dr, double *du) {
  const cbuser *c = user;
  if (c->mode == 1) return 1;
  for (size_t i = 0; i < n; i++) {
    P[i] = (2.0 / 3.0) * rho[i] * u[i];
    cs[i] = sqrt(10.0 / 9.0 * u[i]);
    if (dr) dr[i] = (2.0 / 3.0) * u[i];
    if (du) du[i] = (2.0 / 3.0) * rho[i];
    if (c->mode == 2 && i == 0) P[i] = INFINITY;
    if (c->mode == 3 && i == 0) cs[i] = NAN;
    if (c->mode == 4 && i == 0) P[i] = NAN;
    if (c->mode == 5 && i == 0) P[i] = -1e300;
  }
  return 0;
}
static cbuser CB;

static int call_set_material(hstate *s, rd *r) {
  const int m = (int)pick(r, 6) - (u8(r) == 255); /* 0..5, rarely -1 */
  const int eos = (int)pick(r, 6) - 1;           /* -1 .. 4 */
  double par[DISPH_EOS_MAX_PARAMS], c[DISPH_EOS_MAX_PARAMS];
  int np = disph_eos_nparams(eos);
  if (np < 0) np = 1;
  const unsigned how = pick(r, 4);
  if (eos == DISPH_EOS_TILLOTSON && how < 2) {
    disph_tillotson_params((int)pick(r, 4), par, NULL);
    if (how == 1) par[pick(r, 10)] *= pow(10.0, (double)pick(r, 21) - 10.0);
    if (u8(r) & 1) { /* in units of rho0 and A: rho0 = A = 1 */
      const double ps = par[3], rs = par[0];
      par[0] = 1.0, par[3] = 1.0, par[4] /= ps;
      for (int i = 5; i < 8; i++) par[i] *= rs / ps;
    }
  } else if (eos == DISPH_EOS_IDEAL) {
    par[0] = how < 3 ? 1.0 + 2.0 * unit(r) : any_double(r);
  } else if (eos == DISPH_EOS_STIFFENED) {
    par[0] = how < 3 ? 1.1 + 5.0 * unit(r) : any_double(r);
    par[1] = how < 3 ? 2.0 * unit(r) : any_double(r);
  } else if (eos == DISPH_EOS_ISOTHERMAL) {
    par[0] = how < 3 ? 0.1 + unit(r) : any_double(r);
  } else {
    for (int i = 0; i < DISPH_EOS_MAX_PARAMS; i++) par[i] = any_double(r);
  }
  if (pick(r, 8) == 0) np = (int)pick(r, 12); /* a wrong count */
  memcpy(c, par, sizeof c);
  snap sn;
  take_snap(s, &sn);
  int rc;
  if (eos == DISPH_EOS_CALLBACK) {
    CB.mode = (int)pick(r, 8); /* 0, 6, 7: right answers */
    if (CB.mode > 5) CB.mode = 0;
    trace("set_material_callback(%d) mode %d", m, CB.mode);
    rc = disph_ctx_set_material_callback(s->ctx, m, cb_eos, &CB);
    check_rc(s, "set_material_callback", rc, 1);
    if (rc == DISPH_OK) s->callback_mats |= 1ull << m;
  } else {
    trace("set_material(%d, eos %d, nparams %d)", m, eos, np);
    trace_arr("params", par, np > 10 ? 10 : (size_t)np, 1);
    rc = disph_ctx_set_material(s->ctx, m, eos, par, np);
    check_rc(s, "set_material", rc, 1);
    if (rc == DISPH_OK) s->callback_mats &= ~(1ull << m);
    check_same("set_material", "params", par, c, sizeof par);
  }
  if (rc) compare_snap(s, &sn, "set_material", ALL_STATE, 1);
  return rc;
}

static int call_set_i32(hstate *s, rd *r, int field) {
  if (!s->n) return -1;
  int32_t v[NMAX], c[NMAX];
  const unsigned mode = pick(r, 8);
  for (size_t i = 0; i < s->n; i++) {
    if (field == DISPH_FIELD_FLAGS)
      v[i] = mode == 7 ? (int32_t)u16(r) : (u8(r) % 4 == 0) ? DISPH_FLAG_FIXED : 0;
    else
      v[i] = mode == 7 ? (int32_t)(u16(r) - 32768) : (int32_t)pick(r, mode < 3 ? 2 : 6);
  }
  memcpy(c, v, sizeof c);
  trace("set_field_i32(%s) mode %u", disph_field_name(field), mode);
  snap sn;
  take_snap(s, &sn);
  const int rc = disph_set_field_i32(s->ctx, field, s->n, v);
  check_rc(s, "set_field_i32", rc, 1);
  check_same("set_field_i32", disph_field_name(field), v, c, s->n * sizeof *v);
  if (rc) compare_snap(s, &sn, "set_field_i32", ALL_STATE, 1);
  return rc;
}

static int call_set_active(hstate *s, rd *r) {
  if (!s->n) return -1;
  size_t idx[NMAX + 1], c[NMAX + 1], na = 0;
  const unsigned mode = pick(r, 8);
  if (mode == 0) {
    na = 0; /* all */
  } else {
    for (size_t i = 0; i < s->n; i++)
      if (u8(r) % 3) idx[na++] = i;
    if (mode == 7 && na > 0) idx[na++] = u8(r) & 1 ? idx[0] : s->n + u8(r); /* duplicate / out of range */
  }
  memcpy(c, idx, sizeof c);
  trace("set_active(nactive=%zu) mode %u", na, mode);
  snap sn;
  take_snap(s, &sn);
  const int rc = disph_set_active(s->ctx, na, na ? idx : NULL);
  check_rc(s, "set_active", rc, 1);
  check_same("set_active", "idx", idx, c, na * sizeof *idx);
  if (rc == DISPH_OK) {
    s->nact = na;
    memset(s->act, na ? 0 : 1, sizeof s->act);
    for (size_t a = 0; a < na; a++) s->act[idx[a]] = 1;
    if (!na && s->ng) { /* "all" with ghosts: every local particle */
      s->nact = s->n - s->ng;
      for (size_t i = s->nact; i < s->n; i++) s->act[i] = 0;
    }
  } else {
    compare_snap(s, &sn, "set_active", ALL_STATE, 1);
  }
  return rc;
}

/* set_field of field f with values drawn for it */
static int call_set_field(hstate *s, rd *r, int f) {
  if (!s->n) return -1;
  static double v[3 * NMAX], c[3 * NMAX];
  const int nc = disph_field_components(f) ? disph_field_components(f) : 1;
  const double sp = pow(1.0 / (double)s->n, 1.0 / (s->dim > 0 ? s->dim : 1));
  if (f == DISPH_FIELD_POS) {
    gen_positions(r, s, s->dim, s->n, v);
  } else {
    double typ = 1.0;
    if (f == DISPH_FIELD_H) typ = 1.2 * sp;
    if (f == DISPH_FIELD_MASS) typ = 1.0 / (double)s->n;
    if (f == DISPH_FIELD_GRADH_G || f == DISPH_FIELD_VEL) typ = 0.1;
    const int signed_ = f == DISPH_FIELD_VEL || f == DISPH_FIELD_GRADH_G || f == DISPH_FIELD_ALPHA ||
                        f == DISPH_FIELD_BALSARA;
    for (size_t i = 0; i < (size_t)nc * s->n; i++)
      v[i] = pos_value(r, typ, s->wild) * (signed_ && (u8(r) & 1) ? -1.0 : 1.0);
  }
  memcpy(c, v, sizeof c);
  trace("set_field(%d %s)", f, disph_field_name(f) ? disph_field_name(f) : "?");
  trace_arr("data", v, s->n, nc);
  snap sn;
  take_snap(s, &sn);
  const int rc = disph_set_field(s->ctx, f, s->n, v);
  check_rc(s, "set_field", rc, 1);
  check_same("set_field", "data", v, c, sizeof v);
  if (rc) compare_snap(s, &sn, "set_field", ALL_STATE, 1);
  return rc;
}

static int call_density(hstate *s) {
  trace("compute_density");
  snap sn;
  take_snap(s, &sn);
  const int rc = disph_compute_density(s->ctx);
  check_rc(s, "compute_density", rc, 1);
  if (rc) compare_snap(s, &sn, "compute_density", NO_SOLVED | 1 << 4, 1);
  return rc;
}

static int call_forces(hstate *s) {
  trace("compute_forces");
  snap sn;
  take_snap(s, &sn);
  const int rc = disph_compute_forces(s->ctx);
  check_rc(s, "compute_forces", rc, 1);
  if (rc) compare_snap(s, &sn, "compute_forces", ALL_STATE, 1);
  return rc;
}

static int call_step(hstate *s, rd *r) {
  const unsigned k = 1 + pick(r, 3);
  double dt_max = pick(r, 4) != 3 ? 0.01 * pow(10.0, -(double)pick(r, 8)) : any_double(r);
  int rc = 0;
  for (unsigned i = 0; i < k; i++) {
    trace("step(dt_max = %.17g)", dt_max);
    snap sn;
    take_snap(s, &sn);
    /* a step first computes what is not current, solving h (and starting Z
     * and alpha): the state it restores on failure is the one after that */
    static double rho[NMAX];
    const int current = s->n && disph_get_field(s->ctx, DISPH_FIELD_RHO, s->n, rho) == DISPH_OK;
    double t0 = 0;
    disph_get_stat(s->ctx, DISPH_STAT_TIME, &t0);
    double dt = sentinel();
    rc = disph_step(s->ctx, dt_max, &dt);
    check_rc(s, "step", rc, 1);
    if (rc) {
      compare_snap(s, &sn, "step", current ? ALL_STATE : NO_SOLVED, 1);
      if (!is_sentinel(dt)) finding("step failed but wrote *dt_taken = %g", dt);
      break;
    }
    if (!(isfinite(dt) && dt > 0 && dt <= dt_max))
      finding("step OK with dt_taken = %g (dt_max %g)", dt, dt_max);
    double t1 = 0;
    disph_get_stat(s->ctx, DISPH_STAT_TIME, &t1);
    if (!isfinite(t1)) finding("step OK but time = %g", t1);
    check_outputs(s, "step");
  }
  return rc;
}

/* The ghost records: a STATE round trip of every particle (now and then
 * with one wild value: refused without a change, or accepted with finite
 * outputs), then a ghost count with DENSITY and FORCE records of random
 * particles written into the ghosts, and the count back to 0. */
static void call_ghost_records(hstate *s, rd *r) {
  if (s->n < 2) return;
  static double rec[NMAX * 64], copy[NMAX * 64];
  static size_t idx[NMAX], src[NMAX];
  const int rs = disph_ghost_record_size(s->ctx, DISPH_GHOST_STATE);
  if (rs <= 0 || rs > 64) {
    finding("ghost_record_size(STATE) = %d", rs);
    return;
  }
  for (size_t i = 0; i < s->n; i++) idx[i] = i;
  int rc = disph_ghost_pack(s->ctx, DISPH_GHOST_STATE, s->n, idx, rec);
  check_rc(s, "ghost_pack(STATE)", rc, 1);
  if (rc) return;
  if (u8(r) & 1) {
    const size_t k = pick(r, (unsigned)(s->n * (size_t)rs));
    rec[k] = any_double(r);
    trace("STATE record: value %zu = %g", k, rec[k]);
  }
  memcpy(copy, rec, s->n * (size_t)rs * sizeof *rec);
  snap sn;
  take_snap(s, &sn);
  rc = disph_ghost_unpack(s->ctx, DISPH_GHOST_STATE, s->n, idx, rec);
  check_rc(s, "ghost_unpack(STATE)", rc, 1);
  check_same("ghost_unpack(STATE)", "buf", rec, copy, s->n * (size_t)rs * sizeof *rec);
  if (rc) compare_snap(s, &sn, "ghost_unpack(STATE)", ALL_STATE, 1);
  else check_outputs(s, "ghost_unpack(STATE)");
  /* ghosts and their records */
  const size_t g = 1 + pick(r, (unsigned)(s->n - 1));
  rc = disph_ctx_set_nghost(s->ctx, g);
  check_rc(s, "set_nghost", rc, 1);
  if (rc) return;
  s->nact = s->n - g;
  s->ng = g;
  for (size_t i = 0; i < s->n; i++) s->act[i] = i < s->n - g;
  for (int pass = 0; pass < 2; pass++) {
    const int prs = disph_ghost_record_size(s->ctx, pass);
    if (prs <= 0 || prs > 64) {
      finding("ghost_record_size(%d) = %d", pass, prs);
      break;
    }
    for (size_t i = 0; i < g; i++) src[i] = pick(r, (unsigned)s->n), idx[i] = s->n - g + i;
    rc = disph_ghost_pack(s->ctx, pass, g, src, rec);
    check_rc(s, "ghost_pack", rc, 1);
    if (rc) continue;
    if (u8(r) & 1) {
      const size_t k = pick(r, (unsigned)(g * (size_t)prs));
      rec[k] = any_double(r);
      trace("pass %d record: value %zu = %g", pass, k, rec[k]);
    }
    take_snap(s, &sn);
    rc = disph_ghost_unpack(s->ctx, pass, g, idx, rec);
    check_rc(s, "ghost_unpack", rc, 1);
    if (rc) compare_snap(s, &sn, "ghost_unpack", ALL_STATE, 1);
    if (u8(r) & 1) { /* a local particle is never a record's target */
      idx[0] = 0;
      if (disph_ghost_unpack(s->ctx, pass, 1, idx, rec) != DISPH_ERR_INVALID_ARG)
        finding("ghost_unpack into local particle 0 was not refused");
    }
  }
  if (u8(r) & 1) {
    if (call_density(s) == DISPH_OK) {
      check_outputs(s, "compute_density with ghosts");
      call_forces(s);
    }
  }
  if (u8(r) & 1) { /* back to no ghosts */
    rc = disph_ctx_set_nghost(s->ctx, 0);
    check_rc(s, "set_nghost(0)", rc, 1);
    if (!rc) {
      s->nact = s->ng = 0;
      for (size_t i = 0; i < s->n; i++) s->act[i] = 1;
    }
  }
}

/* Ghost density outputs (DISPH_FIELD_RHO ...) for the inactive particles, the
 * fields disph_scheme_ghost_fields names for the force pass. */
static void call_ghosts(hstate *s, rd *r) {
  double sc = 0;
  disph_ctx_get_param(s->ctx, DISPH_PARAM_SCHEME, &sc);
  int f[16];
  const int nf = disph_scheme_ghost_fields((int)sc, 1, f, 16);
  trace("ghost fields of scheme %g: %d", sc, nf);
  for (int q = 0; q < nf && q < 16; q++) call_set_field(s, r, f[q]);
  if (u8(r) % 4 == 0) call_ghost_records(s, r);
}

static void call_eos_eval(hstate *s, rd *r) {
  const int m = (int)pick(r, 6);
  const size_t n = 1 + pick(r, 8);
  double rho[8], u[8], P[8], cs[8], dr[8], du[8], c1[8], c2[8];
  for (size_t i = 0; i < n; i++) rho[i] = pos_value(r, 1.0, 8), u[i] = pos_value(r, 1.0, 8);
  memcpy(c1, rho, sizeof c1), memcpy(c2, u, sizeof c2);
  for (int i = 0; i < 8; i++) P[i] = cs[i] = dr[i] = du[i] = sentinel();
  const int derivs = u8(r) & 1;
  trace("eos_eval(material %d, n %zu, derivs %d)", m, n, derivs);
  trace_arr("rho", rho, n, 1);
  trace_arr("u", u, n, 1);
  const int rc = disph_eos_eval(s->ctx, m, n, rho, u, P, cs, derivs ? dr : NULL, derivs ? du : NULL);
  check_rc(s, "eos_eval", rc, 1);
  check_same("eos_eval", "rho", rho, c1, n * sizeof *rho);
  check_same("eos_eval", "u", u, c2, n * sizeof *u);
  /* a failure writes nothing (a callback writes its own answers) */
  if (rc != DISPH_OK && !(m >= 0 && m < 64 && (s->callback_mats >> m & 1)))
    for (int i = 0; i < 8; i++)
      if (!is_sentinel(P[i]) || !is_sentinel(cs[i]) || !is_sentinel(dr[i]) || !is_sentinel(du[i]))
        finding("eos_eval(material %d) failed but wrote an output of state %d", m, i);
  for (size_t i = 0; i < n; i++) {
    if (rc == DISPH_OK && !(isfinite(P[i]) && isfinite(cs[i]) && cs[i] >= 0))
      finding("eos_eval OK but state %zu (rho %.17g, u %.17g) gives P = %g, cs = %g", i, rho[i], u[i],
              P[i], cs[i]);
    if (rc == DISPH_OK && derivs && !(isfinite(dr[i]) && isfinite(du[i])))
      finding("eos_eval OK but state %zu (rho %.17g, u %.17g) gives dP/drho = %g, dP/du = %g", i,
              rho[i], u[i], dr[i], du[i]);
  }
}

static void call_stats(hstate *s, rd *r) {
  const int st = (int)pick(r, 20) - 2;
  const double v = pick(r, 2) ? 10.0 * unit(r) : any_double(r);
  trace("set_stat(%d, %.17g)", st, v);
  const int rc = disph_set_stat(s->ctx, st, v);
  check_rc(s, "set_stat", rc, 1);
  double g = 0;
  const int rg = disph_get_stat(s->ctx, (int)pick(r, 20) - 2, &g);
  check_rc(s, "get_stat", rg, 0);
}

static void call_get_material(hstate *s, rd *r) {
  const int m = (int)pick(r, 8) - 1;
  int eos = -7, np = -7;
  double par[DISPH_EOS_MAX_PARAMS];
  for (int i = 0; i < DISPH_EOS_MAX_PARAMS; i++) par[i] = sentinel();
  const int rc = disph_ctx_get_material(s->ctx, m, &eos, par, &np);
  trace("get_material(%d)", m);
  check_rc(s, "get_material", rc, 0);
  if (rc == DISPH_OK) {
    if (disph_eos_name(eos) == NULL || np != disph_eos_nparams(eos))
      finding("get_material(%d): eos %d with %d parameters", m, eos, np);
    for (int i = 0; i < np; i++)
      if (!isfinite(par[i])) finding("get_material(%d): parameter %d = %g", m, i, par[i]);
  }
}

static void call_get_param(hstate *s, rd *r) {
  const int p = (int)pick(r, 45) - 3;
  double v = 0;
  const int rc = disph_ctx_get_param(s->ctx, p, &v);
  check_rc(s, "get_param", rc, 0); /* getters keep the last message */
  if (rc == DISPH_OK && !isfinite(v)) finding("get_param(%d) = %g", p, v);
}

/* ---- the input ------------------------------------------------------------ */
static const int SETTABLE[] = {DISPH_FIELD_POS, DISPH_FIELD_VEL, DISPH_FIELD_MASS, DISPH_FIELD_U,
                               DISPH_FIELD_H, DISPH_FIELD_RHO, DISPH_FIELD_Q, DISPH_FIELD_P,
                               DISPH_FIELD_CS, DISPH_FIELD_GRADH, DISPH_FIELD_GRADH_G,
                               DISPH_FIELD_BALSARA, DISPH_FIELD_Z, DISPH_FIELD_ALPHA,
                               DISPH_FIELD_ACC, DISPH_FIELD_NNGB, 25, -1};
enum { NSETTABLE = sizeof SETTABLE / sizeof SETTABLE[0] };

/* The parameters the header sets, each with one byte of choice. */
static const int HEADER_PARAMS[] = {
    DISPH_PARAM_GAMMA, DISPH_PARAM_AV_ALPHA, DISPH_PARAM_AV_BETA, DISPH_PARAM_ZETA,
    DISPH_PARAM_P_FLOOR, DISPH_PARAM_P_REF, DISPH_PARAM_DT_STALL, DISPH_PARAM_U_FLOOR,
    DISPH_PARAM_NGB, DISPH_PARAM_H_TOL, DISPH_PARAM_H_MAX_ITER, DISPH_PARAM_CFL,
    DISPH_PARAM_C_FORCE, DISPH_PARAM_C_ENERGY, DISPH_PARAM_EXT_ACC_X, DISPH_PARAM_EXT_ACC_Y,
    DISPH_PARAM_EXT_ACC_Z, DISPH_PARAM_DT_MIN, DISPH_PARAM_AV_ALPHA_MIN, DISPH_PARAM_AV_ALPHA_MAX,
    DISPH_PARAM_AV_DECAY};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (verbose < 0) verbose = getenv("FUZZ_VERBOSE") && getenv("FUZZ_VERBOSE")[0] == '1';
  if (survey < 0) {
    survey = getenv("FUZZ_SURVEY") && getenv("FUZZ_SURVEY")[0] == '1';
    if (survey) atexit(survey_report);
  }
  rd R = {data, size, 0}, *r = &R;
  static hstate S;
  memset(&S, 0, sizeof S);
  hstate *s = &S;
  cur_op = -1;
  cur_data = data, cur_size = size;
  if (setjmp(survey_jmp)) { /* a finding in survey mode */
    disph_ctx_free(S.ctx);
    return 0;
  }
  s->ctx = disph_ctx_create();
  if (!s->ctx) finding("disph_ctx_create returned NULL");
  CB.mode = 0;

  /* header */
  const unsigned b0 = u8(r), b1 = u8(r), b2 = u8(r), b3 = u8(r), b4 = u8(r);
  s->wild = b4 % 4 == 0 ? 0 : 1u << (b4 % 4 - 1); /* 0, 1, 2, 4 in 16 */
  trace("input of %zu bytes, wild %u", size, s->wild);
  call_set_param(s, DISPH_PARAM_NUM_THREADS, 1);
  call_set_param(s, DISPH_PARAM_DIM, 3 - b0 % 3);
  const unsigned ns = (unsigned)disph_scheme_count();
  call_set_param(s, DISPH_PARAM_SCHEME, (b1 % ns + 1) % ns); /* 0 = DISPH, the default */
  call_set_param(s, DISPH_PARAM_KERNEL, b2 % 4);
  call_set_param(s, DISPH_PARAM_GRADH, !(b3 & 1));
  call_set_param(s, DISPH_PARAM_H_WEIGHT, !(b3 & 2));
  call_set_param(s, DISPH_PARAM_AV_BALSARA, (b3 >> 2) & 1);
  call_set_param(s, DISPH_PARAM_AV_SWITCH, ((b3 >> 3) & 3) % 3);
  for (int d = 0; d < 3; d++) call_set_param(s, DISPH_PARAM_PERIODIC_X + d, (b3 >> (5 + d)) & 1);
  const unsigned bx = u8(r);
  if (bx) { /* the box: scaled, shifted, or any */
    for (int d = 0; d < 3; d++) {
      double lo = 0, hi = 1;
      if (bx % 4 == 1) lo = -1, hi = 1;
      else if (bx % 4 == 2) lo = any_double(r), hi = lo + pos_value(r, 1.0, 16);
      else if (bx % 4 == 3) lo = any_double(r), hi = any_double(r);
      call_set_param(s, DISPH_PARAM_BOX_MIN_X + d, lo);
      call_set_param(s, DISPH_PARAM_BOX_MAX_X + d, hi);
    }
  }
  for (size_t q = 0; q < sizeof HEADER_PARAMS / sizeof HEADER_PARAMS[0]; q++) {
    const unsigned c = u8(r);
    if (c % 4 == 0) continue; /* keep the default */
    call_set_param(s, HEADER_PARAMS[q], param_value(r, HEADER_PARAMS[q]));
  }

  /* particles, materials, flags, active list */
  call_set_particles(s, r);
  check_outputs(s, "set_particles");
  const unsigned bm = u8(r);
  if (bm % 4 == 1 || bm % 4 == 2) {
    const unsigned nm = 1 + pick(r, 3);
    for (unsigned q = 0; q < nm; q++) call_set_material(s, r);
    call_set_i32(s, r, DISPH_FIELD_MATERIAL);
  }
  if (bm & 4) call_set_i32(s, r, DISPH_FIELD_FLAGS);
  if (bm & 8) call_set_active(s, r);
  if (bm & 16) call_ghosts(s, r);

  /* the sequence of calls */
  const unsigned nops = 1 + pick(r, MAXOPS);
  for (unsigned o = 0; o < nops; o++) {
    cur_op = (int)o;
    const unsigned op = pick(r, 16);
    const char *name = "?";
    switch (op) {
    case 0: case 1: name = "step"; call_step(s, r); break;
    case 2: name = "compute_density"; call_density(s); break;
    case 3: name = "compute_forces"; call_forces(s); break;
    case 4: name = "density+forces"; if (call_density(s) == DISPH_OK) { check_outputs(s, "compute_density"); call_forces(s); } break;
    case 5: name = "set_field"; call_set_field(s, r, SETTABLE[pick(r, NSETTABLE)]); break;
    case 6: {
      name = "set_param";
      const int p = u8(r) % 8 == 0 ? (int)pick(r, 50) - 5 : HEADER_PARAMS[pick(r, sizeof HEADER_PARAMS / sizeof HEADER_PARAMS[0])];
      call_set_param(s, p, param_value(r, p));
      break;
    }
    case 7: name = "set_param (structural)"; {
      static const int SP[] = {DISPH_PARAM_SCHEME, DISPH_PARAM_KERNEL, DISPH_PARAM_GRADH,
                               DISPH_PARAM_H_WEIGHT, DISPH_PARAM_AV_SWITCH, DISPH_PARAM_AV_BALSARA,
                               DISPH_PARAM_DIM, DISPH_PARAM_PERIODIC_X, DISPH_PARAM_BOX_MAX_X};
      const int p = SP[pick(r, sizeof SP / sizeof SP[0])];
      call_set_param(s, p, param_value(r, p));
      break;
    }
    case 8: name = "set_active"; call_set_active(s, r); break;
    case 9: name = "set_material"; call_set_material(s, r); if (u8(r) & 1) call_set_i32(s, r, DISPH_FIELD_MATERIAL); break;
    case 10: name = "set_flags"; call_set_i32(s, r, DISPH_FIELD_FLAGS); break;
    case 11: name = "set_particles"; call_set_particles(s, r); break;
    case 12: name = "ghosts"; call_ghosts(s, r); break;
    case 13: name = "eos_eval"; call_eos_eval(s, r); break;
    case 14: name = "stats"; call_stats(s, r); break;
    default: name = "get_param"; call_get_param(s, r); call_get_material(s, r); break;
    }
    check_outputs(s, name);
  }
  disph_ctx_free(s->ctx);
  return 0;
}
