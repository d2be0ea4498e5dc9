"""The well-posed Kelvin-Helmholtz test of McNally, Lyra & Passy (2012,
ApJS 201, 18; arXiv:1111.1764): smooth initial profiles, the seeded mode's
amplitude M(t), and the grid-code reference M(t) committed with this
repository (report/reference/kh_mcnally/, made by the Godunov solver of
tools/kh_mcnally_reference/).

Set-up (periodic unit box, gamma = 5/3, uniform P = 2.5, rho1 = 1, rho2 = 2,
U1 = +0.5, U2 = -0.5, L = 0.025, rho_m = (rho1 - rho2)/2, U_m = (U1 - U2)/2)::

    0   <= y < 1/4:  rho = rho1 - rho_m exp(( y - 1/4)/L),  v_x = U1 - U_m exp(( y - 1/4)/L)
    1/4 <= y < 1/2:  rho = rho2 + rho_m exp((-y + 1/4)/L),  v_x = U2 + U_m exp((-y + 1/4)/L)
    1/2 <= y < 3/4:  rho = rho2 + rho_m exp(-(3/4 - y)/L),  v_x = U2 + U_m exp(-(3/4 - y)/L)
    3/4 <= y < 1:    rho = rho1 - rho_m exp(-(y - 3/4)/L),  v_x = U1 - U_m exp(-(y - 3/4)/L)
    v_y = 0.01 sin(4 pi x)

The profile is continuous (values rho = 1.5, v_x = 0 at y = 1/4 and 3/4),
symmetric about y = 1/2 and periodic; its y-derivative jumps by
2 (rho_m/L) exp(-1/(4L)) ~ 1.8e-3 at y = 0 and 1/2 (exp(-10) ~ 4.5e-5).

Mode amplitude (McNally et al. 2012): with k = 4 pi and the
distance to the interface of each half, d_i = exp(-k |y_i - 1/4|) for
y_i < 1/2 and exp(-k |(1 - y_i) - 1/4|) for y_i >= 1/2,

    s_i = v_y,i sin(k x_i) d_i,   c_i = v_y,i cos(k x_i) d_i,
    M = 2 sqrt( (sum s_i / sum d_i)^2 + (sum c_i / sum d_i)^2 ),

the sums weighted by cell volume on a grid and by m_i/rho_i for SPH
particles.  A field v_y = A sin(k x + phi) gives M = A, whatever phi and
whatever its y-dependence weighted by d (see tests/python/test_mcnally.py).

Only numpy is needed.
"""
from __future__ import annotations

import os

import numpy as np

GAMMA = 5.0 / 3.0
PRESSURE = 2.5
RHO1, RHO2 = 1.0, 2.0
U1, U2 = 0.5, -0.5
L_SMOOTH = 0.025
SEED_AMPLITUDE = 0.01
K_MODE = 4.0 * np.pi          # two wavelengths in the unit box

#: Linear growth rate (e-folding rate of v_y) of the seeded k = 4 pi mode for
#: these profiles: compressible, periodic box, the mirror class McNally's seed
#: excites (tools/kh_mcnally_reference/linear.py; shooting, rtol 1e-12, and
#: Fourier collocation converging to it as n^-2).  The other class grows at
#: 2.8068, one interface alone on an infinite line at 2.8193.
LINEAR_GROWTH_RATE = 2.83187
#: the vortex-sheet limits L -> 0 for comparison: incompressible
#: k |U1 - U2| sqrt(rho1 rho2)/(rho1 + rho2), and compressible (the Landau 1944 / Miles 1958
#: dispersion relation rho1 Omega1^2/q1 + rho2 Omega2^2/q2 = 0)
SHEET_GROWTH_RATE_INCOMPRESSIBLE = K_MODE * abs(U1 - U2) * np.sqrt(RHO1 * RHO2) / (RHO1 + RHO2)
SHEET_GROWTH_RATE_COMPRESSIBLE = 5.56959


def initial_conditions(y, L=L_SMOOTH, rho1=RHO1, rho2=RHO2, u1=U1, u2=U2):
    """Density and x-velocity of the McNally et al. (2012) profiles at
    heights y (any shape; taken modulo 1).  Returns (rho, v_x)."""
    y = np.mod(np.asarray(y, dtype=np.float64), 1.0)
    rho_m = 0.5 * (rho1 - rho2)
    u_m = 0.5 * (u1 - u2)
    rho = np.empty_like(y)
    vx = np.empty_like(y)
    r1 = y < 0.25
    r2 = (y >= 0.25) & (y < 0.5)
    r3 = (y >= 0.5) & (y < 0.75)
    r4 = y >= 0.75
    e1 = np.exp((y[r1] - 0.25) / L)
    e2 = np.exp((-y[r2] + 0.25) / L)
    e3 = np.exp(-(0.75 - y[r3]) / L)
    e4 = np.exp(-(y[r4] - 0.75) / L)
    rho[r1] = rho1 - rho_m * e1
    vx[r1] = u1 - u_m * e1
    rho[r2] = rho2 + rho_m * e2
    vx[r2] = u2 + u_m * e2
    rho[r3] = rho2 + rho_m * e3
    vx[r3] = u2 + u_m * e3
    rho[r4] = rho1 - rho_m * e4
    vx[r4] = u1 - u_m * e4
    return rho, vx


def vy_seed(x, amplitude=SEED_AMPLITUDE):
    """The seed v_y = 0.01 sin(4 pi x)."""
    return amplitude * np.sin(K_MODE * np.asarray(x, dtype=np.float64))


def mode_weight(y):
    """d(y) = exp(-4 pi |y - 1/4|) for y < 1/2, exp(-4 pi |(1 - y) - 1/4|)
    for y >= 1/2 (y taken modulo 1)."""
    y = np.mod(np.asarray(y, dtype=np.float64), 1.0)
    yy = np.where(y < 0.5, y, 1.0 - y)
    return np.exp(-K_MODE * np.abs(yy - 0.25))


def mode_amplitude(x, y, vy, weights=None):
    """McNally et al. (2012) amplitude M of the k = 4 pi mode of v_y.

    x, y, vy: arrays of equal shape (cell centres or particle positions and
    the y-velocity there); weights: cell volumes (grid) or m/rho (SPH
    particles), None for equal weights.  Returns a float."""
    x = np.asarray(x, dtype=np.float64).ravel()
    y = np.asarray(y, dtype=np.float64).ravel()
    vy = np.asarray(vy, dtype=np.float64).ravel()
    if not (x.shape == y.shape == vy.shape):
        raise ValueError("x, y and vy must have the same number of entries")
    if weights is None:
        w = np.ones_like(x)
    else:
        w = np.asarray(weights, dtype=np.float64)
        w = np.full_like(x, float(w)) if w.ndim == 0 else w.ravel()
        if w.shape != x.shape:
            raise ValueError("weights must be a scalar or match x in size")
    d = w * mode_weight(y)
    dsum = d.sum()
    s = np.sum(vy * np.sin(K_MODE * x) * d) / dsum
    c = np.sum(vy * np.cos(K_MODE * x) * d) / dsum
    return float(2.0 * np.hypot(s, c))


def reference_directory():
    """Where the committed reference tables live: $DISPH_KH_REFERENCE, else
    report/reference/kh_mcnally/ of the source tree this module sits in."""
    env = os.environ.get("DISPH_KH_REFERENCE")
    if env:
        return env
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.abspath(os.path.join(here, "..", "..", "..", "report", "reference", "kh_mcnally"))


def load_reference(directory=None):
    """The grid-code reference M(t) tables (report/reference/kh_mcnally/M_N<n>.csv,
    columns t,M).  Returns {n: (t, M)} with numpy arrays, n the cells per side."""
    directory = reference_directory() if directory is None else directory
    out = {}
    try:
        names = sorted(os.listdir(directory))
    except OSError as exc:
        raise FileNotFoundError("no KH reference directory %r (set $DISPH_KH_REFERENCE)" % directory) from exc
    for name in names:
        if name.startswith("M_N") and name.endswith(".csv"):
            try:
                n = int(name[3:-4])
            except ValueError:
                continue
            tab = np.loadtxt(os.path.join(directory, name), delimiter=",", skiprows=1, ndmin=2)
            out[n] = (tab[:, 0].copy(), tab[:, 1].copy())
    if not out:
        raise FileNotFoundError("no M_N<n>.csv tables in %r" % directory)
    return dict(sorted(out.items()))
