"""The gate as a real browser meets it (Debian's Chromium, playwright): a page of
another site cannot open the app's websocket; bound beyond localhost the printed URL's
token lets the page in (its websocket carries the cookie), the bare URL is refused."""

from __future__ import annotations

import pytest
import viser

from app.server import App
from tests.app.helpers import free_port, wait_for
from tests.browser import TIMEOUT_MS, browser_marks, launch

pytestmark = browser_marks()

# Chromium >= 142 blocks a page's requests to 127.0.0.1 itself unless the user allows
# "local network access"; Firefox, Safari and older Chromium do not.  These tests turn
# that check off, so what stops the page is the app's gate (and the test shows it).
NO_LNA = "--disable-features=LocalNetworkAccessChecks,BlockInsecurePrivateNetworkRequests"


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = launch(p, NO_LNA)
        yield b
        b.close()


@pytest.mark.parametrize("evil", ["http://evil.example/", "http://localhost:{port}/"])
def test_another_sites_page_cannot_open_the_apps_websocket(browser, evil):
    """A page of another site, or of another local server: its handshake gets 403."""
    a = App(port=free_port(), fps=30, verbose=False, panels=False).start()
    evil = evil.format(port=free_port())
    context = browser.new_context()
    try:
        page = context.new_page()
        page.route(evil, lambda route: route.fulfill(
            status=200, content_type="text/html", body="<html><body>evil</body></html>"))
        page.goto(evil)
        outcome = page.evaluate("""([url, proto]) => new Promise(done => {
            const ws = new WebSocket(url, [proto]);
            ws.onopen = () => { ws.close(); done("open"); };
            ws.onerror = () => done("error");
            setTimeout(() => done("timeout"), 20000);
        })""", [f"ws://127.0.0.1:{a.port}/", f"viser-v{viser.__version__}"])
        assert outcome == "error"
        assert a.policy.refused_requests == 1 and not a.server.get_clients()
    finally:
        context.close()
        a.stop()


def test_beyond_localhost_the_printed_url_opens_the_app_and_the_bare_one_does_not(browser):
    a = App(host="0.0.0.0", port=free_port(), fps=30, verbose=False, panels=False).start()
    context = browser.new_context()
    context.set_default_timeout(TIMEOUT_MS)
    try:
        page = context.new_page()
        bare = a.url.split("?")[0]
        r = page.goto(bare)
        assert r is not None and r.status == 403 and "token" in page.content()
        assert not a.server.get_clients()
        page.goto(a.url, wait_until="domcontentloaded")
        page.wait_for_selector("canvas")
        wait_for(lambda: a.server.get_clients(), timeout=90)
        n = a.frames
        wait_for(lambda: a.frames > n + 10, timeout=60)  # it watches: the walk runs
    finally:
        context.close()
        a.stop()
