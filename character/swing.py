"""The swinging leg (slope frame): its foot's ankle path from toe off to heel strike
(``character.human``, step 4) and how high it lets the pelvis be; ``character.legs``
places it (``place_leg``).

The foot leaves with the pitch, rate and hip-ankle distance it left the ground with
(``character.human``'s toe-off posture), trails the 3LP swing foot a little, swings
around the stance foot where their soles overlap, and comes back onto the 3LP point to
land; the leg lets go of the pelvis after toe off and holds it again toward the landing.
"""

from __future__ import annotations

import math

from character import templates as tp
from character.cycle import LegCycle
from character.foot import TOE_BEND, TOE_BEND_SOFT, FootGeometry, ankle_at, hanging
from character.legs import LAND_KNEE, Geometry, HipAt, Leg, foot_yaw
from character.rolling import MAX_PITCH
from character.smooth import hermite, saturate, smax, smin, smoothstep
from character.style import Style
from character.support import Placement, hold_height, leg_reach
from character.vec import Vec

__all__ = ["LAG_MAX", "LAND_ALIGN", "LAND_SLACK", "LEAVE_ALIGN", "LEAVE_SLACK", "SWING_FLOOR",
           "swing_leg"]

LAND_SLACK = 0.3  # how far above its reach a swinging leg lets the pelvis be [h1]
FOOT_GAP = 0.08  # lateral room a swinging foot keeps from the stance foot [height]
LAG_MAX = 0.3  # the most a swinging foot trails the 3LP one [leg lengths]
LEAVE_SLACK = 0.3  # swing share over which a leaving leg lets go of the pelvis
SWING_FLOOR = 0.75  # a swinging leg never pulls the pelvis below this share of its height
PULL_STEPS = 12  # bisection steps of how far a swinging foot beyond reach is drawn in
LAND_ALIGN = 0.15  # swing share before landing over which it comes back onto its 3LP point
LEAVE_ALIGN = 0.2  # swing share after toe off over which a swinging foot moves around


def swing_leg(side: str, c: LegCycle, point: tuple[float, float],
              velocity: tuple[float, float], stance: tuple[float, float], G: Geometry,
              st: Style,
              hip_at: HipAt, clearance: float,
              start: tuple[float, float, float] | None = None,
              turn: float = 0.0) -> Leg:
    """The swinging foot's ankle path (``character.human``, step 4) and landing height;
    ``start`` is the pitch [rad], its rate [rad per unit stance progress] and the
    hip-ankle distance [m] with which the foot actually left the ground (the template's
    if None); ``turn`` [rad] its yaw
    (``character.turning.swing_foot_yaw``).  The foot trails the 3LP one by
    ``templates.swing_lag`` shares of the swing time times the 3LP foot's velocity, at
    most ``LAG_MAX`` leg lengths (0.19 over the app's gaits): a swing whipped by a late
    re-plan (12 m/s) would trail it out of the leg's reach.  A 3LP swing foot out of the
    leg's reach (the 3LP allows 1 h1 from the pelvis) is drawn nearer the hip, as far as
    keeps the pelvis at ``SWING_FLOOR`` of its height (``_pull_in``; faded out toward
    toe off and landing like the way around the stance foot).  A swinging foot that
    would pass beside the stance foot (3LP point ``stance``) closer than ``FOOT_GAP``
    swings around it while their soles overlap along the walk (never where it leaves or
    lands)."""
    lag = st.swing_lag * c.swing_time * tp.swing_lag(c.s, st)
    speed = math.hypot(velocity[0], velocity[1])
    if lag * speed > LAG_MAX * G.l:  # a whipped swing (a late re-plan after a push)
        lag = LAG_MAX * G.l / speed
    x = point[0] - lag * velocity[0]
    out = 1.0 if side == "left" else -1.0
    gap = out * (point[1] - stance[1])  # lateral room to the stance foot (outward +)
    # the soles' overlap along the walk (both feet are a foot long): > 0 side by side
    overlap = G.foot.length - abs(x - stance[0]) + FOOT_GAP * G.height
    around = smax(FOOT_GAP * G.height - gap, 0.0, 0.01 * G.height) * smoothstep(
        overlap / (FOOT_GAP * G.height)) * smoothstep(c.s / LEAVE_ALIGN) * smoothstep(
        (1.0 - c.s) / LAND_ALIGN)
    pl = Placement.at(x, point[1] - lag * velocity[1] + out * around, foot_yaw(side), G.foot,
                      turn)
    g = G.foot
    # ankle at toe off and at heel strike (the rolled stance foot at u = 1 and u = 0) and
    # their rates per unit swing share, so the path meets the rolling foot at both ends
    scale = c.swing_time / c.stance_time  # d u / d s
    p_to, r_to, p_hs, r_hs = tp.swing_ends(st, st.forward)
    if start is not None:
        p_to, r_to, _ = start
    eps = 1e-4
    ends = []
    for pitch, rate in ((p_to, r_to), (p_hs, r_hs)):
        a0, a1 = ankle_at(g, pitch), ankle_at(g, pitch + eps)
        ends.append((a0, (a1[0] - a0[0]) / eps * rate * scale,
                     (a1[1] - a0[1]) / eps * rate * scale))
    (a_to, mu0, mw0), (a_hs, mu1, mw1) = ends
    s = c.s
    u = hermite(s, 0.0, 1.0, a_to[0], a_hs[0], mu0, mu1)
    f = st.forward
    w0 = (1.0 - st.swing_descent) * (1.0 - f)  # the descent starts late walking back
    # the ankle descends toward its landing height over swing_descent: from toe off
    # walking forward (at the toe-off rate), into heel strike walking back (at its rate)
    w = hermite(s, w0, w0 + st.swing_descent, a_to[1], a_hs[1], f * mw0,
                (1.0 - f) * mw1) + (st.swing_lift + clearance) * G.l * (
        tp.swing_bump_dir(s, f))
    ankle = pl.point((u, w))
    # within the loaded foot's roll range, softly; the soft band starts no lower than the
    # pitch the foot left the ground with (a foot rolled near MAX_PITCH at toe off walking
    # fast would otherwise jump 2-3 degrees and lose half its rate at toe off)
    soft = math.radians(10.0)
    pitch = saturate(tp.swing_pitch(s, p_to, r_to * scale, p_hs, r_hs * scale),
                     min(-0.5 * MAX_PITCH, p_to - soft), max(MAX_PITCH, p_to + soft), soft)
    bend = tp.toe_bend(s, _bend(g, p_to), _bend(g, p_hs))
    foot = hanging(g, pitch, bend)
    p0, up, off = hip_at
    # the landing leg's preference continued before heel strike (at heel strike: the
    # stance leg's), and the pelvis must let it reach its ankle target as it lands
    u_land = (s - 1.0) * scale
    knee = max(tp.knee_preference_dir(u_land, st, f), LAND_KNEE)
    ankle, pl, reach = _swing_reach(s, st, G, hip_at, ankle, pl,
                                    None if start is None else start[2])
    hold = hold_height(p0, up, off, ankle, leg_reach(G.thigh, G.shank, knee))
    return Leg(side, c, pl, foot, ankle, hold, tp.support_weight(u_land, c.strike), reach,
               True, bend)


def _swing_reach(s: float, st: Style, G: Geometry, hip_at: HipAt, ankle: Vec,
                 pl: Placement, leave_reach: float | None
                 ) -> tuple[Vec, Placement, float]:
    """The highest pelvis [m] a swinging leg lets be at swing share ``s``, and its ankle
    and placement (drawn nearer the hip where the 3LP foot is out of reach mid-swing).
    It lets go of the pelvis over ``LEAVE_SLACK`` of the swing: from the hip-ankle
    distance ``leave_reach`` [m] it left the ground with (a trailing leg stretched at toe
    off holds the pelvis until then; ``None``: unknown) to ``LAND_SLACK`` above the
    landing reach, so the pelvis rises without a jump at toe off."""
    p0, up, off = hip_at
    leave = smoothstep(s / LEAVE_SLACK)
    slack = LAND_SLACK * G.l * tp.landing_slack(s, st) * leave
    r_leave = G.r_land if leave_reach is None else (
        G.r_land + max(leave_reach - G.r_land, 0.0) * (1.0 - leave))
    reach = hold_height(p0, up, off, ankle, r_leave) + slack
    if reach < SWING_FLOOR * p0[2]:  # out of reach mid-swing: drawn nearer the hip
        shift = _pull_in(hip_at, ankle, G.r_land, slack) * smoothstep(
            s / LEAVE_ALIGN) * smoothstep((1.0 - s) / LAND_ALIGN)
        dx, dy = shift * (p0[0] + off[0] - ankle[0]), shift * (p0[1] + off[1] - ankle[1])
        ankle = (ankle[0] + dx, ankle[1] + dy, ankle[2])
        pl = pl._replace(heel=(pl.heel[0] + dx, pl.heel[1] + dy, pl.heel[2]))
        reach = hold_height(p0, up, off, ankle, r_leave) + slack
    return ankle, pl, reach


def _pull_in(hip_at: HipAt, ankle: Vec, r: float, slack: float) -> float:
    """The least share ``lam`` (0 .. 1) of the horizontal way from ``ankle`` to below the
    hip at which a leg reaching ``r`` [m] (plus ``slack``) holds the pelvis at
    ``SWING_FLOOR`` of its height (bisection: the reach grows toward the hip)."""
    p0, up, off = hip_at
    floor = SWING_FLOOR * p0[2]
    ex, ey = p0[0] + off[0] - ankle[0], p0[1] + off[1] - ankle[1]
    lo, hi = 0.0, 1.0
    for _ in range(PULL_STEPS):
        lam = 0.5 * (lo + hi)
        moved = (ankle[0] + lam * ex, ankle[1] + lam * ey, ankle[2])
        if hold_height(p0, up, off, moved, r) + slack < floor:
            lo = lam
        else:
            hi = lam
    return hi


def _bend(g: FootGeometry, pitch: float) -> float:
    """MTP bend [rad] of a foot on the ground at ``pitch`` (``character.foot.roll``)."""
    return max(smin(pitch, TOE_BEND, TOE_BEND_SOFT), 0.0) if pitch >= 0.0 else 0.0
