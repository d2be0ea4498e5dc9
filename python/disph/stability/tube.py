"""The periodic two-state tube shared by the Toro and LeBlanc families: its
set-up, its exact solution (two Riemann problems), its measure and figure."""
from __future__ import annotations

import math

import numpy as np

from ..exact import RiemannSolver
from ..scenes import Scene
from .case import Measure
from .common import _h1d, _vec, _volume, _wave_extent, l1_integral
from .plots import _COLOURS, _clip, _fail_note, _grid
from .records import _base_records, _label


def two_state_tube(left, right, gamma, t_end, n, spacing="mass", lengths=None, min_len=0.5,
                   margin=0.15, name="tube"):
    """A periodic 1D tube with the state ``left`` = (rho, v, p) on [-l_L, 0)
    and ``right`` on [0, l_R): the Riemann problem (left | right) at x = 0
    and, where the box wraps, the problem (right | left) at x = l_R = -l_L.
    Both are solved exactly (each valid until its waves meet the other's):
    the lengths are chosen (unless given) so that the fans of the two stay
    2 * margin apart up to t_end.  This handles velocity jumps, which a
    mirror-image tube (scenes.sod_1d) cannot: its mirror interface would
    reverse the velocity.  spacing: 'mass' (equal masses, n particles per
    unit length in the left state) or 'spacing' (equal spacing 1/n)."""
    rho_l, v_l, p_l = (float(a) for a in left)
    rho_r, v_r, p_r = (float(a) for a in right)
    prim = RiemannSolver(rho_l, p_l, v_l, rho_r, p_r, v_r, gamma)
    sec = RiemannSolver(rho_r, p_r, v_r, rho_l, p_l, v_l, gamma)
    a1, b1 = _wave_extent(prim)
    a2, b2 = _wave_extent(sec)
    if lengths is None:
        l_r = max(min_len, (b1 - a2) * t_end + 2 * margin)
        l_l = max(min_len, (b2 - a1) * t_end + 2 * margin)
    else:
        l_l, l_r = (float(a) for a in lengths)
    # given lengths are kept (to rounding of the particle counts); computed ones
    # are only lower bounds
    count = ((lambda x: max(1, int(round(x)))) if lengths is not None
             else (lambda x: max(4, int(math.ceil(x - 1e-9)))))
    if spacing == "mass":
        n_l = count(l_l * n)
        dx_l = 1.0 / n
        l_l = n_l * dx_l
        m = rho_l * dx_l
        n_r = count(rho_r * l_r / m)
        dx_r = m / rho_r
        l_r = n_r * dx_r
        mass = np.full(n_l + n_r, m)
    elif spacing == "spacing":
        n_l = count(l_l * n)
        n_r = count(l_r * n)
        dx_l = dx_r = 1.0 / n
        l_l, l_r = n_l * dx_l, n_r * dx_r
        mass = np.concatenate([np.full(n_l, rho_l * dx_l), np.full(n_r, rho_r * dx_r)])
    else:
        raise ValueError("spacing must be 'mass' or 'spacing'")
    x = np.concatenate([-l_l + (np.arange(n_l) + 0.5) * dx_l, (np.arange(n_r) + 0.5) * dx_r])
    N = x.size
    pos = _vec(N)
    pos[:, 0] = x
    vel = _vec(N)
    vel[:n_l, 0] = v_l
    vel[n_l:, 0] = v_r
    rho = np.concatenate([np.full(n_l, rho_l), np.full(n_r, rho_r)])
    p = np.concatenate([np.full(n_l, p_l), np.full(n_r, p_r)])
    u = p / ((gamma - 1.0) * rho)
    h = _h1d(mass / rho)
    lo = 0.5 * ((-l_l + b2 * t_end) + a1 * t_end)
    hi = 0.5 * (b1 * t_end + (l_r + a2 * t_end))
    meta = dict(kind="tube", left=(rho_l, v_l, p_l), right=(rho_r, v_r, p_r), gamma=gamma,
                l_left=l_l, l_right=l_r, window=(lo, hi), spacing=spacing, n_left=n_l,
                n_right=n_r, dx_left=dx_l, dx_right=dx_r)
    scene = Scene(name=name, dim=1, pos=pos, vel=vel, mass=mass, u=u, h=h,
                  params={"gamma": gamma}, t_end=t_end,
                  box=(np.array([-l_l, 0.0, 0.0]), np.array([l_r, 1.0, 1.0])),
                  periodic=(True, False, False), metadata=meta, rho0=rho)
    return scene


def tube_exact(x, t, meta):
    """(rho, v, p) of a two_state_tube at positions x (in [-l_L, l_R)) and time t."""
    x = np.asarray(x, dtype=float)
    g = meta["gamma"]
    (rl, vl, pl), (rr, vr, pr) = meta["left"], meta["right"]
    prim = RiemannSolver(rl, pl, vl, rr, pr, vr, g)
    sec = RiemannSolver(rr, pr, vr, rl, pl, vl, g)
    lo, hi = meta["window"]
    L = meta["l_left"] + meta["l_right"]
    xw = meta["l_left"] - np.mod(meta["l_left"] - x, L)  # wrap into [-l_L, l_R)
    xw = np.where(xw < -meta["l_left"], xw + L, xw)
    rho, v, p = (np.empty_like(xw) for _ in range(3))
    inw = (xw >= lo) & (xw < hi)
    r1 = prim.sample(xw[inw], t, 0.0)
    for arr, val in zip((rho, v, p), r1):
        arr[inw] = val
    out = ~inw
    x2 = np.where(xw >= hi, xw - meta["l_right"], xw + meta["l_left"])[out]
    r2 = sec.sample(x2, t, 0.0)
    for arr, val in zip((rho, v, p), r2):
        arr[out] = val
    return rho, v, p


def tube_measure(setup, state, store, ref):
    m = setup.meta
    t = state["t"]
    x = state["pos"][:, 0]
    rho_e, v_e, p_e = tube_exact(x, t, m)
    vol = _volume(state)
    lo, hi = m["window"]
    win = (x >= lo) & (x < hi)
    err = l1_integral(state["rho"], rho_e, vol, win)
    extras = {"rho_l1_whole_tube": l1_integral(state["rho"], rho_e, vol),
              "p_l1": l1_integral(state["p"], p_e, vol, win),
              "v_l1": l1_integral(state["vel"][:, 0], v_e, vol, win),
              "window": [lo, hi]}
    prof = {"x": x, "rho": state["rho"], "u": state["u"], "v": state["vel"][:, 0], "p": state["p"]}
    return Measure("rho_l1", err, extras, prof)


def plot_tubes(plt, records, cases, path, quick, log_density=False):
    """Density against the exact solution per case (log scale if
    `log_density`, else a linear axis clipped at 1.6 x the exact maximum)."""
    fig, axs = _grid(plt, len(cases))
    for ax, c in zip(axs, cases):
        st = c.setup(quick)
        m = st.meta
        recs = _base_records(records, c.name)
        lo, hi = -m["l_left"], m["l_right"]
        xe = np.linspace(lo, hi, 4000)
        rho_e = tube_exact(xe, st.t_end, m)[0]
        ax.plot(xe, rho_e, "k-", lw=1, label="exact")
        for r in recs:
            if r["completed"] and "x" in r["profile"]:
                ax.plot(r["profile"]["x"], r["profile"]["rho"], ".", ms=2,
                        color=_COLOURS.get(r["scheme"]), label=_label(r))
        ax.axvspan(*m["window"], color="0.9", zorder=-1)
        if log_density:
            ax.set_yscale("log")
        else:
            _clip(ax, recs, "rho", 1.6 * float(np.max(rho_e)))
        ax.set_title("%s (t = %g)" % (c.name, st.t_end), fontsize=9)
        ax.set_xlabel("x")
        ax.set_ylabel("density")
        _fail_note(ax, recs)
        ax.legend(fontsize=6, markerscale=3)
    fig.suptitle("Density against the exact Riemann solution (grey: the error window)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
