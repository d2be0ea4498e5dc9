"""Pressure-equilibrium squares (2D) at density contrasts 10, 100, 1000."""
from __future__ import annotations

import numpy as np

from .. import scenes as _scenes
from ..analysis import square_shape
from .case import Case, Family, Measure, Setup, register
from .common import _volume, rel_l1
from .plots import _labels_in
from .records import _base_records, short_reason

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


def _plot_square(plt, records, cases, path, quick):
    labels = _labels_in(records, cases)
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


FAMILY = Family("square", "pressure-equilibrium squares (2D)", plot=_plot_square)

CASES = register(FAMILY, [Case("square_c%d" % c, FAMILY, _square_build(c), _square_measure)
                          for c in (10, 100, 1000)])
