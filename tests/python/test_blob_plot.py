"""The blob's scene plot: the surviving cloud mass fraction against
t / tau_KH (disph.analysis.plotting.blob_survival, written by plot_directory as
survival.png), for several runs on one set of axes (SSPH and DISPH)."""
import os

import numpy as np
import pytest

pytest.importorskip("matplotlib")
pytest.importorskip("h5py")

from disph import scenes, snapshot  # noqa: E402
from disph.analysis import plotting  # noqa: E402
from disph.simulation import Simulation  # noqa: E402


def _snap(sc, t, rho, u, scheme="disph"):
    return snapshot.Snapshot(
        fields={"pos": sc.pos, "vel": sc.vel, "mass": sc.mass, "rho": rho, "u": u, "h": sc.h},
        time=t, dim=3, box=sc.box, periodic=sc.periodic, scheme=scheme, kernel="cubic",
        params={}, scene="blob", metadata=dict(sc.metadata))


def test_survival_series_counts_the_cloud_gas():
    """Equal masses: heating k of the cloud's particles to the wind's u, or
    lowering their density below 0.64 rho_cloud, leaves (N_c - k) / N_c."""
    sc = scenes.blob(n=1)
    m = sc.metadata
    lo, hi = m["cloud_index"]
    nc = hi - lo
    rho0 = np.where(np.arange(sc.n) >= lo, m["rho_cloud"], m["rho_wind"]).astype(float)
    u0 = np.asarray(sc.u, dtype=float).copy()
    u1 = u0.copy()
    u1[lo:lo + nc // 4] = m["u_wind"]                  # a quarter heated
    rho2 = rho0.copy()
    rho2[lo:lo + nc // 2] = 0.6 * m["rho_cloud"]       # half diluted
    tau = m["tau_kh"]
    snaps = [_snap(sc, 2.0 * tau, rho2, u0), _snap(sc, 0.0, rho0, u0), _snap(sc, tau, rho0, u1)]
    t, f = plotting.blob_survival_series(snaps)
    np.testing.assert_allclose(t, [0.0, 1.0, 2.0], rtol=1e-14)
    assert f[0] == 1.0
    assert f[1] == pytest.approx((nc - nc // 4) / nc, rel=1e-14)
    assert f[2] == pytest.approx((nc - nc // 2) / nc, rel=1e-14)
    assert plotting.is_blob(snaps[0])


@pytest.mark.slow
def test_plot_directory_draws_survival_for_ssph_and_disph(tmp_path):
    """Two short blob runs (n = 1): plot_directory writes survival.png with
    both; a non-blob run gets none."""
    dirs = {}
    for scheme in ("ssph", "disph"):
        sc = scenes.blob(n=1)
        t_end = 0.3 * sc.metadata["tau_kh"]
        d = tmp_path / scheme
        sim = Simulation(sc, scheme=scheme, threads=1, out_dir=str(d), t_end=t_end,
                         output_times=[0.5 * t_end, t_end], progress=False)
        sim.run()
        sim.close()
        dirs[scheme] = str(d)
    paths = plotting.plot_directory(dirs["disph"], compare=[dirs["ssph"]])
    surv = [p for p in paths if os.path.basename(p) == "survival.png"]
    assert len(surv) == 1
    with open(surv[0], "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    # the fractions the figure shows: within [0, 1] and starting from the
    # initial state of each run (t = 0 first)
    for d in dirs.values():
        snaps = [snapshot.read_snapshot(p) for p in snapshot.snapshot_paths(d)]
        t, f = plotting.blob_survival_series(snaps)
        assert t[0] == 0.0 and len(t) == 3
        assert np.all((f >= 0) & (f <= 1))
    with pytest.raises(FileNotFoundError):
        plotting.plot_directory(dirs["disph"], compare=[str(tmp_path / "nothing")])
    sq = scenes.hydrostatic_square(n=8, t_end=0.01)
    d = tmp_path / "square"
    sim = Simulation(sq, scheme="disph", threads=1, out_dir=str(d), t_end=0.01, progress=False)
    sim.run()
    sim.close()
    assert not any(os.path.basename(p) == "survival.png" for p in plotting.plot_directory(str(d)))
