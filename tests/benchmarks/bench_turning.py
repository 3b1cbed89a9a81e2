"""Turning (issue 17): ``Walker.advance(1/60)`` while turning at a constant rate and while
following a 2 m circle and a 10 m square, against straight walking timed in the same run
(target 50 us a frame); the following frames' 99th percentile shows the landings where a
new turn's orbit is solved.

A route that keeps changing its turn (entering a 2 m circle from a straight walk, the
corners of a 10 m square, a figure eight of 2 m loops), each on a fresh walker: every
landing asks for a yaw not seen before, so each solves its turning orbit
(``threelp.turning``, closed form, one KKT factorization a yaw); reported: the frames'
median, 99th percentile and worst, as ratios to the straight frame of the same run (the
worst includes each fresh controller's first turning frame, which builds its planner and
turning maps once)."""

from __future__ import annotations

import math
import time

import numpy as np

from tests.benchmarks.harness import Harness, median_time
from threelp.walker import GaitParameters, Walker

FRAME = 1 / 60


def _frames(w: Walker, n: int) -> np.ndarray:
    out = np.empty(n)
    for k in range(n):
        t0 = time.perf_counter()
        w.advance(FRAME)
        out[k] = time.perf_counter() - t0
    return out


def benchmarks(h: Harness) -> None:
    straight = Walker.from_parameters(GaitParameters())
    t_straight = median_time(lambda: straight.advance(FRAME), repeat=3000)
    h.record("Walker.advance(1/60), straight (baseline)", t_straight, target=50e-6)

    turning = Walker.from_parameters(GaitParameters())
    turning.set(turn_rate=0.5)
    turning.advance(5.0)  # on the turning orbit
    t_turn = median_time(lambda: turning.advance(FRAME), repeat=3000)
    h.record("Walker.advance(1/60), turning 0.5 rad/s", t_turn, target=50e-6,
             baseline_name="straight", baseline_seconds=t_straight)

    th = np.linspace(0.0, 2.0 * math.pi, 400, endpoint=False)
    circle = np.c_[2.0 * np.sin(th), 2.0 * (1.0 - np.cos(th))]
    square = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]])
    for name, path in (("2 m circle", circle), ("10 m square", square)):
        w = Walker.from_parameters(GaitParameters())
        w.follow(path, closed=True)
        t = _frames(w, 3600)  # a minute of walking
        h.record(f"Walker.advance(1/60), following a {name}", float(np.median(t)),
                 target=50e-6, baseline_name="straight", baseline_seconds=t_straight,
                 note=f"(99th percentile {1e6 * np.percentile(t, 99):.0f} us, "
                      f"max {1e6 * t.max():.0f} us)")

    th2 = np.linspace(0.0, 2.0 * math.pi, 200, endpoint=False)
    eight = np.r_[np.c_[2.0 * np.sin(th2), 2.0 * (1.0 - np.cos(th2))],
                  np.c_[2.0 * np.sin(th2), -2.0 * (1.0 - np.cos(th2))]]
    entry = circle + np.array([3.0, 0.0])  # 3 m ahead: walked straight to, then entered
    frames = []
    for path, closed in ((np.vstack([[[0.0, 0.0]], entry]), False), (square, True),
                         (eight, True)):
        w = Walker.from_parameters(GaitParameters())
        w.follow(path, closed=closed)
        frames.append(_frames(w, 2400))  # 40 s each
        assert not w.fallen
    t = np.concatenate(frames)
    for label, value in (("median", np.median(t)), ("99th percentile", np.percentile(t, 99)),
                         ("worst", t.max())):
        h.record(f"Walker.advance(1/60), changing turns (circle entry, square, eight): "
                 f"{label}", float(value), baseline_name="straight",
                 baseline_seconds=t_straight,
                 note=f"({1e6 * float(value):.0f} us over {t.size} frames)")
