"""Helpers the case families share: lattice arrays, h guesses, L1 measures."""
from __future__ import annotations

import numpy as np

from .. import kernels as _kernels


def _vec(n):
    return np.zeros((n, 3))


def _h1d(dx, ngb=4.0):
    return _kernels.h_guess(1.0 / np.asarray(dx, dtype=float), 1, ngb)


def _wave_extent(rs):
    w = rs.wave_speeds()
    s = [w["left_head"], w["left_tail"], w["contact"], w["right_tail"], w["right_head"]]
    return min(s), max(s)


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
