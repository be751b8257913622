"""The command line: parses options, calls the core, turns its errors into one clear line.

Nothing here renders, assembles or compares by itself: each command module is a thin layer
over the core package it names (``render``, ``lint``, ``golden``, ``site``, ``chapters``,
``preview`` for the preview and watch commands). A command's module is imported only when
that command runs (or for ``--help``), so ``shadertoy render`` does not pay for lint's,
golden's or the preview server's imports.
"""

from __future__ import annotations

import importlib

import click

from shadertoy_cli import __version__
from shadertoy_cli.cli.base import CONTEXT_SETTINGS, Group

#: command name -> "module:attribute" of its click command
COMMANDS = {
    "render": "shadertoy_cli.cli.render:render",
    "lint": "shadertoy_cli.cli.lint:lint_command",
    "golden": "shadertoy_cli.cli.golden:golden_group",
    "import": "shadertoy_cli.cli.site:import_cmd",
    "export": "shadertoy_cli.cli.site:export_cmd",
    "chapters": "shadertoy_cli.cli.chapters:chapters",
    "info": "shadertoy_cli.cli.render:info",
    "preview": "shadertoy_cli.cli.preview:preview",
    "watch": "shadertoy_cli.cli.preview:watch",
}


class LazyGroup(Group):
    """A group whose commands are imported on first use."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(COMMANDS)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        target = COMMANDS.get(cmd_name)
        if target is None:
            return None
        module, attr = target.split(":")
        command: click.Command = getattr(importlib.import_module(module), attr)
        return command


@click.group(cls=LazyGroup, context_settings=CONTEXT_SETTINGS)
@click.version_option(__version__, prog_name="shadertoy")
def cli() -> None:
    """Render, validate and golden-check Shadertoy shaders headless, as shadertoy.com runs them."""


def main() -> None:
    import sys

    from shadertoy_cli.cli.base import quiet_stdout, stdout_failed
    from shadertoy_cli.cli.signals import exit_on_signals

    with exit_on_signals():
        try:
            cli(prog_name="shadertoy")
        except OSError as e:
            if not stdout_failed(e):
                raise
            quiet_stdout()
            click.echo(f"error: cannot write to standard output: {e.strerror or e}", err=True)
            sys.exit(1)
