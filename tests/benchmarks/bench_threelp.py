"""threelp core: closed-form transition vs solve_ivp, periodic gait from scratch."""

from __future__ import annotations

import numpy as np

from tests.benchmarks.harness import Harness, median_time
from tests.threelp.test_flow import integrate
from threelp import Body, Model, periodic_gait, stride_flow, transition


def benchmarks(h: Harness) -> None:
    model = Model(Body.human(70, 1.7))
    gait = periodic_gait(model, speed=1.0, step_frequency=1.7, ds_fraction=0.15)
    flow = stride_flow(model, gait.t_ds, gait.t_ss)
    rng = np.random.default_rng(0)
    times = iter(rng.uniform(0, gait.t_stride, 10_000_000))
    T = gait.t_stride

    t_flow = median_time(lambda: flow.transition(next(times)), repeat=2000)
    t_api = median_time(lambda: transition(model, gait.t_ds, gait.t_ss, next(times)), repeat=2000)
    t_ivp = median_time(lambda: integrate(model, gait.t_ds, gait.t_ss, gait.Q0, gait.R, T),
                        repeat=20, warmup=2)
    check = flow.transition(T)
    err = np.abs(check[0] @ gait.Q0 + check[1] @ gait.R + check[2]
                 - integrate(model, gait.t_ds, gait.t_ss, gait.Q0, gait.R, T)).max()
    h.record("transition at a new t (precomputed stride)", t_flow, target=10e-6,
             baseline_name="solve_ivp stride", baseline_seconds=t_ivp,
             note=f"speed-up {t_ivp / t_flow:.0f}x (target >= 1000x), |diff| {err:.1e}")
    h.record("threelp.transition(model, t_ds, t_ss, t) incl. cache lookup", t_api,
             target=10e-6, baseline_name="solve_ivp stride", baseline_seconds=t_ivp,
             note=f"speed-up {t_ivp / t_api:.0f}x")
    h.record("solve_ivp of the same stride (rtol 1e-11)", t_ivp)

    masses = iter(np.linspace(50, 90, 1_000_000))

    def from_scratch() -> None:
        m = Model(Body.human(float(next(masses)), 1.7))
        periodic_gait(m, speed=1.0, step_frequency=1.7, ds_fraction=0.15)

    h.record("periodic_gait from scratch (model build + solve)",
             median_time(from_scratch, repeat=100), target=2e-3)
    speeds = iter(np.linspace(0.5, 1.4, 1_000_000))
    h.record("periodic_gait, same model, new speed (slider change)",
             median_time(lambda: periodic_gait(model, speed=float(next(speeds)),
                                               step_frequency=1.7, ds_fraction=0.15),
                         repeat=200), target=2e-3)
