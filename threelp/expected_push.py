"""The push a step plan expects: a force seen now, going on for a while of unknown length.

The walker's disturbance observer (``threelp.walker_pushes``) tells the planner the force
``F`` that acts now, never how long it will last.  Planned as lasting until the landing
(as the walker did before), a short push looks like a long one: a 0.2 s push toward the
stance foot a third into the stride then leaves no crossover in reach, the walker
side-steps and falls two strides later (measured: with the planner told when the push
ends, its impulse spread over the time to the landing, every push up to 62 N s was
caught against 38).  Planned as ending at once, a long
push is met too late.  The planner takes the expected force instead: with the remaining
duration ``D`` memoryless (exponential, mean ``PUSH_MEAN``: the same expectation
whatever the push has lasted so far),

    E[F(t + s)] = F P(D > s) = F exp(-s / PUSH_MEAN),

approximated by the mean of ``PUSH_QUANTILES`` pushes ending at the quantiles
``d_i = -PUSH_MEAN ln(1 - (i + 1/2) / n)`` of ``D``; the flows are linear in the force,
so each is the push to the landing less its tail from ``t + d_i`` on
(``LandingMaps.force_tail``).

Measured on the default walk (70 kg, 1.7 m, 1 m/s, 1.7 steps/s), 0.2 s pushes on a
2 N s grid up to the 3LP's own bound in the 12 cells (4 directions x 0, 30, 60 % of the
stride): 686 of 787 caught against 671 planned to the landing (toward the stance foot at
30 %: 30 of 38 against 23; a mean of 0.2 s: 685); pushes lasting a stride,
the force up to which every push on a 10 N grid is caught, summed over the cells: 2680 N
against 2470 (toward the stance foot at the stride start 110 N against 120; planned as
ending 20 ms on: 2420, with 30 N there).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from threelp.landing_maps import LandingMaps

__all__ = ["PUSH_DURATIONS", "PUSH_MEAN", "PUSH_QUANTILES", "expected_states"]

PUSH_MEAN = 0.15  # [s] mean of the push's remaining duration, whatever it has lasted
PUSH_QUANTILES = 3  # pushes of the mixture that approximates the expected force
PUSH_DURATIONS = tuple(-PUSH_MEAN * math.log(1.0 - (i + 0.5) / PUSH_QUANTILES)
                       for i in range(PUSH_QUANTILES))  # [s] the quantiles d_i of D


def expected_states(maps: LandingMaps, Phi: np.ndarray, y0: np.ndarray, t: float,
                    taus: np.ndarray, force: np.ndarray | None) -> np.ndarray:
    """The states (n, k, 12) the maps ``Phi`` (n, k, 12, 26) of ``maps.maps(t, taus, k)``
    take ``y0`` (26: the state, the inputs and the push ``force`` [N] seen at stride time
    ``t``) to, with the force expected to go on as ``F exp(-s / PUSH_MEAN)`` (module
    docstring): ``Phi y0 - (1 / n) sum_i D(t + d_i) F``, ``D`` the tails of
    ``maps.force_tail``."""
    q = Phi @ y0
    if force is not None:
        D = maps.force_tail(t, taus, Phi.shape[1], tuple(t + d for d in PUSH_DURATIONS))
        q -= (D @ force).sum(axis=0) / PUSH_QUANTILES
    return q
