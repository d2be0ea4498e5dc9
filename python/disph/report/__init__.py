"""Work-precision report: error against run time for every formulation on
the problems with known answers.

    python -m disph report [--quick] [--out report/] [--threads 1]
    (or python -m disph.report ...)

Every verification problem is run at a ladder of resolutions for every
formulation the loaded library offers (each scheme of ``disph.SCHEME_IDS``,
without and with grad-h terms: ``ssph``, ``ssph_gradh``, ``disph``,
``disph_gradh``, and any scheme added later), the error against the exact or
reference answer is measured, and the run is timed (whole-run wall time with
``time.perf_counter`` and the library's own ``DISPH_STAT_LIB_SECONDS``).
Written to the output directory:

* ``work_precision.csv`` -- columns
  ``problem,scheme,kernel,n,threads,wall_s,lib_s,steps,error_name,error``,
  one row per (problem, scheme, n, error_name);
* ``<problem>_work_precision.png`` (error against wall time, points labelled
  with n) and ``<problem>_convergence.png`` (error against n, fitted order in
  the legend) for every problem;
* ``runs.json`` -- every run with its details (particle count, measured shock
  radius, growth rate, failures, ...);
* ``REPORT.md`` -- tables, plots, fitted orders and the which-is-cheapest
  sentences, all filled in from the numbers of this run.

Layout of the package
---------------------
One module per problem family, all of the same shape: each defines its
:class:`~disph.report.problem.Problem` objects (how to build the scene at
resolution n, the end time, the error measure, the section text, extra table
columns and observations) and lists them in ``PROBLEMS``:
``sod`` (sod1d, sod3d, sod3d_ngb100), ``sedov``, ``square``, ``gresho``,
``kh`` (kh, kh_c2_balsara), ``rt``, ``eos`` (contact_eos, stiffened_tube,
impact_1d, impact_1d_2kms), ``kh_mcnally``.  Common modules: ``runner``
(formulations, running and timing one scene, one ladder), ``measures`` (L1,
fitted orders, time to reach an accuracy), ``csvio`` (the CSV contract),
``plots``, ``markdown`` (REPORT.md).

Conventions used throughout
---------------------------
n
    the resolution per dimension: particles per unit length in the problem's
    reference region (Sod: the high-density state; Sedov: the lattice, box
    length 1; square: the outer gas; Kelvin-Helmholtz: the ambient gas;
    Gresho: the uniform lattice).  This is the ``n`` column of the CSV.
L1
    a volume-weighted mean absolute deviation,
    ``sum_i |f_i - f_exact(x_i)| V_i / sum_i V_i`` with ``V_i = m_i / rho_i``
    (the formulation's own density unless stated), over the region stated
    per problem.
fitted order
    minus the least-squares slope of ln(error) against ln(n) over the
    ladder (n per dimension, so first order means error ~ h ~ 1/n).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

from . import eos, gresho, kh, kh_mcnally, rt, sedov, sod, square
from .csvio import CSV_COLUMNS, fitted_orders, read_csv, series, write_csv  # noqa: F401
from .eos import (_impact_measure, _impact_sample_times, _impact_sampler,  # noqa: F401
                  EOS_EXTRA_COLUMNS)
from .fmt import _g, _last, _short  # noqa: F401
from .gresho import gresho_errors  # noqa: F401
from .kh import kh_errors, kh_sample_times, kh_sampler, kh_window  # noqa: F401
from .kh_mcnally import (KH_MCNALLY_REF_N, KH_MCNALLY_WINDOW,  # noqa: F401
                         kh_mcnally_common_density, kh_mcnally_error, kh_mcnally_reference,
                         kh_mcnally_run, kh_mcnally_sampler)
from .markdown import (TIMING_NOISE, _meta, cheapest_sentences, notes_sentences,  # noqa: F401
                       write_report_md)
from .measures import fit_order, l1_mean, mass_density, time_to_reach  # noqa: F401
from .plots import plot_problem  # noqa: F401
from .problem import Problem  # noqa: F401
from .rt import rt_errors, rt_sample_times, rt_sampler, rt_window  # noqa: F401
from .runner import Formulation, RunResult, formulations, run_problem, run_scene  # noqa: F401
from .sedov import (SEDOV_INJECT_NGB, SEDOV_R_WINDOW, SEDOV_T_END,  # noqa: F401
                    sedov_errors, sedov_shock_radius)
from .sod import SOD3D_CROSS, SOD3D_NGB_HIGH, sod_contact_window, sod_errors  # noqa: F401
from .square import SQUARE_GRID, colour_field, square_errors, square_shape_error  # noqa: F401

#: every problem, in report order (the order of the CSV rows and sections)
PROBLEMS = {p.name: p for mod in (sod, sedov, square, gresho, kh, rt, eos, kh_mcnally)
            for p in mod.PROBLEMS}


# ---------------------------------------------------------------------------
# The whole report
# ---------------------------------------------------------------------------


def run_report(quick=False, out="report", threads=1, kernel="cubic", problems=None,
               schemes=None, log=print):
    """Run the report and write every output into ``out``; returns
    {'records', 'csv', 'report', 'plots', 'orders'}."""
    t0 = time.perf_counter()
    os.makedirs(out, exist_ok=True)
    forms = formulations()
    if schemes:
        forms = [f for f in forms if f.label in schemes]
        if not forms:
            raise ValueError("no formulation matches %s" % schemes)
    plist = [PROBLEMS[p] for p in (problems or PROBLEMS)]
    records = []
    probes = {}
    for p in plist:
        records += run_problem(p, forms, quick=quick, threads=threads, kernel=kernel, log=log)
        if p.probe is not None and kernel == "cubic":
            probes[p.name] = p.probe(forms, quick, threads)
            if log:
                log("%-7s %s" % (p.name, probes[p.name]))
    csv_path = os.path.join(out, "work_precision.csv")
    write_csv(records, csv_path)
    orders = fitted_orders(records, plist, forms)
    mode_text = " (quick mode)" if quick else ""
    plots = {}
    for p in plist:
        plots[p.name] = plot_problem(p, records, forms, orders, out, mode_text)
    total = time.perf_counter() - t0
    meta = _meta(quick, threads, kernel, out, total)
    meta["probes"] = probes
    with open(os.path.join(out, "runs.json"), "w") as f:
        json.dump({"meta": meta, "runs": records,
                   "orders": [{"problem": a, "scheme": b, "error_name": c, "order": o}
                              for (a, b, c), o in orders.items()]},
                  f, indent=1, default=float)
    md = write_report_md(os.path.join(out, "REPORT.md"), records, plist, forms, orders, meta, plots)
    if log:
        log("report written to %s (%.0f s): %s, %s, %d PNGs" % (
            out, total, csv_path, md, sum(len(v) for v in plots.values())))
    return {"records": records, "csv": csv_path, "report": md, "plots": plots, "orders": orders}


# ---------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------


def add_arguments(parser):
    """The report's options (used by ``python -m disph report`` and
    ``python -m disph.report``)."""
    parser.add_argument("--quick", action="store_true",
                        help="small ladders (a few minutes; what CI runs)")
    parser.add_argument("--out", default="report", help="output directory (default: report)")
    parser.add_argument("--threads", type=int, default=1,
                        help="OpenMP threads per run (default 1, for fair timings)")
    parser.add_argument("--kernel", default="cubic", help="kernel (default cubic)")
    parser.add_argument("--problems", default=None,
                        help="comma-separated subset of %s" % ",".join(PROBLEMS))
    parser.add_argument("--schemes", default=None,
                        help="comma-separated subset of the formulations (e.g. ssph,disph)")
    return parser


def run_from_args(args):
    problems = args.problems.split(",") if args.problems else None
    if problems:
        bad = [p for p in problems if p not in PROBLEMS]
        if bad:
            print("unknown problem(s) %s; known: %s" % (", ".join(bad), ", ".join(PROBLEMS)),
                  file=sys.stderr)
            return 2
    schemes = args.schemes.split(",") if args.schemes else None

    def log(msg):
        print(msg, flush=True)

    run_report(quick=args.quick, out=args.out, threads=args.threads, kernel=args.kernel,
               problems=problems, schemes=schemes, log=log)
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m disph report",
                                description="work-precision report (error against run time)")
    add_arguments(p)
    return run_from_args(p.parse_args(argv))


