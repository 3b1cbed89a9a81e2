"""The turning body: foot yaws, the body's yaw ahead of the turn, the lean into it.

The walker turns at its touch-downs (``threelp.steering``): the stride frame yaws by the
landing's turn, and a snapshot carries the yaws of its feet relative to its frame
(``Snapshot.stance_yaw`` 0, ``swing_yaw`` where the trailing foot last landed,
``landing_yaw`` where the swing foot lands) and the rate of the turn (``turn_rate``
[rad/s]).  All angles here are relative to the snapshot's (drawn) frame, in [rad], left
(counter-clockwise seen from above) positive; history-free, closed form.

- The swinging foot turns from ``swing_yaw`` to ``landing_yaw`` while it is off the
  ground, as a smoothstep of its swing share (no yaw rate as it leaves and lands): a
  foot on the ground never twists, and it lands along its new frame.
- The body (pelvis, trunk, head) yaws along the walking direction ``W(tau)`` at stride
  progress ``tau``: from ``swing / 2`` (the bisector of the feet at the touch-down, the
  stance foot at 0) to ``landing / 2`` (the bisector at the next one; in the next frame,
  turned by ``landing``, it is ``-landing / 2``: the same world yaw), turning at the rate
  ``omega(tau) = (omega0 + (omega1 - omega0) smoothstep(tau))`` from the last stride's
  turn rate ``omega0 = -swing / T`` to this one's ``omega1 = landing / T`` (``T`` the
  stride's nominal duration).  Integrated,

      W(tau) = swing / 2 - swing tau + (landing + swing) (tau^3 - tau^4 / 2),

  which ends at ``landing / 2`` (``smoothstep`` integrates to 1/2) and whose rate is
  continuous across a touch-down: the yaw is C1 in the world whenever the turn changes.
  The 3LP's centre of mass travels ahead of that bisector, by 0.12 (0.6 m/s) to 0.34
  (1.5 m/s) of the stride's heading change on average (measured on its world track,
  ``tests/character/test_turning.py``): the walking direction adds ``TRAVEL`` times the
  heading change ``T omega(tau)``, blended from the last stride's to this one's as the
  rate is (continuous, with zero added rate at the touch-downs).
  People turn the pelvis, more the trunk and most the head toward the new direction
  before the feet (Patla et al. 1999; Hollands et al. 2001); each adds ``LEAD`` shares
  of the stride's turn ``(landing - swing) / 2`` as ``sin^2(pi tau)`` (zero with zero
  rate at the touch-downs, where the frames change).
- A push against the turn makes the landing turn less mid-stride (``threelp.steering``):
  the drawn landing yaw moves from the yaw before (``landing_yaw_from``) to the new one
  as a smoothstep over the rest of the stride from the progress ``tau0`` where it
  changed (``drawn_landing_yaw``), so the swinging foot and the body turn on without a
  jump and still land along the new frame.
- The lean into the turn balances gravity and the centripetal acceleration of walking
  at speed ``v`` on a curve of rate ``omega``: ``tan(lean) = v omega / g`` (a roll
  toward the inside of the turn), continuous with ``omega(tau)``.
"""

from __future__ import annotations

import math

from character.smooth import smoothstep

__all__ = ["LEAD", "TRAVEL", "body_yaw", "drawn_landing_yaw", "lean", "swing_foot_yaw",
           "walk_rate"]

TRAVEL = 0.3  # the walking direction ahead of the feet's bisector [stride heading changes]
# yaw ahead of the walking direction [stride turns]; below 2 / pi, so none turns back
LEAD = {"pelvis": 0.2, "trunk": 0.4, "head": 0.6}


def drawn_landing_yaw(tau: float, landing_yaw: float, before: float, tau0: float) -> float:
    """The landing yaw [rad] drawn at stride progress ``tau`` when it changed from
    ``before`` at progress ``tau0``: ``before + (landing - before) smoothstep((tau - tau0)
    / (1 - tau0))`` (``before`` up to ``tau0``, the landing yaw at the touch-down)."""
    if tau <= tau0:
        return before
    if tau0 >= 1.0:
        return landing_yaw
    return before + (landing_yaw - before) * smoothstep(min((tau - tau0) / (1.0 - tau0), 1.0))


def swing_foot_yaw(s: float, swing_yaw: float, landing_yaw: float) -> float:
    """The swinging foot's yaw [rad] at swing share ``s`` (0 toe off .. 1 heel strike):
    ``swing_yaw + (landing_yaw - swing_yaw) smoothstep(s)``."""
    return swing_yaw + (landing_yaw - swing_yaw) * smoothstep(s)


def body_yaw(tau: float, swing_yaw: float, landing_yaw: float, lead: float = 0.0) -> float:
    """Yaw [rad] of the body at stride progress ``tau`` (0 .. 1, double support first):
    ``W(tau)`` of the module docstring, ``TRAVEL`` ahead of it, plus ``lead (landing -
    swing) / 2 sin^2(pi tau)``."""
    tau = min(max(tau, 0.0), 1.0)
    S, L = swing_yaw, landing_yaw
    w = 0.5 * S - S * tau + (L + S) * (tau ** 3 - 0.5 * tau ** 4)
    w += TRAVEL * (-S + (L + S) * smoothstep(tau))
    return w + lead * 0.5 * (L - S) * math.sin(math.pi * tau) ** 2


def walk_rate(tau: float, swing_yaw: float, landing_yaw: float, stride: float) -> float:
    """``omega(tau)`` [rad/s], the rate of ``W`` for a stride of nominal duration
    ``stride`` [s]: ``(-swing + (landing + swing) smoothstep(tau)) / stride`` (the
    ``TRAVEL`` term adds to it only while the turn changes; not in the lean)."""
    return (-swing_yaw + (landing_yaw + swing_yaw) * smoothstep(tau)) / stride


def lean(speed: float, turn_rate: float, gravity: float) -> float:
    """Roll [rad] into the turn (left +, toward the turn's centre): ``atan(v omega / g)``
    for forward speed ``speed`` [m/s], ``turn_rate`` [rad/s] and ``gravity`` [m/s^2]."""
    return math.atan2(speed * turn_rate, gravity)
