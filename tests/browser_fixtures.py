"""What the real-browser tests share: one headless Chromium per session (the system's, driven
by Playwright), preview servers that are always stopped, and pixel readback from the page."""

from __future__ import annotations

import base64
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from shadertoy_cli.lint.browser import Chromium
from shadertoy_cli.preview.files import resolve_target
from shadertoy_cli.preview.server import PreviewServer


@pytest.fixture(scope="session")
def chromium() -> Iterator[Chromium]:
    """The session's browser (scripts/ensure-system-deps --browser installs it; never skipped)."""
    with Chromium() as browser:
        yield browser


@contextmanager
def serving(spec: str | Path, **kw: Any) -> Iterator[PreviewServer]:
    server = PreviewServer(resolve_target(str(spec)), port=0, **kw).start()
    try:
        yield server
    finally:
        server.stop()


@contextmanager
def page_of(chromium: Chromium, server: PreviewServer, query: str = "paused=1&size=64x36",
            ) -> Iterator[Any]:
    page = chromium.new_page(1100, 700)
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    try:
        page.goto(f"{server.url}?{query}")
        page.wait_for_function("() => window.stPreview && stPreview.state().ready",
                               timeout=30_000)
        yield page
        assert errors == [], errors
    finally:
        page.close()


def pixels(page: Any) -> np.ndarray:
    """The page's canvas as (h, w, 4) uint8, row 0 at the top."""
    st = page.evaluate("stPreview.state()")
    data = base64.b64decode(page.evaluate("stPreview.pixels()"))
    return np.frombuffer(data, np.uint8).reshape(st["height"], st["width"], 4).copy()


def poll(check: Callable[[], Any], timeout: float = 5.0, every: float = 0.02) -> Any:
    """``check()``'s first truthy value within ``timeout`` seconds (else the test fails)."""
    deadline = time.monotonic() + timeout
    while True:
        value = check()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"not within {timeout} s: {check}")
        time.sleep(every)
