"""The one-line summary under a curve table: peak net traction and the self-propelled slip.

The self-propelled point (zero net traction) is solved on the model itself (Brent's method
on the net traction between the two grid slips that bracket the sign change), not
interpolated on the slip grid, so it does not move with the grid: linear interpolation gave
0.0226, 0.0269 or 0.0423 for one curve depending on the step, because the net traction is
curved near its zero. Where the model cannot be called again for one slip (a load-transfer
curve, whose load changes with the slip), the value is interpolated and says so.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

import numpy as np

from terramech.errors import OutOfRangeWarning, TerramechError

__all__ = ["self_propelled_slip"]

#: Absolute slip tolerance of the root [-].
SLIP_TOLERANCE = 1e-9


def self_propelled_slip(
    slip: np.ndarray,
    net: np.ndarray,
    net_at: Callable[[float], float] | None,
) -> tuple[float, str] | None:
    """The slip of zero net traction on its rising side, and how it was found.

    Parameters
    ----------
    slip, net : ndarray
        One curve's grid: slip [-] and net traction [N], in any order.
    net_at : callable or None
        ``net_at(s)`` -> net traction [N] of the model at one slip, or None to interpolate.

    Returns
    -------
    (float, str) or None
        The slip [-] and ``"solved"`` or ``"interpolated"``; None where the net traction
        does not rise through zero on the grid.

    Examples
    --------
    >>> s = np.array([0.0, 0.1, 0.2])
    >>> root, how = self_propelled_slip(s, s**2 - 0.01, lambda x: x * x - 0.01)
    >>> round(root, 9), how
    (0.1, 'solved')
    """
    ok = np.isfinite(slip) & np.isfinite(net)
    order = np.argsort(slip[ok])
    s, nt = slip[ok][order], net[ok][order]
    up = np.flatnonzero((nt[:-1] <= 0) & (nt[1:] > 0))
    if not up.size:
        return None
    k = int(up[0])
    if nt[k] == 0.0:
        return float(s[k]), "solved"
    linear = float(s[k] + (s[k + 1] - s[k]) * (0.0 - nt[k]) / (nt[k + 1] - nt[k]))
    if net_at is None:
        return linear, "interpolated"
    from scipy.optimize import brentq  # ~0.3 s to import: only when a root is refined

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OutOfRangeWarning)  # already said for the grid
            root = brentq(net_at, float(s[k]), float(s[k + 1]), xtol=SLIP_TOLERANCE)
    except (ValueError, TerramechError, ArithmeticError):
        return linear, "interpolated"
    return float(root), "solved"
