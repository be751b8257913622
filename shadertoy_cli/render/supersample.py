"""Supersampling (``--ssaa N``): draw N times the size each side, then filter it down.

The shader sees the large image (``iResolution`` and buffers at N times the size, as a high-DPI
canvas would), and OpenImageIO's resize filters it down to the size asked for. Filtering works
on the values the canvas shows (clamped to 0..1 for 8-bit outputs; EXR keeps its floats), which
is what a shader's own anti-aliasing loop averages. Pure functions of arrays: nothing GL here.
"""

from __future__ import annotations

import math
from typing import Iterable, Iterator

import numpy as np

from shadertoy_cli.errors import UsageError
from shadertoy_cli.media.output import to_rgba8

#: OpenImageIO's filters we offer, with the width OpenImageIO gives each, in output pixels
FILTERS: dict[str, float] = {"lanczos3": 6.0, "blackman-harris": 3.0, "box": 1.0}
#: OpenImageIO's own choice for making an image smaller
DEFAULT_FILTER = "lanczos3"
MAX_SSAA = 16


def check(n: int, filter_name: str = DEFAULT_FILTER) -> None:
    if not 1 <= n <= MAX_SSAA:
        raise UsageError(f"--ssaa must be 1 to {MAX_SSAA}, got {n}")
    if filter_name not in FILTERS:
        raise UsageError(f"unknown --ssaa-filter {filter_name!r} (use one of "
                         f"{', '.join(FILTERS)})")


def margin(n: int, filter_name: str = DEFAULT_FILTER) -> int:
    """Large pixels beyond a tile's own that its filtered pixels read, on each side."""
    if n == 1:
        return 0
    return math.ceil(FILTERS[filter_name] / 2 * n)


def downsample(arr: np.ndarray, n: int, filter_name: str = DEFAULT_FILTER, *,
               full: tuple[int, int] | None = None, origin: tuple[int, int] = (0, 0),
               box: tuple[int, int, int, int] | None = None) -> np.ndarray:
    """Filter ``arr`` (h, w, c) of large pixels down by ``n`` each side.

    For a whole image, only ``arr``. For a piece of one: ``full`` is the output image's size,
    ``origin`` the large-pixel corner of ``arr`` in the large image, ``box`` (x, y, w, h) the
    output pixels wanted; ``arr`` must reach :func:`margin` pixels beyond them (or the image's
    edge), and then the piece equals that part of the whole image's result bit for bit. uint8
    in, uint8 out (rounded once, at the end); float32 in, float32 out."""
    import OpenImageIO as oiio

    h, w, c = arr.shape
    if full is None:
        if w % n or h % n:
            raise ValueError(f"{w}x{h} is not a multiple of {n}")
        full = (w // n, h // n)
    if box is None:
        box = (0, 0) + full
    fw, fh = full
    src_spec = oiio.ImageSpec(w, h, c, oiio.UINT8 if arr.dtype == np.uint8 else oiio.FLOAT)
    src_spec.x, src_spec.y = origin
    src_spec.full_x = src_spec.full_y = 0
    src_spec.full_width, src_spec.full_height = fw * n, fh * n
    src = oiio.ImageBuf(src_spec)
    src.set_pixels(src.roi, np.ascontiguousarray(arr))
    bx, by, bw, bh = box
    dst_spec = oiio.ImageSpec(bw, bh, c, oiio.FLOAT)
    dst_spec.x, dst_spec.y = bx, by
    dst_spec.full_x = dst_spec.full_y = 0
    dst_spec.full_width, dst_spec.full_height = fw, fh
    dst = oiio.ImageBuf(dst_spec)
    if not oiio.ImageBufAlgo.resize(dst, src, filter_name):
        raise RuntimeError(f"OpenImageIO resize failed: {oiio.geterror()}")
    out = np.asarray(dst.get_pixels(oiio.FLOAT)).reshape(bh, bw, c)
    # OpenImageIO reads uint8 as 0..1; lanczos3 may overshoot a hard edge, and rounding clamps it
    return to_rgba8(out) if arr.dtype == np.uint8 else out


def downsample_frames(frames: Iterable[np.ndarray], n: int,
                      filter_name: str = DEFAULT_FILTER) -> Iterator[np.ndarray]:
    """Each large frame filtered down by ``n`` (frames pass through unchanged when n is 1)."""
    for arr in frames:
        yield arr if n == 1 else downsample(arr, n, filter_name)
