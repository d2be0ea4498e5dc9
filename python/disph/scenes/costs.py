"""Measured cost of every scene at its defaults (`python -m disph scenes
--measure` writes scene_costs.json next to this file; `python -m disph
scenes` shows it).  Wall time on one thread of the machine it was measured
on, with the date: a guide to what a default run takes, not a benchmark."""
from __future__ import annotations

import datetime
import json
import os
import time

from ..simulation import Simulation
from .registry import SCENES, get_scene, run_configuration

PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "scene_costs.json")


def load(path=PATH):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def setup_line(name, scene=None):
    """One line: dimension, particle count, t_end and the formulation, kernel
    and parameters ``run`` uses for the scene by default."""
    sc = scene if scene is not None else get_scene(name)
    scheme, kernel, params = run_configuration(sc)
    return "%dD, %d particles, t_end = %g; run's defaults: %s, %s kernel%s" % (
        sc.dim, sc.n, sc.t_end, scheme, kernel,
        "".join(", %s = %g" % kv for kv in sorted(params.items())))


class _OverBudget(Exception):
    pass


def measure(names=None, path=PATH, progress=None, budget_s=None):
    """Run each scene with the settings ``run`` uses by default (no output)
    to its t_end and record {name: {n, steps, wall_s, date, setup}}.  With
    budget_s a run stops after that much wall time and the entry holds what
    was measured (steps, t_reached, wall_s) and ``projected_s`` = wall_s
    t_end / t_reached, marked ``"projected": true``: the time step can change
    later in a run, so that is an estimate."""
    out = load(path)
    for name in names or list(SCENES):
        scene = get_scene(name)
        scheme, kernel, params = run_configuration(scene)  # what `run` uses
        sim = Simulation(scene, scheme=scheme, kernel=kernel, threads=1, progress=False,
                         params=params)
        t0 = time.perf_counter()

        def stop(s):
            if budget_s is not None and time.perf_counter() - t0 > budget_s:
                raise _OverBudget

        done = True
        try:
            sim.run(callback=stop)
        except _OverBudget:
            done = False
        wall = time.perf_counter() - t0
        e = {"n": int(scene.n), "steps": int(sim.steps), "wall_s": round(wall, 2),
             "date": datetime.date.today().isoformat(), "setup": setup_line(name, scene),
             "load": round(os.getloadavg()[0], 1) if hasattr(os, "getloadavg") else None}
        if not done:
            e.update(projected=True, t_reached=float(sim.time),
                     projected_s=round(wall * scene.t_end / sim.time, 1))
        out[name] = e
        sim.close()
        if progress:
            progress("%s: %s" % (name, describe_cost(e)))
        with open(path, "w") as f:
            json.dump(out, f, indent=1, sort_keys=True)
    return out


def describe_cost(c):
    """The cost entry as one phrase."""
    when = c["date"] + ("" if c.get("load") is None else ", load average %g" % c["load"])
    if c.get("projected"):
        return ("about %.0f s on 1 thread, projected from %d steps to t = %.3g in %.1f s (%s)"
                % (c["projected_s"], c["steps"], c["t_reached"], c["wall_s"], when))
    return "%d steps, %.1f s on 1 thread (%s)" % (c["steps"], c["wall_s"], when)
