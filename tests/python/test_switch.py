"""The viscosity switches (DISPH_PARAM_AV_SWITCH): Morris & Monaghan (1997)
and Cullen & Dehnen (2010).

* In a steady shear flow (v_x = 0.5 sin 2 pi y, uniform P, 2D lattice) there
  is no compression, so the switch must let alpha fall to its floor and keep
  the kinetic energy; constant alpha = 1 dissipates it.  Measured at
  t = 0.5, n = 32^2, DISPH: alpha = 1 keeps 72% of E_kin, Cullen 93.5%
  (alpha 0.020 = the floor everywhere), Morris 85% (alpha ~0.1, still decaying
  on tau = 2h/(0.2 c)).
* At Sod's shock (a converging flow) alpha must rise well above its floor:
  measured max alpha 0.35 (Cullen: alpha_loc = 2 H^2 A / (v_sig^2 + H^2 A)
  for this Mach 1.7 shock) and 0.97 (Morris), while the undisturbed gas
  ahead of the shock stays at the floor (Cullen).
* Results are bitwise identical for 1 and 2 threads with a switch on.
"""
import numpy as np
import pytest

import disph
from disph import scenes


def _shear(n=32):
    g = (np.arange(n) + 0.5) / n
    x, y = np.meshgrid(g, g, indexing="ij")
    pos = np.column_stack([x.ravel(), y.ravel(), np.zeros(n * n)])
    vel = np.zeros_like(pos)
    vel[:, 0] = 0.5 * np.sin(2 * np.pi * pos[:, 1])
    return pos, vel, 1.0 / n**2


def _run_shear(sw, t_end=0.5):
    pos, vel, m = _shear()
    ctx = disph.Context(scheme="disph", dim=2, box=1.0, periodic=True, gamma=5.0 / 3.0,
                        av_switch=sw)
    ctx.set_particles(pos, vel, mass=m, u=2.5 / (2.0 / 3.0), h=1.2 / 32)
    e0 = 0.5 * m * np.sum(vel[:, 0] ** 2)
    t = 0.0
    while t < t_end:
        t += ctx.step(t_end - t)
    return ctx, ctx.stat("ekin") / e0


def test_switch_lets_alpha_decay_in_shear():
    _, keep_const = _run_shear(0)
    ctx_c, keep_cullen = _run_shear(2)
    ctx_m, keep_morris = _run_shear(1)
    a_c, a_m = ctx_c.get("alpha"), ctx_m.get("alpha")
    amin = ctx_c.get_param("av_alpha_min")
    assert np.median(a_c) < 1.5 * amin
    assert np.median(a_m) < 0.2
    assert keep_cullen > keep_const + 0.15, (keep_cullen, keep_const)
    assert keep_morris > keep_const + 0.08, (keep_morris, keep_const)


@pytest.mark.parametrize("sw,lo", [(1, 0.5), (2, 0.15)])
def test_switch_raises_alpha_at_a_shock(sw, lo):
    sc = scenes.sod_1d(n=200)
    ctx = sc.make_context(scheme="disph", av_switch=sw)
    t = 0.0
    while t < 0.1 - 1e-12:
        t += ctx.step(0.1 - t)
    x, a = ctx.get("pos")[:, 0], ctx.get("alpha")
    amin = ctx.get_param("av_alpha_min")
    assert a.max() > lo
    # the shocks of the interfaces at x = +-0.5 (periodic box [-1, 1)) are near
    # |x| = 0.5 + 1.75 t; the low-density gas beyond them has never been compressed
    # (beyond one more support radius 2h = 0.08 of the shock's precursor)
    ahead = np.abs(x) > 0.5 + 1.75 * 0.1 + 0.15
    assert ahead.sum() > 5
    if sw == 2:
        assert np.all(a[ahead] == amin)
    else:
        # Morris decays from alpha = 1 towards the floor as exp(-t / tau),
        # tau = 2h / (0.2 c), c = sqrt(1.4 * 0.1 / 0.125) ahead of the shock
        tau = 2.0 * ctx.get("h")[ahead] / (0.2 * np.sqrt(1.4 * 0.1 / 0.125))
        want = amin + (1.0 - amin) * np.exp(-0.1 / tau)
        assert np.all(np.abs(a[ahead] - want) < 0.01), (a[ahead], want)


def test_switch_results_do_not_depend_on_threads():
    out = []
    for threads in (1, 2):
        sc = scenes.sod_1d(n=100)
        ctx = sc.make_context(scheme="ssph", av_switch=2, threads=threads)
        for _ in range(20):
            ctx.step(1.0)
        out.append((ctx.get("alpha").tobytes(), ctx.get("acc").tobytes()))
    assert out[0] == out[1]


@pytest.mark.parametrize("sw", [1, 2])
def test_switch_follows_the_particles_through_the_re_sort(sw):
    """alpha must not depend on where a particle sits in memory.  With an
    active subset that holds every particle the library keeps every result
    attached to its particle through the re-sort; without one, the results
    are left in place and recomputed.  The Cullen & Dehnen switch reads two
    of them before they are recomputed (vsig and div v of the last passes),
    so both runs must agree bit for bit.  (They did not, by up to 0.055 in
    alpha after 5 steps, while those two stayed in their memory slots.)"""
    rng = np.random.default_rng(3)
    n1 = 24
    g = (np.arange(n1) + 0.5) / n1
    x, y = np.meshgrid(g, g, indexing="ij")
    pos = np.column_stack([x.ravel(), y.ravel()]) + 0.1 / n1 * (rng.random((n1 * n1, 2)) - 0.5)
    # a flow that moves particles across key boundaries (their slots change)
    vel = 2.0 * np.column_stack([np.sin(2 * np.pi * pos[:, 1]), 0.3 * np.cos(2 * np.pi * pos[:, 0])])
    out = []
    for subset in (False, True):
        ctx = disph.Context(scheme="disph", dim=2, box=1.0, periodic=True, av_switch=sw)
        n = len(pos)
        ctx.set_particles(pos, vel, mass=1.0 / n, u=1.0, h=1.5 / n1)
        if subset:
            ctx.set_active(np.arange(n))
        for _ in range(5):
            ctx.step(2e-3)
        out.append((ctx.get("alpha"), ctx.get("vel")))
    assert not np.array_equal(out[0][0], np.full(len(pos), out[0][0][0]))  # alpha varies
    assert np.array_equal(out[0][0], out[1][0])
    assert np.array_equal(out[0][1], out[1][1])
