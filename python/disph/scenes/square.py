"""The hydrostatic square (Saitoh & Makino 2013, sphcode)."""
from __future__ import annotations

import numpy as np

from ..scene import Scene
from .layout import _h_from_density, _vec, lattice
from .registry import register


@register("square", aliases=("hydrostatic", "hydrostatic_square"))
def hydrostatic_square(n=64, rho_in=4.0, rho_out=1.0, pressure=2.5, gamma=5.0 / 3.0, t_end=8.0):
    """2D pressure equilibrium: periodic box [-0.5, 0.5)^2, a square
    |x|, |y| < 0.25 of density rho_in (4) in gas of density rho_out (1),
    P = 2.5 everywhere, v = 0, gamma = 5/3.  Equal masses m = rho_out/n^2 on
    square lattices: spacing 1/n outside, 1/(2n) inside for the default
    contrast 4 (n^2 particles inside, 3n^2/4 outside).  n must be a multiple
    of 4 (n = 64 is SM13's 7168 particles)."""
    n = max(4, int(n) // 4 * 4)
    d_out = 1.0 / n
    ratio = np.sqrt(rho_in / rho_out)
    n_in = int(round(0.5 * n * ratio))  # particles per side inside
    outer = lattice((-0.5, -0.5), (0.5, 0.5), (n, n))
    keep = ~((np.abs(outer[:, 0]) < 0.25) & (np.abs(outer[:, 1]) < 0.25))
    outer = outer[keep]
    inner = lattice((-0.25, -0.25), (0.25, 0.25), (n_in, n_in))
    pos = np.concatenate([inner, outer])
    N = pos.shape[0]
    m = rho_out * d_out ** 2
    rho_in_lat = m * n_in * n_in / 0.25
    nin = inner.shape[0]
    rho = np.concatenate([np.full(nin, rho_in_lat), np.full(outer.shape[0], rho_out)])
    u = pressure / ((gamma - 1.0) * rho)
    h = _h_from_density(rho / m, 2)
    inside = np.zeros(N, dtype=bool)
    inside[:nin] = True
    c_in = np.sqrt(gamma * pressure / rho_in_lat)
    meta = dict(rho_in=rho_in_lat, rho_out=rho_out, pressure=pressure, gamma=gamma,
                half_size=0.25, n_inner=nin, inner_index=(0, nin), sound_speed_in=c_in,
                sound_crossing_time=0.5 / c_in)
    return Scene(
        name="square", rho0=rho, dim=2, pos=pos, vel=_vec(N), mass=np.full(N, m), u=u, h=h,
        params={"gamma": gamma}, t_end=t_end,
        box=(np.array([-0.5, -0.5, 0.0]), np.array([0.5, 0.5, 1.0])), periodic=(True, True, False),
        outputs=tuple(np.arange(1.0, t_end, 1.0)), metadata=meta,
        description="2D hydrostatic square, density %g in %g, P = %g" % (rho_in_lat, rho_out, pressure))
