"""Steering a ``Walker``: a heading per stride, a turn-rate command and path following
(a mixin of ``Walker``).

The 3LP equations stay in the stride frame.  At each touch-down the frame yaws by the
turn planned for that landing (``Walker.turn`` [rad], left +), about the landing foot
(``threelp.frames.turn_map``); the world heading (``Walker.heading``, accumulated, not
wrapped) grows by it and the offset moves so the landing foot stays where it is in the
world.  The turn of a stride is chosen when the stride starts, so the controller plans
the whole stride for it (``threelp.turning``) and the swing foot's landing yaw is known
from the start:

- ``set(turn_rate=w)`` [rad/s]: ``turn = w x stride time``;
- ``follow(points, closed, lookahead)``: pure pursuit of a polyline
  (``threelp.follow``);

both within the per-step limit ``turn_limit`` (``TURN_STEP`` = 30 degrees, the most a
person turns in one step at walking speeds, and above walking speed the turn that keeps
the centripetal acceleration ``v w`` within ``TURN_ACCELERATION`` g), changing by at most
``TURN_CHANGE`` from one landing to the next (a turn builds up over steps).  A new
command takes effect at the next stride start (the landing being walked keeps its yaw),
or at once when given at a stride start (``t == 0``: a walker just made or reset).  A push
against the turn makes the landing being walked turn less (``_yield_turn``).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from threelp.errors import check_range
from threelp.follow import PathFollower
from threelp.yaw import turn_map

if TYPE_CHECKING:
    from threelp.walker import Walker

__all__ = ["TURN_ACCELERATION", "TURN_RATE_LIMIT", "TURN_STEP", "WalkerSteering",
           "check_turn_rate", "turn_limit"]

TURN_STEP = math.radians(30.0)  # [rad] the most a stride frame yaws at one landing
TURN_CHANGE = math.radians(8)  # [rad] the most the yaw of a landing differs from the last
TURN_ACCELERATION = 0.15  # x gravity: the centripetal acceleration v w a turn may ask
TURN_RATE_LIMIT = 2.0 * math.pi  # [rad/s] commands accepted (walked within the step limit)


def turn_limit(speed: float, t_stride: float, gravity: float) -> float:
    """The largest yaw [rad] per landing: ``min(TURN_STEP, TURN_ACCELERATION g T / |v|)``
    for a stride of ``t_stride`` [s] at ``speed`` [m/s] (``v w = v turn / T``)."""
    v = abs(speed)
    if v * TURN_STEP <= TURN_ACCELERATION * gravity * t_stride:
        return TURN_STEP
    return TURN_ACCELERATION * gravity * t_stride / v


def check_turn_rate(rate: object) -> float:
    """``rate`` [rad/s] as a float, or ``ParameterError`` outside +-``TURN_RATE_LIMIT``."""
    return check_range("turn_rate", rate, -TURN_RATE_LIMIT, TURN_RATE_LIMIT, "rad/s")


class WalkerSteering:
    """``turn_rate``, ``follow``, ``heading`` and the frame yaw at touch-down."""

    def _init_steering(self: Walker) -> None:
        self.heading = 0.0  # [rad] world yaw of the stride frame (accumulated)
        self._turn_rate = 0.0  # [rad/s] commanded
        self._path: PathFollower | None = None

    @property
    def turn_rate(self: Walker) -> float:
        """The commanded turn rate [rad/s] (``set(turn_rate=...)``; 0 while following)."""
        return self._turn_rate

    @property
    def path(self: Walker) -> PathFollower | None:
        """The path being followed (``follow``), or ``None``."""
        return self._path

    @property
    def turn_limit(self: Walker) -> float:
        """The largest yaw [rad] per landing for the gait being walked."""
        g = self.gait
        return turn_limit(g.speed, g.t_stride, self.model.gravity)

    def follow(self: Walker, points: object, closed: bool = False,
               lookahead: float | None = None) -> PathFollower:
        """Follow the polyline ``points`` ((n, 2) world (x, y) [m]; ``closed``: back to the
        first point) from its point nearest the walker, looking ``lookahead`` [m] ahead
        (0.1 .. 20; default 3.5 strides, at least 0.5 m; ``threelp.follow``).  Replaces
        a turn-rate command; ``set(turn_rate=...)`` ends it.  Raises ``ParameterError``
        for a bad path."""
        path = PathFollower(points, closed, lookahead)
        path.start(self.state.pelvis[:2])
        self._path = path
        self._turn_rate = 0.0
        self._steer_now()
        return path

    def _set_turn_rate(self: Walker, rate: float) -> None:
        self._turn_rate = rate
        self._path = None
        self._steer_now()

    def _steer_now(self: Walker) -> None:
        """A command given at a stride start (before the walker moved in it: just made,
        reset or landed) turns this stride's landing already: the stride is re-planned."""
        if self.t != 0.0 or self.fall is not None:
            return
        turn = self._next_turn()
        if turn != self.turn:
            self.turn = turn
            self._control_update()

    def _next_turn(self: Walker) -> float:
        """The yaw [rad] at the landing of the stride that starts now, within the limit."""
        g = self.gait
        if self._path is not None:
            s = g.speed * g.t_stride
            turn = self._path.turn(self.state.pelvis[:2], self.heading, s, TURN_CHANGE)
        else:
            turn = self._turn_rate * g.t_stride
        lim = self.turn_limit
        prev = self.turn_before  # the yaw of the landing that started this stride
        lo, hi = max(-lim, prev - TURN_CHANGE), min(lim, prev + TURN_CHANGE)
        return float(min(max(turn, lo), hi)) if lo <= hi else float(min(max(0.0, lo), hi))

    def _yield_turn(self: Walker, force: np.ndarray) -> None:
        """A push ``force`` (2,) [N] (stride frame) against the turn: the landing turns
        less (by ``TURN_CHANGE`` from the last landing's yaw toward none), since a frame
        that yaws away from the push turns the walk's own momentum into the push's
        direction (a person pushed sideways stops turning to catch the step)."""
        if self.turn == 0.0 or force[1] * self.turn >= 0.0:
            return
        prev = self.turn_before
        turn = float(min(max(0.0, prev - TURN_CHANGE), prev + TURN_CHANGE))
        if abs(turn) < abs(self.turn):
            if self.turn_changed is None:  # drawn: blended in from here (Snapshot)
                self.turn_changed = (self.turn, self.swing_share)
            self.turn = turn

    def _yaw_frame(self: Walker) -> float:
        """At touch-down (legs swapped): the frame yaws by ``turn`` about the new stance
        foot; returns the heading before."""
        before = self.heading
        if self.turn != 0.0:
            P = turn_map(-self.turn)  # coordinates turn against the frame
            self.q = P @ self.q
            self._q_pred, self._Sw = P @ self._q_pred, P @ self._Sw
            self.heading = before + self.turn
        self.turn_before = self.turn
        return before

    def _heading_reset(self: Walker) -> None:
        self.turn = 0.0  # [rad] yaw of the next stride frame, at this stride's landing
        # (turn [rad], swing share) before a push made this stride's landing turn less
        self.turn_changed: tuple[float, float] | None = None
        self.turn_before = 0.0  # [rad] yaw at the touch-down that started this stride

