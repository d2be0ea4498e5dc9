#!/usr/bin/env python3
"""Hydrostatic square (Saitoh & Makino 2013): a density-4 square in density-1
gas at equal pressure.  SSPH's spurious surface tension rounds the square;
DISPH keeps it.  Plots density maps side by side and the shape measures
(hull/bbox 'squareness', diagonal/axis 'corner ratio') against time.
Usage: python examples/python/hydrostatic_square.py [--n 64] [--t-end 8] [--out DIR]
"""
import os

import numpy as np

import _common
from disph import analysis, scenes
from disph.analysis import plotting


def main():
    p = _common.parser(__doc__.splitlines()[0], n_default=64, quick_n=16)
    args = _common.resolve(p.parse_args(), "square", quick_t=0.2)
    t_end = args.t_end or 8.0
    times = list(np.linspace(0, t_end, 5)[1:])
    sims = _common.run_schemes(lambda: scenes.hydrostatic_square(n=args.n, t_end=t_end), args,
                               output_times=times)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    all_snaps = {k: _common.snapshots(s) for k, s in sims.items()}
    rows = []
    for scheme, snaps in all_snaps.items():
        rows.extend(snaps[i] for i in np.linspace(0, len(snaps) - 1, 4).astype(int))
    print(plotting.density_maps_2d(rows, os.path.join(args.out, "square_maps.png"), ncols=4,
                                   title="hydrostatic square, n = %d (top: %s)" % (args.n, args.schemes)))
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    for scheme, snaps in all_snaps.items():
        lo, hi = snaps[0].metadata["inner_index"]
        t = [s.time for s in snaps]
        sh = [analysis.square_shape(s["pos"][lo:hi]) for s in snaps]
        axs[0].plot(t, [x["squareness"] for x in sh], "o-", label=scheme)
        axs[1].plot(t, [x["corner_ratio"] for x in sh], "o-", label=scheme)
        print("%s: squareness %.3f corner ratio %.3f at t = %.3g" % (
            scheme, sh[-1]["squareness"], sh[-1]["corner_ratio"], t[-1]))
    axs[0].axhline(np.pi / 4, color="k", ls=":", label="disc")
    axs[1].axhline(np.sqrt(2), color="k", ls="--", label="square")
    axs[1].axhline(1.0, color="k", ls=":", label="disc")
    axs[0].set_ylabel("hull area / bounding box")
    axs[1].set_ylabel("corner ratio")
    for ax in axs:
        ax.set_xlabel("t")
        ax.legend()
        ax.grid(alpha=0.3)
    fig.tight_layout()
    path = os.path.join(args.out, "square_shape.png")
    fig.savefig(path, dpi=110)
    print(path)


if __name__ == "__main__":
    main()
