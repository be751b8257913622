"""Print-quality stills and frames: --ssaa, --tile and --motion-blur, against references."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from shadertoy_cli.cli import cli
from shadertoy_cli.media.output import read_image
from shadertoy_cli.media.scanlines import BandWriter
from shadertoy_cli.render import motion_blur, supersample, tiles

# Every pixel different and fine detail everywhere, derivatives included (dFdx works in 2x2
# quads: a tile that moved the quads would show, since the derivative of a square differs
# between the pairs (x, x+1) and (x-1, x))
PATTERN = """
void mainImage(out vec4 c, in vec2 f) {
    vec2 q = f - 0.5 * iResolution.xy;
    float ring = fract(length(q) / 3.7);
    float d = abs(dFdx(q.x * q.x) + dFdy(q.y * q.y)) + abs(dFdx(q.x * q.y));
    c = vec4(fract(f.x * 0.37 + f.y * 0.11), ring, fract(d * 0.05), 1.0);
}
"""
#: Buffer A holds its own fragCoord and size; the Image pass shows Buffer A where it stands,
#: plus a count of the frames simulated (Buffer B adds one each frame)
BUFFERS = {
    "buffer_a.glsl": """
        void mainImage(out vec4 c, in vec2 f) {
            c = vec4(f.x / 255.0, f.y / 255.0, iResolution.x / 255.0, 1.0);
        }
    """,
    "buffer_b.glsl": """
        void mainImage(out vec4 c, in vec2 f) { c = texelFetch(iChannel0, ivec2(f), 0) + 0.01; }
    """,
    "image.glsl": """
        void mainImage(out vec4 c, in vec2 f) {
            vec4 a = texelFetch(iChannel0, ivec2(f), 0);
            c = vec4(a.xy, a.z + texelFetch(iChannel1, ivec2(f), 0).x, 1.0);
        }
    """,
    "shadertoy.toml": """
        [buffer_b]
        iChannel0 = { pass = "Buffer B", filter = "nearest" }
        [image]
        iChannel0 = { pass = "Buffer A", filter = "nearest" }
        iChannel1 = { pass = "Buffer B", filter = "nearest" }
    """,
}


def run(*args: str):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def render(tmp_path: Path, shader: str, name: str, *args: str) -> np.ndarray:
    out = tmp_path / name
    r = run("render", shader, "-o", str(out), *args)
    assert r.exit_code == 0, r.output
    return read_image(out)


@pytest.fixture
def pattern(shader_file) -> str:
    return str(shader_file(PATTERN, "pattern.glsl"))


@pytest.fixture
def buffers(tmp_path) -> str:
    d = tmp_path / "buffers"
    d.mkdir()
    for name, text in BUFFERS.items():
        (d / name).write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
    return str(d)


def round_half_up(v: np.ndarray) -> np.ndarray:
    return np.floor(np.clip(v, 0, 255) + 0.5).astype(np.uint8)


# --- supersampling --------------------------------------------------------------------------

def test_ssaa_box_is_the_mean_of_each_n_by_n_block(pattern, tmp_path):
    big = render(tmp_path, pattern, "big.png", "--size", "60x36").astype(np.float64)
    got = render(tmp_path, pattern, "ssaa.png", "--size", "20x12", "--ssaa", "3",
                 "--ssaa-filter", "box")
    want = round_half_up(big.reshape(12, 3, 20, 3, 4).mean(axis=(1, 3)))
    assert np.array_equal(got, want)  # sums of 9 levels are never a tie at .5


def _lanczos3(x: np.ndarray) -> np.ndarray:
    return np.where(np.abs(x) < 3, np.sinc(x) * np.sinc(x / 3), 0.0)


def lanczos3_reference(arr: np.ndarray, n: int) -> np.ndarray:
    """Separable lanczos3 down by ``n``, the filter 6 output pixels wide and normalised,
    edge pixels repeated beyond the image (as OpenImageIO does)."""
    out = arr.astype(np.float64)
    for axis in (0, 1):
        size = out.shape[axis]
        pad = 3 * n
        src = np.take(out, np.clip(np.arange(-pad, size + pad), 0, size - 1), axis=axis)
        centres = (np.arange(-pad, size + pad) + 0.5) / n  # in output pixels
        weights = _lanczos3(centres[None, :] - (np.arange(size // n) + 0.5)[:, None])
        weights /= weights.sum(axis=1, keepdims=True)
        out = np.moveaxis(np.tensordot(weights, np.moveaxis(src, axis, 0), axes=(1, 0)), 0, axis)
    return out


def test_ssaa_default_filter_is_lanczos3_as_a_cpu_reference_computes_it(pattern, tmp_path):
    big = render(tmp_path, pattern, "big.png", "--size", "64x40")
    got = render(tmp_path, pattern, "ssaa.png", "--size", "32x20", "--ssaa", "2")
    want = round_half_up(lanczos3_reference(big, 2))
    assert np.abs(got.astype(int) - want).max() <= 1  # float rounding at most
    assert (got != want).mean() < 0.01


def test_ssaa_draws_buffers_and_iresolution_at_the_large_size(buffers, tmp_path):
    got = render(tmp_path, buffers, "ssaa.png", "--size", "30x20", "--ssaa", "2",
                 "--ssaa-filter", "box", "--frame", "0")
    # Buffer A at 60x40: output pixel i averages large pixels 2i and 2i+1, whose fragCoord.x
    # are 2i+0.5 and 2i+1.5; the blue channel shows iResolution.x (60) plus one frame's 0.01
    x = np.arange(30)
    y = np.arange(20)[::-1]  # rows from the top; fragCoord.y counts from the bottom
    assert np.array_equal(got[..., 0], np.broadcast_to(2 * x + 1, (20, 30)))
    assert np.array_equal(got[..., 1], np.broadcast_to((2 * y + 1)[:, None], (20, 30)))
    assert np.all(got[..., 2] == round_half_up(np.array(60 + 0.01 * 255)))


def test_ssaa_exr_keeps_floats_and_video_frames_match_the_stills(pattern, tmp_path):
    big = render(tmp_path, pattern, "big.exr", "--size", "24x12")
    got = render(tmp_path, pattern, "ssaa.exr", "--size", "12x6", "--ssaa", "2",
                 "--ssaa-filter", "box")
    assert got.dtype == np.float32
    assert np.allclose(got, big.reshape(6, 2, 12, 2, 4).mean(axis=(1, 3)), atol=1e-6)
    import av

    out = tmp_path / "ssaa.mkv"
    assert run("render", pattern, "-o", str(out), "--size", "24x12", "--ssaa", "2",
               "--frames", "2").exit_code == 0
    with av.open(str(out)) as c:
        frames = [f.to_ndarray(format="rgb24") for f in c.decode(video=0)]
    for i, frame in enumerate(frames):
        still = render(tmp_path, pattern, f"{i}.png", "--size", "24x12", "--ssaa", "2",
                       "--frame", str(i), "--fps", "30")
        assert np.array_equal(frame, still[..., :3])


def test_ssaa_margin_and_sizes():
    assert supersample.margin(1) == 0 and supersample.margin(3, "lanczos3") == 9
    assert supersample.margin(2, "box") == 1


# --- tiles ----------------------------------------------------------------------------------

def test_tiled_equals_untiled_bit_for_bit_and_the_seams_are_clean(pattern, tmp_path):
    whole = render(tmp_path, pattern, "whole.png", "--size", "70x50")
    tiled = render(tmp_path, pattern, "tiled.png", "--size", "70x50", "--tile", "16x12")
    # the rows and columns either side of every seam (16, 32, ... and 12, 24, ...) first
    cols = sorted({c for x in range(16, 70, 16) for c in (x - 1, x)})
    rows = sorted({r for y in range(12, 50, 12) for r in (y - 1, y)})
    assert np.array_equal(tiled[:, cols], whole[:, cols])
    assert np.array_equal(tiled[rows], whole[rows])
    assert np.array_equal(tiled, whole)


def test_tiled_ssaa_equals_untiled_ssaa_bit_for_bit(pattern, tmp_path):
    whole = render(tmp_path, pattern, "whole.png", "--size", "40x30", "--ssaa", "2")
    tiled = render(tmp_path, pattern, "tiled.png", "--size", "40x30", "--ssaa", "2",
                   "--tile", "16x8")
    assert np.array_equal(tiled, whole)


@pytest.mark.parametrize("args", [("--size", "45x35", "--tile", "16x12"),
                                  ("--size", "30x20", "--tile", "12x8", "--ssaa", "3"),
                                  ("--size", "30x20", "--tile", "12x8", "--ssaa", "2",
                                   "--ssaa-filter", "box")],
                         ids=["odd-size", "ssaa3-lanczos3", "ssaa2-box"])
def test_tiles_keep_the_quads_of_the_whole_image(pattern, tmp_path, args):
    # odd sizes and odd margins (9 large pixels for lanczos3 at 3x, 1 for box at 2x) put a
    # tile's corner on an odd pixel, which pairs a quad's pixels otherwise than the whole image
    # does: the region drawn starts on an even one
    size = args[:2] + args[4:]
    whole = render(tmp_path, pattern, "whole.png", *size)
    assert np.array_equal(render(tmp_path, pattern, "tiled.png", *args), whole)


def test_tiled_buffers_are_drawn_whole_and_simulated_from_frame_0(buffers, tmp_path):
    args = ("--size", "40x24", "--frame", "5")
    whole = render(tmp_path, buffers, "whole.exr", *args)
    tiled = render(tmp_path, buffers, "tiled.exr", *args, "--tile", "16x16")
    assert np.array_equal(tiled, whole)
    assert abs(tiled[0, 0, 2] - (40 / 255 + 0.06)) < 1e-4  # six frames of Buffer B (float32)


def test_tiled_buffers_resume_and_save_state_as_untiled(buffers, tmp_path):
    from shadertoy_cli.render import worker

    args = ("--size", "40x24", "--frame", "5")
    s3 = str(tmp_path / "s3.state")
    assert run("render", buffers, "-o", str(tmp_path / "seq" / "%d.exr"), "--size", "40x24",
               "--frames", "0:3", "--fps", "60", "--save-state", s3).exit_code == 0
    whole = render(tmp_path, buffers, "whole.exr", *args, "--save-state",
                   str(tmp_path / "whole.state"))
    gl = worker._shared.proc.pid if worker._shared else None
    tiled = render(tmp_path, buffers, "tiled.exr", *args, "--tile", "16x16", "--resume-state",
                   s3, "--save-state", str(tmp_path / "tiled.state"))
    assert np.array_equal(tiled, whole)  # frames 3-5 from the state: Buffer B counts six
    with np.load(tmp_path / "tiled.state", allow_pickle=False) as saved, \
            np.load(tmp_path / "whole.state", allow_pickle=False) as want:
        assert saved.files == want.files
        for name in saved.files:
            if name != "meta":
                assert np.array_equal(saved[name], want[name]), name
    # the six tiles ran on one GL worker, each job finished before the next
    assert worker._shared is not None and worker._shared.proc.pid == gl


def test_a_still_wider_than_gl_draws(shader_file, tmp_path):
    p = shader_file("""
        void mainImage(out vec4 c, in vec2 f) {
            float x = floor(f.x);
            c = vec4(mod(x, 256.0) / 255.0, floor(x / 256.0) / 255.0,
                     iResolution.x == 20000.0 ? 1.0 : 0.0, 1.0);
        }
    """)
    got = render(tmp_path, str(p), "wide.png", "--size", "20000x2", "--tile", "8192x2")
    assert got.shape == (2, 20000, 4)
    x = got[..., 0].astype(int) + 256 * got[..., 1].astype(int)
    assert np.array_equal(x, np.broadcast_to(np.arange(20000), (2, 20000)))
    assert np.all(got[..., 2] == 255)  # iResolution is the whole image's


def test_tile_plan_covers_the_image_once():
    bands = tiles.plan_tiles((70, 50), (16, 12), ssaa=2, filter_name="lanczos3")
    covered = np.zeros((50, 70), int)
    for row in bands:
        assert len({t.y for t in row}) == 1  # a band is one row of tiles
        for t in row:
            covered[t.y:t.y + t.h, t.x:t.x + t.w] += 1
            assert t.rx == max(0, 2 * t.x - 6) and t.rx + t.rw == min(140, 2 * (t.x + t.w) + 6)
    assert np.all(covered == 1)
    # odd margins (3 large pixels): each region's corner in GL's coordinates (x right, y up)
    # is on an even pixel, and reaches the filter's margin beyond the tile
    for size in ((70, 50), (71, 49)):
        for row in tiles.plan_tiles(size, (16, 12), ssaa=2, filter_name="blackman-harris"):
            for t in row:
                assert t.rx % 2 == 0 and (2 * size[1] - t.ry - t.rh) % 2 == 0
                assert t.rx <= max(0, 2 * t.x - 3) and t.ry == max(0, 2 * t.y - 3)
                assert t.rx + t.rw >= min(2 * size[0], 2 * (t.x + t.w) + 3)
                assert t.ry + t.rh >= min(2 * size[1], 2 * (t.y + t.h) + 3)


@pytest.mark.parametrize("args, message", [
    (["-o", "x.gif", "--tile", "16x16"], "--tile renders one still in tiles"),
    (["-o", "x.png", "--size", "20000x10"], "add --tile 4096x4096"),
    (["-o", "x.png", "--size", "9000x10", "--ssaa", "2"],
     "18000x20 (9000x10 at --ssaa 2) is more than GL draws at once"),
    (["-o", "x.png", "--tile", "0x5"], "size 0x5 is out of range"),
    (["-o", "x.png", "--size", "64x36", "--ssaa", "17"], "17 is not in the range 1<=x<=16"),
])
def test_tile_and_ssaa_usage_errors(args, message, pattern, tmp_path):
    r = run("render", pattern, *args)
    assert r.exit_code == 2, r.output
    assert message in r.output


def test_tiled_buffers_beyond_gl_are_refused(buffers):
    r = run("render", buffers, "-o", "x.png", "--size", "17000x8", "--tile", "4096x8")
    assert r.exit_code == 2
    assert "this shader has buffer passes, which are drawn whole (17000x8)" in r.output


def test_timeout_applies_per_tile_and_leaves_nothing(shader_file, tmp_path):
    p = shader_file("void mainImage(out vec4 c, in vec2 f) { float x = f.x;\n"
                    "  for (int i = 0; i < 60000; i++) { x = fract(sin(x * 1.37) + cos(x)); }\n"
                    "  c = vec4(x); }\n")
    r = run("render", str(p), "-o", str(tmp_path / "x.png"), "--size", "2048x1024",
            "--tile", "1024x1024", "--timeout", "0.5")
    assert r.exit_code == 1
    assert "did not finish within 0.5 s" in r.output
    assert sorted(q.name for q in tmp_path.iterdir()) == ["shader.glsl"]


def test_band_writer_writes_nothing_on_failure(tmp_path):
    target = tmp_path / "big.png"
    with pytest.raises(RuntimeError):
        with BandWriter(target, 8, 4) as w:
            w.write(np.zeros((2, 8, 4), np.uint8))
            raise RuntimeError("the second band failed")
    assert list(tmp_path.iterdir()) == []
    with BandWriter(target, 8, 4) as w:
        w.write(np.full((2, 8, 4), 7, np.uint8))
        w.write(np.full((2, 8, 4), 9, np.uint8))
    assert read_image(target)[:, 0, 0].tolist() == [7, 7, 9, 9]


# --- motion blur ----------------------------------------------------------------------------

# A white disc of radius 5.3 moving right at 300 px/s, on black
DISC = """
void mainImage(out vec4 c, in vec2 f) {
    vec2 centre = vec2(8.25 + 300.0 * iTime, 8.4);
    c = vec4(vec3(length(f - centre) < 5.3 ? 1.0 : 0.0), 1.0);
}
"""


def _pixel_centres(w: int, h: int) -> tuple[np.ndarray, np.ndarray]:
    """fragCoord of every pixel, rows from the top as the image stores them."""
    x = np.arange(w) + 0.5
    y = (np.arange(h) + 0.5)[::-1]
    return np.meshgrid(x, y)


def test_motion_blur_is_the_average_of_the_sub_frames(shader_file, tmp_path):
    p = str(shader_file(DISC))
    got = render(tmp_path, p, "blur.png", "--size", "64x16", "--time", "0.02", "--fps", "10",
                 "--motion-blur", "8", "--shutter", "0.5")
    fx, fy = _pixel_centres(64, 16)
    times = 0.02 + 0.05 * (np.arange(8) + 0.5) / 8  # the shutter open 0.05 s from 0.02 s
    inside = sum(((fx - 8.25 - 300 * t) ** 2 + (fy - 8.4) ** 2 < 5.3 ** 2).astype(int)
                 for t in times)
    want = (2 * 255 * inside + 8) // 16  # 255 * inside / 8, rounded half up
    assert np.array_equal(got[..., 0], want)
    # the disc (10.6 px across) moved 15 px while the shutter was open: no pixel saw it all along
    assert 0 < got[..., 0].max() < 255


def test_motion_blur_approaches_the_analytic_average(shader_file, tmp_path):
    """With many sub-frames each pixel shows the part of the exposure the disc covered it."""
    p = str(shader_file(DISC))
    got = render(tmp_path, p, "blur.png", "--size", "64x16", "--time", "0.02", "--fps", "10",
                 "--motion-blur", "64").astype(float)
    fx, fy = _pixel_centres(64, 16)
    # the disc covers the pixel while its centre is within d of fx: an interval of time
    d = np.sqrt(np.clip(5.3 ** 2 - (fy - 8.4) ** 2, 0, None))
    t0, t1 = 0.02, 0.02 + 0.05
    enter = (fx - d - 8.25) / 300.0
    leave = (fx + d - 8.25) / 300.0
    covered = np.clip(np.minimum(leave, t1) - np.maximum(enter, t0), 0, None) / (t1 - t0)
    covered[d == 0] = 0
    assert np.abs(got[..., 0] - 255 * covered).max() <= 255 / 64 + 1


def test_motion_blur_in_a_video_equals_the_blurred_stills(shader_file, tmp_path):
    import av

    p = str(shader_file(DISC))
    out = tmp_path / "blur.mkv"
    assert run("render", p, "-o", str(out), "--size", "64x16", "--fps", "20", "--frames", "3",
               "--motion-blur", "4").exit_code == 0
    with av.open(str(out)) as c:
        frames = [f.to_ndarray(format="rgb24") for f in c.decode(video=0)]
    assert len(frames) == 3
    for i, frame in enumerate(frames):
        still = render(tmp_path, p, f"{i}.png", "--size", "64x16", "--fps", "20", "--frame",
                       str(i), "--motion-blur", "4")
        assert np.array_equal(frame, still[..., :3])


def test_tiled_motion_blur_equals_untiled(shader_file, tmp_path):
    p = str(shader_file(DISC))
    args = ("--size", "64x16", "--time", "0.02", "--fps", "10", "--motion-blur", "5")
    whole = render(tmp_path, p, "whole.png", *args)
    assert np.array_equal(render(tmp_path, p, "tiled.png", *args, "--tile", "24x8"), whole)


def test_motion_blur_refuses_shaders_with_buffers(buffers):
    r = run("render", buffers, "-o", "x.png", "--motion-blur", "4")
    assert r.exit_code == 2
    assert ("--motion-blur draws 4 sub-frames per frame, but this shader has Buffer A and "
            "Buffer B: each sub-frame would advance its simulation") in r.output


def test_sub_frame_times_and_exact_averages():
    from shadertoy_cli.frame import FrameInputs

    subs = motion_blur.subframes([FrameInputs(time=1.0, frame=60, fps=60.0)], 4, 0.5)
    assert [s.time for s in subs] == [1.0 + 0.5 / 60 * (k + 0.5) / 4 for k in range(4)]
    assert {s.frame for s in subs} == {60}
    frames = [np.full((1, 1, 4), v, np.uint8) for v in (0, 0, 1, 0, 255, 254)]
    assert [int(a[0, 0, 0]) for a in motion_blur.average(iter(frames), 2)] == [0, 1, 255]
