"""Timed crossovers (``threelp.crossovers``): the no-crossing rows by the sample's time, and
the pushes toward the stance foot they catch with the swing going around it."""

from __future__ import annotations

import numpy as np
import pytest

from tests.threelp.push_trials import from_stance, push_trial, swing_pass
from tests.threelp.test_recovery import WEIGHT
from threelp import crossovers
from threelp.capturability import FOOT_WIDTH
from threelp.crossovers import CLEAR, GUARDED, OWN


def test_guards_cross_between_two_samples_both_clear_of_the_stance_foot() -> None:
    s = np.tile(np.linspace(0.05, 0.40, 8), (3, 1))  # sample times [s]
    t_cross = np.array([0.21, 0.0, 0.5])  # mid-swing, not timed, after the landing
    g = crossovers.guards(s, t_cross, across=False)
    assert list(g[0]) == [OWN, OWN, OWN, OWN | CLEAR, CLEAR, CLEAR, CLEAR, CLEAR]
    assert list(g[1]) == [GUARDED] * 8
    assert list(g[2]) == [OWN] * 7 + [OWN | CLEAR]  # the landing itself clear
    back = crossovers.guards(s, t_cross, across=True)  # uncrossing a crossed swing
    assert list(back[0]) == [CLEAR] * 4 + [OWN | CLEAR, OWN, OWN, OWN]
    clear = crossovers.clear_rows(g)
    assert list(clear[0]) == [False] * 3 + [True] * 5
    assert list(clear[1]) == [False] * 7 + [True]  # by distance: the landing only


def test_codes_and_variants() -> None:
    codes = np.array([0.0, 1.0, -1.0, 1.6, -1.5])
    assert np.allclose(crossovers.share(codes), [0.0, 0.0, 0.0, 0.6, 0.5])
    Q = np.zeros(12)
    Q[1], Q[0] = 0.2, -0.3  # the swing foot a foot width out on its own side, behind
    codes, across = crossovers.variants(1.0, Q)
    assert codes[:3] == [0.0, 1.0, -1.0]
    assert not across and codes[3:] == [1.0 + c for c in crossovers.CROSS_AT]
    assert not crossovers.starts_across(Q)
    Q[1] = -0.2  # across the stance foot (after a crossed landing), behind it
    codes, across = crossovers.variants(1.0, Q)
    # it uncrosses timed only, the way it is clear of the stance foot (behind)
    assert across and crossovers.starts_across(Q)
    assert codes == [-(1.0 + c) for c in crossovers.CROSS_AT]


def test_a_crossover_is_wanted_only_where_the_free_landing_meets_a_limit() -> None:
    J = np.array([2.0, 1.0, 3.0])  # the second is the best free landing
    limit = crossovers.CROSSOVER_PENALTY
    pen = np.array([0.0, 2 * limit, 0.0])
    assert crossovers.wanted(J, pen, np.zeros(3))
    assert not crossovers.wanted(J, pen / 4, np.zeros(3))
    # side-stepping counts the limits that are not a fall at a share only
    assert not crossovers.wanted(J, pen, np.zeros(3), soft=0.1)
    assert crossovers.wanted(J, pen, pen, soft=0.1)


@pytest.mark.parametrize("onset", [0.0, 0.3])
def test_a_push_toward_the_stance_foot_is_caught_with_a_crossover(
        onset: float, monkeypatch: pytest.MonkeyPatch) -> None:
    """30 % of the weight for 0.2 s toward the stance foot (41 N s; the 3LP with side-steps
    only catches 23 / 34 N s at these onsets, ``threelp.recovery_bound``): the first
    landing crosses over in front of the stance foot, and the swings never pass through
    it, looked at 240 times a second (the walk is the 60 fps walk: the control clock).
    Without the timed crossovers it falls."""
    passes: list[float] = []
    landings: list[tuple[float, float]] = []
    last: dict = {}

    def watch(w) -> None:
        gap = swing_pass(w)
        if gap is not None:
            passes.append(gap)
        s = w.state
        if last and w.stride != last["stride"]:
            landings.append(from_stance(last["state"], s.stance_foot))
        last.update(stride=w.stride, state=s)

    fall, w = push_trial("right", onset, 0.3 * WEIGHT, 0.2, watch=watch, frame=1 / 240)
    assert fall is None, fall
    ahead, beside = landings[0]
    assert beside < 0.0 and ahead > w.model.body.foot_length  # crossed, clear in front
    assert min(passes) > FOOT_WIDTH * w.model.body.foot_length - 0.005
    monkeypatch.setattr(crossovers, "CROSS_AT", ())
    assert push_trial("right", onset, 0.3 * WEIGHT, 0.2)[0] is not None


def test_a_plan_that_would_fall_between_samples_gives_way(monkeypatch: pytest.MonkeyPatch
                                                          ) -> None:
    """Pushed forward at 30 % of the stride with 152 N s (0.2 s), a plan of the recovery
    leaves the swing foot out of the leg's reach between the planner's samples; walked
    again densely it is refused for the next (``threelp.plan_choice``), and the push is
    caught."""
    from threelp import plan_choice

    assert push_trial("forward", 0.3, 152.0 / 0.2, 0.2)[0] is None
    monkeypatch.setattr(plan_choice, "VERIFY", 0)
    fall = push_trial("forward", 0.3, 152.0 / 0.2, 0.2)[0]
    assert fall is not None and "reach" in str(fall)
