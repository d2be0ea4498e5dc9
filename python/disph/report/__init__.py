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

from ..core import SCHEME_IDS, scheme_info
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


#: in full mode the ideal-gas problems leave these schemes out: those that
#: reduce to another one for an ideal gas (scheme_info's
#: ideal_gas_equivalent: DISPH_EOS is DISPH; the quick report runs both, and
#: tests/python/test_report.py checks that their errors are identical)
FULL_SKIP_IDEAL = tuple(n for n in SCHEME_IDS if scheme_info(n)["ideal_gas_equivalent"])


def problem_formulations(problem, forms, quick, schemes=None):
    """The formulations `problem` is run with: those it accepts, in full mode
    without FULL_SKIP_IDEAL on ideal-gas problems unless `schemes` names
    them."""
    out = problem.formulations(forms)
    if not quick and problem.ideal_gas and not schemes:
        out = [f for f in out if f.scheme not in FULL_SKIP_IDEAL]
    return out


def _load():
    try:
        return os.getloadavg()[0]
    except (AttributeError, OSError):
        return float("nan")


def run_report(quick=False, out="report", threads=1, kernel="cubic", problems=None,
               schemes=None, log=print):
    """Run the report and write every output into ``out``; returns
    {'records', 'csv', 'report', 'plots', 'orders'}."""
    t0 = time.perf_counter()
    load0 = _load()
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
        pforms = problem_formulations(p, forms, quick, schemes)
        records += run_problem(p, pforms, quick=quick, threads=threads, kernel=kernel, log=log)
        if p.probe is not None and kernel == "cubic":
            probes[p.name] = p.probe(pforms, quick, threads)
            if log:
                log("%-7s %s" % (p.name, probes[p.name]))
    total = time.perf_counter() - t0
    meta = _meta(quick, threads, kernel, out, total)
    meta["probes"] = probes
    meta["load"] = [load0, _load()]
    meta["parts"] = [{"problems": [p.name for p in plist], "total_s": total, "load": meta["load"],
                      "date": meta["date"]}]
    return write_outputs(records, plist, forms, meta, out, log=log)


def write_outputs(records, plist, forms, meta, out, log=print):
    """work_precision.csv, the PNGs, runs.json and REPORT.md from run records."""
    os.makedirs(out, exist_ok=True)
    csv_path = os.path.join(out, "work_precision.csv")
    write_csv(records, csv_path)
    orders = fitted_orders(records, plist, forms)
    # runs.json before the figures and the markdown, so that a report can be
    # re-written from it (--merge) whatever happens after
    with open(os.path.join(out, "runs.json"), "w") as f:
        json.dump({"meta": meta, "runs": records,
                   "orders": [{"problem": a, "scheme": b, "error_name": c, "order": o}
                              for (a, b, c), o in orders.items()]},
                  f, indent=1, default=float)
    mode_text = " (quick mode)" if meta["mode"] == "quick" else ""
    plots = {}
    for p in plist:
        plots[p.name] = plot_problem(p, records, forms, orders, out, mode_text)
        if p.extra_plots is not None:
            plots[p.name] = plots[p.name] + list(p.extra_plots(p, records, forms, out,
                                                               mode_text))
    md = write_report_md(os.path.join(out, "REPORT.md"), records, plist, forms, orders, meta, plots)
    if log:
        log("report written to %s (%s): %s, %s, %d PNGs" % (
            out, meta["total time"], csv_path, md, sum(len(v) for v in plots.values())))
    return {"records": records, "csv": csv_path, "report": md, "plots": plots, "orders": orders}


def merge_runs(paths, out, log=print):
    """Write the outputs from the runs.json of earlier runs (parts of one
    report run side by side, e.g. with --problems): their records in the
    report's problem order, their probes, and their parts in the meta."""
    runs, metas = [], []
    for path in paths:
        if os.path.isdir(path):
            path = os.path.join(path, "runs.json")
        with open(path) as f:
            d = json.load(f)
        runs += d["runs"]
        m = d["meta"]
        if not m.get("parts"):
            m["parts"] = [{"problems": sorted({r["problem"] for r in d["runs"]}),
                           "total_s": float(str(m.get("total time", "nan")).split()[0]),
                           "load": None, "date": m.get("date")}]
        metas.append(m)
    modes = {m["mode"] for m in metas}
    if len(modes) != 1:
        raise ValueError("cannot merge quick and full runs (%s)" % ", ".join(sorted(modes)))
    names = [n for n in PROBLEMS if any(r["problem"] == n for r in runs)]
    seen = set()
    records = []
    for n in names:
        for r in runs:
            if r["problem"] != n:
                continue
            key = (r["problem"], r["scheme"], r["n"])
            if key in seen:
                raise ValueError("run %s %s n = %d appears twice" % key)
            seen.add(key)
            records.append(r)
    labels = {r["scheme"] for r in records}
    forms = [f for f in formulations() if f.label in labels]
    meta = dict(metas[0])
    meta["out"] = out
    meta["probes"] = {}
    meta["parts"] = []
    for m in metas:
        meta["probes"].update(m.get("probes", {}))
        meta["parts"] += m.get("parts", [])
    total = sum(p["total_s"] for p in meta["parts"]) if meta["parts"] else float("nan")
    meta["total time"] = ("%.0f s" % total if len(meta["parts"]) == 1 else
                          "%.0f s (the sum of %d parts run side by side)" % (total, len(meta["parts"])))
    meta["merged"] = True
    return write_outputs(records, [PROBLEMS[n] for n in names], forms, meta, out, log=log)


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
    parser.add_argument("--merge", default=None, metavar="DIR[,DIR...]",
                        help="run nothing: write the report into --out from the runs.json of "
                             "earlier runs (parts run side by side with --problems)")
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

    if getattr(args, "merge", None):
        merge_runs(args.merge.split(","), args.out, log=log)
        return 0
    run_report(quick=args.quick, out=args.out, threads=args.threads, kernel=args.kernel,
               problems=problems, schemes=schemes, log=log)
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m disph report",
                                description="work-precision report (error against run time)")
    add_arguments(p)
    return run_from_args(p.parse_args(argv))


