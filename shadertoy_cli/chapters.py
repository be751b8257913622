"""The tutorial chapters shipped in ``chapters/NN-slug/``: discovery and lookup by number or slug."""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from shadertoy_cli.errors import InputError
from shadertoy_cli.frame import MAX_SIZE
from shadertoy_cli.tomlfile import TomlFile, read_toml

_CHAPTER_DIR_RE = re.compile(r"^(\d\d)-([a-z0-9-]+)$")


#: Environment variable naming another folder of chapters (it wins over the shipped ones).
ENV_VAR = "SHADERTOY_CHAPTERS"


def chapters_root() -> Path:
    """Where the chapters live: ``$SHADERTOY_CHAPTERS``; else the package data
    ``shadertoy_cli/_chapters`` of an installed wheel (built from the repository's
    ``chapters/``, see setup.py); else, in a source checkout or an editable install, the
    repository's ``chapters/`` itself."""
    env = os.environ.get(ENV_VAR)
    if env:
        return Path(env)
    shipped = resources.files("shadertoy_cli").joinpath("_chapters")
    if isinstance(shipped, Path) and shipped.is_dir():
        return shipped
    return Path(__file__).resolve().parent.parent / "chapters"


CHAPTER_TOML = "chapter.toml"


@dataclass(frozen=True)
class ChapterMeta:
    """What a folder's ``chapter.toml`` says: its title, default render size, still time, GIF
    settings and golden-frame table. Read by :func:`read_chapter_meta`; a shader loaded from
    the folder carries it (``Shader.chapter``)."""

    toml: TomlFile

    @property
    def path(self) -> Path:
        return self.toml.path

    @property
    def title(self) -> str | None:
        title = self.toml.data.get("title")
        return None if title is None else str(title)

    @property
    def size(self) -> tuple[int, int] | None:
        """The default render size, when the chapter gives one."""
        size = self.toml.data.get("size")
        return None if size is None else (size[0], size[1])

    @property
    def still_time(self) -> float | None:
        """iTime of the chapter's still, when it gives one."""
        t = self.toml.data.get("still_time")
        return None if t is None else float(t)

    @property
    def gif(self) -> dict[str, Any]:
        """The ``[gif]`` table (``fps``, ``duration``); empty when there is none."""
        return dict(self.toml.data.get("gif", {}))

    @property
    def golden(self) -> dict[str, Any] | None:
        """The ``[golden]`` table as written (checked by :mod:`shadertoy_cli.golden.manifest`)."""
        table = self.toml.data.get("golden")
        return dict(table) if isinstance(table, dict) else None


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check(toml: TomlFile) -> None:
    """The settings a render takes from a chapter have the types it needs."""
    data = toml.data

    def fail(key: str, header: str | None, message: str) -> InputError:
        return InputError(message, path=str(toml.path), line=toml.line_of(header, key))

    if "title" in data and not isinstance(data["title"], str):
        raise fail("title", None, "title must be a string")
    size = data.get("size")
    if size is not None and not (isinstance(size, list) and len(size) == 2 and all(
            isinstance(x, int) and not isinstance(x, bool) and 1 <= x <= MAX_SIZE
            for x in size)):
        raise fail("size", None, f"size must be [width, height] in pixels (1..{MAX_SIZE}), "
                                 f"got {size!r}")
    t = data.get("still_time")
    if t is not None and not (_number(t) and t >= 0):
        raise fail("still_time", None, f"still_time must be a number >= 0, got {t!r}")
    gif = data.get("gif", {})
    if not isinstance(gif, dict):
        raise fail("gif", None, "gif must be a table ([gif] with fps and duration)")
    for key in ("fps", "duration"):
        if key in gif and not (_number(gif[key]) and gif[key] > 0):
            raise fail(key, "gif", f"[gif] {key} must be a number > 0, got {gif[key]!r}")


def read_chapter_meta(folder: Path) -> ChapterMeta | None:
    """The ``chapter.toml`` of ``folder``, or None when it has none."""
    path = Path(folder) / CHAPTER_TOML
    if not path.is_file():
        return None
    toml = read_toml(path)
    _check(toml)
    return ChapterMeta(toml)


@dataclass(frozen=True)
class Chapter:
    """One of the tutorial chapters: ``chapters/NN-slug/`` with its ``image.glsl``."""

    number: str  # "04"
    slug: str  # "lighting"
    path: Path
    meta: ChapterMeta | None = None

    @property
    def title(self) -> str:
        return (self.meta.title if self.meta else None) or self.slug

    @property
    def image(self) -> Path:
        return self.path / "image.glsl"

    @property
    def still_time(self) -> float:
        t = self.meta.still_time if self.meta else None
        return 0.0 if t is None else t

    @property
    def golden(self) -> dict[str, Any]:
        return (self.meta.golden if self.meta else None) or {}


def list_chapters(root: Path | None = None) -> list[Chapter]:
    root = root or chapters_root()
    if not root.is_dir():
        return []
    out = []
    for d in sorted(root.iterdir()):
        m = _CHAPTER_DIR_RE.match(d.name)
        if m and (d / "image.glsl").is_file():
            out.append(Chapter(m.group(1), m.group(2), d, read_chapter_meta(d)))
    return out


def require_chapters(root: Path | None = None) -> list[Chapter]:
    """:func:`list_chapters`, refusing to find none: an install without its chapters (or a
    ``$SHADERTOY_CHAPTERS`` that names the wrong folder) is an error, not an empty list."""
    root = root or chapters_root()
    found = list_chapters(root)
    if not found:
        where = f" (from ${ENV_VAR})" if os.environ.get(ENV_VAR) else ""
        what = "no such folder" if not root.is_dir() else "no chapters here"
        raise InputError(f"{what}{where}: a chapter is a folder NN-slug/ holding an image.glsl",
                         path=str(root))
    return found


def find_chapter(name: str, root: Path | None = None) -> Chapter | None:
    """A chapter by number ("4", "04"), slug ("lighting"), or folder name ("04-lighting")."""
    if "/" in name or name.endswith(".glsl"):
        return None
    key = name.strip().lower()
    for ch in list_chapters(root):
        if key in (ch.number, ch.slug, ch.path.name) or (key.isdigit() and int(key) == int(ch.number)):
            return ch
    return None
