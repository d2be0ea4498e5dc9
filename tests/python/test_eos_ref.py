"""The pure-numpy reference EOS (disph.exact.eos_ref), the stiffened-gas exact
Riemann solver (disph.exact.stiffened) and the Rankine-Hugoniot solver
(disph.exact.hugoniot).  None of them touches the C library; these tests check
them against hand arithmetic, finite differences, limits and each other.
Each test can fail: the tolerances are stated next to them."""
import math
import zlib

import numpy as np
import pytest

from disph.exact import eos_ref
from disph.exact.eos_ref import TILLOTSON, IdealGas, StiffenedGas, Tillotson

GRANITE = TILLOTSON["granite"]


# ---------------------------------------------------------------------------
# Tillotson: hand-computed pressures for granite, one (rho, u) per branch
# (rho0 2680, a 0.5, b 1.3, A = B = 1.8e10, u0 1.6e7, u_iv 3.5e6,
#  u_cv 1.8e7, alpha = beta = 5).  The literals were evaluated separately
#  with `bc -l` from the same arithmetic.
# ---------------------------------------------------------------------------
def test_granite_compressed_by_hand():
    # eta = 1.2, u = 1e6: mu = 0.2, omega = 1 + 1e6/(1.6e7 * 1.44)
    rho, u = 1.2 * 2680.0, 1.0e6
    omega = 1.0 + 1.0e6 / (1.6e7 * 1.2 ** 2)
    p_hand = (0.5 + 1.3 / omega) * rho * u + 1.8e10 * 0.2 + 1.8e10 * 0.2 ** 2
    assert p_hand == pytest.approx(9.934889850249584e9, rel=1e-14)
    eos = Tillotson("granite")
    assert eos.branch(rho, u) == "compressed"
    assert eos.pressure(rho, u) == pytest.approx(p_hand, rel=1e-14)


def test_granite_hot_expanded_by_hand():
    # eta = 0.5, u = 3e7 (> u_cv): mu = -0.5, nu = 1, omega = 1 + 3e7/(1.6e7/4) = 8.5
    rho, u = 0.5 * 2680.0, 3.0e7
    omega = 8.5
    p_hand = 0.5 * rho * u + (1.3 * rho * u / omega + 1.8e10 * (-0.5) * math.exp(-5.0 * 1.0)) \
        * math.exp(-5.0 * 1.0 ** 2)
    assert p_hand == pytest.approx(2.0141017884181809e10, rel=1e-14)
    eos = Tillotson("granite")
    assert eos.branch(rho, u) == "hot_expanded"
    assert eos.pressure(rho, u) == pytest.approx(p_hand, rel=1e-14)


def test_granite_hybrid_by_hand():
    # eta = 0.8, u = 1e7 (u_iv < u < u_cv): mu = -0.2, nu = 0.25,
    # omega = 1 + 1e7/(1.6e7 * 0.64) = 1.9765625, W = (1e7 - 3.5e6)/(1.8e7 - 3.5e6)
    rho, u = 0.8 * 2680.0, 1.0e7
    omega = 1.9765625
    p_c = (0.5 + 1.3 / omega) * rho * u + 1.8e10 * (-0.2) + 1.8e10 * 0.04
    p_e = 0.5 * rho * u + (1.3 * rho * u / omega + 1.8e10 * (-0.2) * math.exp(-5.0 * 0.25)) \
        * math.exp(-5.0 * 0.25 ** 2)
    w = 6.5e6 / 1.45e7
    p_hand = w * p_e + (1.0 - w) * p_c
    assert p_c == pytest.approx(2.1941249011857708e10, rel=1e-14)
    assert p_e == pytest.approx(2.0282093170999536e10, rel=1e-14)
    assert p_hand == pytest.approx(2.1197489496990251e10, rel=1e-14)
    eos = Tillotson("granite")
    assert eos.branch(rho, u) == "hybrid"
    assert eos.pressure(rho, u) == pytest.approx(p_hand, rel=1e-14)


def test_granite_cold_expanded_by_hand_is_tension():
    # eta = 0.9, u = 1e5 (< u_iv): mu = -0.1, omega = 1 + 1e5/(1.6e7 * 0.81); P < 0
    rho, u = 0.9 * 2680.0, 1.0e5
    omega = 1.0 + 1.0e5 / (1.6e7 * 0.81)
    p_hand = (0.5 + 1.3 / omega) * rho * u + 1.8e10 * (-0.1) + 1.8e10 * 0.01
    assert p_hand == pytest.approx(-1.188240918836141e9, rel=1e-14)
    eos = Tillotson("granite")
    assert eos.branch(rho, u) == "cold_expanded"
    assert eos.pressure(rho, u) == pytest.approx(p_hand, rel=1e-14)
    assert eos.pressure(rho, u) < 0


def test_branch_boundaries():
    eos = Tillotson(GRANITE)
    r0, uiv, ucv = GRANITE.rho0, GRANITE.u_iv, GRANITE.u_cv
    assert eos.branch(r0, 5 * ucv) == "compressed"  # eta = 1 belongs to the condensed form
    assert eos.branch(0.9 * r0, uiv) == "cold_expanded"
    assert eos.branch(0.9 * r0, np.nextafter(uiv, np.inf)) == "hybrid"
    assert eos.branch(0.9 * r0, ucv) == "hot_expanded"
    assert list(eos.branch_code([1.1 * r0, 0.5 * r0, 0.5 * r0, 0.5 * r0],
                                [1e9, 0.0, 1e7, 1e8])) == [0, 1, 2, 3]
    with pytest.raises(ValueError):
        Tillotson("unobtainium")


# ---------------------------------------------------------------------------
# Tillotson: continuity
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["iron", "granite", "basalt", "ice"])
def test_continuity_across_eta_one(name):
    """P and dP/drho are continuous across eta = 1: below u_iv (both sides use
    P_c) and also for u in the hybrid and hot ranges (P_e = P_c at mu = nu = 0)."""
    m = TILLOTSON[name]
    eos = Tillotson(m)
    for u in [0.0, 0.3 * m.u_iv, 0.999 * m.u_iv, 0.5 * (m.u_iv + m.u_cv), 3.0 * m.u_cv]:
        pc, dpc_r, dpc_u = eos.condensed(m.rho0, u)
        pe, dpe_r, dpe_u = eos.expanded(m.rho0, u)
        scale = abs(pc) + m.A * 1e-6
        assert abs(pe - pc) <= 1e-14 * scale
        assert dpe_r == pytest.approx(dpc_r, rel=1e-13)
        eps = 1e-9
        below = eos.pressure(m.rho0 * (1 - eps), u)
        above = eos.pressure(m.rho0 * (1 + eps), u)
        # the jump is the slope times 2 eps rho0 (no O(1) discontinuity)
        assert abs(above - below) <= 2.2 * eps * m.rho0 * abs(dpc_r) + 1e-13 * scale


@pytest.mark.parametrize("name", ["iron", "granite", "basalt", "ice"])
def test_continuity_across_u_iv_and_u_cv(name):
    m = TILLOTSON[name]
    eos = Tillotson(m)
    for eta in [0.3, 0.7, 0.95]:
        rho = eta * m.rho0
        for u_b in (m.u_iv, m.u_cv):
            lo, hi = u_b * (1 - 1e-10), u_b * (1 + 1e-10)
            p_lo, p_hi = eos.pressure(rho, lo), eos.pressure(rho, hi)
            slope = max(abs(eos.dP_du(rho, lo)), abs(eos.dP_du(rho, hi)))
            assert abs(p_hi - p_lo) <= 2.5e-10 * u_b * slope + 1e-13 * (abs(p_lo) + m.A * 1e-6)


# ---------------------------------------------------------------------------
# Tillotson: analytic derivatives and c^2 against central finite differences
# ---------------------------------------------------------------------------
def _branch_samples(m, branch, n, rng):
    if branch == "compressed":
        eta, u = rng.uniform(1.02, 2.0, n), rng.uniform(0.0, 2.0 * m.u_cv, n)
    elif branch == "cold_expanded":
        eta, u = rng.uniform(0.5, 0.97, n), rng.uniform(0.0, 0.95 * m.u_iv, n)
    elif branch == "hybrid":
        d = m.u_cv - m.u_iv
        eta, u = rng.uniform(0.2, 0.97, n), rng.uniform(m.u_iv + 0.05 * d, m.u_cv - 0.05 * d, n)
    else:
        eta, u = rng.uniform(0.05, 0.97, n), rng.uniform(1.05 * m.u_cv, 10.0 * m.u_cv, n)
    return eta * m.rho0, u


@pytest.mark.parametrize("name", ["iron", "granite", "basalt", "ice"])
@pytest.mark.parametrize("branch", ["compressed", "cold_expanded", "hybrid", "hot_expanded"])
def test_derivatives_and_c2_vs_finite_differences(name, branch):
    m = TILLOTSON[name]
    eos = Tillotson(m)
    rng = np.random.default_rng(zlib.crc32((name + branch).encode()))
    rho, u = _branch_samples(m, branch, 40, rng)
    assert np.all(eos.branch(rho, u) == branch)
    hr = 1e-6 * rho
    hu = 1e-6 * np.maximum(u, m.u_iv)
    # the steps must not cross a region boundary
    assert np.all(eos.branch(rho - hr, u) == branch) and np.all(eos.branch(rho + hr, u) == branch)
    assert np.all(eos.branch(rho, u - hu) == branch) and np.all(eos.branch(rho, u + hu) == branch)
    p = eos.pressure(rho, u)
    fd_r = (eos.pressure(rho + hr, u) - eos.pressure(rho - hr, u)) / (2 * hr)
    fd_u = (eos.pressure(rho, u + hu) - eos.pressure(rho, u - hu)) / (2 * hu)
    an_r, an_u = eos.dP_drho(rho, u), eos.dP_du(rho, u)
    # central differences: truncation ~1e-12, round-off ~1e-16 |P|/h relative
    scale_r = np.abs(an_r) + np.abs(p) / rho + m.A / m.rho0 * 1e-6
    scale_u = np.abs(an_u) + np.abs(p) / np.maximum(u, m.u_iv)
    assert np.max(np.abs(fd_r - an_r) / scale_r) < 1e-7
    assert np.max(np.abs(fd_u - an_u) / scale_u) < 1e-7
    c2_fd = fd_r + p / rho ** 2 * fd_u
    c2 = eos.c2(rho, u)
    c2_scale = np.abs(an_r) + np.abs(p / rho ** 2 * an_u) + m.A / m.rho0 * 1e-6
    assert np.max(np.abs(c2 - c2_fd) / c2_scale) < 1e-7
    ev = eos.evaluate(rho, u)
    np.testing.assert_array_equal(ev["c2"], c2)
    np.testing.assert_array_equal(ev["P"], p)


def test_hybrid_c2_is_not_the_linear_blend_of_c2():
    """The hybrid c^2 carries (P/rho^2)(P_e - P_c)/(u_cv - u_iv) from the
    u-dependent weights; a linear blend of the branch c^2 misses it."""
    eos = Tillotson("granite")
    rho, u = 0.8 * GRANITE.rho0, 1.0e7
    pc, dpc_r, dpc_u = eos.condensed(rho, u)
    pe, dpe_r, dpe_u = eos.expanded(rho, u)
    w = (u - GRANITE.u_iv) / (GRANITE.u_cv - GRANITE.u_iv)
    blend = w * (dpe_r + pe / rho ** 2 * dpe_u) + (1 - w) * (dpc_r + pc / rho ** 2 * dpc_u)
    ph = w * pe + (1 - w) * pc
    by_hand = (w * dpe_r + (1 - w) * dpc_r
               + ph / rho ** 2 * (w * dpe_u + (1 - w) * dpc_u + (pe - pc) / (GRANITE.u_cv - GRANITE.u_iv)))
    assert eos.c2(rho, u) == pytest.approx(by_hand, rel=1e-13)
    assert abs(eos.c2(rho, u) - blend) > 1e-3 * abs(blend)


def test_reference_sound_speed_at_rest():
    """At eta = 1, u = 0: P = 0 and c^2 = A/rho0 (the bulk sound speed)."""
    for m in TILLOTSON.values():
        eos = Tillotson(m)
        assert eos.pressure(m.rho0, 0.0) == 0.0
        assert eos.c2(m.rho0, 0.0) == pytest.approx(m.A / m.rho0, rel=1e-14)


# ---------------------------------------------------------------------------
# ideal and stiffened gas
# ---------------------------------------------------------------------------
def test_stiffened_gas_reduces_to_ideal():
    rng = np.random.default_rng(1)
    rho, u = rng.uniform(0.1, 10, 50), rng.uniform(0.1, 10, 50)
    for g in (1.4, 5.0 / 3.0, 4.4):
        s, i = StiffenedGas(g, 0.0), IdealGas(g)
        np.testing.assert_array_equal(s.pressure(rho, u), (g - 1) * rho * u)
        np.testing.assert_array_equal(i.pressure(rho, u), (g - 1) * rho * u)
        np.testing.assert_allclose(s.c2(rho, u), g * (g - 1) * u, rtol=1e-14)
        np.testing.assert_allclose(i.c2(rho, u), g * (g - 1) * u, rtol=1e-14)
        np.testing.assert_allclose(s.internal_energy(rho, s.pressure(rho, u)), u, rtol=1e-14)


@pytest.mark.parametrize("eos", [eos_ref.WATER_SA99, eos_ref.WATER_ICT98, StiffenedGas(1.4, 0.0)])
def test_stiffened_gas_c2_and_inverse(eos):
    rho = np.array([900.0, 1000.0, 1100.0, 1500.0])
    p = np.array([-1e8, 1e5, 1e9, 3e9])
    p = np.maximum(p, -0.5 * eos.p_inf + 1e3)
    u = eos.internal_energy(rho, p)
    np.testing.assert_allclose(eos.pressure(rho, u), p, rtol=1e-9, atol=1e-6 * eos.p_inf)
    c2 = eos.c2(rho, u)
    np.testing.assert_allclose(c2, eos.gamma * (p + eos.p_inf) / rho, rtol=1e-9)
    # the closed form equals the generic thermodynamic formula ...
    generic = eos.dP_drho(rho, u) + eos.pressure(rho, u) / rho ** 2 * eos.dP_du(rho, u)
    np.testing.assert_allclose(c2, generic, rtol=1e-12)
    # ... and finite differences
    hr, hu = 1e-6 * rho, 1e-6 * u
    fd = ((eos.pressure(rho + hr, u) - eos.pressure(rho - hr, u)) / (2 * hr)
          + eos.pressure(rho, u) / rho ** 2
          * (eos.pressure(rho, u + hu) - eos.pressure(rho, u - hu)) / (2 * hu))
    np.testing.assert_allclose(fd, c2, rtol=1e-6)


def test_water_sound_speed_is_water_like():
    """Saurel-Abgrall water at 1 bar, 1000 kg/m^3: c = sqrt(4.4 (1e5 + 6e8)/1000)
    = 1625 m/s (real water: ~1480-1500 m/s)."""
    eos = eos_ref.WATER_SA99
    c = eos.sound_speed(1000.0, eos.internal_energy(1000.0, 1e5))
    assert c == pytest.approx(math.sqrt(4.4 * (1e5 + 6e8) / 1000.0), rel=1e-12)
    assert 1400 < c < 1700
    with pytest.raises(ValueError):
        StiffenedGas(1.0, 1e8)
    with pytest.raises(ValueError):
        StiffenedGas(4.4, -1.0)


# ---------------------------------------------------------------------------
# stiffened-gas exact Riemann solver
# ---------------------------------------------------------------------------
from disph import exact  # noqa: E402
from disph.exact.stiffened import (  # noqa: E402
    WATER_SCALES, StiffenedRiemannSolver, water_shock_tube)

# Toro (2009) Table 4.1 tests 1-5 (rho_l, u_l, p_l, rho_r, u_r, p_r) and a few
# asymmetric ones with shocks and rarefactions in every combination
RIEMANN_CASES = [
    (1.0, 0.0, 1.0, 0.125, 0.0, 0.1),
    (1.0, -2.0, 0.4, 1.0, 2.0, 0.4),
    (1.0, 0.0, 1000.0, 1.0, 0.0, 0.01),
    (1.0, 0.0, 0.01, 1.0, 0.0, 100.0),
    (5.99924, 19.5975, 460.894, 5.99242, -6.19633, 46.0950),
    (0.7, 0.3, 2.0, 1.3, -0.9, 0.5),
    (2.0, -0.5, 0.2, 0.4, 0.6, 3.0),
]


def _xi_away_from_waves(w, n=801, gap=1e-9):
    lo = min(w["left_head"], w["left_tail"]) - 1.0
    hi = max(w["right_head"], w["right_tail"]) + 1.0
    xi = np.linspace(lo, hi, n)
    edges = np.array([w[k] for k in ("left_head", "left_tail", "contact", "right_tail", "right_head")])
    return xi[np.min(np.abs(xi[:, None] - edges[None, :]), axis=1) > gap]


@pytest.mark.parametrize("case", RIEMANN_CASES)
@pytest.mark.parametrize("gamma", [1.4, 5.0 / 3.0])
def test_stiffened_solver_with_zero_p_inf_is_the_ideal_solver(case, gamma):
    """Two independent implementations (different iterations and wave-speed
    formulas) must agree to 1e-12 when p_inf = 0."""
    rl, ul, pl, rr, ur, pr = case
    ref = exact.RiemannSolver(rl, pl, ul, rr, pr, ur, gamma=gamma)
    rs = StiffenedRiemannSolver(rl, pl, ul, rr, pr, ur, gamma=gamma, p_inf=0.0)
    for k in ("p", "rho_l", "rho_r"):
        assert getattr(rs.star, k) == pytest.approx(getattr(ref.star, k), rel=1e-12)
    assert rs.star.u == pytest.approx(ref.star.u, rel=1e-12, abs=1e-12 * (abs(ul) + abs(ur) + ref.c_l))
    w, wr = rs.wave_speeds(), ref.wave_speeds()
    for k in wr:
        if isinstance(wr[k], (bool, np.bool_)):
            assert w[k] == wr[k]
        else:
            assert w[k] == pytest.approx(wr[k], rel=1e-12, abs=1e-12 * ref.c_l)
    xi = _xi_away_from_waves(wr)
    for mine, theirs in zip(rs.sample_xi(xi), ref.sample_xi(xi)):
        np.testing.assert_allclose(mine, theirs, rtol=1e-12, atol=1e-13 * np.max(np.abs(theirs)))


@pytest.mark.parametrize("case", RIEMANN_CASES)
@pytest.mark.parametrize("gamma", [1.4, 4.4])
def test_stiffened_solver_is_the_ideal_solver_in_shifted_pressure(case, gamma):
    """With p_inf > 0 the solution in (rho, u, p + p_inf) is the ideal-gas one
    for the shifted data; the states then have p < 0."""
    rl, ul, pl, rr, ur, pr = case
    pinf = 2.5 * max(pl, pr)
    # shift the *data* so that p + p_inf equals the ideal case's p: p = p_ideal - p_inf < 0
    args = (rl, pl - pinf, ul, rr, pr - pinf, ur)
    try:
        ref = exact.RiemannSolver(rl, pl, ul, rr, pr, ur, gamma=gamma)
    except ValueError:  # vacuum for this gamma: the stiffened solver must refuse too
        with pytest.raises(ValueError, match="vacuum"):
            StiffenedRiemannSolver(*args, gamma=gamma, p_inf=pinf)
        return
    rs = StiffenedRiemannSolver(*args, gamma=gamma, p_inf=pinf)
    # (the data pl - pinf carry a round-off of ~eps p_inf: compare p + p_inf
    # with an absolute tolerance on that scale)
    assert rs.star.p + pinf == pytest.approx(ref.star.p, rel=1e-12, abs=1e-14 * pinf)
    assert rs.star.rho_l == pytest.approx(ref.star.rho_l, rel=1e-12)
    assert rs.star.rho_r == pytest.approx(ref.star.rho_r, rel=1e-12)
    xi = _xi_away_from_waves(ref.wave_speeds())
    (rho, u, p), (rho0, u0, p0) = rs.sample_xi(xi), ref.sample_xi(xi)
    np.testing.assert_allclose(rho, rho0, rtol=1e-12)
    np.testing.assert_allclose(u, u0, rtol=1e-12, atol=1e-12 * np.max(np.abs(u0)))
    np.testing.assert_allclose(p + pinf, p0, rtol=1e-12, atol=1e-14 * pinf)


def test_water_shock_tube_star_state():
    rs = StiffenedRiemannSolver(**water_shock_tube())
    s, w = rs.star, rs.wave_speeds()
    assert (s.p, s.u, s.rho_l, s.rho_r) == pytest.approx(
        (0.7596003, 0.2989988, 0.90983961, 1.1334266), rel=2e-7)
    assert not w["left_shock"] and w["right_shock"]  # rarefaction left, shock right
    assert s.rho_r / s.rho_l > 1.2  # a clear density jump at the contact
    assert rs.internal_energy(s.rho_l, s.p) == pytest.approx(1.6679088, rel=1e-7)
    assert rs.internal_energy(s.rho_r, s.p) == pytest.approx(1.3388864, rel=1e-7)
    assert w["right_head"] == pytest.approx(2.5399, rel=1e-4)
    assert w["left_head"] == pytest.approx(-3.4254, rel=1e-4)
    # the SI problem is the same problem
    si = StiffenedRiemannSolver(**water_shock_tube(scaled=False))
    assert si.star.p / WATER_SCALES["p"] == pytest.approx(s.p, rel=1e-12)
    assert si.star.u / WATER_SCALES["v"] == pytest.approx(s.u, rel=1e-12)
    assert si.star.rho_r / WATER_SCALES["rho"] == pytest.approx(s.rho_r, rel=1e-12)
    assert si.internal_energy(si.rho_r, si.p_r) / WATER_SCALES["e"] == pytest.approx(
        rs.internal_energy(rs.rho_r, rs.p_r), rel=1e-12)


@pytest.mark.parametrize("params", [water_shock_tube(), dict(
    rho_l=1.0, p_l=-0.3, u_l=0.1, rho_r=1.2, p_r=2.0, u_r=-0.2, gamma=4.4, p_inf=1.0)])
def test_stiffened_shock_jump_and_isentrope(params):
    """Mass, momentum and energy fluxes (with e from the stiffened EOS) are
    continuous through each shock in its frame; through a fan,
    (p + p_inf)/rho^gamma and the Riemann invariant are constant."""
    rs = StiffenedRiemannSolver(**params)
    g, pinf = rs.gamma, rs.p_inf
    w = rs.wave_speeds()
    s = rs.star
    sides = [("left", rs.rho_l, rs.u_l, rs.p_l, s.rho_l), ("right", rs.rho_r, rs.u_r, rs.p_r, s.rho_r)]
    checked_shock = checked_fan = False
    for side, rho1, u1, p1, rho2 in sides:
        if w[side + "_shock"]:
            S = w[side + "_head"]
            u2, p2 = s.u, s.p
            m1, m2 = rho1 * (u1 - S), rho2 * (u2 - S)
            assert m2 == pytest.approx(m1, rel=1e-11)
            assert m1 * (u1 - S) + p1 == pytest.approx(m2 * (u2 - S) + p2, rel=1e-11)
            h1 = rs.internal_energy(rho1, p1) + p1 / rho1 + 0.5 * (u1 - S) ** 2
            h2 = rs.internal_energy(rho2, p2) + p2 / rho2 + 0.5 * (u2 - S) ** 2
            assert h1 == pytest.approx(h2, rel=1e-11)
            checked_shock = True
        else:
            a, b = sorted((w[side + "_head"], w[side + "_tail"]))
            xi = np.linspace(a, b, 41)[1:-1]
            rho, u, p = rs.sample_xi(xi)
            np.testing.assert_allclose((p + pinf) / rho ** g, (p1 + pinf) / rho1 ** g, rtol=1e-11)
            c = rs.sound_speed(rho, p)
            sign = 1.0 if side == "left" else -1.0
            np.testing.assert_allclose(u + sign * 2 * c / (g - 1),
                                       u1 + sign * 2 * rs.sound_speed(rho1, p1) / (g - 1),
                                       rtol=1e-11, atol=1e-12)
            # the fan is a characteristic fan: xi = u -+ c
            np.testing.assert_allclose(xi, u - sign * c, rtol=1e-11, atol=1e-12)
            # and it joins the star state continuously
            assert (s.p + pinf) / s.__dict__["rho_" + side[0]] ** g == pytest.approx(
                (p1 + pinf) / rho1 ** g, rel=1e-11)
            checked_fan = True
    assert checked_shock and checked_fan
    assert abs(rs.pressure_function(s.p)) < 1e-12 * (rs.c_l + rs.c_r)
    # sampling: uniform states far out, p and u continuous at the contact
    rho, u, p = rs.sample(np.array([-100.0, s.u * 0.5 - 1e-9, s.u * 0.5 + 1e-9, 100.0]), 0.5)
    assert (rho[0], u[0], p[0]) == (rs.rho_l, rs.u_l, rs.p_l)
    assert (rho[-1], u[-1], p[-1]) == (rs.rho_r, rs.u_r, rs.p_r)
    assert (rho[1], rho[2]) == (s.rho_l, s.rho_r) and p[1] == p[2] == s.p


def test_stiffened_solver_refuses_bad_states():
    with pytest.raises(ValueError, match="p \\+ p_inf"):
        StiffenedRiemannSolver(1.0, -1.0, 0.0, 1.0, 1.0, 0.0, gamma=4.4, p_inf=1.0)
    with pytest.raises(ValueError, match="p \\+ p_inf"):
        StiffenedRiemannSolver(1.0, 1.0, 0.0, 1.0, -2.0, 0.0, gamma=4.4, p_inf=1.0)
    with pytest.raises(ValueError, match="vacuum"):
        # 2/(g-1)(c_L + c_R) = 2/3.4 * 2 sqrt(4.4) = 2.468 < u_R - u_L = 3
        StiffenedRiemannSolver(1.0, 0.0, -1.5, 1.0, 0.0, 1.5, gamma=4.4, p_inf=1.0)
    with pytest.raises(ValueError, match="densities"):
        StiffenedRiemannSolver(0.0, 1.0, 0.0, 1.0, 1.0, 0.0, gamma=4.4, p_inf=1.0)
    with pytest.raises(ValueError, match="gamma"):
        StiffenedRiemannSolver(1.0, 1.0, 0.0, 1.0, 1.0, 0.0, gamma=1.0, p_inf=1.0)
    with pytest.raises(ValueError, match="p_inf"):
        StiffenedRiemannSolver(1.0, 1.0, 0.0, 1.0, 1.0, 0.0, gamma=4.4, p_inf=-1.0)
    # just short of cavitation it still solves, with p* close to -p_inf
    rs = StiffenedRiemannSolver(1.0, 0.0, -1.2, 1.0, 0.0, 1.2, gamma=4.4, p_inf=1.0)
    assert -1.0 < rs.star.p < -0.9 and abs(rs.star.u) < 1e-12


# ---------------------------------------------------------------------------
# Rankine-Hugoniot states
# ---------------------------------------------------------------------------
from disph.exact import hugoniot as hug  # noqa: E402

# granite, symmetric impact at +-v (u0 = 0, P0 = 0), from this solver; the
# independent checks are the residuals and the brentq re-solve below
GRANITE_HUGONIOT = {
    # v_imp: (rho_s, P_s, U_s)
    1.0e3: (3551.902916098095, 1.091761438044317e10, 4073.736709120586),
    2.0e3: (4168.398533471761, 3.0022357099873535e10, 5601.186026095808),
    5.0e3: (5240.99674228258, 1.3711332620437491e11, 10232.33777644589),
}


@pytest.mark.parametrize("v", sorted(GRANITE_HUGONIOT))
def test_granite_symmetric_impact(v):
    s = hug.tillotson_hugoniot("granite", v)
    rho, p, U = GRANITE_HUGONIOT[v]
    assert (s.rho, s.p, s.U_s) == pytest.approx((rho, p, U), rel=1e-9)
    # P0 = 0: the energy jump is exactly the kinetic energy u_p^2/2
    assert s.u == pytest.approx(0.5 * v * v, rel=1e-14)
    res = hug.hugoniot_residuals(Tillotson("granite"), GRANITE.rho0, 0.0, 0.0, v, s)
    assert max(abs(r) for r in res.values()) < 1e-10
    assert Tillotson("granite").branch(s.rho, s.u) == "compressed"
    state, D = hug.symmetric_impact(Tillotson("granite"), GRANITE.rho0, 0.0, 0.0, v)
    assert state == s and D == pytest.approx(s.U_s - v, rel=1e-15)


@pytest.mark.parametrize("name", ["iron", "granite", "basalt", "ice"])
@pytest.mark.parametrize("u_init", [0.0, 1.0e5])
def test_tillotson_hugoniot_residuals_and_independent_resolve(name, u_init):
    """RH residuals ~1e-10 on the returned states, and scipy's brentq in
    rho_s (a different formulation: U_s and P_s from the mass and momentum
    equations written in rho_s) finds the same rho_s."""
    optimize = pytest.importorskip("scipy.optimize")
    m = TILLOTSON[name]
    eos = Tillotson(m)
    p0 = float(eos.pressure(m.rho0, u_init))
    for v in (100.0, 1.0e3, 3.0e3, 8.0e3):
        s = hug.tillotson_hugoniot(name, v, u0=u_init)
        res = hug.hugoniot_residuals(eos.pressure, m.rho0, u_init, p0, v, s)
        assert max(abs(r) for r in res.values()) < 1e-10, res
        assert s.rho > m.rho0 and s.p > p0 and s.U_s > v

        def g(rho_s):
            U = rho_s * v / (rho_s - m.rho0)
            P = p0 + m.rho0 * U * v
            u = u_init + 0.5 * (P + p0) * (1.0 / m.rho0 - 1.0 / rho_s)
            return float(eos.pressure(rho_s, u)) - P

        rho_b = optimize.brentq(g, m.rho0 * (1 + 1e-9), s.rho * 1.5, xtol=1e-12, rtol=1e-15)
        assert rho_b == pytest.approx(s.rho, rel=1e-9)


@pytest.mark.parametrize("name", ["iron", "granite", "basalt", "ice"])
@pytest.mark.parametrize("u_init", [0.0, 1.0e5])
def test_weak_shock_speed_is_the_sound_speed(name, u_init):
    """U_s -> c(rho0, u0) as u_p -> 0 (Richardson: 2 U(v) - U(2v) removes the
    O(v) slope): ties the Hugoniot solver to eos_ref's c^2."""
    m = TILLOTSON[name]
    U1 = hug.tillotson_hugoniot(name, 0.5, u0=u_init).U_s
    U2 = hug.tillotson_hugoniot(name, 1.0, u0=u_init).U_s
    c0 = math.sqrt(float(Tillotson(m).c2(m.rho0, u_init)))
    assert 2 * U1 - U2 == pytest.approx(c0, rel=1e-7)
    assert U2 > U1 > c0  # S > 0


@pytest.mark.parametrize("gamma", [1.4, 5.0 / 3.0, 3.0])
def test_ideal_gas_strong_shock_limit(gamma):
    eos = IdealGas(gamma)
    limit = (gamma + 1) / (gamma - 1)
    ratios = []
    for p0 in (1e-2, 1e-4, 1e-8, 1e-14):
        rho0 = 1.0
        u0 = p0 / ((gamma - 1) * rho0)
        s = hug.hugoniot(eos, rho0, u0, p0, 1.0)
        ratios.append(s.rho / rho0)
        res = hug.hugoniot_residuals(eos, rho0, u0, p0, 1.0, s)
        assert max(abs(r) for r in res.values()) < 1e-10
    assert all(np.diff(ratios) > 0) and all(r < limit for r in ratios)
    assert ratios[-1] == pytest.approx(limit, rel=1e-10)
    # and the shock speed tends to (gamma + 1)/2 u_p
    assert s.U_s == pytest.approx(0.5 * (gamma + 1), rel=1e-10)


@pytest.mark.parametrize("rho,p,v,gamma", [(1.0, 1.0, 2.0, 1.4), (0.125, 0.1, 0.3, 1.4),
                                            (2.0, 0.5, 5.0, 5.0 / 3.0), (1.0, 1e3, 0.01, 1.4)])
def test_ideal_gas_collision_matches_the_exact_riemann_solver(rho, p, v, gamma):
    """Two ideal-gas streams (rho, p, +v) | (rho, p, -v): the Riemann solver's
    star state is the Hugoniot state for u_p = v; its right shock moves at
    S_R in the lab, i.e. U_s = S_R + v relative to the right stream."""
    rs = exact.RiemannSolver(rho, p, v, rho, p, -v, gamma)
    s = hug.hugoniot(IdealGas(gamma), rho, p / ((gamma - 1) * rho), p, v)
    assert s.p == pytest.approx(rs.star.p, rel=1e-10)
    assert s.rho == pytest.approx(rs.star.rho_r, rel=1e-10)
    assert s.rho == pytest.approx(rs.star.rho_l, rel=1e-10)
    assert s.U_s == pytest.approx(rs.wave_speeds()["right_head"] + v, rel=1e-10)
    assert abs(rs.star.u) < 1e-12 * v


def test_stiffened_collision_matches_the_stiffened_riemann_solver():
    g, pinf = 4.4, 1.0
    rho, p, v = 1.0, 1.0 / 6000.0, 0.3
    rs = StiffenedRiemannSolver(rho, p, v, rho, p, -v, gamma=g, p_inf=pinf)
    eos = StiffenedGas(g, pinf)
    s = hug.hugoniot(eos, rho, float(eos.internal_energy(rho, p)), p, v)
    assert s.p == pytest.approx(rs.star.p, rel=1e-10)
    assert s.rho == pytest.approx(rs.star.rho_r, rel=1e-10)
    assert s.U_s == pytest.approx(rs.wave_speeds()["right_head"] + v, rel=1e-10)
    assert s.u == pytest.approx(float(eos.internal_energy(s.rho, s.p)), rel=1e-12)


def test_hugoniot_curve_and_published_granite_fit():
    ups = np.array([250.0, 500.0, 1e3, 2e3, 3e3, 5e3])
    curve = hug.tillotson_hugoniot_curve("granite", ups)
    assert np.all(np.diff(curve["rho"]) > 0) and np.all(np.diff(curve["p"]) > 0)
    assert curve["p"][2] == pytest.approx(hug.tillotson_hugoniot("granite", 1e3).p, rel=1e-15)
    # P = rho0 U_s u_p along the curve
    np.testing.assert_allclose(curve["p"], GRANITE.rho0 * curve["U_s"] * ups, rtol=1e-14)
    # The published linear fit (indicative, see disph.exact.hugoniot): Tillotson
    # granite differs by < 20% in U_s and P over 1-5 km/s -- a guard against
    # gross errors (units, a misplaced parameter), not a validation.
    f = hug.GRANITE_US_UP
    for up in (1e3, 2e3, 5e3):
        s = hug.tillotson_hugoniot("granite", up)
        lin = hug.linear_us_up_state(f["rho0"], f["C"], f["S"], up)
        assert abs(s.U_s / lin.U_s - 1) < 0.2 and abs(s.p / lin.p - 1) < 0.2


def test_hugoniot_refuses_bad_input():
    with pytest.raises(ValueError, match="u_p"):
        hug.hugoniot(IdealGas(1.4), 1.0, 1.0, 0.4, 0.0)
    with pytest.raises(ValueError, match="rho0"):
        hug.hugoniot(IdealGas(1.4), 0.0, 1.0, 0.4, 1.0)
    with pytest.raises(TypeError):
        hug.hugoniot(object(), 1.0, 1.0, 0.4, 1.0)
    with pytest.raises(TypeError):
        hug.tillotson_hugoniot(3, 1e3)
