"""The choice among the solved candidates of a step plan (``threelp.stepping``).

The least penalized cost wins, but the landing planned so far stays unless another is
better by ``HOLD`` (a plan that flips between near-equal landings from frame to frame
jerks the feet and the ground forces).  The planner's limits hold at its ``SAMPLES``
constraint samples only, and between them a quick swing moves several centimetres: the
winner of a capture plan is walked again at ``DENSE`` points and checked against the
walker's fall limits (``StepLimits.within_fall_limits``), and where it would fall between
samples the next is taken, ``VERIFY`` at most (none passing: the best).  Measured on the
default walk (0.2 s pushes toward the stance foot at 30 % of the stride, 1 N s grid),
with the push planned to last until the landing: a 27 N s push fell with the swing foot
out of the leg's reach between samples after a crossed landing (a long uncrossing
swing), and every push up to 38 N s was caught with the check against up to 26 without.
With the push the planner expects (``threelp.expected_push``) the check still decides
4 of the 787 pushes of the scan (12 cells, 2 N s grid up to the 3LP's bound): 2 caught
only with it (forward at 30 %, 152 N s: the swing foot out of reach between samples),
2 only without; the 36 acceptance pushes and the 72 pushed turns come out the same.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from threelp.expected_push import expected_states
from threelp.swing_knot import Knot, Plan

if TYPE_CHECKING:
    from threelp.stepping import StepPlanner

__all__ = ["DENSE", "HOLD", "VERIFY", "Candidates", "PlanChoice"]

HOLD = 0.05  # share of J by which another landing time must beat the planned one
VERIFY = 3  # candidates checked in turn against the fall limits between samples
DENSE = 32  # states per candidate that check looks at


class Candidates(NamedTuple):
    """The solved candidates of one plan: landing times, knots (``None``: no knot),
    crossover variants (``None``: none), ``u = u0 + Uz z``, cost, penalty and the
    penalty's share from the limits that are a fall."""

    taus: np.ndarray
    knots: np.ndarray | None
    crossing: np.ndarray | None
    u0: np.ndarray
    Uz: np.ndarray
    z: np.ndarray
    J: np.ndarray
    pen: np.ndarray
    fall: np.ndarray


class PlanChoice:
    """``_select`` among ``Candidates`` (a mixin of ``StepPlanner``)."""

    def _select(self, c: Candidates, tau: float, cross: float, current: np.ndarray,
                side_step: bool | None = None,
                check: Callable[[int], bool] | None = None) -> tuple[Plan, float, float]:
        """The least-cost candidate (crossovers are there only where the free landing
        meets a limit, ``crossovers.wanted``), the landing planned so far unless another
        is better by ``HOLD``; with ``check``, the first of the ``VERIFY`` best that
        passes it (none passing: the best)."""
        J, crossing = c.J, c.crossing
        if not np.isfinite(J).any():  # no landing map was usable: keep what acts
            return Plan(np.asarray(current, dtype=float).copy(), tau,
                        side_step=side_step), np.inf, np.inf
        i = self._pick(c, J, tau, cross)
        if check is not None and VERIFY:
            Jc, k = J.copy(), i
            for _ in range(VERIFY):
                if check(k):
                    i = k
                    break
                Jc[k] = np.inf
                if not np.isfinite(Jc).any():
                    break
                k = self._pick(c, Jc, tau, cross)
        u = c.u0[i] + c.Uz[i] @ c.z[i]
        bend = Knot(float(c.knots[i]), u[8:10]) if c.knots is not None and \
            np.isfinite(c.knots[i]) else None
        side = 0.0 if crossing is None else float(crossing[i])
        return (Plan(u[:8], float(c.taus[i]), bend, side, side_step), float(J[i]),
                float(c.pen[i]))

    @staticmethod
    def _pick(c: Candidates, J: np.ndarray, tau: float, cross: float) -> int:
        """The index of the least ``J``, or of the landing planned so far (``tau``,
        ``cross``) if it is within ``HOLD`` of it."""
        i = int(np.argmin(J))
        # the landing planned so far stays unless another is better by HOLD (a plan that
        # flips between near-equal landings from frame to frame jerks the feet and forces)
        held = c.taus == tau if c.crossing is None else (c.taus == tau) & (c.crossing == cross)
        same = np.flatnonzero(held & np.isfinite(J))
        if same.size:
            k = int(same[np.argmin(J[same])])
            if J[k] <= J[i] * (1.0 + HOLD):
                i = k
        return i

    def _walks_clear(self: StepPlanner, c: Candidates, i: int, t: float, Q: np.ndarray,
                     force: np.ndarray | None) -> bool:
        """Whether candidate ``i``, walked from ``Q`` at stride time ``t`` to its landing
        and looked at ``DENSE`` times, stays inside the walker's fall limits
        (``StepLimits.within_fall_limits``): its rows hold at ``SAMPLES`` points only."""
        taus = c.taus[i:i + 1]
        y0 = self._start(Q, force)
        u = c.u0[i] + c.Uz[i] @ c.z[i]
        if c.knots is None:
            Phi, bend = self.maps(t, taus, DENSE), 0.0
        else:
            Phi, Pw = self.knot_maps(t, taus, DENSE, c.knots[i:i + 1])
            bend = Pw[0] @ u[8:10]
        q = expected_states(self, Phi, y0, t, taus, force)[0] + Phi[0, :, :, 12:20] @ u[:8]
        return self.within_fall_limits(q + bend)
