"""Phase polynomials alpha, beta, gamma, delta (seed 001 Fig. 5A-D, DESIGN.md)."""

from __future__ import annotations

import itertools

import pytest

from character.timing import alpha, beta, delta, gamma

T_DS, T_SS = 0.12, 0.45
T = T_DS + T_SS


def slope(f, t: float, h: float = 1e-6) -> float:
    return (f(t + h, T_DS, T_SS) - f(t - h, T_DS, T_SS)) / (2 * h)


def test_alpha_values_and_slopes():
    assert alpha(0.0, T_DS, T_SS) == 0.0
    assert alpha(T_DS, T_DS, T_SS) == pytest.approx(-T_DS)
    assert alpha(T, T_DS, T_SS) == pytest.approx(0.0, abs=1e-15)
    assert slope(alpha, 0.05) == pytest.approx(-1.0)  # -t in double support
    assert slope(alpha, T_DS + 1e-5) == pytest.approx(-1.0, abs=1e-3)
    assert slope(alpha, T - 1e-5) == pytest.approx(-1.0, abs=1e-3)


def test_beta_values_and_slopes():
    assert beta(0.0, T_DS, T_SS) == 0.0
    assert beta(T_DS, T_DS, T_SS) == pytest.approx(-2 * T_DS)
    assert beta(T, T_DS, T_SS) == pytest.approx(0.0, abs=1e-15)
    assert slope(beta, 1e-5) == pytest.approx(-1.0, abs=1e-3)
    assert slope(beta, T_DS - 1e-5) == pytest.approx(-2.0, abs=1e-3)
    assert slope(beta, T_DS + 1e-5) == pytest.approx(-2.0, abs=1e-3)
    assert slope(beta, T - 1e-5) == pytest.approx(-1.0, abs=1e-3)


def test_gamma_is_a_smooth_step_in_single_support():
    assert gamma(0.5 * T_DS, T_DS, T_SS) == 0.0
    assert gamma(T_DS + T_SS / 2, T_DS, T_SS) == pytest.approx(0.5)
    assert gamma(T, T_DS, T_SS) == pytest.approx(1.0)
    assert slope(gamma, T_DS + 1e-5) == pytest.approx(0.0, abs=1e-3)
    assert slope(gamma, T - 1e-5) == pytest.approx(0.0, abs=1e-3)


def test_delta_through_its_points():
    assert delta(-1.0) == pytest.approx(-0.2)
    assert delta(0.0) == 0.0
    assert delta(1.0) == pytest.approx(1.0)
    h = 1e-6
    assert (delta(-1 + h) - delta(-1.0)) / h == pytest.approx(0.0, abs=1e-5)
    xs = [i / 50 - 1 for i in range(101)]
    assert all(delta(a) <= delta(b) for a, b in itertools.pairwise(xs))  # monotone
    assert delta(3.0) == delta(1.0)  # clipped


def test_zero_double_support_is_finite():
    for f in (alpha, beta, gamma):
        for t in (0.0, 0.1, 0.3):
            assert f(t, 0.0, 0.3) == f(t, 0.0, 0.3)  # not NaN
