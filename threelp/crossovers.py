"""Crossovers of the swing foot past the stance foot, and when a plan may take them.

The swing leg must not pass through the stance leg: at every constraint sample the swing
foot is a foot width beside the stance foot on its own side, or a foot length clear ahead
of it or behind it (``threelp.step_limits``; the either-or the 3LP's own bound solves with
binaries, ``threelp.recovery_bound``).  The walker's convex plans cannot choose between
the three, so each candidate landing time is solved as several variants, each coded by a
number (``Plan.cross``):

- ``0``: a free landing; the no-crossing rows count by distance (``GUARDED``): at the
  samples within ``SAMPLE_REACH`` foot lengths of the stance foot;
- ``+1`` / ``-1``: a crossover landing a foot length clear ahead of / behind the stance
  foot, the rows by distance as above;
- ``sign (1 + share)``: a timed crossover (``CROSS_AT``): the rows by the sample's time
  instead (``guards``): on its own side (``OWN``) before single-support time ``share
  tau``, a foot length clear (``CLEAR``) after it, and the last sample before it both;
  a swing that starts across the stance foot (after a crossed landing) uncrosses the
  other way round: clear before, the first sample after it both, on its own side after.

With the rows by distance a crossover can only happen beyond ``SAMPLE_REACH`` (1.5 foot
lengths), which the quickest swing does not reach; guarded nearer, the swing passes
through the stance foot between samples (measured at one foot length: 17-192 mm through
it after pushes toward the stance foot).  A timed crossover crosses between two samples
both clear of the stance foot, however near the landing, and a timed uncrossing lets the
next swing go around the stance foot the way it is clear of it.  Measured on the default
walk (70 kg, 1.7 m, 1 m/s, 1.7 steps/s; 0.2 s pushes toward the stance foot, the impulse
up to which every push on a 1 N s grid is caught): at the stride start 26 -> 46 N s, at
60 % 49 -> 67 (the 3LP's own bound with crossovers: 48 and 76), at 30 % 30 -> 38 (26
until plans that would fall between samples gave way, ``threelp.plan_choice``: after a
crossed landing a long uncrossing swing left the foot out of the leg's reach between
them; 47 with the push the planner expects, ``threelp.expected_push``, at 0 and 60 %
46 and 73); the acceptance's 30 % of the weight for 0.2 s (41 N s) is caught at 0 and
30 % of the stride, 2 % either side too, and all 36 acceptance pushes are (2 fell and 2
more were not robust without).  The plans try them where the swing hip bends
(``threelp.swing_knot``).
"""

from __future__ import annotations

import numpy as np

from threelp.step_limits import AHEAD, SIDE

__all__ = ["CLEAR", "CROSSOVER_PENALTY", "CROSS_AT", "GUARDED", "OWN", "VARIANTS",
           "clear_rows", "guards", "share", "starts_across", "variants", "wanted"]

VARIANTS = (1.0, -1.0)  # crossovers tried: a foot length clear along the walk, against it
CROSSOVER_PENALTY = 1e3  # a crossover only when the free landing's penalty is above this
CROSS_AT = (0.5, 0.6, 0.7)  # shares of the single support where timed crossovers cross
GUARDED = -1  # a sample's no-crossing row counts by its distance (``SAMPLE_REACH``)
OWN = 1  # flag: the swing foot a foot width on its own side of the stance foot
CLEAR = 2  # flag: the swing foot a foot length clear ahead (or behind) of the stance foot


def share(crossing: np.ndarray) -> np.ndarray:
    """The crossing share of the single support of each crossover code (0 where the
    code is not a timed crossover)."""
    a = np.abs(crossing)
    return np.where(a > 1.0, a - 1.0, 0.0)


def starts_across(Q: np.ndarray, beyond: float = 0.0) -> bool:
    """Whether the swing foot of the state ``Q`` (12, right-stance frame) is across the
    stance foot by more than ``beyond`` [m] (after a crossed landing; ``beyond`` clears a
    gait whose own feet come near it, ``StepLimits.own_across``): its swing must uncross,
    timed (``variants``)."""
    return float(SIDE @ Q) > beyond


def variants(walk: float, Q: np.ndarray, beyond: float = 0.0) -> tuple[list[float], bool]:
    """The crossover codes to try from the state ``Q`` (12, right-stance frame) of a walk
    whose steps go the way ``walk`` (+1 / -1) along x: the free landing, the crossovers
    clear ahead and behind (``VARIANTS``) and the timed ones (``CROSS_AT``) the way
    along the walk, or, for a swing that starts across the stance foot, the way it is
    clear of it now, only the timed ones (``starts_across`` by more than ``beyond`` [m]);
    and whether it starts across.

    A swing that starts across uncrosses only timed: with the rows by distance a quick
    uncrossing swing passed the stance foot between two samples (measured, default walk,
    10 % of the weight for 0.5 s toward the stance foot at 30 % of the stride: 57-66 mm
    beside it after a crossed landing, the feet colliding)."""
    across = starts_across(Q, beyond)
    if across and CROSS_AT:
        way = float(np.sign(AHEAD @ Q)) or walk
        return [way * (1.0 + c) for c in CROSS_AT], across
    return [0.0] + [walk * v for v in VARIANTS] + [walk * (1.0 + c) for c in CROSS_AT], across


def wanted(J: np.ndarray, pen: np.ndarray, fall: np.ndarray, soft: float = 1.0) -> bool:
    """Whether the best (least ``J``) free landing meets a limit: its penalty ``pen``
    above ``CROSSOVER_PENALTY``, the part not from the limits that are a fall (``pen -
    fall``) counted at ``soft`` (a side-step counts the fall limits only, mostly); only
    then may a crossover be taken."""
    i = int(np.argmin(J))
    return bool(fall[i] + soft * (pen[i] - fall[i]) > CROSSOVER_PENALTY)


def guards(s: np.ndarray, t_cross: np.ndarray, across: bool) -> np.ndarray:
    """The guard (n, k) of every constraint sample at single-support time ``s`` (n, k) [s]
    of candidates crossing at ``t_cross`` (n,) [s] (0: not timed, ``GUARDED``): ``OWN``
    before the crossing and ``CLEAR`` after it, the last sample before it both; a swing
    that starts ``across`` the stance foot uncrosses: ``CLEAR`` before, the first sample
    after it both, ``OWN`` after.  Two samples on either side of the crossing are then
    both clear of the stance foot, and the swing passes between them."""
    before = s < t_cross[:, None]
    rows = np.arange(len(s))
    if across:
        g = np.where(before, CLEAR, OWN)
        edge = before.sum(axis=1)  # the first sample after the crossing
    else:
        g = np.where(before, OWN, CLEAR)
        edge = before.sum(axis=1) - 1  # the last sample before it
    ok = (edge >= 0) & (edge < s.shape[1])
    g[rows[ok], edge[ok]] = OWN | CLEAR
    return np.where((t_cross > 0.0)[:, None], g, GUARDED)


def clear_rows(g: np.ndarray) -> np.ndarray:
    """The samples (n, k) at which a crossover is a foot length clear of the stance foot:
    the landing where ``GUARDED`` (a crossover by distance), else where ``CLEAR``."""
    landing = np.arange(g.shape[1])[None, :] == g.shape[1] - 1
    return np.where(g == GUARDED, landing, (g & CLEAR) > 0)
