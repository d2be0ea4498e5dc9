"""Reference solutions: the answers the scenes and the report are measured
against.  One module each; they need numpy only (scipy where a module says
so) and import nothing of disph above the binding.

* :mod:`disph.exact.riemann` -- the exact ideal-gas Riemann solver (Toro);
  its names are also those of this package (``disph.exact.RiemannSolver``,
  ``disph.exact.sod_tube_solution``);
* :mod:`disph.exact.stiffened` -- the stiffened-gas Riemann solver and the
  scaled water shock tube;
* :mod:`disph.exact.sedov` -- the Sedov-Taylor point explosion;
* :mod:`disph.exact.hugoniot` -- shocked states of any EOS (Tillotson impacts);
* :mod:`disph.exact.eos_ref` -- independent reference EOS (ideal, stiffened,
  Tillotson);
* :mod:`disph.exact.rt_linear` -- the linear Rayleigh-Taylor growth rate and
  mode shape;
* :mod:`disph.exact.hydrostatic` -- the per-row SPH hydrostatic balance;
* :mod:`disph.exact.gresho` -- the steady Gresho-Chan vortex profile;
* :mod:`disph.exact.mcnally` -- the McNally et al. (2012) Kelvin-Helmholtz
  set-up, mode amplitude and committed grid-code reference.
"""
import importlib

from .riemann import RiemannSolver, StarState, sod_tube_solution  # noqa: F401

#: the submodules, imported on first use (``disph.exact.sedov`` works after
#: ``import disph``; ``python -m disph.exact.stiffened`` runs its module once)
SUBMODULES = ("eos_ref", "gresho", "hugoniot", "hydrostatic", "mcnally", "riemann", "rt_linear",
              "sedov", "stiffened")

__all__ = ["RiemannSolver", "StarState", "sod_tube_solution", *SUBMODULES]


def __getattr__(name):
    if name in SUBMODULES:
        return importlib.import_module("." + name, __name__)
    raise AttributeError("module %r has no attribute %r" % (__name__, name))


def __dir__():
    return sorted(set(globals()) | set(SUBMODULES))
