"""A push during a turn (issue 17): the pushes of the straight-walk acceptance
(``test_recovery``) while the walker turns at 0.5 rad/s to the left and to the right (17
degrees a step at 1 m/s, the push in the walker's own frame, starting four strides into
the turn).  No fall, and back on the turning walk: the stride-start state of the pushed
walker 12 strides on is an unpushed twin's to 1 mm in the stride frame (the turning orbit
is a two-stride cycle, so both are compared at the same stride), and the swing foot never
passes through the stance foot; each at the push's force and 2 % either side of it
(``test_recovery.SCALES``).

A push against the turn makes the landing being walked turn less (``threelp.steering``):
a frame that yaws away from the push would turn the walk's own momentum toward it.

Known shortfall (strict xfails, each measured): at its force 1 of the 72 pushes falls,
30 % of the weight for 0.2 s toward the stance foot at 30 % of the stride while turning
left (the straight walk catches it); of the 71 caught, 1 passes the swing foot closer
than a foot width beside the stance foot (``PASSES``), and 6 more do not hold 2 % either
side of their force (``ROBUST``).  The swing hip bends while turning too, with the timed
crossovers (``threelp.crossovers``); without them 7 fell at their force and 21 were not
robust (the pushes acting exactly over their windows; ``threelp.walker_pushes``).  With
the push the planner expects (``threelp.expected_push``) 8 are known against 10
when it planned every push to last until the landing.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.threelp.push_trials import DIRECTIONS, ONSETS, swing_pass
from tests.threelp.test_recovery import PUSHES, SCALES, WEIGHT
from threelp.capturability import FOOT_WIDTH
from threelp.steering import TURN_CHANGE
from threelp.walker import GaitParameters, Walker

RATE = 0.5  # [rad/s]
FALLS = {  # (rate sign, push, direction, onset): how it falls (measured)
    (1, "30% x 0.2 s", "right", 0.3): "a step crossed 20 cm over the stance foot 5 strides "
    "on (0.98 / 1.02 x: the pelvis / the swing foot out of reach)",
}
PASSES = {  # caught, but the swing foot passes closer than a foot width (measured at 60 Hz)
    (-1, "30% x 0.2 s", "backward", 0.0): "brushes the stance foot, 88 mm beside it (82-90 "
    "mm at 0.98-1.02 x)",
}
ROBUST = {  # caught at the push's force, but not 2 % either side (``test_recovery.SCALES``)
    (1, "15% x 0.5 s", "right", 0.0): "at 0.98 x the swing passes 23 mm through the stance "
    "foot",
    (1, "30% x 0.2 s", "right", 0.6): "falls at 0.98 x (the swing foot out of reach)",
    (-1, "15% x 0.5 s", "forward", 0.3): "falls at 0.98 x (the swing foot out of reach)",
    (-1, "15% x 0.5 s", "forward", 0.6): "at 1.02 x the swing passes 43 mm beside the stance "
    "foot",
    (-1, "15% x 0.5 s", "right", 0.3): "falls at 0.98 x (a landing 6 cm across the stance "
    "foot where they overlap)",
    (-1, "15% x 0.5 s", "right", 0.6): "falls at 0.98 x (a landing 9 cm beside the stance "
    "foot where they overlap)",
}
KNOWN_TURNING = FALLS | PASSES | ROBUST
CASES = [pytest.param(sign, name, d, o, marks=pytest.mark.xfail(
    strict=True, reason=KNOWN_TURNING[(sign, name, d, o)]))
    if (sign, name, d, o) in KNOWN_TURNING else (sign, name, d, o)
    for sign in (1, -1) for name in PUSHES for d in DIRECTIONS for o in ONSETS]


def _turning(rate: float, onset: float, force: np.ndarray | None, duration: float,
             passes: list[float] | None = None) -> Walker:
    w = Walker.from_parameters(GaitParameters())
    w.set(turn_rate=rate)
    T = w.gait.t_stride
    w.advance(4 * T + onset * T)
    if force is not None:
        w.push(force, duration)
    end = w.stride + 12
    while w.stride < end and not w.fallen:
        w.advance(1 / 60)
        gap = swing_pass(w)
        if passes is not None and gap is not None:
            passes.append(gap)
    return w


@pytest.mark.parametrize("sign, push, direction, onset", CASES)
def test_a_push_during_a_turn_is_recovered(sign: int, push: str, direction: str,
                                           onset: float) -> None:
    share, duration = PUSHES[push]
    twin = _turning(sign * RATE, onset, None, duration)
    for scale in SCALES:
        force = scale * share * WEIGHT * np.array(DIRECTIONS[direction])
        passes: list[float] = []
        w = _turning(sign * RATE, onset, force, duration, passes)
        assert w.fall is None, (scale, w.fall)
        width = FOOT_WIDTH * w.model.body.foot_length  # the planner's margin is 5 mm
        assert min(passes, default=np.inf) > width - 0.005, scale
        # the same stride of the two-stride cycle, back to the commanded turn (the heading
        # may lag the twin's: a push against the turn made its landings turn less)
        assert w.stride == twin.stride and w.turn == twin.turn
        assert np.abs(w.errors[-1] - twin.errors[-1]).max() < 1e-3  # back on the turn
    assert np.abs(twin.errors[-1]).max() > 1e-2  # and that is not the straight walk


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_a_push_against_the_turn_makes_the_landing_turn_less(side: float) -> None:
    """Pushed sideways mid-swing: against the turn the landing's yaw moves toward none by
    ``TURN_CHANGE`` from the last landing's; along the turn it stays."""
    w = Walker.from_parameters(GaitParameters())
    w.set(turn_rate=-RATE)  # turning right: a push to the left is against the turn
    T = w.gait.t_stride
    w.advance(4 * T + 0.5 * T)
    before, last = w.turn, w.snapshot().landing_yaw
    assert before < 0.0 and last == before
    w.push((0.0, side * 0.1 * w.model.weight), 0.1)
    for _ in range(2):  # the walker sees the push at the start of the next frame
        w.advance(1 / 60)
    if side > 0:
        assert w.turn == pytest.approx(min(0.0, before + TURN_CHANGE), abs=1e-12)
    else:
        assert w.turn == before
    assert w.snapshot().landing_yaw == w.turn
