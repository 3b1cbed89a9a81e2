"""Energetics of 3LP gaits: kinetic energies, cost of transport, efficiency grids
(seed 000, "Energetics", Figs. 11 and 12).

Energies of a state (slope frame, per axis: sagittal x, lateral y), with the pelvis
velocity ``v1``, feet velocities ``v_X2, v_X3``, ``rho = h2 / h1`` and ``H = h1 cos(slope)``:

    K_torso  = 1/2 m1 v1^2                                    (the torso moves with the pelvis)
    K_leg_i  = 1/2 m2 ((1 - rho) v1 + rho v_Xi)^2 + 1/2 I (v1 - v_Xi)^2 / H^2

Mechanical energy per axis adds what the constant external forces store, sagittally
``E_sag = K_sag + M g sin(slope) c_x - F_drag y_1x`` (``c`` the CoM, ``y_1`` the torso CoM),
``E_lat = K_lat``.  Seed 000 takes "the positive part of the mechanical power" per unit
distance and mass, "positive work on the CoM" (Fig. 12 caption).  The positive work of a
stride is the sum of the positive increments of each axis' energy over the stride (the
authors' code, ``Walking3LP/tools/energetics.m``, ``E3lp``, does the same per axis),

    W+ = sum_j max(0, E_sag(t_j+1) - E_sag(t_j)) + sum_j max(0, E_lat(t_j+1) - E_lat(t_j))

with ``K`` the CoM's kinetic energy ``1/2 M v_c^2`` (``method="com"``, the default: the
external work on the CoM) or the sum over the three pendulums, swing leg included
(``method="kinetic"``, what the authors' later code sums).  On the stand-in human trend
(``human_step_frequency``) the "com" reading gives the Fig. 11 line closest to the
paper's; see ``optimal_ds_on_trend``.
The cost of transport is ``CoT = W+ / (M v T)`` [J / (kg m)] and the efficiency its
inverse [kg m / J] (Fig. 12: "economy").

Grids over speed x step frequency are vectorized per stride timing: the flow maps at the
sample times are computed once per timing and applied to every speed's gait at once.
Every grid function takes ``progress(fraction)`` and caches its result per parameter set.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from threelp.body import Body
from threelp.errors import GaitError, ParameterError
from threelp.flow import stride_flow
from threelp.gait import Gait, periodic_gait
from threelp.model import Model

__all__ = [
    "HUMAN_DS_LINE",
    "PAPER_DS_LINE",
    "EfficiencyGrid",
    "OptimalDoubleSupport",
    "StrideEnergetics",
    "clear_cache",
    "cost_of_transport",
    "efficiency_grid",
    "human_step_frequency",
    "kinetic_energies",
    "optimal_ds_grid",
    "optimal_ds_on_trend",
    "paper_model",
    "stride_energetics",
]

HUMAN_DS_LINE = (-0.09, 0.345)  # eq. (43): t_ds / t_stride = a v + b (humans)
PAPER_DS_LINE = (-0.11, 0.36)  # eq. (44): the paper's 3LP fit
N_SAMPLES = 160  # samples per stride for the positive-work sums
Progress = Callable[[float], None] | None


def paper_model() -> Model:
    """Seed 000's energetics subject: 66 kg, 1.7 m, De Leva proportions (Bertram 2005)."""
    body = Body.human(66.0, 1.7)
    return Model(body.with_(m1=body.m1 * 66.0 / body.mass, m2=body.m2 * 66.0 / body.mass,
                            leg_inertia=body.leg_inertia * 66.0 / body.mass))


def human_step_frequency(speed: np.ndarray | float, height: float = 1.7) -> np.ndarray:
    """The human speed-constrained optimal step frequency [steps/s] at ``speed`` [m/s].

    ``f = 1.85 (v / 1.3)^0.58 sqrt(1.7 / height)``: step length growing like ``v^0.42``
    (Grieve's relation) through 1.85 steps/s at 1.3 m/s for a 1.7 m adult.  Bertram
    (2005)'s curve is not in the paper's text; this is a stand-in with the same trend
    (1.4 steps/s at 0.8 m/s, 2.4 at 2 m/s), documented as such.
    """
    v = np.maximum(np.abs(np.asarray(speed, dtype=float)), 1e-9)
    return 1.85 * (v / 1.3) ** 0.58 * math.sqrt(1.7 / height)


def kinetic_energies(model: Model, Q: np.ndarray) -> dict[str, np.ndarray]:
    """Kinetic energy [J] of each pendulum per axis: ``torso``, ``swing`` (leg 2),
    ``stance`` (leg 3), each ``(n, 2)`` (sagittal, lateral), and ``com`` (the CoM's)."""
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    b = model.body
    rho, H = b.h2 / b.h1, model.pelvis_height
    v1, vX2, vX3 = Q[:, 8:10], Q[:, 6:8], Q[:, 10:12]
    v2, v3 = (1 - rho) * v1 + rho * vX2, (1 - rho) * v1 + rho * vX3
    rot = 0.5 * b.leg_inertia / H**2
    vc = (b.m1 * v1 + b.m2 * (v2 + v3)) / b.mass
    return {"torso": 0.5 * b.m1 * v1**2,
            "swing": 0.5 * b.m2 * v2**2 + rot * (v1 - vX2) ** 2,
            "stance": 0.5 * b.m2 * v3**2 + rot * (v1 - vX3) ** 2,
            "com": 0.5 * b.mass * vc**2}


def _stored(model: Model, Q: np.ndarray) -> np.ndarray:
    """Sagittal energy stored by slope and drag: ``M g sin(slope) c_x - F_drag y_1x`` [J]."""
    b = model.body
    rho = b.h2 / b.h1
    a = model.torso_angle + model.slope
    y1x = Q[..., 2] + b.h3 * math.sin(a)
    y2x = (1 - rho) * Q[..., 2] + rho * Q[..., 0]
    y3x = (1 - rho) * Q[..., 2] + rho * Q[..., 4]
    cx = (b.m1 * y1x + b.m2 * (y2x + y3x)) / b.mass
    return b.mass * model.gravity * math.sin(model.slope) * cx - model.drag * y1x


def _positive_work(model: Model, Q: np.ndarray, method: str) -> np.ndarray:
    """``W+`` [J] of sampled strides ``Q`` (..., n, 12) (module docstring)."""
    shape = Q.shape[:-1]
    flat = Q.reshape(-1, 12)
    K = kinetic_energies(model, flat)
    if method == "kinetic":
        E = K["torso"] + K["swing"] + K["stance"]
    elif method == "com":
        E = K["com"]
    else:
        raise ParameterError("method", method, reason='"kinetic" or "com"')
    E = E.reshape(*shape, 2)
    E_sag = E[..., 0] + _stored(model, Q)
    dE_sag, dE_lat = np.diff(E_sag, axis=-1), np.diff(E[..., 1], axis=-1)
    return np.maximum(dE_sag, 0.0).sum(-1) + np.maximum(dE_lat, 0.0).sum(-1)


@dataclass(frozen=True)
class StrideEnergetics:
    """Energies over one stride of a gait and its cost of transport."""

    gait: Gait = field(repr=False)
    t: np.ndarray = field(repr=False)  # [s]
    energies: dict[str, np.ndarray] = field(repr=False)  # kinetic_energies over t
    positive_work: float  # [J] per stride
    cost_of_transport: float  # [J / (kg m)]

    @property
    def efficiency(self) -> float:
        """``1 / CoT`` [kg m / J]."""
        return 1.0 / self.cost_of_transport

    def total(self, name: str) -> np.ndarray:
        """Sagittal + lateral kinetic energy of a pendulum over the stride [J]."""
        return self.energies[name].sum(axis=1)


def _sample_maps(model: Model, t_ds: float, t_ss: float, n: int) -> np.ndarray:
    """Flow maps ``Phi(t_j)`` (n, 12, 26) at ``n`` uniform stride times (cached)."""
    key = ("maps", model, t_ds, t_ss, n)
    hit = _CACHE.get(key)
    if hit is not None:
        return hit
    flow = stride_flow(model, t_ds, t_ss)
    ts = np.linspace(0.0, t_ds + t_ss, n)
    out = np.array([flow.map(float(t)) for t in ts])
    _remember(key, out)
    return out


def stride_energetics(gait: Gait, *, n: int = N_SAMPLES, method: str = "com"
                      ) -> StrideEnergetics:
    """Kinetic energies of each pendulum over a stride of ``gait`` and its CoT
    (``n`` uniform samples of the closed-form flow)."""
    maps = _sample_maps(gait.model, gait.t_ds, gait.t_ss, n)
    y = np.concatenate([gait.Q0, gait.R, [1.0]])
    Q = maps @ y
    W = float(_positive_work(gait.model, Q, method))
    dist = abs(gait.speed) * gait.t_stride
    cot = W / (gait.model.body.mass * dist) if dist > 0 else math.inf
    return StrideEnergetics(gait, np.linspace(0.0, gait.t_stride, n),
                            kinetic_energies(gait.model, Q), W, cot)


def cost_of_transport(gait: Gait, *, method: str = "com") -> float:
    """Positive mechanical work per distance and mass [J / (kg m)] (seed 000 Fig. 12)."""
    return stride_energetics(gait, method=method).cost_of_transport


# -- caching ------------------------------------------------------------------------
_CACHE: OrderedDict[tuple, Any] = OrderedDict()
CACHE_SIZE = 128  # entries (grids, trend fits, per-timing flow-map stacks of ~0.4 MB)
_LOCK = threading.Lock()


def _remember(key: tuple, value: Any) -> None:
    with _LOCK:
        _CACHE[key] = value
        _CACHE.move_to_end(key)
        while len(_CACHE) > CACHE_SIZE:
            _CACHE.popitem(last=False)


def clear_cache() -> None:
    """Forget every cached grid and sample map."""
    with _LOCK:
        _CACHE.clear()


def _cot_many(model: Model, speeds: np.ndarray, f: float, ds: float, method: str,
              n: int) -> np.ndarray:
    """CoT at one timing for many speeds: one stack of flow maps, one contraction."""
    out = np.full(len(speeds), np.nan)
    ys, idx = [], []
    T = 1.0 / f
    t_ds = ds * T
    for i, v in enumerate(speeds):
        try:
            g = periodic_gait(model, speed=float(v), step_frequency=f, ds_fraction=ds,
                              check_limits=False)
        except GaitError:
            continue
        ys.append(np.concatenate([g.Q0, g.R, [1.0]]))
        idx.append(i)
        t_ds = g.t_ds
    if not ys:
        return out
    maps = _sample_maps(model, t_ds, T - t_ds, n)
    Q = np.einsum("nij,sj->sni", maps, np.array(ys))
    W = _positive_work(model, Q, method)
    v = np.abs(speeds[idx])
    with np.errstate(divide="ignore"):
        out[idx] = W / (model.body.mass * v * T)
    return out


@dataclass(frozen=True)
class EfficiencyGrid:
    """Efficiency ``1 / CoT`` [kg m / J] over ``speeds`` [m/s] x ``frequencies`` [steps/s].

    ``efficiency[i, j]`` at ``frequencies[i]``, ``speeds[j]``; ``ds`` the double-support
    share used per cell; ``valid`` where the step length stays within ``1.0 h1``.
    """

    speeds: np.ndarray
    frequencies: np.ndarray
    efficiency: np.ndarray
    ds: np.ndarray
    valid: np.ndarray
    method: str = "com"

    def peak_line(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per speed, the frequency of peak efficiency (parabolic refinement of the grid
        maximum) and whether it is interior (not on the frequency range's edge).

        Returns ``(speeds, peak_frequency, interior)``.
        """
        f, E = self.frequencies, np.where(np.isfinite(self.efficiency), self.efficiency,
                                          -np.inf)
        peak = np.full(len(self.speeds), np.nan)
        interior = np.zeros(len(self.speeds), bool)
        for j in range(len(self.speeds)):
            col = E[:, j]
            if not np.any(np.isfinite(col)):
                continue
            i = int(np.argmax(col))
            if 0 < i < len(f) - 1 and np.all(np.isfinite(col[i - 1:i + 2])):
                y0, y1, y2 = col[i - 1:i + 2]
                den = y0 - 2 * y1 + y2
                h = 0.5 * (y0 - y2) / den if den < 0 else 0.0
                peak[j] = f[i] + h * (f[i + 1] - f[i - 1]) / 2
                interior[j] = True
            else:
                peak[j] = f[i]
        return self.speeds, peak, interior


def _grid(model: Model, speeds: np.ndarray, freqs: np.ndarray,
          ds_of: Callable[[float, float], float], method: str, n: int,
          progress: Progress) -> tuple[np.ndarray, np.ndarray]:
    eff = np.full((len(freqs), len(speeds)), np.nan)
    ds = np.zeros_like(eff)
    for i, f in enumerate(freqs):
        shares = np.array([ds_of(float(v), float(f)) for v in speeds])
        for share in np.unique(shares):
            cols = np.flatnonzero(shares == share)
            cot = _cot_many(model, speeds[cols], float(f), float(share), method, n)
            eff[i, cols] = 1.0 / cot
            ds[i, cols] = share
        if progress is not None:
            progress((i + 1) / len(freqs))
    return eff, ds


def efficiency_grid(model: Model, speeds: Sequence[float] | np.ndarray,
                    frequencies: Sequence[float] | np.ndarray,
                    ds_fraction: float | Callable[[float, float], float] = 0.1, *,
                    method: str = "com", n: int = N_SAMPLES,
                    progress: Progress = None) -> EfficiencyGrid:
    """Efficiency over a speed [m/s] x frequency [steps/s] grid (seed 000 Fig. 12A/B).

    ``ds_fraction``: a constant double-support share (Fig. 12A: 0.1, 0.2, 0.3) or a
    function ``(speed, frequency) -> share`` (Fig. 12B: eq. (44)).  Cached per argument
    set (callables by identity); ``progress(fraction)`` is called after each frequency row.
    """
    v = np.asarray(speeds, dtype=float)
    f = np.asarray(frequencies, dtype=float)
    key = ("grid", model, v.tobytes(), f.tobytes(), ds_fraction if callable(ds_fraction)
           else float(ds_fraction), method, n)
    hit = _CACHE.get(key)
    if hit is None:
        ds_of = ds_fraction if callable(ds_fraction) else (lambda _v, _f: float(ds_fraction))
        eff, ds = _grid(model, v, f, ds_of, method, n, progress)
        valid = (np.abs(v)[None, :] / f[:, None]) <= model.body.h1
        hit = EfficiencyGrid(v, f, eff, ds, valid, method)
        _remember(key, hit)
    elif progress is not None:
        progress(1.0)
    return hit


def _best_ds(model: Model, v: float, f: float, bounds: tuple[float, float], method: str,
             n: int, coarse: int = 9) -> tuple[float, float]:
    """Double-support share maximizing efficiency at ``(v, f)``: a coarse scan, then a
    bounded Brent refinement around the best cell.  Returns ``(share, efficiency)``."""
    from scipy.optimize import minimize_scalar

    def cot(s: float) -> float:
        c = _cot_many(model, np.array([v]), f, float(s), method, n)[0]
        return float(c) if np.isfinite(c) else 1e300

    grid = np.linspace(bounds[0], bounds[1], coarse)
    vals = np.array([cot(s) for s in grid])
    i = int(np.argmin(vals))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, coarse - 1)]
    res = minimize_scalar(cot, bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-4})
    s, c = (float(res.x), float(res.fun)) if res.fun <= vals[i] else (grid[i], vals[i])
    return s, 1.0 / c


@dataclass(frozen=True)
class OptimalDoubleSupport:
    """Optimal double-support share along the human speed-frequency trend (Fig. 11)."""

    speeds: np.ndarray  # [m/s]
    frequencies: np.ndarray  # [steps/s]
    ds: np.ndarray  # optimal t_ds / t_stride
    efficiency: np.ndarray  # [kg m / J]
    fit: tuple[float, float]  # (slope [s/m], intercept): ds = slope v + intercept

    def line(self, v: np.ndarray | float) -> np.ndarray:
        return self.fit[0] * np.asarray(v, dtype=float) + self.fit[1]


def optimal_ds_on_trend(model: Model | None = None,
                        speeds: Sequence[float] | np.ndarray | None = None, *,
                        trend: Callable[[np.ndarray], np.ndarray] | None = None,
                        bounds: tuple[float, float] = (0.02, 0.6), method: str = "com",
                        n: int = N_SAMPLES, progress: Progress = None
                        ) -> OptimalDoubleSupport:
    """The efficiency-maximizing ``t_ds / t_stride`` at each speed on the human trend
    ``f = trend(v)`` (default ``human_step_frequency``), and its least-squares line
    (seed 000 eq. (44) found ``-0.11 v + 0.36``; humans ``-0.09 v + 0.345``, eq. (43))."""
    model = paper_model() if model is None else model
    v = np.linspace(0.8, 2.0, 13) if speeds is None else np.asarray(speeds, dtype=float)
    trend_fn = trend or (lambda s: human_step_frequency(s, model.body.height))
    key = ("trend", model, v.tobytes(), trend, bounds, method, n)
    hit = _CACHE.get(key)
    if hit is not None:
        if progress is not None:
            progress(1.0)
        return hit
    f = np.asarray(trend_fn(v), dtype=float)
    ds, eff = np.zeros(len(v)), np.zeros(len(v))
    for j in range(len(v)):
        ds[j], eff[j] = _best_ds(model, float(v[j]), float(f[j]), bounds, method, n)
        if progress is not None:
            progress((j + 1) / len(v))
    a, b = np.polyfit(v, ds, 1)
    out = OptimalDoubleSupport(v, f, ds, eff, (float(a), float(b)))
    _remember(key, out)
    return out


def optimal_ds_grid(model: Model, speeds: Sequence[float] | np.ndarray,
                    frequencies: Sequence[float] | np.ndarray, *,
                    bounds: tuple[float, float] = (0.02, 0.6), method: str = "com",
                    n: int = 96, coarse: int = 21, progress: Progress = None
                    ) -> EfficiencyGrid:
    """Fig. 12C: at every grid cell the double-support share that maximizes efficiency
    (a ``coarse``-point scan, then a bounded refinement per cell; ``ds`` holds the
    optimum).  Off the human trend the efficiency is sharply peaked in the share (a
    narrow ridge where the CoM barely changes speed), hence the dense scan."""
    v = np.asarray(speeds, dtype=float)
    f = np.asarray(frequencies, dtype=float)
    key = ("optgrid", model, v.tobytes(), f.tobytes(), bounds, method, n, coarse)
    hit = _CACHE.get(key)
    if hit is not None:
        if progress is not None:
            progress(1.0)
        return hit
    eff = np.full((len(f), len(v)), np.nan)
    ds = np.full_like(eff, np.nan)
    for i, fi in enumerate(f):
        for j, vj in enumerate(v):
            ds[i, j], eff[i, j] = _best_ds(model, float(vj), float(fi), bounds, method, n,
                                           coarse)
        if progress is not None:
            progress((i + 1) / len(f))
    valid = (np.abs(v)[None, :] / f[:, None]) <= model.body.h1
    out = EfficiencyGrid(v, f, eff, ds, valid, method)
    _remember(key, out)
    return out
