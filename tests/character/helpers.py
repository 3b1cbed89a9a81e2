"""Shared walkers and geometry checks for the character tests."""

from __future__ import annotations

import math

import numpy as np

from character import JOINTS, SEGMENTS, pose
from threelp.body import Body
from threelp.walker import GaitParameters, Snapshot, Walker, slope_to_world

__all__ = ["HUMAN", "check_pose", "human_walker", "quat_rotate", "stride_poses"]

# seed 001's comparison case: 70 kg, 1.7 m, 1.3 m/s, 1.8 steps/s, seed 000 eq. (43)
HUMAN = GaitParameters(body=Body.human(70, 1.7), speed=1.3, step_frequency=1.8,
                       ds_fraction=0.345 - 0.09 * 1.3)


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


def quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    w, u = q[0], q[1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def _local_offsets(body: Body) -> dict[str, list[tuple[str, np.ndarray]]]:
    """Joint positions in each segment's local frame (character.conversion docstring)."""
    toe = body.foot_length - body.heel_length
    out = {"torso": [("pelvis", np.zeros(3)), ("neck", np.array([0, 0, body.trunk_length]))],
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
                               ("toe_" + side, np.array([toe, 0, -body.ankle_height])),
                               ("heel_" + side, np.array([-body.heel_length, 0,
                                                          -body.ankle_height]))]
    return out


def check_pose(s: Snapshot, p, tol: float = 1e-9, *, ground: bool = True) -> None:
    """Geometry every pose must satisfy: names, finiteness, unit quaternions, segment
    frames that carry the joints (so every segment keeps its length), heel not below toe,
    nothing below the ground (``ground``; a fallen walker's last state may fold through
    it), knee never hyperextended."""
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
    toe_len = body.foot_length - body.heel_length
    for side in ("left", "right"):
        J = {k: p.joints[f"{k}_{side}"] for k in ("hip", "knee", "ankle", "heel", "toe")}
        for a, b, length in (("hip", "knee", body.thigh_length),
                             ("knee", "ankle", body.shank_length),
                             ("ankle", "toe", math.hypot(toe_len, body.ankle_height)),
                             ("ankle", "heel", math.hypot(body.heel_length, body.ankle_height)),
                             ("heel", "toe", body.foot_length)):
            assert abs(np.linalg.norm(J[a] - J[b]) - length) < tol, f"{a}-{b} {side}"
    assert abs(np.linalg.norm(p.joints["hip_left"] - p.joints["hip_right"])
               - body.pelvis_width) < tol
    assert abs(np.linalg.norm(p.joints["neck"] - p.joints["pelvis"]) - body.trunk_length) < tol
    R = slope_to_world(s.slope)
    for side in ("left", "right"):
        heel = R.T @ p.joints["heel_" + side]
        toe = R.T @ p.joints["toe_" + side]
        assert heel[2] >= toe[2] - tol, f"heel below toe ({side})"
        for j in ("hip_", "knee_", "ankle_", "heel_", "toe_") if ground else ():
            assert (R.T @ p.joints[j + side])[2] >= -tol, f"{j}{side} below the ground"
        assert p.joint_angles["knee_flexion_" + side] >= -1e-7, "knee hyperextended"
    for k, v in p.joint_angles.items():
        assert math.isfinite(v), k
