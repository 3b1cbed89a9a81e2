"""The batched single-support integrator against solve_ivp with event detection."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from threelp.vlip import (
    HeightConstraint,
    SwitchingManifold,
    integrate_stance,
    lip_periodic_velocities,
)
from threelp.vlip.pendulum import cartesian_dynamics

z0 = 0.7


def reference_step(m, a, Xd, Yd, zd):
    """Time integration of Newton's law (the Cartesian form) to the switch with solve_ivp."""
    slope = integrate_stance(m, z0, a, Xd, Yd, zd).slope[0]
    c = HeightConstraint(m, z0, a, slope)

    def switch(t, y, c):
        return m.S_a(y[0], y[1]) if y[0] > m.X_mid else -1.0

    switch.terminal, switch.direction = True, 1
    sol = solve_ivp(cartesian_dynamics, (0, 5), [m.X0, m.Y0, Xd, Yd], args=(c,),
                    events=switch, method="DOP853", rtol=1e-12, atol=1e-13)
    (t,), (y,) = sol.t_events[0], sol.y_events[0]
    return np.r_[t, y]


CASES = [  # (C, D_X, D_Y, a, Xdot+, Ydot+, zdot+)
    (1.1, 0.0, 0.0, 0.0, *lip_periodic_velocities(0.7, z0), 0.0),
    (1.1, 0.015, 0.011, 0.02, 2.18, -1.63, -0.08),
    (1.8, 0.03, 0.02, 0.05, 2.3, -1.5, -0.05),
    (0.95, 0.0, 0.0, 0.0, 2.4, -1.45, 0.0),
    (2.4, 0.01, 0.02, 0.01, 2.0, -1.7, 0.02),
]


@pytest.mark.parametrize("case", CASES)
def test_switch_state_matches_solve_ivp(case):
    C, D_X, D_Y, a, Xd, Yd, zd = case
    m = SwitchingManifold(C, D_X, D_Y)
    r = integrate_stance(m, z0, a, Xd, Yd, zd)
    assert r.ok[0]
    got = np.r_[r.t, r.X, r.Y, r.Xdot, r.Ydot]
    assert np.abs(got - reference_step(m, a, Xd, Yd, zd)).max() < 1e-9
    assert abs(m.S_a(r.X, r.Y)[0]) < 1e-13  # on the section


def test_batch_equals_single_trajectories():
    Ms = SwitchingManifold(np.array([c[0] for c in CASES]), np.array([c[1] for c in CASES]),
                           np.array([c[2] for c in CASES]))
    cols = np.array([c[3:] for c in CASES]).T
    b = integrate_stance(Ms, z0, cols[0], cols[1], cols[2], cols[3])
    for k, (C, D_X, D_Y, a, Xd, Yd, zd) in enumerate(CASES):
        s = integrate_stance(SwitchingManifold(C, D_X, D_Y), z0, a, Xd, Yd, zd)
        for name in ("t", "X", "Y", "Xdot", "Ydot", "zdot", "sigma_X", "sigma_Y"):
            assert getattr(b, name)[k] == pytest.approx(getattr(s, name)[0], abs=1e-13)


def test_eighth_order_convergence():
    """The fixed-step DOP853 formula converges with order 8 (errors shrink ~2^8 per halving)."""
    m = SwitchingManifold(1.1, 0.015, 0.011)
    ref = integrate_stance(m, z0, 0.02, 2.18, -1.63, -0.08, steps=48)
    errs = []
    for n in (2, 3, 4):
        r = integrate_stance(m, z0, 0.02, 2.18, -1.63, -0.08, steps=n)
        errs.append(abs(r.Xdot[0] - ref.Xdot[0]) + abs(r.t[0] - ref.t[0]))
    orders = np.log(np.array(errs[:-1]) / np.array(errs[1:])) / np.log(np.array([3 / 2, 4 / 3]))
    assert np.all(orders > 6.5), orders


def test_fixed_end_reaches_Xf_exactly():
    m = SwitchingManifold(1.1)
    Xd, Yd = lip_periodic_velocities(0.7, z0)
    r = integrate_stance(m, z0, 0.0, Xd, Yd, 0.0, end="fixed")
    assert r.X[0] == 0.5 and r.Y[0] == pytest.approx(0.5, abs=1e-12)
    assert r.t[0] == pytest.approx(0.7, abs=1e-12)


def test_failures_are_reported_not_returned_as_numbers():
    m = SwitchingManifold(1.1)
    r = integrate_stance(m, z0, 0.0, np.array([0.3, 2.3]), np.array([-1.5, -1.5]), 0.0)
    assert r.status[0] == 1 and r.status[1] == 0  # too slow: falls back
    assert np.isnan(r.Xdot[0]) and np.isfinite(r.Xdot[1])
    with pytest.raises(ValueError, match="keep_nodes"):
        integrate_stance(m, z0, 0.0, np.array([2.3, 2.3]), -1.5, 0.0, keep_nodes=True)
    with pytest.raises(ValueError, match="end"):
        integrate_stance(m, z0, 0.0, 2.3, -1.5, 0.0, end="bogus")
