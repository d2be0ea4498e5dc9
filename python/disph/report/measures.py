"""Error measures and ladder statistics shared by the problems."""
from __future__ import annotations

import math

import numpy as np

from ..analysis import mass_density  # noqa: F401  (re-exported: disph.report.mass_density)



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



