"""Lattices and glasses the scenes are built from, and the starting h."""
from __future__ import annotations

import functools

import numpy as np

from .. import kernels
from ..core import Context
from ..scene import DEFAULT_NGB


def _centres(lo, hi, count):
    d = (hi - lo) / count
    return lo + (np.arange(count) + 0.5) * d


def lattice(lo, hi, counts):
    """Cell-centred lattice in the box lo..hi with counts per axis (len = D);
    returns (N, 3) positions (unused axes 0)."""
    axes = [_centres(a, b, c) for a, b, c in zip(lo, hi, counts)]
    grids = np.meshgrid(*axes, indexing="ij")
    pos = np.zeros((grids[0].size, 3))
    for d, g in enumerate(grids):
        pos[:, d] = g.ravel()
    return pos


def _rect_counts(width, height, n_per_area):
    """(nx, ny) for a near-isotropic 2D lattice of number density n_per_area
    with exactly nx columns across width (periodic in x)."""
    nx = max(1, int(round(width * np.sqrt(n_per_area))))
    ny = max(1, int(round(n_per_area * width * height / nx)))
    return nx, ny


def _h_from_density(number_density, dim, ngb=None):
    ngb = ngb or DEFAULT_NGB["cubic"][dim - 1]
    return kernels.h_guess(number_density, dim, ngb)


def _vec(n):
    return np.zeros((n, 3))


@functools.lru_cache(maxsize=16)
def glass(count, dim=3, seed=0, steps=300):
    """A periodic glass of `count` particles in the unit box (read-only
    (count, 3) array, cached per process): random positions relaxed by SSPH
    pressure forces (cubic spline, default N_ngb, gamma 5/3, u = 1 held
    fixed) with the velocities zeroed after every step.  The library is
    deterministic, so the glass depends only on (count, dim, seed, steps).
    After 300 steps the SPH density of a 16^3 glass varies by 0.6 %
    (std / mean).  Tiles seamlessly: periodic in every axis."""
    N = int(count)
    rng = np.random.default_rng(seed)
    pos = _vec(N)
    pos[:, :dim] = rng.random((N, dim))
    ctx = Context(scheme="ssph", kernel="cubic", dim=dim, box=((0.0,) * 3, (1.0,) * 3),
                  periodic=(True,) * dim + (False,) * (3 - dim), gamma=5.0 / 3.0, av_alpha=1.0)
    try:
        h = np.full(N, kernels.h_guess(N, dim, DEFAULT_NGB["cubic"][dim - 1]))
        zero, one = _vec(N), np.ones(N)
        ctx.set_particles(pos, zero, np.full(N, 1.0 / N), one, h)
        for _ in range(int(steps)):
            ctx.step(1.0)
            ctx.set_field("vel", zero)
            ctx.set_field("u", one)
        out = np.array(ctx.get("pos"))
    finally:
        ctx.close()
    out.setflags(write=False)
    return out


def _glass_slab(tile, L, x0, x1):
    """Tiles of the unit glass `tile` scaled to side L along x, cropped to [x0, x1)."""
    k0 = int(np.floor(x0 / L)) - 1
    k1 = int(np.ceil(x1 / L)) + 1
    g = np.concatenate([tile * L + np.array([k * L, 0.0, 0.0]) for k in range(k0, k1)])
    return g[(g[:, 0] >= x0) & (g[:, 0] < x1)]
