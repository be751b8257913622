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
from typing import Any, Callable, Iterable, Iterator, Sequence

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
            # the region's corner in GL's coordinates (x right, y up) on even pixels: GL
            # shades 2x2 quads from it, and dFdx/dFdy (and mipmap choice) pair the pixels of
            # a quad, so an odd corner would pair them otherwise than the whole image does
            rx -= rx % 2
            ry1 += (big_h - ry1) % 2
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
    # the margins either side, and one pixel more where the region's corner is made even
    drawn = (min(tw * ssaa + 2 * m + 1, width * ssaa), min(th * ssaa + 2 * m + 1, height * ssaa))
    if max(drawn) > MAX_SIZE:
        raise UsageError(f"--tile {tw}x{th} with --ssaa {ssaa} draws {drawn[0]}x{drawn[1]} "
                         f"pixels at once, more than GL's {MAX_SIZE} each side: use smaller "
                         "tiles")
    big = (width * ssaa, height * ssaa)
    if needs_history(shader) and max(big) > MAX_SIZE:
        raise UsageError(
            f"this shader has buffer passes, which are drawn whole ({big[0]}x{big[1]}) for "
            f"every tile, and GL holds at most {MAX_SIZE} each side; make the still smaller")


def draw_tile(shader: Shader, size: tuple[int, int], run: FrameRun, t: Tile, *, ssaa: int = 1,
              filter_name: str = supersample.DEFAULT_FILTER, float_output: bool = False,
              **render: Any) -> np.ndarray:
    """Tile ``t`` of the ``size`` still: its region drawn (``run``, the frames it sends back averaged:
    the sub-frames of ``--motion-blur``, usually one), filtered down by ``ssaa`` and cut to
    the tile's own ``t.h`` x ``t.w`` pixels. ``render`` goes to
    :func:`~shadertoy_cli.render.api.iter_frames`."""
    big = (size[0] * ssaa, size[1] * ssaa)
    drawn = iter_frames(shader, (t.rw, t.rh), run, float_output=float_output,
                        tile=(t.rx, t.ry) + big, **render)
    # drawn to the end: the GL worker's job is finished (and its end state read) before the
    # next tile's, so the worker is kept for it rather than killed mid-job
    (arr,) = motion_blur.average(drawn, run.outputs)
    if ssaa > 1:
        return supersample.downsample(arr, ssaa, filter_name, full=size, origin=(t.rx, t.ry),
                                      box=(t.x, t.y, t.w, t.h))
    return arr[t.y - t.ry:t.y - t.ry + t.h, t.x - t.rx:t.x - t.rx + t.w]


def bands_of(bands: Sequence[Sequence[Tile]], width: int,
             pieces: Iterable[np.ndarray]) -> Iterator[np.ndarray]:
    """The bands of rows, top first, of the tiles ``pieces`` (drawn in the order of ``bands``,
    :func:`plan_tiles`'s): each band as soon as its last tile has come."""
    it = iter(pieces)
    for row in bands:
        band: np.ndarray | None = None
        for t in row:
            arr = next(it)
            if band is None:
                band = np.empty((t.h, width) + arr.shape[2:], arr.dtype)
            band[:, t.x:t.x + t.w] = arr
        assert band is not None
        yield band


def render_tiled(shader: Shader, size: tuple[int, int], run: FrameRun,
                 write_band: Callable[[np.ndarray], None], *,
                 tile: tuple[int, int], ssaa: int = 1,
                 filter_name: str = supersample.DEFAULT_FILTER, float_output: bool = False,
                 progress: Callable[[int, int], None] | None = None,
                 final_state: list | None = None, **render: Any) -> None:
    """Draw the emitted frames of ``run`` as one ``size`` still in tiles, their average
    (the sub-frames of ``--motion-blur``; usually there is one), and hand each band of rows,
    top first, to ``write_band``. ``render`` goes to
    :func:`~shadertoy_cli.render.api.iter_frames` (timeouts apply to each tile; ``resume``
    starts every tile's buffers); ``final_state`` receives the buffers' end state, which every
    tile simulates whole (the last tile's is kept)."""
    bands = plan_tiles(size, tile, ssaa, filter_name)
    every = [t for row in bands for t in row]
    pieces = (draw_tile(shader, size, run, t, ssaa=ssaa, filter_name=filter_name,
                        float_output=float_output, **render,
                        **({"final_state": final_state} if t is every[-1] else {}))
              for t in every)
    write_bands(bands, size[0], pieces, write_band, progress)


def write_bands(bands: Sequence[Sequence[Tile]], width: int, pieces: Iterable[np.ndarray],
                write_band: Callable[[np.ndarray], None],
                progress: Callable[[int, int], None] | None = None) -> None:
    """Hand the bands of the tiles ``pieces`` (in the order of ``bands``; drawn here or on a
    farm) to ``write_band`` as each is complete, with ``progress(done, total)`` per tile."""
    total = sum(len(row) for row in bands)

    def counted() -> Iterator[np.ndarray]:
        for done, arr in enumerate(pieces, 1):
            if progress:
                progress(done, total)
            yield arr

    for band in bands_of(bands, width, counted()):
        write_band(band)
