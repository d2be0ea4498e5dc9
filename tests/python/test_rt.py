"""Rayleigh-Taylor physics (disph.scenes.rayleigh_taylor): SPH hydrostatic
equilibrium at t = 0, growth of the seeded mode, walls that hold, and the
scene's defaults reaching ``python -m disph run``.

Every test runs the scene's default configuration (scenes.RT_DEFAULTS:
DISPH, Wendland C6 with 80 neighbours, Cullen & Dehnen switch) unless it
says otherwise.  On the scene as it was before (two lattices of equal-mass
particles meeting at y = 0.5, the analytic u), |a_y| reached 9.7 g (DISPH)
and 67 g (SSPH) at the interface at t = 0, the unseeded fluid reached
speeds of 0.017 by t = 0.25 (DISPH, n = 64, cubic; 0.026 with this
configuration), and the seeded mode did not grow.
"""
import os
import subprocess
import sys

import numpy as np
import pytest

import disph
from disph import analysis, scenes
from disph.cli import run_configuration

G = 0.5
DEF = scenes.RT_DEFAULTS


def _ctx(sc, scheme=None, **over):
    params = dict(DEF["params"])
    params.update(over)
    return sc.make_context(scheme=scheme or DEF["scheme"], kernel=DEF["kernel"], threads=2,
                           **params)


def _advance(ctx, t):
    while ctx.stat("time") < t - 1e-12:
        ctx.step(t - ctx.stat("time"))


# Round-off here: a particle's pair terms are each ~ P / (rho h) and add up
# (in absolute value) to ~ 200 g at n = 32 with 80 neighbours; they cancel
# to zero, so double-precision sums leave ~ 1e-16 x 200 g x a few ~ 1e-13 g.
# Measured (n = 32): max |a| = 6.2e-14 g (DISPH), 5.7e-14 g (GDISPH),
# 6.4e-14 g (SSPH) over all fluid particles, both components (the old
# scene: 9.7 g, 9.6 g, 67 g).
ROUND_OFF = 1e-12 * G


@pytest.mark.parametrize("scheme", ["disph", "gdisph", "ssph"])
def test_initial_acceleration_is_round_off(scheme):
    """Without the seed, every fluid particle's acceleration at t = 0 (the
    interface rows included) is round-off: the scene starts from each
    formulation's own SPH hydrostatic balance."""
    sc = scenes.rayleigh_taylor(n=32, amplitude=0.0)
    ctx = _ctx(sc, scheme)
    ctx.compute_density()
    ctx.compute_forces()
    a = ctx.get("acc")
    fluid = sc.flags == 0
    assert np.abs(a[fluid, :2]).max() < ROUND_OFF
    assert np.abs(ctx.get("dudt")[fluid]).max() == 0.0  # v = 0
    ctx.close()


def test_balance_follows_the_parameters():
    """The balance is solved for the parameters the context gets: the u of
    DISPH with grad-h terms off is not the u with them on (they differ by up
    to 1.4e-3), each is in balance (measured 4.9e-14 g with, 6.8e-14 g
    without), and the u balanced with grad-h leaves |a_y| = 0.066 g
    without."""
    sc = scenes.rayleigh_taylor(n=32, amplitude=0.0)
    fluid = sc.flags == 0
    out = {}
    for gradh in (True, False):
        ctx = _ctx(sc, gradh=gradh)
        ctx.compute_density()
        ctx.compute_forces()
        out[gradh] = (ctx.get("u"), np.abs(ctx.get("acc")[fluid, 1]).max())
        ctx.close()
    assert out[False][1] < ROUND_OFF and out[True][1] < ROUND_OFF
    assert np.abs(out[True][0] / out[False][0] - 1).max() > 1e-6
    ctx = disph.Context(**sc.context_kwargs(DEF["scheme"], DEF["kernel"], threads=2,
                                            **dict(DEF["params"], gradh=False)))
    ctx.set_particles(sc.pos, sc.vel, sc.mass, out[True][0], sc.h_guess(DEF["kernel"], 80),
                      flags=sc.flags)
    ctx.compute_density()
    ctx.compute_forces()
    assert np.abs(ctx.get("acc")[fluid, 1]).max() > 1e-6 * G
    ctx.close()


def test_unseeded_state_stays_at_rest_and_walls_hold():
    """Without the seed nothing moves: after t = 2 (2.9 / sigma) every fluid
    speed is still at round-off (measured max |v| = 1.1e-14, displacements
    5e-15; the old scene: 0.017-0.026 by t = 0.25), the wall particles have
    not moved, and the two fluids are where they were."""
    sc = scenes.rayleigh_taylor(n=32, amplitude=0.0)
    ctx = _ctx(sc)
    _advance(ctx, 2.0)
    v = ctx.get("vel")
    fluid = sc.flags == 0
    assert np.abs(v[fluid]).max() < 1e-12
    pos = ctx.get("pos")
    np.testing.assert_array_equal(pos[~fluid], sc.pos[~fluid])
    assert np.abs(pos[fluid] - sc.pos[fluid]).max() < 1e-12
    ctx.close()


def test_seeded_mode_grows():
    """The seeded mode (v_y = 2e-3 cos(kx) at the interface, the linear
    eigenmode of the incompressible problem) grows by t = 2 / sigma (sigma =
    1.4619, the exact linear rate, disph.exact.rt_linear): the ideal amplitude
    ratio is cosh(2) = 3.76; measured 3.36 at n = 32 (cosh fit sigma =
    1.367, 0.935 sigma).  The bound 2.5 is cosh(1.57), a growth rate of
    0.78 sigma; on the old scene the same measure gave 0.022 with its cubic
    kernel and 2.31 with this configuration (its seed, mode amplitude
    0.021)."""
    sc = scenes.rayleigh_taylor(n=32)
    sig = sc.metadata["growth_rate"]
    ctx = _ctx(sc)
    fluid = sc.flags == 0
    m = sc.mass
    ctx.compute_density()
    a0 = analysis.rt_mode_amplitude(ctx.get("pos"), ctx.get("vel"), m, ctx.get("rho"), fluid)
    assert a0 == pytest.approx(sc.metadata["amplitude"], rel=1e-2)
    ts, amps = [0.0], [a0]
    for j in range(1, 11):
        _advance(ctx, 0.2 * j / sig)
        ts.append(ctx.stat("time"))
        amps.append(analysis.rt_mode_amplitude(ctx.get("pos"), ctx.get("vel"), m, ctx.get("rho"),
                                               fluid))
    ratio = amps[-1] / amps[0]
    assert ratio > 2.5
    assert ratio < np.cosh(2.0) * 1.05  # no faster than the inviscid sharp interface
    s = analysis.fit_cosh_growth_rate(ts, amps, 0.5 / sig)
    assert 0.8 * sig < s < 1.05 * sig
    ctx.close()


@pytest.mark.slow
def test_walls_hold_in_the_nonlinear_phase():
    """With a seed ten times the default the heavy spike reaches the bottom
    wall by t = 5: no fluid particle crosses y = 0 or y = 1 (measured: the
    fluid stays in [0.0031, 0.9928] at n = 32, rows at 1/64 and 63/64 at
    t = 0; the heavy fluid's lowest particle at 0.0031, the light fluid's
    highest at 0.78), and the wall particles stay where they were."""
    sc = scenes.rayleigh_taylor(n=32, amplitude=0.02)
    ctx = _ctx(sc)
    fluid = sc.flags == 0
    lo, hi = 1.0, 0.0
    for t in np.arange(0.5, 5.01, 0.5):
        _advance(ctx, t)
        y = ctx.get("pos")[fluid, 1]
        lo, hi = min(lo, y.min()), max(hi, y.max())
    assert 0.0 < lo and hi < 1.0
    np.testing.assert_array_equal(ctx.get("pos")[~fluid], sc.pos[~fluid])
    # the fingers are nonlinear by then: heavy fluid well below the interface
    heavy = sc.pos[:, 1] > 0.5
    assert ctx.get("pos")[heavy & fluid, 1].min() < 0.3
    ctx.close()


def test_run_uses_the_scene_defaults():
    sc = scenes.rayleigh_taylor(n=32)
    assert run_configuration(sc) == (DEF["scheme"], DEF["kernel"], DEF["params"])
    assert run_configuration(sc, "ssph", "cubic", [("av_switch", 0.0)]) == (
        "ssph", "cubic", dict(DEF["params"], av_switch=0.0))
    assert run_configuration(scenes.sod_1d(n=64)) == ("disph", "cubic", {})


def test_cli_run_rt_takes_the_defaults(tmp_path):
    out = tmp_path / "rt"
    r = subprocess.run([sys.executable, "-m", "disph", "run", "rt", "--n", "32", "--t-end", "0.05",
                        "--out", str(out), "--threads", "1", "--no-progress"],
                       capture_output=True, text=True, env=dict(os.environ))
    assert r.returncode == 0, r.stderr
    from disph import snapshot

    s = snapshot.read_snapshot(snapshot.snapshot_paths(str(out))[-1])
    assert (s.scheme, s.kernel) == (DEF["scheme"], DEF["kernel"])
    for k, v in DEF["params"].items():
        assert s.params[k] == v


def test_linear_growth_rate_reference():
    """disph.exact.rt_linear: the compressible rate of the scene (1.46190) is
    converged in the RK4 steps (200 against 800: 1e-11 apart), tends to the
    incompressible rate with walls as p0 grows (p0 = 1e4: 2.5e-6 apart, the
    compressibility g / (k c^2) then being 1e-5), and that tends to
    sqrt(A g k) for deep layers; the scene carries them in its metadata."""
    from disph.exact import rt_linear

    s = rt_linear.compressible()
    assert s == pytest.approx(rt_linear.compressible(steps=800), rel=1e-9)
    assert rt_linear.compressible(p0=1e4) == pytest.approx(rt_linear.incompressible(), rel=1e-5)
    assert s > rt_linear.incompressible() * 1.005  # compressibility raises the rate here
    assert rt_linear.incompressible(d_h=5.0, d_l=5.0) == pytest.approx(
        np.sqrt(0.5 * 4 * np.pi / 3.0), rel=1e-12)
    m = scenes.rayleigh_taylor(n=32).metadata
    assert m["growth_rate"] == s and m["growth_rate_incompressible"] == rt_linear.incompressible()
