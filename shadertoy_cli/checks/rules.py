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

import dataclasses
import re
from pathlib import Path

from shadertoy_cli.checks import limits
from shadertoy_cli.checks.analysis import Analysis, blank_spans, declaration_head, is_word
from shadertoy_cli.errors import CompileError, Diagnostic
from shadertoy_cli.passes import ENTRY_POINTS, Pass, PassKind
from shadertoy_cli.checks.preprocessor import KEYWORD_RE, NAME_RE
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

_NON_ASCII_RE = re.compile(r"[^\x00-\x7f]")
_ES1_RE = re.compile(r"\b(?:texture2D\w*|textureCube\w*|texture3D\w*|gl_FragColor|gl_FragData|"
                     r"varying|attribute|iGlobalTime)\b")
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
        if km.group(1) == "pragma":
            spans.append(d.span())
        elif km.group(1) == "define":
            nm = NAME_RE.match(d.group(), km.end())
            if nm and not re.search(r"\b" + nm.group(1) + r"\b", a.active):
                spans.append((d.start() + nm.end(), d.end()))
    return blank_spans(text, sorted(spans)) if spans else text


_IN_RE = re.compile(r"in\s")
_IN_DECL_RE = re.compile(r"in\s+(?:(?:highp|mediump|lowp)\s+)?[A-Za-z_]\w*\s+([A-Za-z_]\w*)")


def _global_inputs(a: Analysis) -> list[Diagnostic]:
    """ST015: a file-scope ``in`` variable the code reads: the site's vertex shader has no
    outputs, so the program fails to link (an unused one links)."""
    flat = a.top_flat
    out = []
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
        if m.start() and is_word(a.top_flat[m.start() - 1]):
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
    out += limits.complexity(a, common)
    out += limits.call_depth(a, common)
    out += limits.variable_sizes(a)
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
            if m.start() and is_word(a.blanked[m.start() - 1]):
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


def precheck(shader: Shader) -> None:
    """Raise :class:`CompileError` with every site-check error of the shader's passes."""
    diags = [d for p in shader.passes.values() for d in site_checks(p, shader)
             if d.severity == "error"]
    if diags:
        raise CompileError(diags)
