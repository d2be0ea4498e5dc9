"""Measures for the scenes with non-ideal equations of state
(:func:`disph.scenes.contact_eos`, :func:`~disph.scenes.stiffened_tube`,
:func:`~disph.scenes.impact_1d`, :func:`~disph.scenes.impact_2d`).

* :func:`stiffened_tube_solution` -- the exact solution of the periodic
  two-interface stiffened-gas tube (disph.exact.stiffened);
* :func:`tube_errors` -- L1 (volume-weighted mean) of density, velocity and
  pressure against it, and the star pressure of the plateau;
* :func:`shock_position`, :func:`impact_state` -- the shocked plateau and
  the shock fronts of the planar impact, for comparison with
  disph.exact.hugoniot.

The contact is measured with the hydrostatic square's measures of the
work-precision report (:func:`disph.report.square_errors`).
"""
from __future__ import annotations

import numpy as np

from ..exact.stiffened import StiffenedRiemannSolver


def tube_solver(meta):
    """The StiffenedRiemannSolver of a stiffened_tube scene's metadata."""
    return StiffenedRiemannSolver(meta["rho_l"], meta["p_l"], 0.0, meta["rho_r"], meta["p_r"], 0.0,
                                  gamma=meta["gamma"], p_inf=meta["p_inf"])


def stiffened_tube_solution(x, t, meta):
    """(rho, v, p) of the periodic tube [-1, 1) with the high state in
    |x - centre| < half_width: the right-hand Riemann problem at
    centre + half_width sampled at |x - centre|, mirrored (v -> -v) for
    x < centre.  Valid until the waves of the two interfaces meet."""
    rs = tube_solver(meta)
    c = meta["centre"]
    d = np.abs(np.asarray(x, dtype=float) - c)
    rho, v, p = rs.sample(d, t, x0=meta["half_width"])
    sign = np.where(np.asarray(x) < c, -1.0, 1.0)
    return rho, sign * v, p


def _l1(value, ref, vol, sel=None):
    if sel is None:
        sel = np.ones(value.shape, dtype=bool)
    v = vol[sel]
    return float(np.sum(np.abs(value - ref)[sel] * v) / np.sum(v)) if v.size else float("nan")


def tube_errors(scene, state, t):
    """L1 errors (volume-weighted mean |f - f_exact|, V = m / rho with the
    formulation's own density, whole tube) of the density, velocity and
    pressure of a stiffened_tube run, and the star pressure: the mean P of
    the particles within the middle half of each star plateau (between the
    rarefaction tail and the shock), relative to p*."""
    meta = scene.metadata
    x = state["pos"][:, 0]
    rho, v, p = state["rho"], state["vel"][:, 0], state["p"]
    rho_e, v_e, p_e = stiffened_tube_solution(x, t, meta)
    vol = scene.mass / rho
    rs = tube_solver(meta)
    w = rs.wave_speeds()
    x0 = meta["half_width"]
    a, b = x0 + w["left_tail"] * t, x0 + w["right_head"] * t
    mid, half = 0.5 * (a + b), 0.25 * (b - a)
    d = np.abs(x - meta["centre"])
    star = np.abs(d - mid) < half
    p_star = float(np.mean(p[star])) if star.any() else float("nan")
    return ({"rho_l1": _l1(rho, rho_e, vol), "v_l1": _l1(v, v_e, vol), "p_l1": _l1(p, p_e, vol)},
            {"p_star": p_star, "p_star_exact": rs.star.p, "p_star_rel": p_star / rs.star.p - 1.0,
             "star_particles": int(star.sum()), "u_star_exact": rs.star.u})


def shock_position(x, rho, rho0, rho_s, side=1):
    """Position of the shock front on one side (side = +1: x > 0, -1:
    x < 0) of the planar symmetric impact: the outermost crossing of the
    mid density (rho0 + rho_s) / 2, linearly interpolated between the two
    particles that straddle it (particles sorted by x)."""
    x = np.asarray(x, dtype=float)
    rho = np.asarray(rho, dtype=float)
    sel = side * x > 0
    xs, rs = side * x[sel], rho[sel]
    o = np.argsort(xs)
    xs, rs = xs[o], rs[o]
    mid = 0.5 * (rho0 + rho_s)
    above = np.nonzero(rs >= mid)[0]
    if above.size == 0:
        return float("nan")
    k = above[-1]
    if k + 1 >= xs.size:
        return float(side * xs[k])
    f = (rs[k] - mid) / (rs[k] - rs[k + 1])
    return float(side * (xs[k] + f * (xs[k + 1] - xs[k])))


def impact_state(state, meta, t, h_min=None):
    """The shocked plateau of the planar impact at time t: mean density,
    pressure and u of the particles with |x| between 0.3 and 0.7 of the
    shock distance D t (clear of the contact, where the 'wall heating' of
    the initial impact sits, and of the smeared shock front), and the
    shock positions on both sides."""
    x = state["pos"][:, 0]
    D = meta["shock_speed_lab"]
    ax = np.abs(x)
    sel = (ax > 0.3 * D * t) & (ax < 0.7 * D * t)
    out = {"rho": float(np.mean(state["rho"][sel])), "p": float(np.mean(state["p"][sel])),
           "u": float(np.mean(state["u"][sel])), "v_abs": float(np.mean(np.abs(state["vel"][sel, 0]))),
           "plateau_particles": int(sel.sum())}
    for side, name in ((1, "x_shock_right"), (-1, "x_shock_left")):
        out[name] = shock_position(x, state["rho"], meta["rho0"], meta["rho_s"], side)
    return out


def impact_errors(samples, meta):
    """Relative errors of the shocked state against the Hugoniot from
    impact_state samples [(t, state_dict)], the last one for the plateau:
    rho, P, u (u - u0 against u_s - u0, the shock heating) and U_s from the
    least-squares slope of the shock distance (mean of both sides) against t,
    plus v_imp (U_s is relative to the unshocked material)."""
    t = np.array([s[0] for s in samples])
    xs = np.array([0.5 * (s[1]["x_shock_right"] - s[1]["x_shock_left"]) for s in samples])
    D = float(np.polyfit(t, xs, 1)[0]) if len(t) >= 2 else float("nan")
    last = samples[-1][1]
    u0 = meta["u0"]
    return ({"rho_rel": abs(last["rho"] / meta["rho_s"] - 1.0),
             "p_rel": abs(last["p"] / meta["p_s"] - 1.0),
             "u_rel": abs((last["u"] - u0) / (meta["u_s"] - u0) - 1.0),
             "us_rel": abs((D + meta["v_imp"]) / meta["U_s"] - 1.0)},
            {"rho": last["rho"], "p": last["p"], "u": last["u"], "U_s": D + meta["v_imp"],
             "shock_times": t.tolist(), "shock_distance": xs.tolist()})
