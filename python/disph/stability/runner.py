"""Running the suite: one (case, formulation, settings) with its budget and
measure, the rescues of a failed run, and the whole suite with its files."""
from __future__ import annotations

import fnmatch
import os
import time

import numpy as np

from .. import errors as _err
from ..core import scheme_info
from ..simulation import advance
from .case import all_cases
from .csvio import write_csv, write_json
from .forms import ALL_FORMS, forms_for
from .markdown import write_markdown
from .plots import make_plots
from .records import settings_string, short_reason

#: the per-run limits of the suite (a run that hits one stops with a "suite:" message)
BUDGET = {True: {"wall_s": 120.0, "steps": 200000}, False: {"wall_s": 600.0, "steps": 1000000}}

#: what a failed run is retried with (each one; the report lists which complete)
RESCUES = (
    ("grad-h terms", {"gradh": 1}),
    ("the Cullen & Dehnen switch (av_switch=2)", {"av_switch": 2}),
    ("zeta = 0.5 < 1 (GDISPH)", {"scheme": "gdisph", "zeta": 0.5}),
)


class _Budget(Exception):
    pass


def _state(ctx, scene, final_density=True):
    """The particles' fields (NaN where the library cannot give them)."""
    st = {}
    n = scene.n
    for f in ("pos", "vel", "u", "h"):
        try:
            st[f] = ctx.get(f)
        except _err.DisphError:
            st[f] = np.full((n, 3) if f in ("pos", "vel") else n, np.nan)
    if final_density:
        try:
            ctx.compute_density()
        except _err.DisphError:
            pass
    for f in ("rho", "p"):
        try:
            st[f] = ctx.get(f)
        except _err.DisphError:
            st[f] = np.full(n, np.nan)
    st["mass"] = np.asarray(scene.mass, dtype=float)
    st["flags"] = np.zeros(n, dtype=np.int32) if scene.flags is None else np.asarray(scene.flags)
    return st


def _energy(ctx):
    s = ctx.stats()
    return s["ekin"] + s["etherm"] + s["epot_ext"], np.array([s["mom_x"], s["mom_y"], s["mom_z"]])


def _abs_momentum(mass, vel):
    return float(np.sum(mass * np.linalg.norm(np.asarray(vel), axis=1)))


def run_one(case, setup, form, settings, quick, threads=1, ref=None, log=None,
            keep_state=False):
    """Run one (case, formulation, settings); returns a record (dict with the
    CSV columns plus 'extras', 'profile', 'state' for the plots)."""
    sc = setup.scene
    params = dict(setup.params)
    params.update(dict(form.params))
    params["gradh"] = int(form.gradh)
    scheme = form.scheme
    extra = dict(settings)
    if "scheme" in extra:
        scheme = extra.pop("scheme")
    params.update(extra)
    budget = BUDGET[quick]
    rec = {"case": case.name, "scheme": form.label, "settings": settings_string(
        dict([("gradh", int(params["gradh"]))] + [(k, v) for k, v in settings.items()
                                                  if k != "gradh"])),
           "n": sc.n, "completed": 0, "t_reached": 0.0, "nan_count": 0, "min_u": float("nan"),
           "energy_error": float("nan"), "momentum_error": float("nan"), "error_name": "",
           "error": float("nan"), "wall_s": 0.0, "message": "", "family": case.family.name,
           "extras": {}, "profile": {}}
    store = {}
    ctx = None
    t0 = time.perf_counter()
    E0 = P0 = None
    pabs0 = 0.0
    try:
        ctx = sc.make_context(scheme=scheme, kernel="cubic", threads=threads, **params)
        E0, P0 = _energy(ctx)
        pabs0 = _abs_momentum(sc.mass, sc.vel)
        targets = sorted(list(setup.events), key=lambda e: e[0]) + [(setup.t_end, None)]
        steps = [0]

        def within_budget(ctx):
            steps[0] += 1
            el = time.perf_counter() - t0
            if el > budget["wall_s"] or steps[0] > budget["steps"]:
                raise _Budget("suite: stopped after %.0f s and %d steps at t = %.6g (last dt "
                              "%.3g): over the suite's per-run budget (%.0f s, %d steps), "
                              "the library did not stop" % (
                                  el, steps[0], ctx.stat("time"), ctx.stat("last_dt"),
                                  budget["wall_s"], budget["steps"]))

        for t_target, fn in targets:
            advance(ctx, t_target, on_step=within_budget)
            if fn is not None:
                if ctx.stat("steps") == 0:
                    ctx.compute_density()
                fn(ctx, store)
                if store.pop("rebase", False):  # the event changed E on purpose
                    E0, P0 = _energy(ctx)
                    pabs0 = _abs_momentum(sc.mass, ctx.get("vel"))
        rec["completed"] = 1
    except _err.DisphError as e:
        t = ctx.stat("time") if ctx is not None and not ctx.closed else 0.0
        rec["message"] = "%s at t = %.6g: %s" % (type(e).__name__, t, e)
    except _Budget as e:
        rec["message"] = str(e)
    wall = time.perf_counter() - t0
    if ctx is None:
        st = {"pos": sc.pos, "vel": sc.vel, "u": sc.u, "h": sc.h, "rho": np.full(sc.n, np.nan),
              "p": np.full(sc.n, np.nan), "mass": sc.mass,
              "flags": np.zeros(sc.n, np.int32) if sc.flags is None else sc.flags}
        st["t"], st["steps"], st["E"], st["E0"], st["e_clipped"] = 0.0, 0, np.nan, np.nan, 0.0
    else:
        st = _state(ctx, sc, final_density=bool(rec["completed"]))
        wall = time.perf_counter() - t0
        E1, P1 = _energy(ctx)
        st["t"] = float(ctx.stat("time"))
        st["steps"] = int(ctx.stat("steps"))
        st["E"], st["E0"] = E1, E0
        st["e_clipped"] = float(ctx.stat("e_clipped"))
        rec["energy_error"] = (E1 - E0) / abs(E0) if E0 else float(E1 - E0)
        pscale = max(pabs0, _abs_momentum(sc.mass, st["vel"]))
        dP = float(np.linalg.norm(P1 - P0))
        rec["momentum_error"] = dP / pscale if pscale > 0 else dP
        rec["extras"]["e_clipped_rel"] = st["e_clipped"] / abs(E0) if E0 else st["e_clipped"]
        rec["extras"]["steps"] = st["steps"]
        rec["extras"]["lib_s"] = float(ctx.stat("lib_seconds"))
        rec["extras"]["u_clips"] = float(ctx.stat("u_clips"))
        ctx.close()
    rec["wall_s"] = wall
    rec["t_reached"] = st["t"]
    # a run that stopped has no density for its last state (the library
    # refuses one after a failed pass): count NaN over what the state holds
    vals = [st[f] for f in (("pos", "vel", "u", "h", "rho", "p") if rec["completed"]
                            else ("pos", "vel", "u", "h"))]
    rec["nan_count"] = int(sum(np.count_nonzero(~np.isfinite(np.asarray(v))) for v in vals))
    rec["min_u"] = float(np.nanmin(st["u"])) if np.any(np.isfinite(st["u"])) else float("nan")
    if rec["completed"] and case.measure is not None:
        try:
            m = case.measure(setup, st, store, ref)
            rec["error_name"], rec["error"] = m.error_name, m.error
            rec["extras"].update(m.extras)
            rec["profile"] = m.profile
        except Exception as e:  # noqa: BLE001 -- a diagnostic failure is reported, not fatal
            rec["extras"]["measure_failed"] = "%s: %s" % (type(e).__name__, e)
    if keep_state:
        rec["_state"] = {"completed": rec["completed"], "steps": st["steps"],
                         "state": {k: st[k] for k in ("pos", "vel", "u", "rho", "p")}}
    if log:
        log(_log_line(rec))
    return rec


def _log_line(rec):
    s = "%-22s %-13s %-34s n=%-6d " % (rec["case"], rec["scheme"], rec["settings"], rec["n"])
    if rec["completed"]:
        s += "ok  t=%-8.4g %s=%-10.4g dE=%-9.2e" % (rec["t_reached"], rec["error_name"] or "-",
                                                   rec["error"], rec["energy_error"])
    else:
        s += "FAIL t=%-8.4g %s" % (rec["t_reached"], short_reason(rec["message"]))
    return s + " %.1fs" % rec["wall_s"]


def select_cases(patterns=None):
    cases = all_cases()
    if not patterns:
        return cases
    pats = [p.strip() for p in patterns.split(",") if p.strip()]
    out = [c for c in cases if any(fnmatch.fnmatch(c.name, p) or fnmatch.fnmatch(c.family.name, p)
                                   for p in pats)]
    if not out:
        raise SystemExit("no case matches %r; cases: %s" % (patterns, ", ".join(c.name for c in cases)))
    return out


def run_suite(quick=False, out="stability", cases=None, forms=None, threads=1, plots=True,
              rescue=True, log=print):
    """Run the cases (list of Case, default all) with the formulations
    (default forms_for(quick)); write the CSV, json, plots and STABILITY.md
    to `out`.  Returns the list of records."""
    os.makedirs(out, exist_ok=True)
    cases = all_cases() if cases is None else cases
    forms = forms_for(quick) if forms is None else forms
    t_start = time.perf_counter()
    records = []
    refs = {}
    for case in cases:
        setup = case.setup(quick, fresh=True)
        ref_setup = case.reference(quick) if case.reference else None
        for settings in case.settings_list(quick):
            for form in forms:
                ref = None
                if ref_setup is not None:
                    key = (ref_setup.scene.name, ref_setup.scene.n, form.label,
                           settings_string(settings))
                    if key not in refs:
                        rref = run_one(case.reference_case(), ref_setup, form, settings, quick,
                                       threads, keep_state=True)
                        refs[key] = rref["_state"]
                    ref = refs[key]
                rec = run_one(case, setup, form, settings, quick, threads, ref, log)
                rec["rid"] = len(records)
                rec["rescue_of"] = ""
                records.append(rec)
                if rec["completed"] or not (rescue and case.rescue):
                    continue
                for what, extra in _rescues_for(form, settings):
                    rs = dict(settings)
                    rs.update(extra)
                    rform = form if "scheme" not in extra else ALL_FORMS.get(
                        extra["scheme"] + ("_gradh" if form.gradh else ""), form)
                    extra2 = {k: v for k, v in rs.items() if k != "scheme"}
                    r2 = run_one(case, setup, rform, extra2, quick, threads, ref, log)
                    r2["rid"] = len(records)
                    r2["rescue_of"] = form.label
                    r2["rescue_id"] = rec["rid"]
                    r2["rescue_what"] = what
                    records.append(r2)
    total = time.perf_counter() - t_start
    write_csv(records, os.path.join(out, "stability.csv"))
    write_json(records, os.path.join(out, "stability.json"), quick, total)
    plot_paths = {}
    if plots:
        try:
            plot_paths = make_plots(records, cases, out, quick)
        except ImportError as e:
            log("plots skipped: %s" % e)
    write_markdown(records, cases, forms, os.path.join(out, "STABILITY.md"), quick, total,
                   plot_paths, threads)
    log("stability: %d runs in %.0f s; %s" % (len(records), total, out))
    return records


def _lowers_zeta(scheme):
    """The zeta < 1 rescue is for the ideal-gas formulation fixed at zeta = 1
    (DISPH): it reruns the case with GDISPH's lower zeta."""
    info = scheme_info(scheme)
    return info["zeta"] == 1.0 and "ideal_gas_only" in info["flags"]


def _rescues_for(form, settings):
    out = []
    for what, extra in RESCUES:
        if "gradh" in extra and form.gradh:
            continue
        if "scheme" in extra and not _lowers_zeta(form.scheme):
            continue
        if "av_switch" in extra and settings.get("av_switch"):
            continue
        out.append((what, extra))
    return out
