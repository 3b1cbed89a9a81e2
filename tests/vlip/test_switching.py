"""Switching ellipse (eqs. 29–31, 41) and support change (eqs. 26–27) of seed 002."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from threelp.errors import ParameterError
from threelp.vlip import SwitchingManifold, lip_flow, lip_periodic_velocities, support_change

Cs = st.floats(0.2, 5.0)
shifts = st.floats(-0.2, 0.2)


@given(Cs, shifts, shifts)
def test_ellipse_passes_through_start_and_end_of_the_periodic_step(C, D_X, D_Y):
    m = SwitchingManifold(C, D_X, D_Y)
    assert m.X0 == pytest.approx(-0.5 + D_X) and m.Yf == pytest.approx(0.5 + D_Y)
    assert m.Xa == pytest.approx(D_X + C * D_Y, abs=1e-15)  # eq. (30) with section IV-D
    assert abs(m.S_a(m.X0, m.Y0)) < 1e-14
    assert abs(m.S_a(m.Xf, m.Yf)) < 1e-14
    assert m.S_a(m.Xa, 0.0) < 0.0  # the centre is inside


@given(Cs)
def test_lip_tangent_at_the_switch_is_dX_equals_minus_C_dY(C):
    """Eq. (41): first-order displacement along the ellipse at (1/2, 1/2)."""
    m = SwitchingManifold(C)
    SX, SY = m.gradient(0.5, 0.5)
    dY = 1e-7
    dX = -SY / SX * dY
    assert dX / dY == pytest.approx(-C, rel=1e-12)
    # and a point displaced that way stays on the ellipse to second order
    assert abs(m.S_a(0.5 + dX, 0.5 + dY)) < 10 * (1 + C) ** 2 * dY ** 2


@given(Cs, st.floats(0.3, 1.2))
def test_lip_periodic_step_stays_inside_the_ellipse(C, T):
    Xd, Yd = lip_periodic_velocities(T, 0.7)
    t = np.linspace(0.0, T, 201)[1:-1]
    X, Y, _, _ = lip_flow(-0.5, 0.5, Xd, Yd, t, 0.7)
    assert np.all(SwitchingManifold(C).S_a(X, Y) < 0.0)


@given(Cs, shifts, shifts, st.floats(0.05, 0.95), st.floats(0.5, 3), st.floats(-2, 2))
def test_invariant_foot_placement_restarts_every_step_at_X0_Y0(C, D_X, D_Y, frac, Xd, Yd):
    """Eqs. (26), (32): X_s = X - X0, Y_s = Y + Y0 on the ellipse give (X+, Y+) = (X0, Y0)."""
    m = SwitchingManifold(C, D_X, D_Y)
    lo, hi = m.Xa - np.sqrt(m.R), m.Xa + np.sqrt(m.R)
    X = lo + frac * (hi - lo)
    Y = m.Y_on(X)
    assert abs(m.S_a(X, Y)) < 1e-12
    Xp, Yp, Xdp, Ydp = support_change(X, Y, Xd, Yd, X - m.X0, Y + m.Y0)
    assert Xp == pytest.approx(m.X0, abs=1e-14) and Yp == pytest.approx(m.Y0, abs=1e-14)
    assert Xdp == Xd and Ydp == -Yd  # eq. (27)


def test_outline_is_on_the_ellipse():
    m = SwitchingManifold(1.3, 0.02, 0.03)
    X, Y = m.outline(50)
    assert np.abs(m.S_a(X, Y)).max() < 1e-14


@pytest.mark.parametrize(("kw", "name"), [({"C": 0.0}, "C"), ({"C": -1.0}, "C"),
                                          ({"C": 1.0, "D_X": 0.6}, "D_X"),
                                          ({"C": 1.0, "D_Y": float("nan")}, "D_Y")])
def test_bad_manifold_parameters_raise_with_the_name_and_range(kw, name):
    with pytest.raises(ParameterError) as e:
        SwitchingManifold.checked(**kw)
    assert e.value.name == name
    assert name in str(e.value) and "valid range" in str(e.value)
