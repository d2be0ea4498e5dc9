"""Command line: ``python -m disph run|plot|scenes|report``.

  python -m disph scenes
  python -m disph run <scene> [--scheme ssph|disph|gdisph|disph_eos] [--kernel K] [--n N]
                      [--t-end T] [--out DIR] [--threads T] [--n-out K]
                      [--param name=value ...] [--no-progress]
  python -m disph run --ics FILE.hdf5 [--params FILE.yml] [--out DIR] ...
  python -m disph run --restart DIR/snapshot_NNNN.hdf5 [--t-end T]
  python -m disph plot DIR [--out PNGDIR] [--compare DIR2]
  python -m disph report [--quick] [--out DIR] [--threads T]
  python -m disph stability [--quick] [--out DIR] [--cases C,...] [--forms F,...]

``run`` takes the formulation, kernel and parameters that the scene names
in ``Scene.defaults`` (Rayleigh-Taylor: DISPH, Wendland C6 with 80
neighbours, Cullen & Dehnen switch) unless --scheme, --kernel or --param say
otherwise, and DISPH with the cubic kernel for scenes that name none.
``run`` writes DIR/snapshot_NNNN.hdf5 (SWIFT layout; 0000 = initial state)
and DIR/conserved.csv; ``plot`` writes PNGs (profiles against the exact
solution for Sod and Sedov, density maps for 2D/3D, conservation drift).
"""
from __future__ import annotations

import argparse
import sys

from .core import SCHEME_IDS, scheme_info
# the configuration `run` uses for a scene lives with the scenes (disph.cli.run_configuration
# is the same function)
from .scenes.registry import run_configuration  # noqa: F401


def _parse_param(s):
    if "=" not in s:
        raise argparse.ArgumentTypeError("--param needs name=value, got %r" % s)
    k, v = s.split("=", 1)
    try:
        return k.strip(), float(v)
    except ValueError:
        return k.strip(), v.strip()


def build_parser():
    p = argparse.ArgumentParser(prog="python -m disph", description="libdisph test problems")
    sub = p.add_subparsers(dest="command", required=True)

    sc = sub.add_parser("scenes", help="list the available scenes (description, particles, cost)")
    sc.add_argument("--measure", action="store_true",
                    help="run every scene with its defaults (1 thread) and record particle count, "
                    "steps and wall time in scene_costs.json (takes minutes)")
    sc.add_argument("--budget", type=float, default=None, metavar="S",
                    help="with --measure: stop a run after S seconds and record the cost "
                    "projected to t_end from the part measured")
    sc.add_argument("names", nargs="*", help="with --measure: only these scenes")

    r = sub.add_parser("run", help="run a scene, writing snapshots and conserved.csv")
    r.add_argument("scene", nargs="?", default=None)
    r.add_argument("--ics", default=None, help="initial conditions (SWIFT/GADGET HDF5 layout)")
    r.add_argument("--params", default=None, help="parameter file (YAML) for --ics")
    r.add_argument("--restart", default=None,
                   help="continue from a snapshot with a checkpoint (bitwise, same library)")
    r.add_argument("--scheme", default=None, choices=list(SCHEME_IDS),
                   help="formulation (default: the scene's own, else disph)")
    r.add_argument("--kernel", default=None, help="kernel (default: the scene's, else cubic)")
    r.add_argument("--n", type=int, default=None, help="resolution (scene-specific meaning)")
    r.add_argument("--t-end", type=float, default=None, dest="t_end")
    r.add_argument("--out", default="out", help="output directory (default: out)")
    r.add_argument("--threads", type=int, default=0, help="OpenMP threads (0 = default)")
    r.add_argument("--n-out", type=int, default=None, dest="n_out",
                   help="number of equally spaced snapshots (default: the scene's times)")
    r.add_argument("--param", action="append", type=_parse_param, default=[],
                   help="library parameter name=value (repeatable), e.g. av_balsara=1; "
                   "added to the scene's default parameters (and overriding them)")
    r.add_argument("--set", action="append", type=_parse_param, default=[], dest="scene_set",
                   help="scene option name=value (repeatable), e.g. --set rho_in=10 for square; "
                   "see help(disph.scenes.<function>) for a scene's options")
    r.add_argument("--no-progress", action="store_true")
    r.add_argument("--mpi", action="store_true",
                   help="distributed run over the MPI ranks (launch with mpirun -n P; needs "
                        "mpi4py: pip install 'disph[mpi]')")
    r.add_argument("--mpi-weights", default=None, dest="mpi_weights", metavar="W0,W1,...",
                   help="with --mpi: the share of particles per rank (default equal)")
    r.add_argument("--units", default=None, metavar="U_M,U_L,U_t",
                   help="cgs values of the code units of mass, length and time for the snapshots "
                   "(default: dimensionless snapshots)")

    pl = sub.add_parser("plot", help="plot a run directory to PNGs")
    pl.add_argument("dir")
    pl.add_argument("--out", default=None, help="where PNGs go (default: DIR)")
    pl.add_argument("--compare", action="append", default=[], metavar="DIR2",
                    help="another run of the same scene (repeatable), drawn with DIR where the "
                    "figure compares runs (the blob's survival.png)")
    from .report import add_arguments as _report_arguments

    rp = sub.add_parser("report", help="work-precision report: error against run time "
                        "for every formulation on the verification problems")
    _report_arguments(rp)
    from .stability import add_arguments as _stability_arguments

    _stability_arguments(sub.add_parser("stability", help="stability suite: every formulation "
                                        "on the hard cases, complete or a clear error"))
    return p


def unsuitable(scene, scheme, zeta=None):
    """The reason a formulation is known to fail on this scene (from the
    report), or None: DISPH with zeta = 1 (disph, and disph_eos for an ideal
    gas) on a point explosion."""
    point_explosion = scene.metadata.get("reference") == "sedov" or scene.name == "sedov"
    info = scheme_info(scheme)
    zeta1 = info["zeta"] == 1.0 or (info["zeta_param"] and zeta == 1.0)
    if point_explosion and zeta1 and not getattr(scene, "materials", None):
        return ("%s (zeta = 1) fails on a point explosion: the cold gas next to the hot centre is "
                "heated ahead of the shock and the density error does not fall with resolution "
                "(see the report's Sedov section); use --scheme gdisph (zeta 0.1) or ssph"
                % scheme)
    return None


def _terminate_as_interrupt(signum, frame):  # SIGTERM ends a run like Ctrl-C
    raise KeyboardInterrupt


def _run_mpi(args, scene, scheme, kernel, params, times, dt_max, units):
    """run SCENE --mpi: the distributed driver (disph.mpi) on every rank."""
    try:
        from .mpi import MPIRun, import_mpi

        import_mpi()
    except ImportError as e:
        print("run: %s" % e, file=sys.stderr)
        return 2
    weights = None
    if args.mpi_weights:
        weights = [float(x) for x in args.mpi_weights.split(",")]
    run = MPIRun(scene, scheme=scheme, kernel=kernel, threads=args.threads, out_dir=args.out,
                 output_times=times, dt_max=dt_max, params=params, units=units,
                 rank_weights=weights)
    if run.rank == 0:
        print(scene.summary())
        print("%s, %s kernel, %d MPI ranks" % (scheme, kernel, run.size))
    run.run(progress=not args.no_progress)
    h = run.history
    if run.rank == 0:
        e0, e1 = h[0]["etot"], h[-1]["etot"]
        t = run.timing
        print("%d steps to t = %.6g in %.2f s on %d ranks (communication %.2f s, rebuilds %.2f s, "
              "ghost retries %d); energy drift %.3e; snapshots in %s" % (
                  h[-1]["step"], h[-1]["time"], run.wall_seconds, run.size, t["comm"],
                  t["rebuild"], run.retries, (e1 - e0) / abs(e0) if e0 else e1 - e0, run.out_dir))
    run.close()
    return 0


def main(argv=None):
    args = build_parser().parse_args(argv)
    if args.command in ("run", "report"):
        import signal

        try:
            signal.signal(signal.SIGTERM, _terminate_as_interrupt)
        except ValueError:  # not the main thread
            pass
    if args.command == "scenes":
        import textwrap

        from .scenes import costs as scene_costs
        from .scenes import describe

        if args.measure:
            scene_costs.measure(names=args.names or None, progress=print,
                                budget_s=args.budget)
        costs = scene_costs.load()
        for name, doc in describe():
            c = costs.get(name)
            setup = scene_costs.setup_line(name)
            cost = ("measured at these defaults: " + scene_costs.describe_cost(c)
                    if c and c.get("setup") == setup else "cost not measured")
            print("%s\n%s\n%s\n%s\n" % (name, textwrap.fill(doc, 96, initial_indent="    ",
                                                            subsequent_indent="    "),
                                         "    " + setup, "    [" + cost + "]"))
        return 0
    if args.command == "plot":
        from .analysis.plotting import plot_directory

        for path in plot_directory(args.dir, args.out, compare=args.compare):
            print(path)
        return 0
    if args.command == "run":
        import numpy as np

        from .scenes import get_scene
        from .simulation import Simulation

        if sum(x is not None for x in (args.scene, args.ics, args.restart)) != 1:
            print("run: give exactly one of a scene name, --ics FILE or --restart SNAPSHOT",
                  file=sys.stderr)
            return 2
        if args.mpi and args.restart is not None:
            print("run: --mpi does not restart from checkpoints", file=sys.stderr)
            return 2
        if args.restart is not None:
            sim = Simulation.restart(args.restart, t_end=args.t_end, threads=args.threads,
                                     progress=not args.no_progress,
                                     out_dir=args.out if args.out != "out" else None)
            scene, scheme, kernel, params = sim.scene, sim.scheme, sim.kernel, {}
        else:
            dt_max = np.inf
            if args.ics is not None:
                from . import runfiles

                params = runfiles.read_params(args.params) if args.params else {}
                scheme, kernel, dt_max = runfiles.run_settings(params)
                scene = runfiles.read_ics(args.ics, params, kernel=args.kernel or kernel)
                if args.t_end is not None:
                    scene.t_end = args.t_end
            else:
                kw = {"n": args.n}
                kw.update(dict(args.scene_set))
                if args.t_end is not None:
                    kw["t_end"] = args.t_end
                try:
                    scene = get_scene(args.scene, **kw)
                except TypeError as e:  # an unknown --set name
                    print("run: %s" % e, file=sys.stderr)
                    return 2
                scheme = kernel = None
            times = None
            if args.n_out:
                times = list(np.linspace(0, scene.t_end, args.n_out + 1)[1:])
            units = None
            if args.units:
                try:
                    units = tuple(float(x) for x in args.units.split(","))
                    assert len(units) == 3
                except (ValueError, AssertionError):
                    print("run: --units needs three numbers U_M,U_L,U_t (cgs), got %r" % args.units,
                          file=sys.stderr)
                    return 2
            if args.ics is None:  # the scene's defaults, then the user's choices
                scheme, kernel, params = run_configuration(scene, args.scheme, args.kernel,
                                                           args.param)
            else:
                scheme, kernel = args.scheme or scheme, args.kernel or kernel
                params = dict(args.param)
            if args.mpi:
                return _run_mpi(args, scene, scheme, kernel, params, times, dt_max, units)
            sim = Simulation(scene, scheme=scheme, kernel=kernel, threads=args.threads,
                             out_dir=args.out, output_times=times,
                             progress=not args.no_progress, params=params,
                             dt_max=dt_max, units=units)
        print(scene.summary())
        warn = unsuitable(scene, scheme, sim.ctx.get_param("zeta"))
        if warn:
            print("warning: " + warn, file=sys.stderr)
        print("%s, %s kernel%s" % (scheme, kernel, "".join(
            ", %s = %g" % (k, v) if isinstance(v, (int, float)) else ", %s = %s" % (k, v)
            for k, v in params.items())))
        try:
            sim.run()
        except KeyboardInterrupt:
            files = sim.snapshot_files
            print("interrupted at t = %.6g after %d steps; %s" % (
                sim.time, sim.steps, "the last complete snapshot is %s" % files[-1] if files
                else "no snapshot was written"), file=sys.stderr)
            sim.close()
            return 130
        finally:
            if not sim.ctx.closed:
                sim.close()
        h = sim.history
        e0, e1 = h[0]["etot"], h[-1]["etot"]
        print("%d steps to t = %.6g in %.2f s; energy drift %.3e; snapshots in %s" % (
            h[-1]["step"], h[-1]["time"], sim.wall_seconds, (e1 - e0) / abs(e0) if e0 else e1 - e0,
            sim.out_dir))
        return 0
    if args.command == "report":
        from .report import run_from_args

        return run_from_args(args)
    if args.command == "stability":
        from .stability import run_from_args as _stability_run

        return _stability_run(args)
    return 2


if __name__ == "__main__":
    sys.exit(main())
