"""The README's quick start and library examples stay true."""

from __future__ import annotations

import importlib
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def _commands() -> list[str]:
    return re.findall(r"^    \$ (.+)$", README, flags=re.M)


def test_quick_start_has_the_two_commands() -> None:
    cmds = _commands()
    run = [c for c in cmds if c.startswith('pip install -e ".[app]"')]
    test = [c for c in cmds if c.startswith('pip install -e ".[test]"')]
    assert run == ['pip install -e ".[app]" && walk3lp']
    assert test == ['pip install -e ".[test]" && python -m pytest']


def test_the_extras_and_the_entry_point_exist() -> None:
    project = PYPROJECT["project"]
    assert {"app", "test"} <= set(project["optional-dependencies"])
    module, func = project["scripts"]["walk3lp"].split(":")
    assert callable(getattr(importlib.import_module(module), func))


def test_ci_runs_the_readme_test_command() -> None:
    script = (ROOT / ".ci" / "run").read_text()
    pattern = re.search(r"sed -n '(.+?)' README.md", script).group(1)
    out = subprocess.run(["sed", "-n", pattern, str(ROOT / "README.md")], capture_output=True,
                         text=True, check=True).stdout.splitlines()
    assert out and out[0] == 'pip install -e ".[test]" && python -m pytest'


def test_the_library_examples_run() -> None:
    blocks = re.findall(r"```python\n(.*?)```", README, flags=re.S)
    assert blocks
    for code in blocks:
        result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                cwd=ROOT, timeout=300)
        assert result.returncode == 0, result.stderr[-2000:]
