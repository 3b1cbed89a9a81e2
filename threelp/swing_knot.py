"""The swing hip's knot: a piecewise-linear swing-hip torque that keeps the flows closed form.

Over single support the 3LP's inputs are a constant and a ramp, ``u(s) = U + (s / tau) V``
(``threelp.model``), and the planner spends the swing hip's ramp ``V_h`` on landing at rest:
one swing path per landing, so a swing foot coming from behind the stance foot cannot go
around it (a crossover passes through the stance foot).  A knot at single-support time
``s_k`` adds a second ramp to the swing hip from there on:

    u_h(s) = U_h + (s / tau) V_h + max(0, s - s_k) / tau W,

continuous in ``s`` (no torque jump).  From the knot on this is again a constant and a ramp,

    u_h(s) = (U_h - (s_k / tau) W) + (s / tau) (V_h + W)        (s >= s_k),

so the flow over a stride with a knot is two closed-form flows, the second with the hip
entries of ``y = [Q, R, 1]`` changed by ``(-(s_k / tau) W, W)``:

    Phi(s; s0) y = Phi(s; s_k) [Phi(s_k; s0) y ; R + dR_W ; 1]      (s >= s_k).

The walker walks it as a switch of its correction at ``s_k`` (``Knot.after``).  The knot
sits ``KNOT_SHARE`` of the way from the re-plan to the landing, and never later than the
planner's late point (``r_min`` before the landing, 90 % of the single support), so a
re-plan that finds the swing late (its hip held, ``threelp.stepping``) is always past it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["HIP", "KNOT_SHARE", "LATE_SHARE", "MIN_KNOT", "Knot", "Plan", "knot_columns",
           "knot_times"]

KNOT_SHARE = 0.4  # the knot this share of the way from the re-plan to the landing
MIN_KNOT = 0.05  # [s] the least time from the re-plan to a knot (else none)
LATE_SHARE = 0.9  # the planner holds the hip past this share of the single support
# (threelp.stepping reads it here: the knot must come before it)
HIP = np.array([0, 1]), np.array([4, 5])  # the swing hip's constant and ramp in dR[:8]


class Knot(NamedTuple):
    """A second swing-hip ramp ``W`` [N m over tau] from single-support time ``s`` [s]."""

    s: float
    W: np.ndarray

    def after(self, dU: np.ndarray, tau: float) -> np.ndarray:
        """The correction ``dR[:8]`` from the knot on (the same torque, continued):
        ``U_h - (s_k / tau) W`` and ``V_h + W``."""
        out = np.array(dU, dtype=float)
        out[HIP[0]] -= (self.s / tau) * self.W
        out[HIP[1]] += self.W
        return out


class Plan(NamedTuple):
    """``TimeProjection.plan``: the correction ``dU`` (``dR[:8]`` [N m]) from now on, the
    single support ``tau`` [s] to land after, the swing hip's ``knot`` (or ``None``) and
    which crossover the landing is (``cross``, held by later re-plans like ``tau``), and
    whether the stride side-steps a push met late in its single support (``side_step``,
    held for the stride; ``None`` until capture stepping first plans it:
    ``threelp.stepping``)."""

    dU: np.ndarray
    tau: float
    knot: Knot | None = None
    cross: float = 0.0  # the landing's crossover: +1 / -1 clear ahead / behind, 0 none
    side_step: bool | None = None


def knot_times(s0: float, taus: np.ndarray, r_min: float) -> np.ndarray:
    """Single-support time [s] of each candidate's knot when re-planning at ``s0`` [s]:
    ``KNOT_SHARE`` of the way to the landing ``taus``, before the late point
    (``taus - r_min``, ``LATE_SHARE taus``); ``nan`` where that is under ``MIN_KNOT`` away."""
    sk = np.minimum.reduce([s0 + KNOT_SHARE * (taus - s0), taus - r_min, LATE_SHARE * taus])
    return np.where(sk - s0 >= MIN_KNOT, sk, np.nan)


def knot_columns(A: np.ndarray, sk: np.ndarray, taus: np.ndarray) -> np.ndarray:
    """The state's sensitivity (p, 12, 2) to ``W`` after the knot, from the maps ``A``
    (p, 12, 26) of the flow from the knot ``sk`` (p,) on: ``A_Vh - (s_k / tau) A_Uh``."""
    ratio = (sk / taus)[:, None, None]
    return A[..., 12 + HIP[1]] - ratio * A[..., 12 + HIP[0]]
