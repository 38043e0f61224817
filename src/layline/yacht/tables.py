"""Smooth tables: natural cubic splines on uniform grids, built once and evaluated in compiled code.

The force models tabulate what depends only on the yacht (DSYHS resistance vs Froude number, heel
effects, GZ, sail-set coefficients vs AWA) on uniform grids. Piecewise-linear interpolation would put
kinks in the right-hand side that cost RK4 its fourth order (DESIGN §10), so each table is stored as
the four coefficient rows of a C2 natural cubic spline: on cell i, with f = s - i in [0, 1],
value = a0 + f (a1 + f (a2 + f a3)). Beyond the last node the spline continues linearly with its end
slope; below 0 it holds the first value.
"""

from __future__ import annotations

import numpy as np
from numba import njit


def spline_rows(values: np.ndarray) -> np.ndarray:
    """Coefficient rows (4, n) of the natural cubic spline through ``values`` on the grid 0, 1, ..., n-1."""
    from scipy.interpolate import CubicSpline  # at build time only: importing the tables stays light

    v = np.asarray(values, dtype=float)
    n = v.size
    cs = CubicSpline(np.arange(n, dtype=float), v, bc_type="natural")
    out = np.zeros((4, n))
    # scipy: on [x_i, x_i+1], p = c0 f^3 + c1 f^2 + c2 f + c3 with unit spacing
    out[0, : n - 1] = cs.c[3]
    out[1, : n - 1] = cs.c[2]
    out[2, : n - 1] = cs.c[1]
    out[3, : n - 1] = cs.c[0]
    # the last column keeps the end value and end slope for linear extrapolation
    out[0, n - 1] = v[-1]
    out[1, n - 1] = float(cs(n - 1, 1))
    return out


# explicit signatures: callers pass the row and size as constants, and numba would otherwise compile one
# specialisation per literal value (seven of them, a second each on a cold cache)
@njit("float64(float64[:, ::1], int64, int64, float64)", cache=True, error_model="numpy")
def spline_eval(tab, row0, n, s):
    """Evaluate the spline stored in rows row0..row0+3 of ``tab`` (first ``n`` columns) at grid position s."""
    if s <= 0.0:
        return tab[row0, 0]
    i = int(s)
    if i >= n - 1:
        return tab[row0, n - 1] + (s - (n - 1)) * tab[row0 + 1, n - 1]
    f = s - i
    return tab[row0, i] + f * (tab[row0 + 1, i] + f * (tab[row0 + 2, i] + f * tab[row0 + 3, i]))


@njit("float64(float64[:, :, ::1], int64, int64, int64, float64)", cache=True, error_model="numpy")
def spline_eval_held(tab, k, row0, n, s):
    """Like ``spline_eval`` on ``tab[k]`` of a 3-D table, held constant beyond the last node."""
    if s <= 0.0:
        return tab[k, row0, 0]
    i = int(s)
    if i >= n - 1:
        return tab[k, row0, n - 1]
    f = s - i
    return tab[k, row0, i] + f * (tab[k, row0 + 1, i] + f * (tab[k, row0 + 2, i] + f * tab[k, row0 + 3, i]))
