"""Hydrostatic square in 2D (``square``): a dense square in pressure
equilibrium; the exact answer is the initial state."""
from __future__ import annotations

import numpy as np

from .. import scenes as _scenes
from .measures import l1_mean
from .problem import Problem

SQUARE_GRID = 360          # cells over [-0.45, 0.45]: the square's edges are cell edges


def colour_field(pos, h, volume, colour, extent=0.45, cells=SQUARE_GRID, kernel="cubic"):
    """Shepard-normalised SPH interpolant c(x) = sum_j V_j c_j W(x - x_j, h_j)
    / sum_j V_j W(x - x_j, h_j) of a particle colour on the cell centres of
    a cells x cells grid over [-extent, extent]^2 (2D, scatter form with each
    particle's own h).  Returns (c, grid centres); c is NaN where no particle
    reaches."""
    from ..core import Context

    g = 2.0 * extent / cells
    centres = -extent + (np.arange(cells) + 0.5) * g
    gx, gy = np.meshgrid(centres, centres, indexing="ij")
    p = np.asarray(pos, dtype=float)
    ctx = Context(scheme="ssph", kernel=kernel, dim=2)
    try:  # the library's interpolation (disph_interpolate); open box: the grid is inside
        ctx.set_particles(p, None, 1.0, 1.0, np.asarray(h, dtype=float))
        num, den = ctx.interpolate(np.column_stack([gx.ravel(), gy.ravel()]),
                                   np.asarray(volume, dtype=float),
                                   np.asarray(colour, dtype=float))
    finally:
        ctx.close()
    num, den = num.reshape(cells, cells), den.reshape(cells, cells)
    with np.errstate(invalid="ignore", divide="ignore"):
        c = np.where(den > 0, num / den, np.nan)
    return c, centres


def square_shape_error(pos, h, volume, inner, half=0.25, extent=0.45, cells=SQUARE_GRID):
    """Area of the symmetric difference between the region where the SPH
    colour field of the dense particles (their volume fraction, see
    colour_field) is at least 1/2 and the initial square, over the square's
    area.  Single particles straying across the interface change the
    colour field little; a square that rounds into a disc loses its corners
    (an equal-area disc differs from the square by 0.18 of its area)."""
    c, g = colour_field(pos, h, volume, np.asarray(inner, dtype=float), extent, cells)
    dense = np.nan_to_num(c, nan=0.0) >= 0.5
    gx, gy = np.meshgrid(g, g, indexing="ij")
    in_square = (np.abs(gx) < half) & (np.abs(gy) < half)
    cell_area = (2 * extent / cells) ** 2
    return float(np.sum(dense != in_square) * cell_area / (2 * half) ** 2)


def square_errors(scene, state):
    """Deviations from the static answer: L1 (volume-weighted mean) of |v|,
    of |P - P0|, and the shape error of the dense square."""
    m = scene.metadata
    vol = scene.mass / state["rho"]
    speed = np.linalg.norm(state["vel"][:, :2], axis=1)
    inner = np.zeros(scene.n, dtype=bool)
    lo, hi = m["inner_index"]
    inner[lo:hi] = True
    h0 = scene.h_guess()
    shape0 = square_shape_error(scene.pos, h0, scene.mass / _square_rho0(scene), inner,
                                half=m["half_size"])
    return ({"v_l1": l1_mean(speed, 0.0 * speed, vol),
             "p_l1": l1_mean(state["p"], np.full(scene.n, m["pressure"]), vol),
             "shape_l1": square_shape_error(state["pos"], state["h"], vol, inner,
                                            half=m["half_size"])},
            {"max_speed": float(speed.max()), "shape_l1_t0": shape0})


def _square_rho0(scene):
    """The lattice densities of the initial state (inner, outer)."""
    m = scene.metadata
    rho = np.full(scene.n, m["rho_out"])
    lo, hi = m["inner_index"]
    rho[lo:hi] = m["rho_in"]
    return rho


def _square_measure(scene, res, quick, threads, **_):
    return square_errors(scene, res.state)


def _square_text(quick, sc):
    m = sc.metadata
    return (
        "2D pressure equilibrium of `disph.scenes.hydrostatic_square` (Saitoh & Makino 2013): "
        "periodic box [-0.5, 0.5)^2, square |x|, |y| < 0.25 of density %g in gas of density "
        "%g, P = %g everywhere, v = 0, gamma = %.4g, run to t = %g (%.1f sound-crossing "
        "times of the square).  The exact answer is the initial state." %
        (m["rho_in"], m["rho_out"], m["pressure"], m["gamma"], sc.t_end,
         sc.t_end / m["sound_crossing_time"]))


SQUARE_MEASURE_TEXT = (
    "`v_l1`: volume-weighted mean speed |v|; `p_l1`: volume-weighted mean |P - 2.5|; "
    "`shape_l1`: area of the symmetric difference between the initial square and the region "
    "where the SPH colour field of the dense particles (their volume fraction, Shepard-"
    "normalised, on a 360^2 grid over [-0.45, 0.45]^2) is at least 1/2, over the square's "
    "area; a disc of the same area would score 0.18.")


SQUARE = Problem(
    name="square", title="Hydrostatic square, 2D",
    error_names=("v_l1", "p_l1", "shape_l1"),
    error_labels={"v_l1": "L1 speed |v|", "p_l1": "L1 |P - 2.5|",
                  "shape_l1": "shape error (symmetric difference / area)"},
    ladder_full=(16, 24, 32, 40, 48),
    ladder_quick=(12, 16, 24),
    build=lambda n, q: _scenes.hydrostatic_square(n=n, t_end=8.0),
    t_end=lambda sc, q: sc.t_end,
    measure=_square_measure, resolution=lambda sc: int(round(1.0 / np.sqrt(sc.mass[0]))),
    setup_text=_square_text, measure_text=SQUARE_MEASURE_TEXT, primary="shape_l1",
    table_columns=(("max_speed", "max |v|"), ("shape_l1_t0", "shape_l1 at t = 0")))

PROBLEMS = (SQUARE,)
