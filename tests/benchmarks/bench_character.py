"""character: pose() per frame vs Walker.advance(1/60), record + glTF export, meshes."""

from __future__ import annotations

import time

from character import pose, record, segment_meshes
from tests.benchmarks.harness import Harness, median_time
from threelp.walker import GaitParameters, Walker


def _snapshots(w: Walker, frames: int = 600) -> list:
    """``frames`` snapshots of ``w`` at 60 fps (the walker advances)."""
    out = []
    for _ in range(frames):
        out.append(w.snapshot())
        w.advance(1 / 60)
    return out


def benchmarks(h: Harness) -> None:
    params = GaitParameters()
    w = Walker.from_parameters(params)
    t_adv = median_time(lambda: w.advance(1 / 60), repeat=1000)
    snaps = _snapshots(w)
    it = iter(snaps * 100)
    t_pose = median_time(lambda: pose(next(it)), repeat=2000)
    from character.human import human_pose  # the conversion without the numpy output

    it = iter(snaps * 100)
    t_human = median_time(lambda: human_pose(next(it)), repeat=2000)
    turning = Walker.from_parameters(GaitParameters(speed=1.0))
    turning.set(turn_rate=0.5)
    it = iter(_snapshots(turning) * 100)
    t_turn = median_time(lambda: pose(next(it)), repeat=2000)
    t_snap = median_time(w.snapshot, repeat=1000)
    h.record("Walker.advance(1/60) (baseline)", t_adv)
    h.record("character.pose(snapshot): legs, toes, pelvis 3D, arms, clinical angles",
             t_pose, target=100e-6, baseline_name="advance(1/60)", baseline_seconds=t_adv)
    h.record("character.human.human_pose(snapshot) (tuples, no numpy output)", t_human,
             baseline_name="advance(1/60)", baseline_seconds=t_adv)
    h.record("character.pose(snapshot), turning 0.5 rad/s at 1 m/s", t_turn,
             baseline_name="advance(1/60)", baseline_seconds=t_adv)
    h.record("Walker.snapshot()", t_snap, baseline_name="advance(1/60)",
             baseline_seconds=t_adv)

    def export() -> None:
        clip = record(Walker.from_parameters(params), 10.0, 60)
        clip.to_glb()

    samples = []
    for _ in range(3):
        t0 = time.perf_counter()
        export()
        samples.append(time.perf_counter() - t0)
    t_export = sorted(samples)[1]
    h.record("record 10 s at 60 fps + to_glb", t_export, target=1.0,
             baseline_name="600 x advance(1/60)", baseline_seconds=600 * t_adv)
    h.record("segment_meshes(body)", median_time(lambda: segment_meshes(params.body),
                                                 repeat=20, warmup=1))
