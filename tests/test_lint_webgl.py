"""`shadertoy lint` where glslang and WebGL2 (ANGLE) disagree: the site checks ST010-ST015 that
reproduce ANGLE's verdicts, and the glslang complaints that ANGLE does not make. Each boundary
here was measured in headless Chromium (tools/webgl, docs/webgl-agreement.md)."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest
from click.testing import CliRunner

from shadertoy_cli.checks import rules as checks

from shadertoy_cli.lint import engine as lint

from shadertoy_cli.checks import preprocessor
from shadertoy_cli.cli import cli
from shadertoy_cli.passes import Pass, PassKind

from conftest import requires_glslang

pytestmark = requires_glslang

MAIN = "void mainImage(out vec4 o, in vec2 u) {\n%s\n}\n"


def lint_code(tmp_path: Path, code: str, name: str = "s.glsl") -> list[str]:
    """gcc-format diagnostics of one Image shader, without the path and the source lines."""
    f = tmp_path / name
    f.write_text(textwrap.dedent(code).lstrip("\n"), encoding="utf-8")
    r = CliRunner().invoke(cli, ["lint", str(f)], catch_exceptions=False)
    lines = [x for x in r.stdout.splitlines() if x and not x.startswith("    ")]
    assert r.exit_code == (1 if any(": error: " in x for x in lines) else 0), r.output
    return [x[len(str(f)) + 1:] for x in lines]


def codes(lines: list[str]) -> list[str]:
    return [x.rsplit("[", 1)[-1].rstrip("]") if x.endswith("]") else "glslang" for x in lines]


def terms(n: int, term: str = "u.x * {i}.0") -> str:
    return " + ".join(term.format(i=i) for i in range(1, n + 1))


# --- ST011: #extension --------------------------------------------------------------------

EXT = ("error: remove this #extension line: the site's header precedes your code, and WebGL2 "
       "takes #extension only before any code (`extension directive must occur before any "
       "non-preprocessor tokens in ESSL3`); GLSL ES 3.00 has dFdx, dFdy, fwidth, textureLod, "
       "textureGrad and gl_FragDepth built in [ST011]")


def test_extension_is_an_error_at_its_line(tmp_path):
    code = "// ported\n#extension GL_EXT_shader_texture_lod : require\n" + MAIN % "o = vec4(1);"
    assert lint_code(tmp_path, code) == ["2:1: " + EXT]


UNDEFINED = ("'{0}' is not a macro: WebGL2 (GLSL ES 3.00) rejects an undefined name in #if, "
             "where desktop GLSL reads it as 0; test it with defined({0}) or #ifdef")


@pytest.mark.parametrize("code, expected", [
    ("#if NOT_A_MACRO\n#endif\n", ["1:5: error: " + UNDEFINED.format("NOT_A_MACRO")]),
    ("#if 0\n#elif LATER > 1\n#endif\n", ["2:7: error: " + UNDEFINED.format("LATER")]),
    ("#define Q (LEVEL + 1)\n#if Q > 1\n#endif\n", ["2: error: " + UNDEFINED.format("LEVEL")]),
    # ANGLE: an operand that is not evaluated may name anything (ESSL 3.00 section 3.4)
    ("#if defined(X) && X > 1\n#elif 1 || Y\n#endif\n", []),
    ("#if 0\n#if Z\n#endif\n#endif\n#if 1\n#elif W\n#endif\n", []),
    ("#define L 2\n#define Q (L * 2 + 1)\n#if Q == 5 && HW_PERFORMANCE == 1\n#endif\n", []),
])
def test_undefined_names_in_if_as_angle_judges_them(tmp_path, code, expected):
    # measured in Chromium 156 (tools/webgl/probes/if_*.glsl): `'NAME' : unexpected token
    # after conditional expression` exactly where glslang reports an undefined macro; glslang's
    # follow-on `missing #endif` is dropped
    assert lint_code(tmp_path, code + MAIN % "o = vec4(1);") == expected


def test_extension_in_a_branch_not_compiled_is_fine(tmp_path):
    code = "#if 0\n#extension GL_OES_standard_derivatives : enable\n#endif\n" + MAIN % "o = vec4(1);"
    assert lint_code(tmp_path, code) == []
    code = ("#ifdef GL_ES\n#extension GL_OES_standard_derivatives : enable\n#endif\n"
            + MAIN % "o = vec4(1);")
    assert lint_code(tmp_path, code) == ["2:1: " + EXT]  # GL_ES is defined


# --- ST012: expression complexity ---------------------------------------------------------

def too_complex(depth: int) -> str:
    return (f"error: expression too complex for WebGL: this statement's syntax tree is {depth} "
            "levels deep and ANGLE allows 256 (the site says `Expression too complex.`); split "
            "it into several statements with temporary variables [ST012]")


@pytest.mark.parametrize("body,ok,col", [
    # (statement with {} for the terms, most terms ANGLE accepts, the column lint reports at)
    ("float s = {};", 250, 1),
    ("float s; s = {};", 251, 10),
    ("float s; if (u.x > 0.) {{ s = {}; }}", 249, 26),
    ("float s; if (u.x > 0.) s = {};", 249, 10),
    ("float s; for (int k = 0; k < 2; k++) {{ s = {}; }}", 249, 40),
    ("float s; {{ s = {}; }}", 250, 12),
])
def test_expression_depth_boundary_as_measured(tmp_path, body, ok, col):
    stmt = body.format(terms(ok))
    assert lint_code(tmp_path, MAIN % (stmt + " o = vec4(s);")) == []
    stmt = body.format(terms(ok + 1))
    assert lint_code(tmp_path, MAIN % (stmt + " o = vec4(s);")) == [
        f"2:{col}: " + too_complex(257)]


def test_expression_depth_return_and_nested_calls(tmp_path):
    def fn(n: int) -> str:
        return "float f(vec2 u) { return " + terms(n) + "; }\n" + MAIN % "o = vec4(f(u));"

    assert lint_code(tmp_path, fn(251)) == []
    assert lint_code(tmp_path, fn(252)) == ["1:19: " + too_complex(257)]
    nested = "float s = " + "sin(" * 250 + "u.x" + ")" * 250 + "; o = vec4(s);"
    assert lint_code(tmp_path, MAIN % nested) == []
    nested = "float s = " + "sin(" * 251 + "u.x" + ")" * 251 + "; o = vec4(s);"
    assert lint_code(tmp_path, MAIN % nested) == ["2:1: " + too_complex(257)]


def test_expression_depth_counts_what_angle_folds_as_one(tmp_path):
    # constants fold (literals, const variables, built-ins of constants): ANGLE accepts these
    body = "float s = " + terms(300, "{i}.0") + "; o = vec4(s);"
    assert lint_code(tmp_path, MAIN % body) == []
    code = "const float K = 2.0;\n" + MAIN % ("float s = " + terms(300, "K * {i}.0") + "; o = vec4(s);")
    assert lint_code(tmp_path, code) == []
    # a macro may expand to anything: not judged
    code = "#define T(i) u.x\n" + MAIN % ("float s = " + terms(300, "T({i})") + "; o = vec4(s);")
    assert lint_code(tmp_path, code) == []


# --- ST013: call-stack depth --------------------------------------------------------------

def chain(n: int) -> str:
    return "float f0(float x) { return x; }\n" + "".join(
        f"float f{i}(float x) {{ return f{i - 1}(x) + 1.0; }}\n" for i in range(1, n))


def test_call_depth_under_main_as_measured(tmp_path):
    assert lint_code(tmp_path, chain(254) + MAIN % "o = vec4(f253(u.x));") == []
    assert lint_code(tmp_path, chain(255) + MAIN % "o = vec4(f254(u.x));") == [
        "256:6: error: the site's main() calls `mainImage`, which starts a chain of calls 256 "
        "functions deep (mainImage → f254 → f253 → … → f1 → f0), 257 with main(): WebGL allows "
        "call stacks 256 deep at most (the site says `Call stack too deep`); merge some of these "
        "functions or make the chain shorter [ST013]"]


def test_call_depth_counts_functions_never_called(tmp_path):
    assert lint_code(tmp_path, chain(256) + MAIN % "o = vec4(1);") == []
    assert lint_code(tmp_path, chain(257) + MAIN % "o = vec4(1);") == [
        "257:7: error: `f256` starts a chain of calls 257 functions deep (f256 → f255 → f254 → … "
        "→ f1 → f0): WebGL allows call stacks 256 deep at most (the site says `Call stack too "
        "deep`); merge some of these functions or make the chain shorter [ST013]"]


# --- ST014: variable size -----------------------------------------------------------------

def too_big(name: str, size: int, what: str) -> str:
    return (f"error: `{name}` takes {size} bytes ({what}): WebGL rejects a variable of 64 KiB "
            "(65536 bytes) or more (the site says `Size of declared private variable exceeds "
            "implementation-defined limit`); make it smaller, or compute the values instead of "
            "storing them [ST014]")


@pytest.mark.parametrize("decl,expected", [
    ("float a[16383];", None),
    ("float a[16384];", ("a", 65536, "16384 × float")),
    ("vec3 a[5461];", None),
    ("vec3 a[5462];", ("a", 65544, "5462 × vec3")),
    ("vec2 a[8192];", ("a", 65536, "8192 × vec2")),
    ("mat3 a[1820];", None),
    ("mat3 a[1821];", ("a", 65556, "1821 × mat3")),
    ("int a[128*128];", ("a", 65536, "16384 × int")),
    ("float[16384] a;", ("a", 65536, "16384 × float")),
])
def test_local_array_size_boundary_as_measured(tmp_path, decl, expected):
    got = lint_code(tmp_path, MAIN % f"    {decl}\n    o = vec4(1);")
    if expected is None:
        assert got == []
    else:
        col = decl.index(" a") + 6
        assert got == [f"2:{col}: " + too_big(*expected)]


def test_globals_constants_params_and_structs_are_limited_too(tmp_path):
    code = "#define N 4096\nconst int M = 16384;\nvec4 g[N];\nfloat h[M];\n" + MAIN % "o = g[0] + h[0];"
    assert lint_code(tmp_path, code) == ["3:6: " + too_big("g", 65536, "4096 × vec4"),
                                         "4:7: " + too_big("h", 65536, "16384 × float")]
    code = "float f(float b[16384]) { return b[0]; }\n" + MAIN % "o = vec4(1);"
    assert lint_code(tmp_path, code) == ["1:15: " + too_big("b", 65536, "16384 × float")]
    code = "struct S { vec4 a; float b; };\n" + MAIN % "S s[3276]; o = s[0].a;"
    assert lint_code(tmp_path, code) == []
    code = "struct S { vec4 a; float b; };\n" + MAIN % "S s[3277]; o = s[0].a;"
    assert lint_code(tmp_path, code) == ["3:3: " + too_big("s", 65540, "3277 × S")]


def test_uniform_arrays_are_not_private_variables(tmp_path):
    # not ST014; ANGLE fails this at link time for the uniform count (ST023)
    assert codes(lint_code(tmp_path, "uniform float ub[16384];\n" + MAIN % "o = vec4(ub[0]);")
                 ) == ["ST023"]


# --- ST015: file-scope in -----------------------------------------------------------------

def test_global_in_that_is_read_fails_to_link(tmp_path):
    code = "flat in int k;\n" + MAIN % "o = vec4(k);"
    assert lint_code(tmp_path, code) == [
        "1:6: error: `k` is a file-scope `in` variable, but the site's vertex shader has no "
        "outputs: WebGL2 fails to link the pass (`FRAGMENT varying k does not match any VERTEX "
        "varying`); use mainImage's fragCoord (e.g. `fragCoord / iResolution.xy`) or a global "
        "variable you assign instead [ST015]"]
    # never read: ANGLE links it
    assert lint_code(tmp_path, "in vec2 vUv;\n" + MAIN % "o = vec4(1);") == []
    # read in a function nobody calls: still a static use
    code = "in vec2 vUv;\nvec2 g() { return vUv; }\n" + MAIN % "o = vec4(1);"
    assert codes(lint_code(tmp_path, code)) == ["ST015"]


# --- ST010: samplerExternalOES ------------------------------------------------------------

def test_sampler_external_oes_is_reserved(tmp_path):
    assert lint_code(tmp_path, MAIN % "    float samplerExternalOES = 1.0; o = vec4(1);") == [
        "2:11: error: `samplerExternalOES`: a type name reserved in WebGL (ANGLE), so the site "
        "rejects it as a name; rename it [ST010]"]
    # a macro of that name replaces it before ANGLE's parser sees it
    code = "#define samplerExternalOES foo\n" + MAIN % "float samplerExternalOES = 1.; o = vec4(1);"
    assert lint_code(tmp_path, code) == []


# --- what ANGLE accepts -------------------------------------------------------------------

def test_precision_qualifiers_on_main_image_parameters(tmp_path):
    for p in ("mediump", "lowp", "highp"):
        code = f"void mainImage(out {p} vec4 o, in {p} vec2 u)\n{{\n    o = vec4(u, 0, 1);\n}}\n"
        assert lint_code(tmp_path, code) == []
    code = "float f(mediump float x);\nfloat f(highp float x) { return x; }\n" + MAIN % "o = vec4(f(u.x));"
    assert lint_code(tmp_path, code) == []


def test_unnamed_main_image_parameters(tmp_path):
    assert lint_code(tmp_path, "void mainImage(out vec4, in vec2)\n{\n}\n") == []


def test_shared_is_a_name_in_es_300(tmp_path):
    assert lint_code(tmp_path, "float shared = 0.5;\n" + MAIN % "float x = shared; o = vec4(x);") == []
    # glslang's messages about it name it as written
    assert lint_code(tmp_path, MAIN % "    float shared = 1.0;\n    shared = vec2(1);") == [
        "3:12: error: '=': cannot convert from 'const 2-component vector of float' to "
        "'highp float'"]


def test_texture2d_as_a_variable_name(tmp_path):
    assert lint_code(tmp_path, MAIN % "float texture2D = 1.0; o = vec4(texture2D);") == []
    assert codes(lint_code(tmp_path, MAIN % "o = texture2D (iChannel0, u);")) == ["ST007"]


@pytest.mark.parametrize("code", [
    "#if 0\n    unused é\n#endif\n" + MAIN % "o = vec4(1);",
    "#ifdef GL_ES\nfloat x = 1.;\n#else\nfloat é;\n#endif\n" + MAIN % "o = vec4(x);",
    "#if HW_PERFORMANCE == 0\nfloat é;\n#endif\n" + MAIN % "o = vec4(1);",
    "#define LABEL é\n" + MAIN % "o = vec4(1);",
    "#pragma é\n" + MAIN % "o = vec4(1);",
])
def test_non_ascii_the_compiler_never_sees(tmp_path, code):
    assert lint_code(tmp_path, code) == []


def test_non_ascii_the_compiler_sees(tmp_path):
    # (glslang then stumbles on the character too, on the line where the macro is used)
    assert codes(lint_code(tmp_path, "#define LABEL é\n" + MAIN % "float LABEL; o = vec4(1);")
                 ) == ["ST008", "glslang"]
    assert codes(lint_code(tmp_path, "#if 1\nfloat é;\n#endif\n" + MAIN % "o = vec4(1);")
                 ) == ["ST008"]


def test_branches_on_commons_macros_are_not_judged():
    """A pass compiled after Common cannot tell whether Common defines a macro: a branch on one
    is skipped by the checks, in either direction."""
    image = Pass("Image", PassKind.IMAGE, "#ifndef FROM_COMMON\n#extension GL_foo : enable\n"
                 "#endif\n" + MAIN % "o = vec4(1);")
    assert [d.code for d in checks.site_checks(image)] == ["ST011"]
    a = checks.Analysis(image, after_common=True)
    assert [d.code for d in checks.site_checks(image, analysis=a)] == []


@pytest.mark.parametrize("expr,value", [
    ("0", 0), ("1", 1), ("A == 2", 1), ("B * 3 + 1 > 6 && !0", 1), ("-7 / 2", -3),
    ("-7 % 2", -1), ("defined(A) && defined B", 1), ("(1 << 4) | 1", 17), ("0x10", 16),
    ("defined(C)", 0), ("C", None), ("F(1)", None), ("1 / 0", None),
])
def test_preprocessor_conditions(expr, value):
    env = {"A": "2", "B": "A", "F": preprocessor.FUNCLIKE}
    try:
        got = preprocessor.evaluate(expr, env, strict=True)
    except preprocessor.Undecidable:
        got = None
    assert got == value


def test_glslang_gets_shared_renamed_with_columns_kept():
    src, stand_ins = lint.glslang_source("float shared; // shared\nfloat sharedX;")
    (stand_in, name), = stand_ins.items()
    assert name == "shared" and len(stand_in) == len("shared")
    assert src == f"float {stand_in}; // {stand_in}\nfloat sharedX;"
    assert lint.glslang_source("float x;") == ("float x;", {})


@pytest.mark.parametrize("word", ["dmat3", "samplerCubeArray", "textureGather", "imageLoad",
                                  "memoryBarrier", "shared"])
def test_names_glslang_reserves_and_webgl2_accepts_lint_clean(tmp_path, word):
    # measured in WebGL2: each is accepted as a variable and as a function name
    lines = lint_code(tmp_path, f"""
        float {word}(float x) {{ return x; }}
        void mainImage(out vec4 o, in vec2 u) {{ float k = {word}(1.0); o = vec4(k); }}
        """)
    assert lines == []


# --- ST016-ST023 and the extensions of ST010, ST012, ST014 (issue 11), each measured in
# WebGL2 with the probe of the same name in tools/webgl/probes

STRUCT = "struct H { float d; vec3 c; };\nstruct A { float v[2]; };\nfloat g = 0.0;\nvoid up() { g += 1.0; }\n"


@pytest.mark.parametrize("code, expect", [
    # ternary_struct / ternary_array / ternary_void; basic types and swizzles are fine
    (STRUCT + MAIN % "H a = H(1.0, vec3(1)); H b = a; H h = u.x > 1.0 ? a : b; o = vec4(h.c, 1);",
     ["ST016"]),
    (STRUCT + MAIN % "float a[2] = float[2](1., 2.); float b[2] = a;\n"
     "float x[2] = u.x > 1.0 ? a : b; o = vec4(x[0]);", ["ST016"]),
    (STRUCT + MAIN % "u.x > 1.0 ? up() : up(); o = vec4(g);", ["ST016"]),
    (STRUCT + MAIN % "H a = H(1.0, vec3(1)); vec3 c = u.x > 1.0 ? a.c : a.c.zyx;\n"
     "float d = u.y > 0.0 ? a.d : -a.d; o = vec4(c, d);", []),
    # comma_void / comma_array / comma_struct_array; comma_struct_ok and for headers
    (STRUCT + MAIN % "float x = (up(), 1.0); o = vec4(x);", ["ST017"]),
    (STRUCT + MAIN % "A s = A(float[2](1., 2.)); float x = (s, 1.0); o = vec4(x);", ["ST017"]),
    (STRUCT + MAIN % "H s = H(1., vec3(0)); float x = (s, 1.0);\n"
     "for (int i = 0, j = 1; i < 2; i++, j++) x += float(j); o = vec4(x);", []),
    # struct_in_param
    ("float first(struct P { float a; } p) { return p.a; }\n" + MAIN % "o = vec4(0);",
     ["ST018"]),
    # switch_uint_int / switch_int_uint / switch_float; matching labels are fine
    (MAIN % "uint k = uint(u.x); switch (k) { case 1: o = vec4(1); break; default: o = vec4(0); }",
     ["ST019"]),
    (MAIN % "int k = int(u.x); switch (k) { case 1u: o = vec4(1); break; default: o = vec4(0); }",
     ["ST019"]),
    (MAIN % "uint k = uint(u.x); switch (k) { case 1u: o = vec4(1); break; default: o = vec4(0); }",
     []),
    # pragma_invariant
    ("#pragma STDGL invariant(all)\n" + MAIN % "o = vec4(1);", ["ST020"]),
    # uncalled_declared; a declared-only function nobody calls is fine
    ("float h(float x);\nfloat unused(float x) { return h(x); }\n" + MAIN % "o = vec4(1);",
     ["ST021"]),
    ("float h(float x);\n" + MAIN % "o = vec4(1);", []),
    # gl_struct
    ("struct gl_Thing { float a; };\n" + MAIN % "gl_Thing t = gl_Thing(1.0); o = vec4(t.a);",
     ["ST010"]),
    # struct_size / struct_size_ok
    ("struct B { vec4 a[2048]; vec4 b[2048]; };\n" + MAIN % "B b; b.a[0] = vec4(1); o = b.a[0];",
     ["ST014"]),
    ("struct B { vec4 a[2048]; vec4 b[2047]; };\n" + MAIN % "B b; b.a[0] = vec4(1); o = b.a[0];",
     []),
    # uniforms_300 (a warning: SwiftShader and desktops allow it), uniforms_5000, unused ones
    ("uniform vec4 p[300];\n" + MAIN % "o = p[int(u.x)];", ["ST022"]),
    ("uniform vec4 p[5000];\n" + MAIN % "o = p[int(u.x)];", ["ST023"]),
    ("uniform vec4 p[5000];\n" + MAIN % "o = vec4(1);", []),
])
def test_what_angle_refuses_beyond_glslang(tmp_path, code, expect):
    assert codes(lint_code(tmp_path, code)) == expect


@pytest.mark.parametrize("opener, closer, ok, bad", [
    ("{ ", "} ", 252, 253), ("if (u.x > 0.0) { ", "} ", 126, 127),
    ("for (int i = 0; i < 2; i++) ", "", 126, 127), ("if (u.x > 0.0) {} else ", "", 126, 127)])
def test_statements_nested_too_deep_are_st012(tmp_path, opener, closer, ok, bad):
    # measured: the deepest statement ANGLE compiles (nest_block_ok / nest_block, ...)
    def code(n):
        return MAIN % ("o = vec4(0.0);\n" + opener * n + "o += vec4(0.1); " + closer * n)
    assert codes(lint_code(tmp_path, code(ok))) == []
    assert codes(lint_code(tmp_path, code(bad))) == ["ST012"]


SEQUENCE_SNIPPETS = [  # a comma operator in every place sequences() reads one
    "float x = (up(), 1.0);", "float x = ((up()), 1.0);", "float x = 1.0 + (up(), 2.0);",
    "if ((up(), g > 1.0)) g = 0.0;", "for (int i = 0; i < 2; i++, up()) g += 1.0;",
    "for (up(), g = 0.0; g < 2.0; g++) {}", "while ((up(), g < 2.0)) {}",
    "float a[2] = float[2](1., 2.); float x = (a, 1.0);", "return (up(), 1.0);",
    "A s = A(float[2](1., 2.)); float x = (s, 1.0);", "float x = -(up(), 1.0);",
    "float x = 2.0 (up(), 1.0);", "float x = vec2(1)[0] + (up()\n,\n1.0);",
]


@pytest.mark.parametrize("snippet", SEQUENCE_SNIPPETS)
def test_the_typers_text_gates_pass_every_comma_operator(snippet):
    """ST016/ST017 make the typer (a tokenization of the whole pass) only where a gate read
    from the text says they could find something: each gate passes whatever the typer finds."""
    from shadertoy_cli.checks import typed
    from shadertoy_cli.checks.analysis import Analysis

    a = Analysis(Pass("Image", PassKind.IMAGE, STRUCT + MAIN % snippet))
    found = typed.sequences(typed.Typer(a))
    if "2.0 (" not in snippet:  # (a number before `(`: glslang's error, the gate's concern)
        assert found, snippet
    assert typed.may_have_odd_operands(a.active, any_struct=False)
    assert typed.may_have_sequences(a.active)


def test_the_typers_text_gates_hold_on_every_shader_here_and_skip_most():
    from shadertoy_cli.checks import typed
    from shadertoy_cli.checks.analysis import Analysis

    root = Path(__file__).resolve().parent.parent
    files = [p for pattern in ("chapters/*/*.glsl", "shaders/**/*.glsl", "tests/lint_corpus/**/*.glsl",
                               "tools/webgl/**/*.glsl")
             for p in sorted(root.glob(pattern))]
    assert len(files) > 80
    skipped = 0
    for f in files:
        a = Analysis(Pass("Image", PassKind.IMAGE, f.read_text(encoding="utf-8", errors="replace")))
        typer = typed.Typer(a)
        odd = typed.may_have_odd_operands(a.active, any_struct=False)
        if typed.sequences(typer):
            assert odd and typed.may_have_sequences(a.active), f
        if typed.ternaries(typer):
            assert typed.may_have_odd_operands(a.active), f
        skipped += not (odd and typed.may_have_sequences(a.active))
    assert skipped > len(files) // 2  # the point: most passes never make a typer for ST017
    # plain calls, constructors and function headers hold no comma operator
    assert not typed.may_have_sequences("vec3 f(float a, float b) { return vec3(a, b, max(a, b)); }"
                                        " float g = m[1](2.0, 3.0);")
