"""HDF5 snapshots (need h5py: ``pip install 'disph[io]'``).

:func:`write_snapshot` writes SWIFT's snapshot layout, which swiftsimio, yt
(its SWIFT frontend) and pynbody open directly, and which also holds what
:func:`read_snapshot` needs for an exact round trip and a restart:

* **Units.**  libdisph has no units.  By default (``units=None``) a snapshot is
  dimensionless: every dataset's ``U_M/U_L/U_t exponent`` is 0, so swiftsimio
  and pynbody give dimensionless arrays, and ``/Units`` holds 1.0 (yt, which
  always attaches units, then shows code units equal to 1 cm, 1 g, 1 s: use
  ``code_*`` units there).  The physical dimension of each dataset is kept in
  its ``Disph dimension exponents (M, L, t)`` attribute.  With
  ``units=Units(U_M, U_L, U_t)`` (cgs values of the code units, also a dict
  ``{"U_M": .., "U_L": .., "U_t": ..}`` or a 3-tuple) the exponents are the
  real ones and ``/Units`` and ``/InternalCodeUnits`` hold the given values,
  so every tool shows physical units.
* **Coordinates** are stored in ``[0, BoxSize)`` as SWIFT does: shifted by the
  box's lower corner ``box_lo`` (``/Disph`` attribute ``coordinate_offset``
  and the ``Disph offset`` attribute of the dataset).  :func:`read_snapshot`
  adds it back; where ``(pos - lo) + lo`` does not give back every position
  bit for bit, the library's positions are also stored exactly as
  ``DisphCoordinates``.
* **Header/Code** is ``"SWIFT"``: yt 4.4 takes a file as SWIFT only if
  ``Header.attrs["Code"].decode() == "SWIFT"`` exactly (and its GADGET frontend
  refuses such a file).  It names the layout, not the program: the writer is
  ``/Code`` ``Code = "libdisph"`` with its version, ``/Header``
  ``Written by`` and the ``/Disph`` group.
* Header and unit attributes are length-1 arrays, as SWIFT writes them
  (swiftsimio indexes them with ``[0]``).  yt 4.4.3's SWIFT reader calls
  ``float()`` on them, which numpy >= 2.4 refuses, for SWIFT's own files too:
  use yt's SWIFT frontend with numpy < 2.4, or :func:`to_yt`.
* ``/PartType0/SmoothingLengths`` is SWIFT's h_swift = 2 h / gamma_K (the
  Dehnen & Aly convention, gamma_K from :mod:`disph.kernels` for the kernel
  *and dimension*), so kernel-based tools see the right support;
  ``/PartType0/DisphSmoothingLengths`` is libdisph's h (support radius 2h).
* ``/HydroScheme`` names the scheme, kernel, gamma, viscosity, neighbour
  number and both h conventions; ``/Disph`` holds every library parameter,
  the scheme/kernel names, time, step, scene name, metadata (JSON), units.

2D and 1D snapshots are written the same way (``Dimension`` = 1 or 2; vectors
keep 3 components).  swiftsimio opens them; yt's SWIFT frontend and pynbody
(which asserts ``Dimension == 3``) open only 3D ones: load 2D data in yt with
:func:`to_yt`, in pynbody from the GADGET export.

Known behaviour of the readers (yt 4.4.3, swiftsimio 12.4.0, pynbody 2.8.0):
swiftsimio rounds each code unit to 5 significant digits of its nearest base
unit (1.989e33 g becomes 1.0003 Msun); yt's SWIFT frontend takes
``SmoothingLengths`` as the kernel's support, not gamma_K times it, so its SPH
slices and projections of SWIFT files use kernels about 1.8x too small
(:func:`to_yt` passes the support 2h).

:func:`write_gadget` writes the GADGET-2/3 HDF5 layout (singular dataset
names) for yt's gadget_hdf5 frontend and pynbody; there SmoothingLength is
the kernel support radius 2h (GADGET-2 defines W(r, h) with support h), units
go into ``/Units`` (pynbody reads them; yt needs ``unit_base=``, see
:func:`yt_unit_base`) and BoxSize is one number (the format's cubic box).
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from . import kernels
from ._optional import require as _require
from .tables import FIELD_META


def _h5py():
    """h5py, imported on first use (the ``io`` extra)."""
    return _require("h5py")

FORMAT_VERSION = 1

# our field name -> (SWIFT dataset name, (M, L, t) exponents, description),
# for every field the library marks for output, from the library's own
# table (disph_field_snapshot_name, _units, _description): a new field of
# the library reaches the snapshots without a change here.  Exponents None:
# they depend on the run (Z: P^zeta L^3; gradh_g: the formulation's weight).
SWIFT_FIELDS = {name: (m["snapshot"], m["exponents"], m["description"])
                for name, m in FIELD_META.items()
                if "output" in m["flags"] and m["snapshot"]}
INT32_FIELDS = frozenset(n for n, m in FIELD_META.items() if "int32" in m["flags"])
SWIFT_NAME_TO_FIELD = {v[0]: k for k, v in SWIFT_FIELDS.items()}

_GYR_S = 3.15576e16  # one Gyr of Julian years in s (unyt's and pynbody's value)

_UNIT_ATTRS = ("Unit mass in cgs (U_M)", "Unit length in cgs (U_L)", "Unit time in cgs (U_t)",
               "Unit current in cgs (U_I)", "Unit temperature in cgs (U_T)")


@dataclass(frozen=True)
class Units:
    """The code units in cgs: 1 code mass = U_M g, 1 code length = U_L cm,
    1 code time = U_t s.  libdisph itself never converts anything."""

    U_M: float
    U_L: float
    U_t: float

    def __post_init__(self):
        for k in ("U_M", "U_L", "U_t"):
            v = float(getattr(self, k))
            if not (np.isfinite(v) and v > 0):
                raise ValueError("units: %s = %r must be finite and > 0" % (k, getattr(self, k)))
            object.__setattr__(self, k, v)

    @property
    def U_v(self):
        """Velocity unit in cm/s (U_L / U_t)."""
        return self.U_L / self.U_t

    def factor(self, exps):
        """cgs value of one code unit of M^a L^b t^c for exps = (a, b, c)."""
        M, L, t = exps
        return self.U_M ** M * self.U_L ** L * self.U_t ** t

    @classmethod
    def coerce(cls, units):
        """None (dimensionless), a Units, a dict with U_M/U_L/U_t, a 3-tuple
        (U_M, U_L, U_t) or an object with U_M, U_L, U_t attributes."""
        if units is None or isinstance(units, cls):
            return units
        if isinstance(units, dict):
            missing = {"U_M", "U_L", "U_t"} - set(units)
            if missing:
                raise ValueError("units: the dict needs U_M, U_L and U_t (missing %s)"
                                 % ", ".join(sorted(missing)))
            return cls(units["U_M"], units["U_L"], units["U_t"])
        if all(hasattr(units, k) for k in ("U_M", "U_L", "U_t")):
            return cls(units.U_M, units.U_L, units.U_t)
        vals = tuple(units)
        if len(vals) != 3:
            raise ValueError("units: give (U_M, U_L, U_t) in cgs, got %r" % (units,))
        return cls(*vals)


@dataclass
class Snapshot:
    """Contents of a snapshot written by :func:`write_snapshot`."""

    fields: dict
    time: float
    dim: int
    box: tuple
    periodic: tuple
    scheme: str
    kernel: str
    params: dict
    step: int = 0
    scene: str = ""
    metadata: dict = field(default_factory=dict)
    path: str = ""
    units: Optional[Units] = None  # None: dimensionless
    checkpoint: Optional[bytes] = None  # the library's whole state, for an exact restart

    def __getitem__(self, key):
        return self.fields[key]

    def __contains__(self, key):
        return key in self.fields

    @property
    def n(self):
        return self.fields["pos"].shape[0]


def _attr_array(v, dtype):
    return np.array(np.atleast_1d(v), dtype=dtype)


def _expression(exps):
    M, L, t = exps
    parts = [p for p in ("U_M^%g" % M if M else "", "U_L^%g" % L if L else "",
                         "U_t^%g" % t if t else "") if p]
    return "[ %s ] " % (" ".join(parts) if parts else "-")


def _dataset_attrs(ds, exps, desc, units):
    """SWIFT's unit attributes.  Dimensionless snapshots (units None) get
    zero exponents, so readers see dimensionless data; the true dimension is
    in 'Disph dimension exponents (M, L, t)' either way."""
    M, L, t = exps
    written = exps if units is not None else (0.0, 0.0, 0.0)
    ds.attrs["U_M exponent"] = _attr_array(written[0], np.float32)
    ds.attrs["U_L exponent"] = _attr_array(written[1], np.float32)
    ds.attrs["U_t exponent"] = _attr_array(written[2], np.float32)
    ds.attrs["U_I exponent"] = _attr_array(0.0, np.float32)
    ds.attrs["U_T exponent"] = _attr_array(0.0, np.float32)
    ds.attrs["a-scale exponent"] = _attr_array(0.0, np.float32)
    ds.attrs["h-scale exponent"] = _attr_array(0.0, np.float32)
    ds.attrs["Description"] = np.bytes_(desc)
    conv = units.factor(exps) if units is not None else 1.0
    ds.attrs["Conversion factor to CGS (not including cosmological corrections)"] = _attr_array(conv, np.float64)
    ds.attrs["Conversion factor to physical CGS (including cosmological corrections)"] = _attr_array(conv, np.float64)
    ds.attrs["Expression for physical CGS units"] = np.bytes_(_expression(written))
    ds.attrs["Disph dimension exponents (M, L, t)"] = np.array([M, L, t], dtype=np.float64)


def fields_from_context(ctx, include_outputs=True):
    """Collect the particle fields of a Context into {name: array}: the
    state, and with include_outputs every other field the library marks for
    output that the context can give now (a pass's outputs once it has run,
    Z once set, alpha with a viscosity switch, the material ids)."""
    from .errors import DisphStateError

    out = ctx.particles()
    if include_outputs:
        for name in SWIFT_FIELDS:
            if name in out:
                continue
            try:
                out[name] = ctx.get(name)
            except DisphStateError:
                pass
    return out


def _z_exponents(scheme, params):
    """(M, L, t) of the evolved weight Z = (P + P_ref)^zeta dV: P^zeta L^3 =
    M^zeta L^(3 - zeta) t^(-2 zeta), with the zeta the formulation fixes
    (DISPH_EOS: 1) or else the run's DISPH_PARAM_ZETA."""
    from .core import scheme_info

    zeta = scheme_info(scheme)["zeta"] or float(params.get("zeta", 1.0))
    return (zeta, 3.0 - zeta, -2.0 * zeta)


def _weight_exponents(scheme, params):
    """(M, L, t) of the formulation's weight w, the units of grad-h's G_i:
    Z where a weight is evolved; else U = m u for the ideal-gas-only DISPH
    and m for SSPH."""
    from .core import scheme_info

    info = scheme_info(scheme)
    if "z" in info["evolved_fields"]:
        return _z_exponents(scheme, params)
    return (1.0, 0.0, 0.0) if info["takes_eos"] else (1.0, 2.0, -2.0)


def _scheme_description(scheme):
    """The scheme's text for /HydroScheme (scheme_info's description, else
    the name as given)."""
    from .core import scheme_info
    from .errors import DisphError

    try:
        return scheme_info(scheme)["description"] or scheme
    except DisphError:  # not a scheme of the loaded library
        return scheme


def _writer_version():
    from ._ffi import HEADER_VERSION

    return HEADER_VERSION


def write_snapshot(path, fields, *, time, dim, box, periodic, scheme, kernel, params,
                   step=0, scene="", metadata=None, units=None, units_cgs=None, checkpoint=None):
    """Write a SWIFT-layout snapshot (needs h5py: the ``io`` extra).

    fields: {'pos', 'vel', 'mass', 'u', 'h', optional 'rho', 'p', 'acc', ...,
    'flags'} (our names, see SWIFT_FIELDS); box: (lo, hi); params: {name:
    value} of library parameters; units: None (dimensionless, the default)
    or the code units in cgs, :class:`Units` (U_M, U_L, U_t) or a dict/tuple
    of them.  ``units_cgs`` is the old name of ``units``.
    """
    h5py = _h5py()
    if units_cgs is not None:
        if units is not None:
            raise TypeError("give units or units_cgs, not both")
        units = units_cgs
    units = Units.coerce(units)
    pos = np.asarray(fields["pos"], dtype=np.float64)
    n = pos.shape[0]
    lo, hi = (np.asarray(b, dtype=np.float64) for b in box)
    periodic = tuple(bool(p) for p in periodic)
    gk = kernels.gamma_k(kernel, dim)
    # SWIFT's coordinates lie in [0, BoxSize): shift by the lower corner
    shifted = pos - lo
    exact_shift = bool(np.array_equal(shifted + lo, pos))
    ucgs = (units.U_M, units.U_L, units.U_t) if units is not None else (1.0, 1.0, 1.0)
    tmp = path + ".tmp"
    try:
        with h5py.File(tmp, "w") as f:
            hdr = f.create_group("Header")
            numpart = np.zeros(7, dtype=np.int64)
            numpart[0] = n
            hdr.attrs["BoxSize"] = (hi - lo).astype(np.float64)
            hdr.attrs["NumPart_ThisFile"] = numpart
            hdr.attrs["NumPart_Total"] = numpart
            hdr.attrs["NumPart_Total_HighWord"] = np.zeros(7, dtype=np.int64)
            hdr.attrs["NumFilesPerSnapshot"] = _attr_array(1, np.int32)
            hdr.attrs["MassTable"] = np.zeros(7, dtype=np.float64)
            hdr.attrs["Time"] = _attr_array(time, np.float64)
            hdr.attrs["Dimension"] = _attr_array(dim, np.int32)
            hdr.attrs["Redshift"] = _attr_array(0.0, np.float64)
            hdr.attrs["Scale-factor"] = _attr_array(1.0, np.float64)
            hdr.attrs["NumPartTypes"] = _attr_array(7, np.int32)
            # The layout marker yt's SWIFT frontend tests for (== "SWIFT" exactly);
            # the writer is named in /Code and 'Written by'.
            hdr.attrs["Code"] = np.bytes_("SWIFT")
            hdr.attrs["Written by"] = np.bytes_("libdisph %s (disph.snapshot), SWIFT snapshot layout"
                                                % _writer_version())
            hdr.attrs["RunName"] = np.bytes_(scene or "disph")
            hdr.attrs["Snapshot date"] = np.bytes_("")
            hdr.attrs["OutputType"] = np.bytes_("FullVolume")
            hdr.attrs["Flag_Entropy_ICs"] = _attr_array(0, np.int32)
            hdr.attrs["PartTypeNames"] = np.array([np.bytes_(s) for s in (
                "Gas", "DM", "DMBackground", "Sink", "Stars", "BH", "Neutrino")])
            code = f.create_group("Code")
            code.attrs["Code"] = np.bytes_("libdisph")
            code.attrs["Code Version"] = np.bytes_(_writer_version())
            code.attrs["Git Branch"] = np.bytes_("")
            code.attrs["Git Revision"] = np.bytes_("")
            code.attrs["Git Date"] = np.bytes_("")
            code.attrs["Snapshot layout"] = np.bytes_("SWIFT")
            for gname in ("Units", "InternalCodeUnits"):
                g = f.create_group(gname)
                for a, v in zip(_UNIT_ATTRS, ucgs + (1.0, 1.0)):
                    g.attrs[a] = _attr_array(v, np.float64)
            f.create_group("Policy").attrs["cosmological integration"] = _attr_array(0, np.int32)
            par = f.create_group("Parameters")
            par.attrs["InitialConditions:periodic"] = np.bytes_("1" if all(periodic[:dim]) else "0")
            par.attrs["Hydrodynamics:h_convention"] = np.bytes_("SmoothingLengths = 2 h / gamma_K")
            for k, v in sorted(params.items()):
                par.attrs["DISPH:%s" % k] = np.bytes_(repr(float(v)))
            hs = f.create_group("HydroScheme")
            hs.attrs["Scheme"] = np.bytes_(_scheme_description(scheme))
            hs.attrs["Kernel function"] = np.bytes_(kernel)
            hs.attrs["Dimension"] = _attr_array(dim, np.int32)
            hs.attrs["Adiabatic index"] = _attr_array(params.get("gamma", np.nan), np.float64)
            hs.attrs["Viscosity alpha"] = _attr_array(params.get("av_alpha", np.nan), np.float64)
            hs.attrs["Viscosity beta"] = _attr_array(params.get("av_beta", np.nan), np.float64)
            hs.attrs["Balsara switch"] = _attr_array(params.get("av_balsara", 0), np.int32)
            hs.attrs["grad-h terms"] = _attr_array(params.get("gradh", 1), np.int32)
            hs.attrs["CFL parameter"] = _attr_array(params.get("cfl", np.nan), np.float64)
            hs.attrs["Target neighbour number (0 = kernel default)"] = _attr_array(params.get("ngb", 0), np.float64)
            hs.attrs["Kernel gamma"] = _attr_array(gk, np.float64)
            hs.attrs["h convention"] = np.bytes_("support radius 2h")
            hs.attrs["SmoothingLengths convention"] = np.bytes_(
                "SWIFT / Dehnen & Aly: SmoothingLengths = 2 h / gamma_K, support = gamma_K * SmoothingLengths; "
                "DisphSmoothingLengths = h with support 2h")
            f.create_group("SubgridScheme")
            f.create_group("Cosmology").attrs["Cosmological run"] = _attr_array(0, np.int32)

            pt = f.create_group("PartType0")
            ids = np.arange(1, n + 1, dtype=np.uint64)
            ds = pt.create_dataset("ParticleIDs", data=ids)
            _dataset_attrs(ds, (0, 0, 0), "Unique IDs of the particles", units)
            for name, data in fields.items():
                if name not in SWIFT_FIELDS:
                    raise KeyError("unknown snapshot field %r" % name)
                dname, exps, desc = SWIFT_FIELDS[name]
                if name == "z":
                    exps = _z_exponents(scheme, params)
                elif exps is None:
                    exps = _weight_exponents(scheme, params)
                if name == "pos":
                    arr = shifted
                    desc = desc + " in [0, BoxSize): libdisph's positions minus the box's lower corner"
                else:
                    arr = np.asarray(data)
                    arr = arr.astype(np.int32) if name in INT32_FIELDS else arr.astype(np.float64, copy=False)
                ds = pt.create_dataset(dname, data=arr)
                _dataset_attrs(ds, exps, desc, units)
                if name == "pos":
                    ds.attrs["Disph offset"] = lo
                    if not exact_shift:
                        ds = pt.create_dataset("DisphCoordinates", data=pos)
                        _dataset_attrs(ds, exps, "libdisph positions, bit-exact (Coordinates + "
                                       "offset rounds some of them)", units)
            if "h" in fields:
                hsw = kernels.h_to_swift(np.asarray(fields["h"], dtype=np.float64), kernel, dim)
                ds = pt.create_dataset("SmoothingLengths", data=hsw)
                _dataset_attrs(ds, (0, 1, 0), "SWIFT smoothing lengths 2h/gamma_K (support gamma_K * this)",
                               units)
            f["GasParticles"] = h5py.SoftLink("/PartType0")

            d = f.create_group("Disph")
            d.attrs["format_version"] = _attr_array(FORMAT_VERSION, np.int32)
            d.attrs["time"] = np.float64(time)
            d.attrs["step"] = np.int64(step)
            d.attrs["dim"] = np.int32(dim)
            d.attrs["scheme"] = np.bytes_(scheme)
            d.attrs["kernel"] = np.bytes_(kernel)
            d.attrs["scene"] = np.bytes_(scene or "")
            d.attrs["box_lo"] = lo
            d.attrs["box_hi"] = hi
            d.attrs["coordinate_offset"] = lo
            d.attrs["periodic"] = np.array(periodic, dtype=np.int32)
            d.attrs["units"] = np.bytes_("dimensionless" if units is None else "cgs")
            d.attrs["units_cgs"] = np.array(ucgs, dtype=np.float64)
            d.attrs["metadata"] = np.bytes_(json.dumps(_jsonable(metadata or {}), sort_keys=True))
            d.attrs["fields"] = np.bytes_(",".join(fields))
            pg = d.create_group("Parameters")
            for k, v in params.items():
                pg.attrs[k] = np.float64(v)
            if checkpoint is not None:  # Context.checkpoint(): an exact restart point
                ck = d.create_dataset("Checkpoint", data=np.frombuffer(bytes(checkpoint), dtype=np.uint8))
                ck.attrs["Description"] = np.bytes_(
                    "libdisph's whole state (disph_checkpoint_save): load it with "
                    "Context.load_checkpoint or Simulation.restart to continue bitwise")
        os.replace(tmp, path)
    except BaseException:  # interrupted (SIGINT/SIGTERM) or failed: no partial file is left
        try:
            os.remove(tmp)
        except OSError:
            pass
        raise
    return path


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating,)):
        return float(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    return obj


def _s(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def read_snapshot(path):
    """Read a snapshot written by :func:`write_snapshot` (bit-exact: the
    positions are libdisph's, in [box_lo, box_hi), not the file's shifted
    Coordinates)."""
    with _h5py().File(path, "r") as f:
        d = f["Disph"]
        names = [s for s in _s(d.attrs["fields"]).split(",") if s]
        pt = f["PartType0"]
        fields = {}
        for name in names:
            fields[name] = pt[SWIFT_FIELDS[name][0]][...]
        if "pos" in fields:
            if "DisphCoordinates" in pt:
                fields["pos"] = pt["DisphCoordinates"][...]
            elif "coordinate_offset" in d.attrs:  # format 1 files before the shift had none
                fields["pos"] = fields["pos"] + np.asarray(d.attrs["coordinate_offset"])
        units = None
        if _s(d.attrs.get("units", b"dimensionless")) == "cgs":
            units = Units(*(float(x) for x in d.attrs["units_cgs"]))
        params = {k: float(v) for k, v in d["Parameters"].attrs.items()}
        return Snapshot(
            fields=fields, time=float(d.attrs["time"]), dim=int(d.attrs["dim"]),
            box=(np.array(d.attrs["box_lo"]), np.array(d.attrs["box_hi"])),
            periodic=tuple(bool(p) for p in d.attrs["periodic"]),
            scheme=_s(d.attrs["scheme"]), kernel=_s(d.attrs["kernel"]), params=params,
            step=int(d.attrs["step"]), scene=_s(d.attrs["scene"]),
            metadata=json.loads(_s(d.attrs["metadata"])), path=str(path), units=units,
            checkpoint=bytes(d["Checkpoint"][...].tobytes()) if "Checkpoint" in d else None)


def write_gadget(path, fields, *, time, dim, box, units=None, units_cgs=None):
    """GADGET-2/3-layout HDF5 for yt's gadget_hdf5 frontend and pynbody.

    SmoothingLength is the kernel support radius 2h; coordinates are shifted
    into [0, BoxSize).  ``/Units`` holds UnitLength_in_cm, UnitMass_in_g,
    UnitVelocity_in_cm_per_s, UnitTime_in_s (1.0 for a dimensionless
    snapshot, ``units=None``): pynbody reads them, yt needs
    ``yt.load(path, unit_base=yt_unit_base(path), bounding_box=...)``.  The
    format has one BoxSize (a cube): it is the largest extent; the per-axis
    extents are ``Header/DisphBoxSize``.  No HubbleParam or Omega is written:
    pynbody and yt then treat the file as non-cosmological.
    """
    h5py = _h5py()
    if units_cgs is not None:
        if units is not None:
            raise TypeError("give units or units_cgs, not both")
        units = units_cgs
    units = Units.coerce(units)
    u = units if units is not None else Units(1.0, 1.0, 1.0)
    pos = np.asarray(fields["pos"], dtype=np.float64)
    n = pos.shape[0]
    lo, hi = (np.asarray(b, dtype=np.float64) for b in box)
    with h5py.File(path, "w") as f:
        hdr = f.create_group("Header")
        numpart = np.zeros(6, dtype=np.uint32)
        numpart[0] = n
        hdr.attrs["BoxSize"] = np.float64(np.max(hi - lo))
        hdr.attrs["DisphBoxSize"] = (hi - lo).astype(np.float64)
        hdr.attrs["NumPart_ThisFile"] = numpart
        hdr.attrs["NumPart_Total"] = numpart
        hdr.attrs["NumPart_Total_HighWord"] = np.zeros(6, dtype=np.uint32)
        hdr.attrs["MassTable"] = np.zeros(6, dtype=np.float64)
        hdr.attrs["NumFilesPerSnapshot"] = np.int32(1)
        hdr.attrs["Time"] = np.float64(time)
        # pynbody takes a GADGET file's time from Time_GYR (else from a cosmology)
        hdr.attrs["Time_GYR"] = np.float64(time * u.U_t / _GYR_S)
        hdr.attrs["Redshift"] = np.float64(0.0)
        hdr.attrs["Flag_Entropy_ICs"] = np.int32(0)
        hdr.attrs["Flag_Sfr"] = np.int32(0)
        hdr.attrs["Flag_Cooling"] = np.int32(0)
        hdr.attrs["Flag_Feedback"] = np.int32(0)
        hdr.attrs["Flag_DoublePrecision"] = np.int32(1)
        hdr.attrs["Dimension"] = np.int32(dim)
        hdr.attrs["BoxLowerCorner"] = lo
        hdr.attrs["Code"] = np.bytes_("libdisph %s (disph.snapshot.write_gadget)" % _writer_version())
        hdr.attrs["SmoothingLengthConvention"] = np.bytes_("kernel support radius (2h of libdisph)")
        hdr.attrs["Units"] = np.bytes_("dimensionless (/Units = 1)" if units is None else "cgs in /Units")
        ug = f.create_group("Units")
        ug.attrs["UnitLength_in_cm"] = np.float64(u.U_L)
        ug.attrs["UnitMass_in_g"] = np.float64(u.U_M)
        ug.attrs["UnitVelocity_in_cm_per_s"] = np.float64(u.U_v)
        ug.attrs["UnitTime_in_s"] = np.float64(u.U_t)
        ug.attrs["UnitEnergy_in_cgs"] = np.float64(u.U_M * u.U_v ** 2)
        pt = f.create_group("PartType0")
        out = [("Coordinates", pos - lo),  # GADGET boxes start at 0
               ("Velocities", fields["vel"]), ("Masses", fields["mass"]),
               ("InternalEnergy", fields["u"]), ("SmoothingLength", 2.0 * np.asarray(fields["h"]))]
        out += [(name, fields[k]) for k, name in (("rho", "Density"), ("p", "Pressure")) if k in fields]
        for name, data in out:
            ds = pt.create_dataset(name, data=np.asarray(data, dtype=np.float64))
            exps = _GADGET_DIMENSIONS[name]
            # EAGLE-style unit attributes, which pynbody parses: "[U_M U_L^-3]"
            ds.attrs["VarDescription"] = np.bytes_(
                "%s [ %s ]" % (name, _gadget_units(exps) if units is not None else "dimensionless"))
            ds.attrs["CGSConversionFactor"] = np.float64(u.factor(exps) if units is not None else 1.0)
            ds.attrs["aexp-scale-exponent"] = np.float64(0.0)
            ds.attrs["h-scale-exponent"] = np.float64(0.0)
        pt.create_dataset("ParticleIDs", data=np.arange(1, n + 1, dtype=np.uint64))
    return path


#: (M, L, t) exponents of the datasets write_gadget writes
_GADGET_DIMENSIONS = {"Coordinates": (0, 1, 0), "Velocities": (0, 1, -1), "Masses": (1, 0, 0),
                      "InternalEnergy": (0, 2, -2), "SmoothingLength": (0, 1, 0),
                      "Density": (1, -3, 0), "Pressure": (1, -1, -2)}


def _gadget_units(exps):
    """M^a L^b t^c as GADGET/EAGLE unit names: U_M, U_L and U_V = U_L/U_t."""
    M, L, t = exps
    V = -t                # t^c = V^-c L^c
    L = L + t
    parts = []
    for name, p in (("U_M", M), ("U_L", L), ("U_V", V)):
        if p:
            parts.append(name if p == 1 else "%s^%g" % (name, p))
    return " ".join(parts) or "dimensionless"


def yt_unit_base(path):
    """The ``unit_base`` dict for ``yt.load`` of a :func:`write_gadget` file
    (yt's gadget_hdf5 frontend does not read ``/Units``)."""
    with _h5py().File(path, "r") as f:
        ug = f["Units"].attrs
        return {k: float(ug[k]) for k in ("UnitLength_in_cm", "UnitMass_in_g",
                                          "UnitVelocity_in_cm_per_s")}


def to_yt(path, units=None):
    """Load a :func:`write_snapshot` file (1D, 2D or 3D) into yt as an SPH
    particle dataset, through ``yt.load_particles`` with the arrays of
    :func:`read_snapshot` (library coordinates, the snapshot's box).

    yt's SWIFT frontend opens only 3D files (and needs numpy < 2.4 in yt
    4.4.3); this works for every dimension and numpy.  The particle type is
    "gas"; smoothing_length is the kernel support radius 2h, yt's convention
    (yt's SWIFT frontend takes SWIFT's SmoothingLengths = 2h/gamma_K as the
    support, so its SPH slices and projections of SWIFT files use kernels
    gamma_K ~ 1.8 times too small; particle fields are unaffected).  units: the
    snapshot's own (default), or a :class:`Units`; a dimensionless snapshot
    loads with 1 cm, 1 g, 1 s code units.
    """
    yt = _require("yt")
    snap = path if isinstance(path, Snapshot) else read_snapshot(path)
    u = Units.coerce(units) or snap.units or Units(1.0, 1.0, 1.0)
    lo, hi = (np.asarray(b, dtype=np.float64) for b in snap.box)
    pos = snap["pos"]
    f = snap.fields
    data = {
        ("gas", "particle_position_x"): pos[:, 0],
        ("gas", "particle_position_y"): pos[:, 1],
        ("gas", "particle_position_z"): pos[:, 2],
        ("gas", "particle_velocity_x"): f["vel"][:, 0],
        ("gas", "particle_velocity_y"): f["vel"][:, 1],
        ("gas", "particle_velocity_z"): f["vel"][:, 2],
        ("gas", "particle_mass"): f["mass"],
        ("gas", "particle_index"): np.arange(1, len(f["mass"]) + 1, dtype=np.int64),  # = ParticleIDs
        ("gas", "smoothing_length"): 2.0 * f["h"],  # yt's kernels have support h
        ("gas", "specific_thermal_energy"): (f["u"] * u.U_v ** 2, "erg/g"),
    }
    if "rho" in f:
        data[("gas", "density")] = (f["rho"] * u.factor((1, -3, 0)), "g/cm**3")
    if "p" in f:
        data[("gas", "pressure")] = (f["p"] * u.factor((1, -1, -2)), "dyn/cm**2")
    bbox = np.array([lo, hi]).T.copy()
    return yt.load_particles(
        data, length_unit=u.U_L, mass_unit=u.U_M, time_unit=u.U_t,
        velocity_unit=u.U_v, bbox=bbox, sim_time=snap.time,
        periodicity=tuple(bool(p) for p in snap.periodic),
        dataset_name=os.path.basename(str(snap.path)) or "disph")


def snapshot_paths(directory):
    """Sorted snapshot_NNNN.hdf5 paths in a directory."""
    import glob

    return sorted(glob.glob(os.path.join(directory, "snapshot_[0-9][0-9][0-9][0-9].hdf5")))
