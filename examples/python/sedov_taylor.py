#!/usr/bin/env python3
"""Sedov-Taylor point explosion in 3D against the similarity solution
(disph.exact.sedov): radial density, velocity and pressure; the shock radius of
each scheme is printed next to R = xi0 (E t^2/rho)^(1/5).
Usage: python examples/python/sedov_taylor.py [--n 32] [--out DIR]
"""
import os

import numpy as np

import _common
from disph import scenes
from disph.analysis import plotting
from disph.exact import sedov


def main():
    p = _common.parser(__doc__.splitlines()[0], n_default=32, quick_n=10)
    args = _common.resolve(p.parse_args(), "sedov", quick_t=0.002)
    sims = _common.run_schemes(lambda: scenes.sedov_taylor(n=args.n), args)
    finals = [_common.snapshots(s)[-1] for s in sims.values()]
    for s in finals:
        r = np.linalg.norm(s["pos"], axis=1)
        R_num = r[np.argmax(s["rho"])]
        print("%s: radius of the density peak %.4f, Sedov R = %.4f" % (
            s.scheme, R_num, sedov.shock_radius(s.time, s.metadata["energy"], s.metadata["rho"],
                                               s.metadata["gamma"])))
    print(plotting.sedov_profiles(finals, os.path.join(args.out, "sedov_profiles.png")))
    print(plotting.projection_3d(finals, os.path.join(args.out, "sedov_maps.png")))


if __name__ == "__main__":
    main()
