"""Scalar 3-vector and 3x3 rotation arithmetic on tuples (the pose's inner loop).

A pose is a few hundred tiny vector operations; numpy costs about a microsecond per
operation on arrays of three, plain tuples a tenth of that.  Vectors are ``(x, y, z)``
tuples; a rotation matrix is a row-major 9-tuple ``(m00, m01, m02, m10, ..., m22)`` whose
columns are the x, y, z axes of the frame it describes.
"""

from __future__ import annotations

import math

__all__ = ["Mat", "Vec", "add", "axpy", "col", "cross", "dot", "frame", "mat_mul",
           "mat_t_mul", "mat_vec", "moved", "norm", "rot_x", "rot_y", "rot_z", "scale",
           "sub", "turn_y", "unit"]

Vec = tuple[float, float, float]
Mat = tuple[float, float, float, float, float, float, float, float, float]

X: Vec = (1.0, 0.0, 0.0)
Y: Vec = (0.0, 1.0, 0.0)
Z: Vec = (0.0, 0.0, 1.0)


def add(a: Vec, b: Vec) -> Vec:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a: Vec, b: Vec) -> Vec:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(k: float, a: Vec) -> Vec:
    return (k * a[0], k * a[1], k * a[2])


def axpy(k: float, a: Vec, b: Vec) -> Vec:
    """``k a + b``."""
    return (k * a[0] + b[0], k * a[1] + b[1], k * a[2] + b[2])


def dot(a: Vec, b: Vec) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a: Vec, b: Vec) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a: Vec) -> float:
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def unit(a: Vec, fallback: Vec = X) -> Vec:
    """``a / |a|``, or ``fallback`` for a vector shorter than 1e-12."""
    n = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    if n < 1e-12:
        return fallback
    return (a[0] / n, a[1] / n, a[2] / n)


def col(m: Mat, j: int) -> Vec:
    """Column ``j`` of ``m`` (the frame's axis ``j``)."""
    return (m[j], m[3 + j], m[6 + j])


def mat_vec(m: Mat, v: Vec) -> Vec:
    return (m[0] * v[0] + m[1] * v[1] + m[2] * v[2], m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
            m[6] * v[0] + m[7] * v[1] + m[8] * v[2])


def moved(p: Vec, m: Mat, v: Vec) -> Vec:
    """``p + m v``: the point ``v`` of a frame ``m`` with its origin at ``p``."""
    return (p[0] + (m[0] * v[0] + m[1] * v[1] + m[2] * v[2]),
            p[1] + (m[3] * v[0] + m[4] * v[1] + m[5] * v[2]),
            p[2] + (m[6] * v[0] + m[7] * v[1] + m[8] * v[2]))


def mat_mul(a: Mat, b: Mat) -> Mat:
    return (a[0] * b[0] + a[1] * b[3] + a[2] * b[6], a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
            a[0] * b[2] + a[1] * b[5] + a[2] * b[8],
            a[3] * b[0] + a[4] * b[3] + a[5] * b[6], a[3] * b[1] + a[4] * b[4] + a[5] * b[7],
            a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
            a[6] * b[0] + a[7] * b[3] + a[8] * b[6], a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
            a[6] * b[2] + a[7] * b[5] + a[8] * b[8])


def mat_t_mul(a: Mat, b: Mat) -> Mat:
    """``a^T b``: ``b`` in the frame of ``a``."""
    return (a[0] * b[0] + a[3] * b[3] + a[6] * b[6], a[0] * b[1] + a[3] * b[4] + a[6] * b[7],
            a[0] * b[2] + a[3] * b[5] + a[6] * b[8],
            a[1] * b[0] + a[4] * b[3] + a[7] * b[6], a[1] * b[1] + a[4] * b[4] + a[7] * b[7],
            a[1] * b[2] + a[4] * b[5] + a[7] * b[8],
            a[2] * b[0] + a[5] * b[3] + a[8] * b[6], a[2] * b[1] + a[5] * b[4] + a[8] * b[7],
            a[2] * b[2] + a[5] * b[5] + a[8] * b[8])


def rot_x(a: float) -> Mat:
    """Rotation by ``a`` [rad] about +x (y toward z)."""
    c, s = math.cos(a), math.sin(a)
    return (1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)


def rot_y(a: float) -> Mat:
    """Rotation by ``a`` [rad] about +y (z toward x: a segment hanging along -z swings
    its distal end backward for ``a > 0``)."""
    c, s = math.cos(a), math.sin(a)
    return (c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)


def rot_z(a: float) -> Mat:
    """Rotation by ``a`` [rad] about +z (x toward y)."""
    c, s = math.cos(a), math.sin(a)
    return (c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)


def turn_y(m: Mat, a: float) -> Mat:
    """``m rot_y(a)``: the frame ``m`` turned by ``a`` [rad] about its own y axis."""
    c, s = math.cos(a), math.sin(a)
    return (m[0] * c - m[2] * s, m[1], m[0] * s + m[2] * c,
            m[3] * c - m[5] * s, m[4], m[3] * s + m[5] * c,
            m[6] * c - m[8] * s, m[7], m[6] * s + m[8] * c)


def frame(z: Vec, y_hint: Vec) -> Mat:
    """The right-handed frame with unit axis ``z`` and ``y`` as close to ``y_hint`` as
    possible (Gram-Schmidt; ``z x X`` if ``y_hint`` is along ``z``); columns x, y, z.
    Written out in floats: it runs a dozen times a pose."""
    z0, z1, z2 = z
    n = math.sqrt(z0 * z0 + z1 * z1 + z2 * z2)
    if n < 1e-12:
        z0, z1, z2 = Z
    else:
        z0, z1, z2 = z0 / n, z1 / n, z2 / n
    k = y_hint[0] * z0 + y_hint[1] * z1 + y_hint[2] * z2
    y0, y1, y2 = y_hint[0] - k * z0, y_hint[1] - k * z1, y_hint[2] - k * z2
    n = math.sqrt(y0 * y0 + y1 * y1 + y2 * y2)
    if n < 1e-12:
        y0, y1, y2 = unit(cross((z0, z1, z2), X), Y)
    else:
        y0, y1, y2 = y0 / n, y1 / n, y2 / n
    return (y1 * z2 - y2 * z1, y0, z0, y2 * z0 - y0 * z2, y1, z1, y0 * z1 - y1 * z0, y2, z2)
