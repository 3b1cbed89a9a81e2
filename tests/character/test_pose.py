"""``character.pose``: geometry, contacts, history-freedom, clearance, slopes, CoPs."""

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


def test_stance_foot_stays_put_and_on_the_ground(walk):
    """The stance toe does not move during a stride; contact feet touch the ground."""
    _, _, frames = walk
    by_stride: dict[int, list] = {}
    for s, p in frames:
        by_stride.setdefault(s.stride, []).append((s, p))
    for items in by_stride.values():
        s0 = items[0][0]
        side = "right" if s0.d == 1 else "left"
        toes = np.array([p.joints["toe_" + side] for _, p in items])
        assert np.ptp(toes, axis=0).max() < 1e-9
        R = slope_to_world(s0.slope)
        for _s, p in items:
            for foot, on in p.contacts.items():
                if on:
                    assert abs((R.T @ p.joints["toe_" + foot])[2]) < 1e-9


def test_stance_foot_is_flat_in_mid_stance(walk):
    name, w, frames = walk
    if name == "backward":
        pytest.skip("walking backward lands on the toes (the foot behind the hip)")
    g = w.gait
    mid = [(s, p) for s, p in frames
           if abs(s.stride_time - (g.t_ds + 0.25 * g.t_ss)) < 1.5 / 240]
    assert mid
    for s, p in mid:
        side = "right" if s.d == 1 else "left"
        assert p.flat[side]


def test_motion_is_continuous(walk):
    """No pops between frames at 240 fps (the conversion is continuous in time).

    3.5 cm per 1/240 s leaves room for the swing toe (about 5 m/s) and for a knee that
    straightens near full extension (the two-link IK is singular there)."""
    name, _, frames = walk
    for (_s0, a), (s1, b) in itertools.pairwise(frames):
        for k in JOINTS:
            assert np.linalg.norm(b.joints[k] - a.joints[k]) < 0.035, (name, k, s1.time)
        for k in ANGLES:
            assert abs(b.joint_angles[k] - a.joint_angles[k]) < 12.0, (name, k, s1.time)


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


def test_clearance_lifts_the_swing_toe():
    w = human_walker()
    g = w.gait
    w.advance(g.t_ds + 0.5 * g.t_ss)  # mid single support: the full lift
    s = w.snapshot()
    side = "left" if s.d == 1 else "right"
    l = s.body.h1
    for c in (0.0, 0.05, 0.2):
        p = pose(s, clearance=c)
        assert p.toe_lift == pytest.approx(c * l)
        assert p.joints["toe_" + side][2] == pytest.approx(c * l, abs=1e-9)
    hi, lo = pose(s, clearance=0.2), pose(s, clearance=0.0)
    assert hi.joints["toe_" + side][2] - lo.joints["toe_" + side][2] == pytest.approx(0.2 * l)


def test_backward_walking_reverses_the_cop_travel():
    """Seed 001 section 5.5: the stance CoP goes heel -> toe forward, toe -> heel backward."""
    for speed, sign in ((1.0, 1.0), (-0.8, -1.0)):
        w = Walker.from_parameters(GaitParameters(speed=speed))
        w.advance(2 * w.gait.t_stride)
        g = w.gait
        s0 = w.snapshot()
        side = "right" if s0.d == 1 else "left"
        c0 = pose(s0).cops[side][0]
        w.advance(g.t_stride * 0.999)
        c1 = pose(w.snapshot()).cops[side][0]
        assert sign * (c1 - c0) > 0.3 * s0.body.foot_length


def test_torso_leans_by_the_torso_angle():
    a = math.radians(25)
    p = pose(Walker.from_parameters(GaitParameters(torso_angle=a)).snapshot())
    v = p.joints["neck"] - p.joints["pelvis"]
    assert math.atan2(v[0], v[2]) == pytest.approx(a)


def test_fixed_method_is_valid_too():
    w = human_walker()
    for s, p in stride_poses(w, 2 * w.gait.t_stride, fps=120, method="fixed"):
        check_pose(s, p)


def test_pelvis_matches_the_3lp_pelvis_horizontally_on_flat_ground():
    w = human_walker()
    s = w.snapshot()
    p = pose(s)
    assert p.joints["pelvis"][:2] == pytest.approx(s.q[2:4])


def test_bad_arguments():
    s = human_walker().snapshot()
    with pytest.raises(ParameterError):
        pose(s, method="magic")
    with pytest.raises(ParameterError):
        pose(s, clearance=-0.1)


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
