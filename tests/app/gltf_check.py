"""Check a .glb with the Khronos glTF validator (tests/gltf, node) when it is installed, and
read its animation back (pygltflib, independent of the exporter)."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pygltflib as gl
import pytest

VALIDATOR = Path(__file__).resolve().parents[1] / "gltf" / "validate.js"


def validate_glb(path: Path) -> dict:
    """The validator's report; skips (with the reason) when node or the validator is missing."""
    data = path.read_bytes()
    assert data[:4] == b"glTF", "not a glTF binary"
    node = shutil.which("node")
    if node is None or not (VALIDATOR.parent / "node_modules" / "gltf-validator").exists():
        pytest.skip("glTF validator not installed (node + tests/gltf: npm install)")
    out = subprocess.run([node, str(VALIDATOR), str(path)], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["issues"]["numErrors"] == 0, report["issues"]["messages"][:5]
    return report


def animation_channels(glb: bytes, node: str) -> dict[str, np.ndarray]:
    """The animation channels of ``node`` in a glb, by target path (``translation``,
    ``rotation``): float rows (tightly packed float views, as the writer makes)."""
    g = gl.GLTF2.load_from_bytes(glb)
    names = [n.name for n in g.nodes]
    (anim,) = g.animations
    out = {}
    for ch in anim.channels:
        if names[ch.target.node] != node:
            continue
        a = g.accessors[anim.samplers[ch.sampler].output]
        v = g.bufferViews[a.bufferView]
        n = {"VEC3": 3, "VEC4": 4}[a.type]
        raw = g.binary_blob()[v.byteOffset + (a.byteOffset or 0):][: a.count * n * 4]
        out[ch.target.path] = np.frombuffer(raw, np.float32).reshape(a.count, n).astype(float)
    return out
