"""Output files on disk: names that fit, temporary files renamed into place, advisory locks.

- A name is checked against the file system's limit (``NAME_MAX``, 255 bytes on Linux) before
  anything is rendered, and a temporary name beside it always fits, however long the name.
- :class:`AtomicFile` is a temporary file beside its destination that becomes the destination
  only on :meth:`~AtomicFile.commit` (:func:`shadertoy_cli.media.output.atomic_path` is the
  context-manager form). A destination that exists and is not a regular file (a character
  device, a FIFO, a socket) is refused: renaming onto it would replace ``/dev/null`` with a file.
- A destination that is a symlink is written through, as ``cp`` and ffmpeg do
  (:func:`resolve_output`): the temporary file goes beside the file the link leads to and is
  renamed onto that, so the link stays a link. A file replaced keeps its permission bits.
- :func:`output_lock` holds an advisory lock (``flock``) on ``.<name>.lock`` beside an output
  (beside the file it resolves to) while it is written, so two renders to the same output (a
  frame-sequence pattern above all, or one file reached by two names) cannot interleave: the
  second is refused with the first one's process id.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import os
import re
import stat
import sys
import tempfile
from pathlib import Path
from typing import Iterator

from shadertoy_cli.errors import OutputError, UsageError

#: the longest file name, in bytes, where the file system does not say (Linux, macOS: 255)
NAME_MAX = 255
#: characters ``tempfile`` adds to a prefix
_RANDOM = 8


def name_max(folder: str | os.PathLike[str]) -> int:
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):
        return NAME_MAX


def parent_of(dest: str | os.PathLike[str]) -> Path:
    parent = Path(dest).parent
    return parent if str(parent) else Path(".")


def check_name(dest: str | os.PathLike[str]) -> None:
    """Refuse a file name longer than its file system allows, in one line."""
    name = os.fsencode(Path(dest).name)
    limit = name_max(parent_of(dest)) if parent_of(dest).is_dir() else NAME_MAX
    if len(name) > limit:
        raise OutputError(f"cannot write: the file name is {len(name)} bytes long; the file "
                          f"system allows at most {limit}", path=dest)


def temp_prefix(name: str, suffix: str = "", limit: int = NAME_MAX) -> str:
    """A prefix for a temporary file beside ``name``: ``.<name>.``, with ``name`` cut short
    enough that the prefix, ``tempfile``'s random characters and ``suffix`` fit in ``limit``
    bytes."""
    room = limit - _RANDOM - len(os.fsencode(suffix)) - 2
    raw = os.fsencode(name)
    if len(raw) > room:
        digest = hashlib.sha1(raw).hexdigest()[:8]
        raw = raw[:max(0, room - 9)] + b"~" + digest.encode()
    return "." + os.fsdecode(raw) + "."


def resolve_output(dest: str | os.PathLike[str]) -> Path:
    """Where writing ``dest`` lands: ``dest`` itself, or, when it is a symlink, the file the
    chain of links leads to (for a dangling link, the path it names). A link whose target's
    folder does not exist, or a loop of links, is refused in one line naming ``dest``."""
    p = Path(dest)
    try:
        if not stat.S_ISLNK(os.lstat(p).st_mode):
            return p
    except OSError:  # not there, or a name too long: the other checks say so
        return p
    target = Path(os.path.realpath(p))
    if os.path.islink(target):  # realpath stops where the links go round in a loop
        raise OutputError("cannot write: a loop of symlinks", path=dest)
    if not os.path.isdir(target.parent):
        raise OutputError(f"cannot write: it is a symlink to {target}, and folder "
                          f"{target.parent} does not exist", path=dest)
    return target


def check_replaceable(dest: str | os.PathLike[str]) -> None:
    """Refuse a destination that exists and is not a regular file (or a symlink to one)."""
    try:
        st = os.stat(dest)
    except FileNotFoundError:
        return
    except OSError as e:
        raise OutputError(f"cannot write: {e.strerror or e}", path=dest) from None
    if stat.S_ISDIR(st.st_mode):
        raise OutputError("cannot write: is a directory", path=dest)
    if not stat.S_ISREG(st.st_mode):
        from shadertoy_cli.media.reading import kind_of

        raise OutputError(f"cannot write: is {kind_of(st.st_mode)}, not a regular file; "
                          "refusing to replace it (-o - writes to standard output)", path=dest)


def _umask_mode(mode: int) -> int:
    umask = os.umask(0)
    os.umask(umask)
    return mode & ~umask


def _new_mode(target: Path) -> int:
    """The mode a file written at ``target`` gets: that of the regular file it replaces (its
    permission bits, never widened to the umask's), else the umask's 0666."""
    try:
        st = os.stat(target)
    except OSError:
        return _umask_mode(0o666)
    return stat.S_IMODE(st.st_mode) & 0o777 if stat.S_ISREG(st.st_mode) else _umask_mode(0o666)


class AtomicFile:
    """A temporary file beside ``dest`` (``path``) that :meth:`commit` renames onto ``dest``
    and :meth:`discard` removes; ``dest`` is untouched until the commit.

    When ``dest`` is a symlink, :attr:`target` is the file it leads to
    (:func:`resolve_output`): the temporary file is made beside that and renamed onto it, and
    the link stays. ``dest`` is what messages name."""

    def __init__(self, dest: str | os.PathLike[str]):
        self.dest = Path(dest)
        self.target = resolve_output(dest)
        parent = parent_of(self.target)
        if not parent.is_dir():
            raise OutputError(f"cannot write: directory {parent} does not exist", path=dest)
        check_name(dest)
        check_name(self.target)
        check_replaceable(dest)
        suffix = f".tmp{self.dest.suffix}"  # the extension last: writers choose the format by it
        try:
            fd, tmp = tempfile.mkstemp(prefix=temp_prefix(self.target.name, suffix,
                                                          name_max(parent)),
                                       suffix=suffix, dir=parent)
        except OSError as e:
            raise OutputError(f"cannot write: {e.strerror or e}", path=dest) from None
        os.close(fd)
        self.path = tmp
        # mkstemp makes 0600: a new file gets the umask's mode, a replaced one keeps its own
        os.chmod(tmp, _new_mode(self.target))
        self.done = False

    def commit(self) -> None:
        """Rename the temporary file onto the destination (the file a link leads to)."""
        try:
            check_replaceable(self.dest)
            if resolve_output(self.dest) != self.target:
                raise OutputError("cannot write: the symlink was changed while the output was "
                                  "written", path=self.dest)
            os.replace(self.path, self.target)
        except OSError as e:
            self.discard()
            raise OutputError(f"cannot write: {e.strerror or e}", path=self.dest) from None
        except OutputError:
            self.discard()
            raise
        self.done = True

    def discard(self) -> None:
        """Remove the temporary file (the destination stays as it was)."""
        self.done = True
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.path)


def _lock_path(dest: str | os.PathLike[str]) -> Path:
    """``.<name>.lock`` beside the file ``dest`` resolves to, in its real folder: one output
    reached through a symlink, or through a linked folder, has one lock."""
    if not _fields_in(Path(dest).name):  # a pattern's name is not a file to resolve
        dest = resolve_output(dest)
    parent = Path(os.path.realpath(parent_of(dest)))
    name = Path(dest).name
    lock = f".{name}.lock"
    if len(os.fsencode(lock)) > name_max(parent):
        lock = f".{hashlib.sha1(os.fsencode(name)).hexdigest()}.lock"
    return parent / lock


_FIELD_RE = re.compile(r"%0?\d*d")


def _fields(name: str) -> tuple[int, bool]:
    """(integer fields like %04d, any other % conversion) in a file name; %% is a literal %."""
    count, other, i = 0, False, 0
    while True:
        i = name.find("%", i)
        if i < 0:
            return count, other
        if name.startswith("%%", i):
            i += 2
            continue
        m = _FIELD_RE.match(name, i)
        if m:
            count += 1
            i = m.end()
        else:
            other = True
            i += 1


def is_pattern(target: str) -> bool:
    """Whether ``target`` names a frame sequence: its file name has exactly one integer field
    (``%04d``); any other % in it must be ``%%``. A name with no integer field is a plain file
    name (``100%.png``); one with two fields, or a field and another conversion, is refused."""
    count, other = _fields(Path(target).name)
    if count == 0:
        return False
    if count > 1 or other:
        raise UsageError(f"{target!r}: a frame-sequence pattern takes exactly one integer field "
                         "like %04d in its file name (write %% for a literal %)")
    return True


def pattern_regex(name: str) -> str:
    """A regular expression matching every file name the pattern ``name`` (one integer field,
    :func:`is_pattern`) writes: ``f%04d.png`` gives ``f\\d+\\.png``."""
    parts = re.split(r"(%0?\d*d)", name.replace("%%", "\0"))
    return "".join(r"\d+" if _FIELD_RE.fullmatch(x) else re.escape(x.replace("\0", "%"))
                   for x in parts)


def _fields_in(name: str) -> bool:
    try:
        return is_pattern(name)
    except Exception:  # a name with other % conversions: a plain file name here
        return False


@contextlib.contextmanager
def output_lock(dest: str | os.PathLike[str]) -> Iterator[None]:
    """Hold the advisory lock of the output ``dest`` (a file or a frame-sequence pattern) while
    the block runs; OutputError at once when another process holds it."""
    if sys.platform == "win32":  # pragma: no cover - no flock
        yield
        return
    import fcntl

    lock = _lock_path(dest)
    for _ in range(10):
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o666)
        except OSError as e:
            raise OutputError(f"cannot lock the output ({lock}): {e.strerror or e}",
                              path=dest) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            try:
                pid = os.read(fd, 32).decode("ascii", "replace").strip()
            except OSError:
                pid = ""
            os.close(fd)
            who = f" (process {pid})" if pid.isdigit() else ""
            raise OutputError(f"another render{who} is writing this output; wait for it to "
                              "finish or choose another -o", path=dest) from None
        except OSError as e:  # a file system without locks: go on unlocked
            os.close(fd)
            if e.errno in (errno.ENOLCK, errno.EOPNOTSUPP):
                yield
                return
            raise OutputError(f"cannot lock the output ({lock}): {e.strerror or e}",
                              path=dest) from None
        try:
            same = os.fstat(fd).st_ino == os.stat(lock).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)  # the holder removed it as we opened it: take the new one
    else:  # pragma: no cover - ten races in a row
        raise OutputError(f"cannot lock the output ({lock})", path=dest)
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield
    finally:
        with contextlib.suppress(OSError):
            os.unlink(lock)
        os.close(fd)
