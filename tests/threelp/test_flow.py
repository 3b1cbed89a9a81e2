"""Closed-form flows against numerical integration of the same equations (solve_ivp)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tests.conftest import random_model
from threelp import Model, ParameterError, stride_flow, transition

FEET_DS = [6, 7, 10, 11]  # velocities of X2, X3 in Q
FOOT_SS = [10, 11]


def _rhs(model: Model, phase: str, t_ds: float, t_ss: float, R: np.ndarray, offset: float):
    eq = model.equations(phase, t_ds, t_ss)
    fixed = FEET_DS if phase == "ds" else FOOT_SS

    def f(t: float, Q: np.ndarray) -> np.ndarray:
        a = eq.at(t - offset) @ np.concatenate([Q[:6], R, [1.0]])
        v = Q[6:].copy()
        v[[i - 6 for i in fixed]] = 0.0
        return np.concatenate([v, a])

    return f


def integrate(model: Model, t_ds: float, t_ss: float, Q0: np.ndarray, R: np.ndarray,
              t: float) -> np.ndarray:
    """Numerically integrate a stride from its start to stride time ``t`` (rtol 1e-11)."""
    opts = {"rtol": 1e-11, "atol": 1e-12, "method": "DOP853"}
    Q = Q0.copy()
    Q[FEET_DS] = 0.0  # feet at rest when the stride starts (the flows' convention)
    if t_ds > 0:
        t1 = min(t, t_ds)
        Q = solve_ivp(_rhs(model, "ds", t_ds, t_ss, R, 0.0), (0.0, t1), Q, **opts).y[:, -1]
        if t <= t_ds:
            return Q
    return solve_ivp(_rhs(model, "ss", t_ds, t_ss, R, t_ds), (t_ds, t), Q, **opts).y[:, -1]


def _random_case(rng: np.random.Generator):
    model = random_model(rng)
    h = model.body.h1
    t_ds = float(rng.choice([0.0, rng.uniform(0.02, 0.3)]))
    t_ss = float(rng.uniform(0.2, 0.8))
    Q0 = np.concatenate([rng.normal(0, 0.2 * h, 6), rng.normal(0, 0.5, 6)])
    R = np.concatenate([rng.normal(0, 0.05 * model.weight * h, 8),
                        rng.normal(0, 0.05 * model.weight, 2),
                        rng.normal(0, 0.02 * model.weight * h, 2), [rng.choice([-1.0, 1.0])]])
    return model, t_ds, t_ss, Q0, R


@pytest.mark.parametrize("seed", range(12))
def test_transition_matches_numerical_integration(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    model, t_ds, t_ss, Q0, R = _random_case(rng)
    T = t_ds + t_ss
    for t in (0.3 * t_ds, t_ds, t_ds + 0.5 * t_ss, T, float(rng.uniform(0, T))):
        A, B, c = transition(model, t_ds, t_ss, t)
        Qc = A @ Q0 + B @ R + c
        Qn = integrate(model, t_ds, t_ss, Q0, R, t)
        np.testing.assert_allclose(Qc, Qn, rtol=0, atol=1e-9)


@pytest.mark.parametrize("seed", range(8))
def test_composition_of_flows(seed: int) -> None:
    """flow(t1 -> t2) o flow(t0 -> t1) = flow(t0 -> t2), across the phase switch too."""
    rng = np.random.default_rng(200 + seed)
    model, t_ds, t_ss, Q0, R = _random_case(rng)
    flow = stride_flow(model, t_ds, t_ss)
    T = flow.t_stride
    y0 = np.concatenate([Q0, R, [1.0]])
    y0[FEET_DS] = 0.0
    t0, t1, t2 = np.sort(rng.uniform(0, T, 3))
    for a, b, c in ((t0, t1, t2), (0.0, t_ds, T), (0.0, 0.5 * t_ds, t_ds + 0.2 * t_ss)):
        direct = flow.map(c, a) @ y0
        mid = np.concatenate([flow.map(b, a) @ y0, R, [1.0]])
        np.testing.assert_allclose(flow.map(c, b) @ mid, direct, rtol=0, atol=1e-12)


def test_flow_from_inside_a_phase_matches_integration() -> None:
    """Ramp inputs make the flow depend on its start time: start mid-phase and compare."""
    rng = np.random.default_rng(7)
    model, t_ds, t_ss, Q0, R = _random_case(rng)
    t_ds = 0.15
    flow = stride_flow(model, t_ds, t_ss)
    Q0[FEET_DS] = 0.0
    for phase, s0, s1, offset in (("ds", 0.03, 0.12, 0.0), ("ss", 0.1, 0.4, t_ds)):
        Phi = flow.phase_map(phase, s0, s1)
        Qc = Phi @ np.concatenate([Q0, R, [1.0]])
        opts = {"rtol": 1e-11, "atol": 1e-12, "method": "DOP853"}
        Qn = solve_ivp(_rhs(model, phase, t_ds, t_ss, R, offset), (offset + s0, offset + s1),
                       Q0, **opts).y[:, -1]
        if phase == "ds":
            Qn[FEET_DS] = 0.0
        np.testing.assert_allclose(Qc, Qn, rtol=0, atol=1e-9)


def test_periodic_gait_state_agrees_with_integration(human: Model) -> None:
    from threelp import periodic_gait

    g = periodic_gait(human, speed=1.2, step_frequency=1.8, ds_fraction=0.2)
    for t in np.linspace(0, g.t_stride, 7):
        np.testing.assert_allclose(g.state(float(t)),
                                   integrate(human, g.t_ds, g.t_ss, g.Q0, g.R, float(t)),
                                   atol=1e-9)


def test_transition_rejects_times_outside_the_stride(human: Model) -> None:
    with pytest.raises(ParameterError, match=r"t \[s\] = 0.7"):
        transition(human, 0.1, 0.5, 0.7)
    with pytest.raises(ParameterError, match="t_ss"):
        transition(human, 0.1, 0.0, 0.05)
