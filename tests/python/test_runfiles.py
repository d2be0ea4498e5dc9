"""Runs from files: SWIFT-layout initial conditions + a YAML parameter file
(`python -m disph run --ics ... --params ...`), and exact restarts from a
snapshot's checkpoint (`Simulation.restart`, `run --restart`): a run stopped
and restarted ends bitwise where the uninterrupted run does."""
import os

import numpy as np
import pytest

h5py = pytest.importorskip("h5py")
pytest.importorskip("yaml")

from disph import cli, kernels, snapshot  # noqa: E402
from disph.simulation import Simulation  # noqa: E402


def _write_ics(path, n=24):
    g = (np.arange(n) + 0.5) / n
    x, y = np.meshgrid(g, g, indexing="ij")
    pos = np.column_stack([x.ravel(), y.ravel(), np.zeros(n * n)])
    r2 = (pos[:, 0] - 0.5) ** 2 + (pos[:, 1] - 0.5) ** 2
    u = 1.0 + 5.0 * np.exp(-r2 / 0.01)
    h_ours = np.full(n * n, 1.3 / n)
    with h5py.File(path, "w") as f:
        hd = f.create_group("Header")
        hd.attrs["BoxSize"] = np.array([1.0, 1.0, 1.0])
        hd.attrs["Dimension"] = np.array([2], dtype=np.int32)
        pt = f.create_group("PartType0")
        pt["Coordinates"] = pos
        pt["Velocities"] = np.zeros_like(pos)
        pt["Masses"] = np.full(n * n, 1.0 / n**2)
        pt["InternalEnergy"] = u
        pt["SmoothingLength"] = kernels.h_to_swift(h_ours, "cubic", 2)
    return pos, u


def _write_params(path, t_end, outputs):
    with open(path, "w") as f:
        f.write("Hydro: {scheme: gdisph, kernel: cubic, gamma: 1.4}\n")
        f.write("TimeIntegration: {time_end: %r, dt_max: 0.004}\n" % t_end)
        f.write("Snapshots: {output_list: %r}\n" % list(outputs))
        f.write("Parameters: {av_switch: 2}\n")


def test_run_from_ics_and_params(tmp_path):
    ics, yml, out = tmp_path / "ics.hdf5", tmp_path / "run.yml", tmp_path / "out"
    pos, u = _write_ics(ics)
    _write_params(yml, 0.02, [0.01])
    rc = cli.main(["run", "--ics", str(ics), "--params", str(yml), "--out", str(out),
                   "--no-progress"])
    assert rc == 0
    files = sorted(p for p in os.listdir(out) if p.startswith("snapshot_"))
    assert len(files) == 3  # t = 0, 0.01, 0.02
    s0 = snapshot.read_snapshot(out / files[0])
    assert np.array_equal(s0["pos"], pos) and np.array_equal(s0["u"], u)
    s1 = snapshot.read_snapshot(out / files[-1])
    assert s1.scheme == "gdisph" and s1.params["av_switch"] == 2 and s1.params["gamma"] == 1.4
    assert s1.time == pytest.approx(0.02, rel=1e-12)
    assert s1.checkpoint is not None and s0.checkpoint is None  # only the last, by default
    # the blast pushed the gas outwards, momentum stays zero by symmetry
    assert np.abs(s1["vel"]).max() > 0.05
    assert abs((s1["mass"][:, None] * s1["vel"]).sum(axis=0)).max() < 1e-12


def test_restart_is_bitwise(tmp_path):
    ics, yml = tmp_path / "ics.hdf5", tmp_path / "run.yml"
    _write_ics(ics)
    from disph import runfiles

    params = {"Hydro": {"gamma": 1.4}, "Parameters": {"av_switch": 2},
              "TimeIntegration": {"time_end": 0.03}}
    scene = runfiles.read_ics(ics, params)
    full = Simulation(scene, scheme="gdisph", out_dir=str(tmp_path / "full"), progress=False,
                      output_times=[0.015, 0.03], t_end=0.03, dt_max=0.004)
    full.run()
    part = Simulation(scene, scheme="gdisph", out_dir=str(tmp_path / "part"), progress=False,
                      output_times=[0.015], t_end=0.015, dt_max=0.004)
    part.run()
    part.close()
    last = part.snapshot_files[-1]
    again = Simulation.restart(last, t_end=0.03, output_times=[0.03], progress=False, dt_max=0.004)
    again.run()
    a, b = full.ctx.particles(), again.ctx.particles()
    for k in ("pos", "vel", "u", "h"):
        assert np.array_equal(a[k], b[k]), k
    assert full.ctx.stat("steps") == again.ctx.stat("steps")
    assert np.array_equal(full.ctx.get("alpha"), again.ctx.get("alpha"))
    full.close(), again.close()
    with open(os.path.join(tmp_path, "part", "conserved.csv")) as f:
        rows = f.read().strip().splitlines()
    assert rows[0].startswith("step,") and sum(r.startswith("step,") for r in rows) == 1


def test_restart_needs_a_checkpoint(tmp_path):
    ics = tmp_path / "ics.hdf5"
    _write_ics(ics)
    from disph import runfiles

    sim = Simulation(runfiles.read_ics(ics, {"TimeIntegration": {"time_end": 0.002}}),
                     out_dir=str(tmp_path / "o"), progress=False, checkpoints="none")
    sim.run()
    sim.close()
    with pytest.raises(ValueError, match="no checkpoint"):
        Simulation.restart(sim.snapshot_files[-1])


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_interrupted_run_exits_cleanly(tmp_path, sig):
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "o"
    p = subprocess.Popen([sys.executable, "-m", "disph", "run", "sedov", "--n", "24", "--out",
                          str(out), "--no-progress", "--n-out", "50"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         # a test run in a background job inherits SIGINT ignored (POSIX
                         # shells do that for asynchronous lists), and Python keeps an
                         # inherited SIG_IGN: give the child the default, as a terminal does
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    t0 = time.time()
    while not (out / "snapshot_0001.hdf5").exists() and time.time() - t0 < 120 and p.poll() is None:
        time.sleep(0.05)
    assert p.poll() is None, p.communicate()
    p.send_signal(getattr(signal, sig))
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "Traceback" not in err and "interrupted at t =" in err
    left = sorted(os.listdir(out))
    assert not [f for f in left if f.endswith(".tmp")], left
    for f in left:
        if f.endswith(".hdf5"):
            snapshot.read_snapshot(out / f)  # every file left is complete


def test_simulation_and_cli_units(tmp_path):
    # 1 code mass = 2e33 g, 1 code length = 3.1e18 cm, 1 code time = 3.2e13 s
    r = cli.main(["run", "sod1d", "--n", "50", "--t-end", "0.01", "--out", str(tmp_path / "u"),
                  "--units", "2e33,3.1e18,3.2e13", "--no-progress"])
    assert r == 0
    s = snapshot.read_snapshot(tmp_path / "u" / "snapshot_0001.hdf5")
    assert s.units is not None and (s.units.U_M, s.units.U_L, s.units.U_t) == (2e33, 3.1e18, 3.2e13)
    s0 = snapshot.read_snapshot(tmp_path / "u" / "snapshot_0000.hdf5")
    assert s0.units is not None
    assert cli.main(["run", "sod1d", "--units", "1,2", "--out", str(tmp_path / "v")]) == 2
