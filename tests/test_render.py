"""Renders of analytic shaders whose pixels are known exactly (real GL, on llvmpipe in CI)."""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import numpy as np
import pytest

from conftest import image
from shadertoy_cli import errors
from shadertoy_cli.frame import FrameInputs, single_frame, timeline
from shadertoy_cli.render.api import iter_frames, render_frame, render_frames
from shadertoy_cli.shader import Shader

W, H = 8, 6


def values(body: str, inputs: FrameInputs = FrameInputs(), size=(W, H)) -> np.ndarray:
    """Float render (exact values) of a shader whose mainImage body is ``body``."""
    return render_frame(image(body), size, inputs, float_output=True)


def test_fragcoord_is_pixel_centres_bottom_left_origin_row0_is_top():
    a = values("c = vec4(f, 0.0, 1.0);")
    assert a.shape == (H, W, 4)
    assert tuple(a[H - 1, 0, :2]) == (0.5, 0.5)  # last row = bottom of the image
    assert tuple(a[0, W - 1, :2]) == (W - 0.5, H - 0.5)
    xs, ys = np.meshgrid(np.arange(W) + 0.5, (np.arange(H) + 0.5)[::-1])
    assert np.array_equal(a[..., 0], xs) and np.array_equal(a[..., 1], ys)


def test_resolution_time_frame():
    a = values("c = vec4(iResolution.x * 1000.0 + iResolution.y, iTime, float(iFrame), "
               "1.0) + vec4(0.0, 0.0, 0.0, iResolution.z);",
               single_frame(time=2.5, fps=30))
    assert tuple(a[0, 0, :3]) == (W * 1000.0 + H, 2.5, 75.0)  # iFrame = round(T*fps)


def test_frame_implies_time_and_delta_and_rate():
    a = values("c = vec4(iTime, iTimeDelta, iFrameRate, 0.0);", single_frame(frame=48, fps=24))
    assert a[0, 0, 0] == 2.0
    assert a[0, 0, 1] == np.float32(1 / 24) and a[0, 0, 2] == 24.0


def test_mouse_passed_with_the_sites_signs():
    a = values("c = iMouse.xyzw; c = vec4(c.x + c.y * 1000.0, c.z, c.w, 1.0);",
               FrameInputs(mouse=(3.0, 4.0, 5.0, -6.0)))
    assert tuple(a[0, 0, :3]) == (4003.0, 5.0, -6.0)


def test_date_and_sample_rate():
    when = dt.datetime(2024, 3, 9, 1, 2, 3)
    a = values("c = vec4(iDate.x * 100.0 + iDate.y, iDate.z, iDate.w, 0.0) + "
               "vec4(0.0, 0.0, 0.0, iSampleRate);", FrameInputs(time=1.5, date=when))
    # month is 0-based; the date advances with iTime like the site's clock
    assert tuple(a[0, 0, :3]) == (202402.0, 9.0, 3723.0 + 1.5)
    a = values("c = vec4(iSampleRate);")
    assert a[0, 0, 0] == 44100.0


def test_image_alpha_is_forced_to_one():
    a = values("c = vec4(0.25, 0.5, 0.75, 0.0);")
    assert np.all(a[..., 3] == 1.0) and a[0, 0, 0] == 0.25
    b = render_frame(image("c = vec4(0.25, 0.5, 0.75, 0.0);"), (W, H))
    assert tuple(b[0, 0]) == (64, 128, 191, 255)  # GL's round(v*255)


def test_float_output_keeps_values_beyond_one():
    a = values("c = vec4(4.5, -2.0, 1e5, 1.0);")
    assert tuple(a[0, 0, :3]) == (4.5, -2.0, 1e5)


def test_st_assert_paints_the_sites_colours():
    a = render_frame(image("c = vec4(0.2); st_assert(f.x > 4.0, 1);"), (W, H))
    assert tuple(a[0, 0]) == (0, 255, 0, 255) and tuple(a[0, W - 1]) == (51, 51, 51, 255)


def test_uninitialised_locals_read_as_zero_as_in_webgl():
    # a size-coder's idiom: relies on d, and on the out parameter, starting at zero
    body = "vec4 d; d.yw++; c.x += 0.5; c.yw += d.yw;"
    a = render_frame(image(body), (W, H))
    assert np.all(a == (128, 255, 0, 255))
    # without the rewrite llvmpipe reads garbage: this shows the rewrite is what fixes it
    raw = render_frame(image(body), (W, H), zero_init=False)
    assert not np.all(raw == (128, 255, 0, 255))


def test_frames_of_a_timeline():
    frames = timeline(start=1.0, count=3, fps=10)
    assert [(f.time, f.frame) for f in frames] == [(1.0, 10), (1.1, 11), (1.2, 12)]
    arrs = render_frames(image("c = vec4(float(iFrame) / 255.0);"), (2, 2), frames)
    assert [int(a[0, 0, 0]) for a in arrs] == [10, 11, 12]


def test_same_inputs_same_pixels():
    s = image("vec2 uv = f / iResolution.xy; c = vec4(sin(uv * 10.0 + iTime), uv.x * uv.y, 1.0);")
    a = render_frame(s, (32, 16), FrameInputs(time=1.3))
    b = render_frame(s, (32, 16), FrameInputs(time=1.3))
    assert np.array_equal(a, b)


def test_compile_error_maps_to_user_line_and_column():
    code = ("void mainImage(out vec4 c, in vec2 f)\n{\n    float k = 1.0;\n"
            "    vec3 p; c = vec4(p, k) + undefinedThing;\n}\n")
    with pytest.raises(errors.CompileError) as e:
        render_frame(Shader.from_code(code, "user.glsl"), (W, H))
    d = e.value.diagnostics[0]
    # the real column, although the zero-init rewrite inserted text earlier on that line
    assert (d.path, d.line, d.column, d.severity) == ("user.glsl", 4, 30, "error")
    assert d.message == "`undefinedThing' undeclared"
    assert d.source_line == "    vec3 p; c = vec4(p, k) + undefinedThing;"
    assert str(e.value).splitlines()[0] == (
        "user.glsl:4:30: error: `undefinedThing' undeclared")


def test_too_slow_shader_is_stopped_by_the_timeout():
    slow = image("float x = f.x; for (int i = 0; i < 60000; i++) "
                 "{ x = fract(sin(x * 1.37) * 3.1 + cos(x)); } c = vec4(x);")
    with pytest.raises(errors.RenderTimeout, match=r"did not finish within 0.5 s"):
        render_frame(slow, (1024, 1024), timeout=0.5)
    # the worker was replaced: the next render works
    assert render_frame(image("c = vec4(1.0);"), (2, 2))[0, 0, 0] == 255


def test_absurd_size_is_a_usage_error():
    with pytest.raises(errors.UsageError):
        next(iter_frames(image("c = vec4(1.0);"), (0, 10), [FrameInputs()]))


CORPUS = Path(__file__).resolve().parent / "lint_corpus" / "good"


@pytest.mark.parametrize("path", sorted(CORPUS.iterdir()), ids=lambda p: p.name)
def test_zero_init_rewrite_keeps_valid_shaders_compiling(path):
    """The rewrite runs on every render: it must never turn valid code into invalid code."""
    from shadertoy_cli.shader import load_shader

    shader = load_shader(path)
    if "Image" in shader.passes:
        a = render_frame(shader, (16, 8))
        assert a.shape == (8, 16, 4) and np.all(a[..., 3] == 255)


def test_falling_off_a_function_returns_zero_as_in_webgl():
    # ANGLE adds `return 0.0;`; without it llvmpipe returns garbage (tools/webgl measured it)
    s = Shader.from_code("float f(float x) { if (x > 0.5) return 1.0; }\n"
                         "void mainImage(out vec4 o, in vec2 u) { o = vec4(f(u.x / iResolution.x)); }\n")
    a = render_frame(s, (8, 2))
    assert [int(v) for v in a[0, :, 0]] == [0, 0, 0, 0, 255, 255, 255, 255]


def test_main_image_with_unnamed_parameters_renders_as_in_webgl():
    # legal GLSL that ANGLE accepts and Mesa refuses without the rewrite: the wrapper's black
    a = render_frame(Shader.from_code("void mainImage(out vec4, in vec2)\n{\n}\n"), (2, 2))
    assert np.all(a == (0, 0, 0, 255))


@pytest.mark.parametrize("expr", ["iChannelTime[0]", "iChannelTime[3]", "iChannelResolution[0].x",
                                  "iChannelResolution[2].y + iChannelTime[1]"])
def test_array_uniforms_work_whatever_elements_the_compiler_keeps(expr):
    assert values(f"c = vec4({expr});")[0, 0, 0] == 0.0  # no channels bound: all zero


def test_the_render_api_reports_the_sites_rules_as_lint_does():
    from shadertoy_cli.checks import rules as checks

    s = Shader.from_code("#version 300 es\nvoid mainImage(out vec4 c, in vec2 f) { c = vec4(1.0); }\n",
                         "v.glsl")
    with pytest.raises(errors.CompileError) as e:
        render_frame(s, (2, 2))
    assert e.value.diagnostics == [d for d in checks.site_checks(s.image) if d.severity == "error"]
    assert e.value.diagnostics[0].code == "ST001"


def test_a_tile_is_that_part_of_the_whole_image_bit_for_bit():
    """fragCoord and iResolution of the whole image, derivatives included (dFdx works in quads)."""
    sh = image("c = vec4(fract(f.x / 7.0), fract(f.y / 5.0), f.x / iResolution.x * dFdx(f.x), 1.0)"
               " + 0.1 * sin(vec4(f.x * f.y * 0.01));")
    whole = render_frame(sh, (40, 30))
    x, y, w, h = 12, 6, 16, 10
    tile = next(iter_frames(sh, (w, h), [FrameInputs()], tile=(x, y, 40, 30)))
    assert np.array_equal(tile, whole[y:y + h, x:x + w])
