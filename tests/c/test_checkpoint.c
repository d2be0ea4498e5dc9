/* test_checkpoint.c -- exact restarts.  A run of 12 steps (2D, GDISPH with
 * grad-h, the Cullen & Dehnen switch, fixed wall particles, a Tillotson
 * second material under DISPH_EOS in a second run) is checkpointed after 5;
 * a fresh context loaded from the checkpoint runs the remaining 7 and every
 * field (pos, vel, u, h, z, alpha, acc, dudt, rho) and the clock equal the
 * uninterrupted run's bit for bit.  Corrupt or truncated checkpoints are
 * refused and leave the context unchanged. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "disph.h"
#include "testlib.h"
#include "testutil.h"

enum { SIDE = 16, N = SIDE * SIDE };

static disph_ctx *setup(int scheme, int materials) {
  static double pos[3 * N], vel[3 * N], m[N], u[N], h[N];
  int32_t fl[N], mat[N];
  tu_wavy_lattice(SIDE, pos, vel, m, u, h);
  for (int i = 0; i < N; i++) {
    if (materials && pos[3 * i] < 0.5) m[i] *= 2.0; /* 2 / N, exactly */
    fl[i] = i / SIDE == 0 ? DISPH_FLAG_FIXED : 0;
    mat[i] = materials && pos[3 * i] < 0.5 ? 1 : 0;
  }
  disph_ctx *c = disph_ctx_create();
  disph_ctx_set_param(c, DISPH_PARAM_DIM, 2);
  disph_ctx_set_param(c, DISPH_PARAM_SCHEME, scheme);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_X, 1);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_Y, 1);
  disph_ctx_set_param(c, DISPH_PARAM_AV_SWITCH, DISPH_AV_SWITCH_CULLEN);
  disph_set_particles(c, N, pos, vel, m, u, h);
  disph_set_field_i32(c, DISPH_FIELD_FLAGS, N, fl);
  if (materials) {
    const double sg[2] = {4.4, 0.5};
    disph_ctx_set_material(c, 1, DISPH_EOS_STIFFENED, sg, 2);
    disph_set_field_i32(c, DISPH_FIELD_MATERIAL, N, mat);
    disph_ctx_set_param(c, DISPH_PARAM_P_REF, 0.5);
  }
  return c;
}

static void run_case(int scheme, int materials) {
  disph_ctx *a = setup(scheme, materials);
  int rc = 0;
  for (int s = 0; s < 5 && !rc; s++) rc = disph_step(a, 1e-2, NULL);
  CHECK(!rc, "first steps: %s", disph_ctx_last_error(a));
  const size_t size = disph_checkpoint_size(a);
  unsigned char *buf = malloc(size);
  CHECK(disph_checkpoint_save(a, buf, size) == DISPH_OK, "save: %s", disph_ctx_last_error(a));
  CHECK(disph_checkpoint_save(a, buf, size - 1) == DISPH_ERR_INVALID_ARG, "small buffer refused");
  disph_ctx *b = disph_ctx_create();
  CHECK(disph_checkpoint_load(b, buf, size) == DISPH_OK, "load: %s", disph_ctx_last_error(b));
  for (int s = 0; s < 7 && !rc; s++) rc = disph_step(a, 1e-2, NULL) || disph_step(b, 1e-2, NULL);
  CHECK(!rc, "continued steps: %s / %s", disph_ctx_last_error(a), disph_ctx_last_error(b));
  const int fields[9] = {DISPH_FIELD_POS, DISPH_FIELD_VEL, DISPH_FIELD_U, DISPH_FIELD_H,
                         DISPH_FIELD_Z, DISPH_FIELD_ALPHA, DISPH_FIELD_ACC, DISPH_FIELD_DUDT,
                         DISPH_FIELD_RHO};
  for (int f = 0; f < 9; f++) {
    if (fields[f] == DISPH_FIELD_Z && scheme == DISPH_SCHEME_SSPH) continue;
    CHECK(tu_same_field(a, b, N, fields[f]), "%s/%d: %s differs after the restart",
          disph_scheme_name(scheme), materials, disph_field_name(fields[f]));
  }
  double ta, tb, sa, sb;
  disph_get_stat(a, DISPH_STAT_TIME, &ta), disph_get_stat(b, DISPH_STAT_TIME, &tb);
  disph_get_stat(a, DISPH_STAT_STEPS, &sa), disph_get_stat(b, DISPH_STAT_STEPS, &sb);
  CHECK(ta == tb && sa == sb && sa == 12, "clock %g/%g, steps %g/%g", ta, tb, sa, sb);
  /* corrupt: magic, truncation, order */
  disph_ctx *c = setup(DISPH_SCHEME_SSPH, 0);
  double before[3 * N], after[3 * N];
  disph_get_field(c, DISPH_FIELD_POS, N, before);
  buf[0] ^= 0xff;
  CHECK(disph_checkpoint_load(c, buf, size) == DISPH_ERR_INVALID_ARG, "bad magic refused");
  buf[0] ^= 0xff;
  CHECK(disph_checkpoint_load(c, buf, size / 2) == DISPH_ERR_INVALID_ARG, "truncated refused");
  memcpy(buf + size - N - 4 * N, buf + size - N - 4 * N + 4, 4); /* order[0] = order[1] */
  CHECK(disph_checkpoint_load(c, buf, size) == DISPH_ERR_INVALID_ARG, "bad order refused: %s",
        disph_ctx_last_error(c));
  disph_get_field(c, DISPH_FIELD_POS, N, after);
  CHECK(memcmp(before, after, sizeof before) == 0, "a refused load left ctx unchanged");
  free(buf);
  disph_ctx_free(a), disph_ctx_free(b), disph_ctx_free(c);
}

int main(void) {
  run_case(DISPH_SCHEME_GDISPH, 0);
  run_case(DISPH_SCHEME_SSPH, 0);
  run_case(DISPH_SCHEME_DISPH_EOS, 1);
  return TEST_SUMMARY("test_checkpoint");
}
