"""What a preview or watch is about: the shader's folder, the files in it that make the shader,
and the one way a request's path becomes a file (never outside the folder)."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from shadertoy_cli.manifest import MANIFEST_NAME
from shadertoy_cli.passes import PASS_FILES

#: Files of a shader folder whose change reloads the shader.
SHADER_FILES = frozenset({f for _, f in PASS_FILES.values()} | {MANIFEST_NAME, "chapter.toml"})


@dataclass(frozen=True)
class Target:
    """The shader as the user named it (``spec``: a file, a folder or a chapter), the folder the
    preview serves (resolved, symlinks followed) and, for a lone ``.glsl`` file, that file."""

    spec: str
    folder: Path
    file: Path | None = None

    @property
    def name(self) -> str:
        return self.file.stem if self.file else self.folder.name

    def is_shader_file(self, path: str | os.PathLike[str]) -> bool:
        """Whether a change of ``path`` changes the shader (its pass files, its manifest, or a
        file under the folder that a channel binds: ``inputs``)."""
        p = Path(path)
        try:
            p = p.resolve()
        except OSError:
            return False
        if self.file is not None:
            return p == self.file
        try:
            rel = p.relative_to(self.folder)
        except ValueError:
            return False
        return len(rel.parts) == 1 and rel.name in SHADER_FILES

    def relative(self, path: str | os.PathLike[str]) -> str:
        """``path`` as the page shows it: relative to the folder when inside it."""
        try:
            return Path(path).resolve().relative_to(self.folder).as_posix()
        except (ValueError, OSError):
            return str(path)


def resolve_target(spec: str) -> Target:
    """The :class:`Target` of a shader file, shader folder or chapter name (as ``load_shader``
    takes them)."""
    from shadertoy_cli.shader import locate

    p = locate(spec)  # ShaderNotFound with the usual message when it names nothing
    if p.is_file():
        f = p.resolve()
        return Target(spec, f.parent, f)
    return Target(spec, p.resolve())


def safe_file(folder: Path, requested: str) -> Path | None:
    """The regular file ``requested`` (a URL path, '/'-separated) names inside ``folder``, or
    None: for an absolute path, a ``..`` or hidden part, a NUL or backslash, a name that does not
    exist, or one that resolves (through symlinks) outside ``folder``."""
    if not requested or "\0" in requested or "\\" in requested:
        return None
    rel = PurePosixPath(requested)
    if rel.is_absolute() or requested.startswith("/"):
        return None
    if any(part in ("", ".", "..") or part.startswith(".") for part in requested.split("/")):
        return None
    try:
        real = (folder / Path(*rel.parts)).resolve(strict=True)
        root = folder.resolve(strict=True)
    except (OSError, RuntimeError):
        return None
    if not real.is_relative_to(root) or not real.is_file():
        return None
    return real
