"""Push trials shared by the acceptance tests and the push-recovery benchmark (issue 14).

The walk is the default one (70 kg, 1.7 m, 1 m/s, 1.7 steps/s); a push on the torso in one
of four directions starts ``onset`` (a share of the stride) into the third stride and the
walker walks on for ``strides`` strides.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from threelp.errors import FallError
from threelp.walker import GaitParameters, Walker, WalkerState

__all__ = ["DIRECTIONS", "ONSETS", "caught_up_to", "from_stance", "largest_survived", "push_trial",
           "swing_pass"]

DIRECTIONS = {"forward": (1.0, 0.0), "backward": (-1.0, 0.0), "left": (0.0, 1.0),
              "right": (0.0, -1.0)}
ONSETS = (0.0, 0.3, 0.6)


def from_stance(s: WalkerState, point: np.ndarray) -> tuple[float, float]:
    """``(ahead, beside)`` [m] of ``point`` from the stance foot of ``s`` along its heading:
    ``beside`` positive on the swing foot's own side (negative: across the stance foot)."""
    rel = point[:2] - s.stance_foot[:2]
    c, si = np.cos(s.heading), np.sin(s.heading)
    ahead, beside = c * rel[0] + si * rel[1], -si * rel[0] + c * rel[1]
    return float(ahead), float(beside if s.support == "right" else -beside)


def swing_pass(w: Walker) -> float | None:
    """In single support, while the swing foot overlaps the stance foot sagittally (within
    a foot length), how far [m] its centre is beside the stance foot's on its own side
    (below a foot width the feet collide; negative: across); else ``None``."""
    s = w.state
    if s.phase != "single":
        return None
    ahead, beside = from_stance(s, s.swing_foot)
    if abs(ahead) >= w.model.body.foot_length:
        return None
    return beside


def push_trial(direction: str, onset: float, force: float, duration: float, *,
               params: GaitParameters | None = None, strides: int = 12,
               watch: Callable[[Walker], None] | None = None, frame: float = 1 / 60
               ) -> tuple[FallError | None, Walker]:
    """Push the walker with ``force`` [N] for ``duration`` [s]; the fall (or ``None``).
    ``watch(walker)`` is called after every frame (``frame`` [s]) from the push on."""
    w = Walker.from_parameters(params or GaitParameters())
    T = w.gait.t_stride
    w.advance(2 * T + onset * T)
    u = np.array(DIRECTIONS[direction])
    w.push(force * u, duration)
    end = w.stride + strides
    while w.stride < end and not w.fallen:
        w.advance(frame)
        if watch is not None:
            watch(w)
    return w.fall, w


def caught_up_to(direction: str, onset: float, duration: float, high: float, step: float
                 ) -> float:
    """The largest force [N] of the grid ``step, 2 step, ...`` (at most ``high``) up to
    which every push on the grid is caught (0 if the first falls): survival is not
    monotone in the force, so this is the range a user can count on."""
    caught = 0.0
    while caught + step <= high and push_trial(direction, onset, caught + step,
                                               duration)[0] is None:
        caught += step
    return caught


def largest_survived(direction: str, onset: float, duration: float, high: float, *,
                     iterations: int = 8) -> float:
    """The largest push force [N] below ``high`` the walker survives, by bisection: where
    survival is not monotone in the force (``caught_up_to``), some push it survives."""
    lo, hi = 0.0, high
    if push_trial(direction, onset, hi, duration)[0] is None:
        return hi
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        if push_trial(direction, onset, mid, duration)[0] is None:
            lo = mid
        else:
            hi = mid
    return lo
