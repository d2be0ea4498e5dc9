"""Rayleigh-Taylor between walls of fixed particles, in SPH hydrostatic balance."""
from __future__ import annotations

import functools

import numpy as np

from ..exact import hydrostatic, rt_linear
from ..scene import Scene
from .layout import _h_from_density, _vec, lattice
from .registry import register


#: seed velocity of the Rayleigh-Taylor mode (about 1e-3 of the sound speeds,
#: 1.87 light and 1.32 heavy at the interface)
RT_AMPLITUDE = 2e-3
RT_T_END = 5.0


def rt_growth_rate(g=0.5, k=4 * np.pi, rho_h=2.0, rho_l=1.0, d_h=0.5, d_l=0.5):
    """Linear growth rate of the incompressible, inviscid sharp-interface
    Rayleigh-Taylor mode of wavenumber k between rigid walls at distances
    d_h above and d_l below the interface:
        sigma^2 = g k (rho_h - rho_l) / (rho_h coth(k d_h) + rho_l coth(k d_l))
    (-> A g k for k d >> 1; coth(2 pi) - 1 = 7e-6 for the default box).
    disph.exact.rt_linear.compressible gives the scene's exact linear problem."""
    return rt_linear.incompressible(g, k, rho_h, rho_l, d_h, d_l)


def rt_mode_shape(x, y, k=4 * np.pi, y0=0.5, top=1.0, bottom=0.0):
    """(f_x, f_y): the velocity field of the linear mode (potential flow,
    divergence-free in each layer, v_y = 0 at the walls): v = V (f_x, f_y) with
    v_y = V cos(kx) sinh(k (y - bottom)) / sinh(k (y0 - bottom)) below y0 and
    V cos(kx) sinh(k (top - y)) / sinh(k (top - y0)) above."""
    below = y < y0
    sb, st = np.sinh(k * (y0 - bottom)), np.sinh(k * (top - y0))
    fy = np.where(below, np.sinh(k * (y - bottom)) / sb, np.sinh(k * (top - y)) / st) * np.cos(k * x)
    fx = np.where(below, -np.cosh(k * (y - bottom)) / sb, np.cosh(k * (top - y)) / st) * np.sin(k * x)
    return fx, fy


#: the walls are two kernel supports thick for up to this many neighbours
RT_WALL_NGB = 100


def _rt_wall_rows():
    """Wall thickness in rows: two kernel supports (2h each) for RT_WALL_NGB
    neighbours in 2D (2h = sqrt(N_ngb / pi) spacings), plus one row: 13."""
    return int(np.ceil(2.0 * np.sqrt(RT_WALL_NGB / np.pi))) + 1


def _rt_equilibrium(scene, scheme, kernel, kw, cache=None):
    """The per-row u for which this formulation's SPH a_y vanishes in every
    fluid and wall row whose support stays inside the lattice
    (disph.exact.hydrostatic.balance_rows on a periodic strip of the lattice),
    cached per formulation, kernel and parameters; the balance's details
    (residual, iterations) go to cache['info']."""
    key = (scheme, kernel, tuple(sorted((k, repr(v)) for k, v in kw.items()
                                        if k not in ("threads", "box", "periodic", "dim",
                                                     "scheme", "kernel"))))
    if cache is not None and key in cache:
        return cache[key]
    m = scene.metadata
    rows_y = np.asarray(m["rows_y"])
    row_of = np.searchsorted(rows_y, scene.pos[:, 1])
    R = rows_y.size
    first = np.array([np.flatnonzero(row_of == r)[0] for r in range(R)])
    dx = m["spacing_x"]
    nx = m["columns"]
    h0 = scene.h_guess(kernel, kw.get("ngb"))
    ncol = hydrostatic.strip_columns(nx, 2.0 * 1.5 * h0.max() / dx)
    X, Y = np.meshgrid((np.arange(ncol) + 0.5) * dx, rows_y, indexing="xy")
    pos = np.zeros((R * ncol, 3))
    pos[:, 0], pos[:, 1] = X.ravel(), Y.ravel()  # row-major: row r, column i at r * ncol + i
    rep = lambda a: np.repeat(a[first], ncol)
    lo, hi = scene.box
    strip = Scene(name="rt_strip", dim=2, pos=pos, vel=np.zeros_like(pos), mass=rep(scene.mass),
                  u=rep(scene.u), h=rep(scene.h), params=dict(scene.params), t_end=scene.t_end,
                  box=(np.array([0.0, lo[1], 0.0]), np.array([ncol * dx, hi[1], 1.0])),
                  periodic=(True, False, False), rho0=rep(scene.rho0))
    over = {k: v for k, v in kw.items()
            if k not in ("scheme", "kernel", "dim", "threads", "box", "periodic")}

    def make_ctx(u):
        strip.u = u
        return strip.make_context(scheme=scheme, kernel=kernel, threads=1, **over)

    u_rows, info = hydrostatic.balance_rows(rows_y, scene.u[first], make_ctx, ncol)
    u = u_rows[row_of]
    if cache is not None:
        cache[key] = u
        cache.setdefault("info", {})[key] = info
    return u


@register("rt", aliases=("rayleigh_taylor",))
def rayleigh_taylor(n=64, rho_light=1.0, rho_heavy=2.0, g=0.5, p0=2.5, gamma=1.4,
                    amplitude=RT_AMPLITUDE, t_end=RT_T_END, wall_rows=None, seed="mode",
                    balance=True):
    """2D Rayleigh-Taylor: fluid in [0, 0.5) x [0, 1], heavy (rho 2) above
    y = 0.5, light (rho 1) below, gravity -g y-hat via the parameter
    ext_acc_y, gamma 1.4, P = p0 = 2.5 at the interface.  Periodic in x; in
    y the fluid sits between walls of fixed particles (DISPH_FLAG_FIXED),
    each `wall_rows` rows thick (default 13: two kernel supports for up to
    100 neighbours).

    n (even): particles per unit length.  One square lattice of spacing 1/n
    (n/2 columns, n fluid rows) fills the
    fluid and the walls, with masses rho d^2 (rho_heavy / rho_light times
    heavier above y = 0.5), so the two fluids meet row on row: two lattices
    of different spacings (the equal-mass layout) do not match at the
    interface, and no choice of u balances the x and y forces of their
    boundary rows (measured: |a| up to 10-70 g there).  The defaults
    (RT_DEFAULTS: 80 neighbours) need n >= 32: the walls' outermost rows
    widen h until 2h reaches half the box width at n = 24.

    u: the analytic profile P(y) = p0 - g rho (y - 0.5), u = P / ((gamma-1)
    rho); with balance=True (default) every context (make_context) starts
    instead from the per-row u for which that formulation's own SPH
    acceleration vanishes in every fluid and wall row (disph.exact.hydrostatic),
    so the state is in SPH hydrostatic equilibrium to round-off; the walls
    carry the continuation of that balanced profile.

    seed='mode' (default): v = amplitude x the incompressible linear mode of
    wavenumber k = 4 pi (one wavelength across the box) between the walls
    (rt_mode_shape: v_y = amplitude cos(kx) at the interface, decaying as
    sinh towards the walls, divergence-free); seed='sm13': Saitoh & Makino's
    v_y = amplitude [1 + cos(4 pi x)][1 + cos(3 pi (y - 0.5))]/4 for
    |y - 0.5| < 1/3 (amplitude 0.025 there).

    metadata['growth_rate'] is the growth rate of the exact linear problem
    (compressible, adiabatic, sharp interface, inviscid, walls at y = 0 and 1:
    disph.exact.rt_linear.compressible, 1.4619 for the defaults);
    'growth_rate_incompressible' the incompressible one with the walls
    (rt_growth_rate, 1.4472) and 'growth_rate_sharp' sqrt(A g k)."""
    n = max(4, int(n) // 2 * 2)
    W = 0.5
    nx = n // 2
    d = 1.0 / n
    nw = _rt_wall_rows() if wall_rows is None else int(wall_rows)
    pos = lattice((0.0, -nw * d), (W, 1.0 + nw * d), (nx, n + 2 * nw))
    N = pos.shape[0]
    x, y = pos[:, 0], pos[:, 1]
    rows_y = np.unique(y)
    assert rows_y.size == n + 2 * nw
    heavy = y > 0.5
    rho = np.where(heavy, rho_heavy, rho_light)
    mass = rho * d * d
    p = p0 - g * rho * (y - 0.5)
    u = p / ((gamma - 1.0) * rho)
    flags = ((y < 0.0) | (y > 1.0)).astype(np.int32)
    fluid = flags == 0
    vel = _vec(N)
    k = 2 * np.pi / W
    if seed == "mode":
        fx, fy = rt_mode_shape(x, y, k)
        vel[:, 0] = np.where(fluid, amplitude * fx, 0.0)
        vel[:, 1] = np.where(fluid, amplitude * fy, 0.0)
    elif seed == "sm13":
        s = amplitude * 0.25 * (1 + np.cos(4 * np.pi * x)) * (1 + np.cos(3 * np.pi * (y - 0.5)))
        vel[:, 1] = np.where((np.abs(y - 0.5) < 1.0 / 3.0) & fluid, s, 0.0)
    else:
        raise ValueError("seed must be 'mode' or 'sm13', got %r" % (seed,))
    h = _h_from_density(np.full(N, 1.0 / d ** 2), 2)
    atwood = (rho_heavy - rho_light) / (rho_heavy + rho_light)
    sigma_inc = rt_growth_rate(g=g, k=k, rho_h=rho_heavy, rho_l=rho_light)
    sigma = rt_linear.compressible(g=g, k=k, rho_h=rho_heavy, rho_l=rho_light, p0=p0, gamma=gamma)
    meta = dict(rho_light=rho_light, rho_heavy=rho_heavy, g=g, p0=p0, gamma=gamma,
                amplitude=amplitude, seed=seed, atwood=atwood, wavenumber=k,
                growth_rate=sigma, growth_rate_incompressible=sigma_inc,
                growth_rate_sharp=float(np.sqrt(atwood * g * k)),
                n_wall=int(flags.sum()), wall_rows=nw, spacing=d, spacing_x=W / nx, columns=nx,
                rows_y=rows_y, balanced=bool(balance),
                sound_speed_light=float(np.sqrt(gamma * p0 / rho_light)),
                sound_speed_heavy=float(np.sqrt(gamma * p0 / rho_heavy)))
    ymin, ymax = y.min() - d, y.max() + d
    return Scene(
        name="rt", rho0=rho, dim=2, pos=pos, vel=vel, mass=mass, u=u, h=h,
        params={"gamma": gamma, "ext_acc_y": -g}, t_end=t_end,
        box=(np.array([0.0, ymin, 0.0]), np.array([W, ymax, 1.0])), periodic=(True, False, False),
        flags=flags, outputs=tuple(np.arange(1.0, t_end, 1.0)), metadata=meta,
        equilibrium=functools.partial(_rt_equilibrium, cache={}) if balance else None,
        defaults=dict(RT_DEFAULTS),
        description="2D Rayleigh-Taylor, rho %g over %g, g = %g, sigma = %.3f, walls of fixed "
                    "particles" % (rho_heavy, rho_light, g, sigma))


#: the configuration `python -m disph run rt` uses unless told otherwise.
#: An SPH lattice under pressure resists small shears like an elastic solid
#: (the E0 error of the pressure force restores the particle order), with a
#: stiffness ~ P set by the kernel and neighbour number, not by n: it holds
#: the interface flat with the cubic spline (20 neighbours; without gravity
#: the mode oscillates with omega^2 ~ 17 > sigma^2 = 2.1) and slows the
#: growth with others.  Growth rate of the mode, DISPH with the Cullen &
#: Dehnen switch, against the linear 1.4619 (amplitude ratio over 3/sigma,
#: ideal cosh(3) = 10.1), n = 64: cubic 1.8x, Wendland C2 (28) 2.5x, C4 (40)
#: 5.9x (sigma -18 %; n = 128: -30 %), C6 (56) 7.2x (-11 %; n = 128: -13 %),
#: C6 with 80 neighbours 9.1x (-4.3 %; n = 128: -2.9 %).  With constant
#: alpha = 1 instead of the switch that last one is 36 % (n = 64) and 24 %
#: (n = 128) low.
RT_DEFAULTS = {"scheme": "disph", "kernel": "wendland_c6", "params": {"ngb": 80, "av_switch": 2}}
