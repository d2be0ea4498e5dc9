"""Hydrostatic balance of a layered lattice in the SPH of one formulation.

A stratified state P(y) that balances gravity analytically is not in balance
in SPH: the SPH pressure gradient of a lattice differs from the analytic one
where the profile has a kink (a contact between two densities) or where a
wall of particles ends.  :func:`balance_rows` finds, for a lattice made of
rows of identical particles (the same y, mass and u in every column,
periodic in x), per-row u for which the SPH acceleration of the formulation
itself vanishes,

    a_y(row r) = 0   for every row whose kernel support stays inside the lattice,

closest to the given (analytic) profile.  It is solved by Newton's method
(least-norm steps) with a finite-difference Jacobian in a narrow periodic
strip of the lattice (every row is uniform in x, so a strip of a few columns
gives the same sums as the full width, up to the order of the additions).
Every library parameter that changes the forces (formulation, kernel,
neighbour number, grad-h, h constraint, GDISPH's zeta, ...) changes the
answer, so the balance is solved per set of parameters; the number-density h
(the default) depends on the positions only.

SSPH's P = (gamma - 1) rho u is linear in u (rho from the positions), so
Newton converges in one step; DISPH's and GDISPH's smoothed pressures make the
system quadratic, and three or four steps take the residual to round-off.

The balanced profile carries a row-to-row alternation of u, to which the SPH
gradient (antisymmetric in the row offset) is blind away from the contact:
the contact between two masses needs it, and the uniform layers carry it to
the walls.  For DISPH and GDISPH it is O(1/n) (Rayleigh-Taylor, Wendland C6
with 80 neighbours: at most 2.0e-2, 1.2e-2, 6.3e-3 of u at n = 32, 64, 128
for DISPH, about 1.5 times that for GDISPH); for SSPH it is up to 39 % at
every n: SSPH's force at a contact of unequal masses is wrong by
O(P / (rho h)) (56 g with the pressure continuous, 65 g with the analytic u,
Wendland C4, n = 64), and only that alternation cancels it.
"""
from __future__ import annotations

import numpy as np

#: relative step of the finite-difference Jacobian
FD_STEP = 1e-7


def strip_columns(columns, reach_cols, minimum=12):
    """The fewest columns of a periodic strip that tiles `columns` exactly
    (a divisor of it) and is wider than twice the kernel support plus one
    (the library needs 2h below half a periodic box): at least `minimum`."""
    need = max(int(minimum), 2 * int(np.ceil(reach_cols)) + 2)
    for c in range(1, columns + 1):
        if columns % c == 0 and c >= need:
            return c
    return columns


def _row_accelerations(make_ctx, u_rows, ncol):
    ctx = make_ctx(np.repeat(u_rows, ncol))
    try:
        ctx.compute_density()
        ctx.compute_forces()
        ay = ctx.get("acc")[:, 1].reshape(-1, ncol)
        h = ctx.get("h").reshape(-1, ncol)
    finally:
        ctx.close()
    return ay.mean(axis=1), h.max(axis=1)


def balance_rows(y, u0, make_ctx, ncol, max_iter=12, log=None):
    """Per-row u in hydrostatic balance (see the module docstring).

    y : (R,) row heights, ascending
    u0 : (R,) the analytic profile, the starting point
    make_ctx : u_particles -> a Context of the strip (R rows x ncol columns,
        row-major, all particles free) with those u; closed by the caller
    Returns (u (R,), info dict: residual (max |a_y| over the balanced rows),
    iterations, edge rows mask, history of residuals).

    The rows whose support (2h) reaches past the last row (the outer edge of
    a wall) have no equation: their SPH density lacks the particles beyond.
    Every row's u is an unknown, so the system is underdetermined by the
    number of edge rows, and each Newton step takes the solution closest to
    the analytic profile (least squares in u / u0 - 1): the edge rows absorb
    the edge.  (Holding the edge rows at the analytic u instead makes the
    system square, and its solution carries a larger alternation of u.)"""
    y = np.asarray(y, dtype=float)
    u0 = np.asarray(u0, dtype=float)
    u = u0.copy()
    R = y.size
    ay, h = _row_accelerations(make_ctx, u, ncol)
    edge = (y - y[0] < 2.0 * h) | (y[-1] - y < 2.0 * h)
    eq = np.flatnonzero(~edge)
    d = np.min(np.diff(y))
    # a_y of row r depends on u within two supports (the neighbours' smoothed
    # pressure): rows perturbed together are more than four supports apart
    reach = int(np.ceil(2.0 * 2.0 * h.max() / d)) + 1
    colours = 2 * reach + 1
    hist = [float(np.max(np.abs(ay[eq])))]
    best_u, best_res = u.copy(), hist[0]
    for it in range(max_iter):
        # J[e, s] = d a_y(eq row e) / d (u_s / u0_s)
        J = np.zeros((eq.size, R))
        for c in range(colours):
            sel = np.arange(c, R, colours)
            du = FD_STEP * u[sel]
            up = u.copy()
            up[sel] += du
            ayp, _ = _row_accelerations(make_ctx, up, ncol)
            diff = ayp - ay
            for s, ds in zip(sel, du):
                rows = np.arange(max(0, s - reach), min(R, s + reach + 1))
                rows = rows[~edge[rows]]
                J[np.searchsorted(eq, rows), s] = diff[rows] / ds * u0[s]
        # the step dz (z = u / u0 - 1) with J dz = -a_y that makes |z + dz| least
        z = u / u0 - 1.0
        znew = np.linalg.lstsq(J, J @ z - ay[eq], rcond=None)[0]
        u = u0 * (1.0 + znew)
        if np.any(u <= 0):
            raise RuntimeError("hydrostatic balance: u <= 0 in iteration %d" % it)
        ay, _ = _row_accelerations(make_ctx, u, ncol)
        res = float(np.max(np.abs(ay[eq])))
        hist.append(res)
        if log:
            log("balance iteration %d: max |a_y| = %.3e" % (it + 1, res))
        if res < best_res:
            best_u, best_res = u.copy(), res
        # stop at round-off: no further gain
        if len(hist) >= 3 and res >= 0.5 * hist[-2] and res < 1e-9:
            break
    return best_u, {"residual": best_res, "iterations": len(hist) - 1, "edge": edge,
                    "history": hist}
