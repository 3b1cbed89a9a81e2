"""The planner's check of a plan against the walker's fall limits between its samples."""

from __future__ import annotations

import numpy as np

from threelp import GaitParameters, Walker
from threelp.gait import STEP_LENGTH_LIMIT, STEP_WIDTH_LIMIT


def test_within_fall_limits_is_the_walkers_fall_rule() -> None:
    """The check refuses a state 1 % beyond a limit of ``threelp.walker_falls`` (the swing
    foot's reach from the pelvis per axis, the pelvis from the stance foot) and keeps
    one 1 % inside it."""
    w = Walker.from_parameters(GaitParameters())
    planner = w.controller.planner
    h1 = w.model.body.h1
    q = np.tile(w.gait.Q0, (3, 1))
    assert planner.within_fall_limits(q)
    for i, reach in ((0, STEP_LENGTH_LIMIT), (1, STEP_LENGTH_LIMIT)):  # the swing foot
        bad = q.copy()
        bad[1, i] = bad[1, 2 + i] + 1.01 * reach * h1
        assert not planner.within_fall_limits(bad)
    for i, lim in ((0, STEP_LENGTH_LIMIT), (1, STEP_WIDTH_LIMIT)):  # the pelvis
        bad = q.copy()
        bad[2, 2 + i] = bad[2, 4 + i] - 1.01 * lim * h1
        bad[2, i] = bad[2, 2 + i]  # the swing foot under the pelvis
        assert not planner.within_fall_limits(bad)
        bad[2, 2 + i] = bad[2, 4 + i] - 0.99 * lim * h1
        bad[2, i] = bad[2, 2 + i]
        assert planner.within_fall_limits(bad)
