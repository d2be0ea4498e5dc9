"""Stability suite: every formulation on the problems that break SPH codes.

    python -m disph stability [--quick] [--out DIR] [--cases PATTERNS] [--forms LABELS]

Each case is run with each formulation (``ssph``, ``disph``, ``gdisph``
without grad-h terms; in full mode also the ``*_gradh`` variants) and must
either complete -- no NaN, u > 0, with its energy and momentum drift and,
where an exact answer exists, its error against it -- or stop with the
library's error naming the particle and the cause.  A run the library stops
is retried with each setting that might save it (grad-h terms, the Cullen &
Dehnen viscosity switch, zeta = 0.5 < 1 for DISPH), so the report can say
what a formulation needs to survive; Sedov runs with individual time steps
with and without the limiter.  ``--markdown-only`` re-writes STABILITY.md
from an earlier run's stability.json.  Written to DIR (default ``stability``):

* ``stability.csv`` -- one row per run, the columns of :data:`COLUMNS`;
* ``stability_<family>.png`` -- one figure per case family (profiles against
  the exact solutions per formulation) and ``stability_summary.png`` (heat
  map: completed / failed per case and formulation);
* ``stability.json`` -- every run with the case's extra diagnostics;
* ``STABILITY.md`` -- the section for report/REPORT.md: the case x
  formulation table, the errors, drifts and wall times, the failures with
  their messages and what rescued them.

Conventions
-----------
n
    the number of particles of the run (all particles, walls included).
energy_error
    (E(t) - E(0)) / |E(0)| with E = E_kin + E_therm + E_pot,ext from
    ``disph_get_stat``, the raw drift: energy that clipped kicks (U_FLOOR or
    the u/2 clip) added is part of it and is listed separately in the json
    and the markdown (``e_clipped``).
momentum_error
    |P(t) - P(0)| / max(sum m |v| at 0, at t): the momentum drift over the
    momentum present.  Fixed wall particles absorb momentum: not conserved
    there by construction.
L1 errors
    ``rho_l1`` = sum_i |rho_i - rho_exact(x_i)| m_i / rho_i over the stated
    region (the integral of |rho - rho_exact| over x, per unit area in 2D/3D
    where stated), with the formulation's own density; ``*_rel_l1`` the
    volume-weighted mean of |f / f_exact - 1|.

Layout of the package
---------------------
One module per case family, all of the same shape: each defines its
:class:`~disph.stability.case.Family` (title, figure, notes, findings) and
its :class:`~disph.stability.case.Case` objects (build, measure, variants,
reference) and registers them (:func:`~disph.stability.case.register`):
``toro``, ``leblanc`` (both on the two-state tube of ``tube``), ``noh``,
``sedov``, ``square``, ``kh``, ``stream``, ``slab``, ``blob``, ``scale``,
``degenerate``, imported in that order below: the order of the cases and
of the CSV rows.  Common modules: ``case`` (the case type and the
registry), ``common`` (L1 measures, lattice helpers), ``forms`` (the
formulations run), ``runner`` (one run with its budget, the rescues, the
suite), ``csvio`` (the CSV contract and the json), ``plots``, ``markdown``
(STABILITY.md), ``records`` (what a run record says in words).  A new
family is one module: its cases and hooks, and its import below.
"""
from __future__ import annotations

import argparse

# the case families, in the suite's order (importing one registers its cases)
from . import (toro, leblanc, noh, sedov, square, kh, stream, slab, blob,  # noqa: F401
               scale, degenerate)
from .blob import BLOB_N, BLOB_T  # noqa: F401
from .case import Case, Family, Measure, Setup, all_cases, register  # noqa: F401
from .common import l1_integral, rel_l1  # noqa: F401
from .csvio import (COLUMNS, csv_row, read_csv, records_from_json, write_csv,  # noqa: F401
                    write_json)
from .forms import ALL_FORMS, FORMS_FULL, FORMS_QUICK, forms_for  # noqa: F401
from .kh import KH_N, KH_T_QUICK  # noqa: F401
from .leblanc import LEBLANC_N, _leblanc_build  # noqa: F401
from .markdown import markdown_only, write_markdown  # noqa: F401
from .noh import NOH_N, NOH_T, noh_exact, noh_scene  # noqa: F401
from .plots import make_plots  # noqa: F401
from .records import settings_string, short_reason  # noqa: F401
from .runner import BUDGET, RESCUES, run_one, run_suite, select_cases  # noqa: F401
from .scale import SCALE_SOD_N, SCALE_SQUARE_N, SCALES  # noqa: F401
from .sedov import SEDOV_CONTRASTS, SEDOV_N, SEDOV_T  # noqa: F401
from .slab import SLAB_DROP, SLAB_N, SLAB_T_DROP  # noqa: F401
from .square import SQUARE_N, SQUARE_T  # noqa: F401
from .stream import STREAM_N, STREAM_T, stream_scene  # noqa: F401
from .toro import TORO, TORO_N, _toro_build  # noqa: F401
from .tube import tube_exact, two_state_tube  # noqa: F401


def add_arguments(parser):
    parser.add_argument("--quick", action="store_true", help="small resolutions (a few minutes)")
    parser.add_argument("--out", default="stability", help="output directory (default: stability)")
    parser.add_argument("--cases", default=None,
                        help="comma-separated case names, families or globs (default: all)")
    parser.add_argument("--forms", default=None,
                        help="comma-separated formulation labels (default: ssph, disph, gdisph; "
                        "full mode adds the _gradh variants)")
    parser.add_argument("--threads", type=int, default=1, help="OpenMP threads (default 1)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNGs")
    parser.add_argument("--no-rescue", action="store_true",
                        help="do not retry failed runs with the rescue settings")
    parser.add_argument("--markdown-only", action="store_true",
                        help="no runs: re-write DIR/STABILITY.md from DIR/stability.json")
    return parser


def run_from_args(args):
    forms = None
    if args.forms:
        labs = [s.strip() for s in args.forms.split(",") if s.strip()]
        unknown = [s for s in labs if s not in ALL_FORMS]
        if unknown:
            raise SystemExit("unknown formulation(s) %s; known: %s" % (
                ", ".join(unknown), ", ".join(ALL_FORMS)))
        forms = tuple(ALL_FORMS[s] for s in labs)
    cases = select_cases(args.cases)
    if args.markdown_only:
        print(markdown_only(args.out, cases, forms, args.threads))
        return 0
    run_suite(quick=args.quick, out=args.out, cases=cases, forms=forms, threads=args.threads,
              plots=not args.no_plots, rescue=not args.no_rescue)
    return 0


def main(argv=None):
    p = add_arguments(argparse.ArgumentParser(prog="python -m disph.stability",
                                              description=__doc__.splitlines()[0]))
    return run_from_args(p.parse_args(argv))
