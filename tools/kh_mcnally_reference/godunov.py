#!/usr/bin/env python3
"""Grid-code reference for the well-posed Kelvin-Helmholtz test of McNally,
Lyra & Passy (2012, ApJS 201, 18): a compact second-order Godunov solver for
the 2D Euler equations of an ideal gas, written for this repository.

Scheme (Toro, "Riemann Solvers and Numerical Methods for Fluid Dynamics",
3rd ed., ch. 10 for HLLC and ch. 14 for MUSCL-Hancock):

* finite volumes on a uniform periodic nx x ny grid, cell averages of
  U = (rho, rho u, rho v, E), E = p/(gamma-1) + rho (u^2+v^2)/2;
* piecewise-linear reconstruction of the primitive variables
  W = (rho, u, v, p) with a slope limiter (monotonised central by default,
  van Leer or minmod on request), limited slopes per direction;
* unsplit MUSCL-Hancock: the cell-centred primitives are advanced by dt/2
  with the quasi-linear primitive equations and both directions' slopes,

    W^{n+1/2} = W^n - dt/(2dx) A(W) dW_x - dt/(2dy) B(W) dW_y,

  then extrapolated to the faces (W^{n+1/2} +- dW/2);
* HLLC fluxes at every face (Davis wave-speed bounds
  S_L = min(u_L - c_L, u_R - c_R), S_R = max(u_L + c_L, u_R + c_R),
  and the contact speed
  S* = (p_R - p_L + rho_L u_L (S_L - u_L) - rho_R u_R (S_R - u_R))
       / (rho_L (S_L - u_L) - rho_R (S_R - u_R))), one conservative update
  U^{n+1} = U^n - dt/dx (F_{i+1/2} - F_{i-1/2}) - dt/dy (G_{j+1/2} - G_{j-1/2});
* dt = C min(dx / max(|u| + c), dy / max(|v| + c)), C = 0.4, clipped so that
  the output times are hit exactly.

Everything is vectorised numpy in double precision; periodic boundaries via
np.roll.

Run (from the repository root)::

    python tools/kh_mcnally_reference/godunov.py --n 256 --t-end 2.0
    python tools/kh_mcnally_reference/godunov.py --n 512 --t-end 2.0 --png

which writes report/reference/kh_mcnally/M_N<n>.csv (columns t,M, every 0.05)
and M_N<n>.json (wall time, steps, scheme parameters); --png adds a density
map at t = 1.5 (rho_N<n>_t1.5.png).

The set-up and the mode amplitude M are those of python/disph/exact/mcnally.py
(imported from the package source next to this file's repository root when
available; a copy of the two formulas is not kept here on purpose).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
#: where the reference tables go (the report's output folder)
OUT = os.path.join(REPO, "report", "reference", "kh_mcnally")


# ---------------------------------------------------------------- state ----
def prim_to_cons(rho, u, v, p, gamma):
    """Conserved (rho, rho u, rho v, E) as a (4, nx, ny) array."""
    return np.stack([rho, rho * u, rho * v, p / (gamma - 1.0) + 0.5 * rho * (u * u + v * v)])


def cons_to_prim(U, gamma):
    """Primitive (rho, u, v, p) as a (4, nx, ny) array."""
    rho = U[0]
    u = U[1] / rho
    v = U[2] / rho
    p = (gamma - 1.0) * (U[3] - 0.5 * rho * (u * u + v * v))
    return np.stack([rho, u, v, p])


# --------------------------------------------------------------- slopes ----
def limited_slope(dl, dr, limiter="mc"):
    """Limited undivided slope from the backward (dl) and forward (dr)
    differences: 'mc' (monotonised central, van Leer 1977), 'vanleer'
    (harmonic) or 'minmod'.  Zero at extrema (dl dr <= 0)."""
    same = dl * dr > 0.0
    if limiter == "mc":
        a = np.minimum(np.minimum(2.0 * np.abs(dl), 2.0 * np.abs(dr)), 0.5 * np.abs(dl + dr))
        return np.where(same, np.copysign(a, dl), 0.0)
    if limiter == "vanleer":
        with np.errstate(divide="ignore", invalid="ignore"):
            s = 2.0 * dl * dr / (dl + dr)
        return np.where(same, s, 0.0)
    if limiter == "minmod":
        return np.where(same, np.copysign(np.minimum(np.abs(dl), np.abs(dr)), dl), 0.0)
    raise ValueError("unknown limiter %r" % (limiter,))


# ----------------------------------------------------------------- HLLC ----
def hllc_flux(rl, unl, utl, pl, rr, unr, utr, pr, gamma):
    """HLLC flux (Toro 2009, section 10.4) through a face with normal velocity
    un and transverse velocity ut.  Returns (F_rho, F_mn, F_mt, F_E)."""
    g1 = gamma - 1.0
    cl = np.sqrt(gamma * pl / rl)
    cr = np.sqrt(gamma * pr / rr)
    sl = np.minimum(unl - cl, unr - cr)
    sr = np.maximum(unl + cl, unr + cr)
    el = pl / g1 + 0.5 * rl * (unl * unl + utl * utl)
    er = pr / g1 + 0.5 * rr * (unr * unr + utr * utr)
    ml = rl * (sl - unl)          # rho_L (S_L - u_L)  (< 0)
    mr = rr * (sr - unr)          # rho_R (S_R - u_R)  (> 0)
    ss = (pr - pl + unl * ml - unr * mr) / (ml - mr)
    left = ss >= 0.0
    # the upwind side's data, chosen once (K = L where S* >= 0, else R)
    rk = np.where(left, rl, rr)
    unk = np.where(left, unl, unr)
    utk = np.where(left, utl, utr)
    pk = np.where(left, pl, pr)
    ek = np.where(left, el, er)
    mk = np.where(left, ml, mr)
    # S_K clipped so that supersonic faces reduce to the plain upwind flux
    sk = np.where(left, np.minimum(sl, 0.0), np.maximum(sr, 0.0))
    skfull = np.where(left, sl, sr)
    # star state U*_K = rho_K (S_K - u_K)/(S_K - S*) [1, S*, ut_K, E_K/rho_K + (S* - u_K)(S* + p_K/(rho_K (S_K - u_K)))]
    fac = mk / (skfull - ss)
    d_rho = fac - rk
    d_mn = fac * ss - rk * unk
    d_mt = fac * utk - rk * utk
    d_e = fac * (ek / rk + (ss - unk) * (ss + pk / mk)) - ek
    f_rho = rk * unk + sk * d_rho
    f_mn = rk * unk * unk + pk + sk * d_mn
    f_mt = rk * unk * utk + sk * d_mt
    f_e = unk * (ek + pk) + sk * d_e
    return f_rho, f_mn, f_mt, f_e


# ----------------------------------------------------------------- step ----
class Euler2D:
    """Periodic 2D Euler solver, unsplit MUSCL-Hancock + HLLC.

    Arrays are indexed [component, i (x), j (y)], cell centres at
    x_i = (i + 1/2) dx, y_j = (j + 1/2) dy on [0, Lx) x [0, Ly).
    """

    def __init__(self, nx, ny, lx=1.0, ly=1.0, gamma=5.0 / 3.0, cfl=0.4, limiter="mc"):
        self.nx, self.ny = int(nx), int(ny)
        self.lx, self.ly = float(lx), float(ly)
        self.dx, self.dy = self.lx / self.nx, self.ly / self.ny
        self.gamma = float(gamma)
        self.cfl = float(cfl)
        self.limiter = limiter
        self.x = (np.arange(self.nx) + 0.5) * self.dx
        self.y = (np.arange(self.ny) + 0.5) * self.dy
        self.X, self.Y = np.meshgrid(self.x, self.y, indexing="ij")
        self.U = None
        self.t = 0.0
        self.steps = 0

    def set_primitive(self, rho, u, v, p):
        shape = (self.nx, self.ny)
        rho, u, v, p = (np.broadcast_to(np.asarray(a, dtype=np.float64), shape) for a in (rho, u, v, p))
        self.U = prim_to_cons(rho, u, v, p, self.gamma)
        self.t = 0.0
        self.steps = 0

    def primitive(self):
        return cons_to_prim(self.U, self.gamma)

    def max_dt(self, W=None):
        W = self.primitive() if W is None else W
        c = np.sqrt(self.gamma * W[3] / W[0])
        sx = np.max(np.abs(W[1]) + c)
        sy = np.max(np.abs(W[2]) + c)
        return self.cfl * min(self.dx / sx, self.dy / sy)

    def step(self, dt, W=None):
        g = self.gamma
        W = self.primitive() if W is None else W
        lim = self.limiter
        # limited slopes (undivided) in x (axis 1) and y (axis 2)
        dwx = limited_slope(W - np.roll(W, 1, axis=1), np.roll(W, -1, axis=1) - W, lim)
        dwy = limited_slope(W - np.roll(W, 1, axis=2), np.roll(W, -1, axis=2) - W, lim)
        rho, u, v, p = W
        ax = 0.5 * dt / self.dx
        ay = 0.5 * dt / self.dy
        # Hancock half step with the primitive-variable equations
        wh = np.empty_like(W)
        wh[0] = rho - ax * (u * dwx[0] + rho * dwx[1]) - ay * (v * dwy[0] + rho * dwy[2])
        wh[1] = u - ax * (u * dwx[1] + dwx[3] / rho) - ay * (v * dwy[1])
        wh[2] = v - ax * (u * dwx[2]) - ay * (v * dwy[2] + dwy[3] / rho)
        wh[3] = p - ax * (u * dwx[3] + g * p * dwx[1]) - ay * (v * dwy[3] + g * p * dwy[2])
        # x faces i+1/2: left = cell i, right = cell i+1
        wl = wh + 0.5 * dwx
        wr = np.roll(wh - 0.5 * dwx, -1, axis=1)
        fr, fu, fv, fe = hllc_flux(wl[0], wl[1], wl[2], wl[3], wr[0], wr[1], wr[2], wr[3], g)
        fx = np.stack([fr, fu, fv, fe])
        # y faces j+1/2: normal velocity v, transverse u
        wl = wh + 0.5 * dwy
        wr = np.roll(wh - 0.5 * dwy, -1, axis=2)
        gr, gv, gu, ge = hllc_flux(wl[0], wl[2], wl[1], wl[3], wr[0], wr[2], wr[1], wr[3], g)
        fy = np.stack([gr, gu, gv, ge])
        self.U = (self.U - (dt / self.dx) * (fx - np.roll(fx, 1, axis=1))
                  - (dt / self.dy) * (fy - np.roll(fy, 1, axis=2)))
        self.t += dt
        self.steps += 1

    def advance_to(self, t_target, callback=None):
        """Step until t == t_target exactly (last step clipped)."""
        while self.t < t_target * (1.0 - 1e-14):
            W = self.primitive()
            if not (np.all(W[0] > 0) and np.all(W[3] > 0)):
                raise FloatingPointError("non-positive density or pressure at t = %g" % self.t)
            dt = min(self.max_dt(W), t_target - self.t)
            self.step(dt, W)
            if callback is not None:
                callback(self)
        self.t = float(t_target) if abs(self.t - t_target) < 1e-12 else self.t


# ------------------------------------------------------- KH (McNally) ----
def _import_mcnally():
    """disph.exact.mcnally from the repository's python/ directory (loaded by path,
    so the C library need not be built to run the reference)."""
    import importlib.util
    path = os.path.join(REPO, "python", "disph", "exact", "mcnally.py")
    spec = importlib.util.spec_from_file_location("_disph_mcnally", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def run_kh(n, t_end=2.0, every=0.05, cfl=0.4, limiter="mc", png=False, png_time=1.5,
           outdir=OUT, tag=None, verbose=True, seed=None):
    mc = _import_mcnally()
    sim = Euler2D(n, n, gamma=mc.GAMMA, cfl=cfl, limiter=limiter)
    rho, vx = mc.initial_conditions(sim.Y)
    seed = mc.SEED_AMPLITUDE if seed is None else float(seed)
    vy = mc.vy_seed(sim.X, seed)
    sim.set_primitive(rho, vx, vy, mc.PRESSURE)
    w = np.full(sim.X.shape, sim.dx * sim.dy)

    def amp():
        W = sim.primitive()
        return mc.mode_amplitude(sim.X, sim.Y, W[2], w)

    n_out = int(round(t_end / every))
    times = [0.0]
    Ms = [amp()]
    mass0 = sim.U[0].sum()
    e0 = sim.U[3].sum()
    t0 = time.perf_counter()
    tag = tag or ("N%d" % n)
    for k in range(1, n_out + 1):
        tk = k * every
        sim.advance_to(tk)
        times.append(tk)
        Ms.append(amp())
        if verbose:
            el = time.perf_counter() - t0
            print("N=%d t=%.2f M=%.6e steps=%d wall=%.1fs" % (n, tk, Ms[-1], sim.steps, el), flush=True)
        if png and abs(tk - png_time) < 1e-9:
            save_density_png(sim, os.path.join(outdir, "rho_%s_t%.1f.png" % (tag, png_time)), tk)
    wall = time.perf_counter() - t0
    csv = os.path.join(outdir, "M_%s.csv" % tag)
    with open(csv, "w") as f:
        f.write("t,M\n")
        for t, m in zip(times, Ms):
            f.write("%.2f,%.10e\n" % (t, m))
    meta = dict(n=n, t_end=t_end, every=every, cfl=cfl, limiter=limiter, gamma=mc.GAMMA, seed=seed,
                scheme="unsplit MUSCL-Hancock, primitive-variable slopes, HLLC (Davis speeds)",
                steps=sim.steps, wall_seconds=round(wall, 1),
                mass_rel_change=float(abs(sim.U[0].sum() - mass0) / mass0),
                energy_rel_change=float(abs(sim.U[3].sum() - e0) / e0),
                numpy=np.__version__, python=sys.version.split()[0],
                command="python tools/kh_mcnally_reference/godunov.py --n %d --t-end %g%s%s%s%s"
                        % (n, t_end, " --limiter %s" % limiter if limiter != "mc" else "",
                           " --seed %g" % seed if seed != mc.SEED_AMPLITUDE else "",
                           " --tag %s" % tag if tag != "N%d" % n else "",
                           " --png" if png else ""))
    with open(os.path.join(outdir, "M_%s.json" % tag), "w") as f:
        json.dump(meta, f, indent=1)
        f.write("\n")
    if verbose:
        print("wrote %s (%d steps, %.1f s)" % (csv, sim.steps, wall))
    return np.array(times), np.array(Ms), meta


def save_density_png(sim, path, t):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rho = sim.primitive()[0]
    fig, ax = plt.subplots(figsize=(4.2, 3.6), dpi=100)
    im = ax.imshow(rho.T, origin="lower", extent=(0, sim.lx, 0, sim.ly), cmap="viridis",
                   vmin=0.95, vmax=2.05, interpolation="nearest")
    ax.set_title("McNally KH, Godunov %dx%d, t = %.1f" % (sim.nx, sim.ny, t), fontsize=9)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    fig.colorbar(im, ax=ax, label="density")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=256, help="cells per side")
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--every", type=float, default=0.05)
    ap.add_argument("--cfl", type=float, default=0.4)
    ap.add_argument("--limiter", default="mc", choices=("mc", "vanleer", "minmod"))
    ap.add_argument("--seed", type=float, default=None,
                    help="v_y seed amplitude (default McNally's 0.01; small values for the linear phase)")
    ap.add_argument("--png", action="store_true", help="density map at t = 1.5")
    ap.add_argument("--outdir", default=OUT)
    ap.add_argument("--tag", default=None, help="output name M_<tag>.csv (default N<n>)")
    ap.add_argument("--time-steps", type=int, default=0,
                    help="only time this many steps and print an estimate of the full run")
    a = ap.parse_args(argv)
    if a.time_steps:
        mc = _import_mcnally()
        sim = Euler2D(a.n, a.n, gamma=mc.GAMMA, cfl=a.cfl, limiter=a.limiter)
        rho, vx = mc.initial_conditions(sim.Y)
        sim.set_primitive(rho, vx, mc.vy_seed(sim.X), mc.PRESSURE)
        dt = sim.max_dt()
        t0 = time.perf_counter()
        for _ in range(a.time_steps):
            sim.step(sim.max_dt())
        per = (time.perf_counter() - t0) / a.time_steps
        print("N=%d: %.3f s/step, dt=%.3e, ~%d steps to t=%g, estimate %.0f s"
              % (a.n, per, dt, a.t_end / dt, a.t_end, per * a.t_end / dt))
        return 0
    run_kh(a.n, a.t_end, a.every, a.cfl, a.limiter, a.png, outdir=a.outdir, tag=a.tag, seed=a.seed)
    return 0


if __name__ == "__main__":
    sys.exit(main())
