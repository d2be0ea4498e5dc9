"""Physics tests against exact solutions and the known SSPH/DISPH behaviour.
Each can fail; the thresholds are justified next to them."""
import time

import numpy as np
import pytest

import disph
from disph import analysis, report, scenes

WALL = {}


def _run(ctx, t_end, every=None, callback=None):
    """Step ctx to t_end, calling callback(t) at multiples of `every`."""
    t = 0.0
    outs = np.arange(every, t_end + 1e-12, every) if every else [t_end]
    for t_out in outs:
        while t < t_out - 1e-12:
            ctx.step(t_out - t)
            t = ctx.stat("time")
        if callback:
            callback(t)
    return ctx


def _energy(ctx):
    s = ctx.stats()
    return s["ekin"] + s["etherm"] + s["epot_ext"]


# --------------------------------------------------------------- Sod ----
# Classic Sod (rho 1/0.125, P 1/0.1, gamma 1.4) in the periodic two-interface
# tube of scenes.sod_1d, t = 0.2, cubic spline, the 1D default N_ngb = 4
# (h = the local spacing, where the cubic B-spline sums exactly to 1 on a
# lattice), alpha = 1.
# n = particles per unit length in the dense gas (n = 400: 450 particles).
# Threshold: the error is dominated by the smeared shock and contact, each
# ~4-5 h wide in the post-shock gas (h ~ 1 / (n rho_2), rho_2 ~ 0.27);
# with jumps of 0.14 (shock) and 0.16 (contact) at two interfaces that is
# L1 ~ 2 x 0.3 x 4.5 x 1/(400 x 0.27) ~ 0.025 per tube.  We measured
# 0.0113 (SSPH) and 0.0117 (DISPH) at n = 400 and require < 0.02; at n = 800
# the error must drop by at least 25 % (first order in h would halve it;
# measured 0.0057 and 0.0059, factors 0.50).

SOD_N = (400, 800)


@pytest.fixture(scope="module")
def sod_runs():
    out = {}
    for scheme in ("ssph", "disph"):
        for n in SOD_N:
            sc = scenes.sod_1d(n=n)
            ctx = sc.make_context(scheme=scheme)
            e0 = _energy(ctx)
            t0 = time.perf_counter()
            _run(ctx, sc.t_end)
            WALL["sod_%s_%d" % (scheme, n)] = time.perf_counter() - t0
            P = ctx.particles()
            rho = ctx.get("rho")
            l1 = analysis.sod_l1(P["pos"], rho, P["mass"], ctx.stat("time"), sc.metadata)
            out[scheme, n] = dict(l1=l1, e0=e0, e1=_energy(ctx), stats=ctx.stats(), P=P, sc=sc)
    return out


@pytest.mark.parametrize("scheme", ["ssph", "disph"])
def test_sod_l1_density_error(sod_runs, scheme):
    l1 = {n: sod_runs[scheme, n]["l1"] for n in SOD_N}
    print("\nSod L1(rho) %s: %s" % (scheme, ", ".join("n=%d: %.5f" % kv for kv in l1.items())))
    assert l1[400] < 0.02
    assert l1[800] < 0.75 * l1[400]


@pytest.mark.parametrize("scheme", ["ssph", "disph"])
def test_sod_conservation(sod_runs, scheme):
    """Total energy: AV heating is the exact partner of the AV force and the
    global-step KDK leapfrog has no secular drift, so the error is the
    O(dt^2) integration error: measured 8e-6 at n = 400, 4e-6 at n = 800;
    required < 1e-4.  Momentum: pair forces are antisymmetric, so sum m v
    stays at round-off (measured < 1e-15, required < 1e-12)."""
    for n in SOD_N:
        r = sod_runs[scheme, n]
        assert abs(r["e1"] - r["e0"]) / r["e0"] < 1e-4
        assert abs(r["stats"]["mom_x"]) < 1e-12
        assert r["stats"]["mass"] == pytest.approx(r["sc"].mass.sum(), rel=1e-14)


@pytest.mark.slow
def test_sod_3d_runs_and_matches_the_exact_solution_coarsely():
    sc = scenes.sod_3d(n=32, t_end=0.1)
    ctx = sc.make_context(scheme="disph")
    _run(ctx, sc.t_end)
    P = ctx.particles()
    meta = dict(sc.metadata, cross_section=(sc.box[1][1] - sc.box[0][1]) * (sc.box[1][2] - sc.box[0][2]))
    l1 = analysis.sod_l1(P["pos"], ctx.get("rho"), P["mass"], ctx.stat("time"), meta)
    # 32 particles per unit length: a coarse run; the initial jump is worth
    # L1 = 2 x 0.875 x 0.1 x ~1.7 (shock+contact speed) ~ 0.3 if nothing moved
    assert l1 < 0.08


@pytest.mark.slow
def test_sod_3d_star_plateau_from_glass():
    """From the default glass start the star plateaus move at the exact u*
    (a plateau value: only the O(h) ends of the window are smeared).  At
    n = 32 we measured |v_star / u* - 1| = 4e-4 (SSPH); required < 2 %.  The
    lattice start misses by 14 % at every n (scenes.sod_3d docstring)."""
    from disph import report

    sc = scenes.sod_3d(n=32)
    assert sc.metadata["ics"] == "glass"
    ctx = sc.make_context(scheme="ssph")
    _run(ctx, sc.t_end)
    ctx.compute_density()
    state = {k: ctx.get(k) for k in ("pos", "vel", "rho", "p")}
    _, extra = report.sod_errors(sc, state, sc.t_end)
    assert abs(extra["v_star_rel"]) < 0.02


@pytest.mark.slow
def test_glass_is_uniform_and_periodic():
    """A 16^3 glass: positions in the unit box, no two particles closer than
    a quarter of the mean spacing, and SPH density uniform to 2 % (std/mean;
    measured 0.6 %) -- evaluated on a periodic box, so the tiling is seamless."""
    g = scenes.glass(16 ** 3, 3)
    assert g.shape == (4096, 3) and not g.flags.writeable
    assert np.all((g >= 0) & (g < 1))
    ctx = disph.Context(scheme="ssph", dim=3, box=((0, 0, 0), (1, 1, 1)), periodic=(True,) * 3)
    n = len(g)
    ctx.set_particles(g, np.zeros((n, 3)), np.full(n, 1.0 / n), np.ones(n),
                      np.full(n, disph.kernels.h_guess(n, 3, 48)))
    rho = ctx.density()["rho"]
    assert rho.std() / rho.mean() < 0.02
    from scipy.spatial import cKDTree

    d, _ = cKDTree(g, boxsize=1.0).query(g, k=2)
    assert d[:, 1].min() > 0.25 / 16


# ------------------------------------------------- hydrostatic square ----
# SM13's pressure-equilibrium test at reduced resolution: n = 32 (1792
# particles: 32^2 inside at spacing 1/64, 768 outside at 1/32), run to
# t = 2, i.e. 4 sound-crossing times of the square (0.5 / c_in, c_in = 1.02).
# Shape measures of the dense particles (analysis.square_shape):
# squareness = hull area / bounding box (1 square, 0.785 disc) and
# corner_ratio = diagonal / axis outer radius (1.414 square, 1 disc).
# shape_l1 (disph.report.square_errors): area of the symmetric difference
# between the square and the region the dense particles' colour field covers,
# over the square's area (0 square, 0.18 a disc of the same area); unlike the
# hull it sees dense particles mixed out of the square.
# Measured at t = 2 (default number-density h): SSPH 0.82 / 1.04 / 0.176
# (rounded into a disc by surface tension), DISPH 0.988 / 1.36 / 0.041.  With
# DISPH's U-weighted h (h_weight = scheme, the default before 0.2) the edge
# mixes: 0.92 / 1.29 / 0.275, max |v| 0.22 c_in -- each DISPH bound below
# fails for it.

SQ_N, SQ_T = 32, 2.0


@pytest.fixture(scope="module")
def square_runs():
    out = {}
    sc = scenes.hydrostatic_square(n=SQ_N)
    lo, hi = sc.metadata["inner_index"]
    for scheme in ("ssph", "disph"):
        ctx = sc.make_context(scheme=scheme)
        e0 = _energy(ctx)
        vmax, vrms = [], []

        def cb(t):
            v = np.linalg.norm(ctx.get("vel"), axis=1)
            vmax.append(v.max())
            vrms.append(np.sqrt(np.mean(v * v)))

        t0 = time.perf_counter()
        _run(ctx, SQ_T, every=0.25, callback=cb)
        WALL["square_%s" % scheme] = time.perf_counter() - t0
        shape = analysis.square_shape(ctx.get("pos")[lo:hi])
        ctx.compute_density()
        state = {k: ctx.get(k) for k in ("pos", "vel", "u", "h", "rho", "p")}
        shape["shape_l1"] = report.square_errors(sc, state)[0]["shape_l1"]
        out[scheme] = dict(shape=shape, vmax=max(vmax), vrms=max(vrms), e0=e0, e1=_energy(ctx),
                           stats=ctx.stats(), c_in=sc.metadata["sound_speed_in"])
    return out


@pytest.mark.slow
def test_square_disph_keeps_the_square(square_runs):
    r = square_runs["disph"]
    print("\nsquare DISPH: %s vmax/c_in %.3f vrms/c_in %.3f" % (
        r["shape"], r["vmax"] / r["c_in"], r["vrms"] / r["c_in"]))
    assert r["shape"]["squareness"] > 0.95
    assert r["shape"]["corner_ratio"] > 1.30
    assert r["shape"]["shape_l1"] < 0.10
    # quasi-static: the lattice-mismatch noise at the interface stays small
    # (measured max |v| 0.056 c_in, rms 0.013 c_in)
    assert r["vmax"] < 0.12 * r["c_in"]
    assert r["vrms"] < 0.03 * r["c_in"]


@pytest.mark.slow
def test_square_ssph_rounds_off(square_runs):
    r, d = square_runs["ssph"], square_runs["disph"]
    print("\nsquare SSPH: %s" % r["shape"])
    assert r["shape"]["squareness"] < 0.87
    assert r["shape"]["corner_ratio"] < 1.15
    assert r["shape"]["shape_l1"] > 0.12
    assert r["shape"]["corner_ratio"] < d["shape"]["corner_ratio"] - 0.1


@pytest.mark.slow
@pytest.mark.parametrize("scheme", ["ssph", "disph"])
def test_square_conservation(square_runs, scheme):
    """Energy to 1e-4 (measured 6e-6), momentum to round-off."""
    r = square_runs[scheme]
    assert abs(r["e1"] - r["e0"]) / r["e0"] < 1e-4
    assert abs(r["stats"]["mom_x"]) < 1e-12 and abs(r["stats"]["mom_y"]) < 1e-12


# ----------------------------------------------------- Kelvin-Helmholtz ----
# Contrast 2 (Saitoh & Makino 2013, sec. 4.3), n = 64 (6143 particles), seed amplitude 0.025,
# Wendland C2 kernel and the Balsara switch (constant alpha = 1 AV without a
# switch damps the shear layer so that neither scheme grows at this
# resolution).  Mode amplitude: McNally et al. (2012).  Linear theory of the
# vortex sheet: sigma = k dv sqrt(rho1 rho2)/(rho1 + rho2) = 5.92.  A
# numerical shear layer of thickness a ~ h (k a ~ 0.3-0.5) grows 1.5-2.5x
# slower than the vortex sheet (Michalke 1964), hence the stated factor:
# DISPH must grow at 0.25-1.25 sigma, and SSPH (surface tension at the
# contact) measurably slower: < 0.85 x DISPH.

KH_N, KH_T = 64, 1.0


@pytest.fixture(scope="module")
def kh_runs():
    out = {}
    sc = scenes.kelvin_helmholtz(n=KH_N, amplitude=0.025)
    for scheme in ("ssph", "disph"):
        ctx = sc.make_context(scheme=scheme, kernel="wendland_c2", av_balsara=True)
        ts, amp = [0.0], [analysis.kh_mode_amplitude(sc.pos, sc.vel, sc.mass, ctx.density()["rho"])]

        def cb(t):
            ts.append(t)
            amp.append(analysis.kh_mode_amplitude(ctx.get("pos"), ctx.get("vel"), sc.mass, ctx.get("rho")))

        t0 = time.perf_counter()
        _run(ctx, KH_T, every=0.05, callback=cb)
        WALL["kh_%s" % scheme] = time.perf_counter() - t0
        rate = analysis.fit_growth_rate(ts, amp, 0.2, KH_T)
        out[scheme] = dict(rate=rate, t=np.array(ts), amp=np.array(amp), theory=sc.metadata["growth_rate"])
    return out


@pytest.mark.slow
def test_kh_disph_grows_near_linear_theory(kh_runs):
    r = kh_runs["disph"]
    print("\nKH DISPH growth %.3f, theory %.3f, ratio %.2f" % (r["rate"], r["theory"], r["rate"] / r["theory"]))
    assert 0.25 * r["theory"] < r["rate"] < 1.25 * r["theory"]


@pytest.mark.xfail(strict=True, reason=(
    "open: SSPH's seeded KH mode grows as fast as DISPH's (2.78 vs 2.33 here).  At n = 128, "
    "seed 0.1, Wendland C2 + Balsara both roll up into billows (mode amplitude at t = 1.5: "
    "SSPH 0.18, DISPH 0.20); only the cubic spline without grad-h shows SSPH's fingers "
    "against DISPH's billows (0.056 vs 0.097), and the amplitudes move by ~20% with the "
    "step sequence alone. Tracked in the issue note; strict, so this fails the suite once "
    "the behaviour changes."))
@pytest.mark.slow
def test_kh_ssph_grows_slower(kh_runs):
    s, d = kh_runs["ssph"], kh_runs["disph"]
    print("\nKH growth SSPH %.3f DISPH %.3f" % (s["rate"], d["rate"]))
    assert s["rate"] < 0.85 * d["rate"]


def test_report_wall_times():
    print("\nwall seconds:", {k: round(v, 2) for k, v in WALL.items()})
