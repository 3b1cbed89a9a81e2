"""The command line's steering flags: a turning walk to export or to start the app with.

    walk3lp export --turn-rate 0.5 --out turn.glb          # a steady turn, left +
    walk3lp export --route circle --route-size 2 --out circle.glb
    walk3lp serve --route figure-eight                     # the app starts on the route

``--turn-rate`` [rad/s] (``threelp.Walker.set(turn_rate=...)``'s unit) or ``--route`` (the
GUI's routes, ``app.steering.ROUTES``, with ``-`` for ``_``) of ``--route-size`` [m], not
both (argparse's usage error).  The ranges are the GUI's (``app.settings.SPECS``:
``turn_rate`` in deg/s, shown here in rad/s; ``route_size``), and the walk is the GUI's:
``steer_from_args`` makes the ``app.steering.Steer`` the Steer folder would hold, which
``app.export`` records and ``app.steering.Steering`` puts on the walker.  A route starts
where the walker stands, along its heading (+x).  ``limit_notes`` says when the per-step
turn limit (``threelp.steering.turn_limit``) walks less than the flags ask.
"""

from __future__ import annotations

import argparse
import math

from app.settings import SPECS, Settings, bounds, clamp
from app.steering import ROUTES, Steer
from threelp.errors import ParameterError, check_range
from threelp.steering import turn_limit

__all__ = ["ROUTE_CHOICES", "add_steering", "limit_notes", "steer_changes",
           "steer_from_args", "steering_help", "turn_rate_range"]

ROUTE_CHOICES = tuple(r.replace("_", "-") for r in ROUTES if r != "free")


def turn_rate_range() -> tuple[float, float]:
    """The GUI's turn-rate range (``SPECS["turn_rate"]``, deg/s) in rad/s, to 4 decimals
    (as ``app.settings.validate`` shows ranges): the flag's valid range."""
    low, high = bounds("turn_rate")
    return round(math.radians(low), 4), round(math.radians(high), 4)


def steering_help() -> str:
    """The steering lines of the top-level help (as ``app.cli``'s settings lines)."""
    lo, hi = turn_rate_range()
    size = SPECS["route_size"]
    return "\n".join([
        "steering (serve and export; --turn-rate or --route):",
        f"  --turn-rate        turn rate, left + [rad/s], {lo:g}..{hi:g}, default 0",
        f"  --route            {', '.join(ROUTE_CHOICES)}: a closed route from the start",
        f"  --route-size       {size.help} [m], {size.low:g}..{size.high:g}, "
        f"default {size.default:g}"])


def add_steering(p: argparse.ArgumentParser) -> None:
    """The steering flags on ``p``: ``--turn-rate`` or ``--route``, and ``--route-size``."""
    g = p.add_argument_group("steering (turn rate or route, as the GUI's Steer folder)")
    one = g.add_mutually_exclusive_group()
    lo, hi = turn_rate_range()
    deg = SPECS["turn_rate"]
    one.add_argument("--turn-rate", type=float, default=None, metavar="RAD_PER_S",
                     help=f"turn at this rate [rad/s], left +, {lo:g}..{hi:g} (the GUI's "
                     f"{deg.low:g}..{deg.high:g} deg/s); walked within the per-step turn "
                     "limit (default 0: straight)")
    one.add_argument("--route", choices=ROUTE_CHOICES, default=None,
                     help="walk a closed route from the start along +x, turning left: "
                     f"{', '.join(ROUTE_CHOICES)}")
    size = SPECS["route_size"]
    g.add_argument("--route-size", type=float, default=None, metavar="M",
                   help=f"route size [m]: {size.help}, {size.low:g}..{size.high:g} "
                   f"(default {size.default:g}; needs --route)")


def steer_from_args(args: argparse.Namespace) -> Steer | None:
    """The ``Steer`` the flags ask for (``None``: straight, no flag given), or
    ``ParameterError`` naming the flag and its range."""
    rate, route, size = args.turn_rate, args.route, args.route_size
    if size is not None and route is None:
        raise ParameterError("--route-size", size, reason="it sizes a route: give --route "
                             f"({', '.join(ROUTE_CHOICES)}) too")
    if route is not None:
        low, high = bounds("route_size")
        size = check_range("--route-size", SPECS["route_size"].default if size is None
                           else size, low, high, "m")
        return Steer(route=route.replace("-", "_"), size=size).validated()
    if rate is None:
        return None
    low, high = turn_rate_range()
    try:
        rate = check_range("--turn-rate", rate, low, high, "rad/s")
    except ParameterError as err:  # the range also in the GUI's unit
        s = SPECS["turn_rate"]
        why = "must be finite; " if not math.isfinite(rate) else ""
        raise ParameterError("--turn-rate", rate, low, high, "rad/s",
                             f"{why}the GUI's {s.low:g}..{s.high:g} {s.unit}") from err
    # within the rounded range: at most a hair over the GUI's, clamped onto it
    return Steer(turn_rate=clamp("turn_rate", math.degrees(rate))).validated()


def steer_changes(steer: Steer) -> dict[str, object]:
    """``steer`` as the GUI's steering requests (``app.requests.Requests.steer``)."""
    if steer.route == "free":
        return {"turn_rate": steer.turn_rate}
    return {"route": steer.route, "size": steer.size}


def limit_notes(settings: Settings, steer: Steer | None) -> list[str]:
    """What the per-step turn limit changes of ``steer`` on the gait of ``settings``
    (``threelp.steering.turn_limit``; empty when it is walked as asked).  A route's
    tightest bend has radius ``size`` (the circle; the figure eight's ends), and a walk
    whose strides are chords of a circle of radius R turns ``s / R`` a step (``s`` the
    stride length, ``threelp.follow``)."""
    if steer is None:
        return []
    from app.feasible import solve

    _, gait = solve(settings)
    T = gait.t_stride
    limit = turn_limit(gait.speed, T, gait.model.gravity)
    deg = math.degrees
    at = (f"the walker turns at most {deg(limit):.0f} deg a step at {abs(gait.speed):g} "
          f"m/s ({T:.2f} s a step)")
    if steer.route == "free":
        asked = steer.rate * T
        if abs(asked) <= limit + 1e-9:
            return []
        return [f"--turn-rate {steer.rate:.4g} rad/s asks {deg(abs(asked)):.0f} deg a step; "
                f"{at}: it turns at {limit / T:.2f} rad/s"]
    if steer.route == "square":
        return []  # its corners are 90 deg: turned over steps whatever the limit
    asked = abs(gait.speed) * T / steer.size
    if asked <= limit + 1e-9:
        return []
    return [f"--route {steer.route.replace('_', '-')}: its tightest bend (radius "
            f"{steer.size:g} m) asks {deg(asked):.0f} deg a step; {at}: it swings wide "
            "(a larger --route-size or a lower --speed follows it closer)"]
