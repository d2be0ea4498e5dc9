"""Density scales 1e-30 and 150 (and the powers of two 2^-100, 2^7; the
control 1+2^-52) on Sod 1D and the square: each run against the same run at
scale 1."""
from __future__ import annotations

import numpy as np

from .. import scenes as _scenes
from ..scenes import Scene
from .case import Case, Family, Measure, Setup, register
from .plots import _COLOURS
from .records import _g

#: (label, factor): the requested scales, and powers of two near them, which scale
#: every input exactly, so a formulation without a scale-dependent constant must
#: reproduce the scale-1 run bitwise (up to pow() rounding in GDISPH's P^zeta)
#: "1+2^-52" is the control: the same physics, the masses moved by one rounding
#: step -- how far the flow alone amplifies a 1e-16 difference in the inputs
SCALES = (("1e-30", 1e-30), ("150", 150.0), ("2^-100", 2.0 ** -100), ("2^7", 2.0 ** 7),
          ("1+2^-52", 1.0 + 2.0 ** -52))
SCALE_SOD_N = {True: 100, False: 400}
SCALE_SQUARE_N = {True: 16, False: 32}


def _scaled(scene, s):
    """The scene with rho -> s rho, P -> s P (masses times s, u and v unchanged)."""
    sc = Scene(name=scene.name, dim=scene.dim, pos=scene.pos.copy(), vel=scene.vel.copy(),
               mass=scene.mass * s, u=scene.u.copy(), h=scene.h.copy(), params=dict(scene.params),
               t_end=scene.t_end, box=scene.box, periodic=scene.periodic, flags=scene.flags,
               metadata=dict(scene.metadata, scale=s),
               rho0=None if scene.rho0 is None else scene.rho0 * s)
    return sc


def _scale_base(problem, quick):
    if problem == "sod":
        sc = _scenes.sod_1d(n=SCALE_SOD_N[quick])
        return sc, sc.t_end
    sc = _scenes.hydrostatic_square(n=SCALE_SQUARE_N[quick], t_end=0.5)
    return sc, 0.5


def _scale_build(problem, s):
    def build(quick):
        base, t = _scale_base(problem, quick)
        sc = _scaled(base, s)
        return Setup(sc, t, meta={"kind": "scale", "scale": s, "problem": problem}, describe=(
            "%s at density scale %g: masses (so rho) and P times %g, u, v, x unchanged, t = %g; "
            "compared with the same run at scale 1: max |f_s / (s f_1) - 1| over particles for "
            "rho and P, |f_s - f_1| / max |f_1| for u, v and x" % (
                "Sod 1D (scenes.sod_1d, n = %d)" % SCALE_SOD_N[quick] if problem == "sod"
                else "the square (scenes.hydrostatic_square, n = %d, contrast 4)"
                % SCALE_SQUARE_N[quick], s, s, t)))
    return build


def _scale_ref(problem):
    def build(quick):
        base, t = _scale_base(problem, quick)
        return Setup(base, t, meta={"kind": "scale", "scale": 1.0, "problem": problem})
    return build


def _scale_measure(setup, state, store, ref):
    s = setup.meta["scale"]
    if ref is None or not ref.get("completed"):
        return Measure("max_rel_diff", float("nan"), {"note": "the scale-1 run did not complete"})
    r = ref["state"]
    diffs = {}
    with np.errstate(invalid="ignore", divide="ignore"):
        for f in ("rho", "p"):
            diffs[f] = float(np.max(np.abs(state[f] / (s * r[f]) - 1.0)))
        for f in ("u", "vel", "pos"):
            scale = float(np.max(np.abs(r[f]))) or 1.0
            diffs[f] = float(np.max(np.abs(state[f] - r[f])) / scale)
    worst = max(diffs, key=lambda k: diffs[k] if np.isfinite(diffs[k]) else np.inf)
    if diffs[worst] == 0:
        worst = "none"
        diffs["none"] = 0.0
    extras = {"diff_" + k: v for k, v in diffs.items() if k != "none"}
    extras["worst_field"] = worst
    extras["steps"] = state["steps"]
    extras["steps_scale1"] = r["steps"] if "steps" in r else None
    return Measure("max_rel_diff", diffs[worst], extras, {"diffs": diffs})


def _plot_scale(plt, records, cases, path, quick):
    fig, ax = plt.subplots(figsize=(9, 3.8))
    names = [c.name for c in cases]
    recs = [r for r in records if r["case"] in names and not r.get("rescue_of")]
    labels = []
    for r in recs:
        if r["scheme"] not in labels:
            labels.append(r["scheme"])
    w = 0.8 / max(1, len(labels))
    for k, lab in enumerate(labels):
        ys = []
        for nme in names:
            rr = [r for r in recs if r["case"] == nme and r["scheme"] == lab]
            v = rr[0]["error"] if rr and rr[0]["completed"] else np.nan
            ys.append(max(v, 1e-17) if np.isfinite(v) else np.nan)
        ax.bar(np.arange(len(names)) + k * w, ys, w, label=lab, color=_COLOURS.get(lab))
    ax.axhline(1e-12, color="k", ls="--", lw=1, label="1e-12")
    ax.set_yscale("log")
    ax.set_ylim(5e-18, 1e-9)
    ax.text(0.01, 0.02, "bars at 1e-17: bitwise identical", transform=ax.transAxes, fontsize=7)
    ax.set_xticks(np.arange(len(names)) + 0.4 - w / 2)
    ax.set_xticklabels(names, fontsize=7)
    ax.set_ylabel("max relative difference to scale 1")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _scale_notes(base, cases):
    L = []
    L.append("| case | scheme | max rel. diff | worst field | rho | P | u | v | x |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for r in base:
        e = r["extras"]
        L.append("| %s | %s | %s | %s | %s |" % (
            r["case"], r["scheme"], _g(r["error"], 2), e.get("worst_field", "?"),
            " | ".join(_g(e.get("diff_" + f), 2) for f in ("rho", "p", "u", "vel", "pos"))))
    L.append("")
    p2 = [r for r in base if "_2^" in r["case"]]
    exact = sorted({r["scheme"] for r in p2} - {r["scheme"] for r in p2 if r["error"] != 0})
    inexact = [r for r in p2 if r["error"] != 0]
    if p2:
        L.append("With a power-of-two factor every input is scaled exactly: %s reproduce%s "
                 "the scale-1 run bitwise (difference 0: no scale-dependent constant); %s."
                 % (", ".join(exact) or "no formulation", "s" if len(exact) == 1 else "",
                    "the others differ by at most %s (%s)" % (
                        _g(max(r["error"] for r in inexact), 2),
                        ", ".join(sorted({r["scheme"] for r in inexact})))
                    + (": GDISPH's Z = P^zeta dV goes through pow(), which is not exactly "
                       "homogeneous in rounding" if all("gdisph" in r["scheme"]
                                                        for r in inexact) else "")
                    if inexact else "so do all"))
    over = [r for r in base if r["error"] > 1e-12]
    if over:
        L.append("\nAbove 1e-12: %s.  The inputs of the two runs differ by rounding "
                 "(for a factor that is not a power of two the scaled masses are rounded, "
                 "1e-30 m is not exact; GDISPH's pow() rounds differently for any factor), "
                 "and the flow amplifies that 1e-16 difference over the run; the worst "
                 "field is then the velocity, which in the square is noise seeded at "
                 "round-off (so |dv| / max |v| is the most sensitive measure), while rho, P "
                 "and x stay closer." % "; ".join(
                     "%s %s %s (%s)" % (r["case"], r["scheme"], _g(r["error"], 2),
                                        r["extras"].get("worst_field")) for r in over))
    ctrl = {(r["case"].rsplit("_", 1)[0], r["scheme"]): r for r in base
            if r["case"].endswith("_1+2^-52")}
    pairs = [(r, ctrl.get((r["case"].rsplit("_", 1)[0], r["scheme"]))) for r in over
             if not r["case"].endswith("_1+2^-52")]
    pairs = [(r, c) for r, c in pairs if c is not None and c["error"] > 0]
    if pairs:
        ratio = [r["error"] / c["error"] for r, c in pairs]
        L.append("\nThe control `*_1+2^-52` is the same problem at scale 1 with the masses "
                 "moved by one rounding step: it differs from the unperturbed run by %s - %s "
                 "over these formulations, and each scaled run above 1e-12 lies within a "
                 "factor %s - %s of its control.  So a difference of a few 1e-11 is what the "
                 "flow makes of a single rounding in the inputs, not a dependence on the "
                 "scale: an agreement to 1e-12 in every field is not a well-posed demand "
                 "for this run (rho, P, u and x do agree to about 1e-12 and below)."
                 % (_g(min(c["error"] for _, c in pairs), 2),
                    _g(max(c["error"] for _, c in pairs), 2),
                    _g(min(ratio), 2), _g(max(ratio), 2)))
    L.append("")
    return L


def _scale_findings(base, cases):
    L = []
    names = {c.name for c in cases}
    sc = [r for r in base if r["case"] in names and r["completed"]]
    if sc:
        over = [r for r in sc if r["error"] > 1e-12]
        L.append("* Density scales: the largest relative difference to the scale-1 run is %s "
                 "(%s %s)%s; with power-of-two factors %s (details in the density-scale "
                 "section)." % (
                     _g(max(r["error"] for r in sc), 2),
                     *max(((r["case"], r["scheme"]) for r in sc),
                          key=lambda k: [x["error"] for x in sc if (x["case"], x["scheme"]) == k][0]),
                     "; above 1e-12: %d of %d runs, all with a factor that is not a power of two"
                     % (len(over), len(sc)) if over and all("_2^" not in r["case"] for r in over)
                     else ("; above 1e-12: %d of %d runs" % (len(over), len(sc)) if over else
                           ", below 1e-12 everywhere"),
                     "SSPH and DISPH are bitwise identical" if all(
                         r["error"] == 0 for r in sc if "_2^" in r["case"]
                         and r["scheme"].split("_")[0] in ("ssph", "disph")) else
                     "not every SSPH / DISPH run is bitwise identical"))
    return L


FAMILY = Family("scale", "density scales 1e-30 and 150 (and the powers of two 2^-100, 2^7; "
                "the control 1+2^-52)", plot=_plot_scale, notes=_scale_notes,
                findings=_scale_findings)

CASES = register(FAMILY, [Case("scale_%s_%s" % (prob, lab), FAMILY, _scale_build(prob, s),
                               _scale_measure, reference=_scale_ref(prob), rescue=False)
                          for prob in ("sod", "square") for lab, s in SCALES])
