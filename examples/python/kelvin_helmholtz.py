#!/usr/bin/env python3
"""Kelvin-Helmholtz instability (contrast 2, or --contrast 8), SSPH and DISPH:
density maps and the seeded mode amplitude (McNally et al. 2012) against
linear theory sigma = k dv sqrt(rho1 rho2)/(rho1 + rho2).
Usage: python examples/python/kelvin_helmholtz.py [--n 128] [--contrast 2]
       [--balsara] [--out DIR]
"""
import os

import numpy as np

import _common
from disph import analysis, scenes
from disph.analysis import plotting


def main():
    p = _common.parser(__doc__.splitlines()[0], n_default=128, quick_n=16)
    p.add_argument("--contrast", type=float, default=2.0)
    p.add_argument("--amplitude", type=float, default=0.025)
    p.add_argument("--balsara", action="store_true", help="use the Balsara switch")
    args = _common.resolve(p.parse_args(), "kh", quick_t=0.05)
    t_end = args.t_end or 3.0
    times = list(np.arange(0.05, t_end + 1e-9, 0.05))
    params = {"av_balsara": 1} if args.balsara else None
    make = lambda: scenes.kelvin_helmholtz(n=args.n, contrast=args.contrast, amplitude=args.amplitude,
                                           t_end=t_end)
    sims = _common.run_schemes(make, args, params=params, output_times=times)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.5))
    maps = []
    meta = None
    for scheme, sim in sims.items():
        snaps = _common.snapshots(sim)
        meta = snaps[0].metadata
        t = np.array([s.time for s in snaps])
        a = np.array([analysis.kh_mode_amplitude(s["pos"], s["vel"], s["mass"], s["rho"]) for s in snaps])
        rate = analysis.fit_growth_rate(t, a, 0.2, min(1.0, t_end))
        print("%s: growth rate %.3f (linear theory %.3f)" % (scheme, rate, meta["growth_rate"]))
        ax.semilogy(t, a, label="%s (fit %.2f)" % (scheme, rate))
        maps.extend(snaps[i] for i in np.linspace(0, len(snaps) - 1, 4).astype(int))
    tt = np.linspace(0, min(1.0, t_end), 50)
    ax.semilogy(tt, 0.5 * args.amplitude * np.exp(meta["growth_rate"] * tt), "k--",
                label="linear theory %.2f" % meta["growth_rate"])
    ax.set_xlabel("t")
    ax.set_ylabel("mode amplitude")
    ax.set_ylim(1e-3, 1)
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = os.path.join(args.out, "kh_growth.png")
    fig.savefig(path, dpi=110)
    print(path)
    print(plotting.density_maps_2d(maps, os.path.join(args.out, "kh_maps.png"), ncols=4,
                                   title="KH contrast %g, n = %d" % (args.contrast, args.n)))


if __name__ == "__main__":
    main()
