"""Sweep of the kh_mcnally M(t) error over formulations, viscosity settings,
kernels and resolutions (issue 9).  Each run appends one JSON line to the
output file, so a sweep can be interrupted and resumed (runs already in the
file are skipped).

    python tools/kh_sph/sweep.py --n 64 --out report/kh_sph/runs.jsonl
    python tools/kh_sph/sweep.py --n 128 --schemes disph,gdisph --av cd,balsara ...
"""
import argparse
import json
import os
import sys

from disph import report

AV = {
    "alpha1": {},                                   # constant alpha = 1 (library default)
    "mm": {"av_switch": 1},                         # Morris & Monaghan (1997)
    "cd": {"av_switch": 2},                         # Cullen & Dehnen (2010)
    "balsara": {"av_balsara": 1},                   # Balsara (1995), alpha = 1
}


def key(rec):
    return (rec["n"], rec["scheme"], rec["kernel"], rec["gradh"], rec["av"], rec["masses"],
            json.dumps(rec.get("extra_params", {}), sort_keys=True))


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--n", default="64")
    p.add_argument("--schemes", default="ssph,disph,gdisph")
    p.add_argument("--gradh", default="0,1")
    p.add_argument("--av", default="alpha1,cd,balsara,mm")
    p.add_argument("--kernels", default="cubic,wendland_c2")
    p.add_argument("--masses", default="lattice")
    p.add_argument("--param", action="append", default=[],
                   help="extra library parameter NAME=VALUE (e.g. av_alpha_min=0.0, ngb=40)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", default="report/kh_sph/runs.jsonl")
    a = p.parse_args(argv)
    extra = {}
    for s in a.param:
        k, v = s.split("=")
        extra[k] = float(v)
    done = set()
    if os.path.exists(a.out):
        with open(a.out) as f:
            for line in f:
                if line.strip():
                    done.add(key(json.loads(line)))
    for n in [int(x) for x in a.n.split(",")]:
        for kernel in a.kernels.split(","):
            for av in a.av.split(","):
                for scheme in a.schemes.split(","):
                    for gradh in [bool(int(x)) for x in a.gradh.split(",")]:
                        for masses in a.masses.split(","):
                            probe = {"n": n, "scheme": scheme, "kernel": kernel, "gradh": gradh,
                                     "av": av, "masses": masses, "extra_params": extra}
                            if key(probe) in done:
                                continue
                            params = dict(AV[av])
                            params.update(extra)
                            r = report.kh_mcnally_run(n, scheme, kernel, gradh, params, masses,
                                                      threads=a.threads)
                            r.update(av=av, extra_params=extra)
                            with open(a.out, "a") as f:
                                f.write(json.dumps(r) + "\n")
                            print("n=%d %-7s %-11s gradh=%d %-8s %s %s err=%.4f (t=%.1f) "
                                  "M(1)=%.4g wall=%.1fs steps=%d %s" % (
                                      n, scheme, kernel, gradh, av, masses, extra, r["error"],
                                      r["t_error"], r["M"][10] if len(r["M"]) > 10 else float("nan"),
                                      r["wall_s"], r["steps"], "" if r["ok"] else r["message"]),
                                  flush=True)


if __name__ == "__main__":
    sys.exit(main())
