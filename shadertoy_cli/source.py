"""Assembly of a pass's fragment source exactly as shadertoy.com does it (SHADERTOY.md section 1),
and the line map back to the user's own files.

Pure: strings in, strings out; never imports moderngl. The renderer and the linter both call
:func:`assemble`, so what is compiled for rendering is what is linted.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass

from shadertoy_cli import driver as driver_mod
from shadertoy_cli import glsl
from shadertoy_cli.errors import Diagnostic
from shadertoy_cli.passes import ENTRY_POINTS, SOUND_BLOCK, Pass, PassKind
from shadertoy_cli.uniforms import uniforms_for

PREFIX = (
    "#version 300 es\n"
    "#ifdef GL_ES\n"
    "precision highp float;\n"
    "precision highp int;\n"
    "precision mediump sampler3D;\n"
    "#endif\n"
)

#: What the renderer puts right after the site's prefix for a desktop driver (never for lint,
#: which judges the site's own text). The prefix leaves ``sampler2D`` and ``samplerCube`` at the
#: ES default, lowp, and ``sampler3D`` mediump; WebGL2 returns texels at full precision anyway
#: (SwiftShader and ANGLE's desktop backends), but Mesa's llvmpipe honours them and rounds every
#: ``texture``/``texelFetch`` result to a 16-bit float (7076.65 reads 7076, 0.1 reads 0.099976).
#: llvmpipe also converts a ``mediump``/``lowp`` int to a 16-bit float (``float(i)`` of 707600
#: is inf), where WebGL2 keeps full precision; user ``mediump``/``lowp`` floats are not lowered,
#: but making every qualifier ``highp`` covers both (measured: tools/webgl probes
#: ``mediump_int``, ``precision_feedback``, ``volume_precision``).
DRIVER_PRELUDE = (
    "#define lowp highp\n"
    "#define mediump highp\n"
    "precision highp sampler2D; precision highp samplerCube; precision highp sampler3D;\n"
)

_LINE_DIRECTIVE_RE = re.compile(r"^[ \t]*#[ \t]*line[ \t]+(\d+)(?:[ \t]+(\d+))?")

#: The full-screen vertex shader (the site draws a quad covering the target).
VERTEX_SHADER = (
    "#version 300 es\n"
    "layout(location = 0) in vec2 pos;\n"
    "void main() { gl_Position = vec4(pos, 0.0, 1.0); }\n"
)

_IMAGE_MAIN = (
    "out vec4 shadertoy_out_color;\n"
    "void st_assert( bool cond, int v ) {if(!cond){if(v==0)shadertoy_out_color.x=-1.0;"
    "else if(v==1)shadertoy_out_color.y=-1.0;else if(v==2)shadertoy_out_color.z=-1.0;"
    "else shadertoy_out_color.w=-1.0;}}\n"
    "void st_assert( bool cond        ) {if(!cond)shadertoy_out_color.x=-1.0;}\n"
    "void main( void )\n"
    "{\n"
    "shadertoy_out_color = vec4(1.0,1.0,1.0,1.0);\n"
    "vec4 color = vec4(0.0,0.0,0.0,1.0);\n"
    "mainImage( color, gl_FragCoord.xy );\n"
    "if(shadertoy_out_color.x<0.0) color=vec4(1.0,0.0,0.0,1.0);\n"
    "if(shadertoy_out_color.y<0.0) color=vec4(0.0,1.0,0.0,1.0);\n"
    "if(shadertoy_out_color.z<0.0) color=vec4(0.0,0.0,1.0,1.0);\n"
    "if(shadertoy_out_color.w<0.0) color=vec4(1.0,1.0,0.0,1.0);\n"
    "shadertoy_out_color = vec4(color.xyz,1.0);\n"
    "}\n"
)

_BUFFER_MAIN = (
    "out vec4 outColor;\n"
    "void main( void )\n"
    "{\n"
    "vec4 color = vec4(0.0,0.0,0.0,1.0);\n"
    "mainImage( color, gl_FragCoord.xy );\n"
    "outColor = color;\n"
    "}\n"
)

_CUBEMAP_MAIN = (
    "uniform vec4 unViewport;\n"
    "uniform vec3 unCorners[5];\n"
    "out vec4 outColor;\n"
    "void main( void )\n"
    "{\n"
    "vec4 color = vec4(0.0,0.0,0.0,1.0);\n"
    "vec3 ro = unCorners[4];\n"
    "vec2 uv = (gl_FragCoord.xy - unViewport.xy)/unViewport.zw;\n"
    "vec3 rd = normalize( mix( mix( unCorners[0], unCorners[1], uv.x ),"
    " mix( unCorners[3], unCorners[2], uv.x ), uv.y ) - ro);\n"
    "mainCubemap( color, gl_FragCoord.xy-unViewport.xy, ro, rd );\n"
    "outColor = color;\n"
    "}\n"
)

_SOUND_MAIN = (
    "out vec4 outColor;\n"
    "void main()\n"
    "{\n"
    f"float t = iTimeOffset + ((gl_FragCoord.x-0.5) + (gl_FragCoord.y-0.5)*{SOUND_BLOCK}.0)"
    "/iSampleRate;\n"
    f"int   s = iSampleOffset + int(gl_FragCoord.y-0.2)*{SOUND_BLOCK} + int(gl_FragCoord.x-0.2);\n"
    "vec2 y = mainSound( s, t );\n"
    "vec2 v  = floor((0.5+0.5*y)*65536.0);\n"
    "vec2 vl = mod(v,256.0)/255.0;\n"
    "vec2 vh = floor(v/256.0)/255.0;\n"
    "outColor = vec4(vl.x,vh.x,vl.y,vh.y);\n"
    "}\n"
)


def header(kind: PassKind, sampler_types: tuple[str, ...] = ("sampler2D",) * 4,
           hw_performance: int = 1) -> str:
    """The text the site puts between the 6-line prefix and the user's code, for one pass kind."""
    lines: list[str] = []
    if kind is PassKind.COMMON:
        lines += [u.declaration() for u in uniforms_for(kind)]
        return "\n".join(lines) + "\nvoid main() {}\n"
    lines.append(f"#define HW_PERFORMANCE {hw_performance}")
    lines += [u.declaration() for u in uniforms_for(kind)]
    for i, st in enumerate(sampler_types):
        lines.append(f"uniform {st} iChannel{i};")
    if kind is PassKind.IMAGE:
        for i, st in enumerate(sampler_types):
            lines.append(
                f"uniform struct {{\n  {st} sampler;\n  vec3  size;\n  float time;\n"
                f"  int   loaded;\n}}iCh{i};"
            )
    if kind in (PassKind.IMAGE, PassKind.BUFFER):
        lines.append("void mainImage( out vec4 c, in vec2 f );")
    if kind is PassKind.IMAGE:
        lines.append("void st_assert( bool cond );")
        lines.append("void st_assert( bool cond, int v );")
    if kind is PassKind.CUBEMAP:
        lines.append("void mainCubemap( out vec4 c, in vec2 f, in vec3 ro, in vec3 rd );")
    if kind is PassKind.SOUND:
        lines.append("vec2 mainSound( int samp, float time );")
    body = {
        PassKind.IMAGE: _IMAGE_MAIN,
        PassKind.BUFFER: _BUFFER_MAIN,
        PassKind.CUBEMAP: _CUBEMAP_MAIN,
        PassKind.SOUND: _SOUND_MAIN,
    }[kind]
    return "\n".join(lines) + "\n" + body


@dataclass(frozen=True)
class Segment:
    """A run of assembled lines that came from one user file."""

    first_line: int  # 1-based line of the assembled source where the segment starts
    line_count: int
    path: str
    #: insertions made by the zero-init rewrite, for mapping columns back
    insertions: tuple[glsl.Insertion, ...] = ()
    original: str = ""


@dataclass(frozen=True)
class Assembled:
    """A pass's full fragment source, and where each of its lines came from."""

    source: str
    segments: tuple[Segment, ...]
    pass_name: str
    kind: PassKind
    wrapper_path: str = "<shadertoy wrapper>"

    def locate(self, line: int, column: int | None = None) -> tuple[str, int | None, int | None]:
        """Map a line (and column) of the assembled source to (path, user line, user column).

        Wrapper lines map to (``wrapper_path``, None, None)."""
        for seg in self.segments:
            if seg.first_line <= line < seg.first_line + seg.line_count:
                user_line = line - seg.first_line + 1
                if column is not None:
                    column = _unshift_column(seg, user_line, column)
                return seg.path, user_line, column
        return self.wrapper_path, None, None

    def physical_line(self, line: int, string: int = 0) -> int:
        """The line of the assembled source a compiler means by ``line`` (of source string
        ``string``): the same, unless the user's code has ``#line`` directives, which renumber
        the lines after them (the compiler then counts from the directive's number)."""
        if "#line" not in self.source:
            return line
        matches = []
        logical, current = 1, 0
        for physical, text in enumerate(self.source.split("\n"), 1):
            m = _LINE_DIRECTIVE_RE.match(text)
            if (logical, current) == (line, string):
                matches.append(physical)
            if m:
                logical, current = int(m.group(1)), int(m.group(2) or current)
                continue
            logical += 1
        user = [p for p in matches if self.locate(p)[1] is not None]
        return (user or matches or [line])[-1]

    def source_line(self, line: int) -> str:
        """Line ``line`` (1-based) of the assembled source."""
        lines = self.source.split("\n")
        return lines[line - 1] if 1 <= line <= len(lines) else ""

    def user_source_line(self, path: str, line: int) -> str | None:
        for seg in self.segments:
            if seg.path == path:
                lines = seg.original.split("\n")
                if 1 <= line <= len(lines):
                    return lines[line - 1]
        return None

    @property
    def user_first_line(self) -> int:
        """Lines before the user's code of this pass: compiler line minus this = site's line."""
        return self.segments[-1].first_line - 1 if self.segments else 0


def _unshift_column(seg: Segment, user_line: int, column: int) -> int:
    """Undo the column shift of zero-init insertions on ``user_line`` (1-based columns)."""
    lines = seg.original.split("\n")
    line_start = sum(len(x) + 1 for x in lines[: user_line - 1])
    shift = 0
    for ins in seg.insertions:
        if ins.line != user_line:
            continue
        ins_col = ins.offset - line_start + 1  # column where the inserted text begins
        if ins_col + shift < column:
            shift += len(ins.text)
    return max(1, column - shift)


def _line_count(text: str) -> int:
    return text.count("\n") + (0 if text.endswith("\n") else 1)


def assemble(
    pass_: Pass,
    common: Pass | None = None,
    *,
    hw_performance: int = 1,
    zero_init: bool = True,
    driver: bool = False,
) -> Assembled:
    """The fragment source the site compiles for ``pass_``, with Common pasted in.

    ``zero_init`` adds initialisers to uninitialised variables (see :mod:`shadertoy_cli.glsl`);
    it never changes line numbers. ``driver`` adds what a desktop driver needs to compute what
    WebGL2 computes (:data:`DRIVER_PRELUDE`); the renderer sets it, lint never does."""
    prelude = DRIVER_PRELUDE if driver else ""
    head = PREFIX + prelude + header(pass_.kind, pass_.sampler_types, hw_performance)
    segments: list[Segment] = []
    parts = [head]
    line = head.count("\n") + 1
    sources = []
    if common is not None and pass_.kind is not PassKind.COMMON:
        sources.append(common)
    sources.append(pass_)
    for src in sources:
        if "\r" in src.code:  # ANGLE counts a CR as a line end (code not read from a file)
            src = dataclasses.replace(src, code=src.code.replace("\r\n", "\n").replace(
                "\r", "\n"))
        code = src.code
        insertions: tuple[glsl.Insertion, ...] = ()
        if zero_init or driver:
            ins = driver_mod.rename_insertions(code) if driver else []
            ins += glsl.zero_init_insertions(code, values=zero_init)
            if driver:
                ins += driver_mod.clamp_insertions(code)
            code, made = glsl.apply_insertions(code, ins)
            insertions = tuple(made)
        text = code if code.endswith("\n") else code + "\n"
        segments.append(Segment(line, _line_count(src.code), src.path, insertions, src.code))
        parts.append(text)
        line += text.count("\n")
    return Assembled("".join(parts), tuple(segments), pass_.name, pass_.kind)


# --- entry-point checks shared by the renderer and the linter ---------------------------------

_TYPE = r"(?:(?:highp|mediump|lowp)\s+)?"


_IN = r"(?:const\s+)?(?:in\s+)?(?:const\s+)?"
_NAME = r"(?:\s+\w+)?"  # parameter names are optional, as in any GLSL prototype


def _signature_re(kind: PassKind) -> re.Pattern[str]:
    if kind in (PassKind.IMAGE, PassKind.BUFFER):
        return re.compile(
            rf"\bvoid\s+mainImage\s*\(\s*out\s+{_TYPE}vec4{_NAME}\s*,\s*{_IN}{_TYPE}vec2{_NAME}\s*\)"
        )
    if kind is PassKind.SOUND:
        return re.compile(
            rf"\bvec2\s+mainSound\s*\(\s*{_IN}{_TYPE}int{_NAME}\s*,\s*{_IN}{_TYPE}float{_NAME}\s*\)"
        )
    return re.compile(
        rf"\bvoid\s+mainCubemap\s*\(\s*out\s+{_TYPE}vec4{_NAME}\s*,\s*{_IN}{_TYPE}vec2{_NAME}"
        rf"\s*,\s*{_IN}{_TYPE}vec3{_NAME}\s*,\s*{_IN}{_TYPE}vec3{_NAME}\s*\)"
    )


def check_entry_point(pass_: Pass) -> Diagnostic | None:
    """A missing or mis-declared ``mainImage`` / ``mainSound`` / ``mainCubemap``, said in those words."""
    if pass_.kind not in ENTRY_POINTS:
        return None
    name, signature = ENTRY_POINTS[pass_.kind]
    code = glsl.blank_comments(pass_.code)
    macros = glsl.object_macros(code) if "#" in code else {}
    if name not in macros and _signature_re(pass_.kind).search(code):
        return None
    if name in macros:
        # `#define mainImage myEntry`: the site's main() (before this code) calls mainImage,
        # which the pass then never defines; WebGL2 refuses to link it
        m = re.search(rf"^[ \t]*#[ \t]*define[ \t]+({name})\b", code, re.M)
        assert m is not None
        line = code.count("\n", 0, m.start(1)) + 1
        col = m.start(1) - (code.rfind("\n", 0, m.start(1)) + 1) + 1
        return Diagnostic(
            pass_.path, line, col, "error",
            f"`{name}` is a macro here: the site's main() calls {name} before this code, so "
            f"the pass must define `{signature}` under that name, not through a #define",
            "ST004", pass_.code.split("\n")[line - 1])
    if macros and _signature_re(pass_.kind).search(glsl.expand_object_macros(code, macros)[0]):
        return None  # written through macros (`void mainImage(out W c, in V p)`)
    m = re.search(rf"\b{name}\s*\(", code)
    if m is None:
        return Diagnostic(
            pass_.path, None, None, "error",
            f"missing {name}: the {pass_.name} pass must define `{signature}`", "ST004",
        )
    line = code.count("\n", 0, m.start()) + 1
    col = m.start() - (code.rfind("\n", 0, m.start()) + 1) + 1
    src_line = pass_.code.split("\n")[line - 1]
    return Diagnostic(
        pass_.path, line, col, "error",
        f"{name} is declared wrongly: the site declares it as `{signature}`", "ST004", src_line,
    )
