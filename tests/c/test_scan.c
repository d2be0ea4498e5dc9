/* test_scan.c -- the candidate scans (scan.c): every instruction-set variant
 * (portable, AVX2, AVX-512F where the CPU has them) against a plain scalar
 * reference written here, bit for bit: the squared distances and the masks,
 * for every run length 0 .. 64 (the vector tails), with candidates exactly on
 * the radius, at zero distance, at infinity (the padding) and NaN.  A
 * variant that fused a multiply-add, reordered the sum or lost a tail lane
 * would differ.  The box scan and the compaction of a leaf's candidates
 * likewise, and the compaction keeps every candidate a list could take;
 * the lists built from the scans (vcompress with AVX-512F, a permute
 * table with AVX2) likewise; a 3D scene run with each variant (level 0 also
 * runs the density sums two entries wide instead of four or eight,
 * disph_wide_sums), and without the compaction, gives the same bits. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/disph_internal.h"
#include "testlib.h"

static double urand(unsigned long long *s) {
  *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(*s >> 11) / 9007199254740992.0;
}

/* ((dx dx + dy dy) + dz dz) with dx = x - x0, each operation rounded on its own */
static double ref_d2(double x, double y, double z, double x0, double y0, double z0) {
  volatile double dx = x - x0, dy = y - y0, dz = z - z0;
  volatile double a = dx * dx, b = dy * dy, c = dz * dz;
  volatile double ab = a + b;
  return ab + c;
}

static uint64_t ref_r(const double *bx, const double *by, const double *bz, int cnt, double x0,
                      double y0, double z0, double R2, double *d2) {
  uint64_t w = 0;
  for (int m = 0; m < cnt; m++) {
    d2[m] = ref_d2(bx[m], by[m], bz[m], x0, y0, z0);
    if (d2[m] < R2) w |= 1ULL << m;
  }
  return w;
}

static uint64_t ref_f(const double *bx, const double *by, const double *bz, const double *H2,
                      int cnt, double x0, double y0, double z0, double Hi2, double *d2) {
  uint64_t w = 0;
  for (int m = 0; m < cnt; m++) {
    d2[m] = ref_d2(bx[m], by[m], bz[m], x0, y0, z0);
    if ((d2[m] < Hi2 || d2[m] < H2[m]) && d2[m] > 0.0) w |= 1ULL << m;
  }
  return w;
}

/* bit m: squared distance from candidate m to the box [lo, hi] below
 * max(R2, use_a ? (1 + 1e-9) a[m] : 0) */
static uint64_t ref_box(const double *bx, const double *by, const double *bz, const double *a,
                        int cnt, const double lo[3], const double hi[3], double R2, int use_a) {
  uint64_t w = 0;
  for (int m = 0; m < cnt; m++) {
    const double p[3] = {bx[m], by[m], bz[m]};
    volatile double q = 0;
    for (int d = 0; d < 3; d++) {
      volatile double g = 0.0;
      if (lo[d] - p[d] > p[d] - hi[d]) g = lo[d] - p[d];
      else g = p[d] - hi[d];
      if (!(g > 0)) g = 0.0;
      volatile double g2 = g * g;
      q = q + g2;
    }
    const double am = use_a ? (1.0 + 1e-9) * a[m] : 0.0;
    if (q < R2 || q < am) w |= 1ULL << m;
  }
  return w;
}

static int keep_all(const double *bx, const double *by, const double *bz, const double *a,
                    const int *j, int n, double *ox, double *oy, double *oz, double *oa, int *oj,
                    const double lo[3], const double hi[3], double R2, int use_a) {
  (void)lo, (void)hi, (void)R2, (void)use_a;
  memmove(ox, bx, (size_t)n * sizeof *ox), memmove(oy, by, (size_t)n * sizeof *oy);
  memmove(oz, bz, (size_t)n * sizeof *oz), memmove(oa, a, (size_t)n * sizeof *oa);
  memmove(oj, j, (size_t)n * sizeof *oj);
  return n;
}

enum { NB = 64 };

/* The box scan and the compaction of the candidate buffer: against the
 * reference bit for bit, and never dropping a candidate that some point of
 * the box has within R (or within 2h_j with use_a) by the lists' own
 * distance. */
static void boxes(int level) {
  unsigned long long seed = 99;
  enum { NC = 200 };
  double bx[NC], by[NC], bz[NC], a[NC], cx[NC], cy[NC], cz[NC], ca[NC];
  int j[NC], cj[NC];
  for (int trial = 0; trial < 300; trial++) {
    double lo[3], hi[3];
    for (int d = 0; d < 3; d++) {
      lo[d] = urand(&seed), hi[d] = lo[d] + 0.3 * urand(&seed);
      if (trial % 5 == 0) hi[d] = lo[d]; /* a point (a particle's own walk) */
    }
    const double R = 0.05 + 0.3 * urand(&seed), R2 = R * R;
    const int use_a = trial % 2;
    for (int m = 0; m < NC; m++) {
      bx[m] = lo[0] + (urand(&seed) - 0.5) * 2.0;
      by[m] = lo[1] + (urand(&seed) - 0.5) * 2.0;
      bz[m] = lo[2] + (urand(&seed) - 0.5) * 2.0;
      a[m] = 0.2 * urand(&seed);
      j[m] = m;
      if (m % 17 == 3) bx[m] = hi[0] + R, by[m] = lo[1], bz[m] = lo[2]; /* on the radius */
      if (m % 23 == 5) bx[m] = lo[0], by[m] = hi[1], bz[m] = hi[2];     /* on the box */
    }
    for (int cnt = 0; cnt <= NB; cnt += (cnt < 10 ? 1 : 9)) {
      const uint64_t w0 = ref_box(bx, by, bz, a, cnt, lo, hi, R2, use_a);
      const uint64_t w1 = disph_scan_box(bx, by, bz, a, cnt, lo, hi, R2, use_a);
      CHECK(w0 == w1, "level %d scan_box trial %d cnt %d: mask %llx, reference %llx", level,
            trial, cnt, (unsigned long long)w1, (unsigned long long)w0);
    }
    for (int n = 0; n <= NC; n += (n < 20 ? 1 : 37)) {
      memcpy(cx, bx, sizeof bx), memcpy(cy, by, sizeof by), memcpy(cz, bz, sizeof bz);
      memcpy(ca, a, sizeof a), memcpy(cj, j, sizeof j);
      /* in place, or into other arrays (prefilled with garbage) */
      const int inplace = (trial + n) % 2;
      double ox[NC], oy[NC], oz[NC], oa[NC];
      int oj[NC];
      for (int m = 0; m < NC; m++) ox[m] = oy[m] = oz[m] = oa[m] = -7.0, oj[m] = -7;
      int w = inplace ? disph_cand_compact(cx, cy, cz, ca, cj, n, cx, cy, cz, ca, cj, lo, hi, R2,
                                           use_a)
                      : disph_cand_compact(cx, cy, cz, ca, cj, n, ox, oy, oz, oa, oj, lo, hi, R2,
                                           use_a);
      if (!inplace) {
        memcpy(cx, ox, sizeof ox), memcpy(cy, oy, sizeof oy), memcpy(cz, oz, sizeof oz);
        memcpy(ca, oa, sizeof oa), memcpy(cj, oj, sizeof oj);
      }
      int e = 0, ok = 1;
      for (int m = 0; m < n; m++) {
        const int in = (int)(ref_box(bx + m, by + m, bz + m, a + m, 1, lo, hi, R2, use_a) & 1u);
        if (!in) continue;
        if (e >= w || cx[e] != bx[m] || cy[e] != by[m] || cz[e] != bz[m] || ca[e] != a[m] ||
            cj[e] != m)
          ok = 0;
        e++;
      }
      CHECK(ok && e == w, "level %d compact trial %d n %d: kept %d, expected %d (or order)",
            level, trial, n, w, e);
      /* no pair the lists would form is lost: points of the box at its
       * corners and inside, the lists' distance test */
      for (int t = 0; t < 9; t++) {
        double x[3];
        for (int d = 0; d < 3; d++)
          x[d] = t < 8 ? ((t >> d) & 1 ? hi[d] : lo[d]) : lo[d] + urand(&seed) * (hi[d] - lo[d]);
        for (int m = 0; m < n; m++) {
          const double dx = bx[m] - x[0], dy = by[m] - x[1], dz = bz[m] - x[2];
          const double q = dx * dx + dy * dy + dz * dz;
          if (!(q < R2 || (use_a && q < a[m]))) continue;
          int found = 0;
          for (int c = 0; c < w; c++) found |= cj[c] == m;
          CHECK(found, "level %d compact trial %d: candidate %d (r^2 = %g) dropped", level, trial,
                m, q);
        }
      }
    }
  }
}

static void scans(int level) {
  unsigned long long seed = 77;
  double bx[NB], by[NB], bz[NB], H2[NB], d2[NB], e2[NB];
  for (int trial = 0; trial < 400; trial++) {
    const double x0 = urand(&seed), y0 = urand(&seed), z0 = urand(&seed);
    const double R2 = 0.1 + 0.2 * urand(&seed);
    for (int m = 0; m < NB; m++) {
      bx[m] = x0 + (urand(&seed) - 0.5) * 1.3;
      by[m] = y0 + (urand(&seed) - 0.5) * 1.3;
      bz[m] = z0 + (urand(&seed) - 0.5) * 1.3;
      H2[m] = 0.3 * urand(&seed);
      const int sp = (int)(urand(&seed) * 10);
      if (sp == 0) bx[m] = x0, by[m] = y0, bz[m] = z0;                 /* r = 0 */
      if (sp == 1) bx[m] = by[m] = bz[m] = INFINITY;                   /* padding */
      if (sp == 2) bx[m] = x0 + 0.5, by[m] = y0, bz[m] = z0, H2[m] = 0.25; /* on the radius */
      if (sp == 3 && trial % 7 == 0) by[m] = NAN;
    }
    for (int cnt = 0; cnt <= NB; cnt++) {
      for (int m = 0; m < NB; m++) d2[m] = e2[m] = -1.0;
      const uint64_t a = ref_r(bx, by, bz, cnt, x0, y0, z0, R2, e2);
      const uint64_t b = disph_scan_r(bx, by, bz, cnt, x0, y0, z0, R2, d2);
      CHECK(a == b, "level %d scan_r trial %d cnt %d: mask %llx, reference %llx", level, trial,
            cnt, (unsigned long long)b, (unsigned long long)a);
      CHECK(!memcmp(d2, e2, sizeof d2), "level %d scan_r trial %d cnt %d: distances differ",
            level, trial, cnt);
      const double Hi2 = trial % 3 == 0 ? 0.25 : R2;
      for (int m = 0; m < NB; m++) d2[m] = e2[m] = -1.0;
      const uint64_t c = ref_f(bx, by, bz, H2, cnt, x0, y0, z0, Hi2, e2);
      const uint64_t d = disph_scan_f(bx, by, bz, H2, cnt, x0, y0, z0, Hi2, d2);
      CHECK(c == d, "level %d scan_f trial %d cnt %d: mask %llx, reference %llx", level, trial,
            cnt, (unsigned long long)d, (unsigned long long)c);
      CHECK(!memcmp(d2, e2, sizeof d2), "level %d scan_f trial %d cnt %d: distances differ",
            level, trial, cnt);
      /* the lists: the set entries of the reference masks, in order, with
       * their distances */
      double rl[NB], scr[NB];
      int il[NB];
      for (int pass = 0; pass < 2; pass++) {
        const uint64_t mask = pass ? c : a;
        const int nl = pass ? disph_list_f(bx, by, bz, H2, cnt, x0, y0, z0, Hi2, rl, il, scr)
                            : disph_list_r(bx, by, bz, cnt, x0, y0, z0, R2, rl, il, scr);
        if (pass) ref_f(bx, by, bz, H2, cnt, x0, y0, z0, Hi2, e2);
        else ref_r(bx, by, bz, cnt, x0, y0, z0, R2, e2);
        int e = 0, ok = 1;
        for (int m = 0; m < cnt; m++)
          if (mask >> m & 1) {
            if (e >= nl || il[e] != m || memcmp(&rl[e], &e2[m], sizeof rl[e])) ok = 0;
            e++;
          }
        CHECK(ok && e == nl, "level %d list_%c trial %d cnt %d: %d entries, reference %d", level,
              pass ? 'f' : 'r', trial, cnt, nl, e);
      }
    }
  }
}

/* a perturbed periodic lattice, density + forces: acc, dudt, h, rho; cfg 0
 * DISPH with number-density h and Balsara (the pair factor), 1 SSPH with the
 * U-weighted h and the Wendland C2 kernel, 2 GDISPH without grad-h (each
 * force loop form: the pair grad-h factor, grad-h, the averaged gradient);
 * in 2D (a side2 x side2 lattice, the rest of out zero) and after three
 * steps: 3 DISPH with Balsara and the Cullen & Dehnen switch, 4 GDISPH with
 * the Wendland C2 kernel */
#define NSCENE 5
static void scene(double *out, size_t n, int side, int cfg) {
  const int dim = cfg >= 3 ? 2 : 3, side2 = (int)sqrt((double)n);
  const size_t np = dim == 3 ? n : (size_t)side2 * side2;
  disph_ctx *ctx = disph_ctx_create();
  double *pos = calloc(3 * np, sizeof *pos), *m = malloc(np * sizeof *m),
         *u = malloc(np * sizeof *u), *h = malloc(np * sizeof *h),
         *vel = calloc(3 * np, sizeof *vel);
  unsigned long long seed = 5;
  for (size_t p = 0; p < np; p++) {
    const int sd = dim == 3 ? side : side2;
    const int ijk[3] = {(int)(p % sd), (int)(p / sd % sd), (int)(p / sd / sd)};
    for (int d = 0; d < dim; d++) {
      pos[3 * p + d] = (ijk[d] + 0.5 + 0.3 * (urand(&seed) - 0.5)) / sd;
      vel[3 * p + d] = urand(&seed) - 0.5;
    }
    m[p] = 1.0 / (double)np, u[p] = 1.0 + urand(&seed), h[p] = 1.2 / sd;
  }
  disph_ctx_set_param(ctx, DISPH_PARAM_DIM, dim);
  disph_ctx_set_param(ctx, DISPH_PARAM_AV_BALSARA, cfg == 0 || cfg == 3);
  if (cfg == 1) {
    disph_ctx_set_param(ctx, DISPH_PARAM_SCHEME, DISPH_SCHEME_SSPH);
    disph_ctx_set_param(ctx, DISPH_PARAM_H_WEIGHT, 0);
    disph_ctx_set_param(ctx, DISPH_PARAM_KERNEL, DISPH_KERNEL_WENDLAND_C2);
  } else if (cfg == 2) {
    disph_ctx_set_param(ctx, DISPH_PARAM_SCHEME, DISPH_SCHEME_GDISPH);
    disph_ctx_set_param(ctx, DISPH_PARAM_GRADH, 0);
  } else if (cfg == 3) {
    disph_ctx_set_param(ctx, DISPH_PARAM_AV_SWITCH, DISPH_AV_SWITCH_CULLEN);
  } else if (cfg == 4) {
    disph_ctx_set_param(ctx, DISPH_PARAM_SCHEME, DISPH_SCHEME_GDISPH);
    disph_ctx_set_param(ctx, DISPH_PARAM_KERNEL, DISPH_KERNEL_WENDLAND_C2);
  }
  for (int d = 0; d < dim; d++) {
    disph_ctx_set_param(ctx, DISPH_PARAM_PERIODIC_X + d, 1);
    disph_ctx_set_param(ctx, DISPH_PARAM_BOX_MIN_X + d, 0.0);
    disph_ctx_set_param(ctx, DISPH_PARAM_BOX_MAX_X + d, 1.0);
  }
  int rc = disph_set_particles(ctx, np, pos, vel, m, u, h);
  if (!rc) rc = disph_compute_density(ctx);
  if (!rc) rc = disph_compute_forces(ctx);
  for (int st = 0; dim == 2 && st < 3 && !rc; st++) rc = disph_step(ctx, 1e-3, NULL);
  CHECK(rc == 0, "scene %d: %s", cfg, disph_ctx_last_error(ctx));
  memset(out, 0, 6 * n * sizeof *out);
  disph_get_field(ctx, DISPH_FIELD_ACC, np, out);
  disph_get_field(ctx, DISPH_FIELD_DUDT, np, out + 3 * n);
  disph_get_field(ctx, DISPH_FIELD_H, np, out + 4 * n);
  disph_get_field(ctx, DISPH_FIELD_RHO, np, out + 5 * n);
  disph_ctx_free(ctx);
  free(pos), free(m), free(u), free(h), free(vel);
}

int main(void) {
  const int def = disph_scan_get_level();
  const int side = 14;
  const size_t n = (size_t)side * side * side, sz = NSCENE * 6 * n;
  double *ref = malloc(sz * sizeof *ref), *got = malloc(sz * sizeof *got);
  for (int c = 0; c < NSCENE; c++) scene(ref + 6 * n * c, n, side, c);
  for (int level = 0; level <= 2; level++) {
    const int set = disph_scan_set_level(level);
    printf("scan level %d requested, %d available\n", level, set);
    if (set != level) continue;
    scans(level);
    boxes(level);
    for (int c = 0; c < NSCENE; c++) {
      scene(got + 6 * n * c, n, side, c);
      CHECK(!memcmp(ref + 6 * n * c, got + 6 * n * c, 6 * n * sizeof *ref),
            "level %d: scene %d differs from level %d", level, c, def);
    }
  }
  disph_scan_set_level(def);
  /* without the compaction of the candidates: the same bits */
  const disph_cand_compact_fn keep = disph_cand_compact;
  disph_cand_compact = keep_all;
  for (int c = 0; c < NSCENE; c++) {
    scene(got + 6 * n * c, n, side, c);
    CHECK(!memcmp(ref + 6 * n * c, got + 6 * n * c, 6 * n * sizeof *ref),
          "scene %d differs without the compaction", c);
  }
  disph_cand_compact = keep;
  free(ref), free(got);
  return TEST_SUMMARY("test_scan");
}
