#!/usr/bin/env python3
"""Rayleigh-Taylor instability with walls of fixed particles and constant
gravity (parameter ext_acc_y), SSPH and DISPH side by side, each started from
its own SPH hydrostatic balance, with the scene's kernel and parameters
(Wendland C6, 80 neighbours, Cullen & Dehnen switch) unless --kernel is given.
Usage: python examples/python/rayleigh_taylor.py [--n 64] [--t-end 5] [--out DIR]
"""
import os

import numpy as np

import _common
from disph import scenes
from disph.analysis import plotting


def main():
    p = _common.parser(__doc__.splitlines()[0], n_default=64, quick_n=32)
    p.set_defaults(kernel=None)
    args = _common.resolve(p.parse_args(), "rt", quick_t=0.05)
    t_end = args.t_end or scenes.RT_T_END
    defaults = scenes.RT_DEFAULTS
    args.kernel = args.kernel or defaults["kernel"]
    sims = _common.run_schemes(lambda: scenes.rayleigh_taylor(n=args.n, t_end=t_end), args,
                               params=dict(defaults["params"]),
                               output_times=list(np.linspace(0, t_end, 4)[1:]))
    snaps = []
    for sim in sims.values():
        snaps.extend(_common.snapshots(sim))
    print(plotting.density_maps_2d(snaps, os.path.join(args.out, "rt_maps.png"), ncols=4,
                                   title="Rayleigh-Taylor, n = %d, %s kernel" % (args.n, args.kernel)))


if __name__ == "__main__":
    main()
