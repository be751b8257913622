"""The one exception hierarchy. Each class carries the exit code the CLI uses for it."""

from __future__ import annotations

from dataclasses import dataclass


class ShadertoyError(Exception):
    """Base of every error this package raises on purpose. ``str(err)`` is the user's message."""

    exit_code = 1


class UsageError(ShadertoyError):
    """The command was called wrongly (bad option values, conflicting options)."""

    exit_code = 2


class ShaderNotFound(ShadertoyError):
    """A path or chapter name that names no shader."""


class InputError(ShadertoyError):
    """A file the user gave us cannot be used (unreadable, binary, malformed manifest, ...)."""


@dataclass(frozen=True)
class Diagnostic:
    """One compiler or checker message, already mapped to the user's own file and line."""

    path: str
    line: int | None
    column: int | None
    severity: str  # "error" | "warning" | "note"
    message: str
    code: str | None = None  # our own check code (ST001...) or None for the compiler
    source_line: str | None = None  # the offending line of the user's source, for display

    def format(self, with_source: bool = True) -> str:
        place = self.path
        if self.line is not None:
            place += f":{self.line}"
            if self.column is not None:
                place += f":{self.column}"
        code = f" [{self.code}]" if self.code else ""
        text = f"{place}: {self.severity}: {self.message}{code}"
        if with_source and self.source_line is not None:
            text += "\n    " + self.source_line.rstrip()
        return text


class CompileError(ShadertoyError):
    """A pass failed to compile or link; carries the mapped diagnostics."""

    def __init__(self, diagnostics: list[Diagnostic]):
        self.diagnostics = list(diagnostics)
        errors = [d for d in self.diagnostics if d.severity == "error"] or self.diagnostics
        super().__init__("\n".join(d.format() for d in errors))


class GLUnavailable(ShadertoyError):
    """No OpenGL context could be created (no EGL / no Mesa)."""


class RenderTimeout(ShadertoyError):
    """The GL work did not finish within the time limit; the worker was killed."""


class OutputError(ShadertoyError):
    """An output file cannot be written."""
