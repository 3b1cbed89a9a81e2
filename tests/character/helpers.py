"""Shared walkers and geometry checks for the character tests."""

from __future__ import annotations

import math

import numpy as np

from character import JOINTS, SEGMENTS, pose
from character.meshes import FOOT_WIDTH
from character.swing import LAND_ALIGN, LEAVE_ALIGN
from threelp import frames
from threelp.body import Body
from threelp.walker import GaitParameters, Snapshot, Walker

__all__ = ["GROUND_TOL", "HUMAN", "check_pose", "human_walker", "quat_rotate", "stride_poses",
           "walk_cycle"]

# seed 001's comparison case: 70 kg, 1.7 m, 1.3 m/s, 1.8 steps/s, seed 000 eq. (43)
HUMAN = GaitParameters(body=Body.human(70, 1.7), speed=1.3, step_frequency=1.8,
                       ds_fraction=0.345 - 0.09 * 1.3)
GROUND_TOL = 1e-3  # [m] nothing enters the ground by more (issue 10 acceptance)


def human_walker(params: GaitParameters = HUMAN) -> Walker:
    return Walker.from_parameters(params)


def stride_poses(walker: Walker, seconds: float, fps: float = 240.0, **kw):
    """``(snapshot, pose)`` pairs over ``seconds`` (advances the walker)."""
    out = []
    for _ in range(round(seconds * fps) + 1):
        s = walker.snapshot()
        out.append((s, pose(s, **kw)))
        if walker.advance(1.0 / fps) is not None:
            break
    return out


def walk_cycle(params: GaitParameters, samples: int = 400, settle: int = 4):
    """One gait cycle from a right heel strike after ``settle`` strides: cycle
    percentages (``samples``,) and the ``(snapshot, pose)`` pairs."""
    w = Walker.from_parameters(params)
    for _ in range(settle):
        s = w.snapshot()
        w.advance(s.t_ds + s.t_ss - s.stride_time)
    if w.snapshot().d != 1:
        s = w.snapshot()
        w.advance(s.t_ds + s.t_ss - s.stride_time)
    s0 = w.snapshot()
    T = s0.t_ds + s0.t_ss
    out = []
    for _ in range(samples):
        s = w.snapshot()
        out.append((s, pose(s)))
        w.advance(2.0 * T / samples)
    return np.arange(samples) * 100.0 / samples, out


def quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    w, u = q[0], q[1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def _local_offsets(body: Body) -> dict[str, list[tuple[str, np.ndarray]]]:
    """Joint positions in each segment's local frame (the character.conversion table),
    written out again here from the table, not taken from the code."""
    ball = body.foot_length - body.toe_length - body.heel_length
    top = body.trunk_length - body.shoulder_drop
    out = {"torso": [("pelvis", np.zeros(3)), ("neck", np.array([0, 0, body.trunk_length])),
                     ("shoulder_left", np.array([0, body.shoulder_width / 2, top])),
                     ("shoulder_right", np.array([0, -body.shoulder_width / 2, top]))],
           "head": [("neck", np.zeros(3)), ("head_top", np.array([0, 0, body.head_length]))],
           "pelvis": [("pelvis", np.zeros(3)),
                      ("hip_left", np.array([0, body.pelvis_width / 2, 0])),
                      ("hip_right", np.array([0, -body.pelvis_width / 2, 0]))]}
    for side in ("left", "right"):
        out["thigh_" + side] = [("hip_" + side, np.zeros(3)),
                                ("knee_" + side, np.array([0, 0, -body.thigh_length]))]
        out["shank_" + side] = [("knee_" + side, np.zeros(3)),
                                ("ankle_" + side, np.array([0, 0, -body.shank_length]))]
        out["foot_" + side] = [("ankle_" + side, np.zeros(3)),
                               ("mtp_" + side, np.array([ball, 0, -body.ankle_height])),
                               ("heel_" + side, np.array([-body.heel_length, 0,
                                                          -body.ankle_height]))]
        out["toes_" + side] = [("mtp_" + side, np.zeros(3)),
                               ("toe_" + side, np.array([body.toe_length, 0, 0]))]
        out["upper_arm_" + side] = [("shoulder_" + side, np.zeros(3)),
                                    ("elbow_" + side, np.array([0, 0, -body.upper_arm_length]))]
        out["forearm_" + side] = [("elbow_" + side, np.zeros(3)),
                                  ("wrist_" + side, np.array([0, 0, -body.forearm_length]))]
        out["hand_" + side] = [("wrist_" + side, np.zeros(3)),
                               ("fingertip_" + side, np.array([0, 0, -body.hand_length]))]
    return out


def _lengths(body: Body) -> list[tuple[str, str, float]]:
    ball = body.foot_length - body.toe_length
    out = [("hip_left", "hip_right", body.pelvis_width),
           ("pelvis", "neck", body.trunk_length), ("neck", "head_top", body.head_length),
           ("shoulder_left", "shoulder_right", body.shoulder_width)]
    for side in ("left", "right"):
        j = {k: f"{k}_{side}" for k in ("hip", "knee", "ankle", "heel", "mtp", "toe",
                                         "shoulder", "elbow", "wrist", "fingertip")}
        out += [(j["hip"], j["knee"], body.thigh_length),
                (j["knee"], j["ankle"], body.shank_length),
                (j["ankle"], j["heel"], math.hypot(body.heel_length, body.ankle_height)),
                (j["ankle"], j["mtp"], math.hypot(ball - body.heel_length,
                                                  body.ankle_height)),
                (j["heel"], j["mtp"], ball), (j["mtp"], j["toe"], body.toe_length),
                (j["shoulder"], j["elbow"], body.upper_arm_length),
                (j["elbow"], j["wrist"], body.forearm_length),
                (j["wrist"], j["fingertip"], body.hand_length)]
    return out


def check_pose(s: Snapshot, p, tol: float = 1e-9, *, ground: bool = True) -> None:
    """Geometry every pose must satisfy: names, finiteness, unit quaternions, segment
    frames that carry the joints, every segment at its length, nothing below the ground
    (``ground``; a fallen walker's last state may fold through it), knees never
    hyperextended."""
    body = s.body
    assert set(p.segments) == set(SEGMENTS)
    assert set(p.joints) == set(JOINTS)
    for name, (pos, q) in p.segments.items():
        assert pos.shape == (3,) and q.shape == (4,), name
        assert np.all(np.isfinite(pos)) and np.all(np.isfinite(q)), name
        assert abs(np.linalg.norm(q) - 1.0) < 1e-12, name
    for name, x in p.joints.items():
        assert x.shape == (3,) and np.all(np.isfinite(x)), name
    for seg, items in _local_offsets(body).items():
        pos, q = p.segments[seg]
        for joint, local in items:
            np.testing.assert_allclose(quat_rotate(q, local) + pos, p.joints[joint],
                                       atol=tol, err_msg=f"{seg}: {joint}")
    for a, b, length in _lengths(body):
        assert abs(np.linalg.norm(p.joints[a] - p.joints[b]) - length) < tol, f"{a}-{b}"
    for side in ("left", "right"):
        for j in ("hip_", "knee_", "ankle_", "heel_", "mtp_", "toe_") if ground else ():
            height = frames.slope_point(s, p.joints[j + side])[2]
            assert height >= -GROUND_TOL, f"{j}{side} {height:.4f} m below the ground"
        assert p.joint_angles["knee_flexion_" + side] >= -1e-7, "knee hyperextended"
    for k, v in p.joint_angles.items():
        assert math.isfinite(v), k


def feet_apart(s, p) -> None:
    """The two soles never overlap: each is the rectangle around its heel-toe line, as
    wide as the foot, in the ground plane; checked whenever both are below ankle height
    (two feet in the air high above each other may pass) and the 3LP itself keeps its
    foot points a sole apart while both feet are down or one is leaving or landing (a
    swinging foot goes around the stance foot, but it leaves from and lands on its 3LP
    point: the first ``LEAVE_ALIGN`` and the last ``LAND_ALIGN`` of the swing).
    Landing within a sole of the other foot is the walker's to avoid (a backward push
    on a narrow base, e.g. 0.75 m/s at half the natural width with a push of -5.5 % of
    the weight, lands the 3LP point 6.5 cm beside the other)."""
    width = FOOT_WIDTH * s.body.height
    d = s.q[0:2] - s.q[4:6]
    share = s.swing_share or 0.0
    landing = s.stride_time < s.t_ds or not LEAVE_ALIGN <= share <= 1.0 - LAND_ALIGN
    if landing and abs(d[1]) < width and abs(d[0]) < s.body.foot_length:
        return
    soles = []
    for side in ("left", "right"):
        heel, toe = (frames.slope_point(s, p.joints[f"{k}_{side}"]) for k in ("heel", "toe"))
        if max(heel[2], toe[2]) > s.body.ankle_height:
            return
        soles.append((heel[:2], toe[:2]))
    half_width = 0.5 * width  # the drawn soles
    assert not _overlap(*soles, half_width), "the soles overlap"


def _overlap(a, b, hw: float) -> bool:
    """Separating-axis test of two rectangles given by their center lines and half
    width ``hw``."""
    def corners(line):
        p0, p1 = line
        u = (p1 - p0) / max(np.linalg.norm(p1 - p0), 1e-12)
        v = np.array([-u[1], u[0]])
        return np.array([p0 + hw * v, p0 - hw * v, p1 + hw * v, p1 - hw * v]), u, v

    ca, ua, va = corners(a)
    cb, ub, vb = corners(b)
    for axis in (ua, va, ub, vb):
        pa, pb = ca @ axis, cb @ axis
        if pa.max() < pb.min() or pb.max() < pa.min():
            return False
    return True
