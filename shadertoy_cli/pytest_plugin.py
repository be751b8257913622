"""pytest plugin (entry point ``pytest11``): golden-frame fixtures for shader projects."""

from __future__ import annotations


def pytest_addoption(parser):  # type: ignore[no-untyped-def]
    group = parser.getgroup("shadertoy")
    group.addoption("--update-goldens", action="store_true", default=False,
                    help="Write golden reference frames instead of comparing with them.")
