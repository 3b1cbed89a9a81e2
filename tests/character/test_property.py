"""Property tests over the GUI ranges: never NaN, lengths kept, heel not below toe, nothing
below the ground (hypothesis over body, gait, world, clearance and pushes)."""

from __future__ import annotations

import math

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from character import pose
from tests.character.helpers import check_pose
from threelp.body import Body
from threelp.errors import GaitError, ParameterError
from threelp.walker import GaitParameters, Walker

GUI = dict(
    mass=st.floats(1.0, 150.0), height=st.floats(0.3, 2.5), speed=st.floats(-2.0, 2.0),
    frequency=st.floats(1.0, 3.0), ds=st.floats(0.0, 0.4), clearance=st.floats(0.0, 0.2),
    slope=st.floats(-20.0, 20.0), torso=st.floats(-30.0, 60.0), drag=st.floats(-0.2, 0.2),
    push=st.tuples(st.floats(-0.1, 0.1), st.floats(-0.1, 0.1)),
    times=st.lists(st.floats(0.0, 0.7), min_size=1, max_size=6),
    method=st.sampled_from(["adaptive", "fixed"]))


def _walker(mass, height, speed, frequency, ds, slope, torso, drag) -> Walker:
    body = Body.human(mass, height)
    params = GaitParameters(body=body, speed=speed,
                            step_frequency=frequency * math.sqrt(1.7 / height),
                            ds_fraction=ds, slope=math.radians(slope),
                            torso_angle=math.radians(torso), drag=drag * body.mass * 9.81)
    try:
        return Walker.from_parameters(params)
    except (GaitError, ParameterError):
        assume(False)
        raise


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(**GUI)
def test_gui_range_never_breaks_the_skeleton(mass, height, speed, frequency, ds, clearance,
                                             slope, torso, drag, push, times, method):
    w = _walker(mass, height, speed, frequency, ds, slope, torso, drag)
    weight = w.model.weight
    w.push((push[0] * weight, push[1] * weight), 0.4, start=0.1)
    for dt in times:
        s = w.snapshot()
        check_pose(s, pose(s, clearance=clearance, method=method), tol=1e-9)
        if w.advance(dt) is not None:  # a fall: the last state still converts, finite
            s = w.snapshot()
            check_pose(s, pose(s, clearance=clearance, method=method), tol=1e-9, ground=False)
            break


@settings(max_examples=40, deadline=None)
@given(st.floats(0.0, 1.0), st.floats(0.0, 0.2), st.floats(-2.0, 2.0))
def test_any_stride_time_converts(frac, clearance, speed):
    w = _walker(70.0, 1.7, speed, 1.7, 0.15, 0.0, 0.0, 0.0)
    w.advance(frac * 2 * w.gait.t_stride)
    s = w.snapshot()
    check_pose(s, pose(s, clearance=clearance))
