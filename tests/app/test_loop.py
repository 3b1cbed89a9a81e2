"""WalkLoop without a browser: change detection, clamping, pushes, falls, no NaN."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app.loop import WalkLoop
from app.settings import SETTINGS, SPECS, Settings, bounds, frequency_range


def run(loop: WalkLoop, seconds: float, dt: float = 1 / 60):
    frame = None
    for _ in range(round(seconds / dt)):
        frame = loop.step(dt)
    return frame


def test_walks_forward_at_the_requested_speed():
    loop = WalkLoop(pose=False)
    frame = run(loop, 3.0)
    assert not loop.walker.fallen
    assert frame.readouts.speed == pytest.approx(1.0, abs=0.05)
    assert frame.readouts.state == "walking"
    assert frame.snapshot.time == pytest.approx(3.0, abs=1e-6)


def test_requests_are_applied_only_at_the_next_step():
    loop = WalkLoop(pose=False)
    loop.requests.settings(speed=1.3)
    assert loop.settings.speed == 1.0  # recorded, not applied
    loop.step(1 / 60)
    assert loop.settings.speed == 1.3
    assert loop.walker.target.speed == pytest.approx(1.3)
    frame = run(loop, 4.0)
    assert loop.walker.parameters.speed == pytest.approx(1.3)
    assert frame.readouts.speed == pytest.approx(1.3, abs=0.06)


def test_unchanged_request_does_not_touch_the_walker():
    loop = WalkLoop(pose=False)
    walker, target = loop.walker, loop.walker.target
    loop.requests.settings(speed=1.0, slope=0.0)
    loop.step(1 / 60)
    assert loop.walker is walker and loop.walker.target is target
    assert not loop.notifications and not loop.gui_sync


def test_unknown_setting_is_refused():
    with pytest.raises(KeyError):
        WalkLoop(pose=False).requests.settings(sped=1.0)


def test_infeasible_value_is_clamped_with_a_notification():
    loop = WalkLoop(pose=False)
    loop.requests.settings(speed=2.0)
    loop.step(1 / 60)
    assert 1.3 < loop.settings.speed < 2.0
    assert loop.gui_sync["speed"] == loop.settings.speed
    _title, body, kind = loop.notifications[-1]
    assert kind == "warning" and "speed" in body and "step length" in body
    frame = run(loop, 1.0)
    assert np.all(np.isfinite(frame.snapshot.q))


def test_height_change_keeps_the_frequency_inside_its_range():
    loop = WalkLoop(pose=False)
    loop.requests.settings(height=0.8)
    loop.step(1 / 60)
    lo, hi = frequency_range(loop.settings.height)
    assert lo <= loop.settings.step_frequency <= hi
    assert "step_frequency" in loop.gui_sync


def test_preset_sets_its_size_and_walks():
    loop = WalkLoop(pose=False)
    loop.requests.settings(preset="ijrr_kid")
    loop.step(1 / 60)
    assert (loop.settings.mass, loop.settings.height) == (30.0, 1.0)
    assert loop.gui_sync["mass"] == 30.0
    run(loop, 3.0)
    assert loop.walker.parameters.body.h1 == pytest.approx(0.52)


def test_scenario_is_taken_at_the_next_stride_and_timing_sliders_leave_it():
    loop = WalkLoop(Settings(speed=0.8), pose=False)
    walker = loop.walker
    loop.requests.settings(scenario="pseudo_passive")
    loop.step(1 / 60)
    run(loop, 1.0)  # the switch happens at the next stride start
    assert loop.walker is walker  # the same walker: switched, not rebuilt
    assert loop.walker.gait.name == "pseudo_passive"
    T = loop.walker.gait.t_stride
    assert loop.settings.step_frequency == pytest.approx(1 / T, abs=0.006)
    assert loop.gui_sync["step_frequency"] == loop.settings.step_frequency
    run(loop, 2.0)
    assert not loop.walker.fallen
    loop.requests.settings(step_frequency=1.8)
    loop.step(1 / 60)
    run(loop, 1.5)
    assert loop.settings.scenario == "custom"
    assert loop.gui_sync["scenario"] == "custom"
    assert loop.walker.gait.name == "periodic"


@pytest.mark.parametrize("name", ["pseudo_passive", "stage_walking", "cop_modulation",
                                  "lip_like"])
def test_switching_scenarios_never_makes_the_skeleton_jump(name):
    """Into a scenario from a walk on the other foot, and out again: no joint moves
    more than a fast frame (a rebuilt walker would swap the legs: 0.75 m)."""
    loop = WalkLoop()
    frame = None
    for _ in range(70):  # into a left-stance stride
        frame = loop.step(1 / 60)
    prev = frame.pose.joints
    worst = 0.0
    for request in ({"scenario": name}, {"scenario": "custom"}):
        loop.requests.settings(**request)
        for _ in range(300):
            frame = loop.step(1 / 60)
            assert not frame.fallen
            now = frame.pose.joints
            worst = max(worst, max(float(np.linalg.norm(now[k] - prev[k])) for k in now))
            prev = now
    assert worst < 0.12  # [m]; a walking frame moves the swing foot ~0.06 m


def test_slope_change_keeps_the_skeleton_in_place_far_from_the_origin():
    loop = WalkLoop()
    frame = None
    for _ in range(600):  # 10 m from the world origin
        frame = loop.step(1 / 60)
    prev = frame.pose.joints
    loop.requests.settings(slope=12.0)
    worst = 0.0
    for _ in range(600):
        frame = loop.step(1 / 60)
        now = frame.pose.joints
        worst = max(worst, max(float(np.linalg.norm(now[k] - prev[k])) for k in now))
        prev = now
    assert loop.walker.model.slope == pytest.approx(math.radians(12.0))
    assert worst < 0.12  # tilting about the origin would move it ~0.7 m per stride


def test_push_starts_at_the_requested_phase_and_is_reported():
    loop = WalkLoop(pose=False)
    run(loop, 1.0)
    loop.requests.push("left", 5.0, 0.2, 50.0)
    loop.step(1 / 60)
    assert loop.pushes_started == 1
    (p,) = loop.walker.pushes
    weight = loop.walker.model.weight
    assert p.force == pytest.approx((0.0, 0.05 * weight))
    assert p.end - p.start == pytest.approx(0.2)
    T = loop.walker.gait.t_stride
    # The push starts when the stride is half done.
    stride_start = loop.walker.time - loop.walker.t
    frac = ((p.start - stride_start) / T) % 1.0
    assert frac == pytest.approx(0.5, abs=1e-6)
    seen = False
    for _ in range(120):
        frame = loop.step(1 / 60)
        if np.any(frame.push):
            seen = True
            assert frame.readouts.state == "recovering"
    assert seen


def test_fall_gives_a_notification_and_a_reset():
    loop = WalkLoop(pose=False)
    run(loop, 0.5)
    for _ in range(2):  # two clicks, 60 % of the weight for a second (it catches one)
        loop.requests.push("forward", 30.0, 1.0, 0.0)
    fell = False
    states = []
    for _ in range(240):
        frame = loop.step(1 / 60)
        if fell:
            states.append(frame.readouts.state)
        fell = fell or frame.fallen
        assert np.all(np.isfinite(frame.snapshot.q))
    assert states[:30] == ["fallen"] * 30  # shown for a second after the reset
    assert fell and loop.falls >= 1
    assert not loop.walker.fallen
    assert any(kind == "error" and "fell" in title for title, _, kind in loop.notifications)
    frame = run(loop, 2.0)
    assert frame.readouts.state in ("walking", "recovering")


def test_repeated_quick_falls_revert_to_walkable_settings():
    loop = WalkLoop(pose=False)
    run(loop, 4.0)  # the defaults become "stable"
    loop.requests.settings(speed=1.5)
    loop.step(1 / 60)
    for _ in range(6):  # knock it over right after every reset (three clicks: 90 %)
        for _ in range(3):
            loop.requests.push("forward", 30.0, 1.0, 0.0)
        falls = loop.falls
        for _ in range(240):  # until it fell and the loop reset it (the push starts at
            loop.step(1 / 60)  # the next stride)
            if loop.falls > falls:
                break
        assert loop.falls == falls + 1 or loop.settings.speed == 1.0
    assert loop.settings.speed == 1.0
    assert loop.gui_sync.get("speed") == 1.0


def test_pause_and_rate():
    loop = WalkLoop(pose=False)
    loop.requests.toggle_pause()
    t = loop.walker.time
    frame = loop.step(0.5)
    assert loop.paused and loop.walker.time == t and frame.readouts.state == "paused"
    loop.requests.toggle_pause()
    loop.requests.rate(0.5)
    loop.step(0.05)
    assert not loop.paused and loop.walker.time - t == pytest.approx(0.025)
    loop.requests.rate(10.0)
    loop.step(0.0)
    assert loop.rate == bounds("rate")[1]
    loop.requests.rate(float("nan"))
    loop.step(0.0)
    assert loop.rate == bounds("rate")[1]  # not a number: the rate stays


def test_two_pause_clicks_in_one_frame_cancel():
    loop = WalkLoop(pose=False)
    loop.requests.toggle_pause()
    loop.requests.toggle_pause()
    loop.step(0.1)
    assert not loop.paused


def test_pushes_are_clamped_to_the_range_table():
    loop = WalkLoop(pose=False)
    run(loop, 0.5)
    loop.requests.push("forward", 500.0, 60.0, -20.0)
    loop.step(1 / 60)
    (p,) = loop.walker.pushes
    weight = loop.walker.model.weight
    assert p.force[0] == pytest.approx(SPECS["push_magnitude"].high / 100 * weight)
    assert p.end - p.start == pytest.approx(SPECS["push_duration"].high)


def test_pose_is_computed_for_the_scene():
    frame = WalkLoop().step(1 / 60)
    assert {"hip_left", "knee_right", "ankle_left"} <= set(frame.pose.joints)
    for v in frame.pose.joints.values():
        assert np.all(np.isfinite(v))


def _slider(name: str):
    s = SPECS[name]
    n = round((s.high - s.low) / s.step)
    return st.integers(0, n).map(lambda k: round(s.low + k * s.step, 6))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mass=_slider("mass"), height=_slider("height"), speed=_slider("speed"),
       freq=st.floats(0.0, 1.0), ds=_slider("double_support"), slope=_slider("slope"),
       drag=_slider("drag"), torso=_slider("torso_angle"), gravity=_slider("gravity"),
       cost=_slider("input_cost"), natural=st.booleans(), width=_slider("step_width"),
       preset=st.sampled_from(["human", "human", "ijrr_adult", "ijrr_kid"]))
def test_any_slider_combination_gives_finite_readouts(mass, height, speed, freq, ds, slope,
                                                      drag, torso, gravity, cost, natural,
                                                      width, preset):
    loop = WalkLoop(pose=True)
    run(loop, 0.3)
    lo, hi = frequency_range(height)
    loop.requests.settings(
                 mass=mass, height=height, speed=speed, step_frequency=lo + freq * (hi - lo),
                 double_support=ds, slope=slope, drag=drag, torso_angle=torso,
                 gravity=gravity, input_cost=cost, natural_width=natural, step_width=width,
                 preset=preset)
    for _ in range(90):
        frame = loop.step(1 / 30)
        values = frame.readouts.as_dict()
        for k, v in values.items():
            if isinstance(v, float):
                assert math.isfinite(v), k
        assert np.all(np.isfinite(frame.snapshot.q))
        for v in frame.pose.joints.values():
            assert np.all(np.isfinite(v))
    assert not loop.pose_failures, loop.pose_failures[:3]  # character.pose never failed
    s = loop.settings
    for name in SETTINGS:
        spec = SPECS[name]
        v = getattr(s, name)
        if name == "step_frequency":
            lo, hi = frequency_range(s.height)
            assert lo - 1e-6 <= v <= hi + 1e-6
        else:
            assert spec.low <= v <= spec.high, name


def test_rebuilding_the_walker_keeps_its_place():
    loop = WalkLoop(Settings(speed=0.8), pose=False)
    run(loop, 3.0)
    loop.requests.settings(scenario="stage_walking")
    run(loop, 1.0)
    assert loop.walker.gait.name == "stage_walking"
    x = loop.walker.q[4]
    loop.requests.reset()
    frame = loop.step(1 / 60)
    assert abs(frame.snapshot.q[4] - x) < 1e-9


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenario=st.sampled_from(["pseudo_passive", "long_double_support", "stage_walking",
                                 "cop_modulation", "lip_like"]),
       preset=st.sampled_from(["human", "ijrr_adult", "ijrr_kid"]),
       speed=_slider("speed"), height=_slider("height"))
def test_any_scenario_request_walks_or_is_refused_cleanly(scenario, preset, speed, height):
    loop = WalkLoop()
    loop.requests.settings(preset=preset, height=height)
    loop.step(1 / 60)
    loop.requests.settings(scenario=scenario, speed=speed)
    for _ in range(60):
        frame = loop.step(1 / 30)
        assert np.all(np.isfinite(frame.snapshot.q))
        for k, v in frame.readouts.as_dict().items():
            if isinstance(v, float):
                assert math.isfinite(v), k
    if loop.settings.scenario != "custom":
        assert loop.walker.gait.name == loop.settings.scenario
    assert abs(loop.settings.speed) <= 2.0


def test_a_failing_intermediate_gait_does_not_stop_the_loop():
    """An imposed width valid for the target body but not for an intermediate one
    (threelp's spread-over-strides step raises): the loop jumps to the target instead."""
    loop = WalkLoop(pose=False)
    run(loop, 0.3)
    loop.requests.settings(
                 mass=1.0, height=2.36, speed=-2.0, step_frequency=frequency_range(2.36)[0],
                 double_support=0.0, slope=-20.0, drag=-20.0, torso_angle=-30.0,
                 gravity=20.0, input_cost=-4.0, natural_width=False, step_width=238.0)
    for _ in range(90):
        frame = loop.step(1 / 30)
        assert np.all(np.isfinite(frame.snapshot.q))


def test_back_to_the_human_preset_restores_the_users_size():
    loop = WalkLoop(Settings(mass=85.0, height=1.85, step_frequency=1.6), pose=False)
    loop.requests.settings(preset="ijrr_kid")
    loop.step(1 / 60)
    assert (loop.settings.mass, loop.settings.height) == (30.0, 1.0)
    loop.requests.settings(preset="human")
    loop.step(1 / 60)
    assert (loop.settings.mass, loop.settings.height) == (85.0, 1.85)
    assert loop.settings.step_frequency == pytest.approx(1.6)
