"""The limits of a render's outputs and waits, in one place (imported by the CLI's help
without the renderer). docs/cli.md and the README list them."""

from __future__ import annotations

import math

#: GIF delays are whole centiseconds, and browsers play a delay under 20 ms at 100 ms
MAX_GIF_FPS = 50.0
#: a GIF delay is a 16-bit count of centiseconds: one frame shows for at most 655.35 s, so a
#: GIF runs at 100 / 65535 fps or more (0.0016, rounded up, in messages)
MIN_GIF_FPS = 100.0 / 65535
MIN_GIF_FPS_SHOWN = math.ceil(MIN_GIF_FPS * 1e4) / 1e4
#: the longest WAV written, in seconds (16-bit stereo at 44.1 kHz: 635 MB; a WAV file cannot
#: pass 4 GiB at all)
MAX_WAV_DURATION = 3600.0
#: the longest the GL work of one frame, or the compile, may be allowed to take, in seconds
MAX_TIMEOUT = 86400.0


# --- the memory an output needs ----------------------------------------------------------------

#: the environment variable that overrides :data:`DEFAULT_MAX_OUTPUT_BYTES`
MAX_OUTPUT_ENV = "SHADERTOY_MAX_OUTPUT_BYTES"
#: the most memory a render's output may need, by default: a 16384x16384 PNG (about 6 GiB) or
#: an 8192x8192 EXR fits, a 16384x16384 EXR (about 24 GiB) is pointed at --tile
DEFAULT_MAX_OUTPUT_BYTES = 8 << 30
#: copies of a drawn frame the GL worker holds: the driver's target, the read-back, the copy
#: sent (and, for several frames, the next one drawn); measured 2.6-4.75 (docs/limits.md)
WORKER_COPIES = 4
#: copies of a frame the writing process holds, by output kind (measured on llvmpipe at
#: 2048x2048 and 4096x4096: a still 1.0-1.6, a sequence 4.1-6.5, a GIF 3, an MP4 12 and an
#: FFV1 MKV 24 RGBA8 frames: video encoders keep reference and look-ahead frames)
PARENT_COPIES = {"still": 2, "stdout": 2, "sequence": 7, "gif": 4, "video": 32}
#: what --ssaa adds, per output pixel: OpenImageIO's filtered result as float and the
#: temporaries of its conversion to 8 bits (4 x 16 bytes), on top of one more copy of the
#: large image (measured: 6 and 2.75 copies in all at --ssaa 2, 8-bit and EXR)
SSAA_BYTES_PER_OUTPUT_PIXEL = 64
#: what --motion-blur adds, per drawn pixel: the sum (uint32 or float64) and its temporaries
#: (measured 47 and 94 bytes a pixel in all at --motion-blur 2, 8-bit and EXR)
MOTION_BLUR_BYTES = {False: 48, True: 80}


def max_output_bytes() -> int:
    """The cap on the memory one render's output may need: ``$SHADERTOY_MAX_OUTPUT_BYTES``
    (``512M``, ``16G`` or a number of bytes) or :data:`DEFAULT_MAX_OUTPUT_BYTES`."""
    from shadertoy_cli.media.reading import byte_cap

    return byte_cap(MAX_OUTPUT_ENV, DEFAULT_MAX_OUTPUT_BYTES, like="512M, 16G")


def output_memory(kind: str, float_output: bool, size: tuple[int, int], *, ssaa: int = 1,
                  motion_blur: int = 1, drawn: tuple[int, int] | None = None) -> int:
    """About the most bytes a render to an output of ``kind`` holds at once: the drawn size
    (``size`` times ``ssaa`` each side, or one tile's ``drawn`` region for ``--tile``) times
    the bytes of a pixel (16 for EXR's float RGBA, else 4) times the copies the path holds, in
    the GL worker and in the writing process; for a tiled still, plus the band of rows it
    writes from."""
    bpp = 16 if float_output else 4
    w, h = size
    dw, dh = drawn or (w * ssaa, h * ssaa)
    d = dw * dh
    out = (dw // ssaa) * (dh // ssaa)  # the output pixels one draw makes
    total = WORKER_COPIES * d * bpp + PARENT_COPIES.get(kind, 2) * d * bpp
    if ssaa > 1:
        total += out * SSAA_BYTES_PER_OUTPUT_PIXEL
    if motion_blur > 1:
        total += d * MOTION_BLUR_BYTES[float_output]
    if drawn is not None:  # the band of tiles being assembled, and its rows being written
        total += 2 * w * (dh // ssaa) * bpp
    return total


def approx_bytes(n: int) -> str:
    """``n`` bytes for a message, to three figures: ``"24 GiB"``, ``"2.5 MiB"``."""
    for unit, size in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n} bytes"
