"""The turning body (``character.turning``): a walker that turns at its touch-downs
(``threelp.steering``) drawn as a person turns: feet along their frames, no stance foot
twisting or sliding, no pops at the touch-downs where the frames change, the body yawing
ahead of the turn and leaning into it."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from character import pose
from character.legs import TOE_OUT
from character.turning import TRAVEL, body_yaw, walk_rate
from tests.character.helpers import (
    GROUND_TOL,
    check_pose,
    feet_apart,
    quat_rotate,
    stride_poses,
)
from threelp import frames
from threelp.walker import GaitParameters, Walker

TURNS = {"left": (1.0, 0.5), "right": (1.0, -0.8), "slow_left": (0.6, 0.6),
         "fast_right": (1.5, -0.4)}  # (speed [m/s], turn rate [rad/s])
YAW = st.floats(-0.6, 0.6)


def _turning(speed: float, rate: float) -> Walker:
    w = Walker.from_parameters(GaitParameters(speed=speed))
    w.set(turn_rate=rate)
    return w


@pytest.fixture(scope="module", params=sorted(TURNS))
def turn(request):
    speed, rate = TURNS[request.param]
    w = _turning(speed, rate)
    return request.param, stride_poses(w, 4.0, fps=240)


def _yaw(v) -> float:
    return math.atan2(v[1], v[0])


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@given(YAW, YAW, YAW, st.floats(0.3, 1.5))
def test_walking_direction_is_c1_across_touch_downs(s_yaw, landing, nxt, stride):
    """``W`` ends a stride where the next starts (seen from the next frame, turned by
    ``landing``), at the same rate; its rate is ``walk_rate`` (central differences)."""
    assert body_yaw(1.0, s_yaw, landing) == pytest.approx(body_yaw(0.0, -landing, nxt)
                                                          + landing, abs=1e-12)
    assert walk_rate(1.0, s_yaw, landing, stride) == pytest.approx(
        walk_rate(0.0, -landing, nxt, stride), abs=1e-12)
    for lead in (0.25, 1.0):
        assert body_yaw(1.0, s_yaw, landing, lead) == pytest.approx(
            body_yaw(0.0, -landing, nxt, lead) + landing, abs=1e-12)
    h = 1e-6
    for tau in (0.0, 0.5, 1.0):  # the rate, where the TRAVEL blend adds none
        lo, hi = max(tau - h, 0.0), min(tau + h, 1.0)
        num = (body_yaw(hi, s_yaw, landing) - body_yaw(lo, s_yaw, landing)) / (
            (hi - lo) * stride)
        extra = 0.0 if tau != 0.5 else TRAVEL * 1.5 * (landing + s_yaw) / stride
        assert num == pytest.approx(walk_rate(tau, s_yaw, landing, stride) + extra,
                                    abs=1e-5)


def test_a_heading_turns_the_whole_pose_rigidly():
    """A straight-walk snapshot given a heading and the offset turned with it gives the
    same pose turned about the vertical (joints and segment frames, 1e-12), and the
    same clinical angles: everything goes through one world map."""
    w = Walker.from_parameters(GaitParameters(speed=1.2))
    w.advance(0.9)
    s = w.snapshot()
    p0 = pose(s)
    for psi in (0.7, -2.5):
        c, si = math.cos(psi), math.sin(psi)
        Rz = np.array([[c, -si, 0.0], [si, c, 0.0], [0.0, 0.0, 1.0]])
        s1 = dataclasses.replace(s, heading=psi, offset=Rz @ np.asarray(s.offset))
        p1 = pose(s1)
        for k, x in p0.joints.items():
            np.testing.assert_allclose(p1.joints[k], Rz @ x, atol=1e-12, err_msg=k)
        for k, a in p0.joint_angles.items():
            assert p1.joint_angles[k] == pytest.approx(a, abs=1e-9), k


def test_turning_poses_keep_their_geometry(turn):
    """Segment lengths, frames carrying the joints, nothing below the ground, the soles
    never overlapping (``check_pose``, ``feet_apart``), and the walk does not fall."""
    name, frames_ = turn
    assert frames_[-1][0].time > 3.9, name
    for s, p in frames_[::4]:
        check_pose(s, p)
        feet_apart(s, p)


def test_no_pops_where_the_frames_change(turn):
    """At 240 fps no joint's step is an isolated jump (over 1.5 cm and twice its
    neighbours'), across the touch-downs where the stride frame yaws."""
    name, frames_ = turn
    for k in frames_[0][1].joints:
        x = np.array([p.joints[k] for _, p in frames_])
        step = np.linalg.norm(np.diff(x, axis=0), axis=1)
        for i in range(3, len(step) - 3):
            around = max(step[i - 3:i].max(), step[i + 1:i + 4].max())
            assert step[i] < 0.015 or step[i] < 2.0 * around, (name, k, frames_[i][0].time)


def test_a_loaded_foot_neither_slides_nor_twists(turn):
    """While a foot is on the ground with its heel, ball or toe loaded, that point stays
    put in the world (2 mm) and the sole does not turn about the vertical (0.5 deg)."""
    name, frames_ = turn
    runs: dict[str, list] = {}
    worst, twist = 0.0, 0.0
    for s, p in frames_:
        for side in ("left", "right"):
            key = side
            heel = frames.slope_point(s, p.joints[f"heel_{side}"])
            if p.contacts[side] and p.flat[side] and heel[2] < 5e-4:
                runs.setdefault(key, []).append((p.joints[f"heel_{side}"],
                                                 _yaw(p.joints[f"toe_{side}"]
                                                      - p.joints[f"heel_{side}"])))
            elif key in runs:
                run = runs.pop(key)
                pts = np.array([r[0] for r in run])
                worst = max(worst, float(np.ptp(pts[:, :2], axis=0).max()))
                yaws = np.unwrap([r[1] for r in run])
                twist = max(twist, float(np.ptp(yaws)))
    assert worst < 2e-3, (name, worst)
    assert math.degrees(twist) < 0.5, (name, math.degrees(twist))


def test_feet_point_along_the_frames_they_landed_in(turn):
    """A flat stance foot points along threelp's world yaw of its landing
    (``frames.foot_yaws``) turned out by ``TOE_OUT``."""
    name, frames_ = turn
    checked = 0
    for s, p in frames_:
        stance = "right" if s.d >= 0 else "left"
        if not p.flat[stance]:
            continue
        out = -TOE_OUT if stance == "right" else TOE_OUT
        foot = _yaw(p.joints[f"toe_{stance}"] - p.joints[f"heel_{stance}"])
        assert _wrap(foot - frames.foot_yaws(s)[0] - out) == pytest.approx(0.0, abs=1e-9)
        checked += 1
    assert checked > 100, name


def _cycles(frames_) -> slice:
    """Whole gait cycles (two strides each, from a touch-down) after the first 1.5 s,
    where the turn has built up: side-to-side sway and stride rhythm average out."""
    starts = [i for i in range(1, len(frames_))
              if frames_[i][0].d != frames_[i - 1][0].d and frames_[i][0].time > 1.5]
    cycles = (len(starts) - 1) // 2
    assert cycles >= 1
    return slice(starts[0], starts[2 * cycles])


def _travel(frames_) -> tuple[np.ndarray, np.ndarray]:
    """World direction of travel [rad] of the centre of mass (``threelp.frames.com``,
    central differences) and its lateral acceleration [m/s^2] (to the left +)."""
    t = np.array([s.time for s, _ in frames_])
    c = np.array([frames.com(s) for s, _ in frames_])
    vel = np.gradient(c, t, axis=0)
    acc = np.gradient(vel, t, axis=0)
    fwd = vel[:, :2] / np.linalg.norm(vel[:, :2], axis=1, keepdims=True)
    lateral = fwd[:, 0] * acc[:, 1] - fwd[:, 1] * acc[:, 0]
    return np.unwrap(np.arctan2(fwd[:, 1], fwd[:, 0])), lateral


def _forward(p, seg: str) -> np.ndarray:
    """World forward axis of a segment (its quaternion applied to x)."""
    return quat_rotate(p.segments[seg][1], np.array([1.0, 0.0, 0.0]))


def test_the_body_turns_ahead_of_its_path(turn):
    """Averaged over whole gait cycles the pelvis points ahead of the centre of mass's
    direction of travel (from its world track), the trunk ahead of the pelvis, the head
    ahead of the trunk, all turned the way the walk turns; and over those cycles the
    pelvis turns as far as the path does."""
    name, frames_ = turn
    travel, _ = _travel(frames_)
    yaws = {seg: np.unwrap([_yaw(_forward(p, seg)) for _, p in frames_])
            for seg in ("pelvis", "torso", "head")}
    sign = math.copysign(1.0, TURNS[name][1])
    k = _cycles(frames_)
    ahead = {seg: sign * float(np.mean(y[k] - travel[k])) for seg, y in yaws.items()}
    assert 0.0 < ahead["pelvis"] < ahead["torso"] < ahead["head"] < 0.5, (name, ahead)
    path_turn = travel[k][-1] - travel[k][0]
    assert yaws["pelvis"][k][-1] - yaws["pelvis"][k][0] == pytest.approx(path_turn,
                                                                         rel=0.1)


def test_the_trunk_leans_into_the_turn(turn):
    """The trunk's mean roll toward the centre of the turn equals the lean that balances
    the centripetal acceleration of the centre of mass's world track,
    ``atan(mean lateral acceleration / g)`` over whole cycles, within 25 %."""
    name, frames_ = turn
    travel, lateral = _travel(frames_)
    k = _cycles(frames_)
    expected = math.atan(float(np.mean(lateral[k])) / 9.81)
    rolls = []
    for (_, p), yaw in zip(frames_[k], travel[k], strict=True):
        trunk = np.asarray(p.joints["neck"]) - np.asarray(p.joints["pelvis"])
        left = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
        rolls.append(math.atan2(trunk @ left, trunk[2]))
    assert abs(expected) > math.radians(1.0), name
    assert float(np.mean(rolls)) == pytest.approx(expected, rel=0.25), name


def test_nothing_enters_the_ground_while_turning(turn):
    name, frames_ = turn
    for s, p in frames_:
        for j, x in p.joints.items():
            if j.split("_")[0] in ("heel", "mtp", "toe", "ankle", "knee"):
                assert frames.slope_point(s, x)[2] > -GROUND_TOL, (name, j, s.time)


def test_a_push_that_makes_the_landing_turn_less_turns_the_body_on_smoothly():
    """Turning right, pushed left mid-swing: the landing turns less from then on
    (``threelp.steering``), and the swinging foot and the body blend to the new landing
    yaw (``drawn_landing_yaw``) instead of jumping (measured: the swing foot jumped
    2.7 deg in a 240 fps frame; unpushed its largest step is 0.4 deg)."""
    from threelp.walker import GaitParameters, Walker

    w = Walker.from_parameters(GaitParameters())
    w.set(turn_rate=-0.5)
    T = w.gait.t_stride
    w.advance(4 * T + 0.5 * T)
    w.push((0.0, 0.1 * w.model.weight), 0.1)
    last, worst, changed = None, {}, False
    for _ in range(120):  # the rest of the stride and the next
        w.advance(1 / 240)
        s = w.snapshot()
        changed |= s.landing_yaw_from is not None
        p = pose(s)
        yaws = {k: _yaw(p.joints[f"toe_{k}"] - p.joints[f"heel_{k}"]) for k in ("left", "right")}
        yaws |= {seg: _yaw(_forward(p, seg)) for seg in ("pelvis", "torso", "head")}
        if last is not None and last[0] == s.stride:
            for k, y in yaws.items():
                worst[k] = max(worst.get(k, 0.0), abs(math.degrees(_wrap(y - last[1][k]))))
        last = (s.stride, yaws)
    assert changed  # the push did make the landing turn less
    assert max(worst.values()) < 1.0, worst
