"""Checks beyond the compiler: what the site rejects or treats differently (codes ST001-ST015).

Shared by ``shadertoy lint`` and ``shadertoy render`` (which fails early with the same messages).
Every check reads the user's own code, so its line and column are the user's.

=====  ========  ==================================================================
code   severity  what
=====  ========  ==================================================================
ST001  error     a ``#version`` line (the site adds ``#version 300 es`` itself)
ST002  error     a redeclared site uniform (``uniform float iTime;``)
ST003  error     a user-defined ``main()``
ST004  error     a missing or wrongly declared ``mainImage`` / ``mainSound`` / ``mainCubemap``
ST005  error     a redefined wrapper name (``shadertoy_out_color``, ``st_assert``, ``outColor``)
ST006  error     ``#include``
ST007  error     ES 1.00 leftovers (``texture2D``, ``gl_FragColor``, ``varying``, ``iGlobalTime``)
ST008  error     a non-ASCII character outside comments
ST009  warning   an ``iChannelN`` read but left unbound by the shader's manifest
ST010  error     an identifier with ``__`` or a ``webgl_`` prefix (ANGLE rejects; glslang warns),
                 or ``samplerExternalOES`` (reserved in ANGLE)
ST011  error     ``#extension`` (the site's header precedes it; ANGLE rejects it there)
ST012  error     an expression whose AST is deeper than ANGLE's 256 (``Expression too complex``)
ST013  error     a call chain deeper than ANGLE's 256 (``Call stack too deep``)
ST014  error     a variable of 64 KiB or more (``Size of declared private variable exceeds ...``)
ST015  error     a file-scope ``in`` variable that is read (the site's vertex shader has no
                 outputs: a link error)
=====  ========  ==================================================================

The checks read the code the compiler sees: comments, and the branches of ``#if`` / ``#ifdef``
/ ``#ifndef`` / ``#elif`` / ``#else`` that are not taken, are skipped (a branch whose condition
cannot be decided here, e.g. on a macro of Common's in another pass, is skipped too: no check
reports what it is not sure the compiler sees). ST012-ST014 compute lower bounds of ANGLE's
figures and report only what certainly exceeds them.
"""

from __future__ import annotations

import bisect
import dataclasses
import itertools
import operator
import re
import sys
from functools import cached_property
from pathlib import Path

from shadertoy_cli.errors import CompileError, Diagnostic
from shadertoy_cli.passes import ENTRY_POINTS, Pass, PassKind
from shadertoy_cli.shader import Shader
from shadertoy_cli.source import check_entry_point
from shadertoy_cli.uniforms import uniforms_for

#: One line per check code, for ``--help``, the docs and SARIF's rule list.
RULES: dict[str, str] = {
    "ST001": "#version line in user code",
    "ST002": "redeclared site uniform",
    "ST003": "user-defined main()",
    "ST004": "missing or wrongly declared entry point",
    "ST005": "redefined name of the site's wrapper",
    "ST006": "#include (the site has none)",
    "ST007": "GLSL ES 1.00 leftover",
    "ST008": "non-ASCII character outside comments",
    "ST009": "iChannel read but unbound in the manifest",
    "ST010": "identifier reserved by WebGL",
    "ST011": "#extension in user code",
    "ST012": "expression too complex for WebGL (AST deeper than 256)",
    "ST013": "call stack too deep for WebGL (more than 256)",
    "ST014": "variable of 64 KiB or more",
    "ST015": "file-scope `in` variable (no vertex output matches it)",
}

MANIFEST = "shadertoy.toml"

_COMMENT_RE = re.compile(r"//[^\n]*|/\*.*?(?:\*/|\Z)", re.S)
_PP_RE = re.compile(r"^[ \t]*#[^\n]*(?:(?<=\\)\n[^\n]*)*", re.M)
_DEFINE_RE = re.compile(r"^[ \t]*#[ \t]*define[ \t]+(\w+)", re.M)
_BRACE_RE = re.compile(r"[{}]")
_PAREN_RE = re.compile(r"[()]")
_NON_ASCII_RE = re.compile(r"[^\x00-\x7f]")
_ES1_RE = re.compile(r"\b(?:texture2D\w*|textureCube\w*|texture3D\w*|gl_FragColor|gl_FragData|"
                     r"varying|attribute|iGlobalTime)\b")
_RESERVED_ID_RE = re.compile(r"\b(?:\w*__\w*|_?webgl_\w*|samplerExternalOES)\b")
_CALL_RE = re.compile(r"([A-Za-z_]\w*)\s*\(")
_CHANNEL_RE = re.compile(r"iCh(?:annel)?([0-3])\b")
_TRAILING_IDENT_RE = re.compile(r"[A-Za-z_]\w*$")
_PROTO_HINT_RE = re.compile(r"\)\s*;")
_PROTO_RE = re.compile(r"(?<![\w.])[A-Za-z_]\w*\s+([A-Za-z_]\w*)$")
# (no leading \b in patterns run over whole files: it defeats re's literal-prefix search)
_OUT_HINT_RE = re.compile(r"out\b|layout\b")
_CONST_STMT_RE = re.compile(r"const\b[^;{}]*")
_IDENT_RE = re.compile(r"[A-Za-z_]\w*")
_STRUCT_RE = re.compile(r"struct\s+([A-Za-z_]\w*)")
_BLOCK_KEYWORD_RE = re.compile(r"\b(?:else|do)\Z")
_MAIN_RE = re.compile(r"main\s*\(\s*\)\s*\{")
_TRAILING_QUALIFIER_RE = re.compile(r"\b(?:flat|smooth|centroid|invariant|highp|mediump|lowp)$")
#: ES 1.00 built-in functions: ordinary names in ES 3.00, so only flagged where called
_ES1_FUNCTION_RE = re.compile(r"\s*\(")
_ES1_WORDS = ("texture2D", "textureCube", "texture3D", "gl_Frag", "varying", "attribute",
              "iGlobalTime")

_ES1_FIX = {
    "texture2D": "use `texture`",
    "texture2DLod": "use `textureLod`",
    "texture2DProj": "use `textureProj`",
    "texture2DProjLod": "use `textureProjLod`",
    "texture2DLodEXT": "use `textureLod`",
    "texture2DGradEXT": "use `textureGrad`",
    "textureCube": "use `texture`",
    "textureCubeLod": "use `textureLod`",
    "textureCubeLodEXT": "use `textureLod`",
    "textureCubeGradEXT": "use `textureGrad`",
    "texture3D": "use `texture`",
    "texture3DLod": "use `textureLod`",
    "gl_FragColor": "write mainImage's `out vec4` parameter (fragColor) instead",
    "gl_FragData": "write mainImage's `out vec4` parameter (fragColor) instead",
    "varying": "a Shadertoy pass has no varyings; use mainImage's fragCoord",
    "attribute": "a Shadertoy pass has no attributes; use mainImage's fragCoord",
    "iGlobalTime": "it was renamed: use `iTime`",
}
#: Predefined macros that contain "__" (expanded by the preprocessor, so never reserved).
_PREDEFINED = {"__LINE__", "__FILE__", "__VERSION__"}

_WRAPPER_NAMES: dict[PassKind, tuple[str, ...]] = {
    PassKind.IMAGE: ("shadertoy_out_color", "st_assert"),
    PassKind.BUFFER: ("outColor",),
    PassKind.SOUND: ("outColor",),
    PassKind.CUBEMAP: ("outColor", "unViewport", "unCorners"),
}


def _is_word(ch: str) -> bool:
    return ch.isalnum() or ch == "_"


def blank_comments(code: str) -> str:
    """``code`` with every comment replaced by spaces; lines, columns and length are kept."""
    if "/" not in code:
        return code
    parts: list[str] = []
    prev = 0
    for m in _COMMENT_RE.finditer(code):
        parts.append(code[prev:m.start()])
        parts.append(_blank(m.group()))
        prev = m.end()
    parts.append(code[prev:])
    return "".join(parts)


def _blank(text: str) -> str:
    if "\n" not in text:
        return " " * len(text)
    return "\n".join(" " * len(x) for x in text.split("\n"))


def _blank_spans(text: str, spans: list[tuple[int, int]]) -> str:
    if not spans:
        return text
    parts: list[str] = []
    prev = 0
    for a, b in spans:
        parts.append(text[prev:a])
        parts.append(_blank(text[a:b]))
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
        return _blank_spans(self.blanked, [m.span() for m in self.directives])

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
        return _pp_regions(self)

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
        return _blank_spans(self.statements, spans) if spans else self.statements

    def is_active(self, offset: int) -> bool:
        return not any(a <= offset < b for a, b in self.inactive)

    @cached_property
    def body_spans(self) -> list[tuple[int, int]]:
        return _nested_spans(self.statements, _BRACE_RE, "{")

    @cached_property
    def top(self) -> str:
        """Only what is at file scope: brace contents blanked."""
        return _blank_spans(self.statements, self.body_spans)

    @cached_property
    def top_flat(self) -> str:
        """File scope with parenthesised contents blanked too (parameter lists, initialisers)."""
        return _blank_spans(self.top, _nested_spans(self.top, _PAREN_RE, "("))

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
            if m.start() and _is_word(flat[m.start() - 1]):
                continue
            head = flat[max(0, m.start() - 200):m.start()].rstrip()
            while True:
                q = _TRAILING_QUALIFIER_RE.search(head[-40:])
                if not q:
                    break
                head = head[:len(head) - len(q.group())].rstrip()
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


# --- preprocessor: which code the compiler sees ------------------------------------------------

_PP_KEYWORD_RE = re.compile(r"[ \t]*#[ \t]*(\w*)")
_PP_NAME_RE = re.compile(r"[ \t]*([A-Za-z_]\w*)(\()?")
_PP_TOKEN_RE = re.compile(r"\s*(?:(0[xX][0-9a-fA-F]+|\d+)[uU]?|([A-Za-z_]\w*)|(&&|\|\||==|!=|<=|>=|"
                          r"<<|>>|[-+*/%<>!~&|^()]))")
#: what the site's prefix and ANGLE define before the user's code
_PREDEFINED_MACROS = {"GL_ES": "1", "__VERSION__": "300", "GL_FRAGMENT_PRECISION_HIGH": "1"}
_UNKNOWN = object()  # a macro whose definition depends on something we could not decide
_FUNCLIKE = object()  # a function-like macro: defined, but no number
_ACTIVE, _UNSURE, _INACTIVE = 2, 1, 0
# binary operators of #if expressions: precedence (higher binds tighter)
_PP_BINARY = {"||": 1, "&&": 2, "|": 3, "^": 4, "&": 5, "==": 6, "!=": 6, "<": 7, ">": 7,
              "<=": 7, ">=": 7, "<<": 8, ">>": 8, "+": 9, "-": 9, "*": 10, "/": 10, "%": 10}


_PP_OPS = {"||": lambda x, y: bool(x or y), "&&": lambda x, y: bool(x and y),
           "|": operator.or_, "^": operator.xor, "&": operator.and_, "==": operator.eq,
           "!=": operator.ne, "<": operator.lt, ">": operator.gt, "<=": operator.le,
           ">=": operator.ge, "<<": operator.lshift, ">>": operator.rshift, "+": operator.add,
           "-": operator.sub, "*": operator.mul}


class _PPUnknown(Exception):
    """An #if expression that cannot be decided here."""


def _pp_eval(text: str, macros: dict[str, object], strict: bool) -> int:
    """The value of an #if expression; :class:`_PPUnknown` when it depends on something
    unknown (a macro defined in code we could not decide, an identifier ANGLE would reject)."""
    toks: list[tuple[str, str]] = []  # (kind, text): "n" number, "i" identifier, "o" operator
    pos = 0
    text = text.rstrip()
    while pos < len(text):
        m = _PP_TOKEN_RE.match(text, pos)
        if m is None:
            if text[pos:].strip():
                raise _PPUnknown
            break
        pos = m.end()
        if m.group(1) is not None:
            toks.append(("n", m.group(1)))
        elif m.group(2) is not None:
            toks.append(("i", m.group(2)))
        else:
            toks.append(("o", m.group(3)))
    # defined(X) / defined X first, then object-like macros with a number as their value
    out: list[tuple[str, str]] = []
    i = 0
    while i < len(toks):
        kind, t = toks[i]
        if kind == "i" and t == "defined":
            j = i + 1
            paren = j < len(toks) and toks[j] == ("o", "(")
            j += paren
            if j >= len(toks) or toks[j][0] != "i":
                raise _PPUnknown
            name = toks[j][1]
            j += 1
            if paren:
                if j >= len(toks) or toks[j] != ("o", ")"):
                    raise _PPUnknown
                j += 1
            if name in macros:
                if macros[name] is _UNKNOWN:
                    raise _PPUnknown
                out.append(("n", "1"))
            elif strict:
                out.append(("n", "0"))
            else:
                raise _PPUnknown
            i = j
            continue
        if kind == "i":
            value = macros.get(t)
            for _ in range(8):  # a macro defined as another macro's name
                if isinstance(value, str) and value in macros:
                    value = macros[value]
                else:
                    break
            if not isinstance(value, str) or not re.fullmatch(r"(?:0[xX][0-9a-fA-F]+|\d+)[uU]?",
                                                              value.strip()):
                raise _PPUnknown  # undefined (an error in ANGLE), function-like or not a number
            out.append(("n", value.strip().rstrip("uU")))
        else:
            out.append((kind, t))
        i += 1

    value, pos = _pp_binary(out, 0, 0)
    if pos != len(out):
        raise _PPUnknown
    return value


def _pp_number(t: str) -> int:
    if t[:2] in ("0x", "0X"):
        return int(t, 16)
    return int(t, 8) if t[:1] == "0" and len(t) > 1 else int(t)


def _pp_unary(toks: list[tuple[str, str]], pos: int) -> tuple[int, int]:
    if pos >= len(toks):
        raise _PPUnknown
    kind, t = toks[pos]
    pos += 1
    if kind == "n":
        return _pp_number(t), pos
    if t == "(":
        v, pos = _pp_binary(toks, pos, 0)
        if pos >= len(toks) or toks[pos][1] != ")":
            raise _PPUnknown
        return v, pos + 1
    if t in ("-", "+", "!", "~"):
        v, pos = _pp_unary(toks, pos)
        return (-v if t == "-" else v if t == "+" else int(not v) if t == "!" else ~v), pos
    raise _PPUnknown


def _pp_binary(toks: list[tuple[str, str]], pos: int, min_prec: int) -> tuple[int, int]:
    left, pos = _pp_unary(toks, pos)
    while pos < len(toks) and toks[pos][0] == "o" and _PP_BINARY.get(toks[pos][1], 0) > min_prec:
        op = toks[pos][1]
        right, pos = _pp_binary(toks, pos + 1, _PP_BINARY[op])
        if op in ("/", "%"):
            if right == 0:
                raise _PPUnknown
            q = abs(left) // abs(right) * (1 if (left < 0) == (right < 0) else -1)
            left = q if op == "/" else left - q * right
        else:
            left = int(_PP_OPS[op](left, right))
    return left, pos


def _pp_regions(a: "Analysis") -> tuple[list[tuple[int, int]], dict[str, object]]:
    """Spans of the code that the compiler may not see: inactive branches of #if / #ifdef /
    #ifndef / #elif / #else, and branches whose condition cannot be decided here (a macro of
    Common's in a pass compiled after it, an identifier that is no macro), and the macros
    defined in the code the compiler sees: name -> replacement text (or a marker)."""
    kind = a.pass_.kind
    macros: dict[str, object] = dict(_PREDEFINED_MACROS)
    if kind is not PassKind.COMMON:
        macros["HW_PERFORMANCE"] = "1"
    else:
        macros["HW_PERFORMANCE"] = _UNKNOWN  # defined in the passes, not in Common alone
    strict = not a.after_common
    spans: list[tuple[int, int]] = []
    # stack of (state of the enclosing code, state of the branch, whether a branch was taken:
    # _ACTIVE yes, _UNSURE maybe, _INACTIVE no)
    stack: list[tuple[int, int, int]] = []
    state = _ACTIVE
    span_start = -1
    text = a.blanked
    if not a.directives:
        return spans, macros
    for d in a.directives:
        km = _PP_KEYWORD_RE.match(d.group())
        word = km.group(1)
        rest = d.group()[km.end():].replace("\\\n", " ")
        if word in ("if", "ifdef", "ifndef", "elif", "else", "endif"):
            prev = state
            if word in ("if", "ifdef", "ifndef"):
                outer = state
                cond = _INACTIVE
                if outer != _INACTIVE:
                    cond = _pp_condition(word, rest, macros, strict)
                state = min(outer, cond)
                stack.append((outer, state, state))
            elif not stack:
                continue  # a stray #elif/#else/#endif: the compiler reports it
            elif word == "endif":
                state = stack.pop()[0]
            else:
                outer, _, taken = stack[-1]
                if taken == _ACTIVE or outer == _INACTIVE:
                    branch = _INACTIVE
                else:
                    cond = (_ACTIVE if word == "else" else
                            _pp_condition("if", rest, macros, strict))
                    branch = min(outer, cond, _UNSURE if taken == _UNSURE else _ACTIVE)
                stack[-1] = (outer, branch, max(taken, branch))
                state = branch
            if prev != _ACTIVE and span_start >= 0:
                spans.append((span_start, d.start()))
                span_start = -1
            if state != _ACTIVE:
                span_start = d.end()
            continue
        if state == _INACTIVE:
            continue
        if word in ("define", "undef"):
            nm = _PP_NAME_RE.match(rest)
            if nm is None:
                continue
            name = nm.group(1)
            if state == _UNSURE:
                macros[name] = _UNKNOWN  # maybe defined, maybe not
            elif word == "define" and nm.group(2):
                macros[name] = _FUNCLIKE
            elif word == "define":
                macros[name] = rest[nm.end():].strip()
            else:
                macros.pop(name, None)
    if span_start >= 0:
        spans.append((span_start, len(text)))
    return spans, macros


def _pp_condition(word: str, rest: str, macros: dict[str, object], strict: bool) -> int:
    if word in ("ifdef", "ifndef"):
        nm = _PP_NAME_RE.match(rest)
        if nm is None:
            return _UNSURE
        name = nm.group(1)
        if name in macros:
            if macros[name] is _UNKNOWN:
                return _UNSURE
            defined = True
        elif strict:
            defined = False
        else:
            return _UNSURE
        return _ACTIVE if defined == (word == "ifdef") else _INACTIVE
    try:
        return _ACTIVE if _pp_eval(rest, macros, strict) else _INACTIVE
    except (_PPUnknown, RecursionError, ValueError, OverflowError):
        return _UNSURE


def _compiled_text(a: Analysis) -> str:
    """``blanked`` without what the compiler never tokenises: branches not taken, the
    replacement text of macros the code never uses, ``#pragma`` lines."""
    text = a.blanked
    spans = list(a.inactive)
    for d in a.directives:
        if d.group().isascii() or not a.is_active(d.start()):
            continue
        km = _PP_KEYWORD_RE.match(d.group())
        if km.group(1) == "pragma":
            spans.append(d.span())
        elif km.group(1) == "define":
            nm = _PP_NAME_RE.match(d.group(), km.end())
            if nm and not re.search(r"\b" + nm.group(1) + r"\b", a.active):
                spans.append((d.start() + nm.end(), d.end()))
    return _blank_spans(text, sorted(spans)) if spans else text


# --- ANGLE's limits: expression complexity, call-stack depth, variable size ---------------------

#: ANGLE's ``MaxExpressionComplexity`` (the AST depth, the root block at 0) and
#: ``MaxCallStackDepth`` in WebGL; a private variable must be smaller than 64 KiB
MAX_AST_DEPTH = 256
MAX_CALL_DEPTH = 256
MAX_VARIABLE_BYTES = 64 * 1024
#: statements shorter than this (non-blank characters) are not parsed for their depth
_LONG_STATEMENT = 200
_AT_LEAST_LONG = _LONG_STATEMENT.__le__
_SEGMENT_RE = re.compile(r"[^;{}]+")
_EXPR_TOKEN_RE = re.compile(
    r"(0[xX][0-9a-fA-F]+[uU]?|\d+\.?\d*(?:[eE][+-]?\d+)?[fFuU]?|\.\d+(?:[eE][+-]?\d+)?[fF]?)"
    r"|([A-Za-z_]\w*)"
    r"|(<<=|>>=|\+\+|--|<<|>>|<=|>=|==|!=|&&|\|\||\^\^|[-+*/%&|^]=|[-+*/%<>=!~&|^?:.,()\[\]])")
_SWIZZLE_RE = re.compile(r"[xyzw]{1,4}|[rgba]{1,4}|[stpq]{1,4}")
_BASIC_TYPES = {
    "float": 1, "int": 1, "uint": 1, "bool": 1,
    "vec2": 2, "ivec2": 2, "uvec2": 2, "bvec2": 2, "vec3": 3, "ivec3": 3, "uvec3": 3,
    "bvec3": 3, "vec4": 4, "ivec4": 4, "uvec4": 4, "bvec4": 4,
    "mat2": 4, "mat2x2": 4, "mat3": 9, "mat3x3": 9, "mat4": 16, "mat4x4": 16,
    "mat2x3": 6, "mat3x2": 6, "mat2x4": 8, "mat4x2": 8, "mat3x4": 12, "mat4x3": 12,
}
_QUALIFIERS = {"const", "highp", "mediump", "lowp", "in", "out", "inout", "uniform", "flat",
               "smooth", "centroid", "invariant", "precise"}
_ASSIGN_OPS = {"=", "+=", "-=", "*=", "/=", "%=", "<<=", ">>=", "&=", "^=", "|="}
#: binary operators: precedence (higher binds tighter); assignments are right-associative
_BINARY_PREC = {",": 1, **{op: 2 for op in _ASSIGN_OPS}, "||": 4, "^^": 5, "&&": 6, "|": 7,
                "^": 8, "&": 9, "==": 10, "!=": 10, "<": 11, ">": 11, "<=": 11, ">=": 11,
                "<<": 12, ">>": 12, "+": 13, "-": 13, "*": 14, "/": 14, "%": 14}


class _Unparsable(Exception):
    """Code the depth parser does not model (a macro, an unknown construct): not reported."""


@dataclasses.dataclass(frozen=True)
class _Node:
    """A parsed subexpression: a lower bound of its height in ANGLE's AST (a leaf is 1),
    whether it may be folded to a constant, whether it is a swizzle (ANGLE merges a swizzle
    of a swizzle) and whether it certainly has side effects (ANGLE drops a comma's left side
    without them)."""

    height: int
    const: bool = False
    swizzle: bool = False
    effects: bool = False


_CONST_LEAF = _Node(1, True)


class _DepthParser:
    """Precedence climbing over one statement's tokens, computing :class:`_Node`s.

    Lower bounds only: a subtree whose leaves may all be constants counts as one (folded)
    node, a swizzle of several components as none (it may be a no-op), unary ``+`` as none."""

    def __init__(self, toks: list[tuple[str, str]], ctx: "_DepthContext"):
        self.toks = toks
        self.i = 0
        self.ctx = ctx

    def peek(self, k: int = 0) -> tuple[str, str]:
        j = self.i + k
        return self.toks[j] if j < len(self.toks) else ("", "")

    def take(self, text: str) -> None:
        if self.peek()[1] != text:
            raise _Unparsable
        self.i += 1

    def expr(self, min_prec: int = 1) -> _Node:
        left = self.unary()
        while True:
            kind, t = self.peek()
            if kind != "o":
                return left
            if t == "?":
                if min_prec > 3:
                    return left
                self.i += 1
                a = self.expr(1)
                self.take(":")
                b = self.expr(3)
                if left.const:  # folded to one of the branches
                    left = a if a.height <= b.height else b
                else:
                    left = _Node(1 + max(left.height, a.height, b.height),
                                 effects=left.effects or a.effects or b.effects)
                continue
            prec = _BINARY_PREC.get(t)
            if prec is None or prec < min_prec:
                return left
            self.i += 1
            right = self.expr(prec if prec == 2 else prec + 1)
            left = self.binary(t, left, right)

    @staticmethod
    def binary(op: str, left: _Node, right: _Node) -> _Node:
        effects = left.effects or right.effects
        if op == ",":
            if not left.effects:
                return right  # ANGLE may drop a left side without side effects
            return _Node(1 + max(left.height, right.height), effects=True)
        if op in _ASSIGN_OPS:
            return _Node(1 + max(left.height, right.height), effects=True)
        if left.const and (right.const or op in ("&&", "||", "^^")):
            return _Node(1, right.const, effects=effects)
        return _Node(1 + max(left.height, right.height), effects=effects)

    def unary(self) -> _Node:
        kind, t = self.peek()
        self.i += 1
        if kind == "n":
            node = _CONST_LEAF
        elif kind == "i":
            node = self.name(t)
        elif t == "(":
            node = self.expr(1)
            self.take(")")
        elif t in ("-", "!", "~"):
            e = self.unary()
            node = _CONST_LEAF if e.const else _Node(1 + e.height, effects=e.effects)
        elif t == "+":
            node = self.unary()
        elif t in ("++", "--"):
            node = _Node(1 + self.unary().height, effects=True)
        else:
            raise _Unparsable
        return self.postfix(node)

    def name(self, t: str) -> _Node:
        ctx = self.ctx
        if t in ctx.macros:
            raise _Unparsable
        if t in ("true", "false"):
            return _CONST_LEAF
        nxt = self.peek()[1]
        if nxt == "[" and (t in _BASIC_TYPES or t in ctx.structs):
            # an array constructor: T[](...) or T[N](...)
            depth = 0
            while True:
                k, x = self.peek()
                if not k:
                    raise _Unparsable
                self.i += 1
                depth += (x == "[") - (x == "]")
                if depth == 0:
                    break
            nxt = self.peek()[1]
            if nxt != "(":
                raise _Unparsable
        if nxt == "(":
            self.i += 1
            args: list[_Node] = []
            if self.peek()[1] != ")":
                while True:
                    args.append(self.expr(2))
                    if self.peek()[1] != ",":
                        break
                    self.i += 1
            self.take(")")
            user = t in ctx.functions
            if not user and args and all(a.const for a in args):
                return _CONST_LEAF  # a constructor or built-in of constants: folded
            return _Node(1 + max((a.height for a in args), default=0), effects=user or any(
                a.effects for a in args))
        return _CONST_LEAF if t in ctx.consts or t.startswith("gl_Max") else _Node(1)

    def postfix(self, node: _Node) -> _Node:
        while True:
            kind, t = self.peek()
            if t == "[":
                self.i += 1
                index = self.expr(1)
                self.take("]")
                node = (_CONST_LEAF if node.const and index.const else
                        _Node(1 + max(node.height, index.height),
                              effects=node.effects or index.effects))
            elif t == ".":
                self.i += 1
                k, field = self.peek()
                if k != "i":
                    raise _Unparsable
                self.i += 1
                if field == "length" and self.peek()[1] == "(":
                    self.take("(")
                    self.take(")")
                    node = _CONST_LEAF
                elif _SWIZZLE_RE.fullmatch(field):
                    grows = len(field) == 1 and not node.swizzle and not node.const
                    node = _Node(node.height + grows, node.const, True, node.effects)
                else:
                    node = _Node(1 if node.const else node.height + 1, node.const,
                                 effects=node.effects)
            elif t in ("++", "--"):
                self.i += 1
                node = _Node(1 + node.height, effects=True)
            else:
                return node


@dataclasses.dataclass
class _DepthContext:
    macros: set[str]
    functions: set[str]
    consts: set[str]
    structs: set[str]


def _statement_depth(toks: list[tuple[str, str]], ctx: _DepthContext) -> int:
    """How far below the statement's own node its deepest AST node lies (a lower bound), for
    the forms ANGLE's AST gives a known shape: declarations, expression statements, ``return``,
    ``if`` / ``while`` / ``else`` / ``do`` without braces, the statement after a ``for``
    header; :class:`_Unparsable` otherwise."""
    p = _DepthParser(toks, ctx)
    extra = 0
    deepest = 0
    # the end of a for header: `i++) statement`
    depth = 0
    for j, (k, x) in enumerate(toks):
        depth += (x == "(") - (x == ")")
        if depth < 0:
            p.i = j + 1
            extra = 2  # loop, its body block, the statement
            break
    while True:
        k, t = p.peek()
        if t == "else" or t == "do":
            p.i += 1
            extra += 2
        elif t in ("if", "while", "switch"):
            p.i += 1
            p.take("(")
            cond = p.expr(1)
            p.take(")")
            deepest = max(deepest, extra + cond.height)  # the condition hangs below the node
            extra += 2
        elif t in ("case", "default"):
            while p.peek()[1] not in (":", ""):
                p.i += 1
            p.take(":")
        else:
            break
    k, t = p.peek()
    if not k:
        return deepest
    if t == "return":
        p.i += 1
        if p.peek()[0]:
            deepest = max(deepest, extra + p.expr(1).height)
        return deepest
    if t in ("for", "struct", "precision"):
        raise _Unparsable
    j = p.i
    while p.peek(0)[1] in _QUALIFIERS:
        p.i += 1
    k, t = p.peek()
    nxt = p.peek(1)[1]
    if k == "i" and (t in _BASIC_TYPES or t in ctx.structs) and (p.peek(1)[0] == "i" or nxt == "["):
        p.i += 1
        if p.peek()[1] == "[":
            while p.peek()[1] not in ("]", ""):
                p.i += 1
            p.take("]")
        while True:  # declarators: name [dims] [= initialiser]
            if p.peek()[0] != "i":
                raise _Unparsable
            p.i += 1
            while p.peek()[1] == "[":
                while p.peek()[1] not in ("]", ""):
                    p.i += 1
                p.take("]")
            if p.peek()[1] == "=":
                p.i += 1
                # the declaration, its `=` node, the initialiser
                deepest = max(deepest, extra + 1 + p.expr(2).height)
            if p.peek()[1] != ",":
                break
            p.i += 1
        return deepest
    p.i = j
    return max(deepest, extra + p.expr(1).height - 1)


def _depth_context(a: Analysis, common: "Analysis | None") -> _DepthContext:
    macros = set(a.macros)
    functions = set(a.functions)
    text = a.active
    if common is not None:
        macros |= common.macros
        functions |= set(common.functions)
        text = common.active + "\n" + text
    consts: set[str] = set()
    for m in _CONST_STMT_RE.finditer(text):
        consts.update(_IDENT_RE.findall(m.group()))
    return _DepthContext(macros, functions, consts, set(_STRUCT_RE.findall(text)))


def _brace_depth(a: Analysis, offset: int) -> int | None:
    """The AST depth of a statement at ``offset`` (file scope 1, a function body's statements
    3, +2 in the block of an ``if`` / ``for`` / ``while`` / ``else`` / ``do`` / ``switch``, +1 in
    a bare block); None inside a struct or anything else that is not a function body."""
    text = a.active
    stack: list[int] = []
    outer = -1
    for m in _BRACE_RE.finditer(text, 0, offset):
        if m.group() == "}":
            if stack:
                stack.pop()
        elif not stack:
            outer = m.end()
            stack.append(0)
        else:
            head = text[max(0, m.start() - 8):m.start()].rstrip()
            stack.append(2 if head.endswith(")") or _BLOCK_KEYWORD_RE.search(head) else 1)
    if not stack:
        return 1
    if outer not in {s for spans in a.functions.values() for s, _ in spans}:
        return None
    return 3 + sum(stack[1:])


def _has_long_statement(text: str) -> bool:
    """Whether some run between ``;``, ``{`` and ``}`` has ``_LONG_STATEMENT`` non-blank
    characters (C-speed filters first: most statements are short)."""
    parts = text.split(";")
    for x in itertools.compress(parts, map(_AT_LEAST_LONG, map(len, parts))):
        if len(x) - x.count(" ") - x.count("\n") < _LONG_STATEMENT:
            continue
        for y in x.replace("{", ";").replace("}", ";").split(";"):
            if len(y) - y.count(" ") - y.count("\n") >= _LONG_STATEMENT:
                return True
    return False


def _complexity(a: Analysis, common: Analysis | None) -> list[Diagnostic]:
    """ST012: statements whose AST ANGLE finds deeper than 256 (``Expression too complex.``)."""
    text = a.active
    if not _has_long_statement(text):
        return []
    ctx: _DepthContext | None = None
    out = []
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 20000))
    try:
        for m in _SEGMENT_RE.finditer(text):
            seg = m.group()
            if (len(seg) < _LONG_STATEMENT or
                    len(seg) - seg.count(" ") - seg.count("\n") < _LONG_STATEMENT):
                continue
            base = _brace_depth(a, m.start())
            if base is None:
                continue
            ctx = ctx or _depth_context(a, common)
            toks = [("n", x) if x else ("i", y) if y else ("o", z)
                    for x, y, z in _EXPR_TOKEN_RE.findall(seg)]
            try:
                depth = base + _statement_depth(toks, ctx)
            except (_Unparsable, RecursionError):
                continue
            if depth > MAX_AST_DEPTH:
                start = m.start() + len(seg) - len(seg.lstrip())
                out.append(a.diag(start, "error", f"expression too complex for WebGL: this "
                                  f"statement's syntax tree is {depth} levels deep and ANGLE "
                                  f"allows {MAX_AST_DEPTH} (the site says `Expression too "
                                  "complex.`); split it into several statements with "
                                  "temporary variables", "ST012"))
    finally:
        sys.setrecursionlimit(limit)
    return out


def _call_depth(a: Analysis, common: Analysis | None) -> list[Diagnostic]:
    """ST013: a call chain deeper than ANGLE's 256 (``Call stack too deep``), counting the
    site's main() above the entry point. A function's depth is its longest chain of calls to
    this pass's functions (0 for one that calls none); ANGLE fails any function of depth 256
    or more, called or not."""
    funcs = a.functions
    if sum(len(v) for v in funcs.values()) < MAX_CALL_DEPTH - 1:
        return []
    text = a.active
    macros = a.macros | (common.macros if common is not None else set())
    bodies = sorted((s, e, name) for name, spans in funcs.items() for s, e in spans)
    left = {name: len(spans) for name, spans in funcs.items()}  # overloads not yet seen
    depth: dict[str, int] = {}  # by name: the least over its overloads, once all are seen
    best: dict[str, str] = {}
    seen_min: dict[str, tuple[int, str | None]] = {}
    first_over: tuple[int, str, int] | None = None
    for s, e, name in bodies:
        d, via = 0, None
        for m in _CALL_RE.finditer(text, s, e):
            callee = m.group(1)
            if callee == name or callee not in funcs or callee in macros:
                continue
            cd = depth.get(callee, 0) + 1  # a callee not complete yet: at least 0 deep
            if cd > d:
                d, via = cd, callee
        prev = seen_min.get(name)
        if prev is None or d < prev[0]:
            seen_min[name] = (d, via)
        left[name] -= 1
        if left[name] == 0:
            depth[name], v = seen_min[name]
            if v is not None:
                best[name] = v
            if depth[name] >= MAX_CALL_DEPTH and first_over is None:
                first_over = (a.definitions[name], name, depth[name])
    entry = ENTRY_POINTS.get(a.pass_.kind, ("", ""))[0]
    if first_over is None and entry in depth and depth[entry] + 1 >= MAX_CALL_DEPTH:
        first_over = (a.definitions[entry], entry, depth[entry])
    if first_over is None:
        return []
    off, name, d = first_over
    chain = [name]
    while chain[-1] in best and len(chain) <= d:
        chain.append(best[chain[-1]])
    shown = " → ".join(chain) if len(chain) <= 6 else (
        " → ".join(chain[:3]) + " → … → " + " → ".join(chain[-2:]))
    if d >= MAX_CALL_DEPTH:
        what = f"`{name}` starts a chain of calls {d + 1} functions deep ({shown})"
    else:
        what = (f"the site's main() calls `{name}`, which starts a chain of calls {d + 1} "
                f"functions deep ({shown}), {d + 2} with main()")
    return [a.diag(off, "error", f"{what}: WebGL allows call stacks {MAX_CALL_DEPTH} deep at "
                   "most (the site says `Call stack too deep`); merge some of these functions "
                   "or make the chain shorter", "ST013")]


_BIG_DIM_RE = re.compile(r"\[\s*(?:[1-9]\d{2,}|0[xX][0-9a-fA-F]{2,})")
_CONST_INT_RE = re.compile(r"const\s+(?:(?:highp|mediump|lowp)\s+)?u?int\s+([A-Za-z_]\w*)\s*=\s*"
                           r"([^;,]*)")
_BIG_VALUE_RE = re.compile(r"\(?\s*(?:[1-9]\d{2,}|0[xX][0-9a-fA-F]{2,})[uU]?(?![.\w])")
#: a `const int` sizing an array is only looked for where one of these occurs
_CONST_INT_HINTS = ("const int", "const uint", "const highp", "const mediump", "const lowp")
_DECL_HEAD_RE = re.compile(r"\s*((?:(?:const|highp|mediump|lowp|in|out|inout|flat|smooth|"
                           r"centroid|invariant|precise|uniform)\s+)*)([A-Za-z_]\w*)\s*"
                           r"([A-Za-z_]\w*)?\s*\Z")
_DIM_RE = re.compile(r"\s*\[([^\[\]]*)\]")
_NAME_AT_RE = re.compile(r"\s*([A-Za-z_]\w*)")
_STRUCT_BODY_RE = re.compile(r"struct\s+([A-Za-z_]\w*)\s*\{([^{}]*)\}")
_MEMBER_RE = re.compile(r"\s*(?:(?:highp|mediump|lowp|precise)\s+)*([A-Za-z_]\w*)\s*"
                        r"((?:\[[^\]]*\]\s*)*)(.*)\Z", re.S)


def _int_value(text: str, env: dict[str, object]) -> int | None:
    try:
        v = _pp_eval(text, env, strict=False)
    except (_PPUnknown, RecursionError, ValueError, OverflowError):
        return None
    return v if v > 0 else None


def _struct_sizes(text: str, env: dict[str, object]) -> dict[str, int]:
    """Bytes of each struct whose members are all of known size (tightly packed, as ANGLE
    counts them)."""
    sizes: dict[str, int] = {}
    for m in _STRUCT_BODY_RE.finditer(text):
        total = 0
        for member in m.group(2).split(";"):
            if not member.strip():
                continue
            mm = _MEMBER_RE.match(member)
            t = mm.group(1) if mm else ""
            size = 4 * _BASIC_TYPES[t] if t in _BASIC_TYPES else sizes.get(t)
            if size is None:
                total = -1
                break
            for dim in _DIM_RE.findall(mm.group(2)):
                n = _int_value(dim, env)
                if n is None:
                    total = -1
                    break
                size *= n
            names = [x for x in mm.group(3).split(",") if x.strip()]
            for x in names:
                k = size
                for dim in _DIM_RE.findall(x):
                    n = _int_value(dim, env)
                    k = k * n if n is not None and k > 0 else -1
                if k < 0 or size < 0:
                    total = -1
                    break
                total += k
            if total < 0:
                break
        if total > 0:
            sizes[m.group(1)] = total
    return sizes


def _variable_sizes(a: Analysis) -> list[Diagnostic]:
    """ST014: a variable of 64 KiB or more (ANGLE: ``Size of declared private variable exceeds
    implementation-defined limit``): locals, globals, constants and parameters, their size the
    components times 4 bytes, tightly packed (measured: ``float[16383]`` and ``vec3[5461]``
    pass, ``float[16384]``, ``vec2[8192]``, ``mat3[1821]`` fail). Only arrays whose sizes are
    integer literals, ``#define``d numbers or ``const int``s; uniforms are not private."""
    text = a.active
    env: dict[str, object] | None = None
    candidates = [m.start() for m in _BIG_DIM_RE.finditer(text)]
    named: list[str] = []
    for name, value in a.macro_env.items():
        if isinstance(value, str) and name not in _PREDEFINED_MACROS and _BIG_VALUE_RE.match(value):
            named.append(name)
    has_const_int = any(x in text for x in _CONST_INT_HINTS)
    if has_const_int:
        for m in _CONST_INT_RE.finditer(text):
            if _BIG_VALUE_RE.match(m.group(2)):
                named.append(m.group(1))
    for name in named:
        candidates += [m.start() for m in re.finditer(r"\[\s*" + re.escape(name) + r"\b", text)]
    if not candidates:
        return []
    env = dict(a.macro_env)
    for m in _CONST_INT_RE.finditer(text) if has_const_int else ():
        v = _int_value(m.group(2), env)
        if v is not None:
            env[m.group(1)] = str(v)
    structs: dict[str, int] | None = None
    out = []
    done: set[int] = set()
    for p in sorted(set(candidates)):
        start = max(text.rfind(c, 0, p) for c in ";{}(,") + 1
        head = _DECL_HEAD_RE.match(text, start, p)
        if head is None:
            continue
        quals, type_, name = head.group(1).split(), head.group(2), head.group(3)
        if "uniform" in quals or type_ in _QUALIFIERS or type_ in ("return", "else"):
            continue
        if type_ in _BASIC_TYPES:
            elem = 4 * _BASIC_TYPES[type_]
        else:
            if structs is None:
                structs = _struct_sizes(a.statements, env)
            if type_ not in structs:
                continue
            elem = structs[type_]
        count = 1
        pos = p
        dims = []
        while True:
            dm = _DIM_RE.match(text, pos)
            if dm is None:
                break
            dims.append(dm.group(1))
            pos = dm.end()
        name_at = head.start(3)
        if name is None:  # `float[N] a`
            nm = _NAME_AT_RE.match(text, pos)
            if nm is None:
                continue
            name, name_at = nm.group(1), nm.start(1)
        for dim in dims:
            n = _int_value(dim, env)
            if n is None:
                count = 0
                break
            count *= n
        size = elem * count
        if size < MAX_VARIABLE_BYTES or name_at in done:
            continue
        done.add(name_at)
        what = f"{count} × {type_}" if count > 1 else type_
        out.append(a.diag(name_at, "error", f"`{name}` takes {size} bytes ({what}): WebGL "
                          f"rejects a variable of 64 KiB ({MAX_VARIABLE_BYTES} bytes) or more "
                          "(the site says `Size of declared private variable exceeds "
                          "implementation-defined limit`); make it smaller, or compute the "
                          "values instead of storing them", "ST014"))
    return out


_IN_RE = re.compile(r"in\s")
_IN_DECL_RE = re.compile(r"in\s+(?:(?:highp|mediump|lowp)\s+)?[A-Za-z_]\w*\s+([A-Za-z_]\w*)")


def _global_inputs(a: Analysis) -> list[Diagnostic]:
    """ST015: a file-scope ``in`` variable the code reads: the site's vertex shader has no
    outputs, so the program fails to link (an unused one links)."""
    flat = a.top_flat
    out = []
    for m in _IN_RE.finditer(flat):
        if m.start() and _is_word(flat[m.start() - 1]):
            continue
        head = flat[max(0, m.start() - 200):m.start()].rstrip()
        while True:
            q = _TRAILING_QUALIFIER_RE.search(head[-40:])
            if not q:
                break
            head = head[:len(head) - len(q.group())].rstrip()
        if head and not head.endswith((";", "}")):
            continue
        d = _IN_DECL_RE.match(flat, m.start())
        if d is None or a.active[m.start()] != "i":
            continue
        name = d.group(1)
        uses = len(re.findall(r"\b" + re.escape(name) + r"\b", a.active))
        if uses < 2:
            continue  # never read: ANGLE links it
        out.append(a.diag(m.start(), "error", f"`{name}` is a file-scope `in` variable, but the "
                          "site's vertex shader has no outputs: WebGL2 fails to link the pass "
                          f"(`FRAGMENT varying {name} does not match any VERTEX varying`); use "
                          "mainImage's fragCoord (e.g. `fragCoord / iResolution.xy`) or a "
                          "global variable you assign instead", "ST015"))
    return out


def _entry_point(a: Analysis) -> Diagnostic | None:
    """:func:`source.check_entry_point`, given the comment-free code (it strips comments
    itself, which is the slow part), with the source line put back."""
    if a.pass_.kind not in ENTRY_POINTS:
        return None
    d = check_entry_point(dataclasses.replace(a.pass_, code=a.blanked))
    if d is None or d.line is None:
        return d
    return dataclasses.replace(d, source_line=a.line_text(d.line))


def _uniform_names(kind: PassKind, sampler_types: tuple[str, ...]) -> dict[str, str]:
    """The site's uniforms in a pass of ``kind``: name -> its declaration."""
    out = {u.name: f"uniform {u.glsl_type} {u.name}{f'[{u.array}]' if u.array else ''};"
           for u in uniforms_for(kind)}
    if kind is not PassKind.COMMON:
        for i, st in enumerate(sampler_types):
            out[f"iChannel{i}"] = f"uniform {st} iChannel{i};"
    if kind is PassKind.IMAGE:
        for i, st in enumerate(sampler_types):
            out[f"iCh{i}"] = f"uniform struct {{ {st} sampler; ... }} iCh{i};"
    return out


def _context_passes(pass_: Pass, shader: Shader | None) -> list[Pass]:
    """The passes whose header ``pass_``'s code is compiled under (Common: every other pass)."""
    if pass_.kind is not PassKind.COMMON:
        return [pass_]
    if shader is None:
        return [Pass("Image", PassKind.IMAGE, "")]
    others = [p for p in shader.passes.values() if p.kind is not PassKind.COMMON]
    return others or [Pass("Image", PassKind.IMAGE, "")]


def site_checks(pass_: Pass, shader: Shader | None = None, *,
                analysis: Analysis | None = None) -> list[Diagnostic]:
    """Diagnostics for one pass's own code (before compiling), sorted by position.

    ``shader`` gives a Common pass the passes it is pasted into; without it Common is checked
    as pasted into an Image pass."""
    common_pass = shader.common if shader is not None else None
    if pass_.kind is PassKind.COMMON:
        common_pass = None
    a = analysis or Analysis(pass_, after_common=common_pass is not None)
    out: list[Diagnostic] = []
    d = _entry_point(a)
    if d is not None:
        out.append(d)
    contexts = _context_passes(pass_, shader)

    # ST001 / ST006 / ST011: directives
    for m in a.directives:
        dm = re.match(r"[ \t]*#[ \t]*(version|include|extension)\b", m.group())
        if dm is None or not a.is_active(m.start()):
            continue
        if dm.group(1) == "version":
            out.append(a.diag(m.start(), "error", "remove this #version line: the site puts "
                              "`#version 300 es` before your code itself", "ST001"))
        elif dm.group(1) == "extension":
            out.append(a.diag(m.start(), "error", "remove this #extension line: the site's "
                              "header precedes your code, and WebGL2 takes #extension only "
                              "before any code (`extension directive must occur before any "
                              "non-preprocessor tokens in ESSL3`); GLSL ES 3.00 has dFdx, "
                              "dFdy, fwidth, textureLod, textureGrad and gl_FragDepth built in",
                              "ST011"))
        else:
            out.append(a.diag(m.start(), "error", "the site has no #include: paste the included "
                              "code into this tab or into the Common tab", "ST006"))

    # ST002: redeclared site uniforms
    if "uniform" in a.top:
        site_uniforms: dict[str, str] = {}
        for p in contexts:
            for k, v in _uniform_names(p.kind, p.sampler_types).items():
                site_uniforms.setdefault(k, v)
        for m in re.finditer(r"\buniform\b[^;]*", a.top):
            for n in re.finditer(r"\b[A-Za-z_]\w*\b", m.group()):
                if n.group() in site_uniforms:
                    out.append(a.diag(m.start() + n.start(), "error",
                                      f"`{n.group()}` is already declared by the site "
                                      f"(`{site_uniforms[n.group()]}`): remove this declaration",
                                      "ST002"))

    # ST003: a user main()
    for m in _MAIN_RE.finditer(a.top_flat):
        if m.start() and _is_word(a.top_flat[m.start() - 1]):
            continue
        entry = ENTRY_POINTS.get(pass_.kind, ("mainImage", ""))[0]
        what = ("calls your mainImage / mainSound / mainCubemap" if pass_.kind is PassKind.COMMON
                else f"calls your {entry}")
        out.append(a.diag(m.start(), "error", f"remove this main(): the site defines main() "
                          f"itself and {what}", "ST003"))

    # ST005: the wrapper's own names, redefined at file scope
    names = {n: p.name for p in reversed(contexts) for n in _WRAPPER_NAMES.get(p.kind, ())
             if n in a.top_flat}
    if names:
        pat = re.compile(r"\b(" + "|".join(names) + r")\b(\s*\(\s*\)\s*\{|\s*[;=\[,])")
        for m in pat.finditer(a.top_flat):
            n = m.group(1)
            what = "function" if "(" in m.group(2) else "variable"
            out.append(a.diag(m.start(), "error", f"`{n}` is defined by the site's {names[n]} "
                              f"pass wrapper: rename your {what}", "ST005"))

    # ST007: ES 1.00 leftovers (unless the user #defines or defines the name; the texture
    # functions only where called: in ES 3.00 their names are free for variables)
    es1 = any(w in a.statements for w in _ES1_WORDS)
    code = a.active if es1 else ""
    for m in (_ES1_RE.finditer(code) if es1 else ()):
        n = m.group()
        if n not in _ES1_FIX or n in a.macros or n in a.functions:
            continue
        if n.startswith("texture") and not _ES1_FUNCTION_RE.match(code, m.end()):
            continue
        if n == "iGlobalTime" and re.search(r"\biGlobalTime\b", a.top):
            continue
        out.append(a.diag(m.start(), "error", f"`{n}` is GLSL ES 1.00 (WebGL 1); the site "
                          f"compiles GLSL ES 3.00: {_ES1_FIX[n]}", "ST007"))

    # ST008: non-ASCII outside comments, once per line
    if not a.blanked.isascii():
        seen = set()
        for m in _NON_ASCII_RE.finditer(_compiled_text(a)):
            line = a.position(m.start())[0]
            if line in seen:
                continue
            seen.add(line)
            ch = m.group()
            out.append(a.diag(m.start(), "error", f"non-ASCII character {ch!r} (U+{ord(ch):04X}) "
                              "outside a comment: the site rejects the shader; use ASCII",
                              "ST008"))

    # ST010: identifiers WebGL reserves (glslang only warns about "__")
    st = a.statements
    if "__" in st or "webgl_" in st or "samplerExternalOES" in st:
        seen_names: set[str] = set()
        for m in _RESERVED_ID_RE.finditer(a.active):
            n = m.group()
            if n in a.macros or n in _PREDEFINED or n in seen_names:
                continue
            seen_names.add(n)  # once, where it is first declared (as ANGLE reports it)
            why = ("identifiers containing `__` are reserved in WebGL and the site rejects them"
                   if "__" in n else "identifiers starting with `webgl_` are reserved in WebGL "
                   "and the site rejects them" if "webgl_" in n else "a type name reserved in "
                   "WebGL (ANGLE), so the site rejects it as a name")
            out.append(a.diag(m.start(), "error", f"`{n}`: {why}; rename it", "ST010"))

    # ST012-ST015: ANGLE's limits, and inputs nothing feeds
    common = None
    if common_pass is not None and (a.after_common or analysis is None):
        common = Analysis(common_pass)
    out += _complexity(a, common)
    out += _call_depth(a, common)
    out += _variable_sizes(a)
    out += _global_inputs(a)
    out.sort(key=lambda d: (d.line or 0, d.column or 0))
    return out


def has_manifest(shader: Shader) -> bool:
    """Whether the shader came from a folder with a ``shadertoy.toml`` (its channel bindings)."""
    if getattr(shader, "manifest", None) is not None:
        return True
    p = Path(shader.path)
    return p.is_dir() and (p / MANIFEST).is_file()


def channel_checks(shader: Shader, manifest: bool | None = None) -> list[Diagnostic]:
    """ST009: an ``iChannelN`` a pass reads that the manifest leaves unbound (a warning).

    Only for shaders with a manifest (``manifest`` overrides the detection): without one, the
    channels are unknown rather than unbound."""
    if not (has_manifest(shader) if manifest is None else manifest):
        return []
    drawing = [p for p in shader.passes.values() if p.kind is not PassKind.COMMON]
    out = []
    for p in shader.passes.values():
        a = Analysis(p)
        seen = set()
        for m in _CHANNEL_RE.finditer(a.blanked):
            if m.start() and _is_word(a.blanked[m.start() - 1]):
                continue
            i = int(m.group(1))
            if i in seen:
                continue
            seen.add(i)
            targets = drawing if p.kind is PassKind.COMMON else [p]
            unbound = [t.name for t in targets if t.channels[i] is None]
            if not unbound:
                continue
            where = "" if p.kind is not PassKind.COMMON else f" of {', '.join(unbound)}"
            out.append(a.diag(m.start(), "warning", f"iChannel{i} is read but {MANIFEST} binds "
                              f"nothing to iChannel{i}{where}: the site samples an unbound "
                              "channel as black; bind an input or stop reading it", "ST009"))
    return out


def shader_checks(shader: Shader, manifest: bool | None = None) -> list[Diagnostic]:
    """Every site check of every pass of ``shader``, then the channel checks."""
    out = [d for p in shader.passes.values() for d in site_checks(p, shader)]
    return out + channel_checks(shader, manifest)


def precheck(shader: Shader) -> None:
    """Raise :class:`CompileError` with every site-check error of the shader's passes."""
    diags = [d for p in shader.passes.values() for d in site_checks(p, shader)
             if d.severity == "error"]
    if diags:
        raise CompileError(diags)
