"""What every command shares: the error mapping, the option types and the common options."""

from __future__ import annotations

import datetime as dt
import errno
import math
import os
import sys
from typing import Any, Callable

import click

from shadertoy_cli import errors
from shadertoy_cli.frame import MAX_FRAMES, MAX_IFRAME, MAX_SIZE, mouse_uniform
from shadertoy_cli.render.limits import MAX_TIMEOUT

CONTEXT_SETTINGS = {"help_option_names": ["-h", "--help"], "max_content_width": 100}


class Group(click.Group):
    """Turns the core's exceptions into ``message`` on stderr and the class's exit code."""

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except errors.UsageError as e:
            # click's own form for usage errors: "Error: [place: ]message"
            place = errors.format_place(e.path, e.line, e.column)
            detail = f"\n{e.detail}" if e.detail else ""
            click.echo(f"Error: {place + ': ' if place else ''}{e.message}{detail}", err=True)
            ctx.exit(e.exit_code)
        except errors.ShadertoyError as e:
            click.echo(str(e), err=True)
            ctx.exit(e.exit_code)
        except KeyboardInterrupt:
            click.echo("interrupted", err=True)
            ctx.exit(130)
        except OSError as e:
            if e.errno != errno.ENAMETOOLONG:
                raise
            # a path the user typed that no system call takes: wherever the core met it
            click.echo(str(errors.InputError(
                "file name too long (a name in a path is at most 255 bytes, a path at most "
                "4095)", path=os.fsdecode(e.filename) if e.filename is not None else None)),
                err=True)
            ctx.exit(1)


#: what writing to standard output fails with when its reader or its disk cannot take more
STDOUT_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EIO, errno.EPIPE})


def stdout_failed(e: OSError) -> bool:
    """Whether ``e`` is standard output refusing more (``> /dev/full``, a closed pipe): an
    error with no file name (a file the core writes is named in its errors) from a write."""
    return e.errno in STDOUT_ERRNOS and e.filename is None


def quiet_stdout() -> None:
    """Point standard output at /dev/null, so that the interpreter's last flush of what could
    not be written does not fail again at exit."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):
        pass


# --- option types ---------------------------------------------------------------------------

class SizeType(click.ParamType):
    name = "WxH"

    def __init__(self, max_side: int = MAX_SIZE) -> None:
        self.max_side = max_side

    def convert(self, value: Any, param: Any, ctx: Any) -> tuple[int, int]:
        if isinstance(value, tuple):
            return value
        try:
            w, h = (int(x) for x in str(value).lower().split("x"))
        except ValueError:
            self.fail(f"{value!r} is not a size like 640x360", param, ctx)
        if not (1 <= w <= self.max_side and 1 <= h <= self.max_side):
            self.fail(f"size {w}x{h} is out of range (1..{self.max_side} each side)", param, ctx)
        return w, h


class FpsType(click.ParamType):
    """A frame rate as a decimal (29.97) or a fraction (30000/1001), as a float."""

    name = "FPS"

    def convert(self, value: Any, param: Any, ctx: Any) -> float:
        if isinstance(value, (int, float)):
            return float(value)
        text = str(value).strip()
        try:
            num, _, den = text.partition("/")
            fps = float(num) / float(den) if den else float(num)
        except (ValueError, ZeroDivisionError):
            self.fail(f"{value!r} is not a frame rate like 30, 29.97 or 30000/1001", param, ctx)
        if not math.isfinite(fps):
            self.fail(f"--fps must be a finite number, got {value}", param, ctx)
        if fps <= 0:
            self.fail(f"--fps must be > 0, got {value}", param, ctx)
        return fps


class MouseType(click.ParamType):
    name = "X,Y[,CX,CY]"

    def convert(self, value: Any, param: Any, ctx: Any) -> tuple[float, float, float, float]:
        if isinstance(value, tuple):
            return value
        try:
            values = [float(x) for x in str(value).split(",")]
        except ValueError:
            self.fail(f"{value!r} is not X,Y or X,Y,CX,CY", param, ctx)
        try:
            return mouse_uniform(values)
        except ValueError as e:
            if len(values) in (2, 4):
                self.fail(f"{value!r}: {e}", param, ctx)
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


class FramesType(click.ParamType):
    """``N`` (a count of frames) or ``A:B`` (the global frames A <= n < B)."""

    name = "N|A:B"

    def convert(self, value: Any, param: Any, ctx: Any) -> int | tuple[int, int]:
        if isinstance(value, (int, tuple)):
            return value
        text = str(value).strip()
        try:
            if ":" in text:
                a, b = (int(x) for x in text.split(":"))
                if not 0 <= a < b:
                    self.fail(f"{value!r} is not a range A:B with 0 <= A < B", param, ctx)
                if b - 1 > MAX_IFRAME:
                    self.fail(f"{value!r}: iFrame is a 32-bit int, so B is at most "
                              f"{MAX_IFRAME + 1}", param, ctx)
                if b - a > MAX_FRAMES:
                    self.fail(f"{value!r} is {b - a} frames; a render draws at most "
                              f"{MAX_FRAMES}", param, ctx)
                return a, b
            n = int(text)
        except ValueError:
            self.fail(f"{value!r} is not a count N or a range A:B of frames", param, ctx)
        if n <= 0:
            self.fail(f"--frames must be > 0, got {n}", param, ctx)
        if n > MAX_FRAMES:
            self.fail(f"--frames must be at most {MAX_FRAMES}, got {n}", param, ctx)
        return n


class ShardType(click.ParamType):
    """``K/N``: the K-th (from 1) of N equal parts."""

    name = "K/N"

    def convert(self, value: Any, param: Any, ctx: Any) -> tuple[int, int]:
        if isinstance(value, tuple):
            return value
        try:
            k, n = (int(x) for x in str(value).split("/"))
        except ValueError:
            self.fail(f"{value!r} is not a shard like 2/8", param, ctx)
        if not 1 <= k <= n:
            self.fail(f"{value!r}: K counts from 1 to N (1/{max(n, 1)} .. {max(n, 1)}/"
                      f"{max(n, 1)})", param, ctx)
        return k, n


def positive(name: str, allow_zero: bool = False,
             maximum: float | None = None) -> Callable[[Any, Any, Any], Any]:
    """A callback refusing a value that is not finite, below 0 (or 0 unless ``allow_zero``),
    or over ``maximum``: nan, inf and 1e308 are never a time, a rate or a count."""

    def show(v: float) -> str:
        return str(v) if isinstance(v, int) else f"{v:g}"

    def check(ctx: Any, param: Any, value: Any) -> Any:
        if value is None:
            return value
        if isinstance(value, float) and not math.isfinite(value):
            raise click.BadParameter(f"{name} must be a finite number, got {value:g}")
        if value < 0 or (value == 0 and not allow_zero):
            raise click.BadParameter(f"{name} must be {'>= 0' if allow_zero else '> 0'}, "
                                     f"got {show(value)}")
        if maximum is not None and value > maximum:
            raise click.BadParameter(f"{name} must be at most {show(maximum)}, "
                                     f"got {show(value)}")
        return value

    return check


# --- options shared by several commands (defined once) ---------------------------------------

#: ``--timeout``: render, watch, golden check and golden update
timeout_option = click.option(
    "--timeout", type=float, default=60.0, show_default=True,
    callback=positive("--timeout", maximum=MAX_TIMEOUT),
    help="Seconds the GL work of one frame may take before the render is stopped.")
#: ``--compile-timeout``: render and watch
compile_timeout_option = click.option(
    "--compile-timeout", type=float, default=60.0, show_default=True,
    callback=positive("--compile-timeout", maximum=MAX_TIMEOUT),
    help="Seconds making the GL context and compiling every pass may take.")
#: ``--read-timeout``: render and watch
read_timeout_option = click.option(
    "--read-timeout", type=float, default=60.0, show_default=True,
    callback=positive("--read-timeout", maximum=MAX_TIMEOUT),
    help="Seconds reading and decoding each media file (texture, cubemap, volume, "
         "--stand-in) may take, apart from compiling.")


def cluster_options(what: str) -> Callable[[Any], Any]:
    """``--cluster ADDRESS`` and ``--workers N`` (render, golden check): render ``what`` on a
    Dask cluster."""
    def add(f: Any) -> Any:
        f = click.option("--workers", type=click.IntRange(min=1),
                         help=f"Render {what} on a local Dask cluster of N worker processes "
                              "(needs the [cluster] extra).")(f)
        return click.option("--cluster", metavar="ADDRESS",
                            help=f"Render {what} on a running Dask scheduler, e.g. "
                                 "tcp://HOST:8786 (needs the [cluster] extra; "
                                 "docs/scaling.md).")(f)
    return add
