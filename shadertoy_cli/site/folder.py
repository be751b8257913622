"""Writing an imported shader folder: media found and checked, the folder built beside its
destination, and swapped into place atomically.

What ``shadertoy import`` may touch is narrow, because its destination is a path the user
typed:

- an existing folder is replaced (``--force``) only when it is a shader folder: nothing in it
  but pass files (``image.glsl`` ...) and ``shadertoy.toml``, plus, when that ``shadertoy.toml``
  was written by ``shadertoy import``, the ``media/`` files it names. Anything else in it
  (``thesis.tex``, ``photos/``, the JSON being imported) and the folder is left alone with a
  refusal. The current directory, or a folder holding it, is never replaced;
- the new folder is complete (written, and loaded back as a check) before the old one is
  touched; the swap is one ``renameat2(RENAME_EXCHANGE)`` where Linux has it, else two renames
  that put the old folder back when the second fails;
- media come only from the ``--media`` folder: a symlink that leads out of it is refused, a
  file must be a regular file and decode as the image or volume its name says, and a copy is
  never readable by more people than the original (the umask's mode, narrowed to the source's);
- the folder gets the umask's mode (``tempfile.mkdtemp`` makes 0700).
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import os
import shutil
import stat
import sys
import tempfile
from pathlib import Path

from shadertoy_cli.errors import InputError, OutputError, ShadertoyError
from shadertoy_cli.manifest import MANIFEST_NAME, ShaderManifest, dump_manifest
from shadertoy_cli.media import reading
from shadertoy_cli.media.files import temp_prefix
from shadertoy_cli.passes import PASS_FILES, InputKind

#: the first line of a ``shadertoy.toml`` that ``shadertoy import`` wrote: with it, ``--force``
#: may also replace the ``media/`` files that manifest names
IMPORT_MARK = "# written by `shadertoy import`; `import --force` may replace this folder"
MEDIA_DIR = "media"
_PASS_FILE_NAMES = {f for _, f in PASS_FILES.values()}


# --- media ----------------------------------------------------------------------------------

def find_media(media_dir: Path | None, name: str, stem: str) -> Path | None:
    """``name`` in the media folder (``DIR/name``, ``DIR/a/name`` or ``DIR/<stem>/name``); a
    path that exists but leads (through symlinks) out of the folder, or is not a regular file,
    is refused rather than skipped."""
    if media_dir is None:
        return None
    for p in (media_dir / name, media_dir / "a" / name, media_dir / stem / name):
        if not os.path.lexists(p):
            continue
        if not reading.within(p, media_dir):
            raise InputError(f"leads to {os.path.realpath(p)}, outside the --media folder "
                             f"{media_dir}; refused (copy the file into it instead)", path=p)
        reading.stat_regular(p, "media file")
        return p
    return None


def check_media(path: Path, kind: InputKind) -> None:
    """``path`` decodes as the input it is bound as: a volume in the site's format, or an image
    (a texture, a cubemap face)."""
    from shadertoy_cli.media import textures

    what = "volume" if kind is InputKind.VOLUME else "image"
    try:
        if kind is InputKind.VOLUME:
            textures.read_volume(path)
        else:
            textures.read_rgba(path)
    except ShadertoyError as e:
        raise InputError(f"is not the {what} it is bound as: {e.message}", path=path) from None


def copy_media(src: Path, target: Path) -> None:
    """Copy ``src`` to the new file ``target``, never with wider permissions than ``src``."""
    with reading.open_regular(src, "media file") as (f, _size):
        mode = os.fstat(f.fileno()).st_mode
        fd = os.open(target, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0),
                     0o600)
        with os.fdopen(fd, "wb") as out:
            shutil.copyfileobj(f, out)
    os.chmod(target, _umask_mode(0o666) & stat.S_IMODE(mode))


def _umask_mode(mode: int) -> int:
    umask = os.umask(0)
    os.umask(umask)
    return mode & ~umask


# --- the destination ------------------------------------------------------------------------

def _named_media(folder: Path) -> set[str] | None:
    """The media paths (relative, posix) the folder's own ``shadertoy.toml`` names, when that
    manifest was written by ``shadertoy import``; None when it was not (or does not load)."""
    from shadertoy_cli.manifest import load_shader_manifest

    path = folder / MANIFEST_NAME
    try:
        with open(path, encoding="utf-8") as f:
            if f.readline().rstrip("\n") != IMPORT_MARK:
                return None
        man = load_shader_manifest(folder)
    except (OSError, UnicodeDecodeError, ShadertoyError):
        return None
    if man is None:
        return None
    named = set()
    for slots in man.channels.values():
        for ch in slots:
            if ch is not None and ch.kind in (InputKind.TEXTURE, InputKind.CUBEMAP,
                                              InputKind.VOLUME):
                rel = Path(ch.source)
                named.add((rel.relative_to(folder) if rel.is_relative_to(folder)
                           else rel).as_posix())
    return named


def _stray(folder: Path) -> str | None:
    """The first thing in ``folder`` that is not part of a shader folder (so ``--force`` must
    not delete it), or None."""
    named = _named_media(folder)
    for entry in sorted(os.scandir(folder), key=lambda e: e.name):
        if entry.name in _PASS_FILE_NAMES or entry.name == MANIFEST_NAME:
            if not entry.is_file(follow_symlinks=False):
                return f"{entry.name} (not a regular file)"
            continue
        if entry.name == MEDIA_DIR and named is not None and entry.is_dir(follow_symlinks=False):
            bad = _stray_media(Path(entry.path), folder, named)
            if bad is not None:
                return bad
            continue
        return entry.name + ("/" if entry.is_dir(follow_symlinks=False) else "")
    return None


def _stray_media(media: Path, folder: Path, named: set[str]) -> str | None:
    for root, dirs, files in os.walk(media):
        here = Path(root)
        for name in sorted(dirs):
            d = here / name
            if d.is_symlink() or d.relative_to(folder).as_posix() not in named:
                return d.relative_to(folder).as_posix() + "/"
        for name in sorted(files):
            p = here / name
            rel, parent = p.relative_to(folder).as_posix(), here.relative_to(folder).as_posix()
            if p.is_symlink() or not p.is_file() or (rel not in named and parent not in named):
                return rel
    return None


def check_dest(dest: Path, force: bool, source: str | os.PathLike[str] | None = None) -> None:
    """Refuse a destination that import must not write, before anything is read or written
    (``source``: the JSON file being imported, which ``--force`` must not delete)."""
    if os.path.islink(dest) or (dest.exists() and not dest.is_dir()):
        raise OutputError("exists and is not a directory", path=dest)
    if not dest.is_dir():
        return
    try:
        empty = not any(dest.iterdir())
        if empty:
            return
        if not force:
            raise OutputError("directory is not empty (use --force to replace it)", path=dest)
        cwd = os.path.realpath(os.getcwd())
        real = os.path.realpath(dest)
        if cwd == real or cwd.startswith(real.rstrip(os.sep) + os.sep):
            raise OutputError("--force will not replace the current directory or a folder "
                              "holding it", path=dest)
        if source is not None and str(source) != "-" and reading.within(source, real) \
                and os.path.realpath(source) != real:
            raise OutputError(f"--force will not replace a folder holding {source}, the JSON "
                              "being imported; move it out first", path=dest)
        stray = _stray(dest)
    except OSError as e:
        raise OutputError(f"cannot read the destination: {e.strerror or e}", path=dest) from None
    if stray is not None:
        raise OutputError(f"--force replaces only a shader folder (pass files, shadertoy.toml "
                          f"and the media an import wrote), and this one holds {stray}; "
                          "remove what you want gone yourself, or import into a new folder",
                          path=dest)


def _exchange(a: Path, b: Path) -> bool:
    """Swap ``a`` and ``b`` in one step (Linux ``renameat2(RENAME_EXCHANGE)``); False where the
    system or file system cannot."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EPERM):
        return False
    raise OSError(err, os.strerror(err))


def _swap_in(tmp: Path, dest: Path) -> None:
    """``tmp`` becomes ``dest``; the old ``dest`` is deleted only once the new one is there."""
    if not dest.is_dir():
        os.replace(tmp, dest)  # a new folder
        return
    if not any(dest.iterdir()):
        _move_into(tmp, dest)  # an empty directory (maybe the current one) stays itself
        return
    if _exchange(tmp, dest):
        shutil.rmtree(tmp, ignore_errors=True)  # tmp now holds the old folder
        return
    old = Path(tempfile.mkdtemp(prefix=temp_prefix(dest.name, ".old"), suffix=".old",
                                dir=dest.parent))
    os.replace(dest, old)
    try:
        os.replace(tmp, dest)
    except OSError:
        os.replace(old, dest)  # put the old folder back
        raise
    shutil.rmtree(old, ignore_errors=True)


def _move_into(tmp: Path, dest: Path) -> None:
    """Move what ``tmp`` holds into the empty directory ``dest`` (renaming onto it would leave
    a shell whose current directory it is in a deleted one, and lose its mode); what was
    moved is moved back if one entry cannot be."""
    moved: list[str] = []
    try:
        for name in sorted(os.listdir(tmp)):
            if os.path.lexists(dest / name):  # it was empty a moment ago
                raise OSError(errno.EEXIST, f"{dest / name} appeared meanwhile")
            os.rename(tmp / name, dest / name)
            moved.append(name)
    except OSError:
        for name in moved:
            with contextlib.suppress(OSError):
                os.rename(dest / name, tmp / name)
        raise


def write_folder(code: dict[str, str], manifest: ShaderManifest, dest: Path,
                 copies: list[tuple[Path, str]], force: bool = False,
                 source: str | os.PathLike[str] | None = None) -> Path:
    """Write the folder into a temporary directory beside ``dest``, check that it loads, then
    swap it into place (replacing ``dest`` only with ``force``, and only a shader folder)."""
    from shadertoy_cli.shader import load_folder

    dest = Path(os.path.abspath(dest))
    check_dest(dest, force, source)
    try:
        dest.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=temp_prefix(dest.name, ".tmp"), suffix=".tmp",
                                    dir=dest.parent))
    except OSError as e:
        raise OutputError(f"cannot write: {e.strerror or e}", path=dest) from None
    try:
        for name, text in code.items():
            with open(tmp / PASS_FILES[name][1], "w", encoding="utf-8", newline="") as f:
                f.write(text)
        for src, rel in copies:
            target = tmp / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            copy_media(src, target)
        (tmp / MANIFEST_NAME).write_text(IMPORT_MARK + "\n" + dump_manifest(manifest, tmp),
                                         encoding="utf-8")
        load_folder(tmp)  # what we wrote must load (guards the manifest writer too)
        os.chmod(tmp, _umask_mode(0o777))
        _swap_in(tmp, dest)
    except OSError as e:
        raise OutputError(f"cannot write: {e.strerror or e}", path=dest) from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return dest
