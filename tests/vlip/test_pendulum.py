"""Zero dynamics of the (V)LIP (eqs. 24–25, 35–37) against independent computations."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from threelp.vlip import (
    M_XY,
    HeightConstraint,
    SwitchingManifold,
    angular_momenta,
    lip_flow,
    orbital_energies,
    synchronization_measure,
    velocities,
)
from threelp.vlip.pendulum import cartesian_dynamics, zero_dynamics

g, z0 = 9.81, 0.7
RTOL = dict(rtol=1e-11, atol=1e-13, method="DOP853")


@given(st.floats(-0.5, 0.5), st.floats(0.1, 0.6), st.floats(0.5, 3.0), st.floats(-2.0, 2.0),
       st.floats(0.0, 0.1), st.floats(0.5, 2.5))
def test_M_XY_inverse_and_eq_24_agree(X, Y, Xd, Yd, a, C):
    """sigma = M_XY qdot (eq. 25) is the normalized angular momentum of eq. (24)."""
    c = HeightConstraint(SwitchingManifold(C, 0.01, 0.01), z0, a, -0.05)
    f, fX, fY = c.jet(X, Y)
    sX, sY = M_XY(X, Y, f, fX, fY) @ np.array([Xd, Yd])
    sX24, sY24 = angular_momenta(X, Y, f, Xd, Yd, fX * Xd + fY * Yd)
    assert (sX, sY) == pytest.approx((sX24, sY24), abs=1e-12)
    assert velocities(X, Y, sX, sY, f, fX, fY) == pytest.approx((Xd, Yd), abs=1e-10)
    assert np.linalg.det(M_XY(X, Y, f, fX, fY)) == pytest.approx(f * (f - fX * X - fY * Y))


def test_eq_25_matches_newtons_law_with_the_leg_force_through_the_foot():
    """Integrate eq. (25) (angular momenta) and the Cartesian form (second derivatives of the
    constraint, no angular momenta) from the same state: the same motion."""
    m = SwitchingManifold(1.2, 0.02, 0.015)
    c = HeightConstraint(m, z0, 0.04, -0.1)
    X, Y, Xd, Yd = m.X0, m.Y0, 2.1, -1.6
    f, fX, fY = c.jet(X, Y)
    sX, sY = angular_momenta(X, Y, f, Xd, Yd, fX * Xd + fY * Yd)
    t = np.linspace(0.0, 0.6, 7)
    a = solve_ivp(zero_dynamics, (0, 0.6), [X, Y, sX, sY], args=(c,), t_eval=t, **RTOL)
    b = solve_ivp(cartesian_dynamics, (0, 0.6), [X, Y, Xd, Yd], args=(c,), t_eval=t, **RTOL)
    assert np.abs(a.y[:2] - b.y[:2]).max() < 1e-9
    f, fX, fY = c.jet(b.y[0], b.y[1])
    sX, sY = angular_momenta(b.y[0], b.y[1], f, b.y[2], b.y[3], fX * b.y[2] + fY * b.y[3])
    assert np.abs(a.y[2] - sX).max() < 1e-9 and np.abs(a.y[3] - sY).max() < 1e-9


@given(st.floats(-0.6, 0.6), st.floats(0.1, 0.6), st.floats(0.5, 3.0), st.floats(-2.0, 2.0))
def test_lip_closed_form_matches_solve_ivp(X, Y, Xd, Yd):
    """Eq. (35) in closed form against a numerical integration of the same ODE."""
    w2 = g / z0
    sol = solve_ivp(lambda t, s: [s[2], s[3], w2 * s[0], w2 * s[1]], (0, 0.8), [X, Y, Xd, Yd],
                    t_eval=[0.2, 0.5, 0.8], **RTOL)
    assert np.abs(np.array(lip_flow(X, Y, Xd, Yd, sol.t, z0)) - sol.y).max() < 1e-9


@given(st.floats(-0.6, 0.6), st.floats(0.1, 0.6), st.floats(0.5, 3.0), st.floats(-2.0, 2.0))
def test_lip_conserves_orbital_energies_and_the_synchronization_measure(X, Y, Xd, Yd):
    """Eqs. (36)–(37) along the closed-form flow."""
    t = np.linspace(0, 0.8, 9)
    Xt, Yt, Xdt, Ydt = lip_flow(X, Y, Xd, Yd, t, z0)
    Ex, Ey = orbital_energies(Xt, Yt, Xdt, Ydt, z0)
    L = synchronization_measure(Xt, Yt, Xdt, Ydt, z0)
    scale = 1 + Xd ** 2 + Yd ** 2
    for q in (Ex, Ey, L):
        assert np.ptp(q) < 1e-12 * scale * np.cosh(np.sqrt(g / z0) * 0.8) ** 2


def test_synchronized_motion_has_Ydot_zero_at_X_zero():
    """L = 0 means Ydot = 0 when X = 0 (section IV-C)."""
    Xd = 2.0
    w2 = g / z0
    Yd = w2 * (-0.5) * 0.5 / Xd  # L(-1/2, 1/2) = 0
    assert synchronization_measure(-0.5, 0.5, Xd, Yd, z0) == pytest.approx(0.0, abs=1e-14)
    T = np.arcsinh(0.5 * np.sqrt(w2) / np.sqrt(Xd ** 2 - w2 / 4)) / np.sqrt(w2)  # X(T) = 0
    X, _, _, Ydot = lip_flow(-0.5, 0.5, Xd, Yd, T, z0)
    assert abs(X) < 1e-12 and abs(Ydot) < 1e-12
