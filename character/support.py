"""The feet on the ground and the pelvis height they allow (slope frame, SI units).

A foot ``Placement`` is where its flat sole lies: the heel point, the unit direction of
the foot along the ground (toe-out included) and the slope normal.  The 3LP foot point
lies ``FOOT_ANCHOR`` of the foot length ahead of the heel: with the 3LP's CoP travel of
0.6 foot lengths at most (``threelp.gait``) the model's CoP runs from behind the middle
of the foot to its toes over a stance, and the legs meet the ground where a person's do
(fitted with the templates, ``character.style``).

The pelvis moves along the world vertical through the 3LP pelvis point (seed 001 eq.
27): ``P(z) = (x1 + tan(phi) (z - Z), y1, z)`` with ``Z = h1 cos(phi)``.  A leg whose
ankle is at ``A`` and whose knee is flexed by ``kappa`` holds the hip at distance
``r(kappa) = sqrt(Lt^2 + Ls^2 + 2 Lt Ls cos(kappa))`` from ``A``; ``hold_height`` is the
``z`` where the hip (``P(z)`` plus its offset from the pelvis centre) is at that distance
(the upper root of a quadratic; the closest approach if it has none).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from character.foot import FootGeometry, RolledFoot
from character.vec import Vec

__all__ = ["FOOT_ANCHOR", "Placement", "hold_height", "leg_reach"]

FOOT_ANCHOR = 0.7  # 3LP foot point along the foot, heel 0 .. toe 1 [foot lengths]


class Placement(NamedTuple):  # built every frame: a third of the cost of a frozen dataclass
    """A flat foot on the ground: ``heel`` on it, unit ``forward`` along it, ``left`` =
    normal x forward (slope frame)."""

    heel: Vec
    forward: Vec
    left: Vec

    @classmethod
    def at(cls, x: float, y: float, yaw: float, g: FootGeometry, turn: float = 0.0
           ) -> Placement:
        """The placement of a foot turned out by ``yaw`` [rad] (toes to the left +)
        about its heel, with the heel ``FOOT_ANCHOR`` of the foot length behind the 3LP
        foot point ``(x, y)`` and in line with it: toes turned out, the heels keep the
        3LP's step width (the 3LP point lies a little medial of the foot's axis); all
        of it turned by ``turn`` [rad] about the 3LP point (a foot that landed in a
        frame yawed by ``turn``: the same place seen from either frame)."""
        c, s = math.cos(yaw + turn), math.sin(yaw + turn)
        back = FOOT_ANCHOR * g.length * math.cos(yaw)
        if turn == 0.0:
            return cls((x - back, y, 0.0), (c, s, 0.0), (-s, c, 0.0))
        return cls((x - back * math.cos(turn), y - back * math.sin(turn), 0.0), (c, s, 0.0),
                   (-s, c, 0.0))

    def point(self, uw: tuple[float, float]) -> Vec:
        """The point ``(u, w)`` of the foot's sagittal plane (``character.foot``)."""
        h, f = self.heel, self.forward
        u, w = uw
        return (h[0] + u * f[0], h[1] + u * f[1], w)

    def points(self, r: RolledFoot) -> dict[str, Vec]:
        """Heel, ankle, ball and toe tip of a rolled foot."""
        return {"heel": self.point(r.heel), "ankle": self.point(r.ankle),
                "mtp": self.point(r.mtp), "toe": self.point(r.toe)}


def leg_reach(thigh: float, shank: float, knee: float) -> float:
    """Hip-ankle distance [m] at knee flexion ``knee`` [rad] (law of cosines)."""
    return math.sqrt(thigh * thigh + shank * shank + 2.0 * thigh * shank * math.cos(knee))


def hold_height(p0: Vec, tan_phi: float, offset: Vec, ankle: Vec, r: float) -> float:
    """Pelvis height ``z`` [m] (slope normal) at which the hip ``p0 + (z - p0_z) (tan(phi),
    0, 1) + offset`` is ``r`` [m] from ``ankle`` (module docstring)."""
    ex = p0[0] + offset[0] - ankle[0]
    ey = p0[1] + offset[1] - ankle[1]
    ez = p0[2] + offset[2] - ankle[2]
    a = tan_phi * tan_phi + 1.0
    b = ex * tan_phi + ez
    c = ex * ex + ey * ey + ez * ez - r * r
    disc = b * b - a * c
    lam = (-b + math.sqrt(disc)) / a if disc > 0.0 else -b / a
    return p0[2] + lam
