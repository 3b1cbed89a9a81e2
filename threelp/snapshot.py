"""What a walker reports: its state in the world and the snapshot the character draws.

``WalkerState`` is the world-frame view (z up); ``Snapshot`` is everything needed to draw
a frame in the stride frame (the state ``q``, the stride timing actually walked, the
inputs and contact torques, the feet's yaws), with ``heading``, ``slope`` and ``offset``
placing the stride frame in the world (``threelp.frames``, the one place for it):
``world = Rz(heading) slope_to_world(slope) @ p + offset`` (``frames.world_point``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from threelp.body import Body
from threelp.model import Model

__all__ = ["Snapshot", "StepPlan", "WalkerState", "contact_inputs", "slope_to_world"]


def slope_to_world(slope: float) -> np.ndarray:
    """Rotation from the slope frame (x up the slope, z normal) to the world (z up)."""
    c, s = math.cos(slope), math.sin(slope)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


@dataclass(frozen=True)
class WalkerState:
    """World-frame (z up, x horizontal forward) positions [m] and velocities [m/s]."""

    pelvis: np.ndarray
    pelvis_velocity: np.ndarray
    stance_foot: np.ndarray
    swing_foot: np.ndarray
    swing_foot_velocity: np.ndarray
    support: str  # "left" | "right": the stance foot
    phase: str  # "double" | "single"
    phase_time: float  # [s] since the phase began
    stride: int
    time: float
    heading: float = 0.0  # [rad] world yaw of the stride frame (accumulated, not wrapped)


@dataclass(frozen=True)
class Snapshot:
    """Everything the character needs to draw a frame (stride frame unless noted).

    The stride frame: x forward along the stride's heading and up the slope, y left, z
    normal to the slope.  In the world (z up) a point ``p`` of it is at
    ``Rz(heading) slope_to_world(slope) Rz(frame_yaw) p + offset``
    (``threelp.frames.world_point``, the one place that maps snapshots into the world).
    ``frame_yaw`` is 0 but on a slope for half a stride after a turning landing: there the
    ground re-tilts (the slope rises along the new heading), and the drawn frame turns
    from the old one, yawed inside its slope plane, to the new (``heading + frame_yaw``
    stays the stride's heading), so nothing jumps in the world.  Straight walking
    has ``heading == 0`` and every yaw zero: the world map is the slope's alone.

    Turning (``threelp.steering``): at each touch-down the stride frame yaws by the turn
    planned for that landing about the landing foot, so the feet stay put in the world.
    Yaws [rad] (left +) of the frame each foot landed in, relative to this stride frame:

    - ``stance_yaw``: the stance foot's (it landed in this frame: 0);
    - ``swing_yaw``: the swing foot's own last landing, ``-turn`` of the touch-down that
      started this stride.  The trailing foot keeps it through double support (standing,
      it does not rotate on the ground); in the swing the foot turns toward
    - ``landing_yaw``: the yaw it lands with, the next frame's (fixed for the stride,
      unless a push against the turn makes it turn less: ``landing_yaw_from`` is then the
      yaw before and ``landing_yaw_share`` the swing share when it changed, from which
      the drawn body blends to the new one);
    - ``turn_rate`` [rad/s]: ``landing_yaw`` over the stride's nominal duration
      ``t_ds + t_ss_nominal`` (the rate the walk turns at now).

    ``q``, ``q_toe_off``, ``cop_*``, ``R`` and the torques are in this stride frame (the
    toe-off state is taken after this stride's yaw); ``swing_share``, ``t_ss`` and
    ``t_ss_nominal`` are durations and shares, frame-free.
    """

    q: np.ndarray  # [X2 (2), x1 (2), X3 (2), velocities (6)]
    d: int  # +1: right stance
    stride_time: float  # [s] since the stride (double support) began
    t_ds: float  # [s] double support of this stride
    t_ss: float  # [s] single support of this stride as planned now (step timing adapts it)
    slope: float
    torso_angle: float
    body: Body
    cop_stance: np.ndarray  # (2,) CoP of the stance foot [m]
    cop_swing: np.ndarray  # (2,) CoP of the trailing foot in double support (virtual after)
    hip_torque: np.ndarray  # swing hip [sag, lat] [N m] (single support)
    ankle_torque: np.ndarray  # stance ankle [sag, lat] [N m]
    push: np.ndarray  # (2,) total push force acting [N]
    time: float
    stride: int
    R: np.ndarray | None = None  # (13,) inputs acting, current frame, push included
    model: Model | None = None  # the model in effect (gravity, drag, push height)
    offset: np.ndarray | None = None  # (3,) world = slope_to_world(slope) @ p + offset [m]
    q_toe_off: np.ndarray | None = None  # state when this stride's double support ended
    # (the trailing toe left the ground); None while it has not
    swing_share: float | None = None  # 0 .. 1 of the swing done, continuous when step
    # timing moves the landing (None: (stride_time - t_ds) / t_ss)
    t_ss_nominal: float | None = None  # [s] the single support the stride started with
    heading: float = 0.0  # [rad] world yaw of the stride frame (with frame_yaw: see above)
    frame_yaw: float = 0.0  # [rad] the frame's yaw inside the slope plane (drawn, see above)
    stance_yaw: float = 0.0  # [rad] the stance foot's yaw relative to the stride frame
    swing_yaw: float = 0.0  # [rad] the swing (trailing) foot's, from its own landing
    landing_yaw: float = 0.0  # [rad] the swing foot's at this stride's landing
    landing_yaw_from: float | None = None  # [rad] its value before a push made the
    # landing turn less in this stride (``threelp.steering``; None: it did not)
    landing_yaw_share: float = 0.0  # the swing share when it did
    turn_rate: float = 0.0  # [rad/s] landing_yaw / (t_ds + t_ss_nominal)

    @property
    def phase(self) -> str:
        return "double" if self.stride_time < self.t_ds else "single"


def contact_inputs(R: np.ndarray, t: float, t_ds: float, t_ss: float, N: float
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Swing-hip and stance-ankle torques ``[sag, lat]`` [N m] at stride time ``t`` [s] and
    the CoP offsets [m] of the stance and trailing feet from their foot points, for inputs
    ``R`` (current frame) and normal load ``N`` [N]: CoP = ankle moment / N, ``x = M_(-y) /
    N``, ``y = M_x / N``; in double support the trailing foot keeps the previous stride's
    end moment (mirrored), after it its offset is zero."""
    s = max(t - t_ds, 0.0) / t_ss
    ankle = R[2:4] + s * R[6:8]
    hip = R[0:2] + s * R[4:6]
    if t < t_ds:
        return hip, ankle, R[2:4] / N, np.array([R[2] + R[6], -(R[3] + R[7])]) / N
    return hip, ankle, ankle / N, np.zeros(2)


@dataclass(frozen=True)
class StepPlan:
    """The next landings a walker plans (``Walker.plan``), if nothing pushes it further.

    ``times`` (n,) walker times [s] of the touch-downs, ``footholds`` (n, 3) world positions
    [m] of the feet that land then, ``feet`` which foot lands ("left"/"right"), ``t_ss``
    (n,) the single support [s] that ends with each landing (the first is the stride being
    walked), ``t_ss_nominal`` the gait's own [s], ``headings`` (n,) the world yaw [rad] each
    foot lands with (the heading of the stride frame it starts).
    """

    times: np.ndarray
    footholds: np.ndarray
    feet: tuple[str, ...]
    t_ss: np.ndarray
    t_ss_nominal: float
    headings: np.ndarray | None = None
