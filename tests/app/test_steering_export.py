"""Exports record the turns: a glTF clip of a circle walk turns its pelvis by the angle the
walker goes round the circle, and the compute job the app submits walks the live
steering."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.export import export_glb, export_job, walker_for
from app.loop import WalkLoop
from app.settings import Settings
from app.steering import Steer, route_points
from tests.app.gltf_check import animation_channels


def _pelvis_yaw(rotation_xyzw: np.ndarray) -> np.ndarray:
    """Unwrapped yaw [rad] of the pelvis's forward (x) axis (the clip is z up)."""
    x, y, z, w = rotation_xyzw.T
    fx = 1 - 2 * (y * y + z * z)  # first column of the rotation matrix
    fy = 2 * (x * y + w * z)
    return np.unwrap(np.arctan2(fy, fx))


def test_glb_of_a_circle_walk_turns_by_the_angle_walked_round_the_circle():
    settings, steer, seconds = Settings(), Steer(route="circle", size=2.0), 10.0
    ch = animation_channels(export_glb(settings, seconds, 30, skinned=False, steer=steer), "pelvis")
    start = walker_for(settings).state.pelvis[:2]
    centre = route_points("circle", 2.0, start, 0.0).mean(axis=0)
    rel = ch["translation"][:, :2] - centre
    swept = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))  # round the centre, geometrically
    yaw = _pelvis_yaw(ch["rotation"])
    assert swept[-1] - swept[0] > 0.8 * seconds * 1.0 / 2.0  # v T / r, less the build-up
    # the pelvis faces along the circle: it turned as far as it went round (within its
    # sway, a few degrees each way, and the lead of the turning body)
    assert yaw[-1] - yaw[0] == pytest.approx(swept[-1] - swept[0], abs=0.2)
    r = np.hypot(*rel[len(rel) // 2:].T)
    assert r.min() > 1.85 and r.max() < 2.15


def test_the_export_job_walks_the_live_turn_rate():
    """The job the app submits (``export_job`` with the loop's ``Steer``) against the live
    loop steered through its requests for the same time: the same heading."""
    seconds, fps = 6.0, 30.0
    loop = WalkLoop(pose=False)
    loop.requests.steer(turn_rate=30.0)
    loop.step(0.0)
    for _ in range(round(seconds * fps)):
        loop.step(1.0 / fps)
    data = export_job(lambda *_: None, lambda: False, "glb_segments", loop.settings, seconds,
                      fps, loop.steering.steer)
    yaw = _pelvis_yaw(animation_channels(data, "pelvis")["rotation"])
    heading = loop.walker.heading
    assert heading > math.radians(100)
    # the pelvis yaws ahead of the stride frame, within half a landing's turn
    half_turn = 0.5 * math.radians(30.0) * loop.walker.gait.t_stride
    assert yaw[-1] - yaw[0] == pytest.approx(heading, abs=half_turn)


def test_a_straight_export_does_not_turn():
    ch = animation_channels(export_glb(Settings(), 3.0, 30, skinned=False), "pelvis")
    yaw = _pelvis_yaw(ch["rotation"])
    assert np.abs(yaw).max() < math.radians(8.0)  # the pelvis's own swing only


def test_skinned_glb_of_a_turning_walk_is_valid_gltf(tmp_path):
    from tests.app.gltf_check import validate_glb

    path = tmp_path / "turn.glb"
    path.write_bytes(export_glb(Settings(), 4.0, 30, steer=Steer(route="figure_eight")))
    validate_glb(path)
