"""DLQR and time-projection control: seed 001 eqs. (11)–(18)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from threelp import Body, Model, periodic_gait
from threelp.control import M_E, TimeProjection, mirror_Q
from threelp.dlqr import ControlError, dlqr
from threelp.errors import GaitError, ParameterError
from threelp.walker import GaitParameters

E_ROWS6 = [0, 1, 2, 3, 6, 7]


@pytest.fixture(scope="module")
def design() -> TimeProjection:
    return TimeProjection.design(GaitParameters().gait())


def test_dlqr_matches_value_iteration() -> None:
    """The Riccati solution equals the limit of the finite-horizon recursion."""
    rng = np.random.default_rng(3)
    A = rng.normal(size=(4, 4))
    B = rng.normal(size=(4, 2))
    Q = np.diag([1.0, 2.0, 3.0, 4.0])
    R = np.diag([0.5, 2.0])
    K, S, E = dlqr(A, B, Q, R)
    P = Q.copy()
    for _ in range(2000):
        P = Q + A.T @ P @ A - A.T @ P @ B @ np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    assert np.allclose(S, P, rtol=1e-8)
    assert np.allclose(np.sort(np.abs(E)), np.sort(np.abs(np.linalg.eigvals(A - B @ K))))
    assert np.all(np.abs(E) < 1)


def test_dlqr_rejects_bad_shapes_and_unstabilizable() -> None:
    with pytest.raises(ControlError, match="B must be"):
        dlqr(np.eye(2), np.ones((3, 1)), np.eye(2), np.eye(1))
    with pytest.raises(ControlError):  # an unstable mode the input cannot reach
        dlqr(np.diag([2.0, 0.5]), np.array([[0.0], [1.0]]), np.eye(2), np.eye(1))


def test_input_cost_range_is_checked() -> None:
    with pytest.raises(ParameterError, match=r"input_cost.*-4.*4"):
        TimeProjection.design(GaitParameters().gait(), 5.0)


def _stride_start(c: TimeProjection, E: np.ndarray) -> np.ndarray:
    """A right-stance state at the stride start with error ``E`` (feet at rest)."""
    g = c.gait
    Q = g.Q0.copy()
    Q[4:6] = 0.0 if np.allclose(Q[4:6], 0) else Q[4:6]
    # E = [x1 - X2, x1 - X3, x1dot] - nominal: move the pelvis and the trailing foot.
    Q[2:4] += E[2:4]
    Q[0:2] += E[2:4] - E[0:2]
    Q[8:10] += E[4:6]
    return Q


def test_zero_error_gives_zero_correction(design: TimeProjection) -> None:
    g = design.gait
    for t in np.linspace(0.0, g.t_stride * 0.999, 9):
        Q = g.state(t)
        assert np.abs(design.correction(Q, t, np.zeros(2), np.zeros(8))).max() < 1e-8


def test_stride_start_error_is_exact(design: TimeProjection) -> None:
    E = np.array([0.01, -0.02, 0.03, 0.01, 0.05, -0.04])
    Q = _stride_start(design, E)
    e = design.error(Q, 0.0)
    assert np.allclose(e[E_ROWS6], E, atol=1e-12)
    assert np.allclose(design.project(e, 0.0, E[2:4] - E[0:2]), E, atol=1e-12)


@pytest.mark.parametrize("frac", [0.05, 0.3, 0.6, 0.85])
def test_projection_without_disturbance_equals_discrete_dlqr(design: TimeProjection,
                                                             frac: float) -> None:
    """Seed 001 eq. (18): undisturbed, the projected correction at any t equals -K E."""
    g = design.gait
    E = np.array([0.004, -0.003, 0.01, 0.006, 0.03, -0.02])
    Q0 = _stride_start(design, E)
    dU = design.discrete(E)
    assert design.within_bounds(dU)
    R = g.R.copy()
    R[:8] += dU
    t = frac * g.t_stride
    Q = design.flow.map(t) @ np.concatenate([Q0, R, [1.0]])
    foot = E[2:4] - E[0:2]
    assert np.allclose(design.project(design.error(Q, t), t, foot), E, atol=1e-10)
    assert np.allclose(design.correction(Q, t, foot, dU), dU, atol=1e-7)


def test_closed_loop_stride_map_predicts_the_next_error(design: TimeProjection) -> None:
    from threelp.symmetry import T

    E = np.array([0.004, -0.003, 0.01, 0.006, 0.03, -0.02])
    g = design.gait
    R = g.R.copy()
    R[:8] += design.discrete(E)
    Q1 = T @ (design.flow.map(g.t_stride) @ np.concatenate([_stride_start(design, E), R, [1.0]]))
    Q1[6:8] = 0.0
    E1 = (M_E @ (mirror_Q(Q1) - g.Q0))[E_ROWS6]  # the next stride is a left stance
    assert np.allclose(E1, design.A_cl @ E, atol=1e-10)
    assert np.max(np.abs(design.eigenvalues())) < 0.5


GUI = {
    "speed": st.floats(-2.0, 2.0),
    "frequency": st.floats(0.7, 2.8),
    "ds": st.floats(0.0, 0.4),
    "slope": st.floats(-20.0, 20.0),
    "torso": st.floats(-30.0, 60.0),
    "drag": st.floats(-0.2, 0.2),
    "mass": st.floats(1.0, 150.0),
    "height": st.floats(0.3, 2.5),
}


@settings(max_examples=60, deadline=None)
@given(**GUI)
def test_closed_loop_is_stable_over_the_gui_ranges(speed: float, frequency: float, ds: float,
                                                  slope: float, torso: float, drag: float,
                                                  mass: float, height: float) -> None:
    body = Body.human(mass, height)
    f = frequency * math.sqrt(1.7 / height)  # step frequency scales like sqrt(g / h)
    model = Model(body, torso_angle=math.radians(torso), slope=math.radians(slope),
                  drag=drag * body.mass * 9.81)
    try:
        gait = periodic_gait(model, speed=speed, step_frequency=f, ds_fraction=ds)
    except GaitError:
        return  # infeasible geometry is reported, not controlled
    c = TimeProjection.design(gait)
    assert np.all(np.isfinite(c.K))
    assert np.max(np.abs(c.eigenvalues())) < 1.0


def test_grid_over_speed_frequency_and_double_support() -> None:
    body = Body.human(1.0, 1.7)
    model = Model(body)
    worst = 0.0
    n = 0
    for v in np.linspace(-2, 2, 9):
        for f in np.linspace(1.0, 2.6, 5):
            for ds in (0.0, 0.15, 0.4):
                try:
                    gait = periodic_gait(model, speed=float(v), step_frequency=float(f),
                                         ds_fraction=ds)
                except GaitError:
                    continue
                worst = max(worst, float(np.max(np.abs(TimeProjection.design(gait)
                                                       .eigenvalues()))))
                n += 1
    assert n > 80
    assert worst < 1.0


@pytest.mark.parametrize("input_cost", [-4.0, 0.0, 4.0])
def test_doubling_riccati_equals_the_schur_solver(input_cost: float) -> None:
    """The fast doubling solver against scipy's Schur-method DARE on the stride map."""
    from scipy.linalg import solve_discrete_are

    from threelp.dlqr import _doubling

    rng = np.random.default_rng(int(input_cost) + 10)
    A = rng.normal(size=(6, 6)) * 2.0  # unstable, like the open-loop stride map
    B = rng.normal(size=(6, 4))
    Q = np.diag(rng.uniform(0.5, 2.0, 6))
    R = np.diag(rng.uniform(0.5, 2.0, 4)) * 10.0**input_cost
    S = _doubling(A, B, Q, R)
    assert S is not None
    ref = solve_discrete_are(A, B, Q, R)
    assert np.allclose(S, ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())
