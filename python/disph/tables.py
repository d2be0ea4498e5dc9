"""The library's name tables and the functions that take no context.

Parameter, field, statistic, scheme, kernel and EOS names with their ids,
all read from the cdef enums and the library's own name functions, and the
library-level queries (version, build, parameter bounds and defaults, ghost
field lists, Tillotson materials).  :func:`scheme_info` is the one place
the Python side asks what a formulation does: every behaviour that depends
on the scheme goes through it, never through a test of the scheme's name.
Everything here is re-exported by :mod:`disph.core` and :mod:`disph`.
"""
from __future__ import annotations

import numbers

from . import errors as _err
from ._ffi import cstr, enum_values, ffi, lib

# ---------------------------------------------------------------------------
# Name tables built from the cdef enums and the library's own name functions.
# ---------------------------------------------------------------------------


def _strip(enum_name, prefix):
    return enum_name[len(prefix):].lower() if enum_name.startswith(prefix) else enum_name.lower()


PARAM_IDS = {}  # name -> id
for _v, _n in sorted(enum_values("disph_param").items()):
    _name = cstr(lib.disph_param_name(_v)) or _strip(_n, "DISPH_PARAM_")
    PARAM_IDS[_name] = _v
    PARAM_IDS.setdefault(_strip(_n, "DISPH_PARAM_"), _v)
PARAM_NAMES = {v: k for k, v in reversed(list(PARAM_IDS.items()))}  # id -> canonical name
for _v in enum_values("disph_param"):
    _c = cstr(lib.disph_param_name(_v))
    if _c:
        PARAM_NAMES[_v] = _c

#: convenience spellings accepted by Context(...) and set_param
PARAM_ALIASES = {
    "alpha": "av_alpha",
    "beta": "av_beta",
    "balsara": "av_balsara",
    "threads": "num_threads",
    "n_ngb": "ngb",
    "cfl": "cfl",
}

FIELD_IDS = {}
for _v, _n in sorted(enum_values("disph_field").items()):
    _name = cstr(lib.disph_field_name(_v)) or _strip(_n, "DISPH_FIELD_")
    FIELD_IDS[_name] = _v
    FIELD_IDS.setdefault(_strip(_n, "DISPH_FIELD_"), _v)
FIELD_NAMES = {}
for _v in enum_values("disph_field"):
    FIELD_NAMES[_v] = cstr(lib.disph_field_name(_v)) or _strip(enum_values("disph_field")[_v], "DISPH_FIELD_")
FIELD_COMPONENTS = {v: int(lib.disph_field_components(v)) for v in FIELD_NAMES}

STAT_IDS = {_strip(n, "DISPH_STAT_"): v for v, n in sorted(enum_values("disph_stat").items())}

SCHEME_IDS = {}
for _v, _n in sorted(enum_values("disph_scheme").items()):
    SCHEME_IDS[cstr(lib.disph_scheme_name(_v)) or _strip(_n, "DISPH_SCHEME_")] = _v
KERNEL_IDS = {}
for _v, _n in sorted(enum_values("disph_kernel").items()):
    KERNEL_IDS[cstr(lib.disph_kernel_name(_v)) or _strip(_n, "DISPH_KERNEL_")] = _v
KERNEL_ALIASES = {"cubic_spline": "cubic", "m4": "cubic", "c2": "wendland_c2", "c4": "wendland_c4",
                  "c6": "wendland_c6", "wendlandc2": "wendland_c2", "wendlandc4": "wendland_c4",
                  "wendlandc6": "wendland_c6"}

FLAG_FIXED = int(lib.DISPH_FLAG_FIXED)

EOS_IDS = {}
for _v, _n in sorted(enum_values("disph_eos").items()):
    EOS_IDS[cstr(lib.disph_eos_name(_v)) or _strip(_n, "DISPH_EOS_")] = _v


def eos_param_names(eos):
    """The parameter names of a built-in EOS (a name or an id), in the order
    the library takes them (disph_eos_param_name); () for the callback."""
    eid = EOS_IDS[eos] if isinstance(eos, str) else int(eos)
    names = []
    while True:
        k = cstr(lib.disph_eos_param_name(eid, len(names)))
        if not k:
            return tuple(names)
        names.append(k)


#: parameter names of each built-in EOS, in the order the C library takes them
EOS_PARAMS = {_name: eos_param_names(_v) for _name, _v in EOS_IDS.items()
              if eos_param_names(_v)}
TILLOTSON_MATERIALS = {}
for _v, _n in sorted(enum_values("disph_tillotson_material").items()):
    TILLOTSON_MATERIALS[_strip(_n, "DISPH_TILLOTSON_")] = _v
MAX_MATERIALS = int(lib.DISPH_MAX_MATERIALS)
INT_FIELDS = ("flags", "material")

FIELD_BITS = {_strip(n, "DISPH_FIELD_BIT_").lower(): v
              for v, n in enum_values("disph_field_bit").items()}
STALE_BITS = {_strip(n, "DISPH_STALE_").lower(): v
              for v, n in enum_values("disph_stale").items()}


def _unit_exponents(units):
    """(M, L, T) exponents of a units string of the library ("L T^-1", "1"),
    None for "" (a field whose units depend on the configuration)."""
    if not units:
        return None
    exps = {"M": 0.0, "L": 0.0, "T": 0.0}
    if units != "1":
        for tok in units.split():
            base, _, e = tok.partition("^")
            exps[base] += float(e) if e else 1.0
    return (exps["M"], exps["L"], exps["T"])


def field_info(field):
    """The library's metadata of a field (a name or an id): {"id", "name",
    "components", "units" (disph_field_units: "L T^-1", "1", or "" where
    they depend on the run), "exponents" ((M, L, T) or None), "description",
    "snapshot" (its SWIFT dataset name, or None), "flags" (a set of
    FIELD_BITS names: "output", "int32", "vector", "settable", "density",
    "force")}."""
    fid = field if isinstance(field, numbers.Integral) else FIELD_IDS[str(field).lower()]
    fl = int(lib.disph_field_flags(fid))
    if fl < 0:
        raise _err.DisphValueError(_err.ERR_INVALID_ARG, "unknown field %r" % (field,))
    units = cstr(lib.disph_field_units(fid))
    return {
        "id": fid,
        "name": FIELD_NAMES[fid],
        "components": FIELD_COMPONENTS[fid],
        "units": units,
        "exponents": _unit_exponents(units),
        "description": cstr(lib.disph_field_description(fid)),
        "snapshot": cstr(lib.disph_field_snapshot_name(fid)) or None,
        "flags": {b for b, bit in FIELD_BITS.items() if fl & bit},
    }


#: every field of the library with its metadata, {name: field_info(name)}
FIELD_META = {FIELD_NAMES[_v]: field_info(_v) for _v in sorted(FIELD_NAMES)}

# Fields the density pass produces (returned by Context.density()), with h,
# which the pass solves.
DENSITY_FIELDS = ("h",) + tuple(n for n, m in FIELD_META.items() if "density" in m["flags"])
# Fields given to disph_set_particles (readable back with Context.get()).
INPUT_FIELDS = ("pos", "vel", "mass", "u", "h")
_POSITIVE = {"mass", "u", "h"}

del _v, _n, _name


# ---------------------------------------------------------------------------
# Library-level information (functions that take no context)
# ---------------------------------------------------------------------------


def version_number():
    """DISPH_VERSION_NUMBER of the loaded library (e.g. 100 for 0.1.0)."""
    return int(lib.disph_version_number())


def version_string():
    """'MAJOR.MINOR.PATCH' of the loaded library."""
    return cstr(lib.disph_version_string())


def abi_version():
    return int(lib.disph_abi_version())


def build_info():
    """Compiler, flags and OpenMP state of the loaded library."""
    return cstr(lib.disph_build_info())


def status_string(code):
    """Generic text for a libdisph status code."""
    return cstr(lib.disph_status_string(int(code)))


def param_id(name):
    """Numeric id of a parameter given by name (or alias), or an int id."""
    if isinstance(name, numbers.Integral) and not isinstance(name, bool):
        if int(name) not in PARAM_NAMES:
            raise _err.DisphValueError(_err.ERR_PARAM, "unknown parameter id %d" % name)
        return int(name)
    key = str(name).lower()
    key = PARAM_ALIASES.get(key, key)
    try:
        return PARAM_IDS[key]
    except KeyError:
        raise _err.DisphValueError(
            _err.ERR_PARAM,
            "unknown parameter %r; known: %s" % (name, ", ".join(sorted(PARAM_NAMES.values()))),
        ) from None


def param_name(param):
    """The library's name of a parameter id ('gamma', 'av_alpha', ...)."""
    return cstr(lib.disph_param_name(int(param_id(param))))


def param_info(param):
    """{'id', 'name', 'lo', 'hi', 'is_integer', 'default', 'invalidates'} of
    a parameter; 'invalidates' names what a change of it makes stale
    (disph_param_invalidates: 'density', 'forces', 'z', 'alpha',
    'particles')."""
    pid = param_id(param)
    lo = ffi.new("double *")
    hi = ffi.new("double *")
    isint = ffi.new("int *")
    _check_static(lib.disph_param_bounds(pid, lo, hi, isint), "disph_param_bounds(%d)" % pid)
    dflt = ffi.new("double *")
    _check_static(lib.disph_param_default(pid, dflt), "disph_param_default(%d)" % pid)
    bits = int(lib.disph_param_invalidates(pid))
    return {"id": pid, "name": param_name(pid), "lo": lo[0], "hi": hi[0],
            "is_integer": bool(isint[0]), "default": dflt[0],
            "invalidates": sorted(n for n, b in STALE_BITS.items() if bits >= 0 and bits & b)}


def param_bounds(param):
    """(lo, hi, is_integer) of a parameter."""
    i = param_info(param)
    return i["lo"], i["hi"], i["is_integer"]


def param_default(param):
    return param_info(param)["default"]


def scheme_id(scheme):
    if isinstance(scheme, numbers.Integral) and not isinstance(scheme, bool):
        if cstr(lib.disph_scheme_name(int(scheme))) is None:
            raise _err.DisphValueError(_err.ERR_PARAM, "unknown scheme id %d" % scheme)
        return int(scheme)
    key = str(scheme).lower()
    if key not in SCHEME_IDS:
        raise _err.DisphValueError(
            _err.ERR_PARAM, "unknown scheme %r; known: %s" % (scheme, ", ".join(SCHEME_IDS))
        )
    return SCHEME_IDS[key]


def scheme_name(scheme):
    return cstr(lib.disph_scheme_name(scheme_id(scheme)))


def kernel_id(kernel):
    if isinstance(kernel, numbers.Integral) and not isinstance(kernel, bool):
        if cstr(lib.disph_kernel_name(int(kernel))) is None:
            raise _err.DisphValueError(_err.ERR_PARAM, "unknown kernel id %d" % kernel)
        return int(kernel)
    key = str(kernel).lower().replace("-", "_")
    key = KERNEL_ALIASES.get(key, key)
    if key not in KERNEL_IDS:
        raise _err.DisphValueError(
            _err.ERR_PARAM, "unknown kernel %r; known: %s" % (kernel, ", ".join(KERNEL_IDS))
        )
    return KERNEL_IDS[key]


def kernel_name(kernel):
    return cstr(lib.disph_kernel_name(kernel_id(kernel)))


def field_id(field):
    if isinstance(field, numbers.Integral) and not isinstance(field, bool):
        if int(field) not in FIELD_NAMES:
            raise _err.DisphValueError(_err.ERR_INVALID_ARG, "unknown field id %d" % field)
        return int(field)
    key = str(field).lower()
    if key not in FIELD_IDS:
        raise _err.DisphValueError(
            _err.ERR_INVALID_ARG,
            "unknown field %r; known: %s" % (field, ", ".join(FIELD_NAMES.values())),
        )
    return FIELD_IDS[key]


def field_name(field):
    return cstr(lib.disph_field_name(field_id(field)))


def field_components(field):
    """3 for vector fields, 1 for scalars."""
    return int(lib.disph_field_components(field_id(field)))


def eos_info(eos):
    """(name, number of parameters, parameter names) of an EOS by name or id."""
    eid = EOS_IDS.get(str(eos).lower(), eos) if not isinstance(eos, numbers.Integral) else int(eos)
    if not isinstance(eid, numbers.Integral):
        raise _err.DisphValueError(_err.ERR_INVALID_ARG, "unknown eos %r; known: %s"
                                   % (eos, ", ".join(EOS_IDS)))
    name = cstr(lib.disph_eos_name(int(eid)))
    if name is None:
        raise _err.DisphValueError(_err.ERR_INVALID_ARG, "unknown eos id %r" % (eos,))
    return name, int(lib.disph_eos_nparams(int(eid))), EOS_PARAMS.get(name, ())


def _ghost_pass(pass_):
    p = {"density": 0, "forces": 1, "state": 2, 0: 0, 1: 1, 2: 2}.get(pass_)
    if p is None:
        raise _err.DisphValueError(_err.ERR_INVALID_ARG,
                                   "pass_ must be 'density', 'forces' or 'state', got %r" % (pass_,))
    return p


def scheme_ghost_fields(scheme, pass_):
    """Names of the fields a read-only ghost needs for `scheme` before the
    density pass (pass_ = 'density' or 0) or the force pass ('forces' or 1)."""
    p = {"density": 0, "forces": 1, 0: 0, 1: 1}.get(pass_)
    if p is None:
        raise _err.DisphValueError(_err.ERR_INVALID_ARG, "pass_ must be 'density' or 'forces'")
    sid = scheme_id(scheme)
    buf = ffi.new("int[64]")
    n = lib.disph_scheme_ghost_fields(sid, p, buf, 64)
    if n < 0:
        raise _err.DisphValueError(_err.ERR_INVALID_ARG, "unknown scheme %r" % (scheme,))
    return tuple(FIELD_NAMES[buf[i]] for i in range(n))


def tillotson_params(name):
    """{rho0, a, b, A, B, u0, u_iv, u_cv, alpha, beta} of a standard material
    ('granite', 'basalt', 'iron', 'water_ice'), SI units, from the library."""
    key = str(name).lower()
    if key not in TILLOTSON_MATERIALS:
        raise _err.DisphValueError(_err.ERR_INVALID_ARG, "unknown Tillotson material %r; known: %s"
                                   % (name, ", ".join(TILLOTSON_MATERIALS)))
    buf = ffi.new("double[10]")
    _check_static(lib.disph_tillotson_params(TILLOTSON_MATERIALS[key], buf, ffi.NULL),
                  "tillotson_params")
    return dict(zip(EOS_PARAMS["tillotson"], list(buf)))


def _check_static(rc, what):
    if rc != _err.OK:
        raise _err.error_for(rc, "%s failed: %s" % (what, status_string(rc)))



# ---------------------------------------------------------------------------
# What a formulation does
# ---------------------------------------------------------------------------

#: What the loaded library does not (yet) say about each scheme, by its
#: library name.  ``zeta``: the fixed exponent of the pressure weight of the
#: volume element (DISPH's zeta = 1), None where there is none (SSPH) or
#: where DISPH_PARAM_ZETA sets it (``zeta_param``: GDISPH); ``description``:
#: the scheme's text in a snapshot's /HydroScheme (None: its name);
#: ``ideal_gas_equivalent``: the scheme this one reduces to for an ideal gas
#: (DISPH_EOS: DISPH; the same equations, results equal to rounding).  disph_scheme_info (a later ABI query) will
#: replace this table inside :func:`scheme_info`.
_SCHEME_TABLE = {
    "ssph": dict(evolved_fields=("pos", "vel", "u"), takes_eos=True, zeta=None, zeta_param=False,
                 description="Standard density-energy SPH", ideal_gas_equivalent=None),
    "disph": dict(evolved_fields=("pos", "vel", "u"), takes_eos=False, zeta=1.0, zeta_param=False,
                  description="Density-independent SPH (Saitoh & Makino 2013)",
                  ideal_gas_equivalent=None),
    "gdisph": dict(evolved_fields=("pos", "vel", "u", "z"), takes_eos=True, zeta=None,
                   zeta_param=True,
                   description="Generalised DISPH, y = P^zeta (Saitoh & Makino 2013 sect. 3), "
                               "Z evolved",
                   ideal_gas_equivalent=None),
    "disph_eos": dict(evolved_fields=("pos", "vel", "u", "z"), takes_eos=True, zeta=1.0,
                      zeta_param=False, description=None, ideal_gas_equivalent="disph"),
}
# a scheme of a newer library that the table does not know yet
_SCHEME_UNKNOWN = dict(evolved_fields=("pos", "vel", "u"), takes_eos=True, zeta=None,
                       zeta_param=False, description=None, ideal_gas_equivalent=None)


def scheme_info(scheme):
    """What the formulation ``scheme`` (a name or an id) does, as a new dict:

    * ``name``, ``id``: the library's name and id;
    * ``evolved_fields``: the per-particle fields disph_step integrates
      (list of field names; ``"z"`` for the schemes with an evolved weight);
    * ``takes_eos``: whether it runs with non-ideal materials (DISPH refuses
      them);
    * ``ghost_fields_density``, ``ghost_fields_force``: what a read-only
      ghost needs before the density and the force pass
      (disph_scheme_ghost_fields);
    * ``zeta``: the fixed exponent of its pressure weight (1.0 for DISPH and
      DISPH_EOS), None for none (SSPH) or a parameter-set one;
      ``zeta_param``: DISPH_PARAM_ZETA sets it (GDISPH);
    * ``description``: its text in a snapshot header (None: the name);
    * ``ideal_gas_equivalent``: the scheme it reduces to for an ideal gas
      (the same equations, results equal to rounding), or None.

    This is the one function through which the Python side decides anything
    by formulation."""
    sid = scheme_id(scheme)
    name = cstr(lib.disph_scheme_name(sid))
    t = _SCHEME_TABLE.get(name, _SCHEME_UNKNOWN)
    out = {"name": name, "id": sid}
    for k, v in t.items():
        out[k] = list(v) if isinstance(v, tuple) else v
    out["ghost_fields_density"] = list(scheme_ghost_fields(sid, "density"))
    out["ghost_fields_force"] = list(scheme_ghost_fields(sid, "forces"))
    return out
