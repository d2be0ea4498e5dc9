"""The Noh implosion (2D, 3D), with constant alpha and with the Cullen &
Dehnen switch."""
from __future__ import annotations

import numpy as np

from .. import kernels as _kernels
from .. import scenes as _scenes
from ..scenes import Scene
from .case import Case, Family, Measure, Setup, register
from .common import _volume, rel_l1
from .plots import _COLOURS, _fail_note
from .records import _base_records, _g, _variant, settings_string

NOH_N = {(2, True): 24, (2, False): 48, (3, True): 10, (3, False): 14}
NOH_T = 0.6


def noh_scene(dim, n, t_end=NOH_T, R0=1.0, p0=1e-6, gamma=5.0 / 3.0):
    """Noh (1987) implosion: a disc (2D) / ball (3D) of radius R0 = 1 cut from
    a lattice of spacing 1/n, rho = 1, P = p0, v = -r_hat, open box (the cold
    inflow at the edge moves ballistically, so the exact solution holds for
    r < R0 - t).  Shock at r = t/3; inside rho = 4^D, u = 1/2, v = 0;
    outside rho = (1 + t/r)^(D-1), v = -r_hat."""
    counts = (2 * n,) * dim
    pos = _scenes.lattice((-R0,) * dim, (R0,) * dim, counts)
    r = np.linalg.norm(pos, axis=1)
    pos = pos[r < R0]
    r = r[r < R0]
    N = pos.shape[0]
    dx = 1.0 / n
    m = dx ** dim
    vel = -pos / r[:, None]
    u = np.full(N, p0 / ((gamma - 1.0)))
    h = np.full(N, _kernels.h_guess(1.0 / m, dim, _scenes.DEFAULT_NGB["cubic"][dim - 1]))
    meta = dict(kind="noh", dim=dim, R0=R0, p0=p0, gamma=gamma, u0=float(u[0]),
                rho_post=((gamma + 1) / (gamma - 1)) ** dim)
    lo, hi = np.full(3, -2 * R0), np.full(3, 2 * R0)
    return Scene(name="noh%dd" % dim, dim=dim, pos=pos, vel=vel, mass=np.full(N, m), u=u, h=h,
                 params={"gamma": gamma}, t_end=t_end, box=(lo, hi), periodic=(False,) * 3,
                 metadata=meta, rho0=np.ones(N))


def noh_exact(r, t, meta):
    d, g = meta["dim"], meta["gamma"]
    r = np.asarray(r, dtype=float)
    shocked = r < t / 3.0
    with np.errstate(divide="ignore"):
        comp = (1.0 + t / np.maximum(r, 1e-300)) ** (d - 1)
    rho = np.where(shocked, meta["rho_post"], comp)
    u = np.where(shocked, 0.5, meta["u0"] * comp ** (g - 1.0))
    return rho, u


def _noh_build(dim):
    def build(quick):
        n = NOH_N[(dim, quick)]
        sc = noh_scene(dim, n)
        return Setup(sc, NOH_T, meta=sc.metadata, describe=(
            "Noh %dD: a %s of radius 1 cut from a lattice of spacing 1/%d (%d particles), rho 1, "
            "P = 1e-6, v = -r_hat, gamma 5/3, open box, t = %g (shock at r = t/3 = %.2f, cold "
            "edge at r = %.2f); exact: rho = %d, u = 1/2 for r < t/3, rho = (1 + t/r)^%d outside"
            % (dim, "disc" if dim == 2 else "ball", n, sc.n, NOH_T, NOH_T / 3, 1 - NOH_T,
               4 ** dim, dim - 1)))
    return build


def _noh_variants(quick):
    # constant alpha = 1 heats the converging inflow; the Cullen & Dehnen switch
    # keeps alpha low where the flow converges smoothly
    return ({}, {"av_switch": 2})


def _noh_measure(setup, state, store, ref):
    m = setup.meta
    t = state["t"]
    r = np.linalg.norm(state["pos"], axis=1)
    rho_e, u_e = noh_exact(r, t, m)
    vol = _volume(state)
    sel = r < m["R0"] - t - 0.1
    err = rel_l1(state["rho"], rho_e, vol, sel)
    rs = t / 3.0
    centre = r < rs / 4.0
    if centre.sum() < 8:
        centre = r <= np.sort(r)[7]
    plateau = (r > rs / 3.0) & (r < 0.75 * rs)
    r_edge = m["R0"] - t  # the cold inflow's ballistic edge
    pre = (r > rs + 0.5 * (r_edge - rs)) & (r < r_edge - 0.02)  # the outer half of the inflow
    extras = {
        "rho_centre": float(np.mean(state["rho"][centre])),
        "u_centre": float(np.mean(state["u"][centre])),
        "rho_plateau": float(np.mean(state["rho"][plateau])) if plateau.any() else float("nan"),
        "u_plateau": float(np.mean(state["u"][plateau])) if plateau.any() else float("nan"),
        "preheat": (float(np.median(state["u"][pre] / u_e[pre])) if pre.any() else float("nan")),
        "rho_post_exact": m["rho_post"],
    }
    bins = np.linspace(0, m["R0"] - t, 41)
    idx = np.digitize(r, bins) - 1
    prof = {"r": r, "rho": state["rho"], "u": state["u"]}
    del idx
    return Measure("rho_rel_l1", err, extras, prof)


def _plot_noh(plt, records, cases, path, quick):
    rows = []
    for c in cases:
        for v in _noh_variants(quick):
            rows.append((c, settings_string(v)))
    fig, axs = plt.subplots(len(rows), 2, figsize=(11, 3.4 * len(rows)), squeeze=False)
    for row, (c, v) in zip(axs, rows):
        st = c.setup(quick)
        m = st.meta
        re_ = np.linspace(1e-3, m["R0"] - st.t_end, 400)
        rho_e, u_e = noh_exact(re_, st.t_end, m)
        row[0].plot(re_, rho_e, "k-", lw=1, label="exact")
        row[1].plot(re_, u_e, "k-", lw=1, label="exact")
        recs = [r for r in _base_records(records, c.name) if _variant(r) == v]
        for r in recs:
            if r["completed"] and "r" in r["profile"]:
                p = r["profile"]
                sel = p["r"] < m["R0"] - st.t_end
                row[0].plot(p["r"][sel], p["rho"][sel], ".", ms=1, alpha=0.4,
                            color=_COLOURS.get(r["scheme"]), label=r["scheme"])
                row[1].plot(p["r"][sel], p["u"][sel], ".", ms=1, alpha=0.4,
                            color=_COLOURS.get(r["scheme"]), label=r["scheme"])
        tag = "%s%s" % (c.name, ", " + v if v else ", constant alpha = 1")
        row[0].set_title("%s: density" % tag, fontsize=9)
        row[1].set_title("%s: u (log)" % tag, fontsize=9)
        row[1].set_yscale("log")
        for ax in row:
            ax.set_xlabel("r")
            ax.legend(fontsize=6, markerscale=6)
        _fail_note(row[0], recs)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _noh_notes(base, cases):
    L = []
    L.append("| case | scheme | settings | rho centre | u centre | rho plateau | u plateau | "
             "inflow u / exact (preheating) |")
    L.append("|---|---|---|---|---|---|---|---|")
    for r in base:
        e = r["extras"]
        L.append("| %s | %s | %s | %s (exact %s) | %s (0.5) | %s | %s | %s |" % (
            r["case"], r["scheme"], _variant(r) or "-", _g(e.get("rho_centre")),
            _g(e.get("rho_post_exact")),
            _g(e.get("u_centre")), _g(e.get("rho_plateau")), _g(e.get("u_plateau")),
            _g(e.get("preheat"))))
    L.append("\nCentre: r < t/12; plateau: t/9 < r < t/4; the exact shocked state is "
             "rho = 4^D, u = 0.5.  Wall heating shows as rho centre below and u centre "
             "above the plateau; preheating as the inflow's u above the adiabatic "
             "u0 (1 + t/r)^((D-1)(g-1)) (the median ratio over the outer half of the "
             "inflow, t/3 + (R0 - t - t/3)/2 < r < R0 - t - 0.02): artificial viscosity "
             "heats the converging cold flow before the shock reaches it.\n")
    return L


FAMILY = Family("noh", "Noh implosion (2D, 3D)", plot=_plot_noh, notes=_noh_notes)

CASES = register(FAMILY, [Case("noh%dd" % d, FAMILY, _noh_build(d), _noh_measure,
                               variants=_noh_variants) for d in (2, 3)])
