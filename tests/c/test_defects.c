/* test_defects.c -- regressions for defects found by testing (each failed
 * before its fix):
 * 1. disph_set_field(POS) running out of memory at any allocation of the
 *    cell rebuild: the context keeps its previous positions, and the next
 *    compute calls give exactly what a fresh context gives for them (before:
 *    a NULL group list crashed density.c, or the new positions with the old
 *    tree gave accelerations off by O(1) with DISPH_OK).
 * 2. disph_step under persistent out-of-memory: it fails with NOMEM, and once
 *    memory is back the state is the one before the step, with cells that
 *    match it (before: a stale tree after the failed restore).
 * 3. get_param / get_stat with a bad id name it in last_error (before: the
 *    previous message stayed); gamma = 1 is reported with its real bound
 *    (before: "outside [1, 10]").
 * 4. set_field(rho) with no active list is DISPH_ERR_STATE (before: OK and
 *    nothing done).
 * 5. disph_set_stat sets TIME, STEPS and LAST_DT for restarts and refuses the
 *    rest.
 * Found by the fuzzer (tests/fuzz/fuzz_abi.c, make fuzz):
 * 6. The cell key of a coordinate on an axis whose extent is subnormal
 *    (particles at y = 0 and y = -4.9e-324: 2^21 / extent = inf, and x = lo
 *    gives 0 * inf = NaN) or overflows (+-1e308, also reached by drifting at
 *    v = 1e300): NaN was converted to uint64_t in cells.c, undefined
 *    behaviour (fails under make asan, which names float-cast-overflow).
 *    The density pass there stops as NOT_CONVERGED saying h grows without
 *    bound (before: "needs 2h above half the periodic box" on an open axis).
 * 7. A drift beyond the double range (v = 1e300 over dt = 1e9) is
 *    DISPH_ERR_NONPHYSICAL naming the particle, with the state restored
 *    (before: inf positions went into the cells and the density pass, and
 *    the step failed as "h did not converge").  Individual time steps too
 *    (before: their drift did not check, and the step ran on to its passes).
 * 8. get_stat of a sum that overflows (EKIN at |v| = 1e200) is
 *    DISPH_ERR_NONPHYSICAL, *value untouched (before: DISPH_OK with inf).
 * 9. A density pass whose velocity curl overflows (DISPH weight U = m u ~
 *    1e248 times v ~ 1e100, the divergence exactly 0) is
 *    DISPH_ERR_NONPHYSICAL naming the curl (before: DISPH_OK, curlv = inf).
 * 10. The Courant step of a particle with vsig = 0 (a callback EOS with
 *    c_s = 0, at rest) is DBL_MAX (before: DISPH_OK with dt = inf).
 * 11. disph_ctx_get_material of a bad or undefined id leaves a message
 *    (before: the code alone, last_error unchanged).
 * 12. A force pass with a non-finite acceleration (one particle at v =
 *    1e308 among four at rest) is DISPH_ERR_NONPHYSICAL whose message shows
 *    a and du/dt (before: they were read after being freed, a
 *    heap-use-after-free under make asan).
 * 13. The same in eos.c: a callback EOS answering c_s = NaN is
 *    DISPH_ERR_NONPHYSICAL whose message shows rho, u, P and c_s (before:
 *    read from the freed batch buffer).
 * 14. disph_eos_eval of the ideal gas at u = DBL_MAX (c^2 overflows) is
 *    DISPH_ERR_NONPHYSICAL naming the state, the outputs untouched (before:
 *    DISPH_OK with c_s = inf).
 * 15. A failed density pass leaves h as it was (DISPH_EOS at m = 2.4e-308:
 *    its SSPH start had solved and kept h before P + P_REF = 0 stopped it).
 * 16. The acceleration limit of disph_step for |a| above 1e154 (a uniform
 *    EXT_ACC_X = 1e200): dt = C_FORCE sqrt(2h/|a|) ~ 1e-101 (before: |a|^2
 *    overflowed, dt = 0 and DISPH_ERR_NONPHYSICAL "time step 0 is not
 *    positive").
 * 17. A density pass that fails (here: out of memory at each of its
 *    allocations) leaves none of its outputs readable: get_field(rho, divv)
 *    and compute_forces are DISPH_ERR_STATE until a pass succeeds (before:
 *    the outputs of an earlier pass stayed flagged valid, so the fuzzer read
 *    div v = inf with DISPH_OK after a stalled step and a failed pass).
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "disph.h"
#include "core/disph_internal.h"
#include "testlib.h"

enum { SIDE = 12, N = SIDE * SIDE };

static void lattice(double *pos, double *vel, double *m, double *u, double *h, double shift) {
  for (int i = 0; i < N; i++) {
    const int a = i % SIDE, b = i / SIDE;
    pos[3 * i] = fmod((a + 0.5 + 0.2 * sin(1.7 * i)) / SIDE + shift, 1.0);
    pos[3 * i + 1] = fmod((b + 0.5 + 0.2 * cos(2.3 * i)) / SIDE + 0.5 * shift, 1.0);
    pos[3 * i + 2] = 0;
    vel[3 * i] = 0.1 * sin(3.1 * i), vel[3 * i + 1] = 0.1 * cos(1.3 * i), vel[3 * i + 2] = 0;
    m[i] = 1.0 / N;
    u[i] = 1.0 + 0.3 * sin(0.7 * i);
    h[i] = 1.3 / SIDE;
  }
}

static disph_ctx *make(int scheme) {
  disph_ctx *c = disph_ctx_create();
  disph_ctx_set_param(c, DISPH_PARAM_DIM, 2);
  disph_ctx_set_param(c, DISPH_PARAM_SCHEME, scheme);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_X, 1);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_Y, 1);
  disph_ctx_set_param(c, DISPH_PARAM_NUM_THREADS, 1);
  return c;
}

/* acc of a fresh context for these particles */
static void reference_acc(int scheme, const double *pos, const double *vel, const double *m,
                          const double *u, const double *h, double *acc) {
  disph_ctx *c = make(scheme);
  disph_set_particles(c, N, pos, vel, m, u, h);
  disph_compute_density(c);
  disph_compute_forces(c);
  disph_get_field(c, DISPH_FIELD_ACC, N, acc);
  disph_ctx_free(c);
}

static void test_set_pos_nomem(void) {
  double pos[3 * N], pos2[3 * N], vel[3 * N], m[N], u[N], h[N], ref[3 * N], acc[3 * N],
      back[3 * N];
  double v2[3 * N], m2[N], u2[N], h2[N];
  lattice(pos, vel, m, u, h, 0.0);
  lattice(pos2, v2, m2, u2, h2, 0.31); /* the new positions: far from the old */
  reference_acc(DISPH_SCHEME_DISPH, pos, vel, m, u, h, ref);
  int failures = 0, k;
  for (k = 0; k < 200; k++) {
    disph_ctx *c = make(DISPH_SCHEME_DISPH);
    disph_set_particles(c, N, pos, vel, m, u, h);
    disph_test_alloc_fail_after(k, 0);
    const int rc = disph_set_field(c, DISPH_FIELD_POS, N, pos2);
    disph_test_alloc_fail_after(-1, 0);
    if (rc == DISPH_OK) {
      disph_ctx_free(c);
      break;
    }
    failures++;
    CHECK(rc == DISPH_ERR_NOMEM, "allocation %d: rc %d (%s)", k, rc, disph_ctx_last_error(c));
    disph_get_field(c, DISPH_FIELD_POS, N, back);
    CHECK(memcmp(back, pos, sizeof pos) == 0, "allocation %d: positions changed on failure", k);
    const int r2 = disph_compute_density(c) || disph_compute_forces(c);
    CHECK(!r2, "allocation %d: compute after the failure: %s", k, disph_ctx_last_error(c));
    disph_get_field(c, DISPH_FIELD_ACC, N, acc);
    CHECK(memcmp(acc, ref, sizeof acc) == 0, "allocation %d: acc differs from a fresh context", k);
    disph_ctx_free(c);
  }
  CHECK(failures >= 3 && k < 200, "set_field(pos) allocates %d times", failures);
  printf("set_field(pos): each of its %d allocations failed once; state kept, next pass exact\n",
         failures);
}

static void test_step_nomem(void) {
  double pos[3 * N], vel[3 * N], m[N], u[N], h[N], ref[3 * N], acc[3 * N], back[3 * N];
  lattice(pos, vel, m, u, h, 0.0);
  reference_acc(DISPH_SCHEME_GDISPH, pos, vel, m, u, h, ref);
  for (int ts = DISPH_TIMESTEPS_GLOBAL; ts <= DISPH_TIMESTEPS_INDIVIDUAL; ts++) {
    int tested = 0;
    for (int k = 0; k < 400; k += 7) {
      disph_ctx *c = make(DISPH_SCHEME_GDISPH);
      disph_ctx_set_param(c, DISPH_PARAM_TIMESTEPS, ts);
      disph_set_particles(c, N, pos, vel, m, u, h);
      disph_compute_density(c);
      disph_compute_forces(c);
      disph_test_alloc_fail_after(k, 1); /* persistent: the restore runs out of memory too */
      double dt = 0;
      const int rc = disph_step(c, 1e-3, &dt);
      disph_test_alloc_fail_after(-1, 0);
      if (rc == DISPH_OK) {
        disph_ctx_free(c);
        break;
      }
      tested++;
      CHECK(rc == DISPH_ERR_NOMEM, "step (timesteps %d), allocation %d: rc %d (%s)", ts, k, rc,
            disph_ctx_last_error(c));
      disph_get_field(c, DISPH_FIELD_POS, N, back);
      CHECK(memcmp(back, pos, sizeof pos) == 0, "step (timesteps %d), allocation %d: positions changed",
            ts, k);
      /* the context's solved h as the start, like the reference's own solve */
      const int r2 = disph_compute_density(c) || disph_compute_forces(c);
      CHECK(!r2, "step (timesteps %d), allocation %d: compute after the failure: %s", ts, k,
            disph_ctx_last_error(c));
      disph_get_field(c, DISPH_FIELD_ACC, N, acc);
      double e = 0, s = 0;
      for (int i = 0; i < 3 * N; i++) e = fmax(e, fabs(acc[i] - ref[i])), s = fmax(s, fabs(ref[i]));
      CHECK(e <= 1e-9 * s,
            "step (timesteps %d), allocation %d: acc differs from a fresh context by %.2e of %.2e",
            ts, k, e, s);
      disph_ctx_free(c);
    }
    CHECK(tested >= 3, "disph_step (timesteps %d) failed under %d allocation patterns", ts, tested);
    printf("disph_step (%s steps) under persistent OOM: %d patterns, state restored, next pass "
           "matches\n",
           ts == DISPH_TIMESTEPS_GLOBAL ? "global" : "individual", tested);
  }
}

static void test_messages(void) {
  disph_ctx *c = make(DISPH_SCHEME_SSPH);
  double v = 0;
  disph_ctx_set_param(c, DISPH_PARAM_GAMMA, -3); /* leaves a message */
  CHECK(disph_ctx_get_param(c, 999, &v) == DISPH_ERR_PARAM &&
            strstr(disph_ctx_last_error(c), "999"),
        "get_param(999): '%s'", disph_ctx_last_error(c));
  disph_ctx_set_param(c, DISPH_PARAM_GAMMA, -3);
  CHECK(disph_get_stat(c, 777, &v) == DISPH_ERR_INVALID_ARG && strstr(disph_ctx_last_error(c), "777"),
        "get_stat(777): '%s'", disph_ctx_last_error(c));
  CHECK(disph_ctx_set_param(c, DISPH_PARAM_GAMMA, 1.0) == DISPH_ERR_PARAM &&
            strstr(disph_ctx_last_error(c), "1.000000000001"),
        "gamma = 1: '%s'", disph_ctx_last_error(c));
  double pos[3 * N], vel[3 * N], m[N], u[N], h[N];
  lattice(pos, vel, m, u, h, 0.0);
  disph_set_particles(c, N, pos, vel, m, u, h);
  double rho[N];
  for (int i = 0; i < N; i++) rho[i] = 1.0;
  CHECK(disph_set_field(c, DISPH_FIELD_RHO, N, rho) == DISPH_ERR_STATE &&
            strstr(disph_ctx_last_error(c), "active"),
        "set_field(rho) with no active list: '%s'", disph_ctx_last_error(c));
  const size_t idx[2] = {0, 1};
  disph_set_active(c, 2, idx);
  CHECK(disph_set_field(c, DISPH_FIELD_RHO, N, rho) == DISPH_OK, "set_field(rho) for ghosts");
  /* a ghost's h between the density and the force pass keeps the density valid */
  CHECK(disph_compute_density(c) == DISPH_OK, "density with ghosts: %s", disph_ctx_last_error(c));
  double hh[N];
  disph_get_field(c, DISPH_FIELD_H, N, hh);
  hh[5] *= 1.01; /* particle 5 is a ghost */
  CHECK(disph_set_field(c, DISPH_FIELD_H, N, hh) == DISPH_OK, "set ghost h");
  CHECK(disph_compute_forces(c) == DISPH_OK, "forces after a ghost's h: %s",
        disph_ctx_last_error(c));
  hh[0] *= 1.01; /* an active one: the density must be computed again */
  disph_set_field(c, DISPH_FIELD_H, N, hh);
  CHECK(disph_compute_forces(c) == DISPH_ERR_STATE, "forces after an active h changed");
  /* restart clock */
  CHECK(disph_set_stat(c, DISPH_STAT_TIME, 2.5) == DISPH_OK &&
            disph_set_stat(c, DISPH_STAT_STEPS, 41) == DISPH_OK,
        "set_stat");
  double t = 0, st = 0;
  disph_get_stat(c, DISPH_STAT_TIME, &t);
  disph_get_stat(c, DISPH_STAT_STEPS, &st);
  CHECK(t == 2.5 && st == 41, "time %g steps %g", t, st);
  CHECK(disph_set_stat(c, DISPH_STAT_STEPS, 1.5) == DISPH_ERR_INVALID_ARG &&
            disph_set_stat(c, DISPH_STAT_EKIN, 1.0) == DISPH_ERR_INVALID_ARG &&
            disph_set_stat(c, DISPH_STAT_TIME, INFINITY) == DISPH_ERR_INVALID_ARG,
        "set_stat refuses");
  disph_ctx_free(c);
}

/* 6, 7: keys of a subnormal or an overflowing extent; a drift to inf */
static void test_key_extent(void) {
  enum { M = 32 };
  double pos[3 * M], vel[3 * M], m[M], u[M], h[M];
  for (int i = 0; i < M; i++) pos[3 * i] = pos[3 * i + 1] = pos[3 * i + 2] = 0, m[i] = 1.0 / M,
                              u[i] = 1, h[i] = 0.4;
  pos[3 * 2 + 1] = -4.9406564584124654e-324; /* the fuzzer's input: y extent 1 ulp of 0 */
  disph_ctx *c = disph_ctx_create();
  disph_ctx_set_param(c, DISPH_PARAM_NUM_THREADS, 1);
  CHECK(disph_set_particles(c, M, pos, NULL, m, u, h) == DISPH_OK, "subnormal extent: %s",
        disph_ctx_last_error(c));
  int rc = disph_compute_density(c); /* coinciding particles: any code, with a message */
  CHECK(rc == DISPH_OK || disph_ctx_last_error(c)[0], "subnormal extent: density %d", rc);
  /* 1D: two clusters at -+1e308 (extent inf).  Distinct particles there are
   * >= 1e292 apart, beyond what r^2 can hold: the density pass fails, cleanly. */
  disph_ctx_set_param(c, DISPH_PARAM_DIM, 1);
  for (int i = 0; i < M; i++) {
    pos[3 * i] = (i < M / 2 ? -1e308 : 1e308) + (double)(i % (M / 2)) * 1e293;
    pos[3 * i + 1] = pos[3 * i + 2] = 0;
    m[i] = 1, h[i] = 1e293;
  }
  CHECK(disph_set_particles(c, M, pos, NULL, m, u, h) == DISPH_OK, "extent inf: %s",
        disph_ctx_last_error(c));
  rc = disph_compute_density(c);
  CHECK(rc == DISPH_ERR_NOT_CONVERGED && strstr(disph_ctx_last_error(c), "without bound"),
        "extent inf: density %d (%s)", rc, disph_ctx_last_error(c));
  /* the same extent reached by a drift: two cold clusters at -+1 flying
   * apart at 1e300, one step of 1.2e8 (the Courant limit is ~4e8) */
  for (int i = 0; i < M; i++) {
    pos[3 * i] = (i < M / 2 ? -1.0 : 1.0) + 0.1 * (i % (M / 2)) * (i < M / 2 ? -1 : 1);
    vel[3 * i] = i < M / 2 ? -1e300 : 1e300, vel[3 * i + 1] = vel[3 * i + 2] = 0;
    m[i] = 0.1, u[i] = 1e-20, h[i] = 0.13;
  }
  CHECK(disph_set_particles(c, M, pos, vel, m, u, h) == DISPH_OK, "drift: %s",
        disph_ctx_last_error(c));
  double dt = 0, x0[3 * M], x1[3 * M];
  disph_get_field(c, DISPH_FIELD_POS, M, x0);
  rc = disph_step(c, 1.2e8, &dt); /* x -> -+1.2e308 */
  CHECK(rc == DISPH_OK || disph_ctx_last_error(c)[0], "drift to an extent of 2.4e308: rc %d", rc);
  /* 7: and one that leaves the double range */
  disph_set_particles(c, M, pos, vel, m, u, h);
  rc = disph_step(c, 1e9, &dt);
  CHECK(rc == DISPH_ERR_NONPHYSICAL && strstr(disph_ctx_last_error(c), "non-finite position"),
        "drift to inf: rc %d (%s)", rc, disph_ctx_last_error(c));
  disph_get_field(c, DISPH_FIELD_POS, M, x1);
  CHECK(memcmp(x0, x1, sizeof x0) == 0, "drift to inf: positions not restored");
  /* the same with individual time steps (their drift is the global step's) */
  disph_ctx_set_param(c, DISPH_PARAM_TIMESTEPS, DISPH_TIMESTEPS_INDIVIDUAL);
  disph_set_particles(c, M, pos, vel, m, u, h);
  rc = disph_step(c, 1e9, &dt);
  CHECK(rc == DISPH_ERR_NONPHYSICAL && strstr(disph_ctx_last_error(c), "non-finite position"),
        "individual steps, drift to inf: rc %d (%s)", rc, disph_ctx_last_error(c));
  disph_get_field(c, DISPH_FIELD_POS, M, x1);
  CHECK(memcmp(x0, x1, sizeof x0) == 0, "individual steps, drift to inf: positions not restored");
  disph_ctx_free(c);
  printf("cell keys of extents 5e-324 and 2e308 (set and drifted), drift to inf refused "
         "(global and individual steps)\n");
}

/* 8: statistics that overflow */
static void test_stat_overflow(void) {
  double pos[3 * N], vel[3 * N], m[N], u[N], h[N];
  lattice(pos, vel, m, u, h, 0.0);
  for (int i = 0; i < 3 * N; i++) vel[i] *= 1e201;
  disph_ctx *c = make(DISPH_SCHEME_DISPH);
  disph_set_particles(c, N, pos, vel, m, u, h);
  double e = -1, p = -1;
  const int rc = disph_get_stat(c, DISPH_STAT_EKIN, &e);
  CHECK(rc == DISPH_ERR_NONPHYSICAL && e == -1 && strstr(disph_ctx_last_error(c), "ekin"),
        "ekin at |v| = 1e200: rc %d, value %g (%s)", rc, e, disph_ctx_last_error(c));
  CHECK(disph_get_stat(c, DISPH_STAT_MOM_X, &p) == DISPH_OK && isfinite(p), "mom_x %g", p);
  disph_ctx_free(c);
}

/* 9: a velocity curl beyond the double range */
static void test_curl_overflow(void) {
  enum { S = 8, M = S * S };
  double pos[3 * M], vel[3 * M], m[M], u[M], h[M];
  for (int i = 0; i < M; i++) {
    pos[3 * i] = (i % S + 0.5) / S, pos[3 * i + 1] = (i / S + 0.5) / S, pos[3 * i + 2] = 0;
    vel[3 * i] = vel[3 * i + 1] = 0, vel[3 * i + 2] = 1e100 * sin(1.3 * i); /* v.x_ij = 0 */
    m[i] = 1.0 / M, u[i] = 1e250, h[i] = 1.5 / S;
  }
  disph_ctx *c = disph_ctx_create();
  disph_ctx_set_param(c, DISPH_PARAM_NUM_THREADS, 1);
  disph_ctx_set_param(c, DISPH_PARAM_AV_BALSARA, 1);
  CHECK(disph_set_particles(c, M, pos, vel, m, u, h) == DISPH_OK, "%s", disph_ctx_last_error(c));
  const int rc = disph_compute_density(c);
  char msg[256];
  snprintf(msg, sizeof msg, "%s", disph_ctx_last_error(c));
  double cv[M];
  const int rg = disph_get_field(c, DISPH_FIELD_CURLV, M, cv);
  CHECK(rc == DISPH_ERR_NONPHYSICAL && strstr(msg, "velocity curl"),
        "curl overflow: rc %d (%s), curlv[0] = %g", rc, msg, rg == DISPH_OK ? cv[0] : 0.0);
  disph_ctx_free(c);
}

/* 10: vsig = 0 */
static int zero_cs(void *user, size_t n, const double *rho, const double *u, double *P, double *cs,
                   double *dr, double *du) {
  (void)user;
  for (size_t i = 0; i < n; i++) {
    P[i] = 0.5 * rho[i] * u[i], cs[i] = 0.0;
    if (dr) dr[i] = 0.5 * u[i];
    if (du) du[i] = 0.5 * rho[i];
  }
  return 0;
}
static void test_zero_vsig(void) {
  double pos[3 * N], vel[3 * N], m[N], u[N], h[N], dt[N];
  lattice(pos, vel, m, u, h, 0.0);
  for (int i = 0; i < 3 * N; i++) vel[i] = 0;
  disph_ctx *c = make(DISPH_SCHEME_SSPH);
  disph_ctx_set_material_callback(c, 0, zero_cs, NULL);
  disph_set_particles(c, N, pos, vel, m, u, h);
  int rc = disph_compute_density(c);
  if (!rc) rc = disph_compute_forces(c);
  CHECK(rc == DISPH_OK, "vsig = 0: %s", disph_ctx_last_error(c));
  disph_get_field(c, DISPH_FIELD_DT, N, dt);
  int bad = 0;
  for (int i = 0; i < N; i++) bad += !isfinite(dt[i]);
  CHECK(bad == 0 && dt[0] == DBL_MAX, "vsig = 0: %d non-finite Courant steps (dt[0] = %g)", bad,
        dt[0]);
  disph_ctx_free(c);
}

/* 11 */
static void test_material_messages(void) {
  disph_ctx *c = disph_ctx_create();
  int eos = -1;
  disph_ctx_set_param(c, DISPH_PARAM_GAMMA, 1.4); /* clears the message */
  CHECK(disph_ctx_get_material(c, 99, &eos, NULL, NULL) == DISPH_ERR_INVALID_ARG &&
            strstr(disph_ctx_last_error(c), "99"),
        "get_material(99): '%s'", disph_ctx_last_error(c));
  disph_ctx_set_param(c, DISPH_PARAM_GAMMA, 1.5);
  CHECK(disph_ctx_get_material(c, 3, &eos, NULL, NULL) == DISPH_ERR_STATE &&
            strstr(disph_ctx_last_error(c), "3"),
        "get_material(3), undefined: '%s'", disph_ctx_last_error(c));
  CHECK(disph_ctx_get_material(c, 0, &eos, NULL, NULL) == DISPH_OK && eos == DISPH_EOS_IDEAL,
        "get_material(0)");
  disph_ctx_free(c);
}

/* 12: the fuzzer's input, 5 particles */
static void test_force_error_message(void) {
  const double pos[15] = {0, 0.6288909912109375, -0.4998779296875,
                          0.49609375, -0.3515777587890625, -0.4960479736328125,
                          -0.496368408203125, -0.35546875, 0.4727783203125,
                          6.474730288749536e-320, -0.3554534912109375, -0.4998779296875,
                          0.4999847412109375, 0.6445159912109375, 0.5001068115234375};
  double vel[15] = {0}, m[5], u[5], h[5];
  vel[3] = 1e308;
  for (int i = 0; i < 5; i++) m[i] = 0.2, u[i] = 1, h[i] = 0.7602446119353452;
  disph_ctx *c = disph_ctx_create();
  disph_ctx_set_param(c, DISPH_PARAM_NUM_THREADS, 1);
  disph_set_particles(c, 5, pos, vel, m, u, h);
  int rc = disph_compute_density(c);
  CHECK(rc == DISPH_OK, "density: %s", disph_ctx_last_error(c));
  rc = disph_compute_forces(c);
  CHECK(rc == DISPH_ERR_NONPHYSICAL && strstr(disph_ctx_last_error(c), "after the force pass"),
        "forces at v = 1e308: rc %d (%s)", rc, disph_ctx_last_error(c));
  double acc[15];
  CHECK(disph_get_field(c, DISPH_FIELD_ACC, 5, acc) == DISPH_ERR_STATE, "acc readable after the failure");
  disph_ctx_free(c);
}

/* 13 */
static int nan_cs(void *user, size_t n, const double *rho, const double *u, double *P, double *cs,
                  double *dr, double *du) {
  (void)user, (void)dr, (void)du;
  for (size_t i = 0; i < n; i++) P[i] = 0.5 * rho[i] * u[i], cs[i] = i == 3 ? NAN : 1.0;
  return 0;
}
static void test_eos_error_message(void) {
  double pos[3 * N], vel[3 * N], m[N], u[N], h[N];
  lattice(pos, vel, m, u, h, 0.0);
  disph_ctx *c = make(DISPH_SCHEME_SSPH);
  disph_ctx_set_material_callback(c, 0, nan_cs, NULL);
  disph_set_particles(c, N, pos, vel, m, u, h);
  const int rc = disph_compute_density(c);
  CHECK(rc == DISPH_ERR_NONPHYSICAL && strstr(disph_ctx_last_error(c), "cs = nan"),
        "callback cs = NaN: rc %d (%s)", rc, disph_ctx_last_error(c));
  disph_ctx_free(c);
}

/* 14 */
static void test_eos_eval_overflow(void) {
  disph_ctx *c = disph_ctx_create();
  const double rho[2] = {1.0, 1.2276115417480469}, u[2] = {1.0, DBL_MAX};
  double P[2] = {-7, -7}, cs[2] = {-7, -7};
  const int rc = disph_eos_eval(c, 0, 2, rho, u, P, cs, NULL, NULL);
  CHECK(rc == DISPH_ERR_NONPHYSICAL && strstr(disph_ctx_last_error(c), "state 1") &&
            P[0] == -7 && cs[0] == -7,
        "eos_eval at u = DBL_MAX: rc %d (%s), P[0] %g cs[1] %g", rc, disph_ctx_last_error(c), P[0],
        cs[1]);
  CHECK(disph_eos_eval(c, 0, 1, rho, u, P, cs, NULL, NULL) == DISPH_OK && isfinite(cs[0]),
        "eos_eval at u = 1");
  disph_ctx_free(c);
}

/* 15: the fuzzer's input */
static void test_density_failure_keeps_h(void) {
  const double pos[9] = {0.12526041666666668, 0, 0, 0.45, 0, 0, 0.78372548421223964, 0, 0};
  const double m[3] = {2.4170380857410838e-308, 2.4170380857410838e-308, 2.4170380857410838e-308};
  const double u[3] = {0.57352447509765625, 0.57352447509765625, 0.57352447509765625};
  const double h[3] = {0.1, 0.1, 0.1};
  disph_ctx *c = disph_ctx_create();
  disph_ctx_set_param(c, DISPH_PARAM_DIM, 1);
  disph_ctx_set_param(c, DISPH_PARAM_SCHEME, DISPH_SCHEME_DISPH_EOS);
  disph_set_particles(c, 3, pos, NULL, m, u, h);
  const int rc = disph_compute_density(c);
  double h1[3];
  disph_get_field(c, DISPH_FIELD_H, 3, h1);
  CHECK(rc != DISPH_OK && memcmp(h, h1, sizeof h) == 0,
        "failed density pass: rc %d, h = %.17g %.17g %.17g (was 0.1)", rc, h1[0], h1[1], h1[2]);
  disph_ctx_free(c);
}

/* 17: a density pass that fails leaves none of its outputs readable (before:
 * the values of the failed pass, div v = inf among them in the fuzzer's
 * input tests/fuzz/corpus/regress-divv-inf, came back with DISPH_OK because
 * the results of an earlier pass were still flagged valid) */
static void test_failed_density_invalidates(void) {
  double pos[3 * N], vel[3 * N], m[N], u[N], h[N], rho0[N], rho1[N];
  lattice(pos, vel, m, u, h, 0.0);
  /* the reference: two passes, the second from the h the first solved (a
   * failed pass restores h, so the retry below starts from there too) */
  disph_ctx *c = make(DISPH_SCHEME_DISPH);
  disph_set_particles(c, N, pos, vel, m, u, h);
  disph_compute_density(c);
  CHECK(disph_compute_density(c) == DISPH_OK, "density: %s", disph_ctx_last_error(c));
  disph_get_field(c, DISPH_FIELD_RHO, N, rho0);
  disph_ctx_free(c);
  int failures = 0;
  for (int k = 0; k < 50; k++) {
    c = make(DISPH_SCHEME_DISPH);
    disph_set_particles(c, N, pos, vel, m, u, h);
    disph_compute_density(c);
    disph_test_alloc_fail_after(k, 0);
    const int rc = disph_compute_density(c);
    disph_test_alloc_fail_after(-1, 0);
    if (rc == DISPH_OK) {
      disph_ctx_free(c);
      break;
    }
    failures++;
    const int r2 = disph_get_field(c, DISPH_FIELD_RHO, N, rho1);
    CHECK(r2 == DISPH_ERR_STATE, "allocation %d failed the pass, get_field(rho) gave %d", k, r2);
    const int r3 = disph_get_field(c, DISPH_FIELD_DIVV, N, rho1);
    CHECK(r3 == DISPH_ERR_STATE && strstr(disph_ctx_last_error(c), "failed"),
          "allocation %d: get_field(divv) gave %d (%s)", k, r3, disph_ctx_last_error(c));
    CHECK(disph_compute_forces(c) == DISPH_ERR_STATE, "forces after a failed density pass");
    CHECK(disph_compute_density(c) == DISPH_OK, "density again: %s", disph_ctx_last_error(c));
    disph_get_field(c, DISPH_FIELD_RHO, N, rho1);
    CHECK(memcmp(rho0, rho1, sizeof rho0) == 0, "allocation %d: rho differs after the retry", k);
    disph_ctx_free(c);
  }
  CHECK(failures >= 2, "the density pass allocates %d times", failures);
  printf("failed density pass (each of its %d allocations): outputs unreadable, retry exact\n",
         failures);
}

/* 16 */
static void test_huge_acceleration(void) {
  double pos[3 * N], vel[3 * N], m[N], u[N], h[N];
  lattice(pos, vel, m, u, h, 0.0);
  disph_ctx *c = make(DISPH_SCHEME_DISPH);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_X, 0);
  disph_ctx_set_param(c, DISPH_PARAM_PERIODIC_Y, 0);
  disph_ctx_set_param(c, DISPH_PARAM_EXT_ACC_X, 1e200);
  disph_set_particles(c, N, pos, vel, m, u, h);
  double dt = 0, hs[N];
  const int rc = disph_step(c, 1.0, &dt);
  CHECK(rc == DISPH_OK, "step at |a| = 1e200: %s", disph_ctx_last_error(c));
  disph_get_field(c, DISPH_FIELD_H, N, hs);
  CHECK(dt > 1e-102 && dt < 1e-100, "step at |a| = 1e200: dt = %g", dt);
  disph_ctx_free(c);
}

int main(void) {
  test_set_pos_nomem();
  test_step_nomem();
  test_messages();
  test_key_extent();
  test_stat_overflow();
  test_curl_overflow();
  test_zero_vsig();
  test_material_messages();
  test_force_error_message();
  test_eos_error_message();
  test_eos_eval_overflow();
  test_density_failure_keeps_h();
  test_huge_acceleration();
  test_failed_density_invalidates();
  return TEST_SUMMARY("test_defects");
}
