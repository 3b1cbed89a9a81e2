"""Trunk, head and arms (world frame): counter-rotation and an arm swing that hangs with
gravity.

- Trunk (segment ``torso``, origin at the hip midpoint, neck at ``+z trunk_length``):
  pitched by the model's torso angle from the world vertical, and yawed against the
  pelvis by ``Style.thorax`` of its rotation (the thorax counter-rotates; Perry &
  Burnfield 2010 ch. 9: thorax and pelvis rotate out of phase above about 0.8 m/s).
- Head: the trunk's pitch, no yaw: steady in the walking direction.
- Arms: each shoulder swings in antiphase with the leg of its side, extended at that
  leg's heel strike and flexed half a cycle later, the elbow flexing more in the forward
  swing (Murray et al. 1967; amplitudes from ``Style``, growing with speed).  The swing
  angle is measured from the world vertical, so on a slope or with a leaning trunk the
  arms still hang with gravity; a slight abduction keeps the hands clear of the hips.

Arm frames: ``upper_arm_*`` at the shoulder (elbow at ``-z upper_arm_length``),
``forearm_*`` at the elbow (wrist at ``-z forearm_length``), ``hand_*`` at the wrist
(fingertips at ``-z hand_length``); x forward, y left in the neutral pose.
"""

from __future__ import annotations

import math

from character.style import Style
from character.templates import cycle_cos
from character.vec import Mat, Vec, mat_mul, moved, rot_x, rot_y, rot_z, turn_y
from threelp.body import Body

__all__ = ["ABDUCTION", "ARM_LAG", "upper_body"]

ABDUCTION = math.radians(6.0)  # arm abduction [rad] keeping the hands off the hips
ARM_LAG = 0.05  # the arm is most extended this share of a cycle after its leg's strike
ELBOW_LAG = 0.08


def upper_body(body: Body, pelvis: Vec, pelvis_yaw: float, torso_angle: float,
               phases: dict[str, float], st: Style,
               turn: tuple[float, float, float] = (0.0, 0.0, 0.0)
               ) -> tuple[dict[str, Vec], dict[str, Mat]]:
    """World joints and frames of trunk, head and arms.

    ``pelvis`` world hip midpoint [m]; ``pelvis_yaw`` [rad] the pelvis rotation about the
    vertical (right side forward +); ``phases``: side -> that leg's gait-cycle phase;
    ``turn``: the world yaws [rad] of trunk and head and the lean into a turn [rad]
    (``character.turning``; zeros walking straight along world x).
    """
    yaw = rot_z(-st.thorax * pelvis_yaw)
    R_head = rot_y(torso_angle)
    if turn != (0.0, 0.0, 0.0):
        yaw = mat_mul(mat_mul(rot_z(turn[0]), rot_x(-turn[2])), yaw)
        R_head = mat_mul(rot_z(turn[1]), R_head)
    R_trunk = turn_y(yaw, torso_angle)
    neck = moved(pelvis, R_trunk, (0.0, 0.0, body.trunk_length))
    joints = {"neck": neck, "head_top": moved(neck, R_head, (0.0, 0.0, body.head_length))}
    frames = {"torso": R_trunk, "head": R_head}
    turn = 2.0 * st.forward - 1.0
    for side, sign, R_abduct, (j_sh, j_el, j_wr, j_tip, f_up, f_fore, f_hand) in _ARMS:
        c = -cycle_cos(phases[side], ARM_LAG)  # -1 at the leg's heel strike
        swing = st.arm_mean + turn * st.arm_swing * c
        elbow = st.elbow + st.elbow_swing * -cycle_cos(phases[side], ELBOW_LAG)
        shoulder = moved(neck, R_trunk, (0.0, sign * body.shoulder_width / 2,
                                         -body.shoulder_drop))
        R_up = turn_y(mat_mul(yaw, R_abduct), -swing)
        R_fore = turn_y(R_up, -elbow)
        el = moved(shoulder, R_up, (0.0, 0.0, -body.upper_arm_length))
        wr = moved(el, R_fore, (0.0, 0.0, -body.forearm_length))
        joints[j_sh], joints[j_el], joints[j_wr] = shoulder, el, wr
        joints[j_tip] = moved(wr, R_fore, (0.0, 0.0, -body.hand_length))
        frames[f_up], frames[f_fore], frames[f_hand] = R_up, R_fore, R_fore
    return joints, frames


# per side: the side, its outward sign, the arm's abduction, joint and frame names
_ARMS = tuple(
    (side, sign, rot_x(sign * ABDUCTION),
     tuple(f"{k}_{side}" for k in ("shoulder", "elbow", "wrist", "fingertip", "upper_arm",
                                   "forearm", "hand")))
    for side, sign in (("left", 1.0), ("right", -1.0)))
