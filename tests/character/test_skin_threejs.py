"""three.js in Chromium plays the skinned glTF: GLTFLoader finds one SkinnedMesh with the
rig's bones, AnimationMixer plays it, and at three times the bones' world positions are
the clip's joints within 1 mm and skinned vertices are ``character.skin``'s within 1 mm.

A small page (tests/gltf/skinned.html, npm ``three`` from tests/gltf/node_modules) is
served on 127.0.0.1; Debian's Chromium runs it headless (software WebGL) through
playwright.  The rendered frame is saved as an artifact (``WALK3LP_ARTIFACTS``, default
``test-artifacts/``).
"""

from __future__ import annotations

import functools
import http.server
import os
import threading
from pathlib import Path

import numpy as np
import pytest

from character import record
from character.export_frames import GLTF_AXES
from character.rig import BONES, JOINT_AT, bone_poses
from character.skin import body_skin, skin_vertices
from tests.browser import CHROMIUM, available, launch, sync_playwright
from tests.character.helpers import human_walker

ROOT = Path(__file__).resolve().parents[2]
PAGE_DIR = ROOT / "tests" / "gltf"
ARTIFACTS = Path(os.environ.get("WALK3LP_ARTIFACTS", ROOT / "test-artifacts"))
pytestmark = pytest.mark.browser

_missing = []
if not available():
    _missing.append(f"Chromium at {CHROMIUM} and playwright")
if not (PAGE_DIR / "node_modules" / "three" / "build" / "three.module.js").exists():
    _missing.append("npm three (cd tests/gltf && npm install)")
if _missing:
    if os.environ.get("CI"):
        raise RuntimeError("the three.js test needs " + " and ".join(_missing) + " in CI")
    pytestmark = [pytest.mark.browser, pytest.mark.skip(reason="missing " + ", ".join(_missing))]


class _Handler(http.server.SimpleHTTPRequestHandler):
    glb = b""

    def do_GET(self) -> None:
        if self.path.split("?")[0] == "/clip.glb":
            self.send_response(200)
            self.send_header("Content-Type", "model/gltf-binary")
            self.send_header("Content-Length", str(len(self.glb)))
            self.end_headers()
            self.wfile.write(self.glb)
            return
        super().do_GET()

    def log_message(self, *args: object) -> None:
        pass


@pytest.fixture(scope="module")
def clip():
    return record(human_walker(), 2.0, 30)


@pytest.fixture(scope="module")
def served(clip):
    handler = type("H", (_Handler,), {"glb": clip.to_glb()})
    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(handler, directory=str(PAGE_DIR)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()
    server.server_close()


def test_threejs_plays_the_skinned_walk(clip, served):
    skin = body_skin(clip.body)
    frames = [len(clip) // 4, len(clip) // 2, 3 * len(clip) // 4]
    times = [float(np.float32(clip.times[k])) for k in frames]  # exact keyframes
    vertices = np.linspace(0, len(skin.mesh.vertices) - 1, 300).astype(int)
    with sync_playwright() as p:
        browser = launch(p)
        try:
            page = browser.new_page(viewport={"width": 640, "height": 720})
            page.set_default_timeout(120_000)
            errors: list[str] = []
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(f"{served}/skinned.html")
            page.wait_for_function("window.ready === true")
            out = page.evaluate("([t, v]) => window.sample('clip.glb', t, v)",
                                [times, vertices.tolist()])
            ARTIFACTS.mkdir(parents=True, exist_ok=True)
            shot = page.locator("canvas").screenshot(path=str(ARTIFACTS / "skinned_threejs.png"))
        finally:
            browser.close()
    assert not errors, errors
    assert out["skinnedMeshes"] == 1 and out["bones"] == list(BONES)
    assert out["tracks"] == len(BONES) + 1
    assert out["duration"] == pytest.approx(clip.times[-1], abs=1e-5)
    for k, sample in zip(frames, out["samples"], strict=True):
        for b, joint in JOINT_AT.items():
            got = np.array(sample["bones"][b])
            expect = GLTF_AXES @ clip.joint_positions[joint][k]
            assert np.linalg.norm(got - expect) < 1e-3, (b, k, got, expect)
        P, Q = bone_poses(skin.rest, {s: v[k] for s, v in clip.segment_positions.items()},
                          {s: v[k] for s, v in clip.segment_rotations.items()})
        ours = skin_vertices(skin, P, Q)[vertices] @ GLTF_AXES.T
        assert np.linalg.norm(np.array(sample["verts"]) - ours, axis=1).max() < 1e-3
    _check_picture(shot)


def _check_picture(png: bytes) -> None:
    """The frame shows a figure: many pixels differ from the background colour."""
    import io

    from matplotlib import image

    img = image.imread(io.BytesIO(png), format="png")[..., :3]
    background = np.array([0xdf, 0xe6, 0xee]) / 255.0
    figure = np.abs(img - background).max(axis=-1) > 0.08
    assert 0.02 < figure.mean() < 0.6, figure.mean()
