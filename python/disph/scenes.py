"""The standard test problems as :class:`Scene` objects (each set-up is described
in its function's docstring; ``python -m disph scenes`` lists them all).

Every scene function takes a resolution ``n`` and scheme-independent physical
arguments and returns particles plus the parameters the problem needs; the
formulation (SSPH / DISPH) and the kernel are chosen when running it::

    sc = disph.scenes.sod_1d(n=400)
    ctx = sc.make_context(scheme="disph")        # particles already set
    sim = disph.Simulation(sc, scheme="ssph", out_dir="out")

All scenes but Rayleigh-Taylor use equal-mass particles on lattices
(different spacings in regions of different density) and u = P / ((gamma - 1)
rho) from the region's nominal density (the lattice densities are exact by
construction and recorded in ``metadata``).  Rayleigh-Taylor uses one lattice
with masses proportional to the density, and each formulation starts from
its own SPH hydrostatic balance (``Scene.equilibrium``).  A scene switches on
only what it needs: gravity (``ext_acc_y``) and walls (``flags``) only in
Rayleigh-Taylor, no Balsara switch anywhere, dim = 1 for the 1D tube.  A
scene may name the formulation, kernel and parameters that ``python -m disph
run`` uses unless told otherwise (``Scene.defaults``; Rayleigh-Taylor does).

Scenes: sod1d, sod3d, square, kh, kh8, rt, sedov, blob (see :data:`SCENES`).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from . import kernels

# the library's default neighbour numbers (disph_kernel_default_ngb), used
# only for the starting guess of h (the library solves h itself)
DEFAULT_NGB = {k: tuple(kernels.default_ngb(k, d) for d in (1, 2, 3)) for k in kernels.KERNELS}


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
    # non-ideal equations of state (see "Scenes with materials" at the end):
    # {id: (eos name, {params})} given to Context.set_material, and the
    # per-particle material id (int32); None = material 0, the ideal gas
    materials: Optional[dict] = None
    material: Optional[np.ndarray] = None
    #: (scene, scheme, kernel, context kwargs) -> the initial u that this
    #: formulation needs (Rayleigh-Taylor: its own hydrostatic balance), or
    #: None for ``u`` as it is; used by make_context
    equilibrium: Optional[Callable] = None
    #: what ``python -m disph run`` uses when not told otherwise:
    #: {"scheme": ..., "kernel": ..., "params": {library parameter: value}}
    defaults: dict = field(default_factory=dict)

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
        u = self.u if self.equilibrium is None else self.equilibrium(self, scheme, kernel, kw)
        ctx = Context(**kw)
        for mid, (eos, eos_params) in (self.materials or {}).items():
            ctx.set_material(mid, eos, **eos_params)
        ctx.set_particles(self.pos, self.vel, self.mass, u,
                          self.h_guess(kernel, kw.get("ngb")), flags=self.flags)
        if self.material is not None:
            ctx.set_field("material", self.material)
        if self.materials and scheme in ("gdisph", "disph_eos") and self.rho0 is not None:
            ctx.set_field("z", eos_initial_z(self, ctx))
        elif scheme == "gdisph" and self.rho0 is not None:
            ctx.set_field("z", self.initial_z(ctx.get_param("zeta"), u))
        return ctx

    def initial_u(self, scheme="disph", kernel="cubic", **overrides):
        """The u that make_context(scheme, kernel, **overrides) starts from:
        ``u``, or what ``equilibrium`` makes of it."""
        if self.equilibrium is None:
            return self.u
        kw = self.context_kwargs(scheme, kernel, **overrides)
        return self.equilibrium(self, scheme, kernel, kw)

    def initial_z(self, zeta, u=None):
        """GDISPH's Z = P^zeta dV of the set-up, ((g-1) m u)^zeta (m/rho0)^(1-zeta)
        (without rho0 the library starts from the SSPH volume instead)."""
        g = self.gamma
        u = self.u if u is None else u
        return ((g - 1.0) * self.mass * u) ** zeta * (self.mass / self.rho0) ** (1.0 - zeta)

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


def kelvin_helmholtz_8(n=128, **kw):
    """Kelvin-Helmholtz with density contrast 8 (SM13's high-contrast case)."""
    kw.setdefault("contrast", 8.0)
    return kelvin_helmholtz(n=n, **kw)


# ---------------------------------------------------------------------------
# Rayleigh-Taylor
# ---------------------------------------------------------------------------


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
    disph.rt_linear.compressible gives the scene's exact linear problem."""
    from . import rt_linear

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
    (disph.hydrostatic.balance_rows on a periodic strip of the lattice),
    cached per formulation, kernel and parameters; the balance's details
    (residual, iterations) go to cache['info']."""
    from . import hydrostatic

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
    acceleration vanishes in every fluid and wall row (disph.hydrostatic),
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
    disph.rt_linear.compressible, 1.4619 for the defaults);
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
    from . import rt_linear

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
        # a point explosion: GDISPH (zeta = 0.1); DISPH with zeta = 1 heats the
        # cold gas ahead of the shock (its q is dominated by hot neighbours):
        # the report's Sedov density error does not fall with n for it
        defaults={"scheme": "gdisph", "kernel": "cubic", "params": {}},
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
    """[(name, first paragraph of the docstring)] of every scene."""
    out = []
    for name, f in SCENES.items():
        doc = (f.__doc__ or "").strip().split("\n\n")[0]
        out.append((name, " ".join(line.strip() for line in doc.splitlines())))
    return out


from .gresho import gresho_chan  # noqa: E402  (gresho.py uses the helpers above)

SCENES["gresho"] = gresho_chan


# ---------------------------------------------------------------------------
# Scenes with materials (non-ideal equations of state, libdisph 0.3)
# ---------------------------------------------------------------------------
#
# A Scene with ``materials = {id: (eos, {params})}`` and a per-particle
# ``material`` array gets those EOS in make_context (Context.set_material,
# then set_field('material', ...)); the formulations with an evolved weight
# (gdisph, disph_eos) start from Z = (P_EOS(rho0, u) + P_REF)^zeta m / rho0
# (eos_initial_z).  The plain DISPH formulation is the ideal-gas one and
# refuses these scenes (DisphUnsupportedError at the first density pass).
# Each scene's metadata names the formulation to run it with by default
# ('default_scheme': disph_eos).

from . import eos_ref as _eos_ref  # noqa: E402

#: Tillotson granite's A (Pa): the P_REF the rock scenes use with disph_eos
#: (the pressure-weighted volume Y = (P + P_REF) dV needs P + P_REF > 0 at
#: the free surfaces and tension states, where P is floored at 0)
GRANITE_A = 1.8e10


#: P_FLOOR of the rock scenes (SI, Pa), slightly above 0 rather than the
#: library default 0: libdisph 0.3's gdisph / disph_eos take the volume
#: rate for their weight update as -du/dt / (P / rho) (scheme_weighted.h,
#: weighted_end_forces), which is 0/0 = NaN for a particle whose pressure was
#: floored to exactly 0 (the run then stops with 'rho = -nan').  1 Pa is
#: 1e-10 of the scenes' pressures and changes nothing else.
P_FLOOR_ROCK = 1.0


def eos_initial_z(scene, ctx):
    """Z = (P + P_REF)^zeta m / rho0 with P = max(P_EOS(rho0, u), P_FLOOR) of
    each particle's material (zeta = 1 for disph_eos): the evolved weight of
    gdisph / disph_eos for the scene's own density rather than the library's
    SSPH start."""
    zeta = 1.0 if ctx.scheme == "disph_eos" else ctx.get_param("zeta")
    pref, pfl = ctx.get_param("p_ref"), ctx.get_param("p_floor")
    mat = np.zeros(scene.n, dtype=np.int32) if scene.material is None else scene.material
    P = np.empty(scene.n)
    for mid in np.unique(mat):
        sel = mat == mid
        P[sel] = ctx.eos(int(mid), scene.rho0[sel], scene.u[sel])[0]
    P = np.maximum(P, pfl)
    return (P + pref) ** zeta * scene.mass / scene.rho0


@functools.lru_cache(maxsize=16)
def lattice_density_bias(dim, kernel="cubic"):
    """Relative bias rho_SPH / rho_lattice - 1 of the SPH density of an
    infinite uniform (square / cubic) lattice with the kernel's default
    neighbour number (number-density h, the same for every formulation on
    a uniform equal-mass lattice).  It is scale-free; for the cubic spline
    it is 0 in 1D and -5.0e-4 in 2D.  For a stiff material that is a
    pressure offset of K x bias (K = rho dP/drho: 1.3e11 Pa for iron,
    so -6e7 Pa), which the EOS scenes remove by setting u from the SPH
    density instead of the lattice's."""
    from .core import Context

    side = {1: 64, 2: 32, 3: 12}[dim]
    pos = lattice((0.0,) * dim, (1.0,) * dim, (side,) * dim)
    N = pos.shape[0]
    with Context(scheme="ssph", kernel=kernel, dim=dim, box=1.0, periodic=True) as ctx:
        ctx.set_particles(pos, None, 1.0 / N, 1.0,
                          kernels.h_guess(N, dim, DEFAULT_NGB[kernel][dim - 1]))
        return float(np.mean(ctx.density()["rho"]) - 1.0)


def _u_at_pressure(eos, rho, p0, u_lo=0.0, u_hi=None):
    """u with eos.pressure(rho, u) = p0 (brentq on u; eos an eos_ref object)."""
    from scipy.optimize import brentq

    f = lambda u: float(eos.pressure(rho, u)) - p0  # noqa: E731
    if u_hi is None:
        u_hi = 1.0
        while f(u_hi) < 0:
            u_hi *= 2.0
    return brentq(f, u_lo, u_hi, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500)


def _tillotson_eos(name):
    return _eos_ref.Tillotson("ice" if name == "water_ice" else name)


def contact_eos(n=48, p0=5.0e9, outer="granite", inner="iron", t_end=None, p_ref=None,
                crossings=3.0):
    """2D two-material contact at pressure equilibrium: an iron square
    |x|, |y| < 0.25 m in granite (Tillotson, SI units), periodic box
    [-0.5, 0.5)^2 m, P = p0 (5 GPa) everywhere, v = 0.

    Equal masses m = rho0_granite / n^2 on square lattices: spacing 1/n
    outside (density 2680), round(0.5 n sqrt(7800/2680)) per side inside,
    one fewer if that lattice is so dense that its cold pressure exceeds
    p0 / 2 (lattice densities: n = 16: 7077, 24: 7444, 32: 7632, 48: 7821,
    64: 7917; the exact answer is whatever density the lattice has).  u
    of each material solves P_EOS(rho, u) = p0 (brentq with disph.eos_ref)
    at rho = the lattice density times 1 + lattice_density_bias (the
    cubic-spline SPH density of the lattice, -5e-4), so the SPH start is in
    equilibrium to rounding inside each region: without that correction
    iron would start 6e7 Pa (1 % of p0) below the granite.  t_end defaults
    to `crossings` (3) sound-crossing times of the iron square (0.5 m /
    c_iron, c_iron = 4.1 km/s: 1.2e-4 s each).  The hydrostatic-square
    measures of the report apply (the exact answer is the initial state).

    P_REF (library parameter p_ref) matters only for disph_eos and gdisph.
    Default (None): the larger Tillotson A of the two materials (iron:
    1.28e11 Pa), so that ev = rho dP/drho / (P + P_REF) <= ~1 in both: with
    P_REF = 0 or A_granite = 1.8e10 (ev = 6.7 in iron) disph_eos's evolved
    Y runs away at the iron corners within 2-8 % of t_end (u -> 0, the
    time step collapses; measured at n = 32).

    p0 = 5e9 Pa rather than 1e9: at 1e9 the thermal u of the materials is
    so small against the cold pressure that SSPH's interface particles,
    whose smoothed densities are 20-30 % off, lose all their u in the first
    ~20 steps (u -> 0, time step -> 0: SSPH cannot finish the run)."""
    n = max(4, int(n) // 4 * 4)
    mo, mi = _tillotson_eos(outer), _tillotson_eos(inner)
    if p_ref is None:
        p_ref = max(mo.mat.A, mi.mat.A)
    rho_out = mo.mat.rho0
    d_out = 1.0 / n
    m = rho_out * d_out ** 2
    n_in = int(round(0.5 * n * np.sqrt(mi.mat.rho0 / rho_out)))
    # a lattice denser than rho0 has a cold pressure A mu + B mu^2 that u > 0
    # cannot lower: keep it below p0 / 2 (one column fewer; n = 16: 13, not 14)
    if mi.pressure(m * n_in * n_in / 0.25, 0.0) > 0.5 * p0:
        n_in -= 1
    outer_pos = lattice((-0.5, -0.5), (0.5, 0.5), (n, n))
    keep = ~((np.abs(outer_pos[:, 0]) < 0.25) & (np.abs(outer_pos[:, 1]) < 0.25))
    outer_pos = outer_pos[keep]
    inner_pos = lattice((-0.25, -0.25), (0.25, 0.25), (n_in, n_in))
    pos = np.concatenate([inner_pos, outer_pos])
    N = pos.shape[0]
    nin = inner_pos.shape[0]
    rho_in_lat = m * n_in * n_in / 0.25
    bias = lattice_density_bias(2, "cubic")
    rho_in, rho_o = rho_in_lat * (1 + bias), rho_out * (1 + bias)
    u_in = _u_at_pressure(mi, rho_in, p0)
    u_out = _u_at_pressure(mo, rho_o, p0)
    rho = np.concatenate([np.full(nin, rho_in), np.full(N - nin, rho_o)])
    u = np.concatenate([np.full(nin, u_in), np.full(N - nin, u_out)])
    material = np.zeros(N, dtype=np.int32)
    material[:nin] = 1
    c_in = float(mi.sound_speed(rho_in, u_in))
    c_out = float(mo.sound_speed(rho_o, u_out))
    t_cross = 0.5 / c_in
    if t_end is None:
        t_end = crossings * t_cross
    h = _h_from_density(np.concatenate([np.full(nin, rho_in_lat), np.full(N - nin, rho_out)]) / m, 2)
    meta = dict(rho_in=rho_in, rho_out=rho_o, rho_in_lattice=rho_in_lat, rho_out_lattice=rho_out,
                lattice_bias=bias, pressure=p0, u_in=u_in, u_out=u_out, inner=inner, outer=outer,
                half_size=0.25, n_inner=nin, inner_index=(0, nin), sound_speed_in=c_in,
                sound_speed_out=c_out, sound_crossing_time=t_cross, n_side_inner=n_in,
                default_scheme="disph_eos")
    return Scene(
        name="contact_eos", rho0=rho, dim=2, pos=pos, vel=_vec(N), mass=np.full(N, m), u=u, h=h,
        params={"p_ref": p_ref, "p_floor": P_FLOOR_ROCK}, t_end=t_end,
        box=(np.array([-0.5, -0.5, 0.0]), np.array([0.5, 0.5, 1.0])), periodic=(True, True, False),
        outputs=tuple(np.linspace(0.0, t_end, 5)[1:-1]), metadata=meta,
        materials={0: (outer, {}), 1: (inner, {})}, material=material,
        description="2D %s square (rho %.0f) in %s (rho %.0f) at P = %.3g Pa, Tillotson, SI"
        % (inner, rho_in, outer, rho_o, p0))


#: the scaled water shock tube of disph.exact_stiffened.water_shock_tube()
STIFFENED_TUBE = dict(rho_l=1.0, p_l=5.0 / 3.0, rho_r=1.0, p_r=1.0 / 6000.0, gamma=4.4, p_inf=1.0)


def stiffened_tube(n=200, t_end=0.1, p_ref=4.4, p_floor=1e-12):
    """1D stiffened-gas (water-like) shock tube: the scaled problem of
    disph.exact_stiffened.water_shock_tube() (Saurel & Abgrall 1999 water,
    gamma = 4.4, p_inf = 1 in units of 6e8 Pa): rho = 1 on both sides, at
    rest, p_L = 5/3, p_R = 1/6000, u = (p + gamma p_inf) / ((gamma - 1) rho).
    Periodic box [-1, 1) with the high state in |x| < 0.5 (two mirror-image
    Riemann problems, like sod_1d; independent until the rarefaction heads
    meet at t = 0.146), t_end = 0.1.  Equal spacing 1/n (equal masses, since
    the densities are equal); the exact solution is
    disph.exact_stiffened.StiffenedRiemannSolver (star p* = 0.7596,
    u* = 0.2990, rho*_L = 0.9098, rho*_R = 1.1334).

    p_ref: DISPH_PARAM_P_REF for disph_eos / gdisph, by default gamma p_inf
    = 4.4, which keeps ev = rho dP/drho / (P + P_REF) = (P + gamma p_inf) /
    (P + P_REF) <= 1 for every P >= 0.  Measured (n = 100, 200): P_REF = 0
    fails within 3 steps (P + P_REF <= 0 next to the initial pressure jump,
    where y = sum Y W mixes the two sides' Y 1e4 : 1); P_REF = p_inf = 1
    (ev = 4.4 on the right) runs but its star pressure is 28 % / 14 % high;
    P_REF = 2 gives 0.08 % / 0.01 %, 4.4 and 20 the same as SSPH.
    p_floor: 1e-12 rather than 0 (see P_FLOOR_ROCK: gdisph's predicted
    states touch P = 0 next to the jump)."""
    n = max(8, int(n) // 2 * 2)
    w = STIFFENED_TUBE
    g, pinf = w["gamma"], w["p_inf"]
    x = _centres(-1.0, 1.0, 2 * n)
    N = x.size
    pos = _vec(N)
    pos[:, 0] = x
    high = np.abs(x) < 0.5
    rho = np.where(high, w["rho_l"], w["rho_r"])
    p = np.where(high, w["p_l"], w["p_r"])
    eos = _eos_ref.StiffenedGas(g, pinf)
    u = eos.internal_energy(rho, p)
    m = 1.0 / n
    h = _h_from_density(rho / m, 1)
    meta = dict(STIFFENED_TUBE, centre=0.0, half_width=0.5, n_high=n, dx_high=1.0 / n,
                dx_low=1.0 / n, reference="exact_stiffened", default_scheme="disph_eos")
    return Scene(
        name="stiffened_tube", rho0=rho.copy(), dim=1, pos=pos, vel=_vec(N), mass=np.full(N, m),
        u=u, h=h, params={"p_ref": p_ref, "p_floor": p_floor}, t_end=t_end,
        box=(np.array([-1.0, 0.0, 0.0]), np.array([1.0, 1.0, 1.0])), periodic=(True, False, False),
        outputs=(t_end / 2,), metadata=meta,
        materials={0: ("stiffened", {"gamma": g, "p_inf": pinf})},
        material=np.zeros(N, dtype=np.int32),
        description="1D stiffened-gas tube (water, gamma 4.4, p_inf 1; p %g / %g), periodic, "
        "two interfaces" % (w["p_l"], w["p_r"]))


def impact_1d(n=200, v_imp=1000.0, u0=1.0e2, length=1.0, material="granite", t_end=None,
              p_ref=GRANITE_A, p_floor=P_FLOOR_ROCK):
    """1D planar symmetric impact: two slabs of Tillotson granite (SI), each
    `length` (1 m) long, x in [-L, 0) moving at +v_imp and [0, L) at -v_imp
    (v_imp = 1 km/s), both at rho0 = 2680 kg/m^3 and u0 = 100 J/kg (cold
    branch: P(rho0, u0) = (a + b/omega) rho0 u0 = 4.8e5 Pa, 4e-5 of the
    shocked pressure at 1 km/s).  Open box: free surfaces at x = -+L.

    Two shocks run out from the contact at D = U_s - v_imp; the reference
    is disph.hugoniot.tillotson_hugoniot (the shocked state at rest and U_s).
    The free surfaces release the small initial pressure at once: that
    release runs inward at c0 + v_imp and meets the shocks at
    t_meet = L / (D + c0 + v_imp) (1.5e-4 s at 1 km/s); t_end defaults to
    0.9 t_meet, so the shocks still run into undisturbed material.  Behind
    the release the granite is slightly expanded, in tension, and its
    pressure floored (p_floor, counted in ctx.stat('p_floored')).
    n: particles per metre (equal spacing, equal masses).  P_REF = A of
    granite (1.8e10 Pa) by default, for disph_eos / gdisph, whose weight
    Y = (P + P_REF) dV must stay positive where P is floored at ~0;
    P_FLOOR = 1 Pa (see P_FLOOR_ROCK)."""
    from .hugoniot import tillotson_hugoniot

    n = max(8, int(n))
    eos = _tillotson_eos(material)
    rho0 = eos.mat.rho0
    L = float(length)
    x = _centres(-L, L, 2 * n)
    N = x.size
    pos = _vec(N)
    pos[:, 0] = x
    vel = _vec(N)
    vel[:, 0] = np.where(x < 0, v_imp, -v_imp)
    m = rho0 * L / n
    u = np.full(N, float(u0))
    hs = tillotson_hugoniot(material, v_imp, u0=u0)
    D = hs.U_s - v_imp
    c0 = float(eos.sound_speed(rho0, u0))
    t_meet = L / (D + c0 + v_imp)
    if t_end is None:
        t_end = 0.9 * t_meet
    h = _h_from_density(np.full(N, rho0) / m, 1)
    p_init = float(eos.pressure(rho0, u0))
    meta = dict(material=material, rho0=rho0, u0=u0, v_imp=v_imp, length=L, p_init=p_init,
                c0=c0, t_meet=t_meet, rho_s=hs.rho, p_s=hs.p, u_s=hs.u, U_s=hs.U_s,
                shock_speed_lab=D, reference="hugoniot", default_scheme="disph_eos")
    return Scene(
        name="impact_1d", rho0=np.full(N, rho0), dim=1, pos=pos, vel=vel, mass=np.full(N, m),
        u=u, h=h, params={"p_ref": p_ref, "p_floor": p_floor}, t_end=t_end,
        box=(np.array([-2 * L, 0.0, 0.0]), np.array([2 * L, 1.0, 1.0])),
        periodic=(False, False, False), outputs=tuple(np.linspace(0, t_end, 5)[1:-1]),
        metadata=meta, materials={0: (material, {})}, material=np.zeros(N, dtype=np.int32),
        description="1D symmetric %s impact at +-%g m/s, Hugoniot P_s = %.4g Pa, U_s = %.4g m/s"
        % (material, v_imp, hs.p, hs.U_s))


def impact_2d(n=64, v_imp=3000.0, radius=0.1, projectile="iron", target="granite", u0=1.0e2,
              t_end=None, p_ref=None, p_floor=P_FLOOR_ROCK):
    """2D demonstration impact (SI): a `projectile` disc (iron, radius 0.1 m)
    moving at v_imp (3 km/s) straight down onto a `target` slab (granite)
    x in [-0.5, 0.5), y in [-0.5, 0) m, both at their Tillotson rho0 and
    u0 = 100 J/kg (cold branch, P ~ 5e5 Pa at rho0).  Open box, no gravity:
    free surfaces everywhere (tension is floored at p_floor = 1 Pa and
    counted).  P_REF: the larger Tillotson A (iron, 1.28e11 Pa; see
    contact_eos).  Equal masses: spacing 1/n in the target, 1/(n sqrt(rho_p /
    rho_t)) in the projectile.  t_end: the disc's own diameter of travel
    (2 R / v_imp = 6.7e-5 s).  No error measure: energy and momentum drift.

    What a planet-scale giant impact still needs beyond this scene:
    self-gravity (the library's forces are hydrodynamic plus a constant
    external field; G is not used), an ANEOS-like tabulated EOS with phase
    changes (pass it through Context.set_material_callback / the C
    disph_eos_fn: the callback takes whole batches), far larger N (1e6-1e8
    particles in 3D; this 2D demo has ~3000), individual (block) time steps
    for the large range of sound speeds and densities together with a
    domain decomposition (each exists: DISPH_PARAM_TIMESTEPS and disph.mpi,
    but not yet both in one run), plus material strength for small
    bodies."""
    n = max(8, int(n))
    mp, mt = _tillotson_eos(projectile), _tillotson_eos(target)
    if p_ref is None:
        p_ref = max(mp.mat.A, mt.mat.A)
    rho_t, rho_p = mt.mat.rho0, mp.mat.rho0
    d_t = 1.0 / n
    m = rho_t * d_t ** 2
    slab = lattice((-0.5, -0.5), (0.5, 0.0), (n, n // 2))
    d_p = d_t / np.sqrt(rho_p / rho_t)
    k = int(np.ceil(radius / d_p))
    disc = lattice((-k * d_p, -k * d_p), (k * d_p, k * d_p), (2 * k, 2 * k))
    disc = disc[np.hypot(disc[:, 0], disc[:, 1]) < radius]
    rho_p_lat = m / d_p ** 2
    disc[:, 1] += radius + d_t  # one target spacing above the surface
    pos = np.concatenate([slab, disc])
    N = pos.shape[0]
    ns = slab.shape[0]
    material = np.zeros(N, dtype=np.int32)
    material[ns:] = 1
    rho = np.where(material == 1, rho_p_lat, rho_t)
    u = np.full(N, float(u0))
    vel = _vec(N)
    vel[ns:, 1] = -v_imp
    if t_end is None:
        t_end = 2 * radius / v_imp
    h = _h_from_density(rho / m, 2)
    lo = np.array([-1.0, -1.0, 0.0])
    hi = np.array([1.0, 1.0, 1.0])
    meta = dict(projectile=projectile, target=target, v_imp=v_imp, radius=radius, u0=u0,
                rho_target=rho_t, rho_projectile=rho_p_lat, n_target=ns, projectile_index=(ns, N),
                default_scheme="disph_eos")
    return Scene(
        name="impact_2d", rho0=rho, dim=2, pos=pos, vel=vel, mass=np.full(N, m), u=u, h=h,
        params={"p_ref": p_ref, "p_floor": p_floor}, t_end=t_end, box=(lo, hi),
        periodic=(False, False, False), outputs=tuple(np.linspace(0, t_end, 4)[1:-1]),
        metadata=meta, materials={0: (target, {}), 1: (projectile, {})}, material=material,
        description="2D %s disc (R = %g m) onto a %s slab at %g m/s, Tillotson, SI (demo)"
        % (projectile, radius, target, v_imp))


SCENES.update({"contact_eos": contact_eos, "stiffened_tube": stiffened_tube,
               "impact_1d": impact_1d, "impact_2d": impact_2d})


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
