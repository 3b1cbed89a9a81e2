"""web app: one display frame against the 1/60 s budget, the paced loop with 0 / 1 / 10
connected clients (frame compute median and p99, achieved frame rate, CPU share), the
100-walker crowd, the update latency to a headless Chromium (report), and server memory
over a long walk with pushes and slider changes.

Clients are raw websocket connections speaking viser's protocol (they receive and
discard every message, like a browser that renders instantly).  The memory run walks
``WALK3LP_BENCH_WALK_SECONDS`` (default 600) seconds of walker time as fast as the
machine allows (frames of 1/60 s, unpaced).
"""

from __future__ import annotations

import asyncio
import os
import statistics
import threading
import time

import numpy as np

from app.loop import WalkLoop
from app.server import App
from tests.app.helpers import free_port
from tests.benchmarks.harness import Harness, median_time

BUDGET = 1.0 / 60.0


def _rss_mb() -> float:
    with open("/proc/self/status", encoding="ascii") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


class _Clients:
    """``n`` websocket clients (in a thread of their own) that read and drop messages."""

    def __init__(self, port: int, n: int) -> None:
        import viser

        self.url = f"ws://127.0.0.1:{port}"
        self.proto = f"viser-v{viser.__version__}"
        self.n = n
        self.received = 0
        self._stop = threading.Event()
        self._ready = threading.Event()
        self.thread = threading.Thread(target=lambda: asyncio.run(self._main()), daemon=True)
        self.thread.start()
        self._ready.wait(30)

    async def _one(self, ready: list) -> None:
        import websockets

        async with websockets.connect(self.url, subprotocols=[self.proto],
                                      max_size=None) as ws:
            ready.append(1)
            while not self._stop.is_set():
                try:
                    await asyncio.wait_for(ws.recv(), timeout=0.2)
                    self.received += 1
                except asyncio.TimeoutError:
                    pass

    async def _main(self) -> None:
        ready: list = []
        tasks = [asyncio.create_task(self._one(ready)) for _ in range(self.n)]
        while len(ready) < self.n:
            await asyncio.sleep(0.01)
        self._ready.set()
        await asyncio.gather(*tasks, return_exceptions=True)

    def close(self) -> None:
        self._stop.set()
        self.thread.join(10)


def _paced_run(h: Harness, clients: int, seconds: float) -> None:
    app = App(port=free_port(), fps=60, verbose=False)
    conn = _Clients(app.port, clients) if clients else None
    try:
        app.start()
        time.sleep(1.0)  # warm up
        app.frame_times.clear()
        app.frame_stamps.clear()
        wall0, cpu0 = time.perf_counter(), time.process_time()
        i = 0
        t_end = wall0 + seconds
        while time.perf_counter() < t_end:  # slider changes and pushes while it walks
            time.sleep(0.5)
            i += 1
            app.gui.inputs["speed"].value = 1.0 + 0.2 * (i % 3)
            if i % 4 == 0:
                app.gui.push_buttons["left"].value = True
        wall = time.perf_counter() - wall0
        cpu = time.process_time() - cpu0
        times = np.array(app.frame_times)
        stamps = np.array(app.frame_stamps)
        fps = (len(stamps) - 1) / (stamps[-1] - stamps[0])
        p99 = float(np.percentile(times, 99))
        med = float(np.median(times))
        note = (f"p99 {p99 * 1e3:.2f} ms (target <= 5 ms), {fps:.1f} fps (target >= 59), "
                f"CPU {100 * cpu / wall:.0f} % of one core")
        if conn is not None:
            note += f", {conn.received} messages received"
        h.record(f"paced loop at 60 fps, {clients} client(s): frame compute median", med,
                 target=5e-3, baseline_name="1/60 s", baseline_seconds=BUDGET, note=note)
        h.record(f"paced loop at 60 fps, {clients} client(s): frame compute p99", p99,
                 target=5e-3, baseline_name="1/60 s", baseline_seconds=BUDGET,
                 note=f"{fps:.1f} fps achieved")
    finally:
        if conn is not None:
            conn.close()
        app.stop()


def _browser_latency(h: Harness, samples: int = 15) -> None:
    """Server -> headless Chromium latency of an update in the running app: a GUI text
    stamped with the server clock, seen by a MutationObserver (the scene's pose updates
    share the same websocket flushes).  Software WebGL: includes a slow render loop."""
    chromium = os.environ.get("WALK3LP_CHROMIUM", "/usr/bin/chromium")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        print("  (browser latency skipped: no playwright)")
        return
    if not os.path.exists(chromium):
        print(f"  (browser latency skipped: no Chromium at {chromium})")
        return
    app = App(port=free_port(), fps=60, verbose=False)
    probe = app.server.gui.add_markdown("LAT:0")
    try:
        app.start()
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, headless=True,
                                        args=["--no-sandbox", "--enable-unsafe-swiftshader",
                                              "--use-angle=swiftshader"])
            page = browser.new_page(viewport={"width": 1000, "height": 700})
            page.goto(app.url)
            page.get_by_text("LAT:0").first.wait_for(timeout=120_000)
            page.evaluate("""() => { window.__lat = [];
                new MutationObserver(() => {
                  for (const el of document.querySelectorAll('p')) {
                    const m = /^LAT:([0-9.]+)$/.exec(el.textContent.trim());
                    if (m && m[1] !== window.__last) { window.__last = m[1];
                      window.__lat.push(Date.now() / 1000 - parseFloat(m[1])); } } })
                .observe(document.body, {subtree: true, childList: true,
                                         characterData: true}); }""")
            for _ in range(samples):
                probe.content = f"LAT:{time.time():.6f}"
                time.sleep(0.4)
            lat = [x for x in page.evaluate("() => window.__lat") if 0 <= x < 60]
            browser.close()
        if lat:
            h.record("server -> headless Chromium update latency (median)",
                     float(np.median(lat)), baseline_name="1/60 s", baseline_seconds=BUDGET,
                     note=f"{len(lat)}/{samples} seen, max {max(lat) * 1e3:.0f} ms, "
                     "software WebGL")
        else:
            print("  (browser latency: no update seen)")
    finally:
        app.stop()


def benchmarks(h: Harness) -> None:
    loop = WalkLoop()
    for _ in range(30):
        loop.step(BUDGET)
    h.record("WalkLoop.step: advance + character pose + readouts",
             median_time(lambda: loop.step(BUDGET), repeat=600), target=1e-3,
             baseline_name="1/60 s", baseline_seconds=BUDGET)

    app = App(port=free_port(), verbose=False)
    try:
        for _ in range(30):
            app.frame(BUDGET)
        h.record("App.frame (no client): advance + pose + scene + plots + panels",
                 median_time(lambda: app.frame(BUDGET), repeat=600), target=5e-3,
                 baseline_name="1/60 s", baseline_seconds=BUDGET)
        panels, app.panels = app.panels, {}
        h.record("App.frame without the side panels",
                 median_time(lambda: app.frame(BUDGET), repeat=600), target=5e-3,
                 baseline_name="1/60 s", baseline_seconds=BUDGET)
        app.panels = panels
        from app.crowd import CrowdView

        crowd = CrowdView(app.server, 100)
        center = np.array([0.0, 0.0, 0.9])
        h.record("crowd of 100: advance (list of Walkers or WalkerBatch)",
                 median_time(lambda: crowd.advance(BUDGET), repeat=60), target=5e-3,
                 baseline_name="1/60 s", baseline_seconds=BUDGET,
                 note=type(crowd.batch).__name__)
        h.record("crowd of 100: draw (batched meshes, 900 bones)",
                 median_time(lambda: crowd.draw(center), repeat=60), target=10e-3,
                 baseline_name="1/60 s", baseline_seconds=BUDGET, note="drawn at 30 Hz")
        crowd.remove()
    finally:
        app.stop()

    seconds = float(os.environ.get("WALK3LP_BENCH_PACED_SECONDS", "6"))
    for clients in (0, 1, 10):
        _paced_run(h, clients, seconds)

    _browser_latency(h)

    # Memory: a long walk with pushes and slider changes, unpaced.
    walk = float(os.environ.get("WALK3LP_BENCH_WALK_SECONDS", "600"))
    app = App(port=free_port(), verbose=False)
    try:
        frames = int(walk / BUDGET)
        rss = []
        t0 = time.perf_counter()
        for k in range(frames):
            if k % 120 == 0:
                app.gui.inputs["speed"].value = 0.8 + 0.1 * ((k // 120) % 5)
            if k % 300 == 0:
                app.gui.push_buttons["forward" if k % 600 else "right"].value = True
            app.frame(BUDGET)
            if k % 3600 == 0:
                rss.append(_rss_mb())
        rss.append(_rss_mb())
        elapsed = time.perf_counter() - t0
        first_minute = rss[1] if len(rss) > 1 else rss[0]
        h.record(f"memory: {walk:.0f} s of walking (pushes, slider changes), unpaced",
                 elapsed / frames, baseline_name="1/60 s", baseline_seconds=BUDGET,
                 note=f"RSS {rss[-1]:.0f} MB (target <= 400 MB), after 1 min "
                 f"{first_minute:.0f} MB, growth {rss[-1] - first_minute:+.1f} MB, "
                 f"falls {app.loop.falls}, median RSS {statistics.median(rss):.0f} MB")
    finally:
        app.stop()
