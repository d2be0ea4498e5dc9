"""A slab whose u drops by 1e-12 mid-run (1D), set with set_field('u')."""
from __future__ import annotations

import numpy as np

from ..exact import RiemannSolver, sod_tube_solution
from ..scenes import Scene
from .case import Case, Family, Measure, Setup, register
from .common import _h1d, _vec, _volume, _wave_extent, l1_integral
from .plots import _COLOURS, _fail_note
from .records import _base_records, _label

SLAB_N = {True: 200, False: 400}
SLAB_DROP = 1e-12
SLAB_T_DROP = 0.05


def _slab_build(quick):
    n = SLAB_N[quick]
    g = 5.0 / 3.0
    dx = 1.0 / n
    x = -1.0 + (np.arange(2 * n) + 0.5) * dx
    N = x.size
    pos = _vec(N)
    pos[:, 0] = x
    u0 = 1.0 / (g - 1.0)
    slab = np.abs(x) < 0.25
    rs = RiemannSolver(1.0, SLAB_DROP, 0.0, 1.0, 1.0, 0.0, g)
    a, b = _wave_extent(rs)
    # until the shocks from the two edges meet in the slab, or the rarefactions in the
    # ambient gas (across the periodic boundary), with a margin
    dt_valid = 0.6 * min(0.25 / abs(a), 0.75 / abs(b))
    t_end = SLAB_T_DROP + dt_valid
    meta = dict(kind="slab", gamma=g, drop=SLAB_DROP, t_drop=SLAB_T_DROP, slab=slab,
                rho_l=1.0, p_l=SLAB_DROP, rho_r=1.0, p_r=1.0, centre=0.0, half_width=0.25)
    sc = Scene(name="slab", dim=1, pos=pos, vel=_vec(N), mass=np.full(N, dx), u=np.full(N, u0),
               h=np.full(N, float(_h1d(dx))), params={"gamma": g}, t_end=t_end,
               box=(np.array([-1.0, 0.0, 0.0]), np.array([1.0, 1.0, 1.0])),
               periodic=(True, False, False), metadata=meta, rho0=np.ones(N))

    def drop(ctx, store):
        u = ctx.get("u")
        u[slab] *= SLAB_DROP
        ctx.set_field("u", u)
        store["dropped_at"] = float(ctx.stat("time"))
        store["rebase"] = True  # drifts are measured from the state just after the drop

    return Setup(sc, t_end, events=((SLAB_T_DROP, drop),), meta=meta, describe=(
        "uniform periodic gas (rho 1, P 1, gamma 5/3, 1D, spacing 1/%d); at t = %g the slab "
        "|x| < 0.25 has its u multiplied by %g with set_field('u'); run to t = %.4g (until %.0f%% "
        "of the time the exact two-interface solution holds); exact: the Riemann problems "
        "(1, 0, 1e-12 | 1, 0, 1) at |x| = 0.25; the drifts are measured from the state just "
        "after the drop" % (n, SLAB_T_DROP, SLAB_DROP, t_end, 60)))


def _slab_measure(setup, state, store, ref):
    m = setup.meta
    t = state["t"] - m["t_drop"]
    x = state["pos"][:, 0]
    rho_e, v_e, p_e = sod_tube_solution(x, t, m)
    vol = _volume(state)
    err = l1_integral(state["rho"], rho_e, vol)
    inner = np.abs(x) < 0.1
    extras = {"rho_max": float(np.nanmax(state["rho"])), "rho_max_exact": float(np.max(rho_e)),
              "p_l1": l1_integral(state["p"], p_e, vol),
              "rho_slab_centre": float(np.mean(state["rho"][inner]))}
    prof = {"x": x, "rho": state["rho"], "u": state["u"], "p": state["p"]}
    return Measure("rho_l1", err, extras, prof)


def _plot_slab(plt, records, cases, path, quick):
    c = cases[0]
    st = c.setup(quick)
    m = st.meta
    fig, axs = plt.subplots(1, 2, figsize=(11, 3.8))
    xe = np.linspace(-1, 1, 4000)
    rho_e, _, p_e = sod_tube_solution(xe, st.t_end - m["t_drop"], m)
    axs[0].plot(xe, rho_e, "k-", lw=1, label="exact")
    axs[1].plot(xe, p_e, "k-", lw=1, label="exact")
    recs = _base_records(records, c.name)
    for r in recs:
        p = r["profile"]
        if r["completed"] and "x" in p:
            axs[0].plot(p["x"], p["rho"], ".", ms=2, color=_COLOURS.get(r["scheme"]), label=_label(r))
            axs[1].plot(p["x"], p["p"], ".", ms=2, color=_COLOURS.get(r["scheme"]), label=_label(r))
    axs[0].set_yscale("log")
    axs[1].set_yscale("log")
    axs[0].set_ylabel("density")
    axs[1].set_ylabel("pressure")
    for ax in axs:
        ax.set_xlabel("x")
        ax.legend(fontsize=6, markerscale=3)
    _fail_note(axs[0], recs)
    fig.suptitle("slab cooled by 1e-12 at t = %g, shown at t = %.3g" % (m["t_drop"], st.t_end))
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


FAMILY = Family("slab", "a slab whose u drops by 1e-12 mid-run (1D)", plot=_plot_slab)

CASES = register(FAMILY, [Case("slab_u_drop", FAMILY, _slab_build, _slab_measure)])
