"""Gresho-Chan vortex in 2D (``gresho``): a steady rotating flow; the exact
answer is the initial state."""
from __future__ import annotations

import dataclasses

import numpy as np

from .. import scenes as _scenes
from ..exact import gresho as _gresho
from .measures import l1_mean
from .problem import Problem

def gresho_errors(scene, state):
    """L1 (volume-weighted mean over r < 0.5) of the azimuthal velocity
    against the steady profile."""
    r, vphi, _ = _gresho.polar(state["pos"], state["vel"], scene.metadata["centre"])
    vol = scene.mass / state["rho"]
    sel = r < 0.5
    return ({"vphi_l1": l1_mean(vphi, _gresho.gresho_velocity(r), vol, sel)},
            {"vphi_peak": float(np.max(vphi[sel]))})


def _gresho_measure(scene, res, quick, threads, **_):
    return gresho_errors(scene, res.state)


def _gresho_text(quick, sc):
    m = sc.metadata
    return (
        "2D Gresho-Chan vortex (`disph.scenes.gresho_chan`): periodic box [-0.5, 0.5)^2, "
        "rho = %g, v_phi = 5r (r < 0.2), 2 - 5r (0.2 <= r < 0.4), 0 outside, pressure in "
        "balance with P(0) = %g, gamma = %.4g, n x n square lattice, run to t = %g (%.2f "
        "orbits at the velocity peak r = 0.2).  The exact answer is the initial state."
        % (m["rho"], m["p0"], m["gamma"], sc.t_end, sc.t_end / m["orbit_time_peak"]))


GRESHO_MEASURE_TEXT = (
    "`vphi_l1`: volume-weighted mean |v_phi - v_phi,exact(r)| over r < 0.5.")


GRESHO = Problem(
    name="gresho", title="Gresho-Chan vortex, 2D",
    error_names=("vphi_l1",),
    error_labels={"vphi_l1": "L1 azimuthal velocity, r < 0.5"},
    ladder_full=(32, 48, 64, 96, 128),
    ladder_quick=(24, 32, 48),
    build=lambda n, q: _scenes.gresho_chan(n=n, t_end=1.0),
    t_end=lambda sc, q: sc.t_end,
    measure=_gresho_measure, resolution=lambda sc: int(round(np.sqrt(sc.n))),
    setup_text=_gresho_text, measure_text=GRESHO_MEASURE_TEXT)

#: the viscosity switch of the gresho_switch variant (DISPH_AV_SWITCH_CULLEN)
GRESHO_SWITCH_PARAMS = {"av_switch": 2}

GRESHO_SWITCH = dataclasses.replace(
    GRESHO, name="gresho_switch", title="Gresho-Chan vortex, 2D, Cullen-Dehnen switch",
    setup_text=lambda q, sc: (
        "The Gresho-Chan vortex above with the **Cullen & Dehnen (2010) viscosity switch** "
        "(`av_switch = 2`: per-particle alpha between av_alpha_min = 0.02 and av_alpha_max "
        "= 2, raised where the flow starts converging, the shear limiter keeping it low in "
        "the rotating flow), everything else the same.  " + _gresho_text(q, sc)),
    params=dict(GRESHO_SWITCH_PARAMS), family="gresho")

PROBLEMS = (GRESHO, GRESHO_SWITCH)
