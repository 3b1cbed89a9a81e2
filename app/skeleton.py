"""Pose of a snapshot: ``character.pose`` when the character package is there, else a stick
figure computed here (hips, knees by two-link IK, ankles, toes, torso, head).

``pose(snapshot, clearance)`` returns an object with ``joints`` (name -> world (3,)),
``segments`` (name -> (position, wxyz); empty for the stick figure) and ``joint_angles``
(degrees).  ``HAVE_CHARACTER`` says which one is in use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from threelp.walker import Snapshot, slope_to_world

try:  # pragma: no cover - depends on the concurrent character package
    import character as _character

    _pose = getattr(_character, "pose", None)
    HAVE_CHARACTER = callable(_pose)
except ImportError:  # pragma: no cover
    _character = None
    _pose = None
    HAVE_CHARACTER = False

__all__ = ["BONES", "HAVE_CHARACTER", "StickPose", "pose", "stick_pose"]

# Joint pairs drawn as bones (names of ``Pose.joints``).
BONES = (
    ("pelvis", "neck"), ("neck", "head_top"),
    ("hip_left", "hip_right"),
    ("hip_left", "knee_left"), ("knee_left", "ankle_left"), ("ankle_left", "toe_left"),
    ("ankle_left", "heel_left"), ("heel_left", "toe_left"),
    ("hip_right", "knee_right"), ("knee_right", "ankle_right"), ("ankle_right", "toe_right"),
    ("ankle_right", "heel_right"), ("heel_right", "toe_right"),
)


@dataclass
class StickPose:
    joints: dict[str, np.ndarray]
    segments: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    joint_angles: dict[str, float] = field(default_factory=dict)
    contacts: dict[str, bool] = field(default_factory=dict)


def _knee(hip: np.ndarray, ankle: np.ndarray, l1: float, l2: float) -> np.ndarray:
    """Two-link IK in the sagittal plane through hip and ankle, knee forward (+x)."""
    d = ankle - hip
    L = float(np.linalg.norm(d))
    L = min(max(L, 1e-6), l1 + l2 - 1e-9)
    u = d / max(float(np.linalg.norm(d)), 1e-9)
    a = (l1 * l1 - l2 * l2 + L * L) / (2 * L)
    h = math.sqrt(max(l1 * l1 - a * a, 0.0))
    fwd = np.array([1.0, 0.0, 0.0]) - u[0] * u  # perpendicular to u, toward +x
    n = float(np.linalg.norm(fwd))
    fwd = fwd / n if n > 1e-9 else np.array([1.0, 0.0, 0.0])
    return hip + a * u + h * fwd


def stick_pose(s: Snapshot, clearance: float = 0.05) -> StickPose:
    """A stick figure (world frame, z up) of ``s``; the swing foot lifts by
    ``sin(pi (t - t_ds) / t_ss) clearance h1`` in single support."""
    b = s.body
    R = slope_to_world(s.slope)
    q = s.q
    H = b.h1
    pelvis = np.array([q[2], q[3], H])
    stance = np.array([q[4], q[5], 0.0])
    swing = np.array([q[0], q[1], 0.0])
    if s.stride_time > s.t_ds and s.t_ss > 0:
        r = (s.stride_time - s.t_ds) / s.t_ss
        swing[2] = math.sin(math.pi * min(max(r, 0.0), 1.0)) * clearance * H
    right_stance = s.d == 1
    side = {"right": stance if right_stance else swing, "left": swing if right_stance else stance}
    half = 0.5 * b.pelvis_width
    j: dict[str, np.ndarray] = {"pelvis": pelvis}
    l1, l2, ah = b.thigh_length, b.shank_length, b.ankle_height
    heel, foot = b.heel_length, b.foot_length
    for name, sign in (("left", 1.0), ("right", -1.0)):
        hip = pelvis + np.array([0.0, sign * half, 0.0])
        f = side[name]
        ankle = f + np.array([0.0, 0.0, ah])
        j[f"hip_{name}"] = hip
        j[f"knee_{name}"] = _knee(hip, ankle, l1, l2)
        j[f"ankle_{name}"] = ankle
        j[f"heel_{name}"] = f + np.array([-heel, 0.0, 0.0])
        j[f"toe_{name}"] = f + np.array([foot - heel, 0.0, 0.0])
    th = s.torso_angle
    up = np.array([math.sin(th + s.slope), 0.0, math.cos(th + s.slope)])
    up_s = R.T @ up  # torso angle is from the world vertical
    j["neck"] = pelvis + b.trunk_length * up_s
    j["head_top"] = j["neck"] + b.head_length * up_s
    O = np.zeros(3) if s.offset is None else np.asarray(s.offset, dtype=float)
    out = {k: R @ v + O for k, v in j.items()}
    return StickPose(out, contacts={"left": not right_stance or s.stride_time < s.t_ds,
                                    "right": right_stance or s.stride_time < s.t_ds})


FAILURES: list[str] = []  # character.pose errors (the frame is drawn as a stick figure)


def pose(s: Snapshot, clearance: float = 0.05):
    """``character.pose(s, clearance=...)`` if available, else (or if it fails for this
    snapshot: the frame must be drawn) ``stick_pose``."""
    if HAVE_CHARACTER:
        try:
            return _pose(s, clearance=clearance)
        except Exception as err:  # logged; the walk goes on
            FAILURES.append(f"{type(err).__name__}: {err}")
            del FAILURES[:-20]
    return stick_pose(s, clearance)
