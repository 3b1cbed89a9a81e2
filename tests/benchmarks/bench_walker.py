"""Walker: one display frame, a pushed frame, controller design, a crowd of 1000."""

from __future__ import annotations

import numpy as np

from tests.benchmarks.harness import Harness, median_time
from threelp.control import TimeProjection
from threelp.walker import GaitParameters, Walker
from threelp.walker_batch import WalkerBatch


def benchmarks(h: Harness) -> None:
    frame = 1 / 60
    w = Walker.from_parameters(GaitParameters())
    t_frame = median_time(lambda: w.advance(frame), repeat=3000)
    h.record("Walker.advance(1/60), walking", t_frame, target=50e-6,
             baseline_name="display frame 1/60 s", baseline_seconds=frame)

    p = Walker.from_parameters(GaitParameters())
    p.push((20.0, 10.0), 60.0)  # a long push: every frame re-solves the control

    def pushed() -> None:
        p.advance(frame)
        if p.fallen:
            p.reset()
            p.push((20.0, 10.0), 60.0)

    t_push = median_time(pushed, repeat=600)
    h.record("Walker.advance(1/60) under a push (time projection each frame)", t_push,
             target=50e-6, baseline_name="Walker.advance(1/60), walking",
             baseline_seconds=t_frame)

    gait = GaitParameters().gait()
    costs = iter(np.tile(np.linspace(-4, 4, 17), 1000))
    t_design = median_time(lambda: TimeProjection.design(gait, float(next(costs))),
                           repeat=200)
    t_gait = median_time(lambda: GaitParameters(speed=1.1).gait(), repeat=50)
    h.record("controller gains for a new gait (DLQR)", t_design, target=2e-3,
             baseline_name="periodic_gait (cached model)", baseline_seconds=t_gait)

    rng = np.random.default_rng(0)
    params = [GaitParameters(speed=float(v)) for v in rng.uniform(0.5, 1.4, 1000)]
    crowd = WalkerBatch(params, origins=rng.uniform(-20, 20, (1000, 2)),
                        headings=rng.uniform(-np.pi, np.pi, 1000),
                        phases=rng.uniform(0, 1, 1000))

    def crowd_frame() -> None:
        crowd.advance(frame)
        _ = crowd.pelvis, crowd.stance_foot, crowd.swing_foot

    t_crowd = median_time(crowd_frame, repeat=200)
    lone = [Walker.from_parameters(q) for q in params[:50]]
    t_lone = median_time(lambda: [x.advance(frame) for x in lone], repeat=50) * 20
    h.record("WalkerBatch of 1000: advance(1/60) + positions", t_crowd, target=16e-3,
             baseline_name="1000 lone Walker.advance (50 timed x 20)", baseline_seconds=t_lone)
