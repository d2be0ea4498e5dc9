"""Scenes build the set-ups their docstrings describe and run with the library;
Simulation and the command line write what they promise."""
import csv
import os
import subprocess
import sys

import numpy as np
import pytest

import disph
from disph import scenes, snapshot

SMALL = {"sod1d": dict(n=64), "sod3d": dict(n=16, cross=12), "square": dict(n=16), "kh": dict(n=16),
         "kh8": dict(n=16), "rt": dict(n=16), "sedov": dict(n=12), "blob": dict(n=1),
         "gresho": dict(n=16), "contact_eos": dict(n=16), "stiffened_tube": dict(n=32),
         "impact_1d": dict(n=32), "impact_2d": dict(n=16), "kh_mcnally": dict(n=16)}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n == "sod3d" else n
                                  for n in scenes.SCENES])
def test_scene_is_consistent_and_runs(name):
    sc = scenes.get_scene(name, **SMALL[name])
    N = sc.n
    assert sc.pos.shape == (N, 3) and sc.vel.shape == (N, 3)
    assert sc.mass.shape == sc.u.shape == sc.h.shape == (N,)
    if name == "rt":  # one lattice, masses rho d^2 (see scenes.rayleigh_taylor)
        assert set(np.unique(sc.mass)) == {sc.mass.min(), 2 * sc.mass.min()}
    elif name != "kh_mcnally":  # kh_mcnally: one lattice, m = rho(y) / n^2 (issue 9's set-up)
        assert np.all(sc.mass == sc.mass[0]), "equal-mass particles"
    assert np.all(sc.u > 0) and np.all(sc.h > 0)
    assert sc.dim in (1, 2, 3)
    assert np.all(sc.pos[:, sc.dim:] == 0) if sc.dim < 3 else True
    lo, hi = sc.box
    for ax in range(3):
        if sc.periodic[ax]:
            assert np.all(sc.pos[:, ax] >= lo[ax]) and np.all(sc.pos[:, ax] < hi[ax])
    # only Rayleigh-Taylor needs gravity and walls; nobody needs Balsara
    assert ("ext_acc_y" in sc.params) == (name == "rt")
    assert (sc.flags is not None) == (name == "rt")
    assert "av_balsara" not in sc.params
    # scenes with non-ideal materials name their formulation (disph refuses them)
    ctx = sc.make_context(scheme=sc.metadata.get("default_scheme", "disph"))
    d = ctx.density()
    assert np.all(np.isfinite(d["rho"]))
    for _ in range(2):
        ctx.step(sc.t_end)
    assert ctx.stat("steps") == 2


def test_sod_1d_states():
    sc = scenes.sod_1d(n=400)
    m = sc.metadata
    assert sc.dim == 1 and sc.periodic == (True, False, False)
    x = sc.pos[:, 0]
    inner = np.abs(x) < 0.5
    assert inner.sum() == 400 and (~inner).sum() == 50
    g = m["gamma"]
    p = (g - 1) * np.where(inner, 1.0, 0.125) * sc.u
    assert np.allclose(p[inner], 1.0) and np.allclose(p[~inner], 0.1)
    ctx = sc.make_context(scheme="ssph")
    rho = ctx.density()["rho"]
    far = np.abs(np.abs(x) - 0.5) > 0.1
    assert np.allclose(rho[far & inner], 1.0, rtol=0.01)
    assert np.allclose(rho[far & ~inner], 0.125, rtol=0.01)


def test_square_counts_and_density():
    sc = scenes.hydrostatic_square(n=64)
    assert sc.n == 7168 and sc.metadata["n_inner"] == 4096  # SM13's numbers
    assert sc.metadata["rho_in"] == pytest.approx(4.0)
    assert np.allclose((2 / 3) * sc.u * np.where(np.arange(sc.n) < 4096, 4.0, 1.0), 2.5)
    assert sc.t_end == 8.0


def test_kh_set_up():
    sc = scenes.kelvin_helmholtz(n=64)
    m = sc.metadata
    assert m["contrast"] == pytest.approx(2.0, rel=0.01)
    assert m["tau_kh"] == pytest.approx(1.06, rel=0.01)
    band = (sc.pos[:, 1] > 0.25) & (sc.pos[:, 1] < 0.75)
    assert np.all(sc.vel[band, 0] == 0.5) and np.all(sc.vel[~band, 0] == -0.5)
    assert np.abs(sc.vel[:, 1]).max() <= 0.025 * 2 + 1e-12
    sc8 = scenes.kelvin_helmholtz_8(n=64)
    assert sc8.metadata["contrast"] == pytest.approx(8.0, rel=0.02)


def test_rt_walls_and_hydrostatics():
    sc = scenes.rayleigh_taylor(n=32)
    walls = sc.flags == disph.FLAG_FIXED
    y = sc.pos[:, 1]
    assert np.all((y[walls] < 0) | (y[walls] > 1)) and not np.any((y[~walls] < 0) | (y[~walls] > 1))
    # two supports thick for 100 neighbours: 2 sqrt(100 / pi) = 11.3 spacings
    d = sc.metadata["spacing"]
    assert (-y[walls]).max() + 0.5 * d >= 2 * np.sqrt(100 / np.pi) * d
    assert y[walls].max() - 1 + 0.5 * d >= 2 * np.sqrt(100 / np.pi) * d
    assert sc.params["ext_acc_y"] == -0.5
    # the analytic profile: dP/dy = -rho g, P = 2.5 at the interface
    g = sc.metadata["gamma"]
    rho = np.where(y > 0.5, sc.metadata["rho_heavy"], 1.0)
    P = (g - 1) * rho * sc.u
    np.testing.assert_allclose(P, 2.5 - 0.5 * rho * (y - 0.5), rtol=1e-14)
    np.testing.assert_allclose(sc.mass, rho / 32 ** 2, rtol=1e-14)


def test_sedov_energy_deposit():
    sc = scenes.sedov_taylor(n=16)
    e = (sc.mass * (sc.u - sc.metadata["u_background"])).sum()
    assert e == pytest.approx(1.0, rel=1e-12)
    assert sc.metadata["n_injected"] > 8


def test_simulation_log_and_outputs(tmp_path):
    sc = scenes.sod_1d(n=64, t_end=0.05)
    sim = disph.Simulation(sc, scheme="ssph", out_dir=str(tmp_path), output_times=[0.01, 0.025],
                           progress=False)
    sim.run()
    steps = sim.steps
    sim.close()
    with open(tmp_path / "conserved.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == list(disph.simulation.CSV_COLUMNS)
    assert int(rows[0]["step"]) == 0 and float(rows[0]["time"]) == 0.0
    assert float(rows[-1]["time"]) == pytest.approx(0.05, abs=1e-14)
    assert len(rows) == steps + 1
    for r in rows:
        e = float(r["ekin"]) + float(r["etherm"]) + float(r["epot_ext"])
        assert float(r["etot"]) == pytest.approx(e, rel=1e-14)
    times = [snapshot.read_snapshot(p).time for p in snapshot.snapshot_paths(str(tmp_path))]
    assert times == pytest.approx([0.0, 0.01, 0.025, 0.05], abs=1e-14)


def test_simulation_from_explicit_particles():
    pos = scenes.lattice((0, 0), (1, 1), (12, 12))
    sim = disph.Simulation(pos=pos, mass=1 / 144, u=1.0, h=0.06, dim=2, box=1.0, periodic=True,
                           t_end=0.01, progress=False, gamma=1.4)
    sim.run()
    assert sim.time == pytest.approx(0.01) and sim.ctx.get_param("gamma") == 1.4
    assert len(sim.history) == sim.steps + 1


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "disph", *args], capture_output=True, text=True,
                          cwd=cwd, env=dict(os.environ))


@pytest.mark.slow
def test_cli_scenes_run_plot(tmp_path):
    r = _cli("scenes")
    assert r.returncode == 0
    for name in scenes.SCENES:
        assert name in r.stdout
    out = tmp_path / "run"
    r = _cli("run", "sod1d", "--scheme", "ssph", "--kernel", "wendland_c2", "--n", "64",
             "--t-end", "0.05", "--out", str(out), "--threads", "1", "--no-progress")
    assert r.returncode == 0, r.stderr
    paths = snapshot.snapshot_paths(str(out))
    assert len(paths) >= 2 and (out / "conserved.csv").exists()
    s = snapshot.read_snapshot(paths[-1])
    assert s.scheme == "ssph" and s.kernel == "wendland_c2" and s.time == pytest.approx(0.05)
    assert s.params["num_threads"] == 1
    r = _cli("plot", str(out))
    assert r.returncode == 0, r.stderr
    pngs = [p for p in r.stdout.split() if p.endswith(".png")]
    assert pngs and all(os.path.exists(p) for p in pngs)
    # 2D and 3D maps
    out2 = tmp_path / "kh"
    assert _cli("run", "kh", "--n", "16", "--t-end", "0.02", "--out", str(out2), "--no-progress",
                "--param", "av_balsara=1").returncode == 0
    assert snapshot.read_snapshot(snapshot.snapshot_paths(str(out2))[-1]).params["av_balsara"] == 1
    r = _cli("plot", str(out2))
    assert r.returncode == 0 and "density_maps.png" in r.stdout
    out3 = tmp_path / "sedov"
    assert _cli("run", "sedov", "--n", "10", "--t-end", "0.005", "--out", str(out3),
                "--no-progress").returncode == 0
    r = _cli("plot", str(out3))
    assert r.returncode == 0 and "profiles.png" in r.stdout and "density_maps.png" in r.stdout
    assert _cli("run", "nonexistent", "--out", str(tmp_path / "x")).returncode != 0


@pytest.mark.slow
def test_cli_set_scene_option_and_full_descriptions(tmp_path):
    r = _cli("run", "square", "--n", "16", "--t-end", "0.005", "--set", "rho_in=10",
             "--out", str(tmp_path / "o"), "--no-progress")
    assert r.returncode == 0, r.stderr
    assert "density 9.7" in r.stdout  # rho_in = 10 on the lattice (10 rounded to whole rows)
    bad = _cli("run", "square", "--set", "no_such_option=1", "--out", str(tmp_path / "p"))
    assert bad.returncode == 2 and "no_such_option" in bad.stderr
    listing = _cli("scenes").stdout
    for name, doc in scenes.describe():
        assert name in listing
        assert not doc.endswith(("(", ",", " the", " a", " of")), doc  # not cut mid-sentence


def test_cli_warns_for_disph_on_a_point_explosion(tmp_path):
    r = _cli("run", "sedov", "--n", "8", "--t-end", "0.001", "--scheme", "disph", "--out",
             str(tmp_path / "a"), "--no-progress")
    assert r.returncode == 0 and r.stderr.count("warning:") == 1 and "point explosion" in r.stderr
    r = _cli("run", "sedov", "--n", "8", "--t-end", "0.001", "--out", str(tmp_path / "b"),
             "--no-progress")  # the scene's default: gdisph, no warning
    assert r.returncode == 0 and "warning" not in r.stderr and "gdisph" in r.stdout


def test_scene_listing_shows_what_run_uses_and_the_measured_cost(tmp_path, capsys):
    from disph.scenes import costs as scene_costs
    from disph.cli import run_configuration

    # run's defaults, one rule for every path: a materials scene runs disph_eos
    sc = scenes.get_scene("contact_eos", n=8)
    assert run_configuration(sc)[0] == "disph_eos"
    assert run_configuration(scenes.get_scene("sedov", n=8))[0] == "gdisph"
    path = str(tmp_path / "costs.json")
    out = scene_costs.measure(names=["sod1d"], path=path)
    c = out["sod1d"]
    sod = scenes.get_scene("sod1d")
    assert c["n"] == sod.n and c["steps"] > 10 and c["wall_s"] > 0
    assert c["setup"] == scene_costs.setup_line("sod1d")
    assert "%d particles" % sod.n in c["setup"] and "disph, cubic kernel" in c["setup"]
    assert scene_costs.load(path)["sod1d"] == c


def test_scene_cost_projected_when_over_budget(tmp_path):
    from disph.scenes import costs as scene_costs

    path = str(tmp_path / "costs.json")
    c = scene_costs.measure(names=["sod3d"], path=path, budget_s=0.5)["sod3d"]
    assert c["projected"] and 0 < c["t_reached"] < scenes.get_scene("sod3d").t_end
    assert c["projected_s"] > c["wall_s"] >= 0.5
    assert "projected from %d steps" % c["steps"] in scene_costs.describe_cost(c)
