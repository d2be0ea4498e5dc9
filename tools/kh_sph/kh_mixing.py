"""Roll-up of the sharp-interface Kelvin-Helmholtz scenes (kh: contrast 2,
kh8: contrast 8; Saitoh & Makino 2013's set-up) judged by the mixed area of
the colour field (disph.analysis.mixing_fraction: the area fraction where the
mass-weighted SPH mean of the initial-band indicator, on a 128^2 grid, lies
between 0.1 and 0.9) at t = 1, 2, 3, and the seeded mode's amplitude
(disph.analysis.kh_mode_amplitude) every 0.1.

    python tools/kh_sph/kh_mixing.py --scene kh --n 64 --schemes ssph,disph --av default,cd

One JSON line per run goes to --out; the particle positions and colours at
t = 0, 1, 2, 3 to an .npz next to it (for kh_plots.py).
"""
import argparse
import json
import os
import sys
import time

import numpy as np

from disph import analysis, scenes

AV = {"default": {}, "cd": {"av_switch": 2}, "balsara": {"av_balsara": 1}, "mm": {"av_switch": 1},
      "balsara_ngb80": {"av_balsara": 1, "ngb": 80}, "balsara_ngb100": {"av_balsara": 1, "ngb": 100}}


def run(scene_name, n, scheme, av, kernel="cubic", t_end=3.0, threads=2, npz_dir=None):
    sc = scenes.get_scene(scene_name, n=n, t_end=t_end)
    lo, hi = sc.metadata["band_index"]
    colour = np.zeros(sc.n)
    colour[lo:hi] = 1.0
    ctx = sc.make_context(scheme=scheme, kernel=kernel, threads=threads, **AV[av])
    t0 = time.perf_counter()
    d = ctx.density()
    amp = [(0.0, analysis.kh_mode_amplitude(sc.pos, sc.vel, sc.mass, d["rho"]))]
    mix = [(0.0, analysis.mixing_fraction(sc.pos, d["h"], sc.mass, colour))]
    snaps = {"pos_0": sc.pos[:, :2].copy(), "h_0": d["h"]}
    ok, msg = True, ""
    try:
        for k in range(1, int(round(t_end / 0.1)) + 1):
            ts = round(0.1 * k, 10)
            while ctx.stat("time") < ts - 1e-9:
                ctx.step(ts - ctx.stat("time"))
            pos, vel = ctx.get("pos"), ctx.get("vel")
            amp.append((ts, analysis.kh_mode_amplitude(pos, vel, sc.mass, ctx.get("rho"))))
            if abs(ts - round(ts)) < 1e-9:
                hh = ctx.get("h")
                mix.append((ts, analysis.mixing_fraction(pos, hh, sc.mass, colour)))
                snaps["pos_%d" % round(ts)] = pos[:, :2].copy()
                snaps["h_%d" % round(ts)] = hh
    except Exception as e:  # a failed run is recorded, not fatal to the sweep
        ok, msg = False, "%s at t = %.4g: %s" % (type(e).__name__, ctx.stat("time"), e)
    wall = time.perf_counter() - t0
    rec = {"scene": scene_name, "n": n, "scheme": scheme, "av": av, "kernel": kernel,
           "gradh": bool(ctx.get_param("gradh")), "N": sc.n, "steps": int(ctx.stat("steps")),
           "wall_s": wall, "threads": threads, "ok": ok, "message": msg,
           "amplitude": amp, "mixing": mix, "tau_kh": sc.metadata["tau_kh"],
           "growth_rate": sc.metadata["growth_rate"]}
    if npz_dir:
        np.savez_compressed(os.path.join(npz_dir, "%s_n%d_%s_%s_%s.npz" % (
            scene_name, n, scheme, av, kernel)), colour=colour, mass=sc.mass, **snaps)
    ctx.close()
    return rec


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--scene", default="kh")
    p.add_argument("--n", default="64")
    p.add_argument("--schemes", default="ssph,disph")
    p.add_argument("--av", default="default,cd")
    p.add_argument("--kernel", default="cubic")
    p.add_argument("--t-end", type=float, default=3.0)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", default="report/kh_sph/kh_mixing.jsonl")
    p.add_argument("--npz-dir", default="/tmp/khsph_npz")
    a = p.parse_args(argv)
    os.makedirs(a.npz_dir, exist_ok=True)
    for n in [int(x) for x in a.n.split(",")]:
        for av in a.av.split(","):
            for scheme in a.schemes.split(","):
                r = run(a.scene, n, scheme, av, a.kernel, a.t_end, a.threads, a.npz_dir)
                with open(a.out, "a") as f:
                    f.write(json.dumps(r) + "\n")
                A = dict(r["amplitude"])
                print("%s n=%d %-6s %-8s mix %s  amp(1.5)/amp(0)=%.3g wall=%.0fs %s" % (
                    a.scene, n, scheme, av, " ".join("t=%g:%.4f" % tm for tm in r["mixing"]),
                    A.get(1.5, float("nan")) / A[0.0] if 1.5 in A else float("nan"),
                    r["wall_s"], "" if r["ok"] else r["message"]), flush=True)


if __name__ == "__main__":
    sys.exit(main())
