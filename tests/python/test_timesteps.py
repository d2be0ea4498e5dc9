"""Individual time steps (DISPH_PARAM_TIMESTEPS = individual) with the
Saitoh & Makino (2009) limiter, on the point explosion (GDISPH, 24^3, one
thread), against the global step, with the Sedov-Taylor solution as ruler
(the report's common mass-density L1 within 1.5 R and the shock radius):

measured here: global 0.1740 / R error 5.6%, 58 steps of every particle;
individual + limiter 0.1718 / 5.6%, 14.3 updates per particle (1.7x faster
on one thread); without the limiter 0.244 / 33%, and E_tot off by 6% (the
cold gas is overrun by the shock inside its long steps).  At 32^3: 0.1529
against 0.1539 (2.3x faster), without the limiter 0.268 / 44%.
"""
import numpy as np
import pytest

from disph import report, scenes


@pytest.fixture(scope="module")
def runs():
    sc = scenes.sedov_taylor(n=24)
    out = {}
    for name, kw in (("global", dict(timesteps=0)),
                     ("individual", dict(timesteps=1, timestep_limiter=1)),
                     ("no_limiter", dict(timesteps=1, timestep_limiter=0))):
        ctx = sc.make_context(scheme="gdisph", threads=1, **kw)
        t, updates, calls = 0.0, 0.0, 0
        while t < sc.t_end - 1e-12:
            t += ctx.step(sc.t_end - t)
            updates += ctx.stat("updates")
            calls += 1
        st = {f: ctx.get(f) for f in ("pos", "u", "h", "rho")}
        errs, _ = report.sedov_errors(sc, st, t, threads=1)
        out[name] = dict(errs=errs, updates=updates / sc.n, t=t,
                         e=ctx.stat("ekin") + ctx.stat("etherm"), pos=ctx.get("pos"))
    return out


def test_individual_steps_match_the_global_step(runs):
    g, i = runs["global"], runs["individual"]
    assert i["t"] == pytest.approx(g["t"], rel=1e-12)
    assert abs(i["errs"]["rho_mass_l1"] - g["errs"]["rho_mass_l1"]) < 0.05 * g["errs"]["rho_mass_l1"]
    assert i["errs"]["shock_radius"] < 1.2 * g["errs"]["shock_radius"] + 0.01
    assert abs(i["e"] - 1.0) < 0.01  # E = 1 deposited; the global step keeps it to 2e-3
    assert i["updates"] < 0.5 * g["updates"]


def test_without_the_limiter_the_blast_goes_wrong(runs):
    i, nl = runs["individual"], runs["no_limiter"]
    assert nl["errs"]["shock_radius"] > 3 * i["errs"]["shock_radius"]
    assert nl["errs"]["rho_mass_l1"] > 1.2 * i["errs"]["rho_mass_l1"]
    assert abs(nl["e"] - 1.0) > 3 * abs(i["e"] - 1.0)


def test_individual_steps_do_not_depend_on_threads():
    sc = scenes.sedov_taylor(n=17)  # 4913 particles: the neighbour loops run on 2 threads
    pos = []
    for threads in (1, 2):
        ctx = sc.make_context(scheme="gdisph", threads=threads, timesteps=1)
        ctx.step(0.005)
        pos.append(ctx.get("pos").tobytes() + ctx.get("u").tobytes())
    assert pos[0] == pos[1]


@pytest.mark.parametrize("timesteps", [0, 1])
def test_a_short_final_step_is_not_a_stall(timesteps):
    """A run that advances to t_end ends with whatever is left, possibly far
    below DT_STALL (1e-9) times its largest step.  That step is dt_max's, not
    a particle's: both integrators take it (the individual one used to stop
    with "below DT_STALL", naming a particle that did not set it), and a
    particle that does ask for a stalled step still stops the run."""
    sc = scenes.sedov_taylor(n=8)
    ctx = sc.make_context(scheme="gdisph", threads=1, timesteps=timesteps)
    dt = ctx.step(sc.t_end)
    t0 = ctx.stat("time")
    tiny = 1e-12 * dt
    assert ctx.step(tiny) == tiny
    assert ctx.stat("time") == t0 + tiny
    ctx.set_param("dt_min", sc.t_end)  # now the particles' own steps are too short
    with pytest.raises(Exception, match="below DT_MIN.*particle"):
        ctx.step(sc.t_end)
    assert ctx.stat("time") == t0 + tiny
