"""Sedov-Taylor point explosion in a uniform medium: the similarity solution.

Spherical (D = 3), uniform ambient density rho1, zero ambient pressure,
energy E released at r = 0, t = 0.  Shock radius

    R(t) = xi0 (E t^2 / rho1)^(1/5).

The profiles use Sedov's closed-form parametric solution (Landau & Lifshitz,
Fluid Mechanics, section 106; Kamm & Timmes 2007, "On efficient generation of
numerically robust Sedov solutions", the omega = 0 standard case).  With
v = (2r/5t) V,  c^2 = (4r^2/25t^2) Z  and  rho = rho1 G, the parameter V runs
from 2/(gamma+1) (the shock, xi = r/R = 1) to 1/gamma (the centre):

    xi^5 = [(g+1)/2 V]^-2 [(g+1)/(7-g) (5-(3g-1)V)]^nu1 [(g+1)/(g-1) (gV-1)]^nu2
    G    = (g+1)/(g-1) [(g+1)/(g-1)(gV-1)]^nu3 [(g+1)/(7-g)(5-(3g-1)V)]^nu4
                       [(g+1)/(g-1)(1-V)]^nu5
    Z    = g (g-1) (1-V) V^2 / (2 (gV-1))

    nu1 = -(13g^2 - 7g + 12)/((3g-1)(2g+1)), nu2 = 5(g-1)/(2g+1),
    nu3 = 3/(2g+1), nu4 = -nu1/(2-g), nu5 = -2/(2-g).

xi0 follows from energy conservation (the energy integral equals E):

    1 = (16 pi / 25) xi0^5 Int_0^1 G [V^2/2 + Z/(g(g-1))] xi^4 dxi.

(gamma < 2; 7 - gamma > 0.)  xi0 = 1.15167 for gamma = 5/3, 1.03275 for 1.4.
"""
from __future__ import annotations

import numpy as np


def _exponents(g):
    nu1 = -(13 * g * g - 7 * g + 12) / ((3 * g - 1) * (2 * g + 1))
    nu2 = 5 * (g - 1) / (2 * g + 1)
    nu3 = 3 / (2 * g + 1)
    nu4 = -nu1 / (2 - g)
    nu5 = -2 / (2 - g)
    return nu1, nu2, nu3, nu4, nu5


def parametric(V, gamma):
    """(xi, G, Z, V) on the parameter V in (1/gamma, 2/(gamma+1)]."""
    g = float(gamma)
    if not 1 < g < 2:
        raise ValueError("this closed form needs 1 < gamma < 2")
    V = np.asarray(V, dtype=float)
    nu1, nu2, nu3, nu4, nu5 = _exponents(g)
    a = (g + 1) / 2 * V
    b = (g + 1) / (7 - g) * (5 - (3 * g - 1) * V)
    c = (g + 1) / (g - 1) * (g * V - 1)
    d = (g + 1) / (g - 1) * (1 - V)
    with np.errstate(divide="ignore", invalid="ignore"):
        xi = (a ** -2 * b ** nu1 * c ** nu2) ** 0.2
        G = (g + 1) / (g - 1) * c ** nu3 * b ** nu4 * d ** nu5
        Z = g * (g - 1) * (1 - V) * V * V / (2 * (g * V - 1))
    return xi, G, Z, V


def _v_grid(gamma, n):
    """V from near the centre (gV - 1 = 1e-14, xi ~ 1e-2) to the shock.
    xi -> 0 only as (gV-1)^(nu2/5), so the grid is logarithmic in gV - 1
    (plus a uniform part to resolve the region behind the shock)."""
    g = float(gamma)
    w1 = (g - 1.0) / (g + 1.0)  # g V - 1 at the shock
    w = np.unique(np.concatenate([np.geomspace(1e-14, w1, n), np.linspace(0.0, w1, n)[1:]]))
    return (1.0 + w) / g

def energy_integral(gamma, n=200001):
    """I = Int_0^1 G [V^2/2 + Z/(g(g-1))] xi^4 dxi (dimensionless)."""
    g = float(gamma)
    xi, G, Z, V = parametric(_v_grid(g, n), g)
    f = G * (0.5 * V * V + Z / (g * (g - 1))) * xi ** 4
    order = np.argsort(xi)
    xi, f = xi[order], f[order]
    xi = np.concatenate([[0.0], xi])
    f = np.concatenate([[0.0], f])
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(xi)))


def xi0(gamma):
    """The dimensionless shock-radius constant of R = xi0 (E t^2/rho)^(1/5)."""
    return (25.0 / (16.0 * np.pi * energy_integral(gamma))) ** 0.2


def shock_radius(t, E=1.0, rho=1.0, gamma=5.0 / 3.0):
    return xi0(gamma) * (E * np.asarray(t, dtype=float) ** 2 / rho) ** 0.2


def shock_speed(t, E=1.0, rho=1.0, gamma=5.0 / 3.0):
    return 0.4 * shock_radius(t, E, rho, gamma) / t


def post_shock(t, E=1.0, rho=1.0, gamma=5.0 / 3.0):
    """Strong-shock (Rankine-Hugoniot) state just behind the shock:
    rho2 = rho (g+1)/(g-1), v2 = 2 D/(g+1), P2 = 2 rho D^2/(g+1)."""
    D = shock_speed(t, E, rho, gamma)
    g = gamma
    return {"rho": rho * (g + 1) / (g - 1), "v": 2 * D / (g + 1), "p": 2 * rho * D * D / (g + 1),
            "R": shock_radius(t, E, rho, gamma), "D": D}


class SedovSolution:
    """Radial profiles at time t: ``rho, v, p, u = sol(r)``."""

    def __init__(self, t, E=1.0, rho=1.0, gamma=5.0 / 3.0, n=20001, p_ambient=0.0):
        self.t, self.E, self.rho1, self.gamma = float(t), float(E), float(rho), float(gamma)
        self.p_ambient = p_ambient
        self.xi0 = xi0(gamma)
        self.R = self.xi0 * (E * t * t / rho) ** 0.2
        xi, G, Z, V = parametric(_v_grid(gamma, n), gamma)
        order = np.argsort(xi)
        xi, G, Z, V = xi[order], G[order], Z[order], V[order]
        # interpolate the finite combinations (Z alone diverges at the centre)
        self._xi = np.concatenate([[0.0], xi])
        self._G = np.concatenate([[0.0], G])
        self._vfac = np.concatenate([[0.0], xi * V])
        pf = G * Z * xi * xi
        self._pfac = np.concatenate([[pf[0]], pf])

    def __call__(self, r):
        """(rho, v, p, u) at radii r (arrays)."""
        r = np.asarray(r, dtype=float)
        g, t, R = self.gamma, self.t, self.R
        xi = r / R
        inside = xi < 1.0
        xs = np.clip(xi, 0.0, 1.0)
        rho = np.where(inside, self.rho1 * np.interp(xs, self._xi, self._G), self.rho1)
        v = np.where(inside, 2 * R / (5 * t) * np.interp(xs, self._xi, self._vfac), 0.0)
        p = np.where(inside, self.rho1 * 4 * R * R / (25 * t * t) * np.interp(xs, self._xi, self._pfac) / g,
                     self.p_ambient)
        with np.errstate(divide="ignore", invalid="ignore"):
            u = p / ((g - 1) * rho)
        return rho, v, p, u

    def energy(self, n=200001):
        """Int (1/2 rho v^2 + P/(g-1)) 4 pi r^2 dr over the blast (should be E)."""
        r = np.linspace(0, self.R * (1 - 1e-12), n)
        rho, v, p, _ = self(r)
        f = (0.5 * rho * v * v + p / (self.gamma - 1)) * 4 * np.pi * r * r
        return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(r)))
