"""Clinical joint angles [deg] from segment frames (conventional gait model conventions).

The conventional gait model (Plug-in Gait; Kadaba et al. 1990, Davis et al. 1991)
reports each joint as three Cardan angles of the distal segment relative to the
proximal one, in the sequence flexion (about the proximal segment's lateral axis y),
then ab/adduction (about the floating forward axis x'), then rotation (about the
distal segment's long axis z'').  Our frames (``character.vec``): x forward, y left,
z up (proximal) in the neutral standing pose, so every angle is 0 standing upright with
the feet at right angles to the shanks.  With ``R_rel = Ry(a) Rx(b) Rz(c)``:

=====================================  ================================================
angle                                  sign (positive)
=====================================  ================================================
``pelvis_tilt``                        anterior: the pelvis tips forward (``a``)
``pelvis_obliquity``                   right side up (``-b``, right-side convention)
``pelvis_rotation``                    right side forward (``c``, right-side convention)
``hip_flexion_{side}``                 thigh forward of the pelvis (``-a``)
``hip_adduction_{side}``               thigh toward the midline (``b`` right, ``-b`` left)
``hip_rotation_{side}``                internal: knee turned medially (``c`` / ``-c``)
``knee_flexion_{side}``                shank behind the thigh (``a``)
``ankle_dorsiflexion_{side}``          toes up relative to the shank (``-a``); 0 with the
                                       foot at right angles to the shank
``foot_progression_{side}``            internal: toes turned medially from the walking
                                       direction (foot yaw, ``+`` right, ``-`` left)
``thorax_rotation``                    thorax relative to the pelvis, right side forward
``shoulder_flexion_{side}``            upper arm forward of the thorax (``-a``)
``elbow_flexion_{side}``               forearm forward of the upper arm (``-a``)
=====================================  ================================================

Pelvis angles are relative to the progression frame (world x along the walking
direction, z up), so on a slope the tilt is measured from gravity, as in a gait lab.
"""

from __future__ import annotations

import math

from character.vec import Mat, mat_t_mul, rot_z

__all__ = ["CLINICAL", "cardan_yxz", "clinical_angles"]

SIDED = ("hip_flexion", "hip_adduction", "hip_rotation", "knee_flexion",
         "ankle_dorsiflexion", "foot_progression", "shoulder_flexion", "elbow_flexion")
CLINICAL = ("pelvis_tilt", "pelvis_obliquity", "pelvis_rotation", "thorax_rotation",
            *(f"{k}_{s}" for s in ("left", "right") for k in SIDED))


def cardan_yxz(R: Mat) -> tuple[float, float, float]:
    """``(a, b, c)`` [rad] with ``R = Ry(a) Rx(b) Rz(c)``, ``|b| <= pi/2`` (``R`` a
    row-major 9-tuple, ``character.vec``)."""
    b = math.asin(min(max(-R[5], -1.0), 1.0))
    a = math.atan2(R[2], R[8])
    c = math.atan2(R[3], R[4])
    return a, b, c


def _relative_yxz(a: Mat, b: Mat) -> tuple[float, float, float]:
    """``cardan_yxz(a^T b)`` from the five entries of ``a^T b`` it needs."""
    r2 = a[0] * b[2] + a[3] * b[5] + a[6] * b[8]
    r3 = a[1] * b[0] + a[4] * b[3] + a[7] * b[6]
    r4 = a[1] * b[1] + a[4] * b[4] + a[7] * b[7]
    r5 = a[1] * b[2] + a[4] * b[5] + a[7] * b[8]
    r8 = a[2] * b[2] + a[5] * b[5] + a[8] * b[8]
    return (math.atan2(r2, r8), math.asin(min(max(-r5, -1.0), 1.0)), math.atan2(r3, r4))


def _relative_y(a: Mat, b: Mat) -> float:
    """The first angle of ``_relative_yxz(a, b)`` (flexion) alone."""
    return math.atan2(a[0] * b[2] + a[3] * b[5] + a[6] * b[8],
                      a[2] * b[2] + a[5] * b[5] + a[8] * b[8])


def clinical_angles(frames: dict[str, Mat], heading: float = 0.0) -> dict[str, float]:
    """Clinical angles [deg] (module table) from world segment frames ``frames`` (name ->
    rotation, columns x, y, z; the ``character.SEGMENTS`` names); ``heading`` [rad] is
    the walking direction's yaw from world x."""
    deg = math.degrees
    pelvis, torso = frames["pelvis"], frames["torso"]
    a, b, c = cardan_yxz(pelvis if heading == 0.0 else mat_t_mul(rot_z(heading), pelvis))
    out = {"pelvis_tilt": deg(a), "pelvis_obliquity": deg(-b), "pelvis_rotation": deg(c),
           "thorax_rotation": deg(_relative_yxz(pelvis, torso)[2])}
    ch, sh = math.cos(heading), math.sin(heading)  # rot_z(-heading) on the foot's x axis
    for sign, (thigh, shank, foot, arm, forearm), (hf, ha, hr, kf, ad, fp, sf, ef) in _SIDES:
        R_thigh, R_shank, R_foot, R_arm = frames[thigh], frames[shank], frames[foot], frames[arm]
        a, b, c = _relative_yxz(pelvis, R_thigh)
        out[hf], out[ha], out[hr] = deg(-a), deg(sign * b), deg(sign * c)
        out[kf] = deg(_relative_y(R_thigh, R_shank))
        out[ad] = deg(-_relative_y(R_shank, R_foot))
        x0, x1 = ch * R_foot[0] + sh * R_foot[3], -sh * R_foot[0] + ch * R_foot[3]
        out[fp] = deg(sign * math.atan2(x1, x0))
        out[sf] = deg(-_relative_y(torso, R_arm))
        out[ef] = deg(-_relative_y(R_arm, frames[forearm]))
    return out


# per side: the sign of the right-side convention, segment names, angle names
_SIDES = tuple(
    (sign, tuple(f"{k}_{side}" for k in ("thigh", "shank", "foot", "upper_arm", "forearm")),
     tuple(f"{k}_{side}" for k in SIDED))
    for side, sign in (("left", -1.0), ("right", 1.0)))
