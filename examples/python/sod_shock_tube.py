#!/usr/bin/env python3
"""1D Sod shock tube, SSPH and DISPH against the exact Riemann solution.

Shows: both schemes capture shock and rarefaction alike (same viscosity);
DISPH removes SSPH's pressure blip at the contact discontinuity.  Prints the
L1 density error of each scheme.  Usage:
    python examples/python/sod_shock_tube.py [--n 400] [--variant classic|sm13] [--out DIR]
"""
import os

import _common
from disph import analysis, scenes
from disph.analysis import plotting


def main():
    p = _common.parser(__doc__.splitlines()[0], n_default=400, quick_n=64)
    p.add_argument("--variant", default="classic", choices=list(scenes.SOD_VARIANTS))
    args = _common.resolve(p.parse_args(), "sod1d", quick_t=0.05)
    sims = _common.run_schemes(lambda: scenes.sod_1d(n=args.n, variant=args.variant), args)
    finals = [_common.snapshots(s)[-1] for s in sims.values()]
    for s in finals:
        l1 = analysis.sod_l1(s["pos"], s["rho"], s["mass"], s.time, s.metadata)
        print("L1(rho) %s = %.5f" % (s.scheme, l1))
    path = plotting.sod_profiles(finals, os.path.join(args.out, "sod_profiles.png"),
                                 title="Sod (%s), n = %d, t = %.3g" % (args.variant, args.n, finals[0].time))
    print(path)


if __name__ == "__main__":
    main()
