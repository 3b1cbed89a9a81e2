"""Headless server tests: a real viser server on a free port, GUI values set from Python."""

from __future__ import annotations

import math
import urllib.request

import numpy as np
import pytest

from app.server import App
from tests.app.helpers import free_port, wait_for


@pytest.fixture(scope="module")
def app():
    a = App(port=free_port(), verbose=False).start()
    yield a
    a.stop()


def test_serves_the_viser_client(app):
    with urllib.request.urlopen(app.url, timeout=10) as r:
        html = r.read().decode("utf-8", "replace")
    assert r.status == 200 and "<html" in html.lower()
    assert app.url.startswith("http://127.0.0.1:")


def test_loop_runs_at_display_rate(app):
    n0 = app.frames
    wait_for(lambda: app.frames > n0 + 60, timeout=10)
    assert not app.errors, app.errors[-1]
    stamps = list(app.frame_stamps)[-60:]
    fps = (len(stamps) - 1) / (stamps[-1] - stamps[0])
    assert fps > 40


def test_has_the_tabs_and_folders(app):
    from app.gui import FOLDERS

    assert set(app.gui.folders) == set(FOLDERS)
    assert app.tab_walk is not None and app.tab_vlip is not None
    assert app.tab_analysis is not None


def test_speed_slider_changes_the_walk(app):
    app.gui.inputs["speed"].value = 1.3
    wait_for(lambda: app.loop.walker.parameters.speed == pytest.approx(1.3), timeout=15)
    wait_for(lambda: abs(app.last_frame.readouts.speed - 1.3) < 0.07, timeout=15)
    app.gui.inputs["speed"].value = 1.0
    wait_for(lambda: app.loop.walker.parameters.speed == pytest.approx(1.0), timeout=15)


def test_slope_slider_tilts_the_walk_and_ground(app):
    app.gui.inputs["slope"].value = 6.0
    wait_for(lambda: app.loop.walker.parameters.slope == pytest.approx(math.radians(6)),
             timeout=20)
    wait_for(lambda: app.scene._slope == pytest.approx(math.radians(6)), timeout=5)
    q = app.scene.ground.wxyz
    assert q[2] == pytest.approx(math.sin(-math.radians(3)), abs=1e-6)
    app.gui.inputs["slope"].value = 0.0
    wait_for(lambda: app.loop.walker.parameters.slope == 0.0, timeout=20)


def test_push_button_pushes_and_draws_the_arrow(app):
    n = app.loop.pushes_started
    app.gui.gui_push_magnitude.value = 5.0
    app.gui.gui_push_timing.value = 0.0
    app.gui.gui_push_duration.value = 0.3
    app.gui.push_buttons["right"].value = True  # a click
    wait_for(lambda: app.loop.pushes_started == n + 1, timeout=5)
    wait_for(lambda: np.any(app.last_frame.push != 0.0), timeout=5)
    f = app.last_frame.push
    assert f[1] < 0 and f[0] == 0.0
    wait_for(lambda: app.scene.push_arrow.visible, timeout=2)


def test_infeasible_value_notifies_and_clamps(app):
    n = len(app.notification_log)
    app.gui.inputs["speed"].value = 2.0
    wait_for(lambda: len(app.notification_log) > n, timeout=5)
    _title, body, kind = app.notification_log[-1]
    assert kind == "warning" and "speed" in body
    wait_for(lambda: app.gui.inputs["speed"].value < 2.0, timeout=5)
    assert app.gui.inputs["speed"].value == app.loop.settings.speed
    assert not app.errors
    app.gui.inputs["speed"].value = 1.0


def test_preset_disables_size_sliders(app):
    app.gui.inputs["preset"].value = "ijrr_adult"
    wait_for(lambda: app.gui.inputs["mass"].disabled, timeout=5)
    assert app.loop.settings.preset == "ijrr_adult"
    app.gui.inputs["preset"].value = "human"
    wait_for(lambda: not app.gui.inputs["mass"].disabled, timeout=5)


def test_crowd_toggle(app):
    app.gui.gui_crowd_count.value = 12
    app.gui.gui_crowd.value = True
    wait_for(lambda: app.crowd is not None and app.crowd.n == 12, timeout=10)
    n0 = app.frames
    wait_for(lambda: app.frames > n0 + 10, timeout=5)
    pos = np.asarray(app.crowd.handle.batched_positions)
    assert pos.shape == (12 * 9, 3) and np.all(np.isfinite(pos))
    app.gui.gui_crowd.value = False
    wait_for(lambda: app.crowd is None, timeout=5)
    assert not app.errors


def test_html_export_is_a_standalone_page(app):
    data = app.export("html", 1.0, 20, "replay", None)
    assert data is not None, app.errors
    html = data.decode("utf-8")
    assert "__VISER_EMBED_DATA__" in html
    assert app.exports[-1][:2] == ("html", "replay.html")


def test_readouts_are_finite(app):
    v = app.last_frame.readouts.as_dict()
    for k, x in v.items():
        if isinstance(x, float):
            assert math.isfinite(x), k
    assert "Speed" in app.gui.gui_readouts.content


def test_stops_cleanly():
    a = App(port=free_port(), verbose=False).start()
    wait_for(lambda: a.frames > 5, timeout=10)
    thread = a._thread
    a.stop()
    assert not thread.is_alive()
    assert not a.errors


def test_skeleton_is_built_from_character_meshes(app):
    import character
    from app import skeleton

    if not (skeleton.HAVE_CHARACTER and hasattr(character, "segment_meshes")):
        pytest.skip("character.segment_meshes not available")
    assert app.scene.segment_names == sorted(character.SEGMENTS)
    pose = app.scene.last_pose
    for name in character.SEGMENTS:
        pos, wxyz = pose.segments[name]
        assert np.all(np.isfinite(pos)) and abs(np.linalg.norm(wxyz) - 1) < 1e-6


def test_height_change_rebuilds_the_body(app):
    app.gui.inputs["height"].value = 1.5
    wait_for(lambda: app.loop.walker.parameters.body.height == pytest.approx(1.5), timeout=30)
    wait_for(lambda: app.scene._body is not None
             and app.scene._body.height == pytest.approx(1.5), timeout=10)
    assert app.gui.inputs["step_frequency"].max == pytest.approx(3 * (1.7 / 1.5) ** 0.5,
                                                                 abs=0.01)
    app.gui.inputs["height"].value = 1.7
    wait_for(lambda: app.loop.walker.parameters.body.height == pytest.approx(1.7), timeout=30)
    assert not app.errors


def test_glb_export(app, tmp_path):
    import character
    from tests.app.gltf_check import validate_glb

    if not callable(getattr(character, "record", None)):
        pytest.skip("character.record not available")
    data = app.export("glb", 1.0, 30, "clip", None)
    assert data is not None, app.notification_log[-1:]
    assert data[:4] == b"glTF"
    path = tmp_path / "clip.glb"
    path.write_bytes(data)
    validate_glb(path)
    assert app.exports[-1][:2] == ("glb", "clip.glb")
    assert not app.gui.gui_progress.visible


def test_side_panels_are_wired(app):
    assert set(app.panels) == {"vlip", "analysis"}


def test_every_client_gets_the_same_walk(app):
    """Two websocket clients (viser's protocol) both receive the scene stream."""
    import asyncio

    import viser
    import websockets

    async def listen(counts: list, i: int, seconds: float) -> None:
        async with websockets.connect(f"ws://127.0.0.1:{app.port}", max_size=None,
                                      subprotocols=[f"viser-v{viser.__version__}"]) as ws:
            t_end = asyncio.get_running_loop().time() + seconds
            while asyncio.get_running_loop().time() < t_end:
                try:
                    msg = await asyncio.wait_for(ws.recv(), timeout=0.5)
                    counts[i] += len(msg)
                except asyncio.TimeoutError:
                    pass

    async def main() -> list:
        counts = [0, 0]
        await asyncio.gather(listen(counts, 0, 3.0), listen(counts, 1, 3.0))
        return counts

    counts = asyncio.run(main())
    assert min(counts) > 10_000  # initial scene (meshes) plus a stream of frames
    assert not app.errors
