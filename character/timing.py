"""Phase polynomials of the kinematic conversion (seed 001 section 4, Fig. 5A-D).

All four are cubic Hermite pieces of the stride time ``t`` [s] (``0 <= t <= T``,
``T = t_ds + t_ss``), history-free:

- ``alpha(t)``: ``-t`` on ``[0, t_ds]``, then a cubic from ``-t_ds`` to 0 at ``T`` with
  slopes -1 and -1 (eq. 21: ``p + alpha pdot`` has zero time derivative at ``t = 0, T``);
- ``beta(t)``: a cubic ``0 -> -2 t_ds`` on ``[0, t_ds]`` (slopes -1, -2), then a cubic
  ``-2 t_ds -> 0`` on ``[t_ds, T]`` (slopes -2, -1): the faster swing knee target (eq. 33);
- ``gamma(t)``: 0 in double support, then a smooth step 0 -> 1 with zero end slopes
  (the fixed mixture of eq. 24);
- ``delta(x)``: the cubic through (-1, -0.2), (0, 0), (1, 1) with zero slope at -1 that
  maps the normalized CoP to the ellipse offset of eq. (25),
  ``delta(x) = 0.1 x^3 + 0.4 x^2 + 0.5 x``.
"""

from __future__ import annotations

__all__ = ["EPSILON", "alpha", "beta", "delta", "gamma", "hermite"]

EPSILON = 0.2  # heel-side depth of delta: delta(-1) = -EPSILON (seed 001, Fig. 5D)


def hermite(t: float, t0: float, t1: float, y0: float, y1: float, m0: float,
            m1: float) -> float:
    """Cubic Hermite interpolation on ``[t0, t1]`` with values ``y`` and slopes ``m``."""
    h = t1 - t0
    if h <= 0.0:
        return y1
    s = min(max((t - t0) / h, 0.0), 1.0)
    s2 = s * s
    s3 = s2 * s
    return ((2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * m0
            + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * h * m1)


def alpha(t: float, t_ds: float, t_ss: float) -> float:
    """``alpha(t)`` [s] of eq. (21): ``-t`` in double support, cubic to 0 at ``T``."""
    if t <= t_ds:
        return -t
    return hermite(t, t_ds, t_ds + t_ss, -t_ds, 0.0, -1.0, -1.0)


def beta(t: float, t_ds: float, t_ss: float) -> float:
    """``beta(t)`` [s] of eq. (33): about twice ``alpha`` with the same end slopes."""
    if t <= t_ds:
        return hermite(t, 0.0, t_ds, 0.0, -2.0 * t_ds, -1.0, -2.0)
    return hermite(t, t_ds, t_ds + t_ss, -2.0 * t_ds, 0.0, -2.0, -1.0)


def gamma(t: float, t_ds: float, t_ss: float) -> float:
    """``gamma(t)`` of eq. (24): 0 in double support, smooth step to 1 at ``T``."""
    if t <= t_ds:
        return 0.0
    return hermite(t, t_ds, t_ds + t_ss, 0.0, 1.0, 0.0, 0.0)


def delta(x: float) -> float:
    """``delta(x)`` of eq. (25) for the normalized CoP ``x`` in [-1, 1]."""
    x = min(max(x, -1.0), 1.0)
    return ((0.1 * x + 0.4) * x + 0.5) * x
