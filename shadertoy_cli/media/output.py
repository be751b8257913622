"""Writing frames: PNG / JPEG / EXR stills, animated GIFs, numbered sequences, raw streams.

Nothing GL here: frames arrive as numpy arrays with row 0 at the top. Every file is written to a
temporary file beside its destination and renamed into place, so a failure never leaves a
half-written file and never replaces an existing one. A destination that is a symlink is
written through: the file it leads to is replaced, the link stays (:mod:`.files`).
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
from typing import Any, BinaryIO, Iterable, Iterator

import numpy as np

from shadertoy_cli.errors import InputError, OutputError, UsageError
from shadertoy_cli.media import files, reading
from shadertoy_cli.media.files import is_pattern  # noqa: F401 (used by callers as output.is_pattern)

STILL_EXTENSIONS = {".png", ".exr", ".jpg", ".jpeg"}
ANIMATION_EXTENSIONS = {".gif"}
AUDIO_EXTENSIONS = {".wav"}
#: a frame-sequence pattern's one integer field: %d, %4d, %04d
#: the most frames a sequence holds (the longest file name is checked with the last one)
MAX_SEQUENCE_FRAMES = 100_000
#: containers written by media/video.py (its CONTAINERS says what each holds)
VIDEO_EXTENSIONS = {".mp4", ".webm", ".mov", ".mkv"}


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

    @property
    def encoded_by_oiio(self) -> bool:
        """Its frames are encoded with OpenImageIO: a still, a sequence, PNGs to stdout."""
        return self.kind in ("still", "sequence") or (self.kind == "stdout" and bool(self.ext))


def import_encoder(spec: OutputSpec) -> None:
    """Import the library that will encode ``spec``'s frames now, not at the first frame: the
    CLI calls it while the GL worker makes its context, which the import then overlaps
    (OpenImageIO's import measured 25-35 ms on the 2-core machine)."""
    if spec.encoded_by_oiio:
        import OpenImageIO  # noqa: F401


def parse_output(target: str, *, animated: bool = False) -> OutputSpec:
    """Classify an output target by its extension (and printf pattern)."""
    if target == "-":
        return OutputSpec("-", "stdout", "" if animated else ".png")
    ext = Path(target).suffix.lower()
    if is_pattern(target):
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


def remove_empty(folders: list[Path]) -> None:
    """Remove the folders ``make_folders`` made for an output that was abandoned, innermost
    first, where they are still empty."""
    for folder in reversed(folders):
        with contextlib.suppress(OSError):
            folder.rmdir()


@contextlib.contextmanager
def atomic_path(dest: str | os.PathLike[str]) -> Iterator[str]:
    """A temporary path beside ``dest``; renamed onto ``dest`` only if the block succeeds
    (see :class:`~shadertoy_cli.media.files.AtomicFile`).

    Missing folders on the way to ``dest`` are made first (``-o frames/%04d.png``)."""
    make_folders(dest)
    f = files.AtomicFile(dest)
    try:
        yield f.path
    except OSError as e:
        f.discard()
        raise OutputError(f"cannot write: {e.strerror or e}", path=dest) from None
    except BaseException:
        f.discard()
        raise
    f.commit()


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
    writable directory. A symlink is checked where it leads (:func:`files.resolve_output`)."""
    given = dest
    dest = files.resolve_output(dest)
    if dest != Path(given):
        files.check_name(given)
    parent = dest.parent if str(dest.parent) else Path(".")
    existing, missing = _missing_folders(parent)
    if not existing.is_dir():
        what = f"cannot make folder {missing[0]}: " if missing else ""
        raise OutputError(f"cannot write: {what}{existing} is not a directory", path=str(given))
    if not os.access(existing, os.W_OK):
        what = f"cannot make folder {missing[0]}: " if missing else ""
        raise OutputError(f"cannot write: {what}directory {existing} is not writable",
                          path=str(given))
    files.check_name(dest)
    files.check_replaceable(given)


def check_writable(dest: str | os.PathLike[str]) -> None:
    """Fail before rendering when a file at ``dest`` clearly cannot be written."""
    _check_writable(dest)


def check_target(spec: OutputSpec, last_index: int = MAX_SEQUENCE_FRAMES - 1) -> None:
    """Fail before rendering when the output cannot be written (a missing or read-only folder,
    a name too long, a directory or device in the way)."""
    if spec.kind in ("still", "gif", "video", "wav"):
        _check_writable(spec.target)
    elif spec.kind == "sequence":
        _check_writable(sequence_path(spec.target, 0))
        files.check_name(sequence_path(spec.target, last_index))


# --- stills ---------------------------------------------------------------------------------

def still_spec(width: int, height: int, channels: int, is_float: bool,
               fmt_name: str | None = None, fast: bool = False) -> Any:
    """The OpenImageIO spec a still is written with (EXR zip-compressed, JPEG at quality 95).

    No wall clock: OpenImageIO stamps an EXR with the time of writing (its ``capDate``
    header attribute) unless ``DateTime`` is set, and an empty one is left out, so the same
    frame always gives the same bytes (PNG and JPEG carry no time)."""
    import OpenImageIO as oiio

    spec = oiio.ImageSpec(width, height, channels, oiio.FLOAT if is_float else oiio.UINT8)
    if is_float:
        spec.attribute("compression", "zip")
    if fmt_name == "jpeg":
        spec.attribute("Compression", "jpeg:95")
    if fast:
        spec.attribute("png:compressionLevel", 1)
    spec.attribute("Software", "shadertoy-cli")
    spec.attribute("DateTime", "")
    return spec


#: Bytes of rows converted and handed to OpenImageIO at once. OpenImageIO holds several times
#: what one call is given (a whole RGBA8 PNG given at once measured 10 copies of the frame, as
#: float, in the writing process), so a still is written a few MiB of rows at a time.
CHUNK_BYTES = 4 << 20


def _jpeg(ext: str) -> bool:
    return ext in (".jpg", ".jpeg")


def _oiio_write(path: str, arr: np.ndarray, ext: str, fast: bool = False) -> None:
    """Encode ``arr`` into the file ``path`` as a still of extension ``ext`` stores it
    (:func:`still_data`), converted and written :data:`CHUNK_BYTES` of rows at a time: memory
    holds the frame and one chunk, whatever the format."""
    import OpenImageIO as oiio

    h, w = arr.shape[:2]
    first = still_data(arr[:1], ext)
    spec = still_spec(w, h, first.shape[2], first.dtype == np.float32,
                      "jpeg" if _jpeg(ext) else None, fast)
    out = oiio.ImageOutput.create(path)
    if out is None:
        raise OutputError(f"cannot write: {oiio.geterror()}", path=path)
    try:
        if not out.open(path, spec):
            raise OutputError(f"cannot write: {out.geterror()}", path=path)
        step = max(1, CHUNK_BYTES // max(1, first[0].nbytes))
        for y in range(0, h, step):
            data = np.ascontiguousarray(still_data(arr[y:y + step], ext))
            if not out.write_scanlines(y, y + len(data), 0, data):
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
    return data[..., :3] if _jpeg(ext) else data


def write_still(path: str | os.PathLike[str], arr: np.ndarray, *, fast: bool = False) -> None:
    """One frame to ``path``; the format follows the extension. EXR keeps float values.

    ``fast`` trades a few percent of PNG size for speed (zlib level 1), for frame sequences."""
    path = str(path)
    ext = Path(path).suffix.lower()
    with atomic_path(path) as tmp:
        _oiio_write(tmp, arr, ext, fast)


def _encode_still(path: str, arr: np.ndarray, *, fast: bool = False,
                  ext: str | None = None) -> None:
    """Encode one frame into the file ``path`` (in the format of ``ext``, else of its own
    extension), not atomically: for a temporary file the caller renames."""
    _oiio_write(path, arr, ext or Path(path).suffix.lower(), fast)


def to_rgba8(arr: np.ndarray) -> np.ndarray:
    """Float RGBA to 8-bit as GL converts for an RGBA8 target: round(clamp(v, 0, 1) * 255)."""
    return np.floor(np.clip(arr, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


def png_bytes(arr: np.ndarray) -> bytes:
    """A frame as PNG file bytes (for stdout)."""
    fd, tmp = tempfile.mkstemp(suffix=".png")
    os.close(fd)
    try:
        _oiio_write(tmp, arr, ".png")
        return Path(tmp).read_bytes()
    finally:
        os.unlink(tmp)


def read_image(path: str | os.PathLike[str], *, max_side: int | None = None,
               unassociated: bool = False) -> np.ndarray:
    """An image file as an (h, w, c) array (uint8 for 8-bit files, float32 otherwise).
    ``unassociated``: the colour as the file stores it, not multiplied by its alpha
    (OpenImageIO's default for PNG and the like), as a browser decodes a texture for WebGL.

    Only a regular file is read (a FIFO or device is refused, see :mod:`.reading`); an image
    wider or taller than ``max_side``, or decoding to more than
    :func:`~.reading.max_input_bytes`, is refused from its header, before it is decoded. Every
    failure is one line of ours naming the file (the decoder's own words in brackets)."""
    import OpenImageIO as oiio

    st = reading.stat_regular(path, "image")
    reading.check_decoded_size(st.st_size, "the file", path, verb="is")
    config = oiio.ImageSpec()
    if unassociated:
        config.attribute("oiio:UnassociatedAlpha", 1)
    with _quiet_stderr() as said:
        inp = oiio.ImageInput.open(str(path), config)
    if inp is None:
        raise InputError(f"cannot read image: {_decoder_words(oiio.geterror(), said)}",
                         path=path)
    try:
        spec = inp.spec()
        if max_side is not None and max(spec.width, spec.height) > max_side:
            raise InputError(f"image is {spec.width}x{spec.height}; at most {max_side} each "
                             "side", path=path)
        fmt = oiio.UINT8 if spec.format == oiio.UINT8 else oiio.FLOAT
        nbytes = spec.width * spec.height * spec.nchannels * (1 if fmt == oiio.UINT8 else 4)
        reading.check_decoded_size(nbytes, f"a {spec.width}x{spec.height} image of "
                                   f"{spec.nchannels} channels", path)
        with _quiet_stderr() as said:
            data = inp.read_image(fmt)
        if data is None or inp.has_error:
            raise InputError(f"cannot read image: corrupt or truncated "
                             f"({_decoder_words(inp.geterror(), said)})", path=path)
    finally:
        inp.close()
    return np.asarray(data).reshape(spec.height, spec.width, spec.nchannels)


def _decoder_words(error: str, said: list[str]) -> str:
    """A decoder's complaint as one line: its first line, or what it printed itself."""
    for text in (error, *said):
        for line in text.splitlines():
            line = re.sub(r"^(?:libpng error|PNG read error):\s*", "", line.strip())
            if line:
                return line
    return "unknown error"


_STDERR_LOCK = threading.Lock()


@contextlib.contextmanager
def _quiet_stderr() -> Iterator[list[str]]:
    """Catch what C libraries print on file descriptor 2 while the block runs (libpng writes
    "libpng error: ..." there itself); the text is handed back for the message."""
    said: list[str] = []
    try:
        fd = sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):  # no real stderr (a test runner's buffer)
        fd = 2
    with _STDERR_LOCK:
        try:
            saved = os.dup(fd)
        except OSError:
            yield said
            return
        with tempfile.TemporaryFile() as catch:
            with contextlib.suppress(Exception):
                sys.stderr.flush()
            os.dup2(catch.fileno(), fd)
            try:
                yield said
            finally:
                os.dup2(saved, fd)
                os.close(saved)
                catch.seek(0)
                said.append(catch.read(4096).decode("utf-8", "replace"))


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
        """Encode what is queued, then write the output; on a failure, remove what this
        writer had begun (:meth:`_discard`)."""
        try:
            self._stop()
            self._raise()
            self._finish()
        except BaseException:
            self._discard()
            raise

    def abort(self) -> None:
        """Stop without writing anything more (what is queued is dropped), and remove what
        this writer had begun."""
        self._aborted = True
        self._stop()
        self._discard()

    def _discard(self) -> None:
        """Remove what a failed or aborted output had begun (nothing, by default)."""

    def __enter__(self) -> "FrameWriter":
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


#: the longest one GIF frame may show: its delay is a 16-bit count of centiseconds
MAX_GIF_DELAY_MS = 65535 * 10


class GifWriter(FrameWriter):
    """A looping GIF, encoded as the frames arrive and streamed to a temporary file beside
    ``path`` that replaces ``path`` only at :meth:`close` (an abandoned GIF leaves nothing).

    Each frame is quantised (:func:`quantize_frame`) and LZW-encoded (Pillow's GIF encoder) as
    soon as the next frame fixes its delay, and written out at once: memory holds one frame or
    two, however long the GIF. A frame equal to the one before lengthens that frame's delay
    instead (up to the 655.35 s a GIF delay can say; then a one-pixel frame that changes
    nothing carries the rest); a frame that changes only in part is stored as the rectangle
    that changed (the rest stays on screen: disposal 1). Delays are whole centiseconds that
    keep to the true timeline (:func:`gif_delays_ms`)."""

    def __init__(self, path: str | os.PathLike[str], fps: float):
        self.path = str(path)
        self.fps = fps
        self.count = 0  # frames encoded
        self._file: files.AtomicFile | None = None  # made, with its folders, at the first write
        self._made: list[Path] = []  # folders made for it (removed again if it is abandoned)
        self._out: Any = None  # the open temporary file, from the first frame on
        self._header = False
        self._last: np.ndarray | None = None  # the last distinct frame, as given
        self._pending: tuple | None = None  # (image, offset, first frame, last frame + 1)
        super().__init__()

    def _delay(self, first: int, end: int) -> int:
        return sum(_frame_delay_ms(i, self.fps) for i in range(first, end))

    def _encode(self, arr: np.ndarray) -> None:
        i = self.count
        self.count += 1
        last = self._last
        if last is not None and last.shape != arr.shape:
            raise OutputError(f"frame {i} is {arr.shape[1]}x{arr.shape[0]}, the GIF is "
                              f"{last.shape[1]}x{last.shape[0]}", path=self.path)
        box = _changed_box(last, arr)
        if box is None:  # the same picture: the frame on screen stays longer
            assert self._pending is not None
            if self._delay(self._pending[2], i + 1) <= MAX_GIF_DELAY_MS:
                self._pending = self._pending[:3] + (i + 1,)
                return
            box = (0, 1, 0, 1)  # a delay GIF cannot hold: go on with a pixel left as it was
        y0, y1, x0, x1 = box
        image = quantize_frame(arr[y0:y1, x0:x1])
        self._flush()
        self._pending = (image, (x0, y0), i, i + 1)
        self._last = arr

    def _write(self, chunks: Iterable[bytes]) -> None:
        try:
            if self._out is None:
                self._made = make_folders(self.path)
                self._file = files.AtomicFile(self.path)
                self._out = open(self._file.path, "wb")
            self._out.writelines(chunks)
        except OSError as e:
            raise OutputError(f"cannot write: {e.strerror or e}", path=self.path) from None

    def _flush(self) -> None:
        from PIL import GifImagePlugin

        if self._pending is None:
            return
        image, offset, first, end = self._pending
        if not self._header:  # the first frame is whole: it sets the canvas
            self._write(GifImagePlugin.getheader(image, info={"loop": 0})[0])
            self._header = True
        self._write(gif_frame_bytes(image, offset, self._delay(first, end)))
        self._pending = None

    def _finish(self) -> None:
        if not self.count:
            self._discard()
            raise OutputError("no frames to write", path=self.path)
        try:
            self._flush()
            self._write([b";"])  # the GIF trailer
            self._out.close()
        except OSError as e:
            self._discard()
            raise OutputError(f"cannot write: {e.strerror or e}", path=self.path) from None
        except BaseException:
            self._discard()
            raise
        assert self._file is not None
        self._file.commit()
        self.written.append(self.path)

    def _discard(self) -> None:
        if self._out is not None:
            with contextlib.suppress(OSError):
                self._out.close()
        if self._file is not None:
            self._file.discard()
        remove_empty(self._made)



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
    """Frame ``index`` of ``pattern``: its file name's integer field filled in (the folder's
    name is taken as written, % and all)."""
    head, name = os.path.split(pattern)
    return os.path.join(head, name % index)


class SequenceWriter(FrameWriter):
    """Numbered stills from a printf pattern (``out/%04d.png``), numbered from ``first`` (the
    global frame number of the first frame; PNG at zlib level 1: these are intermediates for
    ffmpeg), written as a whole or not at all.

    Each frame is written to a temporary file beside its name as it arrives; :meth:`close`
    renames them all into place, in order. A render that fails or is interrupted part-way
    removes its temporary files and leaves the folder as it was: no frame of the interrupted
    run, and every older file untouched (docs/limits.md). A subclass that receives frames in
    another form (the farm's encoded files) overrides :meth:`_write_file`."""

    def __init__(self, pattern: str, first: int = 0):
        self.pattern = pattern
        self.first = first
        self._pending: list[files.AtomicFile] = []
        self._made: list[Path] = []  # folders made for it (removed again if it is abandoned)
        super().__init__()

    def _write_file(self, path: str, item: Any) -> None:
        """Write one frame into the temporary file ``path``."""
        _encode_still(path, item, fast=True)

    def _encode(self, item: Any) -> None:
        path = sequence_path(self.pattern, self.first + len(self._pending))
        self._made += make_folders(path)
        f = files.AtomicFile(path)
        self._pending.append(f)  # before writing: abort removes it whatever happens
        self._write_file(f.path, item)

    def _finish(self) -> None:
        for f in self._pending:
            try:
                f.commit()
            except OutputError as e:
                self._discard()
                done = (f"frames {sequence_path(self.pattern, self.first)} to "
                        f"{self.written[-1]} were written, the rest were not"
                        if self.written else "no frame was written")
                raise OutputError(f"{e.message} ({done})", path=e.path) from None
            self.written.append(str(f.dest))

    def _discard(self) -> None:
        for f in self._pending:
            if not f.done:
                f.discard()
        if not self.written:
            remove_empty(self._made)



def write_raw(stream: BinaryIO, arr: np.ndarray) -> None:
    """A frame as raw RGBA8 bytes, rows top-first (ffmpeg: -f rawvideo -pix_fmt rgba)."""
    data = arr if arr.dtype == np.uint8 else to_rgba8(arr)
    stream.write(np.ascontiguousarray(data).tobytes())
