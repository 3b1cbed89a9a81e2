"""The pelvis in 3D: tilt, obliquity and rotation over the gait cycle (world frame).

Normative pelvis motion in free walking (Kadaba et al. 1990; Perry & Burnfield 2010,
ch. 9), right-side convention, over the right leg's cycle ``phi`` (0 = right heel
strike):

- tilt: a mean anterior tilt (about 10 degrees) with a small twice-per-cycle
  oscillation, most anterior in terminal stance of either leg;
- obliquity (right side up +): the swing side drops in loading response, so the right
  side is highest just after right heel strike (about 15 % of the cycle) and lowest
  half a cycle later;
- rotation (right side forward +): the leading side forward at its heel strike (walking
  backward the leading side is the one behind, so the rotation turns around with
  ``Style.forward``).

Amplitudes come from ``Style`` (they grow with speed); the world orientation is
``Ry(tilt) Rx(-obliquity) Rz(rotation)``, the Cardan sequence ``character.clinical``
reads back.
"""

from __future__ import annotations

import math

from character.style import Style
from character.templates import cycle_cos
from character.vec import Mat

__all__ = ["OBLIQUITY_PEAK", "ROTATION_PEAK", "TILT_PEAK", "pelvis_angles",
           "pelvis_orientation"]

TILT_PEAK = 0.45  # most anterior tilt at 45 % and 95 % of the cycle
OBLIQUITY_PEAK = 0.136  # right side highest at 15 %
ROTATION_PEAK = 0.02  # right side most forward at 2 %


def pelvis_angles(phi_right: float, st: Style) -> tuple[float, float, float]:
    """``(tilt, obliquity, rotation)`` [rad] at the right leg's phase ``phi_right``."""
    tilt = st.tilt + st.tilt_amplitude * cycle_cos(phi_right, TILT_PEAK, 2.0)
    obliquity = st.obliquity * cycle_cos(phi_right, OBLIQUITY_PEAK)
    rotation = (2.0 * st.forward - 1.0) * st.rotation * cycle_cos(phi_right, ROTATION_PEAK)
    return tilt, obliquity, rotation


def pelvis_orientation(tilt: float, obliquity: float, rotation: float) -> Mat:
    """World rotation matrix of the pelvis from its clinical angles [rad]:
    ``Ry(tilt) Rx(-obliquity) Rz(rotation)`` multiplied out."""
    ca, sa = math.cos(tilt), math.sin(tilt)
    cb, sb = math.cos(-obliquity), math.sin(-obliquity)
    cc, sc = math.cos(rotation), math.sin(rotation)
    return (ca * cc + sa * sb * sc, sa * sb * cc - ca * sc, sa * cb,
            cb * sc, cb * cc, -sb,
            ca * sb * sc - sa * cc, sa * sc + ca * sb * cc, ca * cb)
