"""A heading per stride (issue 17): the frame yaw at touch-down, the turning orbit, the
snapshot's world geometry and yaws, the commands and their limits, straight walking kept
bit for bit."""

from __future__ import annotations

import math
import runpy
from pathlib import Path

import numpy as np
import pytest

import threelp
from threelp import frames
from threelp.errors import ParameterError
from threelp.rotation import to_matrix
from threelp.steering import TURN_ACCELERATION, TURN_CHANGE, TURN_STEP
from threelp.symmetry import T
from threelp.walker import GaitParameters, Walker
from threelp.yaw import landing_map, stride_to_world, turn_map

HERE = Path(__file__).parent


def _rot(a: float) -> np.ndarray:
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def _angle(u: np.ndarray, v: np.ndarray) -> float:
    """Signed angle [rad] from the 2D vector ``u`` to ``v``."""
    return math.atan2(u[0] * v[1] - u[1] * v[0], u @ v)


def _left(w: Walker) -> float:
    """Time [s] to this stride's landing as planned now."""
    s = w.snapshot()
    return s.t_ds + s.t_ss - s.stride_time


def _to_landing(w: Walker) -> None:
    """Advance exactly to the next touch-down (the walker then starts its next stride)."""
    w.advance(_left(w))


def test_turn_map_rotates_about_the_stance_foot() -> None:
    rng = np.random.default_rng(3)
    for a in (-0.5, 0.1, 0.4):
        Q = rng.normal(size=12)
        P = turn_map(a) @ Q
        np.testing.assert_array_equal(P[4:6], Q[4:6])  # the pivot stays
        for i in (0, 2):  # X2 and x1 about X3: same distance, turned by a
            u, v = Q[i:i + 2] - Q[4:6], P[i:i + 2] - P[4:6]
            assert np.linalg.norm(v) == pytest.approx(np.linalg.norm(u), rel=1e-12)
            assert _angle(u, v) == pytest.approx(a, abs=1e-12)
        for i in (6, 8, 10):
            assert _angle(Q[i:i + 2], P[i:i + 2]) == pytest.approx(a, abs=1e-12)
        np.testing.assert_allclose(turn_map(-a) @ P, Q, atol=1e-12)
        L = landing_map(a) @ Q  # before the legs swap: about the landing foot X2
        np.testing.assert_array_equal(L[0:2], Q[0:2])
        np.testing.assert_allclose(T @ L, turn_map(a) @ (T @ Q), atol=1e-12)


def test_straight_walking_is_unchanged_bit_for_bit() -> None:
    """The record of a pushed, changed straight walk (``straight_walk.py``): pinned since the
    expected push, and up to its first push the record made before the walker could
    turn."""
    walk = runpy.run_path(str(HERE / "straight_walk.py"))
    record, first_push = walk["record"], walk["FIRST_PUSH"]
    assert np.array_equal(record(), np.load(HERE / "data" / "straight_walk_pushes5.npy"))
    # the undisturbed walk is the one of the code before turning existed, bit for bit
    before = np.load(HERE / "data" / "straight_walk_5075c38.npy")
    undisturbed = record(first_push)
    assert undisturbed.size > 300 and np.array_equal(undisturbed, before[:undisturbed.size])


@pytest.mark.parametrize("slope", [0.0, 0.1])
def test_the_frame_yaws_about_the_landing_foot_and_nothing_moves(slope: float) -> None:
    w = Walker.from_parameters(GaitParameters(slope=slope))
    w.set(turn_rate=0.6)
    for _ in range(6):
        w.advance(_left(w) - 1e-9)
        before, heading, turn = w.state, w.heading, w.turn
        w.advance(2e-9)
        after = w.state
        assert w.heading == heading + turn
        # the landing foot becomes the stance foot, the stance foot the trailing one
        np.testing.assert_allclose(after.stance_foot, before.swing_foot, atol=1e-12)
        np.testing.assert_allclose(after.swing_foot, before.stance_foot, atol=1e-12)
        np.testing.assert_allclose(after.pelvis, before.pelvis, atol=1e-8)
        np.testing.assert_allclose(after.pelvis_velocity, before.pelvis_velocity, atol=1e-6)
        w.advance(0.1)


def test_a_turning_stride_is_the_flow_then_the_yaw() -> None:
    """Oracle: the stride in closed form (``threelp.transition``) from the snapshot at its
    start with the inputs it shows, the legs swapped and the coordinates turned about the
    landing foot by explicit cosines, is the next stride's start."""
    w = Walker.from_parameters(GaitParameters())
    w.set(turn_rate=0.5)
    for _ in range(8):
        _to_landing(w)
    for _ in range(4):
        s = w.snapshot()
        assert s.stride_time == 0.0
        A, B, c = threelp.transition(s.model, s.t_ds, s.t_ss, s.t_ds + s.t_ss)
        q = T @ (A @ s.q + B @ s.R + c)
        q[[6, 7, 10, 11]] = 0.0  # the feet at rest
        turn, pivot = s.landing_yaw, q[4:6].copy()
        for i in (0, 2):
            q[i:i + 2] = pivot + _rot(-turn) @ (q[i:i + 2] - pivot)
        for i in (6, 8, 10):
            q[i:i + 2] = _rot(-turn) @ q[i:i + 2]
        _to_landing(w)
        np.testing.assert_allclose(w.snapshot().q, q, atol=1e-9)


def _relative(s: threelp.Snapshot) -> np.ndarray:
    """The stride-start state relative to the stance foot, in its right-stance frame."""
    q = s.q.copy()
    q[0:6] -= np.tile(q[4:6], 3)
    return q if s.d == 1 else q * np.array([1.0, -1.0] * 6)


def test_a_steady_turn_is_a_two_stride_cycle_and_ends_on_the_straight_orbit() -> None:
    w = Walker.from_parameters(GaitParameters())
    w.set(turn_rate=0.5)
    starts = []
    for _ in range(16):
        _to_landing(w)
        starts.append(_relative(w.snapshot()))
    straight = _relative(Walker.from_parameters(GaitParameters()).snapshot())
    np.testing.assert_allclose(starts[-1], starts[-3], atol=1e-9)  # period two
    np.testing.assert_allclose(starts[-2], starts[-4], atol=1e-9)
    assert np.abs(starts[-1] - starts[-2]).max() > 1e-3  # inner and outer strides differ
    assert np.abs(starts[-1] - straight).max() > 1e-3  # not the straight orbit
    w.set(turn_rate=0.0)
    for _ in range(24):
        _to_landing(w)
    heading = w.heading
    np.testing.assert_allclose(_relative(w.snapshot()), straight, atol=1e-9)
    assert np.abs(w.errors[-1]).max() < 1e-9
    _to_landing(w)
    assert w.heading == heading


@pytest.mark.parametrize("slope", [0.0, 0.15])
def test_frames_map_the_snapshot_with_its_heading(slope: float) -> None:
    w = Walker.from_parameters(GaitParameters(slope=slope))
    w.set(turn_rate=0.7)
    turns = []
    for k in range(200):
        if w.stride == 0 or w.snapshot().stride_time == 0.0 or k % 7 == 0:
            s, st = w.snapshot(), w.state
            np.testing.assert_allclose(frames.pelvis(s), st.pelvis, atol=1e-12)
            np.testing.assert_allclose(frames.stance_foot(s), st.stance_foot, atol=1e-12)
            np.testing.assert_allclose(frames.swing_foot(s), st.swing_foot, atol=1e-12)
            R = frames.rotation(s)
            np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
            assert np.linalg.det(R) == pytest.approx(1.0)
            np.testing.assert_allclose(frames.slope_point(s, st.pelvis),
                                       (s.q[2], s.q[3], frames.pelvis_height(s)), atol=1e-12)
            assert (s.stance_yaw, s.landing_yaw) == (0.0, w.turn)
            assert s.swing_yaw == (-turns[-1] if turns else 0.0)
            assert s.turn_rate == pytest.approx(w.turn / (s.t_ds + s.t_ss_nominal))
            assert s.heading + s.frame_yaw == pytest.approx(w.heading, abs=1e-12)
            if slope == 0.0:
                assert s.frame_yaw == 0.0 and s.heading == w.heading
        stride, turn = w.stride, w.turn
        w.advance(1 / 60)
        if w.stride != stride:
            turns.append(turn)
    assert sum(turns) == pytest.approx(w.heading, abs=1e-12)
    assert max(turns) > 0.3


def test_stride_quaternion_and_torso_direction_follow_the_heading() -> None:
    for h, phi in ((0.0, 0.1), (0.8, 0.0), (-2.5, -0.3)):
        np.testing.assert_allclose(to_matrix(frames.stride_quaternion(h, phi)),
                                   stride_to_world(h, phi), atol=1e-15)
    w = Walker.from_parameters(GaitParameters(torso_angle=0.3))
    w.set(turn_rate=1.0)
    while w.heading < 1.0:
        w.advance(1 / 60)
    s = w.snapshot()
    u = frames.torso_direction(s)
    assert math.atan2(u[1], u[0]) == pytest.approx(s.heading, abs=1e-12)  # leans forward
    assert math.atan2(math.hypot(u[0], u[1]), u[2]) == pytest.approx(0.3, abs=1e-12)


def test_the_plan_shows_the_headings_the_feet_land_with() -> None:
    w = Walker.from_parameters(GaitParameters())
    w.set(turn_rate=0.8)
    w.advance(1.0)
    plan = w.plan(4)
    for k in range(4):
        _to_landing(w)
        assert w.time == pytest.approx(plan.times[k], abs=1e-8)
        assert w.heading == pytest.approx(plan.headings[k], abs=1e-12)
        np.testing.assert_allclose(w.state.stance_foot, plan.footholds[k], atol=1e-8)


def test_the_yaw_per_landing_is_limited_and_builds_up() -> None:
    w = Walker.from_parameters(GaitParameters())
    w.set(turn_rate=5.0)  # far beyond a step's turn
    yaws = []
    for _ in range(8):
        yaws.append(w.turn)
        _to_landing(w)
    assert w.turn_limit == TURN_STEP  # 1 m/s: the step limit, not the acceleration's
    steps = np.diff([0.0, *yaws])
    assert np.all(steps <= TURN_CHANGE + 1e-12) and max(yaws) == TURN_STEP
    assert yaws[0] == pytest.approx(TURN_CHANGE)  # a walker that just started turns at once
    fast = Walker.from_parameters(GaitParameters(speed=2.0, step_frequency=2.4))
    g = fast.gait
    bound = TURN_ACCELERATION * fast.model.gravity * g.t_stride / g.speed  # v w <= a g
    assert fast.turn_limit == pytest.approx(bound) and bound < TURN_STEP
    fast.set(turn_rate=-5.0)
    for _ in range(10):
        _to_landing(fast)
    assert fast.turn == pytest.approx(-bound)
    assert not fast.fallen


def test_a_new_turn_rate_starts_with_the_next_stride() -> None:
    w = Walker.from_parameters(GaitParameters())
    w.advance(0.2)
    w.set(turn_rate=0.4)
    assert w.turn == 0.0 and w.snapshot().landing_yaw == 0.0  # this landing keeps its yaw
    heading = w.heading
    _to_landing(w)
    assert w.heading == heading
    assert w.turn == pytest.approx(min(0.4 * w.gait.t_stride, TURN_CHANGE))
    assert w.turn_rate == 0.4


def test_turn_commands_are_checked() -> None:
    w = Walker.from_parameters(GaitParameters())
    for bad in (math.nan, math.inf, "0.5", None, 1e9):
        with pytest.raises(ParameterError, match="turn_rate"):
            w.set(turn_rate=bad)
    with pytest.raises(ParameterError, match="speed"):  # nothing changes when refused
        w.set(turn_rate=0.5, speed=99.0)
    assert w.turn_rate == 0.0 and w.turn == 0.0
    for points in ([[0.0, 0.0]], [[0, 0], [0, 0]], [[0, 0], [math.nan, 1]], [1, 2, 3],
                   "path", np.zeros((20_001, 2)), [[0, 0], [1e9, 0]]):
        with pytest.raises(ParameterError, match="points"):
            w.follow(points)
    with pytest.raises(ParameterError, match="closed"):
        w.follow([[0, 0], [1, 0]], closed="yes")
    for look in (0.0, -1.0, math.inf, 100.0, "far"):
        with pytest.raises(ParameterError, match="lookahead"):
            w.follow([[0, 0], [1, 0]], lookahead=look)
    assert w.path is None


def test_an_open_path_ends_and_the_walker_walks_on_straight() -> None:
    w = Walker.from_parameters(GaitParameters())
    path = w.follow([[0.0, 0.0], [3.0, 0.0], [3.0, 3.0]])
    while not path.done and w.time < 30:
        w.advance(1 / 60)
    assert path.done and not w.fallen
    end = w.state.pelvis[:2]
    assert np.hypot(*(end - (3.0, 3.0))) < 1.0  # it got to the end of the path
    assert w.heading == pytest.approx(math.pi / 2, abs=0.35)
    _to_landing(w)
    heading = w.heading
    for _ in range(4):
        _to_landing(w)
    assert w.heading == heading


def test_walking_in_place_turns_on_the_spot() -> None:
    w = Walker.from_parameters(GaitParameters(speed=0.0))
    start = w.state.pelvis.copy()
    w.set(turn_rate=1.5)
    while w.heading < 4 * math.pi and not w.fallen:  # two turns about itself
        w.advance(1 / 60)
        assert np.hypot(*(w.state.pelvis - start)[:2]) < 0.1
    assert not w.fallen
    assert w.turn == TURN_STEP
