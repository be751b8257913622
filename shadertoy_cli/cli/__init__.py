"""The command line: parses options, calls the core, turns its errors into one clear line.

Nothing here renders, assembles or compares by itself: each command module is a thin layer
over the core package it names (``render``, ``lint``, ``golden``, ``site``, ``chapters``).
"""

from __future__ import annotations

import signal

import click

from shadertoy_cli import __version__
from shadertoy_cli.cli.base import CONTEXT_SETTINGS, Group
from shadertoy_cli.cli.chapters import chapters
from shadertoy_cli.cli.golden import golden_group
from shadertoy_cli.cli.lint import lint_command
from shadertoy_cli.cli.render import info, render
from shadertoy_cli.cli.site import export_cmd, import_cmd


@click.group(cls=Group, context_settings=CONTEXT_SETTINGS)
@click.version_option(__version__, prog_name="shadertoy")
def cli() -> None:
    """Render, validate and golden-check Shadertoy shaders headless, as shadertoy.com runs them."""


for _command in (render, lint_command, golden_group, import_cmd, export_cmd, chapters, info):
    cli.add_command(_command)


def _terminated(signum: int, frame: object) -> None:
    # unwind like Ctrl-C does, so half-written outputs are removed and the GL worker is stopped
    raise SystemExit(128 + signum)


def main() -> None:
    signal.signal(signal.SIGTERM, _terminated)
    cli(prog_name="shadertoy")
