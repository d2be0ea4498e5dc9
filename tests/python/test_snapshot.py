"""HDF5 snapshots: bit-exact round trip, swiftsimio, GADGET layout, h conventions."""
import os

import h5py
import numpy as np
import pytest

import disph
from disph import kernels, snapshot


def _run_small(tmp_path, scheme="disph", kernel="cubic"):
    sc = disph.scenes.kelvin_helmholtz(n=16)
    sim = disph.Simulation(sc, scheme=scheme, kernel=kernel, out_dir=str(tmp_path),
                           output_times=[0.01, 0.02], progress=False)
    sim.run(t_end=0.02)
    return sim


def test_round_trip_is_bit_exact(tmp_path):
    sim = _run_small(tmp_path)
    ctx = sim.ctx
    fields = snapshot.fields_from_context(ctx)
    path = str(tmp_path / "rt.hdf5")
    params = ctx.params()
    meta = {"note": "x", "numbers": [1.5, 2.5], "nested": {"a": 1}}
    snapshot.write_snapshot(path, fields, time=ctx.stat("time"), dim=2, box=ctx.box,
                            periodic=ctx.periodic, scheme=ctx.scheme, kernel=ctx.kernel,
                            params=params, step=int(ctx.stat("steps")), scene="kh", metadata=meta)
    s = snapshot.read_snapshot(path)
    assert set(s.fields) == set(fields)
    for k, v in fields.items():
        assert s[k].dtype == v.dtype and np.array_equal(s[k], v), k
    assert s.time == ctx.stat("time") and s.step == int(ctx.stat("steps"))
    assert s.params == params
    assert s.scheme == "disph" and s.kernel == "cubic" and s.dim == 2 and s.scene == "kh"
    assert s.periodic == (True, True, False)
    assert np.array_equal(s.box[0], ctx.box[0]) and np.array_equal(s.box[1], ctx.box[1])
    assert s.metadata == meta
    # a context restarted from the snapshot continues the run.  Not bitwise:
    # the leapfrog's last forces were evaluated at the predicted v*, u*, which
    # a snapshot of (x, v, u) does not hold, so the first step differs at O(dt^2).
    ctx2 = disph.Context(scheme=s.scheme, kernel=s.kernel, **{k: v for k, v in s.params.items()
                                                              if k not in ("scheme", "kernel")})
    ctx2.set_particles(s["pos"], s["vel"], s["mass"], s["u"], s["h"], flags=s["flags"])
    a = ctx.step(1e-3)
    b = ctx2.step(1e-3)
    assert a == b and np.allclose(ctx.get("pos"), ctx2.get("pos"), rtol=0, atol=1e-6)
    assert np.allclose(ctx.get("u"), ctx2.get("u"), rtol=1e-4)


def test_gdisph_snapshot_keeps_z_and_restarts(tmp_path):
    """GDISPH's evolved Z is state: the snapshot stores it (DisphZ, with the
    unit exponents of P^zeta L^3), reads it back bit-exactly, and a context
    restarted with it continues the run (without it, Z would be rebuilt from
    the SSPH volume and the pressures would jump)."""
    sim = _run_small(tmp_path, scheme="gdisph")
    ctx = sim.ctx
    path = sim.write_snapshot(str(tmp_path / "gd.hdf5"))
    s = snapshot.read_snapshot(path)
    assert np.array_equal(s["z"], ctx.get("z"))
    zeta = ctx.get_param("zeta")
    with h5py.File(path, "r") as f:
        ds = f["PartType0/DisphZ"]
        assert np.allclose(ds.attrs["Disph dimension exponents (M, L, t)"],
                           [zeta, 3 - zeta, -2 * zeta], rtol=1e-15)
        assert ds.attrs["U_M exponent"][0] == 0  # a dimensionless snapshot (no units given)
    ctx2 = disph.Context(scheme=s.scheme, kernel=s.kernel, **{k: v for k, v in s.params.items()
                                                              if k not in ("scheme", "kernel")})
    ctx2.set_particles(s["pos"], s["vel"], s["mass"], s["u"], s["h"], flags=s["flags"])
    ctx2.set_field("z", s["z"])
    p1, p2 = ctx.density()["p"], ctx2.density()["p"]
    assert np.allclose(p1, p2, rtol=1e-12)


def test_simulation_snapshots_are_at_the_requested_times(tmp_path):
    sim = _run_small(tmp_path)
    paths = snapshot.snapshot_paths(str(tmp_path))
    assert [os.path.basename(p) for p in paths] == ["snapshot_0000.hdf5", "snapshot_0001.hdf5",
                                                    "snapshot_0002.hdf5"]
    times = [snapshot.read_snapshot(p).time for p in paths]
    assert times[0] == 0.0
    assert times[1] == pytest.approx(0.01, abs=1e-14) and times[2] == pytest.approx(0.02, abs=1e-14)
    sim.close()


@pytest.mark.slow
def test_swiftsimio_opens_our_snapshots(tmp_path):
    swiftsimio = pytest.importorskip("swiftsimio")  # declared in the [test] extra
    _run_small(tmp_path, kernel="wendland_c2")
    path = snapshot.snapshot_paths(str(tmp_path))[-1]
    ours = snapshot.read_snapshot(path)
    data = swiftsimio.load(path)
    g = data.gas
    # SWIFT's coordinates are in [0, BoxSize): ours minus the box's lower corner
    assert np.array_equal(np.asarray(g.coordinates), ours["pos"] - ours.box[0])
    assert g.densities.units.is_dimensionless  # no units given: dimensionless
    assert np.array_equal(np.asarray(g.densities), ours["rho"])
    assert np.array_equal(np.asarray(g.masses), ours["mass"])
    assert np.array_equal(np.asarray(g.internal_energies), ours["u"])
    assert np.array_equal(np.asarray(g.velocities), ours["vel"])
    assert np.array_equal(np.asarray(g.pressures), ours["p"])
    hsw = np.asarray(g.smoothing_lengths)
    # SWIFT convention: support = gamma_K * h_swift = 2 h
    gk = kernels.gamma_k("wendland_c2", 2)
    assert np.allclose(gk * hsw, 2 * ours["h"], rtol=1e-14)
    assert data.metadata.n_gas == ours.n
    assert float(data.metadata.time) == pytest.approx(ours.time)
    assert np.allclose(np.asarray(data.metadata.boxsize), ours.box[1] - ours.box[0])


def test_swift_h_convention_3d_values_match_swift():
    # SWIFT kernel_gamma values (3D; Dehnen & Aly 2012, as SWIFT documents them)
    for k, ref in (("cubic", 1.825742), ("wendland_c2", 1.936492), ("wendland_c4", 2.207940),
                   ("wendland_c6", 2.449490)):
        assert kernels.gamma_k(k, 3) == pytest.approx(ref, abs=2e-6)
    # and the 1D/2D values SWIFT uses for the cubic spline
    assert kernels.gamma_k("cubic", 1) == pytest.approx(1.732051, abs=2e-6)
    assert kernels.gamma_k("cubic", 2) == pytest.approx(1.778002, abs=2e-6)
    for k in kernels.KERNELS:
        for d in (1, 2, 3):
            h = np.array([0.1, 0.2])
            assert np.allclose(kernels.h_from_swift(kernels.h_to_swift(h, k, d), k, d), h)


def test_kernel_shapes_match_the_library_density():
    """rho of one isolated particle is m W(0, h): checks our normalisation."""
    for k in kernels.KERNELS:
        for d in (1, 2, 3):
            with disph.Context(scheme="ssph", kernel=k, dim=d, gradh=False) as ctx:
                pos = np.zeros((1, 3))
                ctx.set_particles(pos, None, 1.0, 1.0, 0.3)
                try:
                    dens = ctx.density()
                except disph.DisphError:
                    continue  # a single particle may not satisfy the h constraint
                assert dens["rho"][0] == pytest.approx(float(kernels.W(0.0, dens["h"][0], k, d)), rel=1e-10)


def test_hydro_scheme_attributes_state_the_conventions(tmp_path):
    _run_small(tmp_path)
    path = snapshot.snapshot_paths(str(tmp_path))[-1]
    with h5py.File(path) as f:
        hs = f["HydroScheme"].attrs
        assert hs["h convention"] == b"support radius 2h"
        assert b"gamma_K" in hs["SmoothingLengths convention"]
        assert f["Parameters"].attrs["InitialConditions:periodic"] == b"1"
        assert f["Header"].attrs["Dimension"][0] == 2
        for name in ("Coordinates", "Densities", "SmoothingLengths", "DisphSmoothingLengths"):
            ds = f["PartType0"][name]
            for a in ("U_M exponent", "U_L exponent", "U_t exponent", "U_I exponent", "U_T exponent"):
                assert a in ds.attrs
        assert f["GasParticles/Coordinates"].shape == f["PartType0/Coordinates"].shape


def test_gadget_export(tmp_path):
    sim = _run_small(tmp_path)
    fields = snapshot.fields_from_context(sim.ctx)
    path = str(tmp_path / "gadget.hdf5")
    snapshot.write_gadget(path, fields, time=0.02, dim=2, box=sim.ctx.box)
    with h5py.File(path) as f:
        assert list(f["Header"].attrs["NumPart_ThisFile"]) == [len(fields["u"]), 0, 0, 0, 0, 0]
        assert np.array_equal(f["PartType0/SmoothingLength"][...], 2 * fields["h"])
        assert np.array_equal(f["PartType0/Density"][...], fields["rho"])
        assert np.array_equal(f["PartType0/InternalEnergy"][...], fields["u"])
        assert f["PartType0/Coordinates"][...].min() >= 0
        # dimensionless: unit 1 everywhere, no U_ names in the descriptions
        assert all(v == 1.0 for v in f["Units"].attrs.values())
        assert f["PartType0/Density"].attrs["VarDescription"] == b"Density [ dimensionless ]"
        # non-cosmological: nothing that makes pynbody or yt apply a, h factors
        for a in ("HubbleParam", "Omega0", "OmegaLambda"):
            assert a not in f["Header"].attrs


def test_gadget_export_units_and_box(tmp_path):
    n = 50
    rng = np.random.default_rng(3)
    lo, hi = np.array([-1.0, 0.0, 2.0]), np.array([1.0, 0.5, 3.0])
    fields = dict(pos=lo + (hi - lo) * rng.random((n, 3)), vel=rng.standard_normal((n, 3)),
                  mass=np.full(n, 0.1), u=1 + rng.random(n), h=np.full(n, 0.05),
                  rho=1 + rng.random(n), p=1 + rng.random(n))
    u = snapshot.Units(2.0e33, 3.0e21, 4.0e15)
    path = str(tmp_path / "g.hdf5")
    snapshot.write_gadget(path, fields, time=2.5, dim=3, box=(lo, hi), units=u)
    with h5py.File(path) as f:
        h, un = f["Header"].attrs, f["Units"].attrs
        assert h["BoxSize"] == 2.0 and np.array_equal(h["DisphBoxSize"], hi - lo)
        assert np.array_equal(h["BoxLowerCorner"], lo)
        assert np.array_equal(f["PartType0/Coordinates"][...], fields["pos"] - lo)
        assert (un["UnitMass_in_g"], un["UnitLength_in_cm"], un["UnitTime_in_s"]) == (2.0e33, 3.0e21, 4.0e15)
        assert un["UnitVelocity_in_cm_per_s"] == 3.0e21 / 4.0e15
        assert h["Time_GYR"] == pytest.approx(2.5 * 4.0e15 / 3.15576e16, rel=1e-15)
        d = f["PartType0/Density"].attrs
        assert d["VarDescription"] == b"Density [ U_M U_L^-3 ]"
        assert d["CGSConversionFactor"] == pytest.approx(2.0e33 / 3.0e21 ** 3, rel=1e-15)
        assert f["PartType0/Pressure"].attrs["VarDescription"] == b"Pressure [ U_M U_L^-3 U_V^2 ]"
        assert f["PartType0/InternalEnergy"].attrs["VarDescription"] == b"InternalEnergy [ U_V^2 ]"
    assert snapshot.yt_unit_base(path) == {"UnitLength_in_cm": 3.0e21, "UnitMass_in_g": 2.0e33,
                                           "UnitVelocity_in_cm_per_s": 3.0e21 / 4.0e15}


def _fields_in(lo, hi, n=64, seed=1):
    rng = np.random.default_rng(seed)
    return dict(pos=lo + (hi - lo) * rng.random((n, 3)), vel=rng.standard_normal((n, 3)),
                mass=np.full(n, 1.0 / n), u=1 + rng.random(n), h=np.full(n, 0.1),
                rho=1 + rng.random(n))


def _write(path, fields, box, **kw):
    return snapshot.write_snapshot(str(path), fields, time=0.5, dim=3, box=box,
                                   periodic=(True, True, True), scheme="disph", kernel="cubic",
                                   params={"gamma": 5.0 / 3.0}, **kw)


def test_coordinates_are_shifted_into_the_box_and_restored_exactly(tmp_path):
    lo, hi = np.array([-0.3, -0.7, 0.1]), np.array([0.7, 0.3, 1.1])
    fields = _fields_in(lo, hi)
    # (x - lo) + lo == x unless |x| << |lo|: put a few particles near x = y = 0
    fields["pos"][:8, :2] = 1e-7 * np.random.default_rng(2).standard_normal((8, 2))
    assert not np.array_equal((fields["pos"] - lo) + lo, fields["pos"])  # rounding happens
    path = _write(tmp_path / "a.hdf5", fields, (lo, hi))
    with h5py.File(path) as f:
        c = f["PartType0/Coordinates"][...]
        assert np.array_equal(c, fields["pos"] - lo)
        assert c.min() >= 0 and np.all(c.max(axis=0) < hi - lo)
        assert np.array_equal(f["Disph"].attrs["coordinate_offset"], lo)
        assert np.array_equal(f["PartType0/Coordinates"].attrs["Disph offset"], lo)
        assert "DisphCoordinates" in f["PartType0"]  # the exact positions, as the shift rounds
    assert np.array_equal(snapshot.read_snapshot(path)["pos"], fields["pos"])
    # a box at the origin needs no second copy
    fields0 = _fields_in(np.zeros(3), np.ones(3))
    path0 = _write(tmp_path / "b.hdf5", fields0, (np.zeros(3), np.ones(3)))
    with h5py.File(path0) as f:
        assert "DisphCoordinates" not in f["PartType0"]
    assert np.array_equal(snapshot.read_snapshot(path0)["pos"], fields0["pos"])


def test_snapshots_are_dimensionless_unless_units_are_given(tmp_path):
    fields = _fields_in(np.zeros(3), np.ones(3))
    path = _write(tmp_path / "d.hdf5", fields, (np.zeros(3), np.ones(3)))
    with h5py.File(path) as f:
        for g in ("Units", "InternalCodeUnits"):
            assert all(v[0] == 1.0 for v in f[g].attrs.values())
        rho = f["PartType0/Densities"].attrs
        assert [rho[k][0] for k in ("U_M exponent", "U_L exponent", "U_t exponent")] == [0, 0, 0]
        assert list(rho["Disph dimension exponents (M, L, t)"]) == [1, -3, 0]
        assert rho["Expression for physical CGS units"] == b"[ - ] "
        assert f["Disph"].attrs["units"] == b"dimensionless"
    assert snapshot.read_snapshot(path).units is None

    u = snapshot.Units(U_M=2.0e33, U_L=3.0e21, U_t=4.0e15)
    for given in (u, {"U_M": 2.0e33, "U_L": 3.0e21, "U_t": 4.0e15}, (2.0e33, 3.0e21, 4.0e15)):
        path = _write(tmp_path / "u.hdf5", fields, (np.zeros(3), np.ones(3)), units=given)
        with h5py.File(path) as f:
            for g in ("Units", "InternalCodeUnits"):
                a = f[g].attrs
                assert (a["Unit mass in cgs (U_M)"][0], a["Unit length in cgs (U_L)"][0],
                        a["Unit time in cgs (U_t)"][0]) == (2.0e33, 3.0e21, 4.0e15)
            rho = f["PartType0/Densities"].attrs
            assert [rho[k][0] for k in ("U_M exponent", "U_L exponent", "U_t exponent")] == [1, -3, 0]
            conv = rho["Conversion factor to CGS (not including cosmological corrections)"][0]
            assert conv == pytest.approx(2.0e33 / 3.0e21 ** 3, rel=1e-15)
            assert f["PartType0/Velocities"].attrs["Expression for physical CGS units"] == b"[ U_L^1 U_t^-1 ] "
        assert snapshot.read_snapshot(path).units == u


def test_units_are_validated():
    with pytest.raises(ValueError, match="U_L"):
        snapshot.Units(1.0, -1.0, 1.0)
    with pytest.raises(ValueError, match="missing U_t"):
        snapshot.Units.coerce({"U_M": 1.0, "U_L": 1.0})
    with pytest.raises(ValueError):
        snapshot.Units.coerce((1.0, 2.0))


def test_header_code_is_the_swift_marker_and_names_the_writer(tmp_path):
    """yt 4.4 takes a file as SWIFT only if Header/Code == "SWIFT" exactly."""
    fields = _fields_in(np.zeros(3), np.ones(3))
    path = _write(tmp_path / "c.hdf5", fields, (np.zeros(3), np.ones(3)))
    with h5py.File(path) as f:
        assert f["Header"].attrs["Code"].decode("utf-8") == "SWIFT"
        assert f["Code"].attrs["Code"] == b"libdisph"
        assert f["Code"].attrs["Code Version"].decode() == disph.__version__
        assert b"libdisph" in f["Header"].attrs["Written by"]


def test_every_output_field_of_the_library_reaches_a_snapshot(tmp_path):
    """The library's own field table (disph_field_flags' OUTPUT bit and
    disph_field_snapshot_name) decides what a snapshot holds: after a step of
    a run that uses every field (GDISPH's Z, the Cullen switch's alpha, a
    number-density h with grad-h's G, two materials, a wall flag), a snapshot
    written by Simulation holds each one under its name, bit for bit, with
    the library's unit exponents; nothing is lost on the way."""
    from disph.tables import FIELD_META, field_info

    sc = disph.scenes.kelvin_helmholtz(n=16)
    sim = disph.Simulation(sc, scheme="gdisph", out_dir=str(tmp_path), output_times=[0.01],
                           progress=False, av_switch=2, gradh=True, h_weight=1)
    ctx = sim.ctx
    n = len(sc.mass)
    ctx.set_material(1, "stiffened", gamma=5.0 / 3.0, p_inf=0.0)
    ctx.set_field("material", (np.arange(n) % 2).astype(np.int32))
    flags = np.zeros(n, dtype=np.int32)
    flags[0] = disph.FLAG_FIXED
    ctx.set_flags(flags)
    sim.run(t_end=0.01)
    path = sim.write_snapshot(str(tmp_path / "all.hdf5"))
    outputs = [name for name, m in FIELD_META.items() if "output" in m["flags"]]
    with h5py.File(path, "r") as f:
        pt = f["PartType0"]
        for name in outputs:
            m = field_info(name)
            assert m["snapshot"] in pt, "%s (%s) missing from the snapshot" % (name, m["snapshot"])
            ds = pt[m["snapshot"]]
            want = ctx.get(name)
            if name == "pos":
                want = want - np.asarray(ctx.box[0])[: want.shape[1]]
                assert np.allclose(ds[...], want, rtol=0, atol=1e-15)
            else:
                assert np.array_equal(ds[...], want), name
            assert ds.dtype == (np.int32 if "int32" in m["flags"] else np.float64), name
            exps = ds.attrs["Disph dimension exponents (M, L, t)"]
            if m["exponents"] is not None:
                assert tuple(exps) == m["exponents"], name
    s = snapshot.read_snapshot(path)
    for name in outputs:
        assert np.array_equal(s[name], ctx.get(name)), name


def test_disph_eos_weight_has_the_units_of_its_fixed_zeta(tmp_path):
    """DISPH_EOS evolves Y = (P + P_ref) dV (zeta fixed at 1): its DisphZ
    (and grad-h's G, in the units of that weight) carry M L^2 t^-2 whatever
    DISPH_PARAM_ZETA (0.1 by default, read by GDISPH only) holds."""
    sim = _run_small(tmp_path, scheme="disph_eos")
    assert sim.ctx.get_param("zeta") != 1.0
    path = sim.write_snapshot(str(tmp_path / "deos.hdf5"))
    with h5py.File(path, "r") as f:
        for name in ("DisphZ", "GradhPairTerms"):
            exps = f["PartType0/" + name].attrs["Disph dimension exponents (M, L, t)"]
            assert list(exps) == [1.0, 2.0, -2.0], name
