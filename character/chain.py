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

from character.vec import Mat, Vec, axpy, cross, dot, frame, norm, sub, unit

__all__ = ["chain_frames", "hinge", "reach", "two_link"]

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


def two_link(root: Vec, end: Vec, l1: float, l2: float, bend: Vec) -> tuple[Vec, Vec]:
    """``(middle, end)``: the middle joint, bent toward ``bend``, and the end actually
    reached (``reach``)."""
    end = reach(root, end, l1, l2)
    d = sub(end, root)
    n = norm(d)
    u = (d[0] / n, d[1] / n, d[2] / n)
    a = (l1 * l1 - l2 * l2 + n * n) / (2.0 * n)
    h = math.sqrt(max(l1 * l1 - a * a, 0.0))
    k = dot(bend, u)
    b = (bend[0] - k * u[0], bend[1] - k * u[1], bend[2] - k * u[2])
    b = unit(b) if norm(b) >= 1e-12 else unit(cross(u, (0.0, 1.0, 0.0)))  # bend along u
    mid = (root[0] + a * u[0] + h * b[0], root[1] + a * u[1] + h * b[1],
           root[2] + a * u[2] + h * b[2])
    mid = axpy(l1, unit(sub(mid, root)), root)
    end = axpy(l2, unit(sub(end, mid)), mid)
    return mid, end


def hinge(root: Vec, end: Vec, bend: Vec) -> Vec:
    """The hinge axis of a chain from ``root`` to ``end`` bending toward ``bend``: unit
    ``bend x (end - root)`` (left for a leg bending forward; +y if ``bend`` is along the
    chain)."""
    u = unit(sub(end, root), _DOWN)
    k = dot(bend, u)
    b = (bend[0] - k * u[0], bend[1] - k * u[1], bend[2] - k * u[2])
    return unit(cross(b, u), (0.0, 1.0, 0.0))


def chain_frames(root: Vec, mid: Vec, end: Vec, bend: Vec) -> tuple[Mat, Mat]:
    """Frames (columns x, y, z) of the proximal and distal segments: z from the distal to
    the proximal joint, y the hinge axis (``hinge``), x = y x z (forward)."""
    axis = hinge(root, end, bend)
    return frame(sub(root, mid), axis), frame(sub(mid, end), axis)
