"""Step timing and foothold adaptation (issue 14): flows for any landing time, the walker on
its orbit, the plan it reports, the limits it keeps."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tests.threelp.push_trials import push_trial
from threelp import GaitParameters, Walker
from threelp.capturability import CROSS, timing_window
from threelp.flow import build_stride_flow
from threelp.gait import STEP_LENGTH_LIMIT, STEP_WIDTH_LIMIT

DEFAULT = GaitParameters()


@pytest.mark.parametrize("tau", [0.26, 0.41, 0.5, 0.73])
def test_unit_flow_with_ramps_over_tau_is_the_flow_of_that_timing(tau: float) -> None:
    """The planner's maps for a landing after ``tau`` equal the flows built for ``t_ss =
    tau`` (from the phase equations of that timing), from double and single support."""
    gait, ctrl = DEFAULT.solved()
    planner = ctrl.planner
    flow = build_stride_flow(gait.model, gait.t_ds, tau)
    for t in (0.3 * gait.t_ds, gait.t_ds + 0.1 * tau, gait.t_ds + 0.6 * tau):
        Phi = planner.maps(t, np.array([tau]), 4)[0]  # (4 samples, 12, 26)
        for j, frac in enumerate((0.25, 0.5, 0.75, 1.0)):
            s0 = max(t - gait.t_ds, 0.0)
            t1 = gait.t_ds + s0 + (tau - s0) * frac
            assert np.allclose(Phi[j], flow.map(t1, t), atol=1e-10, rtol=1e-12)


def test_a_single_support_of_another_length_matches_integration() -> None:
    """Oracle: the walker's single-support flow with a changed landing time against a
    numerical integration of the model's equations for that timing."""
    gait, _ = DEFAULT.solved()
    tau = 0.37
    eq = gait.model.equations("ss", gait.t_ds, tau)
    R = gait.R.copy()
    R[:8] += np.array([30.0, -12.0, 5.0, 2.0, -40.0, 20.0, -8.0, 3.0])
    Q0 = gait.state(gait.t_ds)

    def rhs(s: float, y: np.ndarray) -> np.ndarray:
        k = np.concatenate([y[:6], R, [1.0]])
        return np.concatenate([y[6:], eq.at(s) @ k])

    sol = solve_ivp(rhs, (0.0, tau), Q0, rtol=1e-12, atol=1e-12, dense_output=True)
    Phi = DEFAULT.solved()[1].planner.maps(gait.t_ds, np.array([tau]), 4)[0]
    y = np.concatenate([Q0, R, [1.0]])
    for j, frac in enumerate((0.25, 0.5, 0.75, 1.0)):
        assert np.allclose(Phi[j] @ y, sol.sol(frac * tau), atol=1e-9)


@pytest.mark.parametrize("t_off", [0.8, 1.3])  # x t_ds: in double / single support
def test_a_push_that_ends_before_the_landing_matches_integration(t_off: float) -> None:
    """Oracle: the planner's states with a push that stops at ``t_off`` (``force_tail``
    subtracted from the maps) against a numerical integration of the model's double- and
    single-support equations with the force switched off there."""
    gait, ctrl = DEFAULT.solved()
    planner = ctrl.planner
    tau, t0, t_off = 0.43, 0.5 * gait.t_ds, t_off * gait.t_ds
    force = np.array([90.0, -140.0])  # [N]
    eqs = {ph: gait.model.equations(ph, gait.t_ds, tau) for ph in ("ds", "ss")}

    def rhs(ph: str, offset: float):
        def f(s: float, y: np.ndarray) -> np.ndarray:
            R = gait.R.copy()
            if s + offset < t_off:
                R[8:10] += force
            return np.concatenate([y[6:], eqs[ph].at(s) @ np.concatenate([y[:6], R, [1.0]])])
        return f

    Q0 = gait.state(t0)
    Q0[[2, 3, 8, 9]] += [0.01, -0.02, 0.05, 0.1]  # the pelvis off the orbit
    tol = {"rtol": 1e-12, "atol": 1e-12}
    ds = solve_ivp(rhs("ds", 0.0), (t0, gait.t_ds), Q0, first_step=1e-4, max_step=0.01,
                   **tol)
    ss = solve_ivp(rhs("ss", gait.t_ds), (0.0, tau), ds.y[:, -1], dense_output=True,
                   max_step=0.01, **tol)
    taus = np.array([tau])
    Phi = planner.maps(t0, taus, 4)
    y0 = np.concatenate([Q0, gait.R, [1.0]])
    y0[20:22] += force
    q = Phi[0] @ y0 - planner.force_tail(t0, taus, 4, (t_off,))[0, 0] @ force
    for j, frac in enumerate((0.25, 0.5, 0.75, 1.0)):
        assert np.allclose(q[j], ss.sol(frac * tau), atol=1e-9)
    # several tails at once (double and single support) are the tails one at a time
    offs = (0.8 * gait.t_ds, 1.3 * gait.t_ds, t_off)
    both = planner.force_tail(t0, taus, 4, offs)
    for i, o in enumerate(offs):
        assert np.allclose(both[i], planner.force_tail(t0, taus, 4, (o,))[0], atol=1e-14)
    # and the push does move the states: not the same as a push to the landing
    assert np.abs((Phi[0] @ y0)[-1] - q[-1]).max() > 1e-3


def test_undisturbed_walking_is_the_gait_orbit() -> None:
    """No push: every stride lasts the gait's time and the state is the closed-form orbit
    (mirrored on left strides) to 1e-12."""
    gait, _ = DEFAULT.solved()
    w = Walker.from_parameters(DEFAULT)
    worst = 0.0
    for _ in range(40 * 36):
        w.advance(1 / 60)
        s = w.snapshot()
        assert s.t_ss == gait.t_ss and s.t_ds == gait.t_ds
        Q = gait.state(min(w.t, gait.t_stride))
        mine = w.q if w.d == 1 else w.q * np.array([1.0, -1.0] * 6)
        rel = mine[0:6] - np.tile(mine[4:6], 3)  # positions from the stance foot
        worst = max(worst, float(np.abs(rel - (Q[0:6] - np.tile(Q[4:6], 3))).max()),
                    float(np.abs(mine[6:] - Q[6:]).max()))
    assert w.stride >= 39
    assert worst < 1e-12


def test_timing_window_is_what_a_person_can_do() -> None:
    lo, hi = timing_window(0.891, 9.81, 0.5)
    assert lo == pytest.approx(0.25) and hi == pytest.approx(0.75)
    lo, hi = timing_window(0.891, 9.81, 0.28)  # a quick gait: the 0.2 s swing bounds it
    assert lo == pytest.approx(0.2) and hi == pytest.approx(0.42)
    small = timing_window(0.891 / 4, 9.81, 0.2)[0]  # a quarter leg swings twice as fast
    assert small == pytest.approx(0.1)


def test_plan_of_an_undisturbed_walker_is_the_orbit() -> None:
    w = Walker.from_parameters(DEFAULT)
    w.advance(0.3)
    plan = w.plan(4)
    T = w.gait.t_stride
    assert np.allclose(plan.times, T * np.arange(1, 5), atol=1e-9)
    assert plan.feet == ("left", "right", "left", "right")
    assert np.allclose(plan.t_ss, w.gait.t_ss)
    steps = np.diff(plan.footholds[:, 0])
    assert np.allclose(steps, w.gait.step_length, atol=1e-9)
    assert np.allclose(np.abs(np.diff(plan.footholds[:, 1])), w.gait.step_width, atol=1e-9)


def test_a_forward_push_is_caught_by_a_quicker_longer_step_the_plan_foretells() -> None:
    w = Walker.from_parameters(DEFAULT)
    T = w.gait.t_stride
    w.advance(2 * T + 0.3 * T)
    nominal = w.plan(1)
    w.push((0.3 * w.model.weight, 0.0), 0.2)
    for _ in range(13):  # at display rate, until the push is over
        w.advance(1 / 60)
    plan = w.plan(3)
    assert plan.times[0] < nominal.times[0] - 0.1  # the swing foot lands sooner
    assert plan.t_ss[0] < w.gait.t_ss
    assert plan.footholds[0, 0] - w.state.stance_foot[0] > w.gait.step_length + 0.1
    assert np.allclose(plan.t_ss[1:], w.gait.t_ss)  # and the rhythm comes back
    # the walk keeps to the plan (it re-plans at its own frames: within a frame or two)
    landed = []
    while len(landed) < 3:
        s = w.stride
        w.advance(1 / 60)
        if w.stride != s:
            landed.append((w.time, w.state.stance_foot))
    for (t, foot), tp, fp in zip(landed, plan.times, plan.footholds, strict=True):
        assert t == pytest.approx(tp, abs=2 / 60)
        assert np.allclose(foot, fp, atol=0.03)


@pytest.mark.parametrize("direction, onset", [("right", 0.6), ("left", 0.0), ("forward", 0.6)])
def test_recovery_keeps_the_limits(direction: str, onset: float) -> None:
    """Landings after a 15 % / 0.5 s push: inside the step limits, timing in the window,
    the feet crossed by at most CROSS foot lengths."""
    gait = DEFAULT.gait()
    lo, hi = timing_window(gait.model.body.h1, gait.model.gravity, gait.t_ss)
    h1, L = gait.model.body.h1, gait.model.body.foot_length
    w = Walker.from_parameters(DEFAULT)
    T = gait.t_stride
    w.advance(2 * T + onset * T)
    u = {"right": (0.0, -1.0), "left": (0.0, 1.0), "forward": (1.0, 0.0)}[direction]
    w.push(0.15 * w.model.weight * np.array(u), 0.5)
    for _ in range(8):
        s, tss = w.stride, w.t_ss
        while w.stride == s and not w.fallen:
            tss = w.t_ss
            w.advance(1 / 60)
        assert not w.fallen, w.fall
        assert lo - 1e-9 <= tss <= hi + 1e-9
        step = (w.q[4:6] - w.q[0:2]) * np.array([1.0, -w.d])  # landed - trailing, own side +
        assert abs(step[0]) <= STEP_LENGTH_LIMIT * h1
        assert abs(step[1]) <= STEP_WIDTH_LIMIT * h1
        assert step[1] >= -CROSS * L - 1e-3


def test_a_push_away_from_the_stance_foot_widens_the_next_step() -> None:
    gait = DEFAULT.gait()
    fall, w = push_trial("left", 0.3, 0.3 * gait.model.weight, 0.2, strides=1)
    assert fall is None
    width = abs(w.q[5] - w.q[1])  # the left foot just landed: the step it took
    assert width > gait.step_width + 0.05


def test_a_planner_variable_without_effect_does_not_stop_the_walker() -> None:
    """Found by the GUI-range property test (``tests/character/test_property.py``): a 1 kg,
    1 m body stepping in place without double support, pushed sideways, re-plans in a
    zero-length frame where a candidate's normal matrix is singular (a variable with no
    effect on its objective and no active limit); the walker goes on with finite states
    instead of raising ``LinAlgError``."""
    from threelp.body import Body

    params = GaitParameters(body=Body.human(1.0, 1.0), speed=0.0,
                            step_frequency=float(np.sqrt(1.7)), ds_fraction=0.0,
                            slope=np.radians(1.0), torso_angle=np.radians(1.0))
    w = Walker.from_parameters(params)
    w.push((0.0, 0.0625 * w.model.weight), 0.4, start=0.1)
    w.advance(0.25)
    w.advance(0.0)
    for _ in range(60):
        w.advance(1 / 60)
        s = w.state
        assert np.isfinite([*s.pelvis, *s.pelvis_velocity, *s.swing_foot, *s.stance_foot]).all()
        if w.fallen:
            break
