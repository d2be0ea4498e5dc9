"""STABILITY.md: the case x formulation table, the findings, one section per
family (its set-ups, the family's own notes, its figure and every run) and
the failure messages; and re-writing it from a run's stability.json."""
from __future__ import annotations

import os
import re

import numpy as np

from .case import all_cases, families_of
from .csvio import records_from_json
from .forms import ALL_FORMS
from .records import _g, _md_escape, _rescued, _rescues_of, _variant, short_reason

def write_markdown(records, cases, forms, path, quick, total, plot_paths, threads=1):
    L = []
    L.append("## Stability: every formulation on the hard cases\n")
    L.append("Produced by `python -m disph stability%s` (disph.stability) with libdisph %s, "
             "%d thread(s), in %.0f s on %s.  Each case is run with each formulation and must "
             "either complete (no NaN, u > 0, drifts stated) or stop with the library's error "
             "naming the particle and the cause.  `n` is the particle count; `E drift` = "
             "(E(t) - E(0)) / |E(0)| (E = E_kin + E_therm + E_pot); `P drift` = |P(t) - P(0)| / "
             "max(sum m |v|); errors against the exact solution as defined per family below "
             "(`rho_l1`: integral of |rho - rho_exact| dx over the stated window, the "
             "formulation's own density)."
             % (" --quick" if quick else "", _lib_version(), threads, total,
                "%d cores shared with other jobs" % (os.cpu_count() or 0)))
    L.append("")
    # -- case x formulation table
    labels = [f.label for f in forms]
    L.append("### Case x formulation\n")
    L.append("Cell: `ok <error>` (the case's error against its exact solution; `ok` alone where "
             "there is none), or **FAIL** with the library's reason (the full messages are "
             "listed below); `(r: X)` = a rescue setting X completes.\n")
    L.append("| case | settings | " + " | ".join(labels) + " |")
    L.append("|---|---|" + "---|" * len(labels))
    for c in cases:
        variants = []
        for r in records:
            if r["case"] == c.name and not r.get("rescue_of") and _variant(r) not in variants:
                variants.append(_variant(r))
        for v in variants:
            cells = []
            for lab in labels:
                rr = [r for r in records if r["case"] == c.name and r["scheme"] == lab and
                      not r.get("rescue_of") and _variant(r) == v]
                if not rr:
                    cells.append("")
                    continue
                r = rr[0]
                if r["completed"]:
                    cells.append("ok" + (" %s" % _g(r["error"]) if r["error_name"] else ""))
                else:
                    resc = _rescued(records, r)
                    cells.append("**FAIL** %s%s" % (_md_escape(short_reason(r["message"])),
                                                    " (r: %s)" % resc if resc else ""))
            L.append("| %s | %s | %s |" % (c.name, v or "-", " | ".join(cells)))
    L.append("")
    if "summary" in plot_paths:
        L.append("![summary](%s)\n" % os.path.basename(plot_paths["summary"]))
    # -- findings
    L.extend(_findings(records, cases, forms))
    # -- families
    for fam in families_of(cases):
        fc = [c for c in cases if c.family is fam]
        L.append("### %s\n" % fam.title)
        for c in fc:
            try:
                d = c.setup(quick).describe
            except Exception as e:  # noqa: BLE001
                d = "(set-up description failed: %s)" % e
            L.append("* `%s`: %s." % (c.name, d))
        L.append("")
        L.extend(_family_notes(fam, records, fc))
        if fam.name in plot_paths:
            L.append("![%s](%s)\n" % (fam.name, os.path.basename(plot_paths[fam.name])))
        L.append("| case | scheme | settings | n | done | t | steps | NaN | min u | E drift | "
                 "P drift | error | wall s |")
        L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in records:
            if r["family"] != fam.name:
                continue
            L.append("| %s | %s | %s | %d | %s | %s | %s | %d | %s | %s | %s | %s | %s |" % (
                r["case"], r["scheme"], r["settings"] + (" (rescue)" if r.get("rescue_of") else ""),
                r["n"], "yes" if r["completed"] else "**no**", _g(r["t_reached"], 4),
                r["extras"].get("steps", "-"), r["nan_count"], _g(r["min_u"]),
                _g(r["energy_error"], 2), _g(r["momentum_error"], 2),
                ("%s %s" % (r["error_name"], _g(r["error"]))) if r["error_name"] else "-",
                _g(r["wall_s"], 3)))
        L.append("")
    # -- messages
    fails = [r for r in records if not r["completed"]]
    L.append("### Failure messages\n")
    if not fails:
        L.append("Every run completed.\n")
    for r in fails:
        L.append("* `%s` %s (%s)%s: %s" % (r["case"], r["scheme"], r["settings"],
                                           " [rescue of %s]" % r["rescue_of"] if r.get("rescue_of")
                                           else "", _md_escape(r["message"])))
    L.append("")
    with open(path, "w") as f:
        f.write("\n".join(L) + "\n")
    return path


def _lib_version():
    try:
        from ..core import version_string

        return version_string()
    except Exception:  # noqa: BLE001
        return "?"

def _findings(records, cases, forms):
    L = ["### Findings\n"]
    base = [r for r in records if not r.get("rescue_of")]
    fails = [r for r in base if not r["completed"]]
    exp = {c.name for c in cases if c.expect_failure}
    unexpected = [r for r in fails if r["case"] not in exp]
    n_ok = sum(1 for r in base if r["completed"])
    L.append("* %d of %d runs (without rescues) completed; %d stopped with a library error%s."
             % (n_ok, len(base), sum(1 for r in fails if not r["message"].startswith("suite:")),
                ", %d hit the suite's budget" % sum(1 for r in fails if r["message"].startswith("suite:"))
                if any(r["message"].startswith("suite:") for r in fails) else ""))
    bad_done = [r for r in base if r["completed"] and (r["nan_count"] or not r["min_u"] > 0)]
    if bad_done:
        L.append("* **Completed with NaN or u <= 0** (must not happen): " + ", ".join(
            "%s/%s" % (r["case"], r["scheme"]) for r in bad_done) + ".")
    else:
        L.append("* Every completed run has no NaN and u > 0.")
    silent = [r for r in fails if not r["message"].strip()]
    if silent:
        L.append("* **Failed without a message**: " + ", ".join(
            "%s/%s" % (r["case"], r["scheme"]) for r in silent) + ".")
    no_particle = [r for r in fails if not r["message"].startswith("suite:") and
                   not re.search(r"particle \d+|h\[\d+\]", r["message"])]
    if no_particle:
        L.append("* Library errors that name no particle: " + ", ".join(
            "%s/%s" % (r["case"], r["scheme"]) for r in no_particle) + ".")
    for c in cases:
        if c.expect_failure:
            rs = [r for r in base if r["case"] == c.name]
            if all(not r["completed"] for r in rs):
                L.append("* `%s` (degenerate input): every formulation stops with a clear error "
                         "(%s)." % (c.name, "; ".join(sorted({short_reason(r["message"])
                                                              for r in rs}))))
            else:
                L.append("* `%s` (degenerate input): %s." % (c.name, ", ".join(
                    "%s %s" % (r["scheme"], "completes" if r["completed"] else
                               "stops: " + short_reason(r["message"])) for r in rs)))
    for r in unexpected:
        resc = _rescued(records, r)
        tries = _rescues_of(records, r)
        alt = [x for x in base if x["case"] == r["case"] and _variant(x) == _variant(r)
               and x["completed"]]
        s = "* `%s` %s%s stops at t = %s: %s." % (
            r["case"], r["scheme"], " (%s)" % _variant(r) if _variant(r) else "",
            _g(r["t_reached"], 4), short_reason(r["message"]))
        good = [x.get("rescue_what", "") for x in tries if x["completed"]]
        bad = ["%s (%s)" % (x.get("rescue_what", ""), short_reason(x["message"]))
               for x in tries if not x["completed"]]
        if good:
            s += " It survives with %s%s." % (" or ".join("**%s**" % g for g in good),
                                              "; not with %s" % ", ".join(bad) if bad else "")
        elif tries:
            s += " No rescue completes (tried: %s)." % ", ".join(bad)
        if alt:
            s += " Completing here: %s." % ", ".join(x["scheme"] for x in alt)
        L.append(s)
    # near-stalls: completed, but with far more steps than the other formulations
    for r in records:
        if not r["completed"] or r["extras"].get("steps") is None or "timesteps=1" in r["settings"]:
            continue
        peers = [x["extras"]["steps"] for x in base if x["case"] == r["case"] and x is not r
                 and x["completed"] and _variant(x) == _variant(r, drop=("zeta", "av_switch"))
                 and x["extras"].get("steps")]
        if len(peers) >= 2 and r["extras"]["steps"] > 10 * np.median(peers):
            L.append("* `%s` %s (%s)%s completes, but in %d steps against a median %d for the "
                     "others: a near-stall (the step fell far, though not below DT_STALL)."
                     % (r["case"], r["scheme"], r["settings"],
                        " [rescue of %s]" % r["rescue_of"] if r.get("rescue_of") else "",
                        r["extras"]["steps"], int(np.median(peers))))
    for fam in families_of(cases):  # the families' own findings
        if fam.findings is not None:
            L.extend(fam.findings(base, [c for c in cases if c.family is fam]))
    # zeta < 1: disph fails where gdisph completes
    for c in cases:
        if c.expect_failure:
            continue
        for v in {_variant(r) for r in base if r["case"] == c.name}:
            d = [r for r in base if r["case"] == c.name and _variant(r) == v and r["scheme"] ==
                 "disph"]
            g = [r for r in base if r["case"] == c.name and _variant(r) == v and r["scheme"] ==
                 "gdisph"]
            if d and g and not d[0]["completed"] and g[0]["completed"]:
                L.append("* `%s`%s: DISPH (zeta = 1) fails where GDISPH (zeta = 0.1) completes: "
                         "it needs zeta < 1 (or the rescue above)." % (c.name, " (%s)" % v if v else ""))
    # the limiter
    lim_rows = []
    for c in cases:
        lim = [r for r in base if r["case"] == c.name and "timestep_limiter=0" in r["settings"]]
        for r in lim:
            on = [x for x in base if x["case"] == c.name and x["scheme"] == r["scheme"] and
                  _variant(x) == "timesteps=1"]
            if on:
                on = on[0]
                if on["completed"] and not r["completed"]:
                    L.append("* `%s` %s with individual steps needs the limiter: without it it "
                             "stops (%s)." % (c.name, r["scheme"], short_reason(r["message"])))
                elif on["completed"] and r["completed"] and on["error_name"]:
                    lim_rows.append((c.name, r["scheme"], on, r))
    if lim_rows:
        L.append("* Individual time steps with / without the limiter (the error, the energy "
                 "drift, the shock radius error): without it a cold particle next to the blast "
                 "keeps its long step and is hit by the shock mid-step, and energy is not "
                 "conserved.\n")
        L.append("  | case | scheme | error with / without | E drift with / without | "
                 "R error with / without |")
        L.append("  |---|---|---|---|---|")
        for name, scheme, on, off in lim_rows:
            L.append("  | %s | %s | %s / %s | %s / %s | %s / %s |" % (
                name, scheme, _g(on["error"]), _g(off["error"]), _g(on["energy_error"], 2),
                _g(off["energy_error"], 2), _g(on["extras"].get("shock_radius_error"), 2),
                _g(off["extras"].get("shock_radius_error"), 2)))
    L.append("")
    return L


def _family_notes(fam, records, cases):
    """The family's own notes (its hook), then the energy its clipped kicks added."""
    base = [r for r in records if r["family"] == fam.name and r["completed"]]
    L = list(fam.notes(base, cases)) if fam.notes is not None else []
    if fam.clipped_note:
        clipped = [r for r in records if r["family"] == fam.name and
                   abs(r["extras"].get("e_clipped_rel", 0.0) or 0.0) > 1e-12]
        if clipped:
            L.append("Energy added by clipped kicks (E_clipped / |E(0)|, part of the E drift): " +
                     "; ".join("%s %s %s" % (r["case"], r["scheme"],
                                             _g(r["extras"]["e_clipped_rel"], 2))
                               for r in clipped) + ".\n")
    return L


def markdown_only(out, cases=None, forms=None, threads=1):
    """Re-write DIR/STABILITY.md from DIR/stability.json and the PNGs there
    (no runs; the text follows the current code)."""
    records, quick, total = records_from_json(os.path.join(out, "stability.json"))
    names = []
    for r in records:
        if r["case"] not in names:
            names.append(r["case"])
    cases = [c for c in (cases or all_cases()) if c.name in names]
    if forms is None:
        labs = []
        for r in records:
            if not r.get("rescue_of") and r["scheme"] not in labs:
                labs.append(r["scheme"])
        forms = tuple(ALL_FORMS[x] for x in labs if x in ALL_FORMS)
    plots = {}
    for fam in [f.name for f in families_of(cases)] + ["summary"]:
        p = os.path.join(out, "stability_%s.png" % fam)
        if os.path.exists(p):
            plots[fam] = p
    return write_markdown(records, cases, forms, os.path.join(out, "STABILITY.md"), quick, total,
                          plots, threads)
