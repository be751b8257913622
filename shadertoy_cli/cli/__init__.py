"""The command line: parses options, calls the core, turns its errors into one clear line.

Nothing here renders, assembles or compares by itself: each command module is a thin layer
over the core package it names (``render``, ``lint``, ``golden``, ``site``, ``chapters``,
``preview`` for the preview and watch commands). A command's module is imported only when
that command runs (or for ``--help``), so ``shadertoy render`` does not pay for lint's,
golden's or the preview server's imports.
"""

from __future__ import annotations

import atexit
import importlib
import os
import sys
import threading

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
    # No command calls BLAS, yet OpenBLAS starts a thread per core when numpy is imported:
    # measured on the 2-core machine, numpy's import took 0.14 s of CPU and wall with them,
    # 0.09 s with one (docs/bench.md, start-up). Set before anything imports numpy; a value
    # the user gave is kept.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from shadertoy_cli.cli.base import quiet_stdout, stdout_failed
    from shadertoy_cli.cli.signals import exit_on_signals

    try:
        with exit_on_signals():
            try:
                cli(prog_name="shadertoy")
            except OSError as e:
                if not stdout_failed(e):
                    raise
                quiet_stdout()
                click.echo(f"error: cannot write to standard output: {e.strerror or e}",
                           err=True)
                sys.exit(1)
    except SystemExit as e:
        if e.code is None or isinstance(e.code, int):
            _exit_now(e.code or 0)
        raise


def _exit_now(status: int) -> None:
    """End the process with ``status`` as ``sys.exit`` would, less the interpreter's teardown
    (freeing every module and object, ~30 ms of a one-frame render's 0.3 s, measured): the
    exit handlers run (the GL worker is stopped, temporary folders removed) and the standard
    streams are flushed first. Where Python's own exit would do more (a thread still running
    is joined, a stream that cannot be flushed is reported), this returns and it does."""
    main = threading.main_thread()
    if any(t is not main and not t.daemon and t.is_alive() for t in threading.enumerate()):
        return
    if not _flushed():
        return
    atexit._run_exitfuncs()
    if _flushed():  # what the exit handlers printed, too
        os._exit(status)


def _flushed() -> bool:
    """Flush the standard streams; False where one cannot be (Python's own exit reports it)."""
    for stream in (sys.stdout, sys.stderr):
        try:
            if stream is not None:
                stream.flush()
        except (OSError, ValueError):
            return False
    return True
