"""The report's figures: ``<problem>_work_precision.png`` (error against wall
time) and ``<problem>_convergence.png`` (error against n, fitted orders)."""
from __future__ import annotations

import math
import os

import numpy as np

from .csvio import series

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

