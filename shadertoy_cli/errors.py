"""The one exception hierarchy, and the one place a message is formatted.

Every error this package raises on purpose is a :class:`ShadertoyError`: a message, and where
it is known, the place it is about (``path``, ``line``, ``column``). ``str(err)`` is the line the
user sees, formatted here alone, as compilers write it::

    path:line:col: error: message

Each class carries the exit code the CLI uses for it (2 for usage errors, 1 otherwise). Code that
needs the place reads the attributes; nothing parses the text back.
"""

from __future__ import annotations

import os
from dataclasses import dataclass


def format_place(path: str | os.PathLike[str] | None, line: int | None = None,
                 column: int | None = None) -> str:
    """``path``, ``path:line`` or ``path:line:col`` ("" without a path)."""
    if not path:
        return ""
    place = str(path)
    if line is not None:
        place += f":{line}"
        if column is not None:
            place += f":{column}"
    return place


def format_message(message: str, path: str | os.PathLike[str] | None = None,
                   line: int | None = None, column: int | None = None,
                   severity: str = "error") -> str:
    """The one format of a user-facing message: ``path:line:col: error: message``, or
    ``error: message`` when there is no place."""
    place = format_place(path, line, column)
    return f"{place}: {severity}: {message}" if place else f"{severity}: {message}"


class ShadertoyError(Exception):
    """Base of every error this package raises on purpose. ``str(err)`` is the user's message.

    ``message`` is the text alone; ``path``, ``line`` and ``column`` the place it is about,
    where one is known. Extra lines (a quoted source line, a hint) go in ``detail``."""

    exit_code = 1

    def __init__(self, message: str, *, path: str | os.PathLike[str] | None = None,
                 line: int | None = None, column: int | None = None, detail: str | None = None):
        self.message = message
        self.path = None if path is None else str(path)
        self.line = line
        self.column = column
        self.detail = detail
        super().__init__(message)

    def __str__(self) -> str:
        text = format_message(self.message, self.path, self.line, self.column)
        return f"{text}\n{self.detail}" if self.detail else text

    def __reduce__(self) -> tuple:  # keep the place when pickled across the worker pipe
        return (_rebuild, (type(self), self.message, self.path, self.line, self.column,
                           self.detail))


def _rebuild(cls: type[ShadertoyError], message: str, path: str | None, line: int | None,
             column: int | None, detail: str | None) -> ShadertoyError:
    err = cls.__new__(cls)
    ShadertoyError.__init__(err, message, path=path, line=line, column=column, detail=detail)
    return err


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
        code = f" [{self.code}]" if self.code else ""
        text = format_message(self.message + code, self.path, self.line, self.column,
                              self.severity)
        if with_source and self.source_line is not None:
            text += "\n    " + self.source_line.rstrip()
        return text

    @classmethod
    def from_error(cls, err: ShadertoyError, path: str = "<input>") -> "Diagnostic":
        """An error that stopped a check, as a diagnostic at its own place (its detail lines,
        if any, kept after the message)."""
        message = f"{err.message}\n{err.detail}" if err.detail else err.message
        return cls(err.path or path, err.line, err.column, "error", message)


class CompileError(ShadertoyError):
    """A pass failed to compile or link; carries the mapped diagnostics."""

    def __init__(self, diagnostics: list[Diagnostic]):
        self.diagnostics = list(diagnostics)
        errors = [d for d in self.diagnostics if d.severity == "error"] or self.diagnostics
        first = errors[0] if errors else None
        super().__init__(first.message if first else "compile failed",
                         path=first.path if first else None,
                         line=first.line if first else None,
                         column=first.column if first else None)
        self._text = "\n".join(d.format() for d in errors)

    def __str__(self) -> str:
        return self._text

    def __reduce__(self) -> tuple:
        return (CompileError, (self.diagnostics,))


class GLUnavailable(ShadertoyError):
    """No OpenGL context could be created (no EGL / no Mesa)."""


class RenderTimeout(ShadertoyError):
    """The GL work did not finish within the time limit; the worker was killed."""


class OutputError(ShadertoyError):
    """An output file cannot be written."""


class ClusterError(ShadertoyError):
    """A render farm could not be used: Dask is not installed, the scheduler cannot be
    reached, or its workers kept dying."""
