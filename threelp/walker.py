"""``Walker``: a 3LP walker under time-projection control, advanced in closed form.

One object owns the state and everything that acts on it:

- the state ``q`` (12, the slope frame: x up the slope, y left, z normal) with the stance
  foot ``X3``, the swing (or trailing) foot ``X2`` and the pelvis ``x1``; ``d = +1`` when the
  right foot is the stance foot;
- the periodic gait and its ``TimeProjection`` controller (designed in the right-stance
  frame; left-stance strides are mirrored);
- pushes on the torso (``threelp.pushes``: constant forces over time windows merged into
  one bounded schedule), which the controller never sees;
- run-time changes of the gait and world parameters: ``set`` plans the path (one
  intermediate ``GaitParameters`` per stride, ``threelp.parameters.spread``), checks that
  every intermediate gait exists and that the undisturbed walker gets through without a
  fall (slowing the spread if it would), and refuses the change if nothing works;
- falls: a footstep or pelvis offset outside the model's valid range stops the walker
  with a ``FallError`` in ``walker.fall`` until ``reset()``.

``advance(dt)`` evaluates the exact flow of the linear model between events (phase
switch, touch-down, push start and end, the control clock's ticks), updating the
time-projection correction at every stride start and on the control clock while a push
acts or is still seen (``threelp.walker_pushes``): no numerical integration anywhere.
Gaits and controllers come from ``GaitParameters.solved()`` (memoized), so what the app
checked is what the walker takes: nothing is solved twice.
"""

from __future__ import annotations

import numpy as np

from threelp.changes import planned_change
from threelp.control import TimeProjection, mirror_Q, mirror_R
from threelp.errors import (
    FallError,
    ParameterError,
    check_instance,
    check_range,
)
from threelp.flow import stride_flow
from threelp.gait import Gait
from threelp.model import Model
from threelp.parameters import MAX_STEP, GaitParameters
from threelp.pushes import Push, PushSchedule
from threelp.snapshot import Snapshot, StepPlan, WalkerState, contact_inputs, slope_to_world
from threelp.steering import WalkerSteering, check_turn_rate
from threelp.walker_falls import WalkerFalls
from threelp.walker_pushes import PUSH_LIMIT, PUSH_TIME_LIMIT, WalkerPushes
from threelp.walker_strides import WalkerStrides
from threelp.walker_views import WalkerViews

__all__ = ["MAX_STEP", "PUSH_LIMIT", "PUSH_TIME_LIMIT", "GaitParameters", "Push", "Snapshot",
           "StepPlan", "Walker", "WalkerState", "contact_inputs", "slope_to_world"]

_EPS = 1e-12


class Walker(WalkerViews, WalkerSteering, WalkerFalls, WalkerPushes, WalkerStrides):
    """A 3LP walker: ``advance(dt)``, ``push(...)``, ``set(...)``, ``state``, ``fall``.

    ``Walker(model, gait)`` starts on the periodic orbit of ``gait`` at the beginning of a
    right-stance stride with the stance foot at the origin.  ``Walker.from_parameters``
    builds model and gait from a ``GaitParameters``.  ``input_cost`` (log10, -4..4) weights
    the controller's hip torques; ``controller`` takes a ready ``TimeProjection`` of
    ``gait`` instead (e.g. the hip-only design, ``ankle=False``).
    """

    def __init__(self, model: Model, gait: Gait, *, input_cost: float = 0.0,
                 parameters: GaitParameters | None = None,
                 controller: TimeProjection | None = None) -> None:
        check_instance("model", model, Model)
        check_instance("gait", gait, Gait)
        if gait.model != model:
            raise ParameterError("gait", gait.name, reason="gait was solved for another model")
        if parameters is not None:
            check_instance("parameters", parameters, GaitParameters)
            input_cost = parameters.input_cost
        if controller is None:
            controller = TimeProjection.design(gait, input_cost)
        elif not (isinstance(controller, TimeProjection) and controller.gait is gait):
            raise ParameterError("controller", type(controller).__name__,
                                 reason="a TimeProjection designed for this gait")
        self._params = parameters or GaitParameters(
            body=model.body, speed=gait.speed, step_frequency=gait.step_frequency,
            ds_fraction=gait.ds_fraction, torso_angle=model.torso_angle, slope=model.slope,
            drag=model.drag, gravity=model.gravity, input_cost=controller.input_cost)
        self._target = self._params
        self._plan: list[GaitParameters] = []  # one parameter set per coming stride
        self._install(gait, controller)
        self._pushes = PushSchedule()
        self.time = 0.0
        self.stride = 0
        # world = slope_to_world(slope) @ p + offset: a slope change re-anchors the slope
        # plane at the stance foot, so nothing moves in the world when the ground tilts
        self.offset = np.zeros(3)
        self._init_steering()
        self._torso_from = self.model.torso_angle  # drawn torso angle eases in per stride
        self._slope_from = self.model.slope  # and so does the drawn slope
        self._yaw_from = 0.0  # and on a slope the frame yawed at the last landing
        self._pending: tuple[Gait, TimeProjection, GaitParameters] | None = None
        self.transition_warning: str | None = None
        self.q = np.zeros(12)
        self.reset()

    @classmethod
    def from_parameters(cls, params: GaitParameters) -> Walker:
        check_instance("params", params, GaitParameters)
        gait, controller = params.solved()
        return cls(gait.model, gait, parameters=params, controller=controller)

    # -- state ---------------------------------------------------------------------------
    def _install(self, gait: Gait, controller: TimeProjection) -> None:
        self.gait = gait
        self.model = gait.model
        self.controller = controller
        self.flow = controller.flow
        self._unit = stride_flow(gait.model, gait.t_ds, 1.0).ss  # any landing time
        self.t_ss = gait.t_ss  # single support of the stride being walked [s]

    def reset(self) -> None:
        """Back on the periodic orbit, right stance, at the current position (no fall)."""
        origin = self.q[4:6].copy() if np.all(np.isfinite(self.q[4:6])) else np.zeros(2)
        q = self.gait.Q0.copy()
        q[0:6] += np.tile(origin, 3)
        self.q = q
        self.d = 1
        self.t = 0.0  # stride time
        self.t_ss = self.gait.t_ss
        self._start_clock()
        self.dU = np.zeros(8)
        self._knot: tuple[float, np.ndarray] | None = None  # (stride time [s], dU from then)
        self._cross = 0.0  # the planned landing's crossover (threelp.swing_knot.Plan)
        self._side_step: bool | None = None  # and whether the stride side-steps a push
        self._disturbed = False
        self._ticks: float | None = None  # the control clock's start while disturbed [s]
        self._replan_at = np.inf  # and its next tick [s]
        self._observing = False  # a disturbance observer runs while pushes act
        self._force_seen: np.ndarray | None = None
        self._q_pred = self.q.copy()
        self._Sw = np.zeros((12, 2))
        self.foot_error = np.zeros(2)  # trailing foot X2 - X3 error at the stride start
        self.fall: FallError | None = None
        self._heading_reset()
        self._pushes.clear()
        self.errors: list[np.ndarray] = []  # stride-start errors E (right-stance frame)

    @property
    def parameters(self) -> GaitParameters:
        """The parameters in effect (``target`` holds where run-time changes are heading)."""
        return self._params

    @property
    def target(self) -> GaitParameters:
        return self._target

    @property
    def fallen(self) -> bool:
        return self.fall is not None

    @property
    def sees_push(self) -> bool:
        """The disturbance observer still sees a push (a frame or two after it ends): the
        controller re-plans every frame until it does not."""
        return self._force_seen is not None

    @property
    def support(self) -> str:
        return "right" if self.d == 1 else "left"

    @property
    def phase(self) -> str:
        return "double" if self.t < self.gait.t_ds else "single"

    def _inputs(self, at: float | None = None) -> np.ndarray:
        """``R`` in the current frame: periodic inputs + correction, mirrored for ``d = -1``,
        with the push acting at walker time ``at`` [s] (``None``: now)."""
        R = self.gait.R.copy()
        R[:8] += self.dU
        if self.d == -1:
            R = mirror_R(R)
        F = self._pushes.force(self.time if at is None else at)
        R[8] += F[0]
        R[9] += F[1]
        return R

    def _frame(self, q: np.ndarray) -> np.ndarray:
        """The state in the right-stance frame of the current stride."""
        return q if self.d == 1 else mirror_Q(q)

    def error(self) -> np.ndarray:
        """Current ``e(t)`` (8) in the right-stance frame."""
        return self.controller._error(self._frame(self.q), min(self.t, self.gait.t_stride))

    # -- actions -------------------------------------------------------------------------
    def switch_gait(self, gait: Gait, input_cost: float | None = None) -> None:
        """Walk ``gait`` (e.g. one of seed 000's scenarios) from the next stride start on,
        from wherever the walker is: the controller carries the state over, nothing jumps.

        The gains are designed now (raises ``ControlError`` / ``ParameterError`` if they
        cannot be); later ``set(...)`` calls go back to ``periodic_gait`` gaits."""
        check_instance("gait", gait, Gait)
        cost = self._target.input_cost if input_cost is None else input_cost
        ctrl = TimeProjection.design(gait, cost)
        m = gait.model
        params = GaitParameters(body=m.body, speed=gait.speed, step_frequency=1 / gait.t_stride,
                                ds_fraction=gait.t_ds / gait.t_stride,
                                torso_angle=m.torso_angle, slope=m.slope, drag=m.drag,
                                gravity=m.gravity, input_cost=ctrl.input_cost)
        self._pending = (gait, ctrl, params)
        self._plan = []
        self._target = params

    def set(self, **changes: object) -> GaitParameters:
        """Change gait / world parameters while walking (applied from the next stride).

        Accepts the fields of ``GaitParameters`` (``body``, ``speed``, ``step_frequency``,
        ``ds_fraction``, ``step_width``, ``torso_angle``, ``slope``, ``drag``, ``gravity``,
        ``input_cost``) and ``turn_rate`` [rad/s] (``threelp.steering``: from the next
        stride start, walked within the per-step turn limit; it ends a path being
        followed).  A gait change is planned now: spread over strides (``MAX_STEP`` per
        stride), every intermediate gait solved, and the undisturbed walk through them
        checked for falls (a slower spread is tried if one would fall).  A request that
        cannot be walked raises ``GaitError`` / ``ControlError`` / ``ParameterError`` and
        changes nothing.  Returns the new target.
        """
        rate = check_turn_rate(changes.pop("turn_rate")) if "turn_rate" in changes else None
        if rate is not None and not changes:
            self._set_turn_rate(rate)
            return self._target
        target = self._target.with_(**changes)
        plan = list(planned_change(self._params, target, self.gait))
        if rate is not None:
            self._set_turn_rate(rate)
        self._target = target
        self._plan = plan
        self._pending = None
        return target

    # -- dynamics ------------------------------------------------------------------------
    def _control_update(self) -> None:
        """Re-solve the correction from the measured state (time projection).

        Called at every stride start and, inside a stride, at the control clock's ticks
        while something the controller does not model (a push) acts or is still seen
        (``threelp.walker_pushes``); otherwise the state is exactly where the last update
        predicted and the correction stands (so undisturbed walking does not depend on
        ``dt``)."""
        self._disturbed = False
        F = self._observe()
        self._next_tick()  # the control clock runs on while a push acts or is seen
        if F is not None:
            self._yield_turn(F)
            F = F * np.array([1.0, self.d])  # into the right-stance frame
        share = self.swing_share
        plan = self.controller._plan(self._frame(self.q), self.t, self.t_ss, self.foot_error,
                                     self.dU if self.t > 0 else None, True, F,
                                     -self.d * self.turn, self._cross if self.t > 0 else 0.0,
                                     self._side_step if self.t > 0 else None)
        self.t_ss, self._cross, self._side_step = plan.tau, plan.cross, plan.side_step
        if self.t > self.gait.t_ds:  # the rest of the swing spreads over the new landing
            self._share_at = (self.t, share)
        self.dU = self.controller._clip(plan.dU)
        knot = plan.knot  # the swing hip bends there: the correction switches (same torque)
        self._knot = None if knot is None else (self.gait.t_ds + knot.s,
                                                knot.after(self.dU, plan.tau))

    def _next_event(self, t_end: float) -> float:
        """Earliest walker time in ``(time, t_end]`` where the inputs or the phase change."""
        g = self.gait
        end = g.t_ds if self.t < g.t_ds - _EPS else g.t_ds + self.t_ss
        if self._knot is not None:
            end = min(end, self._knot[0])
        boundary = self.time + (end - self.t)
        if self._disturbed and self._replan_at < t_end - _EPS:
            boundary = min(boundary, self._replan_at)  # the control clock's next tick
        return min(t_end, boundary, self._pushes.next_change(self.time + _EPS))

    def advance(self, dt: float) -> FallError | None:
        """Evolve by ``dt`` [s] (0 .. 60) in closed form; returns any fall."""
        dt = check_range("dt", dt, 0.0, 60.0, "s")
        if self.fall is not None:
            return self.fall
        t_end = self.time + dt
        while self.time < t_end - _EPS:
            if self._replan_due():
                self._control_update()
            # the pushes as they act from just after now: a push window that starts or
            # ends within _EPS of now (frames summed up to it) counts as begun or over, as
            # next_change takes it (at 240 fps a push's first frame was lost)
            at = self.time + _EPS
            if self._pushes.acting(at):  # leaves the controller's prediction
                self._notice()
                if not self._observing:
                    self._q_pred, self._Sw = self.q.copy(), np.zeros((12, 2))
                    self._observing = True
            elif self._force_seen is not None:
                self._notice()  # re-plan until the observer sees no push
            t_next = self._next_event(t_end)
            tau = t_next - self.time
            y = np.concatenate([self.q, self._inputs(at), [1.0]])
            g = self.gait
            if self.t < g.t_ds - _EPS:
                tau = min(tau, g.t_ds - self.t)
                Phi = self.flow.phase_map("ds", self.t, self.t + tau)
            else:
                s0 = self.t - g.t_ds
                tau = min(tau, self.t_ss - s0)
                Phi = self._ss_map(s0, s0 + tau)
            self.q = Phi @ y
            if self._observing:  # the prediction without a push, and its push sensitivity
                y[:12] = self._q_pred
                y[20:22] -= self._pushes.force(at)
                self._q_pred = Phi @ y
                self._Sw = Phi[:, :12] @ self._Sw + Phi[:, 20:22]
            self.t += tau
            self.time += tau
            if self._knot is not None and self.t >= self._knot[0] - _EPS:
                self.dU, self._knot = self._knot[1].copy(), None
            if abs(self.t - g.t_ds) <= _EPS and g.t_ds > 0:
                self.t = g.t_ds
                self._q_toe_off = self.q.copy()
            if self.t >= g.t_ds + self.t_ss - _EPS:
                self._touch_down()
                if self.fall is not None:
                    return self.fall
            if not self._check_state():
                return self.fall
        self._pushes.prune(self.time)
        return None

    def _ss_map(self, s0: float, s1: float) -> np.ndarray:
        """``Phi`` (12 x 26) of single support from ``s0`` to ``s1`` [s] with this stride's
        landing time: the gait's own flow, or the unit flow with the ramps over ``t_ss``
        (``threelp.stepping``)."""
        if self.t_ss == self.gait.t_ss:
            return self.flow.phase_map("ss", s0, s1)
        Phi = self._unit.map(s1 - s0, s0)
        Phi[:, 16:20] /= self.t_ss
        return Phi
