"""Tiled stills (``--tile WxH``): one image drawn a piece at a time, written a band at a time.

Each tile is its own draw, so a GPU watchdog and ``--timeout`` see one tile's work, and the
image may be larger than GL's limit (16384 each side here). Every tile is drawn with the whole
image's ``fragCoord`` and ``iResolution`` (:class:`~shadertoy_cli.render.protocol.FramesRequest`'s
``tile``), so the tiled still equals the untiled one bit for bit where both can be made. A row
of tiles is written as soon as it is done (:class:`~shadertoy_cli.media.scanlines.BandWriter`):
memory holds one band of rows, never the image.

With ``--ssaa N`` each tile is drawn at N times the size with the pixels the filter reaches
around it, then filtered down on its own; the result equals the untiled SSAA still. Shaders
with buffers draw them whole for every tile (a tile's pixels may read any buffer pixel): they
work up to GL's limit, at the cost of one simulation per tile.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from shadertoy_cli.errors import UsageError
from shadertoy_cli.render import motion_blur, supersample
from shadertoy_cli.render.api import MAX_SIZE, iter_frames
from shadertoy_cli.render.plan import FrameRun, needs_history
from shadertoy_cli.shader import Shader

#: the largest still we write, each side
MAX_TILED_SIZE = 65536


@dataclass(frozen=True)
class Tile:
    """One tile: ``x, y, w, h`` in output pixels (y down from the top), and the region drawn for
    it, ``rx, ry, rw, rh``, in the pixels of the (N times larger) drawn image."""

    x: int
    y: int
    w: int
    h: int
    rx: int
    ry: int
    rw: int
    rh: int


def plan_tiles(size: tuple[int, int], tile: tuple[int, int], ssaa: int = 1,
               filter_name: str = supersample.DEFAULT_FILTER) -> list[list[Tile]]:
    """The tiles of a ``size`` still, as rows (bands) from the top. Edge tiles are smaller."""
    width, height = size
    tw, th = tile
    m = supersample.margin(ssaa, filter_name)
    big_w, big_h = width * ssaa, height * ssaa
    bands = []
    for y in range(0, height, th):
        h = min(th, height - y)
        row = []
        for x in range(0, width, tw):
            w = min(tw, width - x)
            rx, ry = max(0, x * ssaa - m), max(0, y * ssaa - m)
            rx1, ry1 = min(big_w, (x + w) * ssaa + m), min(big_h, (y + h) * ssaa + m)
            row.append(Tile(x, y, w, h, rx, ry, rx1 - rx, ry1 - ry))
        bands.append(row)
    return bands


def check_tiling(shader: Shader, size: tuple[int, int], tile: tuple[int, int],
                 ssaa: int = 1, filter_name: str = supersample.DEFAULT_FILTER) -> None:
    """Refuse tilings that cannot be drawn, before anything is."""
    tw, th = tile
    if tw <= 0 or th <= 0:
        raise UsageError(f"--tile {tw}x{th}: each side must be > 0")
    width, height = size
    if max(width, height) > MAX_TILED_SIZE:
        raise UsageError(f"size {width}x{height} is out of range (at most {MAX_TILED_SIZE} "
                         "each side)")
    m = supersample.margin(ssaa, filter_name)
    drawn = (min(tw * ssaa + 2 * m, width * ssaa), min(th * ssaa + 2 * m, height * ssaa))
    if max(drawn) > MAX_SIZE:
        raise UsageError(f"--tile {tw}x{th} with --ssaa {ssaa} draws {drawn[0]}x{drawn[1]} "
                         f"pixels at once, more than GL's {MAX_SIZE} each side: use smaller "
                         "tiles")
    big = (width * ssaa, height * ssaa)
    if needs_history(shader) and max(big) > MAX_SIZE:
        raise UsageError(
            f"this shader has buffer passes, which are drawn whole ({big[0]}x{big[1]}) for "
            f"every tile, and GL holds at most {MAX_SIZE} each side; make the still smaller")


def render_tiled(shader: Shader, size: tuple[int, int], run: FrameRun,
                 write_band: Callable[[np.ndarray], None], *,
                 tile: tuple[int, int], ssaa: int = 1,
                 filter_name: str = supersample.DEFAULT_FILTER, float_output: bool = False,
                 progress: Callable[[int, int], None] | None = None, **render: Any) -> None:
    """Draw the emitted frames of ``run`` as one ``size`` still in tiles, their average
    (the sub-frames of ``--motion-blur``; usually there is one), and hand each band of rows,
    top first, to ``write_band``. ``render`` goes to
    :func:`~shadertoy_cli.render.api.iter_frames` (timeouts apply to each tile)."""
    width, height = size
    big = (width * ssaa, height * ssaa)
    bands = plan_tiles(size, tile, ssaa, filter_name)
    total = sum(len(row) for row in bands)
    done = 0
    for row in bands:
        band: np.ndarray | None = None
        for t in row:
            drawn = iter_frames(shader, (t.rw, t.rh), run,
                                float_output=float_output, tile=(t.rx, t.ry) + big, **render)
            arr = next(motion_blur.average(drawn, run.outputs))
            if ssaa > 1:
                arr = supersample.downsample(arr, ssaa, filter_name, full=size,
                                             origin=(t.rx, t.ry), box=(t.x, t.y, t.w, t.h))
            if band is None:
                band = np.empty((t.h, width) + arr.shape[2:], arr.dtype)
            band[:, t.x:t.x + t.w] = arr
            done += 1
            if progress:
                progress(done, total)
        assert band is not None
        write_band(band)
