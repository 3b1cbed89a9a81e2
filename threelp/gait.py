"""Periodic gaits: the closed-form equality-constrained minimisation of seed 000 eq. (40).

A symmetric gait ``Y = [Q(0), R]`` solves ``D Y = -O M T c`` (``threelp.symmetry``).  On
top of that: the stance foot at the origin, no push (``W = 0``), ``d = +1`` (the stride
starts on the right foot, the left leg swings), the trailing foot at ``X2x(0) = -v T``
(average speed ``v``), a fixed stance-ankle profile (seed 001 sec. 2.3: no lateral ankle
torque, the sagittal CoP moving linearly heel to toe over the stride by ``cop_travel``,
reversed when walking backward) and, optionally, an imposed step width.  Among the
remaining gaits the one with the least ``U_h^T U_h + V_h^T V_h`` is picked.  The
solution is ``Y = Y_p + N delta`` with ``N`` the null space of the constraints and
``delta`` a least-squares solution: linear algebra only, no iterations.

The five scenarios of seed 000 ("Numerical examples") are ``scenario(name, ...)``.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from threelp.body import Body
from threelp.errors import (
    GaitError,
    ParameterError,
    check_array,
    check_instance,
    check_int,
    check_range,
)
from threelp.flow import stride_flow, stride_growth
from threelp.model import Model
from threelp.symmetry import D_matrix

__all__ = [
    "GROWTH_LIMIT",
    "STEP_LENGTH_LIMIT",
    "STEP_WIDTH_LIMIT",
    "Gait",
    "check_gait_request",
    "check_growth",
    "limit_errors",
    "periodic_gait",
    "solve_gait",
]

STEP_LENGTH_LIMIT = 1.0  # x h1: beyond it the linear model is not valid (seed 001 sec. 6.2)
STEP_WIDTH_LIMIT = 0.7  # x h1
MIN_PHASE = 1e-4  # [s]: a shorter double support is none

# Indices in Y = [Q(0) (12), R (13)].
Y_X2 = (0, 1)
Y_X3 = (4, 5)
Y_UH, Y_UA, Y_VH, Y_VA = (12, 13), (14, 15), (16, 17), (18, 19)
Y_W = (20, 21, 22, 23)
Y_D = 24
_HIP = (12, 13, 16, 17)


_SERIALS = itertools.count()


@dataclass(frozen=True, eq=False)
class Gait:
    """A symmetric periodic 3LP gait, starting a stride on the right foot (``d = +1``).

    ``Q0`` (12) is the state at the start of double support in the slope frame with the
    stance foot at the origin; ``R = [U V W d]`` (13).  ``t_ds``, ``t_ss`` [s].
    """

    model: Model
    t_ds: float
    t_ss: float
    Q0: np.ndarray = field(repr=False)
    R: np.ndarray = field(repr=False)
    speed: float = 0.0
    name: str = "periodic"
    serial: int = field(init=False, repr=False)  # unique per gait: keys its controllers

    def __post_init__(self) -> None:
        check_instance("model", self.model, Model)
        for name, n in (("Q0", 12), ("R", 13)):
            a = check_array(name, getattr(self, name), shape=(n,)).copy()
            a.setflags(write=False)  # immutable: gaits are shared (memoized) values
            object.__setattr__(self, name, a)
        for name in ("t_ds", "t_ss", "speed"):
            object.__setattr__(self, name, check_range(name, getattr(self, name)))
        if not isinstance(self.name, str):
            raise ParameterError("name", self.name, reason="a string")
        object.__setattr__(self, "serial", next(_SERIALS))

    @property
    def t_stride(self) -> float:
        """Duration of one stride (one step: double + single support) [s]."""
        return self.t_ds + self.t_ss

    @property
    def step_frequency(self) -> float:
        """Steps per second [1/s]."""
        return 1.0 / self.t_stride

    @property
    def ds_fraction(self) -> float:
        return self.t_ds / self.t_stride

    @property
    def step_length(self) -> float:
        """Sagittal distance between the feet at heel strike [m] (signed: < 0 backward)."""
        return float(self.Q0[4] - self.Q0[0])

    @property
    def step_width(self) -> float:
        """Lateral distance between the feet [m]."""
        return float(abs(self.Q0[1] - self.Q0[5]))

    @property
    def U(self) -> np.ndarray:
        return self.R[0:4]

    @property
    def V(self) -> np.ndarray:
        return self.R[4:8]

    def residual(self) -> float:
        """``|D Y + O M T c|``: how far the gait is from exact periodic symmetry."""
        D, r = D_matrix(self.model, self.t_ds, self.t_ss)
        return float(np.linalg.norm(D @ np.concatenate([self.Q0, self.R]) - r))

    def state(self, t: float) -> np.ndarray:
        """The nominal state ``Q(t)`` (12) at stride time ``0 <= t <= t_stride`` [s]."""
        A, B, c = stride_flow(self.model, self.t_ds, self.t_ss).transition(t)
        return A @ self.Q0 + B @ self.R + c

    def _ramp(self, t: float) -> float:
        """``(t - t_ds) / t_ss`` clipped at 0: the single-support ramp at stride time ``t``."""
        t = check_range("t", t, 0.0, self.t_stride * (1 + 1e-12), "s")
        return max(t - self.t_ds, 0.0) / self.t_ss

    def hip_torque(self, t: float) -> np.ndarray:
        """Swing-hip torque ``[sag, lat]`` [N m] in single support at stride time ``t``.

        In double support the input ramps of eqs. (15)-(18) apply; the full set of torques
        at any time is in ``threelp.wrench``.
        """
        return self.R[0:2] + self._ramp(t) * self.R[4:6]

    def ankle_torque(self, t: float) -> np.ndarray:
        """Stance-ankle torque ``[sag, lat]`` [N m] in single support at stride time ``t``."""
        return self.R[2:4] + self._ramp(t) * self.R[6:8]

    def check(self, tol: float = 1e-8) -> None:
        """Raise ``GaitError`` unless the gait is periodic and inside the geometric limits."""
        tol = check_range("tol", tol, 0.0, None, open_low=True)
        scale = max(1.0, float(np.linalg.norm(self.R[:8])) / (self.model.weight * 0.01))
        if not self.residual() <= tol * scale:
            raise GaitError(f"gait is not periodic (residual {self.residual():.3g})")
        limit_errors(self)


def limit_errors(gait: Gait) -> None:
    """Raise ``GaitError`` if the gait's step length or width, or the pelvis or swing foot
    over the stride (sampled at 13 times), is beyond the model limits."""
    h1 = gait.model.body.h1
    if abs(gait.step_length) > STEP_LENGTH_LIMIT * h1 * (1 + 1e-9):
        raise GaitError(
            f"step length {abs(gait.step_length):.3f} m exceeds {STEP_LENGTH_LIMIT:g} h1 = "
            f"{STEP_LENGTH_LIMIT * h1:.3f} m: lower the speed or raise the step frequency",
            "speed", gait.speed)
    if gait.step_width > STEP_WIDTH_LIMIT * h1 * (1 + 1e-9):
        raise GaitError(
            f"step width {gait.step_width:.3f} m exceeds {STEP_WIDTH_LIMIT:g} h1 = "
            f"{STEP_WIDTH_LIMIT * h1:.3f} m: raise the step frequency or impose a width",
            "step_frequency", 1.0 / gait.t_stride)
    X = np.array([gait.state(t)[0:6] for t in np.linspace(0.0, gait.t_stride, 13)])
    over = np.abs(X[:, 2] - X[:, 4]).max()  # pelvis ahead of / behind the stance foot
    reach = np.abs(X[:, 0] - X[:, 2]).max()  # swing foot from the hip
    worst = max(over, reach)
    if worst > STEP_LENGTH_LIMIT * h1 * (1 + 1e-9):
        what = "pelvis from the stance foot" if over >= reach else "swing foot from the hip"
        raise GaitError(
            f"{what} reaches {worst:.3f} m over the stride, which exceeds {STEP_LENGTH_LIMIT:g} "
            f"h1 = {STEP_LENGTH_LIMIT * h1:.3f} m (slope and torso angle shift the pelvis): lower "
            "the speed or raise the step frequency", "speed", gait.speed)


def _scales(model: Model) -> np.ndarray:
    """Unit scales of the entries of Y: [m], [m/s], [N m], [N], 1."""
    h, g = model.body.h1, model.gravity
    v = math.sqrt(g * h)
    tq = model.weight * h
    s = np.ones(25)
    s[0:6] = h
    s[6:12] = v
    s[12:20] = tq
    s[20:22] = model.weight
    s[22:24] = tq
    return s


def solve_gait(model: Model, t_ds: float, t_ss: float, fixed: dict[int, float],
               cost: np.ndarray, name: str = "periodic", speed: float = 0.0) -> Gait:
    """Minimise ``|cost @ Y|^2`` subject to ``D Y = r`` and ``Y[i] = fixed[i]``.

    The general solver behind ``periodic_gait`` and the scenarios: ``cost`` has 25 columns.
    Raises ``GaitError`` if the constraints are inconsistent.
    """
    check_instance("model", model, Model)
    cost = check_array("cost", cost, shape=(-1, 25))
    fixed = {check_int("fixed index", i, 0, 24): check_range(f"fixed[{i}]", v)
             for i, v in dict(fixed).items()}
    D, r = D_matrix(model, t_ds, t_ss)
    check_growth(model, t_ds, t_ss)
    sc = _scales(model)
    idx = sorted(fixed)
    Sel = np.zeros((len(idx), 25))
    Sel[np.arange(len(idx)), idx] = 1.0
    Ac = np.vstack([D, Sel]) * sc  # in scaled unknowns y = Y / sc
    rhs = np.concatenate([r, [fixed[i] for i in idx]])
    row_scale = np.maximum(np.linalg.norm(Ac, axis=1), 1e-300)
    Ac, rhs = Ac / row_scale[:, None], rhs / row_scale
    none = GaitError(f"no symmetric gait with t_ds = {t_ds:.4g} s, t_ss = {t_ss:.4g} s "
                     "under these constraints", "step_frequency", 1.0 / (t_ds + t_ss))
    try:
        U_, s, Vt = np.linalg.svd(Ac)
        tol = 1e-10 * s[0]
        rank = int(np.sum(s > tol))
        yp = Vt[:rank].T @ ((U_[:, :rank].T @ rhs) / s[:rank])
        Nsp = Vt[rank:].T
        y = yp
        if Nsp.shape[1]:
            Cs = cost * sc
            y = yp + Nsp @ np.linalg.lstsq(Cs @ Nsp, -Cs @ yp, rcond=1e-12)[0]
    except np.linalg.LinAlgError as err:
        raise none from err
    if not (np.all(np.isfinite(y)) and np.linalg.norm(Ac @ y - rhs)
            <= 1e-8 * max(1.0, np.linalg.norm(rhs))):
        raise none
    Y = y * sc
    Y[idx] = [fixed[i] for i in idx]  # exact where imposed (they hold to round-off anyway)
    return Gait(model, float(t_ds), float(t_ss), Y[:12].copy(), Y[12:].copy(), speed, name)


GROWTH_LIMIT = 20.0  # largest w_ss t_ss + w_ds t_ds of a gait (e^20 = 5e8)


def check_growth(model: Model, t_ds: float, t_ss: float) -> None:
    """Raise ``GaitError`` if a stride is too long for ``model``: over the stride its
    fastest mode grows by ``e^(w_ss t_ss + w_ds t_ds)``; beyond ``e^GROWTH_LIMIT`` the
    periodic solve and the controller's Riccati equation lose their precision in floating
    point (singular systems, unstable gains)."""
    growth = stride_growth(model, t_ds, t_ss)
    if growth > GROWTH_LIMIT:
        T = t_ds + t_ss
        f_min = growth / (GROWTH_LIMIT * T)
        raise GaitError(
            f"a stride of {T:.3g} s is too long for this body and gravity: its fastest mode "
            f"grows by e^{growth:.1f} over the stride, beyond the e^{GROWTH_LIMIT:g} that "
            f"floating point resolves; raise the step frequency above {f_min:.3g} steps/s",
            "step_frequency", 1.0 / T)


SPEED_RANGE = (-20.0, 20.0)  # [m/s]
STEP_FREQUENCY_RANGE = (0.05, 20.0)  # [steps/s]
DS_FRACTION_RANGE = (0.0, 0.8)  # double support over the step


def check_gait_request(speed: float, step_frequency: float, ds_fraction: float,
                       step_width: float | None, h1: float) -> tuple[float, float, float,
                                                                     float | None]:
    """Validated ``(speed, step_frequency, ds_fraction, step_width)`` of a gait request for
    a body of pelvis height ``h1`` [m] (``ParameterError`` naming the argument)."""
    return (check_range("speed", speed, *SPEED_RANGE, "m/s"),
            check_range("step_frequency", step_frequency, *STEP_FREQUENCY_RANGE, "steps/s"),
            check_range("ds_fraction", ds_fraction, *DS_FRACTION_RANGE, ""),
            None if step_width is None else
            check_range("step_width", step_width, 0.0, STEP_WIDTH_LIMIT * h1, "m"))


def _timing(f: float, ds: float) -> tuple[float, float]:
    T = 1.0 / f
    t_ds = ds * T if ds * T >= MIN_PHASE else 0.0
    return t_ds, T - t_ds


COP_TRAVEL_FRACTION = 0.6  # nominal heel-to-toe CoP travel as a share of the foot (l5 = 0.6 l)


def default_cop_travel(body: Body, speed: float, t_stride: float) -> float:
    """Sagittal CoP travel over a stride [m]: ``min(|v| T / 2, 0.6 l)`` (seed 001; DESIGN.md's
    l5 = 0.6 l leaves the controller 0.2 l of CoP authority at heel and toe)."""
    return min(abs(speed) * t_stride / 2.0, COP_TRAVEL_FRACTION * body.foot_length)


def periodic_gait(model: Model, *, speed: float, step_frequency: float, ds_fraction: float,
                  step_width: float | None = None, cop_travel: float | None = None,
                  check_limits: bool = True) -> Gait:
    """The periodic gait of ``model`` at ``speed`` [m/s] (negative: backward),
    ``step_frequency`` [steps/s] and ``ds_fraction`` (double support over the step, 0..0.8).

    ``step_width`` [m]: ``None`` for the natural width, else imposed.  ``cop_travel`` [m]:
    sagittal CoP travel heel to toe during the stride (default ``min(|v| T / 2, 0.6 foot
    length)``).  Raises ``GaitError`` naming the parameter if no such gait exists or it
    leaves the geometric limits (step length ``1.0 h1``, width ``0.7 h1``) while
    ``check_limits``.
    """
    check_instance("model", model, Model)
    speed, f, ds, step_width = check_gait_request(speed, step_frequency, ds_fraction,
                                                  step_width, model.body.h1)
    check_instance("check_limits", check_limits, (bool, np.bool_))
    t_ds, t_ss = _timing(f, ds)
    T = t_ds + t_ss
    if check_limits and abs(speed) * T > STEP_LENGTH_LIMIT * model.body.h1:
        raise GaitError(
            f"step length |speed| / step_frequency = {abs(speed) * T:.3f} m exceeds "
            f"{STEP_LENGTH_LIMIT:g} h1 = {STEP_LENGTH_LIMIT * model.body.h1:.3f} m: lower the "
            f"speed below {STEP_LENGTH_LIMIT * model.body.h1 / T:.2f} m/s or raise the "
            "step frequency", "speed", speed)
    travel = default_cop_travel(model.body, speed, T) if cop_travel is None else \
        check_range("cop_travel", cop_travel, 0.0, 2 * model.body.foot_length, "m")
    sign = 1.0 if speed >= 0 else -1.0
    N = model.normal_load
    fixed = {4: 0.0, 5: 0.0, 20: 0.0, 21: 0.0, 22: 0.0, 23: 0.0, Y_D: 1.0,
             0: -speed * T,
             14: -sign * N * travel / 2, 15: 0.0, 18: sign * N * travel, 19: 0.0}
    if step_width is not None:
        fixed[1] = step_width
    cost = np.zeros((4, 25))
    cost[np.arange(4), _HIP] = 1.0
    gait = solve_gait(model, t_ds, t_ss, fixed, cost, "periodic", speed)
    if check_limits:
        limit_errors(gait)
    return gait
