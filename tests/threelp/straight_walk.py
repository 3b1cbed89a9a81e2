"""The straight-walk scenario whose record pins straight walking bit for bit (issue 17).

``record()`` walks the default walker 20 s at 60 frames per second with two pushes, a
speed change and a slope change (so the controller's time projection, the step-timing
planner, planned changes and the slope re-anchoring all act) and returns, every 10th
frame, the state ``q``, the world-frame pelvis, stance and swing feet, the snapshot's
offset, slope, single support and swing share, and every 300 frames ``Walker.plan(3)``.
``data/straight_walk_5075c38.npy`` is this record made by the code before the walker
could turn (commit 5075c38, generated with ``python tests/threelp/straight_walk.py OUT``
on that commit); the turning walker reproduced it bit for bit.  The push-recovery planner
of issue 14 (the load transfer, the crossover variants, the swing hip's knot) changed how
the pushes are caught, and so did the timed crossovers and the control clock (a push acts
exactly over its window, re-plans on a clock of their own) and the push the planner
expects (its duration unknown, ``threelp.expected_push``):
``data/straight_walk_pushes5.npy`` pins the record since (made with the expected push);
the undisturbed walk before the first push still equals the 5075c38 record bit for bit
(``test_turning.py`` checks both).
"""

from __future__ import annotations

import sys

import numpy as np

import threelp

FIRST_PUSH = 120  # [frames]: the record up to here is undisturbed walking


def record(frames: int = 60 * 20) -> np.ndarray:
    out = []
    w = threelp.Walker.from_parameters(threelp.GaitParameters())
    for k in range(frames):
        if k == 120:
            w.push((60.0, -30.0), 0.4)
        if k == 400:
            w.set(speed=1.3)
        if k == 800:
            w.set(slope=0.1)
        if k == 1000:
            w.push((0.0, 80.0), 0.3)
        w.advance(1 / 60)
        if k % 10 == 0:
            st, sn = w.state, w.snapshot()
            out.append(np.concatenate([w.q, st.pelvis, st.stance_foot, st.swing_foot,
                                       sn.offset, [sn.slope, sn.t_ss, sn.swing_share]]))
        if k % 300 == 0:
            p = w.plan(3)
            out.append(np.concatenate([p.times, p.footholds.ravel(), p.t_ss]))
    return np.concatenate(out)


if __name__ == "__main__":
    np.save(sys.argv[1], record())
