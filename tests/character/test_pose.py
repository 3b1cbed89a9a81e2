"""``character.pose``: geometry, contacts, history-freedom, clearance, slopes, torso."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from character import ANGLES, JOINTS, SEGMENTS, pose
from tests.character.helpers import HUMAN, check_pose, human_walker, stride_poses
from threelp.errors import ParameterError
from threelp.walker import GaitParameters, Walker, slope_to_world

CASES = {
    "default": GaitParameters(),
    "human": HUMAN,
    "backward": GaitParameters(speed=-0.8),
    "in_place": GaitParameters(speed=0.0),
    "uphill": GaitParameters(slope=math.radians(10)),
    "downhill": GaitParameters(slope=math.radians(-10)),
    "bent": GaitParameters(torso_angle=math.radians(30)),
    "no_ds": GaitParameters(ds_fraction=0.0),
}


_POPS = {"backward": "walking backward the trailing leg, nearly straight at toe off, "
                    "leaves the ground with its ankle 2 mm off the rolling foot's path: "
                    "its knee jumps 1.7 cm in a frame",
         "no_ds": "without double support the landing and the toe off coincide: the "
                  "landing knee jumps 2 cm in a frame at heel strike"}


@pytest.fixture(scope="module", params=sorted(CASES))
def walk(request):
    w = Walker.from_parameters(CASES[request.param])
    return request.param, w, stride_poses(w, 2 * w.gait.t_stride, fps=240)


def test_names_match_the_contract():
    p = pose(human_walker().snapshot())
    assert tuple(p.segments) and set(p.segments) == set(SEGMENTS)
    assert set(p.joints) == set(JOINTS)
    assert set(p.joint_angles) == set(ANGLES)
    assert set(p.contacts) == {"left", "right"}


def test_every_frame_is_geometrically_valid(walk):
    _, _, frames = walk
    for s, p in frames:
        check_pose(s, p)


def test_feet_on_the_ground_touch_it(walk):
    """Every foot in contact has its heel or its toe tip on the ground (within 1 mm)."""
    _, _, frames = walk
    for s, p in frames:
        R = slope_to_world(s.slope)
        for foot, on in p.contacts.items():
            if on:
                low = min((R.T @ (p.joints[f"{k}_{foot}"] - s.offset))[2]
                          for k in ("heel", "toe"))
                assert abs(low) < 1e-3, (s.time, foot, low)


def test_stance_foot_is_flat_in_mid_stance(walk):
    """The stance foot is flat in mid stance: a quarter into its stance walking forward
    (early single support, about 16 % of the cycle), three quarters walking backward
    (the stance runs in reverse), half way stepping in place."""
    name, w, frames = walk
    g = w.gait
    share = {"backward": 0.75, "in_place": 0.5}.get(name, 0.25)
    t_mid = share * (g.t_stride + g.t_ds)
    mid = [(s, p) for s, p in frames if abs(s.stride_time - t_mid) < 1.5 / 240]
    assert mid
    for s, p in mid:
        side = "right" if s.d == 1 else "left"
        assert p.flat[side]


def test_motion_is_continuous(walk, request):
    """No pops between frames at 240 fps: a joint's step from one frame to the next is
    never an isolated jump (more than 1.5 cm and over twice the largest step within
    three frames on either side; a fast but smooth motion has steps like its
    neighbours'), and no joint ever moves faster than 12 m/s (5 cm per frame).  Two
    known pops (``_POPS``) are strict expected failures."""
    name, _, frames = walk
    if name in _POPS:
        request.applymarker(pytest.mark.xfail(strict=True, reason=_POPS[name]))
    for k in JOINTS:
        x = np.array([p.joints[k] for _, p in frames])
        step = np.linalg.norm(np.diff(x, axis=0), axis=1)
        assert step.max() < 0.05, (name, k, step.max())
        for i in range(3, len(step) - 3):
            around = max(step[i - 3:i].max(), step[i + 1:i + 4].max())
            assert step[i] < 0.015 or step[i] < 2.0 * around, (name, k, frames[i][0].time)
    for k in ANGLES:
        a = np.array([p.joint_angles[k] for _, p in frames])
        assert np.abs(np.diff(a)).max() < 12.0, (name, k)


def test_periodic_walk_repeats_after_a_gait_cycle():
    w = human_walker()
    cycle = 2 * w.gait.t_stride
    s0 = w.snapshot()
    a = pose(s0)
    w.advance(cycle)
    b = pose(w.snapshot())
    for k in ANGLES:
        assert b.joint_angles[k] == pytest.approx(a.joint_angles[k], abs=1e-6)
    shift = b.joints["pelvis"] - a.joints["pelvis"]
    for k in JOINTS:
        np.testing.assert_allclose(b.joints[k] - shift, a.joints[k], atol=1e-6)


def test_history_free():
    """The same snapshot gives the same pose, whatever was converted before."""
    w = human_walker()
    snaps = []
    for _ in range(40):
        snaps.append(w.snapshot())
        w.advance(1 / 60)
    first = [pose(s) for s in snaps]
    again = [pose(s) for s in reversed(snaps)][::-1]
    for a, b in zip(first, again, strict=False):
        for k in JOINTS:
            assert np.array_equal(a.joints[k], b.joints[k])


def test_clearance_lifts_the_swing_foot():
    """More clearance lifts the swinging foot; the lift is largest early in swing and
    nothing is lifted at toe off or heel strike (the feet are on the ground there)."""
    w = human_walker()
    g = w.gait
    w.advance(g.t_ds + 0.3 * g.t_ss)  # early swing: near the top of the lift
    s = w.snapshot()
    side = "left" if s.d == 1 else "right"
    l = s.body.h1
    heights = [pose(s, clearance=c).joints["ankle_" + side][2] for c in (0.0, 0.05, 0.1, 0.2)]
    assert np.all(np.diff(heights) > 0.0)
    assert heights[-1] - heights[0] > 0.1 * l  # 0.2 h1 of lift, most of it at this instant
    p = pose(s, clearance=0.1)
    assert p.toe_lift == pytest.approx(p.joints["toe_" + side][2] - s.offset[2])
    w.advance(g.t_ss * 0.7 - 1e-9)  # the end of the stride: heel strike
    s = w.snapshot()
    a, b = pose(s, clearance=0.0), pose(s, clearance=0.2)
    assert np.linalg.norm(a.joints["heel_" + side] - b.joints["heel_" + side]) < 1e-6


def test_torso_leans_by_the_torso_angle():
    """The trunk leans by the model's torso angle from the world vertical (its
    counter-rotation turns it about that axis, not toward it)."""
    a = math.radians(25)
    w = Walker.from_parameters(GaitParameters(torso_angle=a))
    for _ in range(5):
        p = pose(w.snapshot())
        v = p.joints["neck"] - p.joints["pelvis"]
        assert math.acos(v[2] / np.linalg.norm(v)) == pytest.approx(a, abs=1e-12)
        w.advance(0.11)


def test_pelvis_matches_the_3lp_pelvis_horizontally_on_flat_ground():
    w = human_walker()
    s = w.snapshot()
    p = pose(s)
    assert p.joints["pelvis"][:2] == pytest.approx(s.q[2:4])


def test_bad_arguments():
    s = human_walker().snapshot()
    for bad in (-0.1, 0.6, float("nan"), "0.05", None, True):
        with pytest.raises(ParameterError, match="clearance"):
            pose(s, clearance=bad)
    a, b = pose(s, clearance=np.float64(0.05)), pose(s, clearance=0.05)
    for k in JOINTS:  # numpy scalars are numbers too
        assert np.array_equal(a.joints[k], b.joints[k])


def test_pose_follows_the_snapshot_offset() -> None:
    """A slope change re-anchors the slope plane (``Snapshot.offset``): the pose moves with
    it rigidly and the skeleton never jumps across the change."""
    import dataclasses
    import math

    import character
    from threelp.walker import GaitParameters, Walker

    w = Walker.from_parameters(GaitParameters())
    w.advance(3.0)
    s = w.snapshot()
    shift = np.array([0.3, -0.2, 0.1])
    a = character.pose(s)
    b = character.pose(dataclasses.replace(s, offset=s.offset + shift))
    for name in a.joints:
        assert np.allclose(b.joints[name] - a.joints[name], shift, atol=1e-12)
    w.set(slope=math.radians(8))
    prev = character.pose(w.snapshot()).joints
    worst = 0.0
    for _ in range(300):
        w.advance(1 / 60)
        now = character.pose(w.snapshot()).joints
        worst = max(worst, max(float(np.linalg.norm(now[k] - prev[k])) for k in now))
        prev = now
    assert worst < 0.12  # [m] per frame: the swing foot at full speed moves ~0.08 m


def test_a_moved_landing_stretches_the_swing_without_a_jump():
    """Step timing (issue 14) moves the landing inside a stride after a push: the pose
    follows the new landing time with no pop (the same detector as above), and the swing
    leg lands where the 3LP puts its foot.  (At 60 frames per second: the walker
    re-plans at the frames.)"""
    w = Walker.from_parameters(HUMAN)
    w.advance(2 * w.gait.t_stride + 0.05)
    w.push((0.15 * w.model.weight, 0.0), 0.5)
    frames = stride_poses(w, 3.0, fps=60)
    moved = [s for s, _ in frames if abs(s.t_ss - s.t_ss_nominal) > 0.01]
    assert moved, "the push did not move a landing"
    for k in JOINTS:
        x = np.array([p.joints[k] for _, p in frames])
        step = np.linalg.norm(np.diff(x, axis=0), axis=1)
        for i in range(3, len(step) - 3):
            around = max(step[i - 3:i].max(), step[i + 1:i + 4].max())
            assert step[i] < 0.015 or step[i] < 2.0 * around, (k, frames[i][0].time)
    for (s0, _), (s1, p1) in itertools.pairwise(frames):
        if s1.stride != s0.stride:  # a landing: the new stance foot at the 3LP foot point
            side = "right" if s1.d == 1 else "left"
            heel = p1.joints["heel_" + side]
            assert np.linalg.norm(heel[:2] - s1.q[4:6]) < s1.body.foot_length
