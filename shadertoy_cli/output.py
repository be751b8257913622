"""Writing frames: PNG / JPEG / EXR stills, animated GIFs, numbered sequences, raw streams.

Nothing GL here: frames arrive as numpy arrays with row 0 at the top. Every file is written to a
temporary file beside its destination and renamed into place, so a failure never leaves a
half-written file and never replaces an existing one.
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO, Iterator

import numpy as np

from shadertoy_cli.errors import InputError, OutputError, UsageError

STILL_EXTENSIONS = {".png", ".exr", ".jpg", ".jpeg"}
ANIMATION_EXTENSIONS = {".gif"}
AUDIO_EXTENSIONS = {".wav"}
_PATTERN_RE = re.compile(r"%0?\d*d")


@dataclass(frozen=True)
class OutputSpec:
    """What ``-o`` asked for."""

    target: str  # a path, a printf pattern, or "-"
    kind: str  # "still" | "gif" | "sequence" | "stdout" | "wav"
    ext: str  # ".png", ".exr", ".gif", ... ("" for raw stdout)

    @property
    def wants_float(self) -> bool:
        return self.ext == ".exr"

    @property
    def multi_frame(self) -> bool:
        return self.kind in ("gif", "sequence")


def parse_output(target: str, *, animated: bool = False) -> OutputSpec:
    """Classify an output target by its extension (and printf pattern)."""
    if target == "-":
        return OutputSpec("-", "stdout", "" if animated else ".png")
    ext = Path(target).suffix.lower()
    if _PATTERN_RE.search(Path(target).name):
        if ext not in STILL_EXTENSIONS:
            raise UsageError(f"unknown extension {ext or '(none)'!r} for a frame sequence "
                             f"(use one of {', '.join(sorted(STILL_EXTENSIONS))})")
        return OutputSpec(target, "sequence", ext)
    if ext in ANIMATION_EXTENSIONS:
        return OutputSpec(target, "gif", ext)
    if ext in AUDIO_EXTENSIONS:
        return OutputSpec(target, "wav", ext)
    if ext in STILL_EXTENSIONS:
        return OutputSpec(target, "still", ext)
    known = sorted(STILL_EXTENSIONS | ANIMATION_EXTENSIONS | AUDIO_EXTENSIONS)
    raise UsageError(f"unknown output extension {ext or '(none)'!r} in {target!r} "
                     f"(use one of {', '.join(known)}, a pattern like frames/%04d.png, or -)")


# --- atomic files ---------------------------------------------------------------------------

@contextlib.contextmanager
def atomic_path(dest: str | os.PathLike[str]) -> Iterator[str]:
    """A temporary path beside ``dest``; renamed onto ``dest`` only if the block succeeds."""
    dest = Path(dest)
    parent = dest.parent if str(dest.parent) else Path(".")
    if not parent.is_dir():
        raise OutputError(f"{dest}: error: cannot write: directory {parent} does not exist")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}.", suffix=f".tmp{dest.suffix}",
                                   dir=parent)
    except OSError as e:
        raise OutputError(f"{dest}: error: cannot write: {e.strerror or e}") from None
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; a written file gets the usual mode
    try:
        yield tmp
        os.replace(tmp, dest)
    except OSError as e:
        raise OutputError(f"{dest}: error: cannot write: {e.strerror or e}") from None
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)


def _check_writable(dest: str | os.PathLike[str]) -> None:
    """Fail before rendering when ``dest`` clearly cannot be written."""
    dest = Path(dest)
    parent = dest.parent if str(dest.parent) else Path(".")
    if not parent.is_dir():
        raise OutputError(f"{dest}: error: cannot write: directory {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise OutputError(f"{dest}: error: cannot write: directory {parent} is not writable")
    if dest.is_dir():
        raise OutputError(f"{dest}: error: cannot write: is a directory")


def check_target(spec: OutputSpec) -> None:
    if spec.kind in ("still", "gif", "wav"):
        _check_writable(spec.target)
    elif spec.kind == "sequence":
        _check_writable(spec.target % 0)


# --- stills ---------------------------------------------------------------------------------

def _oiio_write(path: str, arr: np.ndarray, fmt_name: str | None = None,
                fast: bool = False) -> None:
    import OpenImageIO as oiio

    h, w, c = arr.shape
    fmt = oiio.FLOAT if arr.dtype == np.float32 else oiio.UINT8
    spec = oiio.ImageSpec(w, h, c, fmt)
    if arr.dtype == np.float32:
        spec.attribute("compression", "zip")
    if fmt_name == "jpeg":
        spec.attribute("Compression", "jpeg:95")
    if fast:
        spec.attribute("png:compressionLevel", 1)
    spec.attribute("Software", "shadertoy-cli")
    out = oiio.ImageOutput.create(path)
    if out is None:
        raise OutputError(f"{path}: error: cannot write: {oiio.geterror()}")
    try:
        if not out.open(path, spec):
            raise OutputError(f"{path}: error: cannot write: {out.geterror()}")
        if not out.write_image(np.ascontiguousarray(arr)):
            raise OutputError(f"{path}: error: cannot write: {out.geterror()}")
    finally:
        out.close()


def write_still(path: str | os.PathLike[str], arr: np.ndarray, *, fast: bool = False) -> None:
    """One frame to ``path``; the format follows the extension. EXR keeps float values.

    ``fast`` trades a few percent of PNG size for speed (zlib level 1), for frame sequences."""
    path = str(path)
    ext = Path(path).suffix.lower()
    if ext == ".exr":
        data = arr.astype(np.float32) if arr.dtype != np.float32 else arr
        if arr.dtype == np.uint8:
            data = arr.astype(np.float32) / 255.0
    elif arr.dtype != np.uint8:
        data = to_rgba8(arr)
    else:
        data = arr
    if ext in (".jpg", ".jpeg"):
        data = data[..., :3]  # JPEG has no alpha; the Image pass's alpha is 1 anyway
    with atomic_path(path) as tmp:
        _oiio_write(tmp, data, "jpeg" if ext in (".jpg", ".jpeg") else None, fast)


def to_rgba8(arr: np.ndarray) -> np.ndarray:
    """Float RGBA to 8-bit as GL converts for an RGBA8 target: round(clamp(v, 0, 1) * 255)."""
    return np.floor(np.clip(arr, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


def png_bytes(arr: np.ndarray) -> bytes:
    """A frame as PNG file bytes (for stdout)."""
    fd, tmp = tempfile.mkstemp(suffix=".png")
    os.close(fd)
    try:
        _oiio_write(tmp, arr if arr.dtype == np.uint8 else to_rgba8(arr))
        return Path(tmp).read_bytes()
    finally:
        os.unlink(tmp)


def read_image(path: str | os.PathLike[str], *, max_side: int | None = None) -> np.ndarray:
    """An image file as an (h, w, c) array (uint8 for 8-bit files, float32 otherwise).

    ``max_side`` refuses larger images before decoding them."""
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(str(path))
    if inp is None:
        raise InputError(f"{path}: error: cannot read image: {oiio.geterror().strip()}")
    try:
        spec = inp.spec()
        if max_side is not None and max(spec.width, spec.height) > max_side:
            raise InputError(f"{path}: error: image is {spec.width}x{spec.height}; at most "
                             f"{max_side} each side")
        fmt = oiio.UINT8 if spec.format == oiio.UINT8 else oiio.FLOAT
        data = inp.read_image(fmt)
        if data is None:
            raise InputError(f"{path}: error: cannot read image: {inp.geterror().strip()}")
    finally:
        inp.close()
    return np.asarray(data).reshape(spec.height, spec.width, spec.nchannels)


# --- GIF --------------------------------------------------------------------------------------

def gif_delays_ms(count: int, fps: float) -> list[int]:
    """Per-frame delays for a GIF at ``fps``: GIF counts in centiseconds, so delays are whole
    multiples of 10 ms chosen so the running total stays on the true timeline (30 fps gives
    30, 30, 40, ... ms) and the animation runs at the right speed."""
    delays = []
    for i in range(count):
        a = round(i * 100.0 / fps)
        b = round((i + 1) * 100.0 / fps)
        delays.append(max(1, b - a) * 10)
    return delays


def quantize_frame(arr: np.ndarray, method: str = "fastoctree", dither: bool = True):
    """An RGB(A) frame as a 256-colour Pillow image: a palette of its own, then (by default)
    Floyd-Steinberg dithering against it. Pillow dithers only when handed a palette, hence the
    two passes; without dither smooth gradients band (measured in bench/bench.py)."""
    from PIL import Image

    rgba = np.ascontiguousarray(arr if arr.dtype == np.uint8 else to_rgba8(arr))
    h, w = rgba.shape[:2]
    if rgba.shape[2] == 4:  # Pillow drops the alpha while decoding: no numpy copy
        img = Image.frombytes("RGB", (w, h), memoryview(rgba).cast("B"), "raw", "RGBX")
    else:
        img = Image.fromarray(rgba[..., :3], "RGB")
    m = {"fastoctree": Image.Quantize.FASTOCTREE, "mediancut": Image.Quantize.MEDIANCUT}[method]
    if not dither:
        return img.quantize(colors=256, method=m)
    # the palette from a quarter-size copy: 1/16 of the pixels, the same colours (bench/bench.py
    # measured less banding on a gradient than a full-size palette, and 30% less time)
    small = img.reduce(4) if min(w, h) >= 128 else img
    pal = small.quantize(colors=256, method=m)
    return img.quantize(palette=pal, dither=Image.Dither.FLOYDSTEINBERG)


class GifWriter:
    """Accumulates quantised frames and writes one looping GIF atomically at ``close()``.

    Frames are quantised as they arrive (see :func:`quantize_frame`), so encoding overlaps with
    the renderer drawing the next frame."""

    def __init__(self, path: str | os.PathLike[str], fps: float):
        self.path = str(path)
        self.fps = fps
        self.frames: list = []

    def add(self, arr: np.ndarray) -> None:
        self.frames.append(quantize_frame(arr))

    def close(self) -> None:
        if not self.frames:
            raise OutputError(f"{self.path}: error: no frames to write")
        delays = gif_delays_ms(len(self.frames), self.fps)
        with atomic_path(self.path) as tmp:
            self.frames[0].save(tmp, format="GIF", save_all=True,
                                append_images=self.frames[1:], duration=delays, loop=0,
                                optimize=False, disposal=1)


# --- sequences and streams ------------------------------------------------------------------

def sequence_path(pattern: str, index: int) -> str:
    return pattern % index


def write_raw(stream: BinaryIO, arr: np.ndarray) -> None:
    """A frame as raw RGBA8 bytes, rows top-first (ffmpeg: -f rawvideo -pix_fmt rgba)."""
    data = arr if arr.dtype == np.uint8 else to_rgba8(arr)
    stream.write(np.ascontiguousarray(data).tobytes())
