#!/usr/bin/env python3
"""Planar symmetric granite impact (Tillotson, SI): two 1 m slabs meeting at
+-v_imp.  Density and pressure profiles against the Hugoniot state
(disph.exact.hugoniot), the shock distance against time with the Hugoniot shock
speed, and the relative errors per formulation.
Usage: python examples/python/impact_1d.py [--n 400] [--v-imp 1000] [--out DIR]
"""
import os

import numpy as np

import _common
import _eos
from disph import scenes
from disph.analysis import eos as eos_analysis


def main():
    p = _common.parser(__doc__.splitlines()[0], n_default=400, quick_n=100)
    p.add_argument("--v-imp", type=float, default=1000.0, dest="v_imp")
    p.set_defaults(schemes="ssph,gdisph,disph_eos")
    args = _common.resolve(p.parse_args(), "impact_1d", quick_t=None)
    make = lambda: scenes.impact_1d(n=args.n, v_imp=args.v_imp, t_end=args.t_end)  # noqa: E731
    sc = make()
    m = sc.metadata
    times = list(np.linspace(0.4, 1.0, 4) * sc.t_end)
    schemes = args.schemes.split(",")
    states, info = _eos.run_states(make, schemes, times, args.threads)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 3, figsize=(15, 4))
    for s in schemes:
        samples = [(t, eos_analysis.impact_state(st, m, t)) for t, st in states[s][1:]]
        err, extra = eos_analysis.impact_errors(samples, m)
        t, st = states[s][-1]
        o = np.argsort(st["pos"][:, 0])
        axs[0].plot(st["pos"][o, 0], st["rho"][o], ".-", ms=3, lw=0.6, label=s)
        axs[1].plot(st["pos"][o, 0], st["p"][o], ".-", ms=3, lw=0.6, label=s)
        axs[2].plot(1e3 * np.array(extra["shock_times"]), extra["shock_distance"], "o", label=s)
        print(_eos.drift_line(sc, s, info[s]))
        print("%-10s relative errors: rho %.2e  P %.2e  u %.2e  U_s %.2e" % (
            s, err["rho_rel"], err["p_rel"], err["u_rel"], err["us_rel"]))
    axs[0].axhline(m["rho_s"], color="k", ls=":", label="Hugoniot")
    axs[1].axhline(m["p_s"], color="k", ls=":", label="Hugoniot")
    tt = np.linspace(0, sc.t_end, 3)
    axs[2].plot(1e3 * tt, m["shock_speed_lab"] * tt, "k:", label="Hugoniot U_s - v_imp")
    axs[0].set_ylabel("density [kg/m^3]")
    axs[1].set_ylabel("pressure [Pa]")
    axs[2].set_ylabel("shock distance [m]")
    axs[2].set_xlabel("t [ms]")
    for ax in axs[:2]:
        ax.set_xlabel("x [m]")
    for ax in axs:
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle("granite on granite at +-%g m/s, n = %d per metre, t = %.3g ms"
                 % (args.v_imp, args.n, 1e3 * sc.t_end))
    fig.tight_layout()
    path = os.path.join(args.out, "impact_1d_profiles.png")
    fig.savefig(path, dpi=110)
    print(path)


if __name__ == "__main__":
    main()
