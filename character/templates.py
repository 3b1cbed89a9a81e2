"""Phase templates of human gait: the shapes that the 3LP state does not fix.

The 3LP model fixes where the feet and the pelvis are on the ground plane and when each
foot lands and lifts; it does not say how the foot rolls, how far the knee bends, how
the pelvis turns or how the arms swing.  Those come from templates keyed to each leg's
progress through its gait cycle (``character.cycle``), shaped after the normative curves
of the standard texts (Perry & Burnfield 2010, ch. 4-5: the heel, ankle and forefoot
rockers; Winter 2009, ch. 3; Kadaba et al. 1990 for the pelvis) and scaled with speed
by ``character.style.Style``.  Every template is a chain of cubic Hermite pieces
(``character.smooth.hermite``) with matched slopes, so it is C1 in time, and returns
the value and its rate with respect to its progress variable.
"""

from __future__ import annotations

import math

from character.smooth import hermite, hermite_rate, smax, smoothstep
from character.style import Style

__all__ = ["HANDOVER", "KNEE_PEAK", "TERMINAL", "clearance_weight", "knee_preference",
           "knee_preference_dir",
           "landing_slack", "stance_pitch", "stance_pitch_dir", "support_weight", "swing_bump",
           "swing_bump_dir", "swing_ends", "swing_pitch", "toe_bend"]

KNEE_PEAK = 0.215  # stance share of the loading-response knee peak (12 % of the cycle)
KNEE_SETTLED = 0.55  # stance share by which the knee is back to its mid-stance flexion
TERMINAL = 0.72  # stance share of the opposite heel strike (about 50 % of the cycle)
PRESWING_RATE = 0.0  # the trailing knee's flexion rate at toe off [x its mean]
LAG = (4.0, 0.75)  # exponents of the swing lag s^p (1 - s)^q (largest at p / (p + q))
LAG_PEAK = (LAG[0] / sum(LAG)) ** LAG[0] * (LAG[1] / sum(LAG)) ** LAG[1]
KNEE_DRIVEN = (0.25, 0.1)  # stance shares: start before the opposite strike, blend
PRESWING_BLEND = 0.06  # stance share over which pre-swing takes over the foot's pitch
LAND_REACH = 0.75  # swing share from which the pelvis lets the swinging leg reach
LOADING_RATE = 1.5  # initial knee-flexion rate of the loading response [x its mean]
HANDOVER = (0.04, 0.1)  # stance shares before / after a heel strike over which the
# pelvis passes from one leg to the other
RISE = 2.5  # power of the heel rise over the forefoot rocker
BUMP = (2.0, 6.0)  # exponents of the swing lift bump s^p (1 - s)^q (peak at p / (p + q))


def stance_pitch(u: float, st: Style) -> tuple[float, float]:
    """Foot pitch [rad] (heel up +) over stance progress ``u`` and its slope ``d/du``.

    Heel rocker ``[0, foot_flat]``: from ``heel_strike_pitch`` (toes up) down to flat,
    zero rate at both ends; ankle rocker: flat; forefoot rocker ``[heel_off, 1]``: the
    heel rises as ``toe_off_pitch x^RISE`` (``x`` the share of the rocker done): slowly
    while the body passes over the foot, fast in push-off.
    """
    if u < st.foot_flat:
        return hermite_rate(u, 0.0, st.foot_flat, st.heel_strike_pitch, 0.0, 0.0, 0.0)
    if u <= st.heel_off:
        return 0.0, 0.0
    span = 1.0 - st.heel_off
    x = min((u - st.heel_off) / span, 1.5)
    return st.toe_off_pitch * x ** RISE, RISE * st.toe_off_pitch * x ** (RISE - 1.0) / span


def knee_preference(u: float, st: Style) -> float:
    """Knee flexion [rad] the loaded leg holds the pelvis with: ``knee_strike`` at heel
    strike, flexing at once (slope ``LOADING_RATE`` times the mean) to the
    loading-response peak ``knee_loading`` at ``KNEE_PEAK``, back to ``knee_mid`` by
    ``KNEE_SETTLED``, then toward ``knee_terminal`` at the opposite heel strike
    (``TERMINAL``; zero slopes between the later pieces).  Before heel strike (``u < 0``,
    a landing leg) it continues the same line down to a straight knee, so the landing
    leg's hold joins the stance leg's without a kink."""
    m0 = LOADING_RATE * (st.knee_loading - st.knee_strike) / KNEE_PEAK
    if u < 0.0:
        return smax(st.knee_strike + m0 * u, 0.0, 0.02)
    if u < KNEE_PEAK:
        return hermite(u, 0.0, KNEE_PEAK, st.knee_strike, st.knee_loading, m0, 0.0)
    if u < KNEE_SETTLED:
        return hermite(u, KNEE_PEAK, KNEE_SETTLED, st.knee_loading, st.knee_mid, 0.0, 0.0)
    return hermite(u, KNEE_SETTLED, TERMINAL, st.knee_mid, st.knee_terminal, 0.0, 0.0)


def support_weight(u: float, strike: float) -> float:
    """0 .. 1: a leg's share in holding the pelvis at stance progress ``u`` (negative
    just before its heel strike): it takes over over ``HANDOVER`` around its heel strike
    and hands over over the same window around the opposite one (``strike``), so the
    two legs' shares add up to 1 at every instant of a periodic walk.  The window ends
    by toe off (``u = 1``) however short the double support."""
    a, b = HANDOVER
    b = min(b, 1.0 - strike)
    on = smoothstep((u + a) / (a + b))
    off = smoothstep((u - strike + a) / (a + b))
    return on * (1.0 - off)


def knee_driven_weight(u: float, strike: float) -> float:
    """0 .. 1: how far the loaded foot's pitch follows the knee (``driven_knee``)
    instead of the stance template: from ``KNEE_DRIVEN[0]`` of stance before the
    opposite strike, over ``KNEE_DRIVEN[1]``; where the pelvis is low the heel then
    rises less, so the knee does not fold when the other foot lands far ahead."""
    lead, blend = KNEE_DRIVEN
    return smoothstep((u - strike + lead) / blend)


def driven_knee(u: float, strike: float, st: Style) -> float:
    """The knee flexion [rad] the loaded foot's pitch keeps late in stance: the stance
    preference until the opposite strike, then ``preswing_knee_dir``."""
    if u < strike:
        return knee_preference_dir(u, st, st.forward)
    return preswing_knee_dir(u, strike, st, st.forward)


def preswing_weight(u: float, strike: float) -> float:
    """0 .. 1: how far the loaded foot's pitch follows the pre-swing knee instead of the
    stance template, over ``PRESWING_BLEND`` of stance after the opposite strike."""
    return smoothstep((u - strike) / PRESWING_BLEND)


def preswing_knee(u: float, strike: float, st: Style) -> float:
    """Knee flexion [rad] of the trailing leg in pre-swing: from ``knee_terminal`` at the
    opposite heel strike to ``knee_toe_off`` at toe off, flexing faster and faster."""
    span = 1.0 - strike
    if span <= 0.0:
        return st.knee_toe_off
    m1 = PRESWING_RATE * (st.knee_toe_off - st.knee_terminal) / span
    return hermite(u, strike, 1.0, st.knee_terminal, st.knee_toe_off, 0.0, m1)


def preswing_knee_dir(u: float, strike: float, st: Style, f: float) -> float:
    """``preswing_knee`` for a walk forward with weight ``f``; walking back the trailing
    leg's last stance is forward walking's loading response run in reverse (Grasso et
    al. 1998, ``docs/papers.md``), so its knee keeps the reversed stance preference
    (nearly straight at toe off) instead of flexing toward swing."""
    a = preswing_knee(u, strike, st)
    return a if f >= 1.0 else f * a + (1.0 - f) * knee_preference(1.0 - u, st)


def landing_slack(s: float, st: Style) -> float:
    """1 .. 0: how far the swing leg is from limiting the pelvis at swing progress
    ``s``: from ``land_start`` on it must be able to reach its ankle target, fully from
    ``LAND_REACH`` (zero slope at both ends)."""
    return 1.0 - smoothstep((s - st.land_start) / (LAND_REACH - st.land_start))


def clearance_weight(s: float) -> float:
    """0 .. 1 .. 0: the share of ``legs.MIN_TOE_CLEARANCE`` a swinging foot keeps between
    its lowest point and the ground at swing share ``s``: all of it from 15 % of the
    swing to 75 % (people's minimum toe clearance, about 1.3 cm, comes in mid swing;
    Winter 1992), none at toe off and heel strike (smoothsteps)."""
    return smoothstep(s / 0.15) * smoothstep((1.0 - s) / 0.25)


def swing_bump(s: float) -> tuple[float, float]:
    """The swing lift shape ``s^p (1 - s)^q`` normalized to a peak of 1, and ``d/ds``
    (zero value and slope at toe off and heel strike)."""
    p, q = BUMP
    s = min(max(s, 0.0), 1.0)
    peak = (p / (p + q)) ** p * (q / (p + q)) ** q
    b = s ** p * (1.0 - s) ** q / peak
    db = (p * s ** (p - 1) * (1.0 - s) ** q - q * s ** p * (1.0 - s) ** (q - 1)) / peak
    return b, db


def stance_pitch_dir(u: float, st: Style, f: float) -> tuple[float, float]:
    """``stance_pitch`` for a walk that is forward with weight ``f`` (1 forward, 0
    backward): walking backward runs the stance in reverse (land on the ball with the
    heel up, roll to flat, lift the toes last), ``stance_pitch(1 - u)``."""
    a, da = stance_pitch(u, st)
    if f >= 1.0:
        return a, da
    b, db = stance_pitch(1.0 - u, st)
    return f * a + (1.0 - f) * b, f * da - (1.0 - f) * db


def knee_preference_dir(u: float, st: Style, f: float) -> float:
    """``knee_preference`` for a walk forward with weight ``f`` (reversed backward)."""
    a = knee_preference(u, st)
    return a if f >= 1.0 else f * a + (1.0 - f) * knee_preference(1.0 - u, st)


def swing_ends(st: Style, f: float) -> tuple[float, float, float, float]:
    """Foot pitch [rad] and its rate [rad per unit stance progress] at the start and the
    end of swing: those of the stance template at toe off (``u = 1``) and at the next
    heel strike (``u = 0``), so the foot turns without a jump in pitch or rate."""
    p1, r1 = stance_pitch_dir(1.0, st, f)
    p0, r0 = stance_pitch_dir(0.0, st, f)
    return p1, r1, p0, r0


def swing_bump_dir(s: float, f: float) -> float:
    """``swing_bump`` (early peak) forward, mirrored in time backward."""
    a = swing_bump(s)[0]
    return a if f >= 1.0 else f * a + (1.0 - f) * swing_bump(1.0 - s)[0]


def swing_pitch(s: float, pitch0: float, rate0: float, pitch1: float, rate1: float) -> float:
    """Foot pitch [rad] of the swinging foot before it is blended with the shank
    (``character.human``): a Hermite cubic from ``pitch0`` at rate ``rate0`` to
    ``pitch1`` at rate ``rate1`` (rates per unit swing progress ``s``)."""
    return hermite(s, 0.0, 1.0, pitch0, pitch1, rate0, rate1)


def neutral_weight(s: float, st: Style) -> float:
    """0 .. 1 .. 0: how much the swinging foot follows its shank (``swing_ankle``)
    instead of ``swing_pitch`` (fully from ``neutral_start``, back over the last
    quarter)."""
    return smoothstep(s / st.neutral_start) * (1.0 - smoothstep((s - 0.75) / 0.25))


def swing_ankle(s: float, st: Style) -> float:
    """Ankle dorsiflexion [rad] of the swinging foot relative to its shank: from the
    push-off plantarflexion back to ``swing_dorsiflexion`` by ``ankle_neutral``."""
    return hermite(s, 0.0, st.ankle_neutral, st.swing_plantarflexion, st.swing_dorsiflexion,
                   0.0, 0.0)


def swing_lag(s: float, st: Style) -> float:
    """How far (in ``Style.swing_lag`` shares of ``t_ss``) the swinging foot trails the
    3LP swing foot: ``s^4 (1 - s)^0.75`` normalized (largest at 84 % of swing), less
    ``swing_retraction`` times ``s^6 (1 - s)^2`` normalized (at 75 %), which lets the
    foot reach ahead and come back before it lands (terminal swing); the 3LP foot, at
    rest at both ends, is met at heel strike.  Trailing latest in the swing keeps the
    drawn foot from reaching its landing spot before the pelvis has come over: the 3LP
    foot is there 3 % of the cycle early, and a foot drawn on it pulled the pelvis down
    4 cm before the landing (at 1.8 m/s the trailing ankle then dorsiflexed to 29
    degrees at 45 % of the cycle; now 18); trailing little early in the swing lets the
    knee extend in terminal swing (at 84 % of the cycle 45 degrees, people 39: the
    shank's slant decides how far the toes hang down).
    """
    s = min(max(s, 0.0), 1.0)
    return (s ** LAG[0] * (1.0 - s) ** LAG[1] / LAG_PEAK
            - st.swing_retraction * s ** 6 * (1.0 - s) ** 2 / 0.011122)


def toe_bend(s: float, bend0: float, bend1: float) -> float:
    """MTP bend [rad] (toes up relative to the foot) of the swinging foot: the bend at
    toe off ``bend0`` straightens over the first fifth of swing, the one at landing
    ``bend1`` builds up over the last fifth."""
    return bend0 * (1.0 - smoothstep(s / 0.2)) + bend1 * smoothstep((s - 0.8) / 0.2)


def cycle_cos(phi: float, at: float, harmonic: float = 1.0) -> float:
    """``cos(2 pi harmonic (phi - at))``: a template peaking at phase ``at``."""
    return math.cos(2.0 * math.pi * harmonic * (phi - at))
