"""Smooth maximum (eq. 31) and the vertical-line / ellipsoid intersection (eqs. 27-28)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from character.pelvis import line_height, smooth_max


@given(st.floats(-1, 1), st.floats(-1, 1))
def test_smooth_max_is_never_below_the_max(a, b):
    m = smooth_max(a, b)
    assert m >= max(a, b) - 1e-15
    assert m == pytest.approx(smooth_max(b, a))


def test_smooth_max_cases():
    assert smooth_max(3.0, 4.0) == pytest.approx(5.0)
    assert smooth_max(2.0, -1.0) == 2.0
    assert smooth_max(-1.0, 2.0) == 2.0
    assert smooth_max(-3.0, -4.0) == pytest.approx(-2.0)
    # continuous across the quadrant borders
    for a in (-0.3, 0.0, 0.4):
        assert smooth_max(a, 1e-12) == pytest.approx(smooth_max(a, -1e-12), abs=1e-9)


def test_line_height_on_flat_ground_is_the_sphere():
    z = line_height(0.3, 0.1, 0.9, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0)
    assert z == pytest.approx(math.sqrt(1 - 0.3**2 - 0.1**2))


@given(st.floats(-0.4, 0.4), st.floats(-0.15, 0.15), st.floats(-0.35, 0.35),
       st.floats(-0.1, 0.1))
def test_line_height_meets_line_and_ellipsoid(X, Y, phi, D):
    Z, l, cz = 0.9 * math.cos(phi), 0.9, 0.07
    t = math.tan(phi)
    z = line_height(X, Y, Z, t, 2 * D, cz, l + 2 * D, l, l + D)
    x = X + t * (z - Z)  # on the vertical line (eq. 27)
    val = ((x - 2 * D) / (l + 2 * D)) ** 2 + (Y / l) ** 2 + ((z - cz) / (l + D)) ** 2
    assert val == pytest.approx(1.0, abs=1e-9)
    assert z > cz  # the upper root


def test_line_height_never_nan():
    for X in (-5.0, 0.0, 5.0):
        for Y in (-3.0, 0.0, 3.0):
            z = line_height(X, Y, 0.9, 0.3, 0.0, 0.0, 0.9, 0.9, 0.9)
            assert np.isfinite(z)
