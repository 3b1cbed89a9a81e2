"""Run all benchmarks: ``python -m tests.benchmarks [substring ...]``."""

from __future__ import annotations

import importlib
import pkgutil
import sys
from pathlib import Path

from tests.benchmarks.harness import Harness


def main(argv: list[str]) -> int:
    here = Path(__file__).parent
    names = sorted(m.name for m in pkgutil.iter_modules([str(here)]) if m.name.startswith("bench_"))
    if argv:
        names = [n for n in names if any(a in n for a in argv)]
    h = Harness()
    print(f"machine baseline (64x64 NumPy solve): {h.machine * 1e6:.1f} us")
    for name in names:
        print(f"\n== {name}")
        importlib.import_module(f"tests.benchmarks.{name}").benchmarks(h)
    missed = [r for r in h.results if r.target is not None and r.seconds > r.target]
    print(f"\n{len(h.results)} benchmarks, {len(missed)} above target")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
