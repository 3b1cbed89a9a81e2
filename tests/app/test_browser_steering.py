"""Steering in a real browser (Debian's Chromium via playwright): the Steer folder's
buttons and the J / K / L hotkeys turn the walker; a typed turn rate out of range is
clamped; the route dropdown starts a circle.  Results are read back on the server."""

from __future__ import annotations

import math

import pytest

from app.server import App
from app.settings import SPECS
from tests.app.helpers import free_port, wait_for
from tests.browser import TIMEOUT_MS, browser_marks, launch, row_input

pytestmark = browser_marks()


@pytest.fixture(scope="module")
def app():
    a = App(port=free_port(), fps=30, verbose=False, panels=False).start()
    yield a
    a.stop()


@pytest.fixture(scope="module")
def page(app):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = launch(p)
        context = browser.new_context(viewport={"width": 1100, "height": 900})
        context.set_default_timeout(TIMEOUT_MS)
        pg = context.new_page()
        pg.goto(app.url, wait_until="domcontentloaded")
        pg.wait_for_selector("canvas")
        wait_for(lambda: app.server.get_clients(), timeout=90)
        pg.get_by_text("Turn rate [deg/s]", exact=False).first.wait_for()
        yield pg
        context.close()
        browser.close()


def test_left_button_turns_the_walker_left(app, page):
    h0 = app.loop.walker.heading
    page.get_by_role("button", name="Left", exact=True).click()
    wait_for(lambda: app.loop.steering.steer.turn_rate == 10.0, timeout=30)
    wait_for(lambda: app.loop.walker.heading > h0 + math.radians(10.0), timeout=60)
    # the slider shows the applied rate
    wait_for(lambda: row_input(page, "Turn rate [deg/").input_value() == "10", timeout=30)
    page.get_by_role("button", name="Straight", exact=True).click()
    wait_for(lambda: app.loop.steering.steer.turn_rate == 0.0, timeout=30)
    assert not app.errors


def test_hotkeys_steer_when_the_view_has_focus(app, page):
    page.mouse.click(150, 450)  # into the 3D view (left of the control panel)
    page.keyboard.press("l")
    wait_for(lambda: app.loop.steering.steer.turn_rate == -10.0, timeout=30)
    h0 = app.loop.walker.heading
    wait_for(lambda: app.loop.walker.heading < h0 - math.radians(5.0), timeout=60)
    page.keyboard.press("k")
    wait_for(lambda: app.loop.steering.steer.turn_rate == 0.0, timeout=30)


def test_a_typed_turn_rate_out_of_range_is_clamped(app, page):
    box = row_input(page, "Turn rate [deg/")
    box.fill("500")
    box.press("Enter")
    box.press("Tab")  # the box's blur sends its value too
    page.wait_for_timeout(1500)
    rate = app.loop.steering.steer.turn_rate
    assert SPECS["turn_rate"].low <= rate <= SPECS["turn_rate"].high
    assert not app.errors


def test_route_dropdown_walks_a_circle(app, page):
    option = page.get_by_role("option", name="Walk a circle", exact=True)
    for _ in range(3):  # a loaded machine may drop the first click on the closed list
        page.get_by_role("combobox", name="Route", exact=True).click()
        try:
            option.wait_for(state="visible", timeout=10_000)
            break
        except Exception:  # playwright's TimeoutError: open the list again
            continue
    option.click()
    wait_for(lambda: app.loop.steering.steer.route == "circle", timeout=30)
    wait_for(lambda: app.loop.walker.path is not None, timeout=30)
    assert app.loop.walker.path.closed
