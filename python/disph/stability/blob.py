"""The blob (3D): a cold cloud in a hot wind, its surviving fraction."""
from __future__ import annotations

import numpy as np

from .. import scenes as _scenes
from ..analysis import blob_surviving_fraction
from .case import Case, Family, Measure, Setup, register
from .plots import _COLOURS, _labels_in
from .records import _base_records, _g, short_reason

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


def _plot_blob(plt, records, cases, path, quick):
    labels = _labels_in(records, cases)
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


def _blob_notes(base, cases):
    L = []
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
    return L


FAMILY = Family("blob", "the blob (3D)", plot=_plot_blob, notes=_blob_notes)

CASES = register(FAMILY, [Case("blob_m%g" % mach, FAMILY, _blob_build(mach), _blob_measure)
                          for mach in (2.7, 10)])
