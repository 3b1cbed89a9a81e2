"""One leg from hip to toes (slope frame): a loaded foot rolling on the ground or a
swinging foot on its path, and the closed-form leg that reaches it.

- ``contact_leg``: a foot on the ground at its stance-progress pitch
  (``templates.stance_pitch_dir``) and the pelvis height at which its knee would flex
  by ``templates.knee_preference_dir`` (``support.hold_height``);
- (``character.swing``: the swinging foot's ankle path and the height at which it lets
  the pelvis be);
- ``place_leg``: the joints and segment frames of a leg with its hip given: a loaded
  foot raises its heel to reach (``reaching_foot``), a swinging foot turns with its
  shank (``swing_foot``) and clears the ground, and the knee follows by two-link IK.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

from character import templates as tp
from character.chain import two_link_frames
from character.cycle import LegCycle
from character.foot import (
    FootGeometry,
    RolledFoot,
    ankle_at,
    hanging,
    roll,
    toes_at,
)
from character.rolling import MAX_PITCH, roll_to
from character.smooth import saturate, smax, smin, smoothstep
from character.style import Style
from character.support import Placement, hold_height, leg_reach
from character.vec import Mat, Vec, add, axpy, col, norm, sub, unit
from threelp.body import Body

__all__ = ["LAND_KNEE", "TOE_OUT", "Geometry", "HipAt", "Leg", "contact_leg", "foot_yaw",
           "geometry", "place_leg", "reaching_foot"]

TOE_OUT = math.radians(6.0)  # foot progression angle [rad], toes out (Perry ch. 4)
SOFT_REACH = math.radians(12.0)  # a swinging leg's reach saturates from this knee [rad]
MIN_KNEE = math.radians(0.5)  # ... toward this one
LAND_KNEE = math.radians(3.0)  # the least knee flexion a landing leg holds the pelvis with
CONTACT_REACH = math.radians(2.0)  # a loaded leg raises its heel from this knee [rad]
TOE_SOFT = math.radians(1.0)  # blend of the toe tip's ground limit [rad]
HEEL_DROP = math.radians(22.0)  # how far a loaded heel sinks below its template [rad]
HEEL_DROP_SOFT = math.radians(3.0)  # ... blend [rad]
TOE_MARGIN = 0.012  # toe and heel clearance of the swinging foot early in swing [h1]
MIN_TOE_CLEARANCE = 0.006  # ... kept through mid and terminal swing [h1] (people: 1.3 cm,
# Winter 1992; less here, as the toes are held up by the ankle alone)
_N: Vec = (0.0, 0.0, 1.0)
HipAt = tuple[Vec, float, Vec]  # (3LP pelvis point at the nominal height, tan(slope), hip offset)


@dataclass(frozen=True, slots=True)
class Geometry:
    foot: FootGeometry
    thigh: float
    shank: float
    l: float
    w: float
    r_soft: float
    r_max: float
    r_contact: float
    height: float
    r_land: float  # hip-ankle distance at LAND_KNEE [m]


@lru_cache(maxsize=64)
def geometry(body: Body) -> Geometry:
    Lt, Ls = body.thigh_length, body.shank_length
    return Geometry(FootGeometry.of(body), Lt, Ls, body.h1, body.pelvis_width,
                     leg_reach(Lt, Ls, SOFT_REACH), leg_reach(Lt, Ls, MIN_KNEE),
                     leg_reach(Lt, Ls, CONTACT_REACH), body.height, leg_reach(Lt, Ls, LAND_KNEE))


class Leg(NamedTuple):  # built every frame: a third of the cost of a frozen dataclass
    """One leg's foot: its cycle, placement, rolled or hanging foot and ankle."""

    side: str
    cycle: LegCycle
    place: Placement
    foot: RolledFoot
    ankle: Vec
    hold: float  # pelvis height [m] this leg would hold the pelvis at
    weight: float  # 0 .. 1: its share of holding the pelvis (templates.support_weight)
    reach: float  # the highest pelvis height [m] at which it still reaches its foot
    in_air: bool
    toe_bend: float = 0.0  # MTP bend [rad] of a swinging foot (templates.toe_bend)


def foot_yaw(side: str) -> float:
    """The foot progression angle [rad] of a foot on ``side`` (toes out)."""
    return TOE_OUT if side == "left" else -TOE_OUT


def contact_leg(side: str, c: LegCycle, point: tuple[float, float], G: Geometry, st: Style,
                hip_at: HipAt, turn: float = 0.0) -> Leg:
    """A foot on the ground at its stance-progress pitch, turned by ``turn`` [rad] (its
    landing's yaw in the snapshot's frame, ``character.turning``)."""
    pl = Placement.at(point[0], point[1], foot_yaw(side), G.foot, turn)
    pitch, _ = tp.stance_pitch_dir(c.u, st, st.forward)
    r = roll(G.foot, pitch)
    ankle = pl.point(r.ankle)
    p0, up, off = hip_at
    knee = tp.knee_preference_dir(c.u, st, st.forward)
    if c.u > c.strike:  # pre-swing: the trailing knee flexes toward toe off
        knee = knee + tp.preswing_weight(c.u, c.strike) * (
            tp.preswing_knee_dir(c.u, c.strike, st, st.forward) - knee)
    hold = hold_height(p0, up, off, ankle, leg_reach(G.thigh, G.shank, knee))
    # the highest pelvis it reaches: at the template pitch with LAND_KNEE (as a landing
    # leg does), and in pre-swing, where the pitch adapts, rolled as far as a foot goes
    # with the knee as straight (an unloading leg straightens rather than holding the
    # pelvis down); it holds the pelvis to toe off, and the swing lets go (character.swing)
    reach = hold_height(p0, up, off, ankle, G.r_land)
    pre = tp.preswing_weight(c.u, c.strike)
    if pre > 0.0:
        far = ankle_at(G.foot, MAX_PITCH if pitch >= 0.0 else -0.5 * MAX_PITCH)
        reach += pre * max(hold_height(p0, up, off, pl.point(far), G.r_land) - reach, 0.0)
    return Leg(side, c, pl, r, ankle, hold, tp.support_weight(c.u, c.strike), reach, False)


def place_leg(leg: Leg, hip: Vec, G: Geometry, st: Style) -> dict:
    """Joints (``hip``, ``knee``, ``ankle``, ``heel``, ``mtp``, ``toe``) and frames
    (``R_thigh``, ``R_shank``, ``R_foot``, ``R_toes``) of one leg with its hip at ``hip``
    (slope frame), and its foot ``pitch``."""
    fwd = leg.place.forward
    lo = abs(G.thigh - G.shank) + 1e-6
    if leg.in_air:
        foot, ankle, ik = _place_swing(leg, hip, G, st, lo)
        pts = {k: (ankle[0] + uw[0] * fwd[0], ankle[1] + uw[0] * fwd[1], ankle[2] + uw[1])
               for k, uw in (("heel", foot.heel), ("mtp", foot.mtp), ("toe", foot.toe))}
    else:
        foot = reaching_foot(leg, hip, G, st)
        pts = leg.place.points(foot)
        ankle = pts.pop("ankle")
        d = norm(sub(ankle, hip))
        if d > G.r_contact and foot.pitch in (MAX_PITCH, -0.5 * MAX_PITCH):
            # rolled as far as a foot goes and still out of reach: the foot comes along
            shift = sub(axpy(saturate(d, lo, G.r_max, G.r_max - G.r_contact),
                             unit(sub(ankle, hip)), hip), ankle)
            ankle = add(ankle, shift)
            pts = {k: add(v, shift) for k, v in pts.items()}
        ik = _ik(hip, ankle, G, fwd)
    knee, reached, R_thigh, R_shank = ik
    if reached != ankle:  # beyond the leg's full reach: the foot comes with the ankle
        shift = sub(reached, ankle)
        pts = {k: add(v, shift) for k, v in pts.items()}
    out: dict = {"hip": hip, "knee": knee, "ankle": reached, **pts}
    out["R_thigh"], out["R_shank"] = R_thigh, R_shank
    out["R_foot"] = _foot_frame(fwd, foot.pitch)
    out["R_toes"] = _foot_frame(fwd, foot.toe_pitch)
    out["pitch"] = foot.pitch
    return out


Chain = tuple[Vec, Vec, Mat, Mat]  # knee, the ankle reached, thigh and shank frames


def _ik(hip: Vec, ankle: Vec, G: Geometry, fwd: Vec) -> Chain:
    """The leg from ``hip`` to ``ankle``, its knee bending along ``fwd``
    (``character.chain``)."""
    return two_link_frames(hip, ankle, G.thigh, G.shank, fwd)


def _place_swing(leg: Leg, hip: Vec, G: Geometry, st: Style, lo: float
                 ) -> tuple[RolledFoot, Vec, Chain]:
    """The swinging foot, its ankle and the leg reaching it (``place_leg``): a swinging
    knee never snaps straight (its reach saturates, fading out as the foot lands: the
    landing height already lets it reach), the foot turns with its shank, and toes and
    heel clear the ground."""
    ankle = leg.ankle
    d = norm(sub(ankle, hip))
    keep = smoothstep((leg.cycle.s - 0.75) / 0.25)
    d_soft = d - (1.0 - keep) * (d - saturate(d, lo, G.r_max, G.r_max - G.r_soft))
    ankle = axpy(d_soft, unit(sub(ankle, hip)), hip)
    foot, ik = _swing_foot(leg, hip, ankle, G, st)
    low = min(foot.toe[1], foot.heel[1], foot.mtp[1]) + ankle[2]
    w = tp.clearance_weight(leg.cycle.s)
    bump = tp.swing_bump(leg.cycle.s)[0]
    margin = G.l * max(TOE_MARGIN * bump, MIN_TOE_CLEARANCE * w)
    width = 0.01 * G.l * max(bump, w) + 1e-9  # 0 at toe off and heel strike: no jump
    lift = _ramp(margin - low + 0.5 * width, width)
    if lift > 0.0:  # toes or heel too low: raise the foot, then turn it again
        ankle = (ankle[0], ankle[1], ankle[2] + lift)
        foot, ik = _swing_foot(leg, hip, ankle, G, st)
    # toes up as far as the ankle still leaves them too low
    foot = _clear_toes(foot, ankle[2], G.l * MIN_TOE_CLEARANCE * w, w, G.foot)
    if lift > 0.0:
        low2 = min(foot.heel[1], foot.mtp[1]) + ankle[2]
        if low2 < 0.0:  # turning it again lowered it: raise by what is missing
            ankle = (ankle[0], ankle[1], ankle[2] - low2)
            ik = _ik(hip, ankle, G, leg.place.forward)
    # the toe tip never dips below the ground: the toes bend up to touch it instead
    h_ball = ankle[2] + foot.mtp[1]
    tp_max = math.asin(max(-1.0, min(1.0, h_ball / G.foot.toes)))
    if foot.toe_pitch > tp_max - TOE_SOFT:
        foot = toes_at(G.foot, foot, smin(foot.toe_pitch, tp_max, TOE_SOFT))
    return foot, ankle, ik


def reaching_foot(leg: Leg, hip: Vec, G: Geometry, st: Style) -> RolledFoot:
    """The loaded foot: at its template pitch in stance; late in stance (from
    ``templates.KNEE_DRIVEN`` before the opposite heel strike) turning to the pitch at
    which the knee flexes as ``templates.driven_knee`` (a smoothstep blend; the heel
    sinks at most ``HEEL_DROP`` below the template, so a pelvis that falls fast after a
    push bends the knee rather than slapping the heel down); and, whenever the hip is
    beyond the easy reach of the leg (knee straighter than ``CONTACT_REACH``), rolled further
    until the hip-ankle distance saturates smoothly (``character.smooth.saturate``)
    instead of the foot leaving the ground."""
    foot = leg.foot
    c = leg.cycle
    b = tp.knee_driven_weight(c.u, c.strike)
    if b > 0.0:
        knee = tp.driven_knee(c.u, c.strike, st)
        driven = roll_to(leg.place, G.foot, hip, leg_reach(G.thigh, G.shank, knee),
                         foot.pitch)
        # the heel sinks at most HEEL_DROP below the template (the knee takes the rest)
        lowest = foot.pitch - HEEL_DROP
        pitch = smax(driven.pitch, lowest, HEEL_DROP_SOFT)
        foot = roll(G.foot, (1.0 - b) * foot.pitch + b * pitch)
    d0 = norm(sub(leg.place.point(foot.ankle), hip))
    if d0 <= G.r_contact:
        return foot
    target = saturate(d0, 0.0, G.r_max, G.r_max - G.r_contact)
    return roll_to(leg.place, G.foot, hip, target, foot.pitch)


def _swing_foot(leg: Leg, hip: Vec, ankle: Vec, G: Geometry, st: Style
                ) -> tuple[RolledFoot, Chain]:
    """The swinging foot with its ankle at ``ankle``: ``swing_pitch`` blended with the
    pitch that puts the ankle at ``templates.swing_ankle`` from the shank; and the leg
    reaching it."""
    ik = _ik(hip, ankle, G, leg.place.forward)
    x_shank = col(ik[3], 0)
    s = leg.cycle.s
    neutral = -math.asin(max(-1.0, min(1.0, x_shank[2])))
    w = tp.neutral_weight(s, st)
    pitch = (1.0 - w) * leg.foot.pitch + w * (neutral - tp.swing_ankle(s, st))
    return hanging(G.foot, pitch, leg.toe_bend), ik


def _clear_toes(foot: RolledFoot, z: float, margin: float, w: float,
                g: FootGeometry) -> RolledFoot:
    """The swinging ``foot`` (ankle ``z`` [m] above the ground) turned toes up just as
    far as keeps its ball and toe tip ``margin`` [m] above the ground: its pitch capped
    softly (``smin`` over ``TOE_SOFT``) at the closed-form pitch at which either point
    is at the margin, by the share ``w`` (0 at toe off and heel strike, where the swing
    meets the foot on the ground).  A point at ``(a, -b)`` from the ankle in the foot's
    frame is at height ``z - (a sin p + b cos p) = z - R sin(p + phi)`` at pitch ``p``
    (``R = hypot(a, b)``, ``phi = atan2(b, a)``); the toe tip adds ``toes`` at the toe
    segment's pitch ``p - bend``."""
    if w <= 0.0:
        return foot
    bend = foot.pitch - foot.toe_pitch
    a = g.mtp - g.heel
    cap = math.inf
    for a_p, b_p in ((a, g.ankle_height),
                     (a + g.toes * math.cos(bend), g.ankle_height - g.toes * math.sin(bend))):
        R = math.hypot(a_p, b_p)
        x = (z - margin) / R
        if x < 1.0:  # else the point clears at any pitch
            cap = min(cap, math.asin(max(x, -1.0)) - math.atan2(b_p, a_p))
    if cap == math.inf or foot.pitch < cap - 4.0 * TOE_SOFT:
        return foot
    return hanging(g, foot.pitch - w * (foot.pitch - smin(foot.pitch, cap, TOE_SOFT)), bend)


def _foot_frame(fwd: Vec, pitch: float) -> Mat:
    """The frame of a foot (or its toes) along the horizontal unit ``fwd``, pitched by
    ``pitch`` [rad] (toes down +): x along the sole, y = left (``z x fwd``), z its up
    axis ``(sin(pitch) fwd_xy, cos(pitch))``."""
    c, s = math.cos(pitch), math.sin(pitch)
    f0, f1 = fwd[0], fwd[1]
    return (c * f0, -f1, s * f0, c * f1, f0, s * f1, -s, 0.0, c)


def _ramp(x: float, r: float) -> float:
    """C1 ramp: 0 for ``x <= 0``, ``x^2 / (2 r)`` up to ``r``, then ``x - r/2``."""
    if x <= 0.0:
        return 0.0
    return x * x / (2.0 * r) if x < r else x - 0.5 * r
