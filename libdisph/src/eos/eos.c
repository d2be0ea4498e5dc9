/* eos.c -- materials: which equation of state each particle uses.
 *
 * A material is one row of ctx->mat_def: an EOS and its parameters; each
 * particle's DISPH_FIELD_MATERIAL selects its row.  The built-in EOS are one
 * file each (eos_ideal.c, eos_isothermal.c, eos_stiffened.c,
 * eos_tillotson.c), listed in DISPH_EOS_BUILTINS below; a caller's EOS is a
 * disph_eos_fn evaluated in batches, once per material and pass.  The
 * density pass of a formulation that uses an EOS computes rho, then
 * disph_eos_apply() gives P, cs and (for the formulations with an evolved
 * weight) P/rho and the log-derivatives u dP/du and rho dP/drho over
 * P + P_REF.  Pressures below DISPH_PARAM_P_FLOOR are raised to it (the
 * derivatives then vanish) and counted in DISPH_STAT_P_FLOORED: never
 * silently. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/disph_internal.h"
#include "eos_def.h"

/* The built-in EOS: X(DISPH_EOS_* id, the disph_eos_def of eos_<name>.c).
 * Ids 0-3, then (4 being DISPH_EOS_CALLBACK, never a built-in) 5 and up. */
#define DISPH_EOS_BUILTINS(X)                  \
  X(DISPH_EOS_IDEAL, disph_eos_ideal)           \
  X(DISPH_EOS_ISOTHERMAL, disph_eos_isothermal) \
  X(DISPH_EOS_STIFFENED, disph_eos_stiffened)   \
  X(DISPH_EOS_TILLOTSON, disph_eos_tillotson)
#define EOS_DECL(id, def) extern const disph_eos_def def;
#define EOS_NOT_CALLBACK(id, def) DISPH_STATIC_ASSERT((int)(id) != (int)DISPH_EOS_CALLBACK, def);
#define EOS_ROW(id, def) [id] = &def,
DISPH_EOS_BUILTINS(EOS_DECL)
DISPH_EOS_BUILTINS(EOS_NOT_CALLBACK)
/* by id; NULL at DISPH_EOS_CALLBACK (and at any id without a built-in) */
static const disph_eos_def *const EOS_TABLE[] = {DISPH_EOS_BUILTINS(EOS_ROW)};
#undef EOS_DECL
#undef EOS_NOT_CALLBACK
#undef EOS_ROW
enum { NTABLE = sizeof EOS_TABLE / sizeof EOS_TABLE[0] };

/* the built-in EOS of id eos, or NULL (the callback, an unknown id) */
static const disph_eos_def *builtin(int eos) {
  return eos >= 0 && eos < NTABLE ? EOS_TABLE[eos] : NULL;
}

DISPH_API int disph_eos_nparams(int eos) {
  const disph_eos_def *d = builtin(eos);
  return d ? d->nparams : eos == DISPH_EOS_CALLBACK ? 0 : -1;
}
DISPH_API const char *disph_eos_name(int eos) {
  const disph_eos_def *d = builtin(eos);
  return d ? d->name : eos == DISPH_EOS_CALLBACK ? "callback" : NULL;
}
DISPH_API const char *disph_eos_param_name(int eos, int k) {
  const disph_eos_def *d = builtin(eos);
  return d && k >= 0 && k < d->nparams ? d->param_names[k] : NULL;
}

/* Tillotson parameters, SI: rho0 [kg/m^3], a, b, A [Pa], B [Pa], u0 [J/kg],
 * u_iv [J/kg], u_cv [J/kg], alpha, beta.  Iron, granite and basalt: Melosh
 * (1989) table AII.3 and Benz & Asphaug (1999) as used in giant-impact codes;
 * water ice: Benz & Asphaug (1999). */
static const struct {
  const char *name;
  double p[10];
} TILLOTSON[] = {
    {"granite", {2680, 0.5, 1.3, 1.8e10, 1.8e10, 1.6e7, 3.5e6, 1.8e7, 5, 5}},
    {"basalt", {2700, 0.5, 1.5, 2.67e10, 2.67e10, 4.87e8, 4.72e6, 1.82e7, 5, 5}},
    {"iron", {7800, 0.5, 1.5, 1.28e11, 1.05e11, 9.5e6, 2.4e6, 8.67e6, 5, 5}},
    {"water_ice", {917, 0.3, 0.1, 9.47e9, 9.47e9, 1.0e7, 7.73e5, 3.04e6, 10, 5}},
};

DISPH_API int disph_tillotson_params(int material, double *params, const char **name) {
  if (material < 0 || material >= (int)(sizeof TILLOTSON / sizeof TILLOTSON[0]))
    return DISPH_ERR_INVALID_ARG;
  if (params) memcpy(params, TILLOTSON[material].p, sizeof TILLOTSON[material].p);
  if (name) *name = TILLOTSON[material].name;
  return DISPH_OK;
}

void disph_eos_init(disph_ctx *ctx) {
  memset(ctx->mat_def, 0, sizeof ctx->mat_def);
  ctx->mat_def[0].eos = DISPH_EOS_IDEAL;
  ctx->mat_def[0].set = 1;
  ctx->mat_def[0].live_gamma = 1;
}

static int bad_material(disph_ctx *ctx, int material) {
  return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "material %d is not in [0, %d)", material,
                          DISPH_MAX_MATERIALS);
}

DISPH_API int disph_ctx_set_material(disph_ctx *ctx, int material, int eos, const double *params,
                                     int nparams) {
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  if (material < 0 || material >= DISPH_MAX_MATERIALS) return bad_material(ctx, material);
  const disph_eos_def *def = builtin(eos);
  if (!def)
    return disph_ctx_seterr(ctx, DISPH_ERR_PARAM,
                            "eos %d is not a built-in EOS (callbacks: "
                            "disph_ctx_set_material_callback)",
                            eos);
  if (nparams != def->nparams)
    return disph_ctx_seterr(ctx, DISPH_ERR_PARAM, "eos %s takes %d parameters, got %d",
                            def->name, def->nparams, nparams);
  if (!params) return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "params is NULL");
  for (int i = 0; i < nparams; i++)
    if (!isfinite(params[i]))
      return disph_ctx_seterr(ctx, DISPH_ERR_PARAM, "material %d (%s): parameter %d = %g is not "
                              "finite", material, def->name, i, params[i]);
  const char *why = def->check(params);
  if (why)
    return disph_ctx_seterr(ctx, DISPH_ERR_PARAM, "material %d (%s): %s", material,
                            def->name, why);
  disph_material *m = &ctx->mat_def[material];
  memset(m, 0, sizeof *m);
  m->eos = eos;
  m->set = 1;
  memcpy(m->par, params, (size_t)nparams * sizeof *params);
  if (material == 0 && eos == DISPH_EOS_IDEAL) ctx->param[DISPH_PARAM_GAMMA] = params[0];
  disph_invalidate(ctx, DISPH_STALE_DENSITY | DISPH_STALE_Z);
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

DISPH_API int disph_ctx_set_material_callback(disph_ctx *ctx, int material, disph_eos_fn fn,
                                              void *user) {
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  if (material < 0 || material >= DISPH_MAX_MATERIALS) return bad_material(ctx, material);
  if (!fn) return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "fn is NULL");
  disph_material *m = &ctx->mat_def[material];
  memset(m, 0, sizeof *m);
  m->eos = DISPH_EOS_CALLBACK;
  m->set = 1;
  m->fn = fn;
  m->user = user;
  disph_invalidate(ctx, DISPH_STALE_DENSITY | DISPH_STALE_Z);
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

DISPH_API int disph_ctx_get_material(const disph_ctx *ctx, int material, int *eos,
                                     double *params, int *nparams) {
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  /* only the error message is written (found by tests/fuzz: no message before) */
  disph_ctx *cm = (disph_ctx *)ctx;
  if (material < 0 || material >= DISPH_MAX_MATERIALS) return bad_material(cm, material);
  const disph_material *m = &ctx->mat_def[material];
  if (!m->set)
    return disph_ctx_seterr(cm, DISPH_ERR_STATE, "material %d is not defined", material);
  if (eos) *eos = m->eos;
  const int np = disph_eos_nparams(m->eos);
  if (params) {
    memcpy(params, m->par, (size_t)np * sizeof *params);
    if (m->live_gamma) params[0] = ctx->param[DISPH_PARAM_GAMMA];
  }
  if (nparams) *nparams = np;
  return DISPH_OK;
}

/* One state of a built-in EOS: P, c^2 and the partial derivatives (the
 * ideal gas of material 0 takes DISPH_PARAM_GAMMA until set otherwise). */
static inline void eval1(const disph_material *m, double gamma_live, double rho, double u,
                         double *P, double *c2, double *dPdrho, double *dPdu) {
  if (m->live_gamma) {
    const double g[1] = {gamma_live};
    EOS_TABLE[DISPH_EOS_IDEAL]->eval(g, rho, u, P, c2, dPdrho, dPdu);
  } else {
    EOS_TABLE[m->eos]->eval(m->par, rho, u, P, c2, dPdrho, dPdu);
  }
}

DISPH_API int disph_eos_eval(disph_ctx *ctx, int material, size_t n, const double *rho,
                             const double *u, double *P, double *cs, double *dP_drho,
                             double *dP_du) {
  if (!ctx) return DISPH_ERR_INVALID_ARG;
  if (material < 0 || material >= DISPH_MAX_MATERIALS) return bad_material(ctx, material);
  const disph_material *m = &ctx->mat_def[material];
  if (!m->set)
    return disph_ctx_seterr(ctx, DISPH_ERR_STATE, "material %d is not defined", material);
  if (!rho || !u || !P || !cs)
    return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG, "rho, u, P and cs must not be NULL");
  for (size_t i = 0; i < n; i++)
    if (!(rho[i] > 0 && isfinite(rho[i])) || !isfinite(u[i]))
      return disph_ctx_seterr(ctx, DISPH_ERR_INVALID_ARG,
                              "state %zu: rho = %g must be finite and > 0, u = %g finite", i,
                              rho[i], u[i]);
  /* Never DISPH_OK with a non-finite answer (u = DBL_MAX gave c_s = inf;
   * found by tests/fuzz): a built-in EOS is checked for every state before
   * anything is written, a callback's answers after it returns. */
#define EOS_EVAL_BAD(p, c, dr, du) \
  (!(isfinite(p) && isfinite(c) && c >= 0) || (dP_drho && !isfinite(dr)) || (dP_du && !isfinite(du)))
#define EOS_EVAL_ERR(i, p, c, dr, du)                                                            \
  disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,                                                   \
                   "material %d (%s) at state %zu (rho = %g, u = %g) gives P = %g, cs = %g, "   \
                   "dP/drho = %g, dP/du = %g: not finite (beyond the double range?)",           \
                   material, disph_eos_name(m->eos), i, rho[i], u[i], p, c, dr, du)
  if (m->eos == DISPH_EOS_CALLBACK) {
    if (m->fn(m->user, n, rho, u, P, cs, dP_drho, dP_du))
      return disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL, "the EOS callback of material %d failed",
                              material);
    for (size_t i = 0; i < n; i++) {
      const double dr = dP_drho ? dP_drho[i] : 0.0, du = dP_du ? dP_du[i] : 0.0;
      if (EOS_EVAL_BAD(P[i], cs[i], dr, du)) return EOS_EVAL_ERR(i, P[i], cs[i], dr, du);
    }
  } else {
    for (int pass = 0; pass < 2; pass++) /* check, then write */
      for (size_t i = 0; i < n; i++) {
        double p, c2, dr, du;
        eval1(m, ctx->param[DISPH_PARAM_GAMMA], rho[i], u[i], &p, &c2, &dr, &du);
        const double c = sqrt(c2 > 0 ? c2 : 0.0);
        if (pass == 0) {
          if (EOS_EVAL_BAD(p, c, dr, du)) return EOS_EVAL_ERR(i, p, c, dr, du);
          continue;
        }
        P[i] = p;
        cs[i] = c;
        if (dP_drho) dP_drho[i] = dr;
        if (dP_du) dP_du[i] = du;
      }
  }
#undef EOS_EVAL_BAD
#undef EOS_EVAL_ERR
  disph_ctx_clear_error(ctx);
  return DISPH_OK;
}

int disph_eos_check(disph_ctx *ctx, int ideal_only, const char *scheme) {
  const double g = ctx->param[DISPH_PARAM_GAMMA];
  for (size_t k = 0; k < ctx->n; k++) {
    const int id = ctx->mat[k];
    const disph_material *m = &ctx->mat_def[id];
    if (!m->set)
      return disph_ctx_seterr(ctx, DISPH_ERR_STATE,
                              "particle %d has material %d, which is not defined "
                              "(disph_ctx_set_material)",
                              ctx->order[k], id);
    if (ideal_only && !(m->eos == DISPH_EOS_IDEAL && (m->live_gamma || m->par[0] == g)))
      return disph_ctx_seterr(ctx, DISPH_ERR_UNSUPPORTED,
                              "%s is the ideal-gas formulation (P = (gamma-1) q, gamma = %g) but "
                              "particle %d has material %d (%s%s): use disph_eos (Hosono et al. "
                              "2013), gdisph or ssph",
                              scheme, g, ctx->order[k], id, disph_eos_name(m->eos),
                              m->eos == DISPH_EOS_IDEAL ? " with another gamma" : "");
  }
  return DISPH_OK;
}

int disph_eos_all_ideal(const disph_ctx *ctx) {
  const double g = ctx->param[DISPH_PARAM_GAMMA];
  for (size_t k = 0; k < ctx->n; k++) {
    const disph_material *m = &ctx->mat_def[ctx->mat[k]];
    if (!(m->eos == DISPH_EOS_IDEAL && (m->live_gamma || m->par[0] == g))) return 0;
  }
  return 1;
}

double disph_eos_prho(const disph_ctx *ctx, size_t k, double P) {
  const disph_material *m = &ctx->mat_def[ctx->mat[k]];
  if (m->eos != DISPH_EOS_CALLBACK && EOS_TABLE[m->eos]->log_derivs_one &&
      ctx->param[DISPH_PARAM_P_REF] == 0) {
    const double g = m->live_gamma ? ctx->param[DISPH_PARAM_GAMMA] : m->par[0];
    return (g - 1.0) * ctx->u[k];
  }
  return P / ctx->rho[k];
}

/* Finish one state: floor, sound speed, P/rho and the log-derivatives. */
static inline int finish(disph_ctx *ctx, size_t k, double P, double c2, double dr, double du,
                         int derivs, double pfl, double pref, int positive_ref, double gideal,
                         long *floored) {
  const double rho = ctx->rho[k], u = ctx->u[k];
  if (!(P >= pfl)) {
    if (P != P || !isfinite(c2)) return -1;
    P = pfl, dr = du = 0.0;
    (*floored)++;
  }
  ctx->P[k] = P;
  ctx->cs[k] = sqrt(c2 > 0 ? c2 : 0.0);
  if (derivs) {
    if (positive_ref && !(P + pref > 0)) return -2;
    if (gideal > 0 && pref == 0) { /* ideal gas, exactly: u dP/du = rho dP/drho = P */
      ctx->prho[k] = (gideal - 1.0) * u;
      ctx->eu[k] = ctx->ev[k] = 1.0;
    } else {
      ctx->prho[k] = P / rho;
      ctx->eu[k] = u * du / (P + pref);
      ctx->ev[k] = rho * dr / (P + pref);
    }
  }
  return 0;
}

int disph_eos_apply(disph_ctx *ctx, int derivs, int positive_ref) {
  const size_t n = ctx->n;
  const double pfl = ctx->param[DISPH_PARAM_P_FLOOR], pref = ctx->param[DISPH_PARAM_P_REF];
  const double gl = ctx->param[DISPH_PARAM_GAMMA];
  long floored = 0;
  long bad = -1; /* sorted index of the first failure */
  int badw = 0;
  int have_cb = 0;
  for (int id = 0; id < DISPH_MAX_MATERIALS; id++)
    have_cb |= ctx->mat_def[id].set && ctx->mat_def[id].eos == DISPH_EOS_CALLBACK;
  const int nt = DISPH_PAR_THREADS(ctx, n);
  (void)nt;
#pragma omp parallel for num_threads(nt) schedule(static) reduction(+ : floored)
  for (size_t k = 0; k < n; k++) {
    if (!ctx->active[k]) continue;
    const disph_material *m = &ctx->mat_def[ctx->mat[k]];
    if (m->eos == DISPH_EOS_CALLBACK) continue;
    double P, c2, dr, du;
    eval1(m, gl, ctx->rho[k], ctx->u[k], &P, &c2, &dr, &du);
    const double gideal = !EOS_TABLE[m->eos]->log_derivs_one ? 0.0 : m->live_gamma ? gl : m->par[0];
    const int r = finish(ctx, k, P, c2, dr, du, derivs, pfl, pref, positive_ref, gideal, &floored);
    if (r) {
#pragma omp critical
      if (bad < 0 || (long)k < bad) bad = (long)k, badw = r;
    }
  }
  if (have_cb && bad < 0) { /* one batch per callback material, in sorted order */
    double *buf = disph_malloc(6 * n * sizeof *buf);
    size_t *idx = disph_malloc(n * sizeof *idx);
    if (!buf || !idx) {
      free(buf), free(idx);
      return disph_ctx_seterr(ctx, DISPH_ERR_NOMEM, "out of memory evaluating the EOS");
    }
    for (int id = 0; id < DISPH_MAX_MATERIALS && bad < 0; id++) {
      const disph_material *m = &ctx->mat_def[id];
      if (!m->set || m->eos != DISPH_EOS_CALLBACK) continue;
      size_t nb = 0;
      for (size_t k = 0; k < n; k++)
        if (ctx->active[k] && ctx->mat[k] == id) idx[nb++] = k;
      if (!nb) continue;
      double *r = buf, *uu = buf + nb, *P = buf + 2 * nb, *cs = buf + 3 * nb, *dr = buf + 4 * nb,
             *du = buf + 5 * nb;
      for (size_t i = 0; i < nb; i++) r[i] = ctx->rho[idx[i]], uu[i] = ctx->u[idx[i]];
      for (size_t i = 0; i < nb; i++) P[i] = cs[i] = dr[i] = du[i] = NAN;
      if (m->fn(m->user, nb, r, uu, P, cs, derivs ? dr : NULL, derivs ? du : NULL)) {
        free(buf), free(idx);
        return disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                                "the EOS callback of material %d returned an error (%zu states)",
                                id, nb);
      }
      for (size_t i = 0; i < nb && bad < 0; i++) {
        const size_t k = idx[i];
        if (!(cs[i] >= 0) || !isfinite(cs[i]) || (derivs && !(isfinite(dr[i]) && isfinite(du[i])))) {
          /* r, uu, P and cs live in buf: the message first, then free (the
           * reverse order was a heap-use-after-free, like forces.c's) */
          const int rc = disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                                          "the EOS callback of material %d gave particle %d (rho "
                                          "= %g, u = %g) P = %g, cs = %g%s",
                                          id, ctx->order[k], r[i], uu[i], P[i], cs[i],
                                          derivs ? " or non-finite derivatives" : "");
          free(buf), free(idx);
          return rc;
        }
        const int rr = finish(ctx, k, P[i], cs[i] * cs[i], dr[i], du[i], derivs, pfl, pref,
                              positive_ref, 0, &floored);
        if (rr) bad = (long)k, badw = rr;
      }
    }
    free(buf), free(idx);
  }
  ctx->p_floored = floored;
  if (bad >= 0) {
    const size_t k = (size_t)bad;
    const int id = ctx->mat[k];
    if (badw == -1)
      return disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                              "the EOS of material %d (%s) gives particle %d (rho = %g, u = %g) "
                              "a non-finite pressure or sound speed",
                              id, disph_eos_name(ctx->mat_def[id].eos), ctx->order[k], ctx->rho[k],
                              ctx->u[k]);
    return disph_ctx_seterr(ctx, DISPH_ERR_NONPHYSICAL,
                            "particle %d (material %d, %s; rho = %g, u = %g) has P + P_REF = %g "
                            "<= 0, which the pressure-weighted volume Y = (P + P_REF) dV cannot "
                            "carry: raise DISPH_PARAM_P_FLOOR above -P_REF or P_REF",
                            ctx->order[k], id, disph_eos_name(ctx->mat_def[id].eos), ctx->rho[k],
                            ctx->u[k], ctx->P[k] + pref);
  }
  return DISPH_OK;
}
