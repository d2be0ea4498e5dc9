"""A run for tests/python/test_mpi.py, launched as

    mpirun -n P python tests/python/mpi_job.py CASE OUT.npz [--weights W0,W1,...]
                                                        [--rebuild auto|always]

CASE is one of mpi_cases.CASES.  Rank 0 writes to OUT.npz: the accelerations
after the opening passes (acc0) and after the first step (acc1), the final
fields, the reduced conservation log and the driver's counters, all in the
serial particle order."""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mpi_cases  # noqa: E402

from disph.mpi import MPIRun  # noqa: E402


def main():
    case, out = sys.argv[1], sys.argv[2]
    weights = None
    if "--weights" in sys.argv:
        weights = [float(x) for x in sys.argv[sys.argv.index("--weights") + 1].split(",")]
    rebuild = sys.argv[sys.argv.index("--rebuild") + 1] if "--rebuild" in sys.argv else "auto"
    scene, scheme, kernel, params = mpi_cases.build(case)
    run = MPIRun(scene, scheme=scheme, kernel=kernel, threads=1, params=params,
                 output_times=[scene.t_end], rank_weights=weights, rebuild=rebuild)
    got = {}

    def after_step(r):
        if r.steps == 1:
            f = r.gather_fields()
            if f is not None:
                got["acc1"] = f["acc"]

    run.open()
    f0 = run.gather_fields()
    run.run(callback=after_step, opened=True)
    f = run.gather_fields()
    cross = run.comm.allreduce(run.max_cross, op=run.MPI.MAX)
    migrated = run.comm.allreduce(run.migrated, op=run.MPI.SUM)
    if run.rank == 0:
        hist = {k: np.array([row[k] for row in run.history]) for k in run.history[0]}
        np.savez(out, acc0=f0["acc"], acc1=got["acc1"], **{"f_" + k: v for k, v in f.items()},
                 **{"h_" + k: v for k, v in hist.items()}, retries=run.retries, ranks=run.size,
                 max_cross=cross, comm=run.timing["comm"], step=run.timing["step"],
                 rebuilds=run.rebuilds, migrated=migrated)
    run.close()


if __name__ == "__main__":
    main()
