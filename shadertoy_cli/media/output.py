"""Writing frames: PNG / JPEG / EXR stills, animated GIFs, numbered sequences, raw streams.

Nothing GL here: frames arrive as numpy arrays with row 0 at the top. Every file is written to a
temporary file beside its destination and renamed into place, so a failure never leaves a
half-written file and never replaces an existing one.
"""

from __future__ import annotations

import contextlib
import os
import queue
import re
import sys
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO, Iterator

import numpy as np

from shadertoy_cli.errors import InputError, OutputError, UsageError

STILL_EXTENSIONS = {".png", ".exr", ".jpg", ".jpeg"}
ANIMATION_EXTENSIONS = {".gif"}
AUDIO_EXTENSIONS = {".wav"}
#: containers written by media/video.py (its CONTAINERS says what each holds)
VIDEO_EXTENSIONS = {".mp4", ".webm", ".mov", ".mkv"}
_PATTERN_RE = re.compile(r"%0?\d*d")


@dataclass(frozen=True)
class OutputSpec:
    """What ``-o`` asked for."""

    target: str  # a path, a printf pattern, or "-"
    kind: str  # "still" | "gif" | "video" | "sequence" | "stdout" | "wav"
    ext: str  # ".png", ".exr", ".gif", ... ("" for raw stdout)

    @property
    def wants_float(self) -> bool:
        return self.ext == ".exr"

    @property
    def multi_frame(self) -> bool:
        return self.kind in ("gif", "video", "sequence")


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
    if ext in VIDEO_EXTENSIONS:
        return OutputSpec(target, "video", ext)
    if ext in AUDIO_EXTENSIONS:
        return OutputSpec(target, "wav", ext)
    if ext in STILL_EXTENSIONS:
        return OutputSpec(target, "still", ext)
    known = sorted(STILL_EXTENSIONS | ANIMATION_EXTENSIONS | VIDEO_EXTENSIONS | AUDIO_EXTENSIONS)
    raise UsageError(f"unknown output extension {ext or '(none)'!r} in {target!r} "
                     f"(use one of {', '.join(known)}, a pattern like frames/%04d.png, or -)")


# --- atomic files ---------------------------------------------------------------------------

def _missing_folders(parent: Path) -> tuple[Path, list[Path]]:
    """The nearest existing ancestor of ``parent`` (itself when it exists), and the folders
    below it that are missing, outermost first."""
    missing: list[Path] = []
    p = parent
    while not p.exists() and not p.is_symlink() and p != p.parent:
        missing.append(p)
        p = p.parent
    return p, missing[::-1]


def make_folders(dest: str | os.PathLike[str]) -> list[Path]:
    """Make the missing folders of ``dest``'s parent (only those); returns the ones made."""
    dest = Path(dest)
    parent = dest.parent if str(dest.parent) else Path(".")
    _, missing = _missing_folders(parent)
    made = []
    for folder in missing:
        try:
            folder.mkdir()
        except FileExistsError:
            if not folder.is_dir():
                raise OutputError(f"cannot write: cannot make folder {folder}: a file is in "
                                  "the way", path=str(dest)) from None
        except OSError as e:
            raise OutputError(f"cannot write: cannot make folder {folder}: "
                              f"{e.strerror or e}", path=str(dest)) from None
        else:
            made.append(folder)
    return made


@contextlib.contextmanager
def atomic_path(dest: str | os.PathLike[str]) -> Iterator[str]:
    """A temporary path beside ``dest``; renamed onto ``dest`` only if the block succeeds.

    Missing folders on the way to ``dest`` are made first (``-o frames/%04d.png``)."""
    dest = Path(dest)
    parent = dest.parent if str(dest.parent) else Path(".")
    make_folders(dest)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}.", suffix=f".tmp{dest.suffix}",
                                   dir=parent)
    except OSError as e:
        raise OutputError(f"cannot write: {e.strerror or e}", path=dest) from None
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; a written file gets the usual mode
    try:
        yield tmp
        os.replace(tmp, dest)
    except OSError as e:
        raise OutputError(f"cannot write: {e.strerror or e}", path=dest) from None
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)


class AtomicFile:
    """:func:`atomic_path` for a file written over a while (a video, a tiled still): write to
    :attr:`tmp`, then :meth:`commit` renames it onto the destination or :meth:`discard`
    removes it. Either may be called more than once; only the first counts."""

    def __init__(self, dest: str | os.PathLike[str]):
        self._files = contextlib.ExitStack()
        self.tmp = self._files.enter_context(atomic_path(dest))

    def commit(self) -> None:
        self._files.close()

    def discard(self) -> None:
        # leaving atomic_path's block with an exception removes the file unrenamed
        with contextlib.suppress(_Discarded):
            self._files.__exit__(_Discarded, _Discarded(), None)


class _Discarded(Exception):
    """Thrown into atomic_path's block by :meth:`AtomicFile.discard`."""


def _check_writable(dest: str | os.PathLike[str]) -> None:
    """Fail before rendering when ``dest`` clearly cannot be written: its folder, or the
    nearest existing one above the missing folders that writing will make, must be a
    writable directory."""
    dest = Path(dest)
    parent = dest.parent if str(dest.parent) else Path(".")
    existing, missing = _missing_folders(parent)
    if not existing.is_dir():
        what = f"cannot make folder {missing[0]}: " if missing else ""
        raise OutputError(f"cannot write: {what}{existing} is not a directory", path=str(dest))
    if not os.access(existing, os.W_OK):
        what = f"cannot make folder {missing[0]}: " if missing else ""
        raise OutputError(f"cannot write: {what}directory {existing} is not writable",
                          path=str(dest))
    if dest.is_dir():
        raise OutputError("cannot write: is a directory", path=str(dest))


def check_writable(dest: str | os.PathLike[str]) -> None:
    """Fail before rendering when a file at ``dest`` clearly cannot be written."""
    _check_writable(dest)


def check_target(spec: OutputSpec) -> None:
    if spec.kind in ("still", "gif", "video", "wav"):
        _check_writable(spec.target)
    elif spec.kind == "sequence":
        _check_writable(sequence_path(spec.target, 0))


# --- stills ---------------------------------------------------------------------------------

def still_spec(width: int, height: int, channels: int, is_float: bool,
               fmt_name: str | None = None, fast: bool = False) -> Any:
    """The OpenImageIO spec a still is written with (EXR zip-compressed, JPEG at quality 95)."""
    import OpenImageIO as oiio

    spec = oiio.ImageSpec(width, height, channels, oiio.FLOAT if is_float else oiio.UINT8)
    if is_float:
        spec.attribute("compression", "zip")
    if fmt_name == "jpeg":
        spec.attribute("Compression", "jpeg:95")
    if fast:
        spec.attribute("png:compressionLevel", 1)
    spec.attribute("Software", "shadertoy-cli")
    return spec


def _oiio_write(path: str, arr: np.ndarray, fmt_name: str | None = None,
                fast: bool = False) -> None:
    import OpenImageIO as oiio

    h, w, c = arr.shape
    spec = still_spec(w, h, c, arr.dtype == np.float32, fmt_name, fast)
    out = oiio.ImageOutput.create(path)
    if out is None:
        raise OutputError(f"cannot write: {oiio.geterror()}", path=path)
    try:
        if not out.open(path, spec):
            raise OutputError(f"cannot write: {out.geterror()}", path=path)
        if not out.write_image(np.ascontiguousarray(arr)):
            raise OutputError(f"cannot write: {out.geterror()}", path=path)
    finally:
        out.close()


def still_data(arr: np.ndarray, ext: str) -> np.ndarray:
    """A frame as a still of extension ``ext`` stores it: float for EXR (uint8 scaled to 0..1),
    RGBA8 otherwise, and no alpha in a JPEG (the Image pass's alpha is 1 anyway)."""
    if ext == ".exr":
        data = arr.astype(np.float32) if arr.dtype != np.float32 else arr
        if arr.dtype == np.uint8:
            data = arr.astype(np.float32) / 255.0
    elif arr.dtype != np.uint8:
        data = to_rgba8(arr)
    else:
        data = arr
    return data[..., :3] if ext in (".jpg", ".jpeg") else data


def write_still(path: str | os.PathLike[str], arr: np.ndarray, *, fast: bool = False) -> None:
    """One frame to ``path``; the format follows the extension. EXR keeps float values.

    ``fast`` trades a few percent of PNG size for speed (zlib level 1), for frame sequences."""
    path = str(path)
    ext = Path(path).suffix.lower()
    data = still_data(arr, ext)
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
        raise InputError(f"cannot read image: {oiio.geterror().strip()}", path=path)
    try:
        spec = inp.spec()
        if max_side is not None and max(spec.width, spec.height) > max_side:
            raise InputError(f"image is {spec.width}x{spec.height}; at most {max_side} each "
                             "side", path=path)
        fmt = oiio.UINT8 if spec.format == oiio.UINT8 else oiio.FLOAT
        data = inp.read_image(fmt)
        if data is None:
            raise InputError(f"cannot read image: {inp.geterror().strip()}", path=path)
    finally:
        inp.close()
    return np.asarray(data).reshape(spec.height, spec.width, spec.nchannels)


# --- GIF --------------------------------------------------------------------------------------

def gif_delays_ms(count: int, fps: float) -> list[int]:
    """Per-frame delays for a GIF at ``fps``: GIF counts in centiseconds, so delays are whole
    multiples of 10 ms chosen so the running total stays on the true timeline (30 fps gives
    30, 30, 40, ... ms) and the animation runs at the right speed."""
    return [_frame_delay_ms(i, fps) for i in range(count)]


def _frame_delay_ms(i: int, fps: float) -> int:
    return max(1, round((i + 1) * 100.0 / fps) - round(i * 100.0 / fps)) * 10


def quantize_frame(arr: np.ndarray, method: str = "fastoctree", dither: bool = True):
    """An RGB(A) frame as a 256-colour Pillow image: a palette of its own, then (by default)
    Floyd-Steinberg dithering against it. Pillow dithers only when handed a palette, hence the
    two passes; without dither smooth gradients band (measured in bench/bench.py)."""
    from PIL import Image

    rgba = np.ascontiguousarray(arr if arr.dtype == np.uint8 else to_rgba8(arr))
    h, w = rgba.shape[:2]
    if rgba.shape[2] == 4:  # Pillow drops the alpha while decoding: no numpy copy
        img = Image.frombytes("RGB", (w, h), memoryview(rgba.data).cast("B"), "raw", "RGBX")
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


#: The niceness of the thread that encodes frames (Linux). On a CPU renderer such as llvmpipe the
#: draw and the encoder share the cores; at equal priority the encoder preempts a rasterizer
#: thread mid-pass and the whole pass waits for it (docs/bench.md measures this). Lower priority
#: lets the encoder fill the time the draw leaves; on a GPU it changes nothing.
ENCODER_NICE = 10
#: Frames waiting for the encoder thread before :meth:`FrameWriter.add` blocks.
ENCODER_QUEUE = 2


class FrameWriter:
    """Frames in, files out: a base that encodes on a thread of its own.

    :meth:`add` hands a frame over and returns at once (blocking only while
    :data:`ENCODER_QUEUE` frames wait), so the caller goes back to the renderer for the next
    frame while this one is encoded. An error in the encoder comes back from the next
    :meth:`add` or from :meth:`close`. Use it as a context manager: leaving the block normally
    closes it, leaving on an exception abandons the output and writes nothing more."""

    def __init__(self) -> None:
        self.written: list[str] = []  # the files written, once closed
        self._queue: queue.Queue = queue.Queue(ENCODER_QUEUE)
        self._error: BaseException | None = None
        self._aborted = False
        self._thread = threading.Thread(target=self._run, name="shadertoy-encode", daemon=True)
        self._thread.start()

    def _encode(self, arr: np.ndarray) -> None:  # pragma: no cover - subclasses
        raise NotImplementedError

    def _finish(self) -> None:
        """Runs on the caller's thread at :meth:`close`, after the last frame is encoded."""

    def _run(self) -> None:
        if sys.platform.startswith("linux"):  # there, niceness is per thread
            with contextlib.suppress(OSError):
                os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), ENCODER_NICE)
        while True:
            arr = self._queue.get()
            if arr is None:
                return
            if self._error is None and not self._aborted:
                try:
                    self._encode(arr)
                except BaseException as e:  # handed to the caller's thread
                    self._error = e

    def _raise(self) -> None:
        if self._error is not None:
            e, self._error = self._error, None
            raise e

    def add(self, arr: np.ndarray) -> None:
        """Queue one frame; the array must not be changed afterwards."""
        self._raise()
        self._queue.put(arr)

    def _stop(self) -> None:
        if self._thread.is_alive():
            self._queue.put(None)
            self._thread.join()

    def close(self) -> None:
        """Encode what is queued, then write the output."""
        self._stop()
        self._raise()
        self._finish()

    def abort(self) -> None:
        """Stop without writing anything more (what is queued is dropped)."""
        self._aborted = True
        self._stop()

    def __enter__(self) -> "FrameWriter":
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


class GifWriter(FrameWriter):
    """A looping GIF, encoded as the frames arrive and written atomically at :meth:`close`.

    Each frame is quantised (:func:`quantize_frame`) and LZW-encoded (Pillow's GIF encoder) as
    soon as the next frame fixes its delay, so no encoding piles up at the end. A frame equal to
    the one before lengthens that frame's delay instead; a frame that changes only in part is
    stored as the rectangle that changed (the rest stays on screen: disposal 1). Delays are
    whole centiseconds that keep to the true timeline (:func:`gif_delays_ms`)."""

    def __init__(self, path: str | os.PathLike[str], fps: float):
        self.path = str(path)
        self.fps = fps
        self.count = 0  # frames encoded
        self.chunks: list[bytes] = []
        self._header: list[bytes] | None = None
        self._last: np.ndarray | None = None  # the last distinct frame, as given
        self._pending: tuple | None = None  # (image, offset, first frame, last frame + 1)
        super().__init__()

    def _encode(self, arr: np.ndarray) -> None:
        i = self.count
        self.count += 1
        last = self._last
        if last is not None and last.shape != arr.shape:
            raise OutputError(f"frame {i} is {arr.shape[1]}x{arr.shape[0]}, the GIF is "
                              f"{last.shape[1]}x{last.shape[0]}", path=self.path)
        box = _changed_box(last, arr)
        if box is None:  # the same picture: the frame on screen stays longer
            assert self._pending is not None  # there was a frame before it
            self._pending = self._pending[:3] + (i + 1,)
            return
        y0, y1, x0, x1 = box
        image = quantize_frame(arr[y0:y1, x0:x1])
        self._flush()
        self._pending = (image, (x0, y0), i, i + 1)
        self._last = arr

    def _flush(self) -> None:
        from PIL import GifImagePlugin

        if self._pending is None:
            return
        image, offset, first, end = self._pending
        if self._header is None:  # the first frame is whole: it sets the canvas
            self._header = GifImagePlugin.getheader(image, info={"loop": 0})[0]
        delay = sum(_frame_delay_ms(i, self.fps) for i in range(first, end))
        self.chunks.extend(gif_frame_bytes(image, offset, delay))
        self._pending = None

    def _finish(self) -> None:
        if not self.count:
            raise OutputError("no frames to write", path=self.path)
        self._flush()
        assert self._header is not None
        with atomic_path(self.path) as tmp:
            with open(tmp, "wb") as f:
                f.writelines(self._header)
                f.writelines(self.chunks)
                f.write(b";")  # the GIF trailer
        self.written.append(self.path)


def gif_frame_bytes(image, offset: tuple[int, int] = (0, 0), delay_ms: int = 0) -> list[bytes]:
    """One quantised frame as GIF blocks (graphic control, descriptor, its own colour table,
    LZW data), placed at ``offset`` over what is on screen (disposal 1)."""
    from PIL import GifImagePlugin

    return GifImagePlugin.getdata(image, offset, duration=delay_ms, disposal=1,
                                  include_color_table=True)


def _changed_box(before: np.ndarray | None, after: np.ndarray) -> tuple[int, int, int, int] | None:
    """The rows y0:y1 and columns x0:x1 holding every pixel that differs, None when none does
    (the whole frame when there is nothing before)."""
    h, w = after.shape[:2]
    if before is None:
        return 0, h, 0, w
    if after.dtype == np.uint8 and after.shape[2] == 4:  # a pixel as one uint32: 20x faster
        before, after = (np.ascontiguousarray(a).view(np.uint32)[..., 0] for a in (before, after))
    diff = before != after
    if diff.ndim == 3:
        diff = diff.any(axis=2)
    rows = np.flatnonzero(diff.any(axis=1))
    if not rows.size:
        return None
    cols = np.flatnonzero(diff[rows[0]:rows[-1] + 1].any(axis=0))
    return int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1


# --- sequences and streams ------------------------------------------------------------------

def sequence_path(pattern: str, index: int) -> str:
    return pattern % index


class SequenceWriter(FrameWriter):
    """Numbered stills from a printf pattern (``out/%04d.png``), numbered from ``first`` (the
    global frame number of the first frame), each written atomically as it arrives (PNG at zlib
    level 1: these are intermediates for ffmpeg)."""

    def __init__(self, pattern: str, first: int = 0):
        self.pattern = pattern
        self.first = first
        super().__init__()

    def _encode(self, arr: np.ndarray) -> None:
        path = sequence_path(self.pattern, self.first + len(self.written))
        write_still(path, arr, fast=True)
        self.written.append(path)


def write_raw(stream: BinaryIO, arr: np.ndarray) -> None:
    """A frame as raw RGBA8 bytes, rows top-first (ffmpeg: -f rawvideo -pix_fmt rgba)."""
    data = arr if arr.dtype == np.uint8 else to_rgba8(arr)
    stream.write(np.ascontiguousarray(data).tobytes())
