"""Where each leg is in its own gait cycle, from the 3LP stride timing (history-free).

A 3LP stride is one step: double support ``[0, t_ds]`` then single support ``[t_ds, T]``,
``T = t_ds + t_ss``.  A gait cycle of one leg is two steps, from its heel strike (0) to
its next one (1): the stance leg of this stride is at ``phi = t / (2 T)`` (loading in
double support, then single support), the other leg at ``phi = 1/2 + t / (2 T)``
(pre-swing in double support, toe off at ``1/2 + t_ds / (2 T)``, then swing).  Across a
stride boundary each leg's ``phi`` is continuous (0.5 -> 0.5 for the old stance leg, 1 ->
0 for the one that lands) even if the new stride has other timing.

``LegCycle`` also carries the leg's progress through its phase: ``u`` in stance
(0 at heel strike .. 1 at toe off, ``t / (T + t_ds)`` for the stance leg and
``(T + t) / (T + t_ds)`` for the trailing one) and ``s`` in swing (``(t - t_ds) /
t_ss``), with their time derivatives, so templates keyed to them are C1 in time.
"""

from __future__ import annotations

from typing import NamedTuple

__all__ = ["LegCycle", "leg_cycles"]


class LegCycle(NamedTuple):  # built every frame: a third of the cost of a frozen dataclass
    """One leg's place in its gait cycle (module docstring)."""

    phi: float  # gait-cycle phase, 0 = own heel strike
    contact: bool  # foot on the ground (stance or pre-swing)
    u: float  # stance progress 0 .. 1 (toe off); 1 in swing
    du: float  # du/dt [1/s]
    s: float  # swing progress 0 (toe off) .. 1 (heel strike); 0 in stance
    ds: float  # ds/dt [1/s]
    stance_time: float  # duration of this stance [s] (T + t_ds)
    swing_time: float  # duration of the swing [s] (t_ss)
    strike: float = 0.0  # stance progress of the opposite heel strike, T / (T + t_ds)


def leg_cycles(t: float, t_ds: float, t_ss: float) -> tuple[LegCycle, LegCycle]:
    """``(stance leg, other leg)`` at stride time ``t`` [s] (clipped to ``[0, T]``)."""
    T = t_ds + t_ss
    t = min(max(t, 0.0), T)
    stance_time = T + t_ds
    du = 1.0 / stance_time
    strike = T / stance_time
    lead = LegCycle(phi=t / (2.0 * T), contact=True, u=t * du, du=du, s=0.0, ds=0.0,
                    stance_time=stance_time, swing_time=t_ss, strike=strike)
    if t < t_ds or t_ss <= 0.0:
        other = LegCycle(phi=0.5 + t / (2.0 * T), contact=True, u=(T + t) * du, du=du,
                         s=0.0, ds=0.0, stance_time=stance_time, swing_time=t_ss,
                         strike=strike)
    else:
        ds = 1.0 / t_ss
        other = LegCycle(phi=0.5 + t / (2.0 * T), contact=False, u=1.0, du=0.0,
                         s=(t - t_ds) * ds, ds=ds, stance_time=stance_time, swing_time=t_ss,
                         strike=strike)
    return lead, other
