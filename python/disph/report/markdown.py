"""REPORT.md: the header, the headline table and one section per problem,
every number filled in from the run's records."""
from __future__ import annotations

import datetime
import os
import platform
import subprocess

import numpy as np

from .csvio import series
from .fmt import _g
from .measures import time_to_reach

#: relative wall-time difference below which two formulations are called
#: "equally cheap" in REPORT.md (timings on 2 shared cores are noisy)
TIMING_NOISE = 0.2


def _git_hash():
    try:
        here = os.path.dirname(os.path.abspath(__file__))
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=10)
        h = out.stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return (h + ("+dirty" if dirty else "")) if h else "unknown"
    except Exception:
        return "unknown"


def cheapest_sentences(problem, records, forms, error_name):
    """Data-driven sentences on which formulation is cheapest for a common
    accuracy of one error measure (empty list if no data)."""
    label = problem.error_labels.get(error_name, error_name)
    data = {}
    for f in forms:
        n, w, e = series(records, problem.name, f.label, error_name)
        if len(n) and np.isfinite(e).any():
            data[f.label] = (n, w, e)
    if not data:
        return []
    best = {k: np.nanmin(v[2]) for k, v in data.items()}
    target = max(best.values())
    times = {}
    for k, (n, w, e) in data.items():
        times[k] = time_to_reach(w, e, target)
    reached = sorted([k for k in times if times[k][1] != "not reached"], key=lambda k: times[k][0])
    s = []
    if reached:
        k0 = reached[0]
        parts = ["%s %s s%s" % (k, _g(times[k][0]), " (already at the smallest n)"
                                if times[k][1] == "first point" else "") for k in reached]
        txt = ("*%s*: every formulation reaches %s (the best accuracy of the least accurate "
               "formulation over its ladder); wall time needed: %s.  Cheapest: **%s**"
               % (label, _g(target), ", ".join(parts), k0))
        if len(reached) > 1:
            r = times[reached[1]][0] / times[k0][0] if times[k0][0] > 0 else float("nan")
            if np.isfinite(r) and r < 1 + TIMING_NOISE:
                txt += (", but the runner-up %s needs only %.2fx as long, within the timing "
                        "noise (~%d%%) of this machine" % (reached[1], r, round(100 * TIMING_NOISE)))
            else:
                txt += ", %.2fx faster than the runner-up %s" % (r, reached[1])
        s.append(txt + ".")
    # at the largest n of each formulation
    lastn = {k: (v[0][-1], v[1][-1], v[2][-1]) for k, v in data.items()}
    fin = {k: v for k, v in lastn.items() if np.isfinite(v[2])}
    if len(fin) >= 2:
        kb = min(fin, key=lambda k: fin[k][2])
        kw = max(fin, key=lambda k: fin[k][2])
        s.append("At the largest n the most accurate is %s (%s in %s s at n = %d), the least "
                 "accurate %s (%s in %s s), a factor %.2f in error." % (
                     kb, _g(fin[kb][2]), _g(fin[kb][1]), fin[kb][0], kw, _g(fin[kw][2]),
                     _g(fin[kw][1]), fin[kw][2] / fin[kb][2] if fin[kb][2] > 0 else float("nan")))
    return s


def _h_weight_text():
    """What the library's default h constraint is (DISPH_PARAM_H_WEIGHT)."""
    from ..core import param_default

    return ("the number density (DISPH_H_WEIGHT_NUMBER)" if int(param_default("h_weight")) == 1
            else "each formulation's own weight (DISPH_H_WEIGHT_SCHEME)")


def _overrides_text(problems):
    items = []
    for p in problems:
        bits = []
        if p.kernel:
            bits.append("kernel %s" % p.kernel)
        bits += ["%s = %g" % (k, v) for k, v in sorted(p.params.items())]
        if bits:
            items.append("`%s`: %s" % (p.name, ", ".join(bits)))
    return (", except in " + "; ".join(items)) if items else ""


def _sedov_t_end():
    from .sedov import SEDOV_T_END

    return SEDOV_T_END


def _load_text(meta):
    parts = meta.get("parts") or []
    bits = []
    for p in parts:
        ld = p.get("load")
        if ld:
            bits.append("%s: %.0f s, load average %s at its start and %s at its end" % (
                ", ".join(p["problems"]), p["total_s"], _g(ld[0], 2), _g(ld[1], 2)))
        else:
            bits.append("%s: %.0f s" % (", ".join(p["problems"]), p["total_s"]))
    if not bits:
        return ""
    txt = ("  This run was made on a 2-core machine shared by several jobs; "
           "the 1-minute load average (busy threads wanting a core) was measured: " if
           len(bits) == 1 else
           "  This report was run in %d parts side by side (each serial, one thread) on a "
           "2-core machine shared by several jobs, so every run had well under a whole core: "
           % len(bits))
    return txt + "; ".join(bits) + "."


def _settings_text(problem, default_kernel="cubic"):
    bits = ["kernel %s" % (problem.kernel or default_kernel)]
    bits += ["%s = %g" % (k, v) for k, v in sorted(problem.params.items())]
    if not problem.params:
        bits.append("the library's viscosity defaults")
    return ", ".join(bits)


def summary_rows(records, problems, forms):
    """One row per problem family: the accuracy target (the median over the
    family's ladders -- formulation x settings -- of their best error), the
    cheapest ladder to reach it, the runner-up and those that never do.
    Returns [dict]."""
    fams = {}
    for p in problems:
        fams.setdefault(p.family_name, []).append(p)
    rows = []
    for fam, ps in fams.items():
        en = ps[0].primary_error
        cands = []
        for p in ps:
            for f in forms:
                n, w, e = series(records, p.name, f.label, en)
                if len(n) and np.isfinite(e).any():
                    cands.append((p, f, n, w, e))
        if not cands:
            continue
        best = [float(np.nanmin(c[4])) for c in cands]
        target = float(np.median(best))
        timed = []
        for c in cands:
            t, how = time_to_reach(c[3], c[4], target)
            timed.append((t, how, c))
        reached = sorted([x for x in timed if x[1] != "not reached"], key=lambda x: x[0])
        rows.append({"family": fam, "title": ps[0].title, "error": en,
                     "label": ps[0].error_labels.get(en, en), "target": target,
                     "ladders": len(cands), "reached": reached,
                     "missed": [x[2] for x in timed if x[1] == "not reached"],
                     "variants": len(ps)})
    return rows


def _who(c, with_settings):
    p, f = c[0], c[1]
    return "%s (%s)" % (f.label, _settings_text(p)) if with_settings else f.label


def _tag(c, variants):
    """A ladder's short name: the formulation, and the variant's problem name
    where the family has several."""
    return "%s [%s]" % (c[1].label, c[0].name) if variants > 1 else c[1].label


def summary_sentence(row):
    if not row["reached"]:
        return ("no ladder reaches `%s` <= %s." % (row["error"], _g(row["target"])))
    t0, how0, c0 = row["reached"][0]
    txt = ("for `%s` <= %s (%s; the median best of its %d formulation x settings ladders) "
           "the cheapest is **%s** in %s s%s" % (
               row["error"], _g(row["target"]), row["label"], row["ladders"], _who(c0, True),
               _g(t0), " (already at its smallest n, an upper bound)" if how0 == "first point"
               else ""))
    if len(row["reached"]) > 1:
        t1, _, c1 = row["reached"][1]
        r = t1 / t0 if t0 > 0 else float("nan")
        who1 = _who(c1, c1[0] is not c0[0])
        if np.isfinite(r) and r < 1 + TIMING_NOISE:
            txt += ", tied within the timing noise with %s (%.2fx)" % (who1, r)
        else:
            txt += ", %.2fx faster than %s" % (r, who1)
    if row["missed"]:
        txt += "; %d of %d never reach it (%s)" % (
            len(row["missed"]), row["ladders"],
            ", ".join(_tag(c, row["variants"]) for c in row["missed"][:5])
            + (", ..." if len(row["missed"]) > 5 else ""))
    return txt + "."


def summary_lines(records, problems, forms):
    rows = summary_rows(records, problems, forms)
    if not rows:
        return []
    L = ["## Summary: the cheapest way to a given accuracy\n",
         "For each problem (with its variants: other kernels, neighbour numbers or viscosity "
         "settings), the accuracy asked for is the median over its formulation x settings "
         "ladders of the best error each reaches; the sentence names the ladder that gets "
         "there in the least wall time (interpolated in log-log between the rungs around "
         "the target) and the runner-up.  Everything is filled in from this run's CSV.\n",
         "| problem | cheapest to the target accuracy |", "|---|---|"]
    for row in rows:
        L.append("| %s | %s |" % (row["family"], summary_sentence(row).replace("|", "/")))
    L.append("")
    return L


def notes_sentences(problem, records, forms):
    """Per-problem observations filled in from the run's extra measurements."""
    return list(problem.notes(problem, records, forms)) if problem.notes else []


def write_report_md(path, records, problems, forms, orders, meta, plot_paths):
    out_dir = os.path.dirname(path)
    L = []
    mode = meta["mode"]
    L.append("# Work-precision report: error against run time\n")
    L.append(
        "Generated by `python -m disph report%s --out %s` on %s in %s mode; the numbers, tables "
        "and sentences below are filled in from that run (regenerate with `make report`, "
        "or `python -m disph report --quick` for the CI-sized version).\n"
        % (" --quick" if mode == "quick" else "", meta["out"], meta["date"], mode))
    if meta.get("merged"):
        L.append(
            "This report was run in %d parts side by side (`python -m disph report%s "
            "--problems ... --out DIR`, one per line below) and written from their runs.json "
            "with `python -m disph report --merge DIR1,DIR2,... --out %s`:\n\n%s\n" % (
                len(meta.get("parts", [])), " --quick" if mode == "quick" else "", meta["out"],
                "\n".join("- `%s` (%s, %.0f s)" % (",".join(p["problems"]), p.get("date"),
                                                   p["total_s"])
                          for p in meta.get("parts", []))))
    L.append(
        "Other reports: the equations of state (two-material contact, stiffened-gas tube, "
        "planar granite impacts) also have their own report, [eos/REPORT.md](eos/REPORT.md) "
        "(`python -m disph report --problems contact_eos,stiffened_tube,impact_1d,"
        "impact_1d_2kms --out report/eos`); stiff and extreme cases, every case x "
        "formulation completed or stopped with the library's message, are in "
        "[stability/STABILITY.md](stability/STABILITY.md) (`python -m disph stability --out "
        "report/stability`); the grid-code reference of the smooth Kelvin-Helmholtz test is "
        "in [reference/kh_mcnally](reference/kh_mcnally/README.md).\n")
    L += summary_lines(records, problems, forms)
    L.append("| | |\n|---|---|")
    for k in ("libdisph", "build", "repository", "python package", "machine", "threads", "kernel",
              "total time"):
        L.append("| %s | %s |" % (k, meta[k]))
    L.append("")
    L.append(
        "Formulations (CSV column `scheme`): %s -- every scheme of the loaded library, "
        "without and with grad-h terms; all other parameters are the library defaults "
        "(artificial viscosity alpha = 1, beta = 3, no Balsara switch, CFL 0.3, the kernel's "
        "default neighbour number, h from %s)%s.\n" % (
            ", ".join("`%s`" % f.label for f in forms), _h_weight_text(),
            _overrides_text(problems)))
    L.append(
        "**Timing.** `wall_s` is the whole run (context creation, every step, samples, a final "
        "density pass) measured with `time.perf_counter`; `lib_s` is the time spent inside "
        "the library (`DISPH_STAT_LIB_SECONDS`).  The runs go one after the other with %d "
        "thread(s) on a machine whose cores are shared with other work, so timings are noisy: "
        "differences below about %d%% are not significant.%s  Compare timings within this "
        "run (ratios), not with other machines or runs.\n"
        % (meta["threads_n"], round(100 * TIMING_NOISE), _load_text(meta)))
    if mode != "quick":
        L.append(
            "**DISPH_EOS in full mode.** With an ideal gas `disph_eos` is the same "
            "formulation as `disph`: the quick report runs both, and their errors are "
            "identical on every ideal-gas problem (checked by tests/python/test_report.py) "
            "except the hydrostatic square, where the small differences between the two code "
            "paths grow over its 1500 steps of a static, noise-driven state (up to 10% in "
            "`v_l1` at n = 24 in the quick run).  So the full report runs `disph_eos` and "
            "`disph_eos_gradh` only on the problems with non-ideal equations of state.\n")
    L.append(
        "**Definitions.** n is the resolution per dimension (particles per unit length in the "
        "problem's reference region, stated per problem); L1 is the volume-weighted mean "
        "absolute deviation sum |f - f_exact| V / sum V with V = m / rho; the fitted order is "
        "minus the least-squares slope of ln(error) against ln(n), so first order means "
        "error ~ 1/n ~ h.\n")
    if mode == "quick":
        L.append(
            "**Quick mode.** Smaller ladders than the full report (the same end times: Sod "
            "t = 0.2, Sedov t = %g, square t = 8, Gresho t = 1, Kelvin-Helmholtz and Rayleigh-Taylor "
            "t = 3/sigma); "
            "orders fitted over so few, so coarse resolutions are rough.\n" % _sedov_t_end())
    failed = [r for r in records if not r["ok"]]
    if failed:
        L.append("**Failed runs** (errors NaN in the CSV):\n")
        for r in failed:
            L.append("- %s %s n = %d: %s" % (r["problem"], r["scheme"], r["n"], r["message"]))
        L.append("")

    # headline table
    L.append("## Headline numbers\n")
    L.append("Error and wall time of each formulation at the largest n of the ladder, and the "
             "fitted order over the ladder.\n")
    L.append("| problem | error | n | %s |" % " | ".join(f.label for f in forms))
    L.append("|---|---|---|%s" % ("---|" * len(forms)))
    for p in problems:
        for en in p.error_names:
            cells = []
            nmax = None
            for f in forms:
                n, w, e = series(records, p.name, f.label, en)
                if not len(n):
                    cells.append("")
                    continue
                nmax = int(n[-1])
                cells.append("%s in %s s, order %s" % (_g(e[-1]), _g(w[-1]),
                                                       _g(orders.get((p.name, f.label, en)), 2)))
            L.append("| %s | `%s` | %s | %s |" % (p.name, en, nmax, " | ".join(cells)))
    L.append("")

    # per problem
    for p in problems:
        prs = [r for r in records if r["problem"] == p.name]
        if not prs:
            continue
        L.append("## %s\n" % p.title)
        example = p.build(p.ladder(mode == "quick")[-1], mode == "quick")
        txt = p.setup_text(mode == "quick", example)
        if p.name in meta.get("probes", {}):
            txt += "  " + meta["probes"][p.name]
        L.append(txt + "\n")
        L.append("Ladder: n = %s.  " % ", ".join(str(x) for x in sorted({r["n"] for r in prs}))
                 + p.measure_text + "\n")
        for pp in plot_paths.get(p.name, []):
            rel = os.path.relpath(pp, out_dir)
            L.append("![%s](%s)\n" % (os.path.basename(pp)[:-4], rel))
        # which is cheapest
        L.append("**Which formulation is cheapest for a given accuracy.**\n")
        for en in p.error_names:
            for s in cheapest_sentences(p, records, forms, en):
                L.append("- " + s)
        L.append("")
        for s in notes_sentences(p, records, forms):
            L.append(s + "\n")
        # orders
        L.append("Fitted orders (minus the slope of ln error against ln n):\n")
        L.append("| error | %s |" % " | ".join(f.label for f in forms))
        L.append("|---|%s" % ("---|" * len(forms)))
        for en in p.error_names:
            L.append("| `%s` | %s |" % (en, " | ".join(
                _g(orders.get((p.name, f.label, en)), 2) for f in forms)))
        L.append("")
        # run table
        extra_cols = list(p.table_columns)
        head = ["scheme", "n", "N", "steps", "wall_s", "lib_s"] + list(p.error_names) + [
            c[1] for c in extra_cols]
        L.append("| %s |" % " | ".join(head))
        L.append("|%s" % ("---|" * len(head)))
        for f in forms:
            for r in sorted([r for r in prs if r["scheme"] == f.label], key=lambda r: r["n"]):
                row = [f.label, str(r["n"]), str(r["n_particles"]), str(r["steps"]),
                       _g(r["wall_s"]), _g(r["lib_s"])]
                row += [_g(r["errors"].get(en), 4) for en in p.error_names]
                row += [_g(r["extra"].get(c[0]), 4) for c in extra_cols]
                L.append("| %s |" % " | ".join(row))
        L.append("")
        if p.footer is not None:
            txt = p.footer(p, prs)
            if txt:
                L.append(txt)
    with open(path, "w") as f:
        f.write("\n".join(L) + "\n")
    return path


def _meta(quick, threads, kernel, out, total_s):
    from .._ffi import HEADER_VERSION as __version__
    from ..core import build_info, version_string

    return {
        "mode": "quick" if quick else "full",
        "date": datetime.datetime.now().strftime("%Y-%m-%d %H:%M"),
        "out": out,
        "libdisph": version_string(),
        "build": build_info().replace("|", "/"),
        "repository": "%s (the report code; the library's own hash is in its build string)"
                      % _git_hash(),
        "python package": "disph %s, numpy %s, Python %s" % (
            __version__, np.__version__, platform.python_version()),
        "machine": "%s, %s, %d logical cores" % (platform.platform(), platform.machine(),
                                                  os.cpu_count() or 0),
        "threads": "%d (DISPH_PARAM_NUM_THREADS)" % threads,
        "threads_n": threads,
        "kernel": kernel,
        "total time": "%.0f s" % total_s,
    }

