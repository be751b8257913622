"""Views of one pass's code that the site checks, the limit checks and the linter share.

:class:`Analysis` holds the user's code with comments blanked, with preprocessor directives
blanked, with the ``#if`` branches the compiler does not see blanked (:mod:`.preprocessor`
decides which), at file scope only, and the function bodies, prototypes and file-scope outputs
found in it. Every view has the same length as the code (blanking keeps lines, columns and
length), so an offset in any of them is an offset in the user's file.
"""

from __future__ import annotations

import bisect
import re
from functools import cached_property

from shadertoy_cli.checks import preprocessor
from shadertoy_cli.glsl import blank_comments, blank_text
from shadertoy_cli.errors import Diagnostic
from shadertoy_cli.passes import Pass

_PP_RE = re.compile(r"^[ \t]*#[^\n]*(?:(?<=\\)\n[^\n]*)*", re.M)
_DEFINE_RE = re.compile(r"^[ \t]*#[ \t]*define[ \t]+(\w+)", re.M)
BRACE_RE = re.compile(r"[{}]")
_PAREN_RE = re.compile(r"[()]")
_TRAILING_IDENT_RE = re.compile(r"[A-Za-z_]\w*$")
_PROTO_HINT_RE = re.compile(r"\)\s*;")
_PROTO_RE = re.compile(r"(?<![\w.])[A-Za-z_]\w*\s+([A-Za-z_]\w*)$")
# (no leading \b in patterns run over whole files: it defeats re's literal-prefix search)
_OUT_HINT_RE = re.compile(r"out\b|layout\b")
_TRAILING_QUALIFIER_RE = re.compile(r"\b(?:flat|smooth|centroid|invariant|highp|mediump|lowp)$")


def is_word(ch: str) -> bool:
    """Whether ``ch`` can be part of an identifier."""
    return ch.isalnum() or ch == "_"


def declaration_head(flat: str, offset: int) -> str:
    """What precedes ``offset`` in ``flat`` (at most 200 characters back), less blanks and
    trailing qualifiers (``flat``, ``highp`` ...): it ends with ``;`` or ``}`` (or is empty at
    the start of the file) where ``offset`` starts a declaration."""
    head = flat[max(0, offset - 200):offset].rstrip()
    while True:
        q = _TRAILING_QUALIFIER_RE.search(head[-40:])
        if not q:
            break
        head = head[:len(head) - len(q.group())].rstrip()
    return head


def blank_spans(text: str, spans: list[tuple[int, int]]) -> str:
    """``text`` with the (sorted, disjoint) ``spans`` replaced by spaces, newlines kept."""
    if not spans:
        return text
    parts: list[str] = []
    prev = 0
    for a, b in spans:
        parts.append(text[prev:a])
        parts.append(blank_text(text[a:b]))
        prev = b
    parts.append(text[prev:])
    return "".join(parts)


def _nested_spans(text: str, pattern: re.Pattern[str], open_: str) -> list[tuple[int, int]]:
    """Spans of the outermost bracketed regions (contents only, brackets excluded)."""
    spans = []
    depth = 0
    start = 0
    for m in pattern.finditer(text):
        if m.group() == open_:
            if depth == 0:
                start = m.end()
            depth += 1
        elif depth > 0:
            depth -= 1
            if depth == 0:
                spans.append((start, m.start()))
    if depth > 0:
        spans.append((start, len(text)))
    return spans


class Analysis:
    """Views of one pass's code that the checks (and the linter's link heuristics) share.

    Every view has the same length as the code, so an offset in any of them is an offset in
    the user's file."""

    def __init__(self, pass_: Pass, *, after_common: bool = False):
        self.pass_ = pass_
        self.code = pass_.code
        #: compiled after a Common pass (whose macros this analysis does not know)
        self.after_common = after_common
        #: offset of the name of each function's first definition (filled by ``functions``)
        self.definitions: dict[str, int] = {}

    @cached_property
    def blanked(self) -> str:
        """Comments blanked."""
        return blank_comments(self.code)

    @cached_property
    def directives(self) -> list[re.Match[str]]:
        return list(_PP_RE.finditer(self.blanked)) if "#" in self.blanked else []

    @cached_property
    def statements(self) -> str:
        """Comments and preprocessor directives blanked: what the parser sees (before macros)."""
        if not self.directives:
            return self.blanked
        return blank_spans(self.blanked, [m.span() for m in self.directives])

    @cached_property
    def macros(self) -> set[str]:
        out = set()
        for d in self.directives:
            m = _DEFINE_RE.match(d.group())
            if m:
                out.add(m.group(1))
        return out

    @cached_property
    def _preprocessed(self) -> tuple[list[tuple[int, int]], dict[str, object]]:
        return preprocessor.regions(self.pass_.kind, self.blanked, self.directives,
                                    after_common=self.after_common)

    @property
    def inactive(self) -> list[tuple[int, int]]:
        """Spans the compiler may not see (``#if`` branches not taken or undecidable here)."""
        return self._preprocessed[0]

    @property
    def macro_env(self) -> dict[str, object]:
        """Object-like macros defined in the code the compiler sees: name -> replacement."""
        return self._preprocessed[1]

    @cached_property
    def active(self) -> str:
        """``statements`` with the code the compiler may not see blanked too."""
        spans = self.inactive
        return blank_spans(self.statements, spans) if spans else self.statements

    def is_active(self, offset: int) -> bool:
        return not any(a <= offset < b for a, b in self.inactive)

    @cached_property
    def body_spans(self) -> list[tuple[int, int]]:
        return _nested_spans(self.statements, BRACE_RE, "{")

    @cached_property
    def top(self) -> str:
        """Only what is at file scope: brace contents blanked."""
        return blank_spans(self.statements, self.body_spans)

    @cached_property
    def top_flat(self) -> str:
        """File scope with parenthesised contents blanked too (parameter lists, initialisers)."""
        return blank_spans(self.top, _nested_spans(self.top, _PAREN_RE, "("))

    @cached_property
    def functions(self) -> dict[str, list[tuple[int, int]]]:
        """User function names and their body spans (overloads share a name)."""
        out: dict[str, list[tuple[int, int]]] = {}
        flat = self.top_flat
        for a, b in self.body_spans:
            lo = max(0, a - 400)
            head = flat[lo:a - 1].rstrip()
            if not head.endswith(")"):
                continue
            head = head[:head.rfind("(")].rstrip()
            m = _TRAILING_IDENT_RE.search(head[-80:])
            if m:
                out.setdefault(m.group(), []).append((a, b))
                self.definitions.setdefault(m.group(), lo + len(head) - len(m.group()))
        return out

    @cached_property
    def prototypes(self) -> dict[str, int]:
        """File-scope function prototypes: name -> offset of the name (first one)."""
        flat = self.top_flat
        out: dict[str, int] = {}
        for m in _PROTO_HINT_RE.finditer(flat):
            open_ = flat.rfind("(", 0, m.start())
            lo = max(0, open_ - 200)
            head = flat[lo:open_].rstrip()
            h = _PROTO_RE.search(head[-120:])
            if h:
                off = lo + len(head) - len(head[-120:]) + h.start(1)
                out.setdefault(h.group(1), off)
        return out

    @cached_property
    def global_outputs(self) -> list[int]:
        """Offsets of file-scope ``out`` / ``layout`` declarations."""
        flat = self.top_flat
        out = []
        for m in _OUT_HINT_RE.finditer(flat):
            if m.start() and is_word(flat[m.start() - 1]):
                continue
            head = declaration_head(flat, m.start())
            if (not head and m.start() <= 200) or head.endswith((";", "}")):
                out.append(m.start())
        return out

    # -- positions -------------------------------------------------------------------------
    @cached_property
    def _line_starts(self) -> list[int]:
        return [0] + [m.end() for m in re.finditer("\n", self.code)]

    def position(self, offset: int) -> tuple[int, int]:
        """1-based (line, column) of an offset."""
        i = bisect.bisect_right(self._line_starts, offset) - 1
        return i + 1, offset - self._line_starts[i] + 1

    def line_text(self, line: int) -> str:
        starts = self._line_starts
        end = starts[line] - 1 if line < len(starts) else len(self.code)
        return self.code[starts[line - 1]:end]

    def diag(self, offset: int, severity: str, message: str, code: str) -> Diagnostic:
        line, col = self.position(offset)
        return Diagnostic(self.pass_.path, line, col, severity, message, code,
                          self.line_text(line))

