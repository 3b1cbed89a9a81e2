"""The limits of a step plan as soft constraints (``threelp.stepping``): the rows, their
bounds and their weights.

Each constraint ``g <= 0`` is scaled by ``h1`` and sampled along the rest of the stride:

- the landing step within ``STEP_MARGIN`` of the step length and width limits
  (``threelp.gait``), and a landing behind the stance foot within ``BACK_STEP_SHARE`` of
  the length limit (0.74 h1): people step back shorter than forward (Laufer 2005,
  ``docs/papers.md``), and the walker's quickest long backward steps left the next swing
  no landing in the leg's reach (measured, default walk, 0.2 s backward pushes at 60 % of
  the stride: with the full limit 96-106 N s fell while up to 270 N s were caught, the
  quickest step landing 0.81 m behind; with 0.75 every push up to 222 N s is caught, at
  the stride start up to 108 N s instead of 126, at 30 % 178 instead of 192);
- the pelvis within ``STATE_MARGIN`` of its limits from the stance foot and the swing foot
  within ``STATE_MARGIN`` of the leg's reach from the pelvis, sideways the step width
  limit (a swing foot farther out than it may land is a leg abducted past ~45 degrees:
  with the swing hip's knot the planner once swung it 0.75 m out to catch a push);
- the feet not closer laterally than a foot width (``FOOT_WIDTH`` foot length) where they
  overlap sagittally (a foot length), guarded at every sample within ``SAMPLE_REACH`` foot
  lengths of the stance foot, since between samples the swing foot moves several cm: the
  swing leg must not pass through the stance leg;
- a crossed landing (in front of or behind the stance foot) at most ``CROSS`` foot lengths
  across (a side-stepping stride's free landing not across at all: ``threelp.stepping``);
- the effective capture point after the landing (``threelp.capturability``, the double
  support's load transfer counted) inside ``CAPTURE_MARGIN`` of the pendulum's capture
  region of the new stance foot when the steps after it side-step (no crossover: the
  swing can cross only clear of the stance foot, so later crossovers are not counted
  on), shifted by ``a / w^2`` for a push ``a`` that goes on;
- the stance CoP inside the foot (the walker also clips it exactly);
- for a crossover variant, the landing at least a foot length ahead of (or behind) the
  stance foot; for a timed crossover (``threelp.crossovers``) the no-crossing rows by
  the sample's time instead of its distance: on its own side before the crossing, a foot
  length clear after it.

The weights rank them: what the walker calls a fall (steps, pelvis, reach, the feet
colliding) weighs 100, the CoP box 10, the capture region 0.1 (it yields first: missing
it by a little leaves the next steps to catch up; missing a step limit is a fall).  Every
bound clears the gait's own values by ``NOMINAL_MARGIN`` (``StepLimits._fit_nominal``), so
walking on the orbit never meets a limit.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from threelp.capturability import CROSS, FOOT_WIDTH, capture_regions, landing_offset, limits
from threelp.gait import STEP_LENGTH_LIMIT, STEP_WIDTH_LIMIT
from threelp.walker_falls import fall_reason

if TYPE_CHECKING:
    from threelp.gait import Gait

__all__ = ["AHEAD", "FALL_WEIGHT", "FEET_MARGIN", "PENALTY", "SAMPLE_REACH", "SIDE",
           "StepLimits", "limit_rows"]

STEP_MARGIN = 0.99  # landing steps inside 99 % of the limits
STATE_MARGIN = 0.98  # pelvis and swing foot inside 98 % of their limits
PENALTY = 1e6  # rho: the weight of a unit (h1) violation squared
CAPTURE_MARGIN = 0.6  # share of the pendulum's capture region a landing may use
NOMINAL_MARGIN = 0.01  # [m] a soft limit clears the gait's own values by this
FEET_MARGIN = 0.005  # [m] the feet are planned this far inside where they collide
BOX_WEIGHT = 10.0  # the CoP box rows weigh this much more than the other limits
FALL_WEIGHT = 100.0  # the rows beyond which the walker falls (or its feet collide)
CROSS_WEIGHT = FALL_WEIGHT  # and the crossed-landing row
STEP_WEIGHT = FALL_WEIGHT  # the landing step rows: a step beyond the limits is a fall
STATE_WEIGHT = FALL_WEIGHT  # the pelvis and swing-foot rows: beyond them is a fall
FEET_WEIGHT = FALL_WEIGHT  # the feet passing through each other is a collision
CAPTURE_ROW_WEIGHT = 0.1  # the capture-region rows yield first: the next steps catch up
UNBOUNDED = 1e6  # [m] the bound of a row a candidate does not have
ARC = 1.0  # x foot width: a pushed swing keeps this near the chord from start to landing
BACK_STEP_SHARE = 0.75  # a landing behind the stance foot: this share of the step limit
SAMPLE_REACH = 1.5  # x foot length: swing samples this near the stance foot guard the pass


def limit_rows(h1: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Linear functionals of ``Q`` (12) and their bounds, scaled by ``h1``: along the
    swing (``C_s <= b_s``) and at the landing only (``C_l <= b_l``)."""
    def e(i: int) -> np.ndarray:
        v = np.zeros(12)
        v[i] = 1.0
        return v

    pel = STATE_MARGIN * np.array([STEP_LENGTH_LIMIT, STEP_WIDTH_LIMIT]) * h1
    reach = pel  # the swing foot from the pelvis: the same limits (module docstring)
    step = STEP_MARGIN * np.array([STEP_LENGTH_LIMIT, STEP_WIDTH_LIMIT]) * h1
    Cs = [e(2) - e(4), e(4) - e(2), e(3) - e(5), e(5) - e(3),  # pelvis - stance
          e(0) - e(2), e(2) - e(0), e(1) - e(3), e(3) - e(1)]  # swing - pelvis
    bs = [pel[0], pel[0], pel[1], pel[1], reach[0], reach[0], reach[1], reach[1]]
    Cl = [e(0) - e(4), e(4) - e(0), e(1) - e(5), e(5) - e(1)]  # landing step
    bl = [step[0], BACK_STEP_SHARE * step[0], step[1], step[1]]
    return (np.array(Cs) / h1, np.array(bs) / h1, np.array(Cl) / h1, np.array(bl) / h1)


SIDE = np.zeros(12)  # -(X2y - X3y): the swing foot on its own side of the stance foot
SIDE[1], SIDE[5] = -1.0, 1.0
AHEAD = np.zeros(12)  # X2x - X3x: how far the swing foot is ahead of the stance foot
AHEAD[0], AHEAD[4] = 1.0, -1.0



class StepLimits:
    """The soft limits of a ``StepPlanner`` (a mixin: the planner holds the gait's values)."""

    h1: float
    end: np.ndarray

    def _init_limits(self, g: Gait) -> None:
        m = g.model
        h1 = m.body.h1
        self.Cs, self.bs, self.Cl, self.bl = limit_rows(h1)
        self.h1 = h1
        self.w_min = FOOT_WIDTH * m.body.foot_length  # feet closer than this collide
        self.clear = m.body.foot_length  # ... unless they are a foot length apart
        self.cross = CROSS * m.body.foot_length  # a crossed landing at most this far across
        # after the landing the capture point (pelvis + velocity / w) must stay where the
        # next steps can still catch it: the infinite-step capture region of the pendulum
        # (threelp.capturability) of the new stance foot
        # the next steps are counted as side-steps (a foot width on their own side): a
        # crossover is a landing the planner may choose, never one it relies on later,
        # since the swing can only cross clear of the stance foot (a long step)
        lim = limits(g, crossover=False)
        w = lim.w
        regions = capture_regions(lim)[:, 1]  # (axis, [lo, hi]): the left foot stands next
        self.capture = regions
        # lo <= x1 + x1dot / w - X2 + kappa (X2 - X3) <= hi per axis: the effective offset
        # of the capture point from the new foot (the load moves over double support)
        off = landing_offset(lim)
        self.Cc = np.stack([off[0], -off[0], off[1], -off[1]]) / h1
        self.bc = CAPTURE_MARGIN * np.array([regions[0, 1], -regions[0, 0], regions[1, 1],
                                           -regions[1, 0]]) / h1
        self.w_lip = w
        self.mass = m.body.mass
        self.b_nom = (self.Cc[[0, 2]] * h1) @ self.end  # nominal capture offset at landing
        self._fit_nominal(g)

    def _fit_nominal(self, g: Gait) -> None:
        """Loosen the soft limits that the gait itself comes near (a narrow scenario gait, a
        step at the limit): each bound clears the gait's own values by ``NOMINAL_MARGIN``,
        so walking on the orbit never counts as being in a limit's way."""
        single = np.linspace(g.t_ds, g.t_stride, 16)
        Q = np.array([g.state(float(t)) for t in single])
        slack = NOMINAL_MARGIN / self.h1
        self.bs = np.maximum(self.bs, (Q @ self.Cs.T).max(axis=0) + slack)
        self.bl = np.maximum(self.bl, self.Cl @ self.end + slack)
        self.bc = np.maximum(self.bc, self.Cc @ self.end + slack)
        near = np.abs(Q @ AHEAD) < self.clear
        if near.any():  # the gait's own feet may pass closer than a foot width
            self.w_min = min(self.w_min, float((-(Q @ SIDE))[near].min()) - NOMINAL_MARGIN)
        self.cross = max(self.cross, float(Q[-1] @ SIDE) + NOMINAL_MARGIN)
        # a swing that starts farther across the stance foot than the gait's own
        # uncrosses timed (threelp.crossovers.starts_across)
        self.own_across = max(0.0, float((Q @ SIDE).max())) + NOMINAL_MARGIN

    def within_fall_limits(self, q: np.ndarray) -> bool:
        """Whether the states ``q`` (k, 12) keep inside the limits beyond which the walker
        falls (``threelp.walker_falls.fall_reason``: the pelvis within the step limits of
        the stance foot, the swing foot within the leg's reach of the pelvis)."""
        return all(fall_reason(x, self.h1) is None for x in q)

    def _constraints(self, qc: np.ndarray, qz: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                     force: np.ndarray | None, Cc: np.ndarray,
                     crossing: np.ndarray | None = None, start: float | None = None,
                     own_side: bool = False, clear: np.ndarray | None = None
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Soft constraints ``G z <= h`` ((n, m, nz), (n, m)) of all candidates, their
        weights (m,) and the indices of the no-crossing rows (one per sample); ``start``
        [m]: the swing foot's ``SIDE`` offset now, the start of the chord a bent swing
        keeps near (``None``: no knot, no band); ``own_side``: the free landing (crossing
        0, or every candidate without ``crossing``) not across the stance foot at all;
        ``clear`` (n, k): the samples at which a crossover is a foot length clear of the
        stance foot (``None``: its landing; ``threelp.crossovers``)."""
        n, k, _, nz = qz.shape
        side = SIDE @ qz  # (n, k, nz)
        rows = [(self.Cs @ qz).reshape(n, -1, nz), self.Cl @ qz[:, -1], Cc @ qz[:, -1],
                side[:, -1:] / self.h1, side / self.h1]
        weights = [STATE_WEIGHT, STEP_WEIGHT, CAPTURE_ROW_WEIGHT, CROSS_WEIGHT, FEET_WEIGHT]
        # a push that goes on shifts the capture region by its equivalent CoP offset a / w^2
        shift = np.zeros(4) if force is None else \
            np.repeat(force / (self.mass * self.w_lip ** 2), 2) * np.array([1, -1, 1, -1])
        across = self.cross - FEET_MARGIN  # how far across a landing may be [m]
        if own_side:
            across = -FEET_MARGIN if crossing is None else \
                np.where(crossing == 0.0, -FEET_MARGIN, across)
        bounds = [(self.bs[None, None, :] - qc @ self.Cs.T).reshape(n, -1),
                  self.bl - qc[:, -1] @ self.Cl.T,
                  self.bc - qc[:, -1] @ Cc.T - shift / self.h1,
                  ((across - qc[:, -1] @ SIDE) / self.h1)[:, None],
                  (-(self.w_min + FEET_MARGIN) - qc @ SIDE) / self.h1]
        # the CoP box, as stiff soft rows scaled by the box size (the walker clips exactly)
        fin = np.flatnonzero(np.isfinite(lo) & np.isfinite(hi))
        if fin.size:
            span = (hi[fin] - lo[fin])[:, None]
            I = np.eye(nz)[fin] / span
            rows.append(np.broadcast_to(np.concatenate([I, -I]), (n, 2 * fin.size, nz)))
            bounds.append(np.broadcast_to(np.concatenate([hi[fin], -lo[fin]]) /
                                          np.concatenate([span[:, 0], span[:, 0]]),
                                          (n, 2 * fin.size)))
            weights.append(BOX_WEIGHT)
        if crossing is not None:  # variants land clear ahead (+1) / behind (-1) of the foot
            sign = np.sign(crossing)  # the way a crossover is clear: +1 ahead, -1 behind
            if clear is None:
                clear = np.arange(k)[None, :] == k - 1
            need = np.where((sign[:, None] != 0.0) & clear, self.clear + FEET_MARGIN,
                            -UNBOUNDED)
            rows.append(-sign[:, None, None] * (AHEAD @ qz) / self.h1)
            bounds.append((sign[:, None] * (qc @ AHEAD) - need) / self.h1)
            weights.append(FEET_WEIGHT)
        if start is not None:  # the bent swing's path near the chord from start to landing
            f = (np.arange(1, k) / k)[None, :, None]
            band = side[:, :-1] - f * side[:, -1:]  # (n, k - 1, nz)
            sq = qc @ SIDE  # (n, k)
            off = sq[:, :-1] - (1.0 - f[..., 0]) * start - f[..., 0] * sq[:, -1:]
            reach = ARC * self.w_min
            rows.append(np.concatenate([band, -band], axis=1) / self.h1)
            bounds.append(np.concatenate([reach - off, reach + off], axis=1) / self.h1)
            weights.append(STATE_WEIGHT)
        G = np.concatenate(rows, axis=1)
        h = np.concatenate(bounds, axis=1)
        wt = np.concatenate([np.full(r.shape[1], w) for r, w in zip(rows, weights, strict=True)])
        start = sum(r.shape[1] for r in rows[:4])
        return G, h, wt, np.arange(start, start + k)
