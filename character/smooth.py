"""C1 smooth replacements for the hard ``min``/``max``/``clip`` of the conversion.

An animator sees every corner of a joint-angle curve as a pop, so the limits of the
kinematic conversion saturate smoothly instead of clipping:

- ``smin(a, b, r)`` / ``smax(a, b, r)``: the quadratic smooth minimum / maximum,
  ``min(a, b) - r h^2 / 4`` with ``h = max(1 - |a - b| / r, 0)``: C1, equal to the hard
  one once ``|a - b| >= r`` and never on the wrong side of it (``smin <= min``,
  ``smax >= max``), so a limit it enforces still holds;
- ``saturate(x, lo, hi, r)``: ``x`` inside ``[lo + r, hi - r]``, exponential approach
  to the bound beyond (``hi - r exp(-(x - hi + r) / r)``): C1, strictly inside
  ``(lo, hi)`` and monotone, so a curve pushed far past a limit bends over smoothly
  instead of sitting on a flat plateau with corners;
- ``hermite`` / ``hermite_rate``: a cubic Hermite piece (values and slopes at both
  ends), the building block of the phase templates, and ``smoothstep``.
"""

from __future__ import annotations

import math

__all__ = ["hermite", "hermite_rate", "saturate", "smax", "smin", "smoothstep"]


def smin(a: float, b: float, r: float) -> float:
    """Smooth minimum (C1) over a blend width ``r`` (same unit as ``a``, ``b``)."""
    m = b if b < a else a  # min(a, b), NaN included
    if r <= 0.0:
        return m
    h = 1.0 - abs(a - b) / r
    if h <= 0.0:
        return m
    return m - 0.25 * r * h * h


def smax(a: float, b: float, r: float) -> float:
    """Smooth maximum (C1): ``-smin(-a, -b, r)``."""
    return -smin(-a, -b, r)


def saturate(x: float, lo: float, hi: float, r: float) -> float:
    """``x`` softly limited to ``(lo, hi)`` (C1, monotone); ``r`` is capped at half the
    range."""
    r = min(r, 0.5 * (hi - lo))
    if r <= 0.0:
        return min(max(x, lo), hi)
    if x > hi - r:
        return hi - r * math.exp(-(x - hi + r) / r)
    if x < lo + r:
        return lo + r * math.exp((x - lo - r) / r)
    return x


def hermite(t: float, t0: float, t1: float, y0: float, y1: float, m0: float,
            m1: float) -> float:
    """Cubic Hermite interpolation on ``[t0, t1]`` (``t`` clipped to it) with values
    ``y0``, ``y1`` and slopes ``m0``, ``m1`` [y per unit t]."""
    h = t1 - t0
    if h <= 0.0:
        return y1
    s = (t - t0) / h
    s = 0.0 if s < 0.0 else 1.0 if s > 1.0 else s  # clipped (no min/max calls: hot path)
    s2 = s * s
    s3 = s2 * s
    return ((2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * m0
            + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * h * m1)


def hermite_rate(t: float, t0: float, t1: float, y0: float, y1: float, m0: float,
                 m1: float) -> tuple[float, float]:
    """``hermite`` and its slope d/dt (the end slope outside ``[t0, t1]``)."""
    h = t1 - t0
    if h <= 0.0:
        return y1, 0.0
    s = min(max((t - t0) / h, 0.0), 1.0)
    y = hermite(t, t0, t1, y0, y1, m0, m1)
    dy = ((6 * s * s - 6 * s) * y0 + (3 * s * s - 4 * s + 1) * h * m0
          + (-6 * s * s + 6 * s) * y1 + (3 * s * s - 2 * s) * h * m1) / h
    return y, dy


def smoothstep(x: float) -> float:
    """``3 x^2 - 2 x^3`` on ``[0, 1]`` (clipped): 0 -> 1 with zero end slopes."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return x * x * (3.0 - 2.0 * x)
