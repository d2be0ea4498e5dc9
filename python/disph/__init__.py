"""disph -- Python interface to libdisph (standard SPH and DISPH).

Main entry points:

* :class:`disph.Context` -- one C context: parameters, particles, density,
  forces, leapfrog steps (thin, validated, Pythonic).
* :mod:`disph.scenes` -- the standard test set-ups (Sod, hydrostatic square,
  Kelvin-Helmholtz, Rayleigh-Taylor, Sedov-Taylor, blob) as :class:`Scene`.
* :class:`disph.Simulation` -- runs a scene to t_end with snapshots,
  a progress bar and a per-step conservation log (conserved.csv).
* :mod:`disph.exact` (reference solutions: Riemann solver, Sedov-Taylor,
  Hugoniots, ...), :mod:`disph.snapshot` (SWIFT/GADGET HDF5),
  :mod:`disph.analysis` (measures and figures), :mod:`disph.report` (the
  work-precision report), :mod:`disph.mpi` (distributed runs).
* ``python -m disph run|plot|scenes|report|stability`` -- the command line.

The shared library is found via ``$DISPH_LIBRARY``, the in-tree
``build/libdisph.so``, the package directory, then the system; its ABI
version is checked at import.  ``__version__`` is the version written in
the header the package loads (``disph.h``, the one version source).

Layers (a module imports only from its own layer and those below it):
the binding (``_ffi``, ``_optional``, ``errors``, ``tables``, ``arrays``,
``core``, ``kernels``, ``formulation``); runs (``scene``, ``snapshot``,
``simulation``, ``runfiles``); ``exact/`` (binding only); ``scenes/``;
``analysis/``; ``report/`` and ``stability``; on top ``mpi``, ``cli``,
``__main__`` and this ``__init__``.
"""
from ._ffi import (EXPECTED_ABI, HEADER_PATH, HEADER_VERSION, LIBRARY_PATH, CDEF,  # noqa: F401
                   CDEF_FUNCTIONS, ffi, lib)
from .errors import (
    DisphError,
    DisphValueError,
    DisphTypeError,
    DisphMemoryError,
    DisphStateError,
    DisphConvergenceError,
    DisphUnsupportedError,
    DisphNonPhysicalError,
)
from .core import (
    Context,
    tillotson_params,
    eos_info,
    scheme_ghost_fields,
    scheme_info,
    EOS_IDS,
    version_number,
    version_string,
    abi_version,
    build_info,
    status_string,
    param_id,
    param_name,
    param_info,
    param_bounds,
    param_default,
    scheme_id,
    scheme_name,
    kernel_id,
    kernel_name,
    field_id,
    field_name,
    field_components,
    PARAM_IDS,
    PARAM_NAMES,
    FIELD_IDS,
    FIELD_NAMES,
    STAT_IDS,
    SCHEME_IDS,
    KERNEL_IDS,
    FLAG_FIXED,
)
from . import exact, scenes  # noqa: F401
from .scenes import Scene, SCENES, get_scene
from .simulation import Simulation

__version__ = HEADER_VERSION

__all__ = [
    "Context", "tillotson_params", "eos_info", "scheme_ghost_fields", "scheme_info", "EOS_IDS", "Simulation", "Scene", "SCENES", "get_scene",
    "DisphError", "DisphValueError", "DisphTypeError", "DisphMemoryError",
    "DisphStateError", "DisphConvergenceError", "DisphUnsupportedError", "DisphNonPhysicalError",
    "version_number", "version_string", "abi_version", "build_info", "status_string",
    "param_id", "param_name", "param_info", "param_bounds", "param_default",
    "scheme_id", "scheme_name", "kernel_id", "kernel_name",
    "field_id", "field_name", "field_components",
    "PARAM_IDS", "PARAM_NAMES", "FIELD_IDS", "FIELD_NAMES", "STAT_IDS", "SCHEME_IDS",
    "KERNEL_IDS", "FLAG_FIXED", "EXPECTED_ABI", "HEADER_PATH", "LIBRARY_PATH", "CDEF",
    "CDEF_FUNCTIONS", "ffi", "lib",
]
