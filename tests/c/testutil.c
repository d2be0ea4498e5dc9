/* testutil.c -- see testutil.h. */
#include "testutil.h"

#include "core/kernel.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void tu_rng_seed(tu_rng *r, uint64_t seed) { r->s = seed * 0x9E3779B97F4A7C15ull + 12345u; }

double tu_uniform(tu_rng *r) {
  uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

int tu_set_alloc(tu_set *s, size_t n) {
  s->n = n;
  s->pos = calloc(3 * n, sizeof(double));
  s->vel = calloc(3 * n, sizeof(double));
  s->mass = calloc(n, sizeof(double));
  s->u = calloc(n, sizeof(double));
  s->h = calloc(n, sizeof(double));
  return (s->pos && s->vel && s->mass && s->u && s->h) ? 0 : -1;
}

void tu_set_free(tu_set *s) {
  free(s->pos);
  free(s->vel);
  free(s->mass);
  free(s->u);
  free(s->h);
  memset(s, 0, sizeof *s);
}

size_t tu_lattice(double *pos, int dim, const int nside[3], const double lo[3],
                  const double spacing[3]) {
  const int nx = nside[0], ny = dim >= 2 ? nside[1] : 1, nz = dim >= 3 ? nside[2] : 1;
  size_t k = 0;
  for (int iz = 0; iz < nz; iz++)
    for (int iy = 0; iy < ny; iy++)
      for (int ix = 0; ix < nx; ix++) {
        const int idx[3] = {ix, iy, iz};
        for (int d = 0; d < 3; d++) pos[3 * k + d] = d < dim ? lo[d] + idx[d] * spacing[d] : 0.0;
        k++;
      }
  return k;
}

void tu_wrap(double *pos, size_t n, const bf_params *p) {
  for (size_t i = 0; i < n; i++)
    for (int d = 0; d < p->dim; d++) {
      if (!p->periodic[d]) continue;
      const double lo = p->box_min[d], L = p->box_max[d] - p->box_min[d];
      double x = pos[3 * i + d];
      while (x >= lo + L) x -= L;
      while (x < lo) x += L;
      if (x >= lo + L) x = lo; /* x just below lo rounded up to lo + L */
      pos[3 * i + d] = x;
    }
}

void tu_perturb(double *pos, size_t n, const bf_params *p, double amp, tu_rng *rng) {
  const double a = tu_spacing(p, n);
  for (size_t i = 0; i < n; i++)
    for (int d = 0; d < p->dim; d++) pos[3 * i + d] += amp * a * (2.0 * tu_uniform(rng) - 1.0);
  tu_wrap(pos, n, p);
}

double tu_spacing(const bf_params *p, size_t n) {
  double V = 1.0;
  for (int d = 0; d < p->dim; d++) V *= p->box_max[d] - p->box_min[d];
  return pow(V / (double)n, 1.0 / p->dim);
}

int tu_apply_params(disph_ctx *ctx, const bf_params *p) {
  const struct {
    int id;
    double v;
  } set[] = {
      {DISPH_PARAM_DIM, p->dim},
      {DISPH_PARAM_SCHEME, p->scheme},
      {DISPH_PARAM_GRADH, p->gradh},
      {DISPH_PARAM_KERNEL, p->kernel},
      {DISPH_PARAM_NGB, p->ngb},
      {DISPH_PARAM_GAMMA, p->gamma},
      {DISPH_PARAM_AV_ALPHA, p->alpha},
      {DISPH_PARAM_AV_BETA, p->beta},
      {DISPH_PARAM_AV_BALSARA, p->balsara},
      {DISPH_PARAM_CFL, p->cfl},
      {DISPH_PARAM_ZETA, p->zeta},
      {DISPH_PARAM_H_WEIGHT, p->h_weight},
      {DISPH_PARAM_BOX_MIN_X, p->box_min[0]},
      {DISPH_PARAM_BOX_MIN_Y, p->box_min[1]},
      {DISPH_PARAM_BOX_MIN_Z, p->box_min[2]},
      {DISPH_PARAM_BOX_MAX_X, p->box_max[0]},
      {DISPH_PARAM_BOX_MAX_Y, p->box_max[1]},
      {DISPH_PARAM_BOX_MAX_Z, p->box_max[2]},
      {DISPH_PARAM_PERIODIC_X, p->periodic[0]},
      {DISPH_PARAM_PERIODIC_Y, p->periodic[1]},
      {DISPH_PARAM_PERIODIC_Z, p->periodic[2]},
      {DISPH_PARAM_EXT_ACC_X, p->ext_acc[0]},
      {DISPH_PARAM_EXT_ACC_Y, p->ext_acc[1]},
      {DISPH_PARAM_EXT_ACC_Z, p->ext_acc[2]},
  };
  /* Box corners: move a lower corner after the upper one when it goes above
   * the current upper corner, so that no intermediate box is inverted. */
  int order[sizeof set / sizeof set[0]];
  const size_t nset = sizeof set / sizeof set[0];
  for (size_t k = 0; k < nset; k++) order[k] = (int)k;
  for (int d = 0; d < 3; d++) {
    double cur_max = 1.0;
    disph_ctx_get_param(ctx, DISPH_PARAM_BOX_MAX_X + d, &cur_max);
    if (p->box_min[d] >= cur_max) { /* swap the MIN and MAX entries of axis d */
      const int kmin = 10 + d, kmax = 13 + d;
      order[kmin] = kmax;
      order[kmax] = kmin;
    }
  }
  for (size_t kk = 0; kk < nset; kk++) {
    const size_t k = (size_t)order[kk];
    const int rc = disph_ctx_set_param(ctx, set[k].id, set[k].v);
    if (rc) {
      fprintf(stderr, "  set_param(%s = %g) -> %d: %s\n", disph_param_name(set[k].id), set[k].v,
              rc, disph_ctx_last_error(ctx));
      return rc;
    }
  }
  return 0;
}

int tu_run(disph_ctx *ctx, const bf_params *p, const tu_set *s, int forces) {
  int rc = tu_apply_params(ctx, p);
  if (rc) return rc;
  rc = disph_set_particles(ctx, s->n, s->pos, s->vel, s->mass, s->u, s->h);
  if (rc) {
    fprintf(stderr, "  set_particles -> %d: %s\n", rc, disph_ctx_last_error(ctx));
    return rc;
  }
  if (p->scheme == DISPH_SCHEME_GDISPH && p->Z &&
      (rc = disph_set_field(ctx, DISPH_FIELD_Z, s->n, p->Z))) {
    fprintf(stderr, "  set_field(z) -> %d: %s\n", rc, disph_ctx_last_error(ctx));
    return rc;
  }
  rc = disph_compute_density(ctx);
  if (rc) {
    fprintf(stderr, "  compute_density -> %d: %s\n", rc, disph_ctx_last_error(ctx));
    return rc;
  }
  if (forces) {
    rc = disph_compute_forces(ctx);
    if (rc) {
      fprintf(stderr, "  compute_forces -> %d: %s\n", rc, disph_ctx_last_error(ctx));
      return rc;
    }
  }
  return 0;
}

double *tu_field(const disph_ctx *ctx, int field, size_t n) {
  const int nc = disph_field_components(field);
  double *out = malloc((nc > 0 ? nc : 1) * (n ? n : 1) * sizeof(double));
  if (!out) return NULL;
  const int rc = disph_get_field(ctx, field, n, out);
  if (rc) {
    fprintf(stderr, "  get_field(%s) -> %d: %s\n", disph_field_name(field), rc,
            disph_ctx_last_error(ctx));
    free(out);
    return NULL;
  }
  return out;
}

tu_cmp tu_compare(disph_ctx *ctx, const bf_params *p, const tu_set *s, double h_tol) {
  tu_cmp c;
  memset(&c, 0, sizeof c);
  c.rc = tu_run(ctx, p, s, 1);
  if (c.rc) {
    c.worst = INFINITY;
    return c;
  }
  const size_t n = s->n;
  enum { NF = 14 };
  const int ids[NF] = {DISPH_FIELD_H,    DISPH_FIELD_RHO,  DISPH_FIELD_Q,    DISPH_FIELD_P,
                       DISPH_FIELD_CS,   DISPH_FIELD_GRADH, DISPH_FIELD_NNGB, DISPH_FIELD_ACC,
                       DISPH_FIELD_DUDT, DISPH_FIELD_VSIG, DISPH_FIELD_DT,   DISPH_FIELD_BALSARA,
                       DISPH_FIELD_DIVV, DISPH_FIELD_CURLV};
  double *F[NF];
  const int nget = p->balsara && p->dim >= 2 ? NF : NF - 2;
  int ok = 1;
  for (int k = 0; k < NF; k++) {
    F[k] = k < nget ? tu_field(ctx, ids[k], n) : NULL;
    if (k < nget && !F[k]) ok = 0;
  }
  bf_result r;
  if (!ok || bf_alloc(&r, n)) {
    c.rc = -1;
    c.worst = INFINITY;
    for (int k = 0; k < NF; k++) free(F[k]);
    return c;
  }
  const double *h = F[0];
  bf_density(p, n, s->pos, s->vel, s->mass, s->u, h, &r);
  bf_forces(p, n, s->pos, s->vel, s->mass, s->u, h, &r);
  c.rho = bf_maxdiff(n, 1, F[1], r.rho, NULL, NULL);
  c.q = bf_maxdiff(n, 1, F[2], r.q, NULL, NULL);
  c.P = bf_maxdiff(n, 1, F[3], r.P, NULL, NULL);
  c.cs = bf_maxdiff(n, 1, F[4], r.cs, NULL, NULL);
  c.f = bf_maxdiff(n, 1, F[5], r.f, r.f_scale, NULL);
  c.acc = bf_maxdiff(n, 3, F[7], r.acc, r.acc_scale, NULL);
  c.dudt = bf_maxdiff(n, 1, F[8], r.dudt, r.dudt_scale, NULL);
  c.vsig = bf_maxdiff(n, 1, F[9], r.vsig, NULL, NULL);
  c.dt = bf_maxdiff(n, 1, F[10], r.dt, NULL, NULL);
  c.balsara = bf_maxdiff(n, 1, F[11], r.balsara, r.balsara_scale, NULL);
  if (nget == NF) {
    c.divv = bf_maxdiff(n, 1, F[12], r.divv, r.divv_scale, NULL);
    c.curl = bf_maxdiff(n, 1, F[13], r.curl, r.curl_scale, NULL);
  }
  const double ngb = p->ngb > 0 ? p->ngb : disph_kernel_default_ngb(p->kernel, p->dim);
  c.h_min = INFINITY;
  for (size_t i = 0; i < n; i++) {
    const double nn = F[6][i];
    if (!(nn >= r.nngb_lo[i] && nn <= r.nngb_hi[i])) {
      if (c.nngb_bad < 5)
        fprintf(stderr, "  NNGB[%zu] = %g, brute force %g (bracket %g..%g)\n", i, nn, r.nngb[i],
                r.nngb_lo[i], r.nngb_hi[i]);
      c.nngb_bad++;
    }
    c.nngb_mean += nn / (double)n;
    if (h[i] < c.h_min) c.h_min = h[i];
    if (h[i] > c.h_max) c.h_max = h[i];
    const double e = fabs(r.constraint[i] / ngb - 1.0);
    if (e > c.constraint) c.constraint = e;
    const double en = e / (p->dim / fabs(r.f_true[i]) * h_tol);
    if (!(en <= c.constraint_norm)) c.constraint_norm = en;
  }
  const double all[] = {c.rho, c.q, c.P, c.cs, c.f, c.acc, c.dudt, c.vsig, c.dt, c.balsara,
                        c.divv, c.curl};
  for (size_t k = 0; k < sizeof all / sizeof all[0]; k++)
    if (!(all[k] <= c.worst)) c.worst = all[k];
  bf_free(&r);
  for (int k = 0; k < NF; k++) free(F[k]);
  return c;
}

void tu_cmp_print(const char *label, const tu_cmp *c) {
  printf("%-44s worst %.1e (rho %.0e P %.0e f %.0e acc %.0e dudt %.0e vsig %.0e bals %.0e "
         "divv %.0e) nngb %.1f h %.3g..%.3g h-eq %.1e (%.2f of tol)\n",
         label, c->worst, c->rho, c->P, c->f, c->acc, c->dudt, c->vsig, c->balsara, c->divv,
         c->nngb_mean, c->h_min, c->h_max, c->constraint, c->constraint_norm);
  fflush(stdout);
}

void tu_wavy_lattice(int side, double *pos, double *vel, double *m, double *u, double *h) {
  const int n = side * side;
  for (int i = 0; i < n; i++) {
    const int a = i % side, b = i / side;
    pos[3 * i] = (a + 0.5 + 0.25 * sin(1.7 * i)) / side;
    pos[3 * i + 1] = (b + 0.5 + 0.25 * cos(2.3 * i)) / side;
    pos[3 * i + 2] = 0;
    vel[3 * i] = 0.3 * sin(6.28 * pos[3 * i + 1]), vel[3 * i + 1] = 0.05 * cos(1.3 * i);
    vel[3 * i + 2] = 0;
    m[i] = 1.0 / n;
    u[i] = 1.5 + 0.5 * sin(0.7 * i);
    h[i] = 1.3 / side;
  }
}

int tu_same_field(disph_ctx *a, disph_ctx *b, size_t n, int f) {
  const size_t m = n * (size_t)disph_field_components(f);
  double *x = malloc(m * sizeof *x), *y = malloc(m * sizeof *y);
  const int ra = disph_get_field(a, f, n, x), rb = disph_get_field(b, f, n, y);
  const int same = x && y && ra == DISPH_OK && rb == DISPH_OK && memcmp(x, y, m * sizeof *x) == 0;
  free(x), free(y);
  return same;
}
