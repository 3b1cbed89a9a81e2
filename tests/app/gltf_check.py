"""Check a .glb with the Khronos glTF validator (tests/gltf, node) when it is installed."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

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
