"""The :class:`Scene` type: particles, parameters and references of one test
problem.  The scene functions of :mod:`disph.scenes` build them,
:class:`disph.simulation.Simulation` and :mod:`disph.mpi` run them,
:mod:`disph.runfiles` reads them from initial conditions.

A Scene with ``materials = {id: (eos, {params})}`` and a per-particle
``material`` array gets those EOS in make_context (Context.set_material,
then set_field('material', ...)); the formulations with an evolved weight
(``"z"`` in :func:`disph.core.scheme_info`'s ``evolved_fields``: gdisph,
disph_eos) start from Z = (P_EOS(rho0, u) + P_REF)^zeta m / rho0
(:func:`eos_initial_z`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from . import kernels
from .core import Context, scheme_info

# the library's default neighbour numbers (disph_kernel_default_ngb), used
# only for the starting guess of h (the library solves h itself)
DEFAULT_NGB = {k: tuple(kernels.default_ngb(k, d) for d in (1, 2, 3)) for k in kernels.KERNELS}


@dataclass
class Scene:
    """Particles, parameters and references of one test problem."""

    name: str
    dim: int
    pos: np.ndarray            # (n, 3)
    vel: np.ndarray            # (n, 3)
    mass: np.ndarray           # (n,)
    u: np.ndarray              # (n,)
    h: np.ndarray              # (n,) starting guess (support 2h), for the cubic kernel
    params: dict               # library parameters the problem needs (gamma, ext_acc_y, ...)
    t_end: float
    box: tuple                 # (lo (3,), hi (3,))
    periodic: tuple            # 3 bools
    flags: Optional[np.ndarray] = None  # int32, DISPH_FLAG_FIXED = 1 for walls
    outputs: tuple = ()        # suggested snapshot times (t_end is always added)
    metadata: dict = field(default_factory=dict)
    description: str = ""
    rho0: Optional[np.ndarray] = None  # the set-up's density, where known (GDISPH's initial Z)
    # non-ideal equations of state (see "Scenes with materials" at the end):
    # {id: (eos name, {params})} given to Context.set_material, and the
    # per-particle material id (int32); None = material 0, the ideal gas
    materials: Optional[dict] = None
    material: Optional[np.ndarray] = None
    #: (scene, scheme, kernel, context kwargs) -> the initial u that this
    #: formulation needs (Rayleigh-Taylor: its own hydrostatic balance), or
    #: None for ``u`` as it is; used by make_context
    equilibrium: Optional[Callable] = None
    #: what ``python -m disph run`` uses when not told otherwise:
    #: {"scheme": ..., "kernel": ..., "params": {library parameter: value}}
    defaults: dict = field(default_factory=dict)

    @property
    def n(self):
        return self.pos.shape[0]

    @property
    def gamma(self):
        return self.params.get("gamma", 5.0 / 3.0)

    def h_guess(self, kernel="cubic", ngb=None):
        """h scaled from the cubic guess to the kernel's (or the given) N_ngb."""
        k = DEFAULT_NGB.get(kernel, DEFAULT_NGB["cubic"])[self.dim - 1]
        target = ngb if ngb else k
        return self.h * (target / DEFAULT_NGB["cubic"][self.dim - 1]) ** (1.0 / self.dim)

    def context_kwargs(self, scheme="disph", kernel="cubic", threads=0, **overrides):
        kw = dict(self.params)
        kw.update(overrides)
        kw.update(scheme=scheme, kernel=kernel, dim=self.dim, threads=threads,
                  box=self.box, periodic=self.periodic)
        return kw

    def make_context(self, scheme="disph", kernel="cubic", threads=0, **overrides):
        """A :class:`disph.Context` with this scene's parameters and particles."""
        kw = self.context_kwargs(scheme, kernel, threads, **overrides)
        u = self.u if self.equilibrium is None else self.equilibrium(self, scheme, kernel, kw)
        ctx = Context(**kw)
        for mid, (eos, eos_params) in (self.materials or {}).items():
            ctx.set_material(mid, eos, **eos_params)
        ctx.set_particles(self.pos, self.vel, self.mass, u,
                          self.h_guess(kernel, kw.get("ngb")), flags=self.flags)
        if self.material is not None:
            ctx.set_field("material", self.material)
        info = scheme_info(scheme)
        if self.rho0 is not None and "z" in info["evolved_fields"]:
            # the evolved weight from the set-up's own density, not the SSPH start
            if self.materials:
                ctx.set_field("z", eos_initial_z(self, ctx))
            elif info["zeta_param"]:
                ctx.set_field("z", self.initial_z(ctx.get_param("zeta"), u))
        return ctx

    def initial_u(self, scheme="disph", kernel="cubic", **overrides):
        """The u that make_context(scheme, kernel, **overrides) starts from:
        ``u``, or what ``equilibrium`` makes of it."""
        if self.equilibrium is None:
            return self.u
        kw = self.context_kwargs(scheme, kernel, **overrides)
        return self.equilibrium(self, scheme, kernel, kw)

    def initial_z(self, zeta, u=None):
        """GDISPH's Z = P^zeta dV of the set-up, ((g-1) m u)^zeta (m/rho0)^(1-zeta)
        (without rho0 the library starts from the SSPH volume instead)."""
        g = self.gamma
        u = self.u if u is None else u
        return ((g - 1.0) * self.mass * u) ** zeta * (self.mass / self.rho0) ** (1.0 - zeta)

    def output_times(self, n_out=None):
        if n_out:
            return tuple(np.linspace(0.0, self.t_end, n_out + 1)[1:])
        ts = sorted(set(float(t) for t in self.outputs if 0 < t < self.t_end) | {float(self.t_end)})
        return tuple(ts)

    def summary(self):
        return "%s: %s (dim %d, %d particles, t_end %g)" % (
            self.name, self.description, self.dim, self.n, self.t_end)


def eos_initial_z(scene, ctx):
    """Z = (P + P_REF)^zeta m / rho0 with P = max(P_EOS(rho0, u), P_FLOOR) of
    each particle's material (zeta = 1 for disph_eos): the evolved weight of
    gdisph / disph_eos for the scene's own density rather than the library's
    SSPH start."""
    info = scheme_info(ctx.scheme)
    fixed = "z" in info["evolved_fields"] and not info["zeta_param"]
    zeta = info["zeta"] if fixed else ctx.get_param("zeta")
    pref, pfl = ctx.get_param("p_ref"), ctx.get_param("p_floor")
    mat = np.zeros(scene.n, dtype=np.int32) if scene.material is None else scene.material
    P = np.empty(scene.n)
    for mid in np.unique(mat):
        sel = mat == mid
        P[sel] = ctx.eos(int(mid), scene.rho0[sel], scene.u[sel])[0]
    P = np.maximum(P, pfl)
    return (P + pref) ** zeta * scene.mass / scene.rho0
