"""Running a scene to t_end: snapshots, progress bar, conservation log.

>>> sim = disph.Simulation(disph.scenes.sod_1d(), scheme="disph", out_dir="out")
>>> sim.run()                                           # doctest: +SKIP

Each step is one ``disph_step`` (KDK leapfrog, global time step, in C); the
requested output times are hit exactly by passing ``dt_max = t_out - t``.
After every step a row ``step,time,dt,mass,mom_x,mom_y,mom_z,ekin,etherm,
epot_ext,etot`` (from ``disph_get_stat``; etot = ekin + etherm + epot_ext)
goes to ``conserved.csv``, so drift is visible while the run goes on.
"""
from __future__ import annotations

import csv
import math
import os
import time as _time

import numpy as np

from . import snapshot as _snap
from .scene import Scene

CSV_COLUMNS = ("step", "time", "dt", "mass", "mom_x", "mom_y", "mom_z", "ekin", "etherm",
               "epot_ext", "etot")


def advance(ctx, t_target, dt_max=None, on_step=None):
    """Step ``ctx`` until its clock reaches ``t_target`` (to 1e-12 relative),
    never past it: each step is capped at ``min(dt_max, t_target - t)``.
    ``on_step(ctx)`` is called after every step.  This is the one
    advance-to-t loop of the package (runs, the report, the stability suite
    and the distributed driver use it); returns the number of steps taken."""
    t = ctx.stat("time")
    tol = 1e-12 * max(1.0, abs(t_target))
    steps = 0
    while t < t_target - tol:
        cap = t_target - t if dt_max is None else min(dt_max, t_target - t)
        ctx.step(cap)
        steps += 1
        if on_step is not None:
            on_step(ctx)
        t = ctx.stat("time")
    return steps


class Simulation:
    """Run a :class:`~disph.scenes.Scene` (or explicit particles) with libdisph.

    Parameters
    ----------
    scene : Scene, or None with pos/vel/mass/u/h/dim/... given explicitly
    scheme, kernel, threads : passed to the Context
    out_dir : where snapshot_NNNN.hdf5 and conserved.csv go (None: nothing
        is written, the log is kept in memory in ``history``)
    output_times : times to write snapshots at (default: the scene's
        suggestions); snapshot_0000 is the initial state and t_end is always
        written
    t_end : overrides the scene's end time
    dt_max : upper bound on every step
    progress : show a tqdm bar (simulated time, step count, steps/s)
    params : extra library parameters (override the scene's)
    units : the code units for the snapshots (disph.snapshot.Units, a dict
        {U_M, U_L, U_t} or a 3-tuple, cgs values of one code unit); None
        (default) writes dimensionless snapshots
    checkpoints : "last" (default: the final snapshot carries the library's
        whole state, so Simulation.restart continues it bitwise), "all"
        (every snapshot does; ~300 bytes per particle each) or "none"
    """

    def __init__(self, scene=None, *, scheme="disph", kernel="cubic", threads=0, out_dir=None,
                 output_times=None, t_end=None, dt_max=math.inf, progress=True, snapshots=True,
                 pos=None, vel=None, mass=None, u=None, h=None, flags=None, dim=None, box=None,
                 periodic=False, name="custom", metadata=None, params=None, checkpoints="last",
                 units=None, **more_params):
        if scene is None:
            if pos is None or mass is None or u is None or h is None or dim is None:
                raise ValueError("give a scene or pos, mass, u, h and dim")
            pos = np.asarray(pos, dtype=float)
            n = pos.shape[0]
            if box is None:
                lo, hi = np.zeros(3), np.ones(3)
            elif np.isscalar(box):
                lo, hi = np.zeros(3), np.full(3, float(box))
            else:
                lo, hi = (np.resize(np.asarray(b, dtype=float), 3) for b in box)
            per = (tuple(bool(periodic) and a < dim for a in range(3)) if np.isscalar(periodic)
                   else tuple(periodic) + (False,) * (3 - len(periodic)))
            scene = Scene(name=name, dim=int(dim), pos=pos,
                          vel=np.zeros((n, 3)) if vel is None else np.asarray(vel, dtype=float),
                          mass=np.broadcast_to(np.asarray(mass, dtype=float), (n,)).copy(),
                          u=np.broadcast_to(np.asarray(u, dtype=float), (n,)).copy(),
                          h=np.broadcast_to(np.asarray(h, dtype=float), (n,)).copy(),
                          params={}, t_end=float(t_end) if t_end is not None else 1.0,
                          box=(lo, hi), periodic=per, flags=flags, metadata=metadata or {})
        if checkpoints not in ("last", "all", "none"):
            raise ValueError("checkpoints must be 'last', 'all' or 'none', got %r" % (checkpoints,))
        self.checkpoints = checkpoints
        self.units = _snap.Units.coerce(units)
        self.scene = scene
        self.scheme = scheme
        self.kernel = kernel
        self.t_end = float(t_end if t_end is not None else scene.t_end)
        over = dict(params or {})
        over.update(more_params)
        self.ctx = scene.make_context(scheme=scheme, kernel=kernel, threads=threads, **over)
        self.out_dir = out_dir
        self.dt_max = float(dt_max)
        self.progress = progress
        self.snapshots = snapshots and out_dir is not None
        if output_times is None:
            output_times = [t for t in scene.output_times() if t < self.t_end] + [self.t_end]
        # the final state is always written
        self.output_times = sorted(set(float(t) for t in output_times if 0 < t <= self.t_end)
                                   | {self.t_end})
        self.history = []
        self.snapshot_files = []
        self.wall_seconds = 0.0
        self._csv_file = None
        self._csv = None
        self._snap_index = 0
        if out_dir is not None:
            os.makedirs(out_dir, exist_ok=True)

    # -- state --------------------------------------------------------------
    @property
    def time(self):
        return self.ctx.stat("time")

    @property
    def steps(self):
        return int(self.ctx.stat("steps"))

    def conserved(self):
        """The current conservation row (a dict with CSV_COLUMNS)."""
        s = self.ctx.stats()
        row = {"step": int(s["steps"]), "time": s["time"], "dt": s["last_dt"] if s["steps"] > 0 else 0.0,
               "mass": s["mass"], "mom_x": s["mom_x"], "mom_y": s["mom_y"], "mom_z": s["mom_z"],
               "ekin": s["ekin"], "etherm": s["etherm"], "epot_ext": s["epot_ext"]}
        row["etot"] = row["ekin"] + row["etherm"] + row["epot_ext"]
        return row

    def _log(self):
        row = self.conserved()
        self.history.append(row)
        if self._csv is not None:
            self._csv.writerow(["%d" % row["step"]] + ["%.17g" % row[c] for c in CSV_COLUMNS[1:]])
        return row

    def write_snapshot(self, path=None, checkpoint=False):
        """Write the current state (SWIFT layout) and return the path; with
        checkpoint, the library's whole state goes with it (exact restarts)."""
        if path is None:
            path = os.path.join(self.out_dir, "snapshot_%04d.hdf5" % self._snap_index)
            self._snap_index += 1
        fields = _snap.fields_from_context(self.ctx)
        meta = dict(self.scene.metadata)
        meta["t_end"] = self.t_end
        _snap.write_snapshot(
            path, fields, time=self.time, dim=self.scene.dim, box=self.scene.box,
            periodic=self.scene.periodic, scheme=self.ctx.scheme, kernel=self.ctx.kernel,
            params=self.ctx.params(), step=self.steps, scene=self.scene.name, metadata=meta,
            units=self.units, checkpoint=self.ctx.checkpoint() if checkpoint else None)
        self.snapshot_files.append(path)
        return path

    def history_array(self):
        """The conservation log as {column: array}."""
        return {c: np.array([r[c] for r in self.history]) for c in CSV_COLUMNS}

    # -- running ------------------------------------------------------------
    def run(self, t_end=None, callback=None):
        """Step to t_end (default: the simulation's), writing the snapshots
        due on the way.  callback(sim) is called after every step."""
        t_end = self.t_end if t_end is None else float(t_end)
        if self.out_dir is not None and self._csv_file is None:
            path = os.path.join(self.out_dir, "conserved.csv")
            append = getattr(self, "_csv_append", False) and os.path.exists(path)
            self._csv_file = open(path, "a" if append else "w", newline="")
            self._csv = csv.writer(self._csv_file)
            if not append:
                self._csv.writerow(CSV_COLUMNS)
        pending = [t for t in self.output_times if t > self.time + self._tol(t)]
        if not self.history:
            self.ctx.density()
            self.ctx.forces()
            self._log()
            if self.snapshots:
                self.write_snapshot()
        if t_end not in pending and t_end > self.time:
            pending.append(t_end)
            pending.sort()
        bar = None
        if self.progress:
            from tqdm.auto import tqdm

            bar = tqdm(total=t_end, initial=self.time, unit="t", desc=self.scene.name,
                       bar_format="{desc}: {percentage:3.0f}%|{bar}| t={n:.4g}/{total:.4g} [{elapsed}<{remaining}{postfix}]")
        t0 = _time.perf_counter()
        steps0 = self.steps

        def after_step(ctx):
            self._log()
            if bar is not None:
                el = _time.perf_counter() - t0
                bar.n = min(self.time, t_end)
                bar.set_postfix_str("step %d, %.1f steps/s" % (
                    self.steps, (self.steps - steps0) / el if el > 0 else 0.0), refresh=False)
                bar.update(0)
            if callback is not None:
                callback(self)

        try:
            for t_out in pending:
                if t_out > t_end + self._tol(t_end):
                    break
                advance(self.ctx, t_out, self.dt_max, on_step=after_step)
                if self.snapshots and (t_out in self.output_times):
                    last = abs(t_out - self.t_end) <= self._tol(self.t_end)
                    self.write_snapshot(checkpoint=self.checkpoints == "all"
                                        or (self.checkpoints == "last" and last))
                if self._csv_file is not None:
                    self._csv_file.flush()
        finally:
            self.wall_seconds += _time.perf_counter() - t0
            if bar is not None:
                bar.close()
            if self._csv_file is not None:
                self._csv_file.flush()
        return self

    @classmethod
    def restart(cls, path, *, t_end=None, out_dir=None, **kw):
        """Continue the run a snapshot with a checkpoint was written by
        (Simulation(checkpoints='last' or 'all')): the library's whole state
        is loaded, so the continuation is bitwise the uninterrupted run.
        t_end defaults to the original run's; snapshots continue numbering
        after the file's in out_dir (default: the file's directory)."""
        snap = _snap.read_snapshot(path)
        if snap.checkpoint is None:
            raise ValueError("%s has no checkpoint (write it with Simulation(checkpoints="
                             "'last' or 'all'))" % path)
        f = snap.fields
        n = f["pos"].shape[0]
        meta = dict(snap.metadata)
        scene = Scene(name=snap.scene or "restart", dim=snap.dim, pos=f["pos"],
                      vel=f.get("vel", np.zeros((n, 3))), mass=f["mass"], u=f["u"], h=f["h"],
                      params={}, t_end=float(t_end if t_end is not None else meta.get("t_end", snap.time)),
                      box=snap.box, periodic=snap.periodic, flags=f.get("flags"), metadata=meta)
        if out_dir is None:
            out_dir = os.path.dirname(os.path.abspath(path))
        kw.setdefault("units", snap.units)
        sim = cls(scene, scheme=snap.scheme, kernel=snap.kernel, out_dir=out_dir,
                  t_end=scene.t_end, **kw)
        sim.ctx.load_checkpoint(snap.checkpoint)
        base = os.path.basename(path)
        if base.startswith("snapshot_") and base[9:13].isdigit():
            sim._snap_index = int(base[9:13]) + 1
        sim.history.append(sim.conserved())  # the restart point (not written again)
        sim._csv_append = True  # conserved.csv goes on where the original stopped
        return sim

    @staticmethod
    def _tol(t):
        return 1e-12 * max(1.0, abs(t))

    def close(self):
        if self._csv_file is not None:
            self._csv_file.close()
            self._csv_file = None
            self._csv = None
        self.ctx.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
