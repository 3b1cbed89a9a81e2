"""Speed-scaled shape parameters of the human gait templates (one place for the numbers).

People change the amplitude and timing of their joint motion with speed (Winter 2009,
ch. 3; Perry & Burnfield 2010, ch. 4; Kadaba et al. 1990): knee loading flexion, heel
rise, push-off plantarflexion, pelvis rotation and arm swing all grow with speed.  Speed
enters as the Froude speed ``v* = |v| / sqrt(g l)`` (``l = h1``) relative to free
walking (1.3 m/s for a 1.7 m adult, ``v* = 0.44``): ``k = v* / 0.44``, smoothly limited
to ``(0, K_MAX)``.

``FREE`` holds each parameter at free speed and its change per unit of ``k`` below and
above free speed: ``value(k) = base + below (k - 1)`` for ``k < 1`` and ``base + above
(k - 1)`` beyond (continuous; angles [deg] here, [rad] in ``Style``).  The free-speed
values were fitted once to the normative reference of ``tests/character/normative.py``
(70 kg, 1.7 m, 1.3 m/s, 1.8 steps/s); the speed slopes follow the trends of the sources
(amplitudes shrinking toward zero at a standstill), and other speeds are predictions.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import NamedTuple

from character.smooth import saturate

__all__ = ["FREE", "FREE_FROUDE", "K_MAX", "Style", "forward_weight", "speed_factor"]

FREE_FROUDE = 0.44  # Froude speed of free walking (1.3 m/s at h1 = 0.89 m)
K_MAX = 1.8  # the largest speed factor the templates scale to
UPHILL_KNEE = 0.0  # extra landing knee flexion per unit uphill slope [rad / rad]
DOWNHILL_LAND = 1.0  # earlier landing hold per unit downhill slope [swing share / rad]
LAND_START_MIN = 0.1  # ... but not before this swing share

# name: (value at free speed, slope below, slope above); angles in degrees
FREE: dict[str, tuple[float, float, float]] = {
    "heel_strike_pitch": (-23.8, -14.0, -3.0),  # foot pitch at heel strike (toes up)
    "foot_flat": (0.13, 0.0, 0.0),  # stance share at which the foot is flat
    "heel_off": (0.3, -0.2, -0.05),  # stance share at which the heel starts to rise
    "toe_off_pitch": (74.0, 43.0, 8.0),  # foot pitch at toe off (heel up)
    "knee_strike": (3.0, 1.0, 1.0),  # knee flexion the landing leg holds the pelvis with
    "knee_loading": (20.0, 12.0, 12.0),  # ... at the loading-response peak
    "knee_mid": (3.0, 0.0, 1.0),  # ... in mid stance
    "knee_terminal": (6.3, 2.0, 3.0),  # ... at the opposite heel strike
    "knee_toe_off": (34.0, 15.0, 5.0),  # the trailing knee at toe off
    "swing_lift": (0.06, 0.01, 0.0),  # extra ankle lift in swing [share of h1]
    "swing_descent": (0.48, 0.0, 0.0),  # swing share by which the ankle is down
    "land_start": (0.3, 0.0, 0.0),  # swing share from which the landing leg holds
    # the pelvis (0.58 once: a far landing then dropped the pelvis in the last sixth)
    "neutral_start": (0.15, 0.0, 0.0),  # swing share by which the foot follows the shank
    "ankle_neutral": (0.4, 0.0, 0.0),  # swing share by which the ankle is back to neutral
    "swing_plantarflexion": (-15.0, 10.0, -3.0),  # swing ankle at toe off (dorsiflexion +)
    "swing_dorsiflexion": (1.0, 0.0, 0.0),  # ... in mid and terminal swing
    "swing_lag": (0.105, 0.0, 0.0),  # the swinging foot trails the 3LP one [share of t_ss]
    "swing_retraction": (0.0, 0.0, 0.0),  # ... and reaches ahead of it late in swing
    "tilt": (10.0, 2.0, 1.0),  # mean anterior pelvis tilt
    "tilt_amplitude": (1.5, 1.0, 1.0),  # its twice-per-cycle oscillation
    "obliquity": (4.0, 3.0, 2.0),  # pelvis obliquity amplitude
    "rotation": (4.5, 3.5, 3.0),  # pelvis rotation amplitude
    "thorax": (0.6, 0.3, 0.0),  # thorax counter-rotation [share of the pelvis rotation]
    "arm_swing": (12.0, 9.0, 8.0),  # shoulder flexion amplitude
    "arm_mean": (-6.0, 4.0, -2.0),  # mean shoulder flexion from the vertical
    "elbow": (27.0, 5.0, 8.0),  # mean elbow flexion
    "elbow_swing": (9.0, 7.0, 4.0),  # elbow flexion amplitude
}
_SHARES = {"foot_flat", "heel_off", "swing_lift", "swing_descent",
           "land_start", "neutral_start", "ankle_neutral", "swing_lag", "swing_retraction",
           "thorax"}


def forward_weight(v: float, g: float, l: float) -> float:
    """1 walking forward, 0 backward: a smoothstep over ``|v| < 0.1 sqrt(g l)`` (about
    0.3 m/s for an adult), so stepping in place blends the two."""
    v0 = 0.1 * math.sqrt(max(g, 1e-6) * l)
    x = min(max((v / v0 + 1.0) / 2.0, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


def speed_factor(v: float, g: float, l: float) -> float:
    """``k`` [-]: Froude speed ``|v| / sqrt(g l)`` over free walking's, smoothly limited
    to ``(0, K_MAX)`` (C1: ``sqrt(v^2 + eps^2)`` near standing still)."""
    vs = math.sqrt(v * v + 1e-4) / math.sqrt(max(g, 1e-6) * l)
    return saturate(vs / FREE_FROUDE, 0.0, K_MAX, 0.3)


class Style(NamedTuple):  # built every frame: a third of the cost of a frozen dataclass
    """Template parameters at speed factor ``k`` (``FREE``; angles [rad])."""

    k: float
    forward: float  # 1 walking forward .. 0 backward (a smooth step around standing)
    heel_strike_pitch: float
    foot_flat: float
    heel_off: float
    toe_off_pitch: float
    knee_strike: float
    knee_loading: float
    knee_mid: float
    knee_terminal: float
    knee_toe_off: float
    swing_lift: float
    swing_descent: float
    land_start: float
    neutral_start: float
    ankle_neutral: float
    swing_plantarflexion: float
    swing_dorsiflexion: float
    swing_lag: float
    swing_retraction: float
    tilt: float
    tilt_amplitude: float
    obliquity: float
    rotation: float
    thorax: float
    arm_swing: float
    arm_mean: float
    elbow: float
    elbow_swing: float

    @classmethod
    def of(cls, k: float, forward: float = 1.0, slope: float = 0.0) -> Style:
        """The style at speed factor ``k``, walking forward with weight ``forward``, on
        a ``slope`` [rad]: uphill the landing leg arrives and loads with its knee bent
        ``UPHILL_KNEE`` times the slope more (seed 001 section 5.3: people meet the
        higher ground with a flexed knee); downhill the landing foot meets ground a step
        times ``tan(-slope)`` lower (0.21 m at 20 degrees), and the landing leg starts
        holding the pelvis ``DOWNHILL_LAND`` times the slope earlier in the swing, so the
        pelvis comes down over more of it (``tests/character/test_smooth.py``)."""
        below, above = _table()
        x = k - 1.0
        st = cls._make((k, forward, *[b + m * x for b, m in (below if k < 1.0 else above)]))
        if slope > 0.0:
            extra = UPHILL_KNEE * slope
            st = st._replace(knee_strike=st.knee_strike + extra,
                             knee_loading=st.knee_loading + extra)
        if slope < 0.0:  # the pelvis comes down over more of the swing
            st = st._replace(land_start=max(st.land_start + DOWNHILL_LAND * slope,
                                            LAND_START_MIN))
        return st


@lru_cache(maxsize=1)
def _table() -> tuple[tuple[tuple[float, float], ...], tuple[tuple[float, float], ...]]:
    """``FREE`` in ``Style`` field order, angles converted to radians: the (value, slope)
    pairs below free speed and above it."""
    names = Style._fields[2:]
    rows = [FREE[n] if n in _SHARES else tuple(math.radians(v) for v in FREE[n])
            for n in names]
    return tuple((r[0], r[1]) for r in rows), tuple((r[0], r[2]) for r in rows)
