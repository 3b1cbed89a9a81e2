"""Pushes on the walker's torso (a mixin of ``Walker``): the public push API and the
disturbance observer that tells the controller a push acted.

Pushes are constant forces over time windows merged into one bounded schedule
(``threelp.pushes``); the controller never reads them: after a frame in which the state
left its prediction, the observer finds the force that explains the difference (least
squares over the push's effect on the state) and the controller re-plans with it.

While disturbed (a push acts, or the observer still sees one) the controller re-plans on
a clock of its own, every ``CONTROL_PERIOD`` from the moment the disturbance was first
noticed, not at every ``advance``: ``advance`` stops between events at its ticks, so the
same push is caught the same way at any frame rate (measured before the clock, the 36
acceptance pushes of issue 14: none fell at 30 or 60 fps, two at 240 fps and passes
beside the stance foot of 66-92 mm at 50, 120 and 144 fps; with it every frame rate walks
the 60 fps plans).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from threelp.errors import check_array, check_range
from threelp.pushes import Push

if TYPE_CHECKING:
    from threelp.walker import Walker

__all__ = ["CONTROL_PERIOD", "PUSH_LIMIT", "PUSH_TIME_LIMIT", "WalkerPushes"]

PUSH_LIMIT = 2.0  # |force| per axis <= 2 x weight [N]
PUSH_TIME_LIMIT = 60.0  # [s]: push start and duration
CONTROL_PERIOD = 1 / 60  # [s] between re-plans while disturbed, whatever the frame rate
_EPS = 1e-12  # [s]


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

    def _notice(self: Walker) -> None:
        """Something the controller does not model acts now: re-plan at the next tick of
        the control clock (started now if it is not running)."""
        self._disturbed = True
        if self._ticks is None:
            self._ticks, self._replan_at = self.time, self.time + CONTROL_PERIOD

    def _next_tick(self: Walker) -> None:
        """After a re-plan: the clock's next tick, or the clock stopped when nothing is
        acting or seen any more."""
        if self._force_seen is None and not self._pushes.acting(self.time):
            self._ticks, self._replan_at = None, np.inf
        elif self._ticks is not None:
            k = np.floor((self.time - self._ticks) / CONTROL_PERIOD + 1e-6) + 1.0
            self._replan_at = self._ticks + k * CONTROL_PERIOD

    def _replan_due(self: Walker) -> bool:
        """Whether the controller re-plans now (disturbed, at a tick of the clock)."""
        return self._disturbed and self.time >= self._replan_at - _EPS
