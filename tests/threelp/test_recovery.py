"""Push recovery acceptance (issue 14): the pushes a person catches, from the default walk
(70 kg, 1.7 m, 1 m/s, 1.7 steps/s) in four directions at three onsets (0, 30, 60 % of a
step).  The walker walks on for 12 strides: no fall, and back on its gait (stride-start
error under 1 mm / 1 mm/s).  The benchmark (``python -m tests.benchmarks walker``) prints
the full scan with the largest impulses and their ratios to the capturability bound."""

from __future__ import annotations

import numpy as np
import pytest

import threelp
from tests.threelp.push_trials import DIRECTIONS, ONSETS, push_trial, swing_pass
from threelp import GaitParameters
from threelp.capturability import FOOT_WIDTH

WEIGHT = GaitParameters().model().weight
_SIDE = ("pushed toward the stance foot at the stride start: the swing hip's knot "
         "(threelp.swing_knot) lets the swing go around the stance foot, but the planner "
         "looks one landing ahead and counts the steps after it as side-steps, so it takes "
         "the quickest side-step and the next step comes too late (pelvis out beside the "
         "stance foot)")
KNOWN = {  # (push, direction, onset): why it falls (measured, issue 14 closing note)
    ("30% x 0.2 s", "right", 0.0): _SIDE + ": 41 N s vs 31 N s, the pendulum's bound "
    "without a crossover (61 N s with one)",
    ("15% x 0.5 s", "right", 0.0): _SIDE + ": 51 N s vs 45 N s, the bound without one",
    ("30% x 0.2 s", "right", 0.3): _SIDE + "; caught only by swinging the foot 0.75 m out "
    "beside the pelvis, beyond the swing's lateral reach (the step width limit, 0.7 h1)",
}
PUSHES = {"15% x 0.5 s": (0.15, 0.5), "30% x 0.2 s": (0.30, 0.2), "10% x 0.5 s": (0.10, 0.5)}
CASES = [pytest.param(name, d, o, marks=pytest.mark.xfail(strict=True, reason=KNOWN[(name, d, o)]))
         if (name, d, o) in KNOWN else (name, d, o)
         for name in PUSHES for d in DIRECTIONS for o in ONSETS]


@pytest.mark.parametrize("push, direction, onset", CASES)
def test_the_pushes_a_person_catches(push: str, direction: str, onset: float) -> None:
    share, duration = PUSHES[push]
    passes: list[float] = []

    def watch(walker: threelp.Walker) -> None:
        gap = swing_pass(walker)
        if gap is not None:
            passes.append(gap)

    fall, w = push_trial(direction, onset, share * WEIGHT, duration, strides=12,
                         watch=watch)
    assert fall is None, fall
    assert np.abs(w.errors[-1]).max() < 1e-3  # back on the gait
    # the swing foot never passes through the stance foot: a foot width beside it where
    # they overlap (the planner's margin 5 mm; measured at 60 Hz, worst 98.4 mm)
    width = FOOT_WIDTH * w.model.body.foot_length
    assert min(passes, default=np.inf) > width - 0.005
