"""Checks beyond the compiler: what the site rejects or treats differently (codes ST001-ST010).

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
ST010  error     an identifier with ``__`` or a ``webgl_`` prefix (ANGLE rejects; glslang warns)
=====  ========  ==================================================================
"""

from __future__ import annotations

import bisect
import dataclasses
import re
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
_RESERVED_ID_RE = re.compile(r"\b(?:\w*__\w*|_?webgl_\w*)\b")
_CALL_RE = re.compile(r"([A-Za-z_]\w*)\s*\(")
_CHANNEL_RE = re.compile(r"iCh(?:annel)?([0-3])\b")
_TRAILING_IDENT_RE = re.compile(r"[A-Za-z_]\w*$")
_PROTO_HINT_RE = re.compile(r"\)\s*;")
_PROTO_RE = re.compile(r"(?<![\w.])[A-Za-z_]\w*\s+([A-Za-z_]\w*)$")
# (no leading \b in patterns run over whole files: it defeats re's literal-prefix search)
_OUT_HINT_RE = re.compile(r"out\b|layout\b")
_MAIN_RE = re.compile(r"main\s*\(\s*\)\s*\{")
_TRAILING_QUALIFIER_RE = re.compile(r"\b(?:flat|smooth|centroid|invariant|highp|mediump|lowp)$")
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

    def __init__(self, pass_: Pass):
        self.pass_ = pass_
        self.code = pass_.code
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
    a = analysis or Analysis(pass_)
    out: list[Diagnostic] = []
    d = _entry_point(a)
    if d is not None:
        out.append(d)
    contexts = _context_passes(pass_, shader)

    # ST001 / ST006: directives
    for m in a.directives:
        dm = re.match(r"[ \t]*#[ \t]*(version|include)\b", m.group())
        if dm is None:
            continue
        if dm.group(1) == "version":
            out.append(a.diag(m.start(), "error", "remove this #version line: the site puts "
                              "`#version 300 es` before your code itself", "ST001"))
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

    # ST007: ES 1.00 leftovers (unless the user #defines or defines the name)
    es1 = any(w in a.statements for w in _ES1_WORDS)
    for m in (_ES1_RE.finditer(a.statements) if es1 else ()):
        n = m.group()
        if n not in _ES1_FIX or n in a.macros or n in a.functions:
            continue
        if n == "iGlobalTime" and re.search(r"\biGlobalTime\b", a.top):
            continue
        out.append(a.diag(m.start(), "error", f"`{n}` is GLSL ES 1.00 (WebGL 1); the site "
                          f"compiles GLSL ES 3.00: {_ES1_FIX[n]}", "ST007"))

    # ST008: non-ASCII outside comments, once per line
    if not a.blanked.isascii():
        seen = set()
        for m in _NON_ASCII_RE.finditer(a.blanked):
            line = a.position(m.start())[0]
            if line in seen:
                continue
            seen.add(line)
            ch = m.group()
            out.append(a.diag(m.start(), "error", f"non-ASCII character {ch!r} (U+{ord(ch):04X}) "
                              "outside a comment: the site rejects the shader; use ASCII",
                              "ST008"))

    # ST010: identifiers WebGL reserves (glslang only warns about "__")
    if "__" in a.statements or "webgl_" in a.statements:
        seen_names: set[str] = set()
        for m in _RESERVED_ID_RE.finditer(a.statements):
            n = m.group()
            if n in a.macros or n in _PREDEFINED or n in seen_names:
                continue
            seen_names.add(n)  # once, where it is first declared (as ANGLE reports it)
            why = ("identifiers containing `__` are reserved in WebGL" if "__" in n else
                   "identifiers starting with `webgl_` are reserved in WebGL")
            out.append(a.diag(m.start(), "error", f"`{n}`: {why} and the site rejects them; "
                              "rename it", "ST010"))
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
