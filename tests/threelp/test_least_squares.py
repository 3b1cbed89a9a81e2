"""``threelp.least_squares.solve_or_lstsq``: the planners' solve with its fallback."""

from __future__ import annotations

import numpy as np

from threelp.least_squares import solve_or_lstsq


def test_a_regular_system_is_solved_as_numpy_solves_it() -> None:
    rng = np.random.default_rng(3)
    A, b = rng.normal(size=(4, 4)), rng.normal(size=4)
    np.testing.assert_array_equal(solve_or_lstsq(A, b), np.linalg.solve(A, b))


def test_a_singular_member_of_a_batch_gets_its_least_squares_solution() -> None:
    """One singular matrix in a batch: it gets the minimum-norm least-squares solution
    (checked against the pseudo-inverse), the others their exact solutions."""
    rng = np.random.default_rng(4)
    A = rng.normal(size=(3, 3, 3))
    A[1, :, 2] = 0.0  # a variable with no effect
    b = rng.normal(size=(3, 3, 1))
    x = solve_or_lstsq(A, b)
    np.testing.assert_allclose(x[1], np.linalg.pinv(A[1]) @ b[1], atol=1e-12)
    for i in (0, 2):
        np.testing.assert_allclose(A[i] @ x[i], b[i], atol=1e-12)
    single = solve_or_lstsq(A[1], b[1, :, 0])
    np.testing.assert_allclose(single, (np.linalg.pinv(A[1]) @ b[1])[:, 0], atol=1e-12)
