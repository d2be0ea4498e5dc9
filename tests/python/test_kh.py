"""Kelvin-Helmholtz (issue 9): the smooth McNally, Lyra & Passy (2012) scene
kh_mcnally against the committed Godunov reference, the sharp-interface kh
scene with its chosen default settings, and the colour-field mixing measure.

Numbers measured on this branch with the defaults the two scenes name in
metadata['defaults'] (DISPH, Wendland C6, 100 neighbours, alpha = 1 with the
Balsara switch, grad-h on as in every Context):

* kh_mcnally, n = 64: M(1) = 0.047310 against the reference 0.047493
  (relative difference -0.0038); bound 0.03.  Wendland C4 with 80 neighbours
  gives -0.026, the library's defaults (cubic spline, 20 neighbours,
  constant alpha = 1) -0.93: the mode does not grow at this resolution.
* kh, n = 32: seeded-mode amplitude at t = 1.5 over t = 0 = 11.3; bound 4.
  With the library's defaults it is 0.15 (never above 1.12 over
  0 <= t <= 1.5): constant alpha = 1 with the cubic spline damps the shear
  layer, as on the old main.
"""
import numpy as np
import pytest

import disph
from disph import analysis, report, scenes
from disph.exact import mcnally


def _defaults(sc):
    """The scene's chosen settings: Scene.defaults where the class has it,
    else metadata['defaults'] ({} on a checkout without either)."""
    d = getattr(sc, "defaults", None) or sc.metadata.get("defaults") or {}
    return d.get("scheme", "disph"), d.get("kernel", "cubic"), dict(d.get("params", {}))


# ------------------------------------------------------------ kh_mcnally ----

def test_kh_mcnally_set_up():
    """Uniform n x n lattice, m = rho(y)/n^2, McNally's profiles and seed."""
    n = 32
    sc = scenes.get_scene("kh_mcnally", n=n)
    assert sc.n == n * n and sc.dim == 2 and sc.periodic[:2] == (True, True)
    y = sc.pos[:, 1]
    rho, vx = mcnally.initial_conditions(y)
    np.testing.assert_allclose(sc.mass, rho / n ** 2, rtol=1e-14)
    np.testing.assert_allclose(sc.vel[:, 0], vx, rtol=1e-14)
    np.testing.assert_allclose(sc.vel[:, 1], mcnally.vy_seed(sc.pos[:, 0]), rtol=1e-14)
    np.testing.assert_allclose((sc.gamma - 1.0) * rho * sc.u, mcnally.PRESSURE, rtol=1e-14)
    assert sc.metadata["mode_times"][0] == pytest.approx(0.1)
    assert sc.metadata["mode_times"][-1] == pytest.approx(1.5)
    assert mcnally.mode_amplitude(sc.pos[:, 0], y, sc.vel[:, 1], sc.mass / rho) == pytest.approx(0.01)


def test_kh_mcnally_disph_starts_in_exact_pressure_balance():
    """On the lattice m u is uniform, so DISPH's q and P are uniform and,
    without viscosity, every particle starts with zero acceleration (measured
    |a| < 5e-14); SSPH's mass-density sum is not exact across the smooth
    interfaces and pushes particles at t = 0 (measured max |a_y| = 2.2 at
    n = 64 with the cubic spline)."""
    sc = scenes.kh_mcnally(n=64)
    acc = {}
    for scheme in ("disph", "ssph"):
        ctx = sc.make_context(scheme=scheme, gradh=False, av_alpha=0.0)
        acc[scheme] = np.abs(ctx.forces()[0][:, :2]).max()
        ctx.close()
    assert acc["disph"] < 1e-11
    assert acc["ssph"] > 0.5


def test_kh_mcnally_m_error_of_the_reference_is_zero():
    t, M = mcnally.load_reference()[512]
    err, _ = report.kh_mcnally_error(t, M)
    assert err == pytest.approx(0.0, abs=1e-15)
    err, t_at = report.kh_mcnally_error(t, np.where(np.isclose(t, 1.2), 1.1, 1.0) * M)
    assert err == pytest.approx(0.1) and t_at == pytest.approx(1.2)


def test_kh_mcnally_m_at_t1_with_the_defaults():
    """n = 64 with the scene's defaults: M(1) within 3 % of the Godunov
    reference (measured: see the module docstring)."""
    sc = scenes.kh_mcnally(n=64, t_end=1.0)
    scheme, kernel, params = _defaults(sc)
    ctx = sc.make_context(scheme=scheme, kernel=kernel, threads=2, **params)
    while ctx.stat("time") < 1.0 - 1e-12:
        ctx.step(1.0 - ctx.stat("time"))
    M1 = report.kh_mcnally_sampler(ctx, 1.0)
    ref = float(report.kh_mcnally_reference(1.0))
    assert abs(M1 / ref - 1.0) < 0.03, (M1, ref)


# ------------------------------------------------- kh (sharp interface) ----

def test_kh_grows_with_its_defaults():
    """kh at n = 32 with its defaults: the seeded mode's amplitude at t = 1.5
    is more than 4x its t = 0 value.  The threshold: linear theory gives
    e^(sigma t) ~ 7000 by t = 1.5 (sigma = 5.9), so the mode saturates
    (amplitude ~ 0.1, 10x the weighted seed 0.0105) well before; 4x leaves
    room for SPH's slower growth and is far above what a damped run shows
    (<= 1.12 at any t with the library's defaults)."""
    sc = scenes.kelvin_helmholtz(n=32, t_end=1.5)
    scheme, kernel, params = _defaults(sc)
    ctx = sc.make_context(scheme=scheme, kernel=kernel, threads=2, **params)
    a0 = analysis.kh_mode_amplitude(sc.pos, sc.vel, sc.mass, ctx.density()["rho"])
    while ctx.stat("time") < 1.5 - 1e-12:
        ctx.step(1.5 - ctx.stat("time"))
    a1 = analysis.kh_mode_amplitude(ctx.get("pos"), ctx.get("vel"), sc.mass, ctx.get("rho"))
    assert a1 / a0 > 4.0, (a0, a1)


# ------------------------------------------------------ mixing measure ----

def test_mixing_fraction_of_flat_interfaces():
    """Two flat interfaces on a lattice: the colour field is 0 / 1 away from
    them and crosses 0.1..0.9 within the kernel support: the mixed area is
    two strips narrower than two supports each (4 h per interface), wider
    than one lattice row; a uniform colour is never mixed; the field is
    periodic (the same for a shifted box)."""
    n = 64
    pos = scenes.lattice((0.0, 0.0), (1.0, 1.0), (n, n))
    y = pos[:, 1]
    colour = ((y > 0.25) & (y < 0.75)).astype(float)
    h = np.full(pos.shape[0], disph.kernels.h_guess(n * n, 2, 20))
    m = np.full(pos.shape[0], 1.0 / n ** 2)
    f = analysis.mixing_fraction(pos, h, m, colour)
    assert 2 * (1.0 / n) < f < 2 * 4 * h[0]
    c, _, yc = analysis.colour_field_periodic(pos, h, m, colour)
    assert np.all(c[:, np.abs(yc - 0.5) < 0.15] > 1 - 1e-12)
    assert np.all(c[:, np.abs(yc - 0.5) > 0.35] < 1e-12)
    assert analysis.mixing_fraction(pos, h, m, np.ones_like(colour)) == 0.0
    shifted = pos.copy()
    shifted[:, 1] = np.mod(shifted[:, 1] + 0.5, 1.0)
    assert analysis.mixing_fraction(shifted, h, m, colour) == pytest.approx(f)
