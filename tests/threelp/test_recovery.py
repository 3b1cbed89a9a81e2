"""Push recovery acceptance (issue 14): the pushes a person catches, from the default walk
(70 kg, 1.7 m, 1 m/s, 1.7 steps/s) in four directions at three onsets (0, 30, 60 % of a
step). The walker walks on for 12 strides: no fall, and back on its gait (stride-start
error under 1 mm / 1 mm/s), at the push's force and 2 % either side of it (a catch that
holds only at one force is luck: ``SCALES``). The benchmark (``python -m tests.benchmarks
walker``) prints the full scan with the largest impulses and their ratios to the
capturability bound and to the 3LP's own bound (``threelp.recovery_bound``).

The pushes toward the stance foot early in the stride (30 % of the weight for 0.2 s at 0
and 30 %, 41 N s, above the 23 / 34 N s the 3LP can catch with side-steps at all) are
caught with a crossover timed within the swing (``threelp.crossovers``)."""

from __future__ import annotations

import numpy as np
import pytest

import threelp
from tests.threelp.push_trials import DIRECTIONS, ONSETS, from_stance, push_trial, swing_pass
from threelp import GaitParameters
from threelp.capturability import FOOT_WIDTH

WEIGHT = GaitParameters().model().weight
SCALES = (0.98, 1.0, 1.02)  # the pushes' forces tried, x their nominal force
PUSHES = {"15% x 0.5 s": (0.15, 0.5), "30% x 0.2 s": (0.30, 0.2), "10% x 0.5 s": (0.10, 0.5)}
CASES = [(name, d, o) for name in PUSHES for d in DIRECTIONS for o in ONSETS]


@pytest.mark.parametrize("push, direction, onset", CASES)
def test_the_pushes_a_person_catches(push: str, direction: str, onset: float) -> None:
    share, duration = PUSHES[push]
    passes: list[float] = []

    def watch(walker: threelp.Walker) -> None:
        gap = swing_pass(walker)
        if gap is not None:
            passes.append(gap)

    for scale in SCALES:
        fall, w = push_trial(direction, onset, scale * share * WEIGHT, duration, strides=12,
                             watch=watch)
        assert fall is None, (scale, fall)
        assert np.abs(w.errors[-1]).max() < 1e-3  # back on the gait
    # the swing foot never passes through the stance foot: a foot width beside it where
    # they overlap (the planner's margin 5 mm; measured at 60 Hz, worst 98.4 mm)
    width = FOOT_WIDTH * w.model.body.foot_length
    assert min(passes, default=np.inf) > width - 0.005


def _chord_deviation(direction: str, onset: float, share: float, duration: float) -> float:
    """The largest lateral distance [m] of the swing foot (from the stance foot) from the
    straight line between where its single support began and where it landed, against
    the swing share, over the strides after the push (``inf`` if it fell)."""
    tracks: dict[int, list[tuple[float, float]]] = {}

    def watch(w: threelp.Walker) -> None:
        s = w.state
        if s.phase == "single":
            c, si = np.cos(s.heading), np.sin(s.heading)
            r = s.swing_foot[:2] - s.stance_foot[:2]
            tracks.setdefault(w.stride, []).append((w.swing_share, -si * r[0] + c * r[1]))

    fall, _ = push_trial(direction, onset, share * WEIGHT, duration, watch=watch)
    if fall is not None:
        return np.inf
    worst = 0.0
    for pts in tracks.values():
        a = np.array(pts)
        if len(a) < 4:
            continue
        f = (a[:, 0] - a[0, 0]) / max(a[-1, 0] - a[0, 0], 1e-9)
        worst = max(worst, float(np.abs(a[:, 1] - a[0, 1] - f * (a[-1, 1] - a[0, 1])).max()))
    return worst


def test_a_pushed_swing_goes_around_the_stance_foot_close_to_its_chord() -> None:
    """Pushed toward the stance foot, the swing goes around it (the knot) without a wide
    arc: within 0.35 m of the straight line from its start to its landing (measured
    0.30 m at worst; 0.50 m without the planner's band, ``threelp.step_limits.ARC``)."""
    worst = max(_chord_deviation("right", onset, share, duration)
                for onset in (0.0, 0.3) for share, duration in ((0.10, 0.5), (0.15, 0.5)))
    assert worst < 0.35


SMALLER = 0.15  # x weight, for 0.2 s: half the 30 % x 0.2 s acceptance push (20.6 N s)


@pytest.mark.parametrize("direction, onset", [(d, o) for d in DIRECTIONS for o in ONSETS])
def test_a_push_half_the_size_of_the_acceptance_push_is_caught(direction: str,
                                                                onset: float) -> None:
    """No falls at smaller pushes (issue 14): 15 % of the weight for 0.2 s, half the 30 %
    acceptance push, at its force and 2 % either side (``SCALES``).  Survival is not
    monotone in the impulse (``docs/facts.md``), so the scan's largest survived impulse,
    found by bisection, is not a guarantee below it."""
    for scale in SCALES:
        fall, w = push_trial(direction, onset, scale * SMALLER * WEIGHT, 0.2, strides=12)
        assert fall is None, (scale, fall)
        assert np.abs(w.errors[-1]).max() < 1e-3  # back on the gait


@pytest.mark.parametrize("impulse", [20.0, 22.0, 24.0, 26.0, 28.0])
def test_a_push_met_late_in_the_swing_is_side_stepped(impulse: float) -> None:
    """Pushed toward the stance foot at 60 % of the stride (0.2 s), the planner meets the
    push past ``SIDE_STEP_SHARE`` of the single support and side-steps: the swing lands on
    its own side of the stance foot.  Crossing over in front instead (after the longest
    swing, 1.15-1.5 t_ss) left the legs crossed for the next step, and these pushes fell
    while 27 and 29-42 N s were caught (measured before the side-step rule)."""
    landings: list[float] = []
    last = {"stride": None, "state": None}

    def watch(w: threelp.Walker) -> None:
        s = w.state
        if last["stride"] is not None and w.stride != last["stride"]:
            # the foot that just landed, beside the old stance foot
            landings.append(from_stance(last["state"], s.stance_foot)[1])
        last["stride"], last["state"] = w.stride, s

    fall, w = push_trial("right", 0.6, impulse / 0.2, 0.2, strides=12, watch=watch)
    assert fall is None, fall
    assert np.abs(w.errors[-1]).max() < 1e-3  # back on the gait
    assert landings[0] > 0.0  # the first landing on its own side: no crossover


@pytest.mark.parametrize("impulse", [96.0, 100.0, 106.0])
def test_a_long_step_back_leaves_the_next_swing_a_landing(impulse: float) -> None:
    """Pushed backward late in the stride (0.2 s at 60 %): with the landing behind the
    stance foot as long as the step limit allows, the quickest step landed 0.81 m behind,
    the pelvis was left 0.84 m ahead of the new stance foot, and the next swing passed
    0.89 m from the hip (a fall) for 96-106 N s, while 107-126 and up to 270 N s were
    caught.  The landing behind the stance foot is held to ``BACK_STEP_SHARE`` of the limit
    (``threelp.step_limits``): caught, and back on the gait."""
    fall, w = push_trial("backward", 0.6, impulse / 0.2, 0.2, strides=12)
    assert fall is None, fall
    assert np.abs(w.errors[-1]).max() < 1e-3
