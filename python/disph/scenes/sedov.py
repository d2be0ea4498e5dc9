"""The Sedov-Taylor point explosion (3D)."""
from __future__ import annotations

import numpy as np

from .. import kernels
from ..scene import Scene
from .layout import _h_from_density, _vec, lattice
from .registry import register


@register("sedov", aliases=("sedov_taylor",))
def sedov_taylor(n=32, energy=1.0, rho=1.0, u_background=1e-5, gamma=5.0 / 3.0, t_end=0.05,
                 inject_ngb=None):
    """3D point explosion: uniform cubic lattice of n^3 particles in the
    periodic box [-0.5, 0.5)^3, density rho, cold background u, energy E
    given to the particles around the centre with kernel weights
    (cubic spline W(r, h0) with h0 the lattice's h for ~48 neighbours), so
    sum m u = E exactly on top of the background.  gamma = 5/3.
    Reference: disph.exact.sedov (R = xi0 (E t^2/rho)^(1/5), xi0 = 1.1517)."""
    n = int(n)
    pos = lattice((-0.5, -0.5, -0.5), (0.5, 0.5, 0.5), (n, n, n))
    N = pos.shape[0]
    m = rho / N
    h0 = _h_from_density(N, 3, inject_ngb)
    r = np.linalg.norm(pos, axis=1)
    w = kernels.W(r, h0, "cubic", 3)
    u = np.full(N, u_background)
    u += energy * w / (m * w.sum())
    h = np.full(N, h0)
    meta = dict(energy=energy, rho=rho, u_background=u_background, gamma=gamma, h_inject=h0,
                n_injected=int((w > 0).sum()), reference="sedov")
    return Scene(
        name="sedov", rho0=np.full(N, rho), dim=3, pos=pos, vel=_vec(N), mass=np.full(N, m), u=u, h=h,
        params={"gamma": gamma}, t_end=t_end,
        box=(np.array([-0.5] * 3), np.array([0.5] * 3)), periodic=(True, True, True),
        outputs=(t_end / 4, t_end / 2), metadata=meta,
        # a point explosion: GDISPH (zeta = 0.1); DISPH with zeta = 1 heats the
        # cold gas ahead of the shock (its q is dominated by hot neighbours):
        # the report's Sedov density error does not fall with n for it
        defaults={"scheme": "gdisph", "kernel": "cubic", "params": {}},
        description="3D Sedov-Taylor blast, E = %g in %d central particles" % (energy, meta["n_injected"]))
