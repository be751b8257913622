"""The zero-init rewrite (WebGL zeroes uninitialised variables; SHADERTOY.md section 7)."""

from __future__ import annotations

from shadertoy_cli.glsl import blank_comments, tokenize, zero_init


def z(code: str) -> str:
    out, _ = zero_init(code)
    assert out.count("\n") == code.count("\n")
    return out


def test_locals_of_builtin_types():
    out = z("void f() { float a; vec3 b, c = vec3(1.0), d; int i; uint u; bool q; mat3 m; }")
    assert "float a = 0.0;" in out
    assert "vec3 b = vec3(0.0), c = vec3(1.0), d = vec3(0.0);" in out
    assert "int i = 0;" in out and "uint u = 0u;" in out and "bool q = false;" in out
    assert "mat3 m = mat3(0.0);" in out


def test_structs_arrays_and_constants():
    code = ("struct Hit { float d; vec3 col; int id[2]; };\nconst int N = 3;\n"
            "void f() { Hit h; float a[N]; vec2 b[4]; }")
    out = z(code)
    assert "Hit h = Hit(0.0, vec3(0.0), int[2](0, 0));" in out
    assert "float a[N] = float[3](0.0, 0.0, 0.0);" in out
    assert "vec2 b[4] = vec2[4](vec2(0.0), vec2(0.0), vec2(0.0), vec2(0.0));" in out


def test_out_parameters_are_zeroed_at_entry_inout_and_in_are_not():
    out = z("void mainImage(out vec4 o, in vec2 u) { o.x += 1.0; }\n"
            "float g(inout float a, out vec2 b, float c) { return a; }")
    assert "{ o = vec4(0.0); o.x += 1.0; }" in out
    assert "{ b = vec2(0.0); return a; }" in out
    assert "a = 0.0" not in out


def test_leaves_alone_what_must_not_change():
    code = ("uniform float k;\nconst float PI = 3.14159;\nfloat f(float x);\n"
            "void g() { for (int i = 0; i < 3; i++) { } vec3(1.0); return; }\n"
            "// float commented;\n#define FOO float q;\n")
    assert z(code) == code


def test_globals_are_zeroed_too():
    assert z("vec3 g;\nvoid f() {}").startswith("vec3 g = vec3(0.0);")


def test_tokenizer_skips_comments_and_keeps_preprocessor_lines_whole():
    toks = tokenize("a /* b\n c */ d // e\n#define X \\\n  1\nf")
    assert [t.text for t in toks] == ["a", "d", "#define X \\\n  1", "f"]
    assert [t.line for t in toks] == [1, 2, 3, 5]
    assert blank_comments("x /* y\n */ z").count("\n") == 1


def test_non_void_functions_get_angles_default_return():
    out = z("struct S { float a; };\nfloat f(float x) { if (x > 0.0) return 1.0; }\n"
            "S g() { return S(1.0); }\nvoid h() { }\nvec3 k(vec3 p);\n")
    assert "float f(float x) { if (x > 0.0) return 1.0; return 0.0; }" in out
    assert "S g() { return S(1.0); }" in out  # ends in a return: left alone, as ANGLE does
    assert "void h() { }" in out and "vec3 k(vec3 p);" in out


def test_unnamed_parameters_of_definitions_get_names():
    out = z("void mainImage(out vec4, in vec2)\n{\n}\nvoid g(void) { }\nvec3 h(vec3);\n")
    assert out.startswith("void mainImage(out vec4 _st_unnamed0, in vec2 _st_unnamed1)\n"
                          "{ _st_unnamed0 = vec4(0.0);\n}")
    assert "void g(void) { }" in out and "vec3 h(vec3);" in out  # prototypes may stay unnamed


def test_blank_comments_keeps_every_offset():
    code = "a // b\nc /* d\ne */ f /* open"
    out = blank_comments(code)
    assert len(out) == len(code)
    assert out.split("\n") == ["a     ", "c     ", "     f        "]
    assert blank_comments("no comment here") == "no comment here"
