"""Measures of runs: what the tests, examples, plots and the report compute
from particles.

* :mod:`disph.analysis.measures` -- the flow diagnostics (its names are also
  those of this package: ``disph.analysis.sod_l1``, ``kh_mode_amplitude``,
  ``mass_density``, ...);
* :mod:`disph.analysis.eos` -- the measures of the scenes with non-ideal
  equations of state (stiffened tube, impacts);
* :mod:`disph.analysis.plotting` -- the matplotlib figures of snapshots
  (``python -m disph plot``; needs the ``plot`` extra when a figure is drawn).
"""
from . import eos, plotting  # noqa: F401
from .measures import (  # noqa: F401
    blob_surviving_fraction, colour_field_periodic, convex_hull, fit_cosh_growth_rate,
    fit_growth_rate, kh_mode_amplitude, mass_density, mixing_fraction, polygon_area,
    radial_profile, rt_mode_amplitude, sod_l1, square_shape)
