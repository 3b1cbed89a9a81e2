"""Symmetric periodic gaits: the matrices of seed 000 eqs. (28)–(39).

- ``T`` (eq. 29–30) exchanges the feet positions after a stride (velocities unchanged);
- ``M`` (eq. 31–32) extracts ``[x1 - X2 (2), x1 - X3 (2), Xdot (6), X2dot (2)]``;
- ``O`` (eq. 33, DESIGN.md item 8) ``= diag(1,-1,1,-1, 0,0, 1,-1, 0,0, 1,1)``: sagittal
  differences equal, lateral ones opposite, feet at rest at both ends of the stride;
- ``D = [-M + O M T A(t_stride), O M T B(t_stride)]`` (eq. 39) on ``Y = [Q(0), R]``,
  with the constant term of the extended model: a symmetric gait solves
  ``D Y = -O M T c``.

``D_passive`` keeps the columns of ``Q(0)`` without ``X3`` and ``d`` (12 x 11);
``D_active`` adds ``U`` and ``V`` (12 x 19).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.optimize import brentq

from threelp.errors import GaitError, check_array, check_instance, check_range
from threelp.flow import build_stride_flow, stride_flow
from threelp.model import Model

__all__ = [
    "ACTIVE_COLUMNS",
    "PASSIVE_COLUMNS",
    "D_matrix",
    "M",
    "O",
    "T",
    "land",
    "relaxed_stride_time",
    "singular_values",
]


def _T() -> np.ndarray:
    TX = np.zeros((6, 6))
    TX[0, 4] = TX[1, 5] = TX[2, 2] = TX[3, 3] = TX[4, 0] = TX[5, 1] = 1.0
    out = np.zeros((12, 12))
    out[:6, :6] = TX
    out[6:, 6:] = np.eye(6)
    return out


def _M() -> np.ndarray:
    MX = np.array([[-1, 0, 1, 0, 0, 0], [0, -1, 0, 1, 0, 0],
                   [0, 0, 1, 0, -1, 0], [0, 0, 0, 1, 0, -1]], dtype=float)
    MXd = np.vstack([np.eye(6), np.eye(6)[:2]])
    out = np.zeros((12, 12))
    out[:4, :6] = MX
    out[4:, 6:] = MXd
    return out


T = _T()
M = _M()
O = np.diag([1.0, -1, 1, -1, 0, 0, 1, -1, 0, 0, 1, 1])
T.setflags(write=False)
M.setflags(write=False)
O.setflags(write=False)
_OMT = O @ M @ T


def land(q: np.ndarray) -> np.ndarray:
    """The state (12,) or its columns (12, m) after touch-down: feet swapped (``T``), at
    rest (their velocities zero)."""
    q = T @ q
    q[6:8] = 0.0
    q[10:12] = 0.0
    return q

# Columns of Y = [Q(0) (12), R (13)]: X2 0-1, x1 2-3, X3 4-5, Xdot 6-11, U 12-15,
# V 16-19, W 20-23, d 24.
PASSIVE_COLUMNS = (0, 1, 2, 3, 6, 7, 8, 9, 10, 11, 24)
ACTIVE_COLUMNS = (0, 1, 2, 3, 6, 7, 8, 9, 10, 11, *range(12, 20), 24)


def D_matrix(model: Model, t_ds: float, t_ss: float, *, cache: bool = True
             ) -> tuple[np.ndarray, np.ndarray]:
    """``(D, r)``: a symmetric periodic gait ``Y = [Q(0), R]`` solves ``D Y = r`` (eq. 38–39)."""
    check_instance("cache", cache, (bool, np.bool_))
    flow = (stride_flow if cache else build_stride_flow)(model, t_ds, t_ss)
    A, B, c = flow.transition(t_ds + t_ss)
    D = np.hstack([-M + _OMT @ A, _OMT @ B])
    return D, -_OMT @ c


def singular_values(model: Model, t_ds: float, stride_times: Sequence[float] | np.ndarray,
                    kind: str = "passive") -> np.ndarray:
    """Singular values (descending) of ``D_passive`` / ``D_active`` per stride time [s].

    Seed 000 Figs. 4 and 5.
    """
    if not isinstance(kind, str) or kind not in ("passive", "active"):
        raise GaitError(f'kind must be "passive" or "active", not {kind!r}', "kind", kind)
    cols = {"passive": PASSIVE_COLUMNS, "active": ACTIVE_COLUMNS}[kind]
    t_ds = check_range("t_ds", t_ds, 0.0, None, "s")
    times = check_array("stride_times", stride_times, shape=(-1,), low=t_ds + 1e-6, unit="s")
    out = []
    for ts in times:
        D, _ = D_matrix(model, t_ds, ts - t_ds, cache=False)
        out.append(np.linalg.svd(D[:, cols], compute_uv=False))
    return np.array(out).reshape(len(times), min(12, len(cols)))


def _sagittal_block(model: Model, t_ds: float, t_ss: float) -> np.ndarray:
    """The sagittal, passive part of ``D`` reduced to what can vanish (4 x 3, scale-free).

    Rows: ``x1 - X2``, ``x1 - X3`` and ``x1dot`` periodic, ``X2dot(t_stride) = 0``; columns
    ``X2x, x1x, x1x dot`` (the feet-at-rest rows fix the feet velocities to zero).
    """
    D, _ = D_matrix(model, t_ds, t_ss, cache=False)
    Ds = D[np.ix_([0, 2, 6, 10], [0, 2, 8])]
    return Ds * np.array([1.0, 1.0, math.sqrt(model.body.h1 / model.gravity)])


def _signed(model: Model, t_ds: float, t_ss: float) -> float:
    """A signed minor of the sagittal block: its 3 x 3 minors vanish together at the
    relaxed time (a structural row dependency), so one of them locates the root."""
    return float(np.linalg.det(_sagittal_block(model, t_ds, t_ss)[[0, 2, 3]]))


def relaxed_stride_time(model: Model, t_ds: float, *, t_max: float | None = None) -> float:
    """Stride time [s] of the pseudo-passive gait (seed 000 Fig. 4): the shortest
    ``t_stride > t_ds`` at which ``D_passive`` gains a second zero singular value.

    The extra null direction is sagittal: the root is a sign change of a minor of the
    sagittal block, bracketed on a grid, refined by ``brentq`` and confirmed by the
    smallest singular value of the whole block.  Raises ``GaitError`` if there is none
    below ``t_max`` (default ``6 sqrt(h1 / g)`` of single support).
    """
    check_instance("model", model, Model)
    t_ds = check_range("t_ds", t_ds, 0.0, 10.0, "s")
    tau = math.sqrt(model.body.h1 / model.gravity)
    t_max = 6.0 * tau if t_max is None else check_range("t_max", t_max, 0.05 * tau, 60 * tau,
                                                          "s")
    grid = np.linspace(0.02 * tau, t_max, 120)
    f = np.array([_signed(model, t_ds, ts) for ts in grid])
    for i in range(len(grid) - 1):
        if f[i] == 0.0 or f[i] * f[i + 1] < 0.0:
            ts = brentq(lambda x: _signed(model, t_ds, x), grid[i], grid[i + 1],
                        xtol=1e-14, rtol=4 * np.finfo(float).eps)
            sv = np.linalg.svd(_sagittal_block(model, t_ds, ts), compute_uv=False)
            if sv[-1] <= 1e-9 * sv[0]:
                return t_ds + float(ts)
    raise GaitError(f"no pseudo-passive gait with t_ds = {t_ds:g} s below a stride time of "
                    f"{t_ds + t_max:.3g} s", "t_ds", t_ds)
