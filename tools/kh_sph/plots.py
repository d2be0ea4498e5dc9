"""Tables and plots of the kh_mcnally sweep (runs.jsonl from sweep.py), the
KH mixing runs (kh_mixing.jsonl from kh_mixing.py) and the blob runs
(blob.jsonl from blob.py).

    python tools/kh_sph/plots.py [--dir report/kh_sph]

Writes kh_mcnally_M.png, kh_mcnally_errors.md, kh_mixing.png, kh_maps_*.png,
blob_fraction.png into --dir.
"""
import argparse
import glob
import json
import os
import sys

import numpy as np


def load(path):
    out = []
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                if line.strip():
                    out.append(json.loads(line))
    return out


def label(r):
    ex = r.get("extra_params") or {}
    bits = [r["scheme"] + ("_gradh" if r["gradh"] else ""), r["kernel"], r["av"]]
    bits += ["%s=%g" % kv for kv in sorted(ex.items())]
    if r.get("masses", "lattice") != "lattice":
        bits.append("masses=" + r["masses"])
    return " ".join(bits)


def config(r):
    ex = r.get("extra_params") or {}
    return (r["scheme"], r["gradh"], r["kernel"], r["av"], tuple(sorted(ex.items())),
            r.get("masses", "lattice"))


def error_table(runs):
    """Markdown: one row per configuration, columns n = 32, 64, 128, 256:
    'error (wall s)'."""
    ns = sorted({r["n"] for r in runs})
    rows = {}
    for r in runs:
        rows.setdefault(config(r), {})[r["n"]] = r
    L = ["| scheme | kernel | viscosity | extra | %s |" % " | ".join("n = %d" % n for n in ns),
         "|---|---|---|---|%s" % ("---|" * len(ns))]

    def sort_key(item):
        c, d = item
        big = max(d)
        return (-big, d[big]["error"] if np.isfinite(d[big]["error"]) else 9.0)

    for c, d in sorted(rows.items(), key=sort_key):
        r0 = next(iter(d.values()))
        ex = ", ".join("%s = %g" % kv for kv in c[4])
        if c[5] != "lattice":
            ex = (ex + ", " if ex else "") + "masses " + c[5]
        cells = []
        for n in ns:
            if n in d:
                cells.append("%.3f (%.0f s)" % (d[n]["error"], d[n]["wall_s"]))
            else:
                cells.append("")
        L.append("| %s | %s | %s | %s | %s |" % (
            r0["scheme"] + ("_gradh" if r0["gradh"] else ""), r0["kernel"], r0["av"], ex,
            " | ".join(cells)))
    return "\n".join(L)


#: (scheme, gradh, kernel, av, extra params, masses) -> line style in plot_M
M_PICKS = {
    ("disph", False, "wendland_c6", "balsara", (("ngb", 100.0),), "lattice"): "-",
    ("ssph", False, "wendland_c6", "balsara", (("ngb", 100.0),), "lattice"): "--",
    ("disph", False, "wendland_c2", "cd", (), "lattice"): "-.",
    ("disph", False, "cubic", "alpha1", (), "lattice"): ":",
}


def plot_M(runs, path, picks=M_PICKS):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from disph.exact import mcnally

    ref = mcnally.load_reference()
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.0))
    ns = sorted({r["n"] for r in runs if r["n"] >= 64})
    colours = dict(zip(ns, ("#1f77b4", "#2ca02c", "#d62728", "#9467bd")))
    for ax, logy in zip(axes, (False, True)):
        t, M = ref[512]
        ax.plot(t, M, "k-", lw=2.4, label="Godunov N = 512 (reference)")
        for n in ns:
            for r in sorted((r for r in runs if r["n"] == n and config(r) in picks),
                            key=lambda r: label(r)):
                ax.plot(r["t"], r["M"], color=colours[n], ls=picks[config(r)], lw=1.4,
                        label="n = %d: %s (err %.3f)" % (n, label(r), r["error"]))
        ax.axvspan(0.5, 1.5, color="0.92", zorder=0)
        ax.set_xlabel("t")
        ax.set_ylabel("M")
        ax.set_xlim(0, 2.0)
        if logy:
            ax.set_yscale("log")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=6.5, loc="upper left")
    fig.suptitle("kh_mcnally: mode amplitude M(t) (shaded: the error window 0.5 <= t <= 1.5)")
    fig.tight_layout()
    fig.savefig(path, dpi=85)
    plt.close(fig)


def plot_convergence(runs, path):
    """Error against n for every configuration run at two or more n."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = {}
    for r in runs:
        rows.setdefault(config(r), {})[r["n"]] = r
    fig, ax = plt.subplots(figsize=(8.5, 5.5))
    for c, d in sorted(rows.items(), key=lambda kv: label(next(iter(kv[1].values())))):
        if len(d) < 2:
            continue
        ns = sorted(d)
        r0 = d[ns[0]]
        ax.plot(ns, [d[n]["error"] for n in ns], marker="o",
                ls="-" if r0["scheme"] != "ssph" else "--", lw=1.3, label=label(r0))
    ax.axhline(0.15, color="k", lw=0.8, ls=":", label="15 % (issue 9 acceptance)")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("n (particles per side)")
    ax.set_ylabel("max |M / M_ref - 1| over 0.5 <= t <= 1.5")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=6.5, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


MAP_SETTINGS = ("default", "cd", "balsara_ngb100")


def _npz_parts(fn):
    """(scene, n, scheme, av, kernel) from a kh_mixing.py npz file name."""
    base = os.path.basename(fn)[:-4]
    scene, rest = base.split("_n", 1)
    n, scheme, rest = rest.split("_", 2)
    k = rest.index("_wendland") if "_wendland" in rest else rest.rindex("_")
    return scene, int(n), scheme, rest[:k], rest[k + 1:]


def plot_mixing(npz_dir, path):
    """Mixed area (common h) against t for every kh_mixing.py run."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = sorted(glob.glob(os.path.join(npz_dir, "*.npz")))
    scenes_ = sorted({_npz_parts(f)[0] for f in files})
    fig, axes = plt.subplots(1, len(scenes_), figsize=(6.2 * len(scenes_), 4.6), squeeze=False)
    colours = {"default": "#1f77b4", "cd": "#d62728", "balsara_ngb100": "#2ca02c",
               "balsara_ngb80": "#9467bd"}
    for ax, sc in zip(axes[0], scenes_):
        for fn in files:
            s, n, scheme, av, kernel = _npz_parts(fn)
            if s != sc:
                continue
            m = mixing_common(fn)
            ts = sorted(m)
            ax.plot(ts, [m[t] for t in ts], "-" if scheme == "disph" else "--",
                    marker="o" if n >= 128 else "s", color=colours.get(av, "0.4"),
                    alpha=1.0 if n >= 128 else 0.6,
                    label="%s %s %s n = %d" % (scheme, av, kernel, n))
        ax.set_xlabel("t")
        ax.set_ylabel("area fraction with 0.1 < colour < 0.9")
        ax.set_title("%s (colour field with the cubic spline's h, 20 neighbours)" % sc, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6.5)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def common_h(pos, mass):
    """h of the cubic spline at its default 20 neighbours for particles at
    pos (periodic unit square): the same smoothing for every run's colour
    field, whatever kernel and neighbour number the run used."""
    from disph import Context

    p3 = np.zeros((pos.shape[0], 3))
    p3[:, :2] = pos
    with Context(scheme="ssph", kernel="cubic", dim=2, gradh=False, box=1.0, periodic=True) as c:
        c.set_particles(p3, None, mass, np.ones(pos.shape[0]),
                        np.full(pos.shape[0], 0.5 * np.sqrt(20.0 / (np.pi * pos.shape[0]))))
        return c.density()["h"]


def mixing_common(fn):
    """{t: mixed area} of one npz from kh_mixing.py with common_h."""
    from disph import analysis

    d = np.load(fn)
    out = {}
    for t in range(0, 4):
        if "pos_%d" % t in d:
            pos = d["pos_%d" % t]
            out[t] = analysis.mixing_fraction(pos, common_h(pos, d["mass"]), d["mass"], d["colour"])
    return out


def mixing_table(npz_dir):
    """Markdown table of the common-h mixed area of every npz."""
    L = ["| scene | n | scheme | viscosity | kernel | t = 0 | t = 1 | t = 2 | t = 3 |",
         "|---|---|---|---|---|---|---|---|---|"]
    for fn in sorted(glob.glob(os.path.join(npz_dir, "*.npz"))):
        scene, n, scheme, av, kernel = _npz_parts(fn)
        m = mixing_common(fn)
        L.append("| %s | %s | %s | %s | %s | %s |" % (
            scene, n, scheme, av, kernel, " | ".join("%.4f" % m[t] if t in m else "" for t in range(4))))
    return "\n".join(L)


def plot_maps(npz_dir, out_dir, scene, n):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from disph import analysis

    files = sorted(f for f in glob.glob(os.path.join(npz_dir, "%s_n%d_*.npz" % (scene, n)))
                   if _npz_parts(f)[3] in MAP_SETTINGS)
    if not files:
        return None
    fig, axes = plt.subplots(len(files), 3, figsize=(10, 3.3 * len(files)), squeeze=False)
    for row, fn in zip(axes, files):
        d = np.load(fn)
        tag = os.path.basename(fn)[:-4].split("_n", 1)[1].split("_", 1)[1]
        tag = tag.replace("wendland_", "W").replace("balsara_ngb", "Balsara ngb").replace("_", " ")
        for ax, t in zip(row, (1, 2, 3)):
            if "pos_%d" % t not in d:
                ax.set_visible(False)
                continue
            pos = d["pos_%d" % t]
            c, _, _ = analysis.colour_field_periodic(pos, common_h(pos, d["mass"]), d["mass"],
                                                     d["colour"])
            f = np.mean((c > 0.1) & (c < 0.9))
            ax.imshow(c.T, origin="lower", extent=(0, 1, 0, 1), cmap="viridis", vmin=0, vmax=1)
            ax.set_title("%s, t = %d: mixed %.3f" % (tag, t, f), fontsize=7.5)
            ax.set_xticks([])
            ax.set_yticks([])
    fig.tight_layout()
    path = os.path.join(out_dir, "kh_maps_%s_n%d.png" % (scene, n))
    fig.savefig(path, dpi=45)
    plt.close(fig)
    return path


def plot_blob(runs, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for r in runs:
        t = np.array(r["t"]) / r["tau_kh"]
        ax.plot(t, r["fraction_common"], "o-", label="%s %s n = %d (common rho)" % (
            r["scheme"], r["av"], r["n"]))
        ax.plot(t, r["fraction_own"], "x:", label="%s %s n = %d (own rho)" % (
            r["scheme"], r["av"], r["n"]))
    ax.set_xlabel("t / tau_KH")
    ax.set_ylabel("surviving cloud mass fraction")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--dir", default="report/kh_sph")
    p.add_argument("--npz-dir", default="/tmp/khsph_npz")
    a = p.parse_args(argv)
    runs = [r for r in load(os.path.join(a.dir, "runs.jsonl")) if r["ok"]]
    if runs:
        with open(os.path.join(a.dir, "kh_mcnally_errors.md"), "w") as f:
            f.write(error_table(runs) + "\n")
        plot_M(runs, os.path.join(a.dir, "kh_mcnally_M.png"))
        plot_convergence(runs, os.path.join(a.dir, "kh_mcnally_convergence.png"))
    mix = [r for r in load(os.path.join(a.dir, "kh_mixing.jsonl")) if r["ok"]]
    if mix:
        plot_mixing(a.npz_dir, os.path.join(a.dir, "kh_mixing.png"))
        with open(os.path.join(a.dir, "kh_mixing.md"), "w") as f:
            f.write(mixing_table(a.npz_dir) + "\n")
        for s in sorted({r["scene"] for r in mix}):
            for n in sorted({r["n"] for r in mix if r["scene"] == s}):
                plot_maps(a.npz_dir, a.dir, s, n)
    blob = load(os.path.join(a.dir, "blob.jsonl"))
    if blob:
        plot_blob(blob, os.path.join(a.dir, "blob_fraction.png"))


if __name__ == "__main__":
    sys.exit(main())
