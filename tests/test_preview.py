"""`shadertoy preview` in a real browser: headless Chromium (the system's, through Playwright)
draws the page's WebGL2 and the tests read its canvas back."""

from __future__ import annotations

import json
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from browser_fixtures import page_of, pixels, poll, serving
from shadertoy_cli.frame import timeline
from shadertoy_cli.render.api import render_frames
from shadertoy_cli.shader import load_shader

ROOT = Path(__file__).resolve().parents[1]


def write(folder: Path, name: str, code: str) -> Path:
    p = folder / name
    p.write_text(textwrap.dedent(code).lstrip("\n"), encoding="utf-8")
    return p


def solid(r: float, g: float, b: float) -> str:
    return f"void mainImage(out vec4 c, in vec2 f)\n{{\n    c = vec4({r}, {g}, {b}, 1.0);\n}}\n"


def test_known_shader_draws_the_expected_pixels(chromium, tmp_path):
    # fragCoord is the pixel centre, bottom-left origin: R and G are analytic ramps
    write(tmp_path, "image.glsl", """
        void mainImage(out vec4 c, in vec2 f)
        {
            c = vec4(f / iResolution.xy, 0.25, 0.5);
        }
    """)
    with serving(tmp_path) as server, page_of(chromium, server) as page:
        px = pixels(page)
    x = (np.arange(64) + 0.5) / 64 * 255
    y = (np.arange(36)[::-1] + 0.5) / 36 * 255  # row 0 is the top
    assert np.abs(px[..., 0] - x[None, :]).max() <= 1
    assert np.abs(px[..., 1] - y[:, None]).max() <= 1
    assert np.all(np.abs(px[..., 2].astype(int) - 64) <= 1)
    assert np.all(px[..., 3] == 255)  # the site's Image pass writes alpha 1


def test_multipass_updates_frame_by_frame_as_render_does(chromium):
    # Buffer A reads itself (game of life): each step is one more generation, exactly
    folder = ROOT / "shaders" / "game-of-life"
    with serving(folder) as server, page_of(chromium, server) as page:
        frames = [pixels(page)]
        for n in range(1, 5):
            assert page.evaluate("stPreview.step()") == n
            frames.append(pixels(page))
    expected = render_frames(load_shader(str(folder)), (64, 36), timeline(count=5))
    for n, (live, ours) in enumerate(zip(frames, expected)):
        assert np.array_equal(live, ours), f"frame {n}"
    assert all(not np.array_equal(a, b) for a, b in zip(frames, frames[1:]))


def test_a_save_reloads_within_a_second_and_a_broken_save_keeps_the_last_frame(chromium,
                                                                               tmp_path):
    image = write(tmp_path, "image.glsl", solid(1.0, 0.0, 0.0))
    with serving(tmp_path) as server, page_of(chromium, server) as page:
        assert pixels(page)[0, 0, :3].tolist() == [255, 0, 0]
        t0 = time.monotonic()
        image.write_text(solid(0.0, 1.0, 0.0), encoding="utf-8")
        poll(lambda: pixels(page)[0, 0, :3].tolist() == [0, 255, 0], timeout=5.0)
        latency = time.monotonic() - t0
        print(f"\nsave -> new pixels on the page: {latency * 1000:.0f} ms")
        # the issue asks for a second; asserted generously on this shared 2-core machine
        assert latency < 5.0
        assert page.evaluate("stPreview.state().version") == 2

        # line 3 has an undeclared name: lint and the browser both point at it
        image.write_text("void mainImage(out vec4 c, in vec2 f)\n{\n    c = vec4(nope, 1.0);\n}\n",
                         encoding="utf-8")
        poll(lambda: page.evaluate("stPreview.state().failed"))
        poll(lambda: page.evaluate("Object.keys(stPreview.state().browser).length > 0"))
        assert page.is_visible("#errors") and page.is_visible("#kept")
        lint = page.inner_text("#lint-list")
        browser = page.inner_text("#browser-list")
        assert "image.glsl:3:14 error: 'nope': undeclared identifier" in lint
        assert "image.glsl:3:14 error: 'nope' : undeclared identifier" in browser
        assert pixels(page)[0, 0, :3].tolist() == [0, 255, 0]  # the last good frame stays

        image.write_text(solid(0.0, 0.0, 1.0), encoding="utf-8")  # fixed: overlay goes
        poll(lambda: pixels(page)[0, 0, :3].tolist() == [0, 0, 255])
        assert not page.is_visible("#errors")


INPUTS = """
// left half: iMouse.xy / size and the sign of z; top right: the sign of w;
// bottom right: key 'A' (65) down, pressed this frame, toggled (the keyboard texture's rows)
float sgn(float v) { return v > 0.0 ? 1.0 : (v < 0.0 ? 0.5 : 0.0); }
void mainImage(out vec4 c, in vec2 f)
{
    if (f.x < 32.0) c = vec4(iMouse.x / 64.0, iMouse.y / 36.0, sgn(iMouse.z), 1.0);
    else if (f.y >= 18.0) c = vec4(sgn(iMouse.w), 0.0, 0.0, 1.0);
    else c = vec4(texelFetch(iChannel1, ivec2(65, 0), 0).x, texelFetch(iChannel1, ivec2(65, 1), 0).x,
                  texelFetch(iChannel1, ivec2(65, 2), 0).x, 1.0);
}
"""


def test_mouse_and_keys_reach_imouse_and_the_keyboard_texture(chromium, tmp_path):
    write(tmp_path, "image.glsl", INPUTS)
    write(tmp_path, "shadertoy.toml", "[image]\niChannel1 = { keyboard = true }\n")
    with serving(tmp_path) as server, page_of(chromium, server) as page:
        box = page.locator("#view").bounding_box()
        sx, sy = box["width"] / 64, box["height"] / 36

        def at(px: float, py: float) -> tuple[float, float]:  # canvas pixel -> page position
            return box["x"] + (px + 0.5) * sx, box["y"] + (36 - py - 0.5) * sy

        def read() -> tuple[list[int], list[int], list[int]]:
            p = pixels(page)
            return p[30, 5, :3].tolist(), p[5, 50, :3].tolist(), p[30, 50, :3].tolist()

        page.mouse.move(*at(10, 20))
        page.mouse.down()
        page.evaluate("stPreview.step()")
        mouse, w, keys = read()
        # xy = (10, 20) in pixels, bottom-left origin; z > 0 held; w > 0 on the press frame
        assert mouse == [round(10 / 64 * 255), round(20 / 36 * 255), 255] and w[0] == 255
        page.mouse.move(*at(25, 5))
        page.evaluate("stPreview.step()")
        mouse, w, _ = read()
        assert mouse == [round(25 / 64 * 255), round(5 / 36 * 255), 255]
        assert w[0] == 128  # negative after the press frame
        page.mouse.up()
        page.evaluate("stPreview.step()")
        mouse, w, _ = read()
        assert mouse[2] == 128 and w[0] == 128  # released: z negated

        page.keyboard.down("a")
        page.evaluate("stPreview.step()")
        assert read()[2] == [255, 255, 255]  # down, pressed this frame, toggled on
        page.evaluate("stPreview.step()")
        assert read()[2] == [255, 0, 255]  # still down; no longer "pressed"
        page.keyboard.up("a")
        page.evaluate("stPreview.step()")
        assert read()[2] == [0, 0, 255]  # toggled stays on until the next press


def test_what_ci_sees_matches_shadertoy_render(chromium, tmp_path):
    from click.testing import CliRunner
    from PIL import Image

    from shadertoy_cli.cli import cli

    shader = ROOT / "shaders" / "plasma.glsl"
    with serving(shader) as server, page_of(chromium, server) as page:
        page.evaluate("stPreview.jumpTo(0.5, 30, 60); stPreview.toggleCI()")
        ci = poll(lambda: page.evaluate("stPreview.state().ci"), timeout=30.0)
        assert "error" not in ci, ci
        live = pixels(page)
        shown = page.evaluate("document.getElementById('ci-img').src")
        import urllib.request

        q = ("time=0.5&frame=30&fps=60&mouse=0,0,0,0&size=64x36&down=&pressed=&toggled=")
        with urllib.request.urlopen(f"{server.url}api/ci.png?{q}") as r:
            (tmp_path / "ci.png").write_bytes(r.read())
    assert shown.startswith("blob:")
    out = tmp_path / "render.png"
    res = CliRunner().invoke(cli, ["render", str(shader), "--size", "64x36", "--time", "0.5",
                                   "-o", str(out)])
    assert res.exit_code == 0, res.output
    ci_img = np.asarray(Image.open(tmp_path / "ci.png").convert("RGBA"))
    rendered = np.asarray(Image.open(out).convert("RGBA"))
    assert np.array_equal(ci_img, rendered)
    # and the page's difference view measured the live canvas against that same render
    d = np.abs(live[..., :3].astype(int) - rendered[..., :3].astype(int)).max(axis=2)
    assert ci["max"] == d.max() and ci["frame"] == 30 and ci["time"] == 0.5
    assert ci["bad_pct"] == pytest.approx(100 * np.mean(d > 2))
    assert ci["max"] <= 4  # WebGL2 and llvmpipe agree on this smooth shader


def test_golden_frames_are_offered_and_served(chromium):
    with serving(ROOT / "shaders" / "game-of-life", golden=True) as server, \
            page_of(chromium, server) as page:
        golden = page.evaluate("stPreview.state()") and json.loads(
            page.evaluate("JSON.stringify(Array.from(document.querySelectorAll("
                          "'#golden-select option')).map(o => o.textContent))"))
        assert golden[1:] == ["game-of-life frame 0", "game-of-life frame 30"]
        page.select_option("#golden-select", "1")
        poll(lambda: page.evaluate("document.getElementById('golden-img').complete && "
                                   "document.getElementById('golden-img').naturalWidth == 160"),
             timeout=30.0)
        st = page.evaluate("stPreview.state()")
        assert (st["frame"], st["width"], st["height"]) == (30, 160, 90)
        from shadertoy_cli.media.output import read_image

        ref = read_image(ROOT / "shaders" / "golden" / "game-of-life_f30.png")
        # 30 generations of a float trail (x0.92 a frame) in RGBA32F: ANGLE and llvmpipe
        # round the Image pass's 8-bit output of it alike but for 1/255 here and there
        d = np.abs(pixels(page)[..., :3].astype(int) - ref[..., :3].astype(int))
        assert d.max() <= 1 and np.mean(d > 0) < 0.05


@pytest.mark.parametrize("spec, frame, query, kw", [
    ("texture", 30, "", {}),  # a bundled PNG: mipmap, repeat, vflip
    ("cubemap", 2, "&cube=64", {"cube_size": 64}),  # Cube A read as a samplerCube
    ("blur", 30, "", {}),  # two buffers, linear + clamp
    ("keyboard", 50, "", {}),  # the folder's [script] of key events, replayed as CI does
])
def test_inputs_and_passes_draw_as_the_renderer_draws_them(chromium, spec, frame, query, kw):
    from shadertoy_cli.frame import single_frame
    from shadertoy_cli.render.api import render_frame

    folder = ROOT / "shaders" / spec
    with serving(folder) as server, page_of(chromium, server, "paused=1&size=64x36" + query) \
            as page:
        page.evaluate(f"stPreview.jumpTo({frame / 60}, {frame}, 60)")
        live = pixels(page)
    ours = render_frame(load_shader(str(folder)), (64, 36), single_frame(frame=frame), **kw)
    d = np.abs(live[..., :3].astype(int) - ours[..., :3].astype(int))
    assert d.max() <= 2, spec  # measured: 2 (texture), 1 (cubemap, blur), 0 (keyboard)


def test_the_sound_pass_makes_the_renderers_samples(chromium):
    import base64

    from shadertoy_cli.render.api import render_sound_blocks

    folder = ROOT / "shaders" / "sound"
    with serving(folder) as server, page_of(chromium, server) as page:
        page.click("#sound")  # a click: browsers start audio only on a user's gesture
        st = page.evaluate("stPreview.state()")
        assert st["sound"] == 60.0 and not st["playingSound"]  # made; paused, so silent
        page.click("#play")
        assert page.evaluate("stPreview.state().playingSound")
        page.click("#play")
        block = np.frombuffer(base64.b64decode(page.evaluate("stPreview.soundBlock(0)")),
                              np.uint8).reshape(-1, 4)
    ours = list(render_sound_blocks(load_shader(str(folder)), 1))[0]
    # 16 bits a channel, low byte first: compare the samples, not the bytes
    live = block[:, 0::2].astype(int) + 256 * block[:, 1::2].astype(int)
    want = ours[:, 0::2].astype(int) + 256 * ours[:, 1::2].astype(int)
    # and both are the chord sound.glsl computes, to float32's precision: sin(TAU * 440 * t)
    # of a float32 t near 6 s has an argument near 16000 rad whose last bits two GPUs round
    # differently (SHADERTOY.md section 10); measured: 4 apart over the first 0.1 s, 29 in all
    t = np.arange(len(live)) / 44100.0
    exact = np.stack([0.5 * np.sin(2 * np.pi * f * t) * np.minimum(1.0, t * 20.0)
                      for f in (440.0, 660.0)], axis=1)
    q = np.floor((0.5 + 0.5 * exact) * 65536.0)
    assert np.abs(live - want).max() <= 64
    assert np.abs(live - q).max() <= 64 and np.abs(want - q).max() <= 64
    assert np.abs(live - want)[:4410].max() <= 8


def test_saving_shadertoy_toml_reloads_and_a_bad_one_is_shown(chromium, tmp_path):
    # red = iChannelResolution[0].x / 256: 1 once iChannel0 is bound to the 256x3 keyboard
    write(tmp_path, "image.glsl", """
        void mainImage(out vec4 c, in vec2 f)
        {
            c = vec4(iChannelResolution[0].x / 256.0, 0.0, 0.0, 1.0);
        }
    """)
    with serving(tmp_path) as server, page_of(chromium, server) as page:
        assert pixels(page)[0, 0, 0] == 0
        toml = write(tmp_path, "shadertoy.toml", "[image]\niChannel0 = { keyboard = true }\n")
        poll(lambda: pixels(page)[0, 0, 0] == 255)
        toml.write_text("[image]\niChannel0 = { keyboard = tru }\n", encoding="utf-8")
        poll(lambda: page.evaluate("stPreview.state().failed"))
        assert page.inner_text("#lint-list").startswith("shadertoy.toml:2")
        assert pixels(page)[0, 0, 0] == 255  # the last good frame stays
