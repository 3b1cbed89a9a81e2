"""A push toward the stance foot early in the stride (issue 14): when no step in front can
catch it, the swing foot crosses behind the stance foot (``threelp.stepping``: the
committed crossover); a smaller push still steps in front."""

from __future__ import annotations

import numpy as np

import threelp
from tests.threelp.push_trials import push_trial
from threelp.capturability import CROSS, FOOT_WIDTH
from threelp.stepping import COMMIT_CLEAR


def _landing(impulse: float) -> tuple[threelp.FallError | None, float, float, float]:
    """``(fall, ahead, beside, foot length)``: where the swing foot of the stride pushed
    toward its stance foot (right, at the stride start, for 0.2 s) lands, from the stance
    foot in the walking frame [m] (``beside`` > 0 on its own side, < 0 across)."""
    seen: dict[str, float] = {}
    pushed: list[int] = []

    def watch(w: threelp.Walker) -> None:
        if not pushed:
            pushed.append(w.stride)
        s = w.state
        if w.stride == pushed[0] + 1 and "ahead" not in seen:  # the landing's first frame
            rel = s.stance_foot[:2] - s.swing_foot[:2]  # landed foot from the old stance
            c, si = np.cos(s.heading), np.sin(s.heading)
            own = 1.0 if s.support == "left" else -1.0
            seen["ahead"] = c * rel[0] + si * rel[1]
            seen["beside"] = own * (-si * rel[0] + c * rel[1])

    fall, w = push_trial("right", 0.0, impulse / 0.2, 0.2, watch=watch)
    return fall, seen["ahead"], seen["beside"], w.model.body.foot_length


def test_no_step_in_front_can_catch_it_so_the_swing_crosses_behind() -> None:
    """30 % of the weight for 0.2 s (41 N s): a step beside or in front of the stance foot
    leaves the pelvis out beside the next one (the walker fell this way before); the
    landing crosses behind the stance foot, clear of it, and the walker walks on."""
    weight = threelp.GaitParameters().model().weight
    fall, ahead, beside, foot = _landing(0.3 * weight * 0.2)
    assert fall is None, fall
    assert ahead <= -COMMIT_CLEAR * foot + 0.01  # behind, where the legs pass each other
    assert -CROSS * foot - 0.01 <= beside < 0.0  # across, at most the crossed-step limit


def test_a_smaller_push_still_steps_in_front() -> None:
    """10 and 20 N s toward the stance foot: caught by the step in front (a narrow one, a
    crossover in front at 20 N s), never committed behind (with the commitment's
    threshold at 0 both cross behind)."""
    for impulse in (10.0, 20.0):
        fall, ahead, _, foot = _landing(impulse)
        assert fall is None, fall
        assert ahead > FOOT_WIDTH * foot
