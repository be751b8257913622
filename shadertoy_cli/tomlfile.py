"""The one TOML reader: a file's tables and its text, or one error at ``path:line:col``.

``shadertoy.toml`` (:mod:`shadertoy_cli.manifest`), ``chapter.toml`` (:mod:`shadertoy_cli.chapters`)
and ``golden.toml`` (:mod:`shadertoy_cli.golden.manifest`) are all read here. A syntax error is an
:class:`~shadertoy_cli.errors.InputError` (or the subclass the caller names) whose ``line`` and
``column`` are tomllib's, carried as data; the text is kept so that later checks of the values can
say on which line a key is (:meth:`TomlFile.line_of`).
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from shadertoy_cli.errors import InputError

# tomllib (3.11-3.13) and tomli end the message with the place; 3.14 also gives it as attributes
_PLACE_RE = re.compile(r"\s*\(at line (\d+), column (\d+)\)$")
_AT_END = " (at end of document)"
_HEADER_RE = re.compile(r"^\s*\[\[?\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")


@dataclass(frozen=True)
class TomlFile:
    """A TOML file as read: where it is, its text and its tables."""

    path: Path
    text: str
    data: dict[str, Any]

    def line_of(self, header: str | None = None, key: str | None = None,
                nth: int = 0) -> int | None:
        """The line of ``key`` in the ``nth`` table called ``header`` (``None``: the top level);
        with no ``key``, the table's header line. ``None`` when it is not written in the file."""
        current, count, start = None, -1, 0
        for i, line in enumerate(self.text.splitlines()):
            m = _HEADER_RE.match(line)
            if m:
                current = m.group(1).strip()
                if current == header:
                    count += 1
                    if count == nth:
                        start = i
                        if key is None:
                            return i + 1
                continue
            in_table = (header is None and current is None) or (current == header
                                                                 and count == nth)
            if in_table and key is not None and re.match(
                    rf"^\s*[\"']?{re.escape(key)}[\"']?\s*=", line):
                return i + 1
        return start + 1 if header is not None and count >= nth else None


def parse_toml(text: str, path: str | Path,
               error: type[InputError] = InputError) -> dict[str, Any]:
    """``text`` (the contents of ``path``) as tables; a syntax error raises ``error`` at tomllib's
    line and column."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        message = str(getattr(e, "msg", "") or e)
        line: int | None = getattr(e, "lineno", None)
        column: int | None = getattr(e, "colno", None)
        m = _PLACE_RE.search(message)
        if m:
            message = message[: m.start()]
            line, column = int(m.group(1)), int(m.group(2))
        elif message.endswith(_AT_END):
            message = message[: -len(_AT_END)]
            line, column = text.count("\n") + 1, len(text) - text.rfind("\n")
        raise error(f"TOML syntax: {message.strip()}", path=str(path), line=line,
                    column=column) from None


def read_toml(path: str | Path, error: type[InputError] = InputError) -> TomlFile:
    """The TOML file at ``path``; an unreadable file or a syntax error raises ``error``."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise error("not a text file (invalid UTF-8)", path=str(path)) from None
    except OSError as e:
        raise error(f"cannot read: {e.strerror or e}", path=str(path)) from None
    return TomlFile(path, text, parse_toml(text, path, error))
