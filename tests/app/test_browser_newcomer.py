"""Real Chromium, what a newcomer tripped over (issue 18).

The 3LP overlay is drawn over the walking body, not behind it (the pendulums and the
skeleton trailed the skinned body by ~0.4 m at 1 m/s while the live plots re-rendered
every frame).  Read back from the canvas: drawn at the body's instant, the red pendulum
rods run inside the body, which hides most of them (0-57 red pixels a screenshot, all on
the body's bounding box; none with the overlay unticked); trailing, they stood beside it
(148-207).

The Analysis tab's downloads save the file, as the Walk tab's exports do; the planned
footholds lie on the ground ahead (issue 14)."""

from __future__ import annotations

import time
from io import BytesIO

import numpy as np
import pytest

from app.scene import PENDULUM_COLOR
from app.server import App
from app.skinned_view import BODY_COLOR
from tests.app.helpers import free_port, wait_for
from tests.browser import browser_marks, launch, row_input, sync_playwright

pytestmark = browser_marks()

VIEW = (slice(120, 700), slice(80, 740))  # rows, columns of the 3D view (no GUI, no gizmo)


def _mask(img: np.ndarray, rgb: tuple[int, int, int], tol: int) -> np.ndarray:
    return np.abs(img.astype(int) - np.array(rgb)).sum(axis=2) < tol


def _off_body(png: bytes, margin: int = 12) -> tuple[int, int]:
    """Red overlay pixels outside the body's bounding box (+ ``margin`` px), and all of
    them (rods drawn inside the body are hidden by it)."""
    from PIL import Image

    img = np.asarray(Image.open(BytesIO(png)).convert("RGB"))[VIEW]
    red = _mask(img, PENDULUM_COLOR, 90)
    ys, xs = np.nonzero(_mask(img, BODY_COLOR, 60))
    y0, y1 = np.percentile(ys, [1, 99])
    x0, x1 = np.percentile(xs, [1, 99])
    ry, rx = np.nonzero(red)
    inside = ((rx >= x0 - margin) & (rx <= x1 + margin) & (ry >= y0 - margin)
              & (ry <= y1 + margin))
    return int(np.count_nonzero(~inside)), len(rx)


@pytest.fixture(scope="module")
def served():
    app = App(port=free_port(), fps=30, verbose=False).start()
    try:
        with sync_playwright() as p:
            browser = launch(p)
            page = browser.new_page(viewport={"width": 1100, "height": 760},
                                    accept_downloads=True)
            page.set_default_timeout(90_000)
            page.goto(app.url, wait_until="domcontentloaded")
            page.wait_for_selector("canvas")
            wait_for(lambda: app.server.get_clients(), timeout=90)
            yield app, page
            browser.close()
    finally:
        app.stop()


def test_the_overlay_walks_with_the_body(served):
    app, page = served
    wait_for(lambda: app.frames > 150, timeout=90)  # walking, live plots on
    time.sleep(5.0)  # the first second of screenshots showed 23-75 red pixels, then 0-9

    def shots(n: int) -> list[tuple[int, int]]:
        out = []
        for _ in range(n):
            out.append(_off_body(page.locator("canvas").first.screenshot()))
            time.sleep(0.35)
        return out

    # 24 phases of the gait over 8.4 s (14 strides): drawn at the body's instant, the rods
    # run inside the body, which hides all but 0-57 of their pixels depending on the pose
    # (a CI run counted 16 over 8 shots), so the overlay is told by unticking it: no red
    # pixel is left
    seen = shots(24)
    box = page.get_by_text("3LP overlay", exact=True)
    box.click()
    try:
        wait_for(lambda: not app.view.overlay, timeout=30)
        time.sleep(0.5)
        off = shots(4)
    finally:
        box.click()
    print("red pixels off the body / all:", seen, "overlay unticked:", off)
    assert sum(n for _, n in off) == 0, off
    assert sum(n for _, n in seen) > 3, f"no overlay in view: {seen}"
    assert max(o for o, _ in seen) <= 25, seen
    assert max(n for _, n in seen) <= 100, f"the pendulums stand beside the body: {seen}"


def test_analysis_downloads_save_like_the_walk_tabs_exports(served, tmp_path):
    """Issue 18: "Download CSV" showed a notification with a link; it saves the file."""
    app, page = served
    panel = app.panels["analysis"]
    wait_for(lambda: "fig10" in panel.plots, timeout=120)  # computed on start
    page.get_by_role("tab", name="Analysis").click()
    page.get_by_text("Export", exact=True).last.click()
    with page.expect_download(timeout=90_000) as info:
        page.get_by_role("button", name="Download CSV").click()
    path = tmp_path / info.value.suggested_filename
    info.value.save_as(path)
    assert path.name == "walk3lp_fig8.csv"
    rows = path.read_text().splitlines()
    assert len(rows) > 2 and rows[0].count(",") >= 1


def test_a_typed_export_field_out_of_range_is_refused_not_clamped(served):
    """Issue 18: frames per second 0 ran as 1 fps (the number box clamped it silently)."""
    from app.settings import SPECS

    app, page = served
    page.get_by_role("tab", name="Walk").click()
    export = page.get_by_role("button", name="Download BVH (.bvh)")
    if not export.is_visible():
        page.get_by_text("Export", exact=True).first.click()
    export.wait_for(state="visible")
    spec = SPECS["export_fps"]
    box = row_input(page, spec.title)
    box.fill("0")
    box.press("Enter")
    wait_for(lambda: app.gui.gui_fps.value == 0.0, timeout=30)
    n = len(app.notification_log)
    export.click()
    wait_for(lambda: any(t == "Export failed" for t, _, _ in
                         list(app.notification_log)[n:]), timeout=60)
    body = next(b for t, b, _ in list(app.notification_log)[n:] if t == "Export failed")
    assert "fps" in body and f"[{spec.low:g}, {spec.high:g}]" in body, body
    box.fill(f"{spec.default:g}")
    box.press("Enter")
    wait_for(lambda: app.gui.gui_fps.value == spec.default, timeout=30)


def _orange(png: bytes) -> int:
    """Pixels of the 3D view the colour of the planned-foothold marks as drawn (their
    material renders ``MARK_COLOR`` (230, 110, 0) as about (227, 188, 50))."""
    from PIL import Image

    img = np.asarray(Image.open(BytesIO(png)).convert("RGB"))[VIEW].astype(int)
    return int(np.count_nonzero((img[..., 0] - img[..., 2] > 120)
                                & (img[..., 1] - img[..., 2] > 80)))


def test_the_planned_footholds_are_drawn_on_the_ground(served):
    """Issue 14: the next landings the walker plans, as marks on the ground ahead of it
    (``app.planned_steps``), read back from the canvas with the Footprints box ticked and
    unticked (measured: ~330 mark pixels of a 1100 x 760 view; the orange torso ball is
    in both), and their single supports in the readouts."""
    app, page = served
    page.get_by_role("tab", name="Walk").click()
    wait_for(lambda: app.frames > 150 and len(app.scene.planned.positions) > 0, timeout=90)
    shown = _orange(page.locator("canvas").first.screenshot())
    box = page.get_by_text("Footprints", exact=True)
    box.click()
    try:
        wait_for(lambda: len(app.scene.planned.positions) == 0, timeout=30)
        time.sleep(0.5)
        hidden = _orange(page.locator("canvas").first.screenshot())
    finally:
        box.click()
    print("orange pixels with / without the marks:", shown, hidden)
    assert shown - hidden > 100, (shown, hidden)
    # and the readouts say when they land: the planned single supports
    page.get_by_text("Next single supports:").first.wait_for(state="visible", timeout=30_000)
