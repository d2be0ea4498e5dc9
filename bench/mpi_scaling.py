"""Weak and strong scaling of the distributed driver (disph.mpi) on 1 and 2
ranks, with the communication share of a step.

    python bench/mpi_scaling.py [--out report/mpi] [--steps 20]

runs, each with one OpenMP thread per rank (this machine has 2 cores; it
is shared with other jobs, so the times carry their load):

* the serial driver (disph.Simulation, 1 thread; and 2 OpenMP threads) as
  the baseline,
* ``mpirun -n P`` with P = 1, 2 of the Sedov blast (GDISPH, cubic kernel):
  strong scaling at n = 20^3 = 8000 particles, weak scaling at n = 16^3 =
  4096 (1 rank) against 20^3 = 8000 (2 ranks, 4000 per rank).

Each configuration runs --repeat times (default 3) and the fastest is
kept.  Per run: wall seconds per step (after the opening passes), the share spent
in MPI calls (alltoall(v), allreduce, allgather: the exchanges, the global
dt and the checks, including the wait for the slower rank), the share in
rebuilding the contexts (migration, ghost choice, set_particles + the STATE
unpack), and the ghost fraction (ghosts / locals, summed over the ranks).
Writes scaling.csv, scaling.md and scaling.png into --out."""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def job(n, steps, out):
    """Under mpirun: one Sedov run of `steps` steps, timings to out (rank 0)."""
    from disph.scenes import run_configuration
    from disph.mpi import MPIRun
    from disph.scenes import get_scene

    scene = get_scene("sedov", n=n)
    scheme, kernel, params = run_configuration(scene, None, None, ())
    run = MPIRun(scene, scheme=scheme, kernel=kernel, threads=1, params=params)
    run.open()
    ghosts = run.comm.allreduce(run.ng, op=run.MPI.SUM)
    for k in run.timing:
        run.timing[k] = 0.0 if k != "steps" else 0
    t0 = time.perf_counter()
    for _ in range(steps):
        run.step(1.0)
    wall = time.perf_counter() - t0
    t = run.comm.gather(dict(run.timing), root=0)
    if run.rank == 0:
        res = dict(ranks=run.size, n=run.n_total, steps=steps, wall=wall,
                   comm=float(np.mean([x["comm"] for x in t])),
                   rebuild=float(np.mean([x["rebuild"] for x in t])),
                   ghost_fraction=ghosts / run.n_total, retries=run.retries)
        with open(out, "w") as f:
            json.dump(res, f)
    run.close()


def serial(n, steps, threads):
    from disph.scenes import run_configuration
    from disph.scenes import get_scene
    from disph.simulation import Simulation

    scene = get_scene("sedov", n=n)
    scheme, kernel, params = run_configuration(scene, None, None, ())
    sim = Simulation(scene, scheme=scheme, kernel=kernel, threads=threads, params=params,
                     progress=False)
    sim.ctx.density()
    sim.ctx.forces()
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.ctx.step(1.0)
    wall = time.perf_counter() - t0
    sim.close()
    return dict(ranks=0, threads=threads, n=n ** 3, steps=steps, wall=wall, comm=0.0, rebuild=0.0,
                ghost_fraction=0.0, retries=0)


def mpirun(P, n, steps, tmp):
    # yield_when_idle: a rank waiting in MPI yields its core instead of
    # polling (this shared 2-core machine: the step time halves with it)
    env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1",
               OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_mpi_yield_when_idle="1")
    out = os.path.join(tmp, "mpi_%d_%d.json" % (P, n))
    subprocess.run(["mpirun", "--oversubscribe", "-n", str(P), sys.executable, __file__, "--job",
                    str(n), str(steps), out], env=env, check=True)
    with open(out) as f:
        return json.load(f)


def main():
    if "--job" in sys.argv:
        i = sys.argv.index("--job")
        return job(int(sys.argv[i + 1]), int(sys.argv[i + 2]), sys.argv[i + 3])
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=os.path.join(ROOT, "report", "mpi"))
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs each")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    best = lambda runs: min(runs, key=lambda r: r["wall"])  # noqa: E731 (a shared machine)
    for n in (16, 20):
        for threads in (1, 2):
            r = best([serial(n, a.steps, threads) for _ in range(a.repeat)])
            r["kind"] = "serial, %d thread%s" % (threads, "s" if threads > 1 else "")
            rows.append(r)
            print(r, flush=True)
    for P, n in ((1, 16), (1, 20), (2, 20)):
        r = best([mpirun(P, n, a.steps, a.out) for _ in range(a.repeat)])
        r["kind"] = "mpi"
        r["threads"] = 1
        rows.append(r)
        print(r, flush=True)
    import csv

    keys = ["kind", "ranks", "threads", "n", "steps", "wall", "comm", "rebuild", "ghost_fraction",
            "retries"]
    with open(os.path.join(a.out, "scaling.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: r[k] for k in keys})
    lines = ["| run | ranks x threads | particles | s / step | MPI share | rebuild share | "
             "ghosts / particles |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| %s | %s | %d | %.4f | %.0f%% | %.0f%% | %.2f |" % (
            r["kind"], "%d x %d" % (max(r["ranks"], 1), r["threads"]), r["n"],
            r["wall"] / r["steps"], 100 * r["comm"] / r["wall"], 100 * r["rebuild"] / r["wall"],
            r["ghost_fraction"]))
    with open(os.path.join(a.out, "scaling.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return 0
    mp = [r for r in rows if r["kind"] == "mpi"]
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.5))
    lab = ["1 rank, n=%d" % mp[0]["n"], "1 rank, n=%d" % mp[1]["n"], "2 ranks, n=%d" % mp[2]["n"]]
    per = [r["wall"] / r["steps"] for r in mp]
    comm = [r["comm"] / r["steps"] for r in mp]
    reb = [r["rebuild"] / r["steps"] for r in mp]
    x = np.arange(3)
    ax[0].bar(x, np.array(per) - np.array(comm) - np.array(reb), label="compute")
    ax[0].bar(x, reb, bottom=np.array(per) - np.array(comm) - np.array(reb), label="rebuild")
    ax[0].bar(x, comm, bottom=np.array(per) - np.array(comm), label="MPI")
    ax[0].set_xticks(x, lab, fontsize=8)
    ax[0].set_ylabel("wall s / step")
    ax[0].legend(fontsize=8)
    ax[0].set_title("Sedov, per step (shared 2-core machine)", fontsize=9)
    ser = {(r["n"], r["threads"]): r["wall"] / r["steps"] for r in rows if r["ranks"] == 0}
    n2 = mp[2]["n"]
    ax[1].bar([0, 1, 2], [ser[(n2, 1)], ser[(n2, 2)], per[2]], color=["C7", "C7", "C0"])
    ax[1].set_xticks([0, 1, 2], ["serial 1 thr", "serial 2 thr", "MPI 2 ranks"], fontsize=8)
    ax[1].set_title("strong scaling, n = %d" % n2, fontsize=9)
    ax[1].set_ylabel("wall s / step")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "scaling.png"), dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
