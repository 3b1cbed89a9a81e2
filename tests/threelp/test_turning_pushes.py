"""A push during a turn (issue 17): the pushes of the straight-walk acceptance
(``test_recovery``) while the walker turns at 0.5 rad/s to the left and to the right (17
degrees a step at 1 m/s, the push in the walker's own frame, starting four strides into
the turn).  No fall, and back on the turning walk: the stride-start state of the pushed
walker 12 strides on is an unpushed twin's to 1 mm (the turning orbit is a two-stride
cycle, so both are compared at the same stride).

Known shortfall (strict xfails, each measured): 7 of the 72 pushes fall (the straight walk
falls at 6 of its 36, ``test_recovery``: pushed toward the stance foot, a crossover the
3LP's swing cannot make without passing through the stance foot); 5 of the 7 are pushes
toward the stance side that fall on a straight line too, 2 are caught on a straight line
but not at this turn rate.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.threelp.push_trials import DIRECTIONS, ONSETS
from tests.threelp.test_recovery import PUSHES, WEIGHT
from threelp.walker import GaitParameters, Walker

RATE = 0.5  # [rad/s]
_SIDE = "toward the stance foot: no crossover without passing through it (test_recovery)"
FALLS = {  # (rate sign, push, direction, onset): how it falls (measured)
    (1, "30% x 0.2 s", "right", 0.3): _SIDE + ", the pelvis beyond h1 ahead",
    (1, "30% x 0.2 s", "right", 0.6): _SIDE,
    (-1, "15% x 0.5 s", "right", 0.0): _SIDE + ", a crossed step beyond 0.8 foot length",
    (-1, "15% x 0.5 s", "right", 0.3): _SIDE + ", the swing foot beyond the leg's reach",
    (-1, "30% x 0.2 s", "left", 0.6): "side-stepping drifts out (the pelvis beyond 0.7 h1)",
    (-1, "30% x 0.2 s", "right", 0.0): _SIDE,
    (-1, "10% x 0.5 s", "left", 0.6): "the pelvis beyond h1 ahead of the stance foot",
}
CASES = [pytest.param(sign, name, d, o, marks=pytest.mark.xfail(
    strict=True, reason=FALLS[(sign, name, d, o)])) if (sign, name, d, o) in FALLS
    else (sign, name, d, o)
    for sign in (1, -1) for name in PUSHES for d in DIRECTIONS for o in ONSETS]


def _turning(rate: float, onset: float, force: np.ndarray | None, duration: float
             ) -> Walker:
    w = Walker.from_parameters(GaitParameters())
    w.set(turn_rate=rate)
    T = w.gait.t_stride
    w.advance(4 * T + onset * T)
    if force is not None:
        w.push(force, duration)
    end = w.stride + 12
    while w.stride < end and not w.fallen:
        w.advance(1 / 60)
    return w


@pytest.mark.parametrize("sign, push, direction, onset", CASES)
def test_a_push_during_a_turn_is_recovered(sign: int, push: str, direction: str,
                                           onset: float) -> None:
    share, duration = PUSHES[push]
    force = share * WEIGHT * np.array(DIRECTIONS[direction])
    w = _turning(sign * RATE, onset, force, duration)
    assert w.fall is None, w.fall
    twin = _turning(sign * RATE, onset, None, duration)
    assert w.stride == twin.stride and w.heading == twin.heading
    assert np.abs(w.errors[-1] - twin.errors[-1]).max() < 1e-3  # back on the turning walk
    assert np.abs(twin.errors[-1]).max() > 1e-2  # and that is not the straight walk
