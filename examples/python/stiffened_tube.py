#!/usr/bin/env python3
"""Stiffened-gas (water-like) shock tube, gamma = 4.4, p_inf = 1 (scaled
Saurel & Abgrall 1999 water): density, velocity and pressure profiles of
SSPH, GDISPH and DISPH_EOS against the exact solution
(disph.exact.stiffened), and the L1 errors.
Usage: python examples/python/stiffened_tube.py [--n 400] [--out DIR]
"""
import os

import numpy as np

import _common
import _eos
from disph import scenes
from disph.analysis import eos as eos_analysis


def main():
    p = _common.parser(__doc__.splitlines()[0], n_default=400, quick_n=100)
    p.set_defaults(schemes="ssph,gdisph,disph_eos")
    args = _common.resolve(p.parse_args(), "stiffened_tube", quick_t=None)
    make = lambda: scenes.stiffened_tube(n=args.n, t_end=args.t_end or 0.1)  # noqa: E731
    sc = make()
    schemes = args.schemes.split(",")
    states, info = _eos.run_states(make, schemes, [sc.t_end], args.threads)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    xe = np.linspace(0.0, 1.0, 2001)
    rho_e, v_e, p_e = eos_analysis.stiffened_tube_solution(xe, sc.t_end, sc.metadata)
    fig, axs = plt.subplots(1, 3, figsize=(14, 4))
    for s in schemes:
        t, st = states[s][-1]
        x = st["pos"][:, 0]
        right = x >= 0
        o = np.argsort(x[right])
        for ax, f in zip(axs, (st["rho"], st["vel"][:, 0], st["p"])):
            ax.plot(x[right][o], f[right][o], ".", ms=3, label=s)
        e, extra = eos_analysis.tube_errors(sc, st, t)
        print(_eos.drift_line(sc, s, info[s]))
        print("%-10s L1 rho %.4g  v %.4g  p %.4g   p* %+.2e relative" % (
            s, e["rho_l1"], e["v_l1"], e["p_l1"], extra["p_star_rel"]))
    for ax, f, name in zip(axs, (rho_e, v_e, p_e), ("density", "velocity", "pressure")):
        ax.plot(xe, f, "k-", lw=1, label="exact")
        ax.set_xlabel("x (right half of the periodic tube)")
        ax.set_title(name)
        ax.grid(alpha=0.3)
    axs[0].legend()
    fig.suptitle("stiffened-gas tube, gamma 4.4, p_inf 1, n = %d, t = %g" % (args.n, sc.t_end))
    fig.tight_layout()
    path = os.path.join(args.out, "stiffened_tube_profiles.png")
    fig.savefig(path, dpi=110)
    print(path)


if __name__ == "__main__":
    main()
