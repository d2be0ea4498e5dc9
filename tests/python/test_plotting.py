"""The plots' numbers: the projected (column) density of a 3D snapshot is
the SPH density integrated along the line of sight."""
import numpy as np

from disph import Context
from disph.analysis import plotting
from disph.snapshot import Snapshot


def _lattice_snapshot(side=12, blob=False):
    g = (np.arange(side) + 0.5) / side
    x, y, z = np.meshgrid(g, g, g, indexing="ij")
    pos = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    mass = np.full(len(pos), 1.0 / len(pos))
    if blob:  # a heavier column through the centre of the xy plane
        r2 = (pos[:, 0] - 0.5) ** 2 + (pos[:, 1] - 0.5) ** 2
        mass[r2 < 0.15 ** 2] *= 4.0
    h = np.full(len(pos), 1.2 / side)
    box = (np.zeros(3), np.ones(3))
    return Snapshot(fields={"pos": pos, "mass": mass, "h": h}, time=0.0, dim=3, box=box,
                    periodic=(True, True, True), scheme="ssph", kernel="cubic", params={})


def test_column_density_of_a_uniform_lattice_is_rho_times_depth():
    s = _lattice_snapshot()
    col, e0, e1 = plotting.column_density(s, axis=2, bins=(24, 24))
    assert col.shape == (24, 24) and len(e0) == 25
    # the SPH density of a periodic cubic lattice is 1 to within its h/dx error
    ctx = Context(scheme="ssph", dim=3, box=s.box, periodic=True, gradh=False)
    ctx.set_particles(s["pos"], None, s["mass"], 1.0, s["h"])
    ctx.density()
    rho = ctx.get("rho")
    assert np.all(np.abs(col - 1.0) < 2 * np.max(np.abs(rho - 1.0)) + 1e-3), (col.min(), col.max())
    # mass: the integral of the column density over the plane is the total mass
    assert abs(col.sum() * (e0[1] - e0[0]) * (e1[1] - e1[0]) - 1.0) < 1e-2


def test_column_density_shows_a_dense_column_and_keeps_its_mass():
    s = _lattice_snapshot(blob=True)
    col, e0, e1 = plotting.column_density(s, axis=2, bins=(24, 24))
    total = s["mass"].sum()
    assert abs(col.sum() * (e0[1] - e0[0]) * (e1[1] - e1[0]) / total - 1.0) < 1e-2
    assert col[12, 12] > 3.0 * col[0, 0]
    # projecting along x gives the same picture transposed about the symmetric lattice
    colx, _, _ = plotting.column_density(s, axis=0, bins=(24, 24))
    assert np.allclose(colx.sum(axis=1), colx.sum(axis=1)[::-1], rtol=1e-10)
