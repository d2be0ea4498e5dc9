"""The blob test (Agertz et al. 2007): a dense cloud in a supersonic wind."""
from __future__ import annotations

import numpy as np

from ..scene import Scene
from .layout import _h_from_density, _vec, lattice
from .registry import register


@register("blob")
def blob(n=3, chi=10.0, mach=2.7, radius=1.0, box=(30.0, 10.0, 10.0), pressure=1.0,
         gamma=5.0 / 3.0, t_end=None, cloud_centre=(5.0, 5.0, 5.0)):
    """3D blob test: a cloud of radius R and density chi (10) at rest in a
    wind of density 1 moving along +x at Mach 2.7, in pressure equilibrium
    (P = 1), gamma = 5/3, periodic box (30 R, 10 R, 10 R) (in units of R).
    Equal masses: wind lattice spacing R/n, cloud lattice spacing
    R/(n chi^(1/3)).  tau_cr = 2 R chi^(1/2) / v_wind, tau_KH ~ 1.6 tau_cr;
    t_end defaults to 2.5 tau_KH.  Small default n (3) runs in minutes."""
    n = int(n)
    R = float(radius)
    L = np.array(box, dtype=float) * R
    c0 = np.array(cloud_centre, dtype=float) * R
    d_w = R / n
    counts = np.maximum(1, np.round(L / d_w).astype(int))
    wind = lattice((0.0, 0.0, 0.0), L, counts)
    d_w = L[0] / counts[0]
    m = 1.0 * np.prod(L / counts)
    wind = wind[np.linalg.norm(wind - c0, axis=1) >= R]
    d_c = d_w / chi ** (1.0 / 3.0)
    nc = int(np.ceil(2 * R / d_c))
    half = nc * d_c / 2
    cloud = lattice(c0 - half, c0 + half, (nc, nc, nc))
    cloud = cloud[np.linalg.norm(cloud - c0, axis=1) < R]
    pos = np.concatenate([wind, cloud])
    N = pos.shape[0]
    nw = wind.shape[0]
    rho_w = 1.0
    rho = np.concatenate([np.full(nw, rho_w), np.full(cloud.shape[0], rho_w * chi)])
    u = pressure / ((gamma - 1.0) * rho)
    c_w = np.sqrt(gamma * pressure / rho_w)
    v_w = mach * c_w
    vel = _vec(N)
    vel[:nw, 0] = v_w
    tau_cr = 2 * R * np.sqrt(chi) / v_w
    tau_kh = 1.6 * tau_cr
    if t_end is None:
        t_end = 2.5 * tau_kh
    h = _h_from_density(rho / m, 3)
    meta = dict(chi=chi, mach=mach, radius=R, v_wind=v_w, rho_wind=rho_w, rho_cloud=rho_w * chi,
                u_wind=pressure / ((gamma - 1) * rho_w), pressure=pressure, gamma=gamma,
                tau_cr=tau_cr, tau_kh=tau_kh, cloud_index=(nw, N), cloud_centre=tuple(c0))
    return Scene(
        name="blob", rho0=rho, dim=3, pos=pos, vel=vel, mass=np.full(N, m), u=u, h=h,
        params={"gamma": gamma}, t_end=t_end,
        box=(np.zeros(3), L), periodic=(True, True, True),
        outputs=tuple(np.arange(0.5, t_end / tau_kh, 0.5) * tau_kh), metadata=meta,
        description="3D blob test, chi = %g, Mach %g, %d cloud particles" % (chi, mach, N - nw))
