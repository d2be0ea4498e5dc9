"""Loading libdisph through cffi in ABI mode.

The C declarations come from the one public header, ``disph.h``: the text
between ``/* DISPH_CDEF_BEGIN */`` and ``/* DISPH_CDEF_END */`` with the
``DISPH_API`` markers stripped (STYLE item 15).  The header is looked up as

1. ``$DISPH_HEADER`` if set,
2. ``disph.h`` inside the package (copied there by ``setup.py`` for a regular
   ``pip install``, next to the library it built),
3. the in-tree header ``../../libdisph/include/disph.h`` relative to this file
   (editable install / source checkout).

The shared library is looked up as (STYLE item 16)

1. ``$DISPH_LIBRARY`` (a path to the .so; an error if it cannot be loaded),
2. ``libdisph.so`` inside the package directory (compiled there by
   ``pip install ./python``; by ``pip install -e python`` into
   ``python/disph/`` of the checkout),
3. the in-tree build of ``make``, ``../../build/libdisph.so``,
4. the system linker path (``ctypes.util.find_library("disph")``,
   ``libdisph.so.<ABI>``, e.g. after ``make install``).

At import the ABI version reported by the loaded library must equal
``EXPECTED_ABI`` or :class:`ImportError` is raised; a different
major.minor.patch only warns.

The header is the one source of the version: ``HEADER_VERSION``
("MAJOR.MINOR.PATCH" of its DISPH_VERSION_* macros) is ``disph.__version__``,
and ``python/setup.py`` reads the same macros for the package metadata.
"""
from __future__ import annotations

import ctypes.util
import glob
import os
import re
import warnings

import cffi

EXPECTED_ABI = 1

_PKG_DIR = os.path.dirname(os.path.abspath(__file__))
_TREE_ROOT = os.path.normpath(os.path.join(_PKG_DIR, os.pardir, os.pardir))

CDEF_BEGIN = "/* DISPH_CDEF_BEGIN */"
CDEF_END = "/* DISPH_CDEF_END */"


def header_candidates():
    """Paths tried for disph.h, in order."""
    out = []
    env = os.environ.get("DISPH_HEADER")
    if env:
        out.append(env)
    out.append(os.path.join(_PKG_DIR, "disph.h"))
    out.append(os.path.join(_TREE_ROOT, "libdisph", "include", "disph.h"))
    return out


def find_header():
    for path in header_candidates():
        if os.path.isfile(path):
            return path
    raise ImportError(
        "disph: cannot find disph.h (tried %s); set DISPH_HEADER" % ", ".join(header_candidates())
    )


def extract_cdef(text):
    """The cdef-safe region of the header text, DISPH_API removed."""
    try:
        start = text.index(CDEF_BEGIN) + len(CDEF_BEGIN)
        end = text.index(CDEF_END, start)
    except ValueError:
        raise ImportError("disph.h has no DISPH_CDEF_BEGIN/END region") from None
    region = text[start:end]
    region = re.sub(r"\bDISPH_API\b", "", region)
    return region


def header_macro(text, name):
    m = re.search(r"^#define\s+%s\s+(\d+)" % re.escape(name), text, re.M)
    return int(m.group(1)) if m else None


def cdef_function_names(cdef):
    """Names of the functions declared in the cdef text."""
    body = re.sub(r"/\*.*?\*/", " ", cdef, flags=re.S)
    return sorted(set(re.findall(r"\b(disph_[a-z0-9_]+)\s*\(", body)))


def library_candidates():
    """Paths (or linker names) tried for the shared library, in order."""
    out = []
    env = os.environ.get("DISPH_LIBRARY")
    if env:
        out.append(env)
    bundled = os.path.join(_PKG_DIR, "libdisph.so")
    out.append(bundled)
    out.extend(p for p in sorted(glob.glob(bundled + ".*")) if not p.endswith(".tmp"))
    if os.path.isdir(os.path.join(_TREE_ROOT, "libdisph", "src")):  # a source checkout
        out.append(os.path.join(_TREE_ROOT, "build", "libdisph.so"))
    found = ctypes.util.find_library("disph")
    if found:
        out.append(found)
    out.append("libdisph.so.%d" % EXPECTED_ABI)
    return out


LOAD_HINT = """\
How libdisph gets there, by install route:
  pip install ./python (or a wheel / sdist): the build compiles libdisph into the
    installed package as disph/libdisph.so.  It is missing, so that build did not run or
    failed: reinstall with `pip install --force-reinstall --no-deps -v ./python` and read
    the compiler output (it needs a C99 compiler: `cc`, or set CC).
  pip install -e python: the editable build compiles python/disph/libdisph.so in the
    checkout; re-run `pip install -e python` (also after changing the C sources).
  make: `make lib` in the checkout writes build/libdisph.so, which a checkout finds by
    itself; elsewhere set DISPH_LIBRARY=/path/to/build/libdisph.so.
  make install: libdisph.so.%d must be on the linker path (ldconfig, LD_LIBRARY_PATH).""" % EXPECTED_ABI


def _stale_bundled_library(lib_path):
    """For an editable install: the in-tree C sources newer than the library
    compiled into the package directory (a list of paths, usually empty)."""
    if os.path.dirname(os.path.abspath(lib_path)) != _PKG_DIR:
        return []
    src = os.path.join(_TREE_ROOT, "libdisph")
    if not os.path.isdir(os.path.join(src, "src")):
        return []
    t = os.path.getmtime(lib_path)
    paths = glob.glob(os.path.join(src, "src", "*", "*.[ch]")) + glob.glob(
        os.path.join(src, "include", "*.h"))
    return sorted(p for p in paths if os.path.getmtime(p) > t)


def _load():
    header_path = find_header()
    with open(header_path, "r", encoding="utf-8") as f:
        text = f.read()
    header_abi = header_macro(text, "DISPH_ABI_VERSION")
    if header_abi != EXPECTED_ABI:
        raise ImportError(
            "disph: header %s declares ABI %s, this wrapper is written for ABI %d"
            % (header_path, header_abi, EXPECTED_ABI)
        )
    cdef = extract_cdef(text)
    ffi = cffi.FFI()
    ffi.cdef(cdef)
    env = os.environ.get("DISPH_LIBRARY")
    errors = []
    lib = None
    lib_path = None
    for cand in library_candidates():
        if os.sep in cand and not os.path.exists(cand):
            errors.append("%s: no such file" % cand)
            if cand == env:
                raise ImportError("disph: DISPH_LIBRARY=%s does not exist" % env)
            continue
        try:
            lib = ffi.dlopen(cand)
            lib_path = cand
            break
        except OSError as e:  # not found / wrong architecture
            errors.append("%s: %s" % (cand, e))
            if cand == env:
                raise ImportError("disph: cannot load DISPH_LIBRARY=%s: %s" % (env, e)) from None
    if lib is None:
        raise ImportError("disph: cannot find libdisph. Tried:\n  " + "\n  ".join(errors)
                          + "\n" + LOAD_HINT)
    stale = _stale_bundled_library(lib_path)
    if stale:
        warnings.warn(
            "disph: %s is older than %s%s: re-run `pip install -e python` (or `make lib` "
            "and set DISPH_LIBRARY=build/libdisph.so)"
            % (lib_path, os.path.relpath(stale[0], _TREE_ROOT),
               " and %d more sources" % (len(stale) - 1) if len(stale) > 1 else ""),
            RuntimeWarning, stacklevel=3)
    abi = lib.disph_abi_version()
    if abi != EXPECTED_ABI:
        raise ImportError(
            "disph: %s has ABI version %d, this wrapper needs %d" % (lib_path, abi, EXPECTED_ABI)
        )
    vnum = header_macro(text, "DISPH_VERSION_NUMBER")
    hv = tuple(header_macro(text, "DISPH_VERSION_" + p) for p in ("MAJOR", "MINOR", "PATCH"))
    header_version = hv[0] * 10000 + hv[1] * 100 + hv[2] if None not in hv else vnum
    if header_version is not None and lib.disph_version_number() != header_version:
        warnings.warn(
            "disph: library %s is version %s, header %s is %d.%d.%d"
            % (lib_path, ffi.string(lib.disph_version_string()).decode(), header_path, *hv),
            RuntimeWarning,
            stacklevel=3,
        )
    return ffi, lib, cdef, header_path, lib_path, "%d.%d.%d" % hv if None not in hv else None


ffi, lib, CDEF, HEADER_PATH, LIBRARY_PATH, HEADER_VERSION = _load()
CDEF_FUNCTIONS = cdef_function_names(CDEF)


def enum_values(enum_name):
    """{value: 'DISPH_...'} for a C enum of the cdef (e.g. 'disph_param')."""
    return dict(ffi.typeof("enum %s" % enum_name).elements)


def cstr(p):
    """A C string as a Python str ('' for NULL)."""
    if p == ffi.NULL:
        return None
    return ffi.string(p).decode("utf-8", "replace")
