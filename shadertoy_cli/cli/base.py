"""What every command shares: the error mapping, the option types and the common options."""

from __future__ import annotations

import datetime as dt
import math
from typing import Any, Callable

import click

from shadertoy_cli import errors
from shadertoy_cli.frame import MAX_SIZE, mouse_uniform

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
