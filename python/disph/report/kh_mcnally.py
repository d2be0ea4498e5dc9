"""The smooth, well-posed Kelvin-Helmholtz test of McNally, Lyra & Passy
(2012) in 2D (``kh_mcnally``): the mode amplitude M(t) against the committed
Godunov reference (report/reference/kh_mcnally)."""
from __future__ import annotations

import numpy as np

from .. import scenes as _scenes
from .problem import Problem
from .runner import Formulation, run_scene

#: the error window: max over these t of |M_SPH / M_ref - 1|
KH_MCNALLY_WINDOW = (0.5, 1.5)
#: the reference resolution (Godunov N = 512, within 5e-4 of Pencil 4096^2)
KH_MCNALLY_REF_N = 512
#: the scene's chosen kernel and parameters (scenes.KH_MCNALLY_DEFAULTS); every
#: formulation of the report runs with them
KH_MCNALLY_REPORT_KERNEL = _scenes.KH_MCNALLY_DEFAULTS["kernel"]
KH_MCNALLY_REPORT_PARAMS = dict(_scenes.KH_MCNALLY_DEFAULTS["params"])


def kh_mcnally_common_density(ctx, threads=1):
    """The SPH mass density sum_j m_j W(r_ij, h_i) (SSPH, cubic spline, no
    grad-h, the library's default neighbour number) of ctx's particles: the
    one density every formulation's M(t) is weighted with (V = m / rho)."""
    from ..core import Context

    pos, mass = ctx.get("pos"), ctx.get("mass")
    with Context(scheme="ssph", kernel="cubic", dim=ctx.dim, gradh=False, box=ctx.box,
                 periodic=ctx.periodic, threads=threads, gamma=ctx.get_param("gamma")) as c:
        c.set_particles(pos, None, mass, ctx.get("u"), ctx.get("h"))
        return c.density()["rho"]


def kh_mcnally_sampler(ctx, t):
    """M (McNally et al. 2012, disph.exact.mcnally.mode_amplitude) of ctx's
    particles, weights m / rho with rho from kh_mcnally_common_density."""
    from ..exact import mcnally

    pos, vel = ctx.get("pos"), ctx.get("vel")
    rho = kh_mcnally_common_density(ctx, threads=int(ctx.get_param("num_threads")) or 1)
    return mcnally.mode_amplitude(pos[:, 0], pos[:, 1], vel[:, 1], ctx.get("mass") / rho)


def kh_mcnally_reference(t, n_ref=KH_MCNALLY_REF_N):
    """The reference M at times t (linear interpolation in the committed table)."""
    from ..exact import mcnally

    tr, mr = mcnally.load_reference()[n_ref]
    return np.interp(np.asarray(t, dtype=float), tr, mr)


def kh_mcnally_error(t, M, window=KH_MCNALLY_WINDOW, n_ref=KH_MCNALLY_REF_N):
    """(max over t in window of |M(t) / M_ref(t) - 1|, the t where it is
    reached); NaN if no sample lies in the window or any is not finite."""
    t = np.asarray(t, dtype=float)
    M = np.asarray(M, dtype=float)
    sel = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    if not sel.any() or not np.all(np.isfinite(M[sel])):
        return float("nan"), float("nan")
    rel = np.abs(M[sel] / kh_mcnally_reference(t[sel], n_ref) - 1.0)
    k = int(np.argmax(rel))
    return float(rel[k]), float(t[sel][k])


def kh_mcnally_run(n, scheme="disph", kernel="cubic", gradh=False, params=None, masses="lattice",
                   t_end=1.5, threads=1, dt_out=0.1):
    """Run kh_mcnally at resolution n; M(t) at t = 0, dt_out, ..., t_end.
    Returns a dict (t, M, error, t_error, wall_s, lib_s, steps, ok, message)."""
    sc = _scenes.kh_mcnally(n=n, t_end=t_end, masses=masses, output_dt=dt_out)
    form = Formulation(scheme + ("_gradh" if gradh else ""), scheme, bool(gradh))
    times = (0.0,) + tuple(sc.outputs)
    res = run_scene(sc, form, t_end, threads=threads, kernel=kernel, sample_times=times,
                    sampler=kh_mcnally_sampler, params=params)
    t = [s[0] for s in res.samples]
    M = [s[1] for s in res.samples]
    err, t_err = kh_mcnally_error(t, M) if res.ok else (float("nan"), float("nan"))
    return {"n": n, "scheme": scheme, "kernel": kernel, "gradh": bool(gradh),
            "params": dict(params or {}), "masses": masses, "N": sc.n, "t": t, "M": M,
            "error": err, "t_error": t_err, "wall_s": res.wall_s, "lib_s": res.lib_s,
            "steps": res.steps, "threads": threads, "ok": res.ok, "message": res.message}


def _kh_mcnally_sample_times(scene, quick):
    return (0.0,) + tuple(scene.outputs)


def _kh_mcnally_measure(scene, res, quick, threads, **_):
    t = np.array([s[0] for s in res.samples])
    M = np.array([s[1] for s in res.samples])
    err, t_err = kh_mcnally_error(t, M)
    ref = kh_mcnally_reference(t)
    at = {("M_t%.1f" % x): float(np.interp(x, t, M)) for x in (0.5, 1.0, 1.5) if t[-1] >= x - 1e-9}
    return ({"m_error": err},
            dict(at, t_max_error=t_err, M=[[float(a), float(b), float(c)] for a, b, c in zip(t, M, ref)]))


def _kh_mcnally_text(quick, sc):
    m = sc.metadata
    tr = kh_mcnally_reference([0.5, 1.0, 1.5])
    return (
        "The smooth, well-posed Kelvin-Helmholtz test of McNally, Lyra & Passy (2012) "
        "(`disph.scenes.kh_mcnally`): periodic unit box, gamma = 5/3, P = %g, the smooth "
        "density (1 / 2) and shear (+-%g) profiles of `disph.exact.mcnally.initial_conditions` "
        "(L = %g), seed v_y = %g sin(4 pi x), on a uniform n x n lattice with masses "
        "m = rho(y) / n^2; kernel **%s** and %s for every formulation (the scene's "
        "chosen defaults, `disph.scenes.KH_MCNALLY_DEFAULTS`).  The "
        "reference is the committed Godunov M(t) at N = %d (report/reference/kh_mcnally; "
        "M = %.4g, %.4g, %.4g at t = 0.5, 1, 1.5)."
        % (m["pressure"], m["velocity"], m["smoothing_length"], m["seed_amplitude"],
           KH_MCNALLY_REPORT_KERNEL, ", ".join("%s = %g" % kv for kv in
                                               sorted(KH_MCNALLY_REPORT_PARAMS.items())),
           KH_MCNALLY_REF_N, tr[0], tr[1], tr[2]))


KH_MCNALLY_MEASURE_TEXT = (
    "`m_error`: max over t = 0.5, 0.6, ..., 1.5 of |M(t) / M_ref(t) - 1|, M the McNally "
    "et al. (2012) amplitude of the seeded mode (`disph.exact.mcnally.mode_amplitude`) with weights "
    "m / rho, rho the SSPH mass density (cubic spline, no grad-h) recomputed from every "
    "formulation's particles, so the ruler is the same for all.")


#: measured outside the report (n = 256 costs ~10 min per formulation on the
#: shared 2 cores): DISPH, Wendland C6, 100 neighbours, Balsara; commit 1206c39
KH_MCNALLY_N256_NOTE = (
    "n = 256 is not on the ladder (about 10 minutes per formulation on this machine, "
    "1-2 hours for all of them).  Measured separately with the scene's defaults (DISPH, "
    "Wendland C6, 100 neighbours, Balsara; commit 1206c39, quoted in the docstring of "
    "`disph.scenes.kh_mcnally`): m_error = 0.18, 0.083, 0.050 at n = 64, 128, 256 "
    "(Wendland C4 with 80 neighbours: 0.19, 0.11, 0.079; SSPH with the same kernel and "
    "switch: 0.38 at n = 64, 0.17 at 128).")


def kh_mcnally_notes(problem, records, forms):
    """M(t) against the reference per formulation and n, and the n = 256 note."""
    from .fmt import _g

    out = []
    rs = [r for r in records if r["problem"] == problem.name and r["ok"]]
    ns = sorted({r["n"] for r in rs})
    if rs:
        head = "| formulation | " + " | ".join("n = %d" % n for n in ns) + " |"
        tab = [head, "|---|" + "---|" * len(ns)]
        for f in forms:
            cells = []
            for n in ns:
                r = [x for x in rs if x["scheme"] == f.label and x["n"] == n]
                if r:
                    ex = r[0]["extra"]
                    m1 = ex.get("M_t1.0")
                    ref1 = float(kh_mcnally_reference([1.0])[0])
                    cells.append("%s (M(1)/M_ref %s, %s s)" % (
                        _g(r[0]["errors"]["m_error"]), _g(m1 / ref1 if m1 else float("nan")),
                        _g(r[0]["wall_s"])))
                else:
                    cells.append("")
            if any(cells):
                tab.append("| %s | %s |" % (f.label, " | ".join(cells)))
        out.append("**M(t) against the Godunov reference** (m_error = max over 0.5 <= t <= 1.5 "
                   "of |M / M_ref - 1|; in brackets M(t = 1) / M_ref(1) and the wall time):\n\n"
                   + "\n".join(tab))
        falls = []
        for f in forms:
            e = [x["errors"]["m_error"] for n in ns for x in rs
                 if x["scheme"] == f.label and x["n"] == n]
            if len(e) == len(ns) and len(e) > 1:
                falls.append("%s %s" % (f.label, "falls at every step" if all(
                    b < a for a, b in zip(e, e[1:])) else "does not fall at every step"))
        if falls:
            out.append("The error from n = %d to %d: %s." % (ns[0], ns[-1], "; ".join(falls)))
    out.append(KH_MCNALLY_N256_NOTE)
    return out


def kh_mcnally_plot(problem, records, forms, out_dir, mode_text=""):
    """kh_mcnally_M.png: M(t) of every formulation at the largest n with the
    reference."""
    import os

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots import _style

    rs = [r for r in records if r["problem"] == problem.name and r["ok"] and r["extra"].get("M")]
    if not rs:
        return []
    nmax = max(r["n"] for r in rs)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    tr = np.linspace(0.0, 1.5, 151)
    axes[0].plot(tr, kh_mcnally_reference(tr), color="k", lw=2.2,
                 label="Godunov N = %d (reference)" % KH_MCNALLY_REF_N)
    for r in sorted(rs, key=lambda r: r["scheme"]):
        if r["n"] != nmax:
            continue
        a = np.array(r["extra"]["M"])
        st = _style(r["scheme"], forms)
        axes[0].plot(a[:, 0], a[:, 1], label=r["scheme"], lw=1.4, ms=3,
                     **{k: v for k, v in st.items()})
        axes[1].plot(a[:, 0], a[:, 1] / a[:, 2], label=r["scheme"], lw=1.4, ms=3, **st)
    axes[0].set_yscale("log")
    axes[0].set_xlabel("t")
    axes[0].set_ylabel("mode amplitude M")
    axes[0].set_title("M(t) at n = %d" % nmax)
    axes[1].axhline(1.0, color="k", lw=1.0)
    axes[1].axvspan(KH_MCNALLY_WINDOW[0], KH_MCNALLY_WINDOW[1], color="0.9", zorder=0)
    axes[1].set_xlabel("t")
    axes[1].set_ylabel("M / M_ref")
    axes[1].set_title("relative to the reference (shaded: the error window)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Kelvin-Helmholtz (McNally et al. 2012): M(t) against the grid reference%s"
                 % mode_text)
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    path = os.path.join(out_dir, "kh_mcnally_M.png")
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return [path]


KH_MCNALLY = Problem(
    name="kh_mcnally", title="Kelvin-Helmholtz, smooth (McNally et al. 2012), 2D",
    error_names=("m_error",),
    error_labels={"m_error": "max relative M(t) error, 0.5 <= t <= 1.5"},
    ladder_full=(32, 64, 128), ladder_quick=(32, 48),
    build=lambda n, q: _scenes.kh_mcnally(n=n),
    t_end=lambda sc, q: sc.t_end,
    measure=_kh_mcnally_measure, resolution=lambda sc: int(sc.metadata["n"]),
    setup_text=_kh_mcnally_text, measure_text=KH_MCNALLY_MEASURE_TEXT,
    sample_times=_kh_mcnally_sample_times, sampler=kh_mcnally_sampler,
    params=dict(KH_MCNALLY_REPORT_PARAMS), kernel=KH_MCNALLY_REPORT_KERNEL,
    table_columns=(("M_t0.5", "M(0.5)"), ("M_t1.0", "M(1)"), ("M_t1.5", "M(1.5)"),
                   ("t_max_error", "t of max error")),
    notes=kh_mcnally_notes, extra_plots=kh_mcnally_plot)

PROBLEMS = (KH_MCNALLY,)
