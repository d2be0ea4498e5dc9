#!/bin/sh
# The pip route, as a user takes it: a fresh venv, `pip install ./python`
# (no make), then the command line.  Checks that
#   - the build compiled libdisph into the installed package and `import disph`
#     loads that copy (not the checkout's build/libdisph.so, not DISPH_LIBRARY),
#   - its version is the header's (the one version source) and every subpackage
#     and data file shipped,
#   - the core install pulls no h5py/matplotlib and `disph run` without h5py
#     stops with an error naming disph[io],
#   - with h5py, `python -m disph run sod1d` writes its snapshots,
#   - the pip-built library gives bitwise the same run as make's
#     build/libdisph.so (when that exists: `make lib` first).
# Usage: sh tests/pip_install.sh [VENV_DIR]   (default: a new temporary dir)
set -eu
cd "$(dirname "$0")/.."
SRC=$(pwd)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/disph-pip.XXXXXX")
V=${1:-$WORK/venv}
# libgomp's default waiting makes 2-thread runs crawl on a shared machine (see
# python/README.md); this script's runs choose passive waiting.
OMP_WAIT_POLICY=PASSIVE
export OMP_WAIT_POLICY
unset DISPH_LIBRARY DISPH_HEADER || true

t0=$(date +%s)
python3 -m venv "$V"
"$V/bin/python" -m pip install -q ./python
t1=$(date +%s)
echo "pip install ./python: $((t1 - t0)) s (venv, dependencies, C compile)"

cd "$WORK"  # away from the checkout
"$V/bin/python" - "$SRC" <<'EOF'
import os, sys
src = os.path.realpath(sys.argv[1])
import disph
pkg = os.path.dirname(os.path.realpath(disph.__file__))
assert not pkg.startswith(src + os.sep), "disph imported from the checkout: %s" % pkg
assert os.path.realpath(disph.LIBRARY_PATH) == os.path.join(pkg, "libdisph.so"), disph.LIBRARY_PATH
assert os.path.realpath(disph.HEADER_PATH) == os.path.join(pkg, "disph.h"), disph.HEADER_PATH
# one version source (disph.h): the metadata, disph.__version__ and the library agree
from importlib.metadata import version
assert version("disph") == disph.__version__ == disph.version_string(), (
    version("disph"), disph.__version__, disph.version_string())
# every subpackage and the package data shipped
import disph.exact, disph.analysis, disph.report, disph.scenes.costs
assert os.path.isfile(disph.scenes.costs.PATH), disph.scenes.costs.PATH
extra = [m for m in ("h5py", "matplotlib") if m in sys.modules]
assert not extra, "import disph imported %s" % extra
for m in ("h5py", "matplotlib"):
    try:
        __import__(m)
    except ImportError:
        pass
    else:
        raise AssertionError("the core install brought %s" % m)
print("bundled library:", disph.LIBRARY_PATH)
print(disph.build_info())
EOF

if "$V/bin/python" -m disph run sod1d --out "$WORK/o" --no-progress > "$WORK/log" 2>&1; then
  echo "FAIL: disph run without h5py succeeded"; exit 1
fi
grep -q "pip install 'disph\[io\]'" "$WORK/log" || { cat "$WORK/log"; echo "FAIL: no hint naming disph[io]"; exit 1; }
echo "without h5py: disph run stops and names disph[io]"

"$V/bin/python" -m pip install -q h5py  # what disph[io] adds
"$V/bin/python" -m disph run sod1d --out "$WORK/o" --no-progress
test -s "$WORK/o/snapshot_0002.hdf5" && test -s "$WORK/o/conserved.csv"

if [ -e "$SRC/build/libdisph.so" ]; then
  DISPH_LIBRARY="$SRC/build/libdisph.so" "$V/bin/python" -m disph run sod1d --out "$WORK/m" --no-progress > /dev/null
  "$V/bin/python" - "$WORK/o" "$WORK/m" <<'EOF'
import sys
import numpy as np
from disph import snapshot
for a, b in zip(snapshot.snapshot_paths(sys.argv[1]), snapshot.snapshot_paths(sys.argv[2])):
    sa, sb = snapshot.read_snapshot(a), snapshot.read_snapshot(b)
    for k in sa.fields:
        assert np.array_equal(sa[k], sb[k]), (a, k)
print("pip-built and make-built libraries: bitwise equal runs")
EOF
fi
rm -rf "$WORK"
echo "pip route: ok ($(( $(date +%s) - t0 )) s)"
