"""Sedov-Taylor point explosion in 3D (``sedov``) against the similarity
solution of disph.sedov."""
from __future__ import annotations

import numpy as np

from .. import scenes as _scenes
from .. import sedov as _sedov
from .fmt import _g, _last
from .measures import l1_mean, mass_density
from .problem import Problem
from .runner import _probe_runs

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


def sedov_errors(scene, state, t, threads=1):
    """Sedov-Taylor errors at time t against disph.sedov: L1 of the density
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
    }
    return errs, {"R_exact": sol.R, "R_measured": R_num, "peak_density": peak,
                  "peak_density_exact": m["rho"] * (m["gamma"] + 1) / (m["gamma"] - 1)}


def _sedov_probe(forms, quick, threads):
    n = SEDOV.ladder(quick)[0]
    return _probe_runs(lambda: _scenes.sedov_taylor(n=n, t_end=SEDOV_T_END), forms, SEDOV_T_END,
                       threads, "Probe (this run): the scene's default injection over 48 "
                       "neighbours at n = %d" % n)


def _sedov_measure(scene, res, quick, threads, **_):
    return sedov_errors(scene, res.state, scene.t_end, threads)


def _sedov_text(quick, sc):
    m = sc.metadata
    R = _sedov.shock_radius(sc.t_end, m["energy"], m["rho"], m["gamma"])
    return (
        "3D point explosion of `disph.scenes.sedov_taylor`: n^3 cubic lattice in the periodic "
        "box [-0.5, 0.5)^3, rho = %g, cold background u = %g, E = %g given to the central "
        "particles with cubic-kernel weights over %d neighbours (`inject_ngb`, spreading the "
        "energy as SPEC section 5 suggests for DISPH; the default is 48), gamma = %g, t = %g, "
        "exact shock radius R = xi0 (E t^2 / rho)^(1/5) = %.4f (xi0 = %.4f from "
        "`disph.sedov`, checked in tests/python/test_report.py)."
        % (m["rho"], m["u_background"], m["energy"], SEDOV_INJECT_NGB, m["gamma"], sc.t_end,
           R, _sedov.xi0(m["gamma"])))


SEDOV_MEASURE_TEXT = (
    "`rho_l1`: L1 (volume-weighted mean) of the formulation's own density (DISPH: q/u) "
    "against the similarity solution over r < 1.5 R; `rho_mass_l1`: the same for the "
    "standard SPH mass density sum m W recomputed from every formulation's final particles "
    "with one estimator (so it measures where the mass went, independently of the "
    "formulation's density estimate); `shock_radius`: |R_peak - R| / R with R_peak the "
    "radius of the peak of the binned mass-density profile.")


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
    error_names=("rho_l1", "rho_mass_l1", "shock_radius"),
    error_labels={"rho_l1": "L1 density (own estimate), r < 1.5 R",
                  "rho_mass_l1": "L1 mass density (common estimate), r < 1.5 R",
                  "shock_radius": "relative shock-radius error"},
    ladder_full=(16, 20, 24, 28, 32),
    ladder_quick=(12, 16, 20),
    build=lambda n, q: _scenes.sedov_taylor(n=n, t_end=SEDOV_T_END,
                                            inject_ngb=SEDOV_INJECT_NGB),
    t_end=lambda sc, q: sc.t_end,
    measure=_sedov_measure, resolution=lambda sc: int(round(sc.n ** (1.0 / 3.0))),
    setup_text=_sedov_text, measure_text=SEDOV_MEASURE_TEXT, probe=_sedov_probe,
    table_columns=(("R_measured", "R peak"),), notes=sedov_notes, footer=sedov_footer)

PROBLEMS = (SEDOV,)
