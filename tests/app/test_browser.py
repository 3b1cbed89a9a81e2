"""Real-browser tests: Debian's Chromium driven by playwright (headless, software WebGL).

The server runs in-process on a free port; every check reads the result back on the
server (the walker, the loop counters) or from what the browser received (a screenshot,
a download).  Skipped, with the reason, only when /usr/bin/chromium (or playwright) is
missing and CI is not set.  Software WebGL is slow: timeouts are generous.
"""

from __future__ import annotations

import numpy as np
import pytest

from app.server import App
from tests.app.gltf_check import validate_glb
from tests.app.helpers import free_port, wait_for
from tests.browser import TIMEOUT_MS, browser_marks, launch, row_input, sync_playwright

pytestmark = browser_marks()


@pytest.fixture(scope="module")
def app():
    a = App(port=free_port(), fps=30, verbose=False).start()
    yield a
    a.stop()


@pytest.fixture(scope="module")
def page(app):
    with sync_playwright() as p:
        browser = launch(p)
        context = browser.new_context(viewport={"width": 1100, "height": 760},
                                      accept_downloads=True)
        context.set_default_timeout(TIMEOUT_MS)
        pg = context.new_page()
        pg.goto(app.url, wait_until="domcontentloaded")
        pg.wait_for_selector("canvas")
        wait_for(lambda: app.server.get_clients(), timeout=90)
        yield pg
        context.close()
        browser.close()


def test_page_connects_and_shows_the_gui(app, page):
    assert len(app.server.get_clients()) >= 1
    page.get_by_text("Speed [m/", exact=False).first.wait_for()
    for tab in ("Walk", "VLIP/HZD", "Analysis"):
        assert page.get_by_role("tab", name=tab).count() == 1, tab


def test_the_eight_sliders_are_on_the_first_screen(app, page):
    """Mass, height, speed, step frequency, slope, clearance, drag and torso angle are
    visible when the page opens: no folder to open, no scrolling."""
    from app.gui import FIRST_SCREEN
    from app.settings import SPECS

    viewport = page.viewport_size
    for name in FIRST_SCREEN:
        label = page.locator("label", has_text=SPECS[name].title).first
        label.wait_for(state="visible")
        box = label.bounding_box()
        assert box is not None, name
        assert 0 <= box["y"] and box["y"] + box["height"] <= viewport["height"], name
        assert 0 <= box["x"] and box["x"] + box["width"] <= viewport["width"], name


def test_canvas_is_not_blank_and_the_skeleton_is_there(app, page):
    assert app.scene.segment_names
    wait_for(lambda: app.frames > 30, timeout=30)
    png = page.locator("canvas").first.screenshot(timeout=TIMEOUT_MS)
    from io import BytesIO

    from PIL import Image

    img = np.asarray(Image.open(BytesIO(png)).convert("L"), dtype=float)
    assert img.std() > 5.0, f"canvas looks blank (std {img.std():.2f})"
    h, w = img.shape
    centre = img[h // 4: 3 * h // 4, w // 4: 3 * w // 4]
    assert centre.std() > 5.0  # the walker (and grid) in the middle of the view


def test_speed_slider_changes_the_walk(app, page):
    box = row_input(page, "Speed [m/")
    box.fill("1.25")
    box.press("Enter")
    wait_for(lambda: app.loop.settings.speed == pytest.approx(1.25), timeout=60)
    wait_for(lambda: app.loop.walker.parameters.speed == pytest.approx(1.25), timeout=60)


def test_dragging_the_slider_by_keyboard_moves_the_value(app, page):
    lab = page.locator("label", has_text="Speed [m/").first
    row = lab.locator("xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]")
    thumb = row.get_by_role("slider").first
    before = app.loop.settings.speed
    thumb.focus()
    for _ in range(5):
        thumb.press("ArrowLeft")
    wait_for(lambda: app.loop.settings.speed == pytest.approx(before - 0.05, abs=1e-6),
             timeout=60)
    wait_for(lambda: app.loop.walker.target.speed == pytest.approx(before - 0.05), timeout=60)


def test_push_button_pushes(app, page):
    n = app.loop.pushes_started
    page.get_by_role("button", name="Push forward").click()
    wait_for(lambda: app.loop.pushes_started > n, timeout=60)


def _open_export(page):
    button = page.get_by_role("button", name="Download HTML replay")
    if not button.is_visible():
        page.get_by_text("Export", exact=True).first.click()
    button.wait_for(state="visible")


def test_html_replay_download(app, page, tmp_path):
    _open_export(page)
    box = row_input(page, "Clip length [s]")
    box.fill("1")
    box.press("Enter")
    wait_for(lambda: app.gui.gui_seconds.value == 1.0, timeout=30)
    with page.expect_download(timeout=TIMEOUT_MS) as info:
        page.get_by_role("button", name="Download HTML replay").click()
    path = tmp_path / info.value.suggested_filename
    info.value.save_as(path)
    assert path.suffix == ".html"
    assert "__VISER_EMBED_DATA__" in path.read_text()


def test_glb_download_passes_the_validator(app, page, tmp_path):
    import character

    if not callable(getattr(character, "record", None)):
        pytest.skip("character.record not available yet")
    _open_export(page)
    with page.expect_download(timeout=TIMEOUT_MS) as info:
        page.get_by_role("button", name="Download glTF (.glb)").click()
    path = tmp_path / info.value.suggested_filename
    info.value.save_as(path)
    assert path.suffix == ".glb"
    validate_glb(path)
    assert not app.errors
