"""Build hooks: compile libdisph into the package and copy its header.

``pip install ./python`` (and ``pip wheel``, ``python -m build``) compiles every
``libdisph/src/*/*.c`` with the C compiler into ``disph/libdisph.so`` inside the
built package, next to a copy of ``disph.h`` (the cffi cdef is extracted from
that header at import time).  ``pip install -e python`` compiles the same
library into the source tree, ``python/disph/libdisph.so``, and reads the
header in-tree.  No make, no cmake: only a C99 compiler.

The C sources are looked up, first match wins, in

1. ``$DISPH_SOURCE_DIR`` (a directory holding ``include/disph.h`` and ``src/<layer>/*.c``),
2. ``./libdisph`` next to this file (an sdist: ``sdist`` copies the sources there),
3. ``../libdisph`` (this file's place in the git checkout).

Environment knobs: ``CC`` (compiler, default ``cc``), ``DISPH_OPENMP`` (``1``
requires OpenMP, ``0`` builds without it; unset: use ``-fopenmp`` if a tiny
OpenMP program compiles and links with it), ``DISPH_CFLAGS`` (extra flags
appended, e.g. ``-march=native``), ``DISPH_BUILD_JOBS`` (parallel compiles,
default: the number of CPUs).
"""
import concurrent.futures
import glob
import os
import re
import shlex
import shutil
import subprocess
import sys
import sysconfig
import tempfile

from setuptools import Command, setup
from setuptools.command.build import build as _build
from setuptools.command.build_py import build_py as _build_py
from setuptools.command.sdist import sdist as _sdist
from setuptools.dist import Distribution

try:  # setuptools >= 70.1 ships bdist_wheel; older ones take it from wheel
    from setuptools.command.bdist_wheel import bdist_wheel as _bdist_wheel
except ImportError:  # pragma: no cover
    from wheel.bdist_wheel import bdist_wheel as _bdist_wheel

HERE = os.path.dirname(os.path.abspath(__file__))
LIB_NAME = "libdisph.so"

# The Makefile's flags (-std=c99 -O3 ... -ffp-contract=off, never -ffast-math),
# without -g and the warnings: results must not depend on the install route.
CFLAGS = ["-std=c99", "-O3", "-fPIC", "-fvisibility=hidden", "-ffp-contract=off",
          "-fno-fast-math", "-D_POSIX_C_SOURCE=200809L"]

OPENMP_PROBE = r"""
#include <omp.h>
int main(void) {
  int n = 0;
#pragma omp parallel reduction(+ : n)
  n += 1;
  return n > 0 && omp_get_max_threads() > 0 ? 0 : 1;
}
"""


def libdisph_root():
    """The directory holding include/disph.h and src/*/*.c, or None."""
    cands = [os.environ.get("DISPH_SOURCE_DIR"), os.path.join(HERE, "libdisph"),
             os.path.join(HERE, os.pardir, "libdisph")]
    for cand in cands:
        if cand and os.path.isfile(os.path.join(cand, "include", "disph.h")) \
                and glob.glob(os.path.join(cand, "src", "*", "*.c")):
            return os.path.normpath(os.path.abspath(cand))
    return None


def _require_root():
    root = libdisph_root()
    if root is None:
        raise SystemExit(
            "disph: cannot find the libdisph C sources (include/disph.h, src/*/*.c). "
            "Install from the git checkout (`pip install ./python` from the repository root, "
            "pip >= 21.3: older pip copies python/ alone to a temporary directory) or from an "
            "sdist made by `python -m build --sdist python`, or set DISPH_SOURCE_DIR.")
    return root


def _compiler():
    cc = os.environ.get("CC")
    if cc:
        return shlex.split(cc)
    for name in ("cc", "gcc", "clang"):
        if shutil.which(name):
            return [name]
    cfg = sysconfig.get_config_var("CC")
    if cfg:
        return shlex.split(cfg)
    raise SystemExit("disph: no C compiler found (tried $CC, cc, gcc, clang); install one, "
                     "e.g. `apt-get install build-essential`")


def _run(cmd, cwd=None):
    r = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       universal_newlines=True)
    return r.returncode, r.stdout


def openmp_flags(cc):
    """['-fopenmp'] if the compiler builds and links an OpenMP program with it."""
    want = os.environ.get("DISPH_OPENMP", "").strip()
    if want == "0":
        return []
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "omp_probe.c")
        with open(src, "w") as f:
            f.write(OPENMP_PROBE)
        rc, out = _run(cc + ["-fopenmp", src, "-o", os.path.join(tmp, "omp_probe")])
    if rc == 0:
        return ["-fopenmp"]
    if want == "1":
        raise SystemExit("disph: DISPH_OPENMP=1 but %s cannot build an OpenMP program:\n%s"
                         % (" ".join(cc), out))
    sys.stderr.write("disph: %s has no usable OpenMP; building libdisph single-threaded\n"
                     % " ".join(cc))
    return []


def _git_hash(root):
    stamp = os.path.join(root, "GIT_HASH")  # written into an sdist by sdist below
    if os.path.isfile(stamp):
        with open(stamp) as f:
            return f.read().strip() or "unknown"
    try:
        rc, out = _run(["git", "rev-parse", "--short", "HEAD"], cwd=root)
    except OSError:
        return "unknown"
    out = out.strip()
    return out if rc == 0 and out and " " not in out else "unknown"


def compile_libdisph(root, out_path, build_temp):
    """Compile root/src/*/*.c (one folder per layer) into the shared library out_path."""
    cc = _compiler()
    omp = openmp_flags(cc)
    extra = shlex.split(os.environ.get("DISPH_CFLAGS", ""))
    sources = sorted(glob.glob(os.path.join(root, "src", "*", "*.c")))
    flags = CFLAGS + omp + extra
    defs = ['-DDISPH_BUILD_FLAGS="%s (pip)"' % " ".join(["-O3"] + omp + extra),
            '-DDISPH_GIT_HASH="%s"' % _git_hash(root)]
    incs = ["-I" + os.path.join(root, "include"), "-I" + os.path.join(root, "src")]
    obj_dir = os.path.join(build_temp, "libdisph")
    os.makedirs(obj_dir, exist_ok=True)
    os.makedirs(os.path.dirname(out_path), exist_ok=True)

    def compile_one(src):
        obj = os.path.join(obj_dir, os.path.splitext(os.path.basename(src))[0] + ".o")
        cmd = cc + flags + defs + incs + ["-c", src, "-o", obj]
        rc, out = _run(cmd)
        return src, obj, cmd, rc, out

    jobs = int(os.environ.get("DISPH_BUILD_JOBS", "0") or 0) or os.cpu_count() or 1
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as ex:
        results = list(ex.map(compile_one, sources))
    for src, obj, cmd, rc, out in results:
        print(" ".join(shlex.quote(c) for c in cmd))
        if out:
            print(out)
        if rc:
            raise SystemExit("disph: compiling %s failed (exit %d):\n%s" % (src, rc, out))
    link = cc + ["-shared"] + omp + extra
    if sys.platform.startswith("linux"):
        link += ["-Wl,-soname,libdisph.so.%d" % _abi_version(root)]
    tmp_out = out_path + ".tmp"
    cmd = link + ["-o", tmp_out] + [r[1] for r in results] + ["-lm"]
    print(" ".join(shlex.quote(c) for c in cmd))
    rc, out = _run(cmd)
    if rc:
        raise SystemExit("disph: linking %s failed (exit %d):\n%s" % (out_path, rc, out))
    os.replace(tmp_out, out_path)  # never leave a half-written library behind


def header_version(root=None):
    """The package version, "MAJOR.MINOR.PATCH" of the DISPH_VERSION_* macros
    of disph.h (pyproject.toml declares the version dynamic): written once."""
    root = root or _require_root()
    parts = {}
    with open(os.path.join(root, "include", "disph.h")) as f:
        for line in f:
            m = re.match(r"#define DISPH_VERSION_(MAJOR|MINOR|PATCH)\s+(\d+)\b", line)
            if m:
                parts[m.group(1)] = int(m.group(2))
    if len(parts) != 3:
        raise SystemExit("disph: %s/include/disph.h has no DISPH_VERSION_MAJOR/MINOR/PATCH"
                         % root)
    return "%d.%d.%d" % (parts["MAJOR"], parts["MINOR"], parts["PATCH"])


def _abi_version(root):
    with open(os.path.join(root, "include", "disph.h")) as f:
        for line in f:
            if line.startswith("#define DISPH_ABI_VERSION "):
                return int(line.split()[2])
    return 1


class build_libdisph(Command):
    """Compile libdisph/src/*/*.c into disph/libdisph.so."""

    description = "compile the libdisph C sources into the disph package"
    user_options = []

    def initialize_options(self):
        self.build_lib = None
        self.build_temp = None
        self.editable_mode = False  # set by setuptools' editable_wheel

    def finalize_options(self):
        self.set_undefined_options("build", ("build_lib", "build_lib"),
                                   ("build_temp", "build_temp"))

    def _out_path(self):
        base = os.path.join(HERE, "disph") if self.editable_mode else \
            os.path.join(self.build_lib, "disph")
        return os.path.join(base, LIB_NAME)

    def run(self):
        compile_libdisph(_require_root(), self._out_path(), self.build_temp)

    def get_outputs(self):
        return [self._out_path()]

    def get_output_mapping(self):
        return {}


class build(_build):
    # after build_py, so that nothing build_py copies can replace the library
    sub_commands = _build.sub_commands + [("build_libdisph", None)]


class build_py(_build_py):
    """Also copy disph.h into the package (not for editable installs, which
    read the header in-tree)."""

    def run(self):
        super().run()
        if not self.editable_mode:
            dest = os.path.join(self.build_lib, "disph", "disph.h")
            os.makedirs(os.path.dirname(dest), exist_ok=True)
            shutil.copyfile(os.path.join(_require_root(), "include", "disph.h"), dest)


class sdist(_sdist):
    """Carry the C sources: an sdist has no ../libdisph."""

    def make_release_tree(self, base_dir, files):
        super().make_release_tree(base_dir, files)
        root = _require_root()
        for sub, pattern in (("include", "*.h"), ("src", os.path.join("*", "*.[ch]"))):
            for path in sorted(glob.glob(os.path.join(root, sub, pattern))):
                dest = os.path.join(base_dir, "libdisph", os.path.relpath(os.path.dirname(path), root))
                os.makedirs(dest, exist_ok=True)
                shutil.copy2(path, dest)
        with open(os.path.join(base_dir, "libdisph", "GIT_HASH"), "w") as f:
            f.write(_git_hash(root) + "\n")


class BinaryDistribution(Distribution):
    """The package holds a shared library: build into build/lib.<platform>,
    install to platlib, and make a platform wheel."""

    def has_ext_modules(self):
        return True


class bdist_wheel(_bdist_wheel):
    """A platform wheel that fits any Python 3: the library is loaded through
    cffi's ABI mode, it does not use Python's C API."""

    def get_tag(self):
        _, _, plat = super().get_tag()
        return "py3", "none", plat


setup(version=header_version(), distclass=BinaryDistribution,
      cmdclass={"build": build, "build_libdisph": build_libdisph, "build_py": build_py,
                "sdist": sdist, "bdist_wheel": bdist_wheel})
