"""The 3LP's own push bound: can any plan of the walker's inputs survive a push?

``threelp.capturability`` bounds push recovery with the linear inverted pendulum (Koolen
et al.'s N-step capturability, the load transfer counted); the walker (``threelp.stepping``)
is a one-landing planner on the 3LP.  Between the two sits the question this module
answers: for the 3LP itself, with the walker's input family and limits, is there *any*
input sequence over the next ``strides`` strides that survives a push known in advance?

Per stride ``k`` the inputs are the walker's: the correction ``dU_k`` (8: hip and ankle,
constant and ramp) and the swing hip's knot ramp ``W_k`` (2; ``threelp.swing_knot``,
at the walker's knot time); the landing time ``tau_k`` is one of ``TIMINGS`` points of
the timing window (an outer enumeration, since time enters the flows non-linearly).  For
fixed timings every state is affine in the inputs (the closed-form flows composed over
the push's end, the knot and the landings), so feasibility is a mixed-integer linear
program (``scipy.optimize.milp``):

- at ``SAMPLES`` points of every single support the walker's fall limits
  (``threelp.walker_falls``): the pelvis within the step length / width limits of the
  stance foot, the swing foot within the leg's reach from the pelvis;
- the feet never pass through each other: at every sample the swing foot is at least a
  foot width beside the stance foot on its own side, or a foot length ahead of it, or a
  foot length behind it (one binary per choice and sample, big-M rows);
- every landing at rest (the swing foot's velocity zero), within the step limits and at
  most ``CROSS`` foot lengths across; the stance CoP inside the foot at both ends of
  every single support;
- after the last landing the effective capture point inside the pendulum's capture
  region of the new stance foot (``capturability.capture_regions``, crossovers allowed):
  from there the pendulum bound takes over.

With ``crossover=False`` the question is asked of side-steps only: every swing a foot
width on its own side of the stance foot at every sample (no binaries: a linear program
per timing) and the pendulum's side-step capture region at the end.  Measured on the
default walk (0.2 s pushes toward the stance foot at 0 / 30 / 60 % of the stride): 23 /
34 / 40 N s with side-steps only (35 at 30 % with three strides), 48 / 77 / 76 with
crossovers: the acceptance's 41 N s push at 0 and 30 % needs a crossover (or a landing in
line with the stance foot, a foot length ahead or behind), which the walker takes timed
within the swing (``threelp.crossovers``; every push up to 46 / 47 / 73 N s caught, the
41 N s push at both onsets; with side-steps and crossovers by distance only 26 / 30 / 49).

The push acts on the pelvis in the world frame (mirrored into each stride's right-stance
frame) from the onset for its duration, across landings if it lasts that long.  The
bound is an upper bound on what the walker can do with its inputs (the walker re-plans
and does not know the push in advance).  It is not a recipe: its limits hold at the
samples only, its plans are feasibility answers on the edges of the limits, and its end
condition is the pendulum's.  Walked exactly by the walker from the end of a push (41 N s
toward the stance foot at the stride start, a plan found at 0.2 s), the plan's strides
left the swing foot out of the leg's reach between samples (0.93 m from the hip against
0.89 m), or, re-planned at the next stride start, no two-stride plan was left; with the
limits 3 % inside and the feet a tenth of a foot length clearer the bound barely moves
(47.4 against 48.2 N s).  So where it exceeds the walker it says what the inputs cannot
rule out, not that the 3LP can recover.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp

from threelp.capturability import (
    capture_regions,
    landing_offset,
    largest_impulse,
    limits,
    unit_direction,
)
from threelp.control import mirror_Q
from threelp.errors import check_array, check_instance, check_int, check_range
from threelp.gait import STEP_LENGTH_LIMIT, STEP_WIDTH_LIMIT
from threelp.swing_knot import HIP, Knot, knot_times
from threelp.symmetry import land

if TYPE_CHECKING:
    from threelp.control import TimeProjection

__all__ = ["SAMPLES", "STRIDES", "TIMINGS", "RecoveryPlan", "largest_push_3lp", "recoverable",
           "recovery_plan"]

STRIDES = 2  # strides planned after the push's onset (the pushed one included)
TIMINGS = 5  # landing times per stride over the timing window
SAMPLES = 8  # limit samples per single support (the last is the landing)
BIG = 5.0  # [m] big-M of the feet's either-or rows
NV = 10  # inputs per stride: dU (8) and the knot's W (2)


class _Rows:
    """Rows ``lo <= a v <= hi`` over the inputs ``v`` (and binaries after them)."""

    def __init__(self, n: int) -> None:
        self.n, self.rows, self.lo, self.hi = n, [], [], []

    def add(self, form: np.ndarray, lo: float, hi: float) -> None:
        """``lo <= form[:-1] v + form[-1] <= hi`` for an affine ``form``."""
        row = np.zeros(self.n)
        row[:len(form) - 1] = form[:-1]
        self.rows.append(row)
        self.lo.append(lo - form[-1])
        self.hi.append(hi - form[-1])


def _inputs(nv: int, k: int, knot: float, tau: float, after: bool) -> np.ndarray:
    """(8, nv + 1): ``dR[:8]`` of stride ``k`` as an affine form of the inputs; from the
    knot on the hip's constant and ramp carry ``-(s_k / tau) W`` and ``W``."""
    D = np.zeros((8, nv + 1))
    D[:, NV * k:NV * k + 8] = np.eye(8)
    if after:  # the knot's continuation of the torque, per unit W (Knot.after is linear)
        w = NV * k + 8
        for c in range(2):
            D[:, w + c] = Knot(knot, np.eye(2)[c]).after(np.zeros(8), tau)
    return D


def _stride(ctrl: TimeProjection, A: np.ndarray, k: int, t0: float, tau: float,
            push: tuple[np.ndarray, float, float]) -> tuple[list[np.ndarray], float]:
    """The affine states (12, nv + 1) at the samples of stride ``k`` from stride time
    ``t0`` with single support ``tau``, and the knot time; ``push`` = (force [N] in this
    stride's frame, on, off [s] in stride time)."""
    pl, R = ctrl.planner, ctrl.gait.R
    t_ds = pl.t_ds
    s0 = max(t0 - t_ds, 0.0)
    samples = t_ds + s0 + (tau - s0) * np.arange(1, SAMPLES + 1) / SAMPLES
    sk = float(knot_times(s0, np.array([tau]), pl.r_min)[0])
    F, on, off = push
    events = sorted({*samples, *(e for e in (t_ds, on, off, t_ds + sk)
                                 if np.isfinite(e) and t0 < e < samples[-1])})
    out, t, nv = [], t0, A.shape[1] - 1
    for e in events:
        if e > t + 1e-12:
            Phi = pl.segment(t, e, tau)
            Y = np.zeros((26, nv + 1))
            Y[:12] = A
            Y[12:25, -1] = R
            Y[12:20] += _inputs(nv, k, sk, tau, np.isfinite(sk) and t >= t_ds + sk - 1e-12)
            if on - 1e-12 <= t and e <= off + 1e-12:
                Y[20:22, -1] += F
            Y[25, -1] = 1.0
            A = Phi @ Y
            t = e
        if np.any(np.abs(samples - e) < 1e-12):
            out.append(A)
    return out, sk, samples - t_ds


def _hip_rows(lp: _Rows, R: np.ndarray, k: int, s: np.ndarray, tau: float, sk: float,
              hip_limit: float) -> None:
    """``|u_h(s)| <= hip_limit`` [N m] per axis at the single-support times ``s`` [s]: the
    gait's hip input and the correction, ``U_h + (s / tau) V_h + max(0, s - s_k) / tau W``."""
    base = NV * k
    for sj in s:
        for a in range(2):
            row = np.zeros(lp.n + 1)
            row[base + HIP[0][a]] = 1.0
            row[base + HIP[1][a]] = sj / tau
            if np.isfinite(sk):
                row[base + 8 + a] = max(0.0, sj - sk) / tau
            row[-1] = R[HIP[0][a]] + sj / tau * R[HIP[1][a]]
            lp.add(row, -hip_limit, hip_limit)


def _limits(lp: _Rows, ctrl: TimeProjection, states: list[np.ndarray], k: int,
            has_knot: bool, last: bool, region: np.ndarray, offset: np.ndarray,
            binaries: int | None) -> None:
    """Stride ``k``'s rows (module docstring); the binaries of its samples start at
    column ``binaries`` (``None``: side-steps only, the swing foot a foot width on its own
    side at every sample, no binaries)."""
    pl = ctrl.planner
    h1 = pl.h1
    Lx, Ly = STEP_LENGTH_LIMIT * h1, STEP_WIDTH_LIMIT * h1
    for j, A in enumerate(states):
        lp.add(A[2] - A[4], -Lx, Lx)  # pelvis from the stance foot
        lp.add(A[3] - A[5], -Ly, Ly)
        lp.add(A[0] - A[2], -Lx, Lx)  # swing foot from the pelvis
        lp.add(A[1] - A[3], -Lx, Lx)
        if binaries is None:  # side-stepping: beside (own side, +y) at every sample
            lp.add(A[1] - A[5], pl.w_min, np.inf)
            continue
        # beside (own side, +y in the right-stance frame), ahead or behind: one of three
        b = binaries + 3 * j
        for c, form, bound in ((0, A[1] - A[5], pl.w_min), (1, A[0] - A[4], pl.clear),
                               (2, A[4] - A[0], pl.clear)):
            row = np.zeros(lp.n + 1)
            row[:A.shape[1] - 1] = form[:-1]
            row[b + c] = -BIG
            row[-1] = form[-1]
            lp.add(row, bound - BIG, np.inf)
        row = np.zeros(lp.n + 1)
        row[b:b + 3] = 1.0
        lp.add(row, 1.0, np.inf)
    L = states[-1]
    lp.add(L[0] - L[4], -Lx, Lx)  # the landing step
    lp.add(L[1] - L[5], -pl.cross, Ly)
    lp.add(L[6], 0.0, 0.0)  # at rest
    lp.add(L[7], 0.0, 0.0)
    lo, hi = ctrl.cop_bounds()  # the CoP inside the foot at both ends of single support
    base = NV * k
    for i, (c0, c1) in enumerate(((2, None), (3, None), (2, 6), (3, 7))):
        row = np.zeros(lp.n + 1)
        row[base + c0] = 1.0
        if c1 is not None:
            row[base + c1] = 1.0
        lp.add(row, lo[i], hi[i])
    if not has_knot:
        for c in (8, 9):
            row = np.zeros(lp.n + 1)
            row[base + c] = 1.0
            lp.add(row, 0.0, 0.0)
    if last:  # the pendulum catches it from here
        for axis in range(2):
            lp.add(offset[axis] @ L, region[axis, 0], region[axis, 1])


@dataclass(frozen=True)
class RecoveryPlan:
    """A plan that survives: per stride the single support ``taus`` [s], the inputs
    ``inputs`` (strides, 10: ``dR[:8]`` [N m] and the knot's ``W`` [N m]) with the knot
    at single-support time ``knots`` [s] (``nan``: none), and the states it predicts at
    the samples of each single support, ``states`` (strides, SAMPLES, 12), each in its
    stride's right-stance frame."""

    taus: tuple[float, ...]
    inputs: np.ndarray
    knots: np.ndarray
    states: np.ndarray


def _solve(ctrl: TimeProjection, force: np.ndarray, duration: float, onset: float,
           taus: tuple[float, ...], hip_limit: float | None, crossover: bool
           ) -> RecoveryPlan | None:
    """One MILP: the strides with landing times ``taus``."""
    g = ctrl.gait
    n = len(taus)
    nv = NV * n
    nb = 3 * SAMPLES * n if crossover else 0
    lp = _Rows(nv + nb)
    lim = limits(g, crossover=crossover)
    region = capture_regions(lim)[:, 1]  # the left foot stands next (right-stance frame)
    offset = landing_offset(lim)
    t0 = onset * g.t_stride
    A = np.zeros((12, nv + 1))
    A[:, -1] = g.state(t0)
    clock = 0.0  # time since the push began at the stride's start
    forms, knots = [], []
    for k, tau in enumerate(taus):
        start = t0 if k == 0 else 0.0
        F = force * np.array([1.0, (-1.0) ** k])
        push = (F, start - clock, start - clock + duration)
        states, sk, ss = _stride(ctrl, A, k, start, tau, push)
        if hip_limit is not None:
            _hip_rows(lp, g.R, k, ss, tau, sk, hip_limit)
        forms.append(states)
        knots.append(sk)
        _limits(lp, ctrl, states, k, bool(np.isfinite(sk)), k == n - 1, region, offset,
                nv + 3 * SAMPLES * k if crossover else None)
        A = mirror_Q(land(states[-1]).T).T  # landed: the next stride's right-stance frame
        clock += g.t_ds + tau - start
    integrality = np.concatenate([np.zeros(nv), np.ones(nb)])
    bounds = Bounds(np.concatenate([np.full(nv, -np.inf), np.zeros(nb)]),
                    np.concatenate([np.full(nv, np.inf), np.ones(nb)]))
    res = milp(np.zeros(nv + nb), constraints=LinearConstraint(
        np.array(lp.rows), np.array(lp.lo), np.array(lp.hi)), integrality=integrality,
        bounds=bounds)
    if res.status != 0:
        return None
    v = np.append(res.x[:nv], 1.0)
    states = np.array([[A @ v for A in stride] for stride in forms])
    return RecoveryPlan(taus, res.x[:nv].reshape(n, NV), np.array(knots), states)


def recovery_plan(ctrl: TimeProjection, force: np.ndarray, duration: float, onset: float,
                  strides: int = STRIDES, hip_limit: float | None = None, *,
                  crossover: bool = True) -> RecoveryPlan | None:
    """Some plan of ``strides`` strides (``TIMINGS`` landing times each) that survives
    ``force`` [N] (x, y, world frame of the right-stance stride) for ``duration`` [s] from
    ``onset`` (share of the stride) of ``ctrl``'s gait (module docstring), or ``None``.
    ``hip_limit`` [N m]: the swing hip's torque per axis stays within it (``None``: as the
    walker, unbounded); ``crossover=False``: side-steps only (every swing a foot width on
    its own side of the stance foot at every sample, and the pendulum's side-step capture
    region at the end)."""
    force = check_array("force", force, shape=(2,))
    check_instance("crossover", crossover, bool)
    duration = check_range("duration", duration, 0.0, 5.0, "s", open_low=True)
    onset = check_range("onset", onset, 0.0, 0.95)
    strides = check_int("strides", strides, 1, 4)
    if hip_limit is not None:
        hip_limit = check_range("hip_limit", hip_limit, 0.0, None, "N m", open_low=True)
    g, pl = ctrl.gait, ctrl.planner
    s0 = max(onset * g.t_stride - g.t_ds, 0.0)
    lo, hi = pl.window[0], pl.window[1]
    first = np.linspace(max(lo, s0 + pl.r_min), hi, TIMINGS)
    later = np.linspace(lo, hi, TIMINGS)
    grids = [first] + [later] * (strides - 1)
    for taus in product(*grids):
        plan = _solve(ctrl, force, duration, onset, tuple(map(float, taus)), hip_limit,
                      crossover)
        if plan is not None:
            return plan
    return None


def recoverable(ctrl: TimeProjection, force: np.ndarray, duration: float, onset: float,
                strides: int = STRIDES, hip_limit: float | None = None, *,
                crossover: bool = True) -> bool:
    """Whether ``recovery_plan`` finds a plan."""
    return recovery_plan(ctrl, force, duration, onset, strides, hip_limit,
                         crossover=crossover) is not None


def largest_push_3lp(ctrl: TimeProjection, direction: np.ndarray, duration: float,
                     onset: float, *, strides: int = STRIDES, hip_limit: float | None = None,
                     crossover: bool = True, high: float | None = None,
                     tol: float = 0.02) -> float:
    """The largest push impulse [N s] along ``direction`` from which ``recoverable`` finds a
    plan (bisection on the force to ``tol`` of the answer; ``high`` [N] the largest force
    tried, default 3 x weight)."""
    u = unit_direction(direction)
    hi = 3.0 * ctrl.gait.model.weight if high is None else high

    def ok(f: float) -> bool:
        return recoverable(ctrl, f * u, duration, onset, strides, hip_limit,
                           crossover=crossover)

    return largest_impulse(ok, hi, duration, tol)
