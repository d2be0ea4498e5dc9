"""The LeBlanc shock tube (1D), with equal masses and with equal spacing."""
from __future__ import annotations

import functools

from .case import Case, Family, Setup, register
from .tube import plot_tubes, tube_measure, two_state_tube

LEBLANC_N = {("mass", True): 250, ("mass", False): 500, ("spacing", True): 50,
             ("spacing", False): 100}


def _leblanc_build(spacing):
    def build(quick):
        g = 5.0 / 3.0
        n = LEBLANC_N[(spacing, quick)]
        # [0, 9] with x0 = 3 and a reflecting wall at 0, by symmetry: the left state
        # fills [-6, 0) (its middle -3 is the wall), the right state [0, 12) (its middle
        # 6 the far end, which the shock does not reach)
        sc = two_state_tube((1.0, 0.0, (g - 1) * 1e-1), (1e-3, 0.0, (g - 1) * 1e-10), g, 6.0, n,
                            spacing=spacing, lengths=(6.0, 12.0), name="leblanc")
        return Setup(sc, 6.0, meta=sc.metadata, describe=(
            "LeBlanc: rho 1, P = (g-1) 0.1 | rho 1e-3, P = (g-1) 1e-10, gamma 5/3, t = 6, the box "
            "[0, 9] with x0 = 3 and a reflecting wall at x = 0 realised by symmetry as the "
            "periodic tube [-6, 12) (left state on [-6, 0), mirror at -3 and 6); %s, n = %d "
            "per unit length%s; the error is over one copy of [0, 9]" % (
                "equal masses" if spacing == "mass" else "equal spacing", n,
                " in the left state (%d particles in the right state)" % sc.metadata["n_right"]
                if spacing == "mass" else "")))
    return build


FAMILY = Family("leblanc", "LeBlanc shock tube (1D)",
                plot=functools.partial(plot_tubes, log_density=True))

CASES = register(FAMILY, [
    Case("leblanc_mass", FAMILY, _leblanc_build("mass"), tube_measure),
    Case("leblanc_spacing", FAMILY, _leblanc_build("spacing"), tube_measure),
])
