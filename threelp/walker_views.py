"""What a ``Walker`` shows: its world-frame state, the snapshot the character draws and
the landings it plans (``Walker.plan``), computed from the walker's state without changing
it (a mixin of ``Walker``).

World frame (``threelp.frames``): ``world = Rz(heading) slope_to_world(slope) @ p + offset``
with the heading of the stride frame and the drawn slope and offset (on a slope, for half a
stride after a turning landing, with an in-plane ``frame_yaw`` too):
after a slope change the body turns about the stance foot from the old slope to the new
over the first half of the stride (the physics uses the new slope from the stride start),
and the drawn torso angle eases in the same way, so nothing jumps in the world.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from threelp.errors import check_int
from threelp.pushes import PushSchedule
from threelp.snapshot import Snapshot, StepPlan, WalkerState, contact_inputs
from threelp.yaw import frame_to_world, stride_to_world

if TYPE_CHECKING:
    from threelp.walker import Walker

__all__ = ["WalkerViews"]


class WalkerViews:
    """``state``, ``snapshot()`` and ``plan()`` of a ``Walker``."""

    def _world(self, v: np.ndarray, point: bool = True) -> np.ndarray:
        """Stride frame -> world with the drawn (eased) frame (``_drawn_frame``)."""
        heading, slope, yaw, offset = self._drawn_frame()
        w = frame_to_world(heading, slope, yaw) @ v
        return w + offset if point else w

    def _ease(self, start: float = 0.0) -> float:
        """Smoothstep from stride time ``start`` [s] over half a stride (0 -> 1)."""
        u = min(1.0, max(self.t - start, 0.0) / (0.5 * self.gait.t_stride))
        return u * u * (3.0 - 2.0 * u)

    def _drawn_frame(self) -> tuple[float, float, float, np.ndarray]:
        """Heading, slope, in-plane yaw [rad] and offset [m] of the frame to draw,
        ``world = Rz(heading) slope_to_world(slope) Rz(yaw) p + offset``.

        After a slope change the body turns about the stance foot from the old slope to
        the new over the first half of the stride (the physics uses the new slope from
        the stride start).  On a slope a turn re-tilts the ground too (the slope rises
        along the new heading, about the landing foot): the old frame, yawed inside its
        slope plane by the turn (``yaw``), turns into the new one about the stance foot
        over half a stride from the toe off (while both feet stand they keep their place),
        so nothing jumps in the world; on flat ground the two frames are the same."""
        new = self.model.slope
        if self._yaw_from == 0.0:
            if self._slope_from == new:
                return self.heading, new, 0.0, self.offset
            slope = self._slope_from + (new - self._slope_from) * self._ease()
            foot = np.array([self.q[4], self.q[5], 0.0])
            return self.heading, slope, 0.0, self.offset + (
                stride_to_world(self.heading, new) - stride_to_world(self.heading, slope)) @ foot
        slope = self._slope_from + (new - self._slope_from) * self._ease()
        yaw = (1.0 - self._ease(self.gait.t_ds)) * self._yaw_from  # both feet stand before
        heading = self.heading - yaw
        foot = np.array([self.q[4], self.q[5], 0.0])
        fixed = stride_to_world(self.heading, new) @ foot + self.offset  # the stance foot
        return heading, slope, yaw, fixed - frame_to_world(heading, slope, yaw) @ foot

    def _drawn_torso(self) -> float:
        """The torso angle to draw [rad]: the model's, eased in (smoothstep) over the
        first half of the stride after a change so the upper body never jumps."""
        new = self.model.torso_angle
        if self._torso_from == new:
            return new
        return self._torso_from + (new - self._torso_from) * self._ease()

    @property
    def state(self) -> WalkerState:
        q, H = self.q, self.model.pelvis_height
        vel_s = np.array([q[8], q[9], 0.0])
        return WalkerState(
            pelvis=self._world(np.array([q[2], q[3], H])),
            pelvis_velocity=self._world(vel_s, point=False),
            stance_foot=self._world(np.array([q[4], q[5], 0.0])),
            swing_foot=self._world(np.array([q[0], q[1], 0.0])),
            swing_foot_velocity=self._world(np.array([q[6], q[7], 0.0]), point=False),
            support=self.support, phase=self.phase,
            phase_time=self.t if self.t < self.gait.t_ds else self.t - self.gait.t_ds,
            stride=self.stride, time=self.time, heading=self.heading)

    def snapshot(self) -> Snapshot:
        g, m = self.gait, self.model
        drawn_heading, drawn_slope, drawn_yaw, drawn_offset = self._drawn_frame()
        R = self._inputs()
        hip, ankle, cop3, cop2 = contact_inputs(R, self.t, g.t_ds, self.t_ss, m.normal_load)
        return Snapshot(q=self.q.copy(), d=self.d, stride_time=self.t, t_ds=g.t_ds,
                        t_ss=self.t_ss, slope=drawn_slope, torso_angle=self._drawn_torso(),
                        body=m.body,
                        cop_stance=self.q[4:6] + cop3, cop_swing=self.q[0:2] + cop2,
                        hip_torque=hip, ankle_torque=ankle,
                        push=self._pushes.force(self.time), time=self.time,
                        stride=self.stride, R=R.copy(), model=m, offset=drawn_offset.copy(),
                        q_toe_off=None if self._q_toe_off is None else self._q_toe_off.copy(),
                        swing_share=self.swing_share, t_ss_nominal=self.t_ss_nominal,
                        heading=drawn_heading, frame_yaw=drawn_yaw,
                        swing_yaw=-self.turn_before,
                        landing_yaw=self.turn,
                        landing_yaw_from=None if self.turn_changed is None else
                        self.turn_changed[0],
                        landing_yaw_share=0.0 if self.turn_changed is None else
                        self.turn_changed[1],
                        turn_rate=self.turn / (g.t_ds + self.t_ss_nominal))

    def plan(self, steps: int = 3) -> StepPlan:
        """The next ``steps`` (1..10) landings: when, where and which foot, with the single
        support of each stride, as the controller plans them now (after a push: earlier or
        later landings, moved footholds) if no further force acts.  Predicted by walking a
        copy of the walker without pushes (exact flows); repeated calls at the same walker
        time are free."""
        steps = check_int("steps", steps, 1, 10)
        path = self._path
        knot = None if self._knot is None else (self._knot[0], self._knot[1].tobytes())
        key = (self.time, self.stride, steps, self.t_ss, self.dU.tobytes(), knot, self.turn,
               self._turn_rate, id(path), None if path is None else path.progress)
        hit = self.__dict__.get("_plan_cache")
        if hit is not None and hit[0] == key:
            return hit[1]
        w = self._clone()
        times, feet, where, t_ss, yaws = [], [], [], [], []
        while len(times) < steps and w.fall is None:
            s, tss = w.stride, w.t_ss
            left = w.gait.t_ds + w.t_ss - w.t + 1e-9  # to the landing
            w.advance(left)  # re-plans on the walker's control clock while a push is seen
            if w.stride != s:
                times.append(w.time)
                feet.append("right" if w.d == 1 else "left")  # the new stance foot landed
                where.append(w.state.stance_foot)
                t_ss.append(tss)
                yaws.append(w.heading)
        out = StepPlan(np.array(times), np.array(where).reshape(-1, 3), tuple(feet),
                       np.array(t_ss), self.gait.t_ss, np.array(yaws))
        self.__dict__["_plan_cache"] = (key, out)
        return out

    def _clone(self) -> Walker:
        """A copy that shares the solved gaits and controllers, without pushes to come (it
        re-plans where the walker would, from what the walker has observed so far)."""
        w = object.__new__(type(self))
        w.__dict__.update(self.__dict__)
        for k in ("q", "dU", "offset", "foot_error", "_q_pred", "_Sw"):
            setattr(w, k, getattr(self, k).copy())
        w.errors, w._plan = list(self.errors), list(self._plan)
        if self._path is not None:
            w._path = self._path.copy()  # the path's progress is the copy's own
        w._pushes = PushSchedule()  # the observer and the pending re-plan stay as they are
        w.__dict__.pop("_plan_cache", None)
        return w
