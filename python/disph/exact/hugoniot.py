"""Rankine-Hugoniot shock states for a general EOS P(rho, u), and the planar
symmetric impact of two identical slabs (reference solutions for SPH impact
tests, independent of the C library).

A steady shock runs at speed U_s (relative to the unshocked material) into
material at rest with (rho0, u0, P0); behind it the material moves with the
particle velocity u_p.  Mass, momentum and energy conservation:

    rho0 U_s = rho_s (U_s - u_p)
    P_s - P0 = rho0 U_s u_p
    u_s - u0 = (P_s + P0)/2 (1/rho0 - 1/rho_s)

closed by P_s = P_EOS(rho_s, u_s).  With the compression x = 1 - rho0/rho_s
in (0, 1) the first three give U_s = u_p/x, P_s = P0 + rho0 u_p^2/x and
u_s = u0 + u_p^2/2 + P0 x/rho0, and x is the root of

    F(x) = P_EOS(rho0/(1 - x), u_s(x)) - P_s(x),

F -> -inf as x -> 0+ (the Rayleigh-line pressure diverges).  The root is
bracketed by scanning x upwards and refined by a safeguarded secant
(Illinois) iteration to machine precision; the *first* sign change (weakest
compression) is taken.  Numpy only.

Symmetric impact: two identical slabs moving at +v_imp and -v_imp meet; by
symmetry the shocked material is at rest, so in the frame of either unshocked
slab u_p = v_imp, and the two shocks move away from the contact at
U_s - v_imp in the collision frame.

Published Hugoniot for comparison (:data:`GRANITE_US_UP`): a linear fit
U_s = C + S u_p.  The values used, C = 3.68 km/s, S = 1.24, rho0 = 2630
kg/m^3, are those commonly quoted from Melosh (1989) Table AII.2 for granite
(from shock data on Westerly-type granite); they could not be checked
against a copy of the table when this module was written, so treat them as
indicative.  Tillotson granite is not fitted to them: its bulk sound speed
sqrt(A/rho0) = 2.59 km/s is below C.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .eos_ref import Tillotson, TillotsonMaterial

__all__ = ["HugoniotState", "hugoniot", "hugoniot_residuals", "hugoniot_curve",
           "tillotson_hugoniot", "tillotson_hugoniot_curve", "symmetric_impact",
           "linear_us_up_state", "GRANITE_US_UP"]

_EPS = np.finfo(np.float64).eps


class HugoniotState(NamedTuple):
    """Shocked state: density, pressure, specific internal energy, and shock
    speed relative to the unshocked material."""

    rho: float
    p: float
    u: float
    U_s: float


def _pressure_callable(eos_p):
    if callable(eos_p):
        return eos_p
    if hasattr(eos_p, "pressure"):
        return eos_p.pressure
    raise TypeError("eos_p must be a callable P(rho, u) or have a .pressure(rho, u) method")


def _state_at(x, rho0, u0, p0, u_p):
    rho = rho0 / (1.0 - x)
    p = p0 + rho0 * u_p * u_p / x
    u = u0 + 0.5 * u_p * u_p + p0 * x / rho0
    return rho, p, u


def _residual(P, x, rho0, u0, p0, u_p):
    rho, p, u = _state_at(x, rho0, u0, p0, u_p)
    return float(P(rho, u)) - p


def hugoniot(eos_p, rho0, u0, p0, u_p, x_max=1.0 - 1e-12):
    """Shocked state for particle velocity u_p > 0 into (rho0, u0, p0).

    eos_p: callable P(rho, u) (or an object with ``.pressure``).  p0 should
    equal eos_p(rho0, u0) for a state in equilibrium (not enforced).
    Returns :class:`HugoniotState` (rho_s, P_s, u_s, U_s).
    """
    P = _pressure_callable(eos_p)
    rho0, u0, p0, u_p = float(rho0), float(u0), float(p0), float(u_p)
    if not rho0 > 0:
        raise ValueError("rho0 must be > 0")
    if not u_p > 0:
        raise ValueError("u_p must be > 0 (a compressive shock)")
    # scan for the first sign change of F, from weak to strong compression
    grid = np.unique(np.concatenate([np.logspace(-15, -1, 57), np.linspace(0.1, x_max, 400)]))
    f_prev, x_prev = None, None
    bracket = None
    for x in grid:
        f = _residual(P, x, rho0, u0, p0, u_p)
        if not np.isfinite(f):
            continue
        if f_prev is not None and f_prev < 0.0 <= f:
            bracket = (x_prev, f_prev, x, f)
            break
        x_prev, f_prev = x, f
    if bracket is None:
        raise ValueError("no Hugoniot state found for u_p = %g (F never changes sign on "
                         "0 < x < %g)" % (u_p, x_max))
    a, fa, b, fb = bracket
    if fb == 0.0:
        x = b
    else:
        # Illinois (modified regula falsi): always bracketed, superlinear
        side = 0
        x = b
        for _ in range(200):
            x = b - fb * (b - a) / (fb - fa)
            if not (min(a, b) < x < max(a, b)):
                x = 0.5 * (a + b)
            fx = _residual(P, x, rho0, u0, p0, u_p)
            if fx == 0.0 or abs(b - a) <= 4.0 * _EPS * max(abs(a), abs(b)):
                break
            if (fx > 0.0) == (fb > 0.0):
                b, fb = x, fx
                if side == -1:
                    fa *= 0.5
                side = -1
            else:
                a, fa = x, fx
                if side == 1:
                    fb *= 0.5
                side = 1
        else:
            raise RuntimeError("Hugoniot iteration did not converge")
    rho, p, u = _state_at(x, rho0, u0, p0, u_p)
    return HugoniotState(rho=float(rho), p=float(p), u=float(u), U_s=float(u_p / x))


def hugoniot_residuals(eos_p, rho0, u0, p0, u_p, state):
    """Relative residuals of the four equations at `state` (a HugoniotState):
    mass, momentum, energy (each scaled by its largest term) and the EOS."""
    P = _pressure_callable(eos_p)
    rho, p, u, U = state
    mass = (rho0 * U - rho * (U - u_p)) / (rho0 * U)
    mom = (p - p0 - rho0 * U * u_p) / max(abs(p), abs(p0), rho0 * U * u_p)
    de = 0.5 * (p + p0) * (1.0 / rho0 - 1.0 / rho)
    energy = (u - u0 - de) / max(abs(u), abs(u0), abs(de))
    eos = (float(P(rho, u)) - p) / max(abs(p), abs(p0))
    return {"mass": mass, "momentum": mom, "energy": energy, "eos": eos}


def hugoniot_curve(eos_p, rho0, u0, p0, u_p_values):
    """The Hugoniot sampled at particle velocities u_p_values: dict of arrays
    u_p, rho, p, u, U_s (plot p against rho for the P(rho) Hugoniot)."""
    ups = np.atleast_1d(np.asarray(u_p_values, dtype=np.float64))
    states = [hugoniot(eos_p, rho0, u0, p0, up) for up in ups]
    out = {"u_p": ups}
    for k in HugoniotState._fields:
        out[k] = np.array([getattr(s, k) for s in states])
    return out


def symmetric_impact(eos_p, rho0, u0, p0, v_imp):
    """Planar symmetric impact of identical slabs at +-v_imp (relative speed
    2 v_imp): (state, D) with the shocked state (at rest in the collision
    frame) and D = U_s - v_imp, the speed of each shock away from the
    contact in the collision frame."""
    s = hugoniot(eos_p, rho0, u0, p0, v_imp)
    return s, s.U_s - float(v_imp)


def _tillotson(material):
    if isinstance(material, Tillotson):
        return material
    if isinstance(material, (str, TillotsonMaterial)):
        return Tillotson(material)
    raise TypeError("material must be a name, a TillotsonMaterial or a Tillotson")


def tillotson_hugoniot(material, v_imp, u0=0.0):
    """Symmetric impact of two slabs of a Tillotson material (name or
    parameters) at +-v_imp, initially at rho0 and u0 (P0 = P(rho0, u0), which
    is 0 for u0 = 0).  Returns (rho_s, P_s, u_s, U_s) as a HugoniotState;
    U_s is relative to the unshocked material."""
    eos = _tillotson(material)
    rho0 = eos.mat.rho0
    p0 = float(eos.pressure(rho0, u0))
    return hugoniot(eos.pressure, rho0, u0, p0, v_imp)


def tillotson_hugoniot_curve(material, u_p_values, u0=0.0):
    """:func:`hugoniot_curve` for a Tillotson material from (rho0, u0)."""
    eos = _tillotson(material)
    rho0 = eos.mat.rho0
    return hugoniot_curve(eos.pressure, rho0, u0, float(eos.pressure(rho0, u0)), u_p_values)


#: Linear U_s-u_p fit for granite (SI), Melosh (1989) Table AII.2 as commonly
#: quoted -- not verified against the table here, see the module docstring.
GRANITE_US_UP = {"rho0": 2630.0, "C": 3680.0, "S": 1.24,
                 "source": "Melosh (1989) Table AII.2 (as commonly quoted; unverified here)"}


def linear_us_up_state(rho0, C, S, u_p, p0=0.0):
    """Shocked state on a linear Hugoniot U_s = C + S u_p from rest at
    (rho0, p0): (rho_s, P_s, u_s - u0, U_s)."""
    U = C + S * u_p
    rho = rho0 * U / (U - u_p)
    p = p0 + rho0 * U * u_p
    du = 0.5 * (p + p0) * (1.0 / rho0 - 1.0 / rho)
    return HugoniotState(rho=rho, p=p, u=du, U_s=U)
