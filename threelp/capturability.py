"""N-step capturability of the linear inverted pendulum (Koolen et al. 2012), the physical
limit of push recovery for a body, gait and step limits.

Along each horizontal axis the pendulum of the pelvis obeys ``xddot = w^2 (x - p) + a``
(``w`` the rate of the 3LP's double-support mode, ``p`` the CoP, ``a = F / M`` a push),
so its capture point ``xi = x + xdot / w`` moves as

    xi(t) = (xi(0) - p + a / w^2) e^(w t) + p - a / w^2                       (1)

with ``p`` and ``a`` constant.  A stance lasts ``T = t_ds + tau`` (its double support, then
single support), ``tau`` in the walker's timing window; the CoP stays in the foot box
``[p_lo, p_hi]`` around the ankle; a step moves the foot by ``Delta`` inside the step
limits (sagittal ``+-h1``; lateral the swing foot's own side up to ``0.7 h1`` and across the
stance foot by at most ``cross`` [m], see ``limits``).

Double support moves the load: in the 3LP's double support the pelvis pivots on the
trailing foot at the start and on the leading foot at the end, linearly in time (the rows
of ``C_X^ds`` interpolate between the feet, DESIGN facts), so the pendulum's CoP ramps from
the old foot's to the new foot's over ``t_ds``.  With a ramp ``p(t) = p_a + (t / D)(p_b -
p_a)`` the error ``e = x - p + a / w^2`` still obeys ``e'' = w^2 e`` (``p'' = 0``), with
``e' = v - (p_b - p_a) / D``, so every stance stays closed form.  On the capture point it
acts as if a step ``Delta`` were shorter by ``kappa Delta``,

    kappa = w e^(-w D) int_0^D e^(w u) u / D du = 1 - (1 - e^(-w D)) / (w D)   (2)

(``transfer_loss``): at a landing the capture point is judged by its *effective* offset
``beta = b + kappa Delta`` from the new foot (``b = xi - foot``), and the step ranges of the
recursion below shrink by ``1 - kappa``.  Koolen et al.'s model moves the load at the
landing (``D = 0``, ``kappa = 0``), an optimistic reading of walking with double support
(``CaptureLimits.transfer = False`` gives it back, for comparison).

Capture regions (in effective capture-point offsets from the stance foot, no push): ``C_0``
is the foot box (the CoP can hold the capture point there) and

    C_k = union_T [ (c_lo + (1 - kappa) D_lo - p_lo) e^(-w T) + p_lo,
                    (c_hi + (1 - kappa) D_hi - p_hi) e^(-w T) + p_hi ]

with ``[c_lo, c_hi] = C_(k-1)`` of the next stance (eq. (1) backwards over a stance of ``T``
with its double support, the extremes of ``p`` and ``Delta`` bounding the interval);
laterally the two feet alternate, so there are two families of regions, one per stance
side.  The regions grow to a fixed point, the infinite-step capture region: outside it no
sequence of steps within the limits stops the pendulum, inside it some does (for this
pendulum the viability kernel of walking).

``capture_regions`` gives those intervals; ``reachable`` propagates the interval of capture
points the pendulum can reach through a push (forward, eq. (1) with the CoP at the box
ends, a step subtracting the step range) for given landing times; ``capturable`` says whether
some timing on a grid keeps the capture point inside the capture region once the push is
over; ``largest_push`` bisects the push magnitude for a direction, duration and onset.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from threelp.errors import check_array, check_instance, check_int, check_range
from threelp.gait import STEP_LENGTH_LIMIT, STEP_WIDTH_LIMIT, Gait

__all__ = ["CROSS", "FOOT_WIDTH", "MIN_SWING", "TIMING_RANGE", "CaptureLimits", "capturable",
           "capture_regions", "landing_offset", "largest_impulse", "largest_push", "limits",
           "timing_window", "transfer_loss", "unit_direction"]

TIMING_RANGE = (0.5, 1.5)  # single support as a share of the gait's t_ss
MIN_SWING = 0.2  # [s] quickest swing of an adult (h1 = 0.891 m, g = 9.81); scales sqrt(h1/g)
FOOT_WIDTH = 0.4  # x foot length: feet closer than this collide where they overlap
CROSS = 0.8  # x foot length: how far a swing foot may land across the stance foot (20 cm)
_ADULT_TIME = math.sqrt(0.891 / 9.81)


def timing_window(h1: float, g: float, t_ss: float) -> tuple[float, float]:
    """The single-support durations [s] a person can take, ``[max(MIN_SWING scaled,
    0.5 t_ss), 1.5 t_ss]`` (the lower end never above the upper)."""
    lo = max(MIN_SWING * math.sqrt(h1 / g) / _ADULT_TIME, TIMING_RANGE[0] * t_ss)
    hi = TIMING_RANGE[1] * t_ss
    return min(lo, hi), hi



@dataclass(frozen=True)
class CaptureLimits:
    """The pendulum and its limits: ``w`` [1/s], stance durations ``T_lo..T_hi`` [s]
    (double + single support), CoP boxes ``cop`` (2, 2) [m] (``[[x_lo, x_hi], [y_lo, y_hi]]``
    around the ankle), sagittal steps ``+-step_x`` [m], lateral steps from ``-cross`` to
    ``step_y`` [m] on the swing foot's own side, total mass [kg], the nominal capture-point
    offset at the start of a stance ``b_nom`` (2,) [m] and stance duration ``T_nom`` [s]."""

    w: float
    T_lo: float
    T_hi: float
    cop: np.ndarray
    step_x: float
    step_y: float
    cross: float
    mass: float
    t_ds: float
    T_nom: float
    transfer: bool = True  # the load moves over double support (False: at the landing)

    @property
    def kappa(self) -> float:
        """The share of a step the double-support load transfer costs (eq. (2))."""
        return transfer_loss(self.w, self.t_ds) if self.transfer else 0.0


def transfer_loss(w: float, t_ds: float) -> float:
    """``kappa = 1 - (1 - e^(-w D)) / (w D)`` (module eq. (2)) for the pendulum rate ``w``
    [1/s] and a double support of ``D = t_ds`` [s]; 0 without double support."""
    x = w * t_ds
    if x < 1e-8:
        return 0.5 * x
    return 1.0 - (-math.expm1(-x)) / x


def landing_offset(lim: CaptureLimits) -> np.ndarray:
    """(2, 12): the effective capture-point offset from the landing foot per axis, linear
    in the 3LP state at the landing (right-stance frame: ``X2`` the landing foot, ``x1``
    the pelvis, ``X3`` the stance foot): ``x1 + x1dot / w - X2 + kappa (X2 - X3)`` (the
    load moves over the double support that follows, eq. (2))."""
    C = np.zeros((2, 12))
    for k in range(2):
        C[k, [2 + k, 8 + k, k, 4 + k]] = [1.0, 1.0 / lim.w, lim.kappa - 1.0, -lim.kappa]
    return C


def limits(gait: Gait, *, transfer: bool = True, crossover: bool = True) -> CaptureLimits:
    """The capture limits of ``gait``'s body and step limits (the walker's own: timing
    window, CoP box, step length and width, a crossed landing at most ``CROSS`` foot
    lengths across); ``transfer``: the load moves over the gait's double support (else at
    the landing, Koolen et al.'s model); ``crossover=False``: every step lands at least a
    foot width (``FOOT_WIDTH`` foot lengths) on its own side, side-steps only (what the
    3LP swing can do toward the stance foot, ``threelp.step_limits``)."""
    check_instance("gait", gait, Gait)
    check_instance("transfer", transfer, bool)
    check_instance("crossover", crossover, bool)
    m = gait.model
    from threelp.flow import stride_flow

    flow = stride_flow(m, gait.t_ds, gait.t_ss)
    lam = flow.ds.lam if flow.ds is not None else flow.ss.lam
    w = math.sqrt(float(np.min(lam[lam > 0])))
    lo, hi = timing_window(m.body.h1, m.gravity, gait.t_ss)
    L = m.body.foot_length
    cop = np.array([[-0.5 * L, 0.5 * L], [-0.2 * L, 0.2 * L]])
    h1 = m.body.h1
    return CaptureLimits(w, gait.t_ds + lo, gait.t_ds + hi, cop, STEP_LENGTH_LIMIT * h1,
                         STEP_WIDTH_LIMIT * h1,
                         CROSS * L if crossover else -(FOOT_WIDTH * L), m.body.mass,
                         gait.t_ds, gait.t_stride, transfer)


def _steps(lim: CaptureLimits, axis: int, side: int, scale: float = 1.0
           ) -> tuple[float, float]:
    """Step range ``(D_lo, D_hi)`` [m] of the foot that swings from a stance on ``side``
    (+1: the right foot stands, the left swings to +y), times ``scale``."""
    if axis == 0:
        return -scale * lim.step_x, scale * lim.step_x
    return (-scale * lim.cross, scale * lim.step_y) if side > 0 else \
        (-scale * lim.step_y, scale * lim.cross)


def _backward(c: tuple[float, float], d: tuple[float, float], p: np.ndarray, w: float,
              T_lo: float, T_hi: float) -> tuple[float, float]:
    """``C_k`` from the next stance's ``C_(k-1) = c`` (module docstring)."""
    lo = min((c[0] + d[0] - p[0]) * math.exp(-w * T) + p[0] for T in (T_lo, T_hi))
    hi = max((c[1] + d[1] - p[1]) * math.exp(-w * T) + p[1] for T in (T_lo, T_hi))
    return lo, hi


def capture_regions(lim: CaptureLimits, steps: int = 40) -> np.ndarray:
    """``(2, 2, 2)``: for axis (x, y) and stance side (right, left) the infinite-step capture
    interval ``[lo, hi]`` [m] of effective capture-point offsets ``beta`` from the stance
    foot at its landing (module docstring; ``steps`` backward passes, the regions converge
    geometrically)."""
    check_instance("lim", lim, CaptureLimits)
    steps = check_int("steps", steps, 1, 10_000)
    out = np.zeros((2, 2, 2))
    for axis in (0, 1):
        p = lim.cop[axis]
        C = {1: (float(p[0]), float(p[1])), -1: (float(p[0]), float(p[1]))}
        for _ in range(steps):
            C = {side: _backward(C[-side], _steps(lim, axis, side, 1.0 - lim.kappa), p,
                                 lim.w, lim.T_lo, lim.T_hi) for side in (1, -1)}
        out[axis, 0], out[axis, 1] = C[1], C[-1]
    return out


def _advance(x: np.ndarray, v: np.ndarray, p: np.ndarray, r: np.ndarray, s: float, w: float,
             dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Affine forms (coefficients over the LP variables, constant last) of the position and
    velocity after ``dt`` [s] with the CoP form ``p + r t`` (``r`` its rate, zero outside a
    double support) and push offset ``s = a / w^2``: with ``e = x - p + s``,
    ``x' = p + r dt - s + ch e + sh / w (v - r)``, ``v' = r + w sh e + ch (v - r)``."""
    ch, sh = math.cosh(w * dt), math.sinh(w * dt)
    e = x - p
    e[-1] += s
    u = v - r
    xn = p + dt * r + ch * e + sh / w * u
    xn[-1] -= s
    return xn, r + w * sh * e + ch * u


def capturable(lim: CaptureLimits, state: np.ndarray, side: int, t_now: float,
               elapsed: float, push: tuple[np.ndarray, float, float], *, steps: int = 4,
               grid: int = 6, rear: np.ndarray | None = None) -> bool:
    """Whether some landing times (the first on a ``grid`` of the timing window, the second
    from four durations, the rest the quickest) with CoPs in the feet and footholds in the
    step limits capture the pendulum: ``state`` (2, 2) = CoM position and velocity per axis
    relative to the stance foot on ``side`` at stride time ``t_now`` [s] (``elapsed`` [s]
    of single support gone), a push ``(force (2,) [N], start, end)`` in the same clock;
    ``rear`` (2,) [m]: the trailing foot from the stance foot while the load still moves to
    the stance foot (``t_now < t_ds``; ``None``: it is on the stance foot).

    Every stance starts with the double support's load transfer (module docstring, unless
    ``lim.transfer`` is off).  Captured: the capture point inside the CoP box of the last
    foot after ``steps`` landings.  Along the way the pelvis stays within ``h1``
    (sagittal) and ``0.7 h1`` (lateral) of the stance foot at the ends and the middle of
    every stance and of the push, and every new foot lands within ``h1`` of the CoM (the
    leg's reach).  A linear program per timing (``scipy.optimize.linprog``)."""
    first = [lim.t_ds + tau for tau in np.linspace(lim.T_lo - lim.t_ds, lim.T_hi - lim.t_ds,
                                                   grid) if tau >= elapsed + 0.02]
    if not first:
        first = [lim.t_ds + elapsed + 0.02]
    second = np.linspace(lim.T_lo, lim.T_hi, 4)
    rear = None if rear is None or t_now >= lim.t_ds or not lim.transfer else rear
    for T0 in first:
        for T1 in second:
            if _timing_feasible(lim, state, side, t_now, push, T0, T1, steps, rear):
                return True
    return False


class _Program:
    """The rows ``A z <= b`` of one timing's linear program."""

    def __init__(self) -> None:
        self.rows: list[np.ndarray] = []
        self.rhs: list[float] = []

    def le(self, form: np.ndarray, bound: float) -> None:
        """``form . [z, 1] <= bound``."""
        self.rows.append(form[:-1])
        self.rhs.append(bound - form[-1])

    def box(self, form: np.ndarray, lo: float, hi: float) -> None:
        self.le(form, hi)
        self.le(-form, -lo)


def _timing_feasible(lim: CaptureLimits, state: np.ndarray, side: int, t_now: float,
                     push: tuple[np.ndarray, float, float], T0: float, T1: float,
                     steps: int, rear: np.ndarray | None) -> bool:
    from scipy.optimize import linprog

    landings = [T0, T0 + T1] + [T0 + T1 + k * lim.T_lo for k in range(1, steps - 1)]
    n1 = 2 * steps + 2  # per axis: the rear foot's CoP, p_0..p_N, f_1..f_N
    lp = _Program()
    for axis in (0, 1):
        _axis_rows(lp, lim, axis, state[:, axis], side, t_now, push, landings,
                   None if rear is None else float(rear[axis]), axis * n1, 2 * n1)
    res = linprog(np.zeros(2 * n1), A_ub=np.array(lp.rows), b_ub=np.array(lp.rhs),
                  bounds=[(None, None)] * (2 * n1), method="highs")
    return res.status == 0


def _axis_rows(lp: _Program, lim: CaptureLimits, axis: int, x0: np.ndarray, side: int,
               t_now: float, push: tuple[np.ndarray, float, float], landings: list[float],
               rear: float | None, off: int, nv: int) -> None:
    """One axis's rows: the stances from ``t_now`` through ``len(landings)`` landings."""
    steps = len(landings)
    F, t0, t1 = push
    unit = np.eye(nv + 1)
    P = [unit[off + 1 + k] for k in range(steps + 1)]
    Fo = [np.zeros(nv + 1)] + [unit[off + steps + 2 + k] for k in range(steps)]
    cop = lim.cop[axis]
    if rear is not None:  # the load still moves from the trailing foot
        back = unit[nv] * rear
        lp.box(unit[off] - back, cop[0], cop[1])
        prev, ds = unit[off], (0.0, lim.t_ds)
    else:
        prev, ds = None, None
    x, v = unit[nv] * x0[0], unit[nv] * x0[1]
    limit = (lim.step_x if axis == 0 else lim.step_y) * 0.98
    a = F[axis] / lim.mass / lim.w ** 2
    t, s = t_now, side
    starts = [t_now, *landings]
    for k in range(steps + 1):
        foot = Fo[k]
        lp.box(P[k] - foot, cop[0], cop[1])  # CoP in the foot box
        end = landings[k] if k < steps else starts[k] + lim.T_nom
        cuts = [c for c in (t0, t1, *(ds or ())) if t < c < end]
        marks = sorted({t, end, 0.5 * (t + end), *cuts})
        for m0, m1 in itertools.pairwise(marks):
            if ds is not None and ds[0] <= m0 < ds[1]:  # the CoP ramps prev -> P[k]
                rate = (P[k] - prev) / (ds[1] - ds[0])
                p = prev + (m0 - ds[0]) * rate
            else:
                rate, p = np.zeros(nv + 1), P[k]
            x, v = _advance(x, v, p, rate, a if t0 <= m0 < t1 else 0.0, lim.w, m1 - m0)
            lp.box(x - foot, -limit, limit)
        if k == steps:  # captured: the capture point in the last foot's box
            lp.box(x + v / lim.w - foot, cop[0], cop[1])
            break
        nxt = Fo[k + 1]
        lp.box(nxt - foot, *_steps(lim, axis, s))
        reach = lim.step_x * 0.98  # the new foot within the leg's reach of the CoM
        lp.box(nxt - x, -reach, reach)
        t, s = end, -s
        prev, ds = P[k], ((end, end + lim.t_ds) if lim.transfer and lim.t_ds > 0 else None)


def largest_push(gait: Gait, direction: np.ndarray, duration: float, onset: float,
                 *, high: float | None = None, tol: float = 0.01, transfer: bool = True,
                 lim: CaptureLimits | None = None) -> float:
    """The largest push impulse [N s] along ``direction`` (2,) of ``duration`` [s] starting at
    ``onset`` (share of the stride, 0..1) from ``gait``'s periodic state for which the
    pendulum can still be captured (``capturable``), by bisection on the force to ``tol``
    of the answer.  ``high`` [N]: the largest force tried (default 10 x weight);
    ``transfer``: the load moves over double support (``limits``); ``lim``: other limits
    (e.g. no crossover) instead of ``limits(gait, transfer=transfer)``."""
    check_instance("gait", gait, Gait)
    u = unit_direction(direction)
    duration = check_range("duration", duration, 0.0, 5.0, "s", open_low=True)
    onset = check_range("onset", onset, 0.0, 1.0)
    if lim is None:
        lim = limits(gait, transfer=transfer)
    else:
        check_instance("lim", lim, CaptureLimits)
    t_now = onset * gait.t_stride
    Q = gait.state(t_now)
    b = gait.model.body
    com = Q[2:4] + (b.m2 / b.mass) * ((Q[0:2] - Q[2:4]) + (Q[4:6] - Q[2:4])) * b.h2 / b.h1
    vel = Q[8:10] + (b.m2 / b.mass) * ((Q[6:8] - Q[8:10]) + (Q[10:12] - Q[8:10])) * b.h2 / b.h1
    state = np.array([com - Q[4:6], vel])
    elapsed = max(t_now - gait.t_ds, 0.0)
    hi = 10.0 * gait.model.weight if high is None else check_range("high", high, 0.0, None)

    def ok(f: float) -> bool:
        return capturable(lim, state, 1, t_now, elapsed, (f * u, t_now, t_now + duration),
                          rear=Q[0:2] - Q[4:6])

    return largest_impulse(ok, hi, duration, tol)


def unit_direction(direction: np.ndarray) -> np.ndarray:
    """``direction`` (2,) checked (finite, not zero) and scaled to length 1."""
    u = check_array("direction", direction, shape=(2,))
    if not np.linalg.norm(u) > 0:
        check_range("|direction|", 0.0, 0.0, None, open_low=True)
    return u / np.linalg.norm(u)


def largest_impulse(ok: Callable[[float], bool], high: float, duration: float,
                    tol: float) -> float:
    """The largest push impulse [N s] ``f duration`` with ``ok(f)`` for a force ``f`` [N]
    in ``[0, high]``, by bisection on the force to ``tol`` of the answer (``ok`` taken to
    be monotone: true up to a force, false beyond); 0 if ``ok(0)`` fails."""
    lo, hi = 0.0, high
    if not ok(lo):
        return 0.0
    if ok(hi):
        return hi * duration
    while hi - lo > tol * max(lo, 1.0):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo * duration
