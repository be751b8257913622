"""Reading input files within bounds: regular files only, never blocking, sizes capped.

Every file a render or an import decodes (textures, cubemap faces, volumes, ``--stand-in``
images, the site's JSON, TOML manifests, shader sources) is opened here first:

- only a regular file is read: a FIFO, a device (``/dev/zero``), a socket or a directory is
  refused by its ``stat`` before it is opened, and the file is opened non-blocking and checked
  again, so a read can never block on a pipe nor run on forever;
- a file is read to exactly the size ``stat`` gave (a file that grows or shrinks meanwhile is
  refused), and never beyond a cap;
- what an input decodes to (width x height x channels x bytes per channel of a texture, the
  voxels of a volume) is capped by :func:`max_input_bytes`: 1 GiB by default,
  ``$SHADERTOY_MAX_INPUT_BYTES`` overrides it (``64M``, ``2G``, or a number of bytes).

Streams the user names on purpose (``shadertoy import -`` reads standard input, ``import
<(curl ...)`` a pipe) are read by :func:`read_stream`, which gives up when no data comes for
:data:`STREAM_IDLE_S` seconds instead of waiting forever for a writer.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import select
import stat
import time
from typing import BinaryIO, Iterator

from shadertoy_cli.errors import InputError, UsageError

#: the environment variable that overrides :data:`DEFAULT_MAX_INPUT_BYTES`
MAX_INPUT_ENV = "SHADERTOY_MAX_INPUT_BYTES"
#: the most bytes one input may decode to, by default (an 8192x8192 RGBA float texture is 1 GiB)
DEFAULT_MAX_INPUT_BYTES = 1 << 30
#: seconds :func:`read_stream` waits for the next data from a pipe before giving up
STREAM_IDLE_S = 60.0
_SIZE_RE = re.compile(r"^\s*(\d+)\s*([kmgt]?)i?b?\s*$", re.IGNORECASE)
_UNITS = {"": 1, "k": 1 << 10, "m": 1 << 20, "g": 1 << 30, "t": 1 << 40}


def parse_size(text: str) -> int:
    """``"64M"``, ``"2G"``, ``"1048576"`` as a number of bytes (binary units); ValueError else."""
    m = _SIZE_RE.match(text)
    if not m:
        raise ValueError(text)
    return int(m.group(1)) * _UNITS[m.group(2).lower()]


def byte_cap(env: str, default: int, like: str = "64M, 2G") -> int:
    """A cap in bytes from the environment variable ``env`` (``64M``, ``2G`` or a number of
    bytes), else ``default``; a value that is not a size, or not above 0, is a UsageError."""
    value = os.environ.get(env)
    if value is None or not value.strip():
        return default
    try:
        n = parse_size(value)
    except ValueError:
        raise UsageError(f"${env}={value!r} is not a size like {like} or a number "
                         "of bytes") from None
    if n <= 0:
        raise UsageError(f"${env} must be more than 0 bytes")
    return n


def max_input_bytes() -> int:
    """The cap on one input's decoded size: ``$SHADERTOY_MAX_INPUT_BYTES`` or 1 GiB."""
    return byte_cap(MAX_INPUT_ENV, DEFAULT_MAX_INPUT_BYTES)


def format_bytes(n: int) -> str:
    """``n`` bytes for a message: ``"1 GiB"``, ``"64 MiB"``, ``"1500 bytes"``."""
    for unit, size in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= size and n % size == 0:
            return f"{n // size} {unit}"
    return f"{n} bytes"


def check_decoded_size(nbytes: int, what: str, path: str | os.PathLike[str],
                       verb: str = "decodes to") -> None:
    """Refuse an input whose decoded data (``what``: "a 9000x9000 RGBA float image") would be
    over :func:`max_input_bytes` (``verb``: "is" for the file itself)."""
    cap = max_input_bytes()
    if nbytes > cap:
        raise InputError(f"{what} {verb} {nbytes} bytes, over the {format_bytes(cap)} an "
                         f"input may take (set ${MAX_INPUT_ENV} to allow more)", path=path)


def kind_of(mode: int) -> str:
    """What a file of this ``st_mode`` is, for a message ("a FIFO (named pipe)", ...)."""
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISREG(mode):
        return "a regular file"
    return "not a regular file"


def _strerror(e: OSError) -> str:
    if e.errno == errno.ENOENT:
        return "no such file"
    return e.strerror or str(e)


def stat_regular(path: str | os.PathLike[str], what: str = "file") -> os.stat_result:
    """``os.stat`` of ``path`` (through symlinks), refusing anything but a regular file."""
    try:
        st = os.stat(path)
    except OSError as e:
        raise InputError(f"cannot read {what}: {_strerror(e)}", path=path) from None
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"cannot read {what}: {kind_of(st.st_mode)}, not a regular file",
                         path=path)
    return st


@contextlib.contextmanager
def open_regular(path: str | os.PathLike[str], what: str = "file",
                 limit: int | None = None) -> Iterator[tuple[BinaryIO, int]]:
    """``path`` open for reading, and its size: a regular file (checked before and after
    opening, opened non-blocking so that a file swapped for a FIFO cannot block), at most
    ``limit`` bytes."""
    st = stat_regular(path, what)
    if limit is not None and st.st_size > limit:
        raise InputError(f"{what} is {st.st_size} bytes, over the {format_bytes(limit)} "
                         "allowed", path=path)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except OSError as e:
        raise InputError(f"cannot read {what}: {_strerror(e)}", path=path) from None
    f = os.fdopen(fd, "rb", buffering=0)
    try:
        now = os.fstat(fd)
        if not stat.S_ISREG(now.st_mode) or (now.st_dev, now.st_ino) != (st.st_dev, st.st_ino):
            raise InputError(f"cannot read {what}: it changed while being opened", path=path)
        yield f, now.st_size  # type: ignore[misc]
    finally:
        f.close()


def read_exact(f: BinaryIO, count: int, what: str, path: str | os.PathLike[str]) -> bytes:
    """Exactly ``count`` bytes from ``f``; InputError when the file ends first."""
    buf = bytearray(count)
    view = memoryview(buf)
    got = 0
    try:
        while got < count:
            n = f.readinto(view[got:])  # type: ignore[attr-defined]
            if not n:
                raise InputError(f"{what} is truncated: {got} bytes where {count} were expected",
                                 path=path)
            got += n
    except OSError as e:
        raise InputError(f"cannot read {what}: {_strerror(e)}", path=path) from None
    return bytes(buf)


def read_regular(path: str | os.PathLike[str], limit: int, what: str = "file") -> bytes:
    """The whole of the regular file ``path``: exactly the size ``stat`` gave, at most
    ``limit`` bytes."""
    with open_regular(path, what, limit) as (f, size):
        data = read_exact(f, size, what, path)
        if f.read(1):
            raise InputError(f"cannot read {what}: it grew while being read", path=path)
    return data


def read_stream(f: BinaryIO, limit: int, what: str, name: str,
                idle_s: float | None = None) -> bytes:
    """Everything from a pipe, FIFO or terminal (``f``), up to ``limit + 1`` bytes (so a caller
    can tell "over the limit"), giving up when nothing comes for ``idle_s`` seconds
    (:data:`STREAM_IDLE_S`): a FIFO that no process writes to is an error, not a hang."""
    idle = STREAM_IDLE_S if idle_s is None else idle_s
    try:
        fd = f.fileno()
    except (AttributeError, OSError, ValueError):  # an in-memory stream (a test runner's)
        return f.read(limit + 1)
    was_blocking = os.get_blocking(fd)
    os.set_blocking(fd, False)
    chunks: list[bytes] = []
    total = 0
    poller = select.poll()
    poller.register(fd, select.POLLIN | select.POLLHUP | select.POLLERR)
    try:
        last = time.monotonic()
        while total <= limit:
            left = idle - (time.monotonic() - last)
            if left <= 0:
                got = "no data" if not total else f"no more data after {total} bytes"
                raise InputError(f"cannot read {what}: {got} in {idle:g} s (is anything writing "
                                 "to it?)", path=name)
            if not poller.poll(max(1, int(left * 1000))):
                continue
            try:
                chunk = os.read(fd, min(1 << 20, limit + 1 - total))
            except BlockingIOError:
                continue
            except OSError as e:
                raise InputError(f"cannot read {what}: {_strerror(e)}", path=name) from None
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
            last = time.monotonic()
    finally:
        with contextlib.suppress(OSError):
            os.set_blocking(fd, was_blocking)
    return b"".join(chunks)


def is_stream(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a FIFO, pipe or character device (read by :func:`read_stream`)."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return stat.S_ISFIFO(mode) or stat.S_ISCHR(mode)


def within(path: str | os.PathLike[str], folder: str | os.PathLike[str]) -> bool:
    """Whether ``path``, with every symlink resolved, lies inside ``folder`` (also resolved)."""
    real, root = os.path.realpath(path), os.path.realpath(folder)
    return real == root or real.startswith(root.rstrip(os.sep) + os.sep)
