"""Old home of the pytest plugin, kept so ``-p shadertoy_cli.pytest_plugin`` still works.

The plugin lives in :mod:`shadertoy_cli.golden.pytest_plugin`; the installed entry point names it
there directly.
"""

from shadertoy_cli.golden.pytest_plugin import GoldenFixture, golden, pytest_addoption

__all__ = ["GoldenFixture", "golden", "pytest_addoption"]
