"""Render semantics that the site's WebGL2 has and a desktop driver does not by itself (issue 11).

Each expected value here was measured in WebGL2 (headless Chromium, tools/webgl: `make
webgl-check`, parts (d) to (f)), never taken from our renderer.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest

from conftest import image
from shadertoy_cli.frame import single_frame
from shadertoy_cli.media.textures import write_volume
from shadertoy_cli.render.api import iter_frames, render_frame
from shadertoy_cli.render.plan import with_history
from shadertoy_cli.shader import load_shader


def folder(tmp_path: Path, files: dict[str, str], name: str = "shader") -> Path:
    d = tmp_path / name
    d.mkdir(exist_ok=True)
    for fname, text in files.items():
        (d / fname).write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
    return d


def frame_of(d: Path, frame: int, size=(4, 2), **kw) -> np.ndarray:
    frames, emit = with_history([single_frame(frame=frame)])
    return list(iter_frames(load_shader(d), size, frames, emit=emit, float_output=True, **kw))[-1]


# --- 1. texel reads at full precision -------------------------------------------------------

def test_buffer_texels_read_back_at_full_precision(tmp_path):
    # WebGL2: 7076.65 and 0.1 come back as stored; llvmpipe's lowp sampler2D gave 7076, 0.099976
    d = folder(tmp_path, {
        "buffer_a.glsl": """
            void mainImage(out vec4 c, in vec2 f) {
                c = iFrame == 0 ? vec4(7076.65, 0.1, 0.0, 0.0)
                                : texelFetch(iChannel0, ivec2(f), 0) + vec4(0.0, 0.0, 0.0, 0.01);
            }""",
        "image.glsl": "void mainImage(out vec4 c, in vec2 f) "
                      "{ c = texture(iChannel0, f / iResolution.xy).xyww; }",
        "shadertoy.toml": '[buffer_a]\niChannel0 = { pass = "Buffer A", filter = "nearest" }\n'
                          '[image]\niChannel0 = { pass = "Buffer A", filter = "nearest" }\n'})
    a = frame_of(d, 30)[0, 0]
    assert a[0] == np.float32(7076.65) and a[1] == np.float32(0.1)
    assert a[2] == pytest.approx(0.30, abs=1e-5)  # 30 additions of 0.01, each read back exactly


def test_volume_texels_read_at_full_precision(tmp_path):
    # WebGL2 reads a 200/255 voxel as 0.7843138, though the site declares mediump sampler3D
    d = tmp_path / "shader"
    d.mkdir()
    write_volume(d / "v.bin", np.full((2, 2, 2, 1), 200, np.uint8))
    folder(tmp_path, {
        "image.glsl": "void mainImage(out vec4 c, in vec2 f) "
                      "{ c = vec4(texelFetch(iChannel0, ivec3(1, 1, 1), 0).x); }",
        "shadertoy.toml": '[image]\niChannel0 = { volume = "v.bin", filter = "nearest" }\n'})
    a = render_frame(load_shader(d), (1, 1), float_output=True)[0, 0]
    assert a[0] == pytest.approx(200 / 255, abs=1e-6)  # llvmpipe's mediump read: 0.78418


def test_mediump_and_lowp_ints_convert_at_full_precision():
    # WebGL2: float(i) of a mediump int 707600 is 707600; llvmpipe gave inf (a 16-bit float)
    a = render_frame(image("""
        mediump int i = int(f.x + 0.5) * 707600;
        lowp int j = int(f.y + 0.5) * 1500;
        c = vec4(float(i), float(j), 0.0, 0.0);"""), (1, 1), float_output=True)[0, 0]
    assert tuple(a[:2]) == (707600.0, 1500.0)


# --- 2. cubemaps uploaded with vflip --------------------------------------------------------

def _sky(tmp_path: Path, vflip: bool) -> Path:
    from shadertoy_cli.media.output import write_still

    d = tmp_path / f"sky{int(vflip)}"
    (d / "sky").mkdir(parents=True)
    for i in range(6):  # face i: red = 40 * i; green marks the file's top row
        face = np.zeros((4, 4, 4), np.uint8)
        face[..., 0] = 40 * i
        face[0, :, 1] = 255
        face[..., 3] = 255
        write_still(d / "sky" / (f"abc_{i}.png" if i else "abc.png"), face)
    folder(tmp_path, {
        "image.glsl": """
            void mainImage(out vec4 c, in vec2 f) {
                // the centre of +Y and -Y, then the top edge of +X (t = -1 on +X is +Y)
                vec3 dirs[3] = vec3[3](vec3(0, 1, 0), vec3(0, -1, 0), vec3(1, 0.9, 0));
                c = texture(iChannel0, dirs[int(f.x)]);
            }""",
        "shadertoy.toml": f'[image]\niChannel0 = {{ cubemap = "sky", filter = "nearest", '
                          f'vflip = {str(vflip).lower()} }}\n'}, d.name)
    return d


def test_cubemap_vflip_flips_the_faces_and_swaps_plus_and_minus_y(tmp_path):
    # WebGL2 (tools/webgl/multipass/cubemap_vflip): with vflip, looking up shows image 3
    a = render_frame(load_shader(_sky(tmp_path, True)), (3, 1))[0]
    assert [int(a[i, 0]) for i in range(2)] == [120, 80]
    assert a[2, 1] == 0  # +X's file top row went to the bottom
    b = render_frame(load_shader(_sky(tmp_path, False)), (3, 1))[0]
    assert [int(b[i, 0]) for i in range(2)] == [80, 120]
    assert b[2, 1] == 255  # GL's +X: t = -1 (up) is row 0 of the file


# --- 3. unbound channels read (0, 0, 0, 1) --------------------------------------------------

def test_a_channel_a_pass_leaves_unbound_reads_opaque_black(tmp_path):
    # WebGL2 (tools/webgl/multipass/unbound_channel): the site detaches every texture unit
    # after each pass, so Image's unbound iChannel0 does not see Buffer A's input, and Buffer
    # A's unbound iChannel1 does not see what the Image pass bound there the frame before
    from shadertoy_cli.media.output import write_still

    d = tmp_path / "shader"
    d.mkdir()
    write_still(d / "t.png", np.full((2, 2, 4), 255, np.uint8))
    folder(tmp_path, {
        "buffer_a.glsl": "void mainImage(out vec4 c, in vec2 f) "
                         "{ c = texture(iChannel0, vec2(0.5)) + texture(iChannel1, vec2(0.5)); }",
        "image.glsl": "void mainImage(out vec4 c, in vec2 f) "
                      "{ c = vec4(texture(iChannel0, vec2(0.5)).xw, "
                      "texture(iChannel1, vec2(0.5)).xw); }",
        "shadertoy.toml": '[buffer_a]\niChannel0 = { texture = "t.png" }\n'
                          '[image]\niChannel1 = { pass = "Buffer A", filter = "nearest" }\n'})
    for frame in (0, 3):
        a = frame_of(d, frame, (1, 1))[0, 0]
        # image's iChannel0: (0, 0, 0, 1); Buffer A = texture (1, 1, 1, 1) + unbound (0, 0, 0, 1)
        assert tuple(a) == (0.0, 1.0, 1.0, 1.0), frame


# --- 7. stock cubemaps report resolution 0 ---------------------------------------------------

def test_stock_cubemap_resolution_is_zero_but_loaded(tmp_path):
    # WebGL2 (tools/webgl/multipass/cubemap_vflip, its left strip): iChannelResolution and
    # iChN.size stay 0 for a stock cubemap; Cube A reports its face size
    d = _sky(tmp_path, True)
    (d / "image.glsl").write_text(
        "void mainImage(out vec4 c, in vec2 f) "
        "{ c = vec4(iChannelResolution[0].x, iCh0.size.y, float(iCh0.loaded), 0.0); }")
    a = render_frame(load_shader(d), (1, 1), float_output=True)[0, 0]
    assert tuple(a[:3]) == (0.0, 0.0, 1.0)


# --- 4. the Sound pass's channels -------------------------------------------------------------

def test_the_sound_pass_reads_its_textures_with_their_resolution(tmp_path):
    # WebGL2 (tools/webgl/multipass/sound_channels): iRenderSound binds the Sound pass's
    # textures and sets iChannelResolution; the WAV was pinned at -32768 when they were unbound
    from shadertoy_cli.media.output import write_still
    from shadertoy_cli.media.wav import decode_block
    from shadertoy_cli.render.api import render_sound_blocks

    d = tmp_path / "shader"
    d.mkdir()
    px = np.zeros((1, 4, 4), np.uint8)
    px[0, :, 0] = [0, 64, 128, 192]
    px[..., 3] = 255
    write_still(d / "t.png", px)
    folder(tmp_path, {
        "sound.glsl": """
            vec2 mainSound(int samp, float time) {
                float r = texelFetch(iChannel0, ivec2(samp % 4, 0), 0).r;
                return vec2(r * 2.0 - 1.0, iChannelResolution[0].x / 8.0 - 1.0);
            }""",
        "shadertoy.toml": '[sound]\niChannel0 = { texture = "t.png", filter = "nearest" }\n'})
    pcm = decode_block(next(render_sound_blocks(load_shader(d), 1)))
    v = np.array([0, 64, 128, 192]) / 255.0 * 2.0 - 1.0
    expect = np.floor((0.5 + 0.5 * v) * 65536) - 32767
    assert pcm[:8, 0].tolist() == list(expect.astype(int)) * 2
    assert pcm[0, 1] == np.floor((0.5 + 0.5 * -0.5) * 65536) - 32767  # resolution 4 -> -0.5


@pytest.mark.parametrize("binding, what", [
    ('{ pass = "Buffer A" }', "Buffer A (a buffer)"), ("{ keyboard = true }", "the keyboard"),
    ('{ volume = "v.bin" }', "a volume"), ('{ media = "mic" }', "mic media")])
def test_the_sound_pass_refuses_what_the_site_never_binds_there(tmp_path, binding, what):
    from shadertoy_cli import errors

    d = folder(tmp_path, {
        "sound.glsl": "vec2 mainSound(int s, float t) { return vec2(0.0); }",
        "buffer_a.glsl": "void mainImage(out vec4 c, in vec2 f) { c = vec4(0.0); }",
        "shadertoy.toml": f"name = \"x\"\n[sound]\niChannel2 = {binding}\n"})
    (d / "v.bin").write_bytes(b"")
    with pytest.raises(errors.InputError) as e:
        load_shader(d)
    assert e.value.line == 3 and e.value.path == str(d / "shadertoy.toml")
    assert e.value.message.startswith(f"the Sound pass cannot read {what}: the site renders")


# --- 5. buffer draw order ---------------------------------------------------------------------

ORDER = {
    "buffer_a.glsl": "void mainImage(out vec4 c, in vec2 f) { c = vec4(float(iFrame)); }",
    "buffer_b.glsl": "void mainImage(out vec4 c, in vec2 f) "
                     "{ c = vec4(float(iFrame) - texelFetch(iChannel0, ivec2(f), 0).x); }",
    "image.glsl": "void mainImage(out vec4 c, in vec2 f) "
                  "{ c = texelFetch(iChannel0, ivec2(f), 0); }",
}
ORDER_TOML = ('[buffer_b]\niChannel0 = { pass = "Buffer A", filter = "nearest" }\n'
              '[image]\niChannel0 = { pass = "Buffer B", filter = "nearest" }\n')


@pytest.mark.parametrize("order, lag", [("", 0.0), ('order = ["Buffer B", "Buffer A"]\n', 1.0),
                                        ('order = ["buffer_a", "buffer_b"]\n', 0.0)])
def test_buffers_draw_in_the_order_the_shader_lists_them(tmp_path, order, lag):
    # WebGL2 (tools/webgl/multipass/buffer_order): the site draws the buffers in its JSON's
    # order; B drawn before A sees last frame's A
    d = folder(tmp_path, dict(ORDER, **{"shadertoy.toml": order + ORDER_TOML}))
    assert frame_of(d, 5, (1, 1))[0, 0, 0] == lag


def test_buffer_order_survives_import_and_export(tmp_path):
    from shadertoy_cli.site.json_io import export_folder, import_json, shader_to_json

    d = folder(tmp_path, dict(ORDER, **{"shadertoy.toml": 'order = ["Buffer B", "Buffer A"]\n'
                                                          + ORDER_TOML}))
    names = [p["name"] for p in shader_to_json(load_shader(d))["Shader"]["renderpass"]]
    assert names == ["Image", "Buffer B", "Buffer A"]
    export_folder(d, tmp_path / "s.json")
    back = import_json(tmp_path / "s.json", tmp_path / "back").folder
    assert load_shader(back).buffer_order == ("Buffer B", "Buffer A")
    assert 'order = ["Buffer B", "Buffer A"]' in (back / "shadertoy.toml").read_text()
    # A-D is the default and is not written
    d2 = folder(tmp_path, dict(ORDER, **{"shadertoy.toml": ORDER_TOML}), "plain")
    export_folder(d2, tmp_path / "p.json")
    plain = import_json(tmp_path / "p.json", tmp_path / "plain2").folder
    assert "order" not in (plain / "shadertoy.toml").read_text()


@pytest.mark.parametrize("order", ['order = ["Buffer E"]', 'order = ["Buffer A", "Buffer A"]',
                                   'order = "Buffer A"', 'order = ["Buffer C"]'])
def test_a_bad_order_is_refused_at_its_line(tmp_path, order):
    from shadertoy_cli import errors

    d = folder(tmp_path, dict(ORDER, **{"shadertoy.toml": 'name = "x"\n' + order + "\n"}))
    with pytest.raises(errors.InputError) as e:
        load_shader(d)
    assert (e.value.path, e.value.line) == (str(d / "shadertoy.toml"), 2)


# --- 8. zero-initialisation of structs ---------------------------------------------------------

def test_struct_declared_with_its_variable_is_zeroed_local_and_global():
    # WebGL2 (probe zero_struct_decl): ANGLE zeroes `struct S {...} s;` like any variable
    sh = image("""
        struct S { float a; vec2 b[2]; } s, t[2];
        s.a += 1.0; s.b[1] += 0.5; t[1].a += 0.25;
        g.b.y += 0.125;
        c = vec4(s.a, s.b[1].x + t[0].a, t[1].a + g.a, g.b.y);""")
    code = "struct G { float a; vec3 b; } g;\n" + sh.image.code
    from shadertoy_cli.shader import Shader

    a = render_frame(Shader.from_code(code, "s.glsl"), (1, 1), float_output=True)[0, 0]
    assert tuple(a[:3]) == (1.0, 0.5, 0.25)


def test_anonymous_struct_and_interface_block_members_take_no_initialiser():
    # WebGL2 (probes zero_struct_anon, zero_uniform_block) compiles these; the rewrite made
    # `struct { float a = 0.0; } s;` and `uniform P { float k = 0.0; };`, syntax errors
    from shadertoy_cli.shader import Shader

    code = ("uniform Params { float gain; vec2 offset; } params;\n"
            "layout(std140) uniform More { float k; };\n"
            "void mainImage(out vec4 c, in vec2 f) {\n"
            "    struct { float a; vec3 b; } s;\n"
            "    s.b.x += 0.5;\n"
            "    c = vec4(s.a, s.b.x, s.b.z, 1.0) + 0.0 * vec4(params.gain + k);\n}\n")
    a = render_frame(Shader.from_code(code, "s.glsl"), (1, 1), float_output=True)[0, 0]
    assert tuple(a[:3]) == (0.0, 0.5, 0.0)


# --- 9. out-of-range dynamic indices -----------------------------------------------------------

def test_out_of_range_dynamic_indices_are_clamped_as_angle_does():
    # measured in WebGL2 (probe index_clamp), i = -2 .. 5 across the row
    rows = render_frame(image("""
        int i = int(f.x) - 2;
        int row = int(f.y);
        float a[4] = float[4](10.0, 20.0, 30.0, 40.0);
        mat3 m = mat3(1, 2, 3, 4, 5, 6, 7, 8, 9);
        struct S { float x[3]; } s;
        s.x = float[3](7.0, 8.0, 9.0);
        float r = 0.0;
        if (row == 0) r = a[i];
        else if (row == 1) r = m[i].y;
        else if (row == 2) r = m[1][i];
        else if (row == 3) r = s.x[i];
        else { float b[4] = a; b[i] = 99.0; r = b[0] + b[3] * 1000.0; }
        c = vec4(r);"""), (8, 5), float_output=True)[::-1, :, 0]
    assert rows.tolist() == [
        [10, 10, 10, 20, 30, 40, 40, 40],
        [2, 2, 2, 5, 8, 8, 8, 8],
        [4, 4, 4, 5, 6, 6, 6, 6],
        [7, 7, 7, 8, 9, 9, 9, 9],
        [40099, 40099, 40099, 40010, 40010, 99010, 99010, 99010]]


# --- 12. what Mesa refuses and WebGL2 accepts ---------------------------------------------------

def test_names_mesa_refuses_render_as_in_webgl():
    # WebGL2 (probe kw_packed) accepts `packed`, `dmat3` and `atomicAdd` as names
    from shadertoy_cli.shader import Shader

    code = ("float packed = 0.25;\nfloat atomicAdd(float a, float b) { return a + b; }\n"
            "void mainImage(out vec4 c, in vec2 f) {\n"
            "    vec2 dmat3 = vec2(0.5);\n"
            "    c = vec4(atomicAdd(dmat3.x, packed), packed, 0, 1);\n}\n")
    a = render_frame(Shader.from_code(code, "s.glsl"), (1, 1), float_output=True)[0, 0]
    assert tuple(a[:2]) == (0.75, 0.25)


def test_a_function_returning_the_struct_it_defines_renders():
    # WebGL2 (probe struct_return) accepts `struct R {...} f() {...}`; Mesa refused it
    from shadertoy_cli.shader import Shader

    code = ("struct R { float x; vec2 y; } make(float v) { R r; r.x = v; r.y = vec2(2.0 * v); "
            "return r; }\nvoid mainImage(out vec4 c, in vec2 f) { R r = make(0.25); "
            "c = vec4(r.x, r.y, 1.0); }\n")
    a = render_frame(Shader.from_code(code, "s.glsl"), (1, 1), float_output=True)[0, 0]
    assert tuple(a[:3]) == (0.25, 0.5, 0.5)


# --- 10. line endings ----------------------------------------------------------------------------

def test_cr_only_line_endings_render(tmp_path):
    # WebGL2 (probe cr_only) compiles a file whose lines end in CR alone
    p = tmp_path / "cr.glsl"
    p.write_bytes(b"// a comment\rvoid mainImage(out vec4 c, in vec2 f)\r{\r"
                  b"    c = vec4(0.25);\r}\r")
    a = render_frame(load_shader(p), (1, 1), float_output=True)[0, 0]
    assert a[0] == 0.25


def test_a_lone_cr_ends_a_line_for_line_numbers(tmp_path):
    # WebGL2 (probe lone_cr) reports the error after a lone CR on line 5
    from click.testing import CliRunner

    from shadertoy_cli.cli import cli

    p = tmp_path / "cr.glsl"
    p.write_bytes(b"// x\nvoid mainImage(out vec4 c, in vec2 f)\n{\n    c = vec4(1.0);\r"
                  b"    float x = 1;\n}\n")
    r = CliRunner().invoke(cli, ["lint", str(p)])
    assert r.exit_code == 1 and f"{p}:5:" in r.output, r.output
    r = CliRunner().invoke(cli, ["render", str(p), "-o", str(tmp_path / "x.png")])
    assert r.exit_code == 1 and f"{p}:5:" in r.output, r.output
    code = (b"void mainImage(out vec4 c, in vec2 f)\r{\r    c = vec4(1.0);\r    float x = 1;\r}\r")
    from shadertoy_cli import errors
    from shadertoy_cli.shader import Shader

    with pytest.raises(errors.CompileError) as e:  # code given as a string, not read from a file
        render_frame(Shader.from_code(code.decode(), "s.glsl"), (1, 1))
    assert e.value.line == 4


# --- 11. mainImage through macros ----------------------------------------------------------------

MACRO_SIG = ("#define V vec2\n#define W vec4\n#define OUT out W\n"
             "void mainImage(OUT c, in V p)\n{\n    c = W(0.5);\n}\n")


def test_main_image_written_through_macros_renders_and_lints(tmp_path):
    # WebGL2 (probe mainimage_macros) compiles it; ST004 refused it in render and lint
    from click.testing import CliRunner

    from shadertoy_cli.cli import cli
    from shadertoy_cli.shader import Shader

    a = render_frame(Shader.from_code(MACRO_SIG, "m.glsl"), (1, 1), float_output=True)[0, 0]
    assert a[0] == 0.5
    p = tmp_path / "m.glsl"
    p.write_text(MACRO_SIG)
    r = CliRunner().invoke(cli, ["lint", str(p)])
    assert r.exit_code == 0 and " 0 errors, 0 warnings" in r.output, r.output


def test_main_image_renamed_by_a_macro_is_st004_at_the_define(tmp_path):
    # WebGL2 (probe mainimage_define) refuses it: main() calls a mainImage never defined
    from click.testing import CliRunner

    from shadertoy_cli.cli import cli

    p = tmp_path / "m.glsl"
    p.write_text("// x\n#define mainImage myEntry\nvoid mainImage(out vec4 c, in vec2 p) "
                 "{ c = vec4(1.0); }\n")
    r = CliRunner().invoke(cli, ["lint", str(p)])
    assert r.exit_code == 1
    assert r.output.startswith(f"{p}:2:9: error: `mainImage` is a macro here: the site's main() "
                               "calls mainImage before this code"), r.output


# --- textures uploaded as the site uploads them (effect.js NewTexture, piLibs) ----------------
# Expected values are analytic from the site's code: an RGBA8 upload of the file's bytes (the
# player never reads `srgb`), or R8 for four stock textures (red alone: (r, 0, 0, 1)).

def _texture_shader(tmp_path: Path, px: np.ndarray, file: str, sampler: str,
                    body: str = "c = texelFetch(iChannel0, ivec2(f), 0);") -> Path:
    from PIL import Image  # the file's bytes exactly (write_still treats alpha as associated)

    d = tmp_path / "shader"
    d.mkdir(exist_ok=True)
    Image.fromarray(px).save(d / file)
    return folder(tmp_path, {
        "image.glsl": f"void mainImage(out vec4 c, in vec2 f) {{ {body} }}",
        "shadertoy.toml": f'[image]\niChannel0 = {{ texture = "{file}", {sampler} }}\n'})


@pytest.mark.parametrize("filt", ["nearest", "mipmap"])
def test_an_srgb_texture_reads_back_its_bytes_as_on_the_site(tmp_path, filt):
    # Sampler2Renderer passes filter, wrap and vflip only; the upload is RGBA8: every byte k
    # of the file reads k / 255 with srgb = true (we decoded it to linear: 128 read 0.2158),
    # and colour is never multiplied by alpha (UNPACK_PREMULTIPLY_ALPHA_WEBGL false; we read
    # PNGs premultiplied: 255 under alpha 253 read 253). Row 1 of the picture shows the
    # texels' alpha (the Image pass's own alpha is forced to 1)
    k = np.arange(256, dtype=np.uint8)
    px = np.stack([k, 255 - k, k * 7, k[::-1] * 3], -1)[None]  # k * 7 wraps around 256
    d = _texture_shader(tmp_path, px, "t.png", f'filter = "{filt}", srgb = true',
                        "vec4 t = texelFetch(iChannel0, ivec2(f.x, 0), 0); "
                        "c = f.y < 1.0 ? t : vec4(t.a);")
    a = render_frame(load_shader(d), (256, 2), float_output=True)
    want = px[0].astype(np.float64).copy()
    for got, ref in ((a[1, :, :3], want[:, :3]), (a[0, :, 0], want[:, 3])):
        assert np.array_equal(np.round(got * 255), ref) and np.allclose(got, ref / 255, atol=1e-6)


STOCK_R8 = {  # site media name -> asset id (effect.js: these ids upload as TEXFMT.C1I8)
    "85a6d68622b36995ccb98a89bbb119edf167c914660e4450d313de049320005c": "Xdf3zn",
    "0a40562379b63dfb89227e6d172f39fdce9022cba76623f1054a2c83d6c0ba5d": "4sf3Rn",
    "0c7bf5fe9462d5bffbd11126e82908e39be3ce56220d900f633d58fb432e56f5": "4dXGzn",
    "ad56fba948dfba9ae698198c109e71f118a54d209c0ea50d77ea546abad89c57": "4sf3Rr",
}


@pytest.mark.parametrize("stem", sorted(STOCK_R8))
def test_the_four_single_channel_stock_textures_read_red_only(tmp_path, stem):
    # R8 (iFormatPI2GL: C1I8 -> R8, RED, UNSIGNED_BYTE): .g and .b read 0, .a reads 1; the
    # size is reported as for any texture
    px = np.zeros((2, 3, 4), np.uint8)
    px[..., 0] = [[10, 20, 30], [40, 50, 60]]
    px[..., 1], px[..., 2], px[..., 3] = 90, 120, 200
    d = _texture_shader(tmp_path, px, f"{stem}.png", 'filter = "nearest", vflip = false',
                        "vec4 t = texelFetch(iChannel0, ivec2(f), 0); c = vec4(t.r, t.g, t.b + "
                        "t.a * 2.0, 1);")
    a = render_frame(load_shader(d), (3, 2), float_output=True)[::-1]  # rows as in the file
    assert np.array_equal(np.round(a[..., 0] * 255), px[..., 0])
    assert (a[..., 1] == 0).all() and (a[..., 2] == 2).all()  # g 0, b 0, a 1
    (d / "image.glsl").write_text("void mainImage(out vec4 c, in vec2 f) "
                                  "{ c = vec4(iChannelResolution[0].xy, iCh0.size.z, 1); }")
    assert tuple(render_frame(load_shader(d), (1, 1), float_output=True)[0, 0]) == (3, 2, 1, 1)


def test_another_name_for_the_same_image_reads_all_four_channels(tmp_path):
    px = np.zeros((1, 1, 4), np.uint8)
    px[...] = (10, 90, 120, 200)
    d = _texture_shader(tmp_path, px, "noise.png", 'filter = "nearest"',
                        "c = texelFetch(iChannel0, ivec2(0), 0).gbaa;")
    a = render_frame(load_shader(d), (1, 1), float_output=True)[0, 0]
    assert np.array_equal(np.round(a[:3] * 255), px[0, 0, 1:])


def test_a_stock_r8_texture_in_the_sound_pass_reads_red_only(tmp_path):
    # the Sound pass's textures go through the same upload (iRenderSound binds them)
    from shadertoy_cli.media.output import write_still
    from shadertoy_cli.media.wav import decode_block
    from shadertoy_cli.render.api import render_sound_blocks

    stem = sorted(STOCK_R8)[0]
    d = tmp_path / "shader"
    d.mkdir()
    px = np.zeros((1, 1, 4), np.uint8)
    px[...] = (64, 200, 200, 255)
    write_still(d / f"{stem}.png", px)
    folder(tmp_path, {
        "sound.glsl": """
            vec2 mainSound(int samp, float time) {
                vec4 t = texelFetch(iChannel0, ivec2(0), 0);
                return vec2(t.r, t.g) * 2.0 - 1.0;
            }""",
        "shadertoy.toml": f'[sound]\niChannel0 = {{ texture = "{stem}.png", filter = "nearest" }}\n'})
    pcm = decode_block(next(render_sound_blocks(load_shader(d), 1)))
    v = np.array([64 / 255.0, 0.0]) * 2.0 - 1.0
    assert pcm[0].tolist() == list((np.floor((0.5 + 0.5 * v) * 65536) - 32767).astype(int))


# --- a buffer's sampler state is its textures' (effect.js NewTexture, Paint_Image) -----------

_RAMP = """
    void mainImage(out vec4 c, in vec2 f) { c = vec4(f.x / iResolution.x, 0.0, 0.0, 1.0); }"""


@pytest.mark.parametrize("image_wrap, buffer_b_wrap", [("clamp", "repeat"), ("repeat", "clamp")])
def test_a_buffers_wrap_is_the_last_loaded_inputs_for_every_reader(tmp_path, image_wrap,
                                                                   buffer_b_wrap):
    # Buffer A over 4x1 texels holds 0.125, 0.375, 0.625, 0.875. The site sets a buffer's wrap
    # on its textures as each input is loaded (SetSamplerWrap in NewTexture): Image, then the
    # buffers (the JSON's order), so Buffer B's setting holds for the Image pass too
    d = folder(tmp_path, {
        "buffer_a.glsl": _RAMP,
        "buffer_b.glsl": "void mainImage(out vec4 c, in vec2 f) "
                         "{ c = texture(iChannel0, vec2(1.3, 0.5)); }",
        "image.glsl": "void mainImage(out vec4 c, in vec2 f) { c = vec4(texture(iChannel0, "
                      "vec2(1.3, 0.5)).x, texelFetch(iChannel1, ivec2(0), 0).x, 0.0, 1.0); }",
        "shadertoy.toml": f'[buffer_b]\niChannel0 = {{ pass = "Buffer A", filter = "nearest", '
                          f'wrap = "{buffer_b_wrap}" }}\n'
                          f'[image]\niChannel0 = {{ pass = "Buffer A", filter = "nearest", '
                          f'wrap = "{image_wrap}" }}\n'
                          'iChannel1 = { pass = "Buffer B", filter = "nearest" }\n'})
    a = frame_of(d, 1, (4, 1))[0, 0]
    expect = 0.375 if buffer_b_wrap == "repeat" else 0.875  # u 1.3 -> 0.3 (texel 1) or texel 3
    assert (a[0], a[1]) == (expect, expect)


def test_two_channels_reading_one_buffer_both_get_the_last_channels_filter(tmp_path):
    # Paint_Image sets each buffer channel's filter on the texture itself, channel 0 to 3, so
    # channel 0's "nearest" is overwritten by channel 1's "linear" before the draw: both read
    # linearly, 0.3 between the texels 0.125 and 0.375 (nearest would give 0.375)
    d = folder(tmp_path, {
        "buffer_a.glsl": _RAMP,
        "image.glsl": "void mainImage(out vec4 c, in vec2 f) { c = vec4(texture(iChannel0, "
                      "vec2(0.3, 0.5)).x, texture(iChannel1, vec2(0.3, 0.5)).x, 0.0, 1.0); }",
        "shadertoy.toml": '[image]\n'
                          'iChannel0 = { pass = "Buffer A", filter = "nearest", wrap = "clamp" }\n'
                          'iChannel1 = { pass = "Buffer A", filter = "linear", wrap = "clamp" }\n'})
    a = frame_of(d, 1, (4, 1))[0, 0]
    assert a[0] == pytest.approx(0.3, abs=2e-3) and a[1] == pytest.approx(0.3, abs=2e-3)


@pytest.mark.parametrize("order, wrap_a", [(("Buffer B", "Buffer A"), "repeat"),
                                            (("Buffer A", "Buffer B"), "clamp")])
def test_site_samplers_follow_the_load_order(order, wrap_a):
    # loaded as the JSON lists the passes (Image, then the buffers in draw order), each pass's
    # inputs in channel order: the last input naming Buffer A sets its wrap for all readers
    from shadertoy_cli.manifest import ShaderManifest
    from shadertoy_cli.passes import ChannelInput, InputKind, Pass, PassKind, Sampler
    from shadertoy_cli.render.channels import site_samplers
    from shadertoy_cli.shader import Shader

    def buf(src: str, filt: str, wrap: str) -> ChannelInput:
        return ChannelInput(InputKind.BUFFER, src, Sampler(filter=filt, wrap=wrap))

    tex = ChannelInput(InputKind.TEXTURE, "t.png", Sampler(filter="nearest", wrap="clamp"))
    passes = {
        "Image": Pass("Image", PassKind.IMAGE, "", channels=(
            buf("Buffer A", "nearest", "clamp"), tex, None, None)),
        "Buffer A": Pass("Buffer A", PassKind.BUFFER, "", channels=(
            buf("Buffer B", "linear", "repeat"), buf("Buffer A", "nearest", "repeat"), None,
            None)),
        "Buffer B": Pass("Buffer B", PassKind.BUFFER, "", channels=(
            buf("Buffer A", "mipmap", "repeat"), buf("Buffer A", "linear", "clamp"), None, None)),
    }
    got = site_samplers(Shader(passes=passes, manifest=ShaderManifest(order=order)))
    assert ("Image", 1) not in got  # a file input keeps its own sampler (a texture of its own)
    assert got[("Image", 0)] == Sampler(filter="nearest", wrap=wrap_a)
    assert got[("Buffer B", 0)] == got[("Buffer B", 1)] == Sampler(filter="linear", wrap=wrap_a)
    assert got[("Buffer A", 1)] == Sampler(filter="nearest", wrap=wrap_a)
    assert got[("Buffer A", 0)] == Sampler(filter="linear", wrap="repeat")  # Buffer B's one


# --- the keyboard in Cube A ----------------------------------------------------------------

def test_the_keyboard_reports_resolution_zero_in_cube_a(tmp_path):
    # Cube A's uniforms come from SetUniforms, whose keyboard branch sets no resolution; the
    # Image pass's (Paint_Image) reports 256 x 3 x 1. The keyboard is still bound in Cube A.
    d = folder(tmp_path, {
        "cube_a.glsl": """
            void mainCubemap(out vec4 c, in vec2 f, in vec3 ro, in vec3 rd) {
                vec3 r = iChannelResolution[1];
                c = vec4(r.x + r.z, r.y, texelFetch(iChannel1, ivec2(0), 0).x + 0.5, 1.0);
            }""",
        "image.glsl": """
            void mainImage(out vec4 c, in vec2 f) {
                c = f.x < 1.0 ? texture(iChannel0, vec3(1, 0, 0)) : vec4(iChannelResolution[1], 0);
            }""",
        "shadertoy.toml": '[cube_a]\niChannel1 = { keyboard = true }\n'
                          '[image]\niChannel0 = { pass = "Cube A", filter = "nearest" }\n'
                          'iChannel1 = { keyboard = true }\n'})
    a = frame_of(d, 1, (2, 1), cube_size=8)[0]
    assert tuple(a[0][:3]) == (0.0, 0.0, 0.5) and tuple(a[1][:3]) == (256.0, 3.0, 1.0)


def test_one_file_read_nearest_then_mipmap_has_its_mipmaps(tmp_path):
    # the site makes a texture per input, each with its own mipmaps; sharing one texture here,
    # a mipmap reader after a nearest one read an incomplete texture: (0, 0, 0, 1)
    from PIL import Image

    d = tmp_path / "shader"
    d.mkdir()
    Image.fromarray(np.full((4, 4, 4), 200, np.uint8)).save(d / "t.png")
    folder(tmp_path, {
        "image.glsl": "void mainImage(out vec4 c, in vec2 f) { c = vec4(texture(iChannel0, "
                      "vec2(0.5)).r, textureLod(iChannel1, vec2(0.5), 1.0).r, 0, 1); }",
        "shadertoy.toml": '[image]\niChannel0 = { texture = "t.png", filter = "nearest" }\n'
                          'iChannel1 = { texture = "t.png", filter = "mipmap" }\n'})
    a = render_frame(load_shader(d), (1, 1), float_output=True)[0, 0]
    assert round(a[0] * 255) == 200 and round(a[1] * 255) == 200
