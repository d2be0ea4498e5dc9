"""Gresho-Chan vortex (Gresho & Chan 1990; Liska & Wendroff 2003; Springel
2010, MNRAS 401, 791, section 5.2): a steady, rotating 2D flow whose
centrifugal force is balanced exactly by the pressure gradient, so the exact
answer at every time is the initial state.

Uniform density rho = 1, azimuthal velocity (r = distance from the centre)

    v_phi(r) = 5 r          r < 0.2
             = 2 - 5 r      0.2 <= r < 0.4
             = 0            r >= 0.4

and pressure (dP/dr = rho v_phi^2 / r, continuous, P = p0 at the centre)

    P(r) = p0 + 12.5 r^2                              r < 0.2
         = p0 + 4 + 12.5 r^2 - 20 r + 4 ln(5 r)       0.2 <= r < 0.4
         = p0 - 2 + 4 ln 2                            r >= 0.4

with p0 = 5 (Gresho & Chan's value; Mach number of the peak velocity 1 at
r = 0.2 is then ~0.35 for gamma = 5/3).

The scene follows :mod:`disph.scenes`: equal-mass particles on a square
lattice, u = P / ((gamma - 1) rho), the formulation chosen when it is run::

    sc = disph.gresho.gresho_chan(n=64)
    ctx = sc.make_context(scheme="disph")
"""
from __future__ import annotations

import numpy as np

from .scenes import Scene, _h_from_density, _vec, lattice


def gresho_velocity(r):
    """Exact azimuthal velocity v_phi(r) (steady)."""
    r = np.asarray(r, dtype=float)
    return np.where(r < 0.2, 5.0 * r, np.where(r < 0.4, 2.0 - 5.0 * r, 0.0))


def gresho_pressure(r, p0=5.0):
    """Exact pressure P(r) (steady), P(0) = p0."""
    r = np.asarray(r, dtype=float)
    with np.errstate(divide="ignore"):
        mid = p0 + 4.0 + 12.5 * r * r - 20.0 * r + 4.0 * np.log(np.maximum(5.0 * r, 1e-300))
    return np.where(r < 0.2, p0 + 12.5 * r * r,
                    np.where(r < 0.4, mid, p0 - 2.0 + 4.0 * np.log(2.0)))


def polar(pos, vel, centre=(0.0, 0.0)):
    """(r, v_phi, v_r) of 2D particles about a centre."""
    d = np.asarray(pos, dtype=float)[:, :2] - np.asarray(centre, dtype=float)[:2]
    v = np.asarray(vel, dtype=float)[:, :2]
    r = np.hypot(d[:, 0], d[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        er = d / r[:, None]
    er = np.where(r[:, None] > 0, er, 0.0)
    v_r = np.sum(v * er, axis=1)
    v_phi = v[:, 1] * er[:, 0] - v[:, 0] * er[:, 1]
    return r, v_phi, v_r


def gresho_chan(n=64, rho=1.0, p0=5.0, gamma=5.0 / 3.0, t_end=1.0):
    """2D Gresho-Chan vortex: periodic box [-0.5, 0.5)^2, vortex at the
    origin, uniform density rho (1), v_phi and P as in the module docstring
    (P = p0 = 5 at the centre, 3 + 4 ln 2 outside r = 0.4), gamma = 5/3.
    n x n square lattice (n particles per unit length), equal masses.  The
    exact solution is the initial state at all times."""
    n = max(8, int(n))
    pos = lattice((-0.5, -0.5), (0.5, 0.5), (n, n))
    N = pos.shape[0]
    m = rho / (n * n)
    r = np.hypot(pos[:, 0], pos[:, 1])
    vphi = gresho_velocity(r)
    vel = _vec(N)
    with np.errstate(invalid="ignore", divide="ignore"):
        vel[:, 0] = np.where(r > 0, -vphi * pos[:, 1] / r, 0.0)
        vel[:, 1] = np.where(r > 0, vphi * pos[:, 0] / r, 0.0)
    p = gresho_pressure(r, p0)
    u = p / ((gamma - 1.0) * rho)
    h = _h_from_density(np.full(N, n * n, dtype=float), 2)
    c_peak = np.sqrt(gamma * gresho_pressure(0.2, p0) / rho)
    meta = dict(rho=rho, p0=p0, gamma=gamma, centre=(0.0, 0.0), v_peak=1.0, r_peak=0.2,
                mach_peak=float(1.0 / c_peak), orbit_time_peak=float(2 * np.pi * 0.2),
                reference="gresho")
    return Scene(
        name="gresho", rho0=np.full(N, rho), dim=2, pos=pos, vel=vel, mass=np.full(N, m), u=u, h=h,
        params={"gamma": gamma}, t_end=t_end,
        box=(np.array([-0.5, -0.5, 0.0]), np.array([0.5, 0.5, 1.0])), periodic=(True, True, False),
        outputs=(t_end / 2,), metadata=meta,
        description="2D Gresho-Chan vortex, rho = %g, P(0) = %g, peak v_phi = 1 at r = 0.2" % (rho, p0))
