"""The shader model: a set of passes, loaded from a file, a shader folder or a chapter name.

:func:`locate` is the one place a name a user gives ("shader.glsl", "shaders/blur", "04",
"lighting") becomes a file or folder; a folder's ``shadertoy.toml`` and ``chapter.toml`` travel
with the :class:`Shader` loaded from it, so no caller reads them again.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from shadertoy_cli.chapters import ChapterMeta, find_chapter, read_chapter_meta
from shadertoy_cli.errors import InputError, ShaderNotFound
from shadertoy_cli.manifest import ShaderManifest, load_shader_manifest
from shadertoy_cli.passes import PASS_FILES, Pass, PassKind, render_order

#: A shader file larger than this is refused (the site's editor would choke long before).
MAX_SOURCE_BYTES = 1 << 20


@dataclass(frozen=True)
class Shader:
    """A Shadertoy shader: its passes by name ("Image", "Buffer A", "Common", ...)."""

    passes: dict[str, Pass]
    path: str = "<string>"
    title: str | None = None
    #: the folder's shadertoy.toml, when it has one (channel bindings are already in the passes)
    manifest: ShaderManifest | None = None
    #: the folder's chapter.toml, when it has one: default size, still time, GIF, golden frames
    chapter: ChapterMeta | None = None

    @classmethod
    def from_code(cls, code: str, path: str = "<string>") -> "Shader":
        """An Image-only shader with no inputs."""
        return cls({"Image": Pass("Image", PassKind.IMAGE, code, path)}, path)

    @property
    def image(self) -> Pass:
        try:
            return self.passes["Image"]
        except KeyError:
            raise InputError("shader has no Image pass", path=self.path) from None

    @property
    def common(self) -> Pass | None:
        return self.passes.get("Common")

    @property
    def buffer_order(self) -> tuple[str, ...]:
        """The buffers' draw order the shader gives (shadertoy.toml's ``order``), or ()."""
        return tuple(self.manifest.order) if self.manifest is not None else ()

    def in_render_order(self) -> list[Pass]:
        """Passes that draw, in the order the site draws them each frame."""
        return [self.passes[n] for n in render_order(self.buffer_order) if n in self.passes]


def read_source(path: Path) -> str:
    """A GLSL file's text, refusing what is not a shader source with one clear line."""
    try:
        size = path.stat().st_size
        if size > MAX_SOURCE_BYTES:
            raise InputError(f"file is {size} bytes; a shader source is at most "
                             f"{MAX_SOURCE_BYTES} bytes", path=path)
        data = path.read_bytes()
    except InputError:
        raise
    except IsADirectoryError:
        raise InputError("is a directory, not a shader file", path=path) from None
    except OSError as e:
        raise InputError(f"cannot read: {e.strerror or e}", path=path) from None
    if b"\0" in data:
        raise InputError("binary file (contains NUL bytes), not GLSL source", path=path)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[: e.start].count(b"\n") + 1
        col = e.start - (data.rfind(b"\n", 0, e.start) + 1) + 1
        raise InputError(f"invalid UTF-8 (byte 0x{data[e.start]:02x})", path=path, line=line,
                         column=col) from None
    if not text.strip():
        raise InputError("empty shader file", path=path)
    return normalise_newlines(text)


def normalise_newlines(text: str) -> str:
    """CRLF and a lone CR as LF: ANGLE (and glslang) count a CR as a line end, so a file with
    CR-only line endings has as many lines there as LFs would give it."""
    return text.replace("\r\n", "\n").replace("\r", "\n")


def load_folder(folder: Path) -> Shader:
    """A shader folder: ``image.glsl`` and any of the other pass files beside it."""
    passes: dict[str, Pass] = {}
    manifest = load_shader_manifest(folder)
    for name, (kind, filename) in PASS_FILES.items():
        f = folder / filename
        if f.is_file():
            channels = manifest.channels.get(name, (None,) * 4) if manifest else (None,) * 4
            passes[name] = Pass(name, kind, read_source(f), str(f), channels)
    if manifest:
        for name in manifest.order:
            if name not in passes:
                toml = folder / "shadertoy.toml"
                raise InputError(f"order names {name}, but there is no {PASS_FILES[name][1]}",
                                 path=str(toml), line=_order_line(toml))
        for name in manifest.channels:
            if name not in passes:
                raise InputError(f"binds channels of {name}, but there is no "
                                 f"{PASS_FILES[name][1]}", path=folder / "shadertoy.toml")
    if "Image" not in passes and "Sound" not in passes:
        raise ShaderNotFound("no image.glsl in this folder", path=folder)
    chapter = read_chapter_meta(folder)
    title = chapter.title if chapter else None
    if title is None and manifest:
        title = manifest.meta.get("name")
    return Shader(passes, str(folder), title, manifest, chapter)


def _order_line(toml: Path) -> int | None:
    import re

    for i, line in enumerate(toml.read_text(encoding="utf-8").splitlines(), 1):
        if re.match(r"\s*order\s*=", line):
            return i
    return None


def locate(spec: str | os.PathLike[str], base: Path | None = None) -> Path:
    """The file or folder ``spec`` names: a path (relative to ``base`` when given) that exists,
    else a chapter by number, slug or folder name ("4", "04", "lighting", "04-lighting")."""
    p = Path(spec)
    if base is not None and not p.is_absolute():
        p = base / p
    if p.exists():
        return p
    chapter = find_chapter(str(spec))
    if chapter is not None:
        return chapter.path
    raise ShaderNotFound("no such file, shader folder or chapter (see `shadertoy chapters`)",
                         path=str(spec))


def load_path(path: Path) -> Shader:
    """The shader at ``path``: a folder (every pass file in it) or one ``.glsl`` file."""
    if path.is_dir():
        return load_folder(path)
    if not path.is_file():
        raise InputError("not a regular file or folder", path=str(path))
    return Shader.from_code(read_source(path), str(path))


def load_shader(spec: str | os.PathLike[str]) -> Shader:
    """A shader from a ``.glsl`` file, a shader folder, or a chapter number/slug ("04",
    "lighting"): whatever :func:`locate` finds."""
    return load_path(locate(spec))
