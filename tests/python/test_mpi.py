"""Distributed runs (disph.mpi) against the serial run of the same problem.

Each case runs under ``mpirun -n P`` (P = 1, 2, 4, oversubscribed on this
machine's cores) through tests/python/mpi_job.py and is compared, in the
serial particle order, with disph.Simulation in this process:

* the accelerations of the opening passes and after the first step agree
  to 1e-13 of the largest |a|: each rank builds its own cells from its
  particles and ghosts, so the neighbour sums of a particle run in another
  order than in the one-context run (bitwise only where the orders happen
  to coincide, e.g. 1D);
* after the short run the error against the exact solution (Sod: the L1
  density error of disph.analysis.sod_l1; the hydrostatic square: the mean
  speed, exactly 0 for the static state; Sedov: the mass-weighted L1
  density error against the similarity solution) is the serial one to
  1e-10, and mass, momentum and energy follow the serial log to round-off;
* ghost stress: a 100x jump of h across a domain face, particles drifting
  across two or more domains in one step, and a rank without particles.

Skipped, with the reason, where mpirun or mpi4py is missing."""
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

mpirun = shutil.which("mpirun") or shutil.which("mpiexec")
try:
    import mpi4py  # noqa: F401

    HAVE_MPI4PY = True
except ImportError:
    HAVE_MPI4PY = False

needs_mpi = [
    pytest.mark.skipif(mpirun is None, reason="mpirun not found (Debian: apt-get install "
                                              "openmpi-bin libopenmpi-dev)"),
    pytest.mark.skipif(not HAVE_MPI4PY, reason="mpi4py not installed (pip install 'disph[mpi]')"),
]


def _run_job(case, ranks, tmp_path, weights=None, rebuild="auto"):
    out = str(tmp_path / ("%s_%d_%s.npz" % (case, ranks, rebuild)))
    env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1",
               OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1",
               OMPI_MCA_mpi_yield_when_idle="1")
    cmd = [mpirun, "-n", str(ranks)]
    if "openmpi" in subprocess.run([mpirun, "--version"], capture_output=True,
                                   text=True).stdout.lower() + "open mpi":
        cmd += ["--oversubscribe"]
    cmd += [sys.executable, os.path.join(HERE, "mpi_job.py"), case, out]
    if weights:
        cmd += ["--weights", ",".join(str(w) for w in weights)]
    cmd += ["--rebuild", rebuild]
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=240)
    assert p.returncode == 0, "mpirun failed:\n%s\n%s" % (p.stdout[-3000:], p.stderr[-3000:])
    return dict(np.load(out))


_SERIAL = {}


def _serial(case):
    """The one-context run: acc0, acc1, final fields, log."""
    if case in _SERIAL:
        return _SERIAL[case]
    import mpi_cases
    from disph import snapshot as snap
    from disph.simulation import Simulation

    scene, scheme, kernel, params = mpi_cases.build(case)
    sim = Simulation(scene, scheme=scheme, kernel=kernel, threads=1, params=params,
                     output_times=[scene.t_end], progress=False)
    got = {}

    def cb(s):
        if s.steps == 1:
            got["acc1"] = s.ctx.get("acc")

    with scene.make_context(scheme=scheme, kernel=kernel, threads=1, **params) as c0:
        c0.density()  # the opening passes, as Simulation.run makes them
        c0.forces()
        got["acc0"] = c0.get("acc")
    sim.run(callback=cb)
    got["f"] = snap.fields_from_context(sim.ctx)
    got["h"] = sim.history_array()
    got["scene"] = scene
    sim.close()
    _SERIAL[case] = got
    return got


def _rel(a, b):
    a, b = np.asarray(a), np.asarray(b)
    s = np.abs(b).max()
    return float(np.abs(a - b).max() / s) if s > 0 else float(np.abs(a - b).max())


def _sedov_l1(f, scene, t):
    from disph.exact import sedov

    meta = scene.metadata
    g = 5.0 / 3.0
    V = np.linspace(1.0 / g, 2.0 / (g + 1), 20001)[1:]
    xi, G, _, _ = sedov.parametric(V, g)
    o = np.argsort(xi)
    R = sedov.shock_radius(t, meta["energy"], meta["rho"], g)
    r = np.linalg.norm(f["pos"], axis=1)
    rho_ex = np.where(r < R, meta["rho"] * np.interp(r / R, xi[o], G[o]), meta["rho"])
    return float(np.sum(f["mass"] * np.abs(f["rho"] - rho_ex)) / np.sum(f["mass"]))


def _error(case, f, scene, t):
    if case in ("sod", "fast"):
        from disph.analysis import sod_l1

        pos = np.array(f["pos"])
        if case == "fast":  # the tube moved with the flow
            import mpi_cases

            pos[:, 0] = np.mod(pos[:, 0] - mpi_cases.FAST_V * t, 1.0)
        return sod_l1(pos, f["rho"], f["mass"], t, scene.metadata)
    if case == "hydrostatic":
        return float(np.sum(f["mass"] * np.linalg.norm(f["vel"], axis=1)) / np.sum(f["mass"]))
    if case == "sedov":
        return _sedov_l1(f, scene, t)
    if case == "hspread":  # the contact at rest: the mean speed
        return float(np.sum(f["mass"] * np.abs(f["vel"][:, 0])) / np.sum(f["mass"]))
    raise ValueError(case)


def _compare(case, d, label):
    s = _serial(case)
    e0, e1 = _rel(d["acc0"], s["acc0"]), _rel(d["acc1"], s["acc1"])
    assert e0 < 1e-13 and e1 < 1e-13, "%s: acc after the opening passes %.2e, after one step %.2e" % (
        label, e0, e1)
    hs, hm = s["h"], {k[2:]: d[k] for k in d if k.startswith("h_")}
    assert len(hm["time"]) == len(hs["time"]), "%s: %d steps against %d" % (
        label, len(hm["time"]) - 1, len(hs["time"]) - 1)
    assert abs(hm["time"][-1] - hs["time"][-1]) <= 1e-14 * hs["time"][-1]
    t = float(hs["time"][-1])
    fm = {k[2:]: d[k] for k in d if k.startswith("f_")}
    err_s, err_m = _error(case, s["f"], s["scene"], t), _error(case, fm, s["scene"], t)
    assert abs(err_m - err_s) <= 1e-10 * max(abs(err_s), 1e-300) or abs(err_m - err_s) < 1e-300, (
        "%s: error against the exact solution %.17g, serial %.17g" % (label, err_m, err_s))
    # conservation as on one rank: the reduced log follows the serial one
    scale = float(np.max(np.abs(hs["ekin"])) + np.max(np.abs(hs["etherm"])))
    for k in ("mass", "etherm", "ekin", "etot"):
        assert np.max(np.abs(hm[k] - hs[k])) <= 1e-12 * max(scale, float(np.max(np.abs(hs[k])))), (
            "%s: %s %.3e" % (label, k, np.max(np.abs(hm[k] - hs[k]))))
    mscale = float(np.sum(s["f"]["mass"]) * np.max(np.abs(s["f"]["vel"])) + 1e-300)
    for k in ("mom_x", "mom_y", "mom_z"):
        assert np.max(np.abs(hm[k] - hs[k])) <= 1e-12 * mscale, "%s: %s" % (label, k)
    n_ser = int(np.sum(np.ones_like(s["f"]["mass"])))
    assert int(hm["n"][-1]) == n_ser
    return e0, e1, err_m, err_s


@pytest.mark.parametrize("ranks", [1, 2, 4])
@pytest.mark.parametrize("case", ["sod", "hydrostatic", "sedov"])
def test_equals_serial(case, ranks, tmp_path):
    for m in needs_mpi:
        if m.args[0]:
            pytest.skip(m.kwargs["reason"])
    d = _run_job(case, ranks, tmp_path)
    e0, e1, em, es = _compare(case, d, "%s on %d ranks" % (case, ranks))
    if ranks == 1:  # one context as in the serial run, built from its records: bitwise
        s = _serial(case)
        for k in ("pos", "vel", "u", "h", "acc"):
            np.testing.assert_array_equal(d["f_" + k], s["f"][k], err_msg="1 rank, " + k)
        assert e0 == 0 and e1 == 0
    print("%s %d ranks: acc %.1e / %.1e, error %.10g (serial %.10g), retries %d, rebuilds %d "
          "in %d steps" % (case, ranks, e0, e1, em, es, int(d["retries"]), int(d["rebuilds"]),
                           len(d["h_step"]) - 1))


def _skip_without_mpi():
    for m in needs_mpi:
        if m.args[0]:
            pytest.skip(m.kwargs["reason"])


@pytest.mark.parametrize("case", ["sod", "sedov"])
def test_migration_every_step(case, tmp_path):
    """rebuild='always': migration, new ghosts and new contexts after every
    step (the default rebuilds only when the next step might not be
    covered) give the same answer."""
    _skip_without_mpi()
    d = _run_job(case, 4, tmp_path, rebuild="always")
    _compare(case, d, "%s, rebuilt every step" % case)
    assert int(d["rebuilds"]) == len(d["h_step"]) - 1


@pytest.mark.parametrize("ranks", [2, 4])
def test_h_spread_across_a_face(ranks, tmp_path):
    _skip_without_mpi()
    d = _run_job("hspread", ranks, tmp_path)
    _compare("hspread", d, "h spread on %d ranks" % ranks)
    h = _serial("hspread")["f"]["h"]
    assert h.max() / h.min() > 50  # the spread survives the h solve


def test_crossing_several_domains_in_one_step(tmp_path):
    _skip_without_mpi()
    import mpi_cases

    dt = np.diff(_serial("fast")["h"]["time"])
    assert mpi_cases.FAST_V * dt.max() / 0.25 > 2.0  # two domain widths in one step
    n = len(_serial("fast")["f"]["mass"])
    for rebuild in ("auto", "always"):
        d = _run_job("fast", 4, tmp_path, rebuild=rebuild)
        _compare("fast", d, "fast flow on 4 ranks, rebuild %s" % rebuild)
        assert int(d["retries"]) > 0  # the ghost region had to grow with the drift
    # rebuilt every step: most particles change their owner at every step
    # (measured 6910 moves of 450 particles in 19 steps)
    assert int(d["migrated"]) >= n * len(dt) / 2


def test_empty_rank(tmp_path):
    _skip_without_mpi()
    d = _run_job("sod", 4, tmp_path, weights=[1, 1, 0, 1])
    _compare("sod", d, "sod with an empty rank")


def test_serial_path_without_mpi4py(tmp_path):
    """--mpi without mpi4py is a clear error; the serial run needs no MPI."""
    code = ("import sys; sys.modules['mpi4py'] = None\n"
            "from disph.cli import main\n"
            "rc = main(['run', 'sod', '--t-end', '0.002', '--no-progress', '--mpi', '--out', %r])\n"
            "assert rc == 2, rc\n"
            "rc = main(['run', 'sod', '--t-end', '0.002', '--no-progress', '--out', %r])\n"
            "assert rc == 0, rc\n"
            "import disph, disph.simulation\n"
            "assert 'mpi4py' not in [k for k, v in sys.modules.items() if v is not None]\n"
            % (str(tmp_path / "a"), str(tmp_path / "b")))
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "mpi4py" in p.stderr and "disph[mpi]" in p.stderr, p.stderr


def test_ghost_records_refused_where_they_would_lie():
    """The Python ghost API (no MPI needed): records never overwrite a local
    particle, a bad record names itself, nothing changes on failure."""
    import disph

    x = (np.arange(64) + 0.5) / 64
    pos = np.zeros((64, 3))
    pos[:, 0] = x
    full = disph.Context(dim=1, box=1.0, periodic=True)
    full.set_particles(pos, None, 1 / 64, 1.0 + 0.1 * np.sin(2 * np.pi * x), 1.5 / 64)
    full.density()
    full.forces()
    ctx = disph.Context(dim=1, box=1.0, periodic=True)
    ctx.set_particles(pos, None, 1.0, 1.0, 1.0)
    ctx.set_nghost(8)
    # ghosts without their owners' density outputs: a clear error, not a number
    with pytest.raises(disph.DisphNonPhysicalError, match="non-finite"):
        ctx.density()
        ctx.forces()
    ctx.ghost_unpack("state", np.arange(64), full.ghost_pack("state", np.arange(64)))
    a0 = ctx.get("acc")
    np.testing.assert_array_equal(a0[:56], full.get("acc")[:56])
    ctx.density()
    ctx.forces()
    assert np.abs(ctx.get("acc")[:56] - a0[:56]).max() <= 1e-13 * np.abs(a0[:56]).max()
    a0 = ctx.get("acc")
    rec = ctx.ghost_pack("density", [0])
    with pytest.raises(disph.DisphValueError, match="not a ghost"):
        ctx.ghost_unpack("density", [0], rec)
    bad = rec.copy()
    bad[0, ctx.ghost_record_offset("density", "h")] = -1.0
    with pytest.raises(disph.DisphValueError, match="record 0: h"):
        ctx.ghost_unpack("density", [60], bad)
    with pytest.raises(disph.DisphValueError, match="records must be"):
        ctx.ghost_unpack("density", [60, 61], rec)
    with pytest.raises(disph.DisphValueError, match="leaves no local"):
        ctx.set_nghost(64)
    np.testing.assert_array_equal(ctx.get("acc")[:56], a0[:56])
    assert ctx.stat("n") == 56 and abs(ctx.stat("mass") - 56 / 64) < 1e-15
    ctx.close()
