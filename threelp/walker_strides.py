"""The end of a stride (a mixin of ``Walker``): the swing foot lands, the legs swap, the
next stride's parameters are taken from the planned change, the frame yaws and tilts
about the landing foot, and the stride's clock (the swing share) starts again.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from threelp.symmetry import land
from threelp.yaw import stride_to_world

if TYPE_CHECKING:
    from threelp.walker import Walker

__all__ = ["WalkerStrides"]


class WalkerStrides:
    """``_touch_down``, ``_apply_changes``, ``_start_clock`` and ``swing_share``."""

    def _start_clock(self: Walker) -> None:
        """A new stride: no toe off yet (at once without double support), the swing share
        from its toe off, the single support it started with."""
        self._q_toe_off = self.q.copy() if self.gait.t_ds <= 0.0 else None
        self._share_at = (self.gait.t_ds, 0.0)  # (time [s], swing share) of the last plan
        self.t_ss_nominal = self.t_ss

    @property
    def swing_share(self: Walker) -> float:
        """0 .. 1: how much of this stride's swing is done, continuous when step timing
        moves the landing (the rest of the swing spreads over the time left): ``(t -
        t_ds) / t_ss`` for a stride walked as planned, 0 in double support."""
        t0, s0 = self._share_at
        t_land = self.gait.t_ds + self.t_ss
        if self.t <= t0:
            return s0 if self.t > self.gait.t_ds else 0.0
        return min(s0 + (self.t - t0) * (1.0 - s0) / max(t_land - t0, 1e-12), 1.0)

    def _touch_down(self: Walker) -> None:
        """End of a stride: the swing foot lands (at rest), the legs swap, ``d`` flips."""
        q = self.q
        if not self._landing_ok():
            return
        self.q = land(q)
        if self._observing:  # the prediction lands the same way
            self._q_pred = land(self._q_pred)
            self._Sw = land(self._Sw)
        heading_before = self._yaw_frame()  # the frame yaws by the turn (threelp.steering)
        self.d = -self.d
        self.t = 0.0
        self.t_ss = self.gait.t_ss
        self.stride += 1
        slope_before, torso_before = self.model.slope, self.model.torso_angle
        self._apply_changes()
        self.t_ss = self.gait.t_ss
        self._start_clock()
        if self.model.slope != slope_before or self.heading != heading_before:
            foot = np.array([self.q[4], self.q[5], 0.0])  # stays where it is in the world
            self.offset = self.offset + (stride_to_world(heading_before, slope_before) -
                                         stride_to_world(self.heading, self.model.slope)) @ foot
        self.turn = self._next_turn()
        self.turn_changed = None
        self._torso_from = torso_before
        self._slope_from = slope_before
        tilted = slope_before != 0.0 or self.model.slope != 0.0
        self._yaw_from = self.heading - heading_before if tilted else 0.0
        E = self.error()[[0, 1, 2, 3, 6, 7]]  # exact at the stride start (feet at rest)
        self.foot_error = E[2:4] - E[0:2]  # trailing foot X2 - X3 error
        self.errors.append(E)
        if len(self.errors) > 64:
            del self.errors[:-64]
        self._control_update()

    def _apply_changes(self: Walker) -> None:
        """Take the next stride's parameters from the plan (or a pending gait switch)."""
        pending, self._pending = self._pending, None
        if pending is not None and pending[2] == self._target:  # switch_gait, not overridden
            self._params = pending[2]
            self._install(pending[0], pending[1])
            self.transition_warning = None
            return
        if not self._plan:
            self.transition_warning = None
            return
        step = self._plan.pop(0)
        gait, ctrl = step.solved()  # planned by set(): solved and memoized already
        self._params = step
        self._install(gait, ctrl)
        self.transition_warning = "spreading the change over strides" if self._plan else None

