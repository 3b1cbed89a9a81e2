"""The planned footholds on the ground and the planned single supports in the readouts
(issue 14, ``app.planned_steps``): after a push the marks show where the feet then land,
none are shown while the push acts, and on a slope they lie on the ground."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from app.loop import Frame, WalkLoop
from app.planned_steps import STEPS, plan_text
from app.scene import Scene, View


def _pushed(loop: WalkLoop, direction: str = "left", frames: int = 240,
            on_frame: Callable[[Frame], None] | None = None) -> list[Frame]:
    """Walk 1 s, push 15 % of the weight for 0.2 s; the ``frames`` from the push on
    (``on_frame`` called with each of them)."""
    for _ in range(60):
        loop.step(1 / 60)
    loop.requests.push(direction, 15.0, 0.2, 0)
    out = []
    for _ in range(frames):
        out.append(loop.step(1 / 60))
        if on_frame is not None:
            on_frame(out[-1])
    return out


@pytest.mark.parametrize("direction", ["left", "forward"])
def test_the_plan_shown_after_a_push_is_where_the_feet_land(direction):
    frames_ = _pushed(WalkLoop(pose=False), direction=direction)
    pushed = [i for i, f in enumerate(frames_) if f.push.any()]
    assert pushed and all(frames_[i].plan is None for i in pushed)  # hidden while pushed
    # back a frame or two after the push ends, once the walker's observer no longer sees it
    first = next(i for i in range(pushed[-1] + 1, len(frames_)) if frames_[i].plan is not None)
    assert first - pushed[-1] <= 6, first - pushed[-1]
    plan = frames_[first].plan
    assert len(plan.times) == STEPS
    landed = [f.new_footprint for f in frames_[first + 1:] if f.new_footprint is not None]
    assert np.allclose(plan.footholds, landed[:STEPS], atol=1e-6), (plan.footholds, landed)
    # the plan is the catch's: an unpushed twin lands elsewhere at those frames
    twin = WalkLoop(pose=False)
    twin_frames = [twin.step(1 / 60) for _ in range(60 + len(frames_))][60:]
    unpushed = [f.new_footprint for f in twin_frames[first + 1:] if f.new_footprint is not None]
    assert np.abs(np.array(landed[:STEPS]) - np.array(unpushed[:STEPS])).max() > 0.02
    text = plan_text(plan)
    assert text.startswith("Next single supports: ") and f"{plan.t_ss[0]:.2f}" in text


def test_the_marks_follow_the_plan_and_hide_while_pushed(server):
    loop = WalkLoop(pose=False)
    scene = Scene(server, loop.walker.model.body)
    seen = []

    def draw(f: Frame) -> None:
        scene.update(f)
        seen.append((bool(f.push.any()), scene.planned.positions.copy(), f.plan))

    _pushed(loop, frames=120, on_frame=draw)
    assert all(len(p) == 0 for acting, p, _ in seen if acting)
    after = [(p, plan) for acting, p, plan in seen if not acting and plan is not None]
    assert after and all(np.allclose(p, plan.footholds) for p, plan in after)
    scene.update(loop.step(1 / 60), View(footprints=False))  # the footprints toggle hides them
    assert len(scene.planned.positions) == 0


def test_the_marks_lie_on_a_slope(server):
    loop = WalkLoop(pose=False)
    scene = Scene(server, loop.walker.model.body)
    loop.requests.settings(slope=8.0)
    for _ in range(60 * 8):
        f = loop.step(1 / 60)
        scene.update(f)
    w, x, y, z = np.asarray(scene.ground.wxyz, dtype=float)
    normal = Rotation.from_quat([x, y, z, w]).apply([0.0, 0.0, 1.0])
    point = np.asarray(scene.ground.position, dtype=float)
    marks = scene.planned.positions
    assert len(marks) == STEPS
    assert np.abs((marks - point) @ normal).max() < 1e-6  # on the ground plane
    for q in np.asarray(scene.planned.orientations):
        up = Rotation.from_quat([q[1], q[2], q[3], q[0]]).apply([0.0, 0.0, 1.0])
        assert np.allclose(up, normal, atol=1e-9)
