"""Packaging: what `import disph` pulls in, the errors without the extras,
and where the library is looked for.  The pip route itself (a fresh venv,
`pip install ./python`, the bundled library) is tests/pip_install.sh, run by
.ci/run."""
import os
import subprocess
import sys
import textwrap

import pytest

import disph
from disph import _ffi

OPTIONAL = ("h5py", "matplotlib", "tqdm")


def _python(code, **env_changes):
    env = dict(os.environ)
    env.pop("OMP_WAIT_POLICY", None)
    for k, v in env_changes.items():
        if v is None:
            env.pop(k, None)
        else:
            env[k] = v
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], env=env,
                          capture_output=True, text=True, timeout=120)


def test_import_pulls_in_no_optional_dependency_and_leaves_the_environment():
    r = _python("""
        import os, sys
        import disph, disph.snapshot, disph.analysis.plotting, disph.simulation, disph.cli
        disph.cli.build_parser()
        print(sorted(m for m in %r if m in sys.modules))
        print(os.environ.get("OMP_WAIT_POLICY"))
        """ % (OPTIONAL,))
    assert r.returncode == 0, r.stderr
    assert r.stdout.split("\n")[:2] == ["[]", "None"], r.stdout


@pytest.mark.parametrize("what,code,extra", [
    ("snapshot", "disph.snapshot.read_snapshot('nope.hdf5')", "io"),
    ("gadget", "disph.snapshot.write_gadget('g.hdf5', {}, time=0, dim=3, box=(0, 1))", "io"),
    ("plot", "disph.analysis.plotting._plt()", "plot"),
])
def test_missing_extra_is_an_import_error_naming_it(what, code, extra, tmp_path):
    mod = "matplotlib" if extra == "plot" else "h5py"
    r = _python("""
        import sys
        sys.modules[%r] = None  # as if it were not installed
        import disph, disph.snapshot, disph.analysis.plotting
        %s
        """ % (mod, code))
    assert r.returncode != 0
    last = r.stderr.strip().splitlines()[-1]
    assert last.startswith("ImportError: disph: %s is needed" % mod), r.stderr
    assert "pip install 'disph[%s]'" % extra in last


def test_cli_run_without_h5py_says_which_extra(tmp_path):
    r = _python("""
        import runpy, sys
        sys.modules["h5py"] = None
        sys.argv = ["disph", "run", "sod1d", "--n", "50", "--out", %r, "--no-progress"]
        runpy.run_module("disph", run_name="__main__")
        """ % str(tmp_path / "o"))
    assert r.returncode != 0
    assert "pip install 'disph[io]'" in r.stderr, r.stderr


def test_the_package_library_comes_first_after_the_override(monkeypatch):
    monkeypatch.delenv("DISPH_LIBRARY", raising=False)
    cands = _ffi.library_candidates()
    assert cands[0] == os.path.join(os.path.dirname(_ffi.__file__), "libdisph.so")
    tree = os.path.join(_ffi._TREE_ROOT, "build", "libdisph.so")
    if os.path.isdir(os.path.join(_ffi._TREE_ROOT, "libdisph", "src")):
        assert cands.index(tree) > 0
    else:
        assert tree not in cands
    monkeypatch.setenv("DISPH_LIBRARY", "/x/libdisph.so")
    assert _ffi.library_candidates()[:2] == ["/x/libdisph.so", cands[0]]


def test_load_failure_explains_every_install_route(tmp_path):
    """A copy of the package with no library beside it, outside any checkout:
    the ImportError lists what it tried and what to do for each route."""
    import shutil

    pkg = tmp_path / "site" / "disph"
    pkg.mkdir(parents=True)
    for name in os.listdir(os.path.dirname(disph.__file__)):
        if name.endswith(".py"):
            shutil.copy(os.path.join(os.path.dirname(disph.__file__), name), pkg / name)
    r = _python("import disph", PYTHONPATH=str(tmp_path / "site"), DISPH_LIBRARY=None,
                DISPH_HEADER=disph.HEADER_PATH, LD_LIBRARY_PATH=None)
    assert r.returncode != 0
    err = r.stderr
    assert "ImportError: disph: cannot find libdisph" in err, err
    assert "%s: no such file" % (pkg / "libdisph.so") in err
    for route in ("pip install ./python", "pip install -e python", "make lib", "DISPH_LIBRARY=",
                  "make install"):
        assert route in err, route


def test_an_editable_library_older_than_the_c_sources_is_named(tmp_path, monkeypatch):
    pkg = tmp_path / "python" / "disph"
    src = tmp_path / "libdisph" / "src" / "passes"
    pkg.mkdir(parents=True)
    src.mkdir(parents=True)
    (tmp_path / "libdisph" / "include").mkdir()
    lib = pkg / "libdisph.so"
    lib.write_bytes(b"")
    c = src / "forces.c"
    c.write_text("")
    monkeypatch.setattr(_ffi, "_PKG_DIR", str(pkg))
    monkeypatch.setattr(_ffi, "_TREE_ROOT", str(tmp_path))
    os.utime(lib, (1000, 1000))
    os.utime(c, (2000, 2000))
    assert _ffi._stale_bundled_library(str(lib)) == [str(c)]
    os.utime(lib, (3000, 3000))
    assert _ffi._stale_bundled_library(str(lib)) == []
    # a library outside the package directory (DISPH_LIBRARY, make's build/) is never "stale"
    os.utime(lib, (1000, 1000))
    assert _ffi._stale_bundled_library(str(tmp_path / "build" / "libdisph.so")) == []


def test_the_header_is_the_one_version_source():
    """disph.h's DISPH_VERSION_* macros are the version: disph.__version__ is
    read from the header the package loaded, setup.py reads the same macros,
    and neither pyproject.toml nor the package writes a version of its own."""
    import re

    with open(disph.HEADER_PATH) as f:
        text = f.read()
    parts = [int(re.search(r"#define DISPH_VERSION_%s\s+(\d+)" % p, text).group(1))
             for p in ("MAJOR", "MINOR", "PATCH")]
    assert disph.__version__ == "%d.%d.%d" % tuple(parts) == disph.version_string()
    pyproject = os.path.join(_ffi._TREE_ROOT, "python", "pyproject.toml")
    if not os.path.isfile(pyproject):
        pytest.skip("not a source checkout")
    with open(pyproject) as f:
        toml = f.read()
    assert re.search(r'^dynamic = \["version"\]', toml, re.M)
    assert not re.search(r"^version\s*=", toml, re.M)
    with open(os.path.join(_ffi._TREE_ROOT, "python", "setup.py")) as f:
        src = f.read()
    # setup.py's header_version alone (running the file would call setup())
    ns = {}
    exec("import os, re\n" + src[src.index("def header_version"):src.index("def _abi_version")], ns)
    assert ns["header_version"](os.path.join(_ffi._TREE_ROOT, "libdisph")) == disph.__version__
