"""The Walker: closed-form advance, pushes, run-time changes, falls (issue 3 acceptance)."""

from __future__ import annotations

import math
import tracemalloc

import numpy as np
import pytest

from threelp import Body
from threelp.errors import FallError, GaitError, ParameterError
from threelp.gait import STEP_LENGTH_LIMIT, STEP_WIDTH_LIMIT
from threelp.walker import GaitParameters, Walker

DEFAULT = GaitParameters()  # 70 kg, 1.7 m, 1 m/s, 1.7 steps/s, 15 % double support


def _steps(w: Walker, strides: int, dt: float = 1 / 60) -> list[np.ndarray]:
    """Advance ``strides`` strides; the landed steps (landing foot - stance foot)."""
    out = []
    n = w.stride + strides
    while w.stride < n and not w.fallen:
        s = w.stride
        w.advance(dt)
        if w.stride != s:
            out.append(w.q[4:6] - w.q[0:2])
    return out


CASES = [(d, t) for d in ("forward", "backward", "left", "right") for t in (0.0, 1 / 3, 2 / 3)]


@pytest.mark.parametrize("direction, timing", CASES)
def test_recovers_from_a_50N_push_over_a_whole_stride(direction: str, timing: float) -> None:
    w = Walker.from_parameters(DEFAULT)
    twin = Walker.from_parameters(DEFAULT)  # the same walk, not pushed
    T = w.gait.t_stride
    w.advance(2 * T + timing * T)
    twin.advance(2 * T + timing * T)
    F = {"forward": (50, 0), "backward": (-50, 0), "left": (0, 50), "right": (0, -50)}[direction]
    w.push(F, T)
    deviation, end = 0.0, w.time + 2 * T
    while w.time < end:  # the push did something: the pelvis left the twin's path
        w.advance(1 / 60)
        twin.advance(1 / 60)
        deviation = max(deviation, float(np.abs(w.state.pelvis - twin.state.pelvis).max()))
    assert deviation > 0.02  # [m]
    steps = _steps(w, 8)
    assert not w.fallen, w.fall
    h1 = w.model.body.h1
    for s in steps:
        assert abs(s[0]) <= STEP_LENGTH_LIMIT * h1
        assert abs(s[1]) <= STEP_WIDTH_LIMIT * h1
    # stride-start errors once the push is over, in the DLQR value norm |E|_P (the
    # controller's Lyapunov function) and in mm, mm/s.  Where a step limit is in the way
    # the capture stepping trades one stride's value for the limit (left, a third into the
    # stride: 0.24 -> 0.35), so the value falls over every two strides, not every stride.
    value = w.controller.value
    after = w.errors[-8:]
    lyapunov = [float(np.linalg.norm(value @ E)) for E in after]
    assert all(c < a for a, c in zip(lyapunov, lyapunov[2:], strict=False))
    assert np.abs(after[5]).max() < 1e-3  # below 1 mm / 1 mm/s within 6 strides


def test_the_hard_push_case_recovers_inside_the_limits() -> None:
    w = Walker.from_parameters(DEFAULT)
    T = w.gait.t_stride
    w.advance(2 * T + T / 3)
    w.push((0.0, -50.0), T)
    steps = _steps(w, 12)
    assert not w.fallen
    assert max(abs(s[1]) for s in steps) <= STEP_WIDTH_LIMIT * w.model.body.h1
    assert np.abs(w.errors[-1]).max() < 1e-3


def test_stays_on_the_orbit_at_any_frame_rate() -> None:
    final = []
    for dt in (1 / 240, 1 / 60, 1 / 30):
        w = Walker.from_parameters(DEFAULT)
        n = math.ceil(100 * w.gait.t_stride / dt)
        for _ in range(n):
            w.advance(dt)
        assert w.stride >= 100
        assert np.abs(w.error()).max() < 1e-9
        assert max(np.abs(E).max() for E in w.errors) < 1e-9
        final.append((w.time, w.q.copy()))
    # the same instant reached in different frame sizes is the same state
    w = Walker.from_parameters(DEFAULT)
    w.advance(final[0][0])
    assert np.allclose(w.q, final[0][1], atol=1e-9)


@pytest.mark.parametrize("start", [0.0, 1.0])
def test_a_pushed_walk_does_not_depend_on_the_frame_rate(start: float) -> None:
    """While pushed the controller re-plans on its own clock (``CONTROL_PERIOD``), and a
    push acts exactly over its window however the frames fall on it: the same push walks
    the same at any frame rate, irregular frames included.  Before the clock the states
    after 6 s differed by 5-9 mm between 20, 60 and 240 fps, and at 240 fps the push's
    first frame was lost (frames summed to just before its start)."""

    def run(frames: np.ndarray) -> Walker:
        w = Walker.from_parameters(DEFAULT)
        w.push((40.0, 20.0), 0.5, start=start)
        for dt in frames:
            w.advance(float(dt))
        assert not w.fallen
        return w

    total = 6.0
    jitter = np.random.default_rng(3).uniform(0.004, 0.03, 400)
    jitter = jitter[np.cumsum(jitter) < total]
    ref = run(np.full(360, 1 / 60))
    for frames in (np.full(120, 1 / 20), np.full(1440, 1 / 240), np.full(864, 1 / 144),
                   np.append(jitter, total - jitter.sum())):
        w = run(frames)
        assert w.time == pytest.approx(ref.time, abs=1e-9)
        assert w.stride == ref.stride
        assert np.abs(w.q - ref.q).max() < 1e-9  # [m], [m/s]
    still = Walker.from_parameters(DEFAULT)
    still.advance(total)
    assert np.abs(still.q - ref.q).max() > 1e-2  # the push moved the walk


def test_advance_over_several_strides_equals_frames() -> None:
    a = Walker.from_parameters(DEFAULT)
    b = Walker.from_parameters(DEFAULT)
    a.advance(3.0)
    for _ in range(180):
        b.advance(1 / 60)
    assert a.stride == b.stride and a.support == b.support
    assert np.allclose(a.q, b.q, atol=1e-10)


def test_state_is_world_frame_and_consistent() -> None:
    w = Walker.from_parameters(DEFAULT.__class__(slope=math.radians(10)))
    w.advance(0.3)
    s = w.state
    assert s.phase == "single" and s.support == "right"
    assert s.phase_time == pytest.approx(0.3 - w.gait.t_ds)
    for v in (s.pelvis, s.pelvis_velocity, s.stance_foot, s.swing_foot, s.swing_foot_velocity):
        assert v.shape == (3,) and np.all(np.isfinite(v))
    # uphill: the feet and the pelvis rise with x
    assert s.pelvis[2] == pytest.approx(w.model.body.h1 * math.cos(w.model.slope)
                                        + s.pelvis[0] * math.tan(w.model.slope), rel=0.05)
    assert s.stance_foot[2] == pytest.approx(s.stance_foot[0] * math.tan(w.model.slope))
    w.advance(w.gait.t_stride)
    assert w.state.support == "left"


def test_legs_swap_and_the_lateral_side_mirrors() -> None:
    w = Walker.from_parameters(DEFAULT)
    y = []
    for _ in range(4):
        w.advance(w.gait.t_stride)
        y.append(w.state.swing_foot[1] - w.state.stance_foot[1])
    assert np.sign(y).tolist() in ([1, -1, 1, -1], [-1, 1, -1, 1])


def test_overlapping_pushes_add() -> None:
    a = Walker.from_parameters(DEFAULT)
    b = Walker.from_parameters(DEFAULT)
    a.push((10.0, 0.0), 0.4, start=0.1)
    a.push((10.0, 5.0), 0.2, start=0.2)
    b.push((10.0, 0.0), 0.1, start=0.1)
    b.push((20.0, 5.0), 0.2, start=0.2)
    b.push((10.0, 0.0), 0.1, start=0.4)
    assert np.allclose(a.push_force(0.3), [20.0, 5.0])
    for _ in range(60):
        a.advance(1 / 60)
        b.advance(1 / 60)
    assert np.allclose(a.q, b.q, atol=1e-12)


def test_the_controller_never_sees_the_force() -> None:
    """The correction depends on the measured motion only: two copies of a pushed walker
    whose pushes from now on differ choose the same inputs at their next update."""
    import copy

    w = Walker.from_parameters(DEFAULT)
    w.push((30.0, 0.0), 0.4)
    w.advance(0.3)
    v = copy.deepcopy(w)
    v.cancel_pushes()
    v.push((-80.0, 40.0), 0.4)  # another force from now on
    w.advance(1e-3)
    v.advance(1e-3)
    assert np.array_equal(w.dU, v.dU) and w.t_ss == v.t_ss
    assert not np.allclose(w.q, v.q, atol=1e-9)  # the forces did act differently


@pytest.mark.parametrize("speed, slope", [(-1.0, 0.0), (1.0, 20.0), (1.0, -20.0),
                                          (-1.0, 20.0)])
def test_backward_and_slopes_recover(speed: float, slope: float) -> None:
    p = GaitParameters(speed=speed, slope=math.radians(slope))
    for F in ((30.0, 0.0), (-30.0, 0.0), (0.0, 30.0)):
        w = Walker.from_parameters(p)
        w.advance(1.0)
        w.push(F, 0.3)
        _steps(w, 12)
        assert not w.fallen, (F, w.fall)
        assert np.abs(w.errors[-1]).max() < 1e-3


def test_a_big_push_is_a_fall_with_a_reason_and_reset_recovers() -> None:
    w = Walker.from_parameters(DEFAULT)
    w.push((0.0, 300.0), 1.0)
    fall = None
    for _ in range(600):
        fall = w.advance(1 / 60)
        if fall:
            break
    assert isinstance(fall, FallError) and w.fallen
    assert "limit" in fall.reason or "exceeds" in fall.reason
    q = w.q.copy()
    assert np.all(np.isfinite(q))
    assert w.advance(1 / 60) is fall and np.array_equal(w.q, q)  # frozen, no runaway
    w.reset()
    assert not w.fallen
    _steps(w, 3)
    assert not w.fallen and np.abs(w.error()).max() < 1e-9


def test_run_time_changes_are_spread_without_jumps() -> None:
    w = Walker.from_parameters(DEFAULT)
    w.advance(1.0)
    w.set(speed=1.45, ds_fraction=0.3, torso_angle=math.radians(20))
    prev = w.state.pelvis.copy()
    speeds = []
    for _ in range(600):
        w.advance(1 / 60)
        p = w.state.pelvis
        assert np.linalg.norm(p - prev) < 2.5 / 60  # no jump: at most a fast walk per frame
        prev = p.copy()
        speeds.append(w.parameters.speed)
    assert not w.fallen
    assert w.parameters == w.target
    steps = np.diff(sorted(set(speeds)))
    assert len(steps) >= 2 and steps.max() <= 0.3 + 1e-12  # several strides, MAX_STEP each
    assert np.abs(w.errors[-1]).max() < 1e-3


def test_body_change_while_walking() -> None:
    w = Walker.from_parameters(DEFAULT)
    w.advance(0.5)
    w.set(body=Body.human(40.0, 1.2))
    _steps(w, 20)
    assert not w.fallen
    assert w.model.body.height == pytest.approx(1.2)


def test_infeasible_change_is_refused_and_changes_nothing() -> None:
    w = Walker.from_parameters(DEFAULT)
    with pytest.raises(GaitError, match="speed"):
        w.set(speed=4.0)
    assert w.target == DEFAULT
    with pytest.raises(ParameterError, match="colour"):
        w.set(colour=1)


@pytest.mark.parametrize("kwargs, name", [({"force": (float("nan"), 0.0), "duration": 1.0},
                                           "force"),
                                          ({"force": (10.0, 0.0), "duration": -1.0},
                                           "duration"),
                                          ({"force": (1e5, 0.0), "duration": 1.0}, "force x")])
def test_bad_push_names_the_parameter(kwargs: dict, name: str) -> None:
    w = Walker.from_parameters(DEFAULT)
    with pytest.raises(ParameterError) as err:
        w.push(**kwargs)
    assert err.value.name == name


def test_bad_dt_is_refused() -> None:
    w = Walker.from_parameters(DEFAULT)
    with pytest.raises(ParameterError, match="dt"):
        w.advance(-0.1)
    with pytest.raises(ParameterError, match="dt"):
        w.advance(float("nan"))


def test_snapshot_is_deterministic_and_complete() -> None:
    def run() -> Walker:
        w = Walker.from_parameters(DEFAULT)
        w.push((20.0, -10.0), 0.4, start=0.2)
        for _ in range(50):
            w.advance(1 / 60)
        return w

    a, b = run().snapshot(), run().snapshot()
    assert np.array_equal(a.q, b.q) and a.time == b.time and a.d == b.d
    assert a.phase in ("double", "single")
    assert np.all(np.isfinite(a.cop_stance)) and np.all(np.isfinite(a.hip_torque))
    # the stance CoP stays inside the foot (within the controller's bounds)
    L = a.body.foot_length
    assert abs(a.cop_stance[0] - a.q[4]) <= 0.5 * L + 1e-9


def test_soak_random_pushes_and_changes() -> None:
    """10,000 strides of random pushes (<= 10 % of the weight) and random changes inside
    the GUI ranges: finite, bounded, every fall has a reason, memory flat."""
    rng = np.random.default_rng(7)
    w = Walker.from_parameters(DEFAULT)
    falls = 0
    refused = 0
    base = None
    while w.stride < 10_000:
        T = w.gait.t_stride
        r = rng.random()
        if r < 0.3:
            F = rng.uniform(-1, 1, 2)
            F *= 0.1 * w.model.weight * rng.random() / max(np.linalg.norm(F), 1e-9)
            w.push(F, float(rng.uniform(0.05, 1.0) * T), start=float(rng.uniform(0, T)))
        elif r < 0.33:
            change = {"speed": float(rng.uniform(-2, 2)),
                      "ds_fraction": float(rng.uniform(0, 0.4)),
                      "slope": math.radians(float(rng.uniform(-20, 20))),
                      "torso_angle": math.radians(float(rng.uniform(-30, 60))),
                      "input_cost": float(rng.uniform(-4, 4))}
            key = list(change)[rng.integers(len(change))]
            try:
                w.set(**{key: change[key]})
            except (GaitError, ParameterError):
                refused += 1
        fall = w.advance(float(rng.uniform(0.3, 1.0) * T))
        if fall is not None:
            assert fall.reason
            falls += 1
            w.reset()
        assert np.all(np.isfinite(w.q))
        h1 = w.model.body.h1
        assert np.abs(w.q[2:4] - w.q[4:6]).max() <= h1  # pelvis over the stance foot
        assert np.abs(w.q[0:2] - w.q[2:4]).max() <= h1  # swing foot within reach
        assert len(w.errors) <= 64 and len(w.pushes) < 10
        # memory is traced over the last 3000 strides only (tracing slows every numpy call);
        # the caches (designs, flows, plans) are full long before
        if w.stride >= 7000 and not tracemalloc.is_tracing():
            tracemalloc.start()
        if w.stride >= 7500 and base is None:
            base = tracemalloc.get_traced_memory()[0]
    end = tracemalloc.get_traced_memory()[0]
    tracemalloc.stop()
    assert base is not None and end - base < 2_000_000  # [bytes]: flat
    # a sanity bound, not a target: pushes up to 69 N on 20-degree slopes at input cost
    # +4 do topple it (1168 falls in 10,000 strides when measured); a broken controller
    # falls nearly every stride
    assert falls < 2000


def test_hip_only_control_falls_where_ankle_control_recovers() -> None:
    """Why the ankle (CoP) inputs: with the paper's hip-only design the walker falls on
    pushes lasting a stride that it catches with them, even with its steps adapted, its
    swing hip bent and its crossovers timed (measured: 4 of these 4 with the hip only,
    none with the CoP inputs; on a 10 N grid the smallest such push that topples the
    hip-only design forward at the stride start is 210 N against 300 N, toward the stance
    foot at the stride start 110 against 120 N)."""
    from threelp.control import TimeProjection

    falls = {True: 0, False: 0}
    for ankle in (True, False):
        for F, timing in (((220, 0), 0.0), ((0, 150), 1 / 3), ((0, 90), 2 / 3),
                          ((0, -110), 0.0)):
            gait = DEFAULT.gait()
            w = Walker(gait.model, gait,
                       controller=TimeProjection.design(gait, 0.0, ankle=ankle))
            T = w.gait.t_stride
            w.advance(2 * T + timing * T)
            w.push(F, T)
            _steps(w, 10)
            falls[ankle] += w.fallen
    assert falls[True] == 0 and falls[False] >= 2


@pytest.mark.parametrize("change", [{"slope": math.radians(10)}, {"slope": math.radians(-20)},
                                    {"torso_angle": math.radians(40)}])
def test_slope_and_torso_changes_never_jump_in_the_world(change: dict) -> None:
    """The slope plane re-anchors at the stance foot and the drawn torso eases in, so the
    world positions move by at most a walking frame plus a small tilt per stride."""
    w = Walker.from_parameters(DEFAULT)
    w.advance(6.0)  # far from the world origin: a tilt about it would fling the walker
    w.set(**change)

    def world(s) -> np.ndarray:  # pelvis and head top as the character draws them
        R = np.array([[math.cos(s.slope), 0, -math.sin(s.slope)], [0, 1, 0],
                      [math.sin(s.slope), 0, math.cos(s.slope)]])
        pelvis = np.array([s.q[2], s.q[3], s.body.h1 * math.cos(s.slope)])
        up = np.array([math.sin(s.torso_angle), 0.0, math.cos(s.torso_angle)])
        return np.array([R @ pelvis + s.offset, R @ (pelvis + s.body.trunk_length * up)
                         + s.offset])

    prev = world(w.snapshot())
    worst = 0.0
    for _ in range(900):
        w.advance(1 / 60)
        now = world(w.snapshot())
        worst = max(worst, float(np.abs(now - prev).max()))
        prev = now
    assert not w.fallen and w.parameters == w.target
    assert worst < 0.05  # [m] per frame; a normal walking frame moves ~0.02 m
    assert np.allclose(w.state.stance_foot, np.array([w.q[4], w.q[5], 0.0]) @ np.array(
        [[math.cos(w.model.slope), 0, math.sin(w.model.slope)], [0, 1, 0],
         [-math.sin(w.model.slope), 0, math.cos(w.model.slope)]]) + w.offset)


@pytest.mark.parametrize("name", ["pseudo_passive", "stage_walking", "lip_like"])
def test_switch_to_a_scenario_gait_while_walking(name: str) -> None:
    from threelp import Model, scenario

    w = Walker.from_parameters(DEFAULT)
    w.advance(1.0)
    target = scenario(name, Model(DEFAULT.body), speed=0.7)
    w.switch_gait(target)
    q_before = w.q.copy()
    w.advance(1e-3)
    assert np.abs(w.q - q_before).max() < 0.01  # no jump: the state carries over
    _steps(w, 15)
    assert not w.fallen, w.fall
    assert w.gait is target
    assert np.abs(w.errors[-1]).max() < 1e-3  # settled on the scenario's orbit
    w.set(speed=0.8)  # sliders go back to periodic_gait
    _steps(w, 3)
    assert w.gait is not target and w.parameters.speed == pytest.approx(0.8)
