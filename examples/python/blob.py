#!/usr/bin/env python3
"""Blob test (Agertz et al. 2007): a cloud (density contrast 10) in a Mach 2.7
wind.  Plots the surviving cloud mass fraction (rho > 0.64 rho_cl and
u < 0.9 u_wind) against t/tau_KH for SSPH and DISPH, and projections.
Usage: python examples/python/blob.py [--n 3] [--out DIR]
"""
import os

import numpy as np

import _common
from disph import analysis, scenes
from disph.analysis import plotting


def main():
    p = _common.parser(__doc__.splitlines()[0], n_default=3, quick_n=1)
    args = _common.resolve(p.parse_args(), "blob", quick_t=0.05)
    sc0 = scenes.blob(n=args.n)
    t_end = args.t_end or sc0.t_end
    tau = sc0.metadata["tau_kh"]
    times = list(np.linspace(0, t_end, 11)[1:])
    sims = _common.run_schemes(lambda: scenes.blob(n=args.n, t_end=t_end), args, output_times=times)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    finals = []
    for scheme, sim in sims.items():
        snaps = _common.snapshots(sim)
        t = [s.time / tau for s in snaps]
        f = [analysis.blob_surviving_fraction(s["rho"], s["u"], s["mass"], s.metadata) for s in snaps]
        print("%s: surviving fraction %.3f at t = %.2f tau_KH" % (scheme, f[-1], t[-1]))
        ax.plot(t, f, "o-", label=scheme)
        finals.append(snaps[-1])
    ax.set_xlabel("t / tau_KH")
    ax.set_ylabel("surviving cloud mass fraction")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = os.path.join(args.out, "blob_mass.png")
    fig.savefig(path, dpi=110)
    print(path)
    print(plotting.projection_3d(finals, os.path.join(args.out, "blob_maps.png"), axis=2))


if __name__ == "__main__":
    main()
