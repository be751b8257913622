"""Assembly of a pass's fragment source exactly as shadertoy.com does it (SHADERTOY.md section 1),
and the line map back to the user's own files.

Pure: strings in, strings out; never imports moderngl. The renderer and the linter both call
:func:`assemble`, so what is compiled for rendering is what is linted.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from shadertoy_cli import glsl
from shadertoy_cli.errors import Diagnostic
from shadertoy_cli.passes import ENTRY_POINTS, Pass, PassKind
from shadertoy_cli.uniforms import uniforms_for

PREFIX = (
    "#version 300 es\n"
    "#ifdef GL_ES\n"
    "precision highp float;\n"
    "precision highp int;\n"
    "precision mediump sampler3D;\n"
    "#endif\n"
)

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
    "float t = iTimeOffset + ((gl_FragCoord.x-0.5) + (gl_FragCoord.y-0.5)*512.0)/iSampleRate;\n"
    "int   s = iSampleOffset + int(gl_FragCoord.y-0.2)*512 + int(gl_FragCoord.x-0.2);\n"
    "vec2 y = mainSound( s, t );\n"
    "vec2 v  = floor((0.5+0.5*y)*65536.0);\n"
    "vec2 vl = mod(v,256.0)/255.0;\n"
    "vec2 vh = floor(v/256.0)/255.0;\n"
    "outColor = vec4(vl.x,vh.x,vl.y,vh.y);\n"
    "}\n"
)


#: The uniform a tiled render adds to the Image pass: the tile's corner in the whole image.
FRAG_OFFSET_UNIFORM = "shadertoy_frag_offset"


def _offset_image_main() -> str:
    """The Image pass's ``main`` for one tile of a larger image: ``fragCoord`` is
    ``gl_FragCoord`` moved by the tile's corner, so every pixel sees the coordinate it has in the
    whole image. The same number of lines as the site's, so line numbers do not move."""
    main = _IMAGE_MAIN.replace("out vec4 shadertoy_out_color;\n",
                               f"out vec4 shadertoy_out_color; uniform vec2 {FRAG_OFFSET_UNIFORM};\n")
    return main.replace("mainImage( color, gl_FragCoord.xy );",
                        f"mainImage( color, gl_FragCoord.xy + {FRAG_OFFSET_UNIFORM} );")


def header(kind: PassKind, sampler_types: tuple[str, ...] = ("sampler2D",) * 4,
           hw_performance: int = 1, *, frag_offset: bool = False) -> str:
    """The text the site puts between the 6-line prefix and the user's code, for one pass kind.

    ``frag_offset`` (Image pass only) is ours, not the site's: see :func:`_offset_image_main`."""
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
        PassKind.IMAGE: _offset_image_main() if frag_offset else _IMAGE_MAIN,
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
    frag_offset: bool = False,
) -> Assembled:
    """The fragment source the site compiles for ``pass_``, with Common pasted in.

    ``zero_init`` adds initialisers to uninitialised variables (see :mod:`shadertoy_cli.glsl`);
    it never changes line numbers. ``frag_offset`` gives an Image pass the uniform a tiled
    render sets (:data:`FRAG_OFFSET_UNIFORM`); also without moving a line."""
    head = PREFIX + header(pass_.kind, pass_.sampler_types, hw_performance,
                           frag_offset=frag_offset and pass_.kind is PassKind.IMAGE)
    segments: list[Segment] = []
    parts = [head]
    line = head.count("\n") + 1
    sources = []
    if common is not None and pass_.kind is not PassKind.COMMON:
        sources.append(common)
    sources.append(pass_)
    for src in sources:
        code = src.code
        insertions: tuple[glsl.Insertion, ...] = ()
        if zero_init:
            code, ins = glsl.zero_init(code)
            insertions = tuple(ins)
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
    code = glsl.strip_comments(pass_.code)
    if _signature_re(pass_.kind).search(code):
        return None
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
