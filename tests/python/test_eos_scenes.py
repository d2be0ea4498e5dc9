"""The scenes with non-ideal equations of state (disph.scenes: contact_eos,
stiffened_tube, impact_1d, impact_2d) against their references, at small
sizes.  Every bound was set after measuring; the measured value is in the
comment next to it (2 threads, libdisph 0.3.0, cubic spline, default
neighbour number, no grad-h unless stated)."""
import numpy as np
import pytest

import disph
from disph import report, scenes
from disph.analysis import eos as eos_analysis


def _run(scene, scheme, gradh=False, t_end=None, **params):
    res = report.run_scene(scene, report.Formulation(scheme, scheme, gradh),
                           scene.t_end if t_end is None else t_end, threads=2, params=params)
    assert res.ok, res.message
    return res


# ------------------------------------------------------------ the contact ----

@pytest.fixture(scope="module")
def contact24():
    """contact_eos at n = 24 (832 particles) to its default t_end (3 sound
    crossings of the iron square), SSPH and DISPH_EOS: ~1 s together."""
    out = {}
    for s in ("ssph", "disph_eos"):
        sc = scenes.contact_eos(n=24)
        res = _run(sc, s)
        out[s] = report.square_errors(sc, res.state)
    return out


def test_contact_disph_eos_keeps_the_square(contact24):
    """Measured at n = 24: shape error SSPH 0.0653, DISPH_EOS 0.0233 (the
    initial lattice scores 0.0063), a ratio of 2.8; at n = 16 the ratio is
    2.8 too (0.0874 / 0.0316).  Bound: a factor 2."""
    e_s, e_d = contact24["ssph"][0]["shape_l1"], contact24["disph_eos"][0]["shape_l1"]
    assert e_d * 2.0 < e_s, (e_d, e_s)


def test_contact_disph_eos_stays_at_rest(contact24):
    """Measured at n = 24: volume-weighted mean speed SSPH 36.9 m/s, DISPH_EOS
    3.55 m/s (ratio 10.4); max |v| 109 against 13.7 m/s.  Bound: a factor 5
    in the mean speed, and DISPH_EOS's largest speed below 30 m/s (0.7 % of
    the iron sound speed)."""
    (v_s, x_s), (v_d, x_d) = contact24["ssph"], contact24["disph_eos"]
    assert v_d["v_l1"] * 5.0 < v_s["v_l1"], (v_d["v_l1"], v_s["v_l1"])
    assert x_d["max_speed"] < 30.0, x_d["max_speed"]


def test_contact_starts_in_equilibrium():
    """u is solved from the EOS at the SPH density of the lattices, so the
    interiors of both materials start at P0 to rounding (measured 3e-14
    relative) for SSPH and DISPH_EOS alike; bound 1e-10 (without the
    lattice-bias correction iron would be 1 % off)."""
    sc = scenes.contact_eos(n=24)
    m = sc.metadata
    r = np.max(np.abs(sc.pos[:, :2]), axis=1)
    deep_in = r < 0.25 - 0.15   # more than a kernel support from the interface
    deep_out = r > 0.25 + 0.15
    for s in ("ssph", "disph_eos"):
        ctx = sc.make_context(scheme=s, threads=2)
        P = ctx.density()["p"]
        ctx.close()
        assert np.allclose(P[deep_in], m["pressure"], rtol=1e-10, atol=0), s
        assert np.allclose(P[deep_out], m["pressure"], rtol=1e-10, atol=0), s


def test_disph_refuses_non_ideal_materials():
    sc = scenes.contact_eos(n=16)
    ctx = sc.make_context(scheme="disph", threads=2)
    with pytest.raises(disph.DisphUnsupportedError, match="ideal-gas formulation"):
        ctx.compute_density()
    ctx.close()


def test_contact_pref_of_granite_is_not_enough():
    """The scene's default P_REF is iron's A (1.28e11 Pa).  With A of granite
    (1.8e10 Pa; ev = rho dP/drho / (P + P_REF) = 6.7 in iron) DISPH_EOS's
    evolved Y runs away at the iron corners: measured at n = 16, u -> 0 and
    t = 0.17 t_end after 2000 steps (the default runs to t_end in 105).
    Bound: not past half of t_end within 600 steps."""
    sc = scenes.contact_eos(n=16, p_ref=scenes.GRANITE_A)
    ctx = sc.make_context(scheme="disph_eos", threads=2)
    try:
        while ctx.stat("steps") < 600 and ctx.stat("time") < sc.t_end:
            ctx.step(sc.t_end - ctx.stat("time"))
    except disph.DisphError:
        pass
    assert ctx.stat("time") < 0.5 * sc.t_end
    ctx.close()


# ------------------------------------------------------- the water tube ----

def _tube(n, scheme="disph_eos", **kw):
    sc = scenes.stiffened_tube(n=n, **kw)
    res = _run(sc, scheme)
    return eos_analysis.tube_errors(sc, res.state, sc.t_end)


def test_tube_disph_eos_converges_to_the_exact_solution():
    """L1 density of DISPH_EOS (P_REF = gamma p_inf = 4.4) against
    StiffenedRiemannSolver, measured: n = 100 0.004618, n = 200 0.002552
    (order 0.86; n = 1600: 3.4e-4, order 0.97 over 100-1600).  The bound
    0.0036 lies between them: n = 200 meets it, n = 100 does not."""
    e100, _ = _tube(100)
    e200, x200 = _tube(200)
    assert e200["rho_l1"] < 0.0036 < e100["rho_l1"], (e100["rho_l1"], e200["rho_l1"])
    # star pressure of the plateau: measured 1.2e-4 relative at n = 200
    # (and 0.14 with P_REF = p_inf = 1, see the next test); bound 1 %
    assert abs(x200["p_star_rel"]) < 0.01, x200


def test_tube_pref_of_p_inf_is_not_enough():
    """P_REF = p_inf = 1 (ev = 4.4 in the low-pressure gas): the star
    pressure comes out 14 % high at n = 200 (measured 0.1415); bound: above
    the default's 1 %."""
    _, x = _tube(200, p_ref=1.0)
    assert x["p_star_rel"] > 0.01, x


def test_callback_stiffened_gas_equals_the_builtin():
    """A Python callback with the stiffened-gas formulas gives the built-in
    EOS's densities, forces and du/dt (to 1e-12 relative) after a few steps
    of the tube, for each formulation that takes an EOS (measured: bitwise
    equal for all three; the bound allows for sqrt(c^2) round trips)."""
    g, pinf = 4.4, 1.0

    def stiffened(rho, u):
        P = (g - 1.0) * rho * u - g * pinf
        return P, np.sqrt(g * (P + pinf) / rho), (g - 1.0) * u, (g - 1.0) * rho

    for scheme in ("ssph", "gdisph", "disph_eos"):
        out = []
        for cb in (False, True):
            sc = scenes.stiffened_tube(n=100)
            ctx = sc.make_context(scheme=scheme, threads=2)
            if cb:
                ctx.set_material_callback(0, stiffened)
                if sc.rho0 is not None and scheme != "ssph":
                    ctx.set_field("z", scenes.eos_initial_z(sc, ctx))
            for _ in range(5):
                ctx.step(sc.t_end)
            out.append({k: ctx.get(k) for k in ("rho", "p", "acc", "dudt", "u")})
            assert ctx.material(0)[0] == ("callback" if cb else "stiffened")
            ctx.close()
        for k in out[0]:
            a, b = out[0][k], out[1][k]
            scale = np.max(np.abs(a))
            assert np.max(np.abs(a - b)) <= 1e-12 * scale, (scheme, k, np.max(np.abs(a - b)) / scale)


# --------------------------------------------------------- the impact ----

def _impact(n, v_imp, scheme="disph_eos"):
    sc = scenes.impact_1d(n=n, v_imp=v_imp)
    ts = report._impact_sample_times(sc, True)
    res = report.run_scene(sc, report.Formulation(scheme, scheme, False), sc.t_end, threads=2,
                           sample_times=ts, sampler=report._impact_sampler)
    assert res.ok, res.message
    return sc, report._impact_measure(sc, res, True, 2)


def test_impact_shocked_state_is_the_hugoniot():
    """DISPH_EOS at n = 100 per metre, 1 km/s: measured relative errors
    P 1.4e-4, rho 1.2e-4, U_s 4.5e-4 (n = 200: 2.4e-5, 1.5e-5, 1.1e-4); at
    2 km/s P 5.6e-5, U_s 2.0e-4 (n = 200: 6.9e-5, 6e-6).  Bounds: X = 0.05 % for the pressure, 0.2 %
    for U_s (the front is smeared over ~3 particles and located at 4 times)."""
    for v in (1000.0, 2000.0):
        sc, (err, extra) = _impact(100, v)
        assert err["p_rel"] < 5e-4, (v, err)
        assert err["us_rel"] < 2e-3, (v, err)
        # the free surfaces are in tension behind their release, and the
        # floor is counted (measured at 0.8 t_end: 46 of 200 particles at
        # 1 km/s, 38 at 2 km/s)
        assert extra["p_floored"][-1] > 0


def test_impact_2d_conserves_momentum_and_energy():
    """impact_2d at n = 24 for 20 steps (0.39 t_end) with DISPH_EOS: momentum
    to rounding (measured 4.8e-16 of |p_y|), energy to the time-integration
    error of the impact (measured 1.2e-4 of the total; the default run,
    n = 64 to t_end: 8.8e-5).  Bounds 1e-12 and 1e-3."""
    sc = scenes.impact_2d(n=24)
    ctx = sc.make_context(scheme="disph_eos", threads=2)
    s0 = ctx.stats()
    for _ in range(20):
        ctx.step(sc.t_end)
    s1 = ctx.stats()
    ctx.close()
    p0 = abs(s0["mom_y"])
    assert abs(s1["mom_y"] - s0["mom_y"]) < 1e-12 * p0 and abs(s1["mom_x"]) < 1e-12 * p0
    e0, e1 = s0["ekin"] + s0["etherm"], s1["ekin"] + s1["etherm"]
    assert abs(e1 - e0) < 1e-3 * e0


# ---------------------------------------------- every scene's defaults ----

@pytest.mark.parametrize("name", ["contact_eos", "stiffened_tube", "impact_1d", "impact_2d"])
def test_scene_defaults_run(name):
    """Each scene at its default size runs a few steps with its own
    formulation and with the others that take an EOS."""
    sc = scenes.get_scene(name)
    assert sc.materials and sc.material is not None and sc.material.shape == (sc.n,)
    for scheme in ("ssph", "gdisph", "disph_eos"):
        ctx = sc.make_context(scheme=scheme, threads=2)
        assert np.array_equal(ctx.get("material"), sc.material)
        for _ in range(3):
            ctx.step(sc.t_end)
        assert np.all(np.isfinite(ctx.get("acc"))) and np.all(ctx.get("u") > 0)
        ctx.close()
