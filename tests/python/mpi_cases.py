"""The problems of tests/python/test_mpi.py (shared by the serial reference
in the test and the MPI job, mpi_job.py): name -> (scene, scheme, kernel,
params), each small enough for the CI budget."""
import numpy as np

from disph.cli import run_configuration
from disph.scenes import Scene, get_scene


def _hspread():
    """1D periodic tube, dense x < 1/2 (spacing 2.5e-4) against sparse x >= 1/2
    (spacing 2.5e-2): h differs 100x across the contact, in pressure
    balance (equal masses, u 100x higher where rho is 100x lower).  With 2 or
    4 ranks (balanced by count) the sparse side lies inside the last rank's
    domain, whose face at x = 0 = 1 has the 100x spread across it."""
    dense, sparse = 2000, 20
    xd = (np.arange(dense) + 0.5) * (0.5 / dense)
    xs = 0.5 + (np.arange(sparse) + 0.5) * (0.5 / sparse)
    x = np.concatenate([xd, xs])
    n = x.size
    pos = np.zeros((n, 3))
    pos[:, 0] = x
    m = 0.5 / dense
    rho = np.where(x < 0.5, 1.0, m / (0.5 / sparse))
    u = 1.0 / (0.4 * rho) * 0.4  # P = (gamma - 1) rho u = 0.4
    h = np.where(x < 0.5, 0.5 / dense, 0.5 / sparse) * 1.2
    return Scene(name="hspread", dim=1, pos=pos, vel=np.zeros((n, 3)), mass=np.full(n, m), u=u,
                 h=h, params={"gamma": 1.4}, t_end=5e-4,
                 box=(np.zeros(3), np.ones(3)), periodic=(True, False, False),
                 metadata={"h_ratio": 100.0})


FAST_V = 1000.0


def _fast():
    """The Sod tube moving at v = FAST_V (the time step is Galilean
    invariant, about 5.6e-4 here): every particle drifts more than half the
    box per step, across at least two domain faces of 4 ranks (width 1/4)."""
    sc = get_scene("sod", t_end=0.01)
    sc.vel[:, 0] += FAST_V
    return sc


def build(case):
    if case == "sod":
        scene = get_scene("sod", t_end=0.05)
    elif case == "hydrostatic":
        scene = get_scene("hydrostatic", n=16, t_end=0.1)
    elif case == "sedov":
        scene = get_scene("sedov", n=10, t_end=0.01)
    elif case == "hspread":
        return _hspread(), "disph", "cubic", {}
    elif case == "fast":
        scene = _fast()
    else:
        raise ValueError(case)
    scheme, kernel, params = run_configuration(scene, None, None, ())
    return scene, scheme, kernel, params
