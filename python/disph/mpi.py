"""Distributed runs with MPI (mpi4py): ``mpirun -n P python -m disph run SCENE --mpi``.

Every rank owns the particles inside its domain, a box of a recursive
coordinate bisection (RCB) of the initial positions balanced by particle
count (optionally weighted per rank, ``rank_weights``).  A rank's context
holds its own particles and, after them, read-only ghosts
(``disph_ctx_set_nghost``): the particles of other ranks within

    max(2 h_j, 2 H_r) (1 + margin)

of its domain (H_r the largest h of rank r, periodic images included), so
that every pair within either support radius (2h: every kernel's support)
is present.  One ``disph_step`` per rank and step; the library calls the
exchange function of this module at its fixed points:

* DENSITY (after the drift): the ghosts get their owners' predicted state
  (``DISPH_GHOST_DENSITY`` records: one contiguous buffer per rank pair,
  ``MPI_Alltoallv``);
* FORCE (after the density pass): the ghost region is checked to still
  cover every pair at the new h and positions (see ``_covered``); then the
  density outputs (``DISPH_GHOST_FORCE``) go to the ghosts;
* DT: the global step, ``MPI_Allreduce(MIN)``;
* END: every rank's status, ``MPI_Allreduce(MAX)``: one failure undoes the
  step on all ranks.

A step whose ghost region turned out too small is undone on every rank and
taken again from the same state with a margin 1.5x larger (counted in
``retries``).  When the next step might not be covered any more (the same
test with the last step's drift added; or after every step with
``rebuild="always"``), the particles that left their domain move to their
new owner with their whole state (``DISPH_GHOST_STATE`` records, including
the forces that open the next step), the ghosts are chosen again and the
contexts rebuilt (counted in ``rebuilds``).  A run is the serial run up to
the order of the neighbour sums.

Snapshots are gathered to rank 0 and written there in the serial layout
(``snapshot_NNNN.hdf5``, particles in the serial order; no checkpoint is
attached); ``conserved.csv`` holds the sums reduced over the ranks.

Limits (see docs/mpi.md): global time steps only; every rank builds the
whole initial scene and keeps an (n_local x P) distance table, both fine
for P and n of a workstation, not for 1e9 particles; a rank without
particles holds no context and only takes part in the collectives.
"""
from __future__ import annotations

import csv
import math
import os
import sys
import time as _time

import numpy as np

from . import snapshot as _snap
from .errors import DisphError
from .simulation import advance

def import_mpi():
    """mpi4py's MPI module, or an ImportError naming what to install."""
    from ._optional import require

    require("mpi4py")
    from mpi4py import MPI

    return MPI


# ---------------------------------------------------------------------------
# Geometry: recursive coordinate bisection and distances to domain boxes
# ---------------------------------------------------------------------------


def rcb(pos, dim, lo, hi, weights):
    """Split the box [lo, hi) into len(weights) boxes by recursive coordinate
    bisection of the points pos, each part's count proportional to its
    weight.  Returns (boxes (P, 2, 3), tree): tree nodes (axis, cut, left,
    right), leaves are -1 - rank."""
    P = len(weights)
    boxes = np.zeros((P, 2, 3))
    tree = []

    def split(idx, ranks, blo, bhi):
        if len(ranks) == 1:
            boxes[ranks[0], 0], boxes[ranks[0], 1] = blo, bhi
            return -1 - ranks[0]
        half = len(ranks) // 2
        wl, wr = sum(weights[r] for r in ranks[:half]), sum(weights[r] for r in ranks[half:])
        p = pos[idx]
        ext = [(p[:, a].max() - p[:, a].min()) if len(idx) else (bhi[a] - blo[a])
               for a in range(dim)]
        axis = int(np.argmax(ext))
        order = idx[np.argsort(p[:, axis], kind="stable")]
        nl = int(round(len(idx) * wl / (wl + wr))) if wl + wr > 0 else len(idx) // 2
        xs = pos[order, axis]
        if nl <= 0:
            cut = blo[axis] if np.isfinite(blo[axis]) else (xs[0] if len(xs) else 0.0)
        elif nl >= len(idx):
            cut = bhi[axis] if np.isfinite(bhi[axis]) else np.nextafter(xs[-1], np.inf)
        else:
            cut = 0.5 * (xs[nl - 1] + xs[nl])
        node = len(tree)
        tree.append([axis, cut, 0, 0])
        mask = pos[idx, axis] < cut
        llo, lhi, rlo, rhi = blo.copy(), bhi.copy(), blo.copy(), bhi.copy()
        lhi[axis] = rlo[axis] = cut
        tree[node][2] = split(idx[mask], ranks[:half], llo, lhi)
        tree[node][3] = split(idx[~mask], ranks[half:], rlo, rhi)
        return node

    split(np.arange(pos.shape[0]), list(range(P)), np.asarray(lo, float).copy(),
          np.asarray(hi, float).copy())
    return boxes, tree


def owner(tree, pos):
    """The rank whose RCB box holds each point."""
    out = np.empty(pos.shape[0], dtype=np.int64)
    if not tree:
        out[:] = 0
        return out

    def walk(node, idx):
        if node < 0:
            out[idx] = -1 - node
            return
        axis, cut, left, right = tree[node]
        m = pos[idx, axis] < cut
        walk(left, idx[m])
        walk(right, idx[~m])

    walk(0, np.arange(pos.shape[0]))
    return out


def box_distance(pos, box, dim, periodic, blo, blen):
    """Distance from each point to the box [lo, hi], periodic axes by their
    nearest image."""
    d2 = np.zeros(pos.shape[0])
    for a in range(dim):
        lo, hi = box[0, a], box[1, a]
        x = pos[:, a]
        if periodic[a]:
            L = blen[a]
            if hi - lo >= L:
                continue
            below = np.mod(lo - x, L)  # distance going up to lo
            above = np.mod(x - hi, L)  # distance going down to hi
            inside = np.mod(x - lo, L) < (hi - lo)
            g = np.where(inside, 0.0, np.minimum(below, above))
        else:
            g = np.maximum(np.maximum(lo - x, x - hi), 0.0)
        d2 += g * g
    return np.sqrt(d2)


# ---------------------------------------------------------------------------
# The driver
# ---------------------------------------------------------------------------

_DENS, _FORCE, _DT, _END = 0, 1, 2, 3  # enum disph_exchange_stage
_ERR_STATE = 4
_SUM_STATS = ("mass", "mom_x", "mom_y", "mom_z", "ekin", "etherm", "epot_ext", "n")


class MPIRun:
    """A scene run on the ranks of ``comm`` (default COMM_WORLD).

    Same arguments as :class:`disph.Simulation` where they overlap.  Every
    rank must construct it with the same arguments.  ``margin`` is the
    starting ghost margin, ``rank_weights`` the share of particles per rank
    (default equal; a 0 makes a rank empty, for tests).
    """

    def __init__(self, scene, *, scheme="disph", kernel="cubic", threads=0, out_dir=None,
                 output_times=None, t_end=None, dt_max=math.inf, params=None, comm=None,
                 margin=0.3, rank_weights=None, units=None, snapshots=True, rebuild="auto",
                 **more_params):
        MPI = import_mpi()
        self.MPI = MPI
        self.comm = comm if comm is not None else MPI.COMM_WORLD
        self.rank, self.size = self.comm.Get_rank(), self.comm.Get_size()
        self.scene = scene
        self.scheme, self.kernel = scheme, kernel
        self.t_end = float(t_end if t_end is not None else scene.t_end)
        self.dt_max = float(dt_max)
        self.out_dir = out_dir
        self.snapshots = snapshots and out_dir is not None
        self.units = _snap.Units.coerce(units)
        self.margin = float(margin)
        self.retries = 0
        self.max_cross = 0.0  # the largest drift in one step over the narrowest domain
        if rebuild not in ("auto", "always"):
            raise ValueError("rebuild must be 'auto' or 'always', got %r" % (rebuild,))
        self.rebuild = rebuild
        self.rebuilds = 0
        self.migrated = 0  # particles this rank sent to a new owner
        self._fresh = True
        over = dict(params or {})
        over.update(more_params)
        # the whole initial state on every rank (deterministic scenes)
        ctx0 = scene.make_context(scheme=scheme, kernel=kernel, threads=threads, **over)
        if ctx0.get_param("timesteps") != 0:
            raise ValueError("--mpi runs use one global time step (timesteps = 0)")
        self.template = ctx0
        self.params = ctx0.params()
        self.dim = scene.dim
        self.periodic = tuple(bool(p) for p in ctx0.periodic)
        blo, bhi = (np.asarray(b, dtype=float) for b in ctx0.box)
        self.blo, self.blen = blo, bhi - blo
        self.rs = ctx0.ghost_record_size("state")
        self.off = {f: ctx0.ghost_record_offset("state", f) for f in ("pos", "h", "mass")}
        n = ctx0.n
        self.n_total = n
        rec = ctx0.ghost_pack("state", np.arange(n))
        pos = ctx0.get("pos")
        lo = np.where(self.periodic, blo, -np.inf)
        hi = np.where(self.periodic, bhi, np.inf)
        w = list(rank_weights) if rank_weights is not None else [1.0] * self.size
        if len(w) != self.size:
            raise ValueError("rank_weights needs %d entries" % self.size)
        self.boxes, self.tree = rcb(pos, self.dim, lo, hi, w)
        mine = np.nonzero(owner(self.tree, pos) == self.rank)[0]
        self.gid = mine.astype(np.int64)
        self.local = rec[mine]
        self.ctx = None
        self.time, self.steps, self.last_dt = 0.0, 0, 0.0
        self.u_clips = 0.0
        self.e_clipped = 0.0
        self.history = []
        self.timing = dict(step=0.0, comm=0.0, rebuild=0.0, steps=0)
        self.snapshot_files = []
        self._snap_index = 0
        if output_times is None:
            output_times = [t for t in scene.output_times() if t < self.t_end] + [self.t_end]
        self.output_times = sorted(set(float(t) for t in output_times if 0 < t <= self.t_end)
                                   | {self.t_end})
        if out_dir is not None and self.rank == 0:
            os.makedirs(out_dir, exist_ok=True)

    # -- records ------------------------------------------------------------
    def _alltoallv(self, send, width, dtype=float):
        """send: list (one per rank) of arrays (k_r, width); returns the
        concatenated received rows (in rank order) and the per-rank counts."""
        t0 = _time.perf_counter()
        MPI = self.MPI
        counts = np.array([len(s) for s in send], dtype=np.int64)
        rcounts = np.empty(self.size, dtype=np.int64)
        self.comm.Alltoall(counts, rcounts)
        sbuf = (np.concatenate([np.asarray(s, dtype=dtype).reshape(-1, width) for s in send])
                if counts.sum() else np.empty((0, width), dtype=dtype))
        rbuf = np.empty((int(rcounts.sum()), width), dtype=dtype)
        mt = MPI.DOUBLE if dtype == float else MPI.INT64_T
        sc, rc = counts * width, rcounts * width
        sd = np.concatenate([[0], np.cumsum(sc)[:-1]])
        rd = np.concatenate([[0], np.cumsum(rc)[:-1]])
        self.comm.Alltoallv([np.ascontiguousarray(sbuf), (sc, sd), mt], [rbuf, (rc, rd), mt])
        self.timing["comm"] += _time.perf_counter() - t0
        return rbuf, rcounts

    def _allreduce(self, x, op):
        t0 = _time.perf_counter()
        r = self.comm.allreduce(x, op=op)
        self.timing["comm"] += _time.perf_counter() - t0
        return r

    def _allgather(self, x):
        t0 = _time.perf_counter()
        r = self.comm.allgather(x)
        self.timing["comm"] += _time.perf_counter() - t0
        return r

    # -- decomposition --------------------------------------------------------
    def _migrate(self):
        """Move the local records whose particle left the domain."""
        pos = self.local[:, self.off["pos"]:self.off["pos"] + 3]
        dest = owner(self.tree, pos)
        self.migrated += int((dest != self.rank).sum())
        send = [self.local[dest == r] for r in range(self.size)]
        gsend = [self.gid[dest == r].astype(float)[:, None] for r in range(self.size)]
        rec, _ = self._alltoallv(send, self.rs)
        g, _ = self._alltoallv(gsend, 1)
        gid = g[:, 0].astype(np.int64)
        order = np.argsort(gid, kind="stable")
        self.local, self.gid = rec[order], gid[order]

    def _build(self):
        """This rank's context: the local records, then the ghosts."""
        t0 = _time.perf_counter()
        nloc = len(self.local)
        op, oh = self.off["pos"], self.off["h"]
        pos = self.local[:, op:op + 3]
        h = self.local[:, oh]
        hmax = self._allgather(float(h.max()) if nloc else 0.0)
        counts = self._allgather(nloc)
        self.nonempty = np.array([c > 0 for c in counts])
        P = self.size
        D = np.empty((nloc, P))
        send = np.zeros((nloc, P), dtype=bool)
        for r in range(P):
            D[:, r] = box_distance(pos, self.boxes[r], self.dim, self.periodic, self.blo, self.blen)
            if r != self.rank and self.nonempty[r]:
                send[:, r] = D[:, r] < np.maximum(2 * h, 2 * hmax[r]) * (1 + self.margin)
        self.D, self.sent = D, send
        self.send_idx = [np.nonzero(send[:, r])[0] for r in range(P)]
        ghosts, gcounts = self._alltoallv([self.local[i] for i in self.send_idx], self.rs)
        self.ng = len(ghosts)
        self.nloc = nloc
        self.x0 = pos.copy()
        if self.ctx is not None:
            self.ctx.close()
            self.ctx = None
        if nloc:
            ctx = _clone_context(self.template, self.scene)
            allrec = np.concatenate([self.local, ghosts]) if self.ng else self.local
            n = len(allrec)
            p = allrec[:, op:op + 3]
            ones = np.ones(n)
            ctx.set_particles(np.ascontiguousarray(p), None, ones, ones,
                              np.ascontiguousarray(allrec[:, oh]))
            ctx.set_nghost(self.ng)
            ctx.ghost_unpack("state", np.arange(n), allrec)
            ctx.set_clock(self.time, self.steps, last_dt=self.last_dt)
            ctx.set_exchange(self._exchange_cb)
            self.ctx = ctx
            self.valid = bool(np.all(allrec[:, 0].astype(np.int64) & 2))
        else:
            self.valid = True
        self.timing["rebuild"] += _time.perf_counter() - t0

    # -- the exchange -------------------------------------------------------
    def _exchange_cb(self, stage, status, value):
        try:
            return self._exchange(stage, status, value)
        except BaseException:  # never return into C with a half-done collective
            import traceback

            traceback.print_exc()
            sys.stderr.flush()
            self.comm.Abort(3)
            return _ERR_STATE

    def _exchange(self, stage, status, value):
        MPI = self.MPI
        if stage == _DT:
            dt = self._allreduce(value[0] if value is not None else self._dt_cap, MPI.MIN)
            st = self._allreduce(int(status), MPI.MAX)
            if st:
                return st
            if value is not None:
                value[0] = dt
            return 0
        st = self._allreduce(int(status), MPI.MAX)
        if stage == _END or st:
            return st
        if stage == _FORCE and not self._covered():
            self._short = True
            return _ERR_STATE
        pass_ = "density" if stage == _DENS else "forces"
        if self.ctx is not None:
            send = [self.ctx.ghost_pack(pass_, i) for i in self.send_idx]
            width = send[0].shape[1]
        else:
            width = self.template.ghost_record_size(pass_)
            send = [np.empty((0, width)) for _ in range(self.size)]
        rec, _ = self._alltoallv(send, width)
        if self.ctx is not None and self.ng:
            self.ctx.ghost_unpack(pass_, np.arange(self.nloc, self.nloc + self.ng), rec)
        return 0

    def _covered(self, ahead=0.0):
        """After the density pass: is every pair within max(2h_i, 2h_j) (5%
        slack for the h iteration) between a local particle and a particle
        elsewhere present?  A particle j that rank r does not hold was
        D[j, r] from r's box when the ghosts were chosen, so it is at least
        D - d_j - e_r from r's particles now (d_j its drift since then, e_r
        how far r's particles are outside r's box).  ahead: a drift to allow on top
        (the largest over the ranks counts), to ask whether the next step
        will still be covered."""
        MPI = self.MPI
        if self.ctx is not None and self.nloc:
            r = self.ctx.ghost_pack("density", np.arange(self.nloc))
            po = self.ctx.ghost_record_offset("density", "pos")
            ho = self.ctx.ghost_record_offset("density", "h")
            x, h = r[:, po:po + 3], r[:, ho]
            dx = x - self.x0
            for a in range(self.dim):
                if self.periodic[a]:
                    L = self.blen[a]
                    dx[:, a] -= L * np.round(dx[:, a] / L)
            drift = np.sqrt((dx[:, :self.dim] ** 2).sum(axis=1))
            out = box_distance(x, self.boxes[self.rank], self.dim, self.periodic, self.blo, self.blen)
            mine = (float(h.max()), float(out.max()), float(ahead))
        else:
            mine = (0.0, 0.0, float(ahead))
        allv = np.array(self._allgather(mine))
        ok = True
        if self.ctx is not None and self.nloc:
            H, e = allv[:, 0], allv[:, 1]
            need = (np.maximum(2.1 * H[None, :], 2.1 * h[:, None]) + drift[:, None] + e[None, :]
                    + 2.0 * allv[:, 2].max())
            bad = (~self.sent) & (self.D < need) & self.nonempty[None, :]
            bad[:, self.rank] = False
            ok = not bad.any()
        return bool(self._allreduce(ok, MPI.LAND))

    # -- running --------------------------------------------------------------
    def _collective_step(self, dt_cap):
        """One step on every rank; False if the ghost region was too small
        (the step is undone everywhere), raises on another failure."""
        MPI = self.MPI
        self._short = False
        self._dt_cap = dt_cap
        need = self._allreduce(not self.valid, MPI.LOR)
        rc, msg = 0, ""
        if self.ctx is not None:
            if need and self.valid:  # keep the ranks' call sequences equal
                u = self.ctx.get("u")
                self.ctx.set_field("u", u)
            try:
                self.ctx.step(dt_cap)
            except DisphError as e:
                rc, msg = e.code, str(e)
        else:  # no particles: meet the others at every exchange point
            # (the order of disph_step: [DENSITY, FORCE,] DT, then unless it
            # failed DENSITY, FORCE, END)
            st = 0
            if need:
                st = self._exchange(_DENS, 0, None)
                st = self._exchange(_FORCE, st, None)
            v = np.array([dt_cap])
            st = self._exchange(_DT, st, v)
            if not st:
                st = self._exchange(_DENS, st, None)
                st = self._exchange(_FORCE, st, None)
                st = self._exchange(_END, st, None)
            rc = st
        short = self._allreduce(self._short, MPI.LOR)
        if short:
            return False
        if rc:
            msgs = self._allgather((rc, msg))
            first = next(((r, c, m) for r, (c, m) in enumerate(msgs) if c and "exchange function" not in m),
                         next((r, c, m) for r, (c, m) in enumerate(msgs) if c))
            from .errors import error_for

            raise error_for(first[1], "step (rank %d): %s" % (first[0], first[2]))
        return True

    def _sync_clock(self):
        if self.ctx is not None:
            s = self.ctx.stats()
            mine = (s["time"], s["steps"], s["last_dt"], s["u_clips"], s["e_clipped"])
        else:
            mine = None
        allv = [v for v in self._allgather(mine) if v is not None]
        self.time, steps, self.last_dt = allv[0][0], allv[0][1], allv[0][2]
        self.steps = int(steps)

    def _widen(self):
        """A step found its ghost region too small: 1.5x the margin."""
        self.retries += 1
        if self.retries > 60:  # 0.3 * 1.5^60: every particle is everywhere long before
            raise RuntimeError("the ghost region never covers the neighbours (%d retries, "
                               "margin %g): a bug, please report" % (self.retries, self.margin))
        self.margin = max(self.margin, 0.1) * 1.5

    def step(self, dt_cap):
        """One step on every rank (call it on all of them with the same dt_cap)."""
        dt_cap = float(dt_cap)
        if not (dt_cap > 0 and math.isfinite(dt_cap)):  # before any collective
            raise ValueError("dt_cap = %r must be finite and > 0" % dt_cap)
        t0 = _time.perf_counter()
        if self.ctx is not None and not self._fresh:  # the state to retake a step from
            self.local = self.ctx.ghost_pack("state", np.arange(self.nloc))
        state = (self.local.copy(), self.gid.copy())
        op = self.off["pos"]
        xprev = self.local[:, op:op + 3].copy()
        while not self._collective_step(dt_cap):
            self._widen()
            self.local, self.gid = state
            self._build()
        self._sync_clock()
        self.valid, self._fresh = True, False
        step_drift = 0.0
        if self.ctx is not None and self.nloc:
            x = self.ctx.ghost_pack("density", np.arange(self.nloc))
            po = self.ctx.ghost_record_offset("density", "pos")
            dx = x[:, po:po + 3] - xprev
            for a in range(self.dim):
                if self.periodic[a]:
                    dx[:, a] -= self.blen[a] * np.round(dx[:, a] / self.blen[a])
            step_drift = float(np.sqrt((dx[:, :self.dim] ** 2).sum(axis=1)).max())
            ext = self.boxes[:, 1, :self.dim] - self.boxes[:, 0, :self.dim]
            ext = ext[np.isfinite(ext) & (ext > 0)]
            if ext.size:
                self.max_cross = max(self.max_cross, step_drift / float(ext.min()))
        # a new decomposition (migration, ghosts, contexts) when the next step
        # might not be covered any more, or always
        if self.rebuild == "always" or not self._covered(ahead=step_drift):
            if self.ctx is not None:
                self.local = self.ctx.ghost_pack("state", np.arange(self.nloc))
            self._migrate()
            self._build()
            self._fresh = True
            self.rebuilds += 1
        self.timing["step"] += _time.perf_counter() - t0
        self.timing["steps"] += 1

    def stat(self, name):
        """The run clock shared by every rank ('time', 'steps', 'last_dt'),
        as a Context answers it: what :func:`disph.simulation.advance` asks."""
        clock = {"time": self.time, "steps": float(self.steps), "last_dt": self.last_dt}
        if name not in clock:
            raise KeyError("MPIRun.stat knows %s, not %r" % (", ".join(clock), name))
        return clock[name]

    def open(self):
        """The opening density and force passes (before the first snapshot)."""
        self._build()
        MPI = self.MPI
        while True:
            self._short = False
            rc, msg = 0, ""
            st = self._exchange(_DENS, 0, None)
            if self.ctx is not None and not st:
                try:
                    self.ctx.compute_density()
                except DisphError as e:
                    rc, msg = e.code, str(e)
            st = self._exchange(_FORCE, rc, None)
            if self._allreduce(self._short, MPI.LOR):
                self._widen()
                self._build()
                continue
            if self.ctx is not None and not st:
                try:
                    self.ctx.compute_forces()
                except DisphError as e:
                    rc, msg = e.code, str(e)
            rcs = self._allgather((rc, msg))
            bad = [(r, c, m) for r, (c, m) in enumerate(rcs) if c]
            if bad:
                from .errors import error_for

                raise error_for(bad[0][1], "opening passes (rank %d): %s" % (bad[0][0], bad[0][2]))
            break
        self.local = self.ctx.ghost_pack("state", np.arange(self.nloc)) if self.ctx else self.local
        self._build()  # the records are now current: the first step needs no opening pass

    def conserved(self):
        """The conservation row, sums over all ranks (rank order)."""
        mine = {k: (self.ctx.stat(k) if self.ctx is not None else 0.0) for k in _SUM_STATS}
        allv = self._allgather(mine)
        row = {"step": self.steps, "time": self.time, "dt": self.last_dt if self.steps else 0.0}
        for k in _SUM_STATS:
            row[k] = float(sum(v[k] for v in allv))
        row["etot"] = row["ekin"] + row["etherm"] + row["epot_ext"]
        return row

    def gather_fields(self):
        """{name: array} of every particle in the serial order (on rank 0;
        None elsewhere)."""
        mine = None
        if self.ctx is not None:
            f = _snap.fields_from_context(self.ctx)
            mine = {k: np.asarray(v)[:self.nloc] for k, v in f.items()}
            mine["_gid"] = self.gid
        allv = self.comm.gather(mine, root=0)
        if self.rank != 0:
            return None
        parts = [v for v in allv if v is not None]
        gid = np.concatenate([p["_gid"] for p in parts])
        order = np.argsort(gid)
        keys = [k for k in parts[0] if k != "_gid" and all(k in p for p in parts)]
        return {k: np.concatenate([p[k] for p in parts])[order] for k in keys}

    def write_snapshot(self):
        fields = self.gather_fields()
        path = None
        if self.rank == 0:
            path = os.path.join(self.out_dir, "snapshot_%04d.hdf5" % self._snap_index)
            meta = dict(self.scene.metadata)
            meta["t_end"] = self.t_end
            meta["mpi_ranks"] = self.size
            _snap.write_snapshot(path, fields, time=self.time, dim=self.scene.dim,
                                 box=self.scene.box, periodic=self.scene.periodic,
                                 scheme=self.scheme, kernel=self.kernel, params=self.params,
                                 step=self.steps, scene=self.scene.name, metadata=meta,
                                 units=self.units)
            self.snapshot_files.append(path)
        self._snap_index += 1
        return path

    def run(self, progress=False, callback=None, opened=False):
        """Step to t_end with the serial driver's dt caps (output times hit
        exactly), writing snapshots and conserved.csv on rank 0; callback(run)
        after every step (on every rank).  opened: open() was called."""
        t_start = _time.perf_counter()
        if not opened:
            self.open()
        self.history.append(self.conserved())
        writer = fh = None
        if self.out_dir is not None and self.rank == 0:
            fh = open(os.path.join(self.out_dir, "conserved.csv"), "w", newline="")
            writer = csv.writer(fh)
            writer.writerow(("step", "time", "dt", "mass", "mom_x", "mom_y", "mom_z", "ekin",
                             "etherm", "epot_ext", "etot"))

        def log(row):
            if writer is not None:
                writer.writerow(["%d" % row["step"]] + ["%.17g" % row[c] for c in
                                                        ("time", "dt", "mass", "mom_x", "mom_y",
                                                         "mom_z", "ekin", "etherm", "epot_ext",
                                                         "etot")])

        log(self.history[-1])
        if self.snapshots:
            self.write_snapshot()
        def after_step(run):
            row = self.conserved()
            self.history.append(row)
            log(row)
            if callback is not None:
                callback(self)
            if progress and self.rank == 0 and self.steps % 50 == 0:
                print("step %d t = %.6g (retries %d)" % (self.steps, self.time, self.retries),
                      flush=True)

        try:
            for t_out in self.output_times:
                advance(self, t_out, self.dt_max, on_step=after_step)
                if self.snapshots:
                    self.write_snapshot()
        finally:
            if fh is not None:
                fh.close()
        self.wall_seconds = _time.perf_counter() - t_start
        return self

    def close(self):
        if self.ctx is not None:
            self.ctx.close()
            self.ctx = None


def _clone_context(template, scene):
    """A new Context with the parameters of template and the scene's materials."""
    from .core import Context

    c = Context(scheme=template.scheme, kernel=template.kernel, dim=template.dim)
    for k, v in template.params().items():
        if k in ("dim", "scheme", "kernel"):
            continue
        c.set_param(k, v)
    for mid, (eos, eos_params) in (scene.materials or {}).items():
        c.set_material(mid, eos, **eos_params)
    return c
