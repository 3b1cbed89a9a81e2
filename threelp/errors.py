"""The exception hierarchy of walk3lp: every error carries the data that caused it.

``ParameterError`` (a ``ValueError``) names the parameter, its value and its valid range;
``GaitError`` says that no periodic gait exists for a request; ``FallError`` is what a
walker reports (as data, not raised by ``advance``) when it leaves the model's valid range.
"""

from __future__ import annotations

import math

__all__ = ["FallError", "GaitError", "ParameterError", "ThreeLPError", "check_range"]


class ThreeLPError(Exception):
    """Base class of every walk3lp error."""


class ParameterError(ThreeLPError, ValueError):
    """A parameter is outside its valid range.

    Attributes: ``name`` (the parameter), ``value`` (what was given), ``low`` / ``high``
    (the valid closed range; ``None`` for unbounded) and ``unit``.
    """

    def __init__(self, name: str, value: object, low: float | None = None,
                 high: float | None = None, unit: str = "", reason: str = "") -> None:
        self.name, self.value, self.low, self.high, self.unit = name, value, low, high, unit
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        u = f" [{unit}]" if unit else ""
        why = f": {reason}" if reason else ""
        super().__init__(f"{name}{u} = {value!r} is outside the valid range [{lo}, {hi}]{why}")


class GaitError(ThreeLPError, ValueError):
    """No periodic gait satisfies the request; ``parameter`` names the culprit."""

    def __init__(self, message: str, parameter: str | None = None, value: object = None) -> None:
        self.parameter, self.value = parameter, value
        super().__init__(message)


class FallError(ThreeLPError):
    """The walker left the model's valid range (reported through ``Walker.fall``)."""

    def __init__(self, reason: str, time: float = math.nan, stride: int = -1) -> None:
        self.reason, self.time, self.stride = reason, time, stride
        super().__init__(f"fall at t = {time:.3f} s (stride {stride}): {reason}")


def check_range(name: str, value: float, low: float | None = None, high: float | None = None,
                unit: str = "", *, open_low: bool = False, open_high: bool = False) -> float:
    """Return ``float(value)`` or raise ``ParameterError`` if it is NaN or outside the range."""
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(name, value, low, high, unit, "not a number") from None
    bad = not math.isfinite(v)
    if low is not None and (v < low or (open_low and v == low)):
        bad = True
    if high is not None and (v > high or (open_high and v == high)):
        bad = True
    if bad:
        raise ParameterError(name, value, low, high, unit,
                             "must be finite" if not math.isfinite(v) else
                             ("exclusive bound" if (open_low and v == low) or
                              (open_high and v == high) else ""))
    return v
