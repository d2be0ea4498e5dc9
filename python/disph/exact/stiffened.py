"""Exact solution of the Riemann problem for the 1D Euler equations with the
stiffened-gas EOS

    p = (gamma - 1) rho e - gamma p_inf,   c^2 = gamma (p + p_inf)/rho,

(e includes the p_inf/rho term: rho e = (p + gamma p_inf)/(gamma - 1); see
:mod:`disph.exact.eos_ref`).  In the shifted pressure pbar = p + p_inf the EOS is
pbar = (gamma - 1) rho (e - p_inf/rho), and since only pressure *differences*
and pbar enter the wave relations, the ideal-gas solution of Toro ch. 4 holds
with p replaced by pbar everywhere except in p - p_K (= pbar - pbar_K)
(Ivings, Causon & Toro 1998; Toro 2009 sec. 4 and the stiffened-gas remarks
of Saurel & Abgrall 1999):

    shock (pbar > pbar_K):  f_K = (pbar - pbar_K) sqrt(A_K/(pbar + B_K)),
                            A_K = 2/((g+1) rho_K),  B_K = (g-1)/(g+1) pbar_K
    rarefaction:            f_K = 2 c_K/(g-1) [ (pbar/pbar_K)^((g-1)/(2g)) - 1 ]

p* solves f_L + f_R + (u_R - u_L) = 0; star densities from the shock
adiabat rho*/rho_K = (r + G)/(G r + 1), r = pbar*/pbar_K, G = (g-1)/(g+1),
or the isentrope rho*/rho_K = r^(1/g); fans from the Riemann invariants.

This module is written independently of :mod:`disph.exact` (different
iteration: bracketed Newton on pbar from the PVRS guess, wave speeds from the
mass fluxes) so that the p_inf = 0 comparison with it is a real check.

Refused with ValueError: rho <= 0, p + p_inf <= 0, gamma <= 1, p_inf < 0,
and data that would create vacuum / cavitation (pbar -> 0, i.e. p -> -p_inf):
2/(g-1) (c_L + c_R) <= u_R - u_L.

Water shock tube (:func:`water_shock_tube`), Saurel & Abgrall (1999) water
gamma = 4.4, p_inf = 6e8 Pa; both sides rho = 1000 kg/m^3 at rest,
p_L = 1e9 Pa, p_R = 1e5 Pa: a left rarefaction, a contact (density jump) and
a right shock.  Scaled (the default) with rho_ref = 1000 kg/m^3,
p_ref = p_inf = 6e8 Pa, v_ref = sqrt(p_ref/rho_ref) = 774.6 m/s,
e_ref = v_ref^2 = 6e5 J/kg:

    rho_L = rho_R = 1, u = 0, p_L = 5/3, p_R = 1/6000, gamma = 4.4, p_inf = 1
    e_L = (5/3 + 4.4)/3.4 = 1.78431,  e_R = (1/6000 + 4.4)/3.4 = 1.29417

Star state (scaled): p* = 0.7596003, u* = 0.2989988, rho*_L = 0.90983961,
rho*_R = 1.1334266 (table with SI values and wave speeds in
:func:`water_shock_tube`; checked in the tests).

Usage::

    rs = StiffenedRiemannSolver(1, 5/3, 0, 1, 1/6000, 0, gamma=4.4, p_inf=1)
    rho, u, p = rs.sample(x, t, x0=0.0)
    e = rs.internal_energy(rho, p)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .eos_ref import StiffenedGas

__all__ = ["StiffenedRiemannSolver", "StiffenedStarState", "water_shock_tube", "WATER_SCALES"]


@dataclass
class StiffenedStarState:
    p: float       # star-region pressure (p, not p + p_inf)
    u: float       # contact velocity
    rho_l: float   # density left of the contact
    rho_r: float   # density right of the contact
    iterations: int


class StiffenedRiemannSolver:
    """Exact Riemann solver for a stiffened gas (gamma, p_inf); p_inf = 0 is
    the ideal gas."""

    def __init__(self, rho_l, p_l, u_l, rho_r, p_r, u_r, gamma, p_inf=0.0,
                 tol=1e-15, max_iter=200):
        self.rho_l, self.p_l, self.u_l = float(rho_l), float(p_l), float(u_l)
        self.rho_r, self.p_r, self.u_r = float(rho_r), float(p_r), float(u_r)
        self.gamma = g = float(gamma)
        self.p_inf = float(p_inf)
        if not g > 1.0:
            raise ValueError("gamma must be > 1 (got %r)" % gamma)
        if not self.p_inf >= 0.0:
            raise ValueError("p_inf must be >= 0 (got %r)" % p_inf)
        if not (self.rho_l > 0 and self.rho_r > 0):
            raise ValueError("densities must be > 0 (got %r, %r)" % (rho_l, rho_r))
        self.pb_l = self.p_l + self.p_inf
        self.pb_r = self.p_r + self.p_inf
        if not (self.pb_l > 0 and self.pb_r > 0):
            raise ValueError("p + p_inf must be > 0 on both sides (got %r, %r): the "
                             "stiffened gas cannot be under tension beyond -p_inf"
                             % (self.pb_l, self.pb_r))
        self.eos = StiffenedGas(g, self.p_inf)
        self.c_l = float(np.sqrt(g * self.pb_l / self.rho_l))
        self.c_r = float(np.sqrt(g * self.pb_r / self.rho_r))
        if 2.0 / (g - 1.0) * (self.c_l + self.c_r) <= self.u_r - self.u_l:
            raise ValueError("the initial states generate vacuum / cavitation "
                             "(p + p_inf -> 0): 2/(gamma-1) (c_L + c_R) <= u_R - u_L")
        self.star = self._solve(tol, max_iter)

    # -- wave curves in pbar ------------------------------------------------
    def _curve(self, pb, rho_k, pb_k, c_k):
        """f_K(pbar) and its derivative."""
        g = self.gamma
        if pb > pb_k:
            a_k = 2.0 / ((g + 1.0) * rho_k)
            b_k = (g - 1.0) / (g + 1.0) * pb_k
            root = np.sqrt(a_k / (pb + b_k))
            return (pb - pb_k) * root, root * (1.0 - 0.5 * (pb - pb_k) / (pb + b_k))
        z = (g - 1.0) / (2.0 * g)
        ratio = pb / pb_k
        return (2.0 * c_k / (g - 1.0) * (ratio ** z - 1.0),
                ratio ** (-(g + 1.0) / (2.0 * g)) / (rho_k * c_k))

    def _f(self, pb):
        fl, dl = self._curve(pb, self.rho_l, self.pb_l, self.c_l)
        fr, dr = self._curve(pb, self.rho_r, self.pb_r, self.c_r)
        return fl + fr + (self.u_r - self.u_l), dl + dr, fl, fr

    def pressure_function(self, p):
        """f(p) = f_L + f_R + (u_R - u_L) at the star pressure p; its root is p*."""
        return self._f(float(p) + self.p_inf)[0]

    def _solve(self, tol, max_iter):
        # bracket [lo, hi] in pbar: f(0+) < 0 (no vacuum); grow hi until f > 0
        lo = 0.0
        hi = max(self.pb_l, self.pb_r)
        while self._f(hi)[0] <= 0.0:
            lo, hi = hi, 2.0 * hi
        # PVRS guess (Toro eq. 9.28, in pbar), clipped into the bracket
        guess = 0.5 * (self.pb_l + self.pb_r) - 0.125 * (self.u_r - self.u_l) \
            * (self.rho_l + self.rho_r) * (self.c_l + self.c_r)
        pb = guess if lo < guess < hi else 0.5 * (lo + hi)
        for it in range(1, max_iter + 1):
            f, df, _, _ = self._f(pb)
            if f == 0.0:
                break
            if f > 0.0:
                hi = pb
            else:
                lo = pb
            step = pb - f / df
            new = step if lo < step < hi else 0.5 * (lo + hi)
            if abs(new - pb) <= tol * new or hi - lo <= tol * hi:
                pb = new
                break
            pb = new
        else:
            raise RuntimeError("stiffened Riemann solver did not converge")
        _, _, fl, fr = self._f(pb)
        u = 0.5 * (self.u_l + self.u_r) + 0.5 * (fr - fl)
        return StiffenedStarState(p=pb - self.p_inf, u=u,
                                  rho_l=self._rho_star(pb, self.rho_l, self.pb_l),
                                  rho_r=self._rho_star(pb, self.rho_r, self.pb_r),
                                  iterations=it)

    def _rho_star(self, pb, rho_k, pb_k):
        g = self.gamma
        r = pb / pb_k
        if pb > pb_k:
            G = (g - 1.0) / (g + 1.0)
            return rho_k * (r + G) / (G * r + 1.0)
        return rho_k * r ** (1.0 / g)

    # -- wave speeds ----------------------------------------------------------
    def _mass_flux(self, pb, rho_k, pb_k):
        """Shock mass flux Q_K = sqrt((pbar* + B_K)/A_K)."""
        g = self.gamma
        return np.sqrt(0.5 * rho_k * ((g + 1.0) * pb + (g - 1.0) * pb_k))

    def wave_speeds(self):
        """Dict like :meth:`disph.exact.RiemannSolver.wave_speeds`: left/right
        head and tail (equal for a shock), the contact, and *_shock flags."""
        g = self.gamma
        s = self.star
        pb = s.p + self.p_inf
        out = {"contact": s.u}
        if pb > self.pb_l:
            sl = self.u_l - self._mass_flux(pb, self.rho_l, self.pb_l) / self.rho_l
            out.update(left_head=sl, left_tail=sl, left_shock=True)
        else:
            cs = self.c_l * (pb / self.pb_l) ** ((g - 1.0) / (2.0 * g))
            out.update(left_head=self.u_l - self.c_l, left_tail=s.u - cs, left_shock=False)
        if pb > self.pb_r:
            sr = self.u_r + self._mass_flux(pb, self.rho_r, self.pb_r) / self.rho_r
            out.update(right_head=sr, right_tail=sr, right_shock=True)
        else:
            cs = self.c_r * (pb / self.pb_r) ** ((g - 1.0) / (2.0 * g))
            out.update(right_head=self.u_r + self.c_r, right_tail=s.u + cs, right_shock=False)
        return out

    # -- sampling -------------------------------------------------------------
    def sample_xi(self, xi):
        """(rho, u, p) at similarity coordinates xi = (x - x0)/t."""
        xi = np.asarray(xi, dtype=np.float64)
        g = self.gamma
        s = self.star
        w = self.wave_speeds()
        rho = np.empty_like(xi)
        u = np.empty_like(xi)
        p = np.empty_like(xi)
        gm = (g - 1.0) / (g + 1.0)

        left = xi <= s.u
        out_l = left & (xi < w["left_head"])
        star_l = left & (xi >= w["left_tail"]) & ~out_l
        fan_l = left & ~out_l & ~star_l
        rho[out_l], u[out_l], p[out_l] = self.rho_l, self.u_l, self.p_l
        rho[star_l], u[star_l], p[star_l] = s.rho_l, s.u, s.p
        if fan_l.any():
            x = xi[fan_l]
            c = 2.0 / (g + 1.0) * self.c_l + gm * (self.u_l - x)
            u[fan_l] = 2.0 / (g + 1.0) * (self.c_l + 0.5 * (g - 1.0) * self.u_l + x)
            rho[fan_l] = self.rho_l * (c / self.c_l) ** (2.0 / (g - 1.0))
            p[fan_l] = self.pb_l * (c / self.c_l) ** (2.0 * g / (g - 1.0)) - self.p_inf

        right = ~left
        out_r = right & (xi > w["right_head"])
        star_r = right & (xi <= w["right_tail"]) & ~out_r
        fan_r = right & ~out_r & ~star_r
        rho[out_r], u[out_r], p[out_r] = self.rho_r, self.u_r, self.p_r
        rho[star_r], u[star_r], p[star_r] = s.rho_r, s.u, s.p
        if fan_r.any():
            x = xi[fan_r]
            c = 2.0 / (g + 1.0) * self.c_r - gm * (self.u_r - x)
            u[fan_r] = 2.0 / (g + 1.0) * (-self.c_r + 0.5 * (g - 1.0) * self.u_r + x)
            rho[fan_r] = self.rho_r * (c / self.c_r) ** (2.0 / (g - 1.0))
            p[fan_r] = self.pb_r * (c / self.c_r) ** (2.0 * g / (g - 1.0)) - self.p_inf
        return rho, u, p

    def sample(self, x, t, x0=0.0):
        """(rho, u, p) at positions x and time t, interface at x0 (t <= 0:
        the initial data)."""
        x = np.asarray(x, dtype=np.float64)
        if t <= 0:
            left = x <= x0
            return (np.where(left, self.rho_l, self.rho_r), np.where(left, self.u_l, self.u_r),
                    np.where(left, self.p_l, self.p_r))
        return self.sample_xi((x - x0) / t)

    def sample_all(self, x, t, x0=0.0):
        """dict of rho, u (velocity), p, e (specific internal energy) and c."""
        rho, u, p = self.sample(x, t, x0)
        return {"rho": rho, "u": u, "p": p, "e": self.internal_energy(rho, p),
                "c": self.sound_speed(rho, p)}

    # -- EOS ------------------------------------------------------------------
    def internal_energy(self, rho, p):
        """e = (p + gamma p_inf) / ((gamma - 1) rho)."""
        return self.eos.internal_energy(rho, p)

    def sound_speed(self, rho, p):
        return np.sqrt(self.gamma * (np.asarray(p, dtype=np.float64) + self.p_inf)
                       / np.asarray(rho, dtype=np.float64))


#: reference scales of the scaled water problem (SI)
WATER_SCALES = {"rho": 1000.0, "p": 6.0e8, "v": float(np.sqrt(6.0e8 / 1000.0)), "e": 6.0e5}


def water_shock_tube(scaled=True):
    """Parameters of the proposed water shock tube (a dict of the
    StiffenedRiemannSolver arguments) with Saurel & Abgrall (1999) water,
    gamma 4.4, p_inf 6e8 Pa; rho = 1000 kg/m^3 both sides, at rest,
    p_L = 1e9 Pa, p_R = 1e5 Pa.  scaled=True divides by
    :data:`WATER_SCALES` (rho 1000 kg/m^3, p 6e8 Pa, v 774.6 m/s); then
    t = 1 is L/v_ref for a length unit L.

    Star state (from this solver, cross-checked in the tests against disph.exact.RiemannSolver on pbar = p + p_inf and
    against the Rankine-Hugoniot / isentropic relations):

    ============================  ======================  ======================
    quantity                      scaled                  SI
    ============================  ======================  ======================
    p*                            0.7596003               4.557602e8 Pa
    u*                            0.2989988               231.60 m/s
    rho*_L (behind rarefaction)   0.90983961              909.840 kg/m^3
    rho*_R (behind shock)         1.1334266               1133.427 kg/m^3
    e*_L, e*_R                    1.6679088, 1.3388864    1.000745e6, 8.03332e5 J/kg
    e_L, e_R (initial)            1.7843137, 1.2941667    1.070588e6, 7.765e5 J/kg
    c_L, c_R (initial)            3.4254, 2.0978          2653.3, 1624.9 m/s
    left head, left tail          -3.4254, -2.6181        -2653.3, -2028.0 m/s
    contact                       0.29900                 231.60 m/s
    right shock                   2.5399                  1967.4 m/s
    ============================  ======================  ======================

    A periodic two-interface tube like :func:`disph.scenes.sod_1d` (high
    state for |x - centre| < 0.5 in a box of length 2) stays a pair of
    independent Riemann problems until the rarefaction heads meet at
    t = 0.5/3.4254 = 0.146 (scaled); t_end = 0.1 is safe.

    (values printed by ``python -m disph.exact.stiffened``).
    """
    g, pinf = 4.4, 6.0e8
    si = dict(rho_l=1000.0, p_l=1.0e9, u_l=0.0, rho_r=1000.0, p_r=1.0e5, u_r=0.0,
              gamma=g, p_inf=pinf)
    if not scaled:
        return si
    s = WATER_SCALES
    return dict(rho_l=si["rho_l"] / s["rho"], p_l=si["p_l"] / s["p"], u_l=0.0,
                rho_r=si["rho_r"] / s["rho"], p_r=si["p_r"] / s["p"], u_r=0.0,
                gamma=g, p_inf=pinf / s["p"])


def _main():
    for scaled in (True, False):
        rs = StiffenedRiemannSolver(**water_shock_tube(scaled))
        s, w = rs.star, rs.wave_speeds()
        print("scaled" if scaled else "SI")
        print("  p* = %.7g  u* = %.7g  rho*_L = %.8g  rho*_R = %.8g"
              % (s.p, s.u, s.rho_l, s.rho_r))
        print("  e*_L = %.8g  e*_R = %.8g  e_L = %.8g  e_R = %.8g"
              % (rs.internal_energy(s.rho_l, s.p), rs.internal_energy(s.rho_r, s.p),
                 rs.internal_energy(rs.rho_l, rs.p_l), rs.internal_energy(rs.rho_r, rs.p_r)))
        print("  waves: " + ", ".join("%s=%.5g" % (k, v) for k, v in w.items()
                                      if not isinstance(v, bool))
              + "  c_L=%.5g c_R=%.5g" % (rs.c_l, rs.c_r))


if __name__ == "__main__":
    _main()
