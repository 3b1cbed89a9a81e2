"""``AnalysisPanel``: the Analysis tab (an ``app.panel.Panel``): seed 000's results on the
walk on screen, a click away.

Callbacks only record which plot the person asked for; ``update(frame)`` submits each as
an ``app.compute`` job (``app.panels.analysis.figures``) for the walk's current parameters
(``frame.walker.target``), one job per plot at a time, drives the progress bar from the
jobs' messages and moves finished plots into the GUI inside ``server.atomic()``.  When
the walk changes while an efficiency map or the metabolic landscape is shown, it is
redrawn (its current-walk mark; the landscape is cached per body and world).  Downloads
(PNG, CSV) are jobs too; the file goes to the client that asked.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import viser

from app.compute import Compute, ComputeError, Job
from app.panel import PanelFrame
from app.panels.analysis.figures import COLORS, FIG9, FIG10, MAPS, PlotData
from app.settings import SPECS
from threelp.scenarios import SCENARIOS
from threelp.walker import GaitParameters

__all__ = ["JOBS", "AnalysisPanel"]

JOBS = ("scenarios", "singular_values", "efficiency", "fig11", "metabolic")
EXPORTS = ("fig8", "fig9", "fig10", "singular_values", "efficiency", "fig11", "metabolic")
JOB_MODULES = {"metabolic": "app.panels.analysis.metabolic"}  # else figures
REDRAW_CHECK = 0.5  # [s] between checks whether the walk changed under a map
# uPlot treats x as a unix time unless told otherwise (axis labels "1/1/70 12:00am")
NUMERIC_X: dict[str, Any] = {"x": {"time": False}}


def _series(plot: PlotData, points: tuple[str, ...] = ()) -> tuple[dict[str, Any], ...]:
    out: list[dict[str, Any]] = [{"label": plot.x}]
    for i, k in enumerate(k for k in plot.columns if k != plot.x):
        s: dict[str, Any] = {"label": k, "stroke": COLORS[i % len(COLORS)], "width": 1.5}
        if k in points:
            s = {"label": k, "stroke": "#d62728", "width": 2, "dash": [6, 4]}
        out.append(s)
    return tuple(out)


class AnalysisPanel:
    """The analysis tab (see the module docstring).  ``compute``: the app's compute
    service (None: the panel starts and closes its own)."""

    def __init__(self, server: viser.ViserServer, tab: Any, compute: Compute | None = None
                 ) -> None:
        self.server = server
        self._own_compute = compute is None
        self.compute = compute or Compute(name="analysis-compute")
        self.plots: dict[str, PlotData] = {}
        self.params = GaitParameters()  # the walk the plots are for
        self.status = "Seed 000's analyses of the walk on screen."
        self.closed = False
        self._asked: set[str] = {"scenarios"}
        self._downloads: list[tuple[str, int | None]] = []
        self._running: dict[str, Job] = {}
        self._progress: dict[str, float] = {}
        self._shown_params: dict[str, GaitParameters] = {}  # of each map shown
        self._last_check = 0.0
        self._build_gui(server.gui, tab)

    def _build_gui(self, gui: Any, tab: Any) -> None:
        x = np.linspace(0.0, 1.0, 2)
        with tab:
            self.gui_status = gui.add_markdown(self.status)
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
                                              label="Fig. 8", format="jpeg",
                                              jpeg_quality=90)
            with gui.add_folder("Singular values (Figs. 4-5)", expand_by_default=False):
                self.gui_sv_kind = gui.add_dropdown("Matrix", ("passive", "active"))
                self.gui_sv_button = gui.add_button("Singular values vs stride time")
                self.gui_sv_plot = gui.add_uplot(
                    (x, x), ({"label": "t_stride [s]"}, {"label": "log10 sigma"}),
                    title="Singular values", aspect=1.4, scales=NUMERIC_X)
            with gui.add_folder("Energetics (Figs. 11-12)", expand_by_default=False):
                self.gui_map = gui.add_dropdown("Efficiency map", MAPS)
                spec = SPECS["analysis_grid"]
                self.gui_map_size = gui.add_slider(spec.title, spec.low, spec.high, spec.step,
                                                   spec.default, hint=spec.help)
                self.gui_map_button = gui.add_button("Compute efficiency map")
                self.gui_map_image = gui.add_image(np.full((8, 8, 3), 255, np.uint8),
                                                   label="Fig. 12", format="jpeg",
                                                   jpeg_quality=90)
                self.gui_fig11_button = gui.add_button("Optimal double support (Fig. 11)")
                self.gui_fig11 = gui.add_uplot((x, x), ({"label": "speed [m/s]"},
                                                        {"label": "-"}),
                                               title="Fig. 11", aspect=1.4, scales=NUMERIC_X)
            with gui.add_folder("Metabolic cost (Faraji 2018)", expand_by_default=False):
                spec = SPECS["analysis_grid"]
                self.gui_met_size = gui.add_slider(spec.title, spec.low, spec.high, spec.step,
                                                   spec.default, hint=spec.help)
                self.gui_met_button = gui.add_button("Compute metabolic landscape")
                self.gui_met_image = gui.add_image(np.full((8, 8, 3), 255, np.uint8),
                                                   label="metabolic cost", format="jpeg",
                                                   jpeg_quality=90)
            with gui.add_folder("Export", expand_by_default=False):
                self.gui_export_what = gui.add_dropdown("Plot", EXPORTS)
                self.gui_png = gui.add_button("Download PNG")
                self.gui_csv = gui.add_button("Download CSV")
        self.gui_scen_button.on_click(lambda _: self.request("scenarios"))
        for h in (self.gui_fig10_what, self.gui_fig9_gait, self.gui_fig9_what):
            h.on_update(lambda _: self.request("scenarios"))
        self.gui_sv_button.on_click(lambda _: self.request("singular_values"))
        self.gui_map_button.on_click(lambda _: self.request("efficiency"))
        self.gui_fig11_button.on_click(lambda _: self.request("fig11"))
        self.gui_met_button.on_click(lambda _: self.request("metabolic"))
        for fmt, button in (("png", self.gui_png), ("csv", self.gui_csv)):
            button.on_click(lambda e, f=fmt: self.request_download(
                f, None if e.client is None else e.client.client_id))

    # -- what the person does (callbacks record) -------------------------------------------
    def request(self, job: str) -> None:
        """Ask for a plot: one of ``JOBS`` (KeyError otherwise)."""
        if job not in JOBS:
            raise KeyError(f"analysis job {job!r}: one of {', '.join(JOBS)}")
        self._asked.add(job)

    def request_download(self, fmt: str, client_id: int | None = None) -> None:
        """Send the plot chosen in "Export" as ``fmt`` ("png" | "csv") to ``client_id``."""
        if fmt not in ("png", "csv"):
            raise KeyError(f"download format {fmt!r}: 'png' or 'csv'")
        self._downloads.append((fmt, client_id))
        del self._downloads[:-4]

    def idle(self) -> bool:
        """Nothing asked for, running, or waiting to be shown."""
        return not (self._asked or self._running or self._downloads)

    # -- the display loop -------------------------------------------------------------------
    def update(self, frame: PanelFrame) -> None:
        if self.closed:
            return
        if frame.walker is not None:
            self.params = frame.walker.target
        self._redraw_if_the_walk_changed()
        for name in sorted(self._asked - set(self._running)):
            self._asked.discard(name)
            self._submit(name, *self._arguments(name))
        for fmt, client in self._downloads:
            self._download(fmt, client)
        self._downloads.clear()
        done = {}
        for name, job in list(self._running.items()):
            for kind, value in job.messages():
                if kind == "progress":
                    self._progress[name] = float(value)
            if job.done:
                del self._running[name]
                self._progress.pop(name, None)
                done[name] = job
        self._show_progress()
        if done:
            with self.server.atomic():
                for name, job in done.items():
                    self._finished(name, job)

    def _arguments(self, name: str) -> tuple[Any, ...]:
        p = self.params
        if name == "scenarios":
            return (p, self.gui_fig10_what.value, self.gui_fig9_what.value,
                    self.gui_fig9_gait.value)
        if name == "singular_values":
            return (p, self.gui_sv_kind.value)
        if name == "efficiency":
            return (p, self.gui_map.value, int(self.gui_map_size.value))
        if name == "metabolic":
            return (p, int(self.gui_met_size.value))
        return (p,)

    def _submit(self, name: str, *args: Any) -> None:
        job = name.partition(":")[0]
        try:
            module = JOB_MODULES.get(job, "app.panels.analysis.figures")
            self._running[name] = self.compute.submit(f"{module}:{job}", *args)
            self._progress[name] = 0.0
        except ComputeError as err:
            self._set_status(f"**Error** {name}: {err}")

    def _download(self, fmt: str, client: int | None) -> None:
        what = self.gui_export_what.value
        plot = self.plots.get(what)
        if plot is None:
            self._set_status(f"nothing to export yet: compute {what} first")
            return
        key = f"download:{fmt}:{what}:{client}"
        if key not in self._running:
            self._submit(key, plot, fmt)

    def _redraw_if_the_walk_changed(self) -> None:
        now = time.monotonic()
        if not self._shown_params or now - self._last_check < REDRAW_CHECK:
            return
        self._last_check = now
        for name, shown in list(self._shown_params.items()):
            if self.params != shown and name not in self._running:
                self._shown_params[name] = self.params
                self.request(name)

    def _show_progress(self) -> None:
        bar = self.gui_progress
        if self._progress:
            value = 100.0 * min(max(min(self._progress.values()), 0.0), 1.0)
            if not bar.visible:
                bar.visible = True
            if abs(bar.value - value) >= 0.5:
                bar.value = value
        elif bar.visible:
            bar.visible = False

    def _set_status(self, text: str) -> None:
        self.status = text
        if self.gui_status.content != text:
            self.gui_status.content = text

    def _finished(self, name: str, job: Job) -> None:
        if job.error is not None:
            self._set_status(f"**Error** {name}: {job.error}")
            return
        if name.startswith("download:"):
            _, fmt, what, client = name.split(":")
            data = job.result()
            clients = self.server.get_clients()
            target = clients.get(int(client)) if client != "None" else None
            # saved at once, as the Walk tab's exports (not a notification with a link)
            (target or self.server).send_file_download(f"walk3lp_{what}.{fmt}", data,
                                                       save_immediately=True)
            self._set_status(f"sent walk3lp_{what}.{fmt} ({len(data)} bytes)")
            return
        results: dict[str, Any] = job.result()
        for key, value in results.items():
            if isinstance(value, PlotData):
                self.plots[key] = value
        if "status" in results:
            self._set_status(results["status"])
        for key, handle in (("fig9", self.gui_fig9), ("fig10", self.gui_fig10),
                            ("fig11", self.gui_fig11)):
            if key in results:
                self._lines(handle, results[key])
        if "singular_values" in results:
            # log10 on a linear axis: uPlot's log axis printed every tick below 1e-3 as "0"
            self._lines(self.gui_sv_plot, results["singular_values"], points=("t_relax",),
                        log10=True)
        if "fig8" in results:
            self.gui_fig8.image = results["fig8"].image
        for key, handle in (("efficiency", self.gui_map_image),
                            ("metabolic", self.gui_met_image)):
            if key in results:
                handle.image = results[key].image
                self._shown_params[key] = self.params

    @staticmethod
    def _lines(handle: Any, plot: PlotData, points: tuple[str, ...] = (),
               log10: bool = False) -> None:
        x = np.asarray(plot.columns[plot.x], dtype=float)
        ys = tuple(np.asarray(v, dtype=float) for k, v in plot.columns.items() if k != plot.x)
        if log10:
            ys = tuple(np.log10(np.maximum(y, 1e-300)) for y in ys)
        handle.data = (x, *ys)
        series = _series(plot, points)
        if log10:
            series = (series[0], *({**s, "label": f"log10 {s['label']}"} for s in series[1:]))
        handle.series = series
        handle.title = plot.title

    def close(self) -> None:
        """Cancel the running jobs (and stop the compute service if it is the panel's)."""
        if self.closed:
            return
        self.closed = True
        for job in self._running.values():
            job.cancel()
        if self._own_compute:
            self.compute.close()
