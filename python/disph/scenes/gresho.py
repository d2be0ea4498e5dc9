"""The Gresho-Chan vortex (the exact profile is :mod:`disph.exact.gresho`)."""
from __future__ import annotations

import numpy as np

from ..exact.gresho import gresho_pressure, gresho_velocity
from ..scene import Scene
from .layout import _h_from_density, _vec, lattice
from .registry import register


@register("gresho")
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
