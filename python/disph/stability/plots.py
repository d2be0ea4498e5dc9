"""The figures: one per family (drawn by the family's ``plot`` hook, with the
helpers here) and the summary heat map of every case x formulation."""
from __future__ import annotations

import math
import os

import numpy as np

from .case import families_of
from .records import _label, _rescued, _variant, short_reason

_COLOURS = {"ssph": "#1f77b4", "disph": "#d62728", "gdisph": "#2ca02c", "ssph_gradh": "#17becf",
            "disph_gradh": "#ff7f0e", "gdisph_gradh": "#9467bd"}


def _plt():
    from .._optional import require

    mpl = require("matplotlib")
    mpl.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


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
    """stability_<family>.png for every family of `cases` that draws one, and
    stability_summary.png; returns {family name or "summary": path}."""
    plt = _plt()
    paths = {}
    for fam in families_of(cases):
        if fam.plot is None:
            continue
        fc = [c for c in cases if c.family is fam]
        p = os.path.join(out, "stability_%s.png" % fam.name)
        try:
            fam.plot(plt, records, fc, p, quick)
            paths[fam.name] = p
        except Exception as e:  # noqa: BLE001 -- one broken figure must not lose the rest
            print("plot %s failed: %s: %s" % (fam.name, type(e).__name__, e))
    p = os.path.join(out, "stability_summary.png")
    plot_summary(plt, records, cases, p)
    paths["summary"] = p
    return paths


def _grid(plt, k, w=5.0, h=3.6, ncol=None):
    ncol = ncol or min(3, k)
    nrow = int(math.ceil(k / ncol))
    fig, axs = plt.subplots(nrow, ncol, figsize=(w * ncol, h * nrow), squeeze=False)
    for ax in axs.ravel()[k:]:
        ax.set_visible(False)
    return fig, axs.ravel()


def _labels_in(records, cases):
    """The formulation labels of the base runs of `cases`, in record order."""
    names = {c.name for c in cases}
    labels = []
    for r in records:
        if r["case"] in names and not r.get("rescue_of") and r["scheme"] not in labels:
            labels.append(r["scheme"])
    return labels


def plot_summary(plt, records, cases, path):
    """The heat map: completed / failed per (case, settings) and formulation."""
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
