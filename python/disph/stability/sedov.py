"""Sedov-Taylor at extreme energy contrasts (3D), with global and individual
time steps (with and without the limiter)."""
from __future__ import annotations

import numpy as np

from .. import errors as _err
from .. import scenes as _scenes
from ..exact import sedov as _sedov
from ..analysis import mass_density
from .case import Case, Family, Measure, Setup, register
from .common import _volume
from .plots import _COLOURS, _fail_note
from .records import _base_records, _g, _label, _variant, settings_string

SEDOV_N = {True: 16, False: 24}
SEDOV_T = 0.05
SEDOV_CONTRASTS = (1e6, 1e10, 1e14)


def _sedov_build(contrast):
    def build(quick):
        n = SEDOV_N[quick]
        probe = _scenes.sedov_taylor(n=n, t_end=SEDOV_T)
        m = probe.mass[0]
        u_hot = probe.metadata["energy"] / (m * probe.metadata["n_injected"])
        u_bg = u_hot / contrast
        sc = _scenes.sedov_taylor(n=n, t_end=SEDOV_T, u_background=u_bg)
        meta = dict(sc.metadata, kind="sedov", contrast=contrast, u_hot=u_hot)
        return Setup(sc, SEDOV_T, meta=meta, describe=(
            "Sedov-Taylor (disph.scenes.sedov_taylor, %d^3 lattice, E = 1 in the %d central "
            "particles with kernel weights over 48 neighbours, their mean u = %.4g), background "
            "u = %.3g (contrast %.0e), t = %g; exact: disph.exact.sedov" % (
                n, sc.metadata["n_injected"], u_hot, u_bg, contrast, SEDOV_T)))
    return build


def _sedov_variants(quick):
    return ({"timesteps": 0}, {"timesteps": 1}, {"timesteps": 1, "timestep_limiter": 0})


def _radial_bins(r, f, r_max, nb=40):
    edges = np.linspace(0, r_max, nb + 1)
    idx = np.digitize(r, edges) - 1
    ok = (idx >= 0) & (idx < nb) & np.isfinite(f)
    s = np.bincount(idx[ok], weights=f[ok], minlength=nb)
    c = np.bincount(idx[ok], minlength=nb)
    with np.errstate(invalid="ignore", divide="ignore"):
        return 0.5 * (edges[1:] + edges[:-1]), np.where(c > 0, s / np.maximum(c, 1), np.nan)


def _sedov_measure(setup, state, store, ref):
    m = setup.meta
    t = state["t"]
    sol = _sedov.SedovSolution(t, E=m["energy"], rho=m["rho"], gamma=m["gamma"])
    pos = state["pos"]
    r = np.linalg.norm(pos, axis=1)
    rho_ex = sol(r)[0]
    sel = r < 1.5 * sol.R
    vol = _volume(state)
    with np.errstate(invalid="ignore"):
        v = np.sum(vol[sel])
        err = float(np.sum(np.abs(state["rho"] - rho_ex)[sel] * vol[sel]) / v)
    # where the mass went, independently of the formulation's density estimate
    # (DISPH's q/u): the standard SPH sum m W of the final particles, one estimator for all
    try:
        rho_m = mass_density(setup.scene, pos, state["u"], state["h"])
        with np.errstate(invalid="ignore"):
            vm = setup.scene.mass / rho_m
            mass_l1 = float(np.sum(np.abs(rho_m - rho_ex)[sel] * vm[sel]) / np.sum(vm[sel]))
    except _err.DisphError:
        mass_l1 = float("nan")
    rc, prof_rho = _radial_bins(r, state["rho"], 1.5 * sol.R)
    prof_mass = _radial_bins(r, rho_m, 1.5 * sol.R)[1] if np.all(np.isfinite(mass_l1)) else None
    k = int(np.nanargmax(prof_rho)) if np.any(np.isfinite(prof_rho)) else 0
    extras = {"R_exact": sol.R, "R_peak": float(rc[k]), "rho_mass_l1_mean": mass_l1,
              "shock_radius_error": float(abs(rc[k] - sol.R) / sol.R),
              "peak_density": float(prof_rho[k]) if np.isfinite(prof_rho[k]) else float("nan")}
    return Measure("rho_l1_mean", err, extras, {"r": rc, "rho": prof_rho, "rho_mass": prof_mass,
                                                "R": sol.R})


def _plot_sedov(plt, records, cases, path, quick):
    variants = [settings_string(v) for v in _sedov_variants(quick)]
    fig, axs = plt.subplots(len(cases), len(variants), figsize=(4.6 * len(variants), 3.4 * len(cases)),
                            squeeze=False)
    for row, c in zip(axs, cases):
        st = c.setup(quick)
        m = st.meta
        sol = _sedov.SedovSolution(st.t_end, E=m["energy"], rho=m["rho"], gamma=m["gamma"])
        re_ = np.linspace(0, 1.5 * sol.R, 400)
        for ax, v in zip(row, variants):
            ax.plot(re_, sol(re_)[0], "k-", lw=1, label="exact")
            recs = [r for r in _base_records(records, c.name) if _variant(r) == v]
            for r in recs:
                p = r["profile"]
                if r["completed"] and "r" in p:
                    col = _COLOURS.get(r["scheme"])
                    if p.get("rho_mass") is not None:
                        ax.plot(p["r"], p["rho_mass"], "-", lw=1.2, color=col,
                                label=_label(r) + " sum m W")
                    ax.plot(p["r"], p["rho"], ":", lw=1, color=col, label=_label(r) + " own")
            ax.set_yscale("log")
            ax.set_ylim(0.05, 50)
            ax.set_title("%s, %s" % (c.name, v), fontsize=8)
            ax.set_xlabel("r")
            ax.set_ylabel("mean density (clipped)")
            _fail_note(ax, recs)
            ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _sedov_notes(base, cases):
    L = []
    L.append("`rho_l1_mean` is the volume-weighted mean |rho - rho_exact| over r < 1.5 R "
             "of the formulation's own density (DISPH: q/u, which a cold particle next to "
             "hot ones overestimates by up to the energy contrast); the SPH mass density "
             "sum m W of the same particles (one estimator for every formulation: where "
             "the mass went) and the shock radius error |R_peak - R| / R (peak of the "
             "binned own density):\n")
    L.append("| case | scheme | settings | rho_l1_mean (own) | mass-density L1 | R error |")
    L.append("|---|---|---|---|---|---|")
    for r in base:
        e = r["extras"]
        L.append("| %s | %s | %s | %s | %s | %s |" % (
            r["case"], r["scheme"], _variant(r), _g(r["error"]), _g(e.get("rho_mass_l1_mean")),
            _g(e.get("shock_radius_error"), 2)))
    L.append("")
    return L


FAMILY = Family("sedov", "Sedov-Taylor at extreme energy contrasts (3D)", plot=_plot_sedov,
                notes=_sedov_notes)

CASES = register(FAMILY, [Case("sedov_c%.0e" % c, FAMILY, _sedov_build(c), _sedov_measure,
                               variants=_sedov_variants) for c in SEDOV_CONTRASTS])
