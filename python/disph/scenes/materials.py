"""Scenes with materials (non-ideal equations of state, libdisph 0.3).

A Scene with ``materials = {id: (eos, {params})}`` and a per-particle
``material`` array gets those EOS in make_context (Context.set_material,
then set_field('material', ...)); the formulations with an evolved weight
(gdisph, disph_eos) start from Z = (P_EOS(rho0, u) + P_REF)^zeta m / rho0
(eos_initial_z).  The plain DISPH formulation is the ideal-gas one and
refuses these scenes (DisphUnsupportedError at the first density pass).
Each scene's metadata names the formulation to run it with by default
('default_scheme': disph_eos).
"""
from __future__ import annotations

import functools

import numpy as np

from .. import kernels
from ..core import Context
from ..exact import eos_ref as _eos_ref
from ..exact.hugoniot import tillotson_hugoniot
from ..scene import DEFAULT_NGB, Scene, eos_initial_z  # noqa: F401  (eos_initial_z: disph.scenes.eos_initial_z)
from .layout import _centres, _h_from_density, _vec, lattice
from .registry import register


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


@register("contact_eos")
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
    of each material solves P_EOS(rho, u) = p0 (brentq with disph.exact.eos_ref)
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


#: the scaled water shock tube of disph.exact.stiffened.water_shock_tube()
STIFFENED_TUBE = dict(rho_l=1.0, p_l=5.0 / 3.0, rho_r=1.0, p_r=1.0 / 6000.0, gamma=4.4, p_inf=1.0)


@register("stiffened_tube")
def stiffened_tube(n=200, t_end=0.1, p_ref=4.4, p_floor=1e-12):
    """1D stiffened-gas (water-like) shock tube: the scaled problem of
    disph.exact.stiffened.water_shock_tube() (Saurel & Abgrall 1999 water,
    gamma = 4.4, p_inf = 1 in units of 6e8 Pa): rho = 1 on both sides, at
    rest, p_L = 5/3, p_R = 1/6000, u = (p + gamma p_inf) / ((gamma - 1) rho).
    Periodic box [-1, 1) with the high state in |x| < 0.5 (two mirror-image
    Riemann problems, like sod_1d; independent until the rarefaction heads
    meet at t = 0.146), t_end = 0.1.  Equal spacing 1/n (equal masses, since
    the densities are equal); the exact solution is
    disph.exact.stiffened.StiffenedRiemannSolver (star p* = 0.7596,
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


@register("impact_1d")
def impact_1d(n=200, v_imp=1000.0, u0=1.0e2, length=1.0, material="granite", t_end=None,
              p_ref=GRANITE_A, p_floor=P_FLOOR_ROCK):
    """1D planar symmetric impact: two slabs of Tillotson granite (SI), each
    `length` (1 m) long, x in [-L, 0) moving at +v_imp and [0, L) at -v_imp
    (v_imp = 1 km/s), both at rho0 = 2680 kg/m^3 and u0 = 100 J/kg (cold
    branch: P(rho0, u0) = (a + b/omega) rho0 u0 = 4.8e5 Pa, 4e-5 of the
    shocked pressure at 1 km/s).  Open box: free surfaces at x = -+L.

    Two shocks run out from the contact at D = U_s - v_imp; the reference
    is disph.exact.hugoniot.tillotson_hugoniot (the shocked state at rest and U_s).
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


@register("impact_2d")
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
