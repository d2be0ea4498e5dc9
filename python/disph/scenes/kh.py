"""Sharp-interface Kelvin-Helmholtz (Saitoh & Makino 2013, sec. 4.3): contrast 2 and 8."""
from __future__ import annotations

import numpy as np

from ..scene import Scene
from .layout import _h_from_density, _rect_counts, _vec, lattice
from .registry import register


#: The settings chosen for the sharp-interface kh / kh8 scenes (recorded in
#: their metadata['defaults']): the same as kh_mcnally's.  With the library's
#: defaults (cubic spline, 20 neighbours, constant alpha = 1) the seeded mode
#: of kh decays (amplitude x0.15 by t = 1.5 at n = 32); with these it grows
#: x11.3 (SSPH x8.4).  See report/kh_sph/README.md.
KH_DEFAULTS = dict(scheme="disph", kernel="wendland_c6", params={"ngb": 100, "av_balsara": 1})


@register("kh", aliases=("kelvin_helmholtz",))
def kelvin_helmholtz(n=128, contrast=2.0, amplitude=0.025, velocity=0.5, pressure=2.5,
                     gamma=5.0 / 3.0, t_end=3.0, sigma=0.05 / np.sqrt(2.0), wavelength=0.5,
                     shear_width=0.0):
    """2D Kelvin-Helmholtz (Saitoh & Makino 2013, sec. 4.3): periodic unit box, a band
    |y - 0.5| < 0.25 of density rho2 = contrast moving at +velocity in gas of
    density rho1 = 1 moving at -velocity, P = 2.5, gamma = 5/3.  Seed
    (Springel 2010): v_y = amplitude sin(2 pi x / wavelength)
    [exp(-(y-0.25)^2/(2 sigma^2)) + exp(-(y-0.75)^2/(2 sigma^2))].

    n: particles per unit length in the ambient gas (square lattice spacing
    1/n); the band is a near-isotropic lattice with exactly round(sqrt(contrast) n)
    columns (equal masses), so its density is contrast to < 1%; the lattice
    value is in metadata['rho2'].  Linear growth rate of the sharp shear
    layer: sigma_KH = k dv sqrt(rho1 rho2) / (rho1 + rho2).

    shear_width > 0 replaces the velocity jump (not the density jump) by
    v_x = velocity * tanh(distance into the band / shear_width)."""
    n = max(4, int(n) // 4 * 4)
    rho1 = 1.0
    m = rho1 / n ** 2
    low = lattice((0.0, 0.0), (1.0, 0.25), (n, n // 4))
    high_amb = lattice((0.0, 0.75), (1.0, 1.0), (n, n // 4))
    nx, ny = _rect_counts(1.0, 0.5, contrast * n * n)
    band = lattice((0.0, 0.25), (1.0, 0.75), (nx, ny))
    pos = np.concatenate([low, high_amb, band])
    N = pos.shape[0]
    namb = low.shape[0] + high_amb.shape[0]
    rho2 = m * nx * ny / 0.5
    rho = np.concatenate([np.full(namb, rho1), np.full(band.shape[0], rho2)])
    u = pressure / ((gamma - 1.0) * rho)
    vel = _vec(N)
    x, y = pos[:, 0], pos[:, 1]
    if shear_width > 0:
        dist = np.minimum(np.abs(y - 0.25), np.abs(y - 0.75))
        sign = np.where((y > 0.25) & (y < 0.75), 1.0, -1.0)
        vel[:, 0] = velocity * np.tanh(sign * dist / shear_width)
    else:
        vel[:namb, 0] = -velocity
        vel[namb:, 0] = velocity
    k = 2 * np.pi / wavelength
    vel[:, 1] = amplitude * np.sin(k * x) * (np.exp(-(y - 0.25) ** 2 / (2 * sigma ** 2))
                                             + np.exp(-(y - 0.75) ** 2 / (2 * sigma ** 2)))
    h = _h_from_density(rho / m, 2)
    dv = 2 * velocity
    growth = k * dv * np.sqrt(rho1 * rho2) / (rho1 + rho2)
    tau_kh = (rho1 + rho2) * wavelength / (np.sqrt(rho1 * rho2) * dv)
    meta = dict(rho1=rho1, rho2=rho2, contrast=rho2 / rho1, velocity=velocity, pressure=pressure,
                gamma=gamma, amplitude=amplitude, wavelength=wavelength, seed_sigma=sigma,
                growth_rate=growth, tau_kh=tau_kh, band_index=(namb, N))
    meta["defaults"] = dict(KH_DEFAULTS, params=dict(KH_DEFAULTS["params"]))  # see KH_DEFAULTS
    name = "kh" if abs(contrast - 2.0) < 1e-12 else ("kh8" if abs(contrast - 8.0) < 1e-12 else "kh")
    return Scene(
        name=name, rho0=rho, dim=2, pos=pos, vel=vel, mass=np.full(N, m), u=u, h=h,
        params={"gamma": gamma}, t_end=t_end,
        box=(np.array([0.0, 0.0, 0.0]), np.array([1.0, 1.0, 1.0])), periodic=(True, True, False),
        outputs=tuple(np.arange(0.5, t_end, 0.5)), metadata=meta,
        description="2D Kelvin-Helmholtz, contrast %.3g, dv = %g, tau_KH = %.3g" % (rho2, dv, tau_kh))


@register("kh8", aliases=("kelvin_helmholtz_8",))
def kelvin_helmholtz_8(n=128, **kw):
    """Kelvin-Helmholtz with density contrast 8 (SM13's high-contrast case)."""
    kw.setdefault("contrast", 8.0)
    return kelvin_helmholtz(n=n, **kw)
