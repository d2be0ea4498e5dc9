"""disph.exact.mcnally (McNally, Lyra & Passy 2012 KH set-up, mode amplitude and the
committed grid-code reference) and the Godunov solver that made the reference
(tools/kh_mcnally_reference/godunov.py, imported by path)."""
import importlib.util
import os

import numpy as np
import pytest

from disph.exact import RiemannSolver, mcnally

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
TOOLS = os.path.join(REPO, "tools", "kh_mcnally_reference")  # the scripts that made it
K = 4.0 * np.pi


def _godunov():
    spec = importlib.util.spec_from_file_location("kh_godunov", os.path.join(TOOLS, "godunov.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _grid(n):
    c = (np.arange(n) + 0.5) / n
    return np.meshgrid(c, c, indexing="ij")


# ------------------------------------------------------ mode amplitude ----
# On an n x n grid of cell centres x_i = (i + 1/2)/n (n > 4), for any phase phi
#   sum_i sin(kx_i + phi) sin(kx_i) = (n/2) cos(phi),
#   sum_i sin(kx_i + phi) cos(kx_i) = (n/2) sin(phi)
# (the 2k = 8 pi harmonic sums to zero), so v_y = A sin(kx + phi) f(y) gives
#   M = 2 (A/2) sum_j d_j f_j / sum_j d_j = A <f>_d, in particular M = A for f = 1.
@pytest.mark.parametrize("phi", [0.0, 0.3, np.pi / 2, 2.0, -2.9])
def test_uniform_seed_amplitude_is_A(phi):
    X, Y = _grid(64)
    A = 0.037
    M = mcnally.mode_amplitude(X, Y, A * np.sin(K * X + phi))
    assert M == pytest.approx(A, rel=1e-12)


def test_seed_of_the_setup_has_M_0_01():
    X, Y = _grid(48)
    assert mcnally.mode_amplitude(X, Y, mcnally.vy_seed(X), 1.0 / 48 ** 2) == pytest.approx(0.01, rel=1e-12)


def test_interface_localised_field_matches_closed_form():
    # f(y) = d(y) itself: M = A sum d^2 / sum d -> A int d^2 / int d
    #      = A (1 - e^{-k/2}) / (2 (1 - e^{-k/4})) = A (1 - e^{-2 pi}) / (2 (1 - e^{-pi})).
    # With y = 1/4 on a cell face (n divisible by 4) the midpoint sums are exact
    # geometric series: sum_j h e^{-a |y_j - 1/4|} = int (a h/2)/sinh(a h/2), so
    # on the grid M = continuum x [k h / sinh(k h)] / [(k h/2) / sinh(k h/2)].
    A = 0.02
    exact = A * (1 - np.exp(-2 * np.pi)) / (2 * (1 - np.exp(-np.pi)))
    assert exact == pytest.approx(0.01043214, rel=1e-6)
    for n in (128, 512):
        X, Y = _grid(n)
        d = mcnally.mode_weight(Y)
        M = mcnally.mode_amplitude(X, Y, A * np.sin(K * X) * d)
        kh = K / n
        grid = exact * (kh / np.sinh(kh)) / ((0.5 * kh) / np.sinh(0.5 * kh))
        assert M == pytest.approx(grid, rel=1e-12)
        assert M == pytest.approx(exact, rel=0.2 * kh ** 2)   # (kh)^2/8 to leading order


def test_phase_shift_invariance():
    X, Y = _grid(64)
    rng = np.random.default_rng(1)
    g = 1.0 + 0.5 * np.cos(4 * np.pi * Y) + 0.1 * rng.standard_normal(X.shape[1])[None, :]
    base = mcnally.mode_amplitude(X, Y, 0.01 * np.sin(K * X) * g)
    for x0 in (0.013, 0.1, 0.25, 0.377):
        shifted = mcnally.mode_amplitude(X, Y, 0.01 * np.sin(K * (X - x0)) * g)
        assert shifted == pytest.approx(base, rel=1e-12)
    # and it is not trivially constant: another y-profile gives another M
    assert abs(mcnally.mode_amplitude(X, Y, 0.01 * np.sin(K * X)) - base) > 1e-4


@pytest.mark.parametrize("field", [
    lambda X, Y: np.sin(2 * np.pi * X),
    lambda X, Y: np.cos(6 * np.pi * X),
    lambda X, Y: np.sin(8 * np.pi * X) * np.exp(-K * np.abs(Y - 0.25)),
    lambda X, Y: np.ones_like(X),
])
def test_other_wavenumbers_give_zero(field):
    X, Y = _grid(64)
    assert mcnally.mode_amplitude(X, Y, 0.05 * field(X, Y)) < 1e-15


def test_weights_are_cell_volumes_on_a_stretched_grid():
    # y cells stretched (denser near the interfaces): with volume weights the
    # amplitude of A sin(kx) d(y) is the continuum value; unweighted it is not.
    n = 256
    xe = np.linspace(0, 1, n + 1)
    s = np.linspace(0, 1, n + 1)
    ye = s - 0.04 * np.sin(4 * np.pi * s)          # monotone, periodic stretching
    xc, yc = 0.5 * (xe[1:] + xe[:-1]), 0.5 * (ye[1:] + ye[:-1])
    X, Y = np.meshgrid(xc, yc, indexing="ij")
    vol = np.outer(np.diff(xe), np.diff(ye))
    A = 0.02
    exact = A * (1 - np.exp(-2 * np.pi)) / (2 * (1 - np.exp(-np.pi)))
    vy = A * np.sin(K * X) * mcnally.mode_weight(Y)
    assert mcnally.mode_amplitude(X, Y, vy, vol) == pytest.approx(exact, rel=2e-3)
    assert abs(mcnally.mode_amplitude(X, Y, vy) / exact - 1) > 0.02
    with pytest.raises(ValueError):
        mcnally.mode_amplitude(X, Y, vy, vol[:, :-1])


# ------------------------------------------------------ initial profile ----
def test_profile_continuous_periodic_symmetric():
    eps = 1e-12
    for yc in (0.25, 0.5, 0.75):
        lo = mcnally.initial_conditions(np.array([yc - eps]))
        hi = mcnally.initial_conditions(np.array([yc]))
        for a, b in zip(lo, hi):
            assert abs(a[0] - b[0]) < 1e-9
    lo = mcnally.initial_conditions(np.array([1.0 - eps]))
    hi = mcnally.initial_conditions(np.array([0.0]))
    for a, b in zip(lo, hi):
        assert abs(a[0] - b[0]) < 1e-9
    rho, vx = mcnally.initial_conditions(np.array([0.25, 0.75]))
    assert np.allclose(rho, 1.5, atol=1e-15) and np.allclose(vx, 0.0, atol=1e-15)
    y = np.linspace(0.0, 0.5, 101)[1:-1]
    r1, v1 = mcnally.initial_conditions(y)
    r2, v2 = mcnally.initial_conditions(1.0 - y)
    assert np.allclose(r1, r2, rtol=0, atol=1e-14) and np.allclose(v1, v2, rtol=0, atol=1e-14)
    # plateaus: rho -> 1, v_x -> +0.5 at y = 0; rho -> 2, v_x -> -0.5 at y = 1/2
    r, v = mcnally.initial_conditions(np.array([0.0, 0.5]))
    assert np.allclose(r, [1.0, 2.0], atol=3e-5) and np.allclose(v, [0.5, -0.5], atol=3e-5)
    # vectorised over any shape, y taken modulo 1
    r, v = mcnally.initial_conditions(np.full((3, 2), 1.3))
    assert r.shape == (3, 2) and np.allclose(r, mcnally.initial_conditions(np.array([0.3]))[0])


# ---------------------------------------------------- committed reference ----
# measured (README): max |M_256/M_512 - 1| over 0.5 <= t <= 1.5 is 3.9e-3
REF_256_512_MAX_REL = 4.0e-3
# McNally et al. (2012) fig. 4, Pencil Code 4096^2 reference, as digitised from
# the arXiv figure's vector paths (Ulli1991/luna-reference-solutions,
# pencil/mcnally_kh/mcnally2012_fig4_Mref.txt); our 512^2 is within 5e-4 of it.
PENCIL_4096 = {0.5: 1.0501327520e-02, 1.0: 4.7485221908e-02, 1.5: 1.4794632471e-01}


def test_reference_tables():
    ref = mcnally.load_reference()
    assert {128, 256, 512} <= set(ref)
    for n, (t, M) in ref.items():
        assert t[0] == 0.0 and np.all(np.diff(t) > 0)
        assert np.allclose(np.diff(t), 0.05, atol=1e-12) and t[-1] >= 1.5 - 1e-12
        assert M[0] == pytest.approx(0.01, rel=1e-10)
        assert np.all(np.isfinite(M)) and np.all(M > 0)
    t2, M2 = ref[256]
    t5, M5 = ref[512]
    m = (t5 >= 0.5 - 1e-9) & (t5 <= 1.5 + 1e-9)
    rel = np.max(np.abs(M2[: len(t5)][m] / M5[m] - 1))
    assert rel < REF_256_512_MAX_REL
    for t, m in PENCIL_4096.items():
        assert M5[np.argmin(abs(t5 - t))] == pytest.approx(m, rel=1e-3)
    # the seeded mode grows ~15x between t = 0.5 and 1.5
    i05, i15 = np.argmin(abs(t5 - 0.5)), np.argmin(abs(t5 - 1.5))
    assert 10 < M5[i15] / M5[i05] < 20


# --------------------------------------------------------- the solver ----
def _sod(g, nx, ny=4, axis=0, limiter="mc"):
    n = (nx, ny) if axis == 0 else (ny, nx)
    s = g.Euler2D(n[0], n[1], lx=1.0 if axis == 0 else ny / nx, ly=ny / nx if axis == 0 else 1.0,
                  gamma=1.4, limiter=limiter)
    x = s.X if axis == 0 else s.Y
    hi = x < 0.5
    s.set_primitive(np.where(hi, 1.0, 0.125), 0.0, 0.0, np.where(hi, 1.0, 0.1))
    U0 = s.U.sum(axis=(1, 2))
    s.advance_to(0.1)
    return s, U0


def test_godunov_sod_against_exact_riemann():
    # Periodic tube: the Riemann problems at x = 1/2 and x = 0 do not interact
    # before t = 0.1 in 0.2 < x < 0.8 (shock at 0.675, rarefaction head at 0.382).
    g = _godunov()
    rs = RiemannSolver(1.0, 1.0, 0.0, 0.125, 0.1, 0.0, 1.4)
    win = lambda x: (x > 0.2) & (x < 0.8)
    errs = {}
    for nx in (64, 128):
        s, U0 = _sod(g, nx)
        W = s.primitive()
        rho, u, p = rs.sample(s.x, 0.1, 0.5)
        w = win(s.x)
        errs[nx] = [np.mean(np.abs(W[q][:, 0] - ref)[w]) for q, ref in ((0, rho), (1, u), (3, p))]
        assert np.max(np.abs(W - W[:, :, :1])) == 0.0        # uniform in y, exactly
        assert np.max(np.abs(W[2])) == 0.0                   # no transverse velocity
        assert np.allclose(s.U.sum(axis=(1, 2)), U0, rtol=1e-13, atol=1e-13)  # conservative
    # measured (MC limiter): L1(rho, u, p) = 1.14e-2, 2.36e-2, 9.3e-3 at 64; 6.3e-3, 1.38e-2, 4.7e-3 at 128
    assert errs[128][0] < 7.0e-3 and errs[128][1] < 1.5e-2 and errs[128][2] < 5.2e-3
    assert all(errs[64][i] / errs[128][i] > 1.6 for i in range(3))


def test_godunov_y_sweep_equals_x_sweep():
    g = _godunov()
    sx, _ = _sod(g, 64, axis=0)
    sy, _ = _sod(g, 64, axis=1)
    Wx, Wy = sx.primitive(), sy.primitive()
    assert sx.steps == sy.steps
    assert np.allclose(Wx[0], Wy[0].T, rtol=0, atol=1e-13)
    assert np.allclose(Wx[1], Wy[2].T, rtol=0, atol=1e-13)
    assert np.allclose(Wx[3], Wy[3].T, rtol=0, atol=1e-13)


def test_godunov_second_order_on_smooth_advection():
    # rho = 1 + 0.2 sin(2 pi (x + y)) advected by (1, 0.5) at uniform p: the
    # exact cell averages are the translated ones times sinc(pi dx)^2.
    g = _godunov()
    err = {}
    for n in (32, 64):
        s = g.Euler2D(n, n, gamma=5.0 / 3.0)
        s.set_primitive(1 + 0.2 * np.sin(2 * np.pi * (s.X + s.Y)), 1.0, 0.5, 1.0)
        s.advance_to(0.4)
        sinc2 = (np.sin(np.pi * s.dx) / (np.pi * s.dx)) ** 2
        exact = 1 + 0.2 * np.sin(2 * np.pi * ((s.X - 0.4) + (s.Y - 0.2))) * sinc2
        err[n] = np.mean(np.abs(s.U[0] - exact))
    order = np.log2(err[32] / err[64])
    # measured 1.96 (MC), 1.99 (van Leer)
    assert order > 1.8
    assert err[64] < 6e-4


# ------------------------------------------------------- linear theory ----
def _linear():
    pytest.importorskip("scipy")
    spec = importlib.util.spec_from_file_location("kh_linear", os.path.join(TOOLS, "linear.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_linear_constants():
    lin = _linear()
    inc = lin.sheet_incompressible()
    assert inc.real == pytest.approx(mcnally.SHEET_GROWTH_RATE_INCOMPRESSIBLE, rel=1e-14)
    assert inc.real == pytest.approx(4 * np.pi * np.sqrt(2) / 3, rel=1e-14)
    com = lin.sheet_compressible()
    assert com.real == pytest.approx(mcnally.SHEET_GROWTH_RATE_COMPRESSIBLE, abs=1e-5)
    assert com.real < inc.real
    assert mcnally.LINEAR_GROWTH_RATE < mcnally.SHEET_GROWTH_RATE_COMPRESSIBLE
    # the box mode of the seeded mirror class (p = 0 at y = 0, 1/2): the
    # shooting residual vanishes at sigma = 2.83187 + 1.02992i (README; the
    # Fourier eigenproblem converges to it, 2.8313 at n = 1024) and is O(0.3)
    # 0.01 away.  (No LAPACK here: dense eig under a loaded multi-threaded BLAS
    # takes seconds.)
    sig = mcnally.LINEAR_GROWTH_RATE + 1.02992j
    assert abs(lin.box_shoot_residual(sig, "p0", rtol=1e-8)) < 2e-3
    for off in (-0.01, 0.01, 0.01j):
        assert abs(lin.box_shoot_residual(sig + off, "p0", rtol=1e-8)) > 0.1
    # the other class is not at that sigma
    assert abs(lin.box_shoot_residual(sig, "v0", rtol=1e-8)) > 0.1
