"""Number formatting and record look-ups shared by the markdown of every
problem."""
from __future__ import annotations

import numpy as np


def _g(x, digits=3):
    if x is None or not np.isfinite(x):
        return "n/a"
    return "%.*g" % (digits, x)


def _short(msg, k=160):
    return msg if len(msg) <= k else msg[:k - 3] + "..."


def _last(records, problem, scheme):
    rs = [r for r in records if r["problem"] == problem and r["scheme"] == scheme and r["ok"]]
    return max(rs, key=lambda r: r["n"]) if rs else None
