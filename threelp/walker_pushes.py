"""Pushes on the walker's torso (a mixin of ``Walker``): the public push API and the
disturbance observer that tells the controller a push acted.

Pushes are constant forces over time windows merged into one bounded schedule
(``threelp.pushes``); the controller never reads them: after a frame in which the state
left its prediction, the observer finds the force that explains the difference (least
squares over the push's effect on the state) and the controller re-plans with it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from threelp.errors import check_array, check_range
from threelp.pushes import Push

if TYPE_CHECKING:
    from threelp.walker import Walker

__all__ = ["PUSH_LIMIT", "PUSH_TIME_LIMIT", "WalkerPushes"]

PUSH_LIMIT = 2.0  # |force| per axis <= 2 x weight [N]
PUSH_TIME_LIMIT = 60.0  # [s]: push start and duration


class WalkerPushes:
    """``push``, ``cancel_pushes``, ``pushes``, ``push_force`` and ``_observe``."""

    @property
    def pushes(self: Walker) -> list[Push]:
        """The push windows from now on (overlapping pushes merged into their sum)."""
        return self._pushes.windows(self.time)

    def push_force(self: Walker, time: float) -> np.ndarray:
        """Total push force [N] (x, y) acting at walker time ``time`` [s]."""
        return self._pushes.force(check_range("time", time, unit="s"))

    def push(self: Walker, force: tuple[float, float] | np.ndarray, duration: float,
             start: float = 0.0) -> Push:
        """Push the torso with ``force`` [N] (x, y) for ``duration`` [s] from ``start`` [s]
        after now.  Pushes can span strides; overlapping pushes add (together within the
        same limit, ``PUSH_LIMIT`` weights per axis).  Raises ``ParameterError`` for a bad
        argument, when the pushes would add up beyond the limit or when too many push
        windows are pending (``threelp.pushes``)."""
        F = check_array("force", force, shape=(2,))
        limit = PUSH_LIMIT * self.model.weight
        for i, name in enumerate(("force x", "force y")):
            check_range(name, F[i], -limit, limit, "N")
        duration = check_range("duration", duration, 0.0, PUSH_TIME_LIMIT, "s")
        start = check_range("start", start, 0.0, PUSH_TIME_LIMIT, "s")
        p = Push((float(F[0]), float(F[1])), self.time + start, self.time + start + duration)
        self._pushes.add(p.force, p.start, p.end, limit)
        return p

    def cancel_pushes(self: Walker) -> None:
        """Remove every push, acting or pending."""
        self._pushes.clear()

    def _observe(self: Walker) -> np.ndarray | None:
        """The push [N] (x, y, current frame) that explains how far the state left the
        controller's prediction since the last update (a disturbance observer: the force
        itself is never read), or ``None`` when it did not; restarts the prediction."""
        F = None
        if self._observing:
            dq = self.q - self._q_pred
            F = np.linalg.lstsq(self._Sw, dq, rcond=None)[0]
            self._force_seen = F if np.any(np.abs(F) > 1e-9 * self.model.weight) else None
            F = self._force_seen
        self._observing = self._force_seen is not None
        self._q_pred = self.q.copy()
        self._Sw = np.zeros((12, 2))
        return F
