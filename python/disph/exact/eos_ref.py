"""Reference (pure numpy) equations of state: ideal gas, stiffened gas and
Tillotson.  Written from the formulas, independent of the C library, and used
only as the yardstick for the library's EOS code and by the reference
solutions (:mod:`disph.exact.stiffened`, :mod:`disph.exact.hugoniot`).

Every EOS object has the same interface, vectorised over numpy arrays::

    eos.pressure(rho, u)    P(rho, u)
    eos.dP_drho(rho, u)     (dP/drho) at constant u
    eos.dP_du(rho, u)       (dP/du) at constant rho
    eos.c2(rho, u)          c^2 = (dP/drho)_u + P/rho^2 (dP/du)_rho
    eos.branch(rho, u)      region name (array of str)
    eos.evaluate(rho, u)    dict with all of the above

``u`` is always the specific internal energy (J/kg in SI).  The sound speed
comes from c^2 = (dP/drho)_s and de = (P/rho^2) drho at constant entropy.
c^2 is returned as computed: it can be negative (Tillotson in tension); no
floor is applied here.

Ideal gas
---------
P = (gamma - 1) rho u,   c^2 = gamma (gamma - 1) u.

Stiffened gas
-------------
P = (gamma - 1) rho u - gamma P_inf,   c^2 = gamma (P + P_inf) / rho.

Convention: ``u`` *includes* the P_inf/rho term, i.e.
rho u = (P + gamma P_inf)/(gamma - 1), so that (P + P_inf) = (gamma - 1) rho
(u - P_inf/rho) behaves like an ideal-gas pressure of the energy
u - P_inf/rho (Harlow & Amsden 1971; Saurel & Abgrall 1999; Ivings, Causon &
Toro 1998).  With P_inf = 0 it is the ideal gas.  Water-like parameter sets:

* ``WATER_SA99``  gamma = 4.4,  P_inf = 6e8 Pa -- Saurel & Abgrall (1999),
  J. Comput. Phys. 150, 425, water (the set used by
  :func:`disph.exact.stiffened.water_shock_tube`);
* ``WATER_ICT98`` gamma = 7.15, P_inf = 3e8 Pa -- the Tait-like set quoted
  with Ivings, Causon & Toro (1998), Int. J. Numer. Meth. Fluids 28, 395.

Both are the values commonly quoted for those papers; they were not checked
against a copy of the papers when this module was written.

Tillotson
---------
Tillotson (1962), General Atomic report GA-3216; Melosh (1989) "Impact
cratering", Appendix II; Benz & Asphaug (1999) Icarus 142, 5.  With
eta = rho/rho0, mu = eta - 1, nu = 1/eta - 1, omega = u/(u0 eta^2) + 1:

* condensed (eta >= 1, any u; "compressed") and cold expanded
  (eta < 1, u <= u_iv; "cold_expanded", P can be < 0: tension)::

      P_c = (a + b/omega) rho u + A mu + B mu^2

* hot expanded (eta < 1, u >= u_cv; "hot_expanded")::

      P_e = a rho u + [ b rho u/omega + A mu exp(-beta nu) ] exp(-alpha nu^2)

* hybrid (eta < 1, u_iv < u < u_cv; "hybrid"), with
  W = (u - u_iv)/(u_cv - u_iv)::

      P_h = W P_e + (1 - W) P_c

P is continuous everywhere: across u = u_iv and u = u_cv by construction,
and across eta = 1 because at mu = nu = 0 both P_c and P_e equal
(a + b/omega) rho u (their rho-derivatives also agree there).

Derivatives (derived by hand here; the tests check them against central
finite differences on every branch).  With d(omega)/d(rho) = -2(omega-1)/rho,
d(omega)/du = 1/(u0 eta^2), d(nu)/d(rho) = -1/(rho0 eta^2)::

    dP_c/drho = a u + b u (3 omega - 2)/omega^2 + (A + 2 B mu)/rho0
    dP_c/du   = rho (a + b/omega^2)

    X = exp(-alpha nu^2),  Y = exp(-beta nu)
    dP_e/drho = a u + X { b u (3 omega - 2)/omega^2
                          + (A Y/rho0) (1 + beta mu/eta^2)
                          + 2 alpha nu/(rho0 eta^2) [ b rho u/omega + A mu Y ] }
    dP_e/du   = rho (a + b X/omega^2)

    dP_h/drho = W dP_e/drho + (1 - W) dP_c/drho
    dP_h/du   = W dP_e/du + (1 - W) dP_c/du + (P_e - P_c)/(u_cv - u_iv)

and on each branch c^2 = dP/drho + (P/rho^2) dP/du with that branch's P and
derivatives.  Note the hybrid c^2 is the thermodynamic one of the blended P
(it has the (P_e - P_c)/(u_cv - u_iv) term from the u-dependent weights);
it is *not* the linear blend W c_e^2 + (1 - W) c_c^2 that some codes use.

Cross-check (done once by hand, not in the tests): the condensed and expanded
c^2 above agree numerically to round-off with the per-branch closed forms in
SWIFT's planetary Tillotson EOS; SWIFT differs from this module in (i) the
hybrid c^2 (linear blend of the branch c^2), (ii) floors P >= P_min and
c^2 >= A/rho0, and (iii) an eta_min/eta_zero taper of P_c for water/ice.
None of these is applied here.

Tillotson parameter sets (SI: kg/m^3, Pa, J/kg), :data:`TILLOTSON`
-----------------------------------------------------------------------

========  =====  ===  ===  =======  =======  =======  =======  =======  =====  ====
material  rho0    a    b      A        B       u0      u_iv     u_cv    alpha  beta
========  =====  ===  ===  =======  =======  =======  =======  =======  =====  ====
iron      7800   0.5  1.5  1.28e11  1.05e11  9.5e6    2.4e6    8.67e6   5      5
granite   2680   0.5  1.3  1.8e10   1.8e10   1.6e7    3.5e6    1.8e7    5      5
basalt    2700   0.5  1.5  2.67e10  2.67e10  4.87e8   4.72e6   1.82e7   5      5
ice       917    0.3  0.1  9.47e9   9.47e9   1.0e7    7.73e5   3.04e6   10     5
========  =====  ===  ===  =======  =======  =======  =======  =======  =====  ====

Sources, and where they disagree:

* iron: Melosh (1989) Table AII.3, as tabulated in SWIFT's planetary
  Tillotson EOS (``set_Til_iron``).  Disagreement: Tillotson's original
  "iron 130pt" set (as carried by Spheral's Tillotson table and by the
  Reinhardt & Stadel Tillotson library, which cites Benz et al. 1987) has
  rho0 = 7860, A = 1.279e11, u_iv = 1.42e6, u_cv = 8.45e6.  Chosen: the
  Melosh / SWIFT values (the ones used in giant-impact SPH).
* granite: Benz, Slattery & Cameron (1986) / Melosh (1989), as in SWIFT
  (``set_Til_granite``) and Spheral; identical in GIZMO's table except
  rho0 = 2700; the Reinhardt & Stadel library also uses rho0 = 2700.
  Chosen: rho0 = 2680 (SWIFT, Spheral).
* basalt: Benz & Asphaug (1999) Table II; the same numbers in SWIFT, Spheral,
  GIZMO and the Reinhardt & Stadel library, no disagreement found.  (u0 =
  4.87e8 J/kg is ~30x granite's; it is what every source carries.)
* ice: Benz & Asphaug (1999) Table II (CGS: rho0 0.917, A = B = 9.47e10,
  E0 1e11, E_iv 7.73e9, E_cv 3.04e10, a 0.3, b 0.1, alpha 10, beta 5),
  also in GIZMO's table and the Reinhardt & Stadel library.
  Disagreements: Spheral's "pure ice" has B = 1.33e10 Pa; SWIFT's "ice"
  (``set_Til_ice``) is a different, denser set (rho0 1293, A 1.07e10,
  B 6.5e10); the Reinhardt & Stadel library swaps alpha and beta
  (alpha 5, beta 10), citing a disagreement between Benz et al. (1986) and
  Melosh (1989) / BA99; rho0 = 910 also appears in the literature.
  Chosen: BA99 as printed (alpha 10, beta 5, rho0 917).

Parameter values are facts taken from those tables; no code was copied.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "IdealGas", "StiffenedGas", "Tillotson", "TillotsonMaterial", "TILLOTSON",
    "WATER_SA99", "WATER_ICT98", "BRANCH_CODES",
]


def _arr(x):
    return np.asarray(x, dtype=np.float64)


class _EOS:
    """Shared helpers: c^2 from the two partial derivatives."""

    def c2(self, rho, u):
        rho, u = _arr(rho), _arr(u)
        p = self.pressure(rho, u)
        return self.dP_drho(rho, u) + p / rho ** 2 * self.dP_du(rho, u)

    def sound_speed(self, rho, u):
        """sqrt(c^2); NaN where c^2 < 0 (no floor)."""
        c2 = self.c2(rho, u)
        with np.errstate(invalid="ignore"):
            return np.sqrt(np.where(c2 >= 0, c2, np.nan))

    def evaluate(self, rho, u):
        rho, u = _arr(rho), _arr(u)
        p = self.pressure(rho, u)
        dpr = self.dP_drho(rho, u)
        dpu = self.dP_du(rho, u)
        return {"P": p, "dP_drho": dpr, "dP_du": dpu, "c2": dpr + p / rho ** 2 * dpu,
                "branch": self.branch(rho, u)}


# ---------------------------------------------------------------------------
# ideal and stiffened gas
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class StiffenedGas(_EOS):
    """P = (gamma-1) rho u - gamma p_inf; u includes the p_inf/rho term."""

    gamma: float
    p_inf: float = 0.0

    def __post_init__(self):
        if not self.gamma > 1.0:
            raise ValueError("gamma must be > 1")
        if not self.p_inf >= 0.0:
            raise ValueError("p_inf must be >= 0")

    def pressure(self, rho, u):
        return (self.gamma - 1.0) * _arr(rho) * _arr(u) - self.gamma * self.p_inf

    def dP_drho(self, rho, u):
        return (self.gamma - 1.0) * _arr(u) + 0.0 * _arr(rho)

    def dP_du(self, rho, u):
        return (self.gamma - 1.0) * _arr(rho) + 0.0 * _arr(u)

    def c2(self, rho, u):
        """gamma (P + p_inf)/rho (the same as the generic formula)."""
        rho = _arr(rho)
        return self.gamma * (self.pressure(rho, u) + self.p_inf) / rho

    def internal_energy(self, rho, p):
        """u(rho, P) = (P + gamma p_inf) / ((gamma - 1) rho)."""
        return (_arr(p) + self.gamma * self.p_inf) / ((self.gamma - 1.0) * _arr(rho))

    def branch(self, rho, u):
        shape = np.broadcast(_arr(rho), _arr(u)).shape
        return np.full(shape, "stiffened" if self.p_inf > 0 else "ideal", dtype=object)


class IdealGas(StiffenedGas):
    """P = (gamma-1) rho u, c^2 = gamma (gamma-1) u."""

    def __init__(self, gamma):
        super().__init__(gamma=gamma, p_inf=0.0)

    def c2(self, rho, u):
        return self.gamma * (self.gamma - 1.0) * _arr(u) + 0.0 * _arr(rho)


#: Saurel & Abgrall (1999) water: gamma 4.4, P_inf 6e8 Pa.
WATER_SA99 = StiffenedGas(gamma=4.4, p_inf=6.0e8)
#: Ivings, Causon & Toro (1998) water: gamma 7.15, P_inf 3e8 Pa.
WATER_ICT98 = StiffenedGas(gamma=7.15, p_inf=3.0e8)


# ---------------------------------------------------------------------------
# Tillotson
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class TillotsonMaterial:
    """One Tillotson parameter set, SI units."""

    name: str
    rho0: float   # kg/m^3
    a: float
    b: float
    A: float      # Pa
    B: float      # Pa
    u0: float     # J/kg
    u_iv: float   # J/kg, incipient vaporisation
    u_cv: float   # J/kg, complete vaporisation
    alpha: float
    beta: float
    source: str = field(default="", compare=False)

    def __post_init__(self):
        if not (self.rho0 > 0 and self.u0 > 0 and 0 <= self.u_iv < self.u_cv):
            raise ValueError("Tillotson %s: need rho0 > 0, u0 > 0, 0 <= u_iv < u_cv" % self.name)


TILLOTSON = {
    "iron": TillotsonMaterial(
        "iron", 7800.0, 0.5, 1.5, 1.28e11, 1.05e11, 9.5e6, 2.4e6, 8.67e6, 5.0, 5.0,
        source="Melosh (1989) Table AII.3 via SWIFT set_Til_iron; Tillotson 1962 "
               "'iron 130pt' differs (rho0 7860, u_iv 1.42e6, u_cv 8.45e6)"),
    "granite": TillotsonMaterial(
        "granite", 2680.0, 0.5, 1.3, 1.8e10, 1.8e10, 1.6e7, 3.5e6, 1.8e7, 5.0, 5.0,
        source="Benz et al. (1986) / Melosh (1989) via SWIFT set_Til_granite and Spheral; "
               "some codes use rho0 2700"),
    "basalt": TillotsonMaterial(
        "basalt", 2700.0, 0.5, 1.5, 2.67e10, 2.67e10, 4.87e8, 4.72e6, 1.82e7, 5.0, 5.0,
        source="Benz & Asphaug (1999) Table II (all sources agree)"),
    "ice": TillotsonMaterial(
        "ice", 917.0, 0.3, 0.1, 9.47e9, 9.47e9, 1.0e7, 7.73e5, 3.04e6, 10.0, 5.0,
        source="Benz & Asphaug (1999) Table II; Spheral B 1.33e10, SWIFT uses a "
               "different set (rho0 1293), one library swaps alpha/beta"),
}
TILLOTSON["water_ice"] = TILLOTSON["ice"]

#: integer codes of the regions, for matching a C implementation
BRANCH_CODES = {"compressed": 0, "cold_expanded": 1, "hybrid": 2, "hot_expanded": 3}


class Tillotson(_EOS):
    """Tillotson EOS for one material (a :class:`TillotsonMaterial` or a key
    of :data:`TILLOTSON`)."""

    def __init__(self, material):
        if isinstance(material, str):
            try:
                material = TILLOTSON[material.lower()]
            except KeyError:
                raise ValueError("unknown Tillotson material %r (have %s)"
                                 % (material, ", ".join(sorted(TILLOTSON)))) from None
        self.mat = material

    def __repr__(self):
        return "Tillotson(%r)" % self.mat.name

    # -- the two analytic forms, each with its partial derivatives ----------
    def condensed(self, rho, u):
        """(P_c, dP_c/drho, dP_c/du) of the condensed/cold form."""
        m = self.mat
        rho, u = _arr(rho), _arr(u)
        eta = rho / m.rho0
        mu = eta - 1.0
        om = u / (m.u0 * eta * eta) + 1.0
        p = (m.a + m.b / om) * rho * u + m.A * mu + m.B * mu * mu
        dpr = m.a * u + m.b * u * (3.0 * om - 2.0) / (om * om) + (m.A + 2.0 * m.B * mu) / m.rho0
        dpu = rho * (m.a + m.b / (om * om))
        return p, dpr, dpu

    def expanded(self, rho, u):
        """(P_e, dP_e/drho, dP_e/du) of the expanded/hot form."""
        m = self.mat
        rho, u = _arr(rho), _arr(u)
        eta = rho / m.rho0
        mu = eta - 1.0
        nu = 1.0 / eta - 1.0
        om = u / (m.u0 * eta * eta) + 1.0
        X = np.exp(-m.alpha * nu * nu)
        Y = np.exp(-m.beta * nu)
        bracket = m.b * rho * u / om + m.A * mu * Y
        p = m.a * rho * u + bracket * X
        dpr = m.a * u + X * (m.b * u * (3.0 * om - 2.0) / (om * om)
                             + m.A * Y / m.rho0 * (1.0 + m.beta * mu / (eta * eta))
                             + 2.0 * m.alpha * nu / (m.rho0 * eta * eta) * bracket)
        dpu = rho * (m.a + m.b * X / (om * om))
        return p, dpr, dpu

    def hybrid(self, rho, u):
        """(P_h, dP_h/drho, dP_h/du) of the blend (valid for any u; it is
        the EOS only for eta < 1, u_iv < u < u_cv)."""
        m = self.mat
        u = _arr(u)
        pc, dpc_r, dpc_u = self.condensed(rho, u)
        pe, dpe_r, dpe_u = self.expanded(rho, u)
        du = m.u_cv - m.u_iv
        w = (u - m.u_iv) / du
        p = w * pe + (1.0 - w) * pc
        dpr = w * dpe_r + (1.0 - w) * dpc_r
        dpu = w * dpe_u + (1.0 - w) * dpc_u + (pe - pc) / du
        return p, dpr, dpu

    # -- region selection ----------------------------------------------------
    def branch_code(self, rho, u):
        """0 compressed (eta >= 1), 1 cold expanded (eta < 1, u <= u_iv),
        2 hybrid (eta < 1, u_iv < u < u_cv), 3 hot expanded (eta < 1, u >= u_cv)."""
        m = self.mat
        rho, u = np.broadcast_arrays(_arr(rho), _arr(u))
        eta = rho / m.rho0
        code = np.full(rho.shape, 2, dtype=np.int64)
        code[(eta < 1.0) & (u <= m.u_iv)] = 1
        code[(eta < 1.0) & (u >= m.u_cv)] = 3
        code[eta >= 1.0] = 0
        return code

    def branch(self, rho, u):
        names = np.array(["compressed", "cold_expanded", "hybrid", "hot_expanded"], dtype=object)
        return names[self.branch_code(rho, u)]

    def _select(self, rho, u):
        rho, u = np.broadcast_arrays(_arr(rho), _arr(u))
        code = self.branch_code(rho, u)
        pc = self.condensed(rho, u)
        pe = self.expanded(rho, u)
        ph = self.hybrid(rho, u)
        cold = code <= 1
        hot = code == 3
        return tuple(np.where(cold, c, np.where(hot, e, h)) for c, e, h in zip(pc, pe, ph))

    def pressure(self, rho, u):
        with np.errstate(over="ignore", under="ignore"):
            return self._select(rho, u)[0]

    def dP_drho(self, rho, u):
        with np.errstate(over="ignore", under="ignore"):
            return self._select(rho, u)[1]

    def dP_du(self, rho, u):
        with np.errstate(over="ignore", under="ignore"):
            return self._select(rho, u)[2]

    def c2(self, rho, u):
        rho = _arr(rho)
        with np.errstate(over="ignore", under="ignore"):
            p, dpr, dpu = self._select(rho, u)
        return dpr + p / rho ** 2 * dpu

    def evaluate(self, rho, u):
        rho = _arr(rho)
        with np.errstate(over="ignore", under="ignore"):
            p, dpr, dpu = self._select(rho, u)
        return {"P": p, "dP_drho": dpr, "dP_du": dpu, "c2": dpr + p / rho ** 2 * dpu,
                "branch": self.branch(rho, u)}
