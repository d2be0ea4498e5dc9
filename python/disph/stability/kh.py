"""Kelvin-Helmholtz at density contrasts 8 and 100 (2D): the growth rate of
the seeded mode against linear theory."""
from __future__ import annotations

import numpy as np

from .. import scenes as _scenes
from ..analysis import kh_mode_amplitude
from .case import Case, Family, Measure, Setup, register
from .plots import _COLOURS, _fail_note, _grid
from .records import _base_records, _label

KH_N = {(8, True): 32, (100, True): 8, (8, False): 48, (100, False): 12}
KH_T_QUICK = 1.0


def _kh_build(contrast):
    def build(quick):
        n = KH_N[(contrast, quick)]
        probe = _scenes.kelvin_helmholtz(n=n, contrast=float(contrast), t_end=1.0)
        sig = probe.metadata["growth_rate"]
        t_end = 3.0 / sig
        if quick:
            t_end = min(t_end, KH_T_QUICK)
        sc = _scenes.kelvin_helmholtz(n=n, contrast=float(contrast), t_end=t_end)
        dt = 0.1 / sig
        times = tuple(float(t) for t in np.arange(dt, t_end + 1e-9, dt))
        events = tuple((t, _kh_sample) for t in times)
        meta = dict(sc.metadata, kind="kh", sigma=sig)
        return Setup(sc, t_end, events=events, meta=meta, describe=(
            "Kelvin-Helmholtz (disph.scenes.kelvin_helmholtz), contrast %.4g, n = %d (%d "
            "particles), linear growth rate sigma = %.3f, t = %.3g (%s)" % (
                sc.metadata["rho2"], n, sc.n, sig, t_end,
                "to 3/sigma: growth rate fitted over [1/sigma, 3/sigma]" if t_end >= 2.999 / sig
                else "short: the fit window [1/sigma, 3/sigma] is not reached, no error")))
    return build


def _kh_sample(ctx, store):
    mass = ctx.get("mass")
    store.setdefault("kh", []).append(
        (float(ctx.stat("time")), kh_mode_amplitude(ctx.get("pos"), ctx.get("vel"), mass,
                                                    ctx.get("rho"))))


def _kh_measure(setup, state, store, ref):
    m = setup.meta
    sig = m["sigma"]
    samples = store.get("kh", [])
    t = np.array([s[0] for s in samples])
    a = np.array([s[1] for s in samples])
    lo, hi = 1.0 / sig, 3.0 / sig
    extras = {"growth_rate_linear": sig}
    name, err = "", float("nan")
    if t.size and t.max() >= hi * (1 - 1e-6):
        sel = (t >= lo * (1 - 1e-6)) & (t <= hi * (1 + 1e-6)) & (a > 0)
        if sel.sum() >= 2:
            rate = float(np.polyfit(t[sel], np.log(a[sel]), 1)[0])
            extras["growth_rate_fit"] = rate
            name, err = "growth_rate", abs(rate - sig) / sig
    if a.size:
        extras["amplitude_end"] = float(a[-1])
    return Measure(name, err, extras, {"t": t, "amp": a, "sigma": sig})


def _plot_kh(plt, records, cases, path, quick):
    fig, axs = _grid(plt, len(cases))
    for ax, c in zip(axs, cases):
        recs = _base_records(records, c.name)
        sig = None
        for r in recs:
            p = r["profile"]
            if r["completed"] and "t" in p and len(p["t"]):
                ax.semilogy(p["t"], p["amp"], "-", color=_COLOURS.get(r["scheme"]), label=_label(r))
                sig = p["sigma"]
                a0 = p["amp"][0]
                t0 = p["t"][0]
        if sig is not None:
            tt = np.linspace(0, max(max(r["profile"]["t"]) for r in recs
                                    if r["completed"] and len(r["profile"].get("t", []))), 50)
            ax.semilogy(tt, a0 * np.exp(sig * (tt - t0)), "k--", lw=1, label="linear theory")
        ax.set_title(c.name, fontsize=9)
        ax.set_xlabel("t")
        ax.set_ylabel("mode amplitude")
        _fail_note(ax, recs)
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


FAMILY = Family("kh", "Kelvin-Helmholtz at high contrast (2D)", plot=_plot_kh)

CASES = register(FAMILY, [Case("kh_c%d" % c, FAMILY, _kh_build(c), _kh_measure)
                          for c in (8, 100)])
