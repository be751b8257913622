"""The command line: parses options, calls the core, turns its errors into one clear line.

Nothing here renders, assembles or compares by itself; see the modules it imports.
"""

from __future__ import annotations

import datetime as dt
import sys
from typing import Any, Callable

import click

from shadertoy_cli import __version__, errors
from shadertoy_cli.frame import DEFAULT_DATE

CONTEXT_SETTINGS = {"help_option_names": ["-h", "--help"], "max_content_width": 100}


class Group(click.Group):
    """Turns the core's exceptions into ``message`` on stderr and the class's exit code."""

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except errors.UsageError as e:
            click.echo(f"Error: {e}", err=True)
            ctx.exit(e.exit_code)
        except errors.ShadertoyError as e:
            click.echo(str(e), err=True)
            ctx.exit(e.exit_code)
        except KeyboardInterrupt:
            click.echo("interrupted", err=True)
            ctx.exit(130)


# --- option types ---------------------------------------------------------------------------

class SizeType(click.ParamType):
    name = "WxH"

    def convert(self, value: Any, param: Any, ctx: Any) -> tuple[int, int]:
        if isinstance(value, tuple):
            return value
        try:
            w, h = (int(x) for x in str(value).lower().split("x"))
        except ValueError:
            self.fail(f"{value!r} is not a size like 640x360", param, ctx)
        if not (1 <= w <= 16384 and 1 <= h <= 16384):
            self.fail(f"size {w}x{h} is out of range (1..16384 each side)", param, ctx)
        return w, h


class MouseType(click.ParamType):
    name = "X,Y[,CX,CY]"

    def convert(self, value: Any, param: Any, ctx: Any) -> tuple[float, float, float, float]:
        if isinstance(value, tuple):
            return value
        try:
            parts = [float(x) for x in str(value).split(",")]
        except ValueError:
            self.fail(f"{value!r} is not X,Y or X,Y,CX,CY", param, ctx)
        if len(parts) == 2:
            # button held at X,Y after a click there on an earlier frame (the site's signs)
            x, y = parts
            return (x, y, x, -y)
        if len(parts) == 4:
            return tuple(parts)  # type: ignore[return-value]
        self.fail(f"{value!r} is not X,Y or X,Y,CX,CY", param, ctx)


class DateType(click.ParamType):
    name = "YYYY-MM-DDTHH:MM:SS"

    def convert(self, value: Any, param: Any, ctx: Any) -> dt.datetime:
        if isinstance(value, dt.datetime):
            return value
        try:
            return dt.datetime.fromisoformat(str(value))
        except ValueError:
            self.fail(f"{value!r} is not a date like 2025-01-01T12:00:00", param, ctx)


def positive(name: str, allow_zero: bool = False) -> Callable[[Any, Any, Any], Any]:
    def check(ctx: Any, param: Any, value: Any) -> Any:
        if value is None:
            return value
        if value < 0 or (value == 0 and not allow_zero):
            raise click.BadParameter(f"{name} must be {'>= 0' if allow_zero else '> 0'}, "
                                     f"got {value:g}")
        return value

    return check


@click.group(cls=Group, context_settings=CONTEXT_SETTINGS)
@click.version_option(__version__, prog_name="shadertoy")
def cli() -> None:
    """Render, validate and golden-check Shadertoy shaders headless, as shadertoy.com runs them."""


def main() -> None:
    cli(prog_name="shadertoy")


# --- render ---------------------------------------------------------------------------------

@cli.command(context_settings=CONTEXT_SETTINGS)
@click.argument("shader")
@click.option("-o", "--output", required=True,
              help="Output: .png .exr .jpg (a still), .gif (an animation), a pattern like "
                   "frames/%04d.png (a sequence), .wav (the Sound pass), or - for stdout.")
@click.option("--size", type=SizeType(), help="Render size, e.g. 640x360 (default: the "
              "chapter's size, else 640x360).")
@click.option("--time", "time_", type=float, callback=positive("--time", True),
              help="iTime of a still (implies iFrame = round(T*fps)).")
@click.option("--frame", type=int, callback=positive("--frame", True),
              help="iFrame of a still (implies iTime = N/fps).")
@click.option("--fps", type=float, callback=positive("--fps"),
              help="Frames per second: iFrameRate, iTimeDelta = 1/fps, and the GIF's speed "
                   "(default 60 for stills, the chapter's GIF fps or 30 for animations).")
@click.option("--start", type=float, callback=positive("--start", True),
              help="iTime of an animation's first frame (default 0).")
@click.option("--duration", type=float, callback=positive("--duration"),
              help="Seconds of animation (default: the chapter's GIF duration, else 3), or of "
                   "sound for .wav (default 60, as the site's export).")
@click.option("--frames", "nframes", type=int, callback=positive("--frames"),
              help="Number of frames of animation (instead of --duration).")
@click.option("--mouse", type=MouseType(), help="iMouse: X,Y (button held there) or the raw "
              "four values X,Y,CX,CY with the site's signs.")
@click.option("--date", type=DateType(), help=f"iDate at iTime 0 (default "
              f"{DEFAULT_DATE.isoformat()}, fixed so renders are reproducible).")
@click.option("--timeout", type=float, default=60.0, show_default=True,
              callback=positive("--timeout"),
              help="Seconds the GL work of one frame (or the compile) may take before the "
                   "render is stopped.")
@click.option("--stand-in", type=click.Path(exists=True, dir_okay=False),
              help="An image bound in place of inputs that cannot exist offline (webcam, mic, "
                   "music, video).")
@click.option("--no-zero-init", is_flag=True,
              help="Leave uninitialised variables alone (WebGL zeroes them; for comparison).")
def render(shader: str, output: str, size: Any, time_: float | None, frame: int | None,
           fps: float | None, start: float | None, duration: float | None,
           nframes: int | None, mouse: Any, date: Any, timeout: float, stand_in: str | None,
           no_zero_init: bool) -> None:
    """Render SHADER (a .glsl file, a shader folder or a chapter) to an image or animation."""
    from shadertoy_cli import jobs

    if time_ is not None and frame is not None:
        raise click.UsageError("give --time or --frame, not both")
    if duration is not None and nframes is not None:
        raise click.UsageError("give --duration or --frames, not both")
    job = jobs.RenderJob(
        shader=shader, output=output, size=size, time=time_, frame=frame, fps=fps,
        start=start, duration=duration, frames=nframes, mouse=mouse, date=date,
        timeout=timeout, zero_init=not no_zero_init, stand_in=stand_in,
    )
    show_progress = sys.stderr.isatty()
    bar_ctx: Any = None

    def progress(done: int, total: int) -> None:
        nonlocal bar_ctx
        if not show_progress or total <= 1:
            return
        if bar_ctx is None:
            bar_ctx = click.progressbar(length=total, label="rendering", file=sys.stderr)
            bar_ctx.__enter__()
        bar_ctx.update(1)
        if done == total:
            bar_ctx.__exit__(None, None, None)

    written = jobs.run_render(job, progress=progress, stdout=sys.stdout.buffer)
    for path in written:
        click.echo(path, err=True)


# --- info -----------------------------------------------------------------------------------

@cli.command(context_settings=CONTEXT_SETTINGS)
def info() -> None:
    """Print the GL, glslang and OpenImageIO versions: what a bug report needs."""
    from shadertoy_cli import jobs

    for key, value in jobs.environment_info().items():
        click.echo(f"{key}: {value}")


# --- chapters -------------------------------------------------------------------------------

@cli.group(cls=Group, invoke_without_command=True, context_settings=CONTEXT_SETTINGS)
@click.pass_context
def chapters(ctx: click.Context) -> None:
    """List the tutorial chapters (number, slug, title)."""
    if ctx.invoked_subcommand is None:
        from shadertoy_cli.chapters import list_chapters

        for ch in list_chapters():
            click.echo(f"{ch.number}  {ch.slug:<20} {ch.title}")


@chapters.command("show", context_settings=CONTEXT_SETTINGS)
@click.argument("name")
def chapters_show(name: str) -> None:
    """Print a chapter's image.glsl, ready to paste into the site's Image tab."""
    from shadertoy_cli.chapters import find_chapter

    ch = find_chapter(name)
    if ch is None:
        raise errors.ShaderNotFound(f"{name}: error: no such chapter (see `shadertoy chapters`)")
    click.echo(ch.image.read_text(encoding="utf-8"), nl=False)


@chapters.command("sheet", context_settings=CONTEXT_SETTINGS)
@click.option("-o", "--output", default="out/contact-sheet.png", show_default=True,
              help="The PNG or JPEG to write.")
@click.option("--size", type=SizeType(), default="320x180", show_default=True,
              help="Size of each still.")
@click.option("--columns", type=click.IntRange(1, 12), default=4, show_default=True,
              help="Stills per row.")
def chapters_sheet(output: str, size: tuple[int, int], columns: int) -> None:
    """Render a contact sheet: every chapter's still in a labelled grid, as one PNG."""
    from shadertoy_cli import gallery

    click.echo(gallery.contact_sheet(output, size=size, columns=columns), err=True)


def _register_commands() -> None:
    """The commands that live in modules of their own (each ``register(cli)``)."""
    from shadertoy_cli import cli_golden, cli_lint, cli_site

    for module in (cli_lint, cli_golden, cli_site):
        module.register(cli)


_register_commands()
