"""Periodic orbits of the (V)LIP: section IV-C closed form, section IV-D boundary-value problem."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from threelp.errors import GaitError, ParameterError
from threelp.vlip import PeriodicOrbit, lip_periodic_velocities, periodic_orbit
from threelp.vlip.pendulum import cartesian_dynamics

g, z0 = 9.81, 0.7
RTOL = dict(rtol=1e-11, atol=1e-13, method="DOP853")


def test_fig5_periodic_lip_velocities():
    """Fig. 5: z0 = 0.7 m, T = 0.6 s -> (Xdot0, Ydot0) = (2.3147, -1.5136) 1/s (4 decimals)."""
    o = periodic_orbit(1.2, 0.6, 0.0, 0.7)
    assert o.Xdot0 == pytest.approx(2.3147, abs=5e-5)
    assert o.Ydot0 == pytest.approx(-1.5136, abs=5e-5)


def test_fig5_limit_motions_are_periodic_lip_orbits():
    """The motions Fig. 5 converges to (C = 1.2: 2.3265, -1.5059; C = 1.45: 2.2639, -1.5476)
    are periodic LIP orbits of other durations: the closed form reproduces their Ydot0."""
    w = np.sqrt(g / z0)
    for Xd, Yd in [(2.3265, -1.5059), (2.2639, -1.5476), (2.3147, -1.5136)]:
        T = 2 / w * np.arctanh(w / (2 * Xd))  # invert Xdot0 = (w/2) coth(w T/2)
        assert lip_periodic_velocities(T, z0)[1] == pytest.approx(Yd, abs=1e-4)


@pytest.mark.parametrize("T", [0.4, 0.6, 0.8, 1.0])
def test_lip_closed_form_is_periodic_under_solve_ivp(T):
    Xd, Yd = lip_periodic_velocities(T, z0)
    w2 = g / z0
    sol = solve_ivp(lambda t, s: [s[2], s[3], w2 * s[0], w2 * s[1]], (0, T),
                    [-0.5, 0.5, Xd, Yd], **RTOL)
    assert np.abs(sol.y[:, -1] - [0.5, 0.5, Xd, -Yd]).max() < 1e-9


@pytest.mark.parametrize("C", [0.9, 1.3, 2.5])
@pytest.mark.parametrize("T", [0.4, 0.7, 1.0])
def test_shooting_solver_reproduces_the_lip_closed_form(C, T):
    exact = periodic_orbit(C, T, 0.0, z0)
    num = periodic_orbit(C, T, 0.0, z0, solver="shooting")
    assert exact.method == "closed form" and num.method == "shooting"
    assert abs(num.D_X) < 1e-10 and abs(num.D_Y) < 1e-10
    assert num.Xdot0 == pytest.approx(exact.Xdot0, abs=1e-10)
    assert num.Ydot0 == pytest.approx(exact.Ydot0, abs=1e-10)


@pytest.mark.parametrize(("C", "T", "a"), [(1.1, 0.7, 0.02), (1.5, 0.5, 0.05), (2.0, 0.9, 0.01)])
def test_vlip_orbit_is_periodic_under_an_independent_integration(C, T, a):
    """Newton's law in time (solve_ivp with event detection) from the orbit's initial state
    returns to (Xf, Yf) after T with the mirrored velocity."""
    o = periodic_orbit(C, T, a, z0)
    m, c = o.manifold, o.constraint

    def switch(t, y, c):
        return m.S_a(y[0], y[1]) if y[0] > m.X_mid else -1.0

    switch.terminal, switch.direction = True, 1
    sol = solve_ivp(cartesian_dynamics, (0, 3), [o.X0, o.Y0, o.Xdot0, o.Ydot0], args=(c,),
                    events=switch, **RTOL)
    (t,), (y,) = sol.t_events[0], sol.y_events[0]
    assert t == pytest.approx(T, abs=1e-9)
    assert np.abs(y - [o.Xf, o.Yf, o.Xdot0, -o.Ydot0]).max() < 1e-9
    # the vertical velocity is continuous across the support change (z_cor, Fig. 8)
    assert c.zdot(o.Xf, o.Yf, o.Xdot0, -o.Ydot0) == pytest.approx(o.zdot_switch, abs=1e-14)
    assert c.zdot(o.X0, o.Y0, o.Xdot0, o.Ydot0) == pytest.approx(o.zdot_switch, abs=1e-14)
    assert o.check() < 1e-10


def test_fig9b_support_shift_grows_with_a_and_the_cm_moves_down_at_the_switch():
    """Fig. 9(b), section IV-D: D_X, D_Y >= 0 increase with a; Fig. 7: zdot < 0 at the switch."""
    orbits = [periodic_orbit(1.1, 0.7, a, z0) for a in (0.0, 0.01, 0.02, 0.03, 0.05)]
    DX = np.array([o.D_X for o in orbits])
    DY = np.array([o.D_Y for o in orbits])
    assert DX[0] == 0.0 and DY[0] == 0.0
    assert np.all(np.diff(DX) > 0) and np.all(np.diff(DY) > 0)
    assert all(o.zdot_switch < 0 for o in orbits[1:])


def test_large_amplitude_is_reached_by_continuation():
    o = periodic_orbit(1.1, 0.7, 0.3, z0)
    assert o.residual < 1e-10 and o.check() < 1e-9


def test_orbit_is_a_frozen_result():
    o = periodic_orbit(1.1, 0.7, 0.02, z0)
    assert isinstance(o, PeriodicOrbit)
    with pytest.raises(AttributeError):
        o.C = 2.0  # type: ignore[misc]


@pytest.mark.parametrize(("args", "name"), [
    ((0.0, 0.7, 0.0, 0.7), "C"), ((1.1, -0.7, 0.0, 0.7), "T"), ((1.1, 0.7, 0.0, 0.0), "z0"),
    ((1.1, 0.7, 0.5, 0.7), "a"), ((float("nan"), 0.7, 0.0, 0.7), "C"),
])
def test_bad_parameters_raise_with_name_and_range(args, name):
    with pytest.raises(ParameterError) as e:
        periodic_orbit(*args)
    assert e.value.name == name and "valid range" in str(e.value)


def test_long_steps_are_reached_by_continuation_in_T():
    """At T = 2 s the 3D LIP barely crosses mid-step, so it is no initial guess for a = 0.05;
    the orbit exists (very unstable) and is found by continuation from T = 0.8 s."""
    o = periodic_orbit(1.1, 2.0, 0.05, z0)
    assert o.check() < 1e-9 and o.D_X > 0


def test_missing_orbit_raises_gait_error_with_the_reason():
    with pytest.raises(GaitError, match="support-foot shift") as e:
        periodic_orbit(1.1, 0.1, 0.1, z0)  # the CoM would have to start ahead of the foot
    assert e.value.parameter == "a"
