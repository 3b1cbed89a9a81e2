"""Benchmarks: ``python -m tests.benchmarks`` runs every ``bench_*.py`` module here.

Each module defines ``benchmarks(h: Harness) -> None`` and records results with
``h.record(...)``.  Every time is reported next to a baseline measured in the same
run (a fixed NumPy workload, or the numerical method the closed form replaces), so
the numbers are comparable across machines as ratios.  Nothing here is asserted in
the normal test run.
"""
