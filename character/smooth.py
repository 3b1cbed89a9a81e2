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
  instead of sitting on a flat plateau with corners.
"""

from __future__ import annotations

import math

__all__ = ["saturate", "smax", "smin"]


def smin(a: float, b: float, r: float) -> float:
    """Smooth minimum (C1) over a blend width ``r`` (same unit as ``a``, ``b``)."""
    if r <= 0.0:
        return min(a, b)
    h = 1.0 - abs(a - b) / r
    if h <= 0.0:
        return min(a, b)
    return min(a, b) - 0.25 * r * h * h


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
