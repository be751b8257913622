"""The shader model: a set of passes, loaded from a file, a shader folder or a chapter name."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from shadertoy_cli.errors import InputError, ShaderNotFound
from shadertoy_cli.manifest import Manifest, load_manifest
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
    manifest: Manifest | None = None

    @classmethod
    def from_code(cls, code: str, path: str = "<string>") -> "Shader":
        """An Image-only shader with no inputs."""
        return cls({"Image": Pass("Image", PassKind.IMAGE, code, path)}, path)

    @property
    def image(self) -> Pass:
        try:
            return self.passes["Image"]
        except KeyError:
            raise InputError(f"{self.path}: error: shader has no Image pass") from None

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
            raise InputError(f"{path}: error: file is {size} bytes; a shader source is at most "
                             f"{MAX_SOURCE_BYTES} bytes")
        data = path.read_bytes()
    except InputError:
        raise
    except IsADirectoryError:
        raise InputError(f"{path}: error: is a directory, not a shader file") from None
    except OSError as e:
        raise InputError(f"{path}: error: cannot read: {e.strerror or e}") from None
    if b"\0" in data:
        raise InputError(f"{path}: error: binary file (contains NUL bytes), not GLSL source")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[: e.start].count(b"\n") + 1
        col = e.start - (data.rfind(b"\n", 0, e.start) + 1) + 1
        raise InputError(f"{path}:{line}:{col}: error: invalid UTF-8 (byte 0x{data[e.start]:02x})"
                         ) from None
    if not text.strip():
        raise InputError(f"{path}: error: empty shader file")
    return normalise_newlines(text)


def normalise_newlines(text: str) -> str:
    """CRLF and a lone CR as LF: ANGLE (and glslang) count a CR as a line end, so a file with
    CR-only line endings has as many lines there as LFs would give it."""
    return text.replace("\r\n", "\n").replace("\r", "\n")


def load_folder(folder: Path) -> Shader:
    """A shader folder: ``image.glsl`` and any of the other pass files beside it."""
    passes: dict[str, Pass] = {}
    manifest = load_manifest(folder)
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
                raise InputError(f"{folder / 'shadertoy.toml'}: error: binds channels of "
                                 f"{name}, but there is no {PASS_FILES[name][1]}")
    if "Image" not in passes and "Sound" not in passes:
        raise ShaderNotFound(f"{folder}: error: no image.glsl in this folder")
    title = None
    toml = folder / "chapter.toml"
    if toml.is_file():
        from shadertoy_cli.chapters import read_chapter_toml

        title = read_chapter_toml(toml).get("title")
    if title is None and manifest:
        title = manifest.meta.get("name")
    return Shader(passes, str(folder), title, manifest)


def _order_line(toml: Path) -> int | None:
    import re

    for i, line in enumerate(toml.read_text(encoding="utf-8").splitlines(), 1):
        if re.match(r"\s*order\s*=", line):
            return i
    return None


def load_shader(spec: str | Path) -> Shader:
    """A shader from a ``.glsl`` file, a shader folder, or a chapter number/slug ("04", "lighting")."""
    p = Path(spec)
    if p.is_file():
        return Shader.from_code(read_source(p), str(p))
    if p.is_dir():
        return load_folder(p)
    from shadertoy_cli.chapters import find_chapter

    chapter = find_chapter(str(spec))
    if chapter is not None:
        return load_folder(chapter.path)
    raise ShaderNotFound(f"{spec}: error: no such file, shader folder or chapter "
                         "(see `shadertoy chapters`)")
