"""The tutorial chapters shipped in ``chapters/NN-slug/``: discovery and lookup by number or slug."""

from __future__ import annotations

import os
import re
import sys
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from shadertoy_cli.errors import InputError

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


@dataclass(frozen=True)
class Chapter:
    number: str  # "04"
    slug: str  # "lighting"
    path: Path
    meta: dict[str, Any]

    @property
    def title(self) -> str:
        return str(self.meta.get("title", self.slug))

    @property
    def image(self) -> Path:
        return self.path / "image.glsl"

    @property
    def size(self) -> tuple[int, int]:
        w, h = self.meta.get("size", (640, 360))
        return int(w), int(h)

    @property
    def still_time(self) -> float:
        return float(self.meta.get("still_time", 0.0))

    @property
    def gif(self) -> dict[str, Any]:
        return dict(self.meta.get("gif", {}))

    @property
    def golden(self) -> dict[str, Any]:
        return dict(self.meta.get("golden", {}))


def read_chapter_toml(path: Path) -> dict[str, Any]:
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"{path}: error: {e}") from None
    except OSError as e:
        raise InputError(f"{path}: error: cannot read: {e.strerror or e}") from None


def list_chapters(root: Path | None = None) -> list[Chapter]:
    root = root or chapters_root()
    if not root.is_dir():
        return []
    out = []
    for d in sorted(root.iterdir()):
        m = _CHAPTER_DIR_RE.match(d.name)
        if m and (d / "image.glsl").is_file():
            toml = d / "chapter.toml"
            meta = read_chapter_toml(toml) if toml.is_file() else {}
            out.append(Chapter(m.group(1), m.group(2), d, meta))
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
