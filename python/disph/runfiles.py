"""Runs from files, as SWIFT users set them up: an initial-conditions file
(SWIFT / GADGET HDF5 layout) and a parameter file (YAML).

Initial conditions: ``/PartType0`` with ``Coordinates`` (N, 3),
``Velocities``, ``Masses``, ``InternalEnergy`` (or ``InternalEnergies``)
and ``SmoothingLength`` (or ``SmoothingLengths``, SWIFT's convention: the
kernel support is gamma_K times it; converted to libdisph's support 2h), and
``/Header`` with ``BoxSize`` (one number or three) and ``Dimension``
(default 3).  Coordinates are taken in [0, BoxSize), as SWIFT writes them.
Periodic by default (SWIFT's default); ``InitialConditions: periodic: 0`` in
the parameter file opens the box.  Without smoothing lengths, h is guessed
from the mean number density.

Parameter file (every section optional)::

    Hydro:            {scheme: disph, kernel: cubic, ngb: 48, gamma: 1.6667}
    TimeIntegration:  {time_end: 0.2, dt_max: 0.01}
    Snapshots:        {delta_time: 0.05}        # or output_list: [0.1, 0.2]
    InitialConditions: {periodic: 1}
    Parameters:       {av_switch: 2, cfl: 0.3}  # any library parameter by name

``python -m disph run --ics ics.hdf5 --params run.yml --out DIR``.
"""
from __future__ import annotations

import numpy as np

from . import kernels
from ._optional import require as _require
from .scene import DEFAULT_NGB, Scene


def read_params(path):
    """The parameter file as a dict of sections (needs PyYAML: disph[io])."""
    yaml = _require("yaml")
    with open(path) as f:
        data = yaml.safe_load(f) or {}
    if not isinstance(data, dict):
        raise ValueError("%s: a YAML mapping of sections expected" % path)
    known = {"Hydro", "TimeIntegration", "Snapshots", "InitialConditions", "Parameters"}
    bad = set(data) - known
    if bad:
        raise ValueError("%s: unknown sections %s (known: %s)" % (path, sorted(bad), sorted(known)))
    return data


def _first(group, names):
    for n in names:
        if n in group:
            return group[n][...]
    return None


def read_ics(path, params=None, kernel="cubic"):
    """A Scene from a SWIFT/GADGET-layout initial-conditions file."""
    h5py = _require("h5py")
    params = params or {}
    with h5py.File(path, "r") as f:
        if "PartType0" not in f:
            raise ValueError("%s: no /PartType0 (gas) group" % path)
        pt, hd = f["PartType0"], f["Header"].attrs if "Header" in f else {}
        pos = np.asarray(_first(pt, ["Coordinates"]), dtype=float)
        if pos is None or pos.ndim != 2 or pos.shape[1] != 3:
            raise ValueError("%s: Coordinates must be (N, 3)" % path)
        n = pos.shape[0]
        vel = _first(pt, ["Velocities"])
        mass = _first(pt, ["Masses"])
        u = _first(pt, ["InternalEnergy", "InternalEnergies"])
        hs = _first(pt, ["SmoothingLength", "SmoothingLengths"])
        dim = int(np.atleast_1d(hd.get("Dimension", 3))[0])
        box = np.resize(np.atleast_1d(np.asarray(hd.get("BoxSize", 1.0), dtype=float)), 3)
    if mass is None or u is None:
        raise ValueError("%s: Masses and InternalEnergy are required" % path)
    if not 1 <= dim <= 3:
        raise ValueError("%s: Dimension = %d" % (path, dim))
    periodic = bool(params.get("InitialConditions", {}).get("periodic", 1))
    lo, hi = np.zeros(3), box.copy()
    for d in range(dim, 3):
        lo[d], hi[d] = 0.0, 1.0
    if hs is not None:
        h = kernels.h_from_swift(np.asarray(hs, dtype=float), kernel, dim)
    else:
        vol = float(np.prod(box[:dim]))
        ngb = DEFAULT_NGB.get(kernel, DEFAULT_NGB["cubic"])[dim - 1]
        h = np.full(n, kernels.h_guess(n / vol, dim, ngb))
    hyd = params.get("Hydro", {})
    lib_params = {k: v for k, v in hyd.items() if k in ("gamma", "ngb")}
    lib_params.update(params.get("Parameters", {}))
    ti = params.get("TimeIntegration", {})
    snaps = params.get("Snapshots", {})
    t_end = float(ti.get("time_end", 1.0))
    if "output_list" in snaps:
        outputs = tuple(float(t) for t in snaps["output_list"])
    elif "delta_time" in snaps:
        outputs = tuple(np.arange(float(snaps["delta_time"]), t_end, float(snaps["delta_time"])))
    else:
        outputs = ()
    return Scene(name="ics", dim=dim, pos=pos, vel=np.zeros((n, 3)) if vel is None else np.asarray(vel, float),
                 mass=np.broadcast_to(np.asarray(mass, float), (n,)).copy(),
                 u=np.broadcast_to(np.asarray(u, float), (n,)).copy(), h=np.asarray(h, float),
                 params=lib_params, t_end=t_end, box=(lo, hi),
                 periodic=tuple(periodic and a < dim for a in range(3)), outputs=outputs,
                 metadata={"ics": str(path)}, description="initial conditions from %s" % path)


def run_settings(params):
    """(scheme, kernel, dt_max) from a parameter file's Hydro / TimeIntegration."""
    hyd = params.get("Hydro", {})
    return (str(hyd.get("scheme", "disph")), str(hyd.get("kernel", "cubic")),
            float(params.get("TimeIntegration", {}).get("dt_max", np.inf)))
