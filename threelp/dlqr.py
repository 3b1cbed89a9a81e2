"""Discrete-time LQR with textbook names (after python-control's ``dlqr``)."""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_discrete_are

from threelp.errors import ThreeLPError

__all__ = ["ControlError", "dlqr"]


class ControlError(ThreeLPError, ValueError):
    """A control design problem is malformed or has no stabilizing solution."""


def _check(name: str, M: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    M = np.asarray(M, dtype=float)
    if M.shape != shape:
        raise ControlError(f"{name} must be {shape[0]} x {shape[1]}, not {M.shape}")
    if not np.all(np.isfinite(M)):
        raise ControlError(f"{name} has non-finite entries")
    return M


def dlqr(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray
         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``K, S, E`` minimising ``sum x' Q x + u' R u`` for ``x[k+1] = A x + B u``, ``u = -K x``.

    ``S`` solves the discrete algebraic Riccati equation and ``E`` are the closed-loop
    eigenvalues of ``A - B K``.  Raises ``ControlError`` naming the matrix on bad shapes
    or when no stabilizing solution exists.
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0] if A.ndim == 2 else -1
    A = _check("A", A, (n, n))
    m = np.asarray(B).shape[1] if np.ndim(B) == 2 else -1
    B = _check("B", B, (n, m))
    Q = _check("Q", Q, (n, n))
    R = _check("R", R, (m, m))
    try:
        S = solve_discrete_are(A, B, Q, R)
    except (np.linalg.LinAlgError, ValueError) as err:
        raise ControlError(f"no stabilizing DLQR solution: {err}") from err
    K = np.linalg.solve(R + B.T @ S @ B, B.T @ S @ A)
    E = np.linalg.eigvals(A - B @ K)
    if not np.all(np.abs(E) < 1.0):
        raise ControlError(f"DLQR closed loop is not stable (|eig| max {np.abs(E).max():.4g})")
    return K, S, E
