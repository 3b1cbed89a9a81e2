"""``pose(snapshot)``: one walker snapshot -> one human skeleton pose (names and frames).

The conversion itself is ``character.human`` (closed form, history-free); this module
holds the public names and the ``Pose`` a caller gets.

Frames.  World: z up, x forward (horizontal), y left; the slope frame (x up the slope,
z normal) is ``threelp.walker.slope_to_world(slope)`` away.  Every segment has a local
frame that equals the world frame in the neutral standing pose on flat ground (x
forward, y left, z up) with its origin at its proximal joint, and world point =
``rotate(quaternion) @ local + position`` (quaternions ``wxyz`` like viser):

==============  ==========  ====================================================
segment         origin      distal points in the local frame
==============  ==========  ====================================================
``pelvis``      hip middle  hips at ``(0, +-pelvis_width/2, 0)``
``torso``       hip middle  neck at ``(0, 0, trunk_length)``; shoulders at ``(0,
                            +-shoulder_width/2, trunk_length - shoulder_drop)``
``head``        neck        head top at ``(0, 0, head_length)``
``thigh_*``     hip         knee at ``(0, 0, -thigh_length)``
``shank_*``     knee        ankle at ``(0, 0, -shank_length)``
``foot_*``      ankle       heel at ``(-heel_length, 0, -ankle_height)``, ball (MTP)
                            at ``(foot_length - toe_length - heel_length, 0,
                            -ankle_height)``
``toes_*``      ball (MTP)  toe tip at ``(toe_length, 0, 0)``
``upper_arm_*`` shoulder    elbow at ``(0, 0, -upper_arm_length)``
``forearm_*``   elbow       wrist at ``(0, 0, -forearm_length)``
``hand_*``      wrist       fingertips at ``(0, 0, -hand_length)``
==============  ==========  ====================================================

Clinical joint angles: ``character.clinical`` (one table of names and signs).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import chain

import numpy as np

from character.clinical import CLINICAL
from character.human import ORIGINS, human_pose
from threelp.errors import ParameterError
from threelp.rotation import from_matrix
from threelp.walker import Snapshot

__all__ = ["ANGLES", "BONES", "CLEARANCE_RANGE", "JOINTS", "SEGMENTS", "SIDES", "Pose",
           "pose"]

SIDES = ("left", "right")
_LIMB_SEGMENTS = ("thigh", "shank", "foot", "toes", "upper_arm", "forearm", "hand")
SEGMENTS = ("pelvis", "torso", "head",
            *(f"{k}_{side}" for side in SIDES for k in _LIMB_SEGMENTS))
_LIMB_JOINTS = ("hip", "knee", "ankle", "heel", "mtp", "toe", "shoulder", "elbow", "wrist",
                "fingertip")
JOINTS = ("pelvis", "neck", "head_top",
          *(f"{k}_{side}" for side in SIDES for k in _LIMB_JOINTS))
# joint pairs a stick figure draws as bones (names of ``Pose.joints``)
BONES = (("pelvis", "neck"), ("neck", "head_top"), ("hip_left", "hip_right"),
         ("shoulder_left", "shoulder_right"),
         *((f"{a}_{side}", f"{b}_{side}") for side in SIDES
           for a, b in (("hip", "knee"), ("knee", "ankle"), ("ankle", "heel"),
                        ("ankle", "mtp"), ("heel", "mtp"), ("mtp", "toe"),
                        ("shoulder", "elbow"), ("elbow", "wrist"), ("wrist", "fingertip"))))
ANGLES = CLINICAL
_ORIGIN_ROWS = np.array([JOINTS.index(ORIGINS[k]) for k in SEGMENTS])  # rows of the joints
CLEARANCE_RANGE = (0.0, 0.5)  # swing-foot lift [share of h1] that pose() accepts


@dataclass(frozen=True)
class Pose:
    """One skeleton pose (world frame, SI units, angles in degrees).

    ``segments``: name -> (position (3,), quaternion wxyz (4,)) of the segment frame;
    ``joints``: name -> position (3,); ``joint_angles``: clinical angles [deg]
    (``ANGLES``); ``contacts``: "left"/"right" -> foot on the ground; ``flat``: foot
    flat on the ground; ``pelvis_height``: slope-normal pelvis height [m];
    ``toe_lift`` [m] of the swinging toe above the ground; ``time`` [s] of the snapshot.
    """

    segments: dict[str, tuple[np.ndarray, np.ndarray]]
    joints: dict[str, np.ndarray]
    joint_angles: dict[str, float]
    contacts: dict[str, bool]
    flat: dict[str, bool] = field(default_factory=dict)
    pelvis_height: float = float("nan")
    toe_lift: float = 0.0
    time: float = 0.0


def pose(snapshot: Snapshot, *, clearance: float = 0.05) -> Pose:
    """The skeleton pose of one walker ``snapshot`` (``character.human``).

    ``clearance``: extra lift of the swinging foot as a fraction of the leg length
    ``h1`` (the GUI offers 0..0.2; ``CLEARANCE_RANGE`` is accepted).
    """
    lo, hi = CLEARANCE_RANGE
    if isinstance(clearance, bool) or not isinstance(clearance, (int, float, np.floating)):
        raise ParameterError("clearance", clearance, lo, hi, "", "a number, share of h1")
    if not lo <= float(clearance) <= hi:
        raise ParameterError("clearance", clearance, lo, hi, "", "a fraction of h1")
    h = human_pose(snapshot, float(clearance))
    # one array each, rows as views (np.fromiter on the flat floats: no per-tuple parsing)
    joints = np.fromiter(chain.from_iterable([h.joints[k] for k in JOINTS]), float,
                         3 * len(JOINTS)).reshape(-1, 3)
    origins = joints[_ORIGIN_ROWS]  # every segment's origin is one of its joints
    frames = np.fromiter(chain.from_iterable([h.frames[k] for k in SEGMENTS]), float,
                         9 * len(SEGMENTS)).reshape(-1, 3, 3)
    # (the lengths match by construction: the rows were built from the same name tables)
    segments = dict(zip(SEGMENTS, zip(origins, from_matrix(frames), strict=False), strict=False))
    return Pose(segments=segments, joints=dict(zip(JOINTS, joints, strict=False)),
                joint_angles=h.angles, contacts=h.contacts, flat=h.flat,
                pelvis_height=h.pelvis_height, toe_lift=h.toe_lift,
                time=float(snapshot.time))
