"""Tests of the work-precision report (disph.report), of the references it
measures against (disph.exact.sedov, disph.exact) and of the Gresho-Chan scene
(disph.exact.gresho).

One quick report (``python -m disph report --quick``, ~2-4 minutes) is run
once for the module and shared by the tests that read its outputs.  The
thresholds come from theory, not from earlier output:

* shocks and contacts are smeared over O(h) ~ 1/n, so L1 errors of Sod and
  Sedov converge at first order; we ask for a fitted order >= 0.7, the
  issue's acceptance criterion, leaving room for the pre-asymptotic range;
* DISPH's point (Saitoh & Makino 2013) is that it has no pressure blip at
  the contact discontinuity: its contact-window pressure error must be below
  SSPH's, each with and without grad-h.

Known failures are marked ``xfail(strict=True)`` with the reason, so the
acceptance criterion stays visible and the mark must go once they are fixed.
"""
import math
import os
import struct

import numpy as np
import pytest

import disph
from disph import exact, report, scenes
from disph.exact import gresho, sedov

FORMS = [f.label for f in report.formulations()]
# zeta = 1 DISPH, and DISPH_EOS, which for the ideal gas is the same formulation
DISPH_FORMS = [f.label for f in report.formulations() if f.scheme in ("disph", "disph_eos")]


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    rc = report.main(["--quick", "--out", str(out)])
    assert rc == 0
    rows = report.read_csv(os.path.join(out, "work_precision.csv"))
    import json

    with open(os.path.join(out, "runs.json")) as f:
        runs = json.load(f)
    return {"out": str(out), "rows": rows, "runs": runs}


def _ladder(rows, problem, scheme, error_name):
    rs = sorted((r for r in rows if r["problem"] == problem and r["scheme"] == scheme
                 and r["error_name"] == error_name), key=lambda r: r["n"])
    return np.array([r["n"] for r in rs]), np.array([r["error"] for r in rs])


# ------------------------------------------------------------- the CSV ----

@pytest.mark.slow
def test_csv_has_exactly_the_columns(quick):
    with open(os.path.join(quick["out"], "work_precision.csv")) as f:
        header = f.readline().strip()
    assert header == "problem,scheme,kernel,n,threads,wall_s,lib_s,steps,error_name,error"


@pytest.mark.slow
def test_csv_rows_one_per_run_and_error(quick):
    rows = quick["rows"]
    keys = [(r["problem"], r["scheme"], r["n"], r["error_name"]) for r in rows]
    assert len(keys) == len(set(keys))
    for name, p in report.PROBLEMS.items():
        prow = [r for r in rows if r["problem"] == name]
        forms = [f.label for f in p.formulations(report.formulations())]
        assert {r["scheme"] for r in prow} == set(forms), name
        assert {r["error_name"] for r in prow} == set(p.error_names), name
        # every formulation it accepts ran the whole quick ladder
        for s in forms:
            ns = {r["n"] for r in prow if r["scheme"] == s}
            assert len(ns) == len(p.ladder_quick), (name, s, ns)
        assert {r["kernel"] for r in prow} == {p.kernel or "cubic"}
    assert {r["threads"] for r in rows} == {1}


@pytest.mark.slow
def test_csv_timings_are_consistent(quick):
    """wall_s is the whole run, lib_s the part inside the library: 0 < lib_s
    <= wall_s; both, and steps, are repeated across one run's error names."""
    runs = {}
    for r in quick["rows"]:
        assert r["steps"] > 0
        assert 0 < r["lib_s"] <= r["wall_s"]
        key = (r["problem"], r["scheme"], r["n"])
        runs.setdefault(key, set()).add((r["wall_s"], r["lib_s"], r["steps"]))
    assert all(len(v) == 1 for v in runs.values())


@pytest.mark.slow
def test_every_run_succeeded(quick):
    failed = [(r["problem"], r["scheme"], r["n"], r["message"]) for r in quick["runs"]["runs"]
              if not r["ok"]]
    assert failed == []
    assert all(np.isfinite(r["error"]) for r in quick["rows"])


# ------------------------------------------------ convergence: Sod, Sedov ----

@pytest.mark.slow
@pytest.mark.parametrize("scheme", FORMS)
@pytest.mark.parametrize("error_name", ["rho_l1", "p_l1", "v_l1"])
def test_sod1d_errors_fall_at_first_order(quick, scheme, error_name):
    n, e = _ladder(quick["rows"], "sod1d", scheme, error_name)
    assert e[-1] < e[0]
    assert report.fit_order(n, e) >= 0.7


@pytest.mark.slow
@pytest.mark.parametrize("scheme", FORMS)
def test_sod1d_star_velocity_converges(quick, scheme):
    """The velocity of the star plateaus (both sides of the contact) must
    approach the exact u* at first order (it is a plateau value: nothing but
    O(h) smearing at its ends should remain)."""
    rs = sorted((r for r in quick["runs"]["runs"] if r["problem"] == "sod1d"
                 and r["scheme"] == scheme), key=lambda r: r["n"])
    n = np.array([r["n"] for r in rs])
    err = np.abs([r["extra"]["v_star_rel"] for r in rs])
    assert report.fit_order(n, err) >= 0.7


@pytest.mark.slow
@pytest.mark.parametrize("scheme", FORMS)
def test_sedov_density_error_falls_at_first_order(quick, scheme, request):
    """L1 of the mass density against the similarity solution (the same SPH
    estimator applied to every formulation's particles, so it measures where
    the mass went)."""
    if scheme == "gdisph":
        request.applymarker(pytest.mark.xfail(strict=True, reason=(
            "GDISPH (zeta = 0.1) without grad-h: 0.243, 0.229, 0.182 at 12^3-20^3, order 0.55 "
            "(with grad-h 0.74; SSPH 0.70): the quick ladder is too short for this one")))
    if scheme in DISPH_FORMS:
        request.applymarker(pytest.mark.xfail(strict=True, reason=(
            "DISPH (zeta = 1) heats the cold gas ahead of the blast (the q of a cold particle "
            "is dominated by hot neighbours): at 12^3-20^3 its density "
            "error does not fall; GDISPH (zeta = 0.1) is the remedy SM13 used")))
    n, e = _ladder(quick["rows"], "sedov", scheme, "rho_mass_l1")
    assert e[-1] < e[0]
    assert report.fit_order(n, e) >= 0.7


@pytest.mark.slow
@pytest.mark.parametrize("pair", [("disph", "ssph"), ("disph_gradh", "ssph_gradh")])
def test_disph_contact_pressure_error_below_ssph(quick, pair):
    d, s = pair
    nd, ed = _ladder(quick["rows"], "sod1d", d, "p_l1_contact")
    ns, es = _ladder(quick["rows"], "sod1d", s, "p_l1_contact")
    assert nd[-1] == ns[-1]
    assert ed[-1] < es[-1]


# ------------------------------------------------- plots and REPORT.md ----

@pytest.mark.slow
def test_pngs_exist_and_are_pngs(quick):
    for name in report.PROBLEMS:
        for kind in ("work_precision", "convergence"):
            path = os.path.join(quick["out"], "%s_%s.png" % (name, kind))
            with open(path, "rb") as f:
                head = f.read(24)
            assert head[:8] == b"\x89PNG\r\n\x1a\n"
            w, h = struct.unpack(">II", head[16:24])
            assert w >= 600 and h >= 400


@pytest.mark.slow
def test_report_md_is_filled_from_this_run(quick):
    with open(os.path.join(quick["out"], "REPORT.md")) as f:
        md = f.read()
    assert "quick mode" in md and "Quick mode" in md
    for name, p in report.PROBLEMS.items():
        assert "## %s" % p.title in md
        for kind in ("work_precision", "convergence"):
            assert "(%s_%s.png)" % (name, kind) in md
    rows = quick["rows"]
    # the headline numbers: every formulation's error at the largest n and its
    # fitted order, formatted as REPORT.md formats them
    for name, p in report.PROBLEMS.items():
        for en in p.error_names:
            for s in [f.label for f in p.formulations(report.formulations())]:
                n, e = _ladder(rows, name, s, en)
                assert report._g(e[-1]) in md
                assert report._g(report.fit_order(n, e), 2) in md
    # the cheapest-formulation sentences exist for every error measure
    assert md.count("Cheapest: **") >= sum(len(p.error_names) for p in report.PROBLEMS.values())


def test_cli_rejects_unknown_problem(capsys):
    assert report.main(["--problems", "nosuchproblem"]) == 2


# ------------------------------- the sections added for issue 9 (quick) ----

@pytest.mark.slow
def test_disph_eos_is_disph_for_an_ideal_gas(quick):
    """DISPH_EOS with an ideal gas is DISPH: the same errors on every ideal-gas
    problem (what lets the full report leave disph_eos out there) except the
    hydrostatic square, whose 1500 steps of a static, noise-driven state
    amplify the small differences of the two code paths (measured: up to 10% in
    v_l1 at n = 24; the report says so)."""
    rows = quick["rows"]
    checked = 0
    for name, p in report.PROBLEMS.items():
        if not p.ideal_gas or name == "square":
            continue
        for a, b in (("disph", "disph_eos"), ("disph_gradh", "disph_eos_gradh")):
            for en in p.error_names:
                na, ea = _ladder(rows, name, a, en)
                nb, eb = _ladder(rows, name, b, en)
                assert list(na) == list(nb) and len(na) > 0
                np.testing.assert_array_equal(ea, eb, err_msg="%s %s %s" % (name, b, en))
                checked += 1
    assert checked > 20


def test_full_mode_leaves_disph_eos_out_only_for_ideal_gas():
    forms = report.formulations()
    full = [f.scheme for f in report.problem_formulations(report.PROBLEMS["sod1d"], forms, False)]
    quick = [f.scheme for f in report.problem_formulations(report.PROBLEMS["sod1d"], forms, True)]
    eos = [f.scheme for f in report.problem_formulations(report.PROBLEMS["contact_eos"], forms,
                                                         False)]
    assert "disph_eos" not in full and "disph_eos" in quick and "disph_eos" in eos
    assert "disph" in full and "disph" not in eos


def test_sedov_binned_l1_counts_outliers_in_full():
    """Shell-binned L1: a constant offset c gives c; one particle with a huge
    density counts with its shell's volume, whatever its own volume."""
    from disph.report.sedov import sedov_binned_l1

    rng = np.random.default_rng(3)
    r = rng.uniform(0.0, 0.5, 20000)
    ex = 1.0 + r
    assert sedov_binned_l1(r, ex, ex, 0.05, 0.5) == 0.0
    assert sedov_binned_l1(r, ex + 0.25, ex, 0.05, 0.5) == pytest.approx(0.25, rel=1e-12)
    rho = ex.copy()
    k = int(np.argmin(np.abs(r - 0.42)))          # a particle in the shell [0.40, 0.45)
    rho[k] += 1e4
    cnt = np.sum((r >= 0.40) & (r < 0.45))
    shell = (0.45 ** 3 - 0.40 ** 3) / 0.5 ** 3   # its share of the sphere's volume
    assert sedov_binned_l1(r, rho, ex, 0.05, 0.5) == pytest.approx(1e4 / cnt * shell, rel=1e-9)


@pytest.mark.slow
def test_sedov_zeta1_disph_blows_up_and_is_exempt(quick):
    """The shell-binned own density (no per-particle weight) shows the zeta = 1
    DISPH blow-up that the volume-weighted rho_l1 hides; REPORT.md exempts it
    from the order and says why."""
    rows = quick["rows"]
    _, es = _ladder(rows, "sedov", "ssph", "rho_binned_l1")
    _, eg = _ladder(rows, "sedov", "gdisph", "rho_binned_l1")
    for s in DISPH_FORMS:
        _, ed = _ladder(rows, "sedov", s, "rho_binned_l1")
        _, ew = _ladder(rows, "sedov", s, "rho_l1")
        assert ed[-1] > 10 * max(es[-1], eg[-1]), s
        assert ed[-1] > 10 * ew[-1], s
    with open(os.path.join(quick["out"], "REPORT.md")) as f:
        md = f.read()
    assert "Exempt from the order: %s (zeta = 1 DISPH" % ", ".join(DISPH_FORMS) in md
    assert "SSPH's shock-radius lag and the viscosity switch" in md
    for label in ("constant alpha = 1", "Morris-Monaghan switch", "Cullen-Dehnen switch"):
        assert "%s R_peak / R - 1 = " % label in md


@pytest.mark.slow
def test_gresho_switch_lowers_the_error(quick):
    """Constant alpha = 1 damps the vortex's shear; the Cullen-Dehnen switch
    (shear limiter) keeps alpha near av_alpha_min there, so the v_phi error
    is lower for every formulation at the largest quick n."""
    rows = quick["rows"]
    for s in FORMS:
        n0, e0 = _ladder(rows, "gresho", s, "vphi_l1")
        n1, e1 = _ladder(rows, "gresho_switch", s, "vphi_l1")
        assert n0[-1] == n1[-1]
        assert e1[-1] < 0.9 * e0[-1], (s, e0[-1], e1[-1])


@pytest.mark.slow
def test_kh_mcnally_section(quick):
    """M(t) against the reference: the figure, the per-formulation table, and
    DISPH (the scene's chosen formulation) closer to the reference than SSPH
    at the largest quick n (SM13: SSPH's surface tension at the interface)."""
    path = os.path.join(quick["out"], "kh_mcnally_M.png")
    with open(path, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    with open(os.path.join(quick["out"], "REPORT.md")) as f:
        md = f.read()
    assert "(kh_mcnally_M.png)" in md
    assert "**M(t) against the Godunov reference**" in md
    for s in FORMS:
        assert "\n| %s | " % s in md
    rows = quick["rows"]
    _, ed = _ladder(rows, "kh_mcnally", "disph", "m_error")
    _, es = _ladder(rows, "kh_mcnally", "ssph", "m_error")
    assert ed[-1] < es[-1]


@pytest.mark.slow
def test_rt_disph_growth_rate_near_theory(quick):
    """DISPH's fitted RT growth rate within 20% of the exact linear rate at the
    largest quick n (issue 9 asks 20% at n = 128; n = 48 must already do)."""
    rows = quick["rows"]
    for s in ("disph", "disph_gradh", "gdisph"):
        _, e = _ladder(rows, "rt", s, "growth_rate")
        assert e[-1] < 0.2, (s, e[-1])


@pytest.mark.slow
def test_summary_table_is_filled_from_the_csv(quick):
    """The summary at the top: one row per problem family, before the headline
    numbers; each row's target is the median of the family's best errors
    (recomputed here from the CSV) and the named cheapest ladder reaches it."""
    with open(os.path.join(quick["out"], "REPORT.md")) as f:
        md = f.read()
    i = md.index("## Summary: the cheapest way to a given accuracy")
    assert i < md.index("## Headline numbers")
    assert "(eos/REPORT.md)" in md[:i] and "(stability/STABILITY.md)" in md[:i]
    rows = quick["rows"]
    fams = {}
    for name, p in report.PROBLEMS.items():
        fams.setdefault(p.family_name, []).append(p)
    block = md[i:md.index("| libdisph |")]
    lines = {ln.split(" | ")[0][2:]: ln for ln in block.split("\n") if ln.startswith("| ")}
    for fam, ps in fams.items():
        en = ps[0].primary_error
        best = {}
        for p in ps:
            for r in rows:
                if r["problem"] == p.name and r["error_name"] == en:
                    k = (p.name, r["scheme"])
                    best[k] = min(best.get(k, np.inf), r["error"])
        target = float(np.median(list(best.values())))
        line = lines[fam]
        shown = float(line.split("`%s` <= " % en)[1].split(" ")[0])
        assert shown == pytest.approx(target, rel=6e-3), (fam, shown, target)
        who = line.split("the cheapest is **")[1].split("**")[0]
        scheme = who.split(" (")[0]
        settings = who.split(" (", 1)[1]
        ok = [p for p in ps if (p.name, scheme) in best and best[(p.name, scheme)] <= target
              and report.markdown._settings_text(p) + ")" == settings]
        assert ok, (fam, who)


@pytest.mark.slow
def test_merge_rewrites_the_same_csv(quick, tmp_path):
    out = tmp_path / "merged"
    assert report.main(["--merge", quick["out"], "--out", str(out)]) == 0
    with open(os.path.join(quick["out"], "work_precision.csv")) as f:
        a = f.read()
    with open(out / "work_precision.csv") as f:
        b = f.read()
    assert a == b
    assert (out / "REPORT.md").exists()


# ---------------------------------------------------- report helpers ----

def test_fit_order_recovers_a_power_law():
    n = np.array([10, 20, 40, 80.0])
    assert report.fit_order(n, 3.0 * n ** -1.3) == pytest.approx(1.3, rel=1e-12)
    assert report.fit_order(n, 2.0 * n ** 0.5) == pytest.approx(-0.5, rel=1e-12)
    assert math.isnan(report.fit_order([10], [1.0]))
    # NaN points are skipped
    assert report.fit_order([10, 20, 40], [1.0, np.nan, 0.25]) == pytest.approx(1.0)


def test_time_to_reach_interpolates_in_log_log():
    walls = [1.0, 4.0, 16.0]
    errs = [1e-1, 1e-2, 1e-3]
    t, how = report.time_to_reach(walls, errs, 10 ** -1.5)
    assert how == "interpolated" and t == pytest.approx(2.0)
    assert report.time_to_reach(walls, errs, 0.5) == (1.0, "first point")
    t, how = report.time_to_reach(walls, errs, 1e-4)
    assert how == "not reached" and math.isnan(t)


def test_l1_mean_is_volume_weighted():
    v = np.array([1.0, 3.0])
    assert report.l1_mean(v, np.zeros(2), np.array([3.0, 1.0])) == pytest.approx(1.5)
    assert report.l1_mean(v, np.zeros(2), np.ones(2), np.array([False, True])) == 3.0


def test_sod_contact_window_lies_on_the_star_plateaus():
    sc = disph.scenes.sod_1d(n=100)
    m = sc.metadata
    x_c, w = report.sod_contact_window(m, sc.t_end)
    rs = exact.RiemannSolver(m["rho_l"], m["p_l"], 0, m["rho_r"], m["p_r"], 0, m["gamma"])
    x = np.linspace(x_c - w, x_c + w, 201)
    rho, u, p = rs.sample(x, sc.t_end, x0=0.5)
    assert np.allclose(p, rs.star.p, rtol=1e-12)
    assert np.allclose(u, rs.star.u, rtol=1e-12)
    assert set(np.round(rho, 12)) == {round(rs.star.rho_l, 12), round(rs.star.rho_r, 12)}


def test_square_shape_error_of_a_disc():
    """An equal-area disc differs from the square by 2 x 4 circular segments:
    |disc - square| / |square| = 8 (R^2 acos(a/R) - a sqrt(R^2 - a^2)) / (2a)^2
    with a = 1/4, R = 1/(2 sqrt(pi)), = 0.181; the colour-field estimate must
    reproduce it to within its own error on the exact square."""
    n = 96
    pos = disph.scenes.lattice((-0.5, -0.5), (0.5, 0.5), (n, n))
    vol = np.full(len(pos), 1.0 / n ** 2)
    h = np.full(len(pos), disph.kernels.h_guess(n * n, 2, 20))
    a, R = 0.25, 0.5 / math.sqrt(math.pi)
    exact_value = 8 * (R * R * math.acos(a / R) - a * math.sqrt(R * R - a * a)) / (2 * a) ** 2
    sq = np.all(np.abs(pos[:, :2]) < a, axis=1)
    disc = np.hypot(pos[:, 0], pos[:, 1]) < R
    e_sq = report.square_shape_error(pos, h, vol, sq)
    e_disc = report.square_shape_error(pos, h, vol, disc)
    assert e_sq < 0.1 * exact_value
    assert abs(e_disc - exact_value) <= e_sq + 2 * (1.0 / n) / (2 * a)  # + one spacing of perimeter


# ------------------------------------------- Sedov similarity solution ----
# Literature values (Sedov 1959; Kamm & Timmes 2007, table of the energy
# integral alpha with xi0 = alpha^(-1/5) for the standard omega = 0 case):
# xi0 = 1.1517 (gamma = 5/3), 1.0328 (gamma = 1.4), spherical.

@pytest.mark.parametrize("gamma,xi0", [(5.0 / 3.0, 1.1517), (1.4, 1.0328)])
def test_sedov_xi0_matches_the_literature(gamma, xi0):
    assert sedov.xi0(gamma) == pytest.approx(xi0, abs=2e-4)


@pytest.mark.parametrize("E,rho,t,gamma", [(1.0, 1.0, 0.05, 5.0 / 3.0), (2.5, 0.3, 0.7, 1.4)])
def test_sedov_shock_radius_and_jump_conditions(E, rho, t, gamma):
    sol = sedov.SedovSolution(t, E=E, rho=rho, gamma=gamma)
    R = sedov.xi0(gamma) * (E * t * t / rho) ** 0.2
    assert sol.R == pytest.approx(R, rel=1e-12)
    # R ~ t^(2/5)
    assert sedov.shock_radius(2 * t, E, rho, gamma) / sedov.shock_radius(t, E, rho, gamma) == \
        pytest.approx(2 ** 0.4, rel=1e-12)
    # strong-shock Rankine-Hugoniot state just behind R, shock speed D = dR/dt = 2R/(5t)
    D = 2 * R / (5 * t)
    r_in, v_in, p_in, _ = sol(np.array([R * (1 - 1e-9)]))
    assert r_in[0] == pytest.approx(rho * (gamma + 1) / (gamma - 1), rel=1e-5)
    assert v_in[0] == pytest.approx(2 * D / (gamma + 1), rel=1e-5)
    assert p_in[0] == pytest.approx(2 * rho * D * D / (gamma + 1), rel=1e-5)
    # undisturbed outside
    r_out, v_out, _, _ = sol(np.array([R * (1 + 1e-9), 2 * R]))
    assert np.all(r_out == rho) and np.all(v_out == 0)


@pytest.mark.parametrize("E,rho,t,gamma", [(1.0, 1.0, 0.05, 5.0 / 3.0), (2.5, 0.3, 0.7, 1.4)])
def test_sedov_energy_and_mass_integrals(E, rho, t, gamma):
    """Energy: Int (rho v^2/2 + P/(g-1)) 4 pi r^2 dr = E.  Mass: the blast
    has swept up all the gas inside R, Int rho 4 pi r^2 dr = 4/3 pi rho R^3
    (independent of the energy normalisation, so it checks the profile)."""
    sol = sedov.SedovSolution(t, E=E, rho=rho, gamma=gamma)
    # our own quadrature (not SedovSolution.energy): Simpson on a fine grid
    r = np.linspace(0.0, sol.R * (1 - 1e-12), 400001)
    d, v, p, _ = sol(r)
    e = (0.5 * d * v * v + p / (gamma - 1)) * 4 * np.pi * r * r
    m = d * 4 * np.pi * r * r
    dr = r[1] - r[0]

    def simpson(f):
        return dr / 3 * (f[0] + f[-1] + 4 * f[1:-1:2].sum() + 2 * f[2:-1:2].sum())

    assert simpson(e) == pytest.approx(E, rel=2e-4)
    assert simpson(m) == pytest.approx(4 / 3 * np.pi * rho * sol.R ** 3, rel=2e-4)


def test_sod_star_state_matches_toro():
    """Toro (2009) table 4.2, test 1 (Sod): p* = 0.30313, u* = 0.92745."""
    rs = exact.RiemannSolver(1.0, 1.0, 0.0, 0.125, 0.1, 0.0, 1.4)
    assert rs.star.p == pytest.approx(0.30313, abs=1e-5)
    assert rs.star.u == pytest.approx(0.92745, abs=1e-5)


# ---------------------------------------------------- Gresho-Chan scene ----

def test_gresho_profiles_are_in_equilibrium():
    """P continuous and dP/dr = rho v_phi^2 / r (centrifugal balance)."""
    for r0 in (0.2, 0.4):
        assert gresho.gresho_pressure(r0 - 1e-12) == pytest.approx(gresho.gresho_pressure(r0 + 1e-12))
    r = np.array([0.05, 0.1, 0.15, 0.25, 0.3, 0.35, 0.45])
    eps = 1e-6
    dp = (gresho.gresho_pressure(r + eps) - gresho.gresho_pressure(r - eps)) / (2 * eps)
    assert np.allclose(dp, gresho.gresho_velocity(r) ** 2 / r, rtol=1e-6, atol=1e-8)
    assert gresho.gresho_pressure(0.0) == 5.0
    assert gresho.gresho_pressure(0.45) == pytest.approx(3 + 4 * math.log(2))


def test_gresho_scene():
    sc = scenes.gresho_chan(n=32)
    assert isinstance(sc, disph.Scene)
    assert sc.dim == 2 and sc.n == 32 * 32 and sc.periodic == (True, True, False)
    assert sc.mass.sum() == pytest.approx(1.0)
    r, vphi, vr = gresho.polar(sc.pos, sc.vel)
    assert np.allclose(vphi, gresho.gresho_velocity(r)) and np.allclose(vr, 0, atol=1e-15)
    g = sc.gamma
    assert np.allclose(sc.u, gresho.gresho_pressure(r) / ((g - 1) * 1.0))


def test_gresho_initial_acceleration_is_centripetal():
    """The SPH pressure force of the initial state supplies the centripetal
    acceleration -v_phi^2 / r: ring averages approach it as n grows (SPH's
    gradient error is O(h^2) in smooth regions; rings away from the kinks of
    v_phi at r = 0.2 and 0.4)."""
    errs = []
    for n in (32, 64):
        sc = scenes.gresho_chan(n=n)
        ctx = sc.make_context(scheme="ssph", threads=1, alpha=0.0)  # no viscosity in the shear
        acc, _ = ctx.forces()
        d = sc.pos[:, :2]
        r = np.hypot(d[:, 0], d[:, 1])
        a_r = np.sum(acc[:, :2] * d, axis=1) / np.maximum(r, 1e-12)
        rel = []
        for lo, hi in ((0.08, 0.15), (0.26, 0.34)):
            sel = (r > lo) & (r < hi)
            want = -np.mean(gresho.gresho_velocity(r[sel]) ** 2 / r[sel])
            rel.append(abs(np.mean(a_r[sel]) / want - 1))
        errs.append(max(rel))
    assert errs[1] < errs[0]
    assert errs[1] < 0.1
