"""Toro's Riemann problems 1-5 (1D), and test 1 with equal spacing."""
from __future__ import annotations

from .case import Case, Family, Setup, register
from .tube import plot_tubes, tube_measure, two_state_tube

#: Toro (2009) table 4.1 / section 4.3.3: (rho, v, p) left, right, t_end; gamma 1.4
TORO = {
    1: ((1.0, 0.75, 1.0), (0.125, 0.0, 0.1), 0.2),
    2: ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4), 0.15),
    3: ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), 0.012),
    4: ((1.0, 0.0, 0.01), (1.0, 0.0, 100.0), 0.035),
    5: ((5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950), 0.035),
}
TORO_N = {True: 200, False: 400}


def _toro_build(k, spacing="mass"):
    def build(quick):
        left, right, t = TORO[k]
        sc = two_state_tube(left, right, 1.4, t, TORO_N[quick], spacing=spacing,
                            name="toro%d" % k)
        m = sc.metadata
        return Setup(sc, t, meta=m, describe=(
            "Toro test %d, (rho, v, p) = %s | %s, gamma 1.4, t = %g; periodic tube [%.3f, %.3f) "
            "with the interface at 0 (and the reverse problem where it wraps), %s, %d particles "
            "per unit length in the left state" % (
                k, left, right, t, -m["l_left"], m["l_right"],
                "equal masses" if spacing == "mass" else "equal spacing", TORO_N[quick])))
    return build


FAMILY = Family("toro", "Toro's Riemann problems 1-5 (1D)", plot=plot_tubes)

CASES = register(FAMILY, [Case("toro%d" % k, FAMILY, _toro_build(k), tube_measure)
                          for k in range(1, 6)]
                 + [Case("toro1_spacing", FAMILY, _toro_build(1, "spacing"), tube_measure)])
