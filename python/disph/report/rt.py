"""Rayleigh-Taylor in 2D (``rt``): the growth rate of the seeded mode
against the exact linear rate of disph.exact.rt_linear."""
from __future__ import annotations

import numpy as np

from .. import scenes as _scenes
from .growth import growth_footer, growth_notes
from .problem import Problem

def rt_window(meta):
    """Fit window [0.5/sigma, 3/sigma] of the linear phase (sigma the exact
    linear growth rate, disph.exact.rt_linear): the seed is the mode's velocity
    without its displacement, so the amplitude follows cosh(sigma t) (fitted
    as such, disph.analysis.fit_cosh_growth_rate) from the start; the first
    half e-folding is left out for the SPH particles to take up the flow;
    by 3/sigma an ideal mode's interface displacement has reached k xi =
    0.17 (cosh(3) = 10 times the default seed 2e-3)."""
    s = meta["growth_rate"]
    return 0.5 / s, 3.0 / s


def rt_sample_times(scene, quick):
    a, b = rt_window(scene.metadata)
    dt = 0.1 / scene.metadata["growth_rate"]
    return tuple(np.arange(0.0, b + 0.5 * dt, dt))


def rt_sampler(ctx, t):
    from ..analysis import rt_mode_amplitude

    if ctx.stat("steps") == 0:
        ctx.compute_density()
    fluid = ctx.get("flags") == 0
    return rt_mode_amplitude(ctx.get("pos"), ctx.get("vel"), ctx.get("mass"), ctx.get("rho"),
                             fluid)


def rt_errors(scene, res):
    """|sigma_fit - sigma_lin| / sigma_lin with sigma_fit the cosh fit of the
    seeded mode's amplitude (disph.analysis.rt_mode_amplitude) over the fit
    window and sigma_lin the exact linear rate of the scene."""
    from ..analysis import fit_cosh_growth_rate

    meta = scene.metadata
    a, b = rt_window(meta)
    t = np.array([s[0] for s in res.samples])
    amp = np.array([s[1] for s in res.samples])
    rate = fit_cosh_growth_rate(t, amp, a - 1e-9, b + 1e-9)
    sig = meta["growth_rate"]
    return ({"growth_rate": abs(rate - sig) / sig},
            {"growth_rate_measured": rate, "growth_rate_linear": sig,
             "growth_rate_incompressible": meta["growth_rate_incompressible"],
             "fit_window": [a, b], "amplitude_ratio": float(amp[-1] / amp[0]) if len(amp) else
             float("nan"), "amplitude": [[float(x), float(y)] for x, y in zip(t, amp)]})


def _rt_measure(scene, res, quick, threads, **_):
    return rt_errors(scene, res)


def _rt_text(quick, sc):
    m = sc.metadata
    a, b = rt_window(m)
    return (
        "2D Rayleigh-Taylor of `disph.scenes.rayleigh_taylor`: fluid in [0, 0.5) x [0, 1] between "
        "walls of fixed particles, periodic in x, density %g over %g, g = %g, P = %g at the "
        "interface, gamma = %g; one square lattice of spacing 1/n with masses rho/n^2, and each "
        "formulation starts from its own SPH hydrostatic balance (|a| < 1e-12 g at t = 0, "
        "`disph.exact.hydrostatic`).  Seed: the linear mode of k = 4 pi, v_y = %g cos(kx) at the "
        "interface.  Reference: the exact linear growth rate (compressible, sharp interface, "
        "inviscid, with the walls; `disph.exact.rt_linear`) sigma = %.4f, 1.0%% above the "
        "incompressible sigma^2 = g k (rho_h - rho_l) / (rho_h coth(k d_h) + rho_l coth(k d_l)) "
        "= %.4f (the compressibility correction: adiabatic perturbations with the scene's "
        "gamma and P; the smoothing of the interface over ~h, which lowers the rate of short "
        "modes, is not in the reference and counts as SPH error).  Runs to t = 3 / sigma = %.4f, mode amplitude sampled every "
        "0.1 / sigma, cosh fit over t in [%.4f, %.4f].  The scene's configuration: %s kernel, "
        "%s.  The wall times include solving the balance (1-8 s from n = 32 to 128).  SSPH's "
        "balance needs a row-to-row alternation of u of up to 39 %% at every n (its force at a "
        "contact of unequal masses is wrong by O(P / (rho h)), 56-65 g for a smooth profile), "
        "which the flow releases once the rows move: its fitted rates are not a growth rate."
        % (m["rho_heavy"], m["rho_light"], m["g"], m["p0"], m["gamma"], m["amplitude"],
           m["growth_rate"], m["growth_rate_incompressible"], b, a, b, RT_KERNEL,
           ", ".join("%s = %g" % kv for kv in sorted(RT_PARAMS.items()))))


RT_MEASURE_TEXT = (
    "`growth_rate`: |sigma_fit - sigma_lin| / sigma_lin, sigma_fit the least-squares growth "
    "rate of ln(mode amplitude) = c + ln cosh(sigma t) over the fit window (the amplitude is the "
    "McNally-type projection of v_y on the mode, `disph.analysis.rt_mode_amplitude`).  1 means "
    "no growth.")

RT_KERNEL = _scenes.RT_DEFAULTS["kernel"]
RT_PARAMS = dict(_scenes.RT_DEFAULTS["params"])

RT = Problem(
    name="rt", title="Rayleigh-Taylor, 2D",
    error_names=("growth_rate",),
    error_labels={"growth_rate": "relative growth-rate error"},
    ladder_full=(32, 48, 64, 96, 128),
    ladder_quick=(32, 48),
    build=lambda n, q: _scenes.rayleigh_taylor(n=n),
    t_end=lambda sc, q: rt_window(sc.metadata)[1],
    measure=_rt_measure, resolution=lambda sc: int(round(1.0 / sc.metadata["spacing"])),
    setup_text=_rt_text, measure_text=RT_MEASURE_TEXT,
    sample_times=rt_sample_times, sampler=rt_sampler,
    params=RT_PARAMS, kernel=RT_KERNEL,
    table_columns=(("growth_rate_measured", "sigma fit"),), notes=growth_notes,
    footer=growth_footer)

PROBLEMS = (RT,)
