"""Sharp-interface Kelvin-Helmholtz in 2D (``kh`` with the library defaults,
``kh_c2_balsara`` with Wendland C2 and the Balsara switch): the growth rate
of the seeded mode against the sharp-interface linear rate."""
from __future__ import annotations

import dataclasses

import numpy as np

from .. import scenes as _scenes
from ..analysis import kh_mode_amplitude
from .growth import growth_footer, growth_notes
from .problem import Problem

def kh_window(meta):
    """Fit window [1/sigma, 3/sigma] of the linear growth phase (sigma the
    sharp-interface linear growth rate): after the non-growing part of the
    seed (a pure v_y seed is not an eigenmode) has had one e-folding time to
    separate, and before an ideal mode would leave the linear regime (its v_y
    amplitude ~ e^3 x the seed's, ~ 0.1 dv for the default seed)."""
    s = meta["growth_rate"]
    return 1.0 / s, 3.0 / s


def kh_sample_times(scene, quick):
    a, b = kh_window(scene.metadata)
    dt = 0.1 / scene.metadata["growth_rate"]
    return tuple(np.arange(0.0, b + 0.5 * dt, dt))


def kh_sampler(ctx, t):
    if ctx.stat("steps") == 0:
        ctx.compute_density()
    mass = ctx.get("mass")
    return kh_mode_amplitude(ctx.get("pos"), ctx.get("vel"), mass, ctx.get("rho"))


def kh_errors(scene, res):
    """|sigma_fit - sigma_lin| / sigma_lin with sigma_fit the least-squares
    e-folding rate of the seeded mode's amplitude (McNally et al. 2012
    measure, disph.analysis.kh_mode_amplitude) over the fit window."""
    meta = scene.metadata
    a, b = kh_window(meta)
    t = np.array([s[0] for s in res.samples])
    amp = np.array([s[1] for s in res.samples])
    sel = (t >= a - 1e-9) & (t <= b + 1e-9) & (amp > 0)
    if sel.sum() >= 2:
        rate = float(np.polyfit(t[sel], np.log(amp[sel]), 1)[0])
    else:
        rate = float("nan")
    sig = meta["growth_rate"]
    return ({"growth_rate": abs(rate - sig) / sig},
            {"growth_rate_measured": rate, "growth_rate_linear": sig, "fit_window": [a, b],
             "amplitude": [[float(x), float(y)] for x, y in zip(t, amp)]})


def _kh_measure(scene, res, quick, threads, **_):
    return kh_errors(scene, res)


def _kh_text(quick, sc, variant=None):
    m = sc.metadata
    a, b = kh_window(m)
    return (variant or "") + (
        "2D Kelvin-Helmholtz of `disph.scenes.kelvin_helmholtz`: periodic unit box, band "
        "|y - 0.5| < 0.25 of density %.4g moving at +%g in gas of density %g moving at -%g, "
        "P = %g, gamma = %.4g, seed v_y = %g sin(4 pi x) (Gaussians of width %.4f at the "
        "interfaces), sharp interfaces.  Linear theory of a sharp shear layer: sigma = k dv "
        "sqrt(rho1 rho2) / (rho1 + rho2) = %.4f.  Runs to t = 3 / sigma = %.4f (the linear "
        "phase only; the same in quick and full mode), mode amplitude sampled every "
        "0.1 / sigma, growth rate fitted over t in [1/sigma, 3/sigma] = [%.4f, %.4f]."
        % (m["rho2"], m["velocity"], m["rho1"], m["velocity"], m["pressure"], m["gamma"],
           m["amplitude"], m["seed_sigma"], m["growth_rate"], b, a, b))


KH_MEASURE_TEXT = (
    "`growth_rate`: |sigma_fit - sigma_lin| / sigma_lin, sigma_fit the least-squares slope of "
    "ln(mode amplitude) over the fit window (McNally, Lyra & Passy 2012 amplitude, "
    "`disph.analysis.kh_mode_amplitude`).  1 means no growth; above 1, decay.  A sharp "
    "interface has no well-posed linear rate (the seed excites modes that decay before one "
    "grows, and the rate depends on the smoothing), so this row says only whether the seeded "
    "mode grows at all early on; roll-up itself is judged by the mixed area "
    "(`disph.analysis.mixing_fraction`, the area whose colour field lies between 0.1 and "
    "0.9) to t = 3 with the scenes' default settings at n = 64 and 128 in report/kh_sph/kh_mixing.md, and the well-posed "
    "smooth-interface test is kh_mcnally below.")


KH = Problem(
    name="kh", title="Kelvin-Helmholtz, 2D",
    error_names=("growth_rate",),
    error_labels={"growth_rate": "relative growth-rate error"},
    ladder_full=(32, 48, 64, 96, 128),
    ladder_quick=(32, 48, 64),
    build=lambda n, q: _scenes.kelvin_helmholtz(n=n),
    t_end=lambda sc, q: kh_window(sc.metadata)[1],
    measure=_kh_measure, resolution=lambda sc: int(round(1.0 / np.sqrt(sc.mass[0]))),
    setup_text=_kh_text, measure_text=KH_MEASURE_TEXT,
    sample_times=kh_sample_times, sampler=kh_sampler,
    table_columns=(("growth_rate_measured", "sigma fit"),), notes=growth_notes,
    footer=growth_footer)

KH_C2_BALSARA = dataclasses.replace(
    KH, name="kh_c2_balsara", title="Kelvin-Helmholtz, 2D, Wendland C2 and Balsara switch",
    setup_text=lambda q, sc: _kh_text(q, sc, variant=(
        "The Kelvin-Helmholtz problem above with the **Wendland C2 kernel** (its default "
        "neighbour number) and the **Balsara switch** on (`av_balsara = 1`), the "
        "configuration the package's physics tests use because constant-alpha "
        "viscosity damps the shear layer.  ")),
    params={"av_balsara": 1}, kernel="wendland_c2", family="kh", footer=None)

PROBLEMS = (KH, KH_C2_BALSARA)
