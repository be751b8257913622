"""The explicit inputs of one frame, and the timelines that produce them.

Nothing here reads the wall clock: a frame is a pure function of these values, so the same
inputs always give the same picture.
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass, field
from typing import Sequence

#: iDate used when none is given: a fixed instant, so renders are reproducible.
DEFAULT_DATE = _dt.datetime(2025, 1, 1, 12, 0, 0)
DEFAULT_FPS = 60.0
#: iSampleRate: the site's audio runs at 44.1 kHz (the Sound pass and its WAV export too).
SAMPLE_RATE = 44100
#: The largest render width or height, in pixels.
MAX_SIZE = 16384


def date_uniform(when: _dt.datetime) -> tuple[float, float, float, float]:
    """iDate as the site fills it: (year, month 0-11, day 1-31, seconds since midnight)."""
    seconds = when.hour * 3600 + when.minute * 60 + when.second + when.microsecond / 1e6
    return (float(when.year), float(when.month - 1), float(when.day), float(seconds))


def mouse_uniform(values: Sequence[float]) -> tuple[float, float, float, float]:
    """iMouse from ``(x, y)``, the button held at x, y after a click there on an earlier frame
    (the site's signs make that ``(x, y, x, -y)``), or from the four raw values."""
    v = [float(x) for x in values]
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
