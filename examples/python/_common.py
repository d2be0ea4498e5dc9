"""Helpers shared by the example scripts: argument parsing and running one
scene with several schemes into DIR/<scheme>/ (snapshots + conserved.csv)."""
import argparse
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def parser(description, n_default, quick_n, t_default=None):
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--out", default=None, help="output directory")
    p.add_argument("--n", type=int, default=None, help="resolution (default %d)" % n_default)
    p.add_argument("--t-end", type=float, default=None, dest="t_end")
    p.add_argument("--threads", type=int, default=0)
    p.add_argument("--kernel", default="cubic")
    p.add_argument("--schemes", default="ssph,disph")
    p.add_argument("--quick", action="store_true", help="tiny, short run (smoke test)")
    p.set_defaults(_n_default=n_default, _quick_n=quick_n)
    return p


def resolve(args, name, quick_t):
    if args.n is None:
        args.n = args._quick_n if args.quick else args._n_default
    if args.quick and args.t_end is None:
        args.t_end = quick_t
    if args.out is None:
        args.out = os.path.join("out", name + ("_quick" if args.quick else ""))
    os.makedirs(args.out, exist_ok=True)
    return args


def run_schemes(make_scene, args, params=None, output_times=None, schemes=None):
    """Run the scene once per scheme; returns {scheme: Simulation (closed)}."""
    import disph

    sims = {}
    for scheme in (schemes or args.schemes.split(",")):
        sc = make_scene()
        d = os.path.join(args.out, scheme)
        sim = disph.Simulation(sc, scheme=scheme, kernel=args.kernel, threads=args.threads, out_dir=d,
                               t_end=args.t_end, output_times=output_times, progress=sys.stderr.isatty(),
                               params=params)
        t0 = time.perf_counter()
        sim.run()
        h = sim.history
        print("%-6s %-6s %7d particles %6d steps %7.1f s  energy drift %+.2e" % (
            sc.name, scheme, sc.n, h[-1]["step"], time.perf_counter() - t0,
            (h[-1]["etot"] - h[0]["etot"]) / abs(h[0]["etot"])))
        sim.close()
        sims[scheme] = sim
    return sims


def snapshots(sim):
    from disph import snapshot

    return [snapshot.read_snapshot(p) for p in sim.snapshot_files]
