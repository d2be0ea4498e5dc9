"""Sod shock tubes: 1D (``sod1d``), 3D from glasses (``sod3d``) and 3D with
100 neighbours (``sod3d_ngb100``), against the exact Riemann solution."""
from __future__ import annotations

import numpy as np

from .. import exact as _exact
from .. import scenes as _scenes
from .fmt import _g, _last
from .measures import l1_mean
from .problem import Problem
from .runner import run_scene

SOD_FIELDS = (("rho", "density"), ("p", "pressure"), ("v", "velocity"))


def sod_contact_window(meta, t):
    """(x_c, w): the contact position of the right-hand Riemann problem of
    the periodic tube at time t and the half-width of the window around it:
    half the distance from the contact to the nearer of the rarefaction tail
    and the shock, so the window stays on the two star plateaus."""
    rs = _exact.RiemannSolver(meta["rho_l"], meta["p_l"], 0.0, meta["rho_r"], meta["p_r"], 0.0,
                              meta["gamma"])
    ws = rs.wave_speeds()
    x0 = meta["centre"] + meta["half_width"]
    x_c = x0 + ws["contact"] * t
    gap = min(ws["contact"] - ws["left_tail"], ws["right_head"] - ws["contact"]) * t
    return float(x_c), float(0.5 * gap)


def sod_errors(scene, state, t):
    """L1 (volume-weighted mean) errors of density, pressure and velocity of
    the two-interface Sod tube against the exact Riemann solution: over the
    whole tube and in the windows |x| in [x_c - w, x_c + w] around the two
    contacts (see sod_contact_window)."""
    meta = scene.metadata
    pos, vel, rho, p = state["pos"], state["vel"], state["rho"], state["p"]
    x = pos[:, 0]
    rho_e, v_e, p_e = _exact.sod_tube_solution(x, t, meta)
    vol = scene.mass / rho
    x_c, w = sod_contact_window(meta, t)
    d = np.abs(x - meta["centre"])
    win = np.abs(d - (x_c - meta["centre"])) < w
    num = {"rho": rho, "p": p, "v": vel[:, 0]}
    ref = {"rho": rho_e, "p": p_e, "v": v_e}
    out = {}
    for f, _ in SOD_FIELDS:
        out[f + "_l1"] = l1_mean(num[f], ref[f], vol)
    for f, _ in SOD_FIELDS:
        out[f + "_l1_contact"] = l1_mean(num[f], ref[f], vol, win)
    u_star = _exact.RiemannSolver(meta["rho_l"], meta["p_l"], 0.0, meta["rho_r"], meta["p_r"], 0.0,
                                  meta["gamma"]).star.u
    v_win = float(np.mean(np.abs(vel[win, 0]))) if win.any() else float("nan")
    return out, {"contact_x": x_c, "contact_half_width": w, "window_particles": int(win.sum()),
                 "v_star_rel": v_win / u_star - 1.0}


def _sod_labels():
    lab = {}
    for f, name in SOD_FIELDS:
        lab[f + "_l1"] = "L1 %s, whole tube" % name
        lab[f + "_l1_contact"] = "L1 %s, contact window" % name
    return lab


def _sod_names():
    return tuple(f + "_l1" for f, _ in SOD_FIELDS) + tuple(f + "_l1_contact" for f, _ in SOD_FIELDS)


def _sod_measure(scene, res, quick, threads, form=None, kernel="cubic", params=None):
    errs, extra = sod_errors(scene, res.state, scene.t_end)
    # the same errors for the initial state against the initial exact
    # solution: the SPH density estimate's bias on the lattices, a floor the
    # errors at t_end cannot go below
    if form is not None:
        ctx = scene.make_context(scheme=form.scheme, kernel=kernel, threads=threads,
                                 gradh=form.gradh, **(params or {}))
        try:
            d = ctx.density()
            st0 = {"pos": scene.pos, "vel": scene.vel, "rho": d["rho"], "p": d["p"]}
            e0, _ = sod_errors(scene, st0, 0.0)
            extra["rho_l1_t0"] = e0["rho_l1"]
            extra["p_l1_t0"] = e0["p_l1"]
            m = scene.metadata
            inside = np.abs(scene.pos[:, 0] - m["centre"]) < 0.5 * m["half_width"]
            extra["rho_bias_t0"] = float(np.median(d["rho"][inside]) / m["rho_l"] - 1.0)
        finally:
            ctx.close()
    return errs, extra


def _sod1d_text(quick, sc):
    m = sc.metadata
    x_c, w = sod_contact_window(m, sc.t_end)
    return (
        "Classic Sod tube (rho = %g / %g, P = %g / %g, gamma = %g) in the periodic tube "
        "[-1, 1) of `disph.scenes.sod_1d`: the high state fills |x| < 0.5, so there are two "
        "mirror-image Riemann problems, compared with the exact solution (`disph.exact`) at "
        "t = %g.  Equal-mass particles; n is the number per unit length in the high state "
        "(the low state has spacing %g times larger).  The contact window is |x| in "
        "[%.4f, %.4f] around both contacts (half the distance to the nearer wave)."
        % (m["rho_l"], m["rho_r"], m["p_l"], m["p_r"], m["gamma"], sc.t_end,
           m["rho_l"] / m["rho_r"], x_c - w, x_c + w))


def _sod3d_text(quick, sc, ngb=None):
    m = sc.metadata
    x_c, w = sod_contact_window(m, sc.t_end)
    L = sc.box[1][1] - sc.box[0][1]
    return (
        "The same tube in 3D (`disph.scenes.sod_3d`, cross = %d): box x in [-1, 1), y, z in "
        "[0, %d/n), periodic on all axes, periodic glasses (`disph.scenes.glass`) of mean "
        "spacing 1/n (high state) and 2/n (low state) tiled along the tube, %s.  Errors as in 1D (per particle volume, so per unit length of "
        "tube); contact window |x| in [%.4f, %.4f].  t = %g.  (Example: n = %d gives %d "
        "particles, cross-section %.3g.)"
        % (SOD3D_CROSS, SOD3D_CROSS, "the kernel's default neighbour number" if ngb is None
           else "**%d neighbours** (not the default 48: see the 48-neighbour problem above)" % ngb,
           x_c - w, x_c + w, sc.t_end, int(round(1.0 / sc.metadata["dx_high"])), sc.n, L))


SOD3D_CROSS = 16
SOD3D_NGB_HIGH = 100


def _sod3d_probe(forms, quick, threads):
    """The same tube started from cubic lattices: the star plateaus' velocity
    error (a lattice compressed along x only is anisotropic, and its SPH sums
    are biased: see disph.scenes.sod_3d)."""
    n = SOD3D.ladder(quick)[0]
    parts = []
    for f in forms:
        if f.gradh:
            continue
        sc = _scenes.sod_3d(n=n, cross=SOD3D_CROSS, ics="lattice")
        res = run_scene(sc, f, sc.t_end, threads=threads)
        if not res.ok:
            parts.append("%s failed (%s)" % (f.label, res.message[:120]))
            continue
        _, extra = sod_errors(sc, res.state, sc.t_end)
        parts.append("%s %.3g" % (f.label, extra["v_star_rel"]))
    return ("Probe (this run): the same tube started from cubic lattices (`ics='lattice'`) at "
            "n = %d gives v_star / u* - 1 = %s, against the glass start's values in the table: "
            "a lattice compressed along x only is anisotropic and biases the SPH sums."
            % (n, ", ".join(parts)))

SOD_MEASURE_TEXT = (
    "L1 = volume-weighted mean |f - f_exact| (V = m / rho with the formulation's own "
    "density), for f = density, pressure (the formulation's P) and x-velocity, over the whole "
    "tube and over the contact windows, where SSPH's pressure blip sits.  The table's "
    "`v_star / u* - 1` is the mean |v_x| of the particles in the contact windows over the "
    "exact contact velocity u*, minus 1: the error of the star plateaus' velocity.")


def sod_notes(problem, records, forms):
    """The star plateaus' velocity and the initial-state error floor."""
    out = []
    last = {f.label: _last(records, problem.name, f.label) for f in forms}
    last = {k: v for k, v in last.items() if v is not None}
    if last and all("v_star_rel" in v["extra"] for v in last.values()):
        out.append(
            "**Star plateaus.** Velocity error of the star plateaus, v_star / u* - 1, at the "
            "largest n: %s.  A plateau value should converge to u* like the rest; where it "
            "stays put as n grows (see the table) the formulation converges to a different "
            "star state." % ", ".join("%s %s (n = %d)" % (k, _g(v["extra"]["v_star_rel"]),
                                                         v["n"]) for k, v in last.items()))
    if last and all("rho_l1_t0" in v["extra"] for v in last.values()):
        first = {f.label: min((r for r in records if r["problem"] == problem.name
                               and r["scheme"] == f.label and r["ok"]),
                              key=lambda r: r["n"]) for f in forms if f.label in last}
        out.append(
            "**Floor of the density and pressure errors.** The same L1 errors for the initial "
            "state (the SPH estimate on the initial lattices against the exact initial "
            "state) fall from rho_l1 = %s at n = %d to %s at n = %d (%s): the smoothed "
            "initial jumps shrink like h, but the density sum on a uniform lattice at a fixed "
            "neighbour number is biased by the same relative amount at every n, %s in the "
            "middle of the high state (column `rho bias at t = 0`).  That bias stays in the "
            "undisturbed gas, so `rho_l1` and `p_l1` level off once the O(h) errors of the "
            "waves fall to its size; the velocity has no such floor." % (
                _g(first[forms[0].label]["extra"]["rho_l1_t0"]), first[forms[0].label]["n"],
                _g(last[forms[0].label]["extra"]["rho_l1_t0"]), last[forms[0].label]["n"],
                forms[0].label,
                ", ".join("%s %s" % (k, _g(v["extra"]["rho_bias_t0"])) for k, v in last.items())))
    return out


SOD_COLUMNS = (("v_star_rel", "v_star / u* - 1"), ("rho_l1_t0", "rho_l1 at t = 0"),
               ("p_l1_t0", "p_l1 at t = 0"), ("rho_bias_t0", "rho bias at t = 0"))

SOD1D = Problem(
    name="sod1d", title="Sod shock tube, 1D", error_names=_sod_names(),
    error_labels=_sod_labels(),
    ladder_full=(100, 200, 400, 800, 1600, 3200, 6400),
    ladder_quick=(100, 200, 400, 800),
    build=lambda n, q: _scenes.sod_1d(n=n),
    t_end=lambda sc, q: sc.t_end,
    measure=_sod_measure, resolution=lambda sc: int(sc.metadata["n_high"]),
    setup_text=_sod1d_text, measure_text=SOD_MEASURE_TEXT,
    table_columns=SOD_COLUMNS, notes=sod_notes)

SOD3D = Problem(
    name="sod3d", title="Sod shock tube, 3D", error_names=_sod_names(),
    error_labels=_sod_labels(),
    ladder_full=(32, 48, 64, 96, 128),
    ladder_quick=(24, 32, 48),
    build=lambda n, q: _scenes.sod_3d(n=n, cross=SOD3D_CROSS),
    t_end=lambda sc, q: sc.t_end,
    measure=_sod_measure,
    resolution=lambda sc: int(round(1.0 / sc.metadata["dx_high"])),
    setup_text=_sod3d_text, measure_text=SOD_MEASURE_TEXT, probe=_sod3d_probe,
    table_columns=SOD_COLUMNS, notes=sod_notes)

SOD3D_NGB100 = Problem(
    name="sod3d_ngb100", title="Sod shock tube, 3D, 100 neighbours",
    error_names=_sod_names(), error_labels=_sod_labels(),
    ladder_full=(32, 48, 64, 96),
    ladder_quick=(24, 32, 48),
    build=lambda n, q: _scenes.sod_3d(n=n, cross=SOD3D_CROSS),
    t_end=lambda sc, q: sc.t_end,
    measure=_sod_measure,
    resolution=lambda sc: int(round(1.0 / sc.metadata["dx_high"])),
    setup_text=lambda q, sc: _sod3d_text(q, sc, ngb=SOD3D_NGB_HIGH),
    measure_text=SOD_MEASURE_TEXT, params={"ngb": SOD3D_NGB_HIGH}, family="sod3d",
    table_columns=SOD_COLUMNS, notes=sod_notes)

PROBLEMS = (SOD1D, SOD3D, SOD3D_NGB100)
