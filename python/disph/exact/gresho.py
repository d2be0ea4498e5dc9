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

This module holds the exact profile; the scene is
:func:`disph.scenes.gresho_chan`::

    sc = disph.scenes.gresho_chan(n=64)
    ctx = sc.make_context(scheme="disph")
"""
from __future__ import annotations

import numpy as np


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
