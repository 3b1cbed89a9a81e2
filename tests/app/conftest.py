"""Shared fixtures of the app tests."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import viser

from tests.app.helpers import free_port


@pytest.fixture(scope="module")
def server() -> Iterator[viser.ViserServer]:
    """A real viser server on a free localhost port, no browser (one per test module)."""
    srv = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    yield srv
    srv.stop()
