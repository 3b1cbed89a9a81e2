"""Per-frame labels against independent computations: per-snapshot wrenches, finite
differences of the CoM, Newton on the whole body, the recorded clip itself."""

from __future__ import annotations

import math

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import character
from app.export import walker_for
from dataset import parse_spec
from dataset.clipjob import make_clip
from dataset.labels import FRAME_SCHEMA
from dataset.sampling import clip_tasks
from tests.dataset.helpers import spec_dict
from threelp import wrenches

AXES = ("x", "y", "z")


def one_clip(parameters: dict, pushes: list | None = None, fps: float = 30.0,
             seconds: float = 2.0) -> tuple:
    d = spec_dict(dataset={"sampling": "grid", "clips": 1, "seconds": seconds, "fps": fps})
    d["parameters"] = parameters
    if pushes:
        d["pushes"] = pushes
    task = clip_tasks(parse_spec(d))[0]
    result = make_clip(task)
    frames = next(v for k, v in result.files.items() if k.startswith("frames/"))
    return task, result, pq.read_table(pa.BufferReader(frames))


def vec(t: pa.Table, name: str) -> np.ndarray:
    return np.column_stack([t[f"{name}_{a}"].to_numpy(zero_copy_only=False) for a in AXES])


PUSH = {"start": 0.4, "duration": 0.3, "magnitude": 8.0, "direction": "left"}


@pytest.fixture(scope="module")
def pushed_slope() -> tuple:
    return one_clip({"speed": 1.1, "slope": 6.0, "drag": 4.0}, [PUSH], fps=240.0)


def test_schema_has_the_required_typed_columns_with_units(pushed_slope):
    _, _, t = pushed_slope
    assert t.schema.equals(FRAME_SCHEMA, check_metadata=True)
    for side in ("left", "right"):
        for a in AXES:
            f = t.schema.field(f"grf_{side}_{a}")
            assert f.type == pa.float64() and f.metadata == {b"unit": b"N"}
    assert t.schema.field("clip").type == pa.int32()
    assert set(character.ANGLES) <= set(t.column_names)
    assert {f"pos_{j}_z" for j in character.JOINTS} <= set(t.column_names)


def test_wrenches_equal_threelp_snapshot_wrenches_frame_by_frame(pushed_slope):
    task, _, t = pushed_slope
    w = walker_for(task.settings)
    f = 0.08 * w.model.weight
    w.push((0.0, f), 0.3, start=0.4)
    names = {"grf": ("grf_stance", "grf_swing"), "hip_torque": ("hip_torque_stance",
             "hip_torque"), "ankle_torque": ("ankle_torque", "ankle_torque_swing"),
             "cop": ("cop_stance", "cop_swing")}
    got = {f"{k}_{s}": vec(t, f"{k}_{s}") for k in names for s in ("left", "right")}
    for i in range(t.num_rows):
        s = w.snapshot()
        ref = wrenches.snapshot_wrenches(s)
        stance, swing = ("right", "left") if s.d == 1 else ("left", "right")
        for k, (a, b) in names.items():
            for side, key in ((stance, a), (swing, b)):
                v = got[f"{k}_{side}"][i]
                if k == "cop" and np.isnan(v).any():  # unloaded: the reference gives
                    assert np.allclose(ref[f"grf_{'stance' if key == a else 'swing'}"], 0)
                    continue
                assert np.allclose(v, ref[key], rtol=1e-9, atol=1e-9), (i, k, side)
        w.advance(1 / 240)


def test_grfs_carry_the_weight_in_single_support_on_flat_ground():
    task, result, t = one_clip({"speed": 1.3, "step_frequency": 1.9, "mass": 80.0,
                                "height": 1.8})
    weight = result.row["weight"]
    assert weight == pytest.approx(task.settings.parameters().body.mass * 9.81)
    single = t["phase"].to_numpy(zero_copy_only=False) == "single"
    assert single.sum() > 20
    G = vec(t, "grf_left") + vec(t, "grf_right")
    assert np.allclose(G[single, 2], weight, rtol=1e-9)
    assert np.allclose(G[:, 2], weight, rtol=1e-9)  # level CoM: also in double support
    support = t["support"].to_numpy(zero_copy_only=False)
    swing_z = np.where(support == "right", vec(t, "grf_left")[:, 2], vec(t, "grf_right")[:, 2])
    assert np.allclose(swing_z[single], 0.0, atol=1e-9)
    cop_swing = np.where((support == "right")[:, None], vec(t, "cop_left"), vec(t, "cop_right"))
    assert np.isnan(cop_swing[single]).all()


KINK = 0.5  # [N m]: a torque second difference beyond this is a re-plan (median 0.007)


def smooth_frames(t: pa.Table) -> np.ndarray:
    """Frames whose neighbours are in the same phase, stride, push and control (finite
    differences across a switch see a jump in the acceleration).  Within a phase every
    joint torque changes smoothly, so a second difference beyond ``KINK`` is the
    controller re-planning (under a push it re-plans at frame starts)."""
    phase = t["phase"].to_numpy(zero_copy_only=False)
    stride = t["stride"].to_numpy()
    push = vec(t, "push")
    torques = np.column_stack([vec(t, f"{j}_torque_{s}") for j in ("hip", "ankle")
                               for s in ("left", "right")])
    kink = np.zeros(len(phase) - 1, bool)
    kink[1:] = np.any(np.abs(np.diff(torques, 2, axis=0)) > KINK, axis=1)
    change = (phase[1:] != phase[:-1]) | (stride[1:] != stride[:-1]) | np.any(
        push[1:] != push[:-1], axis=1) | kink
    ok = np.ones(len(phase), bool)
    for i in np.flatnonzero(change):
        ok[max(0, i - 2):i + 3] = False
    ok[:2] = ok[-2:] = False
    return ok


def test_com_velocity_is_the_rate_of_the_com_position(pushed_slope):
    _, _, t = pushed_slope
    time, P, V = t["time"].to_numpy(), vec(t, "com"), vec(t, "com_velocity")
    ok = smooth_frames(t)
    dP = np.gradient(P, time, axis=0)
    assert np.abs(dP - V)[ok].max() < 5e-4  # O(dt^2) of central differences at 240 fps
    assert np.abs(V).max() > 0.5


def test_newton_holds_on_the_labels(pushed_slope):
    """M dv/dt = GRF_left + GRF_right + push + drag - M g e_z, with dv/dt from finite
    differences of the labelled CoM velocity: the GRFs come from the Newton-Euler
    solution, the velocity from the state, so this checks one against the other."""
    task, result, t = pushed_slope
    M, W = result.row["body_mass"], result.row["weight"]
    phi = math.radians(task.settings.slope)
    drag = task.settings.drag / 100 * W * np.array([math.cos(phi), 0.0, math.sin(phi)])
    time = t["time"].to_numpy()
    F = vec(t, "grf_left") + vec(t, "grf_right") + vec(t, "push") + drag - [0, 0, W]
    a = np.gradient(vec(t, "com_velocity"), time, axis=0)
    ok = smooth_frames(t)
    assert np.abs(vec(t, "push")[:, 1]).max() == pytest.approx(0.08 * W)
    assert np.abs(M * a - F)[ok].max() < 0.005 * W


def test_kinematics_events_and_contacts_are_the_recorded_clips():
    task, result, t = one_clip({"speed": 1.0, "slope": -4.0})
    w = walker_for(task.settings)
    clip = character.record(w, 2.0, 30.0, clearance=task.settings.clearance_fraction)
    assert t.num_rows == len(clip) == result.row["frames"] == 60
    assert np.array_equal(t["time"].to_numpy(), clip.times)
    for a in character.ANGLES:
        assert np.array_equal(t[a].to_numpy(), clip.joint_angles[a])
    for j in character.JOINTS:
        assert np.array_equal(vec(t, f"pos_{j}"), clip.joint_positions[j])
    for side in ("left", "right"):
        assert np.array_equal(t[f"contact_{side}"].to_numpy(), clip.contacts[side])
        marked = [i for i, e in enumerate(t[f"event_{side}"].to_pylist()) if e is not None]
        expected = [math.ceil(e[0] * 30 - 1e-6) for e in clip.events if e[1] == side]
        assert marked == [i for i in expected if i < 60] and marked
    ev = pq.read_table(pa.BufferReader(result.files["events/clip-000000.parquet"]))
    assert ev.to_pylist() == [{"clip": 0, "time": e[0], "foot": e[1], "kind": e[2]}
                              for e in sorted(clip.events)]


def test_a_fall_is_kept_and_flagged_or_skipped():
    push = {"start": 0.2, "duration": 1.0, "magnitude": 30.0, "direction": "backward"}
    d = spec_dict(dataset={"sampling": "grid", "clips": 1, "seconds": 3.0, "falls": "keep"})
    # 90 % of the weight for 1 s: beyond leaning into it (a / w^2 = 1.0 m > h1) and beyond
    # catching it (60 % is held by leaning 0.67 m into the push)
    d["parameters"], d["pushes"] = {"speed": 1.0}, [push, push, push]
    kept = make_clip(clip_tasks(parse_spec(d))[0])
    assert kept.row["fell"] and kept.row["status"] == "fell" and not kept.row["skipped"]
    assert 0.2 < kept.row["fall_time"] < 3.0 and kept.row["fall_reason"]
    frames = next(v for k, v in kept.files.items() if k.startswith("frames/"))
    t = pq.read_table(pa.BufferReader(frames))
    assert 0 < t.num_rows == kept.row["frames"] < 90
    assert t["time"].to_numpy()[-1] <= kept.row["fall_time"]
    d["dataset"]["falls"] = "skip"
    skipped = make_clip(clip_tasks(parse_spec(d))[0])
    assert skipped.row["fell"] and skipped.row["skipped"] and skipped.files == {}


def test_an_infeasible_clip_is_a_flagged_row_without_frames():
    d = spec_dict(dataset={"sampling": "grid", "clips": 1})
    d["parameters"] = {"speed": 1.9, "step_frequency": 1.2}
    r = make_clip(clip_tasks(parse_spec(d))[0])
    assert r.row["status"] == "infeasible" and r.files == {}
    assert "step length" in r.row["infeasible_reason"]
