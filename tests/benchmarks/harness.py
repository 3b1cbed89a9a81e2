"""Timing harness shared by the benchmark modules (median over repeats, same-run baselines)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Harness", "Result", "machine_baseline", "median_time"]


def median_time(fn: Callable[[], object], *, repeat: int = 200, warmup: int = 5,
                inner: int = 1) -> float:
    """Median wall time of one call of ``fn`` [s] over ``repeat`` samples of ``inner`` calls."""
    for _ in range(warmup):
        fn()
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        samples.append((time.perf_counter() - t0) / inner)
    return statistics.median(samples)


_rng = np.random.default_rng(0)
_a = _rng.standard_normal((64, 64))


def machine_baseline() -> float:
    """Median time of a fixed NumPy workload (64x64 matmul + solve) [s], the same-run yardstick."""
    return median_time(lambda: np.linalg.solve(_a @ _a.T + 64 * np.eye(64), _a[:, 0]),
                       repeat=300, inner=5)


@dataclass
class Result:
    name: str
    seconds: float
    target: float | None = None
    baseline_name: str = "machine"
    baseline_seconds: float = float("nan")
    note: str = ""

    @property
    def ratio(self) -> float:
        """Time over the baseline time (below 1: faster than the baseline)."""
        return self.seconds / self.baseline_seconds

    def line(self) -> str:
        target = "" if self.target is None else f"  target<={_fmt(self.target)}"
        ok = "" if self.target is None else ("  OK" if self.seconds <= self.target else "  MISS")
        return (f"{self.name:<52} {_fmt(self.seconds):>10}  = {self.ratio:9.3g} x "
                f"{self.baseline_name} ({_fmt(self.baseline_seconds)}){target}{ok}  {self.note}")


def _fmt(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} us"
    if seconds < 1:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.2f} s"


@dataclass
class Harness:
    machine: float = field(default_factory=machine_baseline)
    results: list[Result] = field(default_factory=list)

    def record(self, name: str, seconds: float, *, target: float | None = None,
               baseline_name: str = "machine", baseline_seconds: float | None = None,
               note: str = "") -> Result:
        r = Result(name, seconds, target, baseline_name,
                   self.machine if baseline_seconds is None else baseline_seconds, note)
        self.results.append(r)
        print(r.line(), flush=True)
        return r
