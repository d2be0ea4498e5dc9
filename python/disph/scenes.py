"""Test set-ups (SPEC section 4) as :class:`Scene` objects.

Every scene function takes a resolution ``n`` and scheme-independent physical
arguments and returns particles plus the parameters the problem needs; the
formulation (SSPH / DISPH) and the kernel are chosen when running it::

    sc = disph.scenes.sod_1d(n=400)
    ctx = sc.make_context(scheme="disph")        # particles already set
    sim = disph.Simulation(sc, scheme="ssph", out_dir="out")

All scenes use equal-mass particles on lattices (different spacings in regions
of different density) and u = P / ((gamma - 1) rho) from the region's nominal
density (the lattice densities are exact by construction and recorded in
``metadata``).  A scene switches on only what it needs: gravity
(``ext_acc_y``) and walls (``flags``) only in Rayleigh-Taylor, no Balsara
switch anywhere, dim = 1 for the 1D tube.

Scenes: sod1d, sod3d, square, kh, kh8, rt, sedov, blob (see :data:`SCENES`).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from . import kernels

# mirrors disph_kernel_default_ngb() of libdisph (kernel.c), used only for
# the starting guess of h (the library solves h itself)
DEFAULT_NGB = {
    "cubic": (4.0, 20.0, 48.0),
    "wendland_c2": (9.0, 28.0, 100.0),
    "wendland_c4": (8.0, 40.0, 200.0),
    "wendland_c6": (10.0, 56.0, 300.0),
}


@dataclass
class Scene:
    """Particles, parameters and references of one test problem."""

    name: str
    dim: int
    pos: np.ndarray            # (n, 3)
    vel: np.ndarray            # (n, 3)
    mass: np.ndarray           # (n,)
    u: np.ndarray              # (n,)
    h: np.ndarray              # (n,) starting guess (support 2h), for the cubic kernel
    params: dict               # library parameters the problem needs (gamma, ext_acc_y, ...)
    t_end: float
    box: tuple                 # (lo (3,), hi (3,))
    periodic: tuple            # 3 bools
    flags: Optional[np.ndarray] = None  # int32, DISPH_FLAG_FIXED = 1 for walls
    outputs: tuple = ()        # suggested snapshot times (t_end is always added)
    metadata: dict = field(default_factory=dict)
    description: str = ""
    rho0: Optional[np.ndarray] = None  # the set-up's density, where known (GDISPH's initial Z)

    @property
    def n(self):
        return self.pos.shape[0]

    @property
    def gamma(self):
        return self.params.get("gamma", 5.0 / 3.0)

    def h_guess(self, kernel="cubic", ngb=None):
        """h scaled from the cubic guess to the kernel's (or the given) N_ngb."""
        k = DEFAULT_NGB.get(kernel, DEFAULT_NGB["cubic"])[self.dim - 1]
        target = ngb if ngb else k
        return self.h * (target / DEFAULT_NGB["cubic"][self.dim - 1]) ** (1.0 / self.dim)

    def context_kwargs(self, scheme="disph", kernel="cubic", threads=0, **overrides):
        kw = dict(self.params)
        kw.update(overrides)
        kw.update(scheme=scheme, kernel=kernel, dim=self.dim, threads=threads,
                  box=self.box, periodic=self.periodic)
        return kw

    def make_context(self, scheme="disph", kernel="cubic", threads=0, **overrides):
        """A :class:`disph.Context` with this scene's parameters and particles."""
        from .core import Context

        kw = self.context_kwargs(scheme, kernel, threads, **overrides)
        ctx = Context(**kw)
        ctx.set_particles(self.pos, self.vel, self.mass, self.u,
                          self.h_guess(kernel, kw.get("ngb")), flags=self.flags)
        if scheme == "gdisph" and self.rho0 is not None:
            ctx.set_field("z", self.initial_z(ctx.get_param("zeta")))
        return ctx

    def initial_z(self, zeta):
        """GDISPH's Z = P^zeta dV of the set-up, ((g-1) m u)^zeta (m/rho0)^(1-zeta)
        (without rho0 the library starts from the SSPH volume instead)."""
        g = self.gamma
        return ((g - 1.0) * self.mass * self.u) ** zeta * (self.mass / self.rho0) ** (1.0 - zeta)

    def output_times(self, n_out=None):
        if n_out:
            return tuple(np.linspace(0.0, self.t_end, n_out + 1)[1:])
        ts = sorted(set(float(t) for t in self.outputs if 0 < t < self.t_end) | {float(self.t_end)})
        return tuple(ts)

    def summary(self):
        return "%s: %s (dim %d, %d particles, t_end %g)" % (
            self.name, self.description, self.dim, self.n, self.t_end)


# ---------------------------------------------------------------------------
# Lattice helpers
# ---------------------------------------------------------------------------


def _centres(lo, hi, count):
    d = (hi - lo) / count
    return lo + (np.arange(count) + 0.5) * d


def lattice(lo, hi, counts):
    """Cell-centred lattice in the box lo..hi with counts per axis (len = D);
    returns (N, 3) positions (unused axes 0)."""
    axes = [_centres(a, b, c) for a, b, c in zip(lo, hi, counts)]
    grids = np.meshgrid(*axes, indexing="ij")
    pos = np.zeros((grids[0].size, 3))
    for d, g in enumerate(grids):
        pos[:, d] = g.ravel()
    return pos


def _rect_counts(width, height, n_per_area):
    """(nx, ny) for a near-isotropic 2D lattice of number density n_per_area
    with exactly nx columns across width (periodic in x)."""
    nx = max(1, int(round(width * np.sqrt(n_per_area))))
    ny = max(1, int(round(n_per_area * width * height / nx)))
    return nx, ny


def _h_from_density(number_density, dim, ngb=None):
    ngb = ngb or DEFAULT_NGB["cubic"][dim - 1]
    return kernels.h_guess(number_density, dim, ngb)


def _vec(n):
    return np.zeros((n, 3))


# ---------------------------------------------------------------------------
# Sod shock tube
# ---------------------------------------------------------------------------

SOD_VARIANTS = {
    # name: (rho_l, p_l, rho_r, p_r)
    "classic": (1.0, 1.0, 0.125, 0.1),   # Sod (1978)
    "sm13": (1.0, 1.0, 0.25, 0.1795),    # Hernquist & Katz 1989 / Springel 2005 variant
}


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


@functools.lru_cache(maxsize=16)
def glass(count, dim=3, seed=0, steps=300):
    """A periodic glass of `count` particles in the unit box (read-only
    (count, 3) array, cached per process): random positions relaxed by SSPH
    pressure forces (cubic spline, default N_ngb, gamma 5/3, u = 1 held
    fixed) with the velocities zeroed after every step.  The library is
    deterministic, so the glass depends only on (count, dim, seed, steps).
    After 300 steps the SPH density of a 16^3 glass varies by 0.6 %
    (std / mean).  Tiles seamlessly: periodic in every axis."""
    from .core import Context

    N = int(count)
    rng = np.random.default_rng(seed)
    pos = _vec(N)
    pos[:, :dim] = rng.random((N, dim))
    ctx = Context(scheme="ssph", kernel="cubic", dim=dim, box=((0.0,) * 3, (1.0,) * 3),
                  periodic=(True,) * dim + (False,) * (3 - dim), gamma=5.0 / 3.0, av_alpha=1.0)
    try:
        h = np.full(N, kernels.h_guess(N, dim, DEFAULT_NGB["cubic"][dim - 1]))
        zero, one = _vec(N), np.ones(N)
        ctx.set_particles(pos, zero, np.full(N, 1.0 / N), one, h)
        for _ in range(int(steps)):
            ctx.step(1.0)
            ctx.set_field("vel", zero)
            ctx.set_field("u", one)
        out = np.array(ctx.get("pos"))
    finally:
        ctx.close()
    out.setflags(write=False)
    return out


def _glass_slab(tile, L, x0, x1):
    """Tiles of the unit glass `tile` scaled to side L along x, cropped to [x0, x1)."""
    k0 = int(np.floor(x0 / L)) - 1
    k1 = int(np.ceil(x1 / L)) + 1
    g = np.concatenate([tile * L + np.array([k * L, 0.0, 0.0]) for k in range(k0, k1)])
    return g[(g[:, 0] >= x0) & (g[:, 0] < x1)]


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


# ---------------------------------------------------------------------------
# Hydrostatic square (Saitoh & Makino 2013, sphcode)
# ---------------------------------------------------------------------------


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


# ---------------------------------------------------------------------------
# Kelvin-Helmholtz
# ---------------------------------------------------------------------------


def kelvin_helmholtz(n=128, contrast=2.0, amplitude=0.025, velocity=0.5, pressure=2.5,
                     gamma=5.0 / 3.0, t_end=3.0, sigma=0.05 / np.sqrt(2.0), wavelength=0.5,
                     shear_width=0.0):
    """2D Kelvin-Helmholtz (SPEC 4.1(c)): periodic unit box, a band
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


def kelvin_helmholtz_8(n=128, **kw):
    """Kelvin-Helmholtz with density contrast 8 (SM13's high-contrast case)."""
    kw.setdefault("contrast", 8.0)
    return kelvin_helmholtz(n=n, **kw)


# ---------------------------------------------------------------------------
# Rayleigh-Taylor
# ---------------------------------------------------------------------------


def rayleigh_taylor(n=64, rho_light=1.0, rho_heavy=2.0, g=0.5, p0=2.5, gamma=1.4,
                    amplitude=0.025, t_end=5.0, wall_rows=None):
    """2D Rayleigh-Taylor (SPEC 4.1(d)): fluid in [0, 0.5) x [0, 1], heavy
    (rho 2) above y = 0.5, light (rho 1) below, gravity -g y-hat via the
    parameter ext_acc_y, hydrostatic P(y) = p0 - g rho(y) (y - 0.5), gamma
    1.4, seed v_y = amplitude [1 + cos(4 pi x)][1 + cos(3 pi (y - 0.5))]/4 for
    |y - 0.5| < 1/3.  Periodic in x; in y the fluid sits between walls of
    fixed particles (DISPH_FLAG_FIXED) continuing the lattices and the
    hydrostatic profile, each wall at least two kernel supports thick.

    n: particles per unit length in the light fluid."""
    n = max(4, int(n) // 2 * 2)
    W = 0.5
    nx_l = n // 2
    d_l = 1.0 / n
    m = rho_light * d_l ** 2
    nx_h, _ = _rect_counts(W, 0.5, rho_heavy / m)
    d_hx = W / nx_h
    d_hy = m / (rho_heavy * d_hx)
    ny_h = int(round(0.5 / d_hy))
    d_hy = 0.5 / ny_h
    rho_h_lat = m / (d_hx * d_hy)
    h_l = _h_from_density(1.0 / d_l ** 2, 2)
    if wall_rows is None:
        wall_rows = int(np.ceil(2 * 2 * h_l * 1.25 / d_l))  # >= two supports (2h each)
    nw_l = wall_rows
    nw_h = int(np.ceil(wall_rows * d_l / d_hy))
    light = lattice((0.0, -nw_l * d_l), (W, 0.5), (nx_l, n // 2 + nw_l))
    heavy = lattice((0.0, 0.5), (W, 1.0 + nw_h * d_hy), (nx_h, ny_h + nw_h))
    pos = np.concatenate([light, heavy])
    N = pos.shape[0]
    y = pos[:, 1]
    is_heavy = np.zeros(N, dtype=bool)
    is_heavy[light.shape[0]:] = True
    rho = np.where(is_heavy, rho_h_lat, rho_light)
    p = np.where(is_heavy, p0 - g * rho_h_lat * (y - 0.5), p0 - g * rho_light * (y - 0.5))
    u = p / ((gamma - 1.0) * rho)
    flags = ((y < 0.0) | (y > 1.0)).astype(np.int32)
    vel = _vec(N)
    x = pos[:, 0]
    seed = amplitude * 0.25 * (1 + np.cos(4 * np.pi * x)) * (1 + np.cos(3 * np.pi * (y - 0.5)))
    vel[:, 1] = np.where((np.abs(y - 0.5) < 1.0 / 3.0) & (flags == 0), seed, 0.0)
    h = _h_from_density(rho / m, 2)
    atwood = (rho_h_lat - rho_light) / (rho_h_lat + rho_light)
    k = 2 * np.pi / W
    meta = dict(rho_light=rho_light, rho_heavy=rho_h_lat, g=g, p0=p0, gamma=gamma,
                amplitude=amplitude, atwood=atwood, growth_rate=np.sqrt(atwood * g * k),
                n_wall=int(flags.sum()), wall_rows=wall_rows)
    ymin, ymax = y.min() - d_l, y.max() + d_l
    return Scene(
        name="rt", rho0=rho, dim=2, pos=pos, vel=vel, mass=np.full(N, m), u=u, h=h,
        params={"gamma": gamma, "ext_acc_y": -g}, t_end=t_end,
        box=(np.array([0.0, ymin, 0.0]), np.array([W, ymax, 1.0])), periodic=(True, False, False),
        flags=flags, outputs=tuple(np.arange(1.0, t_end, 1.0)), metadata=meta,
        description="2D Rayleigh-Taylor, rho %g over %g, g = %g, walls of fixed particles" % (
            rho_h_lat, rho_light, g))


# ---------------------------------------------------------------------------
# Sedov-Taylor
# ---------------------------------------------------------------------------


def sedov_taylor(n=32, energy=1.0, rho=1.0, u_background=1e-5, gamma=5.0 / 3.0, t_end=0.05,
                 inject_ngb=None):
    """3D point explosion: uniform cubic lattice of n^3 particles in the
    periodic box [-0.5, 0.5)^3, density rho, cold background u, energy E
    given to the particles around the centre with kernel weights
    (cubic spline W(r, h0) with h0 the lattice's h for ~48 neighbours), so
    sum m u = E exactly on top of the background.  gamma = 5/3.
    Reference: disph.sedov (R = xi0 (E t^2/rho)^(1/5), xi0 = 1.1517)."""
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
        description="3D Sedov-Taylor blast, E = %g in %d central particles" % (energy, meta["n_injected"]))


# ---------------------------------------------------------------------------
# Blob test (Agertz et al. 2007)
# ---------------------------------------------------------------------------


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


#: name -> scene function
SCENES = {
    "sod1d": sod_1d,
    "sod3d": sod_3d,
    "square": hydrostatic_square,
    "kh": kelvin_helmholtz,
    "kh8": kelvin_helmholtz_8,
    "rt": rayleigh_taylor,
    "sedov": sedov_taylor,
    "blob": blob,
}

ALIASES = {
    "sod": "sod1d", "sod_1d": "sod1d", "sod_3d": "sod3d", "hydrostatic": "square",
    "hydrostatic_square": "square", "kelvin_helmholtz": "kh", "kelvin_helmholtz_8": "kh8",
    "rayleigh_taylor": "rt", "sedov_taylor": "sedov",
}


def get_scene(name, **kwargs):
    """Build a scene by name (see SCENES) with keyword arguments (n, t_end, ...)."""
    key = ALIASES.get(name, name)
    if key not in SCENES:
        raise KeyError("unknown scene %r; known: %s" % (name, ", ".join(SCENES)))
    kwargs = {k: v for k, v in kwargs.items() if v is not None}
    return SCENES[key](**kwargs)


def describe():
    """[(name, first line of the docstring)] of every scene."""
    out = []
    for name, f in SCENES.items():
        doc = (f.__doc__ or "").strip().splitlines()
        out.append((name, doc[0] if doc else ""))
    return out


from .gresho import gresho_chan  # noqa: E402  (gresho.py uses the helpers above)

SCENES["gresho"] = gresho_chan


# ---------------------------------------------------------------------------
# McNally, Lyra & Passy (2012) well-posed Kelvin-Helmholtz  (scene kh_mcnally)
# ---------------------------------------------------------------------------

#: The formulation, kernel and parameters chosen for kh_mcnally from the
#: measurements of its M(t) error against the Godunov reference (see the
#: scene's docstring); the maintainer wires Scene.defaults to it.
KH_MCNALLY_DEFAULTS = dict(scheme="disph", kernel="wendland_c6", params={"ngb": 100, "av_balsara": 1})


#: The settings chosen for the sharp-interface kh / kh8 scenes (recorded in
#: their metadata['defaults']): the same as kh_mcnally's.  With the library's
#: defaults (cubic spline, 20 neighbours, constant alpha = 1) the seeded mode
#: of kh decays (amplitude x0.15 by t = 1.5 at n = 32); with these it grows
#: x11.3 (SSPH x8.4).  See report/kh_sph/README.md.
KH_DEFAULTS = dict(scheme="disph", kernel="wendland_c6", params={"ngb": 100, "av_balsara": 1})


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


def kh_mcnally(n=128, t_end=1.5, masses="lattice", output_dt=0.1):
    """McNally, Lyra & Passy (2012) well-posed Kelvin-Helmholtz: smooth profiles.

    Periodic unit box, gamma = 5/3, P = 2.5, the smooth density and shear
    profiles of disph.mcnally.initial_conditions (rho 1 / 2, v_x +-0.5,
    L = 0.025) and the seed v_y = 0.01 sin(4 pi x).  The measure is the
    amplitude M(t) of the seeded mode (disph.mcnally.mode_amplitude, volume
    weights m/rho) at t = 0.1, 0.2, ..., 1.5, compared with the Godunov
    reference M(t) of report/reference/kh_mcnally (disph.mcnally.load_reference).

    masses='lattice' (default, as issue 9 specifies): a uniform n x n lattice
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
    from . import mcnally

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


SCENES["kh_mcnally"] = kh_mcnally
