"""Exceptions raised by the disph wrapper (STYLE item 18).

Every error carries the libdisph status code in ``.code`` (the values of
``enum disph_status``, pinned in disph.h).  Errors found by the Python-side
validation use the code the C library would have returned
(``DISPH_ERR_INVALID_ARG`` for bad arrays, ``DISPH_ERR_PARAM`` for bad
parameters).
"""
from __future__ import annotations

# Mirrors of enum disph_status (pinned values; checked against the cdef in
# the tests so that they cannot drift).
OK = 0
ERR_INVALID_ARG = 1
ERR_NOMEM = 2
ERR_NOT_CONVERGED = 3
ERR_STATE = 4
ERR_PARAM = 5
ERR_UNSUPPORTED = 6
ERR_NONPHYSICAL = 7


class DisphError(Exception):
    """A libdisph call failed.  ``code`` is the C status, ``message`` the text."""

    def __init__(self, code, message):
        self.code = int(code)
        self.message = str(message)
        super().__init__(self.code, self.message)

    def __str__(self):
        return "%s [%s]" % (self.message, _code_name(self.code))

    def __reduce__(self):
        return (type(self), (self.code, self.message))


class DisphValueError(DisphError, ValueError):
    """Invalid argument or parameter (DISPH_ERR_INVALID_ARG, DISPH_ERR_PARAM)."""


class DisphTypeError(DisphError, TypeError):
    """An array of a dtype that cannot be converted to float64 (e.g. complex)."""


class DisphMemoryError(DisphError, MemoryError):
    """DISPH_ERR_NOMEM."""


class DisphStateError(DisphError, RuntimeError):
    """DISPH_ERR_STATE: call order (e.g. forces before density)."""


class DisphConvergenceError(DisphError, RuntimeError):
    """DISPH_ERR_NOT_CONVERGED: the smoothing-length iteration failed."""


class DisphUnsupportedError(DisphError, NotImplementedError):
    """DISPH_ERR_UNSUPPORTED."""


class DisphNonPhysicalError(DisphError, ArithmeticError):
    """DISPH_ERR_NONPHYSICAL: the evolution produced u <= 0, NaN, ..."""


_BY_CODE = {
    ERR_INVALID_ARG: DisphValueError,
    ERR_PARAM: DisphValueError,
    ERR_NOMEM: DisphMemoryError,
    ERR_NOT_CONVERGED: DisphConvergenceError,
    ERR_STATE: DisphStateError,
    ERR_UNSUPPORTED: DisphUnsupportedError,
    ERR_NONPHYSICAL: DisphNonPhysicalError,
}

_NAMES = {
    OK: "DISPH_OK",
    ERR_INVALID_ARG: "DISPH_ERR_INVALID_ARG",
    ERR_NOMEM: "DISPH_ERR_NOMEM",
    ERR_NOT_CONVERGED: "DISPH_ERR_NOT_CONVERGED",
    ERR_STATE: "DISPH_ERR_STATE",
    ERR_PARAM: "DISPH_ERR_PARAM",
    ERR_UNSUPPORTED: "DISPH_ERR_UNSUPPORTED",
    ERR_NONPHYSICAL: "DISPH_ERR_NONPHYSICAL",
}


def _code_name(code):
    return _NAMES.get(code, "status %d" % code)


def error_for(code, message):
    """The exception instance for a status code."""
    return _BY_CODE.get(int(code), DisphError)(code, message)
