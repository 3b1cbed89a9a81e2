"""Debian's Chromium driven by playwright, for the real-browser tests of the app and of
the character: where it is, the marks that skip the tests (outside CI, with the reason)
or fail them (in CI) when it or playwright is missing, the launch of software WebGL, and
the GUI's number boxes."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

CHROMIUM = os.environ.get("WALK3LP_CHROMIUM", "/usr/bin/chromium")
TIMEOUT_MS = 90_000  # software WebGL is slow
SOFTWARE_GL = ("--no-sandbox", "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
               "--ignore-gpu-blocklist")

try:
    from playwright.sync_api import sync_playwright
except ImportError:  # pragma: no cover
    sync_playwright = None

__all__ = ["CHROMIUM", "SOFTWARE_GL", "TIMEOUT_MS", "available", "browser_marks", "launch",
           "row_input", "sync_playwright"]


def available() -> bool:
    """Whether playwright and the Chromium binary are there."""
    return sync_playwright is not None and (Path(CHROMIUM).exists() or
                                            bool(shutil.which(CHROMIUM)))


def browser_marks() -> list:
    """A browser test module's ``pytestmark``: ``browser``, and a skip with the reason when
    Chromium or playwright is missing; in CI a missing browser is an error instead."""
    if available():
        return [pytest.mark.browser]
    if os.environ.get("CI"):
        raise RuntimeError(f"browser tests need playwright and Chromium at {CHROMIUM} in CI")
    return [pytest.mark.browser, pytest.mark.skip(
        reason=f"no Chromium at {CHROMIUM} or no playwright (install Debian's chromium)")]


def launch(p, *args: str):
    """Headless Chromium with software WebGL (and ``args``) from playwright ``p``."""
    return p.chromium.launch(executable_path=CHROMIUM, headless=True,
                             args=[*SOFTWARE_GL, *args])


def row_input(page, label: str):
    """The number box of the GUI input (slider or field) labelled ``label``."""
    lab = page.locator("label", has_text=label).first
    row = lab.locator("xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]")
    return row.locator("input").last
