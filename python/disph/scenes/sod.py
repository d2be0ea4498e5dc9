"""Sod shock tubes: 1D (two interfaces, periodic) and 3D (glass or lattice)."""
from __future__ import annotations

import numpy as np

from .layout import _centres, _glass_slab, _h_from_density, _vec, glass, lattice
from .registry import register
from ..scene import Scene


SOD_VARIANTS = {
    # name: (rho_l, p_l, rho_r, p_r)
    "classic": (1.0, 1.0, 0.125, 0.1),   # Sod (1978)
    "sm13": (1.0, 1.0, 0.25, 0.1795),    # Hernquist & Katz 1989 / Springel 2005 variant
}


@register("sod1d", aliases=("sod", "sod_1d"))
def sod_1d(n=400, variant="classic", gamma=1.4, t_end=0.2):
    """1D Sod shock tube in a periodic box [-1, 1) with two interfaces.

    The high state (rho_l, P_l) fills |x| < 0.5, the low state the rest, so
    the tube is two mirror-image Riemann problems at x = +-0.5 (each valid
    until waves from the two interfaces meet: at t = 0.2 the rarefaction heads
    are 0.26 apart and the shocks 0.3 apart).  No boundaries are needed.

    n: particles per unit length in the high-density region (equal masses,
    so the low region has spacing rho_l/rho_r times larger).  Variant
    'classic' (rho 1/0.125, P 1/0.1) or 'sm13' (rho 1/0.25, P 1/0.1795);
    gamma = 1.4.
    """
    rho_l, p_l, rho_r, p_r = SOD_VARIANTS[variant]
    n = max(8, int(n) // 8 * 8)  # so that the low-density lattice is exact
    dx_l = 1.0 / n
    m = rho_l * dx_l
    dx_r = m / rho_r
    n_r = int(round(1.0 / dx_r))  # particles in the (contiguous, wrapped) low region
    x_hi = _centres(-0.5, 0.5, n)
    x_lo = _centres(0.5, 1.5, n_r)
    x_lo = np.where(x_lo >= 1.0, x_lo - 2.0, x_lo)
    x = np.concatenate([x_hi, x_lo])
    N = x.size
    pos = _vec(N)
    pos[:, 0] = x
    rho_nom = np.concatenate([np.full(n, rho_l), np.full(n_r, m * n_r)])  # exact lattice densities
    p_nom = np.concatenate([np.full(n, p_l), np.full(n_r, p_r)])
    rho_r_actual = m * n_r
    u = p_nom / ((gamma - 1.0) * np.concatenate([np.full(n, rho_l), np.full(n_r, rho_r)]))
    h = _h_from_density(rho_nom / m, 1)
    meta = dict(rho_l=rho_l, p_l=p_l, rho_r=rho_r, p_r=p_r, gamma=gamma, centre=0.0,
                half_width=0.5, variant=variant, rho_r_lattice=rho_r_actual,
                n_high=n, n_low=n_r, dx_high=dx_l, dx_low=1.0 / n_r, reference="exact_riemann")
    return Scene(
        name="sod1d", rho0=rho_nom, dim=1, pos=pos, vel=_vec(N), mass=np.full(N, m), u=u, h=h,
        params={"gamma": gamma}, t_end=t_end,
        box=(np.array([-1.0, 0.0, 0.0]), np.array([1.0, 1.0, 1.0])), periodic=(True, False, False),
        outputs=(t_end / 2,), metadata=meta,
        description="1D Sod tube (%s, rho %g/%g, P %g/%g), periodic, two interfaces" % (
            variant, rho_l, rho_r, p_l, p_r))


@register("sod3d", aliases=("sod_3d",))
def sod_3d(n=64, cross=16, gamma=1.4, t_end=0.2, ics="glass"):
    """3D Sod tube (classic rho 1/0.125, P 1/0.1): box x in [-1, 1), y, z in
    [0, cross/n), periodic on all axes, high state in |x| < 0.5 (the cross
    section must exceed two kernel supports of the low-density gas: cross >= 10
    for the cubic spline with 48 neighbours).  Equal masses, mean spacing 1/n
    in the high region and 2/n in the low one (density ratio 8 = 2^3).

    ics='glass' (default): periodic glasses of cross^3 and (cross/2)^3
    particles (`glass`) tiled along the tube and cut at the interfaces.
    ics='lattice': cubic lattices.  Lattices are not a good start for a 3D
    shock tube: compressed along x only, a lattice becomes anisotropic, with
    2h/spacing ~ 1.8 across the tube in the shocked gas, and the SPH sums
    there are biased: the star plateaus come out 14 % too slow with 48
    neighbours (24 % with 32, 2.5 % with 100) at every resolution, while the
    glass start gives 0.2-0.3 % (measured at n = 32-96).  cross must be even."""
    n = int(n) // 2 * 2
    cross = max(2, int(cross) // 2 * 2)
    rho_l, p_l, rho_r, p_r = SOD_VARIANTS["classic"]
    d = 1.0 / n
    L = cross * d
    if ics == "glass":
        hi = _glass_slab(glass(cross ** 3, 3), L, -0.5, 0.5)
        lo = _glass_slab(glass((cross // 2) ** 3, 3, seed=1), L, 0.5, 1.5)
    elif ics == "lattice":
        hi = lattice((-0.5, 0.0, 0.0), (0.5, L, L), (n, cross, cross))
        lo = lattice((0.5, 0.0, 0.0), (1.5, L, L), (n // 2, cross // 2, cross // 2))
    else:
        raise ValueError("ics must be 'glass' or 'lattice', got %r" % (ics,))
    lo[:, 0] = np.where(lo[:, 0] >= 1.0, lo[:, 0] - 2.0, lo[:, 0])
    pos = np.concatenate([hi, lo])
    N = pos.shape[0]
    m = rho_l * d ** 3
    nh, nl = hi.shape[0], lo.shape[0]
    rho = np.concatenate([np.full(nh, rho_l), np.full(nl, rho_r)])
    p = np.concatenate([np.full(nh, p_l), np.full(nl, p_r)])
    u = p / ((gamma - 1.0) * rho)
    h = _h_from_density(rho / m, 3)
    meta = dict(rho_l=rho_l, p_l=p_l, rho_r=rho_r, p_r=p_r, gamma=gamma, centre=0.0,
                half_width=0.5, variant="classic", dx_high=d, dx_low=2 * d, reference="exact_riemann",
                cross_section=L * L, ics=ics)
    return Scene(
        name="sod3d", rho0=rho, dim=3, pos=pos, vel=_vec(N), mass=np.full(N, m), u=u, h=h,
        params={"gamma": gamma}, t_end=t_end,
        box=(np.array([-1.0, 0.0, 0.0]), np.array([1.0, L, L])), periodic=(True, True, True),
        outputs=(t_end / 2,), metadata=meta,
        description="3D Sod tube (classic), periodic, %s, mean spacings 1/n and 2/n" % ics)
