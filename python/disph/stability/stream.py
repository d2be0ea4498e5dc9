"""Cold streams at Mach 100 and 1000 (1D): the symmetric collision and the
stream onto fixed wall particles."""
from __future__ import annotations

import numpy as np

from ..exact import RiemannSolver
from ..scenes import Scene
from .case import Case, Family, Measure, Setup, register
from .common import _h1d, _vec, _volume, l1_integral
from .plots import _COLOURS, _clip, _fail_note, _grid
from .records import _base_records, _g, _label, _variant

STREAM_N = {True: 200, False: 400}
STREAM_T = 0.6


def stream_scene(mach, n, wall=False, gamma=5.0 / 3.0, L=1.0):
    """Cold streams at speed 1 and Mach `mach` (rho 1, u = 1/(M^2 g (g-1))),
    1D, open box: 'mirror' = two opposing streams on [-L, 0) and [0, L) (the
    symmetric collision, a reflecting wall at 0 by symmetry); 'wall' = the
    left stream onto fixed wall particles (DISPH_FLAG_FIXED) on [0, 0.1)
    continuing its lattice, with the stream's rho and u.  Exact: the Riemann
    problem (1, +1, P | 1, -1, P): two shocks at +-t (g-1)/2."""
    dx = 1.0 / n
    u0 = 1.0 / (mach * mach * gamma * (gamma - 1.0))
    if wall:
        nw = int(round(0.1 / dx))
        x = -L + (np.arange(int(round(L / dx)) + nw) + 0.5) * dx
        v = np.where(x < 0, 1.0, 0.0)
        flags = (x > 0).astype(np.int32)
    else:
        x = -L + (np.arange(int(round(2 * L / dx))) + 0.5) * dx
        v = np.where(x < 0, 1.0, -1.0)
        flags = None
    N = x.size
    pos = _vec(N)
    pos[:, 0] = x
    vel = _vec(N)
    vel[:, 0] = v
    meta = dict(kind="stream", mach=mach, gamma=gamma, u0=u0, L=L, wall=wall,
                p0=(gamma - 1.0) * u0)
    return Scene(name="stream", dim=1, pos=pos, vel=vel, mass=np.full(N, dx), u=np.full(N, u0),
                 h=np.full(N, float(_h1d(dx))), params={"gamma": gamma}, t_end=STREAM_T,
                 box=(np.array([-2 * L, 0.0, 0.0]), np.array([2 * L, 1.0, 1.0])),
                 periodic=(False,) * 3, flags=flags, metadata=meta, rho0=np.ones(N))


def _stream_build(mach, wall):
    def build(quick):
        n = STREAM_N[quick]
        sc = stream_scene(mach, n, wall=wall)
        return Setup(sc, STREAM_T, meta=sc.metadata, describe=(
            "cold stream, speed 1 at Mach %g (u = %.3g), 1D, open box, spacing 1/%d, %s, t = %g "
            "(shock at %.2f); exact: the symmetric collision (1, +1, P | 1, -1, P)" % (
                mach, sc.metadata["u0"], n,
                "onto %d fixed wall particles on [0, 0.1)" % int(sc.flags.sum()) if wall
                else "two opposing streams (the mirror)", STREAM_T, STREAM_T / 3)))
    return build


def _stream_measure(setup, state, store, ref):
    m = setup.meta
    t = state["t"]
    x = state["pos"][:, 0]
    rs = RiemannSolver(1.0, m["p0"], 1.0, 1.0, m["p0"], -1.0, m["gamma"])
    rho_e, v_e, p_e = rs.sample(x, t, 0.0)
    vol = _volume(state)
    reach = m["L"] - t - 0.1  # the ballistic cold edges are at +-(L - t)
    sel = (np.abs(x) < reach)
    if m["wall"]:
        sel &= state["flags"] == 0
    err = l1_integral(state["rho"], rho_e, vol, sel)
    shocked = (np.abs(x) < 0.5 * t / 3.0) & (state["flags"] == 0)
    extras = {"rho_shocked": float(np.mean(state["rho"][shocked])) if shocked.any() else float("nan"),
              "rho_shocked_exact": float(rs.star.rho_l),
              "u_shocked": float(np.mean(state["u"][shocked])) if shocked.any() else float("nan"),
              "u_shocked_exact": float(rs.star.p / ((m["gamma"] - 1) * rs.star.rho_l)),
              "window": [-reach, 0.0 if m["wall"] else reach]}
    prof = {"x": x, "rho": state["rho"], "u": state["u"], "v": state["vel"][:, 0],
            "wall": state["flags"] != 0}
    return Measure("rho_l1", err, extras, prof)


def _plot_stream(plt, records, cases, path, quick):
    fig, axs = _grid(plt, len(cases), ncol=2)
    for ax, c in zip(axs, cases):
        st = c.setup(quick)
        m = st.meta
        rs = RiemannSolver(1.0, m["p0"], 1.0, 1.0, m["p0"], -1.0, m["gamma"])
        xe = np.linspace(-1, 0 if m["wall"] else 1, 2000)
        ax.plot(xe, rs.sample(xe, st.t_end, 0.0)[0], "k-", lw=1, label="exact")
        recs = _base_records(records, c.name)
        for r in recs:
            p = r["profile"]
            if r["completed"] and "x" in p:
                sel = ~p["wall"]
                ax.plot(p["x"][sel], p["rho"][sel], ".", ms=2, color=_COLOURS.get(r["scheme"]),
                        label=_label(r))
        ax.set_xlim(-0.5, 0.1 if m["wall"] else 0.5)
        _clip(ax, recs, "rho", 2.0 * float(rs.star.rho_l))
        ax.set_title(c.name, fontsize=9)
        ax.set_xlabel("x")
        ax.set_ylabel("density")
        _fail_note(ax, recs)
        ax.legend(fontsize=6, markerscale=3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _stream_notes(base, cases):
    L = []
    L.append("The shocked plateau (|x| < t/6, exact rho = %s, u = %s); with fixed wall "
             "particles momentum is not conserved (the wall absorbs it: P drift ~ 0.8) and "
             "energy only approximately (the wall's share of the pair terms is not "
             "applied):\n" % (_g(base[0]["extras"].get("rho_shocked_exact"), 4) if base else "-",
                              _g(base[0]["extras"].get("u_shocked_exact"), 4) if base else "-"))
    L.append("| case | scheme | settings | rho plateau | u plateau |")
    L.append("|---|---|---|---|---|")
    for r in base:
        L.append("| %s | %s | %s | %s | %s |" % (
            r["case"], r["scheme"], _variant(r) or "-", _g(r["extras"].get("rho_shocked")),
            _g(r["extras"].get("u_shocked"))))
    L.append("")
    return L


FAMILY = Family("stream", "cold streams at Mach 100 and 1000 (1D)", plot=_plot_stream,
                notes=_stream_notes)

CASES = register(FAMILY, [Case("stream_%s_m%d" % ("wall" if wall else "mirror", mach), FAMILY,
                               _stream_build(mach, wall), _stream_measure)
                          for wall in (False, True) for mach in (100, 1000)])
