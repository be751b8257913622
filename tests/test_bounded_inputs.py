"""Inputs read within bounds (issue 12, items 2 and 4): regular files only, never blocking,
exactly the bytes a header announces, decoded sizes capped (``$SHADERTOY_MAX_INPUT_BYTES``,
set low here so no test needs gigabytes), textures that stay inside their shader folder, and
one line of ours for a corrupt image."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from shadertoy_cli.cli import cli
from shadertoy_cli.errors import InputError
from shadertoy_cli.media import reading
from shadertoy_cli.media.output import read_image, write_still
from shadertoy_cli.media.textures import read_volume, write_volume
from shadertoy_cli.shader import load_shader

SAMPLE = "void mainImage(out vec4 c, in vec2 f) { c = texture(iChannel0, vec2(0.5)); }\n"
SAMPLE3D = "void mainImage(out vec4 c, in vec2 f) { c = texture(iChannel0, vec3(0.5)); }\n"


def run(*args: str):
    return CliRunner().invoke(cli, list(args))


def folder(tmp_path: Path, toml: str, code: str = SAMPLE) -> Path:
    d = tmp_path / "s"
    d.mkdir(exist_ok=True)
    (d / "image.glsl").write_text(code)
    (d / "shadertoy.toml").write_text(textwrap.dedent(toml))
    return d


def shadertoy(*args: str, env: dict[str, str] | None = None, timeout: float = 120):
    """The real command in a fresh process (its own GL worker, its own environment)."""
    return subprocess.run([sys.executable, "-m", "shadertoy_cli", *args], capture_output=True,
                          text=True, timeout=timeout, env={**os.environ, **(env or {})})


# --- the reader -----------------------------------------------------------------------------

def test_sizes_parse_in_binary_units(monkeypatch):
    assert [reading.parse_size(s) for s in ("4096", "64K", "64M", "2G", "1g", "3MiB")] == [
        4096, 64 << 10, 64 << 20, 2 << 30, 1 << 30, 3 << 20]
    monkeypatch.delenv(reading.MAX_INPUT_ENV, raising=False)
    assert reading.max_input_bytes() == 1 << 30
    monkeypatch.setenv(reading.MAX_INPUT_ENV, "12K")
    assert reading.max_input_bytes() == 12 << 10
    monkeypatch.setenv(reading.MAX_INPUT_ENV, "lots")
    with pytest.raises(Exception, match="is not a size like 64M"):
        reading.max_input_bytes()


@pytest.mark.parametrize("make,kind", [
    (lambda p: os.mkfifo(p), "a FIFO (named pipe)"),
    (lambda p: p.mkdir(), "a directory"),
])
def test_only_regular_files_are_read_and_nothing_blocks(tmp_path, make, kind):
    p = tmp_path / "x.bin"
    make(p)
    for read in (lambda: read_volume(p), lambda: read_image(p),
                 lambda: reading.read_regular(p, 100)):
        with pytest.raises(InputError, match=re.escape(f"{kind}, not a regular file")):
            read()


def test_a_device_is_never_read(tmp_path):
    """/dev/zero (as a volume it filled 24 GB of memory) is refused by its stat."""
    with pytest.raises(InputError) as e:
        read_volume("/dev/zero")
    assert str(e.value) == ("/dev/zero: error: cannot read volume: a character device, not a "
                            "regular file")


def test_a_volume_must_be_exactly_the_size_its_header_announces(tmp_path):
    p = tmp_path / "v.bin"
    write_volume(p, np.arange(8, dtype=np.uint8).reshape(2, 2, 2, 1))
    assert read_volume(p).reshape(-1).tolist() == list(range(8))
    with open(p, "r+b") as f:  # a 2x2x2 header on a 3 GB file (sparse: no disk used)
        f.truncate(3 << 30)
    with pytest.raises(InputError) as e:
        read_volume(p)
    assert str(e.value) == (f"{p}: error: volume file is longer than its header says: its "
                            f"2x2x2 header announces 8 bytes of voxels, the file holds "
                            f"{(3 << 30) - 20}")
    with open(p, "r+b") as f:
        f.truncate(20 + 7)
    with pytest.raises(InputError, match="volume file is truncated: its 2x2x2 header announces "
                                         "8 bytes of voxels, the file holds 7"):
        read_volume(p)


def test_the_decoded_size_cap_is_set_by_the_environment(tmp_path, monkeypatch):
    p = tmp_path / "v.bin"
    write_volume(p, np.zeros((16, 16, 16, 1), np.uint8))  # 4 KiB of voxels
    monkeypatch.setenv(reading.MAX_INPUT_ENV, "4K")
    assert read_volume(p).shape == (16, 16, 16, 1)
    monkeypatch.setenv(reading.MAX_INPUT_ENV, "4095")
    with pytest.raises(InputError) as e:
        read_volume(p)
    assert str(e.value) == (f"{p}: error: a 16x16x16 volume of 1 channels decodes to 4096 "
                            "bytes, over the 4095 bytes an input may take (set "
                            "$SHADERTOY_MAX_INPUT_BYTES to allow more)")
    img = tmp_path / "t.png"
    write_still(img, np.zeros((32, 32, 4), np.uint8))  # 4 KiB decoded
    monkeypatch.setenv(reading.MAX_INPUT_ENV, "4K")
    assert read_image(img).shape == (32, 32, 4)
    monkeypatch.setenv(reading.MAX_INPUT_ENV, "4000")
    with pytest.raises(InputError, match="a 32x32 image of 4 channels decodes to 4096 bytes, "
                                         "over the 4000 bytes an input may take"):
        read_image(img)


# --- corrupt images: one line of ours ---------------------------------------------------------

def _png(tmp_path: Path) -> bytes:
    p = tmp_path / "good.png"
    rng = np.random.default_rng(1)
    write_still(p, rng.integers(0, 256, (64, 64, 4), dtype=np.uint8))
    return p.read_bytes()


@pytest.mark.parametrize("cut", ["truncated", "garbage", "bad chunk", "huge header"])
def test_a_corrupt_texture_is_one_line_naming_the_file(tmp_path, cut):
    good = _png(tmp_path)
    if cut == "truncated":
        data = good[:len(good) // 2]
    elif cut == "garbage":
        data = b"hello" * 20
    elif cut == "bad chunk":
        data = good[:37] + b"xxxx" + good[41:]
    else:  # an IHDR claiming 60000x60000 pixels
        import struct
        import zlib
        ihdr = b"IHDR" + struct.pack(">IIBBBBB", 60000, 60000, 8, 6, 0, 0, 0)
        data = (b"\x89PNG\r\n\x1a\n" + struct.pack(">I", 13) + ihdr
                + struct.pack(">I", zlib.crc32(ihdr)) + b"\0\0\0\0IEND\xaeB`\x82")
    d = folder(tmp_path, '[image]\niChannel0 = { texture = "t.png" }\n')
    (d / "t.png").write_bytes(data)
    p = shadertoy("render", str(d), "-o", str(tmp_path / "x.png"), "--size", "4x4")
    assert p.returncode == 1
    lines = p.stderr.splitlines()
    assert len(lines) == 1, p.stderr  # libpng's own "libpng error: ..." line is caught
    assert lines[0].startswith(f"{d / 't.png'}: error: ")
    assert "Traceback" not in p.stderr and not (tmp_path / "x.png").exists()


# --- textures stay inside the shader folder ---------------------------------------------------

def test_a_texture_symlinked_out_of_the_folder_is_refused(tmp_path):
    secret = tmp_path / "secret.png"
    write_still(secret, np.full((2, 2, 4), 200, np.uint8))
    d = folder(tmp_path, '[image]\niChannel0 = { texture = "media/t.png" }\n')
    (d / "media").mkdir()
    (d / "media" / "t.png").symlink_to(secret)
    r = run("render", str(d), "-o", str(tmp_path / "x.png"), "--size", "2x2")
    assert (r.exit_code, r.output) == (1, (
        f"{d / 'shadertoy.toml'}:2: error: path 'media/t.png' leads (through a symlink) to "
        f"{secret}, outside the shader folder; copy the file into the folder\n"))
    r = run("lint", str(d))  # lint loads the same folder and says the same
    assert r.exit_code == 1 and "outside the shader folder" in r.stdout


def test_a_symlinked_media_folder_leading_out_is_refused_too(tmp_path):
    (tmp_path / "shared").mkdir()
    write_still(tmp_path / "shared" / "t.png", np.full((2, 2, 4), 200, np.uint8))
    d = folder(tmp_path, '[image]\niChannel0 = { texture = "media/t.png" }\n')
    (d / "media").symlink_to(tmp_path / "shared")
    with pytest.raises(InputError, match="outside the shader folder"):
        load_shader(d)


def test_a_symlink_inside_the_folder_is_followed(tmp_path):
    d = folder(tmp_path, '[image]\niChannel0 = { texture = "alias.png", filter = "nearest" }\n')
    write_still(d / "real.png", np.full((2, 2, 4), (200, 100, 50, 255), np.uint8))
    (d / "alias.png").symlink_to(d / "real.png")
    r = run("render", str(d), "-o", str(tmp_path / "x.png"), "--size", "1x1")
    assert r.exit_code == 0, r.output
    assert tuple(read_image(tmp_path / "x.png")[0, 0]) == (200, 100, 50, 255)


# --- FIFOs as inputs never block a render -----------------------------------------------------

@pytest.mark.parametrize("kind", ["texture", "volume"])
def test_a_fifo_texture_or_volume_is_refused_at_once(tmp_path, kind):
    d = folder(tmp_path, f'[image]\niChannel0 = {{ {kind} = "in.bin" }}\n',
               SAMPLE3D if kind == "volume" else SAMPLE)
    os.mkfifo(d / "in.bin")
    p = shadertoy("render", str(d), "-o", str(tmp_path / "x.png"), "--size", "2x2",
                  "--compile-timeout", "30", timeout=60)
    assert p.returncode == 1
    assert p.stderr == (f"{d / 'in.bin'}: error: cannot read {'volume' if kind == 'volume' else 'image'}: "
                        "a FIFO (named pipe), not a regular file\n")


def test_a_fifo_stand_in_is_refused_before_rendering(tmp_path):
    d = folder(tmp_path, '[image]\niChannel0 = { media = "webcam" }\n')
    os.mkfifo(tmp_path / "cam.png")
    r = run("render", str(d), "-o", str(tmp_path / "x.png"), "--size", "2x2", "--stand-in",
            str(tmp_path / "cam.png"))
    assert (r.exit_code, r.output) == (1, f"{tmp_path / 'cam.png'}: error: cannot read the "
                                          "--stand-in image: a FIFO (named pipe), not a regular "
                                          "file\n")


def test_a_render_honours_the_cap_from_the_environment(tmp_path):
    d = folder(tmp_path, '[image]\niChannel0 = { volume = "v.bin" }\n', SAMPLE3D)
    write_volume(d / "v.bin", np.zeros((8, 8, 8, 4), np.uint8))  # 2 KiB
    out = tmp_path / "x.png"
    p = shadertoy("render", str(d), "-o", str(out), "--size", "2x2",
                  env={reading.MAX_INPUT_ENV: "1K"})
    assert p.returncode == 1 and p.stderr == (
        f"{d / 'v.bin'}: error: a 8x8x8 volume of 4 channels decodes to 2048 bytes, over the "
        "1 KiB an input may take (set $SHADERTOY_MAX_INPUT_BYTES to allow more)\n")
    assert not out.exists()
    p = shadertoy("render", str(d), "-o", str(out), "--size", "2x2",
                  env={reading.MAX_INPUT_ENV: "2K"})
    assert p.returncode == 0, p.stderr


# --- shader sources and manifests: the same rules ---------------------------------------------

def test_a_manifest_that_is_a_device_is_refused_not_read_forever(tmp_path):
    r = run("golden", "check", "/dev/zero")
    assert r.exit_code == 2
    assert r.output == "/dev/zero: error: cannot read: a character device, not a regular file\n"


@pytest.mark.parametrize("name", ["image.glsl", "shadertoy.toml", "chapter.toml"])
def test_a_fifo_in_a_shader_folder_is_named_not_skipped(tmp_path, name):
    d = tmp_path / "s"
    d.mkdir()
    if name != "image.glsl":
        (d / "image.glsl").write_text("void mainImage(out vec4 c, in vec2 f) { c = vec4(1); }\n")
    os.mkfifo(d / name)
    r = run("render", str(d), "-o", str(tmp_path / "x.png"))
    assert (r.exit_code, r.output) == (1, f"{d / name}: error: cannot read: a FIFO (named "
                                          "pipe), not a regular file\n")


def test_an_unreadable_folder_fails_the_golden_search(tmp_path, monkeypatch):
    from shadertoy_cli.golden import manifest as golden_manifest

    real = os.walk

    def walk(top, onerror=None, **kw):  # as os.walk reports a folder it may not list
        for item in real(top, onerror=onerror, **kw):
            yield item
            if onerror is not None:
                onerror(PermissionError(13, "Permission denied", str(tmp_path / "locked")))

    monkeypatch.setattr(golden_manifest.os, "walk", walk)
    r = run("golden", "check", str(tmp_path))
    assert (r.exit_code, r.output) == (1, f"{tmp_path / 'locked'}: error: cannot read this "
                                          "folder (Permission denied), so the golden cases in "
                                          "it cannot be found\n")


# --- a long history stays small ---------------------------------------------------------------

def _request(shader_dir: Path, frame: int, tmp: Path):
    """The job a still at ``frame`` sends the GL worker, as `shadertoy render` plans it."""
    from shadertoy_cli.render.job import RenderJob, resolve
    from shadertoy_cli.render.protocol import FramesRequest

    r = resolve(RenderJob(shader=str(shader_dir), output=str(tmp / "x.png"), frame=frame,
                          size=(8, 8)))
    return r, FramesRequest(r.shader, r.size, r.run)


@pytest.mark.parametrize("name", ["keyboard", "game-of-life"])
def test_a_long_history_is_sent_as_its_span_not_frame_by_frame(tmp_path, name):
    """The request for frame 99,999 of a shader with buffers (100,000 frames simulated, the
    bound) is the size of the one for frame 10, and planning it holds no more memory: the
    worker makes each frame's inputs as it draws it. (Before: a list of 100,000 FrameInputs,
    31 MB in memory and 6 MB pickled for the scripted keyboard shader.)"""
    import pickle
    import tracemalloc

    d = Path(__file__).resolve().parent.parent / "shaders" / name
    small = len(pickle.dumps(_request(d, 10, tmp_path)[1]))
    peaks = []
    for frame in (10, 99_999):
        tracemalloc.start()
        r, req = _request(d, frame, tmp_path)
        size = len(pickle.dumps(req))
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    assert len(r.run) == 100_000 and r.run.outputs == 1 and r.outputs[0].frame == 99_999
    assert abs(size - small) < 16  # a few digits apart
    assert peaks[1] < peaks[0] + 64 * 1024, peaks


def test_a_streamed_scripted_history_is_the_frames_a_list_would_hold():
    """Each frame the worker derives from the run has the inputs planned frame by frame (the
    script played forward once, not from its first event for each frame)."""
    from shadertoy_cli.frame import single_frame
    from shadertoy_cli.render.plan import keyboard_at, plan_run

    shader = load_shader(Path(__file__).resolve().parent.parent / "shaders" / "keyboard")
    keys = shader.manifest.keys
    assert keys, "the example scripts its keys"
    asked = single_frame(frame=1500, mouse=(1.0, 2.0, 3.0, 4.0))
    run = plan_run(shader, [asked])
    drawn = list(run)
    assert len(drawn) == 1501 and [n for n, (_, e) in enumerate(drawn) if e] == [1500]
    for n, (f, _) in enumerate(drawn):
        assert (f.frame, f.time) == (n, n / 60.0)
        assert f.keyboard == keyboard_at(keys, n).texture(), n
        assert f.mouse == (1.0, 2.0, 3.0, 4.0)  # --mouse holds for the whole history
    assert run.last() == drawn[-1][0]


def test_the_wait_for_a_long_history_fits_poll(tmp_path):
    """iter_frames waits timeout x the frames drawn before an emitted one: 31 frames at the
    largest --timeout overflowed poll's int of milliseconds (--time 600 on game-of-life, at
    the default timeout, raised OverflowError the same way)."""
    gol = Path(__file__).resolve().parent.parent / "shaders" / "game-of-life"
    r = run("render", str(gol), "-o", str(tmp_path / "x.png"), "--frame", "30", "--size",
            "8x8", "--timeout", "86400")
    assert r.exit_code == 0, r.output
    assert read_image(tmp_path / "x.png").shape == (8, 8, 4)


def test_a_cubemap_face_symlinked_out_of_its_folder_is_refused(tmp_path):
    from shadertoy_cli.media.textures import cubemap_faces

    sky = tmp_path / "s" / "sky"
    sky.mkdir(parents=True)
    for i in range(6):  # opaque: write_still un-premultiplies colour under alpha < 255
        face = np.full((2, 2, 4), i * 40, np.uint8)
        face[..., 3] = 255
        write_still(sky / f"f{i}.png", face)
    assert [int(f[0, 0, 0]) for f in cubemap_faces(sky)] == [0, 40, 80, 120, 160, 200]
    secret = tmp_path / "secret.png"
    write_still(secret, np.full((2, 2, 4), 255, np.uint8))
    (sky / "f3.png").unlink()
    (sky / "f3.png").symlink_to(secret)
    with pytest.raises(InputError) as e:
        cubemap_faces(sky)
    assert str(e.value) == (f"{sky / 'f3.png'}: error: leads (through a symlink) to {secret}, "
                            "outside its cubemap folder; copy the file in")


# --- reading media has a deadline of its own -----------------------------------------------

def test_the_worker_reads_the_media_before_compiling_and_says_when_it_is_done(tmp_path):
    """Each media file is announced before it is read (so the parent can name a slow one),
    then the end of reading, then the compile; the picture is the texture's."""
    import time

    from shadertoy_cli.render import worker as workers
    from shadertoy_cli.render.plan import FrameRun
    from shadertoy_cli.render.protocol import (Compiled, Done, Frame, FramesRequest, MediaRead,
                                               Reading)
    from shadertoy_cli.frame import FrameInputs

    d = folder(tmp_path, '[image]\niChannel0 = { texture = "t.png" }\n'
                         '[buffer_a]\niChannel0 = { texture = "t.png" }\n'
                         'iChannel1 = { volume = "v.bin" }\n')
    (d / "buffer_a.glsl").write_text("void mainImage(out vec4 c, in vec2 f) "
                                     "{ c = texture(iChannel1, vec3(0.5)); }\n")
    write_still(d / "t.png", np.full((2, 2, 4), (10, 20, 30, 255), np.uint8))
    write_volume(d / "v.bin", np.zeros((2, 2, 2, 1), np.uint8))
    shader = load_shader(d)
    w = workers.shared()
    w.send(FramesRequest(shader, (2, 2), FrameRun((FrameInputs(),))))
    replies = []
    while not replies or not isinstance(replies[-1], Done):
        replies.append(w.receive(time.monotonic() + 60, late="late", doing="testing"))
    workers.release(w)
    kinds = [type(m) for m in replies]
    assert kinds == [Reading, Reading, MediaRead, Compiled, Frame, Done]
    assert {m.path for m in replies[:2]} == {str(d / "t.png"), str(d / "v.bin")}  # once each
    assert tuple(np.frombuffer(replies[4].data, np.uint8)[:4]) == (10, 20, 30, 255)


def test_a_read_past_read_timeout_names_the_file_and_leaves_no_worker(tmp_path):
    """A 2048x2048 PNG takes tens of milliseconds to decode (more on a loaded machine), far past
    a 1 ms --read-timeout: the render stops with one line naming the file, not "compiling took
    longer", and the GL worker is killed."""
    from PIL import Image

    from shadertoy_cli.render import worker as workers

    d = folder(tmp_path, '[image]\niChannel0 = { texture = "big.png" }\n')
    Image.new("RGBA", (2048, 2048), (200, 100, 50, 255)).save(d / "big.png", compress_level=1)
    out = tmp_path / "x.png"
    r = CliRunner().invoke(cli, ["render", str(d), "-o", str(out), "--size", "4x4",
                                 "--read-timeout", "0.001"])
    assert r.exit_code == 1, r.output
    assert r.stderr == (f"{d}: error: reading {d / 'big.png'} took longer than 0.001 s (raise "
                        "--read-timeout to allow more)\n")
    assert not out.exists()
    w = workers._shared
    assert w is None or not w.proc.is_alive()
    # with the default deadline the same render reads the file and draws
    r = CliRunner().invoke(cli, ["render", str(d), "-o", str(out), "--size", "4x4"])
    assert r.exit_code == 0, r.output
    assert read_image(out)[0, 0].tolist() == [200, 100, 50, 255]


def test_read_timeout_is_checked_as_the_other_deadlines_are(tmp_path):
    r = run("render", str(tmp_path / "none.glsl"), "-o", str(tmp_path / "x.png"),
            "--read-timeout", "nan")
    assert r.exit_code == 2 and "--read-timeout must be a finite number" in r.output
