"""work_precision.csv: writing, reading, and the series the plots and the
markdown draw from.  The columns are a contract (``CSV_COLUMNS``)."""
from __future__ import annotations

import csv

import numpy as np

from .measures import fit_order

CSV_COLUMNS = ("problem", "scheme", "kernel", "n", "threads", "wall_s", "lib_s", "steps",
               "error_name", "error")


def write_csv(records, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_COLUMNS)
        for r in records:
            for name, err in r["errors"].items():
                w.writerow([r["problem"], r["scheme"], r["kernel"], r["n"], r["threads"],
                            "%.6g" % r["wall_s"], "%.6g" % r["lib_s"], r["steps"], name,
                            "%.6e" % err])


def read_csv(path):
    """Rows of a work_precision.csv as dicts with typed values."""
    out = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            row["n"] = int(row["n"])
            row["threads"] = int(row["threads"])
            row["steps"] = int(row["steps"])
            for k in ("wall_s", "lib_s", "error"):
                row[k] = float(row[k])
            out.append(row)
    return out


def series(records, problem, scheme, error_name):
    """(n, wall_s, error) arrays of one formulation's ladder, in ladder order."""
    rs = [r for r in records if r["problem"] == problem and r["scheme"] == scheme]
    rs.sort(key=lambda r: r["n"])
    n = np.array([r["n"] for r in rs], dtype=float)
    w = np.array([r["wall_s"] for r in rs], dtype=float)
    e = np.array([r["errors"].get(error_name, np.nan) for r in rs], dtype=float)
    return n, w, e


def fitted_orders(records, problems, forms):
    """{(problem, scheme, error_name): order}."""
    out = {}
    for p in problems:
        for f in forms:
            for en in p.error_names:
                n, _, e = series(records, p.name, f.label, en)
                if len(n):
                    out[(p.name, f.label, en)] = fit_order(n, e)
    return out

