"""``shadertoy preview`` and ``shadertoy watch``: thin wrappers over :mod:`shadertoy_cli.preview`."""

from __future__ import annotations

import sys
from typing import Any

import click

from shadertoy_cli import errors
from shadertoy_cli.cli.base import CONTEXT_SETTINGS
from shadertoy_cli.cli.render import render


@click.command("preview", context_settings=CONTEXT_SETTINGS)
@click.argument("shader", metavar="SHADER|DIR|CHAPTER")
@click.option("--port", type=click.IntRange(0, 65535), default=8000, show_default=True,
              help="TCP port (0: any free one).")
@click.option("--host", default="127.0.0.1", show_default=True,
              help="Address to listen on. Anything but 127.0.0.1/localhost exposes the "
                   "shader's folder to whoever can reach it.")
@click.option("--open", "open_browser", is_flag=True, help="Open the page in a browser.")
@click.option("--golden", is_flag=True,
              help="Offer the shader's golden frames: the page jumps to one and shows its "
                   "stored reference beside the live frame and the headless render.")
@click.option("--no-lint", is_flag=True, help="Do not lint on each change.")
def preview(shader: str, port: int, host: str, open_browser: bool, golden: bool,
            no_lint: bool) -> None:
    """Serve a live page that runs SHADER in the browser's WebGL2, reloaded on every save.

    The page draws every pass with the site's wrapper, uniforms and buffers (the renderer's
    own source assembly, served by this process), with live mouse and keyboard. Lint's
    errors and the browser's own compile log show over the last good frame at their
    file:line:col; "what CI sees" shows the headless render of the same frame and the
    difference. Ctrl-C stops it."""
    from shadertoy_cli.preview.files import resolve_target
    from shadertoy_cli.preview.server import LOCAL_HOSTS, PreviewServer

    target = resolve_target(shader)
    server = PreviewServer(target, host=host, port=port, golden=golden, lint=not no_lint,
                           log=lambda text: click.echo(text, err=True))
    if host not in LOCAL_HOSTS:
        click.echo(f"warning: listening on {host}: anyone who can reach this machine on port "
                   f"{server.port} can read {target.folder} and save snapshots into it",
                   err=True)
    click.echo(f"previewing {target.folder} at {server.url} (Ctrl-C to stop)", err=True)
    if open_browser:
        import threading
        import webbrowser

        threading.Timer(0.5, webbrowser.open, [server.url]).start()
    try:
        server.serve()
    except KeyboardInterrupt:  # uvicorn shuts down gracefully, then re-raises the signal
        pass
    click.echo("stopped", err=True)


def _debounce(ctx: Any, param: Any, value: int) -> int:
    if value < 0:
        raise click.BadParameter(f"must be >= 0, got {value}")
    return value


@click.pass_context
def _watch(ctx: click.Context, debounce: int, **render_options: Any) -> None:
    """Lint, then render SHADER to OUT on every save of its files (gcc-form errors).

    Takes every option of `shadertoy render`. Saves in a burst are one change
    (--debounce). The output is replaced atomically, so a viewer never sees half a file;
    on a lint or compile error it is left as it was. Ctrl-C stops it."""
    from shadertoy_cli.preview import watcher
    from shadertoy_cli.preview.files import resolve_target

    target = resolve_target(render_options["shader"])

    def cycle() -> None:
        diags, n_errors = watcher.lint(target.spec)
        for d in diags:
            click.echo(d.format())
        if n_errors:
            click.echo(f"lint: {n_errors} error{'s' * (n_errors != 1)}; {render_options['output']}"
                       " not rendered", err=True)
            return
        try:
            ctx.invoke(render, **render_options)
        except (errors.UsageError, click.UsageError):
            raise
        except errors.ShadertoyError as e:
            click.echo(str(e))
            click.echo(f"{render_options['output']} not rendered", err=True)

    cycle()
    click.echo(f"watching {target.file or target.folder} (Ctrl-C to stop)", err=True)
    try:
        for changed in watcher.changes(target, debounce_ms=debounce):
            click.echo(f"changed: {', '.join(changed)}", err=True)
            cycle()
    except KeyboardInterrupt:
        pass
    click.echo("stopped", err=True)
    sys.stdout.flush()


watch = click.Command(
    "watch", callback=_watch, help=_watch.__doc__, context_settings=CONTEXT_SETTINGS,
    short_help="Lint, then render SHADER to OUT on every save of its files.",
    params=[*render.params,
            click.Option(["--debounce"], type=int, default=200, show_default=True,
                         callback=_debounce, metavar="MS",
                         help="Milliseconds of quiet after a save before acting on it.")])
