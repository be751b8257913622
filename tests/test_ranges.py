"""Frame ranges (--frames A:B) and shards (--shard K/N): global frame numbers, and shards that
together are exactly the whole render (real GL renders)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from shadertoy_cli.cli import cli
from shadertoy_cli.frame import frame_span, shard_bounds
from shadertoy_cli.media.output import read_image

ROOT = Path(__file__).resolve().parent.parent
#: iTime, iFrame and iTimeDelta as exact floats (an EXR keeps them)
CLOCK = "void mainImage(out vec4 c, in vec2 f) { c = vec4(iTime, float(iFrame), iTimeDelta, 1.0); }\n"
#: the green channel counts frames, red varies across the image
COUNTER = ("void mainImage(out vec4 c, in vec2 f) { c = vec4(f.x / iResolution.x, "
           "float(iFrame) / 255.0, 0.5, 1.0); }\n")


def run(*args: str):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def frames_in(folder: Path) -> dict[str, np.ndarray]:
    return {p.name: read_image(p) for p in sorted(folder.iterdir())}


@pytest.mark.parametrize("count", [0, 1, 5, 7, 120])
@pytest.mark.parametrize("shards", [1, 2, 3, 8])
def test_shards_partition_the_range_in_order(count, shards):
    parts = [shard_bounds(count, k, shards) for k in range(1, shards + 1)]
    covered = [i for lo, hi in parts for i in range(lo, hi)]
    assert covered == list(range(count))  # each position once, in order
    sizes = [hi - lo for lo, hi in parts]
    assert max(sizes) - min(sizes) <= 1
    with pytest.raises(ValueError):
        shard_bounds(count, 0, shards)


def test_frame_span_has_the_global_clock():
    fs = frame_span(118, 121, fps=60.0)
    assert [(f.frame, f.time) for f in fs] == [(118, 118 / 60), (119, 119 / 60), (120, 2.0)]


def test_range_names_files_and_sets_the_clock_by_global_frame(shader_file, tmp_path):
    p = shader_file(CLOCK)
    out = tmp_path / "seq"
    out.mkdir()
    r = run("render", p, "-o", out / "f%05d.exr", "--size", "4x2", "--fps", "30",
            "--frames", "118:121")
    assert r.exit_code == 0, r.output
    got = frames_in(out)
    assert list(got) == ["f00118.exr", "f00119.exr", "f00120.exr"]
    for n, a in zip((118, 119, 120), got.values()):
        assert a[0, 0, 0] == np.float32(n / 30) and a[0, 0, 1] == n
        assert a[0, 0, 2] == np.float32(1 / 30)


def test_start_numbers_a_sequence_by_global_frame(shader_file, tmp_path):
    p = shader_file(COUNTER)
    (tmp_path / "seq").mkdir()
    r = run("render", p, "-o", tmp_path / "seq" / "f%03d.png", "--size", "4x2", "--fps", "30",
            "--start", "1", "--frames", "3")
    assert r.exit_code == 0, r.output
    got = frames_in(tmp_path / "seq")
    assert list(got) == ["f030.png", "f031.png", "f032.png"]
    assert [int(a[0, 0, 1]) for a in got.values()] == [30, 31, 32]


def render_shards(shader: str | Path, folder: Path, shards: int | None, *extra: str) -> dict:
    folder.mkdir()
    parts = [None] if shards is None else [f"{k}/{shards}" for k in range(1, shards + 1)]
    for part in parts:
        args = ["render", shader, "-o", folder / "%04d.png", *extra]
        if part:
            args += ["--shard", part]
        r = run(*args)
        assert r.exit_code == 0, r.output
    return frames_in(folder)


def test_shards_together_equal_the_whole(shader_file, tmp_path):
    p = shader_file(COUNTER)
    opts = ("--size", "8x4", "--frames", "5:15")
    whole = render_shards(p, tmp_path / "whole", None, *opts)
    sharded = render_shards(p, tmp_path / "shards", 3, *opts)
    assert list(whole) == [f"{n:04d}.png" for n in range(5, 15)]
    assert list(sharded) == list(whole)
    for name in whole:
        assert np.array_equal(sharded[name], whole[name]), name
    assert len({a.tobytes() for a in whole.values()}) == 10  # ten different frames


def test_shards_of_a_simulation_are_simulated_from_frame_zero(tmp_path):
    # game of life: frame n depends on every frame before it
    life = ROOT / "shaders" / "game-of-life"
    opts = ("--size", "32x18", "--frames", "0:6")
    whole = render_shards(life, tmp_path / "whole", None, *opts)
    sharded = render_shards(life, tmp_path / "shards", 2, *opts)
    assert list(sharded) == list(whole) == [f"{n:04d}.png" for n in range(6)]
    for name in whole:
        assert np.array_equal(sharded[name], whole[name]), name
    assert not np.array_equal(whole["0004.png"], whole["0005.png"])


def test_shard_of_a_gif_has_its_frames(shader_file, tmp_path):
    from PIL import Image

    p = shader_file(COUNTER)
    out = tmp_path / "a.gif"
    r = run("render", p, "-o", out, "--size", "8x8", "--frames", "10:20", "--shard", "2/2")
    assert r.exit_code == 0, r.output
    with Image.open(out) as im:
        greens = []
        for i in range(im.n_frames):
            im.seek(i)
            greens.append(im.convert("RGB").getpixel((0, 0))[1])
    assert greens == [15, 16, 17, 18, 19]


@pytest.mark.parametrize("args, message", [
    (["--frames", "5:5"], "is not a range A:B with 0 <= A < B"),
    (["--frames", "7:3"], "is not a range A:B with 0 <= A < B"),
    (["--frames", "a:b"], "is not a count N or a range A:B"),
    (["--frames", "0"], "--frames must be > 0"),
    (["--frames", "3:7", "--start", "1"], "give it without --start and --duration"),
    (["--frames", "4", "--shard", "0/3"], "K counts from 1 to N"),
    (["--frames", "4", "--shard", "4/3"], "K counts from 1 to N"),
    (["--frames", "4", "--shard", "x"], "is not a shard like 2/8"),
    (["--frames", "4", "--shard", "5/8"], "--shard 5/8 is empty: 4 frames make at most 4 shards"),
])
def test_bad_ranges_and_shards_are_usage_errors(shader_file, tmp_path, args, message):
    p = shader_file(COUNTER)
    r = run("render", p, "-o", tmp_path / "f%03d.png", *args)
    assert r.exit_code == 2 and message in r.output, r.output
    assert sorted(x.name for x in tmp_path.iterdir()) == ["shader.glsl"]


def test_a_still_takes_no_shard_or_range(shader_file, tmp_path):
    p = shader_file(COUNTER)
    for extra in (["--shard", "1/2"], ["--frames", "1:3"]):
        r = run("render", p, "-o", tmp_path / "x.png", *extra)
        assert r.exit_code == 2 and "is a still image" in r.output, r.output
