"""Blob test (Agertz et al. 2007; disph.scenes.blob) at a small n: the
surviving cloud mass fraction (disph.analysis.blob_surviving_fraction:
rho > 0.64 rho_cloud and u < 0.9 u_wind) against t / tau_KH for SSPH and
DISPH.  The fraction is computed twice: with each formulation's own density
('own') and with the SSPH mass density of the particles (cubic spline, no
grad-h: disph.report.mass_density, 'common'), the same ruler for both.

    python tools/kh_sph/blob.py --n 2 --schemes ssph,disph
"""
import argparse
import json
import sys
import time

import numpy as np

from disph import analysis, report, scenes

AV = {"default": {}, "cd": {"av_switch": 2}}


def run(n, scheme, av, t_end_tau=2.5, samples=10, threads=2):
    sc = scenes.blob(n=n)
    tau = sc.metadata["tau_kh"]
    ctx = sc.make_context(scheme=scheme, threads=threads, **AV[av])
    t0 = time.perf_counter()
    ts, own, common = [], [], []
    ok, msg = True, ""
    try:
        for k in range(0, samples + 1):
            target = t_end_tau * tau * k / samples
            while ctx.stat("time") < target - 1e-9 * max(1.0, target):
                ctx.step(target - ctx.stat("time"))
            if k == 0:
                ctx.compute_density()
            rho, u = ctx.get("rho"), ctx.get("u")
            rc = report.mass_density(sc, ctx.get("pos"), u, ctx.get("h"), threads=threads)
            ts.append(float(ctx.stat("time")))
            own.append(analysis.blob_surviving_fraction(rho, u, sc.mass, sc.metadata))
            common.append(analysis.blob_surviving_fraction(rc, u, sc.mass, sc.metadata))
            print("  %s t/tau = %.2f own %.3f common %.3f (%.0f s)" % (
                scheme, ts[-1] / tau, own[-1], common[-1], time.perf_counter() - t0), flush=True)
    except Exception as e:
        ok, msg = False, "%s: %s" % (type(e).__name__, e)
    rec = {"n": n, "scheme": scheme, "av": av, "N": sc.n,
           "n_cloud": int(sc.metadata["cloud_index"][1] - sc.metadata["cloud_index"][0]),
           "t": ts, "tau_kh": tau, "fraction_own": own, "fraction_common": common,
           "steps": int(ctx.stat("steps")), "wall_s": time.perf_counter() - t0,
           "threads": threads, "ok": ok, "message": msg}
    ctx.close()
    return rec


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--n", type=int, default=2)
    p.add_argument("--schemes", default="ssph,disph")
    p.add_argument("--av", default="default")
    p.add_argument("--t-end-tau", type=float, default=2.5)
    p.add_argument("--samples", type=int, default=10)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", default="report/kh_sph/blob.jsonl")
    a = p.parse_args(argv)
    for av in a.av.split(","):
        for scheme in a.schemes.split(","):
            r = run(a.n, scheme, av, a.t_end_tau, a.samples, a.threads)
            with open(a.out, "a") as f:
                f.write(json.dumps(r) + "\n")
            print("blob n=%d %s %s: N = %d (cloud %d), %d steps, %.0f s; common %s" % (
                a.n, scheme, av, r["N"], r["n_cloud"], r["steps"], r["wall_s"],
                " ".join("%.3f" % x for x in r["fraction_common"])), flush=True)


if __name__ == "__main__":
    sys.exit(main())
