"""The swing hip's knot (issue 14): a second hip ramp from single-support time ``s_k`` on,
in closed form, against a numerical integration of the model's equations with the bent
torque; and the plans that use it."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from threelp import GaitParameters
from threelp.swing_knot import Knot, knot_times

DEFAULT = GaitParameters()
DU = np.array([30.0, -12.0, 5.0, 2.0, -40.0, 20.0, -8.0, 3.0])  # a correction [N m]
W = np.array([25.0, -60.0])  # the knot's ramp [N m over tau]


def _integrate(t0: float, tau: float, sk: float, Q0: np.ndarray) -> object:
    """The state from stride time ``t0`` (through double support first) to the landing
    after ``tau`` of single support, the hip torque bent at ``sk``: ``max(0, s - sk) / tau
    W`` added to the hip's constant input at every instant (an input column the phase
    equations never scale in time), integrated in pieces at the phase switch and knot."""
    gait, _ = DEFAULT.solved()
    R = gait.R.copy()
    R[:8] += DU
    y = Q0
    if t0 < gait.t_ds:
        ds = gait.model.equations("ds", gait.t_ds, tau)
        sol = solve_ivp(lambda t, x: np.concatenate([x[6:], ds.at(t) @ np.concatenate(
            [x[:6], R, [1.0]])]), (t0, gait.t_ds), y, rtol=1e-12, atol=1e-12)
        y = sol.y[:, -1]
    ss = gait.model.equations("ss", gait.t_ds, tau)

    def rhs(s: float, x: np.ndarray) -> np.ndarray:
        Rs = R.copy()
        Rs[0:2] += max(0.0, s - sk) / tau * W
        return np.concatenate([x[6:], ss.at(s) @ np.concatenate([x[:6], Rs, [1.0]])])

    s0 = max(t0 - gait.t_ds, 0.0)
    first = solve_ivp(rhs, (s0, sk), y, rtol=1e-12, atol=1e-12, dense_output=True)
    second = solve_ivp(rhs, (sk, tau), first.y[:, -1], rtol=1e-12, atol=1e-12,
                       dense_output=True)
    return lambda s: first.sol(s) if s <= sk else second.sol(s)


@pytest.mark.parametrize("start", [0.4, 1.2])  # share of t_ds: from double / single support
def test_knot_maps_match_integration_of_the_bent_torque(start: float) -> None:
    gait, ctrl = DEFAULT.solved()
    tau, samples = 0.43, 8
    t0 = start * gait.t_ds
    s0 = max(t0 - gait.t_ds, 0.0)
    sk = s0 + 0.45 * (tau - s0)
    Q0 = gait.state(t0)
    Phi, Pw = ctrl.planner.knot_maps(t0, np.array([tau]), samples, np.array([sk]))
    y = np.concatenate([Q0, gait.R + np.concatenate([DU, np.zeros(5)]), [1.0]])
    sol = _integrate(t0, tau, sk, Q0)
    after = 0
    for j in range(samples):
        s = s0 + (tau - s0) * (j + 1) / samples
        after += s > sk
        np.testing.assert_allclose(Phi[0, j] @ y + Pw[0, j] @ W, sol(s), atol=1e-9)
    assert 0 < after < samples  # samples on both sides of the knot


def test_without_a_knot_the_knot_maps_are_the_maps() -> None:
    gait, ctrl = DEFAULT.solved()
    taus = np.array([0.3, 0.5])
    t0 = gait.t_ds + 0.05
    Phi, Pw = ctrl.planner.knot_maps(t0, taus, 6, np.array([np.nan, np.nan]))
    assert np.array_equal(Phi, ctrl.planner.maps(t0, taus, 6)) and not Pw.any()


def test_the_correction_after_the_knot_continues_the_torque() -> None:
    """``Knot.after``: the constant and ramp from the knot on give the hinge torque
    ``U + (s / tau) V + max(0, s - s_k) / tau W`` at every time after it, and the same
    torque as before at the knot (no jump)."""
    tau, knot = 0.45, Knot(0.2, W)
    after = knot.after(DU, tau)
    for s in np.linspace(0.0, tau, 19):
        hinge = DU[0:2] + s / tau * DU[4:6] + max(0.0, s - knot.s) / tau * W
        if s >= knot.s:
            np.testing.assert_allclose(after[0:2] + s / tau * after[4:6], hinge, atol=1e-12)
    np.testing.assert_array_equal(after[[2, 3, 6, 7]], DU[[2, 3, 6, 7]])  # the ankle stays


def test_knots_come_before_the_late_point() -> None:
    """A re-plan that finds the swing late holds the hip (threelp.stepping): every knot is
    past the re-plan by at least MIN_KNOT and before ``tau - r_min`` and ``0.9 tau``."""
    from threelp.swing_knot import MIN_KNOT
    taus = np.linspace(0.2, 0.75, 12)
    for s0 in (0.0, 0.1, 0.3):
        sk = knot_times(s0, taus, 0.1)
        ok = np.isfinite(sk)
        assert np.all(sk[ok] >= s0 + MIN_KNOT - 1e-12)
        assert np.all(sk[ok] <= np.minimum(taus[ok] - 0.1, 0.9 * taus[ok]) + 1e-12)
        assert not np.any(ok & (taus - 0.1 < s0 + MIN_KNOT))


def test_capture_stepping_bends_the_hip_and_time_projection_does_not() -> None:
    """Pushed toward the stance foot, the capture plan (landing time free) has a knot
    between now and the landing; the time projection (``search=False``) never."""
    gait, ctrl = DEFAULT.solved()
    t = gait.t_ds + 0.05
    Q = gait.state(t).copy()
    Q[9] -= 0.5  # pelvis moving 0.5 m/s toward the stance side
    plan = ctrl.plan(Q, t)
    assert plan.knot is not None
    assert t - gait.t_ds < plan.knot.s < plan.tau
    assert ctrl.plan(Q, t, search=False).knot is None
