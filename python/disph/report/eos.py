"""Problems with non-ideal equations of state (libdisph 0.3 materials):
the two-material contact (``contact_eos``), the stiffened-gas tube
(``stiffened_tube``) and the planar granite impacts (``impact_1d``,
``impact_1d_2kms``).

The ideal-gas DISPH refuses these (its probe quotes the refusal), so they
run with every other formulation: ssph, gdisph and disph_eos, each without
and with grad-h.  Each scene's P_REF and P_FLOOR are its defaults (see
disph.scenes); the probes run disph_eos with the other P_REF values.
"""
from __future__ import annotations

import numpy as np

from .. import errors as _err
from .. import scenes as _scenes
from ..core import scheme_info
from ..simulation import advance
from .fmt import _short
from .problem import Problem
from .runner import Formulation, run_scene
from .square import square_errors


def _accepts_eos(form):
    return scheme_info(form.scheme)["takes_eos"]


class _StepCap(Exception):
    pass


EOS_FORMS_TEXT = ("  Run with every formulation that takes a non-ideal EOS (ssph, gdisph, "
                  "disph_eos, each without and with grad-h); the ideal-gas `disph` refuses "
                  "the materials (probe below).")


def _run_capped(scene, form, t_end, max_steps, threads=1, **params):
    """(fraction of t_end reached, steps, message) of a run stopped after
    max_steps steps or at the first library error (for the probes)."""
    ctx = scene.make_context(scheme=form.scheme, threads=threads, gradh=form.gradh, **params)
    msg = ""

    def cap(c):
        if c.stat("steps") >= max_steps:
            raise _StepCap

    try:
        if max_steps > 0:
            advance(ctx, t_end, on_step=cap)
    except _StepCap:
        pass
    except _err.DisphError as e:
        msg = "%s: %s" % (type(e).__name__, str(e))
    frac = ctx.stat("time") / t_end
    steps = int(ctx.stat("steps"))
    ctx.close()
    return frac, steps, msg


def _disph_refusal(scene):
    """The ideal-gas DISPH's refusal of a scene with non-ideal materials."""
    ctx = scene.make_context(scheme="disph", threads=1)
    try:
        ctx.compute_density()
        return "**the ideal-gas `disph` ran** (it should refuse non-ideal materials)"
    except _err.DisphUnsupportedError as e:
        return "`disph` refuses it (%s)" % _short(str(e), 200)
    finally:
        ctx.close()


def _pref_probe(build, values, threads, t_end_of, max_steps, measure=None):
    """Run disph_eos (no grad-h) with each P_REF in `values`: what happens."""
    parts = []
    f = Formulation("disph_eos", "disph_eos", False)
    for v in values:
        sc = build(v)
        frac, steps, msg = _run_capped(sc, f, t_end_of(sc), max_steps, threads)
        if msg:
            parts.append("P_REF = %g stops at t = %.3g t_end after %d steps (%s)" % (
                v, frac, steps, _short(msg, 140)))
        elif frac < 1 - 1e-9:
            parts.append("P_REF = %g reaches only t = %.3g t_end in %d steps (the time step "
                         "collapses)" % (v, frac, steps))
        else:
            extra = measure(sc, f) if measure else ""
            parts.append("P_REF = %g runs to t_end%s" % (v, extra))
    return "; ".join(parts)


# ---- two-material contact ----------------------------------------------------

CONTACT_T_CROSSINGS = 3.0


def _contact_measure(scene, res, quick, threads, **_):
    return square_errors(scene, res.state)


def _contact_text(quick, sc):
    m = sc.metadata
    return (
        "2D two-material contact of `disph.scenes.contact_eos`: periodic box [-0.5, 0.5)^2 m, "
        "an %s square |x|, |y| < 0.25 m (Tillotson, lattice density %.0f kg/m^3) in %s "
        "(%.0f kg/m^3), both at P = %.3g Pa (u solved from the EOS for each: %.4g and %.4g "
        "J/kg), at rest, equal masses, run to t = %.3g s (%g sound-crossing times of the "
        "square, c = %.0f m/s).  The exact answer is the initial state.  P_REF = %.3g Pa "
        "(Tillotson A of iron) and P_FLOOR = %g Pa for every formulation."
        % (m["inner"], m["rho_in"], m["outer"], m["rho_out"], m["pressure"], m["u_in"],
           m["u_out"], sc.t_end, CONTACT_T_CROSSINGS, m["sound_speed_in"], sc.params["p_ref"],
           sc.params["p_floor"])) + EOS_FORMS_TEXT


CONTACT_MEASURE_TEXT = (
    "Measured exactly as the hydrostatic square (`square_errors`): `v_l1` the volume-weighted "
    "mean speed [m/s], `p_l1` the volume-weighted mean |P - P0| [Pa], `shape_l1` the "
    "symmetric difference between the initial square and the region where the colour field "
    "of the iron particles is >= 1/2, over the square's area (an equal-area disc: 0.18).")


def _contact_probe(forms, quick, threads):
    n = _BY_NAME["contact_eos"].ladder(quick)[0]
    build = lambda v: _scenes.contact_eos(n=n, p_ref=v)  # noqa: E731
    return ("Probes (this run, n = %d): %s.  disph_eos with other P_REF: %s.  (The rule: "
            "ev = rho dP/drho / (P + P_REF) must stay about 1 or below; in iron at P_REF = "
            "A_granite it is 6.7.)"
            % (n, _disph_refusal(build(None)),
               _pref_probe(build, (0.0, _scenes.GRANITE_A), threads, lambda sc: sc.t_end, 2000)))


# ---- stiffened-gas shock tube -------------------------------------------------

def _tube_measure(scene, res, quick, threads, **_):
    from ..analysis.eos import tube_errors

    return tube_errors(scene, res.state, scene.t_end)


def _tube_text(quick, sc):
    m = sc.metadata
    from ..analysis.eos import tube_solver

    st = tube_solver(m).star
    return (
        "1D stiffened-gas shock tube of `disph.scenes.stiffened_tube`, the scaled water problem of "
        "`disph.exact.stiffened.water_shock_tube()` (gamma = %g, p_inf = %g, rho = 1 on both "
        "sides, p = %.4g / %.4g): a periodic tube [-1, 1) with the high state in |x| < 0.5 "
        "(two mirror-image Riemann problems), equal spacing 1/n, compared at t = %g with "
        "`StiffenedRiemannSolver` (p* = %.7g, u* = %.7g).  P_REF = %g (= gamma p_inf) and "
        "P_FLOOR = %g for every formulation." % (m["gamma"], m["p_inf"], m["p_l"], m["p_r"],
                                                 sc.t_end, st.p, st.u, sc.params["p_ref"],
                                                 sc.params["p_floor"])) + EOS_FORMS_TEXT


TUBE_MEASURE_TEXT = (
    "L1 = volume-weighted mean |f - f_exact| over the whole tube (V = m / rho with the "
    "formulation's own density) for the density, x-velocity and pressure; the table's "
    "`p* rel` is the mean pressure of the particles in the middle half of the star region "
    "(between the rarefaction tail and the shock) over p*, minus 1.")


def _tube_probe(forms, quick, threads):
    from ..analysis.eos import tube_errors

    n = _BY_NAME["stiffened_tube"].ladder(quick)[0]
    build = lambda v: _scenes.stiffened_tube(n=n, p_ref=v)  # noqa: E731

    def star(sc, f):
        res = run_scene(sc, f, sc.t_end, threads=threads)
        if not res.ok:
            return " but fails when re-run (%s)" % _short(res.message, 100)
        _, x = tube_errors(sc, res.state, sc.t_end)
        return " with p* off by %.2g" % x["p_star_rel"]

    return ("Probes (this run, n = %d): %s.  disph_eos with other P_REF: %s."
            % (n, _disph_refusal(build(4.4)),
               _pref_probe(build, (0.0, 1.0, 2.0), threads, lambda sc: sc.t_end, 4000, star)))


# ---- planar impact --------------------------------------------------------------

def _impact_sample_times(scene, quick):
    return tuple(np.linspace(0.4, 0.8, 3) * scene.t_end)


def _impact_sampler(ctx, t):
    return {k: ctx.get(k) for k in ("pos", "vel", "rho", "p", "u")} | {
        "p_floored": ctx.stat("p_floored")}


def _impact_measure(scene, res, quick, threads, **_):
    from ..analysis.eos import impact_errors, impact_state

    m = scene.metadata
    samples = [(t, impact_state(st, m, t)) for t, st in res.samples]
    samples.append((scene.t_end, impact_state(res.state, m, scene.t_end)))
    errs, extra = impact_errors(samples, m)
    extra["p_floored"] = [float(st["p_floored"]) for _, st in res.samples]
    extra["p_floored_last"] = extra["p_floored"][-1] if extra["p_floored"] else float("nan")
    extra["plateau_particles"] = samples[-1][1]["plateau_particles"]
    return errs, extra


def _impact_text(quick, sc):
    m = sc.metadata
    return (
        "1D planar symmetric impact of `disph.scenes.impact_1d`: two %s slabs (Tillotson, SI) "
        "of %g m each at rho0 = %g kg/m^3 and u0 = %g J/kg (P0 = %.3g Pa) hitting at "
        "+-%g m/s; free surfaces at the outer ends.  Reference: `disph.exact.hugoniot."
        "tillotson_hugoniot`: rho_s = %.6g kg/m^3, P_s = %.6g Pa, u_s = %.6g J/kg, "
        "U_s = %.6g m/s (shocks move at D = %.5g m/s from the contact).  Run to t = %.4g s, "
        "0.9 of the time at which the free surfaces' release meets the shocks.  P_REF = %.3g Pa, "
        "P_FLOOR = %g Pa for every formulation; n is particles per metre."
        % (m["material"], m["length"], m["rho0"], m["u0"], m["p_init"], m["v_imp"], m["rho_s"],
           m["p_s"], m["u_s"], m["U_s"], m["shock_speed_lab"], sc.t_end, sc.params["p_ref"],
           sc.params["p_floor"])) + EOS_FORMS_TEXT


IMPACT_MEASURE_TEXT = (
    "Relative errors against the Hugoniot state: `rho_rel`, `p_rel`, `u_rel` (of the shock "
    "heating u - u0) from the mean of the particles with |x| in [0.3, 0.7] D t at t_end (clear "
    "of the contact's wall heating and of the smeared front); `us_rel` of U_s = v_imp + the "
    "least-squares slope of the shock distance (mid-density crossing, both sides averaged) "
    "at t = 0.4, 0.6, 0.8, 1.0 t_end.  The table's `P floored` is the number of particles "
    "whose pressure was raised to P_FLOOR at t = 0.8 t_end (the tension behind the free "
    "surfaces' release), `plateau N` the number of particles averaged.")


def _impact_probe_for(v_imp):
    def probe(forms, quick, threads):
        name = "impact_1d" if v_imp == 1000.0 else "impact_1d_2kms"
        n = _BY_NAME[name].ladder(quick)[0]
        build = lambda v: _scenes.impact_1d(n=n, v_imp=v_imp, p_ref=v)  # noqa: E731
        z = _scenes.impact_1d(n=n, v_imp=v_imp, p_floor=0.0)
        frac, steps, msg = _run_capped(z, Formulation("disph_eos", "disph_eos", False), z.t_end,
                                       2000, threads)
        return ("Probes (this run, n = %d): %s.  disph_eos with P_REF = 0: %s.  With "
                "P_FLOOR = 0 (the library default) instead of 1 Pa: %s."
                % (n, _disph_refusal(build(_scenes.GRANITE_A)),
                   _pref_probe(build, (0.0,), threads, lambda sc: sc.t_end, 3000),
                   ("stops at t = %.3g t_end (%s)" % (frac, _short(msg, 140))) if msg
                   else "runs to t = %.3g t_end" % frac))
    return probe


EOS_EXTRA_COLUMNS = {
    "contact_eos": [("max_speed", "max |v|"), ("shape_l1_t0", "shape_l1 at t = 0")],
    "stiffened_tube": [("p_star_rel", "p* rel")],
    "impact_1d": [("U_s", "U_s [m/s]"), ("p", "P plateau [Pa]"), ("plateau_particles", "plateau N"),
                  ("p_floored_last", "P floored")],
    "impact_1d_2kms": [("U_s", "U_s [m/s]"), ("p", "P plateau [Pa]"),
                       ("plateau_particles", "plateau N"), ("p_floored_last", "P floored")],
}


def _eos_problems():
    impact_names = ("rho_rel", "p_rel", "u_rel", "us_rel")
    impact_labels = {"rho_rel": "relative error of the shocked density",
                     "p_rel": "relative error of the shocked pressure",
                     "u_rel": "relative error of the shock heating u - u0",
                     "us_rel": "relative error of the shock speed U_s"}
    out = [
        Problem(
            name="contact_eos", title="Two-material contact (iron in granite, Tillotson), 2D",
            error_names=("v_l1", "p_l1", "shape_l1"),
            error_labels={"v_l1": "L1 speed |v| [m/s]", "p_l1": "L1 |P - P0| [Pa]",
                          "shape_l1": "shape error (symmetric difference / area)"},
            ladder_full=(16, 24, 32, 48, 64),
            ladder_quick=(16, 24),
            build=lambda n, q: _scenes.contact_eos(n=n, crossings=CONTACT_T_CROSSINGS),
            t_end=lambda sc, q: sc.t_end,
            measure=_contact_measure,
            resolution=lambda sc: int(round(1.0 / np.sqrt(sc.mass[0] / sc.metadata["rho_out_lattice"]))),
            setup_text=_contact_text, measure_text=CONTACT_MEASURE_TEXT, probe=_contact_probe,
            accepts=_accepts_eos),
        Problem(
            name="stiffened_tube", title="Stiffened-gas (water) shock tube, 1D",
            error_names=("rho_l1", "v_l1", "p_l1"),
            error_labels={"rho_l1": "L1 density, whole tube", "v_l1": "L1 velocity, whole tube",
                          "p_l1": "L1 pressure, whole tube"},
            ladder_full=(100, 200, 400, 800, 1600),
            ladder_quick=(100, 200, 400),
            build=lambda n, q: _scenes.stiffened_tube(n=n),
            t_end=lambda sc, q: sc.t_end,
            measure=_tube_measure, resolution=lambda sc: int(sc.metadata["n_high"]),
            setup_text=_tube_text, measure_text=TUBE_MEASURE_TEXT, probe=_tube_probe,
            accepts=_accepts_eos),
    ]
    for v, name, title in ((1000.0, "impact_1d", "Planar granite impact at 1 km/s, 1D"),
                           (2000.0, "impact_1d_2kms", "Planar granite impact at 2 km/s, 1D")):
        out.append(Problem(
            name=name, title=title, error_names=impact_names, error_labels=impact_labels,
            ladder_full=(100, 200, 400, 800),
            ladder_quick=(100, 200),
            build=(lambda vv: lambda n, q: _scenes.impact_1d(n=n, v_imp=vv))(v),
            t_end=lambda sc, q: sc.t_end,
            measure=_impact_measure,
            resolution=lambda sc: int(round(sc.n / (2 * sc.metadata["length"]))),
            setup_text=_impact_text, measure_text=IMPACT_MEASURE_TEXT,
            sample_times=_impact_sample_times, sampler=_impact_sampler,
            probe=_impact_probe_for(v), accepts=_accepts_eos))
    return out



PROBLEMS = tuple(_eos_problems())
for _p in PROBLEMS:
    _p.table_columns = tuple(EOS_EXTRA_COLUMNS[_p.name])
    _p.ideal_gas = False
    if _p.name.startswith("impact"):
        _p.primary = "p_rel"
    elif _p.name == "contact_eos":
        _p.primary = "shape_l1"
_BY_NAME = {p.name: p for p in PROBLEMS}
