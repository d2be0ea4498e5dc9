"""No silent failure: the stall detector, a u floor that neither stalls nor
hides the energy it adds, GDISPH's Z following a caller's change of u, and
non-finite outputs reported instead of returned.

* A particle given v = 1e6 (the sound speed is ~1) cuts the Courant step by
  ~1e6: with DT_STALL = 1e-3 the next step stops with DISPH_ERR_NONPHYSICAL
  naming that particle, the Courant criterion and its neighbours.
* A fast-expanding 1D gas (v = 1500 x) cools everywhere (du/dt < 0); with U_FLOOR
  above the current u every kick is clipped to the floor.  The floored
  particles must not bind the energy criterion (the step stays the Courant /
  force one instead of ~C_ENERGY u / |du/dt|), and the energy the floor adds
  is counted: E_kin + E_therm - E_CLIPPED stays the initial energy to the
  leapfrog error.
* set_field('u', 2 u) under GDISPH multiplies Z by 2^zeta (the u part of
  its kick; volume unchanged), which is what a fresh start from the same
  state gives.
* SSPH with densities ~1e-170 squares rho to below the double range: the
  force pass must stop with DISPH_ERR_NONPHYSICAL naming the particle, not
  return NaN.
"""
import numpy as np
import pytest

import disph
from disph import scenes


def _sod(n=100, **kw):
    sc = scenes.sod_1d(n=n)
    return sc, sc.make_context(scheme="disph", **kw)


def test_stall_detector_names_particle_and_cause():
    sc, ctx = _sod(dt_stall=1e-3)
    for _ in range(5):
        ctx.step(1.0)
    vel = ctx.get("vel")
    vel[17, 0] = 1e6
    ctx.set_field("vel", vel)
    with pytest.raises(disph.DisphError) as e:
        ctx.step(1.0)
    msg = str(e.value)
    assert "DT_STALL" in msg and "particle 17" in msg and "Courant" in msg, msg
    assert "neighbours within 2h" in msg, msg


def test_dt_min():
    sc, ctx = _sod(dt_min=1.0)
    with pytest.raises(disph.DisphError) as e:
        ctx.step(1.0)
    assert "DT_MIN" in str(e.value)


def _expanding(u_floor):
    n = 200
    x = (np.arange(n) + 0.5) / n - 0.5
    pos = np.column_stack([x, np.zeros(n), np.zeros(n)])
    vel = np.column_stack([1500.0 * x, np.zeros(n), np.zeros(n)])
    ctx = disph.Context(scheme="ssph", dim=1, gamma=1.4, u_floor=u_floor, av_alpha=0.0)
    ctx.set_particles(pos, vel, mass=1.0 / n, u=1.0, h=1.0 / n)
    return ctx


def test_u_floor_does_not_stall_and_is_counted():
    ctx = _expanding(2.0)  # above u = 1: every kick is lifted to the floor
    e0 = ctx.stat("ekin") + ctx.stat("etherm")
    ctx.step(1.0)
    for _ in range(3):
        # the step the Courant and force criteria allow, from the state it starts from
        h, a = ctx.get("h"), np.abs(ctx.get("acc")[:, 0])
        ratio = np.full_like(h, np.inf)
        ratio[a > 0] = 2 * h[a > 0] / a[a > 0]
        allowed = min(ctx.get("dt").min(), np.min(ctx.get_param("c_force") * np.sqrt(ratio)))
        energy = np.min(ctx.get_param("c_energy") * ctx.get("u") / np.abs(ctx.get("dudt")))
        assert energy < 0.5 * allowed  # the energy criterion would bind, were it applied
        dt = ctx.step(1.0)
        assert dt == pytest.approx(allowed, rel=1e-12)
    assert np.all(ctx.get("u") >= 2.0)
    assert ctx.stat("e_clipped") > 0.9 * (2.0 - 1.0) * 1.0  # at least the first lift
    e1 = ctx.stat("ekin") + ctx.stat("etherm") - ctx.stat("e_clipped")
    assert abs(e1 - e0) < 1e-3 * e0, (e0, e1)


def test_gdisph_z_follows_a_change_of_u():
    sc = scenes.hydrostatic_square(n=16)
    ctx = sc.make_context(scheme="gdisph")
    ctx.compute_density()
    z0 = ctx.get("z")
    zeta = ctx.get_param("zeta")
    ctx.set_field("u", 2.0 * sc.u)
    z1 = ctx.get("z")
    assert np.allclose(z1 / z0, 2.0 ** zeta, rtol=1e-14, atol=0)


def test_non_finite_output_is_an_error():
    n = 32
    x = (np.arange(n) + 0.5) / n
    pos = np.column_stack([x, np.zeros(n), np.zeros(n)])
    ctx = disph.Context(scheme="ssph", dim=1, box=1.0, periodic=True, gamma=1.4)
    ctx.set_particles(pos, None, mass=1e-170 / n, u=1.0 + 0.1 * np.sin(2 * np.pi * x), h=1.0 / n)
    ctx.compute_density()
    try:
        ctx.compute_forces()
    except disph.DisphError as e:
        assert "non-finite" in str(e) and "particle" in str(e)
    else:  # if it does succeed, every output must be finite
        assert np.all(np.isfinite(ctx.get("acc"))) and np.all(np.isfinite(ctx.get("dudt")))


@pytest.mark.parametrize("scheme", ["gdisph", "disph_eos"])
def test_pressure_floored_to_zero_keeps_the_weight_finite(scheme):
    # granite slabs at rho0 with u ~ 0: the free surfaces' pressures floor at
    # P_FLOOR = 0, where the volume rate -duh / (P/rho) was 0/0 (NaN in Z)
    sc = scenes.get_scene("impact_1d", n=100, p_floor=0.0)
    ctx = sc.make_context(scheme=scheme)
    for _ in range(20):
        ctx.step(sc.t_end)
    assert ctx.stat("p_floored") > 0
    assert np.all(np.isfinite(ctx.get("z"))) and np.all(ctx.get("z") > 0)


def test_degenerate_input_names_the_cause():
    for pos, cause in ((np.array([[0.3, 0, 0]]), "no neighbour"),
                       (np.array([[0.3, 0, 0], [0.3, 0, 0]]), "coincides")):
        ctx = disph.Context(dim=1, scheme="ssph")
        ctx.set_particles(pos, None, 1.0, 1.0, 0.1)
        with pytest.raises(disph.DisphError) as e:
            ctx.compute_density()
        assert cause in str(e.value), str(e.value)


@pytest.mark.parametrize("timesteps", [0, 1])  # the global and the individual steps
def test_u_collapse_stops_before_the_double_range_ends(timesteps):
    ctx = _expanding(0.0)
    ctx.set_param("timesteps", timesteps)
    ctx.set_field("u", np.full(ctx.n, 3e-280))
    with pytest.raises(disph.DisphError) as e:
        for _ in range(50):
            ctx.step(1.0)
    assert "collapsed" in str(e.value) and "particle" in str(e.value), str(e.value)
    assert np.all(ctx.get("u") >= 1e-280)  # the state before the failing step
