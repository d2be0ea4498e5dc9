"""Stability suite: every formulation on the problems that break SPH codes.

    python -m disph stability [--quick] [--out DIR] [--cases PATTERNS] [--forms LABELS]

Each case is run with each formulation (``ssph``, ``disph``, ``gdisph``
without grad-h terms; in full mode also the ``*_gradh`` variants) and must
either complete -- no NaN, u > 0, with its energy and momentum drift and,
where an exact answer exists, its error against it -- or stop with the
library's error naming the particle and the cause.  A run the library stops
is retried with each setting that might save it (grad-h terms, the Cullen &
Dehnen viscosity switch, zeta = 0.5 < 1 for DISPH), so the report can say
what a formulation needs to survive; Sedov runs with individual time steps
with and without the limiter.  ``--markdown-only`` re-writes STABILITY.md
from an earlier run's stability.json.  Written to DIR (default ``stability``):

* ``stability.csv`` -- one row per run, the columns of :data:`COLUMNS`;
* ``stability_<family>.png`` -- one figure per case family (profiles against
  the exact solutions per formulation) and ``stability_summary.png`` (heat
  map: completed / failed per case and formulation);
* ``stability.json`` -- every run with the case's extra diagnostics;
* ``STABILITY.md`` -- the section for report/REPORT.md: the case x
  formulation table, the errors, drifts and wall times, the failures with
  their messages and what rescued them.

Conventions
-----------
n
    the number of particles of the run (all particles, walls included).
energy_error
    (E(t) - E(0)) / |E(0)| with E = E_kin + E_therm + E_pot,ext from
    ``disph_get_stat``, the raw drift: energy that clipped kicks (U_FLOOR or
    the u/2 clip) added is part of it and is listed separately in the json
    and the markdown (``e_clipped``).
momentum_error
    |P(t) - P(0)| / max(sum m |v| at 0, at t): the momentum drift over the
    momentum present.  Fixed wall particles absorb momentum: not conserved
    there by construction.
L1 errors
    ``rho_l1`` = sum_i |rho_i - rho_exact(x_i)| m_i / rho_i over the stated
    region (the integral of |rho - rho_exact| over x, per unit area in 2D/3D
    where stated), with the formulation's own density; ``*_rel_l1`` the
    volume-weighted mean of |f / f_exact - 1|.
"""
from __future__ import annotations

import argparse
import csv
import fnmatch
import json
import math
import os
import re
import time
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from . import errors as _err
from . import kernels as _kernels
from . import scenes as _scenes
from . import sedov as _sedov
from .analysis import blob_surviving_fraction, kh_mode_amplitude, mass_density, square_shape
from .exact import RiemannSolver, sod_tube_solution
from .scenes import Scene

#: the CSV columns (a contract: other tools read them; never rename)
COLUMNS = ("case", "scheme", "settings", "n", "completed", "t_reached", "nan_count", "min_u",
           "energy_error", "momentum_error", "error_name", "error", "wall_s", "message")


# ---------------------------------------------------------------------------
# Formulations
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Form:
    label: str      # the CSV "scheme" column
    scheme: str     # the library's scheme
    gradh: bool
    params: tuple = ()   # extra library parameters ((name, value), ...)


FORMS_QUICK = (Form("ssph", "ssph", False), Form("disph", "disph", False),
               Form("gdisph", "gdisph", False))
FORMS_FULL = FORMS_QUICK + (Form("ssph_gradh", "ssph", True), Form("disph_gradh", "disph", True),
                            Form("gdisph_gradh", "gdisph", True))
ALL_FORMS = {f.label: f for f in FORMS_FULL}


def forms_for(quick):
    return FORMS_QUICK if quick else FORMS_FULL


# ---------------------------------------------------------------------------
# Cases
# ---------------------------------------------------------------------------


@dataclass
class Setup:
    """A built case: the scene, how long to run it, events during the run."""

    scene: Scene
    t_end: float
    events: tuple = ()          # ((t, fn(ctx, store)), ...) called when the run reaches t
    params: dict = field(default_factory=dict)   # library parameters every run gets
    meta: dict = field(default_factory=dict)     # what measure() and the plots need
    describe: str = ""


@dataclass
class Measure:
    error_name: str = ""
    error: float = float("nan")
    extras: dict = field(default_factory=dict)
    profile: dict = field(default_factory=dict)   # arrays for the plots (not written to CSV)


@dataclass
class Case:
    name: str
    family: str
    build: Callable                 # quick -> Setup
    measure: Optional[Callable] = None   # (setup, state, store, ref) -> Measure
    variants: Callable = None       # quick -> tuple of settings dicts (default ({},))
    reference: Optional[Callable] = None  # quick -> Setup whose run (same form) ref compares to
    expect_failure: bool = False    # degenerate input: a clear error is the right answer
    rescue: bool = True             # retry a failed run with the rescue settings

    def settings_list(self, quick):
        return tuple(self.variants(quick)) if self.variants else ({},)


# ---- helpers ------------------------------------------------------------------


def _vec(n):
    return np.zeros((n, 3))


def _h1d(dx, ngb=4.0):
    return _kernels.h_guess(1.0 / np.asarray(dx, dtype=float), 1, ngb)


def _wave_extent(rs):
    w = rs.wave_speeds()
    s = [w["left_head"], w["left_tail"], w["contact"], w["right_tail"], w["right_head"]]
    return min(s), max(s)


def two_state_tube(left, right, gamma, t_end, n, spacing="mass", lengths=None, min_len=0.5,
                   margin=0.15, name="tube"):
    """A periodic 1D tube with the state ``left`` = (rho, v, p) on [-l_L, 0)
    and ``right`` on [0, l_R): the Riemann problem (left | right) at x = 0
    and, where the box wraps, the problem (right | left) at x = l_R = -l_L.
    Both are solved exactly (each valid until its waves meet the other's):
    the lengths are chosen (unless given) so that the fans of the two stay
    2 * margin apart up to t_end.  This handles velocity jumps, which a
    mirror-image tube (scenes.sod_1d) cannot: its mirror interface would
    reverse the velocity.  spacing: 'mass' (equal masses, n particles per
    unit length in the left state) or 'spacing' (equal spacing 1/n)."""
    rho_l, v_l, p_l = (float(a) for a in left)
    rho_r, v_r, p_r = (float(a) for a in right)
    prim = RiemannSolver(rho_l, p_l, v_l, rho_r, p_r, v_r, gamma)
    sec = RiemannSolver(rho_r, p_r, v_r, rho_l, p_l, v_l, gamma)
    a1, b1 = _wave_extent(prim)
    a2, b2 = _wave_extent(sec)
    if lengths is None:
        l_r = max(min_len, (b1 - a2) * t_end + 2 * margin)
        l_l = max(min_len, (b2 - a1) * t_end + 2 * margin)
    else:
        l_l, l_r = (float(a) for a in lengths)
    # given lengths are kept (to rounding of the particle counts); computed ones
    # are only lower bounds
    count = ((lambda x: max(1, int(round(x)))) if lengths is not None
             else (lambda x: max(4, int(math.ceil(x - 1e-9)))))
    if spacing == "mass":
        n_l = count(l_l * n)
        dx_l = 1.0 / n
        l_l = n_l * dx_l
        m = rho_l * dx_l
        n_r = count(rho_r * l_r / m)
        dx_r = m / rho_r
        l_r = n_r * dx_r
        mass = np.full(n_l + n_r, m)
    elif spacing == "spacing":
        n_l = count(l_l * n)
        n_r = count(l_r * n)
        dx_l = dx_r = 1.0 / n
        l_l, l_r = n_l * dx_l, n_r * dx_r
        mass = np.concatenate([np.full(n_l, rho_l * dx_l), np.full(n_r, rho_r * dx_r)])
    else:
        raise ValueError("spacing must be 'mass' or 'spacing'")
    x = np.concatenate([-l_l + (np.arange(n_l) + 0.5) * dx_l, (np.arange(n_r) + 0.5) * dx_r])
    N = x.size
    pos = _vec(N)
    pos[:, 0] = x
    vel = _vec(N)
    vel[:n_l, 0] = v_l
    vel[n_l:, 0] = v_r
    rho = np.concatenate([np.full(n_l, rho_l), np.full(n_r, rho_r)])
    p = np.concatenate([np.full(n_l, p_l), np.full(n_r, p_r)])
    u = p / ((gamma - 1.0) * rho)
    h = _h1d(mass / rho)
    lo = 0.5 * ((-l_l + b2 * t_end) + a1 * t_end)
    hi = 0.5 * (b1 * t_end + (l_r + a2 * t_end))
    meta = dict(kind="tube", left=(rho_l, v_l, p_l), right=(rho_r, v_r, p_r), gamma=gamma,
                l_left=l_l, l_right=l_r, window=(lo, hi), spacing=spacing, n_left=n_l,
                n_right=n_r, dx_left=dx_l, dx_right=dx_r)
    scene = Scene(name=name, dim=1, pos=pos, vel=vel, mass=mass, u=u, h=h,
                  params={"gamma": gamma}, t_end=t_end,
                  box=(np.array([-l_l, 0.0, 0.0]), np.array([l_r, 1.0, 1.0])),
                  periodic=(True, False, False), metadata=meta, rho0=rho)
    return scene


def tube_exact(x, t, meta):
    """(rho, v, p) of a two_state_tube at positions x (in [-l_L, l_R)) and time t."""
    x = np.asarray(x, dtype=float)
    g = meta["gamma"]
    (rl, vl, pl), (rr, vr, pr) = meta["left"], meta["right"]
    prim = RiemannSolver(rl, pl, vl, rr, pr, vr, g)
    sec = RiemannSolver(rr, pr, vr, rl, pl, vl, g)
    lo, hi = meta["window"]
    L = meta["l_left"] + meta["l_right"]
    xw = meta["l_left"] - np.mod(meta["l_left"] - x, L)  # wrap into [-l_L, l_R)
    xw = np.where(xw < -meta["l_left"], xw + L, xw)
    rho, v, p = (np.empty_like(xw) for _ in range(3))
    inw = (xw >= lo) & (xw < hi)
    r1 = prim.sample(xw[inw], t, 0.0)
    for arr, val in zip((rho, v, p), r1):
        arr[inw] = val
    out = ~inw
    x2 = np.where(xw >= hi, xw - meta["l_right"], xw + meta["l_left"])[out]
    r2 = sec.sample(x2, t, 0.0)
    for arr, val in zip((rho, v, p), r2):
        arr[out] = val
    return rho, v, p


def l1_integral(value, exact, volume, select=None):
    value, exact, volume = (np.asarray(a, dtype=float) for a in (value, exact, volume))
    if select is None:
        select = np.ones(value.shape, dtype=bool)
    return float(np.sum(np.abs(value - exact)[select] * volume[select]))


def rel_l1(value, exact, volume, select=None):
    value, exact, volume = (np.asarray(a, dtype=float) for a in (value, exact, volume))
    if select is None:
        select = np.ones(value.shape, dtype=bool)
    v = volume[select]
    if v.size == 0 or not np.sum(v) > 0:
        return float("nan")
    return float(np.sum(np.abs(value[select] / exact[select] - 1.0) * v) / np.sum(v))


def _volume(state, mask=None):
    with np.errstate(divide="ignore", invalid="ignore"):
        return state["mass"] / state["rho"]


# ---- Toro tests and LeBlanc ------------------------------------------------

#: Toro (2009) table 4.1 / section 4.3.3: (rho, v, p) left, right, t_end; gamma 1.4
TORO = {
    1: ((1.0, 0.75, 1.0), (0.125, 0.0, 0.1), 0.2),
    2: ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4), 0.15),
    3: ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), 0.012),
    4: ((1.0, 0.0, 0.01), (1.0, 0.0, 100.0), 0.035),
    5: ((5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950), 0.035),
}
TORO_N = {True: 200, False: 400}


def _toro_build(k, spacing="mass"):
    def build(quick):
        left, right, t = TORO[k]
        sc = two_state_tube(left, right, 1.4, t, TORO_N[quick], spacing=spacing,
                            name="toro%d" % k)
        m = sc.metadata
        return Setup(sc, t, meta=m, describe=(
            "Toro test %d, (rho, v, p) = %s | %s, gamma 1.4, t = %g; periodic tube [%.3f, %.3f) "
            "with the interface at 0 (and the reverse problem where it wraps), %s, %d particles "
            "per unit length in the left state" % (
                k, left, right, t, -m["l_left"], m["l_right"],
                "equal masses" if spacing == "mass" else "equal spacing", TORO_N[quick])))
    return build


def _tube_measure(setup, state, store, ref):
    m = setup.meta
    t = state["t"]
    x = state["pos"][:, 0]
    rho_e, v_e, p_e = tube_exact(x, t, m)
    vol = _volume(state)
    lo, hi = m["window"]
    win = (x >= lo) & (x < hi)
    err = l1_integral(state["rho"], rho_e, vol, win)
    extras = {"rho_l1_whole_tube": l1_integral(state["rho"], rho_e, vol),
              "p_l1": l1_integral(state["p"], p_e, vol, win),
              "v_l1": l1_integral(state["vel"][:, 0], v_e, vol, win),
              "window": [lo, hi]}
    prof = {"x": x, "rho": state["rho"], "u": state["u"], "v": state["vel"][:, 0], "p": state["p"]}
    return Measure("rho_l1", err, extras, prof)


LEBLANC_N = {("mass", True): 250, ("mass", False): 500, ("spacing", True): 50,
             ("spacing", False): 100}


def _leblanc_build(spacing):
    def build(quick):
        g = 5.0 / 3.0
        n = LEBLANC_N[(spacing, quick)]
        # [0, 9] with x0 = 3 and a reflecting wall at 0, by symmetry: the left state
        # fills [-6, 0) (its middle -3 is the wall), the right state [0, 12) (its middle
        # 6 the far end, which the shock does not reach)
        sc = two_state_tube((1.0, 0.0, (g - 1) * 1e-1), (1e-3, 0.0, (g - 1) * 1e-10), g, 6.0, n,
                            spacing=spacing, lengths=(6.0, 12.0), name="leblanc")
        return Setup(sc, 6.0, meta=sc.metadata, describe=(
            "LeBlanc: rho 1, P = (g-1) 0.1 | rho 1e-3, P = (g-1) 1e-10, gamma 5/3, t = 6, the box "
            "[0, 9] with x0 = 3 and a reflecting wall at x = 0 realised by symmetry as the "
            "periodic tube [-6, 12) (left state on [-6, 0), mirror at -3 and 6); %s, n = %d "
            "per unit length%s; the error is over one copy of [0, 9]" % (
                "equal masses" if spacing == "mass" else "equal spacing", n,
                " in the left state (%d particles in the right state)" % sc.metadata["n_right"]
                if spacing == "mass" else "")))
    return build


# ---- Noh ----------------------------------------------------------------------

NOH_N = {(2, True): 24, (2, False): 48, (3, True): 10, (3, False): 14}
NOH_T = 0.6


def noh_scene(dim, n, t_end=NOH_T, R0=1.0, p0=1e-6, gamma=5.0 / 3.0):
    """Noh (1987) implosion: a disc (2D) / ball (3D) of radius R0 = 1 cut from
    a lattice of spacing 1/n, rho = 1, P = p0, v = -r_hat, open box (the cold
    inflow at the edge moves ballistically, so the exact solution holds for
    r < R0 - t).  Shock at r = t/3; inside rho = 4^D, u = 1/2, v = 0;
    outside rho = (1 + t/r)^(D-1), v = -r_hat."""
    counts = (2 * n,) * dim
    pos = _scenes.lattice((-R0,) * dim, (R0,) * dim, counts)
    r = np.linalg.norm(pos, axis=1)
    pos = pos[r < R0]
    r = r[r < R0]
    N = pos.shape[0]
    dx = 1.0 / n
    m = dx ** dim
    vel = -pos / r[:, None]
    u = np.full(N, p0 / ((gamma - 1.0)))
    h = np.full(N, _kernels.h_guess(1.0 / m, dim, _scenes.DEFAULT_NGB["cubic"][dim - 1]))
    meta = dict(kind="noh", dim=dim, R0=R0, p0=p0, gamma=gamma, u0=float(u[0]),
                rho_post=((gamma + 1) / (gamma - 1)) ** dim)
    lo, hi = np.full(3, -2 * R0), np.full(3, 2 * R0)
    return Scene(name="noh%dd" % dim, dim=dim, pos=pos, vel=vel, mass=np.full(N, m), u=u, h=h,
                 params={"gamma": gamma}, t_end=t_end, box=(lo, hi), periodic=(False,) * 3,
                 metadata=meta, rho0=np.ones(N))


def noh_exact(r, t, meta):
    d, g = meta["dim"], meta["gamma"]
    r = np.asarray(r, dtype=float)
    shocked = r < t / 3.0
    with np.errstate(divide="ignore"):
        comp = (1.0 + t / np.maximum(r, 1e-300)) ** (d - 1)
    rho = np.where(shocked, meta["rho_post"], comp)
    u = np.where(shocked, 0.5, meta["u0"] * comp ** (g - 1.0))
    return rho, u


def _noh_build(dim):
    def build(quick):
        n = NOH_N[(dim, quick)]
        sc = noh_scene(dim, n)
        return Setup(sc, NOH_T, meta=sc.metadata, describe=(
            "Noh %dD: a %s of radius 1 cut from a lattice of spacing 1/%d (%d particles), rho 1, "
            "P = 1e-6, v = -r_hat, gamma 5/3, open box, t = %g (shock at r = t/3 = %.2f, cold "
            "edge at r = %.2f); exact: rho = %d, u = 1/2 for r < t/3, rho = (1 + t/r)^%d outside"
            % (dim, "disc" if dim == 2 else "ball", n, sc.n, NOH_T, NOH_T / 3, 1 - NOH_T,
               4 ** dim, dim - 1)))
    return build


def _noh_variants(quick):
    # constant alpha = 1 heats the converging inflow; the Cullen & Dehnen switch
    # keeps alpha low where the flow converges smoothly
    return ({}, {"av_switch": 2})


def _noh_measure(setup, state, store, ref):
    m = setup.meta
    t = state["t"]
    r = np.linalg.norm(state["pos"], axis=1)
    rho_e, u_e = noh_exact(r, t, m)
    vol = _volume(state)
    sel = r < m["R0"] - t - 0.1
    err = rel_l1(state["rho"], rho_e, vol, sel)
    rs = t / 3.0
    centre = r < rs / 4.0
    if centre.sum() < 8:
        centre = r <= np.sort(r)[7]
    plateau = (r > rs / 3.0) & (r < 0.75 * rs)
    r_edge = m["R0"] - t  # the cold inflow's ballistic edge
    pre = (r > rs + 0.5 * (r_edge - rs)) & (r < r_edge - 0.02)  # the outer half of the inflow
    extras = {
        "rho_centre": float(np.mean(state["rho"][centre])),
        "u_centre": float(np.mean(state["u"][centre])),
        "rho_plateau": float(np.mean(state["rho"][plateau])) if plateau.any() else float("nan"),
        "u_plateau": float(np.mean(state["u"][plateau])) if plateau.any() else float("nan"),
        "preheat": (float(np.median(state["u"][pre] / u_e[pre])) if pre.any() else float("nan")),
        "rho_post_exact": m["rho_post"],
    }
    bins = np.linspace(0, m["R0"] - t, 41)
    idx = np.digitize(r, bins) - 1
    prof = {"r": r, "rho": state["rho"], "u": state["u"]}
    del idx
    return Measure("rho_rel_l1", err, extras, prof)


# ---- Sedov ----------------------------------------------------------------------

SEDOV_N = {True: 16, False: 24}
SEDOV_T = 0.05
SEDOV_CONTRASTS = (1e6, 1e10, 1e14)


def _sedov_build(contrast):
    def build(quick):
        n = SEDOV_N[quick]
        probe = _scenes.sedov_taylor(n=n, t_end=SEDOV_T)
        m = probe.mass[0]
        u_hot = probe.metadata["energy"] / (m * probe.metadata["n_injected"])
        u_bg = u_hot / contrast
        sc = _scenes.sedov_taylor(n=n, t_end=SEDOV_T, u_background=u_bg)
        meta = dict(sc.metadata, kind="sedov", contrast=contrast, u_hot=u_hot)
        return Setup(sc, SEDOV_T, meta=meta, describe=(
            "Sedov-Taylor (disph.scenes.sedov_taylor, %d^3 lattice, E = 1 in the %d central "
            "particles with kernel weights over 48 neighbours, their mean u = %.4g), background "
            "u = %.3g (contrast %.0e), t = %g; exact: disph.sedov" % (
                n, sc.metadata["n_injected"], u_hot, u_bg, contrast, SEDOV_T)))
    return build


def _sedov_variants(quick):
    return ({"timesteps": 0}, {"timesteps": 1}, {"timesteps": 1, "timestep_limiter": 0})


def _radial_bins(r, f, r_max, nb=40):
    edges = np.linspace(0, r_max, nb + 1)
    idx = np.digitize(r, edges) - 1
    ok = (idx >= 0) & (idx < nb) & np.isfinite(f)
    s = np.bincount(idx[ok], weights=f[ok], minlength=nb)
    c = np.bincount(idx[ok], minlength=nb)
    with np.errstate(invalid="ignore", divide="ignore"):
        return 0.5 * (edges[1:] + edges[:-1]), np.where(c > 0, s / np.maximum(c, 1), np.nan)


def _sedov_measure(setup, state, store, ref):
    m = setup.meta
    t = state["t"]
    sol = _sedov.SedovSolution(t, E=m["energy"], rho=m["rho"], gamma=m["gamma"])
    pos = state["pos"]
    r = np.linalg.norm(pos, axis=1)
    rho_ex = sol(r)[0]
    sel = r < 1.5 * sol.R
    vol = _volume(state)
    with np.errstate(invalid="ignore"):
        v = np.sum(vol[sel])
        err = float(np.sum(np.abs(state["rho"] - rho_ex)[sel] * vol[sel]) / v)
    # where the mass went, independently of the formulation's density estimate
    # (DISPH's q/u): the standard SPH sum m W of the final particles, one estimator for all
    try:
        rho_m = mass_density(setup.scene, pos, state["u"], state["h"])
        with np.errstate(invalid="ignore"):
            vm = setup.scene.mass / rho_m
            mass_l1 = float(np.sum(np.abs(rho_m - rho_ex)[sel] * vm[sel]) / np.sum(vm[sel]))
    except _err.DisphError:
        mass_l1 = float("nan")
    rc, prof_rho = _radial_bins(r, state["rho"], 1.5 * sol.R)
    prof_mass = _radial_bins(r, rho_m, 1.5 * sol.R)[1] if np.all(np.isfinite(mass_l1)) else None
    k = int(np.nanargmax(prof_rho)) if np.any(np.isfinite(prof_rho)) else 0
    extras = {"R_exact": sol.R, "R_peak": float(rc[k]), "rho_mass_l1_mean": mass_l1,
              "shock_radius_error": float(abs(rc[k] - sol.R) / sol.R),
              "peak_density": float(prof_rho[k]) if np.isfinite(prof_rho[k]) else float("nan")}
    return Measure("rho_l1_mean", err, extras, {"r": rc, "rho": prof_rho, "rho_mass": prof_mass,
                                                "R": sol.R})


# ---- hydrostatic squares -------------------------------------------------------

SQUARE_N = {(10, True): 16, (100, True): 8, (1000, True): 4,
            (10, False): 32, (100, False): 16, (1000, False): 8}
SQUARE_T = {True: 0.5, False: 0.5}


def _square_build(contrast):
    def build(quick):
        n = SQUARE_N[(contrast, quick)]
        sc = _scenes.hydrostatic_square(n=n, rho_in=float(contrast), t_end=SQUARE_T[quick])
        meta = dict(sc.metadata, kind="square")
        return Setup(sc, SQUARE_T[quick], meta=meta, describe=(
            "pressure-equilibrium square (disph.scenes.hydrostatic_square): density %.4g in 1, "
            "P = 2.5, n = %d (outer spacing 1/%d, %d particles), t = %g (%.2g sound-crossing "
            "times of the square); exact: the initial state" % (
                sc.metadata["rho_in"], n, n, sc.n, SQUARE_T[quick],
                SQUARE_T[quick] / sc.metadata["sound_crossing_time"])))
    return build


def _square_measure(setup, state, store, ref):
    m = setup.meta
    vol = _volume(state)
    P0 = m["pressure"]
    err = rel_l1(state["p"], np.full(state["p"].shape, P0), vol)
    lo, hi = m["inner_index"]
    speed = np.linalg.norm(state["vel"][:, :2], axis=1)
    extras = {"v_max": float(np.max(speed)), "p_max_rel": float(np.max(np.abs(state["p"] / P0 - 1))),
              "v_rms": float(np.sqrt(np.sum(speed ** 2 * vol) / np.sum(vol)))}
    try:
        sh = square_shape(state["pos"][lo:hi])
        extras["corner_ratio"] = sh["corner_ratio"]
        extras["squareness"] = sh["squareness"]
    except Exception:  # noqa: BLE001 -- a shape diagnostic must not hide the run's result
        pass
    prof = {"pos": state["pos"][:, :2], "p": state["p"], "inner": (lo, hi)}
    return Measure("p_rel_l1", err, extras, prof)


# ---- Kelvin-Helmholtz -------------------------------------------------------------

KH_N = {(8, True): 32, (100, True): 8, (8, False): 48, (100, False): 12}
KH_T_QUICK = 1.0


def _kh_build(contrast):
    def build(quick):
        n = KH_N[(contrast, quick)]
        probe = _scenes.kelvin_helmholtz(n=n, contrast=float(contrast), t_end=1.0)
        sig = probe.metadata["growth_rate"]
        t_end = 3.0 / sig
        if quick:
            t_end = min(t_end, KH_T_QUICK)
        sc = _scenes.kelvin_helmholtz(n=n, contrast=float(contrast), t_end=t_end)
        dt = 0.1 / sig
        times = tuple(float(t) for t in np.arange(dt, t_end + 1e-9, dt))
        events = tuple((t, _kh_sample) for t in times)
        meta = dict(sc.metadata, kind="kh", sigma=sig)
        return Setup(sc, t_end, events=events, meta=meta, describe=(
            "Kelvin-Helmholtz (disph.scenes.kelvin_helmholtz), contrast %.4g, n = %d (%d "
            "particles), linear growth rate sigma = %.3f, t = %.3g (%s)" % (
                sc.metadata["rho2"], n, sc.n, sig, t_end,
                "to 3/sigma: growth rate fitted over [1/sigma, 3/sigma]" if t_end >= 2.999 / sig
                else "short: the fit window [1/sigma, 3/sigma] is not reached, no error")))
    return build


def _kh_sample(ctx, store):
    mass = ctx.get("mass")
    store.setdefault("kh", []).append(
        (float(ctx.stat("time")), kh_mode_amplitude(ctx.get("pos"), ctx.get("vel"), mass,
                                                    ctx.get("rho"))))


def _kh_measure(setup, state, store, ref):
    m = setup.meta
    sig = m["sigma"]
    samples = store.get("kh", [])
    t = np.array([s[0] for s in samples])
    a = np.array([s[1] for s in samples])
    lo, hi = 1.0 / sig, 3.0 / sig
    extras = {"growth_rate_linear": sig}
    name, err = "", float("nan")
    if t.size and t.max() >= hi * (1 - 1e-6):
        sel = (t >= lo * (1 - 1e-6)) & (t <= hi * (1 + 1e-6)) & (a > 0)
        if sel.sum() >= 2:
            rate = float(np.polyfit(t[sel], np.log(a[sel]), 1)[0])
            extras["growth_rate_fit"] = rate
            name, err = "growth_rate", abs(rate - sig) / sig
    if a.size:
        extras["amplitude_end"] = float(a[-1])
    return Measure(name, err, extras, {"t": t, "amp": a, "sigma": sig})


# ---- cold streams ---------------------------------------------------------------

STREAM_N = {True: 200, False: 400}
STREAM_T = 0.6


def stream_scene(mach, n, wall=False, gamma=5.0 / 3.0, L=1.0):
    """Cold streams at speed 1 and Mach `mach` (rho 1, u = 1/(M^2 g (g-1))),
    1D, open box: 'mirror' = two opposing streams on [-L, 0) and [0, L) (the
    symmetric collision, a reflecting wall at 0 by symmetry); 'wall' = the
    left stream onto fixed wall particles (DISPH_FLAG_FIXED) on [0, 0.1)
    continuing its lattice, with the stream's rho and u.  Exact: the Riemann
    problem (1, +1, P | 1, -1, P): two shocks at +-t (g-1)/2."""
    dx = 1.0 / n
    u0 = 1.0 / (mach * mach * gamma * (gamma - 1.0))
    if wall:
        nw = int(round(0.1 / dx))
        x = -L + (np.arange(int(round(L / dx)) + nw) + 0.5) * dx
        v = np.where(x < 0, 1.0, 0.0)
        flags = (x > 0).astype(np.int32)
    else:
        x = -L + (np.arange(int(round(2 * L / dx))) + 0.5) * dx
        v = np.where(x < 0, 1.0, -1.0)
        flags = None
    N = x.size
    pos = _vec(N)
    pos[:, 0] = x
    vel = _vec(N)
    vel[:, 0] = v
    meta = dict(kind="stream", mach=mach, gamma=gamma, u0=u0, L=L, wall=wall,
                p0=(gamma - 1.0) * u0)
    return Scene(name="stream", dim=1, pos=pos, vel=vel, mass=np.full(N, dx), u=np.full(N, u0),
                 h=np.full(N, float(_h1d(dx))), params={"gamma": gamma}, t_end=STREAM_T,
                 box=(np.array([-2 * L, 0.0, 0.0]), np.array([2 * L, 1.0, 1.0])),
                 periodic=(False,) * 3, flags=flags, metadata=meta, rho0=np.ones(N))


def _stream_build(mach, wall):
    def build(quick):
        n = STREAM_N[quick]
        sc = stream_scene(mach, n, wall=wall)
        return Setup(sc, STREAM_T, meta=sc.metadata, describe=(
            "cold stream, speed 1 at Mach %g (u = %.3g), 1D, open box, spacing 1/%d, %s, t = %g "
            "(shock at %.2f); exact: the symmetric collision (1, +1, P | 1, -1, P)" % (
                mach, sc.metadata["u0"], n,
                "onto %d fixed wall particles on [0, 0.1)" % int(sc.flags.sum()) if wall
                else "two opposing streams (the mirror)", STREAM_T, STREAM_T / 3)))
    return build


def _stream_measure(setup, state, store, ref):
    m = setup.meta
    t = state["t"]
    x = state["pos"][:, 0]
    rs = RiemannSolver(1.0, m["p0"], 1.0, 1.0, m["p0"], -1.0, m["gamma"])
    rho_e, v_e, p_e = rs.sample(x, t, 0.0)
    vol = _volume(state)
    reach = m["L"] - t - 0.1  # the ballistic cold edges are at +-(L - t)
    sel = (np.abs(x) < reach)
    if m["wall"]:
        sel &= state["flags"] == 0
    err = l1_integral(state["rho"], rho_e, vol, sel)
    shocked = (np.abs(x) < 0.5 * t / 3.0) & (state["flags"] == 0)
    extras = {"rho_shocked": float(np.mean(state["rho"][shocked])) if shocked.any() else float("nan"),
              "rho_shocked_exact": float(rs.star.rho_l),
              "u_shocked": float(np.mean(state["u"][shocked])) if shocked.any() else float("nan"),
              "u_shocked_exact": float(rs.star.p / ((m["gamma"] - 1) * rs.star.rho_l)),
              "window": [-reach, 0.0 if m["wall"] else reach]}
    prof = {"x": x, "rho": state["rho"], "u": state["u"], "v": state["vel"][:, 0],
            "wall": state["flags"] != 0}
    return Measure("rho_l1", err, extras, prof)


# ---- the slab whose u drops by 1e-12 --------------------------------------------

SLAB_N = {True: 200, False: 400}
SLAB_DROP = 1e-12
SLAB_T_DROP = 0.05


def _slab_build(quick):
    n = SLAB_N[quick]
    g = 5.0 / 3.0
    dx = 1.0 / n
    x = -1.0 + (np.arange(2 * n) + 0.5) * dx
    N = x.size
    pos = _vec(N)
    pos[:, 0] = x
    u0 = 1.0 / (g - 1.0)
    slab = np.abs(x) < 0.25
    rs = RiemannSolver(1.0, SLAB_DROP, 0.0, 1.0, 1.0, 0.0, g)
    a, b = _wave_extent(rs)
    # until the shocks from the two edges meet in the slab, or the rarefactions in the
    # ambient gas (across the periodic boundary), with a margin
    dt_valid = 0.6 * min(0.25 / abs(a), 0.75 / abs(b))
    t_end = SLAB_T_DROP + dt_valid
    meta = dict(kind="slab", gamma=g, drop=SLAB_DROP, t_drop=SLAB_T_DROP, slab=slab,
                rho_l=1.0, p_l=SLAB_DROP, rho_r=1.0, p_r=1.0, centre=0.0, half_width=0.25)
    sc = Scene(name="slab", dim=1, pos=pos, vel=_vec(N), mass=np.full(N, dx), u=np.full(N, u0),
               h=np.full(N, float(_h1d(dx))), params={"gamma": g}, t_end=t_end,
               box=(np.array([-1.0, 0.0, 0.0]), np.array([1.0, 1.0, 1.0])),
               periodic=(True, False, False), metadata=meta, rho0=np.ones(N))

    def drop(ctx, store):
        u = ctx.get("u")
        u[slab] *= SLAB_DROP
        ctx.set_field("u", u)
        store["dropped_at"] = float(ctx.stat("time"))
        store["rebase"] = True  # drifts are measured from the state just after the drop

    return Setup(sc, t_end, events=((SLAB_T_DROP, drop),), meta=meta, describe=(
        "uniform periodic gas (rho 1, P 1, gamma 5/3, 1D, spacing 1/%d); at t = %g the slab "
        "|x| < 0.25 has its u multiplied by %g with set_field('u'); run to t = %.4g (until %.0f%% "
        "of the time the exact two-interface solution holds); exact: the Riemann problems "
        "(1, 0, 1e-12 | 1, 0, 1) at |x| = 0.25; the drifts are measured from the state just "
        "after the drop" % (n, SLAB_T_DROP, SLAB_DROP, t_end, 60)))


def _slab_measure(setup, state, store, ref):
    m = setup.meta
    t = state["t"] - m["t_drop"]
    x = state["pos"][:, 0]
    rho_e, v_e, p_e = sod_tube_solution(x, t, m)
    vol = _volume(state)
    err = l1_integral(state["rho"], rho_e, vol)
    inner = np.abs(x) < 0.1
    extras = {"rho_max": float(np.nanmax(state["rho"])), "rho_max_exact": float(np.max(rho_e)),
              "p_l1": l1_integral(state["p"], p_e, vol),
              "rho_slab_centre": float(np.mean(state["rho"][inner]))}
    prof = {"x": x, "rho": state["rho"], "u": state["u"], "p": state["p"]}
    return Measure("rho_l1", err, extras, prof)


# ---- the blob ---------------------------------------------------------------------

BLOB_N = {True: 2, False: 2}
BLOB_T = {True: 0.25, False: 0.5}   # in units of tau_cr


def _blob_build(mach):
    def build(quick):
        n = BLOB_N[quick]
        probe = _scenes.blob(n=1, mach=mach)
        tau = probe.metadata["tau_cr"]
        t_end = BLOB_T[quick] * tau
        sc = _scenes.blob(n=n, mach=mach, t_end=t_end)
        meta = dict(sc.metadata, kind="blob")
        return Setup(sc, t_end, meta=meta, describe=(
            "blob (disph.scenes.blob): chi = 10, Mach %g, n = %d (%d particles), t = %.2g "
            "tau_cr = %.3g; no exact solution (surviving cloud fraction reported)" % (
                mach, n, sc.n, BLOB_T[quick], t_end)))
    return build


def _blob_measure(setup, state, store, ref):
    m = setup.meta
    lo, hi = m["cloud_index"]
    extras = {"surviving_fraction": blob_surviving_fraction(state["rho"], state["u"],
                                                            state["mass"], m)}
    c = state["pos"][lo:hi]
    prof = {"cloud": c[:, :2], "centre": m["cloud_centre"]}
    return Measure("", float("nan"), extras, prof)


# ---- density scales -------------------------------------------------------------

#: (label, factor): the requested scales, and powers of two near them, which scale
#: every input exactly, so a formulation without a scale-dependent constant must
#: reproduce the scale-1 run bitwise (up to pow() rounding in GDISPH's P^zeta)
#: "1+2^-52" is the control: the same physics, the masses moved by one rounding
#: step -- how far the flow alone amplifies a 1e-16 difference in the inputs
SCALES = (("1e-30", 1e-30), ("150", 150.0), ("2^-100", 2.0 ** -100), ("2^7", 2.0 ** 7),
          ("1+2^-52", 1.0 + 2.0 ** -52))
SCALE_SOD_N = {True: 100, False: 400}
SCALE_SQUARE_N = {True: 16, False: 32}


def _scaled(scene, s):
    """The scene with rho -> s rho, P -> s P (masses times s, u and v unchanged)."""
    sc = Scene(name=scene.name, dim=scene.dim, pos=scene.pos.copy(), vel=scene.vel.copy(),
               mass=scene.mass * s, u=scene.u.copy(), h=scene.h.copy(), params=dict(scene.params),
               t_end=scene.t_end, box=scene.box, periodic=scene.periodic, flags=scene.flags,
               metadata=dict(scene.metadata, scale=s),
               rho0=None if scene.rho0 is None else scene.rho0 * s)
    return sc


def _scale_base(problem, quick):
    if problem == "sod":
        sc = _scenes.sod_1d(n=SCALE_SOD_N[quick])
        return sc, sc.t_end
    sc = _scenes.hydrostatic_square(n=SCALE_SQUARE_N[quick], t_end=0.5)
    return sc, 0.5


def _scale_build(problem, s):
    def build(quick):
        base, t = _scale_base(problem, quick)
        sc = _scaled(base, s)
        return Setup(sc, t, meta={"kind": "scale", "scale": s, "problem": problem}, describe=(
            "%s at density scale %g: masses (so rho) and P times %g, u, v, x unchanged, t = %g; "
            "compared with the same run at scale 1: max |f_s / (s f_1) - 1| over particles for "
            "rho and P, |f_s - f_1| / max |f_1| for u, v and x" % (
                "Sod 1D (scenes.sod_1d, n = %d)" % SCALE_SOD_N[quick] if problem == "sod"
                else "the square (scenes.hydrostatic_square, n = %d, contrast 4)"
                % SCALE_SQUARE_N[quick], s, s, t)))
    return build


def _scale_ref(problem):
    def build(quick):
        base, t = _scale_base(problem, quick)
        return Setup(base, t, meta={"kind": "scale", "scale": 1.0, "problem": problem})
    return build


def _scale_measure(setup, state, store, ref):
    s = setup.meta["scale"]
    if ref is None or not ref.get("completed"):
        return Measure("max_rel_diff", float("nan"), {"note": "the scale-1 run did not complete"})
    r = ref["state"]
    diffs = {}
    with np.errstate(invalid="ignore", divide="ignore"):
        for f in ("rho", "p"):
            diffs[f] = float(np.max(np.abs(state[f] / (s * r[f]) - 1.0)))
        for f in ("u", "vel", "pos"):
            scale = float(np.max(np.abs(r[f]))) or 1.0
            diffs[f] = float(np.max(np.abs(state[f] - r[f])) / scale)
    worst = max(diffs, key=lambda k: diffs[k] if np.isfinite(diffs[k]) else np.inf)
    if diffs[worst] == 0:
        worst = "none"
        diffs["none"] = 0.0
    extras = {"diff_" + k: v for k, v in diffs.items() if k != "none"}
    extras["worst_field"] = worst
    extras["steps"] = state["steps"]
    extras["steps_scale1"] = r["steps"] if "steps" in r else None
    return Measure("max_rel_diff", diffs[worst], extras, {"diffs": diffs})


# ---- degenerate input -------------------------------------------------------------


def _deg_build(kind):
    def build(quick):
        if kind == "one_particle":
            pos = np.array([[0.0, 0.0, 0.0]])
            sc = Scene(name=kind, dim=3, pos=pos, vel=_vec(1), mass=np.ones(1), u=np.ones(1),
                       h=np.full(1, 0.1), params={}, t_end=0.1,
                       box=(np.full(3, -1.0), np.full(3, 1.0)), periodic=(False,) * 3)
            d = "one particle, 3D, open box, m = u = 1, h = 0.1 (no neighbour: no h satisfies the constraint)"
        elif kind == "one_particle_periodic":
            pos = np.array([[0.5, 0.5, 0.5]])
            sc = Scene(name=kind, dim=3, pos=pos, vel=_vec(1), mass=np.ones(1), u=np.ones(1),
                       h=np.full(1, 0.1), params={}, t_end=0.1,
                       box=(np.zeros(3), np.ones(3)), periodic=(True,) * 3)
            d = "one particle, 3D, periodic unit box (it needs its own images: 2h > half the box)"
        elif kind in ("coincident_2d", "coincident_1d"):
            dim = 2 if kind == "coincident_2d" else 1
            k = 16 if dim == 2 else 64
            pos = _scenes.lattice((0.0,) * dim, (1.0,) * dim, (k,) * dim)
            j = len(pos) // 2 + (k // 2 if dim == 2 else 0)
            pos = np.insert(pos, j, pos[j], axis=0)
            N = len(pos)
            ngb = _scenes.DEFAULT_NGB["cubic"][dim - 1]
            sc = Scene(name=kind, dim=dim, pos=pos, vel=_vec(N), mass=np.full(N, 1.0 / k ** dim),
                       u=np.ones(N), h=np.full(N, float(_kernels.h_guess(k ** dim, dim, ngb))),
                       params={}, t_end=0.2, box=(np.zeros(3), np.ones(3)),
                       periodic=(True,) * dim + (False,) * (3 - dim))
            d = ("%dD periodic %s lattice at rest (u = 1) with particle %d duplicated at the same "
                 "position (particles %d and %d coincide)%s" % (
                     dim, "x".join([str(k)] * dim), j, j, j + 1,
                     "; in 1D the pair alone counts 16/3 > N_ngb = 4 neighbours at any h"
                     if dim == 1 else ""))
        elif kind == "one_point":
            N = 32
            sc = Scene(name=kind, dim=3, pos=np.zeros((N, 3)), vel=_vec(N), mass=np.full(N, 1.0 / N),
                       u=np.ones(N), h=np.full(N, 0.1), params={}, t_end=0.1,
                       box=(np.full(3, -1.0), np.full(3, 1.0)), periodic=(False,) * 3)
            d = "32 particles at one point, 3D, open box"
        elif kind == "u_floor":
            n = 200
            x = (np.arange(n) + 0.5) / n - 0.5
            pos = _vec(n)
            pos[:, 0] = x
            vel = _vec(n)
            vel[:, 0] = 10.0 * x
            sc = Scene(name=kind, dim=1, pos=pos, vel=vel, mass=np.full(n, 1.0 / n), u=np.ones(n),
                       h=np.full(n, float(_h1d(1.0 / n))), params={"gamma": 1.4, "u_floor": 1.0},
                       t_end=0.05, box=(np.full(3, -1.0), np.full(3, 1.0)), periodic=(False,) * 3)
            d = ("1D gas expanding at v = 10 x, u = 1 = U_FLOOR: every cooling kick is clipped "
                 "to the floor; error = (E(t) - E(0) - E_clipped) / E(0), the energy not "
                 "accounted for by the counted clipping")
        else:
            raise KeyError(kind)
        return Setup(sc, sc.t_end, meta={"kind": "degenerate", "what": kind}, describe=d)
    return build


def _deg_measure(setup, state, store, ref):
    extras = {}
    if setup.meta["what"] == "u_floor":
        e0, e1, ec = state["E0"], state["E"], state["e_clipped"]
        return Measure("energy_minus_clipped", (e1 - e0 - ec) / abs(e0),
                       {"e_clipped_rel": ec / abs(e0), "u_min": float(np.min(state["u"]))})
    return Measure("", float("nan"), extras)


# ---- the case table ------------------------------------------------------------------


def all_cases():
    cases = []
    for k in range(1, 6):
        cases.append(Case("toro%d" % k, "toro", _toro_build(k), _tube_measure))
    cases.append(Case("toro1_spacing", "toro", _toro_build(1, "spacing"), _tube_measure))
    cases.append(Case("leblanc_mass", "leblanc", _leblanc_build("mass"), _tube_measure))
    cases.append(Case("leblanc_spacing", "leblanc", _leblanc_build("spacing"), _tube_measure))
    cases.append(Case("noh2d", "noh", _noh_build(2), _noh_measure, variants=_noh_variants))
    cases.append(Case("noh3d", "noh", _noh_build(3), _noh_measure, variants=_noh_variants))
    for c in SEDOV_CONTRASTS:
        cases.append(Case("sedov_c%.0e" % c, "sedov", _sedov_build(c), _sedov_measure,
                          variants=_sedov_variants))
    for c in (10, 100, 1000):
        cases.append(Case("square_c%d" % c, "square", _square_build(c), _square_measure))
    for c in (8, 100):
        cases.append(Case("kh_c%d" % c, "kh", _kh_build(c), _kh_measure))
    for wall in (False, True):
        for mach in (100, 1000):
            cases.append(Case("stream_%s_m%d" % ("wall" if wall else "mirror", mach), "stream",
                              _stream_build(mach, wall), _stream_measure))
    cases.append(Case("slab_u_drop", "slab", _slab_build, _slab_measure))
    for mach in (2.7, 10):
        cases.append(Case("blob_m%g" % mach, "blob", _blob_build(mach), _blob_measure))
    for prob in ("sod", "square"):
        for lab, s in SCALES:
            cases.append(Case("scale_%s_%s" % (prob, lab), "scale", _scale_build(prob, s),
                              _scale_measure, reference=_scale_ref(prob), rescue=False))
    for kind in ("one_particle", "one_particle_periodic", "coincident_1d", "coincident_2d",
                 "one_point", "u_floor"):
        cases.append(Case(kind, "degenerate", _deg_build(kind), _deg_measure,
                          expect_failure=kind in ("one_particle", "one_particle_periodic",
                                                  "coincident_1d", "one_point"),
                          rescue=False))
    return cases


FAMILY_TITLES = {
    "toro": "Toro's Riemann problems 1-5 (1D)",
    "leblanc": "LeBlanc shock tube (1D)",
    "noh": "Noh implosion (2D, 3D)",
    "sedov": "Sedov-Taylor at extreme energy contrasts (3D)",
    "square": "pressure-equilibrium squares (2D)",
    "kh": "Kelvin-Helmholtz at high contrast (2D)",
    "stream": "cold streams at Mach 100 and 1000 (1D)",
    "slab": "a slab whose u drops by 1e-12 mid-run (1D)",
    "blob": "the blob (3D)",
    "scale": "density scales 1e-30 and 150 (and the powers of two 2^-100, 2^7; the control 1+2^-52)",
    "degenerate": "degenerate input",
}


# ---------------------------------------------------------------------------
# Running
# ---------------------------------------------------------------------------

#: the per-run limits of the suite (a run that hits one stops with a "suite:" message)
BUDGET = {True: {"wall_s": 120.0, "steps": 200000}, False: {"wall_s": 600.0, "steps": 1000000}}

#: what a failed run is retried with (each one; the report lists which complete)
RESCUES = (
    ("grad-h terms", {"gradh": 1}),
    ("the Cullen & Dehnen switch (av_switch=2)", {"av_switch": 2}),
    ("zeta = 0.5 < 1 (GDISPH)", {"scheme": "gdisph", "zeta": 0.5}),
)


class _Budget(Exception):
    pass


def settings_string(d):
    return ";".join("%s=%s" % (k, _fmt_setting(v)) for k, v in d.items())


def _fmt_setting(v):
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float) and v.is_integer():
        return "%d" % v
    return "%s" % v


def _state(ctx, scene, final_density=True):
    """The particles' fields (NaN where the library cannot give them)."""
    st = {}
    n = scene.n
    for f in ("pos", "vel", "u", "h"):
        try:
            st[f] = ctx.get(f)
        except _err.DisphError:
            st[f] = np.full((n, 3) if f in ("pos", "vel") else n, np.nan)
    if final_density:
        try:
            ctx.compute_density()
        except _err.DisphError:
            pass
    for f in ("rho", "p"):
        try:
            st[f] = ctx.get(f)
        except _err.DisphError:
            st[f] = np.full(n, np.nan)
    st["mass"] = np.asarray(scene.mass, dtype=float)
    st["flags"] = np.zeros(n, dtype=np.int32) if scene.flags is None else np.asarray(scene.flags)
    return st


def _energy(ctx):
    s = ctx.stats()
    return s["ekin"] + s["etherm"] + s["epot_ext"], np.array([s["mom_x"], s["mom_y"], s["mom_z"]])


def _abs_momentum(mass, vel):
    return float(np.sum(mass * np.linalg.norm(np.asarray(vel), axis=1)))


def run_one(case, setup, form, settings, quick, threads=1, ref=None, log=None,
            keep_state=False):
    """Run one (case, formulation, settings); returns a record (dict with the
    CSV columns plus 'extras', 'profile', 'state' for the plots)."""
    sc = setup.scene
    params = dict(setup.params)
    params.update(dict(form.params))
    params["gradh"] = int(form.gradh)
    scheme = form.scheme
    extra = dict(settings)
    if "scheme" in extra:
        scheme = extra.pop("scheme")
    params.update(extra)
    budget = BUDGET[quick]
    rec = {"case": case.name, "scheme": form.label, "settings": settings_string(
        dict([("gradh", int(params["gradh"]))] + [(k, v) for k, v in settings.items()
                                                  if k != "gradh"])),
           "n": sc.n, "completed": 0, "t_reached": 0.0, "nan_count": 0, "min_u": float("nan"),
           "energy_error": float("nan"), "momentum_error": float("nan"), "error_name": "",
           "error": float("nan"), "wall_s": 0.0, "message": "", "family": case.family,
           "extras": {}, "profile": {}}
    store = {}
    ctx = None
    t0 = time.perf_counter()
    E0 = P0 = None
    pabs0 = 0.0
    try:
        ctx = sc.make_context(scheme=scheme, kernel="cubic", threads=threads, **params)
        E0, P0 = _energy(ctx)
        pabs0 = _abs_momentum(sc.mass, sc.vel)
        targets = sorted(list(setup.events), key=lambda e: e[0]) + [(setup.t_end, None)]
        steps = 0
        for t_target, fn in targets:
            tol = 1e-12 * max(1.0, abs(t_target))
            while ctx.stat("time") < t_target - tol:
                ctx.step(t_target - ctx.stat("time"))
                steps += 1
                el = time.perf_counter() - t0
                if el > budget["wall_s"] or steps > budget["steps"]:
                    raise _Budget("suite: stopped after %.0f s and %d steps at t = %.6g (last dt "
                                  "%.3g): over the suite's per-run budget (%.0f s, %d steps), "
                                  "the library did not stop" % (
                                      el, steps, ctx.stat("time"), ctx.stat("last_dt"),
                                      budget["wall_s"], budget["steps"]))
            if fn is not None:
                if ctx.stat("steps") == 0:
                    ctx.compute_density()
                fn(ctx, store)
                if store.pop("rebase", False):  # the event changed E on purpose
                    E0, P0 = _energy(ctx)
                    pabs0 = _abs_momentum(sc.mass, ctx.get("vel"))
        rec["completed"] = 1
    except _err.DisphError as e:
        t = ctx.stat("time") if ctx is not None and not ctx.closed else 0.0
        rec["message"] = "%s at t = %.6g: %s" % (type(e).__name__, t, e)
    except _Budget as e:
        rec["message"] = str(e)
    wall = time.perf_counter() - t0
    if ctx is None:
        st = {"pos": sc.pos, "vel": sc.vel, "u": sc.u, "h": sc.h, "rho": np.full(sc.n, np.nan),
              "p": np.full(sc.n, np.nan), "mass": sc.mass,
              "flags": np.zeros(sc.n, np.int32) if sc.flags is None else sc.flags}
        st["t"], st["steps"], st["E"], st["E0"], st["e_clipped"] = 0.0, 0, np.nan, np.nan, 0.0
    else:
        st = _state(ctx, sc, final_density=bool(rec["completed"]))
        wall = time.perf_counter() - t0
        E1, P1 = _energy(ctx)
        st["t"] = float(ctx.stat("time"))
        st["steps"] = int(ctx.stat("steps"))
        st["E"], st["E0"] = E1, E0
        st["e_clipped"] = float(ctx.stat("e_clipped"))
        rec["energy_error"] = (E1 - E0) / abs(E0) if E0 else float(E1 - E0)
        pscale = max(pabs0, _abs_momentum(sc.mass, st["vel"]))
        dP = float(np.linalg.norm(P1 - P0))
        rec["momentum_error"] = dP / pscale if pscale > 0 else dP
        rec["extras"]["e_clipped_rel"] = st["e_clipped"] / abs(E0) if E0 else st["e_clipped"]
        rec["extras"]["steps"] = st["steps"]
        rec["extras"]["lib_s"] = float(ctx.stat("lib_seconds"))
        rec["extras"]["u_clips"] = float(ctx.stat("u_clips"))
        ctx.close()
    rec["wall_s"] = wall
    rec["t_reached"] = st["t"]
    # a run that stopped has no density for its last state (the library
    # refuses one after a failed pass): count NaN over what the state holds
    vals = [st[f] for f in (("pos", "vel", "u", "h", "rho", "p") if rec["completed"]
                            else ("pos", "vel", "u", "h"))]
    rec["nan_count"] = int(sum(np.count_nonzero(~np.isfinite(np.asarray(v))) for v in vals))
    rec["min_u"] = float(np.nanmin(st["u"])) if np.any(np.isfinite(st["u"])) else float("nan")
    if rec["completed"] and case.measure is not None:
        try:
            m = case.measure(setup, st, store, ref)
            rec["error_name"], rec["error"] = m.error_name, m.error
            rec["extras"].update(m.extras)
            rec["profile"] = m.profile
        except Exception as e:  # noqa: BLE001 -- a diagnostic failure is reported, not fatal
            rec["extras"]["measure_failed"] = "%s: %s" % (type(e).__name__, e)
    if keep_state:
        rec["_state"] = {"completed": rec["completed"], "steps": st["steps"],
                         "state": {k: st[k] for k in ("pos", "vel", "u", "rho", "p")}}
    if log:
        log(_log_line(rec))
    return rec


def _log_line(rec):
    s = "%-22s %-13s %-34s n=%-6d " % (rec["case"], rec["scheme"], rec["settings"], rec["n"])
    if rec["completed"]:
        s += "ok  t=%-8.4g %s=%-10.4g dE=%-9.2e" % (rec["t_reached"], rec["error_name"] or "-",
                                                   rec["error"], rec["energy_error"])
    else:
        s += "FAIL t=%-8.4g %s" % (rec["t_reached"], short_reason(rec["message"]))
    return s + " %.1fs" % rec["wall_s"]


def short_reason(msg):
    """A few words for a failure message: the cause and the particle."""
    if not msg:
        return ""
    if msg.startswith("suite:"):
        return "suite budget exceeded (no library error)"
    part = re.search(r"particle (\d+)", msg) or re.search(r"h\[(\d+)\]", msg)
    pid = " particle %s" % part.group(1) if part else ""
    if "DT_STALL" in msg:
        crit = re.search(r"by the (.+?) criterion", msg)
        return "stall (DT_STALL)%s, %s" % (pid, crit.group(1) if crit else "")
    if "DT_MIN" in msg:
        return "DT_MIN%s" % pid
    if "needs 2h above half the periodic box" in msg:
        return "h: 2h > half the periodic box%s" % pid
    if "did not converge" in msg:
        return "h did not converge%s" % pid
    if "constraint weight too small" in msg:
        return "h: weight too small (u collapsed)%s" % pid
    nf = re.search(r"non-finite (\w+(?: \w+)?)", msg)
    if nf:
        return "non-finite %s%s" % (nf.group(1), pid)
    if "not positive" in msg:
        return "dt not positive%s" % pid
    return msg.split(": ", 1)[-1][:60]


def select_cases(patterns=None):
    cases = all_cases()
    if not patterns:
        return cases
    pats = [p.strip() for p in patterns.split(",") if p.strip()]
    out = [c for c in cases if any(fnmatch.fnmatch(c.name, p) or fnmatch.fnmatch(c.family, p)
                                   for p in pats)]
    if not out:
        raise SystemExit("no case matches %r; cases: %s" % (patterns, ", ".join(c.name for c in cases)))
    return out


def run_suite(quick=False, out="stability", cases=None, forms=None, threads=1, plots=True,
              rescue=True, log=print):
    """Run the cases (list of Case, default all) with the formulations
    (default forms_for(quick)); write the CSV, json, plots and STABILITY.md
    to `out`.  Returns the list of records."""
    os.makedirs(out, exist_ok=True)
    cases = all_cases() if cases is None else cases
    forms = forms_for(quick) if forms is None else forms
    t_start = time.perf_counter()
    records = []
    refs = {}
    for case in cases:
        setup = case.build(quick)
        _SETUPS[(case.name, quick)] = setup
        ref_setup = case.reference(quick) if case.reference else None
        for settings in case.settings_list(quick):
            for form in forms:
                ref = None
                if ref_setup is not None:
                    key = (ref_setup.scene.name, ref_setup.scene.n, form.label,
                           settings_string(settings))
                    if key not in refs:
                        rref = run_one(Case(case.name + "@scale1", case.family, case.reference),
                                       ref_setup, form, settings, quick, threads, keep_state=True)
                        refs[key] = rref["_state"]
                    ref = refs[key]
                rec = run_one(case, setup, form, settings, quick, threads, ref, log)
                rec["rid"] = len(records)
                rec["rescue_of"] = ""
                records.append(rec)
                if rec["completed"] or not (rescue and case.rescue):
                    continue
                for what, extra in _rescues_for(form, settings):
                    rs = dict(settings)
                    rs.update(extra)
                    rform = form if "scheme" not in extra else ALL_FORMS.get(
                        extra["scheme"] + ("_gradh" if form.gradh else ""), form)
                    extra2 = {k: v for k, v in rs.items() if k != "scheme"}
                    r2 = run_one(case, setup, rform, extra2, quick, threads, ref, log)
                    r2["rid"] = len(records)
                    r2["rescue_of"] = form.label
                    r2["rescue_id"] = rec["rid"]
                    r2["rescue_what"] = what
                    records.append(r2)
    total = time.perf_counter() - t_start
    write_csv(records, os.path.join(out, "stability.csv"))
    write_json(records, os.path.join(out, "stability.json"), quick, total)
    plot_paths = {}
    if plots:
        try:
            plot_paths = make_plots(records, cases, out, quick)
        except ImportError as e:
            log("plots skipped: %s" % e)
    write_markdown(records, cases, forms, os.path.join(out, "STABILITY.md"), quick, total,
                   plot_paths, threads)
    log("stability: %d runs in %.0f s; %s" % (len(records), total, out))
    return records


def _rescues_for(form, settings):
    out = []
    for what, extra in RESCUES:
        if "gradh" in extra and form.gradh:
            continue
        if "scheme" in extra and form.scheme != "disph":
            continue
        if "av_switch" in extra and settings.get("av_switch"):
            continue
        out.append((what, extra))
    return out


# ---------------------------------------------------------------------------
# Output: CSV and json
# ---------------------------------------------------------------------------


def _num(v, fmt="%.6g"):
    if v is None:
        return ""
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    if math.isnan(f):
        return "nan"
    return fmt % f


def csv_row(rec):
    return [rec["case"], rec["scheme"], rec["settings"], "%d" % rec["n"], "%d" % rec["completed"],
            _num(rec["t_reached"], "%.8g"), "%d" % rec["nan_count"], _num(rec["min_u"], "%.6e"),
            _num(rec["energy_error"], "%.6e"), _num(rec["momentum_error"], "%.6e"),
            rec["error_name"], _num(rec["error"], "%.6e") if rec["error_name"] else "",
            _num(rec["wall_s"], "%.3f"), " | ".join(rec["message"].splitlines())]


def write_csv(records, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in records:
            w.writerow(csv_row(r))
    return path


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _jsonable(v):
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, (np.floating, float)):
        f = float(v)
        return f if math.isfinite(f) else str(f)
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, np.ndarray):
        return None
    return v


def write_json(records, path, quick, total):
    runs = []
    for r in records:
        d = {k: r[k] for k in COLUMNS}
        d["family"] = r["family"]
        d["rid"] = r.get("rid")
        d["rescue_id"] = r.get("rescue_id")
        d["rescue_of"] = r.get("rescue_of", "")
        d["rescue_what"] = r.get("rescue_what", "")
        d["extras"] = r["extras"]
        runs.append(_jsonable(d))
    with open(path, "w") as f:
        json.dump({"quick": quick, "total_s": total, "runs": runs}, f, indent=1)
    return path


# ---------------------------------------------------------------------------
# Plots
# ---------------------------------------------------------------------------

_COLOURS = {"ssph": "#1f77b4", "disph": "#d62728", "gdisph": "#2ca02c", "ssph_gradh": "#17becf",
            "disph_gradh": "#ff7f0e", "gdisph_gradh": "#9467bd"}


def _plt():
    from ._optional import require

    mpl = require("matplotlib")
    mpl.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _base_records(records, case):
    return [r for r in records if r["case"] == case and not r.get("rescue_of")]


def _label(r):
    s = r["scheme"]
    extra = [kv for kv in r["settings"].split(";") if kv and not kv.startswith("gradh=")]
    return s + (" " + ",".join(extra) if extra else "")


def _fail_note(ax, recs):
    bad = [r for r in recs if not r["completed"]]
    if bad:
        ax.text(0.02, 0.02, "\n".join("%s: FAILED t=%.3g, %s" % (_label(r), r["t_reached"],
                                                                 short_reason(r["message"]))
                                      for r in bad),
                transform=ax.transAxes, fontsize=6, color="crimson", va="bottom")


def _clip(ax, recs, key, top):
    """y axis [0, top]; say how many points lie above."""
    ax.set_ylim(0.0, top)
    notes = []
    for r in recs:
        p = r["profile"]
        if r["completed"] and key in p:
            k = int(np.sum(np.asarray(p[key]) > top))
            if k:
                notes.append("%s: %d above (max %.3g)" % (_label(r), k, float(np.nanmax(p[key]))))
    if notes:
        ax.text(0.98, 0.98, "\n".join(notes), transform=ax.transAxes, fontsize=6, ha="right",
                va="top", color="0.3")


def make_plots(records, cases, out, quick):
    plt = _plt()
    paths = {}
    fams = []
    for c in cases:
        if c.family not in fams:
            fams.append(c.family)
    plotters = {"toro": _plot_tubes, "leblanc": _plot_tubes, "noh": _plot_noh,
                "sedov": _plot_sedov, "square": _plot_square, "kh": _plot_kh,
                "stream": _plot_stream, "slab": _plot_slab, "blob": _plot_blob,
                "scale": _plot_scale}
    for fam in fams:
        if fam not in plotters:
            continue
        fc = [c for c in cases if c.family == fam]
        p = os.path.join(out, "stability_%s.png" % fam)
        try:
            plotters[fam](plt, records, fc, p, quick)
            paths[fam] = p
        except Exception as e:  # noqa: BLE001 -- one broken figure must not lose the rest
            print("plot %s failed: %s: %s" % (fam, type(e).__name__, e))
    p = os.path.join(out, "stability_summary.png")
    _plot_summary(plt, records, cases, p)
    paths["summary"] = p
    return paths


def _grid(plt, k, w=5.0, h=3.6, ncol=None):
    ncol = ncol or min(3, k)
    nrow = int(math.ceil(k / ncol))
    fig, axs = plt.subplots(nrow, ncol, figsize=(w * ncol, h * nrow), squeeze=False)
    for ax in axs.ravel()[k:]:
        ax.set_visible(False)
    return fig, axs.ravel()


#: set-ups built by run_suite (the plots and the markdown describe the same ones)
_SETUPS = {}


def _setup_of(case, quick):
    key = (case.name, quick)
    if key not in _SETUPS:
        _SETUPS[key] = case.build(quick)
    return _SETUPS[key]


def _plot_tubes(plt, records, cases, path, quick):
    fig, axs = _grid(plt, len(cases))
    for ax, c in zip(axs, cases):
        st = _setup_of(c, quick)
        m = st.meta
        recs = _base_records(records, c.name)
        lo, hi = -m["l_left"], m["l_right"]
        xe = np.linspace(lo, hi, 4000)
        rho_e = tube_exact(xe, st.t_end, m)[0]
        ax.plot(xe, rho_e, "k-", lw=1, label="exact")
        for r in recs:
            if r["completed"] and "x" in r["profile"]:
                ax.plot(r["profile"]["x"], r["profile"]["rho"], ".", ms=2,
                        color=_COLOURS.get(r["scheme"]), label=_label(r))
        ax.axvspan(*m["window"], color="0.9", zorder=-1)
        if c.family == "leblanc":
            ax.set_yscale("log")
        else:
            _clip(ax, recs, "rho", 1.6 * float(np.max(rho_e)))
        ax.set_title("%s (t = %g)" % (c.name, st.t_end), fontsize=9)
        ax.set_xlabel("x")
        ax.set_ylabel("density")
        _fail_note(ax, recs)
        ax.legend(fontsize=6, markerscale=3)
    fig.suptitle("Density against the exact Riemann solution (grey: the error window)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _plot_noh(plt, records, cases, path, quick):
    rows = []
    for c in cases:
        for v in _noh_variants(quick):
            rows.append((c, settings_string(v)))
    fig, axs = plt.subplots(len(rows), 2, figsize=(11, 3.4 * len(rows)), squeeze=False)
    for row, (c, v) in zip(axs, rows):
        st = _setup_of(c, quick)
        m = st.meta
        re_ = np.linspace(1e-3, m["R0"] - st.t_end, 400)
        rho_e, u_e = noh_exact(re_, st.t_end, m)
        row[0].plot(re_, rho_e, "k-", lw=1, label="exact")
        row[1].plot(re_, u_e, "k-", lw=1, label="exact")
        recs = [r for r in _base_records(records, c.name) if _variant(r) == v]
        for r in recs:
            if r["completed"] and "r" in r["profile"]:
                p = r["profile"]
                sel = p["r"] < m["R0"] - st.t_end
                row[0].plot(p["r"][sel], p["rho"][sel], ".", ms=1, alpha=0.4,
                            color=_COLOURS.get(r["scheme"]), label=r["scheme"])
                row[1].plot(p["r"][sel], p["u"][sel], ".", ms=1, alpha=0.4,
                            color=_COLOURS.get(r["scheme"]), label=r["scheme"])
        tag = "%s%s" % (c.name, ", " + v if v else ", constant alpha = 1")
        row[0].set_title("%s: density" % tag, fontsize=9)
        row[1].set_title("%s: u (log)" % tag, fontsize=9)
        row[1].set_yscale("log")
        for ax in row:
            ax.set_xlabel("r")
            ax.legend(fontsize=6, markerscale=6)
        _fail_note(row[0], recs)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _plot_sedov(plt, records, cases, path, quick):
    variants = [settings_string(v) for v in _sedov_variants(quick)]
    fig, axs = plt.subplots(len(cases), len(variants), figsize=(4.6 * len(variants), 3.4 * len(cases)),
                            squeeze=False)
    for row, c in zip(axs, cases):
        st = _setup_of(c, quick)
        m = st.meta
        sol = _sedov.SedovSolution(st.t_end, E=m["energy"], rho=m["rho"], gamma=m["gamma"])
        re_ = np.linspace(0, 1.5 * sol.R, 400)
        for ax, v in zip(row, variants):
            ax.plot(re_, sol(re_)[0], "k-", lw=1, label="exact")
            recs = [r for r in _base_records(records, c.name) if _variant(r) == v]
            for r in recs:
                p = r["profile"]
                if r["completed"] and "r" in p:
                    col = _COLOURS.get(r["scheme"])
                    if p.get("rho_mass") is not None:
                        ax.plot(p["r"], p["rho_mass"], "-", lw=1.2, color=col,
                                label=_label(r) + " sum m W")
                    ax.plot(p["r"], p["rho"], ":", lw=1, color=col, label=_label(r) + " own")
            ax.set_yscale("log")
            ax.set_ylim(0.05, 50)
            ax.set_title("%s, %s" % (c.name, v), fontsize=8)
            ax.set_xlabel("r")
            ax.set_ylabel("mean density (clipped)")
            _fail_note(ax, recs)
            ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _plot_square(plt, records, cases, path, quick):
    labels = []
    for r in records:
        if r["family"] == "square" and not r.get("rescue_of") and r["scheme"] not in labels:
            labels.append(r["scheme"])
    fig, axs = plt.subplots(len(cases), len(labels), figsize=(3.2 * len(labels), 3.2 * len(cases)),
                            squeeze=False)
    for row, c in zip(axs, cases):
        recs = {r["scheme"]: r for r in _base_records(records, c.name)}
        for ax, lab in zip(row, labels):
            r = recs.get(lab)
            ax.set_aspect("equal")
            ax.set_xlim(-0.5, 0.5)
            ax.set_ylim(-0.5, 0.5)
            ax.set_xticks([])
            ax.set_yticks([])
            if r is None:
                continue
            if r["completed"] and "pos" in r["profile"]:
                p = r["profile"]
                lo, hi = p["inner"]
                size = float(np.clip(3000.0 / len(p["p"]), 0.2, 4.0))
                sc = ax.scatter(p["pos"][:, 0], p["pos"][:, 1], c=p["p"] / 2.5 - 1, s=size,
                                cmap="coolwarm", vmin=-0.2, vmax=0.2, linewidths=0)
                ax.set_title("%s %s\nP/P0-1 L1 %.2g" % (c.name, lab, r["error"]), fontsize=7)
                del sc, lo, hi
            else:
                ax.set_title("%s %s: FAILED" % (c.name, lab), fontsize=7, color="crimson")
                ax.text(0.5, 0.5, short_reason(r["message"]), ha="center", fontsize=6,
                        transform=ax.transAxes, wrap=True)
    fig.suptitle("Squares: P/P0 - 1 (colour, +-0.2) at the end")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _plot_kh(plt, records, cases, path, quick):
    fig, axs = _grid(plt, len(cases))
    for ax, c in zip(axs, cases):
        recs = _base_records(records, c.name)
        sig = None
        for r in recs:
            p = r["profile"]
            if r["completed"] and "t" in p and len(p["t"]):
                ax.semilogy(p["t"], p["amp"], "-", color=_COLOURS.get(r["scheme"]), label=_label(r))
                sig = p["sigma"]
                a0 = p["amp"][0]
                t0 = p["t"][0]
        if sig is not None:
            tt = np.linspace(0, max(max(r["profile"]["t"]) for r in recs
                                    if r["completed"] and len(r["profile"].get("t", []))), 50)
            ax.semilogy(tt, a0 * np.exp(sig * (tt - t0)), "k--", lw=1, label="linear theory")
        ax.set_title(c.name, fontsize=9)
        ax.set_xlabel("t")
        ax.set_ylabel("mode amplitude")
        _fail_note(ax, recs)
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _plot_stream(plt, records, cases, path, quick):
    fig, axs = _grid(plt, len(cases), ncol=2)
    for ax, c in zip(axs, cases):
        st = _setup_of(c, quick)
        m = st.meta
        rs = RiemannSolver(1.0, m["p0"], 1.0, 1.0, m["p0"], -1.0, m["gamma"])
        xe = np.linspace(-1, 0 if m["wall"] else 1, 2000)
        ax.plot(xe, rs.sample(xe, st.t_end, 0.0)[0], "k-", lw=1, label="exact")
        recs = _base_records(records, c.name)
        for r in recs:
            p = r["profile"]
            if r["completed"] and "x" in p:
                sel = ~p["wall"]
                ax.plot(p["x"][sel], p["rho"][sel], ".", ms=2, color=_COLOURS.get(r["scheme"]),
                        label=_label(r))
        ax.set_xlim(-0.5, 0.1 if m["wall"] else 0.5)
        _clip(ax, recs, "rho", 2.0 * float(rs.star.rho_l))
        ax.set_title(c.name, fontsize=9)
        ax.set_xlabel("x")
        ax.set_ylabel("density")
        _fail_note(ax, recs)
        ax.legend(fontsize=6, markerscale=3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _plot_slab(plt, records, cases, path, quick):
    c = cases[0]
    st = _setup_of(c, quick)
    m = st.meta
    fig, axs = plt.subplots(1, 2, figsize=(11, 3.8))
    xe = np.linspace(-1, 1, 4000)
    rho_e, _, p_e = sod_tube_solution(xe, st.t_end - m["t_drop"], m)
    axs[0].plot(xe, rho_e, "k-", lw=1, label="exact")
    axs[1].plot(xe, p_e, "k-", lw=1, label="exact")
    recs = _base_records(records, c.name)
    for r in recs:
        p = r["profile"]
        if r["completed"] and "x" in p:
            axs[0].plot(p["x"], p["rho"], ".", ms=2, color=_COLOURS.get(r["scheme"]), label=_label(r))
            axs[1].plot(p["x"], p["p"], ".", ms=2, color=_COLOURS.get(r["scheme"]), label=_label(r))
    axs[0].set_yscale("log")
    axs[1].set_yscale("log")
    axs[0].set_ylabel("density")
    axs[1].set_ylabel("pressure")
    for ax in axs:
        ax.set_xlabel("x")
        ax.legend(fontsize=6, markerscale=3)
    _fail_note(axs[0], recs)
    fig.suptitle("slab cooled by 1e-12 at t = %g, shown at t = %.3g" % (m["t_drop"], st.t_end))
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _plot_blob(plt, records, cases, path, quick):
    labels = []
    for r in records:
        if r["family"] == "blob" and not r.get("rescue_of") and r["scheme"] not in labels:
            labels.append(r["scheme"])
    fig, axs = plt.subplots(len(cases), len(labels), figsize=(3.0 * len(labels), 3.0 * len(cases)),
                            squeeze=False)
    for row, c in zip(axs, cases):
        recs = {r["scheme"]: r for r in _base_records(records, c.name)}
        for ax, lab in zip(row, labels):
            r = recs.get(lab)
            if r is None:
                continue
            if r["completed"] and "cloud" in r["profile"]:
                p = r["profile"]
                ax.plot(p["cloud"][:, 0], p["cloud"][:, 1], ".", ms=0.5, color=_COLOURS.get(lab))
                cx, cy = p["centre"][0], p["centre"][1]
                ax.set_xlim(cx - 2, cx + 6)
                ax.set_ylim(cy - 3, cy + 3)
                ax.set_aspect("equal")
                ax.set_title("%s %s\nsurviving %.2f" % (c.name, lab,
                                                        r["extras"].get("surviving_fraction", np.nan)),
                             fontsize=7)
            else:
                ax.set_title("%s %s: FAILED" % (c.name, lab), fontsize=7, color="crimson")
                ax.text(0.5, 0.5, short_reason(r["message"]), ha="center", fontsize=6,
                        transform=ax.transAxes)
    fig.suptitle("Blob: cloud particles (x, y) at the end")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _plot_scale(plt, records, cases, path, quick):
    fig, ax = plt.subplots(figsize=(9, 3.8))
    recs = [r for r in records if r["family"] == "scale" and not r.get("rescue_of")]
    names = [c.name for c in cases]
    labels = []
    for r in recs:
        if r["scheme"] not in labels:
            labels.append(r["scheme"])
    w = 0.8 / max(1, len(labels))
    for k, lab in enumerate(labels):
        ys = []
        for nme in names:
            rr = [r for r in recs if r["case"] == nme and r["scheme"] == lab]
            v = rr[0]["error"] if rr and rr[0]["completed"] else np.nan
            ys.append(max(v, 1e-17) if np.isfinite(v) else np.nan)
        ax.bar(np.arange(len(names)) + k * w, ys, w, label=lab, color=_COLOURS.get(lab))
    ax.axhline(1e-12, color="k", ls="--", lw=1, label="1e-12")
    ax.set_yscale("log")
    ax.set_ylim(5e-18, 1e-9)
    ax.text(0.01, 0.02, "bars at 1e-17: bitwise identical", transform=ax.transAxes, fontsize=7)
    ax.set_xticks(np.arange(len(names)) + 0.4 - w / 2)
    ax.set_xticklabels(names, fontsize=7)
    ax.set_ylabel("max relative difference to scale 1")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _plot_summary(plt, records, cases, path):
    expected = {c.name for c in cases if c.expect_failure}
    rows = []
    for c in cases:
        for r in records:
            if r["case"] == c.name and not r.get("rescue_of"):
                key = (c.name, _variant(r))
                if key not in rows:
                    rows.append(key)
    labels = []
    for r in records:
        if not r.get("rescue_of") and r["scheme"] not in labels:
            labels.append(r["scheme"])
    grid = np.full((len(rows), len(labels)), np.nan)
    text = [["" for _ in labels] for _ in rows]
    for r in records:
        if r.get("rescue_of"):
            continue
        i = rows.index((r["case"], _variant(r)))
        j = labels.index(r["scheme"])
        if r["completed"]:
            grid[i, j] = 1.0
            text[i][j] = "ok" if not r["error_name"] else "%.2g" % r["error"]
        elif r["case"] in expected:
            grid[i, j] = 0.25
            text[i][j] = "error (expected)"
        else:
            grid[i, j] = 0.5 if r["message"].startswith("suite:") else 0.0
            text[i][j] = "FAIL" + ("*" if _rescued(records, r) else "")
    fig, ax = plt.subplots(figsize=(1.3 * len(labels) + 4, 0.26 * len(rows) + 1.6))
    from matplotlib.colors import BoundaryNorm, ListedColormap

    cmap = ListedColormap(["#e06666", "#9fc5e8", "#f6b26b", "#93c47d"])
    ax.imshow(grid, cmap=cmap, norm=BoundaryNorm([-0.1, 0.2, 0.4, 0.75, 1.1], 4), aspect="auto")
    for i in range(len(rows)):
        for j in range(len(labels)):
            ax.text(j, i, text[i][j], ha="center", va="center", fontsize=6)
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(labels, fontsize=7, rotation=30)
    ax.set_yticks(range(len(rows)))
    ax.set_yticklabels(["%s %s" % (a, b.replace("timestep_limiter", "lim").replace(
        "timesteps", "ts").replace("av_switch", "sw")) for a, b in rows], fontsize=6)
    ax.set_title("green: completed (its error shown); red: library error (* a rescue "
                 "completes);\nblue: degenerate input, a clear error expected; orange: suite "
                 "budget\n(ts = timesteps, lim = timestep_limiter, sw = av_switch)", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _variant(r, drop=()):
    """The settings of a record without gradh (the scheme label carries it)
    and without the keys in drop."""
    return ";".join(kv for kv in r["settings"].split(";") if kv and
                    kv.split("=")[0] not in ("gradh",) + tuple(drop))


# ---------------------------------------------------------------------------
# STABILITY.md
# ---------------------------------------------------------------------------


def _g(x, d=3):
    try:
        f = float(x)
    except (TypeError, ValueError):
        return str(x)
    if not math.isfinite(f):
        return "-"
    return "%.*g" % (d, f)


def _md_escape(s):
    return s.replace("|", "\\|").replace("\n", " ")


def write_markdown(records, cases, forms, path, quick, total, plot_paths, threads=1):
    L = []
    L.append("## Stability: every formulation on the hard cases\n")
    L.append("Produced by `python -m disph stability%s` (disph.stability) with libdisph %s, "
             "%d thread(s), in %.0f s on %s.  Each case is run with each formulation and must "
             "either complete (no NaN, u > 0, drifts stated) or stop with the library's error "
             "naming the particle and the cause.  `n` is the particle count; `E drift` = "
             "(E(t) - E(0)) / |E(0)| (E = E_kin + E_therm + E_pot); `P drift` = |P(t) - P(0)| / "
             "max(sum m |v|); errors against the exact solution as defined per family below "
             "(`rho_l1`: integral of |rho - rho_exact| dx over the stated window, the "
             "formulation's own density)."
             % (" --quick" if quick else "", _lib_version(), threads, total,
                "%d cores shared with other jobs" % (os.cpu_count() or 0)))
    L.append("")
    # -- case x formulation table
    labels = [f.label for f in forms]
    L.append("### Case x formulation\n")
    L.append("Cell: `ok <error>` (the case's error against its exact solution; `ok` alone where "
             "there is none), or **FAIL** with the library's reason (the full messages are "
             "listed below); `(r: X)` = a rescue setting X completes.\n")
    L.append("| case | settings | " + " | ".join(labels) + " |")
    L.append("|---|---|" + "---|" * len(labels))
    for c in cases:
        variants = []
        for r in records:
            if r["case"] == c.name and not r.get("rescue_of") and _variant(r) not in variants:
                variants.append(_variant(r))
        for v in variants:
            cells = []
            for lab in labels:
                rr = [r for r in records if r["case"] == c.name and r["scheme"] == lab and
                      not r.get("rescue_of") and _variant(r) == v]
                if not rr:
                    cells.append("")
                    continue
                r = rr[0]
                if r["completed"]:
                    cells.append("ok" + (" %s" % _g(r["error"]) if r["error_name"] else ""))
                else:
                    resc = _rescued(records, r)
                    cells.append("**FAIL** %s%s" % (_md_escape(short_reason(r["message"])),
                                                    " (r: %s)" % resc if resc else ""))
            L.append("| %s | %s | %s |" % (c.name, v or "-", " | ".join(cells)))
    L.append("")
    if "summary" in plot_paths:
        L.append("![summary](%s)\n" % os.path.basename(plot_paths["summary"]))
    # -- findings
    L.extend(_findings(records, cases, forms))
    # -- families
    for fam in _families(cases):
        fc = [c for c in cases if c.family == fam]
        L.append("### %s\n" % FAMILY_TITLES.get(fam, fam))
        for c in fc:
            try:
                d = _setup_of(c, quick).describe
            except Exception as e:  # noqa: BLE001
                d = "(set-up description failed: %s)" % e
            L.append("* `%s`: %s." % (c.name, d))
        L.append("")
        L.extend(_family_notes(fam, records, fc))
        if fam in plot_paths:
            L.append("![%s](%s)\n" % (fam, os.path.basename(plot_paths[fam])))
        L.append("| case | scheme | settings | n | done | t | steps | NaN | min u | E drift | "
                 "P drift | error | wall s |")
        L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in records:
            if r["family"] != fam:
                continue
            L.append("| %s | %s | %s | %d | %s | %s | %s | %d | %s | %s | %s | %s | %s |" % (
                r["case"], r["scheme"], r["settings"] + (" (rescue)" if r.get("rescue_of") else ""),
                r["n"], "yes" if r["completed"] else "**no**", _g(r["t_reached"], 4),
                r["extras"].get("steps", "-"), r["nan_count"], _g(r["min_u"]),
                _g(r["energy_error"], 2), _g(r["momentum_error"], 2),
                ("%s %s" % (r["error_name"], _g(r["error"]))) if r["error_name"] else "-",
                _g(r["wall_s"], 3)))
        L.append("")
    # -- messages
    fails = [r for r in records if not r["completed"]]
    L.append("### Failure messages\n")
    if not fails:
        L.append("Every run completed.\n")
    for r in fails:
        L.append("* `%s` %s (%s)%s: %s" % (r["case"], r["scheme"], r["settings"],
                                           " [rescue of %s]" % r["rescue_of"] if r.get("rescue_of")
                                           else "", _md_escape(r["message"])))
    L.append("")
    with open(path, "w") as f:
        f.write("\n".join(L) + "\n")
    return path


def _lib_version():
    try:
        from .core import version_string

        return version_string()
    except Exception:  # noqa: BLE001
        return "?"


def _families(cases):
    out = []
    for c in cases:
        if c.family not in out:
            out.append(c.family)
    return out


def _rescued(records, r):
    """What rescued a failed base run (the 'rescue_what' of its first
    completed rescue), or ''."""
    for x in _rescues_of(records, r):
        if x["completed"]:
            return x.get("rescue_what", "")
    return ""


def _rescues_of(records, r):
    return [x for x in records if x.get("rescue_id") is not None and x.get("rescue_id") == r.get("rid")
            and x.get("rescue_of")]


def _findings(records, cases, forms):
    L = ["### Findings\n"]
    base = [r for r in records if not r.get("rescue_of")]
    fails = [r for r in base if not r["completed"]]
    exp = {c.name for c in cases if c.expect_failure}
    unexpected = [r for r in fails if r["case"] not in exp]
    n_ok = sum(1 for r in base if r["completed"])
    L.append("* %d of %d runs (without rescues) completed; %d stopped with a library error%s."
             % (n_ok, len(base), sum(1 for r in fails if not r["message"].startswith("suite:")),
                ", %d hit the suite's budget" % sum(1 for r in fails if r["message"].startswith("suite:"))
                if any(r["message"].startswith("suite:") for r in fails) else ""))
    bad_done = [r for r in base if r["completed"] and (r["nan_count"] or not r["min_u"] > 0)]
    if bad_done:
        L.append("* **Completed with NaN or u <= 0** (must not happen): " + ", ".join(
            "%s/%s" % (r["case"], r["scheme"]) for r in bad_done) + ".")
    else:
        L.append("* Every completed run has no NaN and u > 0.")
    silent = [r for r in fails if not r["message"].strip()]
    if silent:
        L.append("* **Failed without a message**: " + ", ".join(
            "%s/%s" % (r["case"], r["scheme"]) for r in silent) + ".")
    no_particle = [r for r in fails if not r["message"].startswith("suite:") and
                   not re.search(r"particle \d+|h\[\d+\]", r["message"])]
    if no_particle:
        L.append("* Library errors that name no particle: " + ", ".join(
            "%s/%s" % (r["case"], r["scheme"]) for r in no_particle) + ".")
    for c in cases:
        if c.expect_failure:
            rs = [r for r in base if r["case"] == c.name]
            if all(not r["completed"] for r in rs):
                L.append("* `%s` (degenerate input): every formulation stops with a clear error "
                         "(%s)." % (c.name, "; ".join(sorted({short_reason(r["message"])
                                                              for r in rs}))))
            else:
                L.append("* `%s` (degenerate input): %s." % (c.name, ", ".join(
                    "%s %s" % (r["scheme"], "completes" if r["completed"] else
                               "stops: " + short_reason(r["message"])) for r in rs)))
    for r in unexpected:
        resc = _rescued(records, r)
        tries = _rescues_of(records, r)
        alt = [x for x in base if x["case"] == r["case"] and _variant(x) == _variant(r)
               and x["completed"]]
        s = "* `%s` %s%s stops at t = %s: %s." % (
            r["case"], r["scheme"], " (%s)" % _variant(r) if _variant(r) else "",
            _g(r["t_reached"], 4), short_reason(r["message"]))
        good = [x.get("rescue_what", "") for x in tries if x["completed"]]
        bad = ["%s (%s)" % (x.get("rescue_what", ""), short_reason(x["message"]))
               for x in tries if not x["completed"]]
        if good:
            s += " It survives with %s%s." % (" or ".join("**%s**" % g for g in good),
                                              "; not with %s" % ", ".join(bad) if bad else "")
        elif tries:
            s += " No rescue completes (tried: %s)." % ", ".join(bad)
        if alt:
            s += " Completing here: %s." % ", ".join(x["scheme"] for x in alt)
        L.append(s)
    # near-stalls: completed, but with far more steps than the other formulations
    for r in records:
        if not r["completed"] or r["extras"].get("steps") is None or "timesteps=1" in r["settings"]:
            continue
        peers = [x["extras"]["steps"] for x in base if x["case"] == r["case"] and x is not r
                 and x["completed"] and _variant(x) == _variant(r, drop=("zeta", "av_switch"))
                 and x["extras"].get("steps")]
        if len(peers) >= 2 and r["extras"]["steps"] > 10 * np.median(peers):
            L.append("* `%s` %s (%s)%s completes, but in %d steps against a median %d for the "
                     "others: a near-stall (the step fell far, though not below DT_STALL)."
                     % (r["case"], r["scheme"], r["settings"],
                        " [rescue of %s]" % r["rescue_of"] if r.get("rescue_of") else "",
                        r["extras"]["steps"], int(np.median(peers))))
    sc = [r for r in base if r["family"] == "scale" and r["completed"]]
    if sc:
        over = [r for r in sc if r["error"] > 1e-12]
        L.append("* Density scales: the largest relative difference to the scale-1 run is %s "
                 "(%s %s)%s; with power-of-two factors %s (details in the density-scale "
                 "section)." % (
                     _g(max(r["error"] for r in sc), 2),
                     *max(((r["case"], r["scheme"]) for r in sc),
                          key=lambda k: [x["error"] for x in sc if (x["case"], x["scheme"]) == k][0]),
                     "; above 1e-12: %d of %d runs, all with a factor that is not a power of two"
                     % (len(over), len(sc)) if over and all("_2^" not in r["case"] for r in over)
                     else ("; above 1e-12: %d of %d runs" % (len(over), len(sc)) if over else
                           ", below 1e-12 everywhere"),
                     "SSPH and DISPH are bitwise identical" if all(
                         r["error"] == 0 for r in sc if "_2^" in r["case"]
                         and r["scheme"].split("_")[0] in ("ssph", "disph")) else
                     "not every SSPH / DISPH run is bitwise identical"))
    # zeta < 1: disph fails where gdisph completes
    for c in cases:
        if c.expect_failure:
            continue
        for v in {_variant(r) for r in base if r["case"] == c.name}:
            d = [r for r in base if r["case"] == c.name and _variant(r) == v and r["scheme"] ==
                 "disph"]
            g = [r for r in base if r["case"] == c.name and _variant(r) == v and r["scheme"] ==
                 "gdisph"]
            if d and g and not d[0]["completed"] and g[0]["completed"]:
                L.append("* `%s`%s: DISPH (zeta = 1) fails where GDISPH (zeta = 0.1) completes: "
                         "it needs zeta < 1 (or the rescue above)." % (c.name, " (%s)" % v if v else ""))
    # the limiter
    lim_rows = []
    for c in cases:
        lim = [r for r in base if r["case"] == c.name and "timestep_limiter=0" in r["settings"]]
        for r in lim:
            on = [x for x in base if x["case"] == c.name and x["scheme"] == r["scheme"] and
                  _variant(x) == "timesteps=1"]
            if on:
                on = on[0]
                if on["completed"] and not r["completed"]:
                    L.append("* `%s` %s with individual steps needs the limiter: without it it "
                             "stops (%s)." % (c.name, r["scheme"], short_reason(r["message"])))
                elif on["completed"] and r["completed"] and on["error_name"]:
                    lim_rows.append((c.name, r["scheme"], on, r))
    if lim_rows:
        L.append("* Individual time steps with / without the limiter (the error, the energy "
                 "drift, the shock radius error): without it a cold particle next to the blast "
                 "keeps its long step and is hit by the shock mid-step, and energy is not "
                 "conserved.\n")
        L.append("  | case | scheme | error with / without | E drift with / without | "
                 "R error with / without |")
        L.append("  |---|---|---|---|---|")
        for name, scheme, on, off in lim_rows:
            L.append("  | %s | %s | %s / %s | %s / %s | %s / %s |" % (
                name, scheme, _g(on["error"]), _g(off["error"]), _g(on["energy_error"], 2),
                _g(off["energy_error"], 2), _g(on["extras"].get("shock_radius_error"), 2),
                _g(off["extras"].get("shock_radius_error"), 2)))
    L.append("")
    return L


def _family_notes(fam, records, cases):
    L = []
    base = [r for r in records if r["family"] == fam and r["completed"]]
    if fam == "noh":
        L.append("| case | scheme | settings | rho centre | u centre | rho plateau | u plateau | "
                 "inflow u / exact (preheating) |")
        L.append("|---|---|---|---|---|---|---|---|")
        for r in base:
            e = r["extras"]
            L.append("| %s | %s | %s | %s (exact %s) | %s (0.5) | %s | %s | %s |" % (
                r["case"], r["scheme"], _variant(r) or "-", _g(e.get("rho_centre")),
                _g(e.get("rho_post_exact")),
                _g(e.get("u_centre")), _g(e.get("rho_plateau")), _g(e.get("u_plateau")),
                _g(e.get("preheat"))))
        L.append("\nCentre: r < t/12; plateau: t/9 < r < t/4; the exact shocked state is "
                 "rho = 4^D, u = 0.5.  Wall heating shows as rho centre below and u centre "
                 "above the plateau; preheating as the inflow's u above the adiabatic "
                 "u0 (1 + t/r)^((D-1)(g-1)) (the median ratio over the outer half of the "
                 "inflow, t/3 + (R0 - t - t/3)/2 < r < R0 - t - 0.02): artificial viscosity "
                 "heats the converging cold flow before the shock reaches it.\n")
    elif fam == "sedov":
        L.append("`rho_l1_mean` is the volume-weighted mean |rho - rho_exact| over r < 1.5 R "
                 "of the formulation's own density (DISPH: q/u, which a cold particle next to "
                 "hot ones overestimates by up to the energy contrast); the SPH mass density "
                 "sum m W of the same particles (one estimator for every formulation: where "
                 "the mass went) and the shock radius error |R_peak - R| / R (peak of the "
                 "binned own density):\n")
        L.append("| case | scheme | settings | rho_l1_mean (own) | mass-density L1 | R error |")
        L.append("|---|---|---|---|---|---|")
        for r in base:
            e = r["extras"]
            L.append("| %s | %s | %s | %s | %s | %s |" % (
                r["case"], r["scheme"], _variant(r), _g(r["error"]), _g(e.get("rho_mass_l1_mean")),
                _g(e.get("shock_radius_error"), 2)))
        L.append("")
    elif fam == "stream":
        L.append("The shocked plateau (|x| < t/6, exact rho = %s, u = %s); with fixed wall "
                 "particles momentum is not conserved (the wall absorbs it: P drift ~ 0.8) and "
                 "energy only approximately (the wall's share of the pair terms is not "
                 "applied):\n" % (_g(base[0]["extras"].get("rho_shocked_exact"), 4) if base else "-",
                                  _g(base[0]["extras"].get("u_shocked_exact"), 4) if base else "-"))
        L.append("| case | scheme | settings | rho plateau | u plateau |")
        L.append("|---|---|---|---|---|")
        for r in base:
            L.append("| %s | %s | %s | %s | %s |" % (
                r["case"], r["scheme"], _variant(r) or "-", _g(r["extras"].get("rho_shocked")),
                _g(r["extras"].get("u_shocked"))))
        L.append("")
    elif fam == "scale":
        L.append("| case | scheme | max rel. diff | worst field | rho | P | u | v | x |")
        L.append("|---|---|---|---|---|---|---|---|---|")
        for r in base:
            e = r["extras"]
            L.append("| %s | %s | %s | %s | %s |" % (
                r["case"], r["scheme"], _g(r["error"], 2), e.get("worst_field", "?"),
                " | ".join(_g(e.get("diff_" + f), 2) for f in ("rho", "p", "u", "vel", "pos"))))
        L.append("")
        p2 = [r for r in base if "_2^" in r["case"]]
        exact = sorted({r["scheme"] for r in p2} - {r["scheme"] for r in p2 if r["error"] != 0})
        inexact = [r for r in p2 if r["error"] != 0]
        if p2:
            L.append("With a power-of-two factor every input is scaled exactly: %s reproduce%s "
                     "the scale-1 run bitwise (difference 0: no scale-dependent constant); %s."
                     % (", ".join(exact) or "no formulation", "s" if len(exact) == 1 else "",
                        "the others differ by at most %s (%s)" % (
                            _g(max(r["error"] for r in inexact), 2),
                            ", ".join(sorted({r["scheme"] for r in inexact})))
                        + (": GDISPH's Z = P^zeta dV goes through pow(), which is not exactly "
                           "homogeneous in rounding" if all("gdisph" in r["scheme"]
                                                            for r in inexact) else "")
                        if inexact else "so do all"))
        over = [r for r in base if r["error"] > 1e-12]
        if over:
            L.append("\nAbove 1e-12: %s.  The inputs of the two runs differ by rounding "
                     "(for a factor that is not a power of two the scaled masses are rounded, "
                     "1e-30 m is not exact; GDISPH's pow() rounds differently for any factor), "
                     "and the flow amplifies that 1e-16 difference over the run; the worst "
                     "field is then the velocity, which in the square is noise seeded at "
                     "round-off (so |dv| / max |v| is the most sensitive measure), while rho, P "
                     "and x stay closer." % "; ".join(
                         "%s %s %s (%s)" % (r["case"], r["scheme"], _g(r["error"], 2),
                                            r["extras"].get("worst_field")) for r in over))
        ctrl = {(r["case"].rsplit("_", 1)[0], r["scheme"]): r for r in base
                if r["case"].endswith("_1+2^-52")}
        pairs = [(r, ctrl.get((r["case"].rsplit("_", 1)[0], r["scheme"]))) for r in over
                 if not r["case"].endswith("_1+2^-52")]
        pairs = [(r, c) for r, c in pairs if c is not None and c["error"] > 0]
        if pairs:
            ratio = [r["error"] / c["error"] for r, c in pairs]
            L.append("\nThe control `*_1+2^-52` is the same problem at scale 1 with the masses "
                     "moved by one rounding step: it differs from the unperturbed run by %s - %s "
                     "over these formulations, and each scaled run above 1e-12 lies within a "
                     "factor %s - %s of its control.  So a difference of a few 1e-11 is what the "
                     "flow makes of a single rounding in the inputs, not a dependence on the "
                     "scale: an agreement to 1e-12 in every field is not a well-posed demand "
                     "for this run (rho, P, u and x do agree to about 1e-12 and below)."
                     % (_g(min(c["error"] for _, c in pairs), 2),
                        _g(max(c["error"] for _, c in pairs), 2),
                        _g(min(ratio), 2), _g(max(ratio), 2)))
        L.append("")
    elif fam == "blob":
        labs = []
        for r in base:
            if r["scheme"] not in labs:
                labs.append(r["scheme"])
        L.append("Surviving cloud fraction (Agertz et al. 2007: rho > 0.64 rho_cloud and "
                 "u < 0.9 u_wind) at the end:\n")
        L.append("| case | " + " | ".join(labs) + " |")
        L.append("|---|" + "---|" * len(labs))
        for c in cases:
            cells = []
            for lab in labs:
                rr = [r for r in base if r["case"] == c.name and r["scheme"] == lab]
                cells.append(_g(rr[0]["extras"].get("surviving_fraction"), 3) if rr else "-")
            L.append("| %s | %s |" % (c.name, " | ".join(cells)))
        L.append("")
    elif fam == "degenerate":
        for r in base:
            if r["case"] == "u_floor":
                L.append("u_floor %s: E_clipped / E(0) = %s, energy not accounted for %s.\n" % (
                    r["scheme"], _g(r["extras"].get("e_clipped_rel")), _g(r["error"], 2)))
    clipped = [r for r in records if r["family"] == fam and
               abs(r["extras"].get("e_clipped_rel", 0.0) or 0.0) > 1e-12 and fam != "degenerate"]
    if clipped:
        L.append("Energy added by clipped kicks (E_clipped / |E(0)|, part of the E drift): " +
                 "; ".join("%s %s %s" % (r["case"], r["scheme"], _g(r["extras"]["e_clipped_rel"], 2))
                           for r in clipped) + ".\n")
    return L


# ---------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------


def records_from_json(path):
    """The records of a run's stability.json (no profiles), for write_markdown."""
    with open(path) as f:
        d = json.load(f)
    recs = []
    for r in d["runs"]:
        r = dict(r)
        for k in ("t_reached", "min_u", "energy_error", "momentum_error", "error", "wall_s"):
            try:
                r[k] = float(r[k])
            except (TypeError, ValueError):
                r[k] = float("nan")
        for k in ("n", "completed", "nan_count"):
            r[k] = int(r[k])
        r["message"] = r.get("message") or ""
        r["profile"] = {}
        recs.append(r)
    return recs, d.get("quick", False), d.get("total_s", float("nan"))


def markdown_only(out, cases=None, forms=None, threads=1):
    """Re-write DIR/STABILITY.md from DIR/stability.json and the PNGs there
    (no runs; the text follows the current code)."""
    records, quick, total = records_from_json(os.path.join(out, "stability.json"))
    names = []
    for r in records:
        if r["case"] not in names:
            names.append(r["case"])
    cases = [c for c in (cases or all_cases()) if c.name in names]
    if forms is None:
        labs = []
        for r in records:
            if not r.get("rescue_of") and r["scheme"] not in labs:
                labs.append(r["scheme"])
        forms = tuple(ALL_FORMS[x] for x in labs if x in ALL_FORMS)
    plots = {}
    for fam in _families(cases) + ["summary"]:
        p = os.path.join(out, "stability_%s.png" % fam)
        if os.path.exists(p):
            plots[fam] = p
    return write_markdown(records, cases, forms, os.path.join(out, "STABILITY.md"), quick, total,
                          plots, threads)


def add_arguments(parser):
    parser.add_argument("--quick", action="store_true", help="small resolutions (a few minutes)")
    parser.add_argument("--out", default="stability", help="output directory (default: stability)")
    parser.add_argument("--cases", default=None,
                        help="comma-separated case names, families or globs (default: all)")
    parser.add_argument("--forms", default=None,
                        help="comma-separated formulation labels (default: ssph, disph, gdisph; "
                        "full mode adds the _gradh variants)")
    parser.add_argument("--threads", type=int, default=1, help="OpenMP threads (default 1)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNGs")
    parser.add_argument("--no-rescue", action="store_true",
                        help="do not retry failed runs with the rescue settings")
    parser.add_argument("--markdown-only", action="store_true",
                        help="no runs: re-write DIR/STABILITY.md from DIR/stability.json")
    return parser


def run_from_args(args):
    forms = None
    if args.forms:
        labs = [s.strip() for s in args.forms.split(",") if s.strip()]
        unknown = [s for s in labs if s not in ALL_FORMS]
        if unknown:
            raise SystemExit("unknown formulation(s) %s; known: %s" % (
                ", ".join(unknown), ", ".join(ALL_FORMS)))
        forms = tuple(ALL_FORMS[s] for s in labs)
    cases = select_cases(args.cases)
    if args.markdown_only:
        print(markdown_only(args.out, cases, forms, args.threads))
        return 0
    run_suite(quick=args.quick, out=args.out, cases=cases, forms=forms, threads=args.threads,
              plots=not args.no_plots, rescue=not args.no_rescue)
    return 0


def main(argv=None):
    p = add_arguments(argparse.ArgumentParser(prog="python -m disph.stability",
                                              description=__doc__.splitlines()[0]))
    return run_from_args(p.parse_args(argv))


if __name__ == "__main__":
    import sys

    sys.exit(main())
