"""Thigh-shank-foot inverse kinematics in the plane of one leg (seed 001 section 4.3).

Each leg is a planar chain hip -> knee -> ankle -> toe in the *leg plane*: the plane that
contains the foot's heel-toe line (along the slope-frame x axis) and the hip.  In it,
``u`` is the slope-frame x [m] and ``v`` the distance [m] from the heel-toe line of a flat
foot, the toe at ``(tu, 0)``.  Segment angles ``theta`` [rad] are ``R_y(theta)``
rotations of a segment hanging along ``-z``: ``theta > 0`` moves its distal end backward
(``du = -L sin(theta)``, ``dv = -L cos(theta)``); the foot's ``theta > 0`` is toes down,
heel up (``v_heel - v_toe = foot_length sin(theta)``).

Two steps:

- ``target_pitch``: the paper's recipe.  The thigh points from the hip to the knee target
  (eqs. 32-33), which fixes the hip angle; the knee-toe distance is limited so that the
  angle at the ankle between shank and ankle-toe lever stays within ``ankle_range`` (a
  sub-range of the paper's 30..170 degrees; if not, the knee moves to the nearest
  admissible point of its circle around the hip, or with ``soft`` smoothly toward it, a
  C1 saturation instead of a clip); the ankle is where the shank circle
  around the knee meets the lever circle around the toe, behind the knee-toe line (the
  roots of a second-degree polynomial).  The result is the foot pitch of that posture.
- ``place``: the leg for a given foot pitch ``theta_f >= 0`` (the heel never below the
  toe): ankle from toe and pitch, knee from the hip-ankle two-link IK (always flexed
  forward, never hyperextended); an ankle out of reach straightens the knee and raises
  the heel about the toe instead.

Every segment keeps its length exactly (points are built from unit vectors times
lengths); every branch is finite for any input.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from character.smooth import saturate, smax

__all__ = ["KNEE_TOE_ANGLE", "LegGeometry", "circle_meet", "flat_knee", "knee_pitch",
           "place", "target_pitch"]

KNEE_TOE_ANGLE = (math.radians(30.0), math.radians(170.0))  # the paper's limits [rad]


@dataclass(frozen=True)
class LegGeometry:
    """Segment lengths [m] of one leg."""

    thigh: float
    shank: float
    ankle_height: float
    toe: float  # ankle to toe, horizontal on a flat foot [m]
    heel: float  # heel behind the ankle [m]

    @property
    def lever(self) -> float:
        """Ankle-toe distance [m]."""
        return math.hypot(self.toe, self.ankle_height)

    @property
    def soft_start(self) -> float:
        """Hip-ankle distance [m] (knee flexed 15 degrees) where ``soft`` reach begins."""
        a, b = self.thigh, self.shank
        return math.sqrt(a * a + b * b + 2 * a * b * math.cos(math.radians(15.0)))

    @property
    def psi0(self) -> float:
        """Angle [rad] of the ankle -> toe vector of a flat foot (below the horizontal)."""
        return math.atan2(-self.ankle_height, self.toe)

    @property
    def neutral_angle(self) -> float:
        """Knee-toe angle [rad] at the ankle of a vertical shank over a flat foot."""
        return math.pi / 2 - self.psi0

    def knee_toe_range(self, ankle_range: tuple[float, float]) -> tuple[float, float]:
        """Knee-toe distances [m] for ankle angles ``ankle_range`` [rad] (between shank
        and ankle-toe lever)."""
        a, s = self.lever, self.shank
        lo, hi = ankle_range
        return (math.sqrt(s * s + a * a - 2 * s * a * math.cos(lo)),
                math.sqrt(s * s + a * a - 2 * s * a * math.cos(hi)))


def circle_meet(x1: float, y1: float, r1: float, x2: float, y2: float, r2: float,
                side: float) -> tuple[float, float]:
    """A meeting point of two circles, left (``side = +1``) or right (-1) of 1 -> 2.

    The result is always on circle 1.  Circles that do not meet give the point of circle
    1 nearest to circle 2 (the centre distance is clamped to ``[|r1 - r2|, r1 + r2]``).
    """
    dx, dy = x2 - x1, y2 - y1
    d = math.hypot(dx, dy)
    if d < 1e-12:
        return x1, y1 - r1
    ex, ey = dx / d, dy / d
    dc = min(max(d, abs(r1 - r2)), r1 + r2)
    a = (r1 * r1 - r2 * r2 + dc * dc) / (2.0 * dc) if dc > 0 else 0.0
    a = min(max(a, -r1), r1)
    h = math.sqrt(max(r1 * r1 - a * a, 0.0))
    return x1 + a * ex - side * h * ey, y1 + a * ey + side * h * ex


def _angle(du: float, dv: float) -> float:
    """``theta`` of a segment with direction ``(du, dv)``: ``R_y(theta) (0, 0, -1)``."""
    return math.atan2(-du, -dv)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def _pitch(g: LegGeometry, au: float, av: float, tu: float) -> float:
    """Foot pitch [rad] with the ankle at ``(au, av)`` and the toe at ``(tu, 0)``."""
    return _wrap(g.psi0 - math.atan2(-av, tu - au))


def target_pitch(g: LegGeometry, hu: float, hv: float, tu: float, du: float, dv: float,
                 kt_range: tuple[float, float], soft: float = 0.0) -> float:
    """Foot pitch [rad] of the knee-target posture (may be negative: toe above heel).

    ``(hu, hv)`` hip, ``(tu, 0)`` toe, ``(du, dv)`` direction from the hip toward the knee
    target, ``kt_range`` admissible knee-toe distances [m].  The knee is placed by its
    angle ``psi`` about the hip from the hip-toe line (``psi > 0``: in front of it): a
    knee behind the line goes onto it (straight toward the toe), and ``psi`` is limited
    to the angles whose knee-toe distances are admissible.  ``soft`` [rad] > 0 makes both
    limits C1 saturations (``character.smooth``) instead of clips, so the posture has no
    corners in time.
    """
    n = math.hypot(du, dv)
    if n < 1e-12:
        du, dv, n = 0.0, -1.0, 1.0
    ex, ey = tu - hu, -hv  # hip -> toe
    e = math.hypot(ex, ey)
    lo, hi = kt_range
    Lt = g.thigh
    if e < 1e-12:
        ku, kv = hu + Lt * du / n, hv + Lt * dv / n
    else:
        ex, ey = ex / e, ey / e
        psi = math.atan2(ex * dv - ey * du, ex * du + ey * dv)

        def psi_of(dist: float) -> float:  # knee angle whose knee-toe distance is dist
            c = (Lt * Lt + e * e - dist * dist) / (2.0 * Lt * e)
            return math.acos(min(max(c, -1.0), 1.0))

        p_lo, p_hi = psi_of(lo), psi_of(hi)
        if soft > 0.0:
            psi = saturate(smax(psi, 0.0, soft), p_lo, p_hi, soft)
        else:
            psi = min(max(psi, p_lo, 0.0), p_hi)
        c, s = math.cos(psi), math.sin(psi)
        ku, kv = hu + Lt * (c * ex - s * ey), hv + Lt * (s * ex + c * ey)
    au, av = circle_meet(ku, kv, g.shank, tu, 0.0, g.lever, -1.0)
    return _pitch(g, au, av, tu)


def place(g: LegGeometry, hu: float, hv: float, tu: float, pitch: float,
          soft: float = 0.0, soft_start: float | None = None
          ) -> tuple[float, float, float, float, float, float, float]:
    """The leg with its toe at ``(tu, 0)`` and foot pitch ``max(pitch, 0)`` [rad], or the
    straight leg that raises the heel just enough to reach.

    ``soft`` (0..1, for a foot in the air) pulls an ankle that is nearly out of reach
    toward the hip (``soft_reach``, from the hip-ankle distance ``soft_start`` [m] on,
    by default ``LegGeometry.soft_start``) so the knee never snaps straight; the toe then follows
    the foot instead of its target.  Returns knee ``(ku, kv)``, ankle ``(au, av)`` and
    the thigh, shank, foot angles [rad].
    """
    Lt, Ls = g.thigh, g.shank
    th = max(pitch, 0.0)
    c, s = math.cos(th), math.sin(th)
    au, av = tu - (g.toe * c - g.ankle_height * s), g.toe * s + g.ankle_height * c
    if soft > 0.0:
        d = math.hypot(au - hu, av - hv)
        d0 = g.soft_start if soft_start is None else min(soft_start, Lt + Ls - 1e-6)
        if d > d0:
            span = Lt + Ls - d0
            d_new = d - soft * (d - d0 - span * (1.0 - math.exp(-(d - d0) / span)))
            au, av = hu + (au - hu) * d_new / d, hv + (av - hv) * d_new / d
    if math.hypot(hu - au, hv - av) <= Lt + Ls:
        ku, kv = circle_meet(hu, hv, Lt, au, av, Ls, 1.0)
        th_f = th
    else:  # straight knee, the heel raised about the toe just enough
        best = None
        for side in (-1.0, 1.0):
            a1, a2 = circle_meet(hu, hv, Lt + Ls, tu, 0.0, g.lever, side)
            t = _pitch(g, a1, a2, tu)
            key = (t < 0.0, abs(t - th))
            if best is None or key < best[0]:
                best = (key, a1, a2, t)
        _, au, av, th_f = best  # type: ignore[misc]
        r = math.hypot(au - hu, av - hv)
        ku, kv = hu + Lt * (au - hu) / r, hv + Lt * (av - hv) / r
        if th_f < 0.0:  # unreachable even on the toe tip: keep the foot flat, leg straight
            th_f = 0.0
    return ku, kv, au, av, _angle(ku - hu, kv - hv), _angle(au - ku, av - kv), th_f


def knee_pitch(g: LegGeometry, hu: float, hv: float, tu: float, knee: float) -> float:
    """Foot pitch [rad] (>= 0) that gives knee flexion ``knee`` [rad] with the hip at
    ``(hu, hv)`` and the toe at ``(tu, 0)``, the heel raised about the toe (0 if the
    flat foot already bends the knee that much)."""
    Lt, Ls = g.thigh, g.shank
    r = math.sqrt(Lt * Lt + Ls * Ls + 2 * Lt * Ls * math.cos(knee))
    au, av = circle_meet(hu, hv, r, tu, 0.0, g.lever, -1.0)  # ankle behind the toe
    return max(_pitch(g, au, av, tu), 0.0)


def flat_knee(g: LegGeometry, hu: float, hv: float, tu: float) -> float:
    """Knee flexion [rad] of the leg with a flat foot, its toe at ``(tu, 0)`` (0 if the
    flat foot is out of reach)."""
    Lt, Ls = g.thigh, g.shank
    d = math.hypot(tu - g.toe - hu, g.ankle_height - hv)
    c = (d * d - Lt * Lt - Ls * Ls) / (2.0 * Lt * Ls)
    return math.acos(min(max(c, -1.0), 1.0))
