"""Diagnostics used by the tests, examples and plots.

* :func:`sod_l1` -- L1 density error against the exact Riemann solution.
* :func:`square_shape` -- shape measures of the hydrostatic square.
* :func:`kh_mode_amplitude` -- McNally et al. (2012) KH mode amplitude.
* :func:`rt_mode_amplitude` -- amplitude of the seeded Rayleigh-Taylor mode.
* :func:`fit_growth_rate` -- exponential growth rate of a time series.
* :func:`fit_cosh_growth_rate` -- the same for a mode started from rest (a cosh).
* :func:`blob_surviving_fraction` -- Agertz et al. (2007) cloud mass.
* :func:`radial_profile` -- binned radial profiles (Sedov).
* :func:`colour_field_periodic`, :func:`mixing_fraction` -- SPH colour field of
  a particle label on a periodic 2D grid and the area where it is mixed (KH).
* :func:`mass_density` -- one SPH mass-density estimator for every formulation.
"""
from __future__ import annotations

import numpy as np

from ..exact import sod_tube_solution


def sod_l1(pos, rho, mass, t, meta, field="rho", vel=None, p=None, x_range=None):
    """L1 error of a Sod run: sum_i |f_i - f_exact(x_i)| dx_i with the
    particle's extent dx_i = m_i / rho_i, i.e. the integral of |f - f_exact|
    over x (in 3D: particles are binned by x; dx_i = m_i/(rho_i A), A the
    cross-section, so the result is again per unit length).

    field: 'rho', 'v' (needs vel) or 'p' (needs p).  x_range restricts the
    integral (default: the whole periodic tube)."""
    x = np.asarray(pos)[:, 0]
    rho = np.asarray(rho)
    mass = np.asarray(mass)
    rho_ex, v_ex, p_ex = sod_tube_solution(x, t, meta)
    if field == "rho":
        num, ex = rho, rho_ex
    elif field == "v":
        num, ex = np.asarray(vel)[:, 0], v_ex
    elif field == "p":
        num, ex = np.asarray(p), p_ex
    else:
        raise ValueError(field)
    dx = mass / rho
    area = meta.get("cross_section", 1.0)
    if x_range is not None:
        sel = (x >= x_range[0]) & (x < x_range[1])
    else:
        sel = np.ones_like(x, dtype=bool)
    return float(np.sum(np.abs(num - ex)[sel] * dx[sel]) / area)


def convex_hull(points):
    """Convex hull (counter-clockwise vertices) of 2D points, Andrew's monotone chain."""
    pts = np.unique(np.asarray(points, dtype=float)[:, :2], axis=0)
    if len(pts) < 3:
        return pts

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(tuple(p))
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(tuple(p))
    return np.array(lower[:-1] + upper[:-1])


def polygon_area(v):
    x, y = v[:, 0], v[:, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def square_shape(pos, centre=(0.0, 0.0), n_bins=72):
    """Shape measures of a set of 2D points that started as an axis-aligned
    square (the dense particles of the hydrostatic square test).

    Returns a dict with
      'squareness' -- convex-hull area / area of the bounding box (1 for an
                      axis-aligned square, pi/4 = 0.785 for a disc);
      'corner_ratio' -- mean outer radius in the diagonal directions over the
                      mean outer radius along the axes (sqrt(2) = 1.414 for a
                      square, 1 for a disc);
      'hull_area', 'bbox_area'."""
    p = np.asarray(pos, dtype=float)[:, :2] - np.asarray(centre)[:2]
    hull = convex_hull(p)
    ha = polygon_area(hull)
    bbox = (p[:, 0].max() - p[:, 0].min()) * (p[:, 1].max() - p[:, 1].min())
    r = np.hypot(p[:, 0], p[:, 1])
    th = np.mod(np.arctan2(p[:, 1], p[:, 0]), 2 * np.pi)
    # outer radius per angular bin, approximated by the 98th percentile so a
    # single stray particle does not dominate
    edges = np.linspace(0, 2 * np.pi, n_bins + 1)
    idx = np.minimum(np.digitize(th, edges) - 1, n_bins - 1)
    rout = np.array([np.percentile(r[idx == k], 98) if np.any(idx == k) else np.nan
                     for k in range(n_bins)])
    centres = 0.5 * (edges[1:] + edges[:-1])
    ang = np.mod(centres, np.pi / 2)  # 0 along axes, pi/4 diagonal
    diag = np.abs(ang - np.pi / 4) < np.pi / 16
    axis = (ang < np.pi / 16) | (ang > np.pi / 2 - np.pi / 16)
    corner = np.nanmean(rout[diag]) / np.nanmean(rout[axis])
    return {"squareness": ha / bbox, "corner_ratio": float(corner), "hull_area": ha,
            "bbox_area": bbox}


def kh_mode_amplitude(pos, vel, mass, rho, wavelength=0.5, y_interfaces=(0.25, 0.75)):
    """Amplitude of the seeded KH mode (McNally, Lyra & Passy 2012, eqs. 10-13):
    with d_i = exp(-k |y_i - y_I|) for the nearer interface y_I, weights
    dV_i = m_i / rho_i,
      s = sum v_y sin(kx) d dV,  c = sum v_y cos(kx) d dV,  D = sum d dV,
      M = 2 sqrt(s^2 + c^2) / D.
    The upper interface gets the same weighting (its mode has the same sign
    of v_y in this set-up)."""
    p = np.asarray(pos)
    v = np.asarray(vel)
    k = 2 * np.pi / wavelength
    x, y = p[:, 0], p[:, 1]
    y1, y2 = y_interfaces
    dist = np.where(y < 0.5 * (y1 + y2), np.abs(y - y1), np.abs(y - y2))
    d = np.exp(-k * dist)
    dV = np.asarray(mass) / np.asarray(rho)
    vy = v[:, 1]
    s = np.sum(vy * np.sin(k * x) * d * dV)
    c = np.sum(vy * np.cos(k * x) * d * dV)
    D = np.sum(d * dV)
    return float(2 * np.hypot(s, c) / D)


def rt_mode_amplitude(pos, vel, mass, rho, select=None, wavenumber=4 * np.pi, y0=0.5,
                      top=1.0, bottom=0.0):
    """Amplitude of the Rayleigh-Taylor mode in the velocity field, the
    McNally et al. (2012) projection with the mode's own y-profile: with
    phi(y) = the v_y profile of the linear mode between walls at `bottom` and
    `top` (disph.scenes.rt_mode_shape: sinh decay from the interface y0, 1
    there), dV = m / rho and the particles `select` (the fluid),
      s = sum v_y sin(kx) phi dV,  c = sum v_y cos(kx) phi dV,  D = sum phi^2 dV,
      M = 2 sqrt(s^2 + c^2) / D,
    so that v_y = V cos(kx + a) phi(y) gives M = V (the interface's v_y
    amplitude)."""
    from ..scenes import rt_mode_shape

    p = np.asarray(pos)
    v = np.asarray(vel)
    if select is None:
        select = np.ones(p.shape[0], dtype=bool)
    x, y = p[select, 0], p[select, 1]
    k = wavenumber
    _, phi_c = rt_mode_shape(np.zeros_like(x), y, k, y0, top, bottom)  # cos(0) = 1: phi(y)
    dV = (np.asarray(mass) / np.asarray(rho))[select]
    vy = v[select, 1]
    s = np.sum(vy * np.sin(k * x) * phi_c * dV)
    c = np.sum(vy * np.cos(k * x) * phi_c * dV)
    D = np.sum(phi_c * phi_c * dV)
    return float(2 * np.hypot(s, c) / D)


def fit_growth_rate(t, a, t_min=None, t_max=None):
    """Least-squares slope of ln a(t) over [t_min, t_max] (the e-folding rate)."""
    t = np.asarray(t, dtype=float)
    a = np.asarray(a, dtype=float)
    sel = np.ones_like(t, dtype=bool)
    if t_min is not None:
        sel &= t >= t_min
    if t_max is not None:
        sel &= t <= t_max
    sel &= a > 0
    if sel.sum() < 2:
        return float("nan")
    slope, _ = np.polyfit(t[sel], np.log(a[sel]), 1)
    return float(slope)


def fit_cosh_growth_rate(t, a, t_min=None, t_max=None, sigma_max=50.0):
    """Growth rate sigma of a(t) = c cosh(sigma t), least squares in ln a
    over [t_min, t_max]: the linear response of an unstable mode whose seed
    is a velocity without a displacement (v = V cosh(sigma t)); a plain
    exponential fit over [1/sigma, 3/sigma] of that curve is 6 % low.
    Returns NaN with fewer than three usable points."""
    t = np.asarray(t, dtype=float)
    a = np.asarray(a, dtype=float)
    sel = np.isfinite(a) & (a > 0)
    if t_min is not None:
        sel &= t >= t_min
    if t_max is not None:
        sel &= t <= t_max
    if sel.sum() < 3:
        return float("nan")
    ts, la = t[sel], np.log(a[sel])

    def cost(s):
        r = la - np.log(np.cosh(s * ts))
        return float(np.sum((r - r.mean()) ** 2))

    # coarse scan, then golden section around the best point
    grid = np.linspace(0.0, sigma_max, 2001)
    k = int(np.argmin([cost(s) for s in grid]))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    phi = 0.5 * (np.sqrt(5.0) - 1.0)
    x1, x2 = hi - phi * (hi - lo), lo + phi * (hi - lo)
    f1, f2 = cost(x1), cost(x2)
    for _ in range(80):
        if f1 < f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - phi * (hi - lo)
            f1 = cost(x1)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + phi * (hi - lo)
            f2 = cost(x2)
    return float(0.5 * (lo + hi))


def blob_surviving_fraction(rho, u, mass, meta):
    """Mass fraction of the cloud with rho > 0.64 rho_cloud and
    u < 0.9 u_wind (T < 0.9 T_wind) -- Agertz et al. 2007."""
    rho = np.asarray(rho)
    u = np.asarray(u)
    mass = np.asarray(mass)
    lo, hi = meta["cloud_index"]
    m_cloud0 = mass[lo:hi].sum()
    sel = (rho > 0.64 * meta["rho_cloud"]) & (u < 0.9 * meta["u_wind"])
    return float(mass[sel].sum() / m_cloud0)


def radial_profile(pos, values, centre=(0.0, 0.0, 0.0), bins=50, r_max=None, box=None):
    """(r_centres, mean value per bin) about a centre, minimum image in a periodic box."""
    d = np.asarray(pos, dtype=float) - np.asarray(centre)
    if box is not None:
        L = np.asarray(box[1]) - np.asarray(box[0])
        d -= L * np.round(d / L)
    r = np.linalg.norm(d, axis=1)
    r_max = r_max or r.max()
    edges = np.linspace(0, r_max, bins + 1)
    idx = np.digitize(r, edges) - 1
    vals = np.asarray(values)
    mean = np.array([vals[idx == k].mean() if np.any(idx == k) else np.nan for k in range(bins)])
    return 0.5 * (edges[1:] + edges[:-1]), mean


# ---------------------------------------------------------------------------
# Kelvin-Helmholtz roll-up: the mixed area of a colour field
# ---------------------------------------------------------------------------


def colour_field_periodic(pos, h, mass, colour, cells=128, box=((0.0, 0.0), (1.0, 1.0)),
                          kernel="cubic"):
    """The mass-weighted SPH mean of a particle colour on the cell centres of
    a cells x cells grid over a periodic 2D box:

        c(x) = sum_j m_j c_j W(|x - x_j|, h_j) / sum_j m_j W(|x - x_j|, h_j)

    (scatter form, each particle with its own h and support 2 h_j, minimum
    image in both axes).  With c_j the indicator of a particle's initial
    region, c(x) is the local mass fraction of that material.  Returns
    (c, x centres, y centres), c of shape (cells, cells) indexed [ix, iy];
    NaN where no particle reaches."""
    from ..kernels import W

    p = np.asarray(pos, dtype=float)[:, :2]
    h = np.broadcast_to(np.asarray(h, dtype=float), (p.shape[0],))
    m = np.broadcast_to(np.asarray(mass, dtype=float), (p.shape[0],))
    col = np.broadcast_to(np.asarray(colour, dtype=float), (p.shape[0],))
    lo = np.asarray(box[0], dtype=float)[:2]
    hi = np.asarray(box[1], dtype=float)[:2]
    L = hi - lo
    g = L / cells
    xc = lo[0] + (np.arange(cells) + 0.5) * g[0]
    yc = lo[1] + (np.arange(cells) + 0.5) * g[1]
    rel = np.mod(p - lo, L)
    i0 = np.floor(rel / g).astype(np.int64)
    reach = int(np.ceil(2.0 * h.max() / g.min())) + 1
    num = np.zeros(cells * cells)
    den = np.zeros(cells * cells)
    for di in range(-reach, reach + 1):
        ix = i0[:, 0] + di
        dx = (ix + 0.5) * g[0] - rel[:, 0]
        for dk in range(-reach, reach + 1):
            ky = i0[:, 1] + dk
            dy = (ky + 0.5) * g[1] - rel[:, 1]
            r = np.hypot(dx, dy)
            near = r < 2.0 * h
            if not near.any():
                continue
            w = m[near] * W(r[near], h[near], kernel, 2)
            flat = np.mod(ix[near], cells) * cells + np.mod(ky[near], cells)
            den += np.bincount(flat, weights=w, minlength=cells * cells)
            num += np.bincount(flat, weights=w * col[near], minlength=cells * cells)
    with np.errstate(invalid="ignore", divide="ignore"):
        c = np.where(den > 0, num / np.where(den > 0, den, 1.0), np.nan)
    return c.reshape(cells, cells), xc, yc


def mixing_fraction(pos, h, mass, colour, cells=128, box=((0.0, 0.0), (1.0, 1.0)),
                    low=0.1, high=0.9, kernel="cubic"):
    """Fraction of the box's area where the colour field
    (:func:`colour_field_periodic`) lies strictly between low and high (0.1
    and 0.9): the area of mixed or interface gas.  A flat interface gives a
    strip of width ~ the kernel support per interface (the t = 0 value); a
    rolled-up interface is longer and the strip grows with it.  Cells no
    particle reaches count as unmixed."""
    c, _, _ = colour_field_periodic(pos, h, mass, colour, cells, box, kernel)
    mixed = (c > low) & (c < high)
    return float(np.count_nonzero(mixed) / c.size)


def mass_density(scene, pos, u, h, threads=1):
    """SPH mass density sum_j m_j W(r_ij, h_i) of particles at ``pos``
    (standard SPH estimator, no grad-h, the library's default neighbour
    number): one estimator applied to every formulation's final particles,
    so it measures where the mass is, independently of how a formulation
    estimates its own density (DISPH: q/u)."""
    from ..core import Context

    ctx = Context(scheme="ssph", kernel="cubic", dim=scene.dim, gradh=False, box=scene.box,
                  periodic=scene.periodic, threads=threads, gamma=scene.gamma)
    try:
        ctx.set_particles(pos, None, scene.mass, u, h)
        return ctx.density()["rho"]
    finally:
        ctx.close()
