"""Symmetry matrices, singular values and the pseudo-passive (relaxed) stride time."""

from __future__ import annotations

import numpy as np
import pytest

from threelp import Body, GaitError, Model, relaxed_stride_time, singular_values
from threelp.symmetry import M, O, T


def _nullity(sv: np.ndarray, ncols: int, tol: float = 1e-9) -> int:
    return ncols - int(np.sum(sv > tol * sv[0]))


def test_relaxed_stride_time_oracle(adult: Model) -> None:
    assert relaxed_stride_time(adult, 0.3) == pytest.approx(0.8638, abs=1e-3)


def test_relaxed_time_at_short_double_support_is_what_the_equations_give(adult: Model) -> None:
    # seed 000 prints t_ss = 0.6028 at t_ds = 0.1; Table 2 gives 0.5782 (DESIGN.md)
    assert relaxed_stride_time(adult, 0.1) - 0.1 == pytest.approx(0.5782, abs=1e-4)


def test_null_space_dimensions(adult: Model) -> None:
    t_relax = relaxed_stride_time(adult, 0.3)
    times = [0.5, 0.7, 0.8, t_relax, 0.95, 1.1]
    passive = singular_values(adult, 0.3, times, "passive")
    active = singular_values(adult, 0.3, times, "active")
    for t, sp, sa in zip(times, passive, active, strict=True):
        assert _nullity(sp, 11) == (2 if t == t_relax else 1)
        assert _nullity(sa, 19) == 7


def test_matrices_shapes_and_design_item_8() -> None:
    Q = np.arange(12.0)
    MQ = M @ Q
    np.testing.assert_array_equal(MQ[:4], [2 - 0, 3 - 1, 2 - 4, 3 - 5])
    np.testing.assert_array_equal(MQ[4:10], Q[6:])
    np.testing.assert_array_equal(MQ[10:], Q[6:8])
    np.testing.assert_array_equal(np.diag(O), [1, -1, 1, -1, 0, 0, 1, -1, 0, 0, 1, 1])
    TQ = T @ Q
    np.testing.assert_array_equal(TQ[:6], [4, 5, 2, 3, 0, 1])
    np.testing.assert_array_equal(TQ[6:], Q[6:])  # T swaps positions only


def test_kid_and_human_have_relaxed_gaits() -> None:
    for body in (Body.ijrr_kid(), Body.human(70, 1.7), Body.human(20, 0.8)):
        model = Model(body)
        t = relaxed_stride_time(model, 0.1)
        sv = singular_values(model, 0.1, [t], "passive")[0]
        assert _nullity(sv, 11) == 2


def test_no_relaxed_time_below_limit_raises(adult: Model) -> None:
    with pytest.raises(GaitError, match="no pseudo-passive gait"):
        relaxed_stride_time(adult, 0.3, t_max=0.2)
