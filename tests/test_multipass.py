"""Multipass semantics as the site runs them (SHADERTOY.md sections 3-4), on real GL."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest

from shadertoy_cli import errors
from shadertoy_cli.frame import FrameInputs, single_frame, timeline
from shadertoy_cli.media.textures import write_volume
from shadertoy_cli.render.job import RenderJob, resolve
from shadertoy_cli.render.runner import run_render
from shadertoy_cli.manifest import KeyEvent, MouseEvent
from shadertoy_cli.media.output import read_image, write_still
from shadertoy_cli.render.api import iter_frames, render_frame
from shadertoy_cli.render.plan import keyboard_at, mouse_at, with_history
from shadertoy_cli.shader import load_shader

SIZE = (8, 4)


def folder(tmp_path: Path, files: dict[str, str]) -> Path:
    d = tmp_path / "shader"
    d.mkdir(exist_ok=True)
    for name, text in files.items():
        (d / name).write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
    return d


def last_frame(d: Path, frame: int, size=SIZE, **kw) -> np.ndarray:
    """Frame ``frame`` with the buffers' history simulated from frame 0 (float output)."""
    frames, emit = with_history([single_frame(frame=frame, fps=60)])
    out = list(iter_frames(load_shader(d), size, frames, emit=emit, float_output=True, **kw))
    return out[-1]


COUNTER = {
    "buffer_a.glsl": """
        void mainImage(out vec4 c, in vec2 f) {
            // +1 per frame on top of what this buffer held last frame, alpha included
            c = texelFetch(iChannel0, ivec2(f), 0) + vec4(1.0, 0.0, 0.0, 0.5);
        }
    """,
    "image.glsl": """
        void mainImage(out vec4 c, in vec2 f) {
            vec4 a = texelFetch(iChannel0, ivec2(f), 0);
            c = vec4(a.x, a.w, 0.0, 0.25);
        }
    """,
    "shadertoy.toml": """
        [buffer_a]
        iChannel0 = { pass = "Buffer A", filter = "nearest" }
        [image]
        iChannel0 = { pass = "Buffer A", filter = "nearest" }
    """,
}


def test_buffers_start_cleared_and_feed_back(tmp_path):
    d = folder(tmp_path, COUNTER)
    assert tuple(last_frame(d, 0)[0, 0, :2]) == (1.0, 0.5)  # frame 0 read zeros
    a = last_frame(d, 9)
    assert tuple(a[0, 0, :2]) == (10.0, 5.0)  # ten frames of feedback, buffer alpha kept
    assert np.all(a[..., 3] == 1.0)  # while the Image pass's alpha is forced to 1


def test_read_order_earlier_buffer_this_frame_later_buffer_last_frame(tmp_path):
    d = folder(tmp_path, {
        "buffer_a.glsl": """
            void mainImage(out vec4 c, in vec2 f) {
                // B is drawn after A: A sees B's previous frame
                c = vec4(float(iFrame), texelFetch(iChannel0, ivec2(0), 0).x, 0.0, 1.0);
            }""",
        "buffer_b.glsl": """
            void mainImage(out vec4 c, in vec2 f) {
                // A was drawn earlier this frame: B sees A's current frame
                c = vec4(texelFetch(iChannel0, ivec2(0), 0).x + 100.0, 0.0, 0.0, 1.0);
            }""",
        "image.glsl": """
            void mainImage(out vec4 c, in vec2 f) {
                c = vec4(texelFetch(iChannel0, ivec2(0), 0).xy,
                         texelFetch(iChannel1, ivec2(0), 0).x, 1.0);
            }""",
        "shadertoy.toml": """
            [buffer_a]
            iChannel0 = { pass = "Buffer B", filter = "nearest" }
            [buffer_b]
            iChannel0 = { pass = "Buffer A", filter = "nearest" }
            [image]
            iChannel0 = { pass = "Buffer A", filter = "nearest" }
            iChannel1 = { pass = "Buffer B", filter = "nearest" }
        """,
    })
    a = last_frame(d, 7)
    # A = frame 7 and B's value from frame 6 (106); B = A's frame 7 + 100
    assert tuple(a[0, 0, :3]) == (7.0, 106.0, 107.0)
    assert tuple(last_frame(d, 0)[0, 0, :3]) == (0.0, 0.0, 100.0)  # B cleared on frame 0


def test_a_gif_is_one_simulation_matching_the_stills(tmp_path):
    d = folder(tmp_path, COUNTER)
    frames = timeline(start=0.0, count=5, fps=10)
    seq = [a[0, 0, 0] for a in iter_frames(load_shader(d), SIZE, frames, float_output=True)]
    assert seq == [1.0, 2.0, 3.0, 4.0, 5.0]
    # a render job starting later simulates the frames before it
    r = resolve(RenderJob(shader=str(d), output=str(tmp_path / "x.gif"), start=0.5, frames=3,
                          fps=10))
    assert [(f.frame, e) for f, e in r.run] == [(n, n >= 5) for n in range(8)]


def test_unknown_pass_in_manifest_is_reported(tmp_path):
    d = folder(tmp_path, {"image.glsl": "void mainImage(out vec4 c, in vec2 f) { c = vec4(1); }",
                          "shadertoy.toml": "[image]\niChannel0 = { pass = \"Buffer C\" }\n"})
    with pytest.raises(errors.InputError, match="iChannel0 reads Buffer C, but the shader has "
                                                  "no such pass"):
        render_frame(load_shader(d), SIZE)


# --- textures and sampler settings -------------------------------------------------------------

def texture_folder(tmp_path: Path, sampler: str, body: str) -> Path:
    img = np.zeros((2, 2, 4), np.uint8)
    img[..., 3] = 255
    img[0, 0, 0] = 255  # top-left texel of the file: red
    img[1, 1, 1] = 255  # bottom-right: green
    img[0, 1, 2] = 128  # top-right: blue 128
    (tmp_path / "shader").mkdir(exist_ok=True)
    write_still(tmp_path / "shader" / "t.png", img)
    return folder(tmp_path, {
        "image.glsl": f"void mainImage(out vec4 c, in vec2 f) {{ {body} }}",
        "shadertoy.toml": f'[image]\niChannel0 = {{ texture = "t.png", {sampler} }}\n'})


def sample(tmp_path, sampler: str, body: str) -> np.ndarray:
    d = texture_folder(tmp_path, sampler, body)
    return render_frame(load_shader(d), (1, 1), float_output=True)[0, 0]


def test_vflip_puts_the_files_top_row_at_v_one(tmp_path):
    # the file's top-left texel is red: with the flip it is at v = 0.75, without it at v = 0.25
    body = "c = vec4(texture(iChannel0, vec2(0.25, 0.75)).x, texture(iChannel0, vec2(0.25, 0.25)).x, 0, 1);"
    assert tuple(sample(tmp_path, 'filter = "nearest", vflip = true', body)[:2]) == (1.0, 0.0)
    assert tuple(sample(tmp_path, 'filter = "nearest", vflip = false', body)[:2]) == (0.0, 1.0)


def test_filter_nearest_versus_linear(tmp_path):
    body = "c = texture(iChannel0, vec2(0.5, 0.75));"  # half-way between the two top texels
    near = sample(tmp_path, 'filter = "nearest", wrap = "clamp"', body)
    lin = sample(tmp_path, 'filter = "linear", wrap = "clamp"', body)
    assert near[0] in (0.0, 1.0) and lin[0] == pytest.approx(0.5, abs=1 / 255)


def test_wrap_repeat_versus_clamp(tmp_path):
    body = "c = texture(iChannel0, vec2(1.25, 0.75));"
    assert sample(tmp_path, 'filter = "nearest", wrap = "repeat"', body)[0] == 1.0  # wraps left
    assert sample(tmp_path, 'filter = "nearest", wrap = "clamp"', body)[0] == 0.0


def test_channel_resolution_and_struct_filled_in(tmp_path):
    a = sample(tmp_path, 'filter = "nearest"',
               "c = vec4(iChannelResolution[0].xy, iCh0.size.x + float(iCh0.loaded) * 10.0, 1);")
    assert tuple(a[:3]) == (2.0, 2.0, 12.0)


def test_mipmap_filter_averages_when_minified(tmp_path):
    d = tmp_path / "shader"
    d.mkdir()
    img = np.zeros((64, 64, 4), np.uint8)
    img[::2, :, :3] = 255  # alternating white and black rows
    img[..., 3] = 255
    write_still(d / "t.png", img)
    for f, expect in (("mipmap", 0.5), ("nearest", None)):
        folder(tmp_path, {"image.glsl": "void mainImage(out vec4 c, in vec2 f) "
                                        "{ c = texture(iChannel0, f / iResolution.xy); }",
                          "shadertoy.toml": f'[image]\niChannel0 = {{ texture = "t.png", '
                                            f'filter = "{f}" }}\n'})
        a = render_frame(load_shader(d), (2, 2), float_output=True)
        if expect is None:
            assert set(np.unique(a[..., 0])) <= {0.0, 1.0}
        else:
            assert np.allclose(a[..., 0], expect, atol=0.02)


# --- cubemaps and volumes -------------------------------------------------------------------

def test_cube_a_is_sampled_in_the_direction_it_was_drawn(tmp_path):
    d = folder(tmp_path, {
        "cube_a.glsl": """
            void mainCubemap(out vec4 c, in vec2 f, in vec3 ro, in vec3 rd) {
                c = vec4(normalize(rd) * 0.5 + 0.5, 1.0);
            }""",
        "image.glsl": """
            uniform int unused_;
            void mainImage(out vec4 c, in vec2 f) {
                vec3 dirs[4] = vec3[4](vec3(1, 0.2, 0.1), vec3(-0.3, 1, 0.5),
                                       vec3(0.1, -0.4, -1), vec3(-1, -0.5, 0.8));
                c = texture(iChannel0, normalize(dirs[int(f.x)]));
            }""",
        "shadertoy.toml": '[image]\niChannel0 = { pass = "Cube A", filter = "linear" }\n'})
    (d / "image.glsl").write_text((d / "image.glsl").read_text().replace(
        "uniform int unused_;\n", ""))
    frames, emit = with_history([FrameInputs()])
    a = list(iter_frames(load_shader(d), (4, 1), frames, emit=emit, float_output=True,
                         cube_size=32))[-1]
    for i, v in enumerate([(1, 0.2, 0.1), (-0.3, 1, 0.5), (0.1, -0.4, -1), (-1, -0.5, 0.8)]):
        v = np.array(v) / np.linalg.norm(v)
        assert np.allclose(a[0, i, :3], v * 0.5 + 0.5, atol=0.03), (i, a[0, i, :3])


def test_cubemap_input_from_six_files_in_the_sites_order(tmp_path):
    d = tmp_path / "shader"
    (d / "sky").mkdir(parents=True)
    colours = [(255, 0, 0), (0, 255, 0), (0, 0, 255), (255, 255, 0), (0, 255, 255),
               (255, 0, 255)]
    for i, col in enumerate(colours):  # +X -X +Y -Y +Z -Z as the site names them
        face = np.zeros((4, 4, 4), np.uint8)
        face[..., :3] = col
        face[..., 3] = 255
        write_still(d / "sky" / (f"abc_{i}.png" if i else "abc.png"), face)
    folder(tmp_path, {
        "image.glsl": """
            void mainImage(out vec4 c, in vec2 f) {
                vec3 dirs[6] = vec3[6](vec3(1,0,0), vec3(-1,0,0), vec3(0,1,0), vec3(0,-1,0),
                                       vec3(0,0,1), vec3(0,0,-1));
                c = texture(iChannel0, dirs[int(f.x)]);
            }""",
        "shadertoy.toml": '[image]\niChannel0 = { cubemap = "sky", filter = "linear" }\n'})
    a = render_frame(load_shader(d), (6, 1))
    assert [tuple(a[0, i, :3]) for i in range(6)] == colours


def test_volume_in_the_sites_binary_format(tmp_path):
    d = tmp_path / "shader"
    d.mkdir()
    vox = np.zeros((4, 4, 4, 1), np.uint8)
    vox[2, 1, 3, 0] = 200  # z=2, y=1, x=3
    write_volume(d / "v.bin", vox)
    folder(tmp_path, {
        "image.glsl": "void mainImage(out vec4 c, in vec2 f) "
                      "{ c = vec4(texelFetch(iChannel0, ivec3(3, 1, 2), 0).x, "
                      "iChannelResolution[0]); }",
        "shadertoy.toml": '[image]\niChannel0 = { volume = "v.bin", filter = "nearest" }\n'})
    a = render_frame(load_shader(d), (1, 1), float_output=True)[0, 0]
    # mediump: the site declares `precision mediump sampler3D`
    assert a[0] == pytest.approx(200 / 255, abs=1e-3) and tuple(a[1:3]) == (4.0, 4.0)
    assert "uniform sampler3D iChannel0;" in __import__(
        "shadertoy_cli.source", fromlist=["assemble"]).assemble(load_shader(d).image).source


# --- keyboard, mouse, offline media ---------------------------------------------------------

def test_keyboard_state_rows_down_pressed_toggled():
    ev = [KeyEvent(2, 65, True), KeyEvent(5, 65, False), KeyEvent(7, 65, True)]
    at = {n: keyboard_at(ev, n) for n in (1, 2, 3, 6, 7)}
    assert at[1].down[65] == 0 and at[2].down[65] == 255 and at[2].pressed[65] == 255
    assert at[3].pressed[65] == 0 and at[3].toggled[65] == 255
    assert at[6].down[65] == 0 and at[6].toggled[65] == 255
    assert at[7].toggled[65] == 0 and at[7].pressed[65] == 255


def test_keyboard_texture_drives_a_shader(tmp_path):
    d = folder(tmp_path, {
        "image.glsl": """
            void mainImage(out vec4 c, in vec2 f) {
                c = vec4(texelFetch(iChannel0, ivec2(65, 0), 0).x,
                         texelFetch(iChannel0, ivec2(65, 1), 0).x,
                         texelFetch(iChannel0, ivec2(65, 2), 0).x, 1.0);
            }""",
        "shadertoy.toml": "[image]\niChannel0 = { keyboard = true }\n"
                          "[script]\nkeys = [[2, 65, true], [4, 65, false]]\n"})
    job = resolve(RenderJob(shader=str(d), output=str(tmp_path / "x.gif"), frames=6, fps=10))
    got = [tuple(a[0, 0, :3]) for a in iter_frames(job.shader, (1, 1), job.run)]
    assert got == [(0, 0, 0), (0, 0, 0), (255, 255, 255), (255, 0, 255), (0, 0, 255),
                   (0, 0, 255)]


def test_scripted_mouse_follows_the_sites_signs():
    ev = [MouseEvent(2, 10, 20, True), MouseEvent(3, 15, 25, True), MouseEvent(5, 15, 25, False)]
    assert mouse_at(ev, 1) == (0, 0, 0, 0)
    assert mouse_at(ev, 2) == (10, 20, 10, 20)  # the click frame: w > 0
    assert mouse_at(ev, 3) == (15, 25, 10, -20)  # held: z > 0, w < 0
    assert mouse_at(ev, 6) == (15, 25, -10, -20)  # released: z negated


def test_offline_media_is_named_and_a_still_can_stand_in(tmp_path):
    d = folder(tmp_path, {"image.glsl": "void mainImage(out vec4 c, in vec2 f) "
                                        "{ c = texture(iChannel2, vec2(0.5)); }",
                          "shadertoy.toml": '[image]\niChannel2 = { media = "webcam" }\n'})
    with pytest.raises(errors.InputError) as e:
        render_frame(load_shader(d), (1, 1))
    assert str(e.value).startswith(f"{d / 'image.glsl'}: error: iChannel2 is a webcam input, "
                                   "which cannot exist offline")
    still = tmp_path / "still.png"
    write_still(still, np.full((2, 2, 4), (10, 20, 30, 255), np.uint8))
    a = render_frame(load_shader(d), (1, 1), stand_in=str(still))
    assert tuple(a[0, 0]) == (10, 20, 30, 255)


# --- the examples under shaders/ -----------------------------------------------------------

EXAMPLES = Path(__file__).resolve().parent.parent / "shaders"


def test_game_of_life_follows_conways_rules():
    shader = load_shader(EXAMPLES / "game-of-life")
    frames, emit = with_history([single_frame(frame=12)])
    # read the board of frames 11 and 12 straight from Buffer A
    from shadertoy_cli.render.gl import Renderer

    with Renderer(shader, (48, 32)) as r:
        boards = []
        for f in frames:
            r.draw(f)
            boards.append(r.read_buffer("Buffer A")[..., 0] > 0.5)
    prev, cur = boards[-2], boards[-1]
    n = sum(np.roll(np.roll(prev, dy, 0), dx, 1) for dy in (-1, 0, 1) for dx in (-1, 0, 1)
            if dx or dy)
    expect = (n == 3) | (prev & (n == 2))
    assert np.array_equal(cur, expect) and 0.02 < cur.mean() < 0.5


def test_blur_is_smoother_than_its_source():
    a = render_frame(load_shader(EXAMPLES / "blur"), (192, 108), FrameInputs(time=1.0))
    left, right = a[:, :64, 0].astype(float), a[:, 64:, 0].astype(float)
    grad = lambda x: np.abs(np.diff(x, axis=1)).max()  # noqa: E731
    assert grad(left) > 200 and grad(right) < 120


def test_keyboard_example_moves_the_dot_with_the_script(tmp_path):
    out = tmp_path / "k.png"
    run_render(RenderJob(shader=str(EXAMPLES / "keyboard"), output=str(out), frame=50,
                         size=(160, 90)))
    a = read_image(out).astype(int)
    ys, xs = np.nonzero((a[..., 0] > 200) & (a[..., 1] > 150))
    # 20 frames right then 20 up at 120 px/s and 60 fps: 40 px each way from the centre
    assert abs(xs.mean() - (80 + 40)) < 2 and abs(ys.mean() - (45 - 40)) < 3
    assert a[0, 0, 0] > a[0, 0, 2]  # space toggled: the warm background


def test_render_frames_simulates_history_by_itself_in_any_order(tmp_path):
    from shadertoy_cli.render.api import render_frames

    d = folder(tmp_path, COUNTER)
    got = render_frames(load_shader(d), SIZE, [single_frame(frame=5), single_frame(frame=2),
                                               single_frame(frame=5)], float_output=True)
    assert [a[0, 0, 0] for a in got] == [6.0, 3.0, 6.0]


def test_render_frame_applies_the_manifests_key_script():
    a = render_frame(load_shader(EXAMPLES / "keyboard"), (160, 90), single_frame(frame=50))
    assert a[0, 0, 0] > a[0, 0, 2]  # the space bar was toggled by the script at frame 30


def _script_from_scratch(mouse, keys, frame):
    """The script read from its first event up to ``frame``: the oracle for the player."""
    x = y = cx = cy = 0.0
    held, press = False, -1
    for ev in mouse:
        if ev.frame > frame:
            break
        if ev.down:
            if not held:
                cx, cy, press = ev.x, ev.y, ev.frame
            x, y, held = ev.x, ev.y, True
        else:
            held = False
    m = (0.0, 0.0, 0.0, 0.0) if press < 0 else (
        x, y, cx if held else -abs(cx), cy if held and press == frame else -abs(cy))
    rows = [bytearray(256) for _ in range(3)]  # down, pressed, toggled
    for ev in keys:
        if ev.frame > frame:
            break
        if ev.down and not rows[0][ev.keycode]:
            rows[2][ev.keycode] ^= 255
            if ev.frame == frame:
                rows[1][ev.keycode] = 255
        rows[0][ev.keycode] = 255 if ev.down else 0
    return m, b"".join(map(bytes, rows))


def test_a_script_played_forward_is_the_script_read_from_the_start_on_each_frame():
    import random

    from shadertoy_cli.render.plan import Script, ScriptPlayer

    rng = random.Random(12)
    mouse = sorted((MouseEvent(rng.randrange(60), rng.uniform(0, 99), rng.uniform(0, 99),
                               rng.random() < 0.6) for _ in range(25)), key=lambda e: e.frame)
    keys = sorted((KeyEvent(rng.randrange(60), rng.choice([32, 37, 65]), rng.random() < 0.5)
                   for _ in range(40)), key=lambda e: e.frame)
    player = ScriptPlayer(Script(tuple(mouse), tuple(keys)))
    # forward, frame by frame and in jumps, the same frame twice, and back
    for n in list(range(0, 65)) + [64, 30, 30, 31, 5, 70, 12, 59, 60]:
        assert player.at(n) == _script_from_scratch(mouse, keys, n), n
    assert (mouse_at(mouse, 40), keyboard_at(keys, 40).texture()) == _script_from_scratch(
        mouse, keys, 40)
