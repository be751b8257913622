"""The explicit inputs of one frame, and the timelines that produce them.

Nothing here reads the wall clock: a frame is a pure function of these values, so the same
inputs always give the same picture.
"""

from __future__ import annotations

import datetime as _dt
import math
from dataclasses import dataclass, field
from typing import Sequence

from shadertoy_cli.errors import UsageError

#: iDate used when none is given: a fixed instant, so renders are reproducible.
DEFAULT_DATE = _dt.datetime(2025, 1, 1, 12, 0, 0)
DEFAULT_FPS = 60.0
#: iSampleRate: the site's audio runs at 44.1 kHz (the Sound pass and its WAV export too).
SAMPLE_RATE = 44100
#: The largest render width or height, in pixels.
MAX_SIZE = 16384
#: The most frames one render draws: an animation's frames, or the history a shader with
#: buffers simulates from frame 0 to reach the frame asked for.
MAX_FRAMES = 100_000
#: iFrame is a GLSL int: 32 bits, signed.
MAX_IFRAME = 2**31 - 1
#: The largest finite float32: a uniform holds no more (``1e308`` would arrive as infinity).
FLOAT32_MAX = 3.4028234663852886e38
#: Frame rates a render takes (iFrameRate, iTimeDelta = 1/fps).
MIN_FPS = 0.001
MAX_FPS = 1000.0


def date_uniform(when: _dt.datetime) -> tuple[float, float, float, float]:
    """iDate as the site fills it: (year, month 0-11, day 1-31, seconds since midnight)."""
    seconds = when.hour * 3600 + when.minute * 60 + when.second + when.microsecond / 1e6
    return (float(when.year), float(when.month - 1), float(when.day), float(seconds))


def mouse_uniform(values: Sequence[float]) -> tuple[float, float, float, float]:
    """iMouse from ``(x, y)``, the button held at x, y after a click there on an earlier frame
    (the site's signs make that ``(x, y, x, -y)``), or from the four raw values."""
    v = [float(x) for x in values]
    if not all(math.isfinite(x) and abs(x) <= FLOAT32_MAX for x in v):
        raise ValueError("iMouse values must be finite numbers (at most 3.4e38 in size, as a "
                         "float uniform holds)")
    if len(v) == 2:
        return (v[0], v[1], v[0], -v[1])
    if len(v) == 4:
        return (v[0], v[1], v[2], v[3])
    raise ValueError(f"iMouse is (x, y) or (x, y, cx, cy), not {len(v)} values")


@dataclass(frozen=True)
class FrameInputs:
    """Every per-frame value a pass can see. Defaults are those of the site's first frame at 60 fps."""

    time: float = 0.0
    frame: int = 0
    fps: float = DEFAULT_FPS
    mouse: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    #: the date at iTime = 0; iDate advances with iTime as the site's wall clock would.
    date: _dt.datetime = field(default=DEFAULT_DATE)
    sample_rate: float = float(SAMPLE_RATE)
    #: the site's 256x3 keyboard texture (rows: down, pressed this frame, toggled)
    keyboard: bytes = bytes(768)

    @property
    def time_delta(self) -> float:
        """iTimeDelta: seconds since the previous frame (1/fps for a fixed-rate render)."""
        return 1.0 / self.fps

    @property
    def date_value(self) -> tuple[float, float, float, float]:
        return date_uniform(self.date + _dt.timedelta(seconds=self.time))


def single_frame(
    *, time: float | None = None, frame: int | None = None, fps: float = DEFAULT_FPS, **kw
) -> FrameInputs:
    """One frame. ``time`` implies ``frame = round(time*fps)``; ``frame`` implies ``time = frame/fps``."""
    if time is not None and frame is not None:
        raise ValueError("give time or frame, not both")
    if frame is not None:
        return FrameInputs(time=frame / fps, frame=int(frame), fps=fps, **kw)
    t = 0.0 if time is None else float(time)
    return FrameInputs(time=t, frame=int(round(t * fps)), fps=fps, **kw)


def timeline(
    *, start: float = 0.0, count: int, fps: float = DEFAULT_FPS, **kw
) -> list[FrameInputs]:
    """``count`` consecutive frames from ``start`` at ``fps``: iTime = start + i/fps."""
    first = int(round(start * fps))
    return [
        FrameInputs(time=start + i / fps, frame=first + i, fps=fps, **kw) for i in range(count)
    ]


def check_number(name: str, value: float, *, minimum: float = 0.0,
                 maximum: float | None = None, open_min: bool = False) -> float:
    """``value`` of the option ``name`` as a float: finite and within ``minimum`` (excluded
    with ``open_min``) and ``maximum``; UsageError (exit 2) otherwise."""
    v = float(value)
    low = v <= minimum if open_min else v < minimum
    if not math.isfinite(v) or low or (maximum is not None and v > maximum):
        rng = f"{'more than' if open_min else 'at least'} {minimum:g}"
        if maximum is not None:
            rng += f" and at most {maximum:g}"
        raise UsageError(f"{name} must be a finite number {rng}, got {v:g}")
    return v


def count_text(n: float) -> str:
    """A count for a message: every digit while it is short, else ``2e+297`` (or ``inf``)."""
    return f"{n:.0f}" if math.isfinite(n) and abs(n) < 1e15 else f"{n:.3g}"


def check_iframe(frame: float, what: str) -> int:
    """An iFrame as the int it must be (``frame`` rounded: pass ``t * fps`` itself, which may
    be infinite): refused (UsageError) beyond 32 bits."""
    if not math.isfinite(frame) or abs(frame) > MAX_IFRAME + 0.5:
        raise UsageError(f"{what} gives iFrame {count_text(frame)}, beyond what a GLSL int "
                         f"holds ({MAX_IFRAME})")
    n = round(frame)
    if abs(n) > MAX_IFRAME:
        raise UsageError(f"{what} gives iFrame {n}, beyond what a GLSL int holds "
                         f"({MAX_IFRAME})")
    return n


def frame_count(duration: float, fps: float) -> int:
    """Frames in ``duration`` seconds at ``fps`` (at least one)."""
    return max(1, int(round(duration * fps)))


def frame_span(first: int, stop: int, *, fps: float = DEFAULT_FPS, **kw) -> list[FrameInputs]:
    """The global frames ``first <= n < stop``: iFrame = n and iTime = n/fps, as frame n of a
    render from frame 0 has them (``--frames A:B``)."""
    if first < 0 or stop <= first:
        raise ValueError(f"frames {first}:{stop} is not a range A:B with 0 <= A < B")
    return [FrameInputs(time=n / fps, frame=n, fps=fps, **kw) for n in range(first, stop)]


def shard_bounds(count: int, index: int, shards: int) -> tuple[int, int]:
    """Part ``index`` (1-based) of ``shards`` equal parts of ``count`` items, as positions
    ``lo:hi``: parts differ in length by at most one, and parts 1..shards together are exactly
    0:count, in order, each position once."""
    if not 1 <= index <= shards:
        raise ValueError(f"shard {index}/{shards}: K counts from 1 to N")
    return (index - 1) * count // shards, index * count // shards
