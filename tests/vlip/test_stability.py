"""Stability maps over (C, T) and (C, a) (Figs. 6, 10, 11): values, progress, cancellation."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from threelp.errors import ParameterError
from threelp.vlip import (
    lambda_L,
    periodic_orbit,
    return_map_eigenvalues,
    stability_map,
    synchronization_interval,
)
from threelp.vlip.stability import NOT_COMPUTED

z0 = 0.7


def test_lip_map_is_max_of_one_and_abs_lambda_L():
    """Fig. 6 (a = 0): delta = max(1, |lambda_L|) from the numerical Jacobians."""
    C, T = np.linspace(0.9, 2.5, 7), np.linspace(0.4, 1.0, 5)
    m = stability_map(C, T=T, a=0.0, z0=z0)
    assert m.complete and m.exists.all()
    ref = np.maximum(1.0, np.abs(lambda_L(C[None, :], T[:, None], z0)))
    assert np.abs(m.delta - ref).max() < 1e-6


def test_batched_map_equals_single_orbit_analysis():
    C, a = np.array([1.0, 1.1, 1.6]), np.array([0.0, 0.01, 0.03])
    m = stability_map(C, T=0.7, a=a, z0=z0)
    for i, ai in enumerate(a):
        for j, Cj in enumerate(C):
            o = periodic_orbit(Cj, 0.7, ai, z0)
            r = return_map_eigenvalues(o)
            assert m.delta[i, j] == pytest.approx(r.spectral_radius, abs=1e-9)
            assert m.D_X[i, j] == pytest.approx(o.D_X, abs=1e-9)


def test_fig10_oscillations_stabilize_near_the_lip_synchronization_interval():
    """Fig. 10 (T = 0.7): for C well inside the interval of eq. (45) delta decreases with a and
    drops below 1; below C = 1 and above (Xdot0/Ydot0)^2 the orbits stay unstable at
    a <= 0.05 (the stable range of C stays close to the LIP's, as the paper observes)."""
    C = np.array([0.9, 1.1, 1.3, 1.5, 2.0, 2.5])
    a = np.linspace(0.0, 0.05, 6)
    m = stability_map(C, T=0.7, a=a, z0=z0)
    lo, hi = synchronization_interval(0.7, z0)
    assert lo < 1.1 and 1.5 < hi < 2.0
    inside = (C > 1.05) & (C < 1.55)
    assert np.all(np.diff(m.delta[:, inside], axis=0) < 0)
    assert np.all(m.delta[1:, inside] < 1)
    assert m.delta[0, inside] == pytest.approx(np.ones(3), abs=1e-6)
    assert np.all(m.delta[:, ~inside] > 1)


def test_progress_is_reported_and_the_callback_can_cancel():
    C, T = np.linspace(1.0, 2.0, 4), np.linspace(0.5, 0.9, 5)
    calls = []
    m = stability_map(C, T=T, a=0.02, z0=z0, progress=lambda d, n: calls.append((d, n)))
    assert calls == [(4 * (i + 1), 20) for i in range(5)] and m.complete

    def stop_after_two(done, total):
        return done < 8

    m = stability_map(C, T=T, a=0.02, z0=z0, progress=stop_after_two)
    assert not m.complete
    assert m.exists[:2].all() and (m.status[2:] == NOT_COMPUTED).all()
    assert np.isnan(m.delta[2:]).all() and "cancelled" in m.reason(3, 0)


def test_event_cancels():
    ev = threading.Event()
    ev.set()
    m = stability_map([1.1, 1.2], T=[0.6, 0.7], a=0.02, z0=z0, cancel=ev)
    assert not m.complete and (m.status == NOT_COMPUTED).all()


def test_missing_orbits_are_marked_with_a_reason():
    m = stability_map([1.1], T=[0.4, 0.1], a=0.1, z0=z0)
    assert m.exists[0, 0] and not m.exists[1, 0]
    assert np.isnan(m.delta[1, 0]) and np.isnan(m.eigenvalues[1, 0]).all()
    assert "support-foot shift" in m.reason(1, 0)
    assert m.reason(0, 0) == "ok"


def test_lip_bounds_and_argument_checks():
    m = stability_map([1.1, 1.5], T=[0.5, 0.7], a=0.0, z0=z0)
    T, lo, hi = m.lip_bounds()
    assert np.all(lo == 1.0) and hi == pytest.approx(synchronization_interval(T, z0)[1])
    with pytest.raises(ParameterError):
        stability_map([1.1], T=[0.5, 0.7], a=[0.0, 0.01])
    with pytest.raises(ParameterError):
        stability_map([1.1], T=0.7, a=0.01)
    with pytest.raises(ParameterError) as e:
        stability_map([-1.0, 1.1], T=0.7, a=[0.0, 0.01])
    assert e.value.name == "C"
