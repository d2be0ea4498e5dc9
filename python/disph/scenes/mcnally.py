"""The McNally, Lyra & Passy (2012) well-posed Kelvin-Helmholtz test (scene kh_mcnally)."""
from __future__ import annotations

import numpy as np

from ..exact import mcnally
from ..scene import Scene
from .layout import _h_from_density, _vec, lattice
from .registry import register


#: The formulation, kernel and parameters chosen for kh_mcnally from the
#: measurements of its M(t) error against the Godunov reference (see the
#: scene's docstring); the maintainer wires Scene.defaults to it.
KH_MCNALLY_DEFAULTS = dict(scheme="disph", kernel="wendland_c6", params={"ngb": 100, "av_balsara": 1})


def _mcnally_equal_mass_rows(n, rho_of_y):
    """Rows of a near-isotropic equal-mass lattice following rho(y) on the
    unit square: mass m = 1/n^2 (so the rho = 1 gas has spacing 1/n), row j
    at y_j with nx_j = round(n sqrt(rho(y_j))) columns and height
    dy_j = nx_j m / rho(y_j); the heights are rescaled to sum to 1.
    Returns (x, y) arrays."""
    m = 1.0 / n ** 2
    ys, nxs, dys = [], [], []
    y = 0.0
    while y < 1.0 - 1e-12:
        # midpoint iteration: the row's height from the density at its centre
        dy = 1.0 / (n * np.sqrt(rho_of_y(np.array([y]))[0]))
        for _ in range(4):
            r = rho_of_y(np.array([y + 0.5 * dy]))[0]
            nx = max(1, int(round(n * np.sqrt(r))))
            dy = nx * m / r
        ys.append(y + 0.5 * dy)
        nxs.append(nx)
        dys.append(dy)
        y += dy
    scale = 1.0 / sum(dys)
    xs, yy = [], []
    for yc, nx in zip(ys, nxs):
        xs.append((np.arange(nx) + 0.5) / nx)
        yy.append(np.full(nx, yc * scale))
    return np.concatenate(xs), np.concatenate(yy)


@register("kh_mcnally")
def kh_mcnally(n=128, t_end=1.5, masses="lattice", output_dt=0.1):
    """McNally, Lyra & Passy (2012) well-posed Kelvin-Helmholtz: smooth profiles.

    Periodic unit box, gamma = 5/3, P = 2.5, the smooth density and shear
    profiles of disph.exact.mcnally.initial_conditions (rho 1 / 2, v_x +-0.5,
    L = 0.025) and the seed v_y = 0.01 sin(4 pi x).  The measure is the
    amplitude M(t) of the seeded mode (disph.exact.mcnally.mode_amplitude, volume
    weights m/rho) at t = 0.1, 0.2, ..., 1.5, compared with the Godunov
    reference M(t) of report/reference/kh_mcnally (disph.exact.mcnally.load_reference).

    masses='lattice' (default): a uniform n x n lattice
    with m_i = rho(y_i) / n^2, so the number density and h are uniform and
    the density profile is carried by the masses.  masses='equal': equal
    masses 1/n^2 on a near-isotropic lattice of rows with
    round(n sqrt(rho(y))) columns (spacing ~ 1/(n sqrt(rho))); the row
    lengths change from row to row across the interfaces, which seeds
    lattice noise there.

    Chosen defaults (metadata['defaults'], KH_MCNALLY_DEFAULTS; also
    Scene.defaults where the Scene class has that field): DISPH, the
    Wendland C6 kernel with 100 neighbours, alpha = 1 with the Balsara
    switch (av_balsara = 1).  Measured (report/kh_sph/README.md): the max
    relative M(t) error over 0.5 <= t <= 1.5 is 0.18, 0.083, 0.050 at
    n = 64, 128, 256 with these; Wendland C4 with 80 neighbours 0.19, 0.11,
    0.079; SSPH with the same kernel and switch 0.38 (n = 64), 0.17 (128);
    the cubic spline or Wendland C2 at their default neighbour numbers, with
    any viscosity setting, 0.6-0.99 at n = 64 and 128 (the lattice in shear
    gets noisy with few neighbours and M hardly grows)."""
    n = int(n)
    if masses == "lattice":
        pos = lattice((0.0, 0.0), (1.0, 1.0), (n, n))
        rho, vx = mcnally.initial_conditions(pos[:, 1])
        mass = rho / n ** 2
        h = np.full(pos.shape[0], _h_from_density(float(n * n), 2))
    elif masses == "equal":
        x, y = _mcnally_equal_mass_rows(n, lambda yy: mcnally.initial_conditions(yy)[0])
        pos = _vec(x.size)
        pos[:, 0], pos[:, 1] = x, y
        rho, vx = mcnally.initial_conditions(y)
        mass = np.full(x.size, 1.0 / n ** 2)
        h = _h_from_density(rho * n ** 2, 2)
    else:
        raise ValueError("masses must be 'lattice' or 'equal', got %r" % (masses,))
    N = pos.shape[0]
    gamma = mcnally.GAMMA
    u = mcnally.PRESSURE / ((gamma - 1.0) * rho)
    vel = _vec(N)
    vel[:, 0] = vx
    vel[:, 1] = mcnally.vy_seed(pos[:, 0])
    times = tuple(round(k * output_dt, 10) for k in range(1, int(round(t_end / output_dt)) + 1))
    meta = dict(rho1=mcnally.RHO1, rho2=mcnally.RHO2, velocity=mcnally.U1, pressure=mcnally.PRESSURE,
                gamma=gamma, smoothing_length=mcnally.L_SMOOTH, seed_amplitude=mcnally.SEED_AMPLITUDE,
                wavenumber=mcnally.K_MODE, growth_rate=mcnally.LINEAR_GROWTH_RATE, masses=masses,
                n=n, mode_times=times, reference="kh_mcnally",
                defaults=dict(KH_MCNALLY_DEFAULTS, params=dict(KH_MCNALLY_DEFAULTS["params"])))
    more = {}
    if "defaults" in getattr(Scene, "__dataclass_fields__", {}):
        more["defaults"] = dict(KH_MCNALLY_DEFAULTS, params=dict(KH_MCNALLY_DEFAULTS["params"]))
    return Scene(
        name="kh_mcnally", rho0=rho, dim=2, pos=pos, vel=vel, mass=mass, u=u, h=h,
        params={"gamma": gamma}, t_end=t_end,
        box=(np.array([0.0, 0.0, 0.0]), np.array([1.0, 1.0, 1.0])), periodic=(True, True, False),
        outputs=times, metadata=meta, **more,
        description="2D McNally et al. (2012) smooth Kelvin-Helmholtz, %s masses; defaults %s/%s %s"
        % ("lattice" if masses == "lattice" else "equal", KH_MCNALLY_DEFAULTS["scheme"],
           KH_MCNALLY_DEFAULTS["kernel"], KH_MCNALLY_DEFAULTS["params"]))
