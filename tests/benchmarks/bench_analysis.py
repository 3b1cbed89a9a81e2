"""Analysis: wrenches along a stride, snapshot wrenches, cost of transport, efficiency grids.

Baselines are measured in the same run: the per-time wrench evaluation is compared with
the bare flow map it rides on, the 30 x 30 efficiency grid with 900 calls of
``periodic_gait`` (the gait solves it cannot avoid).
"""

from __future__ import annotations

import time

import numpy as np

from tests.benchmarks.harness import Harness, median_time
from threelp import Body, Model, periodic_gait, stride_flow
from threelp import energetics as en
from threelp.walker import Walker
from threelp.wrenches import gait_wrenches, snapshot_wrenches


def benchmarks(h: Harness) -> None:
    model = Model(Body.human(70, 1.7))
    gait = periodic_gait(model, speed=1.0, step_frequency=1.7, ds_fraction=0.15)
    flow = stride_flow(model, gait.t_ds, gait.t_ss)
    y = np.concatenate([gait.Q0, gait.R, [1.0]])
    ts = np.linspace(0.0, gait.t_stride, 200)

    t_map = median_time(lambda: [flow.map(float(t)) @ y for t in ts], repeat=50)
    t_w = median_time(lambda: gait_wrenches(gait, ts), repeat=50)
    h.record("gait_wrenches, 200 times (states + Newton-Euler)", t_w, target=20e-3,
             baseline_name="200 flow maps", baseline_seconds=t_map)

    walker = Walker(model, gait)
    walker.advance(0.3)
    snap = walker.snapshot()
    h.record("snapshot_wrenches (one frame of GRF arrows)",
             median_time(lambda: snapshot_wrenches(snap), repeat=300), target=2e-3)

    h.record("cost_of_transport of a gait (160 samples)",
             median_time(lambda: en.cost_of_transport(gait), repeat=100), target=5e-3)

    subject = en.paper_model()
    speeds, freqs = np.linspace(0.5, 2.2, 30), np.linspace(1.0, 3.0, 30)

    def solves() -> None:
        for f in freqs:
            for v in speeds:
                periodic_gait(subject, speed=float(v), step_frequency=float(f),
                              ds_fraction=0.1, check_limits=False)

    t0 = time.perf_counter()
    solves()
    t_solves = time.perf_counter() - t0
    en.clear_cache()
    calls: list[float] = []
    t0 = time.perf_counter()
    grid = en.efficiency_grid(subject, speeds, freqs, 0.1, progress=calls.append)
    t_grid = time.perf_counter() - t0
    _, _, interior = grid.peak_line()
    h.record("efficiency grid 30 x 30 (10 % double support)", t_grid, target=10.0,
             baseline_name="900 periodic_gait", baseline_seconds=t_solves,
             note=f"{len(calls)} progress calls, peak interior at {interior.sum()}/30 speeds")
    t0 = time.perf_counter()
    en.efficiency_grid(subject, speeds, freqs, 0.1)
    h.record("efficiency grid 30 x 30, cached", time.perf_counter() - t0, target=1e-3)

    en.clear_cache()
    t0 = time.perf_counter()
    opt = en.optimal_ds_on_trend(subject)
    h.record("Fig. 11 optimal double support on the trend (13 speeds)",
             time.perf_counter() - t0, target=10.0,
             note=f"fit {opt.fit[0]:+.3f} v + {opt.fit[1]:.3f} (paper -0.11 v + 0.36)")
