"""Pelvis height from the 3LP state (seed 001 section 4.1, eqs. 19-31).

Everything here is in the slope frame (x up the slope, y left, z normal to the slope) and
for one leg at a time, except the mixtures at the end:

- eq. (19): ``p = P(x_stance - x_pelvis) + [0, d w/2]``, ``q = P(x_swing - x_pelvis) -
  [0, d w/2]`` are the feet relative to their hips;
- eq. (20): the normalized CoP ``n_p = clip((q_x - p_x)/l, -1, 1)`` (-1 heel, +1 toe),
  ``n_q = -n_p``; the CoP moves over ``COP_TRAVEL`` of the foot length around its middle;
- eq. (21): ``pbar = p + alpha(t) pdot``, ``qbar = q + alpha(t) pdot``;
- eqs. (25)-(26): ``Delta = (h/2) delta(n)`` and the ellipse
  ``((x - 2 Delta)/(l + 2 Delta))^2 + (y/l)^2 + (z/(l + Delta))^2 = 1`` around the heel
  end of the CoP travel (``h = COP_TRAVEL`` foot lengths, ``l = h1`` the leg length);
- eqs. (27)-(29): the pelvis moves along the world vertical through the 3LP pelvis,
  ``x - X = tan(phi) (z - Z)``, ``Z = l cos(phi)``, and meets each leg's ellipse at its
  candidate height ``z_p``, ``z_q`` (``line_height``);
- eqs. (30)-(31): ``z = l - smooth_max(l - z_p, l - z_q)`` (adaptive), or
  eq. (24) ``z = (1 - gamma) z_p + gamma z_q`` on circles of radius ``l`` around the CoPs
  (fixed).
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
