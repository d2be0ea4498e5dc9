"""Matplotlib figures for snapshots (used by ``python -m disph plot`` and the
examples).  Every function writes a PNG and returns its path."""
from __future__ import annotations

import csv
import os

import numpy as np

from .. import snapshot as _snap


def _plt():
    from .._optional import require

    matplotlib = require("matplotlib")

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _label(snap):
    return "%s/%s t=%.3g" % (snap.scheme.upper(), snap.kernel, snap.time)


def sod_profiles(snaps, path, title=None):
    """rho, v_x, P, u against x with the exact Riemann solution (one or more
    snapshots of a Sod run at the same time, e.g. SSPH and DISPH)."""
    from ..exact import sod_tube_solution

    plt = _plt()
    snaps = list(snaps)
    fig, axs = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    s0 = snaps[0]
    meta = s0.metadata
    xe = np.linspace(s0.box[0][0], s0.box[1][0], 4001)
    rho_e, v_e, p_e = sod_tube_solution(xe, s0.time, meta)
    u_e = p_e / ((meta["gamma"] - 1) * rho_e)
    exact = {"rho": rho_e, "v": v_e, "p": p_e, "u": u_e}
    names = {"rho": "density", "v": "velocity $v_x$", "p": "pressure", "u": "specific internal energy"}
    for ax, key in zip(axs.ravel(), ("rho", "v", "p", "u")):
        ax.plot(xe, exact[key], "k-", lw=1.2, label="exact")
        for s in snaps:
            x = s["pos"][:, 0]
            val = {"rho": s["rho"] if "rho" in s else None, "v": s["vel"][:, 0],
                   "p": s["p"] if "p" in s else None, "u": s["u"]}[key]
            if val is None:
                continue
            ax.plot(x, val, ".", ms=2.5, label=_label(s))
        ax.set_ylabel(names[key])
        ax.grid(alpha=0.3)
    axs[1, 0].set_xlabel("x")
    axs[1, 1].set_xlabel("x")
    axs[0, 0].legend(fontsize=8)
    fig.suptitle(title or "Sod shock tube, t = %.3g" % s0.time)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def sedov_profiles(snaps, path, title=None):
    """Radial density, velocity and pressure against the Sedov solution."""
    from ..exact.sedov import SedovSolution
    from .measures import radial_profile

    plt = _plt()
    snaps = list(snaps)
    s0 = snaps[0]
    m = s0.metadata
    sol = SedovSolution(s0.time, E=m["energy"], rho=m["rho"], gamma=m["gamma"])
    r_max = min(0.5 * float(np.min(s0.box[1] - s0.box[0])), 1.6 * sol.R)
    re = np.linspace(0, r_max, 2000)
    rho_e, v_e, p_e, _ = sol(re)
    fig, axs = plt.subplots(1, 3, figsize=(14, 4.2))
    for ax, ex, key, name in zip(axs, (rho_e, v_e, p_e), ("rho", "v", "p"),
                                 ("density", "radial velocity", "pressure")):
        ax.plot(re, ex, "k-", lw=1.2, label="Sedov (R = %.3f)" % sol.R)
        for s in snaps:
            d = s["pos"] - 0.5 * (s.box[0] + s.box[1])
            r = np.linalg.norm(d, axis=1)
            if key == "v":
                val = np.einsum("ij,ij->i", s["vel"], d) / np.maximum(r, 1e-300)
            else:
                val = s[key] if key in s else None
            if val is None:
                continue
            ax.plot(r, val, ",", alpha=0.3)
            rc, mean = radial_profile(s["pos"], val, 0.5 * (s.box[0] + s.box[1]), bins=60, r_max=r_max)
            ax.plot(rc, mean, "-", lw=1.5, label=_label(s))
        ax.set_xlabel("r")
        ax.set_ylabel(name)
        ax.set_xlim(0, r_max)
        ax.grid(alpha=0.3)
    axs[0].legend(fontsize=8)
    fig.suptitle(title or "Sedov-Taylor blast, t = %.3g" % s0.time)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _map_2d(ax, s, field="rho", vmin=None, vmax=None, size=None):
    p = s["pos"]
    val = s[field] if field in s else s["mass"]
    if size is None:
        size = max(0.5, 4.0e4 / max(1, len(p)) * 0.15)
    sc = ax.scatter(p[:, 0], p[:, 1], c=val, s=size, lw=0, vmin=vmin, vmax=vmax, cmap="viridis",
                    rasterized=True)
    lo, hi = s.box
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(_label(s), fontsize=9)
    return sc


def density_maps_2d(snaps, path, title=None, field="rho", ncols=None):
    """Particle maps coloured by density, one panel per snapshot."""
    plt = _plt()
    snaps = list(snaps)
    n = len(snaps)
    ncols = ncols or min(n, 4)
    nrows = int(np.ceil(n / ncols))
    lo, hi = snaps[0].box
    aspect = (hi[1] - lo[1]) / (hi[0] - lo[0])
    fig, axs = plt.subplots(nrows, ncols, figsize=(3.6 * ncols, 3.6 * nrows * min(aspect, 2.5) + 0.6),
                            squeeze=False)
    vals = np.concatenate([s[field] for s in snaps if field in s]) if any(field in s for s in snaps) else None
    vmin, vmax = (np.percentile(vals, 1), np.percentile(vals, 99)) if vals is not None else (None, None)
    sc = None
    for k, (ax, s) in enumerate(zip(axs.ravel(), snaps)):
        sc = _map_2d(ax, s, field, vmin, vmax)
        if k % ncols:  # the y axis is labelled once per row (it overlapped the next panel)
            ax.set_ylabel("")
            ax.tick_params(labelleft=False)
    for ax in axs.ravel()[n:]:
        ax.axis("off")
    if sc is not None:
        fig.colorbar(sc, ax=axs.ravel().tolist(), shrink=0.8,
                     label={"rho": "density", "p": "pressure", "u": "specific internal energy"}.get(
                         field, field) + " (code units)")
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def column_density(s, axis=2, bins=(64, 64), nz=None):
    """Column density of a 3D snapshot along ``axis``: the SPH density
    rho(x) = sum_j m_j W(x - x_j, h_j) (the library's interpolation, periodic
    as the run was) sampled on bins[0] x bins[1] x nz cell centres and summed
    along the axis.  A mass histogram instead shows the lattice as stripes
    when the pixels are about one particle spacing.  Returns (col, edges0,
    edges1) with col[i, j] for pixel (i, j) of the two kept axes; snapshots
    without h fall back to the histogram."""
    from ..core import Context

    p = np.asarray(s["pos"], dtype=float)
    lo, hi = (np.asarray(b, dtype=float) for b in s.box)
    keep = [a for a in range(3) if a != axis]
    e0 = np.linspace(lo[keep[0]], hi[keep[0]], bins[0] + 1)
    e1 = np.linspace(lo[keep[1]], hi[keep[1]], bins[1] + 1)
    if "h" not in s:
        H, _, _ = np.histogram2d(p[:, keep[0]], p[:, keep[1]], bins=[e0, e1], weights=s["mass"])
        return H / ((e0[1] - e0[0]) * (e1[1] - e1[0])), e0, e1
    L = hi - lo
    if nz is None:
        nz = max(8, int(round(bins[0] * L[axis] / L[keep[0]])))
    ez = np.linspace(lo[axis], hi[axis], nz + 1)
    c0, c1, cz = (0.5 * (e[1:] + e[:-1]) for e in (e0, e1, ez))
    per = tuple(bool(x) for x in s.periodic)
    ctx = Context(scheme="ssph", kernel=s.kernel or "cubic", dim=3, box=(lo, hi), periodic=per)
    col = np.zeros((bins[0], bins[1]))
    try:
        ctx.set_particles(p, None, np.asarray(s["mass"], dtype=float), 1.0,
                          np.asarray(s["h"], dtype=float))
        ones = np.ones(len(p))
        g0, g1 = np.meshgrid(c0, c1, indexing="ij")
        for z in cz:  # one plane of sample points at a time: bounded memory
            pts = np.zeros((g0.size, 3))
            pts[:, keep[0]], pts[:, keep[1]], pts[:, axis] = g0.ravel(), g1.ravel(), z
            _, rho = ctx.interpolate(pts, np.asarray(s["mass"], dtype=float) * ones)
            col += rho.reshape(g0.shape)
    finally:
        ctx.close()
    return col * (ez[1] - ez[0]), e0, e1


def projection_3d(snaps, path, title=None, axis=2, bins=None):
    """Projected (column) density maps of 3D snapshots, plus a thin slice."""
    plt = _plt()
    snaps = list(snaps)
    n = len(snaps)
    fig, axs = plt.subplots(2, n, figsize=(4.5 * n, 8), squeeze=False)
    ax_keep = [a for a in range(3) if a != axis]
    for k, s in enumerate(snaps):
        p = s["pos"]
        lo, hi = s.box
        L = hi - lo
        # about one pixel per mean particle spacing, so the map has no holes
        spacing = (np.prod(L) / len(p)) ** (1.0 / 3.0)
        nb0 = int(np.clip(L[ax_keep[0]] / spacing, 8, 400)) if bins is None else bins
        nb = [nb0, max(8, int(nb0 * L[ax_keep[1]] / L[ax_keep[0]]))]
        col, xe, ye = column_density(s, axis, nb)
        col = col.T
        pos_vals = col[col > 0]
        floor = np.percentile(pos_vals, 1) if pos_vals.size else 1e-30
        im = axs[0, k].imshow(np.log10(np.maximum(col, floor)), origin="lower",
                              extent=[xe[0], xe[-1], ye[0], ye[-1]], cmap="magma", aspect="equal")
        axs[0, k].set_title("projected density (log) " + _label(s), fontsize=8)
        axs[0, k].set_xlabel("xyz"[ax_keep[0]])
        axs[0, k].set_ylabel("xyz"[ax_keep[1]])
        fig.colorbar(im, ax=axs[0, k], shrink=0.7, label="log10 column density (code units)")
        mid = 0.5 * (lo[axis] + hi[axis])
        hs = s["h"] if "h" in s else np.full(len(p), 0.02 * L[axis])
        sel = np.abs(p[:, axis] - mid) < np.maximum(hs, 0.5 * np.median(hs))
        val = s["rho"][sel] if "rho" in s else s["mass"][sel]
        sc = axs[1, k].scatter(p[sel, ax_keep[0]], p[sel, ax_keep[1]], c=val, s=2, lw=0, cmap="viridis")
        axs[1, k].set_aspect("equal")
        axs[1, k].set_xlim(lo[ax_keep[0]], hi[ax_keep[0]])
        axs[1, k].set_ylim(lo[ax_keep[1]], hi[ax_keep[1]])
        axs[1, k].set_title("slice |%s - %.3g| < h, density" % ("xyz"[axis], mid), fontsize=8)
        axs[1, k].set_xlabel("xyz"[ax_keep[0]])
        axs[1, k].set_ylabel("xyz"[ax_keep[1]])
        fig.colorbar(sc, ax=axs[1, k], shrink=0.7, label="density (code units)")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def conservation(csv_paths, path, labels=None):
    """Relative drift of the total energy and the momentum from conserved.csv."""
    plt = _plt()
    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    for k, cp in enumerate(csv_paths):
        with open(cp) as f:
            rows = list(csv.DictReader(f))
        if not rows:
            continue
        t = np.array([float(r["time"]) for r in rows])
        e = np.array([float(r["etot"]) for r in rows])
        mom = np.array([[float(r["mom_x"]), float(r["mom_y"]), float(r["mom_z"])] for r in rows])
        lab = labels[k] if labels else os.path.basename(os.path.dirname(os.path.abspath(cp)))
        axs[0].plot(t, (e - e[0]) / abs(e[0]), label=lab)
        axs[1].plot(t, np.linalg.norm(mom - mom[0], axis=1), label=lab)
    axs[0].set_ylabel("(E - E0) / |E0|")
    axs[1].set_ylabel("|P - P0|")
    axs[1].set_yscale("symlog", linthresh=1e-16)
    for ax in axs:
        ax.set_xlabel("t")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def gresho_profiles(snaps, path, title=None):
    """The Gresho-Chan vortex: v_phi(r) and P(r) of the particles against the
    exact steady solution (disph.exact.gresho)."""
    from ..exact import gresho

    plt = _plt()
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    rr = np.linspace(0.0, 0.5, 400)
    axs[0].plot(rr, gresho.gresho_velocity(rr), "k-", lw=1.5, label="exact")
    p0 = float(snaps[-1].metadata.get("p0", 5.0))
    axs[1].plot(rr, gresho.gresho_pressure(rr, p0), "k-", lw=1.5, label="exact")
    for s in snaps:
        lo, hi = s.box
        r, vphi, _ = gresho.polar(s["pos"], s["vel"], centre=0.5 * (lo + hi))
        axs[0].plot(r, vphi, ".", ms=1.5, alpha=0.5, label=_label(s))
        if "p" in s:
            axs[1].plot(r, s["p"], ".", ms=1.5, alpha=0.5, label=_label(s))
    axs[0].set_xlabel("r")
    axs[0].set_ylabel("v_phi")
    axs[1].set_xlabel("r")
    axs[1].set_ylabel("P")
    for ax in axs:
        ax.set_xlim(0, 0.5)
        ax.legend(fontsize=7, markerscale=6)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def blob_survival_series(snaps):
    """(t / tau_KH, surviving cloud mass fraction) of a blob run's snapshots
    (disph.analysis.blob_surviving_fraction: rho > 0.64 rho_cloud and
    u < 0.9 u_wind, Agertz et al. 2007), in time order."""
    from .measures import blob_surviving_fraction

    snaps = sorted(snaps, key=lambda s: s.time)
    t = np.array([s.time / s.metadata["tau_kh"] for s in snaps])
    f = np.array([blob_surviving_fraction(s["rho"], s["u"], s["mass"], s.metadata)
                  for s in snaps])
    return t, f


def is_blob(snap):
    m = snap.metadata or {}
    return "tau_kh" in m and "cloud_index" in m and "rho_cloud" in m


def blob_survival(runs, path, title=None):
    """The surviving cloud mass fraction against t / tau_KH for one or more
    blob runs (e.g. SSPH and DISPH): ``runs`` is a list of snapshot lists,
    one per run, labelled by scheme and kernel."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for snaps in runs:
        t, f = blob_survival_series(snaps)
        s = snaps[0]
        ax.plot(t, f, "o-", ms=3.5, label="%s / %s" % (s.scheme.upper(), s.kernel))
    ax.set_xlabel("t / tau_KH")
    ax.set_ylabel("surviving cloud mass fraction")
    ax.set_ylim(0.0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or "blob: cloud gas with rho > 0.64 rho_cloud and u < 0.9 u_wind",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def plot_directory(directory, out_dir=None, max_panels=4, compare=()):
    """All standard figures for a run directory (snapshot_*.hdf5 and
    conserved.csv); returns the list of PNG paths written.  For a blob run
    also survival.png, the surviving cloud mass fraction against t / tau_KH,
    with the runs of the ``compare`` directories (e.g. the same scene with
    another scheme) on the same axes."""
    out_dir = out_dir or directory
    os.makedirs(out_dir, exist_ok=True)
    paths = _snap.snapshot_paths(directory)
    if not paths:
        raise FileNotFoundError("no snapshot_NNNN.hdf5 in %s" % directory)
    last = _snap.read_snapshot(paths[-1])
    written = []
    ref = last.metadata.get("reference")
    if ref == "exact_riemann":
        written.append(sod_profiles([last], os.path.join(out_dir, "profiles.png")))
    elif ref == "sedov":
        written.append(sedov_profiles([last], os.path.join(out_dir, "profiles.png")))
    elif ref == "gresho":
        written.append(gresho_profiles([last], os.path.join(out_dir, "profiles.png"),
                                       title="Gresho-Chan vortex"))
    pick = paths if len(paths) <= max_panels else [paths[int(round(i))] for i in
                                                    np.linspace(0, len(paths) - 1, max_panels)]
    snaps = [_snap.read_snapshot(p) for p in pick]
    if last.dim == 2:
        written.append(density_maps_2d(snaps, os.path.join(out_dir, "density_maps.png"),
                                       title="%s: density" % last.scene))
    elif last.dim == 3:
        written.append(projection_3d(snaps[-min(3, len(snaps)):], os.path.join(out_dir, "density_maps.png"),
                                     title="%s" % last.scene,
                                     axis=2))
    if is_blob(last):
        runs = [[_snap.read_snapshot(p) for p in paths]]
        for d in compare:
            other = _snap.snapshot_paths(d)
            if not other:
                raise FileNotFoundError("no snapshot_NNNN.hdf5 in %s" % d)
            runs.append([_snap.read_snapshot(p) for p in other])
        written.append(blob_survival(runs, os.path.join(out_dir, "survival.png")))
    cp = os.path.join(directory, "conserved.csv")
    if os.path.exists(cp):
        written.append(conservation([cp], os.path.join(out_dir, "conservation.png")))
    return written
