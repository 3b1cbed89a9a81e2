"""Analysis tab: seed 000's results on the walk on screen, a click away.

``AnalysisPanel(server, tab, current)`` builds its GUI inside ``with tab:``; ``current()``
returns the ``GaitParameters`` of the walk on screen.

- Gait scenarios (the five presets of ``threelp.scenario`` and the current walk): CoM
  sagittal vs lateral velocity (Fig. 8), feet and CoM over two strides (Fig. 9), one
  leg's hip / ankle torques and GRFs over a gait cycle (Fig. 10).
- Singular values of ``D_passive`` / ``D_active`` vs stride time, the relaxed stride time
  marked (Figs. 4-5).
- Efficiency contours over speed x step frequency (Fig. 12A at 10 / 20 / 30 % double
  support with the three peak lines, 12B with eq. (44)'s double support, 12C optimal),
  the human trend and the current walk's point; the optimal double-support share along
  the trend with its fitted line (Fig. 11).
- Every plot exports as PNG or CSV (a browser download).

Threading: GUI callbacks only enqueue a job name; one worker thread runs the jobs
(``threelp`` computations, matplotlib rendering) and leaves results in a dict;
``update(dt)``, called every display frame, moves finished results into the GUI inside
``server.atomic()`` and drives the progress bar: cheap when nothing is pending.
"""

from __future__ import annotations

import io
import math
import queue
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import viser
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from threelp import energetics as en
from threelp.errors import ThreeLPError
from threelp.flow import stride_flow
from threelp.gait import SCENARIOS, Gait, scenario
from threelp.model import Model
from threelp.symmetry import T, relaxed_stride_time, singular_values
from threelp.walker import GaitParameters
from threelp.wrenches import leg_cycle

__all__ = ["AnalysisPanel", "PlotData", "efficiency_plot", "fig11_plot", "scenario_plots",
           "singular_value_plot"]

COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#111111")
FIG10 = {"GRF A/P [N]": ("grf", 0), "GRF M/L [N]": ("grf", 1), "GRF vertical [N]": ("grf", 2),
         "hip sagittal [N m]": ("hip", 0), "hip lateral [N m]": ("hip", 1),
         "hip transversal [N m]": ("hip", 2), "ankle sagittal [N m]": ("ankle", 0),
         "ankle lateral [N m]": ("ankle", 1), "ankle transversal [N m]": ("ankle", 2)}
FIG9 = {"sagittal position [m]": (0, "pos"), "lateral position [m]": (1, "pos"),
        "sagittal velocity [m/s]": (0, "vel"), "lateral velocity [m/s]": (1, "vel")}
MAPS = ("10 % double support", "20 % double support", "30 % double support",
        "eq. (44) double support", "optimal double support")


@dataclass
class PlotData:
    """One exportable plot: columns for CSV and either uPlot lines or a rendered image."""

    name: str
    columns: dict[str, np.ndarray]  # CSV columns (equal lengths, NaN-padded)
    title: str = ""
    x: str = ""  # column used as the x axis of line plots
    image: np.ndarray | None = None  # RGB (matplotlib figures)
    png: bytes | None = None

    def csv(self) -> bytes:
        names = list(self.columns)
        n = max(len(c) for c in self.columns.values())
        cols = [np.concatenate([np.asarray(c, float), np.full(n - len(c), np.nan)])
                for c in self.columns.values()]
        buf = io.StringIO()
        buf.write(",".join(names) + "\n")
        np.savetxt(buf, np.column_stack(cols), delimiter=",", fmt="%.9g")
        return buf.getvalue().encode()

    def to_png(self) -> bytes:
        if self.png is not None:
            return self.png
        fig = Figure(figsize=(6, 4), dpi=120)
        ax = fig.add_subplot()
        x = self.columns[self.x]
        for i, (k, y) in enumerate(c for c in self.columns.items() if c[0] != self.x):
            ax.plot(x, y, label=k, color=COLORS[i % len(COLORS)])
        ax.set_xlabel(self.x)
        ax.set_title(self.title)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        return _png(fig)


def _png(fig: Figure) -> bytes:
    buf = io.BytesIO()
    FigureCanvasAgg(fig)
    fig.savefig(buf, format="png")
    return buf.getvalue()


def _rgb(fig: Figure) -> np.ndarray:
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


# -- computations (pure functions of the parameters; the worker calls them) -----------
def _two_strides(gait: Gait, n: int = 120) -> dict[str, np.ndarray]:
    """Right foot, left foot and CoM (x, y) positions and velocities over two strides:
    the second stride starts from the exchanged state with mirrored inputs (as the
    walker does), both by the closed-form flow."""
    m = gait.model
    b = m.body
    rho = b.h2 / b.h1
    flow = stride_flow(m, gait.t_ds, gait.t_ss)
    ts = np.linspace(0.0, gait.t_stride, n)
    R2 = gait.R.copy()
    R2[[1, 3, 5, 7, 9, 11]] *= -1.0
    R2[12] = -gait.R[12]
    Q1 = np.array([flow.map(float(t)) for t in ts]) @ np.concatenate([gait.Q0, gait.R, [1]])
    q = T @ Q1[-1]
    q[6:8] = q[10:12] = 0.0
    Q2 = np.array([flow.map(float(t)) for t in ts]) @ np.concatenate([q, R2, [1]])
    right = np.vstack([Q1[:, [4, 5, 10, 11]], Q2[:, [0, 1, 6, 7]]])
    left = np.vstack([Q1[:, [0, 1, 6, 7]], Q2[:, [4, 5, 10, 11]]])
    Q = np.vstack([Q1, Q2])
    a = m.torso_angle + m.slope
    com = (b.m1 * (Q[:, 2:4] + [b.h3 * math.sin(a), 0.0])
           + b.m2 * ((1 - rho) * 2 * Q[:, 2:4] + rho * (Q[:, 0:2] + Q[:, 4:6]))) / b.mass
    vcom = (b.m1 * Q[:, 8:10] + b.m2 * ((1 - rho) * 2 * Q[:, 8:10]
                                        + rho * (Q[:, 6:8] + Q[:, 10:12]))) / b.mass
    return {"t": np.concatenate([ts, ts + gait.t_stride]), "right": right, "left": left,
            "com": np.hstack([com, vcom])}


def _gaits(params: GaitParameters) -> dict[str, Gait]:
    """The five scenarios on the current body and world at the current speed, and the
    current walk itself; scenarios with no solution are left out."""
    model = params.model()
    out: dict[str, Gait] = {}
    for name in SCENARIOS:
        try:
            out[name] = scenario(name, model, speed=params.speed, t_ds=0.1)
        except (ThreeLPError, ValueError):
            continue
    try:
        out["current"] = params.gait()
    except (ThreeLPError, ValueError):
        pass
    return out


def scenario_plots(params: GaitParameters, fig10: str = "hip sagittal [N m]",
                   fig9: str = "sagittal velocity [m/s]", fig9_gait: str = "pseudo_passive",
                   progress: Callable[[float], None] | None = None) -> dict[str, PlotData]:
    """Figs. 8 (image), 9 and 10 (lines) for the scenarios of ``params``."""
    gaits = _gaits(params)
    kind, axis = FIG10[fig10]
    pct = np.linspace(0.0, 100.0, 201)
    cols10: dict[str, np.ndarray] = {"gait cycle [%]": pct}
    fig = Figure(figsize=(5.5, 4.2), dpi=110)
    ax = fig.add_subplot()
    cols8: dict[str, np.ndarray] = {}
    for i, (name, g) in enumerate(gaits.items()):
        c = leg_cycle(g, n=200)
        y = getattr(c, kind)[:, axis]
        cols10[name] = np.interp(pct, 100.0 * c.t / (2 * g.t_stride), y)
        two = _two_strides(g)
        vx, vy = two["com"][:, 2], two["com"][:, 3]
        ax.plot(vy, vx, color=COLORS[i % len(COLORS)], label=name)
        cols8[f"{name} lateral [m/s]"], cols8[f"{name} sagittal [m/s]"] = vy, vx
        if progress is not None:
            progress((i + 1) / (len(gaits) + 1))
    ax.set_xlabel("CoM lateral velocity [m/s]")
    ax.set_ylabel("CoM sagittal velocity [m/s]")
    ax.set_title("Fig. 8: CoM velocities over two strides")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    g9 = gaits.get(fig9_gait) or next(iter(gaits.values()))
    two = _two_strides(g9)
    axis9, what = FIG9[fig9]
    off = 0 if what == "pos" else 2
    cols9 = {"t [s]": two["t"], "right foot": two["right"][:, axis9 + off],
             "left foot": two["left"][:, axis9 + off], "CoM": two["com"][:, axis9 + off]}
    out = {"fig8": PlotData("fig8", cols8, "Fig. 8", image=_rgb(fig), png=_png(fig)),
           "fig9": PlotData("fig9", cols9, f"Fig. 9: {g9.name}, {fig9}", "t [s]"),
           "fig10": PlotData("fig10", cols10, f"Fig. 10: {fig10}", "gait cycle [%]")}
    if progress is not None:
        progress(1.0)
    return out


def singular_value_plot(params: GaitParameters, kind: str = "passive", n: int = 160
                        ) -> tuple[PlotData, float]:
    """Singular values of ``D_kind`` vs stride time at the walk's double support (0.3 s if
    none), with the relaxed stride time; returns ``(plot, t_relax)``."""
    model = params.model()
    t_ds = params.ds_fraction / params.step_frequency or 0.3
    t_relax = relaxed_stride_time(model, t_ds)
    eps = 1e-6 * t_relax
    ts = np.union1d(np.linspace(t_ds + 0.02, 2.0 * t_relax, n),
                    [t_relax - eps, t_relax, t_relax + eps])
    sv = singular_values(model, t_ds, ts, kind=kind)
    floor = 1e-12 * float(np.max(np.abs(sv)))
    cols: dict[str, np.ndarray] = {"t_stride [s]": ts}
    for i in range(sv.shape[1]):
        cols[f"sigma {i + 1}"] = np.maximum(np.abs(sv[:, i]), floor)
    marker = np.full(len(ts), floor)  # a vertical line at t_relax on the log axis
    marker[np.argmin(np.abs(ts - t_relax))] = float(np.max(np.abs(sv)))
    cols["t_relax"] = marker
    title = f"D_{kind} singular values, t_ds = {t_ds:.3f} s, t_relax = {t_relax:.4f} s"
    return PlotData("singular_values", cols, title, "t_stride [s]"), t_relax


def _model_for(params: GaitParameters) -> Model:
    return params.model()


def efficiency_plot(params: GaitParameters, which: str = MAPS[0], size: int = 30,
                    progress: Callable[[float], None] | None = None) -> PlotData:
    """Efficiency contours over speed x step frequency for the current body and world,
    the 10 / 20 / 30 % peak lines, the human trend and the current walk (Fig. 12)."""
    model = _model_for(params)
    speeds = np.linspace(0.5, 2.2, size)
    freqs = np.linspace(1.0, 3.0, size) * math.sqrt(1.7 / model.body.height)
    parts = 4 if which in MAPS[:3] else 5
    done = [0]

    def sub(f: float) -> None:
        if progress is not None:
            progress(min((done[0] + f) / parts, 0.999))

    lines = {}
    for k, share in enumerate((0.1, 0.2, 0.3)):
        lines[share] = en.efficiency_grid(model, speeds, freqs, share, progress=sub)
        done[0] = k + 1
    if which == MAPS[3]:
        grid = en.efficiency_grid(model, speeds, freqs,
                                  lambda v, f: float(np.clip(np.polyval(en.PAPER_DS_LINE, v),
                                                             0.0, 0.6)), progress=sub)
    elif which == MAPS[4]:
        small = max(6, size // 3)
        grid = en.optimal_ds_grid(model, np.linspace(0.5, 2.2, small),
                                  np.linspace(freqs[0], freqs[-1], small), progress=sub)
    else:
        grid = lines[float(which.split()[0]) / 100.0]
    fig = Figure(figsize=(6, 4.6), dpi=110)
    ax = fig.add_subplot()
    E = np.ma.masked_invalid(grid.efficiency)
    cs = ax.contourf(grid.speeds, grid.frequencies, E, levels=14, cmap="viridis")
    fig.colorbar(cs, ax=ax, label="efficiency 1/CoT [kg m/J]")
    ax.contour(grid.speeds, grid.frequencies, grid.valid.astype(float), levels=[0.5],
               colors="w", linestyles=":", linewidths=1)
    cols: dict[str, np.ndarray] = {"speed [m/s]": speeds}
    for share, g in lines.items():
        _, peak, inside = g.peak_line()
        ax.plot(speeds[inside], peak[inside], "--", lw=1.5, label=f"peak, {share:.0%} DS")
        cols[f"peak frequency {share:.0%} DS [steps/s]"] = np.where(inside, peak, np.nan)
    human = en.human_step_frequency(speeds, model.body.height)
    ax.plot(speeds, human, "k-", lw=2, label="human trend (stand-in)")
    cols["human trend [steps/s]"] = human
    ax.plot([params.speed], [params.step_frequency], "r*", ms=14, label="current walk")
    ax.set_xlim(speeds[0], speeds[-1])
    ax.set_ylim(freqs[0], freqs[-1])
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("step frequency [steps/s]")
    ax.set_title(f"Fig. 12: efficiency, {which}", fontsize=10)
    ax.legend(fontsize=7, loc="upper left")
    cols["grid speeds [m/s]"] = grid.speeds
    cols["grid frequencies [steps/s]"] = grid.frequencies
    for i, f in enumerate(grid.frequencies):
        cols[f"efficiency at {f:.3f} steps/s"] = grid.efficiency[i]
    if progress is not None:
        progress(1.0)
    return PlotData("efficiency", cols, ax.get_title(), image=_rgb(fig), png=_png(fig))


def fig11_plot(params: GaitParameters, progress: Callable[[float], None] | None = None
               ) -> tuple[PlotData, tuple[float, float]]:
    """Optimal double-support share along the human trend, its fit, the paper's and the
    human lines (Fig. 11), for the current body and world."""
    opt = en.optimal_ds_on_trend(_model_for(params), progress=progress)
    v = opt.speeds
    cols = {"speed [m/s]": v, "3LP optimum": opt.ds, "3LP fit": opt.line(v),
            "paper eq. (44)": np.polyval(en.PAPER_DS_LINE, v),
            "human eq. (43)": np.polyval(en.HUMAN_DS_LINE, v)}
    a, b = opt.fit
    title = f"Fig. 11: t_ds/t_stride = {a:+.3f} v + {b:.3f} (paper -0.11 v + 0.36)"
    return PlotData("fig11", cols, title, "speed [m/s]"), opt.fit


# -- the panel --------------------------------------------------------------------------
def _series(plot: PlotData, points: tuple[str, ...] = ()) -> tuple[dict[str, Any], ...]:
    out: list[dict[str, Any]] = [{"label": plot.x}]
    names = [k for k in plot.columns if k != plot.x]
    for i, k in enumerate(names):
        s: dict[str, Any] = {"label": k, "stroke": COLORS[i % len(COLORS)], "width": 1.5}
        if k in points:
            s = {"label": k, "stroke": "#d62728", "width": 2, "dash": [6, 4]}
        out.append(s)
    return tuple(out)


# uPlot treats x as a unix time unless told otherwise (axis labels "1/1/70 12:00am")
NUMERIC_X: dict[str, Any] = {"x": {"time": False}}


class AnalysisPanel:
    """The analysis tab of the app (see the module docstring)."""

    def __init__(self, server: viser.ViserServer, tab: Any,
                 current: Callable[[], GaitParameters]) -> None:
        self.server = server
        self.current = current
        self.plots: dict[str, PlotData] = {}
        self._lock = threading.Lock()
        self._pending: dict[str, Any] = {}
        self._progress: float | None = None
        self._jobs: queue.Queue[tuple[str, Any] | None] = queue.Queue()
        self._busy = threading.Event()
        self._last_params: GaitParameters | None = None
        self._last_check = 0.0
        gui = server.gui
        x = np.linspace(0.0, 1.0, 2)
        with tab:
            self.gui_status = gui.add_markdown("Seed 000's analyses of the walk on screen.")
            self.gui_progress = gui.add_progress_bar(0.0, visible=False, animated=True)
            with gui.add_folder("Gait scenarios (Figs. 8-10)"):
                self.gui_scen_button = gui.add_button("Compare scenarios")
                self.gui_fig10_what = gui.add_dropdown("Fig. 10 shows", tuple(FIG10),
                                                       initial_value="hip sagittal [N m]")
                self.gui_fig10 = gui.add_uplot((x, x), ({"label": "gait cycle [%]"},
                                                        {"label": "-"}),
                                               title="Fig. 10", aspect=1.4, scales=NUMERIC_X)
                self.gui_fig9_gait = gui.add_dropdown("Fig. 9 gait", (*SCENARIOS, "current"))
                self.gui_fig9_what = gui.add_dropdown("Fig. 9 shows", tuple(FIG9),
                                                      initial_value="sagittal velocity [m/s]")
                self.gui_fig9 = gui.add_uplot((x, x), ({"label": "t [s]"}, {"label": "-"}),
                                              title="Fig. 9", aspect=1.4, scales=NUMERIC_X)
                self.gui_fig8 = gui.add_image(np.full((8, 8, 3), 255, np.uint8),
                                              label="Fig. 8", format="png")
            with gui.add_folder("Singular values (Figs. 4-5)", expand_by_default=False):
                self.gui_sv_kind = gui.add_dropdown("Matrix", ("passive", "active"))
                self.gui_sv_button = gui.add_button("Singular values vs stride time")
                self.gui_sv_plot = gui.add_uplot(
                    (x, x), ({"label": "t_stride [s]"}, {"label": "sigma"}),
                    title="Singular values", aspect=1.4,
                    scales={**NUMERIC_X, "y": {"distr": 3}})
            with gui.add_folder("Energetics (Figs. 11-12)", expand_by_default=False):
                self.gui_map = gui.add_dropdown("Efficiency map", MAPS)
                self.gui_map_size = gui.add_slider("Grid size", 10, 40, 1, 30)
                self.gui_map_button = gui.add_button("Compute efficiency map")
                self.gui_map_image = gui.add_image(np.full((8, 8, 3), 255, np.uint8),
                                                   label="Fig. 12", format="png")
                self.gui_fig11_button = gui.add_button("Optimal double support (Fig. 11)")
                self.gui_fig11 = gui.add_uplot((x, x), ({"label": "speed [m/s]"},
                                                        {"label": "-"}),
                                               title="Fig. 11", aspect=1.4, scales=NUMERIC_X)
            with gui.add_folder("Export", expand_by_default=False):
                self.gui_export_what = gui.add_dropdown(
                    "Plot", ("fig8", "fig9", "fig10", "singular_values", "efficiency",
                             "fig11"))
                self.gui_png = gui.add_button("Download PNG")
                self.gui_csv = gui.add_button("Download CSV")
        self.gui_scen_button.on_click(lambda _: self.request("scenarios"))
        for h in (self.gui_fig10_what, self.gui_fig9_gait, self.gui_fig9_what):
            h.on_update(lambda _: self.request("scenarios"))
        self.gui_sv_button.on_click(lambda _: self.request("singular_values"))
        self.gui_map_button.on_click(lambda _: self.request("efficiency"))
        self.gui_fig11_button.on_click(lambda _: self.request("fig11"))
        self.gui_png.on_click(lambda e: self.request("export", ("png", e.client)))
        self.gui_csv.on_click(lambda e: self.request("export", ("csv", e.client)))
        self._worker = threading.Thread(target=self._run, daemon=True, name="analysis")
        self._worker.start()
        self.request("scenarios")

    # -- worker ----------------------------------------------------------------------
    def request(self, job: str, arg: Any = None) -> None:
        """Queue a job: "scenarios", "singular_values", "efficiency", "fig11", "export"
        (``arg = (fmt, client)``) or "redraw" (the efficiency map's current-walk mark)."""
        self._jobs.put((job, arg))

    def idle(self) -> bool:
        """No job queued or running and nothing waiting for ``update``."""
        with self._lock:
            pending = bool(self._pending)
        return self._jobs.unfinished_tasks == 0 and not pending

    def _report(self, f: float) -> None:
        with self._lock:
            self._progress = float(f)

    def _run(self) -> None:
        while True:
            item = self._jobs.get()
            if item is None:
                self._jobs.task_done()
                return
            job, arg = item
            try:
                self._report(0.0)
                results = self._do(job, arg)
                with self._lock:
                    self._pending.update(results)
                    self._progress = 1.0
            except Exception as err:  # reported in the panel; the app keeps running
                with self._lock:
                    self._pending["error"] = f"{job}: {type(err).__name__}: {err}"
                    self._progress = 1.0
            finally:
                self._jobs.task_done()

    def _do(self, job: str, arg: Any) -> dict[str, Any]:
        params = self.current()
        if job == "scenarios":
            return scenario_plots(params, self.gui_fig10_what.value, self.gui_fig9_what.value,
                                  self.gui_fig9_gait.value, self._report)
        if job == "singular_values":
            plot, t_relax = singular_value_plot(params, self.gui_sv_kind.value)
            return {"singular_values": plot,
                    "status": f"relaxed stride time {t_relax:.4f} s"}
        if job in ("efficiency", "redraw"):
            if job == "redraw" and "efficiency" not in self.plots:
                return {}
            plot = efficiency_plot(params, self.gui_map.value, int(self.gui_map_size.value),
                                   self._report)
            return {"efficiency": plot}
        if job == "fig11":
            plot, (a, b) = fig11_plot(params, self._report)
            return {"fig11": plot, "status": f"Fig. 11 fit: t_ds/t_stride = {a:+.3f} v + "
                                             f"{b:.3f} (paper -0.11 v + 0.36, human "
                                             "-0.09 v + 0.345)"}
        if job == "export":
            fmt, client = arg
            name = self.gui_export_what.value
            plot = self.plots.get(name)
            if plot is None:
                return {"status": f"nothing to export yet: compute {name} first"}
            data = plot.to_png() if fmt == "png" else plot.csv()
            target = client if client is not None else self.server
            target.send_file_download(f"walk3lp_{name}.{fmt}", data)
            return {"status": f"sent walk3lp_{name}.{fmt} ({len(data)} bytes)"}
        raise ValueError(f"unknown job {job!r}")

    # -- display loop ----------------------------------------------------------------
    def update(self, dt: float) -> None:
        """Move finished results into the GUI (cheap; called every display frame)."""
        now = time.monotonic()
        if "efficiency" in self.plots and now - self._last_check > 0.5:
            self._last_check = now
            params = self.current()
            if self._last_params is not None and params != self._last_params \
                    and self._jobs.unfinished_tasks == 0:
                self.request("redraw")
            self._last_params = params
        with self._lock:
            pending, self._pending = self._pending, {}
            progress, self._progress = self._progress, None
        if progress is not None:
            self.gui_progress.visible = progress < 1.0
            self.gui_progress.value = 100.0 * min(max(progress, 0.0), 1.0)
        if not pending:
            return
        with self.server.atomic():
            self._apply(pending)

    def _apply(self, pending: dict[str, Any]) -> None:
        for name, value in pending.items():
            if isinstance(value, PlotData):
                self.plots[name] = value
        if "error" in pending:
            self.gui_status.content = f"**Error** {pending['error']}"
        if "status" in pending:
            self.gui_status.content = pending["status"]
        for name, handle in (("fig9", self.gui_fig9), ("fig10", self.gui_fig10),
                             ("fig11", self.gui_fig11)):
            if name in pending:
                self._lines(handle, pending[name])
        if "singular_values" in pending:
            self._lines(self.gui_sv_plot, pending["singular_values"], points=("t_relax",))
        if "fig8" in pending:
            self.gui_fig8.image = pending["fig8"].image
        if "efficiency" in pending:
            self.gui_map_image.image = pending["efficiency"].image
            self._last_params = self.current()

    @staticmethod
    def _lines(handle: Any, plot: PlotData, points: tuple[str, ...] = ()) -> None:
        x = np.asarray(plot.columns[plot.x], dtype=float)
        ys = tuple(np.asarray(v, dtype=float) for k, v in plot.columns.items() if k != plot.x)
        handle.data = (x, *ys)
        handle.series = _series(plot, points)
        handle.title = plot.title

    def close(self) -> None:
        """Stop the worker (after the job it is running)."""
        self._jobs.put(None)
        self._worker.join(timeout=5.0)
