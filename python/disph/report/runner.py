"""Running one simulation of the report and one problem's ladder.

``Formulation`` (:class:`disph.formulation.Formulation`) names a scheme with
or without grad-h terms (the CSV ``scheme`` column), ``run_scene`` runs one
scene to its end time (:func:`disph.simulation.advance`) and times it,
``run_problem`` runs a problem's whole ladder for every formulation and
measures each run.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from .. import errors as _err
from ..formulation import Formulation, formulations  # noqa: F401  (disph.report.Formulation)
from ..simulation import advance


# ---------------------------------------------------------------------------
# Running one simulation
# ---------------------------------------------------------------------------


@dataclass
class RunResult:
    ok: bool
    wall_s: float
    lib_s: float
    steps: int
    n_particles: int
    state: dict = field(default_factory=dict)      # final fields (pos, vel, rho, p, u, h)
    samples: list = field(default_factory=list)    # sampler outputs [(t, value)]
    message: str = ""


def run_scene(scene, form, t_end, threads=1, kernel="cubic", sample_times=(), sampler=None,
              params=None):
    """Run ``scene`` with formulation ``form`` to ``t_end``.

    The whole-run wall time covers creating the context (copying particles,
    building cells), every step, the samples and a final density pass (so
    rho and P are consistent with the final u); the library time is the
    context's DISPH_STAT_LIB_SECONDS.  ``sampler(ctx, t)`` is called at each
    of ``sample_times`` (and its result kept).  A library error ends the run
    and is reported in ``message`` (ok = False)."""
    run = dict(form.params)
    run.update(params or {})
    t0 = time.perf_counter()
    ctx = None
    samples = []
    try:
        ctx = scene.make_context(scheme=form.scheme, kernel=kernel, threads=threads,
                                 gradh=form.gradh, **run)
        for ts in sorted(t for t in sample_times if t <= t_end):
            advance(ctx, ts)
            if sampler is not None:
                samples.append((float(ctx.stat("time")), sampler(ctx, ts)))
        advance(ctx, t_end)
        ctx.compute_density()
        state = {k: ctx.get(k) for k in ("pos", "vel", "u", "h", "rho", "p")}
        wall = time.perf_counter() - t0
        res = RunResult(True, wall, ctx.stat("lib_seconds"), int(ctx.stat("steps")), scene.n,
                        state, samples)
    except _err.DisphError as e:
        wall = time.perf_counter() - t0
        lib_s = ctx.stat("lib_seconds") if ctx is not None and not ctx.closed else float("nan")
        steps = int(ctx.stat("steps")) if ctx is not None and not ctx.closed else 0
        res = RunResult(False, wall, lib_s, steps, scene.n, {}, samples,
                        "%s at t = %.6g: %s" % (type(e).__name__, ctx.stat("time") if ctx else 0.0, e))
    finally:
        if ctx is not None:
            ctx.close()
    return res


def run_problem(problem, forms, quick=False, threads=1, kernel="cubic", log=print):
    """Run one problem's ladder for every formulation; returns run records."""
    records = []
    kernel = problem.kernel or kernel
    forms = problem.formulations(forms)
    for n in problem.ladder(quick):
        for form in forms:
            if not problem.runs_at(form, n, quick):
                continue
            scene = problem.build(n, quick)
            t_end = problem.t_end(scene, quick)
            st = problem.sample_times(scene, quick) if problem.sample_times else ()
            res = run_scene(scene, form, t_end, threads=threads, kernel=kernel, sample_times=st,
                            sampler=problem.sampler, params=problem.params)
            rec = {"problem": problem.name, "scheme": form.label, "kernel": kernel,
                   "n": problem.resolution(scene), "n_requested": n,
                   "n_particles": scene.n, "threads": threads, "t_end": t_end,
                   "wall_s": res.wall_s, "lib_s": res.lib_s, "steps": res.steps,
                   "ok": res.ok, "message": res.message, "errors": {}, "extra": {}}
            if res.ok:
                errs, extra = problem.measure(scene, res, quick, threads, form=form,
                                              kernel=kernel, params=problem.params)
                rec["errors"] = {k: float(errs[k]) for k in problem.error_names}
                rec["extra"] = extra
            else:
                rec["errors"] = {k: float("nan") for k in problem.error_names}
            records.append(rec)
            if log:
                es = " ".join("%s=%.4g" % (k, v) for k, v in rec["errors"].items())
                log("%-7s %-12s n=%-5d N=%-7d %7.2fs (lib %6.2fs, %5d steps)  %s%s" % (
                    problem.name, form.label, rec["n"], scene.n, res.wall_s, res.lib_s,
                    res.steps, es, "" if res.ok else "  FAILED: " + res.message))
    return records


def _probe_runs(build, forms, t_end, threads, what):
    """Run each formulation once on a variant the report does not use and
    describe what happened (one markdown sentence)."""
    bad, good = [], []
    for f in forms:
        res = run_scene(build(), f, t_end, threads=threads)
        (good if res.ok else bad).append((f.label, res.message))
    if not bad:
        return "%s: every formulation runs." % what
    msg = bad[0][1]
    return "%s: %s fail%s (%s: %s)." % (
        what, ", ".join(b[0] for b in bad), "s" if len(bad) == 1 else "", bad[0][0],
        msg if len(msg) < 220 else msg[:217] + "...")

