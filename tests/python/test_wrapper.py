"""The cffi wrapper: cdef extraction, reachability of every C function,
array validation, error mapping, parameters, ownership."""
import os
import re
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import disph
from disph import _ffi, errors

PKG_DIR = os.path.dirname(disph.__file__)


def package_source():
    text = ""
    for name in sorted(os.listdir(PKG_DIR)):
        if name.endswith(".py"):
            with open(os.path.join(PKG_DIR, name)) as f:
                text += f.read()
    return text


# ---------------------------------------------------------------- cdef ----

def test_cdef_comes_from_the_header():
    with open(disph.HEADER_PATH) as f:
        text = f.read()
    assert "DISPH_CDEF_BEGIN" in text and "DISPH_CDEF_END" in text
    region = _ffi.extract_cdef(text)
    assert "DISPH_API" not in region
    assert region == disph.CDEF
    # every DISPH_API prototype of the header is in the cdef
    declared = set(re.findall(r"DISPH_API[^;(]*?\b(disph_\w+)\s*\(", text))
    assert declared and declared == set(disph.CDEF_FUNCTIONS)


def test_every_cdef_function_is_called_by_the_wrapper():
    src = package_source()
    missing = [f for f in disph.CDEF_FUNCTIONS if "lib.%s" % f not in src]
    assert not missing, "cdef functions the wrapper never calls: %s" % missing


def test_every_cdef_function_is_reached_at_run_time(lattice2d, monkeypatch):
    """Record the C functions actually called through a small workload."""
    called = set()

    class Recorder:
        def __init__(self, real):
            self._real = real

        def __getattr__(self, name):
            attr = getattr(self._real, name)
            if callable(attr) and name.startswith("disph_"):
                def wrapped(*a):
                    called.add(name)
                    return attr(*a)
                return wrapped
            return attr

    rec = Recorder(disph.lib)
    monkeypatch.setattr(disph.core, "lib", rec)
    monkeypatch.setattr(disph.tables, "lib", rec)  # the library-level functions
    disph.version_number(), disph.version_string(), disph.abi_version(), disph.build_info()
    disph.status_string(1)
    disph.param_info("gamma"), disph.param_name("gamma")
    disph.scheme_name("ssph"), disph.kernel_name("cubic"), disph.field_name("rho")
    disph.field_components("acc")
    disph.tables.field_info("rho"), disph.tables.eos_param_names("tillotson")
    ctx = disph.Context(dim=2, box=1.0, periodic=True)
    ctx.get_param("gamma")
    ctx.set_particles(**lattice2d)
    ctx.set_field("u", lattice2d["u"] * 1.01)
    ctx.set_flags(np.zeros(len(lattice2d["u"]), dtype=np.int32))
    ctx.set_active([0, 1, 2])
    ctx.set_active(None)
    ctx.density()
    ctx.forces()
    ctx.step(1e-3)
    ctx.stats()
    with pytest.raises(disph.DisphValueError):
        ctx.set_param("gamma", -1.0)
    assert ctx.last_error() != ""
    # materials and equations of state
    disph.eos_info("tillotson"), disph.tillotson_params("iron")
    disph.scheme_ghost_fields("gdisph", "density"), disph.scheme_info("disph_eos")
    ctx.set_material(1, "granite")
    assert ctx.material(1)[0] == "tillotson"
    ctx.eos(1, [2680.0], [1e6])
    ctx.set_material_callback(2, lambda rho, u: (0.4 * rho * u, np.sqrt(0.56 * u)))
    ctx.set_field("material", np.zeros(len(lattice2d["u"]), dtype=np.int32))
    ctx.get("material")
    ctx.load_checkpoint(ctx.checkpoint())
    ctx.set_clock(time=1.0, steps=3)
    ctx.interpolate(np.array([[0.5, 0.5]]), np.ones(len(lattice2d["u"])))
    # ghosts (disph.mpi): the last 3 particles are ghosts, records round trip
    n = len(lattice2d["u"])
    ctx.set_nghost(3)
    assert ctx.ghost_fields("density")[0] == "pos"
    assert ctx.ghost_record_offset("state", "pos") == 1
    st = ctx.ghost_pack("state", np.arange(n))
    ctx.ghost_unpack("state", np.arange(n), st)
    rec = ctx.ghost_pack("density", [n - 1])
    ctx.ghost_unpack("density", [n - 1], rec)
    assert ctx.ghost_record_size("density") == rec.shape[1]
    ctx.set_exchange(lambda stage, status, value: 0)
    ctx.set_exchange(None)
    disph.kernels.W(0.1, 0.2, "cubic", 2), disph.kernels.default_ngb("cubic", 2)
    ctx.close()
    missing = sorted(set(disph.CDEF_FUNCTIONS) - called)
    assert not missing, "never reached from Python: %s" % missing


def test_library_info():
    assert disph.abi_version() == disph.EXPECTED_ABI == 1
    assert re.match(r"^\d+\.\d+\.\d+$", disph.version_string())
    major, minor, patch = map(int, disph.version_string().split("."))
    assert disph.version_number() == major * 10000 + minor * 100 + patch
    assert isinstance(disph.build_info(), str) and disph.build_info()
    assert disph.status_string(0)
    assert os.path.exists(disph.LIBRARY_PATH) or "libdisph" in disph.LIBRARY_PATH


def test_status_codes_match_the_header():
    vals = {v: k for k, v in _ffi.enum_values("disph_status").items()}
    for name in ("OK", "ERR_INVALID_ARG", "ERR_NOMEM", "ERR_NOT_CONVERGED", "ERR_STATE",
                 "ERR_PARAM", "ERR_UNSUPPORTED", "ERR_NONPHYSICAL"):
        assert vals["DISPH_" + name] == getattr(errors, name)


def test_abi_mismatch_of_the_header_is_an_import_error(tmp_path):
    with open(disph.HEADER_PATH) as f:
        text = f.read()
    bad = re.sub(r"#define DISPH_ABI_VERSION \d+", "#define DISPH_ABI_VERSION 999", text)
    hp = tmp_path / "disph.h"
    hp.write_text(bad)
    env = dict(os.environ, DISPH_HEADER=str(hp), DISPH_LIBRARY=disph.LIBRARY_PATH)
    r = subprocess.run([sys.executable, "-c", "import disph"], env=env, capture_output=True, text=True)
    assert r.returncode != 0 and "ImportError" in r.stderr and "ABI" in r.stderr


def test_abi_mismatch_of_the_library_is_an_import_error(tmp_path):
    """A stand-in library reporting ABI 99 must be refused at import."""
    src = tmp_path / "fake.c"
    src.write_text("int disph_abi_version(void) { return 99; }\n"
                   "unsigned disph_version_number(void) { return 100; }\n"
                   "const char *disph_version_string(void) { return \"0.1.0\"; }\n")
    so = tmp_path / "libfake.so"
    subprocess.run(["cc", "-shared", "-fPIC", "-o", str(so), str(src)], check=True)
    env = dict(os.environ, DISPH_LIBRARY=str(so))
    r = subprocess.run([sys.executable, "-c", "import disph"], env=env, capture_output=True, text=True)
    assert r.returncode != 0 and "ImportError" in r.stderr and "ABI version 99" in r.stderr


def test_missing_library_named_in_env_is_an_import_error(tmp_path):
    env = dict(os.environ, DISPH_LIBRARY=str(tmp_path / "nope.so"))
    r = subprocess.run([sys.executable, "-c", "import disph"], env=env, capture_output=True, text=True)
    assert r.returncode != 0 and "DISPH_LIBRARY" in r.stderr


# ----------------------------------------------------------- parameters --

def test_parameters_by_name_and_alias():
    ctx = disph.Context(scheme="ssph", kernel="wendland_c2", dim=2, gamma=1.4, alpha=0.5, beta=2.0,
                        balsara=True, threads=1, cfl=0.2, h_tol=1e-7)
    assert ctx.scheme == "ssph" and ctx.kernel == "wendland_c2" and ctx.dim == 2
    assert ctx.get_param("gamma") == 1.4
    assert ctx.get_param("av_alpha") == 0.5 == ctx.get_param("alpha")
    assert ctx.get_param("av_beta") == 2.0
    assert ctx.get_param("av_balsara") == 1.0
    assert ctx.get_param("cfl") == 0.2 and ctx.get_param("h_tol") == 1e-7
    ctx.set_param("scheme", "disph")
    assert ctx.scheme == "disph"
    p = ctx.params()
    assert set(p) == set(disph.PARAM_NAMES.values())
    for name in p:
        info = disph.param_info(name)
        assert info["lo"] <= info["hi"]
        assert disph.param_default(name) == info["default"]


def test_box_and_periodicity():
    ctx = disph.Context(dim=2, box=2.0, periodic=True)
    lo, hi = ctx.box
    assert np.all(lo == 0) and np.all(hi == 2.0)
    assert ctx.periodic == (True, True, False)
    ctx = disph.Context(dim=3, box=([-1, -2, -3], [1, 2, 3]), periodic=(True, False, True))
    lo, hi = ctx.box
    assert list(lo) == [-1, -2, -3] and list(hi) == [1, 2, 3]
    assert ctx.periodic == (True, False, True)
    # moving the box above its old upper corner works in either order
    ctx.set_box(([5, 5, 5], [6, 6, 6]))
    assert list(ctx.box[0]) == [5, 5, 5]


@pytest.mark.parametrize("name,value", [("gamma", 0.5), ("gamma", 11.0), ("dim", 4), ("dim", 2.5),
                                        ("scheme", 7), ("kernel", 9), ("av_alpha", -1.0)])
def test_bad_parameter_values(name, value):
    ctx = disph.Context()
    old = ctx.get_param(name)
    with pytest.raises(disph.DisphValueError) as ei:
        ctx.set_param(name, value)
    assert ei.value.code in (errors.ERR_PARAM, errors.ERR_INVALID_ARG)
    assert isinstance(ei.value, ValueError) and isinstance(ei.value, disph.DisphError)
    assert ctx.get_param(name) == old  # the old value is kept


def test_unknown_names():
    ctx = disph.Context()
    with pytest.raises(disph.DisphValueError, match="unknown parameter"):
        ctx.set_param("no_such_thing", 1)
    with pytest.raises(disph.DisphValueError, match="unknown scheme"):
        disph.Context(scheme="gizmo")
    with pytest.raises(disph.DisphValueError, match="unknown kernel"):
        disph.Context(kernel="gauss")
    with pytest.raises(disph.DisphValueError, match="unknown field"):
        disph.field_id("temperature")


# ------------------------------------------------------------- arrays ----

def _args(lat, **over):
    a = dict(lat)
    a.update(over)
    return a


def test_int_and_float32_arrays_are_converted(lattice2d):
    ctx = disph.Context(dim=2, box=1.0, periodic=True)
    pos32 = lattice2d["pos"].astype(np.float32)
    mass_int = np.ones(len(pos32), dtype=np.int64)
    ctx.set_particles(pos32, None, mass_int, lattice2d["u"], lattice2d["h"])
    assert pos32.dtype == np.float32 and mass_int.dtype == np.int64  # untouched
    assert np.array_equal(ctx.get("mass"), np.ones(len(pos32)))
    assert np.array_equal(ctx.get("pos"), pos32.astype(np.float64))


def test_scalars_broadcast_and_2d_vectors_are_padded(lattice2d):
    ctx = disph.Context(dim=2, box=1.0, periodic=True)
    pos2 = np.ascontiguousarray(lattice2d["pos"][:, :2])
    ctx.set_particles(pos2, None, 0.01, 1.5, 0.05)
    assert ctx.get("pos").shape == (len(pos2), 3)
    assert np.all(ctx.get("u") == 1.5) and np.all(ctx.get("vel") == 0)


@pytest.mark.parametrize("field,bad,match", [
    ("pos", lambda a: a.astype(np.complex128), "pos has dtype complex128"),
    ("mass", lambda a: a.astype(str), "mass has dtype"),
    ("u", lambda a: a.astype(object), "u has dtype object"),
])
def test_wrong_dtype(lattice2d, field, bad, match):
    ctx = disph.Context(dim=2, box=1.0, periodic=True)
    with pytest.raises(disph.DisphTypeError, match=match) as ei:
        ctx.set_particles(**_args(lattice2d, **{field: bad(lattice2d[field])}))
    assert isinstance(ei.value, TypeError) and ei.value.code == errors.ERR_INVALID_ARG


@pytest.mark.parametrize("field,bad,match", [
    ("pos", lambda a: a[:, :1].copy(), r"pos must have shape \(n, 3\)"),
    ("pos", lambda a: a.ravel(), r"pos must have shape"),
    ("vel", lambda a: a[:-1].copy(), r"vel has 255 rows, expected n = 256"),
    ("mass", lambda a: a.reshape(16, 16), r"mass must have shape \(n,\)"),
    ("h", lambda a: a[:10].copy(), r"h has 10 rows"),
])
def test_wrong_shape(lattice2d, field, bad, match):
    ctx = disph.Context(dim=2, box=1.0, periodic=True)
    with pytest.raises(disph.DisphValueError, match=match):
        ctx.set_particles(**_args(lattice2d, **{field: bad(lattice2d[field])}))


def test_non_contiguous(lattice2d):
    ctx = disph.Context(dim=2, box=1.0, periodic=True)
    big = np.zeros((len(lattice2d["pos"]), 6))
    big[:, ::2] = lattice2d["pos"]
    view = big[:, ::2]
    assert not view.flags.c_contiguous
    with pytest.raises(disph.DisphValueError, match="pos is not C-contiguous"):
        ctx.set_particles(**_args(lattice2d, pos=view))
    u2 = np.repeat(lattice2d["u"], 2)[::2]
    with pytest.raises(disph.DisphValueError, match="u is not C-contiguous"):
        ctx.set_particles(**_args(lattice2d, u=u2))


@pytest.mark.parametrize("field,index,value,match", [
    ("pos", (17, 0), np.nan, r"pos\[17\] is nan \(component x\)"),
    ("vel", (3, 1), np.inf, r"vel\[3\] is inf \(component y\)"),
    ("mass", 5, np.nan, r"mass\[5\] is nan"),
    ("u", 200, -np.inf, r"u\[200\] is -inf"),
    ("h", 9, np.nan, r"h\[9\] is nan"),
    ("u", 12, -1.0, r"u\[12\] = -1.0 must be > 0"),
    ("mass", 0, 0.0, r"mass\[0\] = 0.0 must be > 0"),
])
def test_non_finite_and_non_positive(lattice2d, field, index, value, match):
    ctx = disph.Context(dim=2, box=1.0, periodic=True)
    arr = lattice2d[field].copy()
    arr[index] = value
    with pytest.raises(disph.DisphValueError, match=match):
        ctx.set_particles(**_args(lattice2d, **{field: arr}))


def test_c_side_rejection_carries_the_c_message(lattice2d):
    """A particle outside the periodic box is checked in C; the message names it."""
    ctx = disph.Context(dim=2, box=1.0, periodic=True)
    pos = lattice2d["pos"].copy()
    pos[7, 0] = 1.5
    with pytest.raises(disph.DisphValueError) as ei:
        ctx.set_particles(**_args(lattice2d, pos=pos))
    assert ei.value.code == errors.ERR_INVALID_ARG
    assert "7" in str(ei.value)


def test_callers_arrays_are_never_modified(lattice2d):
    copies = {k: v.copy() for k, v in lattice2d.items()}
    ctx = disph.Context(dim=2, box=1.0, periodic=True)
    ctx.set_particles(**lattice2d)
    ctx.density()
    ctx.forces()
    for _ in range(3):
        ctx.step(1e-3)
    ctx.set_field("vel", lattice2d["vel"])
    for k in lattice2d:
        assert np.array_equal(lattice2d[k], copies[k]), k
    # outputs are fresh arrays, not views into each other or the inputs
    p1, p2 = ctx.get("pos"), ctx.get("pos")
    assert p1 is not p2 and not np.shares_memory(p1, p2)
    p1[:] = 99.0
    assert not np.any(ctx.get("pos") == 99.0)
    d = ctx.density()
    assert not np.shares_memory(d["rho"], d["q"])


def test_density_forces_and_step(ctx2d, lattice2d):
    d = ctx2d.density()
    for key in ("h", "rho", "q", "p", "cs", "gradh", "nngb"):
        assert d[key].shape == (ctx2d.n,) and np.all(np.isfinite(d[key]))
    g = ctx2d.get_param("gamma")
    u = ctx2d.get("u")
    # DISPH: P = (gamma - 1) q and the density is q / u
    assert np.allclose(d["p"], (g - 1) * d["q"], rtol=1e-14)
    assert np.allclose(d["rho"], d["q"] / u, rtol=1e-14)
    assert np.allclose(d["rho"], 1.0, rtol=0.1)
    acc, dudt = ctx2d.forces()
    assert acc.shape == (ctx2d.n, 3) and dudt.shape == (ctx2d.n,)
    # pair forces are antisymmetric: total momentum change vanishes
    assert abs((lattice2d["mass"][:, None] * acc).sum(0)).max() < 1e-12 * abs(acc).max()
    dt = ctx2d.step(1.0)
    assert 0 < dt < 1.0
    st = ctx2d.stats()
    assert st["steps"] == 1 and st["time"] == dt and st["last_dt"] == dt
    assert st["n"] == ctx2d.n and st["mass"] == pytest.approx(1.0)
    dt2 = ctx2d.step(dt / 10)
    assert dt2 == dt / 10


def test_state_errors():
    ctx = disph.Context(dim=2)
    with pytest.raises(disph.DisphStateError):
        ctx.density()  # no particles
    pos = disph.scenes.lattice((0, 0), (1, 1), (8, 8))
    ctx.set_particles(pos, None, 1 / 64, 1.0, 0.1)
    with pytest.raises(disph.DisphStateError) as ei:
        ctx.compute_forces()  # no density pass yet
    assert ei.value.code == errors.ERR_STATE and isinstance(ei.value, RuntimeError)
    with pytest.raises(disph.DisphStateError):
        ctx.get("acc")
    with pytest.raises(disph.DisphValueError):
        ctx.step(-1.0)


def test_flags_fix_particles(lattice2d):
    ctx = disph.Context(dim=2, box=1.0, periodic=True)
    flags = np.zeros(len(lattice2d["u"]), dtype=np.int32)
    flags[:10] = disph.FLAG_FIXED
    ctx.set_particles(**lattice2d, flags=flags)
    for _ in range(5):
        ctx.step(1e-2)
    assert np.array_equal(ctx.get("pos")[:10], lattice2d["pos"][:10])
    assert np.array_equal(ctx.get("u")[:10], lattice2d["u"][:10])
    assert not np.array_equal(ctx.get("pos")[10:], lattice2d["pos"][10:])
    assert np.array_equal(ctx.get("flags"), flags)
    with pytest.raises(disph.DisphTypeError):
        ctx.set_flags(np.zeros(len(flags)))  # floats are not flags


def test_active_list(ctx2d):
    full = ctx2d.density()["rho"]
    ctx2d.set_active(np.array([3, 5, 7]))
    rho = ctx2d.density()["rho"]
    assert np.array_equal(rho[[3, 5, 7]], full[[3, 5, 7]])
    with pytest.raises(disph.DisphValueError):
        ctx2d.set_active([ctx2d.n])


def test_thread_count_does_not_change_results(lattice2d):
    out = []
    for threads in (1, 2):
        with disph.Context(dim=2, box=1.0, periodic=True, threads=threads) as ctx:
            ctx.set_particles(**lattice2d)
            for _ in range(3):
                ctx.step(1e-2)
            out.append((ctx.get("pos"), ctx.get("u")))
    assert np.array_equal(out[0][0], out[1][0]) and np.array_equal(out[0][1], out[1][1])


def test_close_and_context_manager(lattice2d):
    with disph.Context(dim=2, box=1.0, periodic=True) as ctx:
        ctx.set_particles(**lattice2d)
    assert ctx.closed
    with pytest.raises(disph.DisphStateError):
        ctx.density()
    ctx.close()  # idempotent
    assert "closed" in repr(ctx)


def test_error_objects():
    e = disph.DisphValueError(errors.ERR_PARAM, "gamma = -1 out of range")
    assert e.code == 5 and "gamma" in str(e) and "DISPH_ERR_PARAM" in str(e)
    import pickle
    e2 = pickle.loads(pickle.dumps(e))
    assert type(e2) is type(e) and e2.code == e.code and e2.message == e.message


def test_parameter_defaults_match_the_header_comments():
    """The header (the manual) states each default; the library must agree."""
    with open(disph.HEADER_PATH) as f:
        text = f.read()
    named = {"DISPH": 1.0, "SSPH": 0.0, "CUBIC": 0.0}
    checked = 0
    for m in re.finditer(r"DISPH_PARAM_(\w+)\s*=\s*(\d+),?\s*/\*(.*?)\*/", text):
        pid, comment = int(m.group(2)), m.group(3)
        d = re.search(r"\bdef(?:ault)?\s+([-0-9./e]+|[A-Z]+)\b", comment)
        if not d:
            continue
        tok = d.group(1)
        want = named[tok] if tok in named else (eval(tok) if "/" in tok else float(tok))
        assert disph.param_default(pid) == pytest.approx(want, rel=1e-12), (m.group(1), tok)
        checked += 1
    assert checked >= 15


def test_state_records_without_current_forces(lattice2d):
    """After a density pass alone the force outputs are not current, and
    their memory may hold the re-sort's and the density pass's scratch
    (cells.c, density.c): STATE records and checkpoints hold their fill (0)
    then, so they unpack and load.  A record with a non-finite value is
    refused, naming the field it is in (it named divv for every field that is
    only checked finite)."""
    def make():
        c = disph.Context(scheme="disph", dim=2, box=1.0, periodic=True)
        c.set_particles(**lattice2d)
        return c
    ctx = make()
    ctx.compute_density()
    ctx.compute_forces()
    ctx.step(1e-3)  # forces current: their values are in the records
    n = ctx.n
    oa = ctx.ghost_record_offset("state", "acc")
    od = ctx.ghost_record_offset("state", "dudt")
    st = ctx.ghost_pack("state", np.arange(n))
    assert np.array_equal(st[:, oa:oa + 2], ctx.get("acc")[:, :2])
    ctx.compute_density()  # forces no longer current
    st = ctx.ghost_pack("state", np.arange(n))
    assert np.all(st[:, oa:oa + 3] == 0) and np.all(st[:, od] == 0)
    other = make()
    other.ghost_unpack("state", np.arange(n), st)
    other.load_checkpoint(ctx.checkpoint())
    st[5, oa + 1] = np.nan
    with pytest.raises(disph.DisphValueError, match=r"record 5: acc\[1\] = nan is not finite"):
        other.ghost_unpack("state", np.arange(n), st)


def test_scheme_info_agrees_with_the_library(lattice2d):
    """disph.scheme_info: what each formulation of the loaded library does,
    checked against what the library itself does with it."""
    pos, vel, u, h = lattice2d["pos"], lattice2d["vel"], lattice2d["u"], lattice2d["h"]
    m = lattice2d["mass"]
    for name, sid in disph.SCHEME_IDS.items():
        info = disph.scheme_info(name)
        assert info == disph.scheme_info(sid) == disph.core.scheme_info(name.upper())
        assert info["name"] == name and info["id"] == sid
        assert info["ghost_fields_density"] == list(disph.scheme_ghost_fields(name, "density"))
        assert info["ghost_fields_force"] == list(disph.scheme_ghost_fields(name, "forces"))
        assert {"pos", "vel", "u"} <= set(info["evolved_fields"])
        # an evolved weight is state that a ghost must carry into the density pass
        assert ("z" in info["evolved_fields"]) == ("z" in info["ghost_fields_density"]), name
        # takes_eos: a non-ideal material runs, or the density pass refuses it
        with disph.Context(scheme=name, dim=2, box=1.0, periodic=True) as ctx:
            ctx.set_material(0, "stiffened", gamma=4.4, p_inf=0.1)
            ctx.set_particles(pos, vel, m, u, h)
            if info["takes_eos"]:
                ctx.compute_density()
            else:
                with pytest.raises(disph.DisphUnsupportedError):
                    ctx.compute_density()
        # zeta_param: DISPH_PARAM_ZETA changes the run of this scheme and no other
        runs = []
        for zeta in (0.5, 1.0):
            with disph.Context(scheme=name, dim=2, box=1.0, periodic=True, zeta=zeta) as ctx:
                ctx.set_particles(pos, vel, m, u, h)
                for _ in range(3):
                    ctx.step(1.0)
                runs.append(ctx.get("u"))
        assert np.array_equal(*runs) != info["zeta_param"], name
        assert (info["zeta"] is None) == (info["zeta_param"] or name == "ssph")
        assert info["ideal_gas_equivalent"] in (None, *disph.SCHEME_IDS)
    assert disph.scheme_info("disph_eos")["ideal_gas_equivalent"] == "disph"
    with pytest.raises(disph.DisphValueError):
        disph.scheme_info("nope")
