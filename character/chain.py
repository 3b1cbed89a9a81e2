"""Two-link chains in 3D (hip-knee-ankle, shoulder-elbow-wrist): closed-form inverse
kinematics and the segment frames of the chain (``character.vec`` tuples).

``two_link(root, end, l1, l2, bend)`` places the middle joint in the plane through root
and end that contains the bend direction ``bend`` (the knee bends forward), at distance
``l1`` from the root and ``l2`` from the end: the law of cosines, ``a = (l1^2 - l2^2 +
d^2) / (2 d)`` along the root-end line and ``h = sqrt(l1^2 - a^2)`` across it.  An end
out of reach is first pulled onto the reachable shell (``reach``): the chain never folds
through itself and every segment keeps its length (points are built as unit vectors
times lengths).
"""

from __future__ import annotations

import math

from character.vec import Mat, Vec, axpy, cross, frame, norm, sub, unit

__all__ = ["chain_frames", "hinge", "reach", "two_link", "two_link_frames"]

_DOWN: Vec = (0.0, 0.0, -1.0)


def reach(root: Vec, end: Vec, l1: float, l2: float, margin: float = 1e-9) -> Vec:
    """``end`` moved along the root-end line into ``[|l1 - l2| + margin, l1 + l2 -
    margin]`` of the root (unchanged if already inside)."""
    d = sub(end, root)
    n = norm(d)
    lo, hi = abs(l1 - l2) + margin, l1 + l2 - margin
    if lo <= n <= hi:
        return end
    return axpy(min(max(n, lo), hi), unit(d, _DOWN), root)


def _solve(root: Vec, end: Vec, l1: float, l2: float, bend: Vec
           ) -> tuple[Vec, Vec, Vec, Vec | None]:
    """``(middle, end reached, u, b)``: ``two_link`` with the unit root-end direction
    ``u`` and the unit bend direction ``b`` at right angles to it (None if ``bend`` is
    along the chain)."""
    r0, r1, r2 = root
    e0, e1, e2 = reach(root, end, l1, l2)
    d0, d1, d2 = e0 - r0, e1 - r1, e2 - r2
    n = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    u0, u1, u2 = d0 / n, d1 / n, d2 / n
    a = (l1 * l1 - l2 * l2 + n * n) / (2.0 * n)
    h = math.sqrt(max(l1 * l1 - a * a, 0.0))
    k = bend[0] * u0 + bend[1] * u1 + bend[2] * u2
    b0, b1, b2 = bend[0] - k * u0, bend[1] - k * u1, bend[2] - k * u2
    nb = math.sqrt(b0 * b0 + b1 * b1 + b2 * b2)
    along = nb < 1e-12
    if along:  # bend along the chain: bend toward u x y
        b0, b1, b2 = unit(cross((u0, u1, u2), (0.0, 1.0, 0.0)))
    else:
        b0, b1, b2 = b0 / nb, b1 / nb, b2 / nb
    m0, m1, m2 = r0 + a * u0 + h * b0, r1 + a * u1 + h * b1, r2 + a * u2 + h * b2
    mid = axpy(l1, unit((m0 - r0, m1 - r1, m2 - r2)), root)  # lengths exact
    return (mid, axpy(l2, unit(sub((e0, e1, e2), mid)), mid), (u0, u1, u2),
            None if along else (b0, b1, b2))


def two_link(root: Vec, end: Vec, l1: float, l2: float, bend: Vec) -> tuple[Vec, Vec]:
    """``(middle, end)``: the middle joint, bent toward ``bend``, and the end actually
    reached (``reach``).  Written out in floats (``character.vec`` semantics): it runs
    several times a pose."""
    mid, end, _, _ = _solve(root, end, l1, l2, bend)
    return mid, end


def two_link_frames(root: Vec, end: Vec, l1: float, l2: float, bend: Vec
                    ) -> tuple[Vec, Vec, Mat, Mat]:
    """``two_link`` and the ``chain_frames`` of its joints in one pass: the hinge axis is
    ``b x u`` of the solution's own unit vectors, at right angles to both segments (they
    lie in the plane of ``u`` and ``b``), so each frame is ``(y x z, y, z)`` without a
    Gram-Schmidt step (``chain_frames`` if ``bend`` is along the chain)."""
    mid, end, u, b = _solve(root, end, l1, l2, bend)
    if b is None:
        return (mid, end, *chain_frames(root, mid, end, bend))
    y = cross(b, u)
    return mid, end, _hinged(unit(sub(root, mid)), y), _hinged(unit(sub(mid, end)), y)


def _hinged(z: Vec, y: Vec) -> Mat:
    """The frame (columns x, y, z) of unit ``z`` and the unit hinge ``y`` at right angles
    to it."""
    x = cross(y, z)
    return (x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2])


def hinge(root: Vec, end: Vec, bend: Vec) -> Vec:
    """The hinge axis of a chain from ``root`` to ``end`` bending toward ``bend``: unit
    ``bend x (end - root)`` (left for a leg bending forward; +y if ``bend`` is along the
    chain)."""
    u0, u1, u2 = unit(sub(end, root), _DOWN)
    k = bend[0] * u0 + bend[1] * u1 + bend[2] * u2
    b0, b1, b2 = bend[0] - k * u0, bend[1] - k * u1, bend[2] - k * u2
    return unit((b1 * u2 - b2 * u1, b2 * u0 - b0 * u2, b0 * u1 - b1 * u0), (0.0, 1.0, 0.0))


def chain_frames(root: Vec, mid: Vec, end: Vec, bend: Vec) -> tuple[Mat, Mat]:
    """Frames (columns x, y, z) of the proximal and distal segments: z from the distal to
    the proximal joint, y the hinge axis (``hinge``), x = y x z (forward)."""
    axis = hinge(root, end, bend)
    return frame(sub(root, mid), axis), frame(sub(mid, end), axis)
