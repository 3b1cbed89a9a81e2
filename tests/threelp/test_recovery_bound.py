"""The 3LP's own push bound (issue 14, ``threelp.recovery_bound``): its plans are the
model's motion (against a numerical integration of the phase equations), keep the limits,
and the bound behaves as a bound."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from threelp import GaitParameters
from threelp.capturability import largest_push
from threelp.errors import ParameterError
from threelp.gait import STEP_LENGTH_LIMIT, STEP_WIDTH_LIMIT
from threelp.recovery_bound import (
    SAMPLES,
    RecoveryPlan,
    largest_push_3lp,
    recoverable,
    recovery_plan,
)
from threelp.symmetry import T

GAIT, CTRL = GaitParameters().solved()
PUSH = np.array([0.0, -150.0])  # [N] toward the stance foot, 0.2 s: 30 N s
ONSET = 0.3


def _integrate(plan: RecoveryPlan, force: np.ndarray, duration: float, onset: float
               ) -> np.ndarray:
    """The sample states (strides, SAMPLES, 12) of ``plan`` by integrating the model's
    phase equations stride by stride: the plan's inputs added to the gait's, the knot's
    ramp to the hip's constant input at every instant, the push on its window, each
    landing swapping the feet (at rest) into the next stride's right-stance frame."""
    g = GAIT
    q = g.state(onset * g.t_stride)
    out, clock = [], 0.0
    for k, tau in enumerate(plan.taus):
        t0 = onset * g.t_stride if k == 0 else 0.0
        F = force * np.array([1.0, (-1.0) ** k])
        on, off = t0 - clock, t0 - clock + duration
        R = g.R.copy()
        R[:8] += plan.inputs[k, :8]
        W, sk = plan.inputs[k, 8:], plan.knots[k]
        ds = g.model.equations("ds", g.t_ds, tau)
        ss = g.model.equations("ss", g.t_ds, tau)

        def rhs(t: float, y: np.ndarray, R=R, W=W, sk=sk, F=F, on=on, off=off, ds=ds,
                ss=ss, tau=tau) -> np.ndarray:
            r = R.copy()
            if on <= t < off:
                r[8:10] += F
            if t < g.t_ds:
                acc = ds.at(t) @ np.concatenate([y[:6], r, [1.0]])
            else:
                s = t - g.t_ds
                if np.isfinite(sk):
                    r[0:2] += max(0.0, s - sk) / tau * W
                acc = ss.at(s) @ np.concatenate([y[:6], r, [1.0]])
            return np.concatenate([y[6:], acc])

        s0 = max(t0 - g.t_ds, 0.0)
        samples = g.t_ds + s0 + (tau - s0) * np.arange(1, SAMPLES + 1) / SAMPLES
        breaks = sorted({t0, *[b for b in (g.t_ds, on, off, g.t_ds + sk)
                               if np.isfinite(b) and t0 < b < samples[-1]], samples[-1]})
        states = []
        for a, b in pairwise(breaks):
            inside = samples[(samples > a) & (samples <= b)]
            sol = solve_ivp(rhs, (a, b), q, dense_output=True, rtol=1e-11, atol=1e-12)
            states.extend(sol.sol(t) for t in inside)
            q = sol.y[:, -1]
        out.append(states)
        q = T @ q
        q[[6, 7, 10, 11]] = 0.0
        q = q * np.array([1.0, -1.0] * 6)
        clock += g.t_ds + tau - t0
    return np.array(out)


@pytest.fixture(scope="module")
def plan() -> RecoveryPlan:
    found = recovery_plan(CTRL, PUSH, 0.2, ONSET)
    assert found is not None
    return found


def test_the_plan_is_the_models_motion(plan: RecoveryPlan) -> None:
    """Oracle: the states the bound's program predicts (its closed-form flows composed over
    the push's end, the knot and the landing) equal the phase equations integrated."""
    np.testing.assert_allclose(plan.states, _integrate(plan, PUSH, 0.2, ONSET), atol=1e-7)


def test_the_plan_keeps_the_walkers_limits(plan: RecoveryPlan) -> None:
    h1 = GAIT.model.body.h1
    pl = CTRL.planner
    tol = 1e-6
    X, Y = STEP_LENGTH_LIMIT * h1 + tol, STEP_WIDTH_LIMIT * h1 + tol
    for k, stride in enumerate(plan.states):
        for q in stride:
            assert abs(q[2] - q[4]) <= X and abs(q[3] - q[5]) <= Y  # pelvis
            assert abs(q[0] - q[2]) <= X and abs(q[1] - q[3]) <= X  # reach
            beside, ahead = q[1] - q[5], q[0] - q[4]
            assert beside >= pl.w_min - tol or abs(ahead) >= pl.clear - tol  # no collision
        land = stride[-1]
        assert abs(land[0] - land[4]) <= X and -pl.cross - tol <= land[1] - land[5] <= Y
        assert np.abs(land[6:8]).max() < tol  # at rest
        assert CTRL.within_bounds(plan.inputs[k, :8])  # the CoP inside the foot


def test_the_bound_can_say_no() -> None:
    assert recoverable(CTRL, np.zeros(2), 0.2, ONSET)
    lip = largest_push(GAIT, np.array([0.0, -1.0]), 0.2, ONSET)  # the pendulum's [N s]
    assert not recoverable(CTRL, np.array([0.0, -2.0 * lip / 0.2]), 0.2, ONSET)


def test_more_strides_and_more_torque_never_lower_the_bound() -> None:
    u = np.array([0.0, -1.0])
    one = largest_push_3lp(CTRL, u, 0.2, 0.0, strides=1)
    two = largest_push_3lp(CTRL, u, 0.2, 0.0, strides=2)
    held = largest_push_3lp(CTRL, u, 0.2, 0.0, hip_limit=150.0)
    assert 0.0 < one <= two and held <= two


def test_a_side_step_plan_is_the_models_motion_on_its_own_side() -> None:
    """Side-steps only: the plan still is the integrated motion, and every sample keeps
    the swing foot a foot width on its own side of the stance foot (the either-or rows of
    the crossover plans gone)."""
    side = recovery_plan(CTRL, PUSH, 0.2, ONSET, crossover=False)
    assert side is not None
    np.testing.assert_allclose(side.states, _integrate(side, PUSH, 0.2, ONSET), atol=1e-7)
    beside = side.states[..., 1] - side.states[..., 5]  # (strides, samples) [m]
    assert beside.min() >= CTRL.planner.w_min - 1e-6


@pytest.mark.parametrize("onset", [0.0, 0.3])
def test_the_acceptance_push_toward_the_stance_foot_needs_a_crossover(onset: float) -> None:
    """The 30 % x 0.2 s push toward the stance foot (the walker's acceptance falls at the
    stride start and 30 % into it): no side-step plan survives it even with the push known
    in advance, while a plan with a crossed (or in-line) landing does; and the side-step
    bound lies below the bound with crossovers."""
    force = np.array([0.0, -0.3 * GAIT.model.weight])
    assert not recoverable(CTRL, force, 0.2, onset, crossover=False)
    assert recoverable(CTRL, force, 0.2, onset)
    u = np.array([0.0, -1.0])
    side = largest_push_3lp(CTRL, u, 0.2, onset, crossover=False)
    assert 0.0 < side < 0.3 * GAIT.model.weight * 0.2 < largest_push_3lp(CTRL, u, 0.2, onset)


def test_a_crossover_flag_that_is_not_a_bool_is_refused() -> None:
    with pytest.raises(ParameterError, match="crossover"):
        recovery_plan(CTRL, PUSH, 0.2, ONSET, crossover="no")
