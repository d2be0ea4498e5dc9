"""Work-precision report: error against run time for every formulation on
the problems with known answers.

    python -m disph.report [--quick] [--out report/] [--threads 1]
    (python -m disph report ... once the CLI hook is in place)

Every verification problem is run at a ladder of resolutions for every
formulation the loaded library offers (each scheme of ``disph.SCHEME_IDS``,
without and with grad-h terms: ``ssph``, ``ssph_gradh``, ``disph``,
``disph_gradh``, and any scheme added later), the error against the exact or
reference answer is measured, and the run is timed (whole-run wall time with
``time.perf_counter`` and the library's own ``DISPH_STAT_LIB_SECONDS``).
Written to the output directory:

* ``work_precision.csv`` -- columns
  ``problem,scheme,kernel,n,threads,wall_s,lib_s,steps,error_name,error``,
  one row per (problem, scheme, n, error_name);
* ``<problem>_work_precision.png`` (error against wall time, points labelled
  with n) and ``<problem>_convergence.png`` (error against n, fitted order in
  the legend) for every problem;
* ``runs.json`` -- every run with its details (particle count, measured shock
  radius, growth rate, failures, ...);
* ``REPORT.md`` -- tables, plots, fitted orders and the which-is-cheapest
  sentences, all filled in from the numbers of this run.

Conventions used throughout
---------------------------
n
    the resolution per dimension: particles per unit length in the problem's
    reference region (Sod: the high-density state; Sedov: the lattice, box
    length 1; square: the outer gas; Kelvin-Helmholtz: the ambient gas;
    Gresho: the uniform lattice).  This is the ``n`` column of the CSV.
L1
    a volume-weighted mean absolute deviation,
    ``sum_i |f_i - f_exact(x_i)| V_i / sum_i V_i`` with ``V_i = m_i / rho_i``
    (the formulation's own density), over the region stated per problem.
fitted order
    minus the least-squares slope of ln(error) against ln(n) over the
    ladder (n per dimension, so first order means error ~ h ~ 1/n).
"""
from __future__ import annotations

import argparse
import csv
import datetime
import json
import math
import os
import platform
import subprocess
import sys
import time
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from . import errors as _err
from . import exact as _exact
from . import gresho as _gresho
from . import scenes as _scenes
from . import sedov as _sedov
from .analysis import kh_mode_amplitude

CSV_COLUMNS = ("problem", "scheme", "kernel", "n", "threads", "wall_s", "lib_s", "steps",
               "error_name", "error")

#: relative wall-time difference below which two formulations are called
#: "equally cheap" in REPORT.md (timings on 2 shared cores are noisy)
TIMING_NOISE = 0.2


# ---------------------------------------------------------------------------
# Formulations
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Formulation:
    label: str     # CSV "scheme" column: "ssph", "ssph_gradh", "disph", "disph_gradh", ...
    scheme: str    # library scheme name
    gradh: bool


def formulations():
    """Every formulation of the loaded library: each scheme without and with
    grad-h terms, in the library's scheme order."""
    from .core import SCHEME_IDS

    out = []
    for name, _sid in sorted(SCHEME_IDS.items(), key=lambda kv: kv[1]):
        for gradh in (False, True):
            out.append(Formulation(name + ("_gradh" if gradh else ""), name, gradh))
    return out


# ---------------------------------------------------------------------------
# Running one simulation
# ---------------------------------------------------------------------------


@dataclass
class RunResult:
    ok: bool
    wall_s: float
    lib_s: float
    steps: int
    n_particles: int
    state: dict = field(default_factory=dict)      # final fields (pos, vel, rho, p, u, h)
    samples: list = field(default_factory=list)    # sampler outputs [(t, value)]
    message: str = ""


def _advance(ctx, t_target):
    t = ctx.stat("time")
    tol = 1e-12 * max(1.0, abs(t_target))
    while t < t_target - tol:
        ctx.step(t_target - t)
        t = ctx.stat("time")


def run_scene(scene, form, t_end, threads=1, kernel="cubic", sample_times=(), sampler=None,
              params=None):
    """Run ``scene`` with formulation ``form`` to ``t_end``.

    The whole-run wall time covers creating the context (copying particles,
    building cells), every step, the samples and a final density pass (so
    rho and P are consistent with the final u); the library time is the
    context's DISPH_STAT_LIB_SECONDS.  ``sampler(ctx, t)`` is called at each
    of ``sample_times`` (and its result kept).  A library error ends the run
    and is reported in ``message`` (ok = False)."""
    params = dict(params or {})
    t0 = time.perf_counter()
    ctx = None
    samples = []
    try:
        ctx = scene.make_context(scheme=form.scheme, kernel=kernel, threads=threads,
                                 gradh=form.gradh, **params)
        for ts in sorted(t for t in sample_times if t <= t_end):
            _advance(ctx, ts)
            if sampler is not None:
                samples.append((float(ctx.stat("time")), sampler(ctx, ts)))
        _advance(ctx, t_end)
        ctx.compute_density()
        state = {k: ctx.get(k) for k in ("pos", "vel", "u", "h", "rho", "p")}
        wall = time.perf_counter() - t0
        res = RunResult(True, wall, ctx.stat("lib_seconds"), int(ctx.stat("steps")), scene.n,
                        state, samples)
    except _err.DisphError as e:
        wall = time.perf_counter() - t0
        lib_s = ctx.stat("lib_seconds") if ctx is not None and not ctx.closed else float("nan")
        steps = int(ctx.stat("steps")) if ctx is not None and not ctx.closed else 0
        res = RunResult(False, wall, lib_s, steps, scene.n, {}, samples,
                        "%s at t = %.6g: %s" % (type(e).__name__, ctx.stat("time") if ctx else 0.0, e))
    finally:
        if ctx is not None:
            ctx.close()
    return res


# ---------------------------------------------------------------------------
# Error measures (shared helpers)
# ---------------------------------------------------------------------------


def l1_mean(value, reference, volume, select=None):
    """Volume-weighted mean |value - reference| over the selected particles."""
    value = np.asarray(value, dtype=float)
    reference = np.asarray(reference, dtype=float)
    volume = np.asarray(volume, dtype=float)
    if select is None:
        select = np.ones(value.shape, dtype=bool)
    v = volume[select]
    if v.size == 0 or not np.sum(v) > 0:
        return float("nan")
    return float(np.sum(np.abs(value - reference)[select] * v) / np.sum(v))


def fit_order(n, err):
    """Convergence order: minus the least-squares slope of ln(err) on ln(n)
    (NaN if fewer than two finite positive errors)."""
    n = np.asarray(n, dtype=float)
    err = np.asarray(err, dtype=float)
    ok = np.isfinite(err) & (err > 0) & np.isfinite(n) & (n > 0)
    if ok.sum() < 2 or np.unique(n[ok]).size < 2:
        return float("nan")
    slope, _ = np.polyfit(np.log(n[ok]), np.log(err[ok]), 1)
    return float(-slope)


def time_to_reach(walls, errs, target):
    """Wall time a formulation needs to reach ``error <= target`` along its
    ladder (points in ladder order), interpolating ln(time) linearly in
    ln(error) between the last point above and the first point at or below
    the target.  Returns (time, how) with how = 'interpolated', 'first point'
    (already reached at the smallest n: the time is an upper bound) or
    'not reached' (time NaN)."""
    walls = np.asarray(walls, dtype=float)
    errs = np.asarray(errs, dtype=float)
    for k in range(len(errs)):
        if np.isfinite(errs[k]) and errs[k] <= target:
            if k == 0:
                return float(walls[0]), "first point"
            e0, e1 = errs[k - 1], errs[k]
            w0, w1 = walls[k - 1], walls[k]
            if not (np.isfinite(e0) and e0 > e1 > 0 and w0 > 0 and w1 > 0):
                return float(w1), "interpolated"
            f = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return float(math.exp(math.log(w0) + f * (math.log(w1) - math.log(w0)))), "interpolated"
    return float("nan"), "not reached"


def mass_density(scene, pos, u, h, threads=1):
    """SPH mass density sum_j m_j W(r_ij, h_i) of particles at ``pos``
    (standard SPH estimator, no grad-h, the library's default neighbour
    number): one estimator applied to every formulation's final particles,
    so it measures where the mass is, independently of how a formulation
    estimates its own density (DISPH: q/u)."""
    from .core import Context

    ctx = Context(scheme="ssph", kernel="cubic", dim=scene.dim, gradh=False, box=scene.box,
                  periodic=scene.periodic, threads=threads, gamma=scene.gamma)
    try:
        ctx.set_particles(pos, None, scene.mass, u, h)
        return ctx.density()["rho"]
    finally:
        ctx.close()


# ---------------------------------------------------------------------------
# Problems
# ---------------------------------------------------------------------------


@dataclass
class Problem:
    """One verification problem: how to build it at resolution n, how long to
    run it, and how to measure its errors."""

    name: str
    title: str
    error_names: tuple
    error_labels: dict
    ladder_full: tuple
    ladder_quick: tuple
    build: Callable            # (n, quick) -> scene
    t_end: Callable            # (scene, quick) -> float
    measure: Callable          # (scene, result, quick, threads) -> (errors dict, extra dict)
    resolution: Callable       # scene -> n per dimension actually used
    setup_text: Callable       # (quick, scene_example) -> markdown paragraph
    measure_text: str
    sample_times: Optional[Callable] = None   # (scene, quick) -> times
    sampler: Optional[Callable] = None        # (ctx, t) -> value
    params: dict = field(default_factory=dict)
    probe: Optional[Callable] = None          # (forms, quick, threads) -> markdown sentence
    kernel: Optional[str] = None              # overrides the report's kernel for this problem
    # which formulations can run it (None: all); the EOS problems leave out
    # the ideal-gas DISPH, which refuses non-ideal materials (their probe
    # quotes its refusal)
    accepts: Optional[Callable] = None        # Formulation -> bool

    def ladder(self, quick):
        return self.ladder_quick if quick else self.ladder_full

    def formulations(self, forms):
        """The formulations of `forms` this problem is run with."""
        return [f for f in forms if self.accepts is None or self.accepts(f)]


# ---- Sod ------------------------------------------------------------------

SOD_FIELDS = (("rho", "density"), ("p", "pressure"), ("v", "velocity"))


def sod_contact_window(meta, t):
    """(x_c, w): the contact position of the right-hand Riemann problem of
    the periodic tube at time t and the half-width of the window around it:
    half the distance from the contact to the nearer of the rarefaction tail
    and the shock, so the window stays on the two star plateaus."""
    rs = _exact.RiemannSolver(meta["rho_l"], meta["p_l"], 0.0, meta["rho_r"], meta["p_r"], 0.0,
                              meta["gamma"])
    ws = rs.wave_speeds()
    x0 = meta["centre"] + meta["half_width"]
    x_c = x0 + ws["contact"] * t
    gap = min(ws["contact"] - ws["left_tail"], ws["right_head"] - ws["contact"]) * t
    return float(x_c), float(0.5 * gap)


def sod_errors(scene, state, t):
    """L1 (volume-weighted mean) errors of density, pressure and velocity of
    the two-interface Sod tube against the exact Riemann solution: over the
    whole tube and in the windows |x| in [x_c - w, x_c + w] around the two
    contacts (see sod_contact_window)."""
    meta = scene.metadata
    pos, vel, rho, p = state["pos"], state["vel"], state["rho"], state["p"]
    x = pos[:, 0]
    rho_e, v_e, p_e = _exact.sod_tube_solution(x, t, meta)
    vol = scene.mass / rho
    x_c, w = sod_contact_window(meta, t)
    d = np.abs(x - meta["centre"])
    win = np.abs(d - (x_c - meta["centre"])) < w
    num = {"rho": rho, "p": p, "v": vel[:, 0]}
    ref = {"rho": rho_e, "p": p_e, "v": v_e}
    out = {}
    for f, _ in SOD_FIELDS:
        out[f + "_l1"] = l1_mean(num[f], ref[f], vol)
    for f, _ in SOD_FIELDS:
        out[f + "_l1_contact"] = l1_mean(num[f], ref[f], vol, win)
    u_star = _exact.RiemannSolver(meta["rho_l"], meta["p_l"], 0.0, meta["rho_r"], meta["p_r"], 0.0,
                                  meta["gamma"]).star.u
    v_win = float(np.mean(np.abs(vel[win, 0]))) if win.any() else float("nan")
    return out, {"contact_x": x_c, "contact_half_width": w, "window_particles": int(win.sum()),
                 "v_star_rel": v_win / u_star - 1.0}


def _sod_labels():
    lab = {}
    for f, name in SOD_FIELDS:
        lab[f + "_l1"] = "L1 %s, whole tube" % name
        lab[f + "_l1_contact"] = "L1 %s, contact window" % name
    return lab


def _sod_names():
    return tuple(f + "_l1" for f, _ in SOD_FIELDS) + tuple(f + "_l1_contact" for f, _ in SOD_FIELDS)


def _sod_measure(scene, res, quick, threads, form=None, kernel="cubic", params=None):
    errs, extra = sod_errors(scene, res.state, scene.t_end)
    # the same errors for the initial state against the initial exact
    # solution: the SPH density estimate's bias on the lattices, a floor the
    # errors at t_end cannot go below
    if form is not None:
        ctx = scene.make_context(scheme=form.scheme, kernel=kernel, threads=threads,
                                 gradh=form.gradh, **(params or {}))
        try:
            d = ctx.density()
            st0 = {"pos": scene.pos, "vel": scene.vel, "rho": d["rho"], "p": d["p"]}
            e0, _ = sod_errors(scene, st0, 0.0)
            extra["rho_l1_t0"] = e0["rho_l1"]
            extra["p_l1_t0"] = e0["p_l1"]
            m = scene.metadata
            inside = np.abs(scene.pos[:, 0] - m["centre"]) < 0.5 * m["half_width"]
            extra["rho_bias_t0"] = float(np.median(d["rho"][inside]) / m["rho_l"] - 1.0)
        finally:
            ctx.close()
    return errs, extra


def _sod1d_text(quick, sc):
    m = sc.metadata
    x_c, w = sod_contact_window(m, sc.t_end)
    return (
        "Classic Sod tube (rho = %g / %g, P = %g / %g, gamma = %g) in the periodic tube "
        "[-1, 1) of `disph.scenes.sod_1d`: the high state fills |x| < 0.5, so there are two "
        "mirror-image Riemann problems, compared with the exact solution (`disph.exact`) at "
        "t = %g.  Equal-mass particles; n is the number per unit length in the high state "
        "(the low state has spacing %g times larger).  The contact window is |x| in "
        "[%.4f, %.4f] around both contacts (half the distance to the nearer wave)."
        % (m["rho_l"], m["rho_r"], m["p_l"], m["p_r"], m["gamma"], sc.t_end,
           m["rho_l"] / m["rho_r"], x_c - w, x_c + w))


def _sod3d_text(quick, sc, ngb=None):
    m = sc.metadata
    x_c, w = sod_contact_window(m, sc.t_end)
    L = sc.box[1][1] - sc.box[0][1]
    return (
        "The same tube in 3D (`disph.scenes.sod_3d`, cross = %d): box x in [-1, 1), y, z in "
        "[0, %d/n), periodic on all axes, periodic glasses (`disph.scenes.glass`) of mean "
        "spacing 1/n (high state) and 2/n (low state) tiled along the tube, %s.  Errors as in 1D (per particle volume, so per unit length of "
        "tube); contact window |x| in [%.4f, %.4f].  t = %g.  (Example: n = %d gives %d "
        "particles, cross-section %.3g.)"
        % (SOD3D_CROSS, SOD3D_CROSS, "the kernel's default neighbour number" if ngb is None
           else "**%d neighbours** (not the default 48: see the 48-neighbour problem above)" % ngb,
           x_c - w, x_c + w, sc.t_end, int(round(1.0 / sc.metadata["dx_high"])), sc.n, L))


SOD3D_CROSS = 16
SOD3D_NGB_HIGH = 100


def _probe_runs(build, forms, t_end, threads, what):
    """Run each formulation once on a variant the report does not use and
    describe what happened (one markdown sentence)."""
    bad, good = [], []
    for f in forms:
        res = run_scene(build(), f, t_end, threads=threads)
        (good if res.ok else bad).append((f.label, res.message))
    if not bad:
        return "%s: every formulation runs." % what
    msg = bad[0][1]
    return "%s: %s fail%s (%s: %s)." % (
        what, ", ".join(b[0] for b in bad), "s" if len(bad) == 1 else "", bad[0][0],
        msg if len(msg) < 220 else msg[:217] + "...")


def _sod3d_probe(forms, quick, threads):
    """The same tube started from cubic lattices: the star plateaus' velocity
    error (a lattice compressed along x only is anisotropic, and its SPH sums
    are biased: see disph.scenes.sod_3d)."""
    n = PROBLEMS["sod3d"].ladder(quick)[0]
    parts = []
    for f in forms:
        if f.gradh:
            continue
        sc = _scenes.sod_3d(n=n, cross=SOD3D_CROSS, ics="lattice")
        res = run_scene(sc, f, sc.t_end, threads=threads)
        if not res.ok:
            parts.append("%s failed (%s)" % (f.label, res.message[:120]))
            continue
        _, extra = sod_errors(sc, res.state, sc.t_end)
        parts.append("%s %.3g" % (f.label, extra["v_star_rel"]))
    return ("Probe (this run): the same tube started from cubic lattices (`ics='lattice'`) at "
            "n = %d gives v_star / u* - 1 = %s, against the glass start's values in the table: "
            "a lattice compressed along x only is anisotropic and biases the SPH sums."
            % (n, ", ".join(parts)))

SOD_MEASURE_TEXT = (
    "L1 = volume-weighted mean |f - f_exact| (V = m / rho with the formulation's own "
    "density), for f = density, pressure (the formulation's P) and x-velocity, over the whole "
    "tube and over the contact windows, where SSPH's pressure blip sits.  The table's "
    "`v_star / u* - 1` is the mean |v_x| of the particles in the contact windows over the "
    "exact contact velocity u*, minus 1: the error of the star plateaus' velocity.")


# ---- Sedov ----------------------------------------------------------------

SEDOV_T_END = 0.05
SEDOV_INJECT_NGB = 100
SEDOV_R_WINDOW = 1.5


def sedov_shock_radius(r, rho, dr, r_max):
    """Radius of the density peak of the radially binned (bin width dr, out to
    r_max) mean density, refined by a parabola through the peak bin and its
    neighbours."""
    edges = np.arange(0.0, r_max + dr, dr)
    idx = np.digitize(r, edges) - 1
    nb = len(edges) - 1
    sums = np.bincount(idx[idx < nb], weights=rho[idx < nb], minlength=nb)
    cnt = np.bincount(idx[idx < nb], minlength=nb)
    prof = np.where(cnt > 0, sums / np.maximum(cnt, 1), np.nan)
    k = int(np.nanargmax(prof))
    rc = 0.5 * (edges[1:] + edges[:-1])
    off = 0.0
    if 0 < k < nb - 1 and np.all(np.isfinite(prof[k - 1:k + 2])):
        y0, y1, y2 = prof[k - 1:k + 2]
        den = y0 - 2 * y1 + y2
        if den < 0:
            off = float(np.clip(0.5 * (y0 - y2) / den, -0.5, 0.5))
    return float(rc[k] + off * dr), float(prof[k])


def sedov_errors(scene, state, t, threads=1):
    """Sedov-Taylor errors at time t against disph.sedov: L1 of the density
    within r < 1.5 R (R the exact shock radius) for the formulation's own
    density and for the common SPH mass-density estimate of its particles,
    and the relative error of the shock radius (peak of the binned
    mass-density profile, bins of half the initial spacing)."""
    m = scene.metadata
    sol = _sedov.SedovSolution(t, E=m["energy"], rho=m["rho"], gamma=m["gamma"])
    pos = state["pos"]
    r = np.linalg.norm(pos, axis=1)
    rho_ex = sol(r)[0]
    sel = r < SEDOV_R_WINDOW * sol.R
    rho_own = state["rho"]
    rho_mass = mass_density(scene, pos, state["u"], state["h"], threads)
    n = round(scene.n ** (1.0 / 3.0))
    R_num, peak = sedov_shock_radius(r, rho_mass, 0.5 / n, SEDOV_R_WINDOW * sol.R)
    errs = {
        "rho_l1": l1_mean(rho_own, rho_ex, scene.mass / rho_own, sel),
        "rho_mass_l1": l1_mean(rho_mass, rho_ex, scene.mass / rho_mass, sel),
        "shock_radius": abs(R_num - sol.R) / sol.R,
    }
    return errs, {"R_exact": sol.R, "R_measured": R_num, "peak_density": peak,
                  "peak_density_exact": m["rho"] * (m["gamma"] + 1) / (m["gamma"] - 1)}


def _sedov_probe(forms, quick, threads):
    n = PROBLEMS["sedov"].ladder(quick)[0]
    return _probe_runs(lambda: _scenes.sedov_taylor(n=n, t_end=SEDOV_T_END), forms, SEDOV_T_END,
                       threads, "Probe (this run): the scene's default injection over 48 "
                       "neighbours at n = %d" % n)


def _sedov_measure(scene, res, quick, threads):
    return sedov_errors(scene, res.state, scene.t_end, threads)


def _sedov_text(quick, sc):
    m = sc.metadata
    R = _sedov.shock_radius(sc.t_end, m["energy"], m["rho"], m["gamma"])
    return (
        "3D point explosion of `disph.scenes.sedov_taylor`: n^3 cubic lattice in the periodic "
        "box [-0.5, 0.5)^3, rho = %g, cold background u = %g, E = %g given to the central "
        "particles with cubic-kernel weights over %d neighbours (`inject_ngb`, spreading the "
        "energy as SPEC section 5 suggests for DISPH; the default is 48), gamma = %g, t = %g, "
        "exact shock radius R = xi0 (E t^2 / rho)^(1/5) = %.4f (xi0 = %.4f from "
        "`disph.sedov`, checked in tests/python/test_report.py)."
        % (m["rho"], m["u_background"], m["energy"], SEDOV_INJECT_NGB, m["gamma"], sc.t_end,
           R, _sedov.xi0(m["gamma"])))


SEDOV_MEASURE_TEXT = (
    "`rho_l1`: L1 (volume-weighted mean) of the formulation's own density (DISPH: q/u) "
    "against the similarity solution over r < 1.5 R; `rho_mass_l1`: the same for the "
    "standard SPH mass density sum m W recomputed from every formulation's final particles "
    "with one estimator (so it measures where the mass went, independently of the "
    "formulation's density estimate); `shock_radius`: |R_peak - R| / R with R_peak the "
    "radius of the peak of the binned mass-density profile.")


# ---- Hydrostatic square ----------------------------------------------------

SQUARE_GRID = 360          # cells over [-0.45, 0.45]: the square's edges are cell edges


def colour_field(pos, h, volume, colour, extent=0.45, cells=SQUARE_GRID, kernel="cubic"):
    """Shepard-normalised SPH interpolant c(x) = sum_j V_j c_j W(x - x_j, h_j)
    / sum_j V_j W(x - x_j, h_j) of a particle colour on the cell centres of
    a cells x cells grid over [-extent, extent]^2 (2D, scatter form with each
    particle's own h).  Returns (c, grid centres); c is NaN where no particle
    reaches."""
    from .core import Context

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


def _square_measure(scene, res, quick, threads):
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


# ---- Gresho-Chan vortex -------------------------------------------------

def gresho_errors(scene, state):
    """L1 (volume-weighted mean over r < 0.5) of the azimuthal velocity
    against the steady profile."""
    r, vphi, _ = _gresho.polar(state["pos"], state["vel"], scene.metadata["centre"])
    vol = scene.mass / state["rho"]
    sel = r < 0.5
    return ({"vphi_l1": l1_mean(vphi, _gresho.gresho_velocity(r), vol, sel)},
            {"vphi_peak": float(np.max(vphi[sel]))})


def _gresho_measure(scene, res, quick, threads):
    return gresho_errors(scene, res.state)


def _gresho_text(quick, sc):
    m = sc.metadata
    return (
        "2D Gresho-Chan vortex (`disph.gresho.gresho_chan`): periodic box [-0.5, 0.5)^2, "
        "rho = %g, v_phi = 5r (r < 0.2), 2 - 5r (0.2 <= r < 0.4), 0 outside, pressure in "
        "balance with P(0) = %g, gamma = %.4g, n x n square lattice, run to t = %g (%.2f "
        "orbits at the velocity peak r = 0.2).  The exact answer is the initial state."
        % (m["rho"], m["p0"], m["gamma"], sc.t_end, sc.t_end / m["orbit_time_peak"]))


GRESHO_MEASURE_TEXT = (
    "`vphi_l1`: volume-weighted mean |v_phi - v_phi,exact(r)| over r < 0.5.")


# ---- Kelvin-Helmholtz ------------------------------------------------------

def kh_window(meta):
    """Fit window [1/sigma, 3/sigma] of the linear growth phase (sigma the
    sharp-interface linear growth rate): after the non-growing part of the
    seed (a pure v_y seed is not an eigenmode) has had one e-folding time to
    separate, and before an ideal mode would leave the linear regime (its v_y
    amplitude ~ e^3 x the seed's, ~ 0.1 dv for the default seed)."""
    s = meta["growth_rate"]
    return 1.0 / s, 3.0 / s


def kh_sample_times(scene, quick):
    a, b = kh_window(scene.metadata)
    dt = 0.1 / scene.metadata["growth_rate"]
    return tuple(np.arange(0.0, b + 0.5 * dt, dt))


def kh_sampler(ctx, t):
    if ctx.stat("steps") == 0:
        ctx.compute_density()
    mass = ctx.get("mass")
    return kh_mode_amplitude(ctx.get("pos"), ctx.get("vel"), mass, ctx.get("rho"))


def kh_errors(scene, res):
    """|sigma_fit - sigma_lin| / sigma_lin with sigma_fit the least-squares
    e-folding rate of the seeded mode's amplitude (McNally et al. 2012
    measure, disph.analysis.kh_mode_amplitude) over the fit window."""
    meta = scene.metadata
    a, b = kh_window(meta)
    t = np.array([s[0] for s in res.samples])
    amp = np.array([s[1] for s in res.samples])
    sel = (t >= a - 1e-9) & (t <= b + 1e-9) & (amp > 0)
    if sel.sum() >= 2:
        rate = float(np.polyfit(t[sel], np.log(amp[sel]), 1)[0])
    else:
        rate = float("nan")
    sig = meta["growth_rate"]
    return ({"growth_rate": abs(rate - sig) / sig},
            {"growth_rate_measured": rate, "growth_rate_linear": sig, "fit_window": [a, b],
             "amplitude": [[float(x), float(y)] for x, y in zip(t, amp)]})


def _kh_measure(scene, res, quick, threads):
    return kh_errors(scene, res)


def _kh_text(quick, sc, variant=None):
    m = sc.metadata
    a, b = kh_window(m)
    return (variant or "") + (
        "2D Kelvin-Helmholtz of `disph.scenes.kelvin_helmholtz`: periodic unit box, band "
        "|y - 0.5| < 0.25 of density %.4g moving at +%g in gas of density %g moving at -%g, "
        "P = %g, gamma = %.4g, seed v_y = %g sin(4 pi x) (Gaussians of width %.4f at the "
        "interfaces), sharp interfaces.  Linear theory of a sharp shear layer: sigma = k dv "
        "sqrt(rho1 rho2) / (rho1 + rho2) = %.4f.  Runs to t = 3 / sigma = %.4f (the linear "
        "phase only; the same in quick and full mode), mode amplitude sampled every "
        "0.1 / sigma, growth rate fitted over t in [1/sigma, 3/sigma] = [%.4f, %.4f]."
        % (m["rho2"], m["velocity"], m["rho1"], m["velocity"], m["pressure"], m["gamma"],
           m["amplitude"], m["seed_sigma"], m["growth_rate"], b, a, b))


KH_MEASURE_TEXT = (
    "`growth_rate`: |sigma_fit - sigma_lin| / sigma_lin, sigma_fit the least-squares slope of "
    "ln(mode amplitude) over the fit window (McNally, Lyra & Passy 2012 amplitude, "
    "`disph.analysis.kh_mode_amplitude`).  1 means no growth; above 1, decay.")


# ---- Rayleigh-Taylor ---------------------------------------------------------

def rt_window(meta):
    """Fit window [0.5/sigma, 3/sigma] of the linear phase (sigma the exact
    linear growth rate, disph.rt_linear): the seed is the mode's velocity
    without its displacement, so the amplitude follows cosh(sigma t) (fitted
    as such, disph.analysis.fit_cosh_growth_rate) from the start; the first
    half e-folding is left out for the SPH particles to take up the flow;
    by 3/sigma an ideal mode's interface displacement has reached k xi =
    0.17 (cosh(3) = 10 times the default seed 2e-3)."""
    s = meta["growth_rate"]
    return 0.5 / s, 3.0 / s


def rt_sample_times(scene, quick):
    a, b = rt_window(scene.metadata)
    dt = 0.1 / scene.metadata["growth_rate"]
    return tuple(np.arange(0.0, b + 0.5 * dt, dt))


def rt_sampler(ctx, t):
    from .analysis import rt_mode_amplitude

    if ctx.stat("steps") == 0:
        ctx.compute_density()
    fluid = ctx.get("flags") == 0
    return rt_mode_amplitude(ctx.get("pos"), ctx.get("vel"), ctx.get("mass"), ctx.get("rho"),
                             fluid)


def rt_errors(scene, res):
    """|sigma_fit - sigma_lin| / sigma_lin with sigma_fit the cosh fit of the
    seeded mode's amplitude (disph.analysis.rt_mode_amplitude) over the fit
    window and sigma_lin the exact linear rate of the scene."""
    from .analysis import fit_cosh_growth_rate

    meta = scene.metadata
    a, b = rt_window(meta)
    t = np.array([s[0] for s in res.samples])
    amp = np.array([s[1] for s in res.samples])
    rate = fit_cosh_growth_rate(t, amp, a - 1e-9, b + 1e-9)
    sig = meta["growth_rate"]
    return ({"growth_rate": abs(rate - sig) / sig},
            {"growth_rate_measured": rate, "growth_rate_linear": sig,
             "growth_rate_incompressible": meta["growth_rate_incompressible"],
             "fit_window": [a, b], "amplitude_ratio": float(amp[-1] / amp[0]) if len(amp) else
             float("nan"), "amplitude": [[float(x), float(y)] for x, y in zip(t, amp)]})


def _rt_measure(scene, res, quick, threads):
    return rt_errors(scene, res)


def _rt_text(quick, sc):
    m = sc.metadata
    a, b = rt_window(m)
    return (
        "2D Rayleigh-Taylor of `disph.scenes.rayleigh_taylor`: fluid in [0, 0.5) x [0, 1] between "
        "walls of fixed particles, periodic in x, density %g over %g, g = %g, P = %g at the "
        "interface, gamma = %g; one square lattice of spacing 1/n with masses rho/n^2, and each "
        "formulation starts from its own SPH hydrostatic balance (|a| < 1e-12 g at t = 0, "
        "`disph.hydrostatic`).  Seed: the linear mode of k = 4 pi, v_y = %g cos(kx) at the "
        "interface.  Reference: the exact linear growth rate (compressible, sharp interface, "
        "inviscid, with the walls; `disph.rt_linear`) sigma = %.4f, 1.0%% above the "
        "incompressible %.4f.  Runs to t = 3 / sigma = %.4f, mode amplitude sampled every "
        "0.1 / sigma, cosh fit over t in [%.4f, %.4f].  The scene's configuration: %s kernel, "
        "%s.  The wall times include solving the balance (1-8 s from n = 32 to 128).  SSPH's "
        "balance needs a row-to-row alternation of u of up to 39 %% at every n (its force at a "
        "contact of unequal masses is wrong by O(P / (rho h)), 56-65 g for a smooth profile), "
        "which the flow releases once the rows move: its fitted rates are not a growth rate."
        % (m["rho_heavy"], m["rho_light"], m["g"], m["p0"], m["gamma"], m["amplitude"],
           m["growth_rate"], m["growth_rate_incompressible"], b, a, b, RT_KERNEL,
           ", ".join("%s = %g" % kv for kv in sorted(RT_PARAMS.items()))))


RT_MEASURE_TEXT = (
    "`growth_rate`: |sigma_fit - sigma_lin| / sigma_lin, sigma_fit the least-squares growth "
    "rate of ln(mode amplitude) = c + ln cosh(sigma t) over the fit window (the amplitude is the "
    "McNally-type projection of v_y on the mode, `disph.analysis.rt_mode_amplitude`).  1 means "
    "no growth.")

RT_KERNEL = _scenes.RT_DEFAULTS["kernel"]
RT_PARAMS = dict(_scenes.RT_DEFAULTS["params"])


# ---- the problem table ------------------------------------------------------

def _problems():
    sod_names = _sod_names()
    sod_labels = _sod_labels()
    return [
        Problem(
            name="sod1d", title="Sod shock tube, 1D", error_names=sod_names,
            error_labels=sod_labels,
            ladder_full=(100, 200, 400, 800, 1600, 3200, 6400),
            ladder_quick=(100, 200, 400, 800),
            build=lambda n, q: _scenes.sod_1d(n=n),
            t_end=lambda sc, q: sc.t_end,
            measure=_sod_measure, resolution=lambda sc: int(sc.metadata["n_high"]),
            setup_text=_sod1d_text, measure_text=SOD_MEASURE_TEXT),
        Problem(
            name="sod3d", title="Sod shock tube, 3D", error_names=sod_names,
            error_labels=sod_labels,
            ladder_full=(32, 48, 64, 96, 128),
            ladder_quick=(24, 32, 48),
            build=lambda n, q: _scenes.sod_3d(n=n, cross=SOD3D_CROSS),
            t_end=lambda sc, q: sc.t_end,
            measure=_sod_measure,
            resolution=lambda sc: int(round(1.0 / sc.metadata["dx_high"])),
            setup_text=_sod3d_text, measure_text=SOD_MEASURE_TEXT, probe=_sod3d_probe),
        Problem(
            name="sod3d_ngb100", title="Sod shock tube, 3D, 100 neighbours",
            error_names=sod_names, error_labels=sod_labels,
            ladder_full=(32, 48, 64, 96),
            ladder_quick=(24, 32, 48),
            build=lambda n, q: _scenes.sod_3d(n=n, cross=SOD3D_CROSS),
            t_end=lambda sc, q: sc.t_end,
            measure=_sod_measure,
            resolution=lambda sc: int(round(1.0 / sc.metadata["dx_high"])),
            setup_text=lambda q, sc: _sod3d_text(q, sc, ngb=SOD3D_NGB_HIGH),
            measure_text=SOD_MEASURE_TEXT, params={"ngb": SOD3D_NGB_HIGH}),
        Problem(
            name="sedov", title="Sedov-Taylor blast, 3D",
            error_names=("rho_l1", "rho_mass_l1", "shock_radius"),
            error_labels={"rho_l1": "L1 density (own estimate), r < 1.5 R",
                          "rho_mass_l1": "L1 mass density (common estimate), r < 1.5 R",
                          "shock_radius": "relative shock-radius error"},
            ladder_full=(16, 20, 24, 28, 32),
            ladder_quick=(12, 16, 20),
            build=lambda n, q: _scenes.sedov_taylor(n=n, t_end=SEDOV_T_END,
                                                    inject_ngb=SEDOV_INJECT_NGB),
            t_end=lambda sc, q: sc.t_end,
            measure=_sedov_measure, resolution=lambda sc: int(round(sc.n ** (1.0 / 3.0))),
            setup_text=_sedov_text, measure_text=SEDOV_MEASURE_TEXT, probe=_sedov_probe),
        Problem(
            name="square", title="Hydrostatic square, 2D",
            error_names=("v_l1", "p_l1", "shape_l1"),
            error_labels={"v_l1": "L1 speed |v|", "p_l1": "L1 |P - 2.5|",
                          "shape_l1": "shape error (symmetric difference / area)"},
            ladder_full=(16, 24, 32, 40, 48),
            ladder_quick=(12, 16, 24),
            build=lambda n, q: _scenes.hydrostatic_square(n=n, t_end=8.0),
            t_end=lambda sc, q: sc.t_end,
            measure=_square_measure, resolution=lambda sc: int(round(1.0 / np.sqrt(sc.mass[0]))),
            setup_text=_square_text, measure_text=SQUARE_MEASURE_TEXT),
        Problem(
            name="gresho", title="Gresho-Chan vortex, 2D",
            error_names=("vphi_l1",),
            error_labels={"vphi_l1": "L1 azimuthal velocity, r < 0.5"},
            ladder_full=(32, 48, 64, 96, 128),
            ladder_quick=(24, 32, 48),
            build=lambda n, q: _gresho.gresho_chan(n=n, t_end=1.0),
            t_end=lambda sc, q: sc.t_end,
            measure=_gresho_measure, resolution=lambda sc: int(round(np.sqrt(sc.n))),
            setup_text=_gresho_text, measure_text=GRESHO_MEASURE_TEXT),
        Problem(
            name="kh", title="Kelvin-Helmholtz, 2D",
            error_names=("growth_rate",),
            error_labels={"growth_rate": "relative growth-rate error"},
            ladder_full=(32, 48, 64, 96, 128),
            ladder_quick=(32, 48, 64),
            build=lambda n, q: _scenes.kelvin_helmholtz(n=n),
            t_end=lambda sc, q: kh_window(sc.metadata)[1],
            measure=_kh_measure, resolution=lambda sc: int(round(1.0 / np.sqrt(sc.mass[0]))),
            setup_text=_kh_text, measure_text=KH_MEASURE_TEXT,
            sample_times=kh_sample_times, sampler=kh_sampler),
        Problem(
            name="kh_c2_balsara", title="Kelvin-Helmholtz, 2D, Wendland C2 and Balsara switch",
            error_names=("growth_rate",),
            error_labels={"growth_rate": "relative growth-rate error"},
            ladder_full=(32, 48, 64, 96, 128),
            ladder_quick=(32, 48, 64),
            build=lambda n, q: _scenes.kelvin_helmholtz(n=n),
            t_end=lambda sc, q: kh_window(sc.metadata)[1],
            measure=_kh_measure, resolution=lambda sc: int(round(1.0 / np.sqrt(sc.mass[0]))),
            setup_text=lambda q, sc: _kh_text(q, sc, variant=(
                "The Kelvin-Helmholtz problem above with the **Wendland C2 kernel** (its default "
                "neighbour number) and the **Balsara switch** on (`av_balsara = 1`), the "
                "configuration the package's physics tests use because constant-alpha "
                "viscosity damps the shear layer.  ")),
            measure_text=KH_MEASURE_TEXT, sample_times=kh_sample_times, sampler=kh_sampler,
            params={"av_balsara": 1}, kernel="wendland_c2"),
        Problem(
            name="rt", title="Rayleigh-Taylor, 2D",
            error_names=("growth_rate",),
            error_labels={"growth_rate": "relative growth-rate error"},
            ladder_full=(32, 48, 64, 96, 128),
            ladder_quick=(32, 48),
            build=lambda n, q: _scenes.rayleigh_taylor(n=n),
            t_end=lambda sc, q: rt_window(sc.metadata)[1],
            measure=_rt_measure, resolution=lambda sc: int(round(1.0 / sc.metadata["spacing"])),
            setup_text=_rt_text, measure_text=RT_MEASURE_TEXT,
            sample_times=rt_sample_times, sampler=rt_sampler,
            params=RT_PARAMS, kernel=RT_KERNEL),
    ]


# ---------------------------------------------------------------------------
# Problems with non-ideal equations of state (libdisph 0.3 materials)
# ---------------------------------------------------------------------------
#
# The ideal-gas DISPH refuses these (its probe quotes the refusal), so they
# run with every other formulation: ssph, gdisph and disph_eos, each without
# and with grad-h.  Each scene's P_REF and P_FLOOR are its defaults (see
# disph.scenes); the probes run disph_eos with the other P_REF values.

def _accepts_eos(form):
    return form.scheme != "disph"


EOS_FORMS_TEXT = ("  Run with every formulation that takes a non-ideal EOS (ssph, gdisph, "
                  "disph_eos, each without and with grad-h); the ideal-gas `disph` refuses "
                  "the materials (probe below).")


def _run_capped(scene, form, t_end, max_steps, threads=1, **params):
    """(fraction of t_end reached, steps, message) of a run stopped after
    max_steps steps or at the first library error (for the probes)."""
    ctx = scene.make_context(scheme=form.scheme, threads=threads, gradh=form.gradh, **params)
    msg = ""
    try:
        while ctx.stat("time") < t_end * (1 - 1e-12) and ctx.stat("steps") < max_steps:
            ctx.step(t_end - ctx.stat("time"))
    except _err.DisphError as e:
        msg = "%s: %s" % (type(e).__name__, str(e))
    frac = ctx.stat("time") / t_end
    steps = int(ctx.stat("steps"))
    ctx.close()
    return frac, steps, msg


def _short(msg, k=160):
    return msg if len(msg) <= k else msg[:k - 3] + "..."


def _disph_refusal(scene):
    """The ideal-gas DISPH's refusal of a scene with non-ideal materials."""
    ctx = scene.make_context(scheme="disph", threads=1)
    try:
        ctx.compute_density()
        return "**the ideal-gas `disph` ran** (it should refuse non-ideal materials)"
    except _err.DisphUnsupportedError as e:
        return "`disph` refuses it (%s)" % _short(str(e), 200)
    finally:
        ctx.close()


def _pref_probe(build, values, threads, t_end_of, max_steps, measure=None):
    """Run disph_eos (no grad-h) with each P_REF in `values`: what happens."""
    parts = []
    f = Formulation("disph_eos", "disph_eos", False)
    for v in values:
        sc = build(v)
        frac, steps, msg = _run_capped(sc, f, t_end_of(sc), max_steps, threads)
        if msg:
            parts.append("P_REF = %g stops at t = %.3g t_end after %d steps (%s)" % (
                v, frac, steps, _short(msg, 140)))
        elif frac < 1 - 1e-9:
            parts.append("P_REF = %g reaches only t = %.3g t_end in %d steps (the time step "
                         "collapses)" % (v, frac, steps))
        else:
            extra = measure(sc, f) if measure else ""
            parts.append("P_REF = %g runs to t_end%s" % (v, extra))
    return "; ".join(parts)


# ---- two-material contact ----------------------------------------------------

CONTACT_T_CROSSINGS = 3.0


def _contact_measure(scene, res, quick, threads):
    return square_errors(scene, res.state)


def _contact_text(quick, sc):
    m = sc.metadata
    return (
        "2D two-material contact of `disph.scenes.contact_eos`: periodic box [-0.5, 0.5)^2 m, "
        "an %s square |x|, |y| < 0.25 m (Tillotson, lattice density %.0f kg/m^3) in %s "
        "(%.0f kg/m^3), both at P = %.3g Pa (u solved from the EOS for each: %.4g and %.4g "
        "J/kg), at rest, equal masses, run to t = %.3g s (%g sound-crossing times of the "
        "square, c = %.0f m/s).  The exact answer is the initial state.  P_REF = %.3g Pa "
        "(Tillotson A of iron) and P_FLOOR = %g Pa for every formulation."
        % (m["inner"], m["rho_in"], m["outer"], m["rho_out"], m["pressure"], m["u_in"],
           m["u_out"], sc.t_end, CONTACT_T_CROSSINGS, m["sound_speed_in"], sc.params["p_ref"],
           sc.params["p_floor"])) + EOS_FORMS_TEXT


CONTACT_MEASURE_TEXT = (
    "Measured exactly as the hydrostatic square (`square_errors`): `v_l1` the volume-weighted "
    "mean speed [m/s], `p_l1` the volume-weighted mean |P - P0| [Pa], `shape_l1` the "
    "symmetric difference between the initial square and the region where the colour field "
    "of the iron particles is >= 1/2, over the square's area (an equal-area disc: 0.18).")


def _contact_probe(forms, quick, threads):
    n = PROBLEMS["contact_eos"].ladder(quick)[0]
    build = lambda v: _scenes.contact_eos(n=n, p_ref=v)  # noqa: E731
    return ("Probes (this run, n = %d): %s.  disph_eos with other P_REF: %s.  (The rule: "
            "ev = rho dP/drho / (P + P_REF) must stay about 1 or below; in iron at P_REF = "
            "A_granite it is 6.7.)"
            % (n, _disph_refusal(build(None)),
               _pref_probe(build, (0.0, _scenes.GRANITE_A), threads, lambda sc: sc.t_end, 2000)))


# ---- stiffened-gas shock tube -------------------------------------------------

def _tube_measure(scene, res, quick, threads):
    from .eos_analysis import tube_errors

    return tube_errors(scene, res.state, scene.t_end)


def _tube_text(quick, sc):
    m = sc.metadata
    from .eos_analysis import tube_solver

    st = tube_solver(m).star
    return (
        "1D stiffened-gas shock tube of `disph.scenes.stiffened_tube`, the scaled water problem of "
        "`disph.exact_stiffened.water_shock_tube()` (gamma = %g, p_inf = %g, rho = 1 on both "
        "sides, p = %.4g / %.4g): a periodic tube [-1, 1) with the high state in |x| < 0.5 "
        "(two mirror-image Riemann problems), equal spacing 1/n, compared at t = %g with "
        "`StiffenedRiemannSolver` (p* = %.7g, u* = %.7g).  P_REF = %g (= gamma p_inf) and "
        "P_FLOOR = %g for every formulation." % (m["gamma"], m["p_inf"], m["p_l"], m["p_r"],
                                                 sc.t_end, st.p, st.u, sc.params["p_ref"],
                                                 sc.params["p_floor"])) + EOS_FORMS_TEXT


TUBE_MEASURE_TEXT = (
    "L1 = volume-weighted mean |f - f_exact| over the whole tube (V = m / rho with the "
    "formulation's own density) for the density, x-velocity and pressure; the table's "
    "`p* rel` is the mean pressure of the particles in the middle half of the star region "
    "(between the rarefaction tail and the shock) over p*, minus 1.")


def _tube_probe(forms, quick, threads):
    from .eos_analysis import tube_errors

    n = PROBLEMS["stiffened_tube"].ladder(quick)[0]
    build = lambda v: _scenes.stiffened_tube(n=n, p_ref=v)  # noqa: E731

    def star(sc, f):
        res = run_scene(sc, f, sc.t_end, threads=threads)
        if not res.ok:
            return " but fails when re-run (%s)" % _short(res.message, 100)
        _, x = tube_errors(sc, res.state, sc.t_end)
        return " with p* off by %.2g" % x["p_star_rel"]

    return ("Probes (this run, n = %d): %s.  disph_eos with other P_REF: %s."
            % (n, _disph_refusal(build(4.4)),
               _pref_probe(build, (0.0, 1.0, 2.0), threads, lambda sc: sc.t_end, 4000, star)))


# ---- planar impact --------------------------------------------------------------

def _impact_sample_times(scene, quick):
    return tuple(np.linspace(0.4, 0.8, 3) * scene.t_end)


def _impact_sampler(ctx, t):
    return {k: ctx.get(k) for k in ("pos", "vel", "rho", "p", "u")} | {
        "p_floored": ctx.stat("p_floored")}


def _impact_measure(scene, res, quick, threads):
    from .eos_analysis import impact_errors, impact_state

    m = scene.metadata
    samples = [(t, impact_state(st, m, t)) for t, st in res.samples]
    samples.append((scene.t_end, impact_state(res.state, m, scene.t_end)))
    errs, extra = impact_errors(samples, m)
    extra["p_floored"] = [float(st["p_floored"]) for _, st in res.samples]
    extra["p_floored_last"] = extra["p_floored"][-1] if extra["p_floored"] else float("nan")
    extra["plateau_particles"] = samples[-1][1]["plateau_particles"]
    return errs, extra


def _impact_text(quick, sc):
    m = sc.metadata
    return (
        "1D planar symmetric impact of `disph.scenes.impact_1d`: two %s slabs (Tillotson, SI) "
        "of %g m each at rho0 = %g kg/m^3 and u0 = %g J/kg (P0 = %.3g Pa) hitting at "
        "+-%g m/s; free surfaces at the outer ends.  Reference: `disph.hugoniot."
        "tillotson_hugoniot`: rho_s = %.6g kg/m^3, P_s = %.6g Pa, u_s = %.6g J/kg, "
        "U_s = %.6g m/s (shocks move at D = %.5g m/s from the contact).  Run to t = %.4g s, "
        "0.9 of the time at which the free surfaces' release meets the shocks.  P_REF = %.3g Pa, "
        "P_FLOOR = %g Pa for every formulation; n is particles per metre."
        % (m["material"], m["length"], m["rho0"], m["u0"], m["p_init"], m["v_imp"], m["rho_s"],
           m["p_s"], m["u_s"], m["U_s"], m["shock_speed_lab"], sc.t_end, sc.params["p_ref"],
           sc.params["p_floor"])) + EOS_FORMS_TEXT


IMPACT_MEASURE_TEXT = (
    "Relative errors against the Hugoniot state: `rho_rel`, `p_rel`, `u_rel` (of the shock "
    "heating u - u0) from the mean of the particles with |x| in [0.3, 0.7] D t at t_end (clear "
    "of the contact's wall heating and of the smeared front); `us_rel` of U_s = v_imp + the "
    "least-squares slope of the shock distance (mid-density crossing, both sides averaged) "
    "at t = 0.4, 0.6, 0.8, 1.0 t_end.  The table's `P floored` is the number of particles "
    "whose pressure was raised to P_FLOOR at t = 0.8 t_end (the tension behind the free "
    "surfaces' release), `plateau N` the number of particles averaged.")


def _impact_probe_for(v_imp):
    def probe(forms, quick, threads):
        name = "impact_1d" if v_imp == 1000.0 else "impact_1d_2kms"
        n = PROBLEMS[name].ladder(quick)[0]
        build = lambda v: _scenes.impact_1d(n=n, v_imp=v_imp, p_ref=v)  # noqa: E731
        z = _scenes.impact_1d(n=n, v_imp=v_imp, p_floor=0.0)
        frac, steps, msg = _run_capped(z, Formulation("disph_eos", "disph_eos", False), z.t_end,
                                       2000, threads)
        return ("Probes (this run, n = %d): %s.  disph_eos with P_REF = 0: %s.  With "
                "P_FLOOR = 0 (the library default) instead of 1 Pa: %s."
                % (n, _disph_refusal(build(_scenes.GRANITE_A)),
                   _pref_probe(build, (0.0,), threads, lambda sc: sc.t_end, 3000),
                   ("stops at t = %.3g t_end (%s)" % (frac, _short(msg, 140))) if msg
                   else "runs to t = %.3g t_end" % frac))
    return probe


EOS_EXTRA_COLUMNS = {
    "contact_eos": [("max_speed", "max |v|"), ("shape_l1_t0", "shape_l1 at t = 0")],
    "stiffened_tube": [("p_star_rel", "p* rel")],
    "impact_1d": [("U_s", "U_s [m/s]"), ("p", "P plateau [Pa]"), ("plateau_particles", "plateau N"),
                  ("p_floored_last", "P floored")],
    "impact_1d_2kms": [("U_s", "U_s [m/s]"), ("p", "P plateau [Pa]"),
                       ("plateau_particles", "plateau N"), ("p_floored_last", "P floored")],
}


def _eos_problems():
    impact_names = ("rho_rel", "p_rel", "u_rel", "us_rel")
    impact_labels = {"rho_rel": "relative error of the shocked density",
                     "p_rel": "relative error of the shocked pressure",
                     "u_rel": "relative error of the shock heating u - u0",
                     "us_rel": "relative error of the shock speed U_s"}
    out = [
        Problem(
            name="contact_eos", title="Two-material contact (iron in granite, Tillotson), 2D",
            error_names=("v_l1", "p_l1", "shape_l1"),
            error_labels={"v_l1": "L1 speed |v| [m/s]", "p_l1": "L1 |P - P0| [Pa]",
                          "shape_l1": "shape error (symmetric difference / area)"},
            ladder_full=(16, 24, 32, 48, 64),
            ladder_quick=(16, 24),
            build=lambda n, q: _scenes.contact_eos(n=n, crossings=CONTACT_T_CROSSINGS),
            t_end=lambda sc, q: sc.t_end,
            measure=_contact_measure,
            resolution=lambda sc: int(round(1.0 / np.sqrt(sc.mass[0] / sc.metadata["rho_out_lattice"]))),
            setup_text=_contact_text, measure_text=CONTACT_MEASURE_TEXT, probe=_contact_probe,
            accepts=_accepts_eos),
        Problem(
            name="stiffened_tube", title="Stiffened-gas (water) shock tube, 1D",
            error_names=("rho_l1", "v_l1", "p_l1"),
            error_labels={"rho_l1": "L1 density, whole tube", "v_l1": "L1 velocity, whole tube",
                          "p_l1": "L1 pressure, whole tube"},
            ladder_full=(100, 200, 400, 800, 1600),
            ladder_quick=(100, 200, 400),
            build=lambda n, q: _scenes.stiffened_tube(n=n),
            t_end=lambda sc, q: sc.t_end,
            measure=_tube_measure, resolution=lambda sc: int(sc.metadata["n_high"]),
            setup_text=_tube_text, measure_text=TUBE_MEASURE_TEXT, probe=_tube_probe,
            accepts=_accepts_eos),
    ]
    for v, name, title in ((1000.0, "impact_1d", "Planar granite impact at 1 km/s, 1D"),
                           (2000.0, "impact_1d_2kms", "Planar granite impact at 2 km/s, 1D")):
        out.append(Problem(
            name=name, title=title, error_names=impact_names, error_labels=impact_labels,
            ladder_full=(100, 200, 400, 800),
            ladder_quick=(100, 200),
            build=(lambda vv: lambda n, q: _scenes.impact_1d(n=n, v_imp=vv))(v),
            t_end=lambda sc, q: sc.t_end,
            measure=_impact_measure,
            resolution=lambda sc: int(round(sc.n / (2 * sc.metadata["length"]))),
            setup_text=_impact_text, measure_text=IMPACT_MEASURE_TEXT,
            sample_times=_impact_sample_times, sampler=_impact_sampler,
            probe=_impact_probe_for(v), accepts=_accepts_eos))
    return out


PROBLEMS = {p.name: p for p in _problems() + _eos_problems()}


# ---------------------------------------------------------------------------
# The whole report
# ---------------------------------------------------------------------------


def run_problem(problem, forms, quick=False, threads=1, kernel="cubic", log=print):
    """Run one problem's ladder for every formulation; returns run records."""
    records = []
    kernel = problem.kernel or kernel
    forms = problem.formulations(forms)
    for n in problem.ladder(quick):
        for form in forms:
            scene = problem.build(n, quick)
            t_end = problem.t_end(scene, quick)
            st = problem.sample_times(scene, quick) if problem.sample_times else ()
            res = run_scene(scene, form, t_end, threads=threads, kernel=kernel, sample_times=st,
                            sampler=problem.sampler, params=problem.params)
            rec = {"problem": problem.name, "scheme": form.label, "kernel": kernel,
                   "n": problem.resolution(scene), "n_requested": n,
                   "n_particles": scene.n, "threads": threads, "t_end": t_end,
                   "wall_s": res.wall_s, "lib_s": res.lib_s, "steps": res.steps,
                   "ok": res.ok, "message": res.message, "errors": {}, "extra": {}}
            if res.ok:
                if problem.measure is _sod_measure:
                    errs, extra = _sod_measure(scene, res, quick, threads, form, kernel,
                                               problem.params)
                else:
                    errs, extra = problem.measure(scene, res, quick, threads)
                rec["errors"] = {k: float(errs[k]) for k in problem.error_names}
                rec["extra"] = extra
            else:
                rec["errors"] = {k: float("nan") for k in problem.error_names}
            records.append(rec)
            if log:
                es = " ".join("%s=%.4g" % (k, v) for k, v in rec["errors"].items())
                log("%-7s %-12s n=%-5d N=%-7d %7.2fs (lib %6.2fs, %5d steps)  %s%s" % (
                    problem.name, form.label, rec["n"], scene.n, res.wall_s, res.lib_s,
                    res.steps, es, "" if res.ok else "  FAILED: " + res.message))
    return records


def write_csv(records, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_COLUMNS)
        for r in records:
            for name, err in r["errors"].items():
                w.writerow([r["problem"], r["scheme"], r["kernel"], r["n"], r["threads"],
                            "%.6g" % r["wall_s"], "%.6g" % r["lib_s"], r["steps"], name,
                            "%.6e" % err])


def read_csv(path):
    """Rows of a work_precision.csv as dicts with typed values."""
    out = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            row["n"] = int(row["n"])
            row["threads"] = int(row["threads"])
            row["steps"] = int(row["steps"])
            for k in ("wall_s", "lib_s", "error"):
                row[k] = float(row[k])
            out.append(row)
    return out


def series(records, problem, scheme, error_name):
    """(n, wall_s, error) arrays of one formulation's ladder, in ladder order."""
    rs = [r for r in records if r["problem"] == problem and r["scheme"] == scheme]
    rs.sort(key=lambda r: r["n"])
    n = np.array([r["n"] for r in rs], dtype=float)
    w = np.array([r["wall_s"] for r in rs], dtype=float)
    e = np.array([r["errors"].get(error_name, np.nan) for r in rs], dtype=float)
    return n, w, e


def fitted_orders(records, problems, forms):
    """{(problem, scheme, error_name): order}."""
    out = {}
    for p in problems:
        for f in forms:
            for en in p.error_names:
                n, _, e = series(records, p.name, f.label, en)
                if len(n):
                    out[(p.name, f.label, en)] = fit_order(n, e)
    return out


# ---- plots -----------------------------------------------------------------

_STYLE = {
    "ssph": dict(color="#1f77b4", linestyle="-", marker="o"),
    "ssph_gradh": dict(color="#1f77b4", linestyle="--", marker="s"),
    "disph": dict(color="#d62728", linestyle="-", marker="o"),
    "disph_gradh": dict(color="#d62728", linestyle="--", marker="s"),
}
_EXTRA_COLOURS = ("#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf")


def _style(label, forms):
    if label in _STYLE:
        return _STYLE[label]
    others = [f.label for f in forms if f.label not in _STYLE]
    i = others.index(label) if label in others else 0
    return dict(color=_EXTRA_COLOURS[(i // 2) % len(_EXTRA_COLOURS)],
                linestyle="--" if label.endswith("_gradh") else "-",
                marker="s" if label.endswith("_gradh") else "o")


def _panel_grid(k):
    if k <= 3:
        return 1, k
    return 2, int(math.ceil(k / 2.0))


def plot_problem(problem, records, forms, orders, out_dir, mode_text=""):
    """Write <problem>_work_precision.png and <problem>_convergence.png;
    returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    def plain(v, _pos=None):
        return "%g" % v

    names = problem.error_names
    rows, cols = _panel_grid(len(names))
    paths = []
    for kind in ("work_precision", "convergence"):
        fig, axes = plt.subplots(rows, cols, figsize=(max(5.8 * cols, 9.0), 4.8 * rows),
                                 squeeze=False)
        for i, en in enumerate(names):
            ax = axes[i // cols][i % cols]
            for f in forms:
                n, w, e = series(records, problem.name, f.label, en)
                ok = np.isfinite(e) & (e > 0)
                if not ok.any():
                    continue
                st = _style(f.label, forms)
                if kind == "work_precision":
                    ax.plot(w[ok], e[ok], label=f.label, lw=1.6, ms=5, **st)
                    for x, y, nn in zip(w[ok], e[ok], n[ok]):
                        ax.annotate("%d" % nn, (x, y), textcoords="offset points", xytext=(4, 3),
                                    fontsize=7.5, color=st["color"])
                else:
                    o = orders.get((problem.name, f.label, en), float("nan"))
                    ax.plot(n[ok], e[ok], label="%s (order %.2f)" % (f.label, o), lw=1.6, ms=5,
                            **st)
            ax.set_xscale("log")
            ax.set_yscale("log")
            for axis in (ax.xaxis, ax.yaxis):
                # labels at 1, 2, 5 x 10^k only, in plain numbers (short ranges
                # otherwise get every minor tick labelled)
                axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
                axis.set_major_formatter(FuncFormatter(plain))
                axis.set_minor_formatter(NullFormatter())
            if kind == "convergence":
                ns = sorted({int(x) for f in forms
                             for x in series(records, problem.name, f.label, en)[0]})
                if ns:
                    ax.set_xticks(ns)
                    ax.set_xticklabels([str(x) for x in ns])
                # first-order guide through the geometric mean of all points
                allp = [(nn, ee) for f in forms
                        for nn, ee in zip(*series(records, problem.name, f.label, en)[::2])
                        if np.isfinite(ee) and ee > 0]
                if allp:
                    nn = np.array([a for a, _ in allp])
                    ee = np.array([b for _, b in allp])
                    x = np.array([nn.min(), nn.max()])
                    c = np.exp(np.mean(np.log(ee) + np.log(nn)))
                    ax.plot(x, c / x, color="0.55", lw=1.0, ls=":", label="slope -1 (first order)")
                ax.set_xlabel("n (particles per unit length)", fontsize=11)
            else:
                ax.set_xlabel("wall time of the run [s] (threads = %d)" % records[0]["threads"],
                              fontsize=11)
            ax.set_ylabel(en, fontsize=11)
            ax.set_title(problem.error_labels.get(en, en), fontsize=11)
            ax.grid(True, which="both", alpha=0.25)
            ax.tick_params(labelsize=9)
            ax.legend(fontsize=8, loc="best")
        for j in range(len(names), rows * cols):
            axes[j // cols][j % cols].set_visible(False)
        what = ("error against wall time (labels: n)" if kind == "work_precision"
                else "error against resolution")
        fig.suptitle("%s: %s%s" % (problem.title, what, mode_text), fontsize=13)
        fig.tight_layout(rect=(0, 0, 1, 0.95))
        path = os.path.join(out_dir, "%s_%s.png" % (problem.name, kind))
        fig.savefig(path, dpi=90)
        plt.close(fig)
        paths.append(path)
    return paths


# ---- REPORT.md ---------------------------------------------------------------

def _g(x, digits=3):
    if x is None or not np.isfinite(x):
        return "n/a"
    return "%.*g" % (digits, x)


def _git_hash():
    try:
        here = os.path.dirname(os.path.abspath(__file__))
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=10)
        h = out.stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return (h + ("+dirty" if dirty else "")) if h else "unknown"
    except Exception:
        return "unknown"


def cheapest_sentences(problem, records, forms, error_name):
    """Data-driven sentences on which formulation is cheapest for a common
    accuracy of one error measure (empty list if no data)."""
    label = problem.error_labels.get(error_name, error_name)
    data = {}
    for f in forms:
        n, w, e = series(records, problem.name, f.label, error_name)
        if len(n) and np.isfinite(e).any():
            data[f.label] = (n, w, e)
    if not data:
        return []
    best = {k: np.nanmin(v[2]) for k, v in data.items()}
    target = max(best.values())
    times = {}
    for k, (n, w, e) in data.items():
        times[k] = time_to_reach(w, e, target)
    reached = sorted([k for k in times if times[k][1] != "not reached"], key=lambda k: times[k][0])
    s = []
    if reached:
        k0 = reached[0]
        parts = ["%s %s s%s" % (k, _g(times[k][0]), " (already at the smallest n)"
                                if times[k][1] == "first point" else "") for k in reached]
        txt = ("*%s*: every formulation reaches %s (the best accuracy of the least accurate "
               "formulation over its ladder); wall time needed: %s.  Cheapest: **%s**"
               % (label, _g(target), ", ".join(parts), k0))
        if len(reached) > 1:
            r = times[reached[1]][0] / times[k0][0] if times[k0][0] > 0 else float("nan")
            if np.isfinite(r) and r < 1 + TIMING_NOISE:
                txt += (", but the runner-up %s needs only %.2fx as long, within the timing "
                        "noise (~%d%%) of this machine" % (reached[1], r, round(100 * TIMING_NOISE)))
            else:
                txt += ", %.2fx faster than the runner-up %s" % (r, reached[1])
        s.append(txt + ".")
    # at the largest n of each formulation
    lastn = {k: (v[0][-1], v[1][-1], v[2][-1]) for k, v in data.items()}
    fin = {k: v for k, v in lastn.items() if np.isfinite(v[2])}
    if len(fin) >= 2:
        kb = min(fin, key=lambda k: fin[k][2])
        kw = max(fin, key=lambda k: fin[k][2])
        s.append("At the largest n the most accurate is %s (%s in %s s at n = %d), the least "
                 "accurate %s (%s in %s s), a factor %.2f in error." % (
                     kb, _g(fin[kb][2]), _g(fin[kb][1]), fin[kb][0], kw, _g(fin[kw][2]),
                     _g(fin[kw][1]), fin[kw][2] / fin[kb][2] if fin[kb][2] > 0 else float("nan")))
    return s


def _h_weight_text():
    """What the library's default h constraint is (DISPH_PARAM_H_WEIGHT)."""
    from .core import param_default

    return ("the number density (DISPH_H_WEIGHT_NUMBER)" if int(param_default("h_weight")) == 1
            else "each formulation's own weight (DISPH_H_WEIGHT_SCHEME)")


def _overrides_text(problems):
    items = []
    for p in problems:
        bits = []
        if p.kernel:
            bits.append("kernel %s" % p.kernel)
        bits += ["%s = %g" % (k, v) for k, v in sorted(p.params.items())]
        if bits:
            items.append("`%s`: %s" % (p.name, ", ".join(bits)))
    return (", except in " + "; ".join(items)) if items else ""


def _last(records, problem, scheme):
    rs = [r for r in records if r["problem"] == problem and r["scheme"] == scheme and r["ok"]]
    return max(rs, key=lambda r: r["n"]) if rs else None


def notes_sentences(problem, records, forms):
    """Per-problem observations filled in from the run's extra measurements."""
    out = []
    if problem.name.startswith("sod"):
        last = {f.label: _last(records, problem.name, f.label) for f in forms}
        last = {k: v for k, v in last.items() if v is not None}
        if last and all("v_star_rel" in v["extra"] for v in last.values()):
            out.append(
                "**Star plateaus.** Velocity error of the star plateaus, v_star / u* - 1, at the "
                "largest n: %s.  A plateau value should converge to u* like the rest; where it "
                "stays put as n grows (see the table) the formulation converges to a different "
                "star state." % ", ".join("%s %s (n = %d)" % (k, _g(v["extra"]["v_star_rel"]),
                                                             v["n"]) for k, v in last.items()))
        if last and all("rho_l1_t0" in v["extra"] for v in last.values()):
            first = {f.label: min((r for r in records if r["problem"] == problem.name
                                   and r["scheme"] == f.label and r["ok"]),
                                  key=lambda r: r["n"]) for f in forms if f.label in last}
            out.append(
                "**Floor of the density and pressure errors.** The same L1 errors for the initial "
                "state (the SPH estimate on the initial lattices against the exact initial "
                "state) fall from rho_l1 = %s at n = %d to %s at n = %d (%s): the smoothed "
                "initial jumps shrink like h, but the density sum on a uniform lattice at a fixed "
                "neighbour number is biased by the same relative amount at every n, %s in the "
                "middle of the high state (column `rho bias at t = 0`).  That bias stays in the "
                "undisturbed gas, so `rho_l1` and `p_l1` level off once the O(h) errors of the "
                "waves fall to its size; the velocity has no such floor." % (
                    _g(first[forms[0].label]["extra"]["rho_l1_t0"]), first[forms[0].label]["n"],
                    _g(last[forms[0].label]["extra"]["rho_l1_t0"]), last[forms[0].label]["n"],
                    forms[0].label,
                    ", ".join("%s %s" % (k, _g(v["extra"]["rho_bias_t0"])) for k, v in last.items())))
    if problem.name == "sedov":
        last = {f.label: _last(records, problem.name, f.label) for f in forms}
        last = {k: v for k, v in last.items() if v is not None and v["extra"]}
        if last:
            ex = next(iter(last.values()))["extra"]
            out.append(
                "**Blast shape at the largest n.** Peak of the binned mass density (exact: %g) and "
                "its radius (exact R = %.4f): %s." % (
                    ex["peak_density_exact"], ex["R_exact"],
                    ", ".join("%s %s at %s" % (k, _g(v["extra"]["peak_density"]),
                                               _g(v["extra"]["R_measured"], 4))
                              for k, v in last.items())))
    if problem.name.startswith("kh") or problem.name == "rt":
        last = {f.label: _last(records, problem.name, f.label) for f in forms}
        last = {k: v for k, v in last.items() if v is not None and "growth_rate_linear" in v["extra"]}
        if last:
            sig = next(iter(last.values()))["extra"]["growth_rate_linear"]
            out.append(
                "**Measured growth rates at the largest n** (linear theory %.3f): %s." % (
                    sig, ", ".join("%s %s (%s sigma)" % (
                        k, _g(v["extra"]["growth_rate_measured"]),
                        _g(v["extra"]["growth_rate_measured"] / sig, 2)) for k, v in last.items())))
    return out


def write_report_md(path, records, problems, forms, orders, meta, plot_paths):
    out_dir = os.path.dirname(path)
    L = []
    mode = meta["mode"]
    L.append("# Work-precision report: error against run time\n")
    L.append(
        "Generated by `python -m disph report%s --out %s` on %s in %s mode; the numbers, tables "
        "and sentences below are filled in from that run (regenerate with `make report`, "
        "or `python -m disph report --quick` for the CI-sized version).\n"
        % (" --quick" if mode == "quick" else "", meta["out"], meta["date"], mode))
    L.append("| | |\n|---|---|")
    for k in ("libdisph", "build", "repository", "python package", "machine", "threads", "kernel",
              "total time"):
        L.append("| %s | %s |" % (k, meta[k]))
    L.append("")
    L.append(
        "Formulations (CSV column `scheme`): %s -- every scheme of the loaded library, "
        "without and with grad-h terms; all other parameters are the library defaults "
        "(artificial viscosity alpha = 1, beta = 3, no Balsara switch, CFL 0.3, the kernel's "
        "default neighbour number, h from %s)%s.\n" % (
            ", ".join("`%s`" % f.label for f in forms), _h_weight_text(),
            _overrides_text(problems)))
    L.append(
        "**Timing.** `wall_s` is the whole run (context creation, every step, samples, a final "
        "density pass) measured with `time.perf_counter`; `lib_s` is the time spent inside "
        "the library (`DISPH_STAT_LIB_SECONDS`).  The runs go one after the other with %d "
        "thread(s) on a machine whose cores are shared with other work, so timings are noisy: "
        "differences below about %d%% are not significant.\n"
        % (meta["threads_n"], round(100 * TIMING_NOISE)))
    L.append(
        "**Definitions.** n is the resolution per dimension (particles per unit length in the "
        "problem's reference region, stated per problem); L1 is the volume-weighted mean "
        "absolute deviation sum |f - f_exact| V / sum V with V = m / rho; the fitted order is "
        "minus the least-squares slope of ln(error) against ln(n), so first order means "
        "error ~ 1/n ~ h.\n")
    if mode == "quick":
        L.append(
            "**Quick mode.** Smaller ladders than the full report (the same end times: Sod "
            "t = 0.2, Sedov t = %g, square t = 8, Gresho t = 1, Kelvin-Helmholtz and Rayleigh-Taylor "
            "t = 3/sigma); "
            "orders fitted over so few, so coarse resolutions are rough.\n" % SEDOV_T_END)
    failed = [r for r in records if not r["ok"]]
    if failed:
        L.append("**Failed runs** (errors NaN in the CSV):\n")
        for r in failed:
            L.append("- %s %s n = %d: %s" % (r["problem"], r["scheme"], r["n"], r["message"]))
        L.append("")

    # headline table
    L.append("## Headline numbers\n")
    L.append("Error and wall time of each formulation at the largest n of the ladder, and the "
             "fitted order over the ladder.\n")
    L.append("| problem | error | n | %s |" % " | ".join(f.label for f in forms))
    L.append("|---|---|---|%s" % ("---|" * len(forms)))
    for p in problems:
        for en in p.error_names:
            cells = []
            nmax = None
            for f in forms:
                n, w, e = series(records, p.name, f.label, en)
                if not len(n):
                    cells.append("")
                    continue
                nmax = int(n[-1])
                cells.append("%s in %s s, order %s" % (_g(e[-1]), _g(w[-1]),
                                                       _g(orders.get((p.name, f.label, en)), 2)))
            L.append("| %s | `%s` | %s | %s |" % (p.name, en, nmax, " | ".join(cells)))
    L.append("")

    # per problem
    for p in problems:
        prs = [r for r in records if r["problem"] == p.name]
        if not prs:
            continue
        L.append("## %s\n" % p.title)
        example = p.build(p.ladder(mode == "quick")[-1], mode == "quick")
        txt = p.setup_text(mode == "quick", example)
        if p.name in meta.get("probes", {}):
            txt += "  " + meta["probes"][p.name]
        L.append(txt + "\n")
        L.append("Ladder: n = %s.  " % ", ".join(str(x) for x in sorted({r["n"] for r in prs}))
                 + p.measure_text + "\n")
        for pp in plot_paths.get(p.name, []):
            rel = os.path.relpath(pp, out_dir)
            L.append("![%s](%s)\n" % (os.path.basename(pp)[:-4], rel))
        # which is cheapest
        L.append("**Which formulation is cheapest for a given accuracy.**\n")
        for en in p.error_names:
            for s in cheapest_sentences(p, records, forms, en):
                L.append("- " + s)
        L.append("")
        for s in notes_sentences(p, records, forms):
            L.append(s + "\n")
        # orders
        L.append("Fitted orders (minus the slope of ln error against ln n):\n")
        L.append("| error | %s |" % " | ".join(f.label for f in forms))
        L.append("|---|%s" % ("---|" * len(forms)))
        for en in p.error_names:
            L.append("| `%s` | %s |" % (en, " | ".join(
                _g(orders.get((p.name, f.label, en)), 2) for f in forms)))
        L.append("")
        # run table
        extra_cols = []
        if p.name.startswith("sod"):
            extra_cols = [("v_star_rel", "v_star / u* - 1"), ("rho_l1_t0", "rho_l1 at t = 0"),
                          ("p_l1_t0", "p_l1 at t = 0"), ("rho_bias_t0", "rho bias at t = 0")]
        if p.name == "sedov":
            extra_cols = [("R_measured", "R peak")]
        if p.name in ("kh", "rt"):
            extra_cols = [("growth_rate_measured", "sigma fit")]
        if p.name in EOS_EXTRA_COLUMNS:
            extra_cols = EOS_EXTRA_COLUMNS[p.name]
        if p.name == "square":
            extra_cols = [("max_speed", "max |v|"), ("shape_l1_t0", "shape_l1 at t = 0")]
        head = ["scheme", "n", "N", "steps", "wall_s", "lib_s"] + list(p.error_names) + [
            c[1] for c in extra_cols]
        L.append("| %s |" % " | ".join(head))
        L.append("|%s" % ("---|" * len(head)))
        for f in forms:
            for r in sorted([r for r in prs if r["scheme"] == f.label], key=lambda r: r["n"]):
                row = [f.label, str(r["n"]), str(r["n_particles"]), str(r["steps"]),
                       _g(r["wall_s"]), _g(r["lib_s"])]
                row += [_g(r["errors"].get(en), 4) for en in p.error_names]
                row += [_g(r["extra"].get(c[0]), 4) for c in extra_cols]
                L.append("| %s |" % " | ".join(row))
        L.append("")
        if p.name == "sedov":
            ex = prs[0]["extra"]
            if ex:
                L.append("Exact shock radius R = %.4f; exact post-shock density %g (the SPH "
                         "peaks above are the binned mass-density maxima).\n"
                         % (ex["R_exact"], ex["peak_density_exact"]))
        if p.name in ("kh", "rt"):
            sig = prs[0]["extra"].get("growth_rate_linear")
            if sig:
                L.append("Linear theory sigma = %.4f.\n" % sig)
    with open(path, "w") as f:
        f.write("\n".join(L) + "\n")
    return path


def _meta(quick, threads, kernel, out, total_s):
    from . import __version__
    from .core import build_info, version_string

    return {
        "mode": "quick" if quick else "full",
        "date": datetime.datetime.now().strftime("%Y-%m-%d %H:%M"),
        "out": out,
        "libdisph": version_string(),
        "build": build_info().replace("|", "/"),
        "repository": "%s (the report code; the library's own hash is in its build string)"
                      % _git_hash(),
        "python package": "disph %s, numpy %s, Python %s" % (
            __version__, np.__version__, platform.python_version()),
        "machine": "%s, %s, %d logical cores" % (platform.platform(), platform.machine(),
                                                  os.cpu_count() or 0),
        "threads": "%d (DISPH_PARAM_NUM_THREADS)" % threads,
        "threads_n": threads,
        "kernel": kernel,
        "total time": "%.0f s" % total_s,
    }


def run_report(quick=False, out="report", threads=1, kernel="cubic", problems=None,
               schemes=None, log=print):
    """Run the report and write every output into ``out``; returns
    {'records', 'csv', 'report', 'plots', 'orders'}."""
    t0 = time.perf_counter()
    os.makedirs(out, exist_ok=True)
    forms = formulations()
    if schemes:
        forms = [f for f in forms if f.label in schemes]
        if not forms:
            raise ValueError("no formulation matches %s" % schemes)
    plist = [PROBLEMS[p] for p in (problems or PROBLEMS)]
    records = []
    probes = {}
    for p in plist:
        records += run_problem(p, forms, quick=quick, threads=threads, kernel=kernel, log=log)
        if p.probe is not None and kernel == "cubic":
            probes[p.name] = p.probe(forms, quick, threads)
            if log:
                log("%-7s %s" % (p.name, probes[p.name]))
    csv_path = os.path.join(out, "work_precision.csv")
    write_csv(records, csv_path)
    orders = fitted_orders(records, plist, forms)
    mode_text = " (quick mode)" if quick else ""
    plots = {}
    for p in plist:
        plots[p.name] = plot_problem(p, records, forms, orders, out, mode_text)
    total = time.perf_counter() - t0
    meta = _meta(quick, threads, kernel, out, total)
    meta["probes"] = probes
    with open(os.path.join(out, "runs.json"), "w") as f:
        json.dump({"meta": meta, "runs": records,
                   "orders": [{"problem": a, "scheme": b, "error_name": c, "order": o}
                              for (a, b, c), o in orders.items()]},
                  f, indent=1, default=float)
    md = write_report_md(os.path.join(out, "REPORT.md"), records, plist, forms, orders, meta, plots)
    if log:
        log("report written to %s (%.0f s): %s, %s, %d PNGs" % (
            out, total, csv_path, md, sum(len(v) for v in plots.values())))
    return {"records": records, "csv": csv_path, "report": md, "plots": plots, "orders": orders}


# ---------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------


def add_arguments(parser):
    """The report's options (used by ``python -m disph report`` and
    ``python -m disph.report``)."""
    parser.add_argument("--quick", action="store_true",
                        help="small ladders (a few minutes; what CI runs)")
    parser.add_argument("--out", default="report", help="output directory (default: report)")
    parser.add_argument("--threads", type=int, default=1,
                        help="OpenMP threads per run (default 1, for fair timings)")
    parser.add_argument("--kernel", default="cubic", help="kernel (default cubic)")
    parser.add_argument("--problems", default=None,
                        help="comma-separated subset of %s" % ",".join(PROBLEMS))
    parser.add_argument("--schemes", default=None,
                        help="comma-separated subset of the formulations (e.g. ssph,disph)")
    return parser


def run_from_args(args):
    problems = args.problems.split(",") if args.problems else None
    if problems:
        bad = [p for p in problems if p not in PROBLEMS]
        if bad:
            print("unknown problem(s) %s; known: %s" % (", ".join(bad), ", ".join(PROBLEMS)),
                  file=sys.stderr)
            return 2
    schemes = args.schemes.split(",") if args.schemes else None

    def log(msg):
        print(msg, flush=True)

    run_report(quick=args.quick, out=args.out, threads=args.threads, kernel=args.kernel,
               problems=problems, schemes=schemes, log=log)
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m disph report",
                                description="work-precision report (error against run time)")
    add_arguments(p)
    return run_from_args(p.parse_args(argv))



# ===========================================================================
# kh_mcnally: the smooth Kelvin-Helmholtz of McNally, Lyra & Passy (2012)
# against the committed Godunov reference (issue 9).  Self-contained block:
# helpers, the measure and the problem's registration in PROBLEMS.
# ===========================================================================

#: the error window: max over these t of |M_SPH / M_ref - 1|
KH_MCNALLY_WINDOW = (0.5, 1.5)
#: the reference resolution (Godunov N = 512, within 5e-4 of Pencil 4096^2)
KH_MCNALLY_REF_N = 512
#: the scene's chosen kernel and parameters (scenes.KH_MCNALLY_DEFAULTS); every
#: formulation of the report runs with them
KH_MCNALLY_REPORT_KERNEL = _scenes.KH_MCNALLY_DEFAULTS["kernel"]
KH_MCNALLY_REPORT_PARAMS = dict(_scenes.KH_MCNALLY_DEFAULTS["params"])


def kh_mcnally_common_density(ctx, threads=1):
    """The SPH mass density sum_j m_j W(r_ij, h_i) (SSPH, cubic spline, no
    grad-h, the library's default neighbour number) of ctx's particles: the
    one density every formulation's M(t) is weighted with (V = m / rho)."""
    from .core import Context

    pos, mass = ctx.get("pos"), ctx.get("mass")
    with Context(scheme="ssph", kernel="cubic", dim=ctx.dim, gradh=False, box=ctx.box,
                 periodic=ctx.periodic, threads=threads, gamma=ctx.get_param("gamma")) as c:
        c.set_particles(pos, None, mass, ctx.get("u"), ctx.get("h"))
        return c.density()["rho"]


def kh_mcnally_sampler(ctx, t):
    """M (McNally et al. 2012, disph.mcnally.mode_amplitude) of ctx's
    particles, weights m / rho with rho from kh_mcnally_common_density."""
    from . import mcnally

    pos, vel = ctx.get("pos"), ctx.get("vel")
    rho = kh_mcnally_common_density(ctx, threads=int(ctx.get_param("num_threads")) or 1)
    return mcnally.mode_amplitude(pos[:, 0], pos[:, 1], vel[:, 1], ctx.get("mass") / rho)


def kh_mcnally_reference(t, n_ref=KH_MCNALLY_REF_N):
    """The reference M at times t (linear interpolation in the committed table)."""
    from . import mcnally

    tr, mr = mcnally.load_reference()[n_ref]
    return np.interp(np.asarray(t, dtype=float), tr, mr)


def kh_mcnally_error(t, M, window=KH_MCNALLY_WINDOW, n_ref=KH_MCNALLY_REF_N):
    """(max over t in window of |M(t) / M_ref(t) - 1|, the t where it is
    reached); NaN if no sample lies in the window or any is not finite."""
    t = np.asarray(t, dtype=float)
    M = np.asarray(M, dtype=float)
    sel = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    if not sel.any() or not np.all(np.isfinite(M[sel])):
        return float("nan"), float("nan")
    rel = np.abs(M[sel] / kh_mcnally_reference(t[sel], n_ref) - 1.0)
    k = int(np.argmax(rel))
    return float(rel[k]), float(t[sel][k])


def kh_mcnally_run(n, scheme="disph", kernel="cubic", gradh=False, params=None, masses="lattice",
                   t_end=1.5, threads=1, dt_out=0.1):
    """Run kh_mcnally at resolution n; M(t) at t = 0, dt_out, ..., t_end.
    Returns a dict (t, M, error, t_error, wall_s, lib_s, steps, ok, message)."""
    sc = _scenes.kh_mcnally(n=n, t_end=t_end, masses=masses, output_dt=dt_out)
    form = Formulation(scheme + ("_gradh" if gradh else ""), scheme, bool(gradh))
    times = (0.0,) + tuple(sc.outputs)
    res = run_scene(sc, form, t_end, threads=threads, kernel=kernel, sample_times=times,
                    sampler=kh_mcnally_sampler, params=params)
    t = [s[0] for s in res.samples]
    M = [s[1] for s in res.samples]
    err, t_err = kh_mcnally_error(t, M) if res.ok else (float("nan"), float("nan"))
    return {"n": n, "scheme": scheme, "kernel": kernel, "gradh": bool(gradh),
            "params": dict(params or {}), "masses": masses, "N": sc.n, "t": t, "M": M,
            "error": err, "t_error": t_err, "wall_s": res.wall_s, "lib_s": res.lib_s,
            "steps": res.steps, "threads": threads, "ok": res.ok, "message": res.message}


def _kh_mcnally_sample_times(scene, quick):
    return (0.0,) + tuple(scene.outputs)


def _kh_mcnally_measure(scene, res, quick, threads):
    t = np.array([s[0] for s in res.samples])
    M = np.array([s[1] for s in res.samples])
    err, t_err = kh_mcnally_error(t, M)
    ref = kh_mcnally_reference(t)
    at = {("M_t%.1f" % x): float(np.interp(x, t, M)) for x in (0.5, 1.0, 1.5) if t[-1] >= x - 1e-9}
    return ({"m_error": err},
            dict(at, t_max_error=t_err, M=[[float(a), float(b), float(c)] for a, b, c in zip(t, M, ref)]))


def _kh_mcnally_text(quick, sc):
    m = sc.metadata
    tr = kh_mcnally_reference([0.5, 1.0, 1.5])
    return (
        "The smooth, well-posed Kelvin-Helmholtz test of McNally, Lyra & Passy (2012) "
        "(`disph.scenes.kh_mcnally`): periodic unit box, gamma = 5/3, P = %g, the smooth "
        "density (1 / 2) and shear (+-%g) profiles of `disph.mcnally.initial_conditions` "
        "(L = %g), seed v_y = %g sin(4 pi x), on a uniform n x n lattice with masses "
        "m = rho(y) / n^2; kernel **%s** and %s for every formulation (the scene's "
        "chosen defaults, `disph.scenes.KH_MCNALLY_DEFAULTS`).  The "
        "reference is the committed Godunov M(t) at N = %d (report/reference/kh_mcnally; "
        "M = %.4g, %.4g, %.4g at t = 0.5, 1, 1.5)."
        % (m["pressure"], m["velocity"], m["smoothing_length"], m["seed_amplitude"],
           KH_MCNALLY_REPORT_KERNEL, ", ".join("%s = %g" % kv for kv in
                                               sorted(KH_MCNALLY_REPORT_PARAMS.items())),
           KH_MCNALLY_REF_N, tr[0], tr[1], tr[2]))


KH_MCNALLY_MEASURE_TEXT = (
    "`m_error`: max over t = 0.5, 0.6, ..., 1.5 of |M(t) / M_ref(t) - 1|, M the McNally "
    "et al. (2012) amplitude of the seeded mode (`disph.mcnally.mode_amplitude`) with weights "
    "m / rho, rho the SSPH mass density (cubic spline, no grad-h) recomputed from every "
    "formulation's particles, so the ruler is the same for all.")


PROBLEMS["kh_mcnally"] = Problem(
    name="kh_mcnally", title="Kelvin-Helmholtz, smooth (McNally et al. 2012), 2D",
    error_names=("m_error",),
    error_labels={"m_error": "max relative M(t) error, 0.5 <= t <= 1.5"},
    ladder_full=(32, 64, 128), ladder_quick=(32, 48),
    build=lambda n, q: _scenes.kh_mcnally(n=n),
    t_end=lambda sc, q: sc.t_end,
    measure=_kh_mcnally_measure, resolution=lambda sc: int(sc.metadata["n"]),
    setup_text=_kh_mcnally_text, measure_text=KH_MCNALLY_MEASURE_TEXT,
    sample_times=_kh_mcnally_sample_times, sampler=kh_mcnally_sampler,
    params=dict(KH_MCNALLY_REPORT_PARAMS), kernel=KH_MCNALLY_REPORT_KERNEL)


if __name__ == "__main__":
    sys.exit(main())
