"""Analysis tab: seed 000's results live (gait scenarios, singular values, energetics).

``AnalysisPanel(server, tab, current)`` builds its GUI inside ``with tab:``; ``current()``
returns the ``GaitParameters`` of the walk on screen.  ``update(dt)`` is called every
display frame and only moves finished background results into the GUI; every heavy
computation runs in one worker thread with a progress bar.  ``close()`` stops it.

(Minimal version: singular values vs stride time; the rest grows in place.)
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import numpy as np
import viser

from threelp.symmetry import relaxed_stride_time, singular_values
from threelp.walker import GaitParameters

__all__ = ["AnalysisPanel"]


class AnalysisPanel:
    """The analysis tab of the app (see the module docstring)."""

    def __init__(self, server: viser.ViserServer, tab: Any,
                 current: Callable[[], GaitParameters]) -> None:
        self.server = server
        self.current = current
        self._lock = threading.Lock()
        self._pending: dict[str, Any] = {}
        self._thread: threading.Thread | None = None
        self._closed = False
        with tab:
            self.gui_status = server.gui.add_markdown("Analysis of the current walk.")
            self.gui_progress = server.gui.add_progress_bar(0.0, visible=False)
            self.gui_sv_button = server.gui.add_button("Singular values vs stride time")
            x = np.linspace(0.4, 1.4, 2)
            self.gui_sv_plot = server.gui.add_uplot(
                (x, np.zeros_like(x)), ({"label": "t_stride [s]"}, {"label": "sigma"}),
                title="Singular values of D_passive", aspect=1.5)
        self.gui_sv_button.on_click(lambda _: self._start("sv", self._compute_sv))

    # -- worker ----------------------------------------------------------------------
    def _start(self, name: str,
               job: Callable[[Callable[[float], None], GaitParameters], Any]) -> None:
        if self._thread is not None and self._thread.is_alive():
            return
        params = self.current()

        def run() -> None:
            def progress(f: float) -> None:
                with self._lock:
                    self._pending["progress"] = float(f)
            try:
                out = job(progress, params)
                with self._lock:
                    self._pending[name] = out
            except Exception as err:  # shown in the panel, never kills the app
                with self._lock:
                    self._pending["error"] = f"{name}: {err}"

        self._thread = threading.Thread(target=run, daemon=True, name=f"analysis-{name}")
        self._thread.start()

    @staticmethod
    def _compute_sv(progress: Callable[[float], None], params: GaitParameters
                    ) -> dict[str, np.ndarray]:
        model = params.model()
        t_ds = params.ds_fraction / params.step_frequency or 0.3
        t_relax = relaxed_stride_time(model, t_ds)
        ts = np.linspace(t_ds + 0.05, 2.0 * t_relax, 120)
        sv = singular_values(model, t_ds, ts, kind="passive")
        progress(1.0)
        return {"t": ts, "sv": sv, "t_relax": np.array(t_relax)}

    # -- display loop ----------------------------------------------------------------
    def update(self, dt: float) -> None:
        """Move finished results into the GUI (cheap; called every frame)."""
        with self._lock:
            pending, self._pending = self._pending, {}
        if not pending:
            return
        if "progress" in pending:
            self.gui_progress.visible = pending["progress"] < 1.0
            self.gui_progress.value = 100.0 * min(max(pending["progress"], 0.0), 1.0)
        if "error" in pending:
            self.gui_status.content = f"**Error** {pending['error']}"
        if "sv" in pending:
            r = pending["sv"]
            cols = tuple(np.abs(r["sv"][:, i]) for i in range(r["sv"].shape[1]))
            self.gui_sv_plot.data = (r["t"], *cols)
            lines = [{"label": f"s{i + 1}", "stroke": "#1f77b4"} for i in range(len(cols))]
            self.gui_sv_plot.series = ({"label": "t_stride [s]"}, *lines)
            self.gui_status.content = f"relaxed stride time {float(r['t_relax']):.4f} s"

    def close(self) -> None:
        """Stop accepting work (the worker thread is a daemon and finishes on its own)."""
        self._closed = True
