"""Source assembly against SHADERTOY.md section 1: pure, no GL."""

from __future__ import annotations

import re

from shadertoy_cli.passes import ChannelInput, InputKind, Pass, PassKind
from shadertoy_cli.source import FRAG_OFFSET_UNIFORM, PREFIX, assemble, check_entry_point
from shadertoy_cli.uniforms import uniforms_for

USER = "void mainImage(out vec4 c, in vec2 f)\n{\n    c = vec4(1.0);\n}\n"


def image_pass(code: str = USER, **kw) -> Pass:
    return Pass("Image", PassKind.IMAGE, code, "user.glsl", **kw)


def test_prefix_is_the_sites_six_lines():
    src = assemble(image_pass()).source
    assert src.split("\n")[:6] == [
        "#version 300 es", "#ifdef GL_ES", "precision highp float;", "precision highp int;",
        "precision mediump sampler3D;", "#endif"]
    assert src.startswith(PREFIX)


def test_image_uniforms_exact_names_types_and_order():
    src = assemble(image_pass()).source
    decls = re.findall(r"^uniform\s+(\w+)\s+(\w+)(\[\d\])?;", src, re.M)
    assert decls[:10] == [
        ("vec3", "iResolution", ""), ("float", "iTime", ""), ("float", "iChannelTime", "[4]"),
        ("vec4", "iMouse", ""), ("vec4", "iDate", ""), ("float", "iSampleRate", ""),
        ("vec3", "iChannelResolution", "[4]"), ("int", "iFrame", ""),
        ("float", "iTimeDelta", ""), ("float", "iFrameRate", "")]
    assert decls[10:14] == [("sampler2D", f"iChannel{i}", "") for i in range(4)]


def test_hw_performance_structs_forward_declarations_and_main_before_user_code():
    src = assemble(image_pass()).source
    assert "#define HW_PERFORMANCE 1\n" in src
    for i in range(4):
        assert re.search(r"uniform struct \{\s*sampler2D sampler;\s*vec3\s+size;\s*float time;"
                         rf"\s*int\s+loaded;\s*\}}iCh{i};", src)
    assert "void mainImage( out vec4 c, in vec2 f );" in src
    assert "void st_assert( bool cond );" in src and "void st_assert( bool cond, int v );" in src
    assert src.index("void main( void )") < src.index("c = vec4(1.0);")
    # the user's code verbatim at the end when not rewritten for zero-init
    assert assemble(image_pass(), zero_init=False).source.endswith(USER)


def test_image_alpha_forced_to_one_buffer_keeps_it():
    img = assemble(image_pass()).source
    assert "shadertoy_out_color = vec4(color.xyz,1.0);" in img
    buf = assemble(Pass("Buffer A", PassKind.BUFFER, USER, "a.glsl")).source
    assert "outColor = color;" in buf and "iCh0" not in buf and "st_assert" not in buf


def test_channel_sampler_types_follow_the_inputs():
    chans = (ChannelInput(InputKind.CUBEMAP), None, ChannelInput(InputKind.VOLUME), None)
    src = assemble(image_pass(channels=chans)).source
    assert "uniform samplerCube iChannel0;" in src and "uniform sampler3D iChannel2;" in src
    assert "uniform sampler2D iChannel1;" in src
    assert re.search(r"struct \{\s*samplerCube sampler;[^}]*\}iCh0;", src)


def test_sound_and_common_headers():
    names = [u.name for u in uniforms_for(PassKind.SOUND)]
    assert names == ["iChannelTime", "iTimeOffset", "iSampleOffset", "iDate", "iSampleRate",
                     "iChannelResolution"]
    assert [u.name for u in uniforms_for(PassKind.COMMON)] == ["iDate", "iSampleRate"]
    common = assemble(Pass("Common", PassKind.COMMON, "float k() { return 1.0; }", "c.glsl"))
    assert "void main() {}" in common.source and "iTime" not in common.source


def test_line_map_points_at_user_and_common_lines():
    common = Pass("Common", PassKind.COMMON, "// common\nfloat k()\n{ return 1.0; }\n",
                  "common.glsl")
    a = assemble(image_pass(), common)
    lines = a.source.split("\n")
    c_line = lines.index("float k()") + 1
    u_line = lines.index("    c = vec4(1.0);") + 1
    assert a.locate(c_line) == ("common.glsl", 2, None)
    assert a.locate(u_line, 5) == ("user.glsl", 3, 5)
    assert a.locate(1)[1] is None  # the wrapper maps to no user line
    assert a.user_first_line == u_line - 3


def test_zero_init_keeps_lines_and_maps_columns_back():
    code = "void mainImage(out vec4 c, in vec2 f)\n{\n    vec3 p; float x = p.x + undefinedName;\n}\n"
    a = assemble(image_pass(code))
    assert a.source.count("\n") == assemble(image_pass(code), zero_init=False).source.count("\n")
    line = next(i for i, t in enumerate(a.source.split("\n"), 1) if "undefinedName" in t)
    col_assembled = a.source.split("\n")[line - 1].index("undefinedName") + 1
    assert a.locate(line, col_assembled) == ("user.glsl", 3, code.split("\n")[2].index(
        "undefinedName") + 1)


def test_entry_point_missing_and_misdeclared():
    d = check_entry_point(image_pass("void main() {}\n"))
    assert d is not None and d.message.startswith("missing mainImage")
    d = check_entry_point(image_pass("void mainImage(vec4 c, vec2 f)\n{\n}\n"))
    assert d is not None and d.line == 1 and "mainImage is declared wrongly" in d.message
    assert check_entry_point(image_pass("void mainImage( out vec4 O, vec2 U ) { O = vec4(0); }"))\
        is None
    # in a comment it does not count
    assert check_entry_point(image_pass("// void mainImage(out vec4 c, in vec2 f)\n")) is not None


def test_entry_point_accepts_what_glsl_accepts():
    for sig in ("void mainImage(out vec4, in vec2)",  # unnamed parameters
                "void mainImage(out mediump vec4 o, in mediump vec2 u)",
                "void mainImage(out vec4 o, const in vec2 u)",
                "void mainImage( out highp vec4 O, vec2 U )"):
        assert check_entry_point(image_pass(sig + " { }\n")) is None, sig
    for sig in ("void mainImage(out vec3 o, in vec2 u)", "void mainImage(inout vec4 o, vec2 u)",
                "vec4 mainImage(out vec4 o, in vec2 u)"):
        assert check_entry_point(image_pass(sig + " { }\n")) is not None, sig


def test_a_tile_moves_fragcoord_without_moving_a_line():
    p = image_pass()
    site, tile = assemble(p), assemble(p, frag_offset=True)
    assert site.source.count("\n") == tile.source.count("\n")
    assert site.segments == tile.segments
    assert f"mainImage( color, gl_FragCoord.xy + {FRAG_OFFSET_UNIFORM} );" in tile.source
    assert FRAG_OFFSET_UNIFORM not in site.source  # what the site compiles is left alone
