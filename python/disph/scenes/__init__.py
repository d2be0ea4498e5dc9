"""The standard test problems as :class:`Scene` objects (each set-up is described
in its function's docstring; ``python -m disph scenes`` lists them all).

Every scene function takes a resolution ``n`` and scheme-independent physical
arguments and returns particles plus the parameters the problem needs; the
formulation (SSPH / DISPH) and the kernel are chosen when running it::

    sc = disph.scenes.sod_1d(n=400)
    ctx = sc.make_context(scheme="disph")        # particles already set
    sim = disph.Simulation(sc, scheme="ssph", out_dir="out")

All scenes but Rayleigh-Taylor use equal-mass particles on lattices
(different spacings in regions of different density) and u = P / ((gamma - 1)
rho) from the region's nominal density (the lattice densities are exact by
construction and recorded in ``metadata``).  Rayleigh-Taylor uses one lattice
with masses proportional to the density, and each formulation starts from
its own SPH hydrostatic balance (``Scene.equilibrium``).  A scene switches on
only what it needs: gravity (``ext_acc_y``) and walls (``flags``) only in
Rayleigh-Taylor, no Balsara switch anywhere, dim = 1 for the 1D tube.  A
scene may name the formulation, kernel and parameters that ``python -m disph
run`` uses unless told otherwise (``Scene.defaults``; Rayleigh-Taylor does).

Scenes: sod1d, sod3d, square, kh, kh8, rt, sedov, blob, gresho, contact_eos,
stiffened_tube, impact_1d, impact_2d, kh_mcnally (see :data:`SCENES`).

Layout of the package: one module per scene family, each scene function
registered with :func:`~disph.scenes.registry.register` into the one
:data:`SCENES` registry (in the order below, which is the order
``python -m disph scenes`` lists them): ``sod`` (sod1d, sod3d), ``square``,
``kh`` (kh, kh8), ``rt``, ``sedov``, ``blob_test`` (blob), ``gresho``,
``materials`` (contact_eos, stiffened_tube, impact_1d, impact_2d: non-ideal
equations of state), ``mcnally`` (kh_mcnally).  ``layout`` holds the
lattices and glasses, ``registry`` the registry and the configuration
``run`` uses (:func:`run_configuration`), ``costs`` the measured cost of
every scene.  The :class:`Scene` type itself is :mod:`disph.scene`.
"""
from __future__ import annotations

from ..scene import DEFAULT_NGB, Scene, eos_initial_z  # noqa: F401
from .layout import _centres, _glass_slab, _h_from_density, _rect_counts, _vec, glass, lattice  # noqa: F401
from .registry import ALIASES, RUN_DEFAULTS, SCENES, describe, get_scene, register, run_configuration  # noqa: F401

# the scene modules, in registry order
from .sod import SOD_VARIANTS, sod_1d, sod_3d  # noqa: F401,E402
from .square import hydrostatic_square  # noqa: F401,E402
from .kh import KH_DEFAULTS, kelvin_helmholtz, kelvin_helmholtz_8  # noqa: F401,E402
from .rt import (RT_AMPLITUDE, RT_DEFAULTS, RT_T_END, RT_WALL_NGB, _rt_equilibrium,  # noqa: F401,E402
                 _rt_wall_rows, rayleigh_taylor, rt_growth_rate, rt_mode_shape)
from .sedov import sedov_taylor  # noqa: F401,E402
from .blob_test import blob  # noqa: F401,E402
from .gresho import gresho_chan  # noqa: F401,E402
from .materials import (GRANITE_A, P_FLOOR_ROCK, STIFFENED_TUBE, _tillotson_eos,  # noqa: F401,E402
                        _u_at_pressure, contact_eos, impact_1d, impact_2d, lattice_density_bias,
                        stiffened_tube)
from .mcnally import KH_MCNALLY_DEFAULTS, _mcnally_equal_mass_rows, kh_mcnally  # noqa: F401,E402
