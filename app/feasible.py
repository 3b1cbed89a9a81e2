"""Nearest feasible settings: a request that has no periodic gait is clamped, and says why.

``check(settings)`` solves the gait the settings ask for (and designs its controller) and
raises ``GaitError`` / ``ParameterError`` if there is none.  ``nearest_feasible(current,
requested)`` returns ``Resolution(settings, message)``: the requested settings when they
are feasible, else the feasible point closest to them on the segment from ``current``
(bisection over the changed numeric values, snapped to the slider steps), with a message
naming what was clamped and the solver's reason.  Non-numeric changes (preset, natural
width, scenario) that are infeasible pull the culprit the solver names (speed or step
frequency) toward a feasible value instead.

A gait scenario of seed 000 has its own timing (the pseudo-passive stride time of the body)
and its own speed: ``scenario_speed(settings)`` is the paper's 1 m/s, lowered for a body
whose scenario step would come too close to the step-length limit; ``scenario_defaults``
gives settings that walk a scenario at that speed with its timing shown on the sliders.
The GUI (``app.loop``) and the command line both take a scenario's settings from here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from functools import lru_cache

import numpy as np

from app.settings import SETTINGS, SPECS, Settings, bounds, clamp
from threelp.control import TimeProjection
from threelp.errors import GaitError, ThreeLPError
from threelp.gait import STEP_LENGTH_LIMIT, Gait, limit_errors
from threelp.scenarios import scenario
from threelp.symmetry import relaxed_stride_time
from threelp.walker import GaitParameters

__all__ = ["Resolution", "check", "nearest_feasible", "scenario_defaults", "scenario_speed",
           "scenario_timing", "solve"]

# What a request can fail with: the walk3lp errors, and numerical failures of the solvers
# (a singular system, a DLQR without a solution) for extreme slider corners.
INFEASIBLE = (ThreeLPError, ValueError, ArithmeticError, np.linalg.LinAlgError)
_BISECTIONS = 14


@dataclass(frozen=True)
class Resolution:
    """What to apply (``settings``) and, if it differs from the request, why (``message``)."""

    settings: Settings
    message: str | None = None


SCENARIO_T_DS = 0.1  # [s] double support of the scenario gaits (seed 000)
SCENARIO_MARGIN = 0.85  # scenario steps stay inside 85 % of the limit: room to switch in
SCENARIO_SPEED = 1.0  # [m/s]: seed 000 walks its scenarios at 1 m/s ("Numerical examples")


def solve(settings: Settings) -> tuple[GaitParameters, Gait]:
    """Parameters and the gait ``settings`` ask for (a scenario gait if one is chosen)."""
    return _solve(settings)


@lru_cache(maxsize=512)
def _solve(settings: Settings) -> tuple[GaitParameters, Gait]:
    params = settings.parameters()
    if settings.scenario == "custom":
        gait = params.gait()
    else:
        gait = scenario(settings.scenario, params.model(), speed=params.speed,
                        t_ds=SCENARIO_T_DS)
        h1 = gait.model.body.h1
        if abs(gait.step_length) > SCENARIO_MARGIN * STEP_LENGTH_LIMIT * h1:
            raise GaitError(
                f"the {settings.scenario} gait steps {abs(gait.step_length):.2f} m at this "
                f"speed, too close to the step-length limit ({STEP_LENGTH_LIMIT:g} x the leg "
                f"length, {STEP_LENGTH_LIMIT * h1:.2f} m) to switch into it safely (its step "
                f"time is fixed at {gait.t_stride:.2f} s): lower the speed to "
                f"{scenario_speed(settings):.2f} m/s or less", "speed", params.speed)
        limit_errors(gait)
    TimeProjection.design(gait, params.input_cost)
    return params, gait


def scenario_speed(settings: Settings) -> float:
    """The speed [m/s] the scenario of ``settings`` walks at by default: seed 000's
    ``SCENARIO_SPEED``, or for a body whose scenario step (speed x its fixed step time,
    the pseudo-passive one at ``t_ds = SCENARIO_T_DS``) would pass ``SCENARIO_MARGIN`` of
    the step-length limit ``STEP_LENGTH_LIMIT h1``, the fastest speed on the slider's grid
    below that."""
    try:
        params = settings.with_(scenario="custom").parameters()
        T = relaxed_stride_time(params.model(), SCENARIO_T_DS)
    except INFEASIBLE:  # the solver will say what is wrong with the body
        return SCENARIO_SPEED
    step = SPECS["speed"].step
    fastest = SCENARIO_MARGIN * STEP_LENGTH_LIMIT * params.body.h1 / T
    return round(min(SCENARIO_SPEED, math.floor(fastest / step - 1e-9) * step), 10)


def scenario_timing(settings: Settings) -> Settings:
    """``settings`` with the step frequency and double support of its scenario's gait (what
    the sliders show while a scenario walks); unchanged for "custom" or an infeasible one."""
    if settings.scenario == "custom":
        return settings
    try:
        g = solve(settings)[1]
    except INFEASIBLE:
        return settings
    return settings.with_(
        step_frequency=round(clamp("step_frequency", g.step_frequency, settings.height), 2),
        double_support=round(clamp("double_support", 100.0 * g.ds_fraction), 1))


def scenario_defaults(settings: Settings, speed: float | None = None) -> Settings:
    """The settings that walk the scenario of ``settings`` as seed 000 does: at ``speed``
    [m/s] if given, else at ``scenario_speed``, with the scenario's timing
    (``scenario_timing``).  "custom" settings are returned as they are (with ``speed``)."""
    if speed is not None:
        settings = settings.with_(speed=float(speed))
    if settings.scenario == "custom":
        return settings
    if speed is None:
        settings = settings.with_(speed=scenario_speed(settings))
    return scenario_timing(settings)


def check(settings: Settings) -> None:
    """Raise ``GaitError`` / ``ParameterError`` if ``settings`` has no walkable gait."""
    settings.validated()
    solve(settings)


def feasible(settings: Settings) -> bool:
    try:
        check(settings)
    except INFEASIBLE:
        return False
    return True


def _numeric_changes(a: Settings, b: Settings) -> list[str]:
    return [n for n in SETTINGS if getattr(a, n) != getattr(b, n)]


def _other_changes(a: Settings, b: Settings) -> list[str]:
    return [f.name for f in fields(Settings)
            if f.name not in SETTINGS and getattr(a, f.name) != getattr(b, f.name)]


def _blend(a: Settings, b: Settings, names: list[str], t: float) -> Settings:
    return b.with_(**{n: getattr(a, n) + t * (getattr(b, n) - getattr(a, n)) for n in names})


def _snap(value: float, toward: float, step: float) -> float:
    """``value`` on the ``step`` grid, rounded toward ``toward`` (the feasible side)."""
    k = value / step
    k = math.floor(k + 1e-9) if toward <= value else math.ceil(k - 1e-9)
    return round(k * step, 10)


def _bisect(good: Settings, bad: Settings, names: list[str]) -> Settings:
    lo, hi = 0.0, 1.0  # lo feasible, hi infeasible
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        if feasible(_blend(good, bad, names, mid)):
            lo = mid
        else:
            hi = mid
    best = _blend(good, bad, names, lo)
    snapped = best.with_(**{n: _snap(getattr(best, n), getattr(good, n), SPECS[n].step)
                            for n in names})
    # One more slider step toward the feasible side: a gait right at a geometric limit
    # (step length 1 h1, width 0.7 h1) is solvable, but the walker's transition to it
    # overshoots the limit and falls (step frequency 1.13 at 1 m/s fell; 1.14 walks).
    backed = snapped.with_(**{n: _toward(getattr(snapped, n), getattr(good, n),
                                         SPECS[n].step) for n in names})
    for candidate in (backed, snapped):
        if feasible(candidate):
            return candidate
    return best


def _toward(value: float, target: float, step: float) -> float:
    """``value`` moved by one ``step`` toward ``target`` (not past it)."""
    if abs(target - value) <= step:
        return value
    return round(value + math.copysign(step, target - value), 10)


def _fmt(name: str, value: float) -> str:
    spec = SPECS[name]
    return f"{spec.label.lower()} {value:.3g} {spec.unit}"


def _reason(err: Exception) -> str:
    return str(err)


def nearest_feasible(current: Settings, requested: Settings) -> Resolution:
    """The feasible settings nearest to ``requested`` (``current`` must be feasible)."""
    try:
        check(requested)
        return Resolution(requested)
    except INFEASIBLE as err:
        first = err
    # A value outside its range is clamped to the range first.
    req = requested
    for n in _numeric_changes(current, requested):
        req = req.with_(**{n: clamp(n, getattr(req, n), req.height, getattr(current, n))})
    names = _numeric_changes(current, req)
    if req != requested and feasible(req):
        return Resolution(req, f"clamped to its range: {_reason(first)}")
    if not feasible(current):
        raise first
    if names and not _other_changes(current, req):
        out = _bisect(current, req, names)
        what = ", ".join(f"{_fmt(n, getattr(out, n))} (asked {getattr(req, n):.3g})"
                         for n in names)
        return Resolution(out, f"Limited {what}: {_reason(first)}")
    # A preset / width / scenario change: keep it, move the culprit toward feasibility.
    culprit = getattr(first, "parameter", None) or getattr(first, "name", None)
    if culprit not in ("speed", "step_frequency"):
        culprit = "speed"
    fixes = [culprit, "speed"] if culprit != "speed" else ["speed"]
    for name in fixes:
        if name == "speed":
            safe = req.with_(speed=math.copysign(0.3, req.speed) if req.speed else 0.3)
        else:
            safe = req.with_(step_frequency=round(bounds("step_frequency", req.height)[1], 2))
        if feasible(safe):
            out = _bisect(safe, req, [name])
            return Resolution(out, f"Changed {_fmt(name, getattr(out, name))} "
                              f"(was {getattr(req, name):.3g}): {_reason(first)}")
    return Resolution(current, f"Request not applied: {_reason(first)}")
