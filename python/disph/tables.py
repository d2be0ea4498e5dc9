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
EOS_PARAMS = {_name: _p for _name, _p in ((n, eos_param_names(v)) for n, v in EOS_IDS.items())
              if _p}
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

SCHEME_FLAGS = {_strip(n, "DISPH_SCHEME_FLAG_").lower(): v
                for v, n in enum_values("disph_scheme_flag").items()}
_SCHEME_INFO = {_strip(n, "DISPH_SCHEME_INFO_").lower(): v
                for v, n in enum_values("disph_scheme_info").items()}


def _scheme_query(sid, what):
    out = ffi.new("double *")
    _check_static(lib.disph_scheme_query(sid, _SCHEME_INFO[what], out),
                  "disph_scheme_query(%d, %s)" % (sid, what))
    return out[0]


def _scheme_evolved(sid):
    n = int(lib.disph_scheme_evolved_fields(sid, ffi.NULL, 0))
    buf = ffi.new("int[]", max(n, 1))
    lib.disph_scheme_evolved_fields(sid, buf, n)
    return [FIELD_NAMES[buf[i]] for i in range(n)]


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
    * ``description``: one line naming it and its reference
      (disph_scheme_description; a snapshot's /HydroScheme text);
    * ``flags``: the names of its disph_scheme_flags bits (``takes_eos``,
      ``ideal_gas_only``, ``evolved_weight``, ``eos_derivatives``,
      ``uses_zeta``, ``uses_p_ref``);
    * ``preset_of``, ``preset_param``, ``preset_value``: the formulation it
      is a parameter preset of, the parameter and the value it fixes
      (DISPH_EOS: GDISPH at zeta = 1), or None;
    * ``ideal_gas_equivalent``: the ideal-gas-only scheme with the same fixed
      zeta (DISPH_EOS: DISPH; the same equations for an ideal gas, results
      equal to rounding), or None.

    Every answer comes from the library's own queries (disph_scheme_flags,
    _query, _evolved_fields, _description, _ghost_fields).

    This is the one function through which the Python side decides anything
    by formulation."""
    sid = scheme_id(scheme)
    name = cstr(lib.disph_scheme_name(sid))
    bits = int(lib.disph_scheme_flags(sid))
    flags = {f for f, b in SCHEME_FLAGS.items() if bits & b}
    zeta = _scheme_query(sid, "zeta")
    preset_of = int(_scheme_query(sid, "preset_of"))
    out = {
        "name": name, "id": sid,
        "flags": sorted(flags),
        "evolved_fields": _scheme_evolved(sid),
        "takes_eos": "takes_eos" in flags,
        "zeta": zeta if zeta > 0 else None,
        "zeta_param": "uses_zeta" in flags,
        "description": cstr(lib.disph_scheme_description(sid)),
        "preset_of": cstr(lib.disph_scheme_name(preset_of)) if preset_of >= 0 else None,
        "preset_param": (param_name(int(_scheme_query(sid, "preset_param")))
                         if preset_of >= 0 else None),
        "preset_value": _scheme_query(sid, "preset_value") if preset_of >= 0 else None,
    }
    # the ideal-gas formulation with the same fixed zeta (DISPH_EOS: DISPH)
    out["ideal_gas_equivalent"] = None
    if out["takes_eos"] and out["zeta"] is not None:
        for other in range(int(lib.disph_scheme_count())):
            if other != sid and int(lib.disph_scheme_flags(other)) & SCHEME_FLAGS["ideal_gas_only"] \
                    and _scheme_query(other, "zeta") == out["zeta"]:
                out["ideal_gas_equivalent"] = cstr(lib.disph_scheme_name(other))
    out["ghost_fields_density"] = list(scheme_ghost_fields(sid, "density"))
    out["ghost_fields_force"] = list(scheme_ghost_fields(sid, "forces"))
    return out
