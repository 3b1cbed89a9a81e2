"""``WalkLoop``: the one object that owns the walker (no GUI, no browser: testable alone).

GUI callbacks only *record* what changed (``request``, ``request_push``, ``request_reset``,
``set_paused``, ``set_rate``; thread-safe).  Each ``step(wall_dt)`` of the display loop

1. drains the requests: the merged settings are resolved to the nearest feasible ones
   (``app.feasible``); when they had to be clamped a notification says why and the GUI is
   told the clamped value (``gui_sync``);
2. applies them while walking: ``Walker.set`` (spread over strides by the walker), or a
   new walker when a gait scenario is chosen or left;
3. advances the walker by ``wall_dt x rate`` in closed form (unless paused);
4. on a fall: a notification with the reason and a reset (repeated quick falls revert to
   the last settings that walked);
5. returns a ``Frame`` (snapshot, pose, readouts, push arrow) for the scene and plots.

Notifications are queued in ``notifications`` as ``(title, body, kind)`` tuples with
``kind`` in "info" | "warning" | "error"; the server drains and shows them.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, field, fields

import numpy as np

from app import skeleton
from app.feasible import INFEASIBLE, nearest_feasible, solve
from app.readouts import Readouts, ReadoutValues
from app.settings import SPECS, Settings, frequency_range
from threelp.walker import GaitParameters, Snapshot, Walker

__all__ = ["PUSH_DIRECTIONS", "Frame", "WalkLoop"]

PUSH_DIRECTIONS = {"forward": (1.0, 0.0), "backward": (-1.0, 0.0), "left": (0.0, 1.0),
                   "right": (0.0, -1.0)}
RATE_RANGE = (0.2, 2.0)
MAX_SIM_DT = 0.1  # [s] of walker time per frame at most (a stalled frame does not explode)
QUICK_FALL = 1.5  # [s] of walking after a reset: a fall sooner counts as "quick"
FALLEN_SHOWN = 1.0  # [s] of walking after a fall reset that still reads "fallen"
STABLE_TIME = 3.0  # [s] without a fall: the settings count as walkable
REPEAT_QUIET = 3.0  # [s] of wall time: the same notification is not shown twice sooner


@dataclass
class Frame:
    """What one loop step produced."""

    snapshot: Snapshot
    pose: object
    readouts: ReadoutValues
    push: np.ndarray  # (2,) force acting [N] (slope frame x, y)
    fallen: bool = False  # a fall happened (and was reset) during this step
    new_footprint: np.ndarray | None = None  # (3,) world position of a new stance foot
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

    def __init__(self, settings: Settings | None = None, *, pose: bool = True) -> None:
        settings = (settings or Settings()).validated()
        res = nearest_feasible(Settings(), settings) if settings != Settings() else None
        self.settings = res.settings if res else settings
        self._lock = threading.Lock()
        self._pending: dict[str, object] = {}
        self._pushes: list[tuple[str, float, float, float]] = []
        self._reset = False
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
        self._quick_falls = 0
        self._since_fall = math.inf
        self._last_stride = -1
        self.walker = self._build(self.settings)
        if res and res.message:
            self._notify("Settings adjusted", res.message, "warning")

    # -- requests (any thread) -------------------------------------------------------------
    def request(self, **changes: object) -> None:
        """Record settings changes (names of ``Settings``); applied at the next step."""
        names = {f.name for f in fields(Settings)}
        for k in changes:
            if k not in names:
                raise KeyError(f"unknown setting {k!r}")
        with self._lock:
            self._pending.update(changes)

    def request_push(self, direction: str, magnitude: float, duration: float,
                     timing: float) -> None:
        """Push ``direction`` (forward/backward/left/right) with ``magnitude`` [% weight] for
        ``duration`` [s], starting at ``timing`` [% of the step] of the next stride."""
        if direction not in PUSH_DIRECTIONS:
            raise KeyError(f"push direction {direction!r}: one of {', '.join(PUSH_DIRECTIONS)}")
        with self._lock:
            self._pushes.append((direction, float(magnitude), float(duration), float(timing)))

    def request_reset(self) -> None:
        with self._lock:
            self._reset = True

    def set_paused(self, paused: bool) -> None:
        self.paused = bool(paused)

    def set_rate(self, rate: float) -> None:
        r = float(rate)
        self.rate = min(max(r if math.isfinite(r) else 1.0, RATE_RANGE[0]), RATE_RANGE[1])

    # -- internals -------------------------------------------------------------------------
    def _notify(self, title: str, body: str, kind: str = "info") -> None:
        """Queue a notification; the same one again within ``REPEAT_QUIET`` is dropped
        (dragging a slider into an infeasible region would otherwise stack copies)."""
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
        w = getattr(self, "walker", None)
        if w is not None and not w.fallen and gait.model.body.h1 == w.model.body.h1:
            try:
                w.switch_gait(gait, params.input_cost)
                return
            except INFEASIBLE:
                pass
        self.walker = self._build(settings)

    def _build(self, settings: Settings) -> Walker:
        """A walker on the periodic orbit of ``settings``, where the current one stands
        (its stance foot), so a rebuild does not make the skeleton jump."""
        params, gait = solve(settings)
        w = Walker(gait.model, gait, input_cost=params.input_cost, parameters=params)
        old = getattr(self, "walker", None)
        if old is not None and np.all(np.isfinite(old.q[4:6])):
            w.q[0:6] += np.tile(old.q[4:6], 3)
        self.readouts.reset()
        self._since_reset = 0.0
        return w

    def _take(self) -> tuple[dict[str, object], list, bool]:
        with self._lock:
            pending, self._pending = self._pending, {}
            pushes, self._pushes = self._pushes, []
            reset, self._reset = self._reset, False
        return pending, pushes, reset

    def _requested(self, pending: dict[str, object]) -> Settings:
        cur = self.settings
        req = cur.with_(**pending)
        if "height" in pending and "step_frequency" not in pending and cur.height > 0:
            # Keep the frequency at the same place of its (height-scaled) range.
            req = req.with_(step_frequency=round(
                cur.step_frequency * math.sqrt(cur.height / req.height), 2))
        if req.preset != "human" and "preset" in pending:
            from app.settings import PRESET_SIZE
            if cur.preset == "human":  # remember the user's human to come back to
                self._human_size = (cur.mass, cur.height, cur.step_frequency)
            m, h = PRESET_SIZE[req.preset]
            req = req.with_(mass=m, height=h)
        elif req.preset == "human" and cur.preset != "human" and "preset" in pending:
            m, h, f = getattr(self, "_human_size", (req.mass, req.height, req.step_frequency))
            req = req.with_(mass=m, height=h, step_frequency=f)
        if req.scenario != "custom" and cur.scenario == req.scenario and (
                {"step_frequency", "double_support", "natural_width", "step_width"}
                & set(pending)):
            req = req.with_(scenario="custom")  # timing sliders leave the scenario
        return req

    def apply(self, pending: dict[str, object]) -> Settings:
        """Resolve and apply settings changes now (what ``step`` does with requests)."""
        req = self._requested(pending)
        if req == self.settings:
            return self.settings
        try:
            req.validated()
            res = nearest_feasible(self.settings, req)
        except INFEASIBLE as err:  # out-of-range values: clamp to the range and retry
            res = nearest_feasible(self.settings, self._clamped(req))
            if res.message is None:
                res = type(res)(res.settings, str(err))
        new = res.settings
        if res.message:
            self._notify("Infeasible setting", res.message, "warning")
        shown = self.settings.with_(**pending)  # what the widgets show now
        for f in fields(Settings):
            if getattr(new, f.name) != getattr(shown, f.name):
                self.gui_sync[f.name] = getattr(new, f.name)
        if new == self.settings:
            return new
        old = self.settings
        self.settings = new
        scenario_walk = new.scenario != "custom" or old.scenario != "custom"
        if scenario_walk:
            self._switch(new)
            self._notify("Gait", f"scenario: {new.scenario}", "info")
            if new.scenario != "custom":  # show the scenario's timing on the sliders
                g = solve(new)[1]
                lo, hi = frequency_range(new.height)
                shown = {"step_frequency": round(min(max(g.step_frequency, lo), hi), 2),
                         "double_support": round(min(max(100 * g.ds_fraction, 0.0), 40.0), 1)}
                self.settings = new.with_(**shown)
                self.gui_sync.update(shown)
        else:
            params, _ = solve(new)
            changes = _differs(self.walker.target, params)
            if changes:
                try:
                    self.walker.set(**changes)
                except INFEASIBLE as err:  # should not happen: solve() succeeded
                    self._notify("Infeasible setting", str(err), "warning")
                    self.settings = old
        return self.settings

    def _clamped(self, req: Settings) -> Settings:
        out = {}
        for n, spec in SPECS.items():
            v = getattr(req, n)
            low, high = (frequency_range(req.height) if n == "step_frequency"
                         else (spec.low, spec.high))
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                v = getattr(self.settings, n)
            out[n] = min(max(float(v), low), high)
        return req.with_(**out)

    def _start_push(self, direction: str, magnitude: float, duration: float,
                    timing: float) -> None:
        w = self.walker
        weight = w.model.weight
        ux, uy = PUSH_DIRECTIONS[direction]
        mag = min(max(magnitude if math.isfinite(magnitude) else 0.0, 0.0), 100.0) / 100.0
        force = (ux * mag * weight, uy * mag * weight)
        duration = min(max(duration if math.isfinite(duration) else 0.1, 0.01), 5.0)
        frac = (min(max(timing if math.isfinite(timing) else 0.0, 0.0), 100.0) / 100.0)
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
            for f in fields(Settings):
                if getattr(bad, f.name) != getattr(self._stable, f.name):
                    self.gui_sync[f.name] = getattr(self._stable, f.name)
            self.walker = self._build(self._stable)
            self._quick_falls = 0
            return
        self._notify("The walker fell", f"{fall.reason if fall else 'fall'}: reset.", "error")
        self.walker.reset()
        self.readouts.reset()
        self._since_reset = 0.0

    # -- the frame -------------------------------------------------------------------------
    def step(self, wall_dt: float) -> Frame:
        """One display frame of ``wall_dt`` [s] of wall time."""
        pending, pushes, reset = self._take()
        if pending:
            self.apply(pending)
        if reset:
            self.walker = self._build(self.settings)
        for p in pushes:
            self._start_push(*p)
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
                    self.walker = w = self._build(self.settings)
                self._since_reset += dt
                self._since_fall += dt
                if w.fallen:
                    fell = True
                    self._handle_fall()
                    w = self.walker
                elif self._since_reset > STABLE_TIME and w.parameters == w.target:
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
        values = self.readouts.update(snap, state)
        footprint = None
        if snap.stride != self._last_stride:
            self._last_stride = snap.stride
            footprint = w.state.stance_foot.copy()
        pose = (skeleton.pose(snap, self.settings.clearance_fraction)
                if self.compute_pose else None)
        return Frame(snap, pose, values, np.asarray(snap.push, dtype=float), fell, footprint)

    @staticmethod
    def _recovering(w: Walker) -> bool:
        if not w.errors:
            return False
        e = w.errors[-1]
        h1 = w.model.body.h1
        v = math.sqrt(w.model.gravity * h1)
        scale = np.array([h1] * 4 + [v] * 4)
        if e.shape != scale.shape:
            return False
        return float(np.max(np.abs(e) / scale)) > 0.02
