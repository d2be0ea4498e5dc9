"""The Pythonic interface to one libdisph context (STYLE items 17-19):
:class:`Context`.  The name tables and library-level functions live in
:mod:`disph.tables`, the array validation in :mod:`disph.arrays`; both are
re-exported here.

>>> import numpy as np, disph
>>> ctx = disph.Context(scheme="disph", kernel="cubic", dim=2, gamma=5/3,
...                     box=1.0, periodic=True)
>>> ctx.set_particles(pos, vel, mass, u, h)          # doctest: +SKIP
>>> d = ctx.density()                                 # doctest: +SKIP
>>> acc, dudt = ctx.forces()                          # doctest: +SKIP

Arrays are validated here before they reach C: dtype float64 (integer and
lower-precision float arrays are converted with a copy, anything else is a
:class:`~disph.errors.DisphTypeError`), shape ``(n, 3)`` for vectors (also
``(n, dim)`` in 1D/2D, padded with zeros) and ``(n,)`` for scalars (a Python
scalar broadcasts for mass, u and h), C-contiguous, finite, and positive where
the header requires it.  The caller's arrays are never modified; every output
is a new array.
"""
from __future__ import annotations

import numbers

import numpy as np

from . import errors as _err
from ._ffi import cstr, ffi, lib
from .arrays import _as_flags, _cdouble, as_double_array  # noqa: F401
# the name tables and library-level functions, also reachable as disph.core.<name>
from .tables import (  # noqa: F401
    DENSITY_FIELDS, EOS_IDS, EOS_PARAMS, FIELD_COMPONENTS, FIELD_IDS, FIELD_NAMES, FLAG_FIXED,
    INPUT_FIELDS, INT_FIELDS, KERNEL_ALIASES, KERNEL_IDS, MAX_MATERIALS, PARAM_ALIASES, PARAM_IDS,
    PARAM_NAMES, SCHEME_IDS, STAT_IDS, TILLOTSON_MATERIALS, _POSITIVE, _check_static,
    _ghost_pass, abi_version, build_info, eos_info, field_components, field_id, field_name,
    kernel_id, kernel_name, param_bounds, param_default, param_id, param_info, param_name,
    scheme_ghost_fields, scheme_id, scheme_info, scheme_name, status_string, tillotson_params,
    version_number, version_string)


# ---------------------------------------------------------------------------
# Context
# ---------------------------------------------------------------------------


class Context:
    """One libdisph context: parameters, particles and computed fields.

    Parameters
    ----------
    scheme : "disph", "ssph" or "gdisph" (then also zeta; Z via set_field("z", ...))
    kernel : "cubic", "wendland_c2", "wendland_c4", "wendland_c6"
    dim : 1, 2 or 3
    gradh : bool, grad-h correction terms
    ngb : target neighbour number within 2h (None: the library's default for
        the kernel and dimension)
    gamma, alpha, beta : adiabatic index, AV alpha, AV beta (v_sig = c_i + c_j - beta w)
    balsara : Balsara switch (D >= 2)
    box : None (library default [0,1)^3), a float L (box [0, L) on every axis),
        or (lo, hi), each a sequence of up to 3 numbers
    periodic : bool (every axis < dim) or a per-axis sequence
    threads : OpenMP threads, 0 = OpenMP default
    **params : any other parameter by its library name (h_tol, cfl, c_force,
        c_energy, u_floor, ext_acc_y, ...)
    """

    def __init__(self, scheme="disph", kernel="cubic", dim=3, gradh=True, ngb=None,
                 gamma=5.0 / 3.0, alpha=1.0, beta=3.0, balsara=False, box=None,
                 periodic=False, threads=0, **params):
        ptr = lib.disph_ctx_create()
        if ptr == ffi.NULL:
            raise _err.DisphMemoryError(_err.ERR_NOMEM, "disph_ctx_create: out of memory")
        self._ptr = ffi.gc(ptr, lib.disph_ctx_free)
        self._n = 0
        self._flags = None
        self._active = None
        self._density_current = False
        self.set_param("dim", dim)
        self.set_param("scheme", scheme)
        self.set_param("kernel", kernel)
        self.set_param("gradh", bool(gradh))
        if ngb is not None:
            self.set_param("ngb", ngb)
        self.set_param("gamma", gamma)
        self.set_param("av_alpha", alpha)
        self.set_param("av_beta", beta)
        self.set_param("av_balsara", bool(balsara))
        self.set_param("num_threads", threads)
        if box is not None:
            self.set_box(box)
        self.set_periodic(periodic)
        for k, v in params.items():
            self.set_param(k, v)

    # -- lifetime -----------------------------------------------------------
    def close(self):
        """Free the C context now (also done by garbage collection)."""
        if self._ptr is not None:
            ffi.release(self._ptr)  # runs disph_ctx_free
            self._ptr = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    @property
    def closed(self):
        return self._ptr is None

    def _p(self):
        if self._ptr is None:
            raise _err.DisphStateError(_err.ERR_STATE, "the context is closed")
        return self._ptr

    def _check(self, rc, what):
        if rc != _err.OK:
            msg = cstr(lib.disph_ctx_last_error(self._ptr)) if self._ptr is not None else ""
            if not msg:
                msg = status_string(rc)
            for _cb, _fn, errs in getattr(self, "_callbacks", {}).values():
                if errs:
                    msg += " (the callback raised %r)" % (errs[0],)
                    errs.clear()
            raise _err.error_for(rc, "%s: %s" % (what, msg))

    def last_error(self):
        """The C library's message for the last failed call ('' after a success)."""
        return cstr(lib.disph_ctx_last_error(self._p()))

    # -- parameters ---------------------------------------------------------
    def set_param(self, name, value):
        """Set a parameter by name ('gamma', 'av_alpha', aliases 'alpha', ...).
        'scheme' and 'kernel' also take names; booleans become 0/1."""
        pid = param_id(name)
        pname = PARAM_NAMES[pid]
        if pid == PARAM_IDS.get("scheme") and isinstance(value, str):
            value = scheme_id(value)
        elif pid == PARAM_IDS.get("kernel") and isinstance(value, str):
            value = kernel_id(value)
        if isinstance(value, (bool, np.bool_)):
            value = 1.0 if value else 0.0
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise _err.DisphValueError(
                _err.ERR_PARAM, "parameter %s needs a number, got %r" % (pname, value)) from None
        self._check(lib.disph_ctx_set_param(self._p(), pid, v), "set_param(%s, %r)" % (pname, value))
        self._density_current = False

    def get_param(self, name):
        """Current value of a parameter (a float)."""
        pid = param_id(name)
        out = ffi.new("double *")
        self._check(lib.disph_ctx_get_param(self._p(), pid, out), "get_param(%s)" % PARAM_NAMES[pid])
        return out[0]

    def params(self):
        """{name: value} of every parameter."""
        return {name: self.get_param(pid) for pid, name in sorted(PARAM_NAMES.items())}

    def set_params(self, **params):
        for k, v in params.items():
            self.set_param(k, v)

    def set_box(self, box):
        """box: float L ([0, L) on every axis) or (lo, hi) sequences (up to 3)."""
        if np.isscalar(box):
            lo, hi = [0.0] * 3, [float(box)] * 3
        else:
            lo, hi = box
            lo = np.atleast_1d(np.asarray(lo, dtype=float))
            hi = np.atleast_1d(np.asarray(hi, dtype=float))
            if lo.shape != hi.shape or lo.ndim != 1 or not 1 <= lo.size <= 3:
                raise _err.DisphValueError(
                    _err.ERR_PARAM, "box must be L or (lo, hi) with up to 3 components each")
        for ax, (a, b) in enumerate(zip(lo, hi)):
            c = "xyz"[ax]
            # set in an order that keeps min < max at every moment
            if float(a) >= self.get_param("box_max_" + c):
                self.set_param("box_max_" + c, b)
                self.set_param("box_min_" + c, a)
            else:
                self.set_param("box_min_" + c, a)
                self.set_param("box_max_" + c, b)

    def set_periodic(self, periodic):
        """periodic: bool (every axis < dim) or a per-axis sequence of bools."""
        dim = int(self.get_param("dim"))
        if np.isscalar(periodic):
            flags = [bool(periodic) and ax < dim for ax in range(3)]
        else:
            flags = [bool(p) for p in periodic] + [False] * (3 - len(periodic))
            if len(flags) > 3:
                raise _err.DisphValueError(_err.ERR_PARAM, "periodic has more than 3 axes")
        for ax in range(3):
            self.set_param("periodic_" + "xyz"[ax], flags[ax])

    @property
    def box(self):
        lo = np.array([self.get_param("box_min_" + c) for c in "xyz"])
        hi = np.array([self.get_param("box_max_" + c) for c in "xyz"])
        return lo, hi

    @property
    def periodic(self):
        return tuple(bool(self.get_param("periodic_" + c)) for c in "xyz")

    @property
    def dim(self):
        return int(self.get_param("dim"))

    @property
    def scheme(self):
        return cstr(lib.disph_scheme_name(int(self.get_param("scheme"))))

    @property
    def kernel(self):
        return cstr(lib.disph_kernel_name(int(self.get_param("kernel"))))

    @property
    def n(self):
        return self._n

    def __len__(self):
        return self._n

    def __repr__(self):
        if self._ptr is None:
            return "<disph.Context (closed)>"
        return "<disph.Context scheme=%s kernel=%s dim=%d n=%d>" % (
            self.scheme, self.kernel, self.dim, self._n)

    # -- particles ----------------------------------------------------------
    def set_clock(self, time=None, steps=None, last_dt=None):
        """Set the run clock (DISPH_STAT_TIME, DISPH_STAT_STEPS, DISPH_STAT_LAST_DT),
        e.g. for a restart."""
        if time is not None:
            self._check(lib.disph_set_stat(self._p(), STAT_IDS["time"], float(time)), "set_stat(time)")
        if steps is not None:
            self._check(lib.disph_set_stat(self._p(), STAT_IDS["steps"], float(steps)), "set_stat(steps)")
        if last_dt is not None:
            self._check(lib.disph_set_stat(self._p(), STAT_IDS["last_dt"], float(last_dt)),
                        "set_stat(last_dt)")

    def interpolate(self, points, vol, values=None):
        """SPH estimates at points ((m, 3) or (m, dim)) from this context's
        particles (scatter form, each particle's own h): returns (out, den)
        with den = sum_j vol_j W and out = sum_j vol_j values_j W (values
        (n,) or (n, k); None: only den).  out / den is the Shepard-normalised
        interpolant; vol is e.g. m / rho."""
        self._need_particles()
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] > 3:
            raise _err.DisphValueError(_err.ERR_INVALID_ARG, "points must be (m, <=3)")
        p3 = np.zeros((pts.shape[0], 3))
        p3[:, :pts.shape[1]] = pts
        v = as_double_array("vol", vol, self._n)
        vals = None if values is None else np.ascontiguousarray(values, dtype=float)
        nf = 0 if vals is None else (1 if vals.ndim == 1 else vals.shape[1])
        if vals is not None and vals.shape[0] != self._n:
            raise _err.DisphValueError(_err.ERR_INVALID_ARG, "values needs %d rows" % self._n)
        den = np.empty(p3.shape[0])
        out = np.empty((p3.shape[0], max(nf, 1)))
        rc = lib.disph_interpolate(self._p(), p3.shape[0], _cdouble(p3), _cdouble(v), nf,
                                   ffi.NULL if vals is None else _cdouble(vals),
                                   ffi.from_buffer("double[]", out, require_writable=True),
                                   ffi.from_buffer("double[]", den, require_writable=True))
        self._check(rc, "interpolate")
        if vals is None:
            return None, den
        return (out[:, 0] if vals.ndim == 1 else out), den

    # -- checkpoints ------------------------------------------------------------
    def checkpoint(self):
        """The whole state as bytes (disph_checkpoint_save): a context restored
        from it with load_checkpoint continues bitwise as this one would."""
        self._need_particles()
        size = int(lib.disph_checkpoint_size(self._p()))
        buf = ffi.new("unsigned char[]", size)
        self._check(lib.disph_checkpoint_save(self._p(), buf, size), "checkpoint_save")
        return bytes(ffi.buffer(buf, size))

    def load_checkpoint(self, data):
        """Replace this context's state by a checkpoint (bytes).  Callback
        materials must be set again afterwards."""
        data = bytes(data)
        self._check(lib.disph_checkpoint_load(self._p(), data, len(data)), "checkpoint_load")
        self._n = int(self.stat("n"))
        fl = np.zeros(self._n, dtype=np.int32)
        self._check(lib.disph_get_field_i32(self._p(), FIELD_IDS["flags"], self._n,
                                            ffi.cast("int32_t *", ffi.from_buffer(fl, require_writable=True))),
                    "get_field_i32(flags)")
        self._flags = fl
        self._active = None
        self._density_current = False

    def set_particles(self, pos, vel=None, mass=None, u=None, h=None, flags=None):
        """Copy n particles into the context (vel None = at rest).

        mass, u and h may be scalars (the same value for every particle).
        flags: optional int32 bit field (DISPH_FLAG_FIXED = wall) or bools.
        """
        dim = self.dim
        pos_a = as_double_array("pos", pos, vector=True, dim=dim)
        n = pos_a.shape[0]
        vel_a = None if vel is None else as_double_array("vel", vel, n, vector=True, dim=dim)
        mass_a = as_double_array("mass", mass, n, positive=True, allow_scalar=True)
        u_a = as_double_array("u", u, n, positive=True, allow_scalar=True)
        h_a = as_double_array("h", h, n, positive=True, allow_scalar=True)
        flags_a = None if flags is None else _as_flags(flags, n)
        rc = lib.disph_set_particles(
            self._p(), n, _cdouble(pos_a), ffi.NULL if vel_a is None else _cdouble(vel_a),
            _cdouble(mass_a), _cdouble(u_a), _cdouble(h_a))
        self._check(rc, "set_particles")
        self._n = n
        self._flags = np.zeros(n, dtype=np.int32)
        self._active = None
        self._density_current = False
        if flags_a is not None:
            self.set_flags(flags_a)

    def set_field(self, field, data):
        """Overwrite one per-particle field ('pos', 'vel', 'mass', 'u', 'h', or a
        density output for inactive particles; 'flags' takes integers)."""
        fid = field_id(field)
        name = FIELD_NAMES[fid]
        self._need_particles()
        if fid == FIELD_IDS.get("flags"):
            return self.set_flags(data)
        if fid == FIELD_IDS.get("material"):
            a = np.asarray(data)
            if a.ndim == 0:
                a = np.full(self._n, a)
            if a.dtype.kind not in "iu" or a.shape != (self._n,):
                raise _err.DisphTypeError(_err.ERR_INVALID_ARG,
                                          "material needs %d integers, got %s %s" % (self._n, a.dtype, a.shape))
            self._set_i32("material", np.ascontiguousarray(a, dtype=np.int32))
            self._density_current = False
            return None
        vec = FIELD_COMPONENTS[fid] == 3
        a = as_double_array(name, data, self._n, vector=vec, dim=self.dim,
                            positive=name in _POSITIVE, allow_scalar=not vec)
        self._check(lib.disph_set_field(self._p(), fid, self._n, _cdouble(a)), "set_field(%s)" % name)
        self._density_current = False

    # -- ghosts (distributed runs; see disph.mpi) -----------------------------
    def set_nghost(self, nghost):
        """The last nghost particles are read-only ghosts (disph_ctx_set_nghost):
        neighbours in every pass, never computed, integrated or counted."""
        self._need_particles()
        self._check(lib.disph_ctx_set_nghost(self._p(), int(nghost)), "set_nghost")
        self._density_current = False
        self._active = None

    def ghost_fields(self, pass_):
        """Names of the fields in a ghost record of pass_ ('density' or
        'forces') for this context's parameters."""
        p = _ghost_pass(pass_)
        buf = ffi.new("int[64]")
        n = lib.disph_ghost_fields(self._p(), p, buf, 64)
        if n < 0:
            raise _err.DisphValueError(_err.ERR_INVALID_ARG, "no field list for pass %r" % (pass_,))
        return tuple(FIELD_NAMES[buf[i]] for i in range(n))

    def ghost_record_size(self, pass_):
        """Doubles per particle of a record of pass_ ('density', 'forces', 'state')."""
        return int(lib.disph_ghost_record_size(self._p(), _ghost_pass(pass_)))

    def ghost_record_offset(self, pass_, field):
        """Where `field` starts in a record of pass_ (-1: not in it)."""
        return int(lib.disph_ghost_record_offset(self._p(), _ghost_pass(pass_), field_id(field)))

    def ghost_pack(self, pass_, idx):
        """The records of pass_ of the particles idx (caller order): (k, size)."""
        self._need_particles()
        p = _ghost_pass(pass_)
        idx = np.ascontiguousarray(idx, dtype=np.uintp)
        out = np.empty((idx.size, int(lib.disph_ghost_record_size(self._p(), p))))
        if idx.size:
            rc = lib.disph_ghost_pack(self._p(), p, idx.size, ffi.cast("size_t *", idx.ctypes.data),
                                      ffi.cast("double *", out.ctypes.data))
            self._check(rc, "ghost_pack")
        return out

    def ghost_unpack(self, pass_, idx, records):
        """Write records (from ghost_pack of a context with the same
        parameters) into the particles idx: ghosts for 'density' and
        'forces', every particle for 'state'."""
        self._need_particles()
        p = _ghost_pass(pass_)
        idx = np.ascontiguousarray(idx, dtype=np.uintp)
        rec = np.ascontiguousarray(records, dtype=np.float64)
        rs = int(lib.disph_ghost_record_size(self._p(), p))
        if rec.shape != (idx.size, rs):
            raise _err.DisphValueError(_err.ERR_INVALID_ARG, "records must be (%d, %d), got %s" % (
                idx.size, rs, rec.shape))
        if idx.size:
            rc = lib.disph_ghost_unpack(self._p(), p, idx.size, ffi.cast("size_t *", idx.ctypes.data),
                                        ffi.cast("double *", rec.ctypes.data))
            self._check(rc, "ghost_unpack")
        if p == 2:
            fl = np.zeros(self._n, dtype=np.int32)
            self._check(lib.disph_get_field_i32(self._p(), FIELD_IDS["flags"], self._n,
                                                ffi.cast("int32_t *", fl.ctypes.data)), "flags")
            self._flags = fl
            self._density_current = bool(rec.size) and bool(np.all(rec[:, 0].astype(np.int64) & 1))
        elif p == 0:
            self._density_current = False

    def set_exchange(self, fn):
        """disph_step calls fn(stage, status, value) at its exchange points
        (stage 0 density, 1 force, 2 dt, 3 end; value a 1-element array at
        dt, holding the step to lower, else None); fn returns 0 or a status
        code that stops the step.  None removes it.  An exception in fn
        stops the step (code DISPH_ERR_STATE); disph.mpi aborts instead."""
        if fn is None:
            self._check(lib.disph_ctx_set_exchange(self._p(), ffi.NULL, ffi.NULL), "set_exchange")
            self._exchange = None
            return

        @ffi.callback("int(void *, disph_ctx *, int, int, double *)")
        def _cb(user, cptr, stage, status, value):
            try:
                v = None if value == ffi.NULL else np.frombuffer(ffi.buffer(value, 8), dtype=np.float64)
                return int(fn(int(stage), int(status), v) or 0)
            except Exception as e:  # noqa: BLE001 -- reported through the return code
                self._exchange_error = e
                return _err.ERR_STATE

        self._check(lib.disph_ctx_set_exchange(self._p(), _cb, ffi.NULL), "set_exchange")
        self._exchange = (_cb, fn)  # keep the cffi callback alive

    # -- materials and equations of state ------------------------------------
    def set_material(self, material, eos, **params):
        """Give material id `material` an equation of state.

        eos: 'ideal' (gamma), 'isothermal' (cs), 'stiffened' (gamma, p_inf),
        'tillotson' (rho0, a, b, A, B, u0, u_iv, u_cv, alpha, beta), or the
        name of a standard Tillotson material ('granite', 'basalt', 'iron',
        'water_ice': SI parameters, any of which may be overridden by keyword).
        Particles select materials with set_field('material', ids).
        """
        key = str(eos).lower()
        if key in TILLOTSON_MATERIALS:
            base = tillotson_params(key)
            base.update(params)
            params, key = base, "tillotson"
        if key not in EOS_PARAMS:
            raise _err.DisphValueError(
                _err.ERR_INVALID_ARG, "unknown eos %r; known: %s, or a Tillotson material (%s)"
                % (eos, ", ".join(EOS_PARAMS), ", ".join(TILLOTSON_MATERIALS)))
        names = EOS_PARAMS[key]
        unknown = set(params) - set(names)
        missing = [n for n in names if n not in params]
        if unknown or missing:
            raise _err.DisphValueError(
                _err.ERR_INVALID_ARG, "eos %s takes %s (unknown: %s, missing: %s)"
                % (key, ", ".join(names), ", ".join(sorted(unknown)) or "-", ", ".join(missing) or "-"))
        vals = []
        for n in names:
            v = params[n]
            if isinstance(v, bool) or not isinstance(v, numbers.Real):
                raise _err.DisphTypeError(_err.ERR_INVALID_ARG,
                                          "eos %s parameter %s needs a number, got %r" % (key, n, v))
            vals.append(float(v))
        buf = ffi.new("double[]", vals)
        rc = lib.disph_ctx_set_material(self._p(), int(material), EOS_IDS[key], buf, len(vals))
        self._check(rc, "set_material(%d, %s)" % (int(material), key))
        self._density_current = False

    def set_material_callback(self, material, fn):
        """Give material id `material` a Python EOS: fn(rho, u) -> (P, cs) or
        (P, cs, dP_drho, dP_du), numpy arrays of the batch's length.  The
        derivatives are needed by gdisph and disph_eos.  Each density pass
        calls fn once per callback material (cost: one Python call and a few
        array copies per pass, plus what fn itself does)."""
        if not callable(fn):
            raise _err.DisphTypeError(_err.ERR_INVALID_ARG, "fn must be callable")
        errors = []

        @ffi.callback("int(void *, size_t, const double *, const double *, double *, double *, "
                      "double *, double *)")
        def _cb(user, n, rho, u, P, cs, dr, du):
            try:
                r = np.frombuffer(ffi.buffer(rho, 8 * n), dtype=np.float64)
                uu = np.frombuffer(ffi.buffer(u, 8 * n), dtype=np.float64)
                out = fn(r.copy(), uu.copy())
                if len(out) not in (2, 4):
                    raise ValueError("the EOS callback must return (P, cs) or (P, cs, dP_drho, dP_du)")
                dst = [(P, out[0]), (cs, out[1])]
                if dr != ffi.NULL or du != ffi.NULL:
                    if len(out) != 4:
                        raise ValueError("this formulation needs dP_drho and dP_du from the EOS callback")
                    dst += [(dr, out[2]), (du, out[3])]
                for ptr, val in dst:
                    if ptr == ffi.NULL:
                        continue
                    a = np.broadcast_to(np.asarray(val, dtype=np.float64), (n,))
                    np.frombuffer(ffi.buffer(ptr, 8 * n), dtype=np.float64)[:] = a
                return 0
            except Exception as e:  # noqa: BLE001 -- reported through the return code
                errors.append(e)
                return 1

        rc = lib.disph_ctx_set_material_callback(self._p(), int(material), _cb, ffi.NULL)
        self._check(rc, "set_material_callback(%d)" % int(material))
        if not hasattr(self, "_callbacks"):
            self._callbacks = {}
        self._callbacks[int(material)] = (_cb, fn, errors)  # keep the cffi callback alive
        self._density_current = False

    def material(self, material):
        """(eos name, {param: value}) of a material id."""
        eos = ffi.new("int *")
        buf = ffi.new("double[%d]" % int(lib.DISPH_EOS_MAX_PARAMS))
        np_ = ffi.new("int *")
        rc = lib.disph_ctx_get_material(self._p(), int(material), eos, buf, np_)
        if rc:
            raise _err.error_for(rc, "material %d is not defined" % int(material))
        name = cstr(lib.disph_eos_name(eos[0]))
        return name, dict(zip(EOS_PARAMS.get(name, ()), list(buf)[:np_[0]]))

    def eos(self, material, rho, u):
        """(P, cs, dP_drho, dP_du) of a material's EOS at states (rho, u), no floor."""
        r = np.ascontiguousarray(np.atleast_1d(np.asarray(rho, dtype=float)))
        uu = np.ascontiguousarray(np.broadcast_to(np.asarray(u, dtype=float), r.shape)).copy()
        outs = [np.empty_like(r) for _ in range(4)]
        rc = lib.disph_eos_eval(self._p(), int(material), r.size, _cdouble(r), _cdouble(uu),
                                *[ffi.from_buffer("double[]", o, require_writable=True) for o in outs])
        self._check(rc, "eos(%d)" % int(material))
        return tuple(outs)

    def _set_i32(self, name, a):
        fid = FIELD_IDS[name]
        rc = lib.disph_set_field_i32(self._p(), fid, self._n, ffi.cast("const int32_t *", ffi.from_buffer(a)))
        self._check(rc, "set_field_i32(%s)" % name)

    def set_flags(self, flags):
        """Per-particle int32 flags; bit DISPH_FLAG_FIXED (1) marks a wall particle
        that neither moves nor changes u.  Booleans are taken as FIXED."""
        self._need_particles()
        a = _as_flags(flags, self._n)
        fid = FIELD_IDS["flags"]
        rc = lib.disph_set_field_i32(self._p(), fid, self._n, ffi.cast("const int32_t *", ffi.from_buffer(a)))
        self._check(rc, "set_field_i32(flags)")
        self._flags = a.copy()
        self._density_current = False

    def set_active(self, idx=None):
        """Restrict computation to the listed particle indices (None/empty = all)."""
        self._need_particles()
        if idx is None or len(idx) == 0:
            self._check(lib.disph_set_active(self._p(), 0, ffi.NULL), "set_active(all)")
            self._active = None
        else:
            a = np.asarray(idx)
            if a.dtype.kind not in "iu" or a.ndim != 1:
                raise _err.DisphTypeError(_err.ERR_INVALID_ARG, "idx must be a 1-d integer array")
            if a.min() < 0 or a.max() >= self._n:
                raise _err.DisphValueError(
                    _err.ERR_INVALID_ARG, "active index out of range [0, %d)" % self._n)
            a = np.ascontiguousarray(a, dtype=np.uintp)
            rc = lib.disph_set_active(self._p(), a.size, ffi.cast("const size_t *", ffi.from_buffer(a)))
            self._check(rc, "set_active")
            self._active = a.astype(np.int64)
        self._density_current = False

    def _need_particles(self):
        if self._n == 0:
            raise _err.DisphStateError(_err.ERR_STATE, "no particles: call set_particles() first")

    # -- compute ------------------------------------------------------------
    def compute_density(self):
        """Run the density pass (solve h; rho, q, P, c_s, grad-h, ...)."""
        self._need_particles()
        self._check(lib.disph_compute_density(self._p()), "compute_density")
        self._density_current = True

    def compute_forces(self):
        """Run the force pass (needs a current density pass)."""
        self._need_particles()
        self._check(lib.disph_compute_forces(self._p()), "compute_forces")

    def density(self):
        """Density pass; returns {field: new array} for h, rho, q, p, cs, gradh,
        nngb (and balsara, divv, curlv where the library provides them)."""
        self.compute_density()
        out = {}
        for name in DENSITY_FIELDS:
            if name not in FIELD_IDS:
                continue
            try:
                out[name] = self.get(name)
            except _err.DisphStateError:
                pass  # not produced with these parameters
        return out

    def forces(self):
        """(acc (n,3), dudt (n,)) -- runs the density pass first if needed."""
        if not self._density_current:
            self.compute_density()
        self.compute_forces()
        return self.get("acc"), self.get("dudt")

    def get(self, field):
        """A new array holding one field ('pos', 'rho', 'acc', ...; see
        disph.FIELD_NAMES).  With an active list, inactive entries are NaN."""
        fid = field_id(field)
        self._need_particles()
        if fid == FIELD_IDS.get("flags"):
            return self._flags.copy()
        if fid == FIELD_IDS.get("material"):
            out = np.zeros(self._n, dtype=np.int32)
            self._check(lib.disph_get_field_i32(self._p(), fid, self._n,
                                                ffi.cast("int32_t *", ffi.from_buffer(out, require_writable=True))),
                        "get_field_i32(material)")
            return out
        ncomp = FIELD_COMPONENTS[fid]
        out = np.full((self._n, 3) if ncomp == 3 else self._n, np.nan)
        buf = ffi.from_buffer("double[]", out, require_writable=True)
        self._check(lib.disph_get_field(self._p(), fid, self._n, buf), "get_field(%s)" % FIELD_NAMES[fid])
        return out

    def particles(self):
        """{'pos', 'vel', 'mass', 'u', 'h', 'flags'}: the current state."""
        d = {name: self.get(name) for name in INPUT_FIELDS}
        d["flags"] = self._flags.copy()
        return d

    def step(self, dt_max):
        """One KDK leapfrog step with the global time step
        min(dt_max, Courant, force, energy limits); returns the dt taken."""
        self._need_particles()
        dt_max = float(dt_max)
        if not (dt_max > 0 and np.isfinite(dt_max)):
            raise _err.DisphValueError(_err.ERR_INVALID_ARG, "dt_max = %r must be finite and > 0" % dt_max)
        dt = ffi.new("double *")
        self._check(lib.disph_step(self._p(), dt_max, dt), "step")
        self._density_current = True  # the step ends with a density + force pass
        return dt[0]

    def stat(self, name):
        """One run statistic by name ('time', 'steps', 'ekin', ...)."""
        key = str(name).lower()
        if key not in STAT_IDS:
            raise _err.DisphValueError(
                _err.ERR_INVALID_ARG, "unknown statistic %r; known: %s" % (name, ", ".join(STAT_IDS)))
        out = ffi.new("double *")
        self._check(lib.disph_get_stat(self._p(), STAT_IDS[key], out), "get_stat(%s)" % key)
        return out[0]

    def stats(self):
        """{name: value} of every run statistic (time, steps, ekin, etherm, ...)."""
        return {name: self.stat(name) for name in STAT_IDS}
