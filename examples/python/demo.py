#!/usr/bin/env python3
"""libdisph demo: the hydrostatic square with SSPH and DISPH (SSPH rounds the
square off through spurious surface tension, DISPH keeps it) and a 1D Sod
shock tube against the exact solution.  Writes PNGs to --out and prints
their paths.  About a minute on 2 cores with the defaults.
Usage: python examples/python/demo.py --out DIR [--n 48] [--t-end 8]
"""
import argparse
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import disph  # noqa: E402
from disph import analysis, scenes  # noqa: E402
from disph.analysis import plotting  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="demo_out")
    p.add_argument("--n", type=int, default=48, help="hydrostatic square resolution")
    p.add_argument("--t-end", type=float, default=8.0, dest="t_end")
    p.add_argument("--sod-n", type=int, default=400, dest="sod_n")
    p.add_argument("--threads", type=int, default=0)
    p.add_argument("--quick", action="store_true")
    args = p.parse_args()
    if args.quick:
        args.n, args.t_end, args.sod_n = 16, 0.2, 64
    os.makedirs(args.out, exist_ok=True)
    print("libdisph %s (%s)" % (disph.version_string(), disph.build_info()))
    t_start = time.perf_counter()
    pngs = []

    # --- hydrostatic square, both schemes
    times = list(np.linspace(0, args.t_end, 5)[1:])
    maps = []
    shape = {}
    for scheme in ("ssph", "disph"):
        sc = scenes.hydrostatic_square(n=args.n, t_end=args.t_end)
        d = os.path.join(args.out, "square_" + scheme)
        sim = disph.Simulation(sc, scheme=scheme, threads=args.threads, out_dir=d, output_times=times,
                               progress=sys.stderr.isatty())
        t0 = time.perf_counter()
        sim.run()
        sim.close()
        snaps = [disph.snapshot.read_snapshot(f) for f in sim.snapshot_files]
        lo, hi = sc.metadata["inner_index"]
        shape[scheme] = [(s.time, analysis.square_shape(s["pos"][lo:hi])) for s in snaps]
        h = sim.history
        print("square %-5s n=%d: %d particles, %d steps, %.1f s, squareness %.3f, corner ratio %.3f, "
              "energy drift %+.1e" % (scheme, args.n, sc.n, h[-1]["step"], time.perf_counter() - t0,
                                      shape[scheme][-1][1]["squareness"],
                                      shape[scheme][-1][1]["corner_ratio"],
                                      (h[-1]["etot"] - h[0]["etot"]) / h[0]["etot"]))
        maps.extend(snaps[i] for i in (0, len(snaps) // 2, len(snaps) - 1))
    pngs.append(plotting.density_maps_2d(maps, os.path.join(args.out, "square_maps.png"), ncols=3,
                                         title="hydrostatic square: SSPH (top) vs DISPH (bottom)"))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for scheme, rows in shape.items():
        ax.plot([t for t, _ in rows], [s["corner_ratio"] for _, s in rows], "o-", label=scheme)
    ax.axhline(np.sqrt(2), color="k", ls="--", label="square")
    ax.axhline(1, color="k", ls=":", label="disc")
    ax.set_xlabel("t")
    ax.set_ylabel("corner ratio of the dense region")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    pngs.append(os.path.join(args.out, "square_shape.png"))
    fig.savefig(pngs[-1], dpi=110)
    plt.close(fig)

    # --- Sod shock tube, both schemes
    finals = []
    for scheme in ("ssph", "disph"):
        sc = scenes.sod_1d(n=args.sod_n, t_end=0.05 if args.quick else 0.2)
        sim = disph.Simulation(sc, scheme=scheme, threads=args.threads,
                               out_dir=os.path.join(args.out, "sod_" + scheme), progress=False)
        sim.run()
        sim.close()
        s = disph.snapshot.read_snapshot(sim.snapshot_files[-1])
        finals.append(s)
        print("sod    %-5s n=%d: L1(rho) = %.5f" % (scheme, args.sod_n,
                                                    analysis.sod_l1(s["pos"], s["rho"], s["mass"], s.time,
                                                                    s.metadata)))
    pngs.append(plotting.sod_profiles(finals, os.path.join(args.out, "sod_profiles.png")))
    print("demo finished in %.1f s; figures:" % (time.perf_counter() - t_start))
    for pth in pngs:
        print(os.path.abspath(pth))


if __name__ == "__main__":
    main()
