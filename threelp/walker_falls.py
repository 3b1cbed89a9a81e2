"""The walker's falls (a mixin of ``Walker``): a state or a landing outside the model's
valid range, or the legs colliding, stops the walker with a ``FallError`` naming why.

- in the state, at every event: the state finite; the pelvis within ``STEP_LENGTH_LIMIT``
  h1 ahead of / behind and ``STEP_WIDTH_LIMIT`` h1 beside the stance foot (beyond, the
  linear model is not valid, seed 001 sec. 6.2); the swing foot within the leg's reach
  (``STEP_LENGTH_LIMIT`` h1 from the hip per axis);
- at a landing: the step within the step length and width limits; a crossed landing at
  most ``CROSS`` foot lengths across the stance foot; where the feet overlap sagittally (a
  foot length), the landing foot at least a foot width beside the other (the planner's
  ``threelp.step_limits`` values, the same numbers the plan keeps clear of).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from threelp.errors import FallError
from threelp.gait import STEP_LENGTH_LIMIT, STEP_WIDTH_LIMIT

if TYPE_CHECKING:
    from threelp.walker import Walker

__all__ = ["WalkerFalls", "fall_reason"]


def fall_reason(q: np.ndarray, h1: float) -> str | None:
    """Why the state ``q`` (12) is not walkable (``None``: it is): not finite, the pelvis
    beyond the step limits of the stance foot, or the swing foot beyond the leg's reach
    (``STEP_LENGTH_LIMIT`` h1 from the hip per axis); ``h1`` [m] the pelvis height."""
    if not np.all(np.isfinite(q)):
        return "the state is not finite"
    if abs(q[2] - q[4]) > STEP_LENGTH_LIMIT * h1:
        return (f"pelvis {abs(q[2] - q[4]):.2f} m ahead/behind the stance foot "
                f"(limit {STEP_LENGTH_LIMIT:g} h1 = {STEP_LENGTH_LIMIT * h1:.2f} m)")
    if abs(q[3] - q[5]) > STEP_WIDTH_LIMIT * h1:
        return (f"pelvis {abs(q[3] - q[5]):.2f} m beside the stance foot "
                f"(limit {STEP_WIDTH_LIMIT:g} h1 = {STEP_WIDTH_LIMIT * h1:.2f} m)")
    reach = q[0:2] - q[2:4]
    if abs(reach[0]) > STEP_LENGTH_LIMIT * h1 or abs(reach[1]) > STEP_LENGTH_LIMIT * h1:
        return (f"swing foot {np.hypot(*reach):.2f} m from the hip, out of the leg's "
                f"reach (limit {STEP_LENGTH_LIMIT:g} h1 = {STEP_LENGTH_LIMIT * h1:.2f} m)")
    return None


class WalkerFalls:
    """``_check_state``, ``_landing_ok`` and ``_fall`` of a ``Walker``."""

    def _check_state(self: Walker) -> bool:
        """The state at an event is walkable (else a fall)."""
        reason = fall_reason(self.q, self.model.body.h1)
        if reason is not None:
            self._fall(reason)
            return False
        return True

    def _landing_ok(self: Walker) -> bool:
        """The swing foot may land where it is (else a fall)."""
        q, h1 = self.q, self.model.body.h1
        step = q[0:2] - q[4:6]
        if abs(step[0]) > STEP_LENGTH_LIMIT * h1:
            self._fall(f"step length {abs(step[0]):.2f} m exceeds {STEP_LENGTH_LIMIT:g} h1 = "
                       f"{STEP_LENGTH_LIMIT * h1:.2f} m")
            return False
        if abs(step[1]) > STEP_WIDTH_LIMIT * h1:
            self._fall(f"step width {abs(step[1]):.2f} m exceeds {STEP_WIDTH_LIMIT:g} h1 = "
                       f"{STEP_WIDTH_LIMIT * h1:.2f} m")
            return False
        feet = self.controller.planner  # where the feet collide (threelp.stepping)
        side = self.d * step[1]  # the landing foot on its own side of the stance foot
        if -side > feet.cross:
            self._fall(f"a step crossed {-100 * side:.0f} cm over the stance foot: the legs "
                       f"collide (at most {100 * feet.cross:.0f} cm)")
            return False
        if abs(step[0]) < feet.clear and side < feet.w_min:
            self._fall(f"the foot lands {100 * side:.0f} cm beside the other where they "
                       f"overlap (at least {100 * feet.w_min:.0f} cm: a foot width)")
            return False
        return True

    def _fall(self: Walker, reason: str) -> None:
        self.fall = FallError(reason, self.time, self.stride)
