"""Motion blur (``--motion-blur N [--shutter S]``): each frame the average of N sub-frames.

The shutter opens at the frame's time and stays open for ``S`` of the frame's interval (0.5 is a
film camera's 180 degrees): frame ``t`` averages the pictures at ``t + S * (k + 0.5) / (N * fps)``
for k = 0..N-1, the midpoints of N equal slices of the exposure, each as the canvas would show
it. Sub-frames keep the frame's iFrame and iTimeDelta; only iTime (and iDate with it) moves.

Only shaders without buffers can be blurred this way: a sub-frame of a shader with buffers would
be one more step of its simulation, so the animation would run N times too fast.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Iterable, Iterator, Sequence

import numpy as np

from shadertoy_cli.errors import UsageError
from shadertoy_cli.frame import FrameInputs
from shadertoy_cli.passes import PassKind
from shadertoy_cli.shader import Shader

MAX_SUBFRAMES = 256


def check(shader: Shader, n: int, shutter: float) -> None:
    """Refuse motion blur where it would not be the site's animation, blurred."""
    if not 1 <= n <= MAX_SUBFRAMES:
        raise UsageError(f"--motion-blur must be 1 to {MAX_SUBFRAMES} sub-frames, got {n}")
    if not 0.0 < shutter <= 1.0:
        raise UsageError(f"--shutter is the part of each frame's interval the shutter is open, "
                         f"0 < S <= 1; got {shutter:g}")
    stateful = [p.name for p in shader.in_render_order()
                if p.kind in (PassKind.BUFFER, PassKind.CUBEMAP)]
    if n > 1 and stateful:
        raise UsageError(
            f"--motion-blur draws {n} sub-frames per frame, but this shader has "
            f"{' and '.join(stateful)}: each sub-frame would advance its simulation one more "
            "step, so the animation would not be the site's; render it without --motion-blur")


def subframes(frames: Sequence[FrameInputs], n: int, shutter: float = 0.5) -> list[FrameInputs]:
    """Each frame as its ``n`` sub-frames, in order."""
    if n == 1:
        return list(frames)
    out: list[FrameInputs] = []
    for f in frames:
        exposure = shutter / f.fps
        out.extend(replace(f, time=f.time + exposure * (k + 0.5) / n) for k in range(n))
    return out


def average(frames: Iterable[np.ndarray], n: int) -> Iterator[np.ndarray]:
    """The mean of each run of ``n`` frames. uint8 frames average exactly: the sum, rounded
    half up once (what a float target holding the mean would give on the canvas)."""
    if n == 1:
        yield from frames
        return
    total: np.ndarray | None = None
    count = 0
    for arr in frames:
        if total is None:
            total = arr.astype(np.uint32 if arr.dtype == np.uint8 else np.float64)
        else:
            total += arr
        count += 1
        if count == n:
            if arr.dtype == np.uint8:
                yield ((2 * total + n) // (2 * n)).astype(np.uint8)
            else:
                yield (total / n).astype(arr.dtype)
            total, count = None, 0
    if count:
        raise ValueError(f"{count} sub-frames left over (not a multiple of {n})")
