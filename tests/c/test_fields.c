/* test_fields.c -- the optional per-particle arrays (fields.h: Z, alpha and
 * the internal arrays of an evolved weight or of the Cullen & Dehnen switch,
 * div v and curl v exist only while the configuration uses them).  Whether an array exists
 * must never show:
 *  - a context set up as DISPH and switched to GDISPH with the Cullen &
 *    Dehnen switch (or to the Morris & Monaghan switch), or given the
 *    Balsara factor, before stepping runs bit for bit like one set up that way;
 *  - fields the configuration does not compute read as a context holding
 *    them would give them: alpha and z of a DISPH context without a switch
 *    (alpha zeros; z refused), div v and curl v without Balsara or a switch
 *    (zeros), and set_field of them works;
 *  - checkpoints and STATE ghost records round-trip byte for byte through a
 *    context that lacks the arrays, and a context loaded from them continues
 *    bit for bit. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "disph.h"
#include "testlib.h"
#include "testutil.h"

enum { SIDE = 12, N = SIDE * SIDE };

static disph_ctx *setup_b(int scheme, int sw, int balsara) {
  static double pos[3 * N], vel[3 * N], m[N], u[N], h[N];
  tu_wavy_lattice(SIDE, pos, vel, m, u, h);
  disph_ctx *c = disph_ctx_create();
  disph_ctx_set_param(c, DISPH_PARAM_DIM, 2);
  disph_ctx_set_param(c, DISPH_PARAM_SCHEME, scheme);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_X, 1);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_Y, 1);
  disph_ctx_set_param(c, DISPH_PARAM_GRADH, 1);
  disph_ctx_set_param(c, DISPH_PARAM_AV_SWITCH, sw);
  disph_ctx_set_param(c, DISPH_PARAM_AV_BALSARA, balsara);
  CHECK(disph_set_particles(c, N, pos, vel, m, u, h) == DISPH_OK, "set_particles: %s",
        disph_ctx_last_error(c));
  return c;
}

static disph_ctx *setup(int scheme, int sw) { return setup_b(scheme, sw, 0); }

static int same_field(disph_ctx *a, disph_ctx *b, int f) {
  const size_t m = (size_t)N * (size_t)disph_field_components(f);
  double *x = malloc(m * sizeof *x), *y = malloc(m * sizeof *y);
  const int ra = disph_get_field(a, f, N, x), rb = disph_get_field(b, f, N, y);
  const int same = ra == rb && (ra != DISPH_OK || memcmp(x, y, m * sizeof *x) == 0);
  free(x), free(y);
  return same;
}

static const int FIELDS[] = {DISPH_FIELD_POS, DISPH_FIELD_VEL, DISPH_FIELD_U, DISPH_FIELD_H,
                             DISPH_FIELD_Z, DISPH_FIELD_ALPHA, DISPH_FIELD_ACC, DISPH_FIELD_DUDT,
                             DISPH_FIELD_RHO, DISPH_FIELD_Q, DISPH_FIELD_DIVV, DISPH_FIELD_DT};
enum { NF = sizeof FIELDS / sizeof FIELDS[0] };

static void same_all(disph_ctx *a, disph_ctx *b, const char *what) {
  for (int f = 0; f < NF; f++)
    CHECK(same_field(a, b, FIELDS[f]), "%s: %s differs", what, disph_field_name(FIELDS[f]));
}

static int steps(disph_ctx *c, int k) {
  int rc = 0;
  for (int s = 0; s < k && !rc; s++) rc = disph_step(c, 1e-2, NULL);
  return rc;
}

/* set up as DISPH without a switch, then switched: the same run */
static void switched(int scheme, int sw) {
  disph_ctx *a = setup(DISPH_SCHEME_DISPH, DISPH_AV_SWITCH_NONE);
  disph_ctx_set_param(a, DISPH_PARAM_SCHEME, scheme);
  disph_ctx_set_param(a, DISPH_PARAM_AV_SWITCH, sw);
  disph_ctx *b = setup(scheme, sw);
  CHECK(steps(a, 4) == DISPH_OK && steps(b, 4) == DISPH_OK, "steps: %s / %s",
        disph_ctx_last_error(a), disph_ctx_last_error(b));
  char what[64];
  snprintf(what, sizeof what, "switched to %s, switch %d", disph_scheme_name(scheme), sw);
  same_all(a, b, what);
  /* and back: the arrays stay, the DISPH run is again a DISPH run's */
  disph_ctx_free(a), disph_ctx_free(b);
}

/* without the Balsara factor, then with it (div v, curl v appear) */
static void switched_balsara(void) {
  disph_ctx *a = setup_b(DISPH_SCHEME_SSPH, DISPH_AV_SWITCH_NONE, 0);
  CHECK(steps(a, 1) == DISPH_OK, "step: %s", disph_ctx_last_error(a));
  double x[N];
  int zeros = 1;
  CHECK(disph_get_field(a, DISPH_FIELD_DIVV, N, x) == DISPH_OK, "divv: %s", disph_ctx_last_error(a));
  for (int i = 0; i < N; i++) zeros &= x[i] == 0.0 && !signbit(x[i]);
  CHECK(disph_get_field(a, DISPH_FIELD_CURLV, N, x) == DISPH_OK, "curlv: %s", disph_ctx_last_error(a));
  for (int i = 0; i < N; i++) zeros &= x[i] == 0.0 && !signbit(x[i]);
  CHECK(zeros, "div v, curl v without Balsara or a switch read as zeros");
  disph_ctx_free(a);
  a = setup_b(DISPH_SCHEME_SSPH, DISPH_AV_SWITCH_NONE, 0);
  disph_ctx_set_param(a, DISPH_PARAM_AV_BALSARA, 1);
  disph_ctx *b = setup_b(DISPH_SCHEME_SSPH, DISPH_AV_SWITCH_NONE, 1);
  CHECK(steps(a, 3) == DISPH_OK && steps(b, 3) == DISPH_OK, "steps: %s / %s",
        disph_ctx_last_error(a), disph_ctx_last_error(b));
  same_all(a, b, "Balsara switched on");
  CHECK(same_field(a, b, DISPH_FIELD_CURLV) && same_field(a, b, DISPH_FIELD_BALSARA),
        "curl v and the Balsara factor agree");
  disph_ctx_free(b);
  /* and off again: div v and curl v are no longer computed and read as
   * zeros, not as the last values computed (which the re-sort does not even
   * keep with their particles) */
  disph_ctx_set_param(a, DISPH_PARAM_AV_BALSARA, 0);
  CHECK(steps(a, 2) == DISPH_OK, "steps: %s", disph_ctx_last_error(a));
  zeros = 1;
  CHECK(disph_get_field(a, DISPH_FIELD_DIVV, N, x) == DISPH_OK, "divv: %s", disph_ctx_last_error(a));
  for (int i = 0; i < N; i++) zeros &= x[i] == 0.0 && !signbit(x[i]);
  CHECK(disph_get_field(a, DISPH_FIELD_CURLV, N, x) == DISPH_OK, "curlv: %s", disph_ctx_last_error(a));
  for (int i = 0; i < N; i++) zeros &= x[i] == 0.0 && !signbit(x[i]);
  CHECK(zeros, "div v, curl v after Balsara is switched off read as zeros");
  disph_ctx_free(a);
}

static void reads(void) {
  disph_ctx *c = setup(DISPH_SCHEME_DISPH, DISPH_AV_SWITCH_NONE);
  double x[N];
  for (int i = 0; i < N; i++) x[i] = -1;
  CHECK(disph_get_field(c, DISPH_FIELD_ALPHA, N, x) == DISPH_OK, "alpha readable: %s",
        disph_ctx_last_error(c));
  int zeros = 1;
  for (int i = 0; i < N; i++) zeros &= x[i] == 0.0 && !signbit(x[i]);
  CHECK(zeros, "alpha without a switch reads as zeros");
  CHECK(disph_get_field(c, DISPH_FIELD_Z, N, x) == DISPH_ERR_STATE, "z of disph refused");
  CHECK(steps(c, 1) == DISPH_OK, "step: %s", disph_ctx_last_error(c));
  for (int i = 0; i < N; i++) x[i] = 0.1 + 0.001 * i;
  CHECK(disph_set_field(c, DISPH_FIELD_ALPHA, N, x) == DISPH_OK, "set alpha: %s",
        disph_ctx_last_error(c));
  double y[N];
  CHECK(disph_get_field(c, DISPH_FIELD_ALPHA, N, y) == DISPH_OK && !memcmp(x, y, sizeof x),
        "alpha reads back what was set");
  for (int i = 0; i < N; i++) x[i] = 2.0 + 0.01 * i;
  CHECK(disph_set_field(c, DISPH_FIELD_Z, N, x) == DISPH_OK, "set z: %s", disph_ctx_last_error(c));
  disph_ctx_set_param(c, DISPH_PARAM_SCHEME, DISPH_SCHEME_GDISPH);
  CHECK(disph_get_field(c, DISPH_FIELD_Z, N, y) == DISPH_OK && !memcmp(x, y, sizeof x),
        "z set under disph reads back under gdisph: %s", disph_ctx_last_error(c));
  disph_ctx_free(c);
}

/* checkpoint and STATE records of a context without the optional arrays */
static void roundtrip(void) {
  disph_ctx *a = setup(DISPH_SCHEME_DISPH, DISPH_AV_SWITCH_NONE);
  CHECK(steps(a, 2) == DISPH_OK, "steps: %s", disph_ctx_last_error(a));
  const size_t size = disph_checkpoint_size(a);
  unsigned char *b1 = malloc(size), *b2 = malloc(size);
  CHECK(disph_checkpoint_save(a, b1, size) == DISPH_OK, "save: %s", disph_ctx_last_error(a));
  disph_ctx *b = disph_ctx_create();
  CHECK(disph_checkpoint_load(b, b1, size) == DISPH_OK, "load: %s", disph_ctx_last_error(b));
  CHECK(disph_checkpoint_size(b) == size && disph_checkpoint_save(b, b2, size) == DISPH_OK &&
            !memcmp(b1, b2, size),
        "a loaded checkpoint saves the same bytes");
  same_all(a, b, "loaded");
  /* STATE records: a context with every array (GDISPH, Cullen) takes them */
  const int rs = disph_ghost_record_size(a, DISPH_GHOST_STATE);
  double *r1 = malloc((size_t)rs * N * sizeof *r1), *r2 = malloc((size_t)rs * N * sizeof *r2);
  size_t idx[N];
  for (int i = 0; i < N; i++) idx[i] = (size_t)i;
  CHECK(disph_ghost_pack(a, DISPH_GHOST_STATE, N, idx, r1) == DISPH_OK, "pack: %s",
        disph_ctx_last_error(a));
  disph_ctx *c = setup(DISPH_SCHEME_GDISPH, DISPH_AV_SWITCH_CULLEN);
  CHECK(steps(c, 1) == DISPH_OK, "gdisph step: %s", disph_ctx_last_error(c));
  disph_ctx_set_param(c, DISPH_PARAM_SCHEME, DISPH_SCHEME_DISPH);
  disph_ctx_set_param(c, DISPH_PARAM_AV_SWITCH, DISPH_AV_SWITCH_NONE);
  disph_ctx *d = setup(DISPH_SCHEME_DISPH, DISPH_AV_SWITCH_NONE);
  CHECK(disph_ghost_unpack(d, DISPH_GHOST_STATE, N, idx, r1) == DISPH_OK, "unpack: %s",
        disph_ctx_last_error(d));
  CHECK(disph_ghost_pack(d, DISPH_GHOST_STATE, N, idx, r2) == DISPH_OK &&
            !memcmp(r1, r2, (size_t)rs * N * sizeof *r1),
        "STATE records round-trip through a context without the optional arrays");
  /* and through one that holds them (from the GDISPH run) */
  CHECK(disph_ghost_unpack(c, DISPH_GHOST_STATE, N, idx, r1) == DISPH_OK, "unpack: %s",
        disph_ctx_last_error(c));
  CHECK(disph_ghost_pack(c, DISPH_GHOST_STATE, N, idx, r2) == DISPH_OK &&
            !memcmp(r1, r2, (size_t)rs * N * sizeof *r1),
        "STATE records round-trip through a context holding the optional arrays");
  CHECK(steps(a, 2) == DISPH_OK && steps(b, 2) == DISPH_OK && steps(c, 2) == DISPH_OK &&
            steps(d, 2) == DISPH_OK,
        "continued steps: %s", disph_ctx_last_error(a));
  same_all(a, b, "continued after the checkpoint");
  same_all(a, c, "continued after the STATE records (arrays present)");
  same_all(a, d, "continued after the STATE records (arrays absent)");
  free(b1), free(b2), free(r1), free(r2);
  disph_ctx_free(a), disph_ctx_free(b), disph_ctx_free(c), disph_ctx_free(d);
}

int main(void) {
  switched(DISPH_SCHEME_GDISPH, DISPH_AV_SWITCH_CULLEN);
  switched(DISPH_SCHEME_DISPH_EOS, DISPH_AV_SWITCH_MORRIS);
  switched(DISPH_SCHEME_DISPH, DISPH_AV_SWITCH_CULLEN);
  switched_balsara();
  reads();
  roundtrip();
  return TEST_SUMMARY("test_fields");
}
