"""Linear growth rate of the Rayleigh-Taylor interface mode of
disph.scenes.rayleigh_taylor: two uniform-density ideal-gas layers (rho_l
below, rho_h above y_i), P(y) = p0 - g rho (y - y_i), between rigid walls
at y = bottom and y = top, a mode of wavenumber k along x.

* :func:`incompressible` -- sharp interface, inviscid, incompressible:
      sigma^2 = g k (rho_h - rho_l) / (rho_h coth(k d_h) + rho_l coth(k d_l))
  (d_h, d_l the distances to the walls; -> A g k for k d >> 1).
* :func:`compressible` -- the same base state with adiabatic perturbations
  (gamma), the exact linear problem of the scene: per layer (rho0 uniform,
  P0' = -rho0 g), with perturbations ~ exp(i k x + sigma t),
      dv_y/dy = D - k^2 P1 / (sigma rho0),   D = div v = -(sigma P1 + v_y P0') / (gamma P0),
      dP1/dy  = -sigma rho0 v_y + g rho0 D / sigma,
  v_y = 0 at the walls, v_y and the Lagrangian pressure perturbation
  P1 + (v_y / sigma) P0' continuous at the interface.  Integrated with RK4
  from each wall to the interface; sigma is the largest root of the
  matching determinant (bisection).  For the scene's defaults (k = 4 pi,
  g = 0.5, rho 2 / 1, p0 = 2.5, gamma 1.4, walls 0.5 away) it gives
  sigma = 1.46190, 1.0 % above the incompressible 1.44720; with p0 = 1e4 it
  gives the incompressible value to 1e-6.
"""
from __future__ import annotations

import functools

import numpy as np


def incompressible(g=0.5, k=4 * np.pi, rho_h=2.0, rho_l=1.0, d_h=0.5, d_l=0.5):
    return float(np.sqrt(g * k * (rho_h - rho_l)
                         / (rho_h / np.tanh(k * d_h) + rho_l / np.tanh(k * d_l))))


def _shoot(sigma, y0, y1, rho, p_at, dp, k, g, gamma, steps):
    """(v_y, P1) at y1 from v_y = 0, P1 = 1 at the wall y0 (RK4), for an
    array of sigma at once."""

    def f(y, vy, p1):
        D = -(sigma * p1 + vy * dp) / (gamma * p_at(y))
        return D - k * k * p1 / (sigma * rho), -sigma * rho * vy + g * rho * D / sigma

    h = (y1 - y0) / steps
    y = y0
    vy, p1 = np.zeros_like(sigma), np.ones_like(sigma)
    for _ in range(steps):
        a1, b1 = f(y, vy, p1)
        a2, b2 = f(y + 0.5 * h, vy + 0.5 * h * a1, p1 + 0.5 * h * b1)
        a3, b3 = f(y + 0.5 * h, vy + 0.5 * h * a2, p1 + 0.5 * h * b2)
        a4, b4 = f(y + h, vy + h * a3, p1 + h * b3)
        vy = vy + h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
        p1 = p1 + h / 6.0 * (b1 + 2 * b2 + 2 * b3 + b4)
        y += h
    return vy, p1


def _mismatch(sigma, k, g, rho_h, rho_l, p0, gamma, y_i, bottom, top, steps):
    pl = lambda y: p0 - g * rho_l * (y - y_i)
    ph = lambda y: p0 - g * rho_h * (y - y_i)
    vb, pb = _shoot(sigma, bottom, y_i, rho_l, pl, -g * rho_l, k, g, gamma, steps)
    vt, pt = _shoot(sigma, top, y_i, rho_h, ph, -g * rho_h, k, g, gamma, steps)
    lb = pb + vb / sigma * (-g * rho_l)
    lt = pt + vt / sigma * (-g * rho_h)
    return vb * lt - vt * lb


@functools.lru_cache(maxsize=64)
def compressible(g=0.5, k=4 * np.pi, rho_h=2.0, rho_l=1.0, p0=2.5, gamma=1.4, y_i=0.5,
                 bottom=0.0, top=1.0, steps=200):
    """The largest growth rate of the compressible problem (module docstring);
    NaN if the matching determinant has no root in [0.2, 3] x the
    incompressible rate."""
    s0 = incompressible(g, k, rho_h, rho_l, top - y_i, y_i - bottom)
    args = (k, g, rho_h, rho_l, p0, gamma, y_i, bottom, top, steps)
    grid = np.linspace(3.0 * s0, 0.2 * s0, 141)
    for _ in range(7):  # 141 points, then 33 per round: 2.8 s0 / 140 / 32^6 < 1e-10 s0
        vals = _mismatch(grid, *args)
        change = np.flatnonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))
        if change.size == 0:
            return float("nan")
        j = change[0]  # the largest root: the grid runs downwards
        grid = np.linspace(grid[j], grid[j + 1], 33)
    return float(0.5 * (grid[0] + grid[-1]))
