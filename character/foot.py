"""The foot: a hindfoot (heel, ankle, ball) and a toe segment hinged at the ball (MTP).

Coordinates in the foot's sagittal plane: ``u`` along the foot (toward the toes) and
``w`` up, both [m], measured from the heel of the *flat* foot on the ground.  Flat, the
heel is at ``(0, 0)``, the ankle at ``(heel, ankle_height)``, the ball (the MTP joint,
on the sole) at ``(mtp, 0)`` and the toe tip at ``(length, 0)``.

A foot on the ground rolls without sliding (the three rockers of gait):

- pitch ``theta < 0`` (toes up): the whole foot turns about the heel (heel rocker);
- ``theta = 0``: flat;
- ``theta > 0`` (heel up): the hindfoot turns about the ball while the toes stay flat
  (forefoot rocker); the MTP joint bends by ``theta``.

So the heel is fixed while it carries the foot, the ball and toe tip while they do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

from character.smooth import smin
from threelp.body import Body

__all__ = ["TOE_BEND", "FootGeometry", "RolledFoot", "ankle_at", "hanging", "roll", "toes_at"]

TOE_BEND = math.radians(35.0)  # the MTP bend at which the toes start to tip up [rad]
TOE_BEND_SOFT = math.radians(10.0)  # ... blended over this width


@dataclass(frozen=True, slots=True)
class FootGeometry:
    """Lengths [m] of one foot (``Body`` geometry)."""

    length: float  # heel to toe tip
    heel: float  # heel to ankle, along the sole
    ankle_height: float
    toes: float  # ball (MTP) to toe tip
    mtp: float = field(init=False)  # heel to ball [m] along the sole, length - toes

    def __post_init__(self) -> None:
        object.__setattr__(self, "mtp", self.length - self.toes)

    @classmethod
    def of(cls, body: Body) -> FootGeometry:
        return cls(body.foot_length, body.heel_length, body.ankle_height, body.toe_length)

    @property
    def lever(self) -> float:
        """Ankle to ball distance [m]."""
        return math.hypot(self.mtp - self.heel, self.ankle_height)

    @property
    def heel_lever(self) -> float:
        """Ankle to heel distance [m]."""
        return math.hypot(self.heel, self.ankle_height)


class RolledFoot(NamedTuple):  # built every frame: a third of the cost of a frozen dataclass
    """Points ``(u, w)`` [m] of a foot rolled by ``pitch`` [rad] (heel up +) about its
    heel or ball, and the toe segment's own pitch ``toe_pitch`` [rad]."""

    pitch: float
    toe_pitch: float
    heel: tuple[float, float]
    ankle: tuple[float, float]
    mtp: tuple[float, float]
    toe: tuple[float, float]


def _turn(p: tuple[float, float], c: tuple[float, float], cs: float, sn: float
          ) -> tuple[float, float]:
    """``p`` turned about ``c`` by the pitch ``theta`` with ``cs, sn = cos(theta),
    sin(theta)`` (heel up +: points behind ``c`` rise)."""
    du, dw = p[0] - c[0], p[1] - c[1]
    return c[0] + cs * du + sn * dw, c[1] - sn * du + cs * dw


def _forefoot(g: FootGeometry, pitch: float) -> tuple[float, tuple[float, float]]:
    """The toe segment's pitch and the ball of a foot on the ground heel up (``pitch >=
    0``): the toes lie flat until the MTP bend reaches ``TOE_BEND``, then tip up."""
    bend = smin(pitch, TOE_BEND, TOE_BEND_SOFT)
    if bend < 0.0:  # the smooth minimum dips below 0 only for tiny TOE_BEND
        bend = 0.0
    tp = pitch - bend  # toe segment pitch (tip down +), 0 while the toes lie flat
    return tp, (g.length - g.toes * math.cos(tp), g.toes * math.sin(tp))


def _about_ball(mtp: tuple[float, float], d: tuple[float, float], cs: float, sn: float
                ) -> tuple[float, float]:
    """The point ``d`` from the ball of the flat foot, turned about the ball."""
    return _turn((mtp[0] + d[0], mtp[1] + d[1]), mtp, cs, sn)


def _ankle(g: FootGeometry, pitch: float, mtp: tuple[float, float], cs: float, sn: float
           ) -> tuple[float, float]:
    """The ankle of the foot on the ground at ``pitch`` (cosine ``cs``, sine ``sn``):
    turned about the heel toes up, about the ball ``mtp`` heel up."""
    if pitch < 0.0:  # heel rocker
        return _turn((g.heel, g.ankle_height), (0.0, 0.0), cs, sn)
    return _about_ball(mtp, (g.heel - g.mtp, g.ankle_height), cs, sn)


def ankle_at(g: FootGeometry, pitch: float) -> tuple[float, float]:
    """The ankle ``(u, w)`` [m] of the foot on the ground at ``pitch`` [rad]: ``roll(g,
    pitch).ankle`` without the other points (the rolling foot's root-finds)."""
    mtp = _forefoot(g, pitch)[1] if pitch >= 0.0 else (g.mtp, 0.0)
    return _ankle(g, pitch, mtp, math.cos(pitch), math.sin(pitch))


def roll(g: FootGeometry, pitch: float) -> RolledFoot:
    """The foot on the ground at ``pitch`` [rad] (module docstring)."""
    cs, sn = math.cos(pitch), math.sin(pitch)
    if pitch < 0.0:  # heel rocker
        mtp = _turn((g.mtp, 0.0), (0.0, 0.0), cs, sn)
        return RolledFoot(pitch, pitch, (0.0, 0.0), _ankle(g, pitch, mtp, cs, sn), mtp,
                          _toe(g, mtp, cs, sn))
    tp, mtp = _forefoot(g, pitch)
    heel = _about_ball(mtp, (-g.mtp, 0.0), cs, sn)
    return RolledFoot(pitch, tp, heel, _ankle(g, pitch, mtp, cs, sn), mtp, (g.length, 0.0))


def hanging(g: FootGeometry, pitch: float, toe_bend: float) -> RolledFoot:
    """A foot in the air at ``pitch`` [rad] with its toes bent by ``toe_bend`` [rad],
    points relative to the ankle."""
    ankle = (0.0, 0.0)
    cs, sn = math.cos(pitch), math.sin(pitch)
    heel = _turn((-g.heel, -g.ankle_height), ankle, cs, sn)
    mtp = _turn((g.mtp - g.heel, -g.ankle_height), ankle, cs, sn)
    tp = pitch - toe_bend
    return RolledFoot(pitch, tp, heel, ankle, mtp, _toe(g, mtp, math.cos(tp), math.sin(tp)))


def toes_at(g: FootGeometry, foot: RolledFoot, toe_pitch: float) -> RolledFoot:
    """``foot`` with its toe segment at pitch ``toe_pitch`` [rad] (tip down +)."""
    return RolledFoot(foot.pitch, toe_pitch, foot.heel, foot.ankle, foot.mtp,
                      _toe(g, foot.mtp, math.cos(toe_pitch), math.sin(toe_pitch)))


def _toe(g: FootGeometry, mtp: tuple[float, float], cs: float, sn: float
         ) -> tuple[float, float]:
    """The toe tip of toes at the pitch of cosine ``cs``, sine ``sn`` from the ball."""
    return mtp[0] + g.toes * cs, mtp[1] - g.toes * sn
