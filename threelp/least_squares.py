"""Linear solves that fall back to least squares where a matrix is singular (a variable
with no effect and no active row, a repeated row): the planners' one way to do it."""

from __future__ import annotations

import numpy as np

__all__ = ["solve_or_lstsq"]


def solve_or_lstsq(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``A^-1 b`` (``A`` (m, m) or a batch (n, m, m) with ``b`` (n, m, k)); where ``A`` (or
    one matrix of the batch) is singular, its least-squares solution instead of raising
    ``LinAlgError`` (every other solution as ``np.linalg.solve`` gives it)."""
    try:
        return np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        if A.ndim == 2:
            return np.linalg.lstsq(A, b, rcond=None)[0]
        return np.stack([np.linalg.lstsq(Ai, bi, rcond=None)[0]
                         for Ai, bi in zip(A, b, strict=True)])
