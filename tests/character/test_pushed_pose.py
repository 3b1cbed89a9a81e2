"""The figure while the walker catches a push (issue 14's 36 acceptance pushes, every one
caught at its force; 70 kg, 1.7 m, 1 m/s): its pelvis
stays above 70 % of the hip height.

A person catching these pushes lowers the pelvis a few centimetres.  The figure's legs
reach only so far: where the 3LP puts a foot about a leg length from the pelvis (its fall
limits allow 1 h1, a horizontal leg), no knee angle reaches it.  In the air the drawn
foot is drawn nearer the hip instead (``character.swing.SWING_FLOOR``: a swinging leg never
pulls the pelvis below 0.75 of its height; the 15 % x 0.5 s push toward the stance foot
at the stride start swings the 3LP foot 0.86 m behind the pelvis: the pelvis was drawn at
0.43 m, now 0.66 m).  A foot that lands that far still lowers the pelvis toward
``character.support.hold_height``'s closest approach (measured over 0.2 s pushes at 50-95
% of the largest the walker survived: caught ones drawn at 0.44 m, a landing 0.73 m behind
the pelvis, and 0.56 m, 0.82 m ahead; 7 at 0.43-0.44 m before).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from character.human import human_pose
from tests.threelp.push_trials import DIRECTIONS, ONSETS, push_trial
from tests.threelp.test_recovery import PUSHES, WEIGHT
from threelp import GaitParameters, Walker

LOWEST = 0.7  # x h1: the lowest pelvis the figure may show while catching a push
CASES = [(name, d, o) for name in PUSHES for d in DIRECTIONS for o in ONSETS]


@pytest.mark.parametrize("push, direction, onset", CASES)
def test_the_pelvis_stays_up_while_the_walker_catches_a_push(push: str, direction: str,
                                                             onset: float) -> None:
    share, duration = PUSHES[push]
    lowest = [float("inf")]

    def watch(w) -> None:
        lowest[0] = min(lowest[0], human_pose(w.snapshot()).joints["pelvis"][2])

    fall, _ = push_trial(direction, onset, share * WEIGHT, duration, strides=8, watch=watch)
    assert fall is None, fall
    assert lowest[0] > LOWEST * GaitParameters().body.h1


def test_a_whipped_swing_does_not_pull_the_pelvis_down() -> None:
    """A late re-plan can whip the 3LP swing foot at 12 m/s (a walk at 1 m/s swings it at
    3.6 m/s at most).  The drawn foot trails the 3LP one by a share of the swing time
    times its velocity (``character.templates.swing_lag``), at most ``LAG_MAX`` leg
    lengths: with the velocity 4x over a single support the pelvis is drawn no lower
    (measured without the bound: 3.2 cm lower at 74 % of the swing)."""
    w = Walker.from_parameters(GaitParameters())
    w.advance(2 * w.gait.t_stride + w.gait.t_ds + 1e-3)
    worst = 0.0
    while w.swing_share < 0.97:
        s = w.snapshot()
        q = np.array(s.q, dtype=float)
        q[6:8] *= 4.0
        whipped = human_pose(dataclasses.replace(s, q=q)).joints["pelvis"][2]
        worst = max(worst, human_pose(s).joints["pelvis"][2] - whipped)
        w.advance(1 / 120)
    assert worst < 0.005, worst
