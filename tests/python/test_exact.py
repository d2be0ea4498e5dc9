"""disph.exact (Toro's exact Riemann solver) and disph.exact.sedov (Sedov-Taylor):
checks against sodshock (an independent implementation on PyPI), Toro's
tabulated star states, and the Rankine-Hugoniot / isentropic relations."""
import numpy as np
import pytest
from scipy import integrate, optimize

from disph import exact
from disph.exact import sedov

# Toro (2009), Table 4.3: exact star-region pressure and velocity.
TORO = [
    # rho_l, u_l, p_l, rho_r, u_r, p_r, p*, u*
    (1.0, 0.0, 1.0, 0.125, 0.0, 0.1, 0.30313, 0.92745),
    (1.0, -2.0, 0.4, 1.0, 2.0, 0.4, 0.00189, 0.00000),
    (1.0, 0.0, 1000.0, 1.0, 0.0, 0.01, 460.894, 19.5975),
    (1.0, 0.0, 0.01, 1.0, 0.0, 100.0, 46.0950, -6.19633),
    (5.99924, 19.5975, 460.894, 5.99242, -6.19633, 46.0950, 1691.64, 8.68975),
]


@pytest.mark.parametrize("case", TORO)
def test_toro_star_states(case):
    rl, ul, pl, rr, ur, pr, ps, us = case
    rs = exact.RiemannSolver(rl, pl, ul, rr, pr, ur, gamma=1.4)
    assert rs.star.p == pytest.approx(ps, rel=2e-4, abs=1e-5)
    assert rs.star.u == pytest.approx(us, rel=2e-4, abs=1e-5)
    assert abs(rs.pressure_function(rs.star.p)) < 1e-10 * max(1.0, abs(ul - ur))
    assert rs.star.iterations < 20


@pytest.mark.parametrize("state", [((1.0, 1.0), (0.125, 0.1)), ((1.0, 1.0), (0.25, 0.1795))])
def test_against_sodshock(state):
    sodshock = pytest.importorskip("sodshock")  # declared in the [test] extra
    (rl, pl), (rr, pr) = state
    t, gamma = 0.2, 1.4
    _, _, vals = sodshock.solve(left_state=(pl, rl, 0.0), right_state=(pr, rr, 0.0),
                                geometry=(-0.5, 0.5, 0.0), t=t, gamma=gamma, npts=2001)
    rs = exact.RiemannSolver(rl, pl, 0.0, rr, pr, 0.0, gamma)
    rho, u, p = rs.sample(vals["x"], t)
    # compare away from the discontinuities (sodshock's grid points may fall
    # on either side of a jump)
    w = rs.wave_speeds()
    jumps = np.array([w["left_head"], w["left_tail"], w["contact"], w["right_head"]]) * t
    far = np.min(np.abs(vals["x"][:, None] - jumps[None, :]), axis=1) > 2e-3
    assert far.sum() > 1800
    for mine, ref in ((rho, vals["rho"]), (u, vals["u"]), (p, vals["p"])):
        assert np.max(np.abs(mine[far] - ref[far])) < 1e-6


def test_rankine_hugoniot_at_the_shock():
    rs = exact.RiemannSolver(1.0, 1.0, 0.0, 0.125, 0.1, 0.0, 1.4)
    g = rs.gamma
    S = rs.wave_speeds()["right_head"]
    rho1, u1, p1 = rs.rho_r, rs.u_r, rs.p_r
    rho2, u2, p2 = rs.star.rho_r, rs.star.u, rs.star.p
    # mass, momentum and energy fluxes in the shock frame are continuous
    m1, m2 = rho1 * (u1 - S), rho2 * (u2 - S)
    assert m1 == pytest.approx(m2, rel=1e-10)
    assert m1 * (u1 - S) + p1 == pytest.approx(m2 * (u2 - S) + p2, rel=1e-10)
    h1 = g / (g - 1) * p1 / rho1 + 0.5 * (u1 - S) ** 2
    h2 = g / (g - 1) * p2 / rho2 + 0.5 * (u2 - S) ** 2
    assert h1 == pytest.approx(h2, rel=1e-10)


def test_rarefaction_is_isentropic_and_contact_continuous():
    rs = exact.RiemannSolver(1.0, 1.0, 0.0, 0.125, 0.1, 0.0, 1.4)
    w = rs.wave_speeds()
    xi = np.linspace(w["left_head"], w["left_tail"], 101)[1:-1]
    rho, u, p = rs.sample_xi(xi)
    K = p / rho ** rs.gamma
    assert np.allclose(K, rs.p_l / rs.rho_l ** rs.gamma, rtol=1e-12)
    # Riemann invariant u + 2c/(g-1) is constant across the left fan
    c = np.sqrt(rs.gamma * p / rho)
    assert np.allclose(u + 2 * c / (rs.gamma - 1), rs.u_l + 2 * rs.c_l / (rs.gamma - 1), rtol=1e-12)
    # characteristic condition inside the fan: xi = u - c
    assert np.allclose(xi, u - c, atol=1e-12)
    # pressure and velocity continuous across the contact, density jumps
    eps = 1e-9
    r1, u1, p1 = rs.sample_xi(np.array([w["contact"] - eps]))
    r2, u2, p2 = rs.sample_xi(np.array([w["contact"] + eps]))
    assert p1 == pytest.approx(p2) and u1 == pytest.approx(u2)
    assert r1[0] == pytest.approx(rs.star.rho_l) and r2[0] == pytest.approx(rs.star.rho_r)
    # and the fan joins the star state continuously
    r3, u3, p3 = rs.sample_xi(np.array([w["left_tail"] - eps]))
    assert p3[0] == pytest.approx(rs.star.p, rel=1e-6)


def test_independent_star_pressure_with_scipy():
    """p* from scipy's brentq on the same jump conditions written out anew."""
    g = 1.4
    rl, pl, rr, pr = 1.0, 1.0, 0.25, 0.1795

    def f(p, r, pk):
        c = np.sqrt(g * pk / r)
        if p > pk:
            return (p - pk) * np.sqrt(2 / ((g + 1) * r) / (p + (g - 1) / (g + 1) * pk))
        return 2 * c / (g - 1) * ((p / pk) ** ((g - 1) / (2 * g)) - 1)

    ps = optimize.brentq(lambda p: f(p, rl, pl) + f(p, rr, pr), 1e-8, 10.0, xtol=1e-15)
    rs = exact.RiemannSolver(rl, pl, 0.0, rr, pr, 0.0, g)
    assert rs.star.p == pytest.approx(ps, rel=1e-11)


def test_vacuum_is_refused():
    with pytest.raises(ValueError, match="vacuum"):
        exact.RiemannSolver(1.0, 0.4, -10.0, 1.0, 0.4, 10.0, 1.4)


def test_tube_solution_is_mirror_symmetric():
    meta = dict(rho_l=1.0, p_l=1.0, rho_r=0.125, p_r=0.1, gamma=1.4, centre=0.0, half_width=0.5)
    x = np.linspace(-1, 1, 2001)
    rho, v, p = exact.sod_tube_solution(x, 0.2, meta)
    assert np.allclose(rho, rho[::-1]) and np.allclose(p, p[::-1]) and np.allclose(v, -v[::-1])


# ---------------------------------------------------------------- Sedov --

@pytest.mark.parametrize("gamma,alpha_ref", [(5.0 / 3.0, 0.4936), (1.4, 0.8511)])
def test_sedov_xi0(gamma, alpha_ref):
    """E = alpha rho R^5 / t^2 with alpha = 0.4936 (gamma 5/3) and 0.8511
    (gamma 1.4) (Kamm & Timmes 2007, spherical standard case), i.e.
    xi0 = alpha^(-1/5) = 1.1517 and 1.0328."""
    assert sedov.xi0(gamma) == pytest.approx(alpha_ref ** -0.2, rel=3e-5)


def test_sedov_shock_jump_conditions():
    g, E, rho, t = 5.0 / 3.0, 1.0, 1.0, 0.05
    sol = sedov.SedovSolution(t, E, rho, g)
    ps = sedov.post_shock(t, E, rho, g)
    assert sol.R == pytest.approx(sedov.xi0(g) * (E * t * t / rho) ** 0.2)
    r2, v2, p2, _ = sol(np.array([sol.R * (1 - 1e-9)]))
    assert r2[0] == pytest.approx(rho * (g + 1) / (g - 1), rel=1e-6)
    assert v2[0] == pytest.approx(ps["v"], rel=1e-6)
    assert p2[0] == pytest.approx(ps["p"], rel=1e-6)
    # outside: undisturbed
    r, v, p, _ = sol(np.array([sol.R * 1.01]))
    assert r[0] == rho and v[0] == 0 and p[0] == 0


def test_sedov_energy_integral_equals_E():
    for E, t in ((1.0, 0.05), (3.0, 0.2)):
        sol = sedov.SedovSolution(t, E=E, rho=2.0, gamma=5.0 / 3.0)
        assert sol.energy() == pytest.approx(E, rel=1e-4)


def test_sedov_mass_conservation_and_centre():
    """The blast contains the swept-up mass 4/3 pi R^3 rho; density -> 0 and
    pressure tends to a finite value at the centre."""
    sol = sedov.SedovSolution(0.05, 1.0, 1.0, 5.0 / 3.0)
    mass, _ = integrate.quad(lambda r: 4 * np.pi * r * r * sol(np.array([r]))[0][0], 0, sol.R,
                             limit=400, points=[0.9 * sol.R, 0.99 * sol.R])
    assert mass == pytest.approx(4 / 3 * np.pi * sol.R ** 3, rel=2e-3)
    rho, v, p, _ = sol(np.array([1e-4 * sol.R, 0.05 * sol.R]))
    assert rho[0] < 1e-6 and np.isfinite(p[0]) and p[0] > 0
    assert p[0] == pytest.approx(p[1], rel=0.02)
