"""``human_pose(snapshot)``: a walker snapshot -> a whole human pose (legs, toes, pelvis,
trunk, arms), closed form and history-free.

The 3LP state fixes the ground-plane positions of the pelvis and the feet and the
timing of each stride; this module adds what a gait lab sees (``character.templates``
for the shapes, ``character.style`` for their speed scaling):

1. Each leg's place in its gait cycle (``character.cycle``) and the pelvis in 3D
   (``character.pelvis_motion``): its tilt adds to the clinical hip flexion, its
   obliquity and rotation move the hip joints.
2. Feet on the ground roll over heel, ankle and forefoot (``character.foot``) at the
   pitch of ``templates.stance_pitch``; the 3LP foot point sits at ``FOOT_ANCHOR`` of
   the sole (``character.support``), so loaded heels, balls and toes never slide.
3. Pelvis height: every loaded leg would hold the hip at the knee flexion of
   ``templates.knee_preference`` (heel strike, loading response, mid stance); the pelvis
   height is their mean weighted by ``templates.support_weight`` (a partition of unity
   that passes the pelvis from one leg to the other around each heel strike), kept
   below the height at which either leg still reaches its foot (a C1 smooth minimum),
   so the other leg bends as it must and the height is continuous across strides.
4. The swinging foot follows the 3LP swing foot ``X2(t)`` with the ankle offset from toe
   off to heel strike (matched in position and rate to the rolling foot at both ends)
   plus a lift ``(swing_lift + clearance) h1`` shaped by ``swing_bump``; its pitch turns
   from push-off to the heel-strike pitch and, in mid swing, follows the shank (ankle
   near neutral); toes clear the ground.
5. Legs by closed-form two-link IK (``character.chain``), knees bending along the foot.
6. Trunk, head and arms (``character.upper_body``); clinical angles from the segment
   frames (``character.clinical``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import NamedTuple

from character.clinical import clinical_angles
from character.cycle import leg_cycles
from character.legs import (
    Geometry,
    Leg,
    contact_leg,
    geometry,
    place_leg,
    reaching_foot,
)
from character.pelvis_motion import pelvis_angles, pelvis_orientation
from character.smooth import smax, smin
from character.style import Style, forward_weight, speed_factor
from character.swing import swing_leg
from character.turning import LEAD, body_yaw, drawn_landing_yaw, lean, swing_foot_yaw, walk_rate
from character.upper_body import upper_body
from character.vec import (
    Mat,
    Vec,
    mat_mul,
    mat_t_mul,
    mat_vec,
    moved,
    norm,
    rot_x,
    rot_y,
    rot_z,
    sub,
)
from threelp import frames as world
from threelp.walker import Snapshot

__all__ = ["ORIGINS", "HumanPose", "human_pose"]

Z_SMOOTH = 0.01  # blend width of the pelvis-height minimum [h1]
FLAT = 1e-3  # a foot within this pitch [rad] of the ground is flat
TOE_OFF_DT = 1e-3  # [s] step of the toe-off pitch rate (a backward difference)
NO_DS = 1e-9  # [s] the double support a walk without one is drawn leaving with
TOE_OFF_RATE = 12.0  # [rad per unit stance progress] the largest toe-off pitch rate taken
_TOE_OFF: dict[tuple, tuple[float, float, float]] = {}  # memo: the toe-off posture of a stride


@dataclass(frozen=True, slots=True)
class HumanPose:
    """World joints, segment frames and origins, clinical angles of one snapshot
    (``character.conversion`` turns it into a ``Pose``; ``character.vec`` tuples)."""

    joints: dict[str, Vec]
    frames: dict[str, Mat]  # world segment frames
    origins: dict[str, Vec]  # world segment origins
    angles: dict[str, float]
    contacts: dict[str, bool]
    flat: dict[str, bool]
    pelvis_height: float
    toe_lift: float


class _Support(NamedTuple):  # built every frame: a third of the cost of a frozen dataclass
    """The lower body of a snapshot before the legs are placed."""

    st: Style
    phases: dict[str, float]
    rotation: float  # pelvis rotation [rad]
    R_pw: Mat  # pelvis in the world
    S: Mat  # slope frame -> world
    turn: _Turn  # the body's yaws and lean (world)
    offs: dict[str, Vec]  # hips from the pelvis centre (slope frame)
    P: Vec  # pelvis centre (slope frame)
    z: float
    legs: tuple[Leg, Leg]  # (stance leg, other leg)


class _Turn(NamedTuple):  # built every frame: a third of the cost of a frozen dataclass
    """World yaws [rad] of the walking direction, pelvis, trunk and head, the lean into
    the turn [rad] and the swing foot's drawn landing yaw [rad] relative to the stride
    frame (``character.turning``; all 0 walking straight)."""

    walk: float = 0.0
    speed: float | None = None  # [m/s] along the walking direction (None: q[8])
    pelvis: float = 0.0
    trunk: float = 0.0
    head: float = 0.0
    lean: float = 0.0
    landing: float = 0.0  # the swing foot's landing yaw as drawn (``_landing_yaw``)

    @property
    def straight(self) -> bool:
        return self.pelvis == 0.0 and self.trunk == 0.0 and self.head == 0.0 and (
            self.lean == 0.0)


_STRAIGHT = _Turn()


def _slope(phi: float) -> Mat:
    """``threelp.walker.slope_to_world``: slope frame -> world, about y by ``-phi``."""
    return rot_y(-phi)


def _frame(s: Snapshot) -> Mat:
    """The snapshot's frame -> world (``threelp.frames.rotation``; the slope's alone when
    it has no heading).  Memoized: a stride keeps its heading, slope and frame yaw, the
    three things the rotation depends on."""
    if s.heading == 0.0 and s.frame_yaw == 0.0:
        return _slope(s.slope)
    key = (s.heading, s.slope, s.frame_yaw)
    hit = _FRAMES.get(key)
    if hit is None:
        if len(_FRAMES) > 64:
            _FRAMES.clear()
        hit = _FRAMES[key] = tuple(float(v) for v in world.rotation(s).ravel())
    return hit


_FRAMES: dict[tuple[float, float, float], Mat] = {}  # memo of _frame


def _landing_yaw(s: Snapshot, t: float) -> float:
    """The landing yaw [rad] drawn at stride time ``t`` (``drawn_landing_yaw`` from the
    progress at which a push changed it; the snapshot's when none did)."""
    if s.landing_yaw_from is None:
        return s.landing_yaw
    T = s.t_ds + _t_ss(s)
    tau0 = (s.t_ds + s.landing_yaw_share * _t_ss(s)) / T  # as _clock draws that share
    return drawn_landing_yaw(t / T, s.landing_yaw, s.landing_yaw_from, tau0)


def _turn(s: Snapshot, t: float, gravity: float) -> _Turn:
    """The body's world yaws and lean at stride time ``t`` (``character.turning``)."""
    if s.heading == 0.0 and s.frame_yaw == 0.0 and s.swing_yaw == 0.0 and (
            s.landing_yaw == 0.0 and s.landing_yaw_from is None):
        return _STRAIGHT
    T = s.t_ds + _t_ss(s)
    tau = t / T
    h = s.heading + s.frame_yaw
    L = _landing_yaw(s, t)
    rel = body_yaw(tau, s.swing_yaw, L)
    y = {k: h + body_yaw(tau, s.swing_yaw, L, LEAD[k]) for k in LEAD}
    # forward speed along the walking direction and the rate it turns at (both the same
    # seen from either frame at a touch-down)
    v = float(s.q[8]) * math.cos(rel) + float(s.q[9]) * math.sin(rel)
    omega = walk_rate(tau, s.swing_yaw, L, T)
    return _Turn(walk=h + rel, speed=v, lean=lean(v, omega, gravity), landing=L, **y)


def _support(s: Snapshot, G: Geometry, clearance: float, t: float,
             start: tuple[float, float, float] | None = None) -> _Support:
    """Cycle, style, pelvis orientation, feet and pelvis height at stride time ``t``
    (steps 1-4 of the module docstring)."""
    q = s.q.tolist()  # Python floats: numpy scalars cost ten times more in the sums below
    stance, other = ("right", "left") if s.d >= 0 else ("left", "right")
    lead_c, other_c = leg_cycles(t, s.t_ds, _t_ss(s))
    phases = {stance: lead_c.phi, other: other_c.phi}
    gravity = s.model.gravity if s.model is not None else 9.81
    turn = _turn(s, t, gravity)
    v = q[8] if turn.speed is None else turn.speed  # the same seen from either
    # frame at a turning touch-down
    st = Style.of(speed_factor(v, gravity, G.l), forward_weight(v, gravity, G.l), s.slope)
    tilt, obliquity, rotation = pelvis_angles(phases["right"], st)
    R_pw = pelvis_orientation(tilt, obliquity, rotation)
    if turn.straight:
        S = _slope(s.slope)
        R_ps = R_pw if s.slope == 0.0 else mat_mul(_slope(-s.slope), R_pw)  # in the slope frame
    else:  # yawed with the body, rolled into the turn
        R_pw = mat_mul(mat_mul(rot_z(turn.pelvis), rot_x(-turn.lean)), R_pw)
        S = _frame(s)
        R_ps = mat_t_mul(S, R_pw)
    offs = {"left": mat_vec(R_ps, (0.0, G.w / 2, 0.0)),
            "right": mat_vec(R_ps, (0.0, -G.w / 2, 0.0))}
    Z = G.l * math.cos(s.slope)
    tan_phi = math.tan(s.slope)
    p0 = (q[2], q[3], Z)
    x2, x3 = (q[0], q[1]), (q[4], q[5])
    lead = contact_leg(stance, lead_c, x3, G, st, (p0, tan_phi, offs[stance]),
                       s.stance_yaw)
    if other_c.contact:
        trail = contact_leg(other, other_c, x2, G, st, (p0, tan_phi, offs[other]),
                            s.swing_yaw)
    else:
        trail = swing_leg(other, other_c, x2, (q[6], q[7]), x3, G, st,
                          (p0, tan_phi, offs[other]), clearance, start,
                          swing_foot_yaw(other_c.s, s.swing_yaw, turn.landing))
    share = lead.weight + trail.weight
    z = (lead.weight * lead.hold + trail.weight * trail.hold) / share if share > 1e-9 else (
        min(lead.hold, trail.hold))
    for leg in (lead, trail):  # no higher than either leg reaches
        z = smin(z, leg.reach, Z_SMOOTH * G.l)
    z = smax(z, G.thigh + 0.05 * G.l, Z_SMOOTH * G.l)  # knees stay above the ground
    P = (p0[0] + (z - Z) * tan_phi, p0[1], z)
    return _Support(st, phases, rotation, R_pw, S, turn, offs, P, z, (lead, trail))


def _t_ss(s: Snapshot) -> float:
    """The single support the stride is drawn with: the one it started with, so that a
    landing moved by step timing (``threelp.stepping``) stretches the swing instead of
    jumping in it."""
    return s.t_ss if s.t_ss_nominal is None else s.t_ss_nominal


def _clock(s: Snapshot) -> float:
    """The stride time [s] the pose is drawn at: the walker's in double support, then
    ``t_ds + swing_share t_ss_nominal``, continuous when the landing moves."""
    if s.swing_share is None or s.t_ss_nominal is None or s.stride_time <= s.t_ds:
        return s.stride_time
    return s.t_ds + s.swing_share * s.t_ss_nominal


def _hip(sup: _Support, side: str) -> Vec:
    o = sup.offs[side]
    return (sup.P[0] + o[0], sup.P[1] + o[1], sup.P[2] + o[2])


def _toe_off_pitch(s: Snapshot, G: Geometry, clearance: float
                   ) -> tuple[float, float, float] | None:
    """The pitch [rad], pitch rate [rad per unit stance progress] and hip-ankle
    distance [m] with which this stride's trailing foot left the ground, from the state
    at the end of double support (``Snapshot.q_toe_off``; the rate from the same state
    ``TOE_OFF_DT`` earlier, the pelvis moved back at its velocity); None if unknown.
    Memoized per toe-off state."""
    if s.q_toe_off is None or s.stride_time < s.t_ds:
        return None
    if s.t_ds <= 0.0:  # no double support: the trailing foot leaves as the other lands,
        s = dataclasses.replace(s, t_ds=NO_DS)  # drawn in contact an instant before
    key = (s.q_toe_off.tobytes(), s.d, s.t_ds, _t_ss(s), s.slope, s.body, clearance,
           None if s.model is None else s.model.gravity, s.heading + s.frame_yaw,
           s.swing_yaw, s.landing_yaw, s.landing_yaw_from, s.landing_yaw_share, s.turn_rate)
    hit = _TOE_OFF.get(key)
    if hit is not None:
        return hit
    pitches, distances = [], []
    for dt in (0.0, TOE_OFF_DT):
        q = s.q_toe_off.copy()
        q[2:4] -= dt * q[8:10]
        sup = _support(dataclasses.replace(s, q=q), G, clearance, s.t_ds * (1.0 - 1e-12) - dt)
        trail = sup.legs[1]
        hip = _hip(sup, trail.side)
        foot = reaching_foot(trail, hip, G, sup.st)
        pitches.append(foot.pitch)
        distances.append(norm(sub(trail.place.point(foot.ankle), hip)))
    stance_time = s.t_ds * 2.0 + _t_ss(s)
    rate = (pitches[0] - pitches[1]) / TOE_OFF_DT * stance_time
    out = (pitches[0], min(max(rate, -TOE_OFF_RATE), TOE_OFF_RATE), distances[0])
    if len(_TOE_OFF) > 64:
        _TOE_OFF.clear()
    _TOE_OFF[key] = out
    return out


# per side: (place_leg key, joint name) and (place_leg frame key, segment)
_LEG_NAMES = {side: (tuple((k, f"{k}_{side}") for k in ("hip", "knee", "ankle", "heel", "mtp",
                                                         "toe")),
                     tuple((f"R_{seg}", f"{seg}_{side}")
                           for seg in ("thigh", "shank", "foot", "toes")))
              for side in ("left", "right")}
# segment -> the joint its frame's origin is at (the table of ``character.conversion``)
ORIGINS: dict[str, str] = {
    "pelvis": "pelvis", "torso": "pelvis", "head": "neck",
    **{f"{seg}_{side}": f"{joint}_{side}" for side in ("left", "right")
       for seg, joint in (("thigh", "hip"), ("shank", "knee"), ("foot", "ankle"),
                          ("toes", "mtp"), ("upper_arm", "shoulder"), ("forearm", "elbow"),
                          ("hand", "wrist"))}}


def human_pose(s: Snapshot, clearance: float = 0.05) -> HumanPose:
    """The human pose of snapshot ``s`` (module docstring); ``clearance`` [share of h1]
    lifts the swinging foot."""
    G = geometry(s.body)
    sup = _support(s, G, clearance, _clock(s), _toe_off_pitch(s, G, clearance))
    S = sup.S
    lead, trail = sup.legs
    placed = {leg.side: place_leg(leg, _hip(sup, leg.side), G, sup.st) for leg in sup.legs}
    off: Vec = (0.0, 0.0, 0.0) if s.offset is None else (
        float(s.offset[0]), float(s.offset[1]), float(s.offset[2]))
    flat_ground = s.slope == 0.0 and sup.turn.straight
    same = flat_ground and off == (0.0, 0.0, 0.0)  # the slope frame is the world's
    pelvis = sup.P if same else moved(off, S, sup.P)
    joints: dict[str, Vec] = {"pelvis": pelvis}
    frames: dict[str, Mat] = {"pelvis": sup.R_pw}
    for side, leg in placed.items():
        joint_names, segment_names = _LEG_NAMES[side]
        for k, name in joint_names:
            joints[name] = leg[k] if same else moved(off, S, leg[k])
        for k, name in segment_names:
            frames[name] = leg[k] if flat_ground else mat_mul(S, leg[k])
    T = sup.turn
    upper_j, upper_f = upper_body(s.body, pelvis, sup.rotation, s.torso_angle, sup.phases,
                                  sup.st, (T.trunk, T.head, T.lean))
    joints.update(upper_j)
    frames.update(upper_f)
    origins = {seg: joints[joint] for seg, joint in ORIGINS.items()}
    angles = clinical_angles(frames, T.walk)
    contacts = {lead.side: True, trail.side: not trail.in_air}
    flat = {side: abs(leg["pitch"]) < FLAT for side, leg in placed.items()}
    lift = placed[trail.side]["toe"][2] if trail.in_air else 0.0  # above the ground
    return HumanPose(joints, frames, origins, angles, contacts, flat, sup.z, lift)
