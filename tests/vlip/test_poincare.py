"""Poincaré return map on S ∩ Z: eigenvalues vs eqs. (40)–(45) and Fig. 9(a)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from threelp.errors import ParameterError
from threelp.vlip import (
    lambda_L,
    lip_periodic_velocities,
    periodic_orbit,
    return_map,
    return_map_eigenvalues,
    simulate,
    synchronization_interval,
)

z0 = 0.7


def lip_spectrum(C, T):
    return np.sort_complex(np.array([0.0, 1.0, lambda_L(C, T, z0)], complex))


@pytest.mark.parametrize("T", np.linspace(0.4, 1.0, 7))
def test_lip_eigenvalues_are_0_1_and_lambda_L(T):
    """Section IV-E: for a = 0 the numerical eigenvalues are {0, 1, lambda_L} (eq. 42),
    to 1e-6 over C in [0.9, 2.5] and T in [0.4, 1.0]."""
    for C in np.linspace(0.9, 2.5, 9):
        r = return_map_eigenvalues(periodic_orbit(C, T, 0.0, z0))
        err = np.abs(np.sort_complex(r.eigenvalues) - lip_spectrum(C, T)).max()
        assert err < 1e-6, (C, T, r.eigenvalues, lambda_L(C, T, z0))


def test_lip_jacobian_does_not_depend_on_the_pre_impact_position():
    """The structural zero of eq. (40): (X0, Y0)-invariance forgets X- for a = 0."""
    J = return_map_eigenvalues(periodic_orbit(1.3, 0.7, 0.0, z0)).jacobian
    assert np.abs(J[:, 0]).max() < 1e-9
    J = return_map_eigenvalues(periodic_orbit(1.3, 0.7, 0.02, z0)).jacobian
    assert np.abs(J[:, 0]).max() > 1e-3  # not for a > 0 (zdot- depends on X-)


def test_lambda_L_equals_the_step_to_step_ratio_of_L_in_simulation():
    """Eq. (42) against the hybrid simulation: L_1/L_0 -> lambda_L linearly in the size of the
    perturbation (the nonlinear remainder is O(perturbation))."""
    for C, T in [(1.2, 0.6), (1.45, 0.6), (2.0, 0.8), (0.95, 0.6)]:
        o, lam = periodic_orbit(C, T, 0.0, z0), lambda_L(C, T, z0)
        err = []
        for d in (1e-6, 1e-7):
            sim = simulate(o, (d, -2 * d), steps=2)
            err.append(abs(sim.L[1] / sim.L[0] - lam) / abs(lam))
        assert err[1] < 3e-5 and 5 < err[0] / err[1] < 20, (C, T, err)


@given(st.floats(0.05, 5.0), st.floats(0.2, 1.5))
def test_abs_lambda_L_below_one_exactly_on_the_interval_of_eq_45(C, T):
    lo, hi = synchronization_interval(T, z0)
    assume(min(abs(C - lo), abs(C - hi)) > 1e-9)
    assert (abs(lambda_L(C, T, z0)) < 1) == (lo < C < hi)


@pytest.mark.parametrize("T", [0.4, 0.7, 1.0])
def test_lambda_L_special_values(T):
    """Eq. (43): one-step synchronization at C = -Xdot0/Ydot0; |lambda_L| = 1 at the ends of
    the interval of eq. (45)."""
    Xd, Yd = lip_periodic_velocities(T, z0)
    assert abs(lambda_L(-Xd / Yd, T, z0)) < 1e-14
    assert lambda_L(1.0, T, z0) == pytest.approx(-1.0, abs=1e-14)
    assert lambda_L((Xd / Yd) ** 2, T, z0) == pytest.approx(1.0, abs=1e-13)


def test_fig9a_eigenvalues_shrink_with_the_oscillation_amplitude():
    """Fig. 9(a): C = 1.1, T = 0.7, z0 = 0.7: the largest magnitude is 1 at a = 0 and decreases
    with a, below 1 for a >= 0.01; the two non-null eigenvalues both shrink."""
    a_values = [0.0, 0.0025, 0.005, 0.01, 0.02, 0.03, 0.04, 0.05]
    mags = np.array([np.abs(return_map_eigenvalues(periodic_orbit(1.1, 0.7, a, z0)).eigenvalues)
                     for a in a_values])
    assert mags[0, 0] == pytest.approx(1.0, abs=1e-6)
    assert mags[0, 1] == pytest.approx(abs(lambda_L(1.1, 0.7, z0)), abs=1e-6)
    assert np.all(np.diff(mags[:, 0]) < 0) and np.all(np.diff(mags[:, 1]) < 0)
    assert np.all(mags[np.array(a_values) >= 0.01, 0] < 1.0)
    assert np.all(mags[:, 2] < 1e-2)  # the third stays close to the structural zero


def test_central_difference_step_size_study():
    """Eigenvalues are flat over a wide range of steps: 5-point stencil from 1e-6 to 1e-3,
    3-point from 1e-6 to 1e-5; the 3-point error shrinks like h^2 above that, roundoff grows
    like 1/h below."""
    for o in (periodic_orbit(1.1, 0.7, 0.0, z0), periodic_orbit(1.1, 0.7, 0.02, z0)):
        ref = return_map_eigenvalues(o, step=1e-4, order=4).eigenvalues
        for step in (1e-6, 1e-5, 1e-4, 1e-3):
            ev = return_map_eigenvalues(o, step=step, order=4).eigenvalues
            assert np.abs(ev - ref).max() < 1e-7, step
        for step in (1e-6, 1e-5):
            ev = return_map_eigenvalues(o, step=step, order=2).eigenvalues
            assert np.abs(ev - ref).max() < 1e-7, step
        e3 = np.abs(return_map_eigenvalues(o, step=1e-3, order=2).eigenvalues - ref).max()
        e4 = np.abs(return_map_eigenvalues(o, step=1e-4, order=2).eigenvalues - ref).max()
        assert 50 < e3 / e4 < 200  # truncation ~ h^2
        e9 = np.abs(return_map_eigenvalues(o, step=1e-9, order=2).eigenvalues - ref).max()
        assert e9 > 1e-7  # and too small a step is worse (roundoff / integration noise)


def test_fixed_point_and_return_map():
    o = periodic_orbit(1.3, 0.8, 0.03, z0)
    r = return_map_eigenvalues(o)
    assert r.defect < 1e-10
    assert np.abs(return_map(o, o.fixed_point) - o.fixed_point).max() < 1e-10
    batch = return_map(o, o.fixed_point[:, None] + np.array([[0, 1e-3], [0, 0], [0, 0]]))
    assert batch.shape == (3, 2) and np.abs(batch[:, 0] - o.fixed_point).max() < 1e-10
    assert r.spectral_radius == pytest.approx(np.abs(r.eigenvalues[0]))
    assert r.stable == (r.spectral_radius < 1)


def test_bad_step_raises():
    with pytest.raises(ParameterError):
        return_map_eigenvalues(periodic_orbit(1.1, 0.7), step=0.0)
    with pytest.raises(ValueError, match="order"):
        return_map_eigenvalues(periodic_orbit(1.1, 0.7), order=3)
