"""Validation of the particle arrays given to a :class:`~disph.core.Context`.

dtype float64 (integer and lower-precision float arrays are converted with a
copy, anything else is a :class:`~disph.errors.DisphTypeError`), shape
``(n, 3)`` for vectors (also ``(n, dim)`` in 1D/2D, padded with zeros) and
``(n,)`` for scalars (a Python scalar broadcasts where allowed),
C-contiguous, finite, and positive where the header requires it.
"""
from __future__ import annotations

import numpy as np

from . import errors as _err
from ._ffi import ffi
from .tables import FLAG_FIXED

# ---------------------------------------------------------------------------
# Array validation
# ---------------------------------------------------------------------------


def _first_bad(a, mask):
    idx = np.argwhere(mask)[0]
    return tuple(int(i) for i in idx)


def as_double_array(name, a, n=None, vector=False, dim=3, positive=False, allow_scalar=False):
    """Validate/convert one particle array; returns a float64 C-contiguous
    array that is either the caller's own (untouched) or a private copy.

    Raises DisphTypeError (dtype) or DisphValueError (shape, contiguity,
    non-finite or non-positive values), naming the field and particle index.
    """
    if a is None:
        raise _err.DisphValueError(_err.ERR_INVALID_ARG, "%s is required (got None)" % name)
    if np.isscalar(a) or (isinstance(a, np.ndarray) and a.ndim == 0):
        if not allow_scalar or n is None:
            raise _err.DisphValueError(
                _err.ERR_INVALID_ARG, "%s must be an array of shape %s, got a scalar"
                % (name, "(n, 3)" if vector else "(n,)"))
        arr = np.asarray(a)
        _check_dtype(name, arr)
        arr = np.full(n, float(arr), dtype=np.float64)
    else:
        if not isinstance(a, np.ndarray):
            try:
                a = np.asarray(a)
            except Exception as e:  # ragged lists etc.
                raise _err.DisphValueError(_err.ERR_INVALID_ARG, "%s: not an array (%s)" % (name, e))
        _check_dtype(name, a)
        if not a.flags.c_contiguous:
            raise _err.DisphValueError(
                _err.ERR_INVALID_ARG,
                "%s is not C-contiguous (a strided view such as a slice or transpose); "
                "pass np.ascontiguousarray(%s)" % (name, name))
        arr = a
        if vector:
            if arr.ndim != 2 or arr.shape[1] not in (3, dim):
                want = "(n, 3)" if dim == 3 else "(n, 3) or (n, %d)" % dim
                raise _err.DisphValueError(
                    _err.ERR_INVALID_ARG, "%s must have shape %s, got %s" % (name, want, arr.shape))
        else:
            if arr.ndim != 1:
                raise _err.DisphValueError(
                    _err.ERR_INVALID_ARG, "%s must have shape (n,), got %s" % (name, arr.shape))
        if n is not None and arr.shape[0] != n:
            raise _err.DisphValueError(
                _err.ERR_INVALID_ARG,
                "%s has %d rows, expected n = %d (the length of pos)" % (name, arr.shape[0], n))
        if arr.dtype != np.float64:
            arr = arr.astype(np.float64)  # a copy: the caller's array is left alone
        if vector and arr.shape[1] != 3:
            full = np.zeros((arr.shape[0], 3))
            full[:, : arr.shape[1]] = arr
            arr = full
    if arr.shape[0] == 0:
        raise _err.DisphValueError(_err.ERR_INVALID_ARG, "%s is empty (n = 0)" % name)
    finite = np.isfinite(arr)
    if not finite.all():
        idx = _first_bad(arr, ~finite)
        val = arr[idx]
        if vector:
            raise _err.DisphValueError(
                _err.ERR_INVALID_ARG,
                "%s[%d] is %s (component %s)" % (name, idx[0], _fmt(val), "xyz"[idx[1]]))
        raise _err.DisphValueError(_err.ERR_INVALID_ARG, "%s[%d] is %s" % (name, idx[0], _fmt(val)))
    if positive:
        bad = ~(arr > 0)
        if bad.any():
            i = _first_bad(arr, bad)[0]
            raise _err.DisphValueError(
                _err.ERR_INVALID_ARG, "%s[%d] = %r must be > 0" % (name, i, float(arr[i])))
    return arr


def _fmt(v):
    if np.isnan(v):
        return "nan"
    return "inf" if v > 0 else "-inf"


def _check_dtype(name, a):
    k = a.dtype.kind
    if k == "f" or k in "iu":
        return
    raise _err.DisphTypeError(
        _err.ERR_INVALID_ARG,
        "%s has dtype %s; a real floating-point or integer array is required (float64 is used)"
        % (name, a.dtype))


def _as_flags(flags, n):
    a = np.asarray(flags)
    if a.dtype.kind == "b":
        a = a.astype(np.int32) * FLAG_FIXED
    if a.dtype.kind not in "iu":
        raise _err.DisphTypeError(
            _err.ERR_INVALID_ARG, "flags must be an integer array (int32 bit field), got %s" % a.dtype)
    if a.ndim != 1 or a.shape[0] != n:
        raise _err.DisphValueError(
            _err.ERR_INVALID_ARG, "flags must have shape (%d,), got %s" % (n, a.shape))
    if not a.flags.c_contiguous:
        raise _err.DisphValueError(
            _err.ERR_INVALID_ARG, "flags is not C-contiguous; pass np.ascontiguousarray(flags)")
    if a.dtype != np.int32:
        if a.size and (a.min() < np.iinfo(np.int32).min or a.max() > np.iinfo(np.int32).max):
            raise _err.DisphValueError(_err.ERR_INVALID_ARG, "flags do not fit in int32")
        a = a.astype(np.int32)
    return a


def _cdouble(a):
    """const double * for an input array (no copy; C never writes it)."""
    return ffi.cast("const double *", ffi.from_buffer(a))
