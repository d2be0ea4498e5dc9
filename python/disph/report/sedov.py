"""Sedov-Taylor point explosion in 3D (``sedov``) against the similarity
solution of disph.exact.sedov.

Every formulation is measured with the same rulers: ``rho_binned_l1`` (the
formulation's own density averaged over thin shells, each particle counting
equally, so the outliers that a weight m / rho would hide count in full),
``rho_mass_l1`` (one SPH mass-density estimator for every formulation's
particles) and ``shock_radius``.  DISPH with zeta = 1 (``disph``,
``disph_eos``, with and without grad-h) is exempt from the order: its q/u
density of the cold particles next to hot ones blows up and gas is pushed
ahead of the shock, so its error does not converge (see ``ZETA1``).
"""
from __future__ import annotations

import numpy as np

from .. import scenes as _scenes
from ..core import scheme_info
from ..exact import sedov as _sedov
from ..formulation import formulations
from .fmt import _g, _last
from .measures import fit_order, l1_mean, mass_density
from .problem import Problem
from .runner import Formulation, _probe_runs, run_scene

SEDOV_T_END = 0.05
SEDOV_INJECT_NGB = 100
SEDOV_R_WINDOW = 1.5


def sedov_shock_radius(r, rho, dr, r_max):
    """Radius of the density peak of the radially binned (bin width dr, out to
    r_max) mean density, refined by a parabola through the peak bin and its
    neighbours."""
    edges = np.arange(0.0, r_max + dr, dr)
    idx = np.digitize(r, edges) - 1
    nb = len(edges) - 1
    sums = np.bincount(idx[idx < nb], weights=rho[idx < nb], minlength=nb)
    cnt = np.bincount(idx[idx < nb], minlength=nb)
    prof = np.where(cnt > 0, sums / np.maximum(cnt, 1), np.nan)
    k = int(np.nanargmax(prof))
    rc = 0.5 * (edges[1:] + edges[:-1])
    off = 0.0
    if 0 < k < nb - 1 and np.all(np.isfinite(prof[k - 1:k + 2])):
        y0, y1, y2 = prof[k - 1:k + 2]
        den = y0 - 2 * y1 + y2
        if den < 0:
            off = float(np.clip(0.5 * (y0 - y2) / den, -0.5, 0.5))
    return float(rc[k] + off * dr), float(prof[k])


#: shells of one lattice spacing out to min(1.5 R, SEDOV_BINNED_RMAX): the
#: shells past 0.5 would be cut by the box
SEDOV_BINNED_RMAX = 0.5
#: the formulations with zeta = 1 DISPH weights (no order is judged for them):
#: disph, disph_gradh, disph_eos, disph_eos_gradh
ZETA1 = tuple(f.label for f in formulations() if scheme_info(f.scheme)["zeta"] == 1.0)
#: full mode: zeta = 1 DISPH stops at 32^3.  Its blown-up densities make its
#: steps short: one run at 48^3 had not finished after 8 minutes on the
#: shared machine, against 87 s for SSPH with grad-h; it is exempt from the
#: order, and its error at 16-32^3 already shows what it does.
SEDOV_ZETA1_MAX_N = 32
#: the rungs the order is fitted over in full mode (the top of the ladder)
SEDOV_ORDER_RUNGS = 3


def sedov_binned_l1(r, rho, rho_exact, dr, r_max):
    """L1 of a radially binned density: in each shell [k dr, (k+1) dr) with
    r < r_max, the plain mean of the particles' rho against the plain mean
    of rho_exact at the same particles, weighted by the shell's volume:
    sum_k |<rho>_k - <rho_exact>_k| V_k / sum_k V_k over the shells holding
    particles.  Each particle counts equally within its shell, so a few
    particles with a wildly wrong density count in full."""
    r = np.asarray(r, dtype=float)
    nb = int(np.ceil(r_max / dr - 1e-9))
    idx = np.floor(r / dr).astype(np.int64)
    sel = (idx < nb) & (r < r_max)
    cnt = np.bincount(idx[sel], minlength=nb)
    num = np.bincount(idx[sel], weights=np.asarray(rho, dtype=float)[sel], minlength=nb)
    ex = np.bincount(idx[sel], weights=np.asarray(rho_exact, dtype=float)[sel], minlength=nb)
    edges = np.minimum(np.arange(nb + 1) * dr, r_max)
    vol = 4.0 / 3.0 * np.pi * (edges[1:] ** 3 - edges[:-1] ** 3)
    ok = cnt > 0
    if not ok.any():
        return float("nan")
    dev = np.abs(num[ok] / cnt[ok] - ex[ok] / cnt[ok])
    return float(np.sum(dev * vol[ok]) / np.sum(vol[ok]))


def sedov_errors(scene, state, t, threads=1):
    """Sedov-Taylor errors at time t against disph.exact.sedov: L1 of the density
    within r < 1.5 R (R the exact shock radius) for the formulation's own
    density and for the common SPH mass-density estimate of its particles,
    and the relative error of the shock radius (peak of the binned
    mass-density profile, bins of half the initial spacing)."""
    m = scene.metadata
    sol = _sedov.SedovSolution(t, E=m["energy"], rho=m["rho"], gamma=m["gamma"])
    pos = state["pos"]
    r = np.linalg.norm(pos, axis=1)
    rho_ex = sol(r)[0]
    sel = r < SEDOV_R_WINDOW * sol.R
    rho_own = state["rho"]
    rho_mass = mass_density(scene, pos, state["u"], state["h"], threads)
    n = round(scene.n ** (1.0 / 3.0))
    R_num, peak = sedov_shock_radius(r, rho_mass, 0.5 / n, SEDOV_R_WINDOW * sol.R)
    errs = {
        "rho_l1": l1_mean(rho_own, rho_ex, scene.mass / rho_own, sel),
        "rho_mass_l1": l1_mean(rho_mass, rho_ex, scene.mass / rho_mass, sel),
        "shock_radius": abs(R_num - sol.R) / sol.R,
        "rho_binned_l1": sedov_binned_l1(r, rho_own, rho_ex, 1.0 / n,
                                         min(SEDOV_R_WINDOW * sol.R, SEDOV_BINNED_RMAX)),
    }
    return errs, {"R_exact": sol.R, "R_measured": R_num, "R_rel": R_num / sol.R - 1.0,
                  "peak_density": peak, "rho_own_max": float(np.max(rho_own)),
                  "peak_density_exact": m["rho"] * (m["gamma"] + 1) / (m["gamma"] - 1)}


#: the SSPH shock-radius lag probe: its resolution (full, quick) and the
#: viscosity settings it compares (the ladder's setting first)
SEDOV_LAG_N = (32, 20)
SEDOV_LAG_SETTINGS = (
    ("constant alpha = 1", {}),
    ("Balsara", {"av_balsara": 1}),
    ("Morris-Monaghan switch", {"av_switch": 1}),
    ("Cullen-Dehnen switch", {"av_switch": 2}),
)


#: the formulation whose shock-radius lag the probe and the notes follow (a
#: choice of what to measure, not a property of the scheme)
SEDOV_LAG_FORM = "ssph"


def sedov_lag_probe(quick, threads, scheme=SEDOV_LAG_FORM):
    """SSPH's shock radius (and binned density error) at one n with each
    viscosity setting of SEDOV_LAG_SETTINGS: [(label, params, R_rel,
    rho_binned_l1, wall_s, message)]."""
    n = SEDOV_LAG_N[1 if quick else 0]
    out = []
    for label, params in SEDOV_LAG_SETTINGS:
        sc = SEDOV.build(n, quick)
        res = run_scene(sc, Formulation(scheme, scheme, False), sc.t_end, threads=threads,
                        params=params)
        if not res.ok:
            out.append((label, params, float("nan"), float("nan"), res.wall_s, res.message))
            continue
        errs, extra = sedov_errors(sc, res.state, sc.t_end, threads)
        out.append((label, params, extra["R_rel"], errs["rho_binned_l1"], res.wall_s, ""))
    return n, out


def _sedov_lag_text(n, rows):
    parts = []
    for label, params, rrel, eb, wall, msg in rows:
        if msg:
            parts.append("%s: failed (%s)" % (label, msg[:120]))
        else:
            parts.append("%s R_peak / R - 1 = %+.4f (rho_binned_l1 %s, %s s)"
                         % (label, rrel, _g(eb), _g(wall)))
    base = rows[0][2]
    best = min((r for r in rows if np.isfinite(r[2])), key=lambda r: abs(r[2]), default=None)
    worst = max((r for r in rows if np.isfinite(r[2])), key=lambda r: abs(r[2]), default=None)
    txt = ("**SSPH's shock-radius lag and the viscosity switch** (probe, this run, n = %d, "
           "ssph without grad-h): %s." % (n, "; ".join(parts)))
    if best is not None and np.isfinite(base):
        if abs(best[2]) < 0.8 * abs(base):
            txt += ("  The smallest lag comes with the %s (%+.4f against %+.4f with constant "
                    "alpha): part of the lag is the viscosity's." % (best[0], best[2], base))
        else:
            txt += ("  No setting reduces the lag by more than 20%% (smallest: %s, %+.4f "
                    "against %+.4f with constant alpha; largest: %s, %+.4f): a switch that "
                    "lowers alpha does not bring the front forward, so the viscosity is not "
                    "what holds it back; see the lag against n below."
                    % (best[0], best[2], base, worst[0], worst[2]))
    return txt


def _sedov_probe(forms, quick, threads):
    n = SEDOV.ladder(quick)[0]
    inject = _probe_runs(lambda: _scenes.sedov_taylor(n=n, t_end=SEDOV_T_END), forms, SEDOV_T_END,
                       threads, "Probe (this run): the scene's default injection over 48 "
                       "neighbours at n = %d" % n)
    if not any(f.label == SEDOV_LAG_FORM for f in forms):
        return inject
    return inject + "\n\n" + _sedov_lag_text(*sedov_lag_probe(quick, threads))


def _sedov_measure(scene, res, quick, threads, **_):
    return sedov_errors(scene, res.state, scene.t_end, threads)


def _sedov_text(quick, sc):
    m = sc.metadata
    R = _sedov.shock_radius(sc.t_end, m["energy"], m["rho"], m["gamma"])
    return (
        "3D point explosion of `disph.scenes.sedov_taylor`: n^3 cubic lattice in the periodic "
        "box [-0.5, 0.5)^3, rho = %g, cold background u = %g, E = %g given to the central "
        "particles with cubic-kernel weights over %d neighbours (`inject_ngb`, spreading the "
        "energy over more particles than the default 48, which DISPH needs), gamma = %g, t = %g, "
        "exact shock radius R = xi0 (E t^2 / rho)^(1/5) = %.4f (xi0 = %.4f from "
        "`disph.exact.sedov`, checked in tests/python/test_report.py)."
        % (m["rho"], m["u_background"], m["energy"], SEDOV_INJECT_NGB, m["gamma"], sc.t_end,
           R, _sedov.xi0(m["gamma"])))


SEDOV_MEASURE_TEXT = (
    "`rho_l1`: L1 (volume-weighted mean) of the formulation's own density (DISPH: q/u) "
    "against the similarity solution over r < 1.5 R; `rho_mass_l1`: the same for the "
    "standard SPH mass density sum m W recomputed from every formulation's final particles "
    "with one estimator (so it measures where the mass went, independently of the "
    "formulation's density estimate); `shock_radius`: |R_peak - R| / R with R_peak the "
    "radius of the peak of the binned mass-density profile; `rho_binned_l1`: the same "
    "ruler for every formulation without a per-particle weight -- the formulation's own "
    "density averaged over shells one lattice spacing thick (each particle counting "
    "equally) against the exact density averaged at the same particles, L1 weighted by "
    "the shells' volumes over r < min(1.5 R, 0.5).  `rho_l1` weights each particle by "
    "its own volume m / rho, which makes particles with a huge density weightless: "
    "`rho_binned_l1` does not.")


def sedov_notes(problem, records, forms):
    """The binned peak density and its radius at the largest n."""
    out = []
    last = {f.label: _last(records, problem.name, f.label) for f in forms}
    last = {k: v for k, v in last.items() if v is not None and v["extra"]}
    if last:
        ex = next(iter(last.values()))["extra"]
        out.append(
            "**Blast shape at the largest n.** Peak of the binned mass density (exact: %g) and "
            "its radius (exact R = %.4f): %s." % (
                ex["peak_density_exact"], ex["R_exact"],
                ", ".join("%s %s at %s" % (k, _g(v["extra"]["peak_density"]),
                                           _g(v["extra"]["R_measured"], 4))
                          for k, v in last.items())))
    out += sedov_order_notes(problem, records, forms)
    return out


def sedov_top_orders(records, forms, error_name, rungs=SEDOV_ORDER_RUNGS):
    """{formulation: (order over its top `rungs` n, those n)}."""
    out = {}
    for f in forms:
        rs = sorted((r for r in records if r["problem"] == "sedov" and r["scheme"] == f.label),
                    key=lambda r: r["n"])[-rungs:]
        if len(rs) >= 2:
            out[f.label] = (fit_order([r["n"] for r in rs],
                                      [r["errors"].get(error_name, np.nan) for r in rs]),
                            [r["n"] for r in rs])
    return out


def _zeta1_limit_text(records, exempt):
    top = max((r["n"] for r in records if r["problem"] == "sedov"), default=0)
    ztop = max((r["n"] for r in records if r["problem"] == "sedov" and r["scheme"] in exempt),
               default=0)
    if ztop and ztop < top:
        return ("; its ladder stops at n = %d in full mode: one run at 48^3 had not finished "
                "after 8 minutes on this machine, against 87 s for SSPH with grad-h" % ztop)
    return ""


def sedov_order_notes(problem, records, forms):
    """The order judged at the top of the ladder, zeta = 1 DISPH exempt, and
    SSPH's shock-radius lag against n."""
    out = []
    ran = {r["scheme"] for r in records if r["problem"] == "sedov"}
    judged = [f for f in forms if f.label not in ZETA1]
    exempt = [f.label for f in forms if f.label in ZETA1 and f.label in ran]
    for en in ("rho_binned_l1", "rho_mass_l1"):
        o = sedov_top_orders(records, forms, en)
        if not o:
            continue
        ns = next(iter(o.values()))[1]
        out.append(
            "**Order at the top of the ladder** (`%s`, fitted over n = %s): %s.%s" % (
                en, ", ".join(str(x) for x in ns),
                ", ".join("%s %s" % (f.label, _g(o[f.label][0], 2)) for f in judged
                          if f.label in o),
                ("  Exempt from the order: %s (zeta = 1 DISPH; measured %s%s): its pressure-"
                 "energy density q/u of the cold particles beside hot ones blows up "
                 "(largest own density at the top n: %s) and gas is pushed ahead of the "
                 "shock, so its error is not a discretisation error that falls with h; "
                 "GDISPH (zeta = 0.1) or SSPH is the formulation for point explosions."
                 % (", ".join(exempt),
                    ", ".join("%s %s" % (k, _g(o[k][0], 2)) for k in exempt if k in o),
                    _zeta1_limit_text(records, exempt),
                    ", ".join("%s %s" % (k, _g((_last(records, "sedov", k) or {}).get(
                        "extra", {}).get("rho_own_max"))) for k in exempt)))
                if exempt else ""))
    lag = sorted((r for r in records if r["problem"] == "sedov" and r["scheme"] == SEDOV_LAG_FORM
                  and r["ok"] and "R_rel" in r["extra"]), key=lambda r: r["n"])
    if lag:
        out.append("**SSPH's shock radius against n** (R_peak / R - 1): %s; fitted order of "
                   "|R_peak / R - 1| %s." % (
                       ", ".join("%+.4f at n = %d" % (r["extra"]["R_rel"], r["n"]) for r in lag),
                       _g(fit_order([r["n"] for r in lag],
                                    [abs(r["extra"]["R_rel"]) for r in lag]), 2)))
    return out


def sedov_footer(problem, prs):
    ex = prs[0]["extra"]
    if ex:
        return ("Exact shock radius R = %.4f; exact post-shock density %g (the SPH "
                "peaks above are the binned mass-density maxima).\n"
                % (ex["R_exact"], ex["peak_density_exact"]))
    return None


SEDOV = Problem(
    name="sedov", title="Sedov-Taylor blast, 3D",
    error_names=("rho_l1", "rho_mass_l1", "shock_radius", "rho_binned_l1"),
    error_labels={"rho_l1": "L1 density (own estimate), r < 1.5 R",
                  "rho_mass_l1": "L1 mass density (common estimate), r < 1.5 R",
                  "shock_radius": "relative shock-radius error",
                  "rho_binned_l1": "L1 shell-averaged own density (no weights), r < 0.5"},
    ladder_full=(16, 24, 32, 48, 64),
    ladder_quick=(12, 16, 20),
    build=lambda n, q: _scenes.sedov_taylor(n=n, t_end=SEDOV_T_END,
                                            inject_ngb=SEDOV_INJECT_NGB),
    t_end=lambda sc, q: sc.t_end,
    measure=_sedov_measure, resolution=lambda sc: int(round(sc.n ** (1.0 / 3.0))),
    setup_text=_sedov_text, measure_text=SEDOV_MEASURE_TEXT, probe=_sedov_probe,
    primary="rho_binned_l1", full_max_n={k: SEDOV_ZETA1_MAX_N for k in ZETA1},
    table_columns=(("R_measured", "R peak"), ("rho_own_max", "max own rho")), notes=sedov_notes, footer=sedov_footer)

PROBLEMS = (SEDOV,)
