"""The site's rules: what shadertoy.com rejects or treats differently beyond the compiler.

Each rule is one function registered in :data:`RULES` with its code, severity and a one-line
summary; the function's docstring says, in Markdown, what the site does (it is docs/lint.md's
table, written by ``scripts/rules_reference.py``). ``shadertoy lint --help``, the SARIF rule
list and that table are generated from :data:`RULES`.

Shared by ``shadertoy lint`` and ``shadertoy render`` (which fails early with the errors, in the
same words). Every rule reads the user's own code through an :class:`Analysis`, so its line and
column are the user's. The rules read the code the compiler sees: comments, and the branches of
``#if`` / ``#ifdef`` / ``#ifndef`` / ``#elif`` / ``#else`` that are not taken, are skipped (a
branch whose condition cannot be decided here, e.g. on a macro of Common's in another pass, is
skipped too: no rule reports what it is not sure the compiler sees). ST012-ST014 compute lower
bounds of ANGLE's figures and report only what certainly exceeds them.

To add a rule: write a function ``(a: Analysis, ctx: Context) -> Iterable[Diagnostic]`` below
the others, decorated ``@rule("ST016", "error", "one-line summary")``, with a docstring saying
what the site does; it reports with ``a.diag(offset, "error", message, "ST016")``. Give it a
case that triggers it (a file in ``tests/lint_corpus/broken/`` with its line in
``expected.txt``, or a test), then run ``scripts/rules_reference.py`` and
``scripts/cli_reference.py``. ``tests/test_rules.py`` checks each of these steps.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path
from typing import Iterator

from shadertoy_cli.checks import limits
from shadertoy_cli.checks.registry import RULES, Context, Rule, rule, rule_list  # noqa: F401
from shadertoy_cli.checks.analysis import Analysis, blank_spans, declaration_head, is_word
from shadertoy_cli.errors import CompileError, Diagnostic
from shadertoy_cli.passes import ENTRY_POINTS, Pass, PassKind
from shadertoy_cli.checks.preprocessor import KEYWORD_RE, NAME_RE
from shadertoy_cli.shader import Shader
from shadertoy_cli.source import check_entry_point
from shadertoy_cli.uniforms import uniforms_for

MANIFEST = "shadertoy.toml"

_NON_ASCII_RE = re.compile(r"[^\x00-\x7f]")
_ES1_RE = re.compile(r"\b(?:texture2D\w*|textureCube\w*|texture3D\w*|gl_FragColor|gl_FragData|"
                     r"varying|attribute|iGlobalTime)\b")
_GL_STRUCT_RE = re.compile(r"struct\s+(gl_\w*)")
_RESERVED_ID_RE = re.compile(r"\b(?:\w*__\w*|_?webgl_\w*|samplerExternalOES)\b")
_CHANNEL_RE = re.compile(r"iCh(?:annel)?([0-3])\b")
# (no leading \b in patterns run over whole files: it defeats re's literal-prefix search)
_MAIN_RE = re.compile(r"main\s*\(\s*\)\s*\{")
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


def _compiled_text(a: Analysis) -> str:
    """``blanked`` without what the compiler never tokenises: branches not taken, the
    replacement text of macros the code never uses, ``#pragma`` lines."""
    text = a.blanked
    spans = list(a.inactive)
    for d in a.directives:
        if d.group().isascii() or not a.is_active(d.start()):
            continue
        km = KEYWORD_RE.match(d.group())
        assert km is not None  # the pattern matches any string (every part is optional)
        if km.group(1) == "pragma":
            spans.append(d.span())
        elif km.group(1) == "define":
            nm = NAME_RE.match(d.group(), km.end())
            if nm and not re.search(r"\b" + nm.group(1) + r"\b", a.active):
                spans.append((d.start() + nm.end(), d.end()))
    return blank_spans(text, sorted(spans)) if spans else text


_IN_RE = re.compile(r"in\s")
_IN_DECL_RE = re.compile(r"in\s+(?:(?:highp|mediump|lowp)\s+)?[A-Za-z_]\w*\s+([A-Za-z_]\w*)")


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


def _headers(pass_: Pass, shader: Shader | None) -> tuple[Pass, ...]:
    """The passes whose header ``pass_``'s code is compiled under (Common: every other pass)."""
    if pass_.kind is not PassKind.COMMON:
        return (pass_,)
    others = () if shader is None else tuple(
        p for p in shader.passes.values() if p.kind is not PassKind.COMMON)
    return others or (Pass("Image", PassKind.IMAGE, ""),)


def _directives(a: Analysis, word: str) -> Iterator[re.Match[str]]:
    """The directives ``#word`` in the code the compiler sees."""
    for m in a.directives:
        k = KEYWORD_RE.match(m.group())
        if k is not None and k.group(1) == word and a.is_active(m.start()):
            yield m


# --- the rules, by code ---------------------------------------------------------------------

@rule("ST001", "error", "#version line in user code")
def version_line(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """a `#version` line: the site adds `#version 300 es` itself"""
    for m in _directives(a, "version"):
        yield a.diag(m.start(), "error", "remove this #version line: the site puts "
                     "`#version 300 es` before your code itself", "ST001")


@rule("ST002", "error", "redeclared site uniform")
def redeclared_uniform(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """a redeclared site uniform (`uniform float iTime;`, `uniform sampler2D iChannel0;`)"""
    if "uniform" not in a.top:
        return
    site_uniforms: dict[str, str] = {}
    for p in ctx.headers:
        for k, v in _uniform_names(p.kind, p.sampler_types).items():
            site_uniforms.setdefault(k, v)
    for m in re.finditer(r"\buniform\b[^;]*", a.top):
        for n in re.finditer(r"\b[A-Za-z_]\w*\b", m.group()):
            if n.group() in site_uniforms:
                yield a.diag(m.start() + n.start(), "error",
                             f"`{n.group()}` is already declared by the site "
                             f"(`{site_uniforms[n.group()]}`): remove this declaration", "ST002")


@rule("ST003", "error", "user-defined main()")
def user_main(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """a `main()`: the site defines it and calls `mainImage`"""
    kind = a.pass_.kind
    for m in _MAIN_RE.finditer(a.top_flat):
        if m.start() and is_word(a.top_flat[m.start() - 1]):
            continue
        entry = ENTRY_POINTS.get(kind, ("mainImage", ""))[0]
        what = ("calls your mainImage / mainSound / mainCubemap" if kind is PassKind.COMMON
                else f"calls your {entry}")
        yield a.diag(m.start(), "error", f"remove this main(): the site defines main() "
                     f"itself and {what}", "ST003")


@rule("ST004", "error", "missing or wrongly declared entry point")
def entry_point(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """a missing or wrongly declared `mainImage` / `mainSound` / `mainCubemap`"""
    # source.check_entry_point, given the comment-free code (it strips comments itself, which
    # is the slow part), with the source line put back
    if a.pass_.kind not in ENTRY_POINTS:
        return
    d = check_entry_point(dataclasses.replace(a.pass_, code=a.blanked))
    if d is not None:
        yield d if d.line is None else dataclasses.replace(d, source_line=a.line_text(d.line))


@rule("ST005", "error", "redefined name of the site's wrapper")
def wrapper_name(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """a file-scope `shadertoy_out_color` or `st_assert` (Image), `outColor` (Buffer, Sound,
    Cube A), `unViewport` / `unCorners` (Cube A)"""
    names = {n: p.name for p in reversed(ctx.headers) for n in _WRAPPER_NAMES.get(p.kind, ())
             if n in a.top_flat}
    if not names:
        return
    pat = re.compile(r"\b(" + "|".join(names) + r")\b(\s*\(\s*\)\s*\{|\s*[;=\[,])")
    for m in pat.finditer(a.top_flat):
        n = m.group(1)
        what = "function" if "(" in m.group(2) else "variable"
        yield a.diag(m.start(), "error", f"`{n}` is defined by the site's {names[n]} "
                     f"pass wrapper: rename your {what}", "ST005")


@rule("ST006", "error", "#include (the site has none)")
def include(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """`#include`: the site has none; paste the code into the tab or into Common"""
    for m in _directives(a, "include"):
        yield a.diag(m.start(), "error", "the site has no #include: paste the included "
                     "code into this tab or into the Common tab", "ST006")


@rule("ST007", "error", "GLSL ES 1.00 leftover")
def es1_leftover(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """GLSL ES 1.00 leftovers: `texture2D`, `textureCube`, … (use `texture`, `textureLod`),
    `gl_FragColor`, `varying`, `attribute`, `iGlobalTime` (use `iTime`); not when you
    `#define` or define the name, and the texture functions only where called (in ES 3.00
    `texture2D` is a free name for a variable)"""
    if not any(w in a.statements for w in _ES1_WORDS):
        return
    code = a.active
    for m in _ES1_RE.finditer(code):
        n = m.group()
        if n not in _ES1_FIX or n in a.macros or n in a.functions:
            continue
        if n.startswith("texture") and not _ES1_FUNCTION_RE.match(code, m.end()):
            continue
        if n == "iGlobalTime" and re.search(r"\biGlobalTime\b", a.top):
            continue
        yield a.diag(m.start(), "error", f"`{n}` is GLSL ES 1.00 (WebGL 1); the site "
                     f"compiles GLSL ES 3.00: {_ES1_FIX[n]}", "ST007")


@rule("ST008", "error", "non-ASCII character outside comments")
def non_ascii(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """a non-ASCII character outside comments, in code the compiler sees (not in a branch of
    `#if` that is not taken, the text of a `#define` that is never used, or a `#pragma`)"""
    if a.blanked.isascii():
        return
    seen = set()
    for m in _NON_ASCII_RE.finditer(_compiled_text(a)):
        line = a.position(m.start())[0]
        if line in seen:
            continue  # once per line
        seen.add(line)
        ch = m.group()
        yield a.diag(m.start(), "error", f"non-ASCII character {ch!r} (U+{ord(ch):04X}) "
                     "outside a comment: the site rejects the shader; use ASCII", "ST008")


@rule("ST009", "warning", "iChannel read but unbound in the manifest", needs_manifest=True)
def unbound_channel(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """an `iChannelN` read but left unbound by the shader's `shadertoy.toml` (the site samples
    black); only for shaders with a manifest"""
    p = a.pass_
    if p.kind is PassKind.COMMON:
        targets = [t for t in ctx.shader.passes.values() if t.kind is not PassKind.COMMON] \
            if ctx.shader is not None else []
    else:
        targets = [p]
    seen = set()
    for m in _CHANNEL_RE.finditer(a.blanked):
        if m.start() and is_word(a.blanked[m.start() - 1]):
            continue
        i = int(m.group(1))
        if i in seen:
            continue
        seen.add(i)
        unbound = [t.name for t in targets if t.channels[i] is None]
        if not unbound:
            continue
        where = "" if p.kind is not PassKind.COMMON else f" of {', '.join(unbound)}"
        yield a.diag(m.start(), "warning", f"iChannel{i} is read but {MANIFEST} binds "
                     f"nothing to iChannel{i}{where}: the site samples an unbound "
                     "channel as black; bind an input or stop reading it", "ST009")


@rule("ST010", "error", "identifier reserved by WebGL")
def reserved_identifier(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """an identifier containing `__` or starting with `webgl_`: ANGLE rejects them in WebGL,
    where glslang only warns; `samplerExternalOES` as a name (a type ANGLE reserves); a struct
    named `gl_...` (glslang refuses such functions and variables, not structs)"""
    st = a.statements
    if "struct" in st and "gl_" in st:
        for m in _GL_STRUCT_RE.finditer(a.active):
            yield a.diag(m.start(1), "error", f"`{m.group(1)}`: names starting with `gl_` are "
                         "reserved for WebGL's built-ins (the site says `reserved built-in "
                         "name`), for structs as for functions and variables; rename it",
                         "ST010")
    if "__" not in st and "webgl_" not in st and "samplerExternalOES" not in st:
        return
    seen: set[str] = set()
    for m in _RESERVED_ID_RE.finditer(a.active):
        n = m.group()
        if n in a.macros or n in _PREDEFINED or n in seen:
            continue
        seen.add(n)  # once, where it is first declared (as ANGLE reports it)
        why = ("identifiers containing `__` are reserved in WebGL and the site rejects them"
               if "__" in n else "identifiers starting with `webgl_` are reserved in WebGL "
               "and the site rejects them" if "webgl_" in n else "a type name reserved in "
               "WebGL (ANGLE), so the site rejects it as a name")
        yield a.diag(m.start(), "error", f"`{n}`: {why}; rename it", "ST010")


@rule("ST011", "error", "#extension in user code")
def extension(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """`#extension`: the site's header precedes your code, and ANGLE takes `#extension` only
    before any code; GLSL ES 3.00 has derivatives, `textureLod`/`textureGrad` and
    `gl_FragDepth` built in"""
    for m in _directives(a, "extension"):
        yield a.diag(m.start(), "error", "remove this #extension line: the site's "
                     "header precedes your code, and WebGL2 takes #extension only "
                     "before any code (`extension directive must occur before any "
                     "non-preprocessor tokens in ESSL3`); GLSL ES 3.00 has dFdx, "
                     "dFdy, fwidth, textureLod, textureGrad and gl_FragDepth built in",
                     "ST011")


@rule("ST012", "error", "expression too complex for WebGL (AST deeper than 256)")
def expression_depth(a: Analysis, ctx: Context) -> list[Diagnostic]:
    """a statement whose syntax tree is deeper than ANGLE's 256 (`Expression too complex.`;
    e.g. a sum of more than 250 `u.x * k` terms in a declaration), or statements nested too
    deep in blocks, `if`, `for` and `while` (more than 252 blocks, 126 `if`s)"""
    return limits.complexity(a, ctx.common) + limits.nesting(a)


@rule("ST013", "error", "call stack too deep for WebGL (more than 256)")
def call_depth(a: Analysis, ctx: Context) -> list[Diagnostic]:
    """a call chain deeper than ANGLE's 256, the site's `main()` included (`Call stack too
    deep`); ANGLE counts functions nobody calls too"""
    return limits.call_depth(a, ctx.common)


@rule("ST014", "error", "variable of 64 KiB or more")
def variable_size(a: Analysis, ctx: Context) -> list[Diagnostic]:
    """a variable of 64 KiB or more (`float[16384]`, `vec4[4096]`, a big `const` table, a
    parameter): `Size of declared private variable exceeds implementation-defined limit`"""
    return limits.variable_sizes(a)


@rule("ST015", "error", "file-scope `in` variable (no vertex output matches it)")
def global_input(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """a file-scope `in` variable that the code reads: the site's vertex shader has no
    outputs, so the pass fails to link"""
    flat = a.top_flat
    for m in _IN_RE.finditer(flat):
        if m.start() and is_word(flat[m.start() - 1]):
            continue
        head = declaration_head(flat, m.start())
        if head and not head.endswith((";", "}")):
            continue
        d = _IN_DECL_RE.match(flat, m.start())
        if d is None or a.active[m.start()] != "i":
            continue
        name = d.group(1)
        uses = len(re.findall(r"\b" + re.escape(name) + r"\b", a.active))
        if uses < 2:
            continue  # never read: ANGLE links it
        yield a.diag(m.start(), "error", f"`{name}` is a file-scope `in` variable, but the "
                     "site's vertex shader has no outputs: WebGL2 fails to link the pass "
                     f"(`FRAGMENT varying {name} does not match any VERTEX varying`); use "
                     "mainImage's fragCoord (e.g. `fragCoord / iResolution.xy`) or a "
                     "global variable you assign instead", "ST015")


# ST016-ST023 (what ANGLE refuses beyond these): registered here, after ST015
from shadertoy_cli.checks import webgl_rules  # noqa: E402,F401  (registers ST016 on)


# --- running them ---------------------------------------------------------------------------

def site_checks(pass_: Pass, shader: Shader | None = None, *,
                analysis: Analysis | None = None) -> list[Diagnostic]:
    """Diagnostics for one pass's own code (before compiling), sorted by position: every rule
    but those that need a manifest.

    ``shader`` gives a Common pass the passes it is pasted into; without it Common is checked
    as pasted into an Image pass. ``analysis`` is the pass's, if the caller has one."""
    common_pass = shader.common if shader is not None else None
    if pass_.kind is PassKind.COMMON:
        common_pass = None
    a = analysis or Analysis(pass_, after_common=common_pass is not None)
    common = None
    if common_pass is not None and (a.after_common or analysis is None):
        common = Analysis(common_pass)
    ctx = Context(shader, _headers(pass_, shader), common)
    out = [d for r in RULES if not r.needs_manifest for d in r.check(a, ctx)]
    out.sort(key=lambda d: (d.line or 0, d.column or 0))
    return out


def has_manifest(shader: Shader) -> bool:
    """Whether the shader came from a folder with a ``shadertoy.toml`` (its channel bindings)."""
    if getattr(shader, "manifest", None) is not None:
        return True
    p = Path(shader.path)
    return p.is_dir() and (p / MANIFEST).is_file()


def channel_checks(shader: Shader, manifest: bool | None = None) -> list[Diagnostic]:
    """The rules that need a manifest (ST009: an ``iChannelN`` a pass reads that the manifest
    leaves unbound), for every pass.

    Only for shaders with a manifest (``manifest`` overrides the detection): without one, the
    channels are unknown rather than unbound."""
    if not (has_manifest(shader) if manifest is None else manifest):
        return []
    rules = [r for r in RULES if r.needs_manifest]
    out: list[Diagnostic] = []
    for p in shader.passes.values():
        a, ctx = Analysis(p), Context(shader, _headers(p, shader))
        out += [d for r in rules for d in r.check(a, ctx)]
    return out


def precheck(shader: Shader) -> None:
    """Raise :class:`CompileError` with every site-check error of the shader's passes."""
    diags = [d for p in shader.passes.values() for d in site_checks(p, shader)
             if d.severity == "error"]
    if diags:
        raise CompileError(diags)
