#!/usr/bin/env python3
"""Linear growth rate of the seeded k = 4 pi mode of the McNally, Lyra &
Passy (2012) Kelvin-Helmholtz set-up (python/disph/exact/mcnally.py): the
compressible Euler equations linearised about rho0(y), U(y) = v_x0(y),
uniform P0 = 2.5, gamma = 5/3, with perturbations f(y) exp(i k x + sigma t):

    sigma u = -i k U u - U' v - i k p / rho0
    sigma v = -i k U v - p' / rho0
    sigma p = -i k U p - gamma P0 (i k u + v')

(the density perturbation follows from these and does not feed back, since
P0 is uniform and there is no gravity).  Two independent solutions:

1. ``box``: the full periodic profile on [0, 1) (both interfaces), Fourier
   collocation in y with n points, a 3n x 3n standard eigenproblem solved by
   scipy.linalg.eig; sigma = the eigenvalue of largest real part.  Converged
   by doubling n.
2. ``shoot``: one interface on an infinite line (the profile about y = 1/4,
   s = y - 1/4; rho -> rho1, U -> U1 for s -> -inf, rho2, U2 for s -> +inf),
   eliminating u:

       v' = i k U' v / Omega - p (Omega / (gamma P0) + k^2 / (rho0 Omega)),
       p' = -rho0 Omega v,                 Omega = sigma + i k U(y),

   integrated from the decaying far-field solutions exp(-+ q s),
   q^2 = k^2 + Omega^2 / c^2, to s = 0 from both sides; sigma is the root of
   the Wronskian v_+ p_- - v_- p_+ (scipy.optimize.fsolve on Re, Im).
   For L -> 0 it must tend to the compressible vortex sheet,

       rho1 Omega1^2 / q1 + rho2 Omega2^2 / q2 = 0,

   which lies below the incompressible sheet
   sigma = k |dU| sqrt(rho1 rho2) / (rho1 + rho2) = 5.9238.

Run (from the repository root)::

    python tools/kh_mcnally_reference/linear.py            # table, ~1 min
    python tools/kh_mcnally_reference/linear.py --fit report/reference/kh_mcnally/M_N512.csv
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np
from scipy import linalg, optimize
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))

GAMMA = 5.0 / 3.0
P0 = 2.5
RHO1, RHO2 = 1.0, 2.0
U1, U2 = 0.5, -0.5
K = 4.0 * np.pi
L0 = 0.025


# ------------------------------------------------------------ profiles ----
def box_profile(y, L=L0):
    """rho0, U, dU/dy of the periodic McNally profile (y in [0, 1))."""
    rm, um = 0.5 * (RHO1 - RHO2), 0.5 * (U1 - U2)
    y = np.asarray(y, dtype=float)
    rho = np.empty_like(y)
    u = np.empty_like(y)
    du = np.empty_like(y)
    for lo, hi, sgn_e, base_r, sr, base_u, su in (
            (0.00, 0.25, +1, RHO1, -1, U1, -1),
            (0.25, 0.50, -1, RHO2, +1, U2, +1),
            (0.50, 0.75, +1, RHO2, +1, U2, +1),
            (0.75, 1.00, -1, RHO1, -1, U1, -1)):
        m = (y >= lo) & (y < hi)
        centre = 0.25 if hi <= 0.5 else 0.75
        e = np.exp(sgn_e * (y[m] - centre) / L)
        rho[m] = base_r + sr * rm * e
        u[m] = base_u + su * um * e
        du[m] = su * um * e * sgn_e / L
    return rho, u, du


def sheet_profile(s, L):
    """rho0, U, dU/ds about the y = 1/4 interface on an infinite line."""
    rm, um = 0.5 * (RHO1 - RHO2), 0.5 * (U1 - U2)
    s = np.asarray(s, dtype=float)
    e = np.exp(-np.abs(s) / L)
    below = s < 0
    rho = np.where(below, RHO1 - rm * e, RHO2 + rm * e)
    u = np.where(below, U1 - um * e, U2 + um * e)
    du = -um * e / L  # same expression on both sides
    return rho, u, du


# --------------------------------------------------- 1. periodic box ----
def fourier_diff_matrix(n, length=1.0):
    """First-derivative Fourier collocation matrix on n (even) equispaced
    points of a periodic interval (Trefethen, Spectral Methods in MATLAB, ch. 3)."""
    if n % 2:
        raise ValueError("n must be even")
    h = 2.0 * np.pi / n
    j = np.arange(n)
    diff = j[:, None] - j[None, :]
    with np.errstate(divide="ignore"):
        col = 0.5 * (-1.0) ** diff / np.tan(0.5 * h * diff)
    col[diff == 0] = 0.0
    return col * (2.0 * np.pi / length)


def box_operator(n, L=L0, k=K):
    y = (np.arange(n) + 0.5) / n
    rho, u, du = box_profile(y, L)
    D = fourier_diff_matrix(n)
    I = np.eye(n)
    ik = 1j * k
    Z = np.zeros((n, n))
    A = np.block([
        [np.diag(-ik * u), np.diag(-du), np.diag(-ik / rho)],
        [Z, np.diag(-ik * u), -D / rho[:, None]],
        [-GAMMA * P0 * ik * I, -GAMMA * P0 * D, np.diag(-ik * u)],
    ])
    return A, y


def box_growth(n, L=L0, k=K, nmodes=2):
    """The nmodes eigenvalues of largest real part (sorted, descending)."""
    A, _ = box_operator(n, L, k)
    ev = linalg.eigvals(A, overwrite_a=True, check_finite=False)
    ev = ev[np.argsort(-ev.real)]
    return ev[:nmodes]


def _box_rhs(y, z, sigma, L, k):
    rho, u, du = box_profile(np.array([y]), L)
    rho, u, du = rho[0], u[0], du[0]
    om = sigma + 1j * k * u
    v, p = z
    return [1j * k * du * v / om - p * (om / (GAMMA * P0) + k * k / (rho * om)), -rho * om * v]


def box_shoot_residual(sigma, parity, L=L0, k=K, rtol=1e-11, atol=1e-14):
    """Mirror-symmetric modes of the periodic box.  The profile is even about
    y = 0 and y = 1/2, and (u, v, p)(y) -> (u, -v, p)(1 - y) maps solutions to
    solutions, so every mode has v(0) = v(1/2) = 0 (parity 'v0') or
    p(0) = p(1/2) = 0 (parity 'p0'; McNally's seed, v_y even about y = 1/2,
    with u = p = 0, belongs to this class).  Integrates 0 -> 1/4 -> 1/2 (a
    restart at the interface, where U'' jumps) and returns the normalised
    end value that must vanish."""
    z = np.array([0.0, 1.0] if parity == "v0" else [1.0, 0.0], dtype=complex)
    for a, b in ((0.0, 0.25), (0.25, 0.5)):
        sol = solve_ivp(_box_rhs, (a, b), z, args=(sigma, L, k), rtol=rtol, atol=atol, method="DOP853")
        z = sol.y[:, -1]
    v, p = z
    # v and p scale differently (p ~ rho Omega v / k): compare in those units
    vs = v * (RHO1 + RHO2) * 0.5 * abs(sigma) / k
    val = vs if parity == "v0" else p
    return val / np.hypot(abs(vs), abs(p))


def box_shoot_growth(parity, guess, L=L0, k=K, **kw):
    def f(xy):
        r = box_shoot_residual(xy[0] + 1j * xy[1], parity, L, k, **kw)
        return [r.real, r.imag]
    sol, info, ier, msg = optimize.fsolve(f, [guess.real, guess.imag], full_output=True, xtol=1e-12)
    if ier != 1:
        raise RuntimeError("box shooting (%s) did not converge: %s" % (parity, msg))
    return sol[0] + 1j * sol[1]


# --------------------------------------------------- 2. one interface ----
def _far_q(sigma, rho, u, k):
    om = sigma + 1j * k * u
    c2 = GAMMA * P0 / rho
    q = np.sqrt(k * k + om * om / c2 + 0j)
    if q.real < 0:
        q = -q
    return q, om


def _rhs(s, z, sigma, L, k):
    rho, u, du = sheet_profile(s, L)
    om = sigma + 1j * k * u
    v, p = z
    dv = 1j * k * du * v / om - p * (om / (GAMMA * P0) + k * k / (rho * om))
    dp = -rho * om * v
    return [dv, dp]


def wronskian(sigma, L, k=K, span=40.0, rtol=1e-11, atol=1e-14):
    """v_+ p_- - v_- p_+ at s = 0, both solutions normalised to p = 1 at
    their far end s = +-span L (span L >= 2/k enforced)."""
    S = max(span * L, 2.0 / k)
    # upper side: p ~ exp(-q2 s), v = q2 p / (rho2 Omega2)
    q2, om2 = _far_q(sigma, RHO2, U2, k)
    z2 = np.array([q2 / (RHO2 * om2), 1.0], dtype=complex)
    # lower side: p ~ exp(+q1 s), v = -q1 p / (rho1 Omega1)
    q1, om1 = _far_q(sigma, RHO1, U1, k)
    z1 = np.array([-q1 / (RHO1 * om1), 1.0], dtype=complex)
    up = solve_ivp(_rhs, (S, 0.0), z2, args=(sigma, L, k), rtol=rtol, atol=atol, method="DOP853")
    lo = solve_ivp(_rhs, (-S, 0.0), z1, args=(sigma, L, k), rtol=rtol, atol=atol, method="DOP853")
    vp, pp = up.y[:, -1]
    vm, pm = lo.y[:, -1]
    # scale-free: divide by the product of norms
    return (vp * pm - vm * pp) / (np.hypot(abs(vp), abs(pp)) * np.hypot(abs(vm), abs(pm)))


def shoot_growth(L, k=K, guess=None, **kw):
    g = sheet_compressible(k) if guess is None else guess

    def f(xy):
        w = wronskian(xy[0] + 1j * xy[1], L, k, **kw)
        return [w.real, w.imag]

    sol, info, ier, msg = optimize.fsolve(f, [g.real, g.imag], full_output=True, xtol=1e-12)
    if ier != 1:
        raise RuntimeError("shooting did not converge for L = %g: %s" % (L, msg))
    return sol[0] + 1j * sol[1]


def sheet_incompressible(k=K):
    """sigma of the incompressible vortex sheet (growth rate and frequency)."""
    re = k * abs(U1 - U2) * np.sqrt(RHO1 * RHO2) / (RHO1 + RHO2)
    im = -k * (RHO1 * U1 + RHO2 * U2) / (RHO1 + RHO2)
    return re + 1j * im


def sheet_compressible(k=K):
    """Root of rho1 Omega1^2/q1 + rho2 Omega2^2/q2 = 0 near the incompressible one."""
    def f(xy):
        s = xy[0] + 1j * xy[1]
        q1, o1 = _far_q(s, RHO1, U1, k)
        q2, o2 = _far_q(s, RHO2, U2, k)
        val = (RHO1 * o1 * o1 / q1 + RHO2 * o2 * o2 / q2) / (k * k)
        return [val.real, val.imag]
    g = sheet_incompressible(k)
    sol = optimize.fsolve(f, [g.real, g.imag], xtol=1e-13)
    return sol[0] + 1j * sol[1]


# --------------------------------------------- linear initial-value M(t) ----
def linear_mode_amplitude(times, n=512, L=L0, k=K, seed=0.01):
    """M(t) of the linearised problem started from McNally's seed
    (u = p = 0, v_y = seed sin(k x), i.e. v-hat = -i seed), on the periodic
    box with n Fourier points: q(t) = exp(A t) q(0) (scipy expm_multiply).
    With v_y = Re(v-hat(y) e^{ikx}) the amplitude of disph.exact.mcnally reduces to
    M = |sum_j d_j v-hat_j| / sum_j d_j (d_j the y-weights)."""
    from scipy.sparse.linalg import expm_multiply
    A, y = box_operator(n, L, k)
    q0 = np.zeros(3 * n, dtype=complex)
    q0[n:2 * n] = -1j * seed
    yy = np.where(y < 0.5, y, 1.0 - y)
    d = np.exp(-k * np.abs(yy - 0.25))
    times = np.asarray(times, dtype=float)
    dt = np.diff(times)
    if not (np.allclose(dt, dt[0]) and times[0] == 0.0):
        raise ValueError("times must be equispaced from 0")
    q = expm_multiply(A, q0, start=0.0, stop=times[-1], num=len(times), endpoint=True)
    v = q[:, n:2 * n]
    return np.abs(v @ d) / d.sum()


# ------------------------------------------------------------- fitting ----
def fit_growth(t, M, t0, t1):
    """Least-squares slope of ln M over t0 <= t <= t1."""
    t = np.asarray(t)
    M = np.asarray(M)
    m = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    return float(np.polyfit(t[m], np.log(M[m]), 1)[0])


def main(argv=None):
    ap = argparse.ArgumentParser(description="linear KH growth rate for the McNally et al. (2012) profile")
    ap.add_argument("--box-n", type=int, nargs="*", default=[128, 256, 512, 1024],
                    help="Fourier collocation points for the periodic-box eigenproblem")
    ap.add_argument("--L", type=float, nargs="*", default=[0.1, 0.05, 0.025, 0.0125, 0.00625, 0.003125, 0.0015625, 0.00078125],
                    help="smoothing lengths for the single-interface shooting")
    ap.add_argument("--fit", nargs="*", default=[], help="M(t) CSV files to fit (t,M)")
    ap.add_argument("--window", type=float, nargs=2, default=[0.5, 1.0])
    ap.add_argument("--linear-ivp", type=int, nargs="*", default=[],
                    help="also integrate the linear initial-value problem on boxes of these n")
    ap.add_argument("--linear-csv", default=None, help="write the (last) linear M(t) here")
    a = ap.parse_args(argv)

    inc = sheet_incompressible()
    com = sheet_compressible()
    print("vortex sheet, incompressible: sigma = %.6f (omega_i %.6f)" % (inc.real, inc.imag))
    print("vortex sheet, compressible  : sigma = %.6f (omega_i %.6f)" % (com.real, com.imag))

    print("\n1. periodic box, L = %g, Fourier collocation:" % L0)
    for n in a.box_n:
        t0 = time.perf_counter()
        ev = box_growth(n)
        print("   n = %5d: sigma_1 = %.8f %+.8fi, sigma_2 = %.8f %+.8fi  (%.1f s)"
              % (n, ev[0].real, ev[0].imag, ev[1].real, ev[1].imag, time.perf_counter() - t0))

    print("\n1b. periodic box, L = %g, shooting on [0, 1/2] by mirror parity:" % L0)
    guess = box_growth(256)
    for parity, g in (("p0", guess[0]), ("v0", guess[1])):
        r = [box_shoot_growth(parity, g, rtol=rt) for rt in (1e-10, 1e-12)]
        print("   parity %s (%s): sigma = %.8f %+.8fi  (rtol 1e-10: %.8f)"
              % (parity, "p(0) = p(1/2) = 0, McNally's seed" if parity == "p0" else "v(0) = v(1/2) = 0",
                 r[1].real, r[1].imag, r[0].real))

    print("\n2. one interface, shooting (span 40 L, rtol 1e-11), continued from the sheet in L:")
    want = sorted(a.L) or [L0]
    ladder = np.geomspace(min(want) / 4, max(want), 60)
    ladder = np.unique(np.concatenate([ladder, want]))
    guess = None
    found = {}
    for L in ladder:
        guess = shoot_growth(L, guess=guess)
        found[L] = guess
    for L in want:
        s = found[L]
        s2 = shoot_growth(L, guess=s, span=60.0, rtol=1e-12)
        print("   L = %-9g kL = %.4f: sigma = %.8f %+.8fi   (span 60 L, rtol 1e-12: %.8f)  "
              "sigma/sheet_c = %.4f, sigma/sheet_i = %.4f"
              % (L, K * L, s.real, s.imag, s2.real, s.real / com.real, s.real / inc.real))

    if a.linear_ivp:
        times = np.round(np.arange(0, 40 + 1) * 0.05, 10)
        for n in a.linear_ivp:
            t0 = time.perf_counter()
            Ml = linear_mode_amplitude(times, n)
            print("\nlinear initial-value M(t), seed 0.01, box n = %d (%.1f s):" % (n, time.perf_counter() - t0))
            print("   " + " ".join("%.2f:%.5e" % (t, m) for t, m in zip(times, Ml)))
            if a.linear_csv:
                with open(a.linear_csv, "w") as f:
                    f.write("t,M\n")
                    for t, m in zip(times, Ml):
                        f.write("%.2f,%.10e\n" % (t, m))
                print("   wrote %s" % a.linear_csv)

    for path in a.fit:
        tab = np.loadtxt(path, delimiter=",", skiprows=1)
        r = fit_growth(tab[:, 0], tab[:, 1], *a.window)
        print("\nfit %s over t in [%g, %g]: sigma = %.4f" % (path, a.window[0], a.window[1], r))
        dl = np.gradient(np.log(tab[:, 1]), tab[:, 0])
        print("   local d ln M / dt: " + " ".join("%.2f:%.3f" % (t, d) for t, d in zip(tab[:, 0], dl)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
