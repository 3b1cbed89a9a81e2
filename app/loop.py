"""``WalkLoop``: the one object that owns the walker (no GUI, no browser: testable alone).

GUI callbacks only *record* what changed, in ``loop.requests`` (an ``app.requests.Requests``:
settings, pushes, reset, pause, real-time factor; thread-safe).  Each
``step(wall_dt, pending)`` of the display loop

1. applies what was recorded (``pending``, or what it takes from ``requests``): the merged
   settings are resolved to the nearest feasible ones (``app.feasible``); when they had to
   be clamped a notification says why and the GUI is told the clamped value (``gui_sync``);
2. applies steering (``app.steering``: a turn rate or a route) and the settings while
   walking: ``Walker.set`` (spread over strides by the walker), or a
   new walker when a gait scenario is chosen or left;
3. advances the walker by ``wall_dt x rate`` in closed form (unless paused);
4. on a fall: a notification with the reason and a reset (repeated quick falls revert to
   the last settings that walked);
5. returns a ``Frame`` (snapshot, ``character.pose``, readouts, push arrow, the planned
   next landings of ``app.planned_steps``) for the scene and plots.  A pose that fails
   is logged in ``pose_failures`` and the last one is shown.

Notifications are queued in ``notifications`` as ``(title, body, kind)`` tuples with
``kind`` in "info" | "warning" | "error"; the server drains and shows them.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, fields

import numpy as np

import character
from app.feasible import (
    INFEASIBLE,
    Resolution,
    feasible,
    nearest_feasible,
    scenario_timing,
    solve,
)
from app.planned_steps import PlanWatch
from app.readouts import Readouts, ReadoutValues
from app.requests import PUSH_DIRECTIONS, Pending, PushRequest, Requests
from app.settings import SETTINGS, Settings, clamp
from app.steering import Steering, carry_over
from app.wishes import Request, Wishes
from app.words import scenario_label, user_text
from threelp import frames
from threelp.walker import GaitParameters, Snapshot, StepPlan, Walker

__all__ = ["Frame", "WalkLoop"]

MAX_SIM_DT = 0.1  # [s] of walker time per frame at most (a stalled frame does not explode)
QUICK_FALL = 1.5  # [s] of walking after a reset: a fall sooner counts as "quick"
FALLEN_SHOWN = 1.0  # [s] of walking after a fall reset that still reads "fallen"
STABLE_TIME = 3.0  # [s] walked at the settings without a fall: they count as walkable
REPEAT_QUIET = 3.0  # [s] of wall time: the same notification is not shown twice sooner


@dataclass
class Frame:
    """What one loop step produced."""

    snapshot: Snapshot
    pose: character.Pose | None  # None only if no pose could be computed yet
    readouts: ReadoutValues
    push: np.ndarray  # (2,) force acting [N] (slope frame x, y)
    fallen: bool = False  # a fall happened (and was reset) during this step
    new_footprint: np.ndarray | None = None  # (3,) world position of a new stance foot
    plan: StepPlan | None = None  # the next landings (app.planned_steps; None while pushed)
    _wrenches: dict | None = field(default=None, repr=False)

    def wrenches(self) -> dict | None:
        """``threelp.wrenches.snapshot_wrenches`` of the snapshot (world-frame GRFs, CoPs,
        torques), computed once on first use; ``None`` if it cannot be computed."""
        if self._wrenches is None:
            try:
                from threelp.wrenches import snapshot_wrenches

                w = snapshot_wrenches(self.snapshot)
                ok = all(np.all(np.isfinite(v)) for v in w.values())
                self._wrenches = w if ok else {}
            except Exception:  # the overlay and plots fall back to estimates
                self._wrenches = {}
        return self._wrenches or None


def _differs(a: GaitParameters, b: GaitParameters) -> dict[str, object]:
    return {f.name: getattr(b, f.name) for f in fields(GaitParameters)
            if getattr(a, f.name) != getattr(b, f.name)}


class WalkLoop:
    """Owns the walker, the applied settings, readouts and the pending requests."""

    def __init__(self, settings: Settings | None = None, *, pose: bool = True,
                 requests: Requests | None = None) -> None:
        settings = (settings or Settings()).validated()
        res = nearest_feasible(Settings(), settings) if settings != Settings() else None
        self.settings = scenario_timing(res.settings if res else settings)
        self.requests = requests or Requests()
        self.paused = False
        self.rate = 1.0
        self.compute_pose = pose
        self.notifications: list[tuple[str, str, str]] = []
        self._notified: dict[tuple[str, str], float] = {}  # (title, body) -> monotonic
        self.gui_sync: dict[str, object] = {}
        self.readouts = Readouts()
        self.falls = 0
        self.pushes_started = 0
        self._stable = self.settings
        self._since_reset = 0.0
        self._at_target = 0.0  # [s] walked at the settings asked for (a change spread out)
        self._quick_falls = 0
        self._since_fall = math.inf
        self._last_stride = -1
        self.wishes = Wishes(self.settings)
        self._pose: character.Pose | None = None
        self.pose_failures: list[str] = []  # character.pose errors (the last pose is shown)
        self.steering = Steering()
        self.plans = PlanWatch()  # the next landings shown (app.planned_steps)
        self.walker: Walker = self._build(self.settings, at=None)
        if res and res.message:
            self._notify("Settings adjusted", res.message, "warning")

    # -- internals -------------------------------------------------------------------------
    def _notify(self, title: str, body: str, kind: str = "info") -> None:
        """Queue a notification; the same one again within ``REPEAT_QUIET`` is dropped
        (dragging a slider into an infeasible region would otherwise stack copies)."""
        body = user_text(body)
        now = time.monotonic()
        key = (title, body)
        if now - self._notified.get(key, -math.inf) < REPEAT_QUIET:
            return
        self._notified = {k: t for k, t in self._notified.items()
                          if now - t < REPEAT_QUIET}
        self._notified[key] = now
        self.notifications.append((title, body, kind))
        if len(self.notifications) > 50:
            del self.notifications[:-50]

    def _switch(self, settings: Settings) -> None:
        """Into (or out of) a scenario gait from where the walker is: the walker takes the
        new gait at its next stride start and the controller carries the state over
        (``Walker.switch_gait``), so the skeleton does not jump.  A fallen walker, a body
        change (another leg length) or a gait the controller cannot take is rebuilt instead."""
        params, gait = solve(settings)
        w = self.walker
        if not w.fallen and gait.model.body.h1 == w.model.body.h1:
            try:
                w.switch_gait(gait, params.input_cost)
                return
            except INFEASIBLE:
                pass
        self.walker = self._build(settings, self.walker)

    def _build(self, settings: Settings, at: Walker | None) -> Walker:
        """A walker on the periodic orbit of ``settings``, where the walker ``at`` stands
        (its stance foot and heading; None: the origin), so a rebuild does not make the
        skeleton jump; it walks on as it was steered."""
        params, gait = solve(settings)
        w = carry_over(Walker(gait.model, gait, input_cost=params.input_cost,
                              parameters=params), at)
        self.steering.apply(w)
        self.readouts.reset()
        self._since_reset = 0.0
        return w

    def _resolve(self, req: Request) -> Resolution:
        """The nearest feasible settings to ``req``: its wish first, when it walks."""
        if req.wish is not None and feasible(req.wish):
            return Resolution(req.wish)
        want = req.settings
        try:
            want.validated()
            return nearest_feasible(self.settings, want)
        except INFEASIBLE as err:  # out-of-range values: clamp to the range and retry
            res = nearest_feasible(self.settings, self._clamped(want))
            return res if res.message is not None else Resolution(res.settings, str(err))

    def apply(self, pending: dict[str, object]) -> Settings:
        """Resolve and apply settings changes now (what ``step`` does with requests)."""
        req = self.wishes.request(self.settings, pending)
        if req.settings == self.settings and req.wish is None:
            return self.settings
        res = self._resolve(req)
        new = scenario_timing(res.settings)  # a scenario's timing on the sliders
        if res.message:
            self._notify("Infeasible setting", res.message, "warning")
        shown = self.settings.with_(**pending)  # what the widgets show now
        for f in fields(Settings):
            if getattr(new, f.name) != getattr(shown, f.name):
                self.gui_sync[f.name] = getattr(new, f.name)
        old = self.settings
        if new != old:
            self.settings = new
            if new.scenario != "custom" or old.scenario != "custom":
                self._switch(new)
                if new.scenario != old.scenario:
                    at = f" at {new.speed:.2f} m/s" if new.scenario != "custom" else ""
                    self._notify("Gait", f"scenario: {scenario_label(new.scenario)}{at}")
            else:
                params, _ = solve(new)
                changes = _differs(self.walker.target, params)
                if changes:
                    try:
                        self.walker.set(**changes)
                    except INFEASIBLE:  # a gait on the way is not walkable: go at once
                        self.walker = self._build(new, self.walker)
        self.wishes.settle(req, pending, self.settings)
        return self.settings

    def _clamped(self, req: Settings) -> Settings:
        """``req`` with every numeric setting inside its range (a value that is not a
        finite number keeps the current one)."""
        height = clamp("height", req.height, fallback=self.settings.height)
        return req.with_(**{n: clamp(n, getattr(req, n), height, getattr(self.settings, n))
                            for n in SETTINGS})

    def _start_push(self, p: PushRequest) -> None:
        """Start the push ``p`` (GUI units, clamped to ``SPECS``) in the coming stride."""
        w = self.walker
        weight = w.model.weight
        ux, uy = PUSH_DIRECTIONS[p.direction]
        mag = clamp("push_magnitude", p.magnitude, fallback=0.0) / 100.0
        force = (ux * mag * weight, uy * mag * weight)
        duration = clamp("push_duration", p.duration)
        frac = clamp("push_timing", p.timing, fallback=0.0) / 100.0
        T = w.gait.t_stride
        now = w.t / T
        delay = ((frac - now) % 1.0) * T
        try:
            w.push(force, duration, start=delay)
            self.pushes_started += 1
        except INFEASIBLE as err:
            self._notify("Push not applied", str(err), "warning")

    def _handle_fall(self) -> None:
        fall = self.walker.fall
        self.falls += 1
        self._since_fall = 0.0
        quick = self._since_reset < QUICK_FALL
        self._quick_falls = self._quick_falls + 1 if quick else 0
        if self._quick_falls >= 2 and self._stable != self.settings:
            self._notify("The walker fell",
                         f"{fall.reason if fall else 'fall'}; it fell again right after the "
                         "reset: back to the last settings that walked.", "error")
            bad = self.settings
            self.settings = self._stable
            self.wishes.reset(self._stable)
            for f in fields(Settings):
                if getattr(bad, f.name) != getattr(self._stable, f.name):
                    self.gui_sync[f.name] = getattr(self._stable, f.name)
            self.walker = self._build(self._stable, self.walker)
            self._quick_falls = 0
            return
        self._notify("The walker fell", f"{fall.reason if fall else 'fall'}: reset.", "error")
        self.walker.reset()
        self.readouts.reset()
        self._since_reset = 0.0

    # -- the frame -------------------------------------------------------------------------
    def step(self, wall_dt: float, pending: Pending | None = None) -> Frame:
        """One display frame of ``wall_dt`` [s] of wall time, after applying ``pending``
        (default: what ``requests`` recorded since the last step)."""
        if pending is None:
            pending = self.requests.take()
        if pending.toggle_pause:
            self.paused = not self.paused
        if pending.rate is not None:
            self.rate = clamp("rate", pending.rate, fallback=self.rate)
        if pending.settings:
            self.apply(pending.settings)
        if pending.reset:
            self.walker = self._build(self.settings, self.walker)
        if pending.steer:
            try:
                self.steering.request(self.walker, pending.steer)
            except INFEASIBLE as err:  # a route the walker cannot take: said, not applied
                self._notify("Steering not applied", str(err), "warning")
        for p in pending.pushes:
            self._start_push(p)
        fell = False
        w = self.walker
        if not self.paused:
            dt = min(max(wall_dt, 0.0), MAX_SIM_DT) * self.rate
            if dt > 0:
                try:
                    w.advance(dt)
                except INFEASIBLE as err:  # an intermediate gait of a spread-out change
                    self._notify("Transition", f"{err}; switched to the new gait at once",
                                 "warning")
                    self.walker = w = self._build(self.settings, self.walker)
                self._since_reset += dt
                self._since_fall += dt
                self._at_target = self._at_target + dt if w.parameters == w.target else 0.0
                if w.fallen:
                    fell = True
                    self._handle_fall()
                    w = self.walker
                elif min(self._since_reset, self._at_target) > STABLE_TIME:
                    self._stable = self.settings
                    self._quick_falls = 0
        snap = w.snapshot()
        if self.paused:
            state = "paused"
        elif fell or self._since_fall < FALLEN_SHOWN:
            state = "fallen"
        elif w.transition_warning or bool(np.any(snap.push)) or self._recovering(w):
            state = "recovering"
        else:
            state = "walking"
        values = self.readouts.update(snap, state, self.settings.clearance_fraction)
        footprint = None
        if snap.stride != self._last_stride:
            self._last_stride = snap.stride
            footprint = frames.stance_foot(snap)
        pose = self._pose_of(snap) if self.compute_pose else None
        plan = self.plans.update(w, snap, state == "recovering")
        return Frame(snap, pose, values, np.asarray(snap.push, dtype=float), fell, footprint,
                     plan)

    def _pose_of(self, snap: Snapshot) -> character.Pose | None:
        """``character.pose`` of ``snap``; if it fails, the error is logged and the last
        pose is shown again (the walk goes on)."""
        try:
            self._pose = character.pose(snap, clearance=self.settings.clearance_fraction)
        except Exception as err:  # a bug in a corner of the ranges must not stop the app
            self.pose_failures.append(f"{type(err).__name__}: {err}")
            del self.pose_failures[:-20]
        return self._pose

    @staticmethod
    def _recovering(w: Walker) -> bool:
        if not w.errors:
            return False
        e = w.errors[-1]  # E = [x1 - X2 (2), x1 - X3 (2), x1dot (2)] - the gait's
        h1 = w.model.body.h1
        v = math.sqrt(w.model.gravity * h1)
        scale = np.array([h1] * 4 + [v] * 2)  # [m] x 4, [m/s] x 2
        return float(np.max(np.abs(e) / scale)) > 0.02
