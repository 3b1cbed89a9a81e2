"""The loaded foot rolled until its ankle is a given distance from the hip (the leg that
reaches, ``character.legs.reaching_foot``): the pitch of the heel rocker (toes up, about
the heel) or of the forefoot rocker (heel up, about the ball, the toes tipping up past
``foot.TOE_BEND``) at which ``|ankle - hip| = distance``, in the slope frame, SI units.
"""

from __future__ import annotations

import math

from character.foot import TOE_BEND, TOE_BEND_SOFT, FootGeometry, RolledFoot, ankle_at, roll
from character.support import Placement
from character.vec import Vec, dot, sub

__all__ = ["MAX_PITCH", "roll_to"]

MAX_PITCH = math.radians(85.0)  # a loaded foot rolls at most to this pitch, then it lifts


def _circle_pitch(place: Placement, g: FootGeometry, hip: Vec, distance: float,
                  on_ball: bool) -> float | None:
    """The pitch [rad] that puts the ankle ``distance`` [m] from ``hip`` if the foot
    turned about a fixed pivot (the flat foot's ball, heel up, or its heel, toes up):
    the ankle runs on a circle about the pivot in the foot's plane, so the law of
    cosines gives it in closed form; None if no pitch reaches."""
    pu = g.mtp if on_ball else 0.0
    du, dw = g.heel - pu, g.ankle_height  # ankle from the pivot, flat
    lever = math.hypot(du, dw)
    rel = sub(hip, place.heel)
    hu = dot(rel, place.forward) - pu
    hl = dot(rel, place.left)
    hw = rel[2]
    rho = math.hypot(hu, hw)
    if rho < 1e-9:
        return None
    c = (rho * rho + lever * lever + hl * hl - distance * distance) / (2.0 * rho * lever)
    if not -1.0 <= c <= 1.0:
        return None
    gam = math.atan2(hw, hu)
    beta = gam + math.acos(c) if on_ball else gam - math.acos(c)
    pitch = math.atan2(dw, du) - beta
    return (pitch + math.pi) % (2.0 * math.pi) - math.pi


def roll_to(place: Placement, g: FootGeometry, hip: Vec, distance: float, pitch: float
            ) -> RolledFoot:
    """The loaded foot at ``place`` rolled so that its ankle is ``distance`` [m] from
    ``hip``: on its ball (heel up, ``[0, MAX_PITCH]``) if ``pitch`` >= 0, on its heel
    (toes up, ``[-MAX_PITCH / 2, 0]``) otherwise.  The hip-ankle distance is monotone over either
    range.  While the pivot stays put the closed form of ``_circle_pitch`` is exact;
    where the toes' rocker lifts the ball (``character.foot``) a few secant steps from
    it converge; a bisection is the fallback; the end of the range nearest to the root
    if there is none."""
    on_ball = pitch >= 0.0
    a, b = (0.0, MAX_PITCH) if on_ball else (-0.5 * MAX_PITCH, 0.0)

    (heel_x, heel_y, _), (fwd_x, fwd_y, _) = place.heel, place.forward
    hip_x, hip_y, hip_z = hip

    def gap(p: float) -> float:  # |place.point(ankle) - hip| - distance, written out
        u, w = ankle_at(g, p)
        d0, d1, d2 = heel_x + u * fwd_x - hip_x, heel_y + u * fwd_y - hip_y, w - hip_z
        return math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) - distance

    p0 = _circle_pitch(place, g, hip, distance, on_ball)
    if p0 is not None and a <= p0 <= b:
        if not on_ball or p0 <= TOE_BEND - 2.0 * TOE_BEND_SOFT:  # the pivot is fixed
            return roll(g, p0)
        p1, f1 = p0, gap(p0)
        p2 = min(p0 + 0.02, b)
        f2 = gap(p2)
        for _ in range(8):  # secant steps on the true rolling foot
            if abs(f2) < 1e-10 or f2 == f1:
                break
            p1, f1, p2 = p2, f2, min(max(p2 - f2 * (p2 - p1) / (f2 - f1), a), b)
            f2 = gap(p2)
        if abs(f2) < 1e-9:
            return roll(g, p2)
    fa, fb = gap(a), gap(b)
    if fa * fb > 0.0:  # no pitch reaches exactly: the nearer end
        return roll(g, a if abs(fa) < abs(fb) else b)
    if fa == 0.0 or fb == 0.0:  # an end reaches exactly (the bisection below needs a sign)
        return roll(g, a if fa == 0.0 else b)
    for _ in range(40):
        m = 0.5 * (a + b)
        fm = gap(m)
        if (fm > 0.0) == (fa > 0.0):
            a, fa = m, fm
        else:
            b = m
        if b - a < 1e-9:
            break
    return roll(g, 0.5 * (a + b))
