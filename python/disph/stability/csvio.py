"""The suite's files of record: stability.csv (the columns of :data:`COLUMNS`,
a contract other tools read) and stability.json (every run with its extras)."""
from __future__ import annotations

import csv
import json
import math

import numpy as np

#: the CSV columns (a contract: other tools read them; never rename)
COLUMNS = ("case", "scheme", "settings", "n", "completed", "t_reached", "nan_count", "min_u",
           "energy_error", "momentum_error", "error_name", "error", "wall_s", "message")


def _num(v, fmt="%.6g"):
    if v is None:
        return ""
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    if math.isnan(f):
        return "nan"
    return fmt % f


def csv_row(rec):
    return [rec["case"], rec["scheme"], rec["settings"], "%d" % rec["n"], "%d" % rec["completed"],
            _num(rec["t_reached"], "%.8g"), "%d" % rec["nan_count"], _num(rec["min_u"], "%.6e"),
            _num(rec["energy_error"], "%.6e"), _num(rec["momentum_error"], "%.6e"),
            rec["error_name"], _num(rec["error"], "%.6e") if rec["error_name"] else "",
            _num(rec["wall_s"], "%.3f"), " | ".join(rec["message"].splitlines())]


def write_csv(records, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in records:
            w.writerow(csv_row(r))
    return path


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _jsonable(v):
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, (np.floating, float)):
        f = float(v)
        return f if math.isfinite(f) else str(f)
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, np.ndarray):
        return None
    return v


def write_json(records, path, quick, total):
    runs = []
    for r in records:
        d = {k: r[k] for k in COLUMNS}
        d["family"] = r["family"]
        d["rid"] = r.get("rid")
        d["rescue_id"] = r.get("rescue_id")
        d["rescue_of"] = r.get("rescue_of", "")
        d["rescue_what"] = r.get("rescue_what", "")
        d["extras"] = r["extras"]
        runs.append(_jsonable(d))
    with open(path, "w") as f:
        json.dump({"quick": quick, "total_s": total, "runs": runs}, f, indent=1)
    return path


def records_from_json(path):
    """The records of a run's stability.json (no profiles), for write_markdown."""
    with open(path) as f:
        d = json.load(f)
    recs = []
    for r in d["runs"]:
        r = dict(r)
        for k in ("t_reached", "min_u", "energy_error", "momentum_error", "error", "wall_s"):
            try:
                r[k] = float(r[k])
            except (TypeError, ValueError):
                r[k] = float("nan")
        for k in ("n", "completed", "nan_count"):
            r[k] = int(r[k])
        r["message"] = r.get("message") or ""
        r["profile"] = {}
        recs.append(r)
    return recs, d.get("quick", False), d.get("total_s", float("nan"))
