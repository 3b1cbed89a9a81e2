"""``App``: the viser server, its GUI and scene, and the one display loop that owns them.

    app = App(host="127.0.0.1", port=8080, fps=60)
    app.start()          # the display loop runs in a thread
    ...                  # app.loop (WalkLoop), app.scene, app.gui, app.frame_times
    app.stop()

The GUI callbacks only record (``app.requests``).  The display loop is paced against a
deadline: each frame is scheduled at ``t0 + k / fps``; when it falls more than two frames
behind it skips ahead instead of bursting.  A frame takes the recorded requests, steps
the walker by the elapsed wall time (x the real-time factor), updates the scene inside
``server.atomic()`` and flushes it to the clients at once, then the plots, readouts,
crowd, downloads and side panels (``app.panel.Panel``) and queued notifications, flushed
in one more message window.  Every connected browser sees the same walk.

The server is built by ``app.viser_patch.serve``: only this machine's pages (or, bound
beyond localhost, requests with the token of ``app.url``) get in, every incoming message
is checked, every GUI value passes ``Requests.accept`` (a refused one is put back and the
sender told), and windows several clients share are encoded once.

Heavy work (the panels' orbits, maps and grids, crowd tables, exports) runs in one
``app.compute`` child process shared by everything, so it never holds the display
loop's GIL.  When no client is connected the loop idles (it waits for one; the walk
pauses), so an idle server costs next to no CPU.
"""

from __future__ import annotations

import logging
import threading
import time
import traceback
from collections import deque

import numpy as np
import viser

from app import viser_patch
from app.compute import Compute, ComputeError, Job
from app.crowd import CrowdView
from app.downloads import Downloads
from app.follow import crowd_placement
from app.gui import WalkGui
from app.loop import Frame, WalkLoop
from app.panel import Panel, PanelFrame
from app.panels.analysis import AnalysisPanel
from app.panels.vlip import VlipPanel
from app.planned_steps import plan_text
from app.requests import Pending, Requests
from app.scene import Scene, View
from app.settings import Settings, clamp
from app.steering_gui import SteeringGui
from threelp import frames

__all__ = ["App"]

log = logging.getLogger("walk3lp.server")

NOTIFY_COLORS = {"info": "blue", "warning": "yellow", "error": "red"}
CAMERA_POSITION = (2.2, -3.4, 1.5)
CAMERA_LOOK_AT = (0.0, 0.0, 0.85)
PANEL_Y = 1.5  # [m] side panels draw beside the skeleton at this y
IDLE_POLL = 0.25  # [s] an idle loop checks this often whether it should stop


class App:
    """The walk3lp web app on ``host:port`` at ``fps`` display frames per second; the
    walker drawn as the skinned body, or (``skinned=False``) as rigid segments (half the
    messages per frame)."""

    def __init__(self, host: str = "127.0.0.1", port: int = 8080, fps: float = 60.0,
                 settings: Settings | None = None, *, verbose: bool = True,
                 panels: bool = True, skinned: bool = True, token: str | None = None
                 ) -> None:
        self.fps = clamp("fps", fps)
        self.requests = Requests()
        self.server, self.policy = viser_patch.serve(
            host, port, label="walk3lp", token=token, admit=self.requests.accept,
            notify=self.notify_client, verbose=verbose)
        self.server.scene.set_up_direction("+z")
        self.loop = WalkLoop(settings, requests=self.requests)
        self.compute = Compute()
        self.view = View()
        self.plots_on = True
        self.notification_log: deque[tuple[str, str, str]] = deque(maxlen=200)
        self.frame_times: deque[float] = deque(maxlen=3600)  # [s] compute per frame
        self.frame_stamps: deque[float] = deque(maxlen=3600)  # monotonic frame starts
        self.frames = 0
        self.errors: deque[str] = deque(maxlen=20)
        self.last_frame: Frame | None = None
        self.crowd: CrowdView | None = None
        self._crowd_job: tuple[int, Job] | None = None
        self._crowd_dt = 0.0
        self._running = threading.Event()
        self._watched = threading.Event()  # a client is connected
        self._thread: threading.Thread | None = None

        tabs = self.server.gui.add_tab_group()
        self.tab_walk = tabs.add_tab("Walk", viser.Icon.WALK)
        self.tab_vlip = tabs.add_tab("VLIP/HZD", viser.Icon.CHART_DOTS)
        self.tab_analysis = tabs.add_tab("Analysis", viser.Icon.CHART_LINE)
        with self.tab_walk:
            self.gui = WalkGui(self.server, self.requests, self.loop.settings)
            self.steer_gui = SteeringGui(  # right under the eight sliders
                self.server, self.requests, self.loop.steering,
                order=self.gui.folders["Gait & world"].order - 0.5)
        self.panels: dict[str, Panel] = {}
        if panels:
            self.panels["vlip"] = VlipPanel(self.server, self.tab_vlip, self.compute)
            self.panels["analysis"] = AnalysisPanel(self.server, self.tab_analysis,
                                                    self.compute)
        self.scene = Scene(self.server, self.loop.walker.model.body, skinned=skinned)
        self.downloads = Downloads(self.compute, self.server)
        self._shown = self.loop.settings

        @self.server.on_client_connect
        def _(client: viser.ClientHandle) -> None:
            self._watched.set()
            try:
                client.camera.position = CAMERA_POSITION
                client.camera.look_at = CAMERA_LOOK_AT
                client.camera.up_direction = (0.0, 0.0, 1.0)
            except Exception as err:  # one line, keep serving
                log.warning("walk3lp: client %s: camera not set: %s", client.client_id, err)

        @self.server.on_client_disconnect
        def _(client: viser.ClientHandle) -> None:
            if not set(self.server.get_clients()) - {client.client_id}:
                self._watched.clear()

    # -- properties ----------------------------------------------------------------------
    @property
    def port(self) -> int:
        return self.server.get_port()

    @property
    def token(self) -> str | None:
        """The token every request needs (bound beyond localhost; None on localhost)."""
        return self.policy.gate.token

    @property
    def url(self) -> str:
        """Where to open the app (with ``?token=`` when one is needed)."""
        host = self.server.get_host()
        shown = "127.0.0.1" if host in ("0.0.0.0", "", "::") else host
        shown = f"[{shown}]" if ":" in shown else shown
        base = f"http://{shown}:{self.port}"
        return f"{base}/?token={self.token}" if self.token else base

    @property
    def watched(self) -> bool:
        """A client is connected (the display loop runs; otherwise it idles)."""
        return self._watched.is_set()

    def notify_client(self, client_id: int, title: str, body: str, kind: str = "warning"
                      ) -> None:
        """Show a notification to one client (and log it)."""
        self.notification_log.append((title, body, kind))
        client = self.server.get_clients().get(client_id)
        if client is not None:
            client.add_notification(title, body, auto_close_seconds=6.0,
                                    color=NOTIFY_COLORS.get(kind, "blue"))

    def notify(self, title: str, body: str, kind: str = "info") -> None:
        """Show a notification to every connected client (and log it)."""
        self.notification_log.append((title, body, kind))
        for client in self.server.get_clients().values():
            try:
                client.add_notification(title, body, auto_close_seconds=6.0,
                                        color=NOTIFY_COLORS.get(kind, "blue"))
            except Exception:  # pragma: no cover - a client that just left
                pass

    # -- the display loop -------------------------------------------------------------------
    def frame(self, wall_dt: float) -> Frame:
        """One display frame (the loop body; also what the benchmarks time).  The new pose
        is flushed to the clients as soon as the scene has it (a steady beat: the rest of
        the frame varies); everything else the frame changes follows in one more window."""
        pending = self.requests.take()
        loop = self.loop
        frame = loop.step(wall_dt, pending)
        self.last_frame = frame
        self._apply_view(pending)
        self.scene.update(frame, self.view)
        self.server.flush()
        with self.server.atomic():
            self._rest_of_frame(pending, wall_dt, frame)
        self.server.flush()
        self.frames += 1
        return frame

    def _rest_of_frame(self, pending: Pending, wall_dt: float, frame: Frame) -> None:
        loop = self.loop
        if loop.gui_sync or loop.settings is not self._shown:
            values, loop.gui_sync = loop.gui_sync, {}
            self.gui.sync(values, loop.settings)
            self._shown = loop.settings
        self.gui.show_playback(loop.paused)
        if pending.steer or self.frames % 3 == 0:
            self.steer_gui.show(loop.steering, loop.walker)
        while loop.notifications:
            self.notify(*loop.notifications.pop(0))
        if self.plots_on:
            self.gui.plots.update(frame)
        if self.frames % 6 == 0:
            warning = loop.walker.transition_warning
            lines = [plan_text(frame.plan), f"Walker warning: {warning}" if warning else ""]
            self.gui.show_readouts(frame.readouts, "  \n".join(x for x in lines if x))
        rate = 0.0 if loop.paused else loop.rate
        self._crowd_frame(pending, wall_dt * rate, frame)
        self._downloads_frame(pending)
        panel_frame = PanelFrame(dt=wall_dt, rate=rate, walker=loop.walker,
                                 anchor=self._anchor(frame))
        for p in self.panels.values():
            try:
                p.update(panel_frame)
            except Exception:  # a panel must not stop the walk
                self.errors.append(traceback.format_exc())

    def _apply_view(self, pending: Pending) -> None:
        if not pending.view:
            return
        v = pending.view
        self.view = View(follow=v.get("follow", self.view.follow),
                         overlay=v.get("overlay", self.view.overlay),
                         footprints=v.get("footprints", self.view.footprints),
                         turn=v.get("turn", self.view.turn))
        self.plots_on = v.get("plots", self.plots_on)

    def _anchor(self, frame: Frame) -> np.ndarray:
        """Beside the skeleton on screen: the pelvis's x in the scene, ``PANEL_Y``, z 0."""
        x = float(frames.pelvis(frame.snapshot)[0] + self.scene.offset[0])
        return np.array([x, PANEL_Y, 0.0])

    def _crowd_frame(self, pending: Pending, dt: float, frame: Frame) -> None:
        n = pending.crowd
        if n is not None:
            n = int(clamp("crowd", n)) if n > 0 else 0
            if self.crowd is not None and self.crowd.n != n:
                self.crowd.remove()
                self.crowd = None
            if self._crowd_job is not None and self._crowd_job[0] != n:
                self._crowd_job[1].cancel()
                self._crowd_job = None
            if n and self.crowd is None and self._crowd_job is None:
                try:
                    self._crowd_job = (n, self.compute.submit("app.crowd:build_crowd", n))
                    self.notify("Crowd", f"preparing {n} walkers (their poses over a stride)")
                except ComputeError as err:
                    self.notify("Crowd", str(err), "error")
        if self._crowd_job is not None and self._crowd_job[1].done:
            _, job = self._crowd_job
            self._crowd_job = None
            if job.error is not None:
                self.notify("Crowd", job.error, "error")
            else:
                self.crowd = CrowdView(self.server, job.result())
        if self.crowd is not None:
            self._crowd_dt += dt
            if self.frames % 2 == 0:  # the crowd is stepped and drawn at half the rate
                self.crowd.advance(min(self._crowd_dt, 0.1))
                self._crowd_dt = 0.0
                self.crowd.draw(*crowd_placement(frame.snapshot))

    def _downloads_frame(self, pending: Pending) -> None:
        notes = []
        if pending.export is not None:
            notes += self.downloads.start(pending.export, self.loop.settings,
                                          self.loop.steering.steer)
        notes += self.downloads.update()
        for n in notes:
            self.notify(*n)
        self.gui.show_export(self.downloads.progress)

    def _run(self) -> None:
        period = 1.0 / self.fps
        last = time.perf_counter()
        deadline = last
        while self._running.is_set():
            if not self._watched.is_set():  # nobody watches: idle until someone does
                self._watched.wait(IDLE_POLL)
                last = deadline = time.perf_counter()
                continue
            now = time.perf_counter()
            dt, last = now - last, now
            self.frame_stamps.append(time.monotonic())
            try:
                self.frame(dt)
            except Exception:  # keep serving; the error is kept for tests and logs
                self.errors.append(traceback.format_exc())
            self.frame_times.append(time.perf_counter() - now)
            deadline += period
            slack = deadline - time.perf_counter()
            if slack < -2 * period:  # far behind: skip ahead, do not burst
                deadline = time.perf_counter()
            elif slack > 0:
                time.sleep(slack)

    def start(self) -> App:
        if self._thread is None:
            self.frame(0.0)
            self._running.set()
            self._thread = threading.Thread(target=self._run, name="walk3lp-loop",
                                            daemon=True)
            self._thread.start()
        return self

    def stop(self) -> None:
        self._running.clear()
        self._watched.set()  # wake an idle loop
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None
        for p in self.panels.values():
            try:
                p.close()
            except Exception:  # pragma: no cover
                self.errors.append(traceback.format_exc())
        self.compute.close()
        viser_patch.stop(self.server)

    def serve_forever(self) -> None:
        """Serve until the loop ends or Ctrl-C (``KeyboardInterrupt`` propagates after
        the server, the loop and the compute child have stopped)."""
        self.start()
        try:
            while self._thread is not None and self._thread.is_alive():
                self._thread.join(timeout=0.5)
        finally:
            self.stop()
