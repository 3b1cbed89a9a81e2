"""Where the walker will step next (issue 14): the footholds of ``Walker.plan`` as marks
on the ground, and the planned single-support times as a readout line.

A plan is the walker walked ahead in closed form without further pushes
(``threelp.walker_views``): about 0.5 ms while walking, 7-34 ms while a push acts (the
copy re-plans as the walker's observer sees the push go), 1-2 ms after it.  So
``PlanWatch`` takes one at each stride start and, while the walker recovers, at most
``PLAN_RATE`` times a second of walker time, and none while a push acts or the observer
still sees it (``Walker.sees_push``, a frame or two longer): the marks are hidden then
(the landings move from frame to frame as the push goes on), and come back with the plan
of the catch.

The marks are flat plates in the ground plane along the heading each foot lands with
(``StepPlan.headings``), on the slope the walk is on; they are sent only when the plan
changes.
"""

from __future__ import annotations

import math

import numpy as np
import viser

from app.footprints import draw_plates
from threelp import frames
from threelp.rotation import from_matrix
from threelp.walker import Snapshot, StepPlan, Walker

__all__ = ["PLAN_RATE", "STEPS", "PlanMarks", "PlanWatch", "plan_text"]

PLAN_RATE = 4.0  # [1/s of walker time] plans at most this often while recovering
STEPS = 3  # landings planned ahead
MARK_COLOR = (230, 110, 0)


class PlanWatch:
    """The walker's plan of its next ``STEPS`` landings, taken when it may have changed."""

    def __init__(self) -> None:
        self.plan: StepPlan | None = None
        self._walker: Walker | None = None  # whose plan it is
        self._stride = -1  # ... taken in this stride
        self._time = -math.inf  # [s] walker time of the plan

    def update(self, w: Walker, snap: Snapshot, recovering: bool) -> StepPlan | None:
        """The plan to show for this frame (``None`` while a push acts or is still seen,
        or if the walker has fallen)."""
        if w.fallen or w.sees_push or bool(np.any(np.asarray(snap.push) != 0.0)):
            self.plan, self._walker = None, None
            return None
        due = w is not self._walker or int(snap.stride) != self._stride or (
            recovering and w.time - self._time >= 1.0 / PLAN_RATE)
        if due:
            plan = w.plan(STEPS)
            self.plan = plan if len(plan.times) else None
            self._walker, self._stride, self._time = w, int(snap.stride), w.time
        return self.plan


def plan_text(plan: StepPlan | None) -> str:
    """The readout line of ``plan``: the single supports of the next landings [s] against
    the gait's own (empty without a plan)."""
    if plan is None or not len(plan.t_ss):
        return ""
    times = " / ".join(f"{t:.2f}" for t in plan.t_ss)
    return f"Next single supports: {times} s (gait {plan.t_ss_nominal:.2f} s)"


def mark_poses(plan: StepPlan, slope: float) -> tuple[np.ndarray, np.ndarray]:
    """World positions (n, 3) [m] and unit quaternions (n, 4) of the marks of ``plan``
    on ground of ``slope`` [rad]: each plate along its landing heading."""
    heads = plan.headings if plan.headings is not None else np.zeros(len(plan.times))
    wxyz = np.array([from_matrix(frames.stride_to_world(float(h), slope)) for h in heads])
    return np.asarray(plan.footholds, dtype=float), wxyz.reshape(-1, 4)


class PlanMarks:
    """The marks of the planned footholds in the scene (``/world/planned``)."""

    def __init__(self, scene: viser.SceneApi, mesh: tuple[np.ndarray, np.ndarray]) -> None:
        self._scene = scene
        self._mesh = mesh
        self._handle = None
        self._shown: StepPlan | None = None

    @property
    def positions(self) -> np.ndarray:
        """The marks' world positions as drawn, ``(n, 3)`` [m] (none while hidden)."""
        if self._handle is None or self._shown is None:
            return np.zeros((0, 3))
        return np.asarray(self._handle.batched_positions, dtype=float)

    @property
    def orientations(self) -> np.ndarray:
        """The marks' unit quaternions (w, x, y, z) as drawn, ``(n, 4)``."""
        if self._handle is None or self._shown is None:
            return np.zeros((0, 4))
        return np.asarray(self._handle.batched_wxyzs, dtype=float)

    def show(self, plan: StepPlan | None, slope: float, visible: bool) -> None:
        """Draw ``plan`` (hide the marks for ``None`` or ``visible=False``)."""
        if plan is None or not visible:
            if self._handle is not None and self._shown is not None:
                self._handle.visible = False
            self._shown = None
            return
        if plan is self._shown:
            return
        pos, wxyz = mark_poses(plan, slope)
        self._handle = draw_plates(self._scene, self._handle, "/world/planned", self._mesh,
                                   pos, wxyz, batched_colors=MARK_COLOR, material="toon3",
                                   cast_shadow=False, receive_shadow=False)
        self._handle.visible = True
        self._shown = plan
