"""Optional dependencies, imported only when a feature needs them.

``import disph`` needs numpy and cffi only.  Snapshots need h5py (the ``io``
extra), figures need matplotlib (the ``plot`` extra); without them the
feature raises an ImportError that names the extra to install.
"""
from __future__ import annotations

import importlib

#: module -> (extra, what it is for)
EXTRAS = {
    "h5py": ("io", "HDF5 snapshots (disph.snapshot, Simulation output, `python -m disph run/plot`)"),
    "yaml": ("io", "parameter files (`python -m disph run --params FILE.yml`)"),
    "matplotlib": ("plot", "figures (disph.analysis.plotting, `python -m disph plot`, the report's plots)"),
    "yt": (None, "disph.snapshot.to_yt"),
    "mpi4py": ("mpi", "distributed runs (disph.mpi, `mpirun -n P python -m disph run SCENE --mpi`; "
                      "also needs an MPI library, e.g. Debian's openmpi-bin and libopenmpi-dev)"),
}


def require(module):
    """Import and return an optional dependency, or raise an ImportError
    that says which extra brings it."""
    try:
        return importlib.import_module(module)
    except ImportError as e:
        name = module.split(".")[0]
        extra, what = EXTRAS[name]
        how = ("`pip install 'disph[%s]'` (from a checkout: `pip install './python[%s]'`), "
               "or `pip install %s`" % (extra, extra, name)) if extra else "`pip install %s`" % name
        raise ImportError("disph: %s is needed for %s but cannot be imported (%s). Install it "
                          "with %s." % (name, what, e, how)) from e
