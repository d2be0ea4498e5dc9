"""Degenerate input: one particle, coincident particles, 32 at one point (a
clear error is the right answer), and the gas cooled onto U_FLOOR."""
from __future__ import annotations

import numpy as np

from .. import kernels as _kernels
from .. import scenes as _scenes
from ..scenes import Scene
from .case import Case, Family, Measure, Setup, register
from .common import _h1d, _vec
from .records import _g


def _setup(kind, sc, describe):
    return Setup(sc, sc.t_end, meta={"kind": "degenerate", "what": kind}, describe=describe)


def _one_particle(quick):
    kind = "one_particle"
    pos = np.array([[0.0, 0.0, 0.0]])
    sc = Scene(name=kind, dim=3, pos=pos, vel=_vec(1), mass=np.ones(1), u=np.ones(1),
               h=np.full(1, 0.1), params={}, t_end=0.1,
               box=(np.full(3, -1.0), np.full(3, 1.0)), periodic=(False,) * 3)
    return _setup(kind, sc, "one particle, 3D, open box, m = u = 1, h = 0.1 (no neighbour: no h "
                  "satisfies the constraint)")


def _one_particle_periodic(quick):
    kind = "one_particle_periodic"
    pos = np.array([[0.5, 0.5, 0.5]])
    sc = Scene(name=kind, dim=3, pos=pos, vel=_vec(1), mass=np.ones(1), u=np.ones(1),
               h=np.full(1, 0.1), params={}, t_end=0.1,
               box=(np.zeros(3), np.ones(3)), periodic=(True,) * 3)
    return _setup(kind, sc, "one particle, 3D, periodic unit box (it needs its own images: 2h > "
                  "half the box)")


def _coincident(dim):
    def build(quick):
        kind = "coincident_%dd" % dim
        k = 16 if dim == 2 else 64
        pos = _scenes.lattice((0.0,) * dim, (1.0,) * dim, (k,) * dim)
        j = len(pos) // 2 + (k // 2 if dim == 2 else 0)
        pos = np.insert(pos, j, pos[j], axis=0)
        N = len(pos)
        ngb = _scenes.DEFAULT_NGB["cubic"][dim - 1]
        sc = Scene(name=kind, dim=dim, pos=pos, vel=_vec(N), mass=np.full(N, 1.0 / k ** dim),
                   u=np.ones(N), h=np.full(N, float(_kernels.h_guess(k ** dim, dim, ngb))),
                   params={}, t_end=0.2, box=(np.zeros(3), np.ones(3)),
                   periodic=(True,) * dim + (False,) * (3 - dim))
        return _setup(kind, sc, (
            "%dD periodic %s lattice at rest (u = 1) with particle %d duplicated at the same "
            "position (particles %d and %d coincide)%s" % (
                dim, "x".join([str(k)] * dim), j, j, j + 1,
                "; in 1D the pair alone counts 16/3 > N_ngb = 4 neighbours at any h"
                if dim == 1 else "")))
    return build


def _one_point(quick):
    kind = "one_point"
    N = 32
    sc = Scene(name=kind, dim=3, pos=np.zeros((N, 3)), vel=_vec(N), mass=np.full(N, 1.0 / N),
               u=np.ones(N), h=np.full(N, 0.1), params={}, t_end=0.1,
               box=(np.full(3, -1.0), np.full(3, 1.0)), periodic=(False,) * 3)
    return _setup(kind, sc, "32 particles at one point, 3D, open box")


def _u_floor(quick):
    kind = "u_floor"
    n = 200
    x = (np.arange(n) + 0.5) / n - 0.5
    pos = _vec(n)
    pos[:, 0] = x
    vel = _vec(n)
    vel[:, 0] = 10.0 * x
    sc = Scene(name=kind, dim=1, pos=pos, vel=vel, mass=np.full(n, 1.0 / n), u=np.ones(n),
               h=np.full(n, float(_h1d(1.0 / n))), params={"gamma": 1.4, "u_floor": 1.0},
               t_end=0.05, box=(np.full(3, -1.0), np.full(3, 1.0)), periodic=(False,) * 3)
    return _setup(kind, sc, (
        "1D gas expanding at v = 10 x, u = 1 = U_FLOOR: every cooling kick is clipped "
        "to the floor; error = (E(t) - E(0) - E_clipped) / E(0), the energy not "
        "accounted for by the counted clipping"))


def _no_error(setup, state, store, ref):
    return Measure("", float("nan"), {})


def _u_floor_measure(setup, state, store, ref):
    e0, e1, ec = state["E0"], state["E"], state["e_clipped"]
    return Measure("energy_minus_clipped", (e1 - e0 - ec) / abs(e0),
                   {"e_clipped_rel": ec / abs(e0), "u_min": float(np.min(state["u"]))})


def _deg_notes(base, cases):
    L = []
    for r in base:
        if r["case"] == "u_floor":
            L.append("u_floor %s: E_clipped / E(0) = %s, energy not accounted for %s.\n" % (
                r["scheme"], _g(r["extras"].get("e_clipped_rel")), _g(r["error"], 2)))
    return L


FAMILY = Family("degenerate", "degenerate input", notes=_deg_notes, clipped_note=False)


def _degenerate(name, build, measure=_no_error, expect_failure=True):
    return Case(name, FAMILY, build, measure, expect_failure=expect_failure, rescue=False)


CASES = register(FAMILY, [
    _degenerate("one_particle", _one_particle),
    _degenerate("one_particle_periodic", _one_particle_periodic),
    _degenerate("coincident_1d", _coincident(1)),
    _degenerate("coincident_2d", _coincident(2), expect_failure=False),
    _degenerate("one_point", _one_point),
    _degenerate("u_floor", _u_floor, _u_floor_measure, expect_failure=False),
])
