"""Pelvis-height primitives of seed 001 section 4.1 (eqs. 26-31).

- ``smooth_max(a, b)``: eq. (31), the smooth maximum that combines the two legs'
  height errors in eq. (30), ``z = l - smooth_max(l - z_p, l - z_q)``;
- ``line_height(...)``: eqs. (27)-(28), where the world vertical through the 3LP pelvis,
  ``x - X = tan(phi) (z - Z)``, ``y = Y`` (slope frame), meets an ellipsoid
  ``((x - cx)/ax)^2 + (y/ay)^2 + ((z - cz)/az)^2 = 1`` such as eq. (26)'s
  ``((x - 2 Delta)/(l + 2 Delta))^2 + (y/l)^2 + (z/(l + Delta))^2 = 1``.

How the arcs are placed and mixed (eqs. 19-25, 29-30) is in ``character.conversion``.
``COP_TRAVEL``: the CoP moves over this share of the foot length around its middle (the
authors' ``l5 = 0.6`` foot length).
"""

from __future__ import annotations

import math

__all__ = ["COP_TRAVEL", "line_height", "smooth_max"]

COP_TRAVEL = 0.6  # CoP travel over the foot length (the authors' l5 = 0.6 foot length)


def smooth_max(a: float, b: float) -> float:
    """Eq. (31): a smooth maximum that is never below ``max(a, b)``."""
    if a >= 0.0 and b >= 0.0:
        return math.sqrt(a * a + b * b)
    if b < 0.0 <= a:
        return a
    if a < 0.0 <= b:
        return b
    return a + b + math.sqrt(a * a + b * b)


def line_height(X: float, Y: float, Z: float, tan_phi: float, cx: float, cz: float,
                ax: float, ay: float, az: float) -> float:
    """Height [m] where the world vertical through the 3LP hip meets an ellipsoid.

    ``(X, Y, Z)`` is the 3LP hip relative to a ground point (slope frame), the line is
    ``x = X + tan(phi) (z - Z)``, ``y = Y`` (eq. 27) and the ellipsoid
    ``((x - cx)/ax)^2 + (y/ay)^2 + ((z - cz)/az)^2 = 1`` (eq. 26 with ``cx = 2 Delta``,
    ``ax = l + 2 Delta``, ``ay = l``, ``az = l + Delta``, ``cz = 0``).  The upper root of
    eq. (28); a line that misses the ellipsoid gets its closest approach (never NaN).
    """
    r = 1.0 - (Y / ay) ** 2
    if r < 0.0:
        r = 0.0
    e = X - tan_phi * Z + tan_phi * cz - cx
    iax2 = 1.0 / (ax * ax)
    A = tan_phi * tan_phi * iax2 + 1.0 / (az * az)
    B = 2.0 * e * tan_phi * iax2
    C = e * e * iax2 - r
    disc = B * B - 4.0 * A * C
    if disc < 0.0:
        disc = 0.0
    return cz + (-B + math.sqrt(disc)) / (2.0 * A)
