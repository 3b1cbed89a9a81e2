"""Walker: one display frame, a re-planning frame after a push, the plan of the next
landings while recovering, a push flood, controller design, planned changes, a crowd of
1000, and the push-recovery scan against the capturability bound (issue 14)."""

from __future__ import annotations

import time

import numpy as np

from tests.benchmarks.harness import Harness, median_time
from tests.threelp.push_trials import (
    DIRECTIONS,
    ONSETS,
    caught_up_to,
    largest_survived,
    push_trial,
)
from threelp.capturability import largest_push, limits
from threelp.control import TimeProjection
from threelp.recovery_bound import largest_push_3lp
from threelp.walker import PUSH_LIMIT, GaitParameters, Walker
from threelp.walker_batch import WalkerBatch

HUMAN_HIP = 3.0  # [N m/kg] about a young adult's peak hip moment


def benchmarks(h: Harness) -> None:
    frame = 1 / 60
    w = Walker.from_parameters(GaitParameters())
    t_frame = median_time(lambda: w.advance(frame), repeat=3000)
    h.record("Walker.advance(1/60), walking", t_frame, target=50e-6,
             baseline_name="display frame 1/60 s", baseline_seconds=frame)

    p = Walker.from_parameters(GaitParameters())
    p.push((0.1 * p.model.weight, 0.05 * p.model.weight), 60.0)  # every frame re-plans

    def pushed() -> None:
        p.advance(frame)
        if p.fallen:
            p.reset()
            p.push((0.1 * p.model.weight, 0.05 * p.model.weight), 60.0)

    t_push = median_time(pushed, repeat=600)
    h.record("Walker.advance(1/60) re-planning under a push", t_push, target=1e-3,
             baseline_name="Walker.advance(1/60), walking", baseline_seconds=t_frame)

    rec = Walker.from_parameters(GaitParameters())
    rec.advance(1.0)
    rec.push((0.0, 0.15 * rec.model.weight), 0.2)
    rec.advance(0.25)  # the push is over: the walker recovers (the app's marks, 4 Hz)
    samples = []
    for _ in range(60):
        rec.advance(frame)
        t0 = time.perf_counter()
        rec.plan(3)
        samples.append(time.perf_counter() - t0)
    h.record("Walker.plan(3) while recovering from a push", float(np.median(samples)),
             target=4e-3, baseline_name="re-planning under one push", baseline_seconds=t_push,
             note="app.planned_steps takes one at most 4 times a second")

    # the frames that search: a push toward the stance foot caught with a timed crossover
    slow = []
    for _ in range(3):
        cat = Walker.from_parameters(GaitParameters())
        cat.advance(2.3 * cat.gait.t_stride)
        cat.push((0.0, -0.3 * cat.model.weight), 0.2)
        times = []
        for _ in range(30):
            t0 = time.perf_counter()
            cat.advance(frame)
            times.append(time.perf_counter() - t0)
        slow.append(sorted(times)[-5:])
    h.record("Walker.advance(1/60), the 5 slowest frames of a catch", float(np.median(slow)),
             target=frame, baseline_name="re-planning under one push", baseline_seconds=t_push,
             note="median of them; 41 N s toward the stance foot at 30 %: capture searches")

    flood = Walker.from_parameters(GaitParameters())
    t0 = time.perf_counter()
    for k in range(20_000):  # 20,000 clicks; the schedule keeps them bounded
        try:
            flood.push((0.05, 0.0), 1.0, start=(k % 997) * 1e-3)
        except ValueError:
            pass
    t_clicks = (time.perf_counter() - t0) / 20_000
    samples = []
    for _ in range(60):  # frames while the pushes act
        t0 = time.perf_counter()
        flood.advance(frame)
        samples.append(time.perf_counter() - t0)
    h.record("Walker.advance(1/60) with 20,000 pushes clicked", float(np.median(samples)),
             target=1e-3, baseline_name="re-planning under one push", baseline_seconds=t_push,
             note=f"({len(flood.pushes)} windows kept, {1e6 * t_clicks:.1f} us per click)")

    gait = GaitParameters().gait()
    costs = iter(np.tile(np.linspace(-3.9, 3.9, 17), 1000) + 1e-9 * np.arange(17000))
    t_design = median_time(lambda: TimeProjection.design(gait, float(next(costs))),
                           repeat=200)
    t_gait = median_time(lambda: GaitParameters(speed=1.1 + 1e-9 * time.perf_counter())
                         .gait(), repeat=50)
    h.record("controller gains for a new gait (DLQR)", t_design, target=2e-3,
             baseline_name="periodic_gait (cached model)", baseline_seconds=t_gait)

    rng = np.random.default_rng(5)
    changes = [{"speed": float(v)} for v in rng.uniform(0.3, 1.6, 20)] + \
        [{"slope": float(v)} for v in rng.uniform(-0.3, 0.3, 20)]
    times = []
    for c in changes:
        v = Walker.from_parameters(GaitParameters())
        t0 = time.perf_counter()
        try:
            v.set(**c)
        except ValueError:
            pass
        times.append(time.perf_counter() - t0)
    h.record("Walker.set(...) planning a change (first time)", float(np.median(times)),
             target=50e-3, baseline_name="display frame 1/60 s", baseline_seconds=frame)

    rng = np.random.default_rng(0)
    params = [GaitParameters(speed=float(v)) for v in rng.uniform(0.5, 1.4, 1000)]
    crowd = WalkerBatch(params, origins=rng.uniform(-20, 20, (1000, 2)),
                        headings=rng.uniform(-np.pi, np.pi, 1000),
                        phases=rng.uniform(0, 1, 1000))

    def crowd_frame() -> None:
        crowd.advance(frame)
        _ = crowd.pelvis, crowd.stance_foot, crowd.swing_foot

    t_crowd = median_time(crowd_frame, repeat=200)
    lone = [Walker.from_parameters(q) for q in params[:50]]
    t_lone = median_time(lambda: [x.advance(frame) for x in lone], repeat=50) * 20
    h.record("WalkerBatch of 1000: advance(1/60) + positions", t_crowd, target=16e-3,
             baseline_name="1000 lone Walker.advance (50 timed x 20)", baseline_seconds=t_lone)
    push_scan()


def _hip_peak(direction: str, onset: float, force: float) -> float:
    """The largest swing-hip torque [N m] (either axis) while catching a 0.2 s push."""
    peak = [0.0]

    def watch(w: Walker) -> None:
        peak[0] = max(peak[0], float(np.abs(w.snapshot().hip_torque).max()))

    push_trial(direction, onset, force, 0.2, watch=watch)
    return peak[0]


def push_scan() -> None:
    """The issue 14 table: falls at the acceptance pushes and the largest 0.2 s push
    survived per direction and onset, as a ratio of the capturability bound (the load
    moving over double support, ``threelp.capturability``), next to Koolen et al.'s bound
    (the load moved at the landing), the bound without a crossover (every step a foot
    width on its own side) and the 3LP's own bound (``threelp.recovery_bound``: some plan
    of the walker's inputs over two strides, the push known, unbounded hip torque and at
    most ``HUMAN_HIP`` N m/kg), with its share of the pendulum's bound, and the 3LP's bound
    with side-steps only ("3LP side", its ratio the walker's "all up to").  Survival is not
    monotone in the impulse: "all up to" is the impulse up to which every push on a 1 N s
    grid is caught (what a user can count on), "survived" the bisection's; "hip" is the
    largest swing-hip torque [N m/kg] the walker uses to catch the "all up to" push (a
    person's peak is about ``HUMAN_HIP``: beyond it the catch is not a human one)."""
    gait, ctrl = GaitParameters().solved()
    W = gait.model.weight
    pushes = {"10%x0.5s": (0.10, 0.5), "15%x0.5s": (0.15, 0.5), "30%x0.2s": (0.30, 0.2)}
    print("\npush scan (default walk 70 kg, 1.7 m, 1 m/s, 1.7 steps/s; onsets 0/30/60 % "
          "of a step; 12 strides after); impulses [N s] of 0.2 s pushes")
    print(f"{'direction':<10}{'onset':>6}  " + "".join(f"{k:>10}" for k in pushes)
          + f"{'all up to':>10}{'ratio':>7}"
          + f"{'survived':>10}{'bound':>7}{'ratio':>7}{'Koolen':>8}{'ratio':>7}"
          + f"{'no-cross':>9}{'ratio':>7}{'3LP':>6}{'ratio':>7}{'of LIP':>7}"
          + f"{'3LP<=hip':>9}{'of LIP':>7}{'3LP side':>9}{'ratio':>7}{'hip':>6}")
    falls = {k: 0 for k in pushes}
    ratios: dict[str, list[float]] = {d: [] for d in DIRECTIONS}
    counted: dict[str, list[float]] = {d: [] for d in DIRECTIONS}
    side_step = limits(gait, crossover=False)
    for d in DIRECTIONS:
        for o in ONSETS:
            row = []
            for k, (share, dur) in pushes.items():
                fell = push_trial(d, o, share * W, dur)[0] is not None
                falls[k] += fell
                row.append("FALL" if fell else "ok")
            u = np.array(DIRECTIONS[d])
            bound = largest_push(gait, u, 0.2, o)
            koolen = largest_push(gait, u, 0.2, o, transfer=False)
            nocross = largest_push(gait, u, 0.2, o, lim=side_step)
            own = largest_push_3lp(ctrl, u, 0.2, o)
            human = largest_push_3lp(ctrl, u, 0.2, o, hip_limit=HUMAN_HIP * gait.model.body.mass)
            side = largest_push_3lp(ctrl, u, 0.2, o, crossover=False)
            high = min(koolen / 0.2, PUSH_LIMIT * W)
            survived = largest_survived(d, o, 0.2, high) * 0.2
            every = caught_up_to(d, o, 0.2, high, 1.0 / 0.2) * 0.2
            hip = _hip_peak(d, o, every / 0.2) / gait.model.body.mass
            ratios[d].append(survived / bound)
            counted[d].append(every / bound)
            print(f"{d:<10}{o:>6.1f}  " + "".join(f"{r:>10}" for r in row)
                  + f"{every:>10.0f}{every / bound:>7.2f}"
                  + f"{survived:>10.0f}{bound:>7.0f}{survived / bound:>7.2f}"
                  + f"{koolen:>8.0f}{survived / koolen:>7.2f}"
                  + f"{nocross:>9.0f}{survived / nocross:>7.2f}"
                  + f"{own:>6.0f}{survived / own:>7.2f}{own / bound:>7.2f}"
                  + f"{human:>9.0f}{human / bound:>7.2f}{side:>9.0f}{every / side:>7.2f}"
                  + f"{hip:>6.1f}", flush=True)
    print("falls of 12: " + ", ".join(f"{k} {v}" for k, v in falls.items()))
    calm = _hip_peak("forward", 0.0, 0.0) / gait.model.body.mass
    print(f"swing-hip torque walking undisturbed: {calm:.1f} N m/kg (a person's peak about "
          f"{HUMAN_HIP:g})")
    print("ratio to the bound (min over onsets): " + ", ".join(
        f"{d} {min(r):.2f}" for d, r in ratios.items()))
    print("every push caught up to, ratio to the bound (min over onsets): " + ", ".join(
        f"{d} {min(r):.2f}" for d, r in counted.items()))
