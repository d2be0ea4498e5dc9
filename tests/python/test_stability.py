"""Tests of the stability suite (disph.stability, ``python -m disph stability``).

One ``--quick`` run of a small subset of the cases (~10-20 s) is shared by
the module: Toro's test 1, the density-scale Sod cases, the degenerate 1D
pair of coincident particles and the cold stream onto fixed wall particles,
every default formulation, with the plots and STABILITY.md.  It checks the
contract of the CSV (exactly the columns of project issue 10, item 2), that
every run either completed cleanly or stopped with a message naming the
particle, and the exact-solution errors:

* Toro 1 (equal masses, 200 particles per unit length in the left state):
  the L1 density error measured at this resolution is 0.01283 (SSPH) and
  0.01329 (DISPH), and it falls as n^-0.9 (0.0229 / 0.0237 at n = 100,
  0.0156 / 0.0162 at n = 160, 0.0065 / 0.0067 at n = 400).  The bound is the
  measured value + 20 %, what losing a fifth of the particles costs: it
  catches a degradation of that size, while the library's results are
  bitwise reproducible (thread-invariant), so only a compiler's rounding
  separates a correct build from the measurement.
* The density scales 1e-30 and 150 (rho and P times s, u and v unchanged)
  must reproduce the scale-1 run to 1e-12 (measured: 2-4e-14), and the
  power-of-two scales 2^-100 and 2^7 bitwise for SSPH and DISPH (measured: 0;
  GDISPH 3-4e-14 through pow()).
"""
import csv
import math
import os
import re

import numpy as np
import pytest

from disph import cli, stability
from disph.exact import RiemannSolver

SUBSET = "toro1,scale_sod_*,coincident_1d,stream_wall_m100"
SCALE_CASES = ("scale_sod_1e-30", "scale_sod_150", "scale_sod_2^-100", "scale_sod_2^7",
               "scale_sod_1+2^-52")
TORO1_BOUND = {"ssph": 1.2 * 0.01283, "disph": 1.2 * 0.01329}


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("stability"))
    rc = cli.main(["stability", "--quick", "--out", out, "--cases", SUBSET])
    assert rc == 0
    with open(os.path.join(out, "stability.csv"), newline="") as f:
        header = f.readline().strip()
    rows = stability.read_csv(os.path.join(out, "stability.csv"))
    return {"out": out, "header": header, "rows": rows}


def _rows(quick, case, scheme=None, base=True):
    out = [r for r in quick["rows"] if r["case"] == case and (scheme is None or r["scheme"] == scheme)]
    if base:  # the first row of a (case, scheme) is the run with the default settings
        seen, first = set(), []
        for r in out:
            if r["scheme"] not in seen:
                seen.add(r["scheme"])
                first.append(r)
        out = first
    return out


def test_csv_has_exactly_the_columns(quick):
    assert quick["header"] == ("case,scheme,settings,n,completed,t_reached,nan_count,min_u,"
                               "energy_error,momentum_error,error_name,error,wall_s,message")
    assert tuple(quick["header"].split(",")) == stability.COLUMNS


def test_every_case_and_formulation_ran(quick):
    cases = {r["case"] for r in quick["rows"]}
    assert cases == {"toro1", "coincident_1d", "stream_wall_m100"} | set(SCALE_CASES)
    for c in cases:
        assert {r["scheme"] for r in _rows(quick, c)} >= {"ssph", "disph", "gdisph"}, c


def test_completed_cleanly_or_stopped_with_a_clear_message(quick):
    for r in quick["rows"]:
        what = "%s/%s (%s)" % (r["case"], r["scheme"], r["settings"])
        if r["completed"] == "1":
            assert int(r["nan_count"]) == 0, what
            assert float(r["min_u"]) > 0, what
            assert r["message"] == "", what
            assert math.isfinite(float(r["energy_error"])), what
            assert math.isfinite(float(r["momentum_error"])), what
            assert float(r["t_reached"]) > 0, what
        else:
            assert r["completed"] == "0", what
            assert int(r["nan_count"]) == 0, what  # the state before the failing step
            assert r["message"].strip(), what
            if not r["message"].startswith("suite:"):  # the library's own error
                assert re.search(r"particle \d+|h\[\d+\]", r["message"]), (what, r["message"])


def test_toro1_errors_below_measured_bounds(quick):
    for scheme, bound in TORO1_BOUND.items():
        (r,) = _rows(quick, "toro1", scheme)
        assert r["completed"] == "1", r["message"]
        assert r["error_name"] == "rho_l1"
        err = float(r["error"])
        assert 0 < err < bound, (scheme, err, bound)
        assert abs(float(r["energy_error"])) < 1e-4, r  # leapfrog + AV, 0.2 time units
        assert float(r["momentum_error"]) < 1e-12, r    # pairwise forces: round-off


def test_density_scales_agree_to_1e12(quick):
    for case in SCALE_CASES:
        for r in _rows(quick, case):
            assert r["completed"] == "1", (case, r["scheme"], r["message"])
            assert r["error_name"] == "max_rel_diff"
            assert float(r["error"]) < 1e-12, (case, r["scheme"], r["error"])


def test_power_of_two_density_scales_are_bitwise(quick):
    # a power-of-two factor scales every input exactly: SSPH and DISPH have no
    # scale-dependent constant, so they reproduce the scale-1 run bit for bit
    # (GDISPH's P^zeta goes through pow() and agrees to ~4e-14 instead)
    for case in ("scale_sod_2^-100", "scale_sod_2^7"):
        for scheme in ("ssph", "disph"):
            (r,) = _rows(quick, case, scheme)
            assert float(r["error"]) == 0.0, (case, scheme, r["error"])


def test_square_scale_differences_are_rounding_not_scale(tmp_path):
    # In the hydrostatic square the scaled runs differ from scale 1 by up to a
    # few 1e-11 (in v, which is round-off noise there).  The control moves the
    # masses by one rounding step at scale 1: if the scaled runs' difference
    # came from the scale (a constant with units hidden somewhere) it would
    # stand far above the control's; rounding amplified by the flow gives the
    # same order for both.
    out = str(tmp_path)
    rc = cli.main(["stability", "--quick", "--out", out, "--no-plots", "--forms",
                   "disph,gdisph", "--cases", "scale_square_1e-30,scale_square_150,"
                   "scale_square_1+2^-52"])
    assert rc == 0
    rows = stability.read_csv(os.path.join(out, "stability.csv"))
    err = {(r["case"], r["scheme"]): float(r["error"]) for r in rows}
    for scheme in ("disph", "gdisph"):
        ctrl = err[("scale_square_1+2^-52", scheme)]
        assert 0 < ctrl < 1e-9, (scheme, ctrl)
        for case in ("scale_square_1e-30", "scale_square_150"):
            assert err[(case, scheme)] < 10 * ctrl, (case, scheme, err[(case, scheme)], ctrl)


def test_degenerate_input_stops_with_the_particle(quick):
    # two coincident particles in 1D: the pair alone counts 16/3 > N_ngb = 4
    # neighbours at any h, so no h exists for them
    for r in _rows(quick, "coincident_1d"):
        assert r["completed"] == "0"
        assert "h[32]" in r["message"] and "NOT_CONVERGED" in r["message"], r["message"]


def test_failed_runs_are_retried_with_rescues(quick):
    base = _rows(quick, "stream_wall_m100")
    allrows = _rows(quick, "stream_wall_m100", base=False)
    for r in base:
        if r["completed"] == "0":
            assert len(allrows) > len(base)  # rescue rows follow the failed run


def test_markdown_and_plots(quick):
    out = quick["out"]
    md = open(os.path.join(out, "STABILITY.md")).read()
    assert md.startswith("## Stability")
    assert "| case | settings | ssph | disph | gdisph |" in md
    assert "### Findings" in md and "### Failure messages" in md
    for fam in ("toro", "stream", "scale"):
        p = os.path.join(out, "stability_%s.png" % fam)
        assert os.path.getsize(p) > 1000, p
        assert "stability_%s.png" % fam in md
    assert os.path.getsize(os.path.join(out, "stability_summary.png")) > 1000


# ------------------------------------------------ the set-ups themselves ----

def test_two_state_tube_exact_matches_both_riemann_problems():
    left, right, t = stability.TORO[2]
    sc = stability.two_state_tube(left, right, 1.4, t, 100)
    m = sc.metadata
    lo, hi = m["window"]
    x = np.linspace(lo, hi, 201)[:-1]
    rho, v, p = stability.tube_exact(x, t, m)
    ref = RiemannSolver(left[0], left[2], left[1], right[0], right[2], right[1], 1.4).sample(x, t)
    for a, b in zip((rho, v, p), ref):
        np.testing.assert_allclose(a, b)
    # where the box wraps, the reverse problem (right | left) at x = l_R = -l_L
    x2 = np.linspace(hi, m["l_right"], 50)
    rho2 = stability.tube_exact(x2, t, m)[0]
    ref2 = RiemannSolver(right[0], right[2], right[1], left[0], left[2], left[1],
                         1.4).sample(x2 - m["l_right"], t)[0]
    np.testing.assert_allclose(rho2, ref2)
    # the initial lattice: the states and densities as given, periodic box
    assert sc.periodic[0]
    x0 = sc.pos[:, 0]
    assert x0.min() > -m["l_left"] and x0.max() < m["l_right"]
    np.testing.assert_allclose(sc.vel[x0 < 0, 0], left[1])
    np.testing.assert_allclose(sc.vel[x0 > 0, 0], right[1])


def test_leblanc_keeps_its_lengths():
    for spacing in ("mass", "spacing"):
        st = stability._leblanc_build(spacing)(True)
        m = st.meta
        assert m["l_left"] == pytest.approx(6.0) and m["l_right"] == pytest.approx(12.0)
        lo, hi = m["window"]
        assert lo == pytest.approx(-3.0) and hi == pytest.approx(6.0)  # the box [0, 9]


def test_noh_exact_post_shock_state():
    for dim, rho in ((2, 16.0), (3, 64.0)):
        m = stability.noh_scene(dim, 6).metadata
        r, u = stability.noh_exact(np.array([0.05, 0.3]), 0.6, m)
        assert r[0] == pytest.approx(rho) and u[0] == pytest.approx(0.5)
        assert r[1] == pytest.approx((1 + 0.6 / 0.3) ** (dim - 1))


def test_csv_rows_keep_messages_on_one_line(tmp_path):
    rec = {"case": "c", "scheme": "s", "settings": "gradh=0", "n": 3, "completed": 0,
           "t_reached": 0.5, "nan_count": 0, "min_u": 1.0, "energy_error": 0.0,
           "momentum_error": 0.0, "error_name": "", "error": float("nan"), "wall_s": 0.1,
           "message": "line one\nline, two"}
    p = stability.write_csv([rec], str(tmp_path / "s.csv"))
    with open(p, newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == list(stability.COLUMNS)
    assert rows[1][-1] == "line one | line, two" and len(rows[1]) == len(stability.COLUMNS)


def test_families_are_asked_not_named(tmp_path):
    # the runner, the CSV, the plots and STABILITY.md take everything
    # family-specific from the case and its family: a family the suite has
    # never heard of (not even registered) runs and gets its figure, notes
    # and findings; one without a plot hook gets no figure
    from disph.stability.case import Case, Family, Setup
    from disph.stability.tube import tube_measure

    seen = {}

    def plot(plt, records, cases, path, quick):
        seen["plot"] = [c.name for c in cases]
        fig, ax = plt.subplots()
        ax.plot([0, 1], [0, 1])
        fig.savefig(path)
        plt.close(fig)

    def build(quick):
        sc = stability.two_state_tube((1.0, 0.0, 1.0), (0.5, 0.0, 0.5), 1.4, 0.02, 50)
        return Setup(sc, 0.02, meta=sc.metadata, describe="a small tube")

    toy = Family("toy", "a toy family", plot=plot,
                 notes=lambda base, cases: ["toy note: %d runs of %s" % (
                     len(base), ",".join(c.name for c in cases))],
                 findings=lambda base, cases: ["* toy finding over %d runs" % len(base)])
    bare = Family("bare", "a family without hooks")
    cases = [Case("toy_tube", toy, build, tube_measure), Case("bare_tube", bare, build)]
    out = str(tmp_path)
    recs = stability.run_suite(quick=True, out=out, cases=cases,
                               forms=(stability.ALL_FORMS["disph"],), log=lambda s: None)
    assert [(r["case"], r["family"], r["completed"]) for r in recs] == [
        ("toy_tube", "toy", 1), ("bare_tube", "bare", 1)]
    rows = stability.read_csv(os.path.join(out, "stability.csv"))
    assert [(r["case"], r["error_name"]) for r in rows] == [("toy_tube", "rho_l1"),
                                                            ("bare_tube", "")]
    assert seen["plot"] == ["toy_tube"]
    assert os.path.exists(os.path.join(out, "stability_toy.png"))
    assert not os.path.exists(os.path.join(out, "stability_bare.png"))
    md = open(os.path.join(out, "STABILITY.md")).read()
    assert "### a toy family" in md and "### a family without hooks" in md
    assert "toy note: 1 runs of toy_tube" in md and "* toy finding over 2 runs" in md
    assert "![toy](stability_toy.png)" in md and "stability_bare.png" not in md
