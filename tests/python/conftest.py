"""Shared set-up for the disph Python tests.

The library is taken from $DISPH_LIBRARY (set by `make check-python`) or the
in-tree build/libdisph.so.  Tests run with 2 OpenMP threads unless told
otherwise (results are bitwise independent of the thread count anyway), with
OMP_WAIT_POLICY=PASSIVE unless the caller set it.  Tests marked ``slow``
(registered below) are left out by ``pytest -m "not slow"`` (make check-fast).
"""
import os

os.environ.setdefault("OMP_NUM_THREADS", "2")
# Passive OpenMP waiting for this test process (and the CLI runs it spawns):
# libgomp's default spin-then-sleep made 2-thread runs 2-7x slower on this
# shared 2-core machine.  `import disph` leaves the environment alone.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import numpy as np
import pytest

import disph


def pytest_configure(config):
    # `pytest -m "not slow"` (make check-fast) leaves out the tests marked slow:
    # those that take more than about a second each (the quick report's runs,
    # the 3D and KH physics runs, the CLI round trips, most example scripts),
    # chosen from `pytest --durations=0`; every test module keeps fast tests.
    config.addinivalue_line("markers", "slow: takes more than about a second (left out by "
                            "`make check-fast`)")


@pytest.fixture
def lattice2d():
    """A periodic 16x16 lattice in the unit square with small random velocities."""
    n = 16
    pos = disph.scenes.lattice((0.0, 0.0), (1.0, 1.0), (n, n))
    N = len(pos)
    rng = np.random.default_rng(0)
    vel = np.zeros((N, 3))
    vel[:, :2] = 0.01 * rng.standard_normal((N, 2))
    mass = np.full(N, 1.0 / N)
    u = 1.0 + 0.1 * rng.random(N)
    h = np.full(N, disph.kernels.h_guess(N, 2, 20))
    return dict(pos=pos, vel=vel, mass=mass, u=u, h=h)


@pytest.fixture
def ctx2d(lattice2d):
    with disph.Context(scheme="disph", dim=2, box=1.0, periodic=True) as ctx:
        ctx.set_particles(**lattice2d)
        yield ctx
