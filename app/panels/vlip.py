"""The VLIP/HZD side panel: seed 002's self-synchronizing, self-stabilizing 3D pendulum.

A tab of the walk3lp app (``VlipPanel(server, tab)``) with

- controls: the ellipse parameter ``C`` [-], the height-oscillation amplitude ``a`` [m]
  (eq. 46), the step duration ``T`` [s], the nominal CoM height ``z0`` [m], the step length
  ``S`` and width ``D`` [m] (display and kinetic energy only: the normalized dynamics do not
  depend on them); a push (velocity change ``(dXdot, dYdot)`` [1/s] at the next support
  change) and a stability map of ``C`` x ``T`` or ``C`` x ``a`` computed in a background
  thread (progress bar, cancellable);
- plots: the CoM top view with footholds and the switching ellipse (Fig. 5 left), the
  Poincaré section of successive pre-impact states (Fig. 5 right), the synchronization
  measure ``L`` of eq. (37) and the kinetic energy per step, the return-map eigenvalues
  against the unit circle, and the stability contour map with the 3D LIP bounds
  ``1 < C < (Xdot0/Ydot0)^2`` of eq. (45);
- in the 3D scene under ``/vlip/...``: the VLIP walker — point mass, telescoping legs, the
  massless swing foot following its virtual constraints (eqs. 32–34), the switching ellipse
  on the ground — placed beside the 3LP skeleton (``anchor``, default ``y = +1.5`` m). With
  "follow" on (the default) the walker walks on a treadmill: its CoM stays at
  ``anchor[0]`` (the app may set ``anchor`` every frame, e.g. to the skeleton's pelvis);
  off, it walks away from ``anchor`` along +x;
- the same Poincaré view for the 3LP walker (``track_3lp(walker)``): the stride-start
  errors ``E`` of the time-projection controller per stride (``walker.errors``) and the
  closed-loop eigenvalues (``walker.controller.eigenvalues()``), the link between the two
  halves of the app.

Threading: GUI callbacks only set flags. A worker thread computes orbits, eigenvalues,
simulations and plot images; a second thread computes stability maps. ``update(dt)``, called
by the app's display loop, advances the walker along precomputed step paths (spline
evaluation only) and pushes finished results to the GUI (at most one image per frame), so it
stays cheap (about 0.5 ms, ``python -m tests.benchmarks vlip``).

The walker walks in chunks of simulated steps (``threelp.vlip.simulate``). A parameter change
or a push starts a new chunk at the first support change at least ``SWITCH_MARGIN`` ahead,
so the CoM path stays continuous (a new parameter set places the new stance foot under the
CoM where the new orbit starts; the velocity then jumps to the new orbit's); the next chunk
is computed a few steps before the current one ends. A fall (the CoM stops moving forward,
or the switch comes before the swing foot is placed) is shown, and after ``restart_delay``
the walker restarts on the periodic orbit.

App hooks: ``anchor`` (3,) [m], ``rate`` (real-time factor; 0 pauses), ``track_3lp(walker)``,
``perturb(dv)``, ``start_stability_map()`` / ``cancel_stability_map()``, ``stability``.
"""

from __future__ import annotations

import math
import os
import pickle
import queue
import subprocess
import sys
import threading
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import viser
from numpy.typing import NDArray

from threelp.errors import GaitError, ThreeLPError
from threelp.vlip import (
    PeriodicOrbit,
    ReturnMapEigenvalues,
    Simulation,
    StabilityMap,
    SwingFoot,
    lambda_L,
    lip_periodic_velocities,
    periodic_orbit,
    return_map_eigenvalues,
    simulate,
    stability_map,
    synchronization_interval,
)

__all__ = ["VlipPanel"]

FloatArray = NDArray[np.float64]

#: Steps simulated per walker chunk (extensions), and for the first chunk after a parameter
#: change or push (short, so that it is ready before the support change it starts at).
CHUNK_STEPS = 30
FIRST_STEPS = 8
#: Steps shown in the per-step and Poincaré plots after a parameter change or push.
PLOT_STEPS = 30
#: A new chunk starts at the first support change at least this far ahead [s].
SWITCH_MARGIN = 0.25
#: The next chunk is requested this many steps before the current one ends.
EXTEND_AHEAD = 4
#: Largest walker time step per frame [s] (a stalled frame does not jump far).
MAX_DT = 0.25
#: Run the heavy jobs in a child process (False: in worker threads of this process). The
#: environment variable ``WALK3LP_VLIP_CHILD=0`` turns it off.
USE_CHILD_PROCESS = os.environ.get("WALK3LP_VLIP_CHILD", "1") != "0"
#: Seconds the compute child may take to start.
CHILD_START_TIMEOUT = 60.0
#: CoM trail points and footholds kept in the scene.
TRAIL_POINTS = 240
TRAIL_FEET = 16
#: Labels and colours of the 3LP stride-start error components (control.py's ``E``).
E_LABELS = ("x1-X2 x [m]", "x1-X2 y [m]", "x1-X3 x [m]", "x1-X3 y [m]", "x1dot x [m/s]",
            "x1dot y [m/s]")
E_COLORS = ("#1f77b4", "#aec7e8", "#2ca02c", "#98df8a", "#d62728", "#ff9896")
#: Image size of the matplotlib plots [px].
PLOT_SIZE = (420, 330)


@dataclass(frozen=True)
class Params:
    """The panel's parameters: ``C`` [-], ``a`` [m], ``T`` [s], ``z0`` [m], ``S``, ``D`` [m]."""

    C: float = 1.1
    a: float = 0.02
    T: float = 0.7
    z0: float = 0.7
    S: float = 0.3
    D: float = 0.15


@dataclass
class Chunk:
    """A stretch of walking: a ``Simulation`` placed in the world.

    ``base`` (2,) world ``(x, y)`` of the simulation's first stance foot [m]; ``flip`` +1 or
    -1, the world sign of the simulation's ``y`` axis; ``swing`` the swing-foot constraints
    of each step; ``t0`` [s] panel time at which the chunk starts; ``v0`` the perturbation
    ``(dXdot, dYdot, dzdot)`` [1/s, 1/s, m/s] of its first post-impact state from the orbit's
    (the ``perturbation`` given to ``simulate``); ``uid`` its identity (chunks cross the
    process boundary as copies); ``extends`` the ``uid`` of the chunk it continues unchanged
    from its end (None: it starts a new orbit or a push).
    """

    sim: Simulation
    base: FloatArray
    flip: float
    swing: list[SwingFoot]
    t0: float
    v0: tuple[float, float, float] = (0.0, 0.0, 0.0)
    uid: str = field(default_factory=lambda: uuid.uuid4().hex)
    extends: str | None = None

    @property
    def end_time(self) -> float:
        if self.sim.steps == 0:
            return self.t0
        return self.t0 + float(self.sim.start[-1] + self.sim.duration[-1])

    def world(self, k: int, xyz: FloatArray) -> FloatArray:
        """Stance-frame metric points (n, 3) of step ``k`` -> world (n, 3) [m]."""
        sim = self.sim
        lat = self.flip * sim.lateral[k]
        out = np.empty_like(xyz)
        out[:, 0] = self.base[0] + sim.footholds[k, 0] + xyz[:, 0]
        out[:, 1] = self.base[1] + self.flip * sim.footholds[k, 1] + lat * xyz[:, 1]
        out[:, 2] = xyz[:, 2]
        return out


@dataclass
class Analysis:
    """What the worker computed for one parameter set or push: the orbit, its return-map
    eigenvalues (None if a perturbed step is not regular), ``PLOT_STEPS`` simulated steps
    from the walker's new start, the plot images and the per-step data."""

    params: Params
    orbit: PeriodicOrbit
    eig: ReturnMapEigenvalues | None
    sim: Simulation
    images: dict[str, np.ndarray] = field(default_factory=dict)
    per_step: tuple[FloatArray, FloatArray, FloatArray] | None = None
    message: str = ""


def _figure(size: tuple[int, int] = PLOT_SIZE) -> tuple[Any, Any]:
    """A thread-safe Agg figure (no pyplot state) of ``size`` pixels."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size[0] / 100, size[1] / 100), dpi=100)
    FigureCanvasAgg(fig)
    # fixed margins (tight_layout would cost a third of the rendering time)
    fig.subplots_adjust(left=0.16, right=0.96, bottom=0.14, top=0.91)
    return fig, fig.add_subplot(1, 1, 1)


def _render(fig: Any) -> np.ndarray:
    """RGB uint8 image of an Agg figure."""
    fig.canvas.draw()
    img = np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()
    return img


def _blank(text: str, size: tuple[int, int] = PLOT_SIZE) -> np.ndarray:
    fig, ax = _figure(size)
    ax.axis("off")
    ax.text(0.5, 0.5, text, ha="center", va="center", wrap=True, fontsize=9)
    return _render(fig)


class VlipPanel:
    """The VLIP/HZD tab. ``update(dt)`` every display frame, ``close()`` at shutdown."""

    def __init__(self, server: viser.ViserServer, tab: Any) -> None:
        self.server = server
        self.anchor = np.array([0.0, 1.5, 0.0])
        #: Wall time [s] a fallen walker lies still before it restarts on the orbit.
        self.restart_delay = 2.0
        #: Walker time per wall time (the app may set its real-time factor, 0 to pause).
        self.rate = 1.0
        self._params = Params()
        self._time = 0.0
        self._chunk: Chunk | None = None
        self._next_chunk: Chunk | None = None
        self._extensions: dict[str, Chunk] = {}  # extension of the waiting next chunk
        self._analysis: Analysis | None = None
        self._results: queue.Queue[tuple[str, int, Any]] = queue.Queue()
        self._jobs: queue.Queue[tuple[str, int, Any]] = queue.Queue()
        self._gen = 0  # generation: a parameter change or push makes older results stale
        self._inflight: int | None = None  # generation of the params/push job under way
        self._closed = threading.Event()
        self._map_cancel = threading.Event()
        self._map_thread: threading.Thread | None = None
        self._map_progress = 0.0
        self._map_result: StabilityMap | None = None
        self._map_image: np.ndarray | None = None
        self._map_status = ""
        self._map_lock = threading.Lock()
        self._extend_requested = False
        self._params_dirty = True
        self._push_pending: tuple[float, float] | None = None
        self._fell_at: float | None = None
        self._restarting = False
        self._last_orbit: PeriodicOrbit | None = None  # (worker thread only)
        self._compute = _Compute("vlip-worker")
        self._map_compute = _Compute("vlip-map")
        self._step = -1
        self._com_world: FloatArray | None = None
        self._drawn: Chunk | None = None
        self._trail_pts = np.zeros((0, 3))
        self._feet: list[FloatArray] = []
        self._pending_images: dict[str, np.ndarray] = {}
        self._walker_3lp: Any = None
        self._seen_3lp: tuple[int, int, int] = (-1, -1, -1)
        self.frames = 0

        with tab:
            self.gui_C = server.gui.add_slider("C (ellipse)", 0.9, 2.5, 0.01, 1.1,
                                               hint="switching ellipse parameter, eqs. 29-31")
            self.gui_a = server.gui.add_slider("a [m]", 0.0, 0.05, 0.001, 0.02,
                                               hint="CoM height oscillation amplitude, eq. 46")
            self.gui_T = server.gui.add_slider("T [s]", 0.4, 1.0, 0.01, 0.7,
                                               hint="step duration")
            self.gui_z0 = server.gui.add_slider("z0 [m]", 0.4, 1.2, 0.01, 0.7,
                                                hint="nominal CoM height")
            self.gui_S = server.gui.add_slider("S [m]", 0.1, 0.8, 0.01, 0.3,
                                               hint="step length (display, energy)")
            self.gui_D = server.gui.add_slider("D [m]", 0.05, 0.4, 0.01, 0.15,
                                               hint="step width (display, energy)")
            self.gui_push = server.gui.add_vector2("push dXdot, dYdot [1/s]", (0.1, 0.05),
                                                   step=0.01)
            self.gui_perturb = server.gui.add_button("Perturb",
                                                     hint="add the velocity change at the "
                                                     "next support change")
            self.gui_follow = server.gui.add_checkbox("follow (treadmill)", True)
            self.gui_info = server.gui.add_markdown("computing ...")
            self.gui_top = server.gui.add_image(_blank("CoM top view"), label="CoM top view")
            self.gui_section = server.gui.add_image(_blank("Poincaré section"),
                                                    label="Poincaré section")
            self.gui_per_step = server.gui.add_uplot(
                (np.zeros(2), np.zeros(2), np.zeros(2)),
                ({"label": "step"},
                 {"label": "L [1/s^2]", "stroke": "#1f77b4", "scale": "L"},
                 {"label": "KE [J/kg]", "stroke": "#d62728", "scale": "E"}),
                title="synchronization measure L and kinetic energy per step",
                scales={"x": {"time": False}, "L": {"auto": True}, "E": {"auto": True}},
                axes=({}, {"scale": "L", "label": "L"},
                      {"scale": "E", "side": 1, "label": "KE", "grid": {"show": False}}),
                aspect=1.6)
            self.gui_eig = server.gui.add_image(_blank("eigenvalues"), label="eigenvalues")
            with server.gui.add_folder("Stability map"):
                self.gui_map_axis = server.gui.add_dropdown(
                    "axes", ("C x T (fixed a)", "C x a (fixed T)"),
                    initial_value="C x T (fixed a)")
                self.gui_map_n = server.gui.add_slider("grid points per axis", 4, 40, 1, 12)
                self.gui_map_go = server.gui.add_button("Compute stability map")
                self.gui_map_cancel = server.gui.add_button("Cancel", disabled=True)
                self.gui_map_bar = server.gui.add_progress_bar(0.0, animated=False)
                self.gui_map_info = server.gui.add_markdown("")
                self.gui_map = server.gui.add_image(_blank("press Compute"),
                                                    label="max |eigenvalue|")
            with server.gui.add_folder("3LP walker: time-projection Poincaré view"):
                self.gui_3lp_info = server.gui.add_markdown("no 3LP walker attached")
                e_series = tuple({"label": lab, "stroke": col, "scale": "m" if i < 4 else "m/s"}
                                 for i, (lab, col) in enumerate(zip(E_LABELS, E_COLORS,
                                                                    strict=True)))
                self.gui_3lp_errors = server.gui.add_uplot(
                    (np.zeros(2), *(np.zeros(2) for _ in E_LABELS)),
                    ({"label": "stride"}, *e_series),
                    title="stride-start error E per stride",
                    scales={"x": {"time": False}, "m": {"auto": True},
                            "m/s": {"auto": True}},
                    axes=({}, {"scale": "m", "label": "[m]"},
                          {"scale": "m/s", "side": 1, "label": "[m/s]",
                           "grid": {"show": False}}),
                    aspect=1.6)
                self.gui_3lp_eig = server.gui.add_image(_blank("closed-loop eigenvalues",
                                                               (330, 330)),
                                                        label="closed-loop eigenvalues")

        for h in (self.gui_C, self.gui_a, self.gui_T, self.gui_z0, self.gui_S, self.gui_D):
            h.on_update(self._on_params)
        self.gui_perturb.on_click(self._on_perturb)
        self.gui_map_go.on_click(lambda _: self.start_stability_map())
        self.gui_map_cancel.on_click(lambda _: self.cancel_stability_map())

        scene = server.scene
        self._root = scene.add_frame("/vlip", show_axes=False, position=tuple(self.anchor))
        self._com = scene.add_icosphere("/vlip/com", radius=0.05, color=(230, 120, 30))
        z = np.zeros((2, 2, 3))
        self._legs = scene.add_line_segments(
            "/vlip/legs", z, np.array([[[40, 40, 40]] * 2, [[120, 120, 220]] * 2], np.uint8),
            thickness=0.012)
        self._swing_foot = scene.add_icosphere("/vlip/swing_foot", radius=0.02,
                                               color=(60, 60, 200))
        self._stance_foot = scene.add_icosphere("/vlip/stance_foot", radius=0.02,
                                                color=(40, 40, 40))
        self._ellipse = scene.add_line_segments("/vlip/ellipse", np.zeros((1, 2, 3)),
                                                (200, 40, 40), thickness=0.006)
        self._trail = scene.add_line_segments("/vlip/com_path", np.zeros((1, 2, 3)),
                                              (230, 120, 30), thickness=0.004)
        self._footholds = scene.add_point_cloud("/vlip/footholds", np.zeros((1, 3)),
                                                (60, 60, 60), point_size=0.03)

        self._worker = threading.Thread(target=self._work, name="vlip-panel", daemon=True)
        self._worker.start()

    # -- callbacks: flags only -----------------------------------------------------------
    # -- callbacks: flags only -----------------------------------------------------------
    def _on_params(self, _: Any) -> None:
        self._params_dirty = True

    def _on_perturb(self, _: Any) -> None:
        self.perturb()

    def perturb(self, dv: tuple[float, float] | None = None) -> None:
        """Push the pendulum: add ``dv = (dXdot, dYdot)`` [1/s] (default: the GUI's value)
        to its velocity at a coming support change (the first at least ``SWITCH_MARGIN``
        ahead, so the walker's path stays continuous)."""
        v = self.gui_push.value if dv is None else dv
        push = (float(v[0]), float(v[1]))
        if all(math.isfinite(x) for x in push):
            self._push_pending = push

    def read_params(self) -> Params:
        """The parameters currently set in the GUI."""
        return Params(float(self.gui_C.value), float(self.gui_a.value),
                      float(self.gui_T.value), float(self.gui_z0.value),
                      float(self.gui_S.value), float(self.gui_D.value))

    # -- the display loop ----------------------------------------------------------------
    def update(self, dt: float) -> None:
        """Advance the walker by ``dt`` [s] and push any finished results to the GUI."""
        if self._closed.is_set():
            return
        if not (math.isfinite(dt) and dt >= 0.0):
            dt = 0.0
        self.frames += 1
        if self._params_dirty:
            self._params_dirty = False
            self._params = self.read_params()
            self._gen += 1
            self._inflight = self._gen
            self._jobs.put(("params", self._gen, (self._params, self._switch_point())))
        if (self._push_pending is not None and self._chunk is not None
                and self._inflight is None):  # (a push waits for a new orbit's first chunk)
            push, self._push_pending = self._push_pending, None
            self._gen += 1
            self._inflight = self._gen
            self._jobs.put(("push", self._gen, (self._params, push, self._switch_point())))
        self._drain_results()
        rate = float(self.rate) if math.isfinite(self.rate) and self.rate > 0.0 else 0.0
        self._time += min(dt * rate, MAX_DT)
        self._advance_walker()
        self._update_map_gui()
        self._poll_3lp()
        if self._pending_images:  # at most one image encoding per frame
            name = next(iter(self._pending_images))
            self._image_handles()[name].image = self._pending_images.pop(name)

    def _image_handles(self) -> dict[str, Any]:
        return {"top": self.gui_top, "section": self.gui_section, "eig": self.gui_eig,
                "map": self.gui_map, "eig3lp": self.gui_3lp_eig}

    def _switch_point(self) -> tuple[Chunk, int] | None:
        """``(chunk, k)``: the chunk and step whose end is the walker's next support change
        at least ``SWITCH_MARGIN`` [s] ahead: in the current chunk (before the waiting
        ``_next_chunk`` starts), else in the waiting one. None: no usable chunk (start now)."""
        if self._chunk is None or self._fallen():
            return None
        horizon = self._time + SWITCH_MARGIN
        nxt = self._next_chunk
        for ch in (self._chunk, nxt):
            if ch is None or ch.sim.steps == 0:
                continue
            ends = ch.t0 + ch.sim.start + ch.sim.duration
            ok = ends >= horizon
            if ch is self._chunk and nxt is not None:
                # up to where the next chunk starts (its start too if it only extends this)
                ok &= (ends <= nxt.t0 + 1e-9) if nxt.extends == ch.uid else (
                    ends < nxt.t0 - 1e-9)
            ahead = np.flatnonzero(ok)
            if ahead.size:
                return ch, int(ahead[0])
        last = nxt if nxt is not None and nxt.sim.steps else self._chunk
        if last.sim.steps == 0 or last.sim.fell is not None:
            return None
        return last, last.sim.steps - 1

    def _fallen(self) -> bool:
        ch = self._chunk
        return ch is not None and (ch.sim.fell is not None or ch.sim.steps == 0) and (
            self._time >= ch.end_time and self._next_chunk is None)

    def _drain_results(self) -> None:
        while True:
            try:
                kind, gen, r = self._results.get_nowait()
            except queue.Empty:
                return
            if kind == "eig3lp":
                self._pending_images["eig3lp"] = r
                continue
            if kind == "extension":  # valid while the walker is on (or going to) its source
                src, nxt = r
                if (self._chunk is not None and src == self._chunk.uid
                        and self._next_chunk is None):
                    self._next_chunk = nxt
                    self._extend_requested = False
                elif self._next_chunk is not None and src == self._next_chunk.uid:
                    self._extensions = {src: nxt}
                continue
            if gen != self._gen:
                continue  # stale: parameters changed or another push since
            if kind in ("chunk", "message", "done"):
                self._inflight = None
            if kind == "chunk":
                self._extend_requested = False
                if self._chunk is None or r.t0 <= self._time:
                    self._set_chunk(r)
                else:
                    self._next_chunk = r
                self._fell_at, self._restarting = None, False
            elif kind == "analysis":
                self._show_analysis(r)
            elif kind == "message":
                self.gui_info.content = r

    def _set_chunk(self, ch: Chunk) -> None:
        self._chunk, self._next_chunk = ch, self._extensions.pop(ch.uid, None)
        self._extensions.clear()
        self._extend_requested = False
        self._step = -1
        if ch.t0 > self._time:
            self._time = ch.t0

    def _show_analysis(self, an: Analysis) -> None:
        self._analysis = an
        self.gui_info.content = an.message
        self._pending_images.update(an.images)
        if an.per_step is not None:
            self.gui_per_step.data = an.per_step

    def _advance_walker(self) -> None:
        nxt = self._next_chunk
        if nxt is not None and self._time >= nxt.t0:
            self._set_chunk(nxt)
        ch = self._chunk
        if ch is None:
            return
        sim = ch.sim
        if self._time >= ch.end_time and self._next_chunk is None:
            if sim.fell is not None or sim.steps == 0:
                self._time = ch.end_time  # fallen: lie still, then restart on the orbit
                if self._fell_at is None:
                    self._fell_at = time.monotonic()
                    self.gui_info.content = (f"**fell:** {sim.fell}; restarting from the "
                                             "periodic orbit")
                elif (time.monotonic() - self._fell_at > self.restart_delay
                      and not self._restarting):
                    self._restarting = True  # until the new chunk arrives
                    self._params_dirty = True
                if sim.steps == 0:
                    return
            else:
                self._time = ch.end_time  # the worker is late: wait at the support change
        if sim.steps == 0:
            return
        tau = self._time - ch.t0
        k = int(np.clip(np.searchsorted(sim.start, tau, side="right") - 1, 0, sim.steps - 1))
        if (not self._extend_requested and self._next_chunk is None and sim.fell is None
                and k >= sim.steps - EXTEND_AHEAD):
            self._extend_requested = True
            self._jobs.put(("extend", self._gen, (ch,)))
        p = sim.paths[k].at(tau - sim.start[k])
        com_s = np.array([[sim.S * p.X[0], sim.D * p.Y[0], p.z[0]]])
        sw = ch.swing[k].metric(p.X, p.Y, sim.S, sim.D)
        com, swing, stance = ch.world(k, np.vstack([com_s, sw, np.zeros((1, 3))]))
        swing[2] = max(swing[2], 0.0)
        if not (np.isfinite(com).all() and np.isfinite(swing).all()):
            return
        self._com_world = com
        anchor = np.asarray(self.anchor, float)
        offset = anchor - np.array([com[0], 0.0, 0.0]) if self.gui_follow.value else anchor
        with self.server.atomic():
            self._root.position = tuple(offset)
            self._com.position = tuple(com)
            self._swing_foot.position = tuple(swing)
            self._stance_foot.position = tuple(stance)
            self._legs.points = np.array([[stance, com], [com, swing]], np.float32)
            if k != self._step or ch is not self._drawn:
                self._step, self._drawn = k, ch
                self._draw_step(ch, k, stance)

    def _draw_step(self, ch: Chunk, k: int, stance: FloatArray) -> None:
        """Scene items that change once per step: ellipse, CoM path, footholds."""
        sim = ch.sim
        m = sim.orbit.manifold
        X, Y = m.outline(97)
        ring = ch.world(k, np.column_stack([sim.S * X, sim.D * Y, np.full_like(X, 0.002)]))
        self._ellipse.points = np.stack([ring[:-1], ring[1:]], axis=1).astype(np.float32)
        s = sim.paths[k].sample(24)
        path = ch.world(k, np.column_stack([sim.S * s.X, sim.D * s.Y, s.z]))
        path[:, 2] = 0.001
        self._trail_pts = np.vstack([self._trail_pts, path])[-TRAIL_POINTS:]
        t = self._trail_pts
        self._trail.points = np.stack([t[:-1], t[1:]], axis=1).astype(np.float32)
        if not self._feet or np.linalg.norm(self._feet[-1] - stance) > 1e-9:
            self._feet.append(np.asarray(stance, float).copy())
        feet = np.array(self._feet[-TRAIL_FEET:], np.float32)
        self._footholds.points = feet
        self._footholds.colors = np.tile(np.array([[60, 60, 60]], np.uint8), (len(feet), 1))

    def start_stability_map(self) -> bool:
        """Start a stability map in the background (False if one is running)."""
        if self._map_thread is not None and self._map_thread.is_alive():
            return False
        self._map_cancel.clear()
        p = self.read_params()
        n = int(self.gui_map_n.value)
        by_T = self.gui_map_axis.value.startswith("C x T")
        self._map_progress = 0.0
        self._map_status = "computing ..."
        self._map_thread = threading.Thread(target=self._compute_map, args=(p, n, by_T),
                                            name="vlip-map", daemon=True)
        self._map_thread.start()
        self.gui_map_go.disabled = True
        self.gui_map_cancel.disabled = False
        return True

    def cancel_stability_map(self) -> None:
        """Ask a running stability map to stop after its current row."""
        self._map_cancel.set()
        self._map_compute.cancel()

    @property
    def map_running(self) -> bool:
        return self._map_thread is not None and self._map_thread.is_alive()

    @property
    def stability(self) -> StabilityMap | None:
        """The last stability map computed (complete or cancelled)."""
        with self._map_lock:
            return self._map_result

    def _compute_map(self, p: Params, n: int, by_T: bool) -> None:
        def emit(what: str, value: Any) -> None:
            if what == "progress":
                self._map_progress = float(value)

        try:
            res, img, status = self._map_compute.call("map", (p, n, by_T), emit,
                                                      cancel=self._map_cancel)
        except Exception as e:  # the child died, or the map failed
            res, img, status = None, None, f"failed: {type(e).__name__}: {e}"
        with self._map_lock:
            self._map_result = res
            self._map_image = img
            self._map_status = status

    def _update_map_gui(self) -> None:
        running = self.map_running
        self.gui_map_go.disabled = running
        self.gui_map_cancel.disabled = not running
        bar = float(np.clip(self._map_progress, 0.0, 100.0))
        if self.gui_map_bar.value != bar:
            self.gui_map_bar.value = bar
        with self._map_lock:
            img, self._map_image = self._map_image, None
            status = self._map_status
        if img is not None:
            self._pending_images["map"] = img
        if self.gui_map_info.content != status:
            self.gui_map_info.content = status

    # -- the worker ----------------------------------------------------------------------
    def _work(self) -> None:
        while not self._closed.is_set():
            try:
                kind, gen, arg = self._jobs.get(timeout=0.1)
            except queue.Empty:
                continue
            if kind in ("params", "push"):
                # only the newest parameter set or push matters
                later: list[tuple[str, int, Any]] = []
                while True:
                    try:
                        later.append(self._jobs.get_nowait())
                    except queue.Empty:
                        break
                for job in later:
                    if job[0] in ("params", "push"):
                        if job[1] > gen:
                            kind, gen, arg = job
                    else:
                        self._jobs.put(job)

            def emit(what: str, value: Any, gen: int = gen) -> None:
                self._results.put((what, gen, value))

            try:
                if kind == "params":
                    p, at = arg
                    orbit = self._compute.call("params", (p, at, self._com_world,
                                                          self._time, self._last_orbit), emit)
                    if orbit is not None:
                        self._last_orbit = orbit
                else:
                    self._compute.call(kind, arg, emit)
            except Exception as e:  # keep the worker alive; show the error
                if not self._closed.is_set():
                    emit("message", f"**error:** {type(e).__name__}: {e}")

    # -- the 3LP walker's Poincaré view -----------------------------------------------------
    def track_3lp(self, walker: Any) -> None:
        """Show the stride-start errors and closed-loop eigenvalues of a ``threelp.Walker``
        (anything with ``errors``, a list of 6-vectors ``E``, and ``controller.eigenvalues()``);
        ``None`` detaches. Cheap to call every frame (nothing happens for the same walker);
        call it when the app replaces its walker."""
        if walker is self._walker_3lp:
            return
        self._walker_3lp = walker
        self._seen_3lp = (-1, -1, -1)
        if walker is None:
            self.gui_3lp_info.content = "no 3LP walker attached"

    def _poll_3lp(self) -> None:
        w = self._walker_3lp
        if w is None:
            return
        errors = getattr(w, "errors", None)
        ctrl = getattr(w, "controller", None)
        if errors is None or ctrl is None:
            return
        stride = int(getattr(w, "stride", len(errors)))
        key = (id(w), id(ctrl), stride)
        if key == self._seen_3lp:
            return
        new_ctrl = key[:2] != self._seen_3lp[:2]
        self._seen_3lp = key
        E = np.array([np.asarray(e, float)[:6] for e in errors[-40:]], float).reshape(-1, 6)
        E = E[np.isfinite(E).all(axis=1)]
        if E.shape[0] == 0:
            E = np.zeros((1, 6))
        if E.shape[0] == 1:
            E = np.vstack([E, E])
        first = max(stride - E.shape[0] + 1, 0)
        k = np.arange(first, first + E.shape[0], dtype=float)
        self.gui_3lp_errors.data = (k, *(E[:, i].copy() for i in range(6)))
        if new_ctrl:
            try:
                ev = np.asarray(ctrl.eigenvalues(), complex)
            except (ThreeLPError, ValueError, np.linalg.LinAlgError):
                ev = np.zeros(0, complex)
            ev = ev[np.isfinite(ev)]
            self._jobs.put(("eig3lp", self._gen, (ev,)))
            rho = float(np.abs(ev).max()) if ev.size else float("nan")
            self.gui_3lp_info.content = (
                f"time-projection controller: {ev.size} closed-loop eigenvalues, spectral "
                f"radius {rho:.3f}" if ev.size else "time-projection controller: no eigenvalues")

    def close(self) -> None:
        """Stop the threads and remove the scene nodes (the GUI elements belong to the tab)."""
        if self._closed.is_set():
            return
        self._closed.set()
        self.cancel_stability_map()
        self._compute.close()
        self._map_compute.close()
        self._worker.join(timeout=10.0)
        if self._map_thread is not None:
            self._map_thread.join(timeout=30.0)
        for node in (self._com, self._legs, self._swing_foot, self._stance_foot,
                     self._ellipse, self._trail, self._footholds, self._root):
            node.remove()


# -- chunks ------------------------------------------------------------------------------
def _make_chunk(sim: Simulation, base: FloatArray, flip: float, t0: float,
                v0: tuple[float, float, float] = (0.0, 0.0, 0.0),
                previous: FloatArray | None = None) -> Chunk:
    """The chunk of ``sim`` (simulated with ``perturbation=v0``) and its swing feet, each
    leaving the foothold the step before stood on (``previous`` (2,) world ``(x, y)`` [m]
    for the first step; None: the periodic ``(-1, 1)``)."""
    base = np.asarray(base, float)
    swing = []
    for k in range(sim.steps):
        if k == 0:
            Xd, Yd = sim.orbit.Xdot0 + v0[0], sim.orbit.Ydot0 + v0[1]
            d = None if previous is None else np.array(
                [previous[0] - base[0], flip * (previous[1] - base[1])])
        else:
            Xd, Yd = float(sim.Xdot[k - 1]), -float(sim.Ydot[k - 1])
            d = sim.footholds[k - 1] - sim.footholds[k]
        start = (-1.0, 1.0) if d is None else (
            float(d[0] / sim.S), float(sim.lateral[k] * d[1] / sim.D))
        if not (all(math.isfinite(v) for v in start) and max(map(abs, start)) < 5.0):
            start = (-1.0, 1.0)
        swing.append(SwingFoot.of_orbit(sim.orbit, Xdot_plus=Xd, Ydot_plus=Yd, start=start))
    return Chunk(sim, base, flip, swing, t0, v0)


def _continue_chunk(ch: Chunk, k: int, dv: tuple[float, float], steps: int = CHUNK_STEPS
                    ) -> Chunk | None:
    """The chunk that starts at the support change ending step ``k`` of ``ch``, with the
    velocity change ``dv = (dXdot, dYdot)`` [1/s] added to the post-impact velocity.

    Eq. (27): the post-impact velocity is ``(Xdot-, -Ydot-)`` and ``zdot`` is continuous;
    the next stance foot is ``footholds[k + 1]`` (eq. 32) and its lateral axis flips.
    """
    sim, o = ch.sim, ch.sim.orbit
    if not 0 <= k < sim.steps:
        return None
    v0 = (float(sim.Xdot[k]) + dv[0] - o.Xdot0, -float(sim.Ydot[k]) + dv[1] - o.Ydot0,
          float(sim.zdot[k]) - o.zdot_switch)
    nxt = simulate(o, v0, steps=steps, S=sim.S, D=sim.D)
    base = ch.base + np.array([sim.footholds[k + 1, 0], ch.flip * sim.footholds[k + 1, 1]])
    previous = ch.base + np.array([sim.footholds[k, 0], ch.flip * sim.footholds[k, 1]])
    return _make_chunk(nxt, base, -ch.flip * float(sim.lateral[k]),
                       ch.t0 + float(sim.start[k] + sim.duration[k]), v0, previous)



# -- the jobs of the worker threads (in the compute child, or in-process) -----------------
Emit = Callable[[str, Any], None]


def _solve_orbit(p: Params, last: PeriodicOrbit | None) -> PeriodicOrbit:
    """``periodic_orbit`` warm-started from the last orbit (a slider moves a little at a
    time: Newton converges in a few iterations where the 3D LIP guess may need the slow
    continuation), falling back to the library's own strategy."""
    if last is not None and p.a != 0.0 and last.a != 0.0:
        new = lip_periodic_velocities(p.T, p.z0)
        old = lip_periodic_velocities(last.T, last.z0)
        guess = (last.D_X, last.D_Y, last.Xdot0 + float(new[0] - old[0]),
                 last.Ydot0 + float(new[1] - old[1]))
        try:
            return periodic_orbit(p.C, p.T, p.a, p.z0, guess=guess)
        except GaitError:
            pass
    return periodic_orbit(p.C, p.T, p.a, p.z0)


def _analyse(p: Params, orbit: PeriodicOrbit, v0: tuple[float, float, float]) -> Analysis:
    """Eigenvalues and the plots of ``PLOT_STEPS`` steps from a chunk's start."""
    try:
        eig: ReturnMapEigenvalues | None = return_map_eigenvalues(orbit)
    except ThreeLPError:
        eig = None
    sim = simulate(orbit, v0, steps=PLOT_STEPS, S=p.S, D=p.D)
    an = Analysis(p, orbit, eig, sim, message=_summary(orbit, eig, sim))
    an.images["top"] = _top_view(sim)
    an.images["section"] = _section(sim)
    an.images["eig"] = _eig_image(orbit, eig)
    an.per_step = _per_step(sim)
    return an


def _job_params(emit: Emit, cancelled: Callable[[], bool], p: Params,
                at: tuple[Chunk, int] | None, com_world: FloatArray | None, now: float,
                last: PeriodicOrbit | None) -> PeriodicOrbit | None:
    """A new parameter set: the orbit, a chunk on it from the support change ``at`` (CoM
    position continuous, the velocity the new orbit's; ``at`` None: from ``com_world`` at
    time ``now``), then eigenvalues and plots. Returns the orbit (the next warm start)."""
    try:
        orbit = _solve_orbit(p, last)
    except ThreeLPError as e:
        emit("message", f"**no periodic orbit:** {e}")
        return None
    sim = simulate(orbit, (0.0, 0.0), steps=FIRST_STEPS, S=p.S, D=p.D)
    if at is None:
        com = np.zeros(3) if com_world is None else com_world
        base = com[:2] - np.array([p.S * orbit.X0, p.D * orbit.Y0])
        chunk = _make_chunk(sim, base, 1.0, now)
    else:
        old, k = at
        o = old.sim
        end = o.paths[k].at(o.duration[k])
        com = old.world(k, np.array([[o.S * end.X[0], o.D * end.Y[0], end.z[0]]]))[0]
        flip = -old.flip * float(o.lateral[k])  # the next stance frame's lateral sign
        base = com[:2] - np.array([p.S * orbit.X0, flip * p.D * orbit.Y0])
        previous = old.base + np.array([o.footholds[k, 0], old.flip * o.footholds[k, 1]])
        chunk = _make_chunk(sim, base, flip, old.t0 + float(o.start[k] + o.duration[k]),
                            previous=previous)
    emit("chunk", chunk)
    _job_extend(emit, cancelled, chunk)  # a long runway before the slower analysis
    emit("analysis", _analyse(p, orbit, chunk.v0))
    return orbit


def _job_push(emit: Emit, cancelled: Callable[[], bool], p: Params, dv: tuple[float, float],
              at: tuple[Chunk, int] | None) -> None:
    """A push ``dv`` [1/s] at the support change ``at``: the new chunk, then the plots."""
    old, k = at if at is not None else (None, -1)
    chunk = None if old is None else _continue_chunk(old, k, dv, steps=FIRST_STEPS)
    if chunk is None:
        emit("done", None)  # nothing to push (fallen, restarting)
        return
    emit("chunk", chunk)
    _job_extend(emit, cancelled, chunk)
    emit("analysis", _analyse(p, chunk.sim.orbit, chunk.v0))


def _job_extend(emit: Emit, cancelled: Callable[[], bool], ch: Chunk) -> None:
    """The chunk after ``ch`` (``CHUNK_STEPS`` steps from its last pre-impact state)."""
    nxt = _continue_chunk(ch, ch.sim.steps - 1, (0.0, 0.0))
    if nxt is not None:
        nxt.extends = ch.uid
        emit("extension", (ch.uid, nxt))


def _job_eig3lp(emit: Emit, cancelled: Callable[[], bool], ev: NDArray[np.complex128]
                ) -> None:
    emit("eig3lp", _eig3lp_image(ev))


def _job_map(emit: Emit, cancelled: Callable[[], bool], p: Params, n: int, by_T: bool
             ) -> tuple[StabilityMap | None, np.ndarray, str]:
    """A stability map of ``n`` x ``n`` points with progress (percent) emitted per row."""
    Cs = np.linspace(0.9, 2.5, n)
    t0 = time.perf_counter()

    def progress(done: int, total: int) -> bool:
        emit("progress", 100.0 * done / total)
        return not cancelled()

    try:
        if by_T:
            res = stability_map(Cs, T=np.linspace(0.4, 1.0, n), a=p.a, z0=p.z0,
                                progress=progress)
        else:
            res = stability_map(Cs, T=p.T, a=np.linspace(0.0, 0.05, n), z0=p.z0,
                                progress=progress)
    except (ThreeLPError, ValueError, FloatingPointError) as e:
        return None, _blank(f"stability map failed: {e}"), f"failed: {e}"
    img = _map_image(res, (p.C, p.T) if by_T else (p.C, p.a))
    status = (f"{'done' if res.complete else 'cancelled'} in "
              f"{time.perf_counter() - t0:.1f} s; stable points: "
              f"{int(res.stable.sum())} / {int(res.exists.sum())} with an orbit")
    return res, img, status


JOBS: dict[str, Callable[..., Any]] = {"params": _job_params, "push": _job_push,
                                       "extend": _job_extend, "eig3lp": _job_eig3lp,
                                       "map": _job_map}


# -- the compute child ---------------------------------------------------------------------
class ComputeChildError(RuntimeError):
    """The compute child exited or sent something unreadable."""


class _Compute:
    """Runs ``JOBS`` in a child Python process, so that the orbits, simulations, maps and
    matplotlib rendering do not hold the GIL the app's display loop needs (in one process
    they made frames of 20-70 ms during slider drags and maps); in this process instead if
    ``USE_CHILD_PROCESS`` is false or the child cannot be used (did not start, died).

    Protocol (pickles over the child's stdin/stdout): requests ``(seq, job, args)`` and
    ``("cancel", seq)``; replies ``("emit", seq, kind, value)``, ``("result", seq, value)``,
    ``("error", seq, text)``; ``("ready",)`` once at start.
    """

    def __init__(self, name: str) -> None:
        self.name = name
        self._proc: subprocess.Popen[bytes] | None = None
        self._failed = not USE_CHILD_PROCESS
        self._closed = False
        self._seq = 0
        self._running: int | None = None
        self._wlock = threading.Lock()

    @property
    def in_child(self) -> bool:
        """Jobs run in the child process (False: in this process)."""
        return not self._failed

    def _start(self) -> bool:
        if self._failed or self._closed:
            return False
        if self._proc is not None:
            if self._proc.poll() is None:
                return True
            self._fail()  # it died between jobs
            return False
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
        try:
            self._proc = subprocess.Popen(
                [sys.executable, "-c", "from app.panels.vlip import serve_child; serve_child()"],
                stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env)
            assert self._proc.stdout is not None
            if os.name == "posix":
                import select

                ready, _, _ = select.select([self._proc.stdout], [], [], CHILD_START_TIMEOUT)
                if not ready:
                    raise ComputeChildError("the compute child did not start in time")
            if pickle.load(self._proc.stdout) != ("ready",):
                raise ComputeChildError("the compute child did not say ready")
        except (OSError, EOFError, pickle.UnpicklingError, ComputeChildError):
            self._fail()
            return False
        return True

    def _fail(self) -> None:
        self._failed = True
        if self._proc is not None:
            self._proc.kill()
            self._proc.wait(timeout=5.0)

    def call(self, job: str, args: tuple[Any, ...], emit: Emit,
             cancel: threading.Event | None = None) -> Any:
        """Run ``JOBS[job](emit, cancelled, *args)`` and return its result (blocking)."""
        if self._closed:
            raise RuntimeError("the panel is closed")
        if self._start():
            try:
                return self._call_child(job, args, emit, cancel)
            except ComputeChildError:
                if self._closed:
                    raise
                self._fail()  # and run it here
        flag = cancel if cancel is not None else threading.Event()
        return JOBS[job](emit, flag.is_set, *args)

    def _call_child(self, job: str, args: tuple[Any, ...], emit: Emit,
                    cancel: threading.Event | None) -> Any:
        proc = self._proc
        assert proc is not None and proc.stdin is not None and proc.stdout is not None
        self._seq += 1
        seq = self._seq
        try:
            with self._wlock:
                pickle.dump((seq, job, args), proc.stdin, protocol=pickle.HIGHEST_PROTOCOL)
                proc.stdin.flush()
                self._running = seq
            if cancel is not None and cancel.is_set():
                self.cancel()
            while True:
                msg = pickle.load(proc.stdout)
                if msg[1] != seq:
                    continue
                if msg[0] == "emit":
                    emit(msg[2], msg[3])
                elif msg[0] == "result":
                    return msg[2]
                else:
                    raise RuntimeError(msg[2])
        except (OSError, EOFError, pickle.UnpicklingError, ValueError) as e:
            raise ComputeChildError(f"the compute child died: {e}") from e
        finally:
            self._running = None

    def cancel(self) -> None:
        """Ask the job running in the child to stop (its ``cancelled()`` turns true)."""
        proc, seq = self._proc, self._running
        if proc is None or seq is None or proc.stdin is None:
            return
        with self._wlock:
            try:
                pickle.dump(("cancel", seq), proc.stdin)
                proc.stdin.flush()
            except (OSError, ValueError):
                pass

    def close(self) -> None:
        self._closed = True
        proc = self._proc
        if proc is None:
            return
        try:
            if proc.stdin is not None:
                proc.stdin.close()
            proc.wait(timeout=2.0)
        except (OSError, subprocess.TimeoutExpired):
            proc.kill()
            proc.wait(timeout=5.0)


def serve_child() -> None:
    """The compute child's main loop (see ``_Compute``)."""
    out = sys.stdout.buffer
    sys.stdout = sys.stderr  # nothing else may write into the message pipe
    inp = sys.stdin.buffer
    requests: queue.Queue[tuple[int, str, tuple[Any, ...]] | None] = queue.Queue()
    cancelled: set[int] = set()
    lock = threading.Lock()

    def send(msg: tuple[Any, ...]) -> None:
        with lock:
            pickle.dump(msg, out, protocol=pickle.HIGHEST_PROTOCOL)
            out.flush()

    def read() -> None:
        while True:
            try:
                msg = pickle.load(inp)
            except (EOFError, OSError, pickle.UnpicklingError):
                requests.put(None)
                return
            if msg[0] == "cancel":
                cancelled.add(int(msg[1]))
            else:
                requests.put(msg)

    threading.Thread(target=read, daemon=True).start()
    send(("ready",))
    while (req := requests.get()) is not None:
        seq, job, args = req

        def emit(kind: str, value: Any, seq: int = seq) -> None:
            send(("emit", seq, kind, value))

        try:
            value = JOBS[job](emit, lambda seq=seq: seq in cancelled, *args)
            send(("result", seq, value))
        except Exception as e:
            send(("error", seq, f"{type(e).__name__}: {e}"))


# -- plots -------------------------------------------------------------------------------
def _summary(orbit: PeriodicOrbit, eig: ReturnMapEigenvalues | None, sim: Simulation) -> str:
    lo, hi = synchronization_interval(orbit.T, orbit.z0, orbit.g)
    lines = [f"orbit ({orbit.method}): Xdot0 = {orbit.Xdot0:.4f} 1/s, "
             f"Ydot0 = {orbit.Ydot0:.4f} 1/s, D_X = {orbit.D_X:.4f}, D_Y = {orbit.D_Y:.4f}",
             f"LIP: lambda_L = {float(lambda_L(orbit.C, orbit.T, orbit.z0)):.4f}, "
             f"eq. (45): {float(lo):.2f} < C < {float(hi):.3f}"]
    if eig is None:
        lines.append("eigenvalues: a perturbed step is not regular")
    else:
        ev = ", ".join(f"{abs(e):.4f}" for e in eig.eigenvalues)
        lines.append(f"|eigenvalues| = {ev}: "
                     f"{'asymptotically stable' if eig.stable else 'not asymptotically stable'}")
    if sim.fell is not None:
        lines.append(f"the pendulum falls after {sim.steps} steps: {sim.fell}")
    return "  \n".join(lines)


def _top_view(sim: Simulation, steps: int = 10) -> np.ndarray:
    """Fig. 5 left: the first ``steps`` steps, stance feet, CoM, and the part of the
    switching ellipse (eq. 31) where each step ends (world frame of ``sim``)."""
    fig, ax = _figure()
    fig.subplots_adjust(left=0.19)
    n = min(steps, sim.steps)
    if n:
        _, p = sim.com(24)
        p = p[: 1 + 23 * n]
        ax.plot(p[:, 0], p[:, 1], color="tab:orange", lw=1.2, label="CoM")
        f = sim.footholds[: n + 1]
        ax.plot(f[:, 0], f[:, 1], "ks", ms=4, label="stance feet")
        m = sim.orbit.manifold
        X, Y = m.outline(181)
        arc = (X > float(m.X_mid) + 0.25) & (Y > 0)
        for k in range(n):
            ring = sim.to_world(k, X[arc], Y[arc], 0 * X[arc])
            ax.plot(ring[:, 0], ring[:, 1], "r-", lw=0.8,
                    label="switching ellipse" if k == 0 else None)
        ax.set_ylim(float(min(f[:, 1].min(), -0.05)) - 0.5 * sim.D,
                    float(max(f[:, 1].max(), 0.05)) + 0.8 * sim.D)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if n:
        ax.legend(fontsize=7, loc="upper left", ncol=3)
    ax.set_title(f"CoM top view (first {n} steps)", fontsize=9)
    return _render(fig)


def _section(sim: Simulation, min_span: float = 0.02) -> np.ndarray:
    """Fig. 5 right: pre-impact ``(Xdot-, Ydot-)`` [1/s] of successive steps (stance frame)
    and the orbit's fixed point; at least ``min_span`` [1/s] around the fixed point is shown
    (so that an unperturbed walk is a point, not magnified round-off)."""
    fig, ax = _figure()
    fp = sim.orbit.fixed_point
    if sim.steps:
        ax.plot(sim.Xdot, sim.Ydot, "-", color="0.7", lw=0.8)
        sc = ax.scatter(sim.Xdot, sim.Ydot, c=np.arange(sim.steps), cmap="viridis", s=14,
                        zorder=3)
        fig.colorbar(sc, ax=ax, label="step")
    ax.plot(fp[1], fp[2], "r+", ms=12, mew=2, label="fixed point")
    ax.legend(fontsize=7)
    for lim, c, v in ((ax.set_xlim, fp[1], sim.Xdot), (ax.set_ylim, fp[2], sim.Ydot)):
        lo = min(float(np.min(v, initial=c)), c - min_span / 2)
        hi = max(float(np.max(v, initial=c)), c + min_span / 2)
        pad = 0.05 * (hi - lo)
        lim(lo - pad, hi + pad)
    ax.ticklabel_format(useOffset=False)
    ax.set_xlabel("pre-impact Xdot [1/s]")
    ax.set_ylabel("pre-impact Ydot [1/s]")
    ax.set_title("Poincaré section (pre-impact states)", fontsize=9)
    return _render(fig)


def _per_step(sim: Simulation) -> tuple[FloatArray, FloatArray, FloatArray]:
    if sim.steps < 2:
        k = np.arange(2, dtype=float)
        L = np.full(2, sim.L[0] if sim.steps else 0.0)
        E = np.full(2, sim.kinetic_energy[0] if sim.steps else 0.0)
        return k, L, E
    return (np.arange(1, sim.steps + 1, dtype=float), sim.L.astype(float),
            sim.kinetic_energy.astype(float))


def _eig_image(orbit: PeriodicOrbit, eig: ReturnMapEigenvalues | None) -> np.ndarray:
    fig, ax = _figure((330, 330))
    fig.subplots_adjust(left=0.17, right=0.92)
    th = np.linspace(0, 2 * np.pi, 200)
    ax.plot(np.cos(th), np.sin(th), "k-", lw=0.8)
    ax.axhline(0, color="0.8", lw=0.5)
    ax.axvline(0, color="0.8", lw=0.5)
    lam = float(lambda_L(orbit.C, orbit.T, orbit.z0))
    if math.isfinite(lam):
        ax.plot([1.0, lam], [0.0, 0.0], "o", mfc="none", mec="tab:gray", ms=10,
                label="3D LIP {1, lambda_L}")
    if eig is not None:
        ev = eig.eigenvalues
        ax.plot(ev.real, ev.imag, "x", color="tab:red", ms=8, mew=2, label="return map")
    r = 1.2
    if eig is not None:
        r = max(r, 1.1 * float(np.abs(eig.eigenvalues).max()))
    if math.isfinite(lam):
        r = max(r, 1.1 * abs(lam))
    r = min(r, 10.0)
    ax.set_xlim(-r, r)
    ax.set_ylim(-r, r)
    ax.set_aspect("equal")
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title("return-map eigenvalues", fontsize=9)
    return _render(fig)


def _eig3lp_image(ev: NDArray[np.complex128]) -> np.ndarray:
    fig, ax = _figure((330, 330))
    fig.subplots_adjust(left=0.17, right=0.92)
    th = np.linspace(0, 2 * np.pi, 200)
    ax.plot(np.cos(th), np.sin(th), "k-", lw=0.8)
    ax.axhline(0, color="0.8", lw=0.5)
    ax.axvline(0, color="0.8", lw=0.5)
    if ev.size:
        ax.plot(ev.real, ev.imag, "x", color="tab:purple", ms=8, mew=2,
                label="closed loop (DLQR + time projection)")
        ax.legend(fontsize=7, loc="lower left")
    ax.set_xlim(-1.2, 1.2)
    ax.set_ylim(-1.2, 1.2)
    ax.set_aspect("equal")
    ax.set_title("3LP stride-map eigenvalues", fontsize=9)
    return _render(fig)


def _map_image(res: StabilityMap, here: tuple[float, float] | None = None) -> np.ndarray:
    fig, ax = _figure((420, 360))
    fig.subplots_adjust(right=0.9)
    d = np.where(res.exists, res.delta, np.nan)
    if np.isfinite(d).any() and res.C.size >= 2 and res.values.size >= 2:
        dm = np.ma.masked_invalid(np.minimum(d, 2.0))
        from matplotlib.colors import BoundaryNorm

        levels = np.array([0.0, 0.5, 0.7, 0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.2, 1.4, 1.7,
                           2.0])
        cs = ax.contourf(res.C, res.values, dm, levels=levels, cmap="RdYlGn_r",
                         norm=BoundaryNorm(levels, 256), extend="max")
        fig.colorbar(cs, ax=ax, label="max |eigenvalue|")
        if (np.nanmin(d) < 1.0) and (np.nanmax(d) > 1.0):
            ax.contour(res.C, res.values, dm, levels=[1.0], colors="k", linewidths=1.2)
    T, lo, hi = res.lip_bounds()
    if res.axis == "T":
        ax.plot(lo, T, "b--", lw=1.2, label="eq. (45): C = 1")
        ax.plot(hi, T, "b-.", lw=1.2, label="eq. (45): C = (Xdot0/Ydot0)^2")
        ax.set_ylabel("T [s]")
    else:
        ax.axvline(float(lo[0]), color="b", ls="--", lw=1.2, label="eq. (45): C = 1")
        ax.axvline(float(hi[0]), color="b", ls="-.", lw=1.2,
                   label="eq. (45): C = (Xdot0/Ydot0)^2")
        ax.set_ylabel("a [m]")
    if here is not None:
        ax.plot(*here, "k*", ms=10, label="current")
    ax.set_xlim(float(res.C[0]), float(res.C[-1]))
    ax.set_xlabel("C [-]")
    ax.legend(fontsize=6, loc="upper right")
    ttl = f"a = {res.a:g} m" if res.axis == "T" else f"T = {res.T:g} s"
    ax.set_title(f"stability map ({ttl}, z0 = {res.z0:g} m)"
                 + ("" if res.complete else " (cancelled)"), fontsize=9)
    return _render(fig)
