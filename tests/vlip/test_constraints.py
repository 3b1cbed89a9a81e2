"""Height constraint z^d = z0 - a S_a + z_cor (eq. 46, Fig. 8) of seed 002."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from threelp.vlip import HeightConstraint, SwitchingManifold, correction_slope, z_cor


@given(st.floats(-0.2, 0.2), st.floats(-1.0, 1.0))
def test_z_cor_boundary_conditions(D_X, s):
    X0, Xm = -0.5 + D_X, D_X
    z, dz, _ = z_cor(np.array([X0, Xm, Xm + 0.1]), X0, Xm, s)
    assert z[0] == 0.0 and dz[0] == pytest.approx(s, abs=1e-15)
    assert abs(z[1]) < 1e-15 and abs(dz[1]) < 1e-15  # smooth hand-over at mid-step
    assert z[2] == 0.0 and dz[2] == 0.0


@given(st.floats(-0.45, -0.05), st.floats(-1.0, 1.0))  # inside the cubic
def test_z_cor_derivatives_match_finite_differences(X, s):
    e = 1e-6
    z = lambda x: z_cor(x, -0.5, 0.0, s)[0]  # noqa: E731
    _, dz, ddz = z_cor(X, -0.5, 0.0, s)
    assert (z(X + e) - z(X - e)) / (2 * e) == pytest.approx(dz, abs=1e-8)
    assert (z(X + e) - 2 * z(X) + z(X - e)) / e ** 2 == pytest.approx(ddz, abs=2e-4)


@given(st.floats(0.5, 3.0), st.floats(0.0, 0.1), st.floats(-0.05, 0.05),
       st.floats(1.0, 3.0), st.floats(-2.0, -0.5), st.floats(-0.3, 0.3))
def test_correction_makes_the_vertical_velocity_continuous(C, a, D, Xd, Yd, zd):
    m = SwitchingManifold(C, abs(D), abs(D) / 2)
    s = correction_slope(m, a, Xd, Yd, zd)
    c = HeightConstraint(m, 0.7, a, s)
    assert c.zdot(m.X0, m.Y0, Xd, Yd) == pytest.approx(zd, abs=1e-14)
    # the height itself is z0 at both ends of the step
    assert c.z(m.X0, m.Y0) == pytest.approx(0.7, abs=1e-15)
    assert c.z(m.Xf, m.Yf) == pytest.approx(0.7, abs=1e-15)


def test_jet_and_hessian_match_finite_differences():
    m = SwitchingManifold(1.3, 0.02, 0.015)
    c = HeightConstraint(m, 0.7, 0.03, -0.08)
    e = 1e-5
    for X, Y in [(-0.3, 0.35), (0.2, 0.3), (0.45, 0.48)]:
        _, fX, fY = c.jet(X, Y)
        assert (c.z(X + e, Y) - c.z(X - e, Y)) / (2 * e) == pytest.approx(fX, abs=1e-9)
        assert (c.z(X, Y + e) - c.z(X, Y - e)) / (2 * e) == pytest.approx(fY, abs=1e-9)
        fXX, fXY, fYY = c.hessian(X, Y)
        assert (c.jet(X + e, Y)[1] - c.jet(X - e, Y)[1]) / (2 * e) == pytest.approx(fXX, abs=1e-7)
        assert (c.jet(X + e, Y)[2] - c.jet(X - e, Y)[2]) / (2 * e) == pytest.approx(fXY, abs=1e-7)
        assert (c.jet(X, Y + e)[2] - c.jet(X, Y - e)[2]) / (2 * e) == pytest.approx(fYY, abs=1e-7)


def test_positive_a_raises_the_cm_inside_and_lowers_it_at_the_switch():
    """Fig. 7: S_a < 0 inside, so a > 0 lifts the CoM mid-step and the vertical velocity at
    the switch (moving outwards across the ellipse) is downward."""
    m = SwitchingManifold(1.1)
    c = HeightConstraint(m, 0.7, 0.02)
    assert c.z(0.0, 0.3) > 0.7
    assert c.zdot(0.5, 0.5, 2.2, 1.6) < 0.0
