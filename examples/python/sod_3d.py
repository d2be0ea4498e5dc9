#!/usr/bin/env python3
"""3D Sod shock tube (periodic elongated box, cubic lattices 1/n and 2/n),
SSPH and DISPH against the exact solution (all particles plotted against x).
Usage: python examples/python/sod_3d.py [--n 64] [--out DIR]
"""
import os

import _common
from disph import scenes
from disph.analysis import plotting


def main():
    p = _common.parser(__doc__.splitlines()[0], n_default=64, quick_n=16)
    args = _common.resolve(p.parse_args(), "sod3d", quick_t=0.02)
    sims = _common.run_schemes(lambda: scenes.sod_3d(n=args.n), args)
    finals = [_common.snapshots(s)[-1] for s in sims.values()]
    print(plotting.sod_profiles(finals, os.path.join(args.out, "sod3d_profiles.png"),
                                title="3D Sod, n = %d, t = %.3g" % (args.n, finals[0].time)))


if __name__ == "__main__":
    main()
