"""Helpers of the app tests: free ports, waiting, a running App."""

from __future__ import annotations

import socket
import time
from collections.abc import Callable


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(cond: Callable[[], object], timeout: float = 20.0, step: float = 0.05):
    """Poll ``cond`` until it is truthy (returned) or ``timeout`` [s] passes (AssertionError)."""
    t_end = time.monotonic() + timeout
    while True:
        v = cond()
        if v:
            return v
        if time.monotonic() > t_end:
            raise AssertionError(f"condition not met within {timeout} s")
        time.sleep(step)
