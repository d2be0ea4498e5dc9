"""Exact solution of the Riemann problem for the 1D Euler equations of an
ideal gas (Toro, "Riemann Solvers and Numerical Methods for Fluid Dynamics",
3rd ed., chapter 4).

The star-region pressure p* solves f(p) = f_L(p) + f_R(p) + (u_R - u_L) = 0
with the shock branch (p > p_K)

    f_K = (p - p_K) sqrt(A_K / (p + B_K)),  A_K = 2/((g+1) rho_K), B_K = (g-1)/(g+1) p_K

and the rarefaction branch (p <= p_K)

    f_K = 2 c_K/(g-1) [ (p/p_K)^((g-1)/(2g)) - 1 ],

found by Newton-Raphson from the two-rarefaction guess (Toro eq. 4.46), with a
bisection safeguard.  Vacuum generation (Toro 4.40 violated) is refused.

Usage::

    rs = RiemannSolver(rho_l=1, p_l=1, u_l=0, rho_r=0.125, p_r=0.1, u_r=0, gamma=1.4)
    rho, u, p = rs.sample(x, t, x0=0.0)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class StarState:
    p: float       # star-region pressure
    u: float       # star-region (contact) velocity
    rho_l: float   # density left of the contact
    rho_r: float   # density right of the contact
    iterations: int


class RiemannSolver:
    """Exact Riemann solver for left/right states (rho, u, p) and gamma."""

    def __init__(self, rho_l, p_l, u_l=0.0, rho_r=0.125, p_r=0.1, u_r=0.0, gamma=1.4,
                 tol=1e-12, max_iter=100):
        self.rho_l, self.p_l, self.u_l = float(rho_l), float(p_l), float(u_l)
        self.rho_r, self.p_r, self.u_r = float(rho_r), float(p_r), float(u_r)
        self.gamma = g = float(gamma)
        if min(self.rho_l, self.rho_r, self.p_l, self.p_r) <= 0:
            raise ValueError("densities and pressures must be > 0")
        if not g > 1:
            raise ValueError("gamma must be > 1")
        self.c_l = np.sqrt(g * self.p_l / self.rho_l)
        self.c_r = np.sqrt(g * self.p_r / self.rho_r)
        if 2.0 / (g - 1.0) * (self.c_l + self.c_r) <= self.u_r - self.u_l:
            raise ValueError("the initial states generate vacuum (Toro eq. 4.40)")
        self.star = self._solve(tol, max_iter)

    # -- pressure function ------------------------------------------------
    def _fk(self, p, rho_k, p_k, c_k):
        g = self.gamma
        if p > p_k:  # shock
            a = 2.0 / ((g + 1.0) * rho_k)
            b = (g - 1.0) / (g + 1.0) * p_k
            s = np.sqrt(a / (p + b))
            f = (p - p_k) * s
            df = s * (1.0 - 0.5 * (p - p_k) / (b + p))
        else:  # rarefaction
            pr = p / p_k
            f = 2.0 * c_k / (g - 1.0) * (pr ** ((g - 1.0) / (2.0 * g)) - 1.0)
            df = 1.0 / (rho_k * c_k) * pr ** (-(g + 1.0) / (2.0 * g))
        return f, df

    def pressure_function(self, p):
        """f(p) = f_L + f_R + du; its root is p*."""
        fl, _ = self._fk(p, self.rho_l, self.p_l, self.c_l)
        fr, _ = self._fk(p, self.rho_r, self.p_r, self.c_r)
        return fl + fr + (self.u_r - self.u_l)

    def _solve(self, tol, max_iter):
        g = self.gamma
        du = self.u_r - self.u_l
        # two-rarefaction guess (Toro 4.46), always positive when no vacuum
        z = (g - 1.0) / (2.0 * g)
        p = ((self.c_l + self.c_r - 0.5 * (g - 1.0) * du)
             / (self.c_l / self.p_l ** z + self.c_r / self.p_r ** z)) ** (1.0 / z)
        p = max(p, 1e-300)
        lo, hi = 0.0, None
        it = 0
        for it in range(1, max_iter + 1):
            fl, dfl = self._fk(p, self.rho_l, self.p_l, self.c_l)
            fr, dfr = self._fk(p, self.rho_r, self.p_r, self.c_r)
            f = fl + fr + du
            # f is monotonically increasing in p: keep a bracket
            if f > 0:
                hi = p if hi is None else min(hi, p)
            else:
                lo = max(lo, p)
            p_new = p - f / (dfl + dfr)
            if not (p_new > lo and (hi is None or p_new < hi)):
                p_new = 0.5 * (lo + (hi if hi is not None else 2.0 * p + 1.0))
            change = 2.0 * abs(p_new - p) / (p_new + p)
            p = p_new
            if change < tol:
                break
        else:
            raise RuntimeError("Riemann solver did not converge")
        fl, _ = self._fk(p, self.rho_l, self.p_l, self.c_l)
        fr, _ = self._fk(p, self.rho_r, self.p_r, self.c_r)
        u = 0.5 * (self.u_l + self.u_r) + 0.5 * (fr - fl)
        return StarState(p=p, u=u, rho_l=self._rho_star(p, self.rho_l, self.p_l),
                         rho_r=self._rho_star(p, self.rho_r, self.p_r), iterations=it)

    def _rho_star(self, p, rho_k, p_k):
        g = self.gamma
        if p > p_k:  # shock (Toro 4.50 / 4.57)
            r = p / p_k
            gg = (g - 1.0) / (g + 1.0)
            return rho_k * (r + gg) / (gg * r + 1.0)
        return rho_k * (p / p_k) ** (1.0 / g)  # isentropic (4.53 / 4.60)

    # -- wave speeds ------------------------------------------------------
    def wave_speeds(self):
        """Dict of the characteristic speeds: left wave head/tail (or shock
        speed for both), contact, right wave tail/head."""
        g = self.gamma
        s = self.star
        out = {"contact": s.u}
        if s.p > self.p_l:
            sl = self.u_l - self.c_l * np.sqrt((g + 1) / (2 * g) * s.p / self.p_l + (g - 1) / (2 * g))
            out.update(left_head=sl, left_tail=sl, left_shock=True)
        else:
            c_star = self.c_l * (s.p / self.p_l) ** ((g - 1) / (2 * g))
            out.update(left_head=self.u_l - self.c_l, left_tail=s.u - c_star, left_shock=False)
        if s.p > self.p_r:
            sr = self.u_r + self.c_r * np.sqrt((g + 1) / (2 * g) * s.p / self.p_r + (g - 1) / (2 * g))
            out.update(right_head=sr, right_tail=sr, right_shock=True)
        else:
            c_star = self.c_r * (s.p / self.p_r) ** ((g - 1) / (2 * g))
            out.update(right_head=self.u_r + self.c_r, right_tail=s.u + c_star, right_shock=False)
        return out

    # -- sampling ---------------------------------------------------------
    def sample_xi(self, xi):
        """(rho, u, p) at similarity coordinates xi = (x - x0)/t (arrays)."""
        xi = np.asarray(xi, dtype=float)
        g = self.gamma
        s = self.star
        w = self.wave_speeds()
        rho = np.empty_like(xi)
        u = np.empty_like(xi)
        p = np.empty_like(xi)
        left = xi <= s.u
        # ---- left of the contact
        if w["left_shock"]:
            m_out = left & (xi < w["left_head"])
            m_star = left & ~m_out
            m_fan = np.zeros_like(left)
        else:
            m_out = left & (xi < w["left_head"])
            m_fan = left & (xi >= w["left_head"]) & (xi < w["left_tail"])
            m_star = left & (xi >= w["left_tail"])
        rho[m_out], u[m_out], p[m_out] = self.rho_l, self.u_l, self.p_l
        rho[m_star], u[m_star], p[m_star] = s.rho_l, s.u, s.p
        if m_fan.any():  # Toro 4.56
            x = xi[m_fan]
            fac = 2.0 / (g + 1.0) + (g - 1.0) / ((g + 1.0) * self.c_l) * (self.u_l - x)
            rho[m_fan] = self.rho_l * fac ** (2.0 / (g - 1.0))
            u[m_fan] = 2.0 / (g + 1.0) * (self.c_l + 0.5 * (g - 1.0) * self.u_l + x)
            p[m_fan] = self.p_l * fac ** (2.0 * g / (g - 1.0))
        # ---- right of the contact
        right = ~left
        if w["right_shock"]:
            m_out = right & (xi > w["right_head"])
            m_star = right & ~m_out
            m_fan = np.zeros_like(right)
        else:
            m_out = right & (xi > w["right_head"])
            m_fan = right & (xi <= w["right_head"]) & (xi > w["right_tail"])
            m_star = right & (xi <= w["right_tail"])
        rho[m_out], u[m_out], p[m_out] = self.rho_r, self.u_r, self.p_r
        rho[m_star], u[m_star], p[m_star] = s.rho_r, s.u, s.p
        if m_fan.any():  # Toro 4.63
            x = xi[m_fan]
            fac = 2.0 / (g + 1.0) - (g - 1.0) / ((g + 1.0) * self.c_r) * (self.u_r - x)
            rho[m_fan] = self.rho_r * fac ** (2.0 / (g - 1.0))
            u[m_fan] = 2.0 / (g + 1.0) * (-self.c_r + 0.5 * (g - 1.0) * self.u_r + x)
            p[m_fan] = self.p_r * fac ** (2.0 * g / (g - 1.0))
        return rho, u, p

    def sample(self, x, t, x0=0.0):
        """(rho, u, p) at positions x (array) and time t > 0, interface at x0."""
        x = np.asarray(x, dtype=float)
        if t <= 0:
            left = x <= x0
            return (np.where(left, self.rho_l, self.rho_r), np.where(left, self.u_l, self.u_r),
                    np.where(left, self.p_l, self.p_r))
        return self.sample_xi((x - x0) / t)

    def internal_energy(self, rho, p):
        return p / ((self.gamma - 1.0) * rho)


def sod_tube_solution(x, t, scene_meta):
    """Exact (rho, v, p) for the periodic two-interface Sod tube of
    :func:`disph.scenes.sod_1d` / ``sod_3d``: the high state occupies
    |x - centre| < half_width, and each interface is an independent Riemann
    problem (valid until waves of the two interfaces meet)."""
    m = scene_meta
    rs = RiemannSolver(m["rho_l"], m["p_l"], 0.0, m["rho_r"], m["p_r"], 0.0, m["gamma"])
    x = np.asarray(x, dtype=float)
    c = m.get("centre", 0.0)
    hw = m["half_width"]
    d = x - c
    # right interface at +hw: high state on its left (the Riemann problem as given)
    rho_a, u_a, p_a = rs.sample(np.abs(d), t, x0=hw)
    # the left interface is the mirror image: velocity changes sign
    sign = np.where(d >= 0, 1.0, -1.0)
    return rho_a, sign * u_a, p_a
