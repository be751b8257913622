"""Outputs that are odd, clash or fail part-way (issue 12, items 7, 8, 9 and 12): names that do
not fit, patterns with other fields, devices, the shader's own files, full disks and terminals,
two renders at once, interrupted sequences, and a GIF streamed to disk as it is encoded."""

from __future__ import annotations

import os
import pty
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from shadertoy_cli.cli import cli
from shadertoy_cli.media import files, output
from shadertoy_cli.media.output import GifWriter, SequenceWriter, read_image, write_still

FLAT = "void mainImage(out vec4 c, in vec2 f) { c = vec4(0.2, 0.4, 0.6, 1.0); }\n"
MOVING = "void mainImage(out vec4 c, in vec2 f) { c = vec4(fract(iTime), f.x / 8.0, 0.0, 1.0); }\n"


def run(*args: str):
    return CliRunner().invoke(cli, list(args))


@pytest.fixture
def shader(tmp_path):
    p = tmp_path / "s.glsl"
    p.write_text(FLAT)
    return str(p)


def listing(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


# --- names ----------------------------------------------------------------------------------

@pytest.mark.parametrize("pattern", ["f%04d%s.png", "f%04d%04d.png", "f%d_%x.png"])
def test_a_pattern_takes_exactly_one_integer_field(shader, tmp_path, pattern):
    r = run("render", shader, "-o", str(tmp_path / pattern), "--frames", "2")
    assert r.exit_code == 2
    assert r.output.splitlines()[-1] == (
        f"Error: '{tmp_path / pattern}': a frame-sequence pattern takes exactly one integer "
        "field like %04d in its file name (write %% for a literal %)")
    assert listing(tmp_path) == ["s.glsl"]


def test_percent_signs_elsewhere_are_literal(shader, tmp_path):
    (tmp_path / "100%").mkdir()
    r = run("render", shader, "-o", str(tmp_path / "100%" / "f%%_%02d.png"), "--frames", "2",
            "--size", "2x2")
    assert r.exit_code == 0, r.output
    assert listing(tmp_path / "100%") == ["f%_00.png", "f%_01.png"]
    r = run("render", shader, "-o", str(tmp_path / "50%.png"), "--size", "2x2")
    assert r.exit_code == 0 and (tmp_path / "50%.png").is_file()


def test_a_name_too_long_is_one_line_and_the_longest_that_fits_works(shader, tmp_path):
    long = tmp_path / ("a" * 252 + ".png")  # 256 bytes
    r = run("render", shader, "-o", str(long), "--size", "2x2")
    assert (r.exit_code, r.output) == (1, f"{long}: error: cannot write: the file name is 256 "
                                          "bytes long; the file system allows at most 255\n")
    fits = tmp_path / ("b" * 241 + ".png")  # 245 bytes: its temporary name must fit too
    r = run("render", shader, "-o", str(fits), "--size", "2x2")
    assert r.exit_code == 0, r.output
    assert listing(tmp_path) == sorted(["s.glsl", fits.name])
    seq = tmp_path / ("c" * 249 + "%d.png")  # frame 99,999 does not fit, frame 9,999 does
    r = run("render", shader, "-o", str(seq), "--frames", "99998:100000")
    assert r.exit_code == 1 and "the file name is 258 bytes long" in r.output


def test_temporary_names_always_fit():
    for name in ("x.png", "y" * 250 + ".png", "é" * 120 + ".gif"):
        prefix = files.temp_prefix(name, ".tmp.png")
        assert len(os.fsencode(prefix)) + 8 + len(".tmp.png") <= 255
        assert prefix.startswith(".") and prefix.endswith(".")


def test_a_character_device_output_is_refused(shader, tmp_path):
    (tmp_path / "null.png").symlink_to("/dev/null")
    r = run("render", shader, "-o", str(tmp_path / "null.png"), "--size", "2x2")
    assert (r.exit_code, r.output) == (1, (
        f"{tmp_path / 'null.png'}: error: cannot write: is a character device, not a regular "
        "file; refusing to replace it (-o - writes to standard output)\n"))
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    assert (tmp_path / "null.png").is_symlink()


def test_a_fifo_output_is_refused_without_blocking(shader, tmp_path):
    os.mkfifo(tmp_path / "o.gif")
    r = run("render", shader, "-o", str(tmp_path / "o.gif"), "--frames", "2", "--size", "2x2")
    assert r.exit_code == 1 and "is a FIFO (named pipe), not a regular file" in r.output


# --- the render's own inputs ----------------------------------------------------------------

def test_the_output_may_not_be_the_shader_itself(tmp_path):
    s = tmp_path / "s.png"  # GLSL in a file named like an image
    s.write_text(FLAT)
    r = run("render", str(s), "-o", str(s), "--size", "2x2")
    assert (r.exit_code, r.output.splitlines()[-1]) == (
        2, f"Error: -o {s} would overwrite {s}, which this render reads; choose another output")
    assert s.read_text() == FLAT


def test_the_output_may_not_be_a_texture_the_shader_reads(tmp_path):
    d = tmp_path / "t"
    (d / "media").mkdir(parents=True)
    (d / "image.glsl").write_text("void mainImage(out vec4 c, in vec2 f) "
                                  "{ c = texture(iChannel0, f); }\n")
    (d / "shadertoy.toml").write_text('[image]\niChannel0 = { texture = "media/0003.png" }\n')
    write_still(d / "media" / "0003.png", np.full((2, 2, 4), 9, np.uint8))
    before = (d / "media" / "0003.png").read_bytes()
    r = run("render", str(d), "-o", str(d / "media" / "0003.png"), "--size", "2x2")
    assert r.exit_code == 2 and "which this render reads" in r.output
    r = run("render", str(d), "-o", str(d / "media" / "%04d.png"), "--frames", "5")
    assert r.exit_code == 2 and f"would overwrite {d / 'media' / '0003.png'}" in r.output
    assert (d / "media" / "0003.png").read_bytes() == before
    assert listing(d / "media") == ["0003.png"]


# --- standard output ------------------------------------------------------------------------

def _shadertoy(*args: str, **kw):
    return subprocess.run([sys.executable, "-m", "shadertoy_cli", *args], timeout=120, **kw)


def test_stdout_to_a_full_disk_is_one_line(shader):
    with open("/dev/full", "wb") as full:
        p = _shadertoy("render", shader, "-o", "-", "--size", "64x64", stdout=full,
                       stderr=subprocess.PIPE, text=True)
    assert p.returncode == 1
    assert p.stderr == "error: cannot write to standard output: No space left on device\n"


def test_stdout_to_a_closed_pipe_is_one_line(shader):
    p = subprocess.Popen([sys.executable, "-m", "shadertoy_cli", "render", shader, "-o", "-",
                          "--size", "256x256", "--frames", "50"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=False)
    p.stdout.read(10)
    p.stdout.close()  # the reader goes away (`| head -c 10`)
    err = p.stderr.read().decode()
    p.stderr.close()
    assert p.wait(120) == 1
    assert err == "error: cannot write to standard output: the reader closed the pipe\n"


def test_binary_output_to_a_terminal_is_refused(shader):
    main, secondary = pty.openpty()
    try:
        p = _shadertoy("render", shader, "-o", "-", "--size", "2x2", stdout=secondary,
                       stderr=subprocess.PIPE, text=True)
    finally:
        os.close(secondary)
        os.close(main)
    assert p.returncode == 2
    assert p.stderr.splitlines()[-1] == (
        "Error: -o - would write binary image data to the terminal; redirect it to a file "
        "(> out.png) or pipe it (| ffmpeg ...)")


# --- two renders, one output ----------------------------------------------------------------

def test_a_second_render_to_the_same_pattern_is_refused(shader, tmp_path):
    pattern = str(tmp_path / "f%04d.png")
    with files.output_lock(pattern):
        lock = tmp_path / ".f%04d.png.lock"
        assert lock.read_text() == f"{os.getpid()}\n"
        r = run("render", shader, "-o", pattern, "--frames", "3", "--size", "2x2")
        assert (r.exit_code, r.output) == (1, (
            f"{pattern}: error: another render (process {os.getpid()}) is writing this output; "
            "wait for it to finish or choose another -o\n"))
        assert listing(tmp_path) == [".f%04d.png.lock", "s.glsl"]
    assert listing(tmp_path) == ["s.glsl"]  # the lock goes with its holder
    r = run("render", shader, "-o", pattern, "--frames", "3", "--size", "2x2")
    assert r.exit_code == 0, r.output
    assert listing(tmp_path) == ["f0000.png", "f0001.png", "f0002.png", "s.glsl"]


# --- sequences: all or nothing --------------------------------------------------------------

def test_an_interrupted_sequence_leaves_the_folder_as_it_was(tmp_path, monkeypatch):
    s = tmp_path / "m.glsl"
    s.write_text(MOVING)
    out = tmp_path / "out"
    out.mkdir()
    for i in range(3):  # an older run's frames
        write_still(out / f"{i:04d}.png", np.full((2, 2, 4), i, np.uint8))
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    from shadertoy_cli.render import runner

    real = runner.iter_frames

    def interrupted(*a, **k):
        for i, arr in enumerate(real(*a, **k)):
            if i == 4:
                raise KeyboardInterrupt  # Ctrl-C after four frames
            yield arr

    monkeypatch.setattr(runner, "iter_frames", interrupted)
    r = run("render", str(s), "-o", str(out / "%04d.png"), "--frames", "8", "--size", "4x4")
    assert (r.exit_code, r.output) == (130, "interrupted\n")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # no temp files either
    assert listing(tmp_path) == ["m.glsl", "out"]  # nor a lock


def test_a_sequence_writer_renames_into_place_only_at_close(tmp_path):
    pattern = str(tmp_path / "%02d.png")
    w = SequenceWriter(pattern)
    for i in range(3):
        w.add(np.full((2, 2, 4), i, np.uint8))
    w._stop()  # every frame encoded, none renamed yet
    assert all(n.startswith(".") for n in listing(tmp_path)) and len(listing(tmp_path)) == 3
    w.close()
    assert listing(tmp_path) == ["00.png", "01.png", "02.png"]
    assert [int(read_image(tmp_path / f"{i:02d}.png")[0, 0, 0]) for i in range(3)] == [0, 1, 2]


# --- GIFs: streamed, delays within what a GIF can say ---------------------------------------

def test_a_gif_is_streamed_to_its_temporary_file_as_frames_are_encoded(tmp_path):
    rng = np.random.default_rng(7)
    dest = tmp_path / "a.gif"
    w = GifWriter(dest, 10)
    frames = [rng.integers(0, 256, (64, 64, 4), dtype=np.uint8) for _ in range(6)]
    for arr in frames:
        w.add(arr)
    w._stop()  # all six encoded; the last waits for its delay, the first five are on disk
    assert not dest.exists()
    [tmp] = [p for p in tmp_path.iterdir()]
    with Image.open(tmp) as im:  # a GIF so far, without its last frame and trailer
        assert im.size == (64, 64) and im.n_frames == 5
    assert not hasattr(w, "chunks")  # nothing of the file is kept in memory
    w.close()
    with Image.open(dest) as im:
        assert im.n_frames == 6
    assert listing(tmp_path) == ["a.gif"]


def test_an_abandoned_gif_leaves_nothing(tmp_path):
    (tmp_path / "a.gif").write_bytes(b"old")
    with pytest.raises(RuntimeError):
        with GifWriter(tmp_path / "a.gif", 10) as w:
            w.add(np.zeros((4, 4, 4), np.uint8))
            raise RuntimeError("stop")
    assert listing(tmp_path) == ["a.gif"] and (tmp_path / "a.gif").read_bytes() == b"old"


def test_a_still_frame_longer_than_a_gif_delay_can_say_is_split(tmp_path):
    dest = tmp_path / "slow.gif"
    with GifWriter(dest, 0.002) as w:  # 500 s a frame; a GIF delay holds 655.35 s at most
        for _ in range(3):
            w.add(np.full((4, 4, 4), 100, np.uint8))
    with Image.open(dest) as im:
        delays = []
        for i in range(im.n_frames):
            im.seek(i)
            delays.append(im.info["duration"])
            assert im.convert("RGB").getpixel((0, 0)) == im.convert("RGB").getpixel((3, 3))
    assert delays == [500_000, 500_000, 500_000] and sum(delays) == 1_500_000


@pytest.mark.parametrize("fps,frames,message", [
    ("0.001", "2", "Error: --fps 0.001 is too slow for a GIF: a GIF shows one frame for at most "
                   "655.35 s; use --fps 0.0016 or more"),
    ("1e-9", "2", "Error: --fps must be a finite number at least 0.001 and at most 1000, got "
                  "1e-09"),
    ("60", "2", "Error: --fps 60 is too fast for a GIF: its delays are whole centiseconds and "
                "browsers play delays under 20 ms at 100 ms; use --fps 50 or less, or a PNG "
                "sequence"),
])
def test_gif_frame_rates_are_bounded(shader, tmp_path, fps, frames, message):
    r = run("render", shader, "-o", str(tmp_path / "a.gif"), "--fps", fps, "--frames", frames)
    assert (r.exit_code, r.output.splitlines()[-1]) == (2, message)
    assert listing(tmp_path) == ["s.glsl"]


def test_the_gif_limits_are_in_the_help():
    text = " ".join(run("render", "--help").output.split())
    assert "a GIF takes 0.0016..50" in text


def test_gif_writes_that_fail_are_one_line(tmp_path, monkeypatch):
    w = GifWriter(tmp_path / "a.gif", 10)
    monkeypatch.setattr(output, "open", lambda *a, **k: _Full(), raising=False)
    w.add(np.zeros((4, 4, 4), np.uint8))
    with pytest.raises(output.OutputError) as e:
        w.close()
    assert str(e.value) == f"{tmp_path / 'a.gif'}: error: cannot write: No space left on device"
    assert listing(tmp_path) == []


class _Full:
    def writelines(self, chunks):
        raise OSError(28, "No space left on device")

    def close(self):
        pass


def test_a_contact_sheet_is_png_or_jpeg(tmp_path):
    r = run("chapters", "sheet", "-o", str(tmp_path / "x.bmp"))
    assert (r.exit_code, r.output.splitlines()[-1]) == (
        2, f"Error: '{tmp_path / 'x.bmp'}': a contact sheet is a PNG or JPEG (.png, .jpg, "
           ".jpeg), not .bmp")
    assert listing(tmp_path) == []


def test_export_may_not_write_over_the_folder_it_exports(tmp_path):
    d = tmp_path / "f"
    d.mkdir()
    (d / "image.glsl").write_text(FLAT)
    r = run("export", str(d), "-o", str(d / "image.glsl"))
    assert (r.exit_code, r.output.splitlines()[-1]) == (
        2, f"Error: -o {d / 'image.glsl'} would overwrite {d / 'image.glsl'}, a file of the "
           "folder being exported; choose another output")
    assert (d / "image.glsl").read_text() == FLAT


# --- outputs that are symlinks: written through, the link stays -----------------------------

SOUND = str(Path(__file__).resolve().parent.parent / "shaders" / "sound")

#: (-o name, the shader, more options): one per writer
THROUGH = [
    ("o.png", MOVING, ["--size", "8x4"]),
    ("o.exr", MOVING, ["--size", "8x4"]),
    ("o.jpg", MOVING, ["--size", "8x4"]),
    ("o.gif", MOVING, ["--size", "8x4", "--frames", "3"]),
    ("o.mp4", MOVING, ["--size", "16x8", "--frames", "3"]),
    ("o.wav", SOUND, ["--duration", "0.05"]),
    ("o.png", MOVING, ["--size", "64x64", "--tile", "32x32"]),  # the band writer
]


def _shader_arg(tmp_path: Path, shader: str) -> str:
    if os.path.isdir(shader):
        return shader
    p = tmp_path / "m.glsl"
    p.write_text(shader)
    return str(p)


@pytest.mark.parametrize("name, shader, extra", THROUGH, ids=[
    "png", "exr", "jpeg", "gif", "mp4", "wav", "tiled"])
def test_an_output_that_is_a_symlink_is_written_through(tmp_path, name, shader, extra):
    src = _shader_arg(tmp_path, shader)
    plain = tmp_path / "plain" / name
    plain.parent.mkdir()
    r = run("render", src, "-o", str(plain), *extra)
    assert r.exit_code == 0, r.output
    real = tmp_path / "real"
    real.mkdir()
    (real / name).write_bytes(b"old")
    (real / name).chmod(0o640)
    link = tmp_path / "here" / name
    link.parent.mkdir()
    link.symlink_to(Path("..") / "real" / name)  # relative, as `ln -s` makes them
    r = run("render", src, "-o", str(link), *extra)
    assert r.exit_code == 0, r.output
    assert r.output.splitlines()[-1] == str(link)  # what the user named
    assert link.is_symlink() and os.readlink(link) == str(Path("..") / "real" / name)
    assert (real / name).read_bytes() == plain.read_bytes()  # the same render, byte for byte
    assert stat.S_IMODE((real / name).stat().st_mode) == 0o640  # its mode kept, not widened
    assert listing(real) == [name] and listing(link.parent) == [name]  # no temporary, no lock


def test_a_symlink_to_a_file_not_there_yet_writes_that_file(shader, tmp_path):
    (tmp_path / "real").mkdir()
    link = tmp_path / "o.png"
    link.symlink_to(tmp_path / "real" / "new.png")
    r = run("render", shader, "-o", str(link), "--size", "2x2")
    assert r.exit_code == 0, r.output
    assert link.is_symlink() and read_image(tmp_path / "real" / "new.png").shape == (2, 2, 4)


def test_a_dangling_symlink_whose_folder_is_missing_is_one_line(shader, tmp_path):
    link = tmp_path / "o.png"
    link.symlink_to(tmp_path / "gone" / "o.png")
    r = run("render", shader, "-o", str(link), "--size", "2x2")
    assert (r.exit_code, r.output) == (1, (
        f"{link}: error: cannot write: it is a symlink to {tmp_path / 'gone' / 'o.png'}, and "
        f"folder {tmp_path / 'gone'} does not exist\n"))
    assert listing(tmp_path) == ["o.png", "s.glsl"] and link.is_symlink()


def test_a_loop_of_symlinks_is_one_line(shader, tmp_path):
    (tmp_path / "a.png").symlink_to("b.png")
    (tmp_path / "b.png").symlink_to("a.png")
    r = run("render", shader, "-o", str(tmp_path / "a.png"), "--size", "2x2")
    assert (r.exit_code, r.output) == (1, f"{tmp_path / 'a.png'}: error: cannot write: a loop "
                                          "of symlinks\n")


def test_a_symlink_to_a_folder_is_still_refused(shader, tmp_path):
    (tmp_path / "d").mkdir()
    (tmp_path / "o.png").symlink_to(tmp_path / "d")
    r = run("render", shader, "-o", str(tmp_path / "o.png"), "--size", "2x2")
    assert (r.exit_code, r.output) == (1, f"{tmp_path / 'o.png'}: error: cannot write: is a "
                                          "directory\n")
    assert listing(tmp_path / "d") == []


def test_a_symlink_to_an_input_is_refused_like_the_input(tmp_path):
    s = tmp_path / "s.glsl"
    s.write_text(FLAT)
    (tmp_path / "o.png").symlink_to(s)
    r = run("render", str(s), "-o", str(tmp_path / "o.png"), "--size", "2x2")
    assert (r.exit_code, r.output.splitlines()[-1]) == (
        2, f"Error: -o {tmp_path / 'o.png'} would overwrite {s}, which this render reads; "
           "choose another output")
    # a frame of a sequence that is a link to the shader, and a --save-state file
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "f1.png").symlink_to(s)
    r = run("render", str(s), "-o", str(tmp_path / "out" / "f%d.png"), "--frames", "3")
    assert r.exit_code == 2 and f"would overwrite {s}, which this render reads" in r.output
    assert listing(tmp_path / "out") == ["f1.png"]
    gol = Path(SOUND).parent / "game-of-life"
    r = run("render", str(gol), "-o", str(tmp_path / "g.png"), "--size", "8x8",
            "--save-state", str(gol / "image.glsl"))
    assert r.exit_code == 2 and "--save-state" in r.output and "which this render reads" in r.output
    assert s.read_text() == FLAT
    (tmp_path / "st").symlink_to(tmp_path / "g.png")
    r = run("render", str(gol), "-o", str(tmp_path / "g.png"), "--size", "8x8",
            "--save-state", str(tmp_path / "st"))
    assert (r.exit_code, r.output.splitlines()[-1]) == (
        2, f"Error: -o {tmp_path / 'g.png'} and --save-state {tmp_path / 'st'} are the same "
           "file; choose another for one of them")


def test_save_state_is_written_through_a_symlink(tmp_path):
    gol = str(Path(SOUND).parent / "game-of-life")
    r = run("render", gol, "-o", str(tmp_path / "a.png"), "--size", "8x8", "--frame", "2",
            "--save-state", str(tmp_path / "plain.state"))
    assert r.exit_code == 0, r.output
    (tmp_path / "keep").mkdir()
    (tmp_path / "link.state").symlink_to(tmp_path / "keep" / "s.state")
    r = run("render", gol, "-o", str(tmp_path / "b.png"), "--size", "8x8", "--frame", "2",
            "--save-state", str(tmp_path / "link.state"))
    assert r.exit_code == 0, r.output
    assert (tmp_path / "link.state").is_symlink()
    assert (tmp_path / "keep" / "s.state").read_bytes() == (tmp_path / "plain.state").read_bytes()


def test_a_sequence_through_a_linked_folder_and_linked_frames(tmp_path):
    """A pattern's folder that is a symlink is followed (the frames land in the folder it
    leads to); a frame's own name that is a symlink is written through, as a still is."""
    m = tmp_path / "m.glsl"
    m.write_text(MOVING)
    r = run("render", str(m), "-o", str(tmp_path / "plain" / "f%d.png"), "--size", "4x2",
            "--frames", "3")
    assert r.exit_code == 0, r.output
    (tmp_path / "store").mkdir()
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "frames").symlink_to("store")
    (tmp_path / "store" / "f1.png").symlink_to(tmp_path / "elsewhere" / "one.png")
    r = run("render", str(m), "-o", str(tmp_path / "frames" / "f%d.png"), "--size", "4x2",
            "--frames", "3")
    assert r.exit_code == 0, r.output
    assert (tmp_path / "frames").is_symlink() and (tmp_path / "store" / "f1.png").is_symlink()
    assert listing(tmp_path / "store") == ["f0.png", "f1.png", "f2.png"]
    assert listing(tmp_path / "elsewhere") == ["one.png"]
    plain = tmp_path / "plain"
    assert (tmp_path / "store" / "f0.png").read_bytes() == (plain / "f0.png").read_bytes()
    assert (tmp_path / "elsewhere" / "one.png").read_bytes() == (plain / "f1.png").read_bytes()


def test_the_lock_is_beside_the_file_a_link_leads_to(shader, tmp_path):
    (tmp_path / "real").mkdir()
    (tmp_path / "real" / "o.png").write_bytes(b"")
    (tmp_path / "o.png").symlink_to(tmp_path / "real" / "o.png")
    (tmp_path / "dir").symlink_to("real")
    with files.output_lock(tmp_path / "o.png"):
        assert listing(tmp_path / "real") == [".o.png.lock", "o.png"]
        for other in (tmp_path / "real" / "o.png", tmp_path / "dir" / "o.png"):
            r = run("render", shader, "-o", str(other), "--size", "2x2")
            assert r.exit_code == 1 and "another render (process" in r.output, r.output
    with files.output_lock(tmp_path / "dir" / "f%04d.png"):  # a pattern: its folder resolved
        assert ".f%04d.png.lock" in listing(tmp_path / "real")
        r = run("render", shader, "-o", str(tmp_path / "real" / "f%04d.png"), "--frames", "2")
        assert r.exit_code == 1 and "another render (process" in r.output
    assert listing(tmp_path / "real") == ["o.png"]


# --- the memory an output needs is capped ---------------------------------------------------

GRADIENT = "void mainImage(out vec4 c, in vec2 f) { c = vec4(f / iResolution.xy, 0.5, 1.0); }\n"


@pytest.fixture
def gradient(tmp_path):
    p = tmp_path / "g.glsl"
    p.write_text(GRADIENT)
    return str(p)


def test_a_still_over_the_memory_cap_is_refused_and_pointed_at_tile(gradient, tmp_path,
                                                                    monkeypatch):
    # 512x512 RGBA8: 1 MiB a copy, 6 copies (4 in the GL worker, 2 writing); 256x256 tiles:
    # 1.5 MiB for a tile and 1 MiB for the band of rows it is written from
    monkeypatch.setenv("SHADERTOY_MAX_OUTPUT_BYTES", "3M")
    out = tmp_path / "o.png"
    r = run("render", gradient, "-o", str(out), "--size", "512x512")
    assert (r.exit_code, r.output.splitlines()[-1]) == (2, (
        "Error: this 512x512 .png still needs about 6 MiB of memory to draw and write, over "
        "the 3 MiB cap ($SHADERTOY_MAX_OUTPUT_BYTES): --tile 256x256 draws it in pieces and "
        "streams its rows in about 2.5 MiB; or raise the cap"))
    assert listing(tmp_path) == ["g.glsl"]  # nothing written, no lock
    r = run("render", gradient, "-o", str(out), "--size", "512x512", "--tile", "256x256")
    assert r.exit_code == 0, r.output
    monkeypatch.delenv("SHADERTOY_MAX_OUTPUT_BYTES")
    r = run("render", gradient, "-o", str(tmp_path / "whole.png"), "--size", "512x512")
    assert r.exit_code == 0, r.output
    assert out.read_bytes() == (tmp_path / "whole.png").read_bytes()  # the advice holds


def test_ssaa_and_float_multiply_what_an_output_needs(gradient, tmp_path, monkeypatch):
    monkeypatch.setenv("SHADERTOY_MAX_OUTPUT_BYTES", "100K")
    r = run("render", gradient, "-o", str(tmp_path / "o.png"), "--size", "64x36")
    assert r.exit_code == 0, r.output  # 54 KiB
    r = run("render", gradient, "-o", str(tmp_path / "o.exr"), "--size", "64x36")
    assert r.exit_code == 2 and "this 64x36 .exr still needs about 216 KiB" in r.output
    r = run("render", gradient, "-o", str(tmp_path / "s.png"), "--size", "64x36", "--ssaa", "2")
    # 4 x 2304 pixels x 4 bytes x 6 copies, and 64 bytes a pixel filtered down
    assert r.exit_code == 2 and "this 64x36 .png still at --ssaa 2 needs about 360 KiB" in r.output
    assert listing(tmp_path) == ["g.glsl", "o.png"]


@pytest.mark.parametrize("name, what", [("o.gif", "GIF"), ("o.mp4", "video"),
                                        ("f%02d.png", ".png sequence")])
def test_an_animation_over_the_cap_is_refused(gradient, tmp_path, monkeypatch, name, what):
    monkeypatch.setenv("SHADERTOY_MAX_OUTPUT_BYTES", "64K")
    r = run("render", gradient, "-o", str(tmp_path / name), "--size", "64x36", "--frames", "2")
    assert r.exit_code == 2
    line = r.output.splitlines()[-1]
    assert line.startswith(f"Error: this 64x36 {what} needs about ") and line.endswith(
        "over the 64 KiB cap ($SHADERTOY_MAX_OUTPUT_BYTES): make it smaller (--size) or "
        "raise the cap")
    assert listing(tmp_path) == ["g.glsl"]


@pytest.mark.parametrize("value", ["lots", "0", "-5M"])
def test_a_bad_output_cap_is_a_usage_error(gradient, tmp_path, monkeypatch, value):
    monkeypatch.setenv("SHADERTOY_MAX_OUTPUT_BYTES", value)
    r = run("render", gradient, "-o", str(tmp_path / "o.png"), "--size", "8x8")
    assert r.exit_code == 2 and "$SHADERTOY_MAX_OUTPUT_BYTES" in r.output
    assert listing(tmp_path) == ["g.glsl"]


def test_the_default_cap_refuses_a_16k_exr_and_names_a_tile_that_fits(gradient, tmp_path):
    r = run("render", gradient, "-o", str(tmp_path / "o.exr"), "--size", "16384x16384")
    assert (r.exit_code, r.output.splitlines()[-1]) == (2, (
        "Error: this 16384x16384 .exr still needs about 24 GiB of memory to draw and write, "
        "over the 8 GiB cap ($SHADERTOY_MAX_OUTPUT_BYTES): --tile 4096x4096 draws it in "
        "pieces and streams its rows in about 3.5 GiB; or raise the cap"))
    assert listing(tmp_path) == ["g.glsl"]


@pytest.mark.parametrize("args", [
    ["render", "{shader}", "-o", "{tmp}/x.png", "--size", "4x4"],  # the list of files written
    ["chapters"], ["render", "--help"], ["export", "{folder}", "-o", "{tmp}/s.json"],
])
def test_stdout_on_a_full_disk_is_one_line(shader, tmp_path, args):
    """Found by the issue 12 audit: `-o - > /dev/full` was one line, but any other output to
    stdout (the files a render wrote, `chapters`, `--help`, `export -o -`) on a full disk
    was an OSError traceback."""
    folder = tmp_path / "f"
    folder.mkdir()
    (folder / "image.glsl").write_text(Path(shader).read_text())
    argv = [a.format(shader=shader, tmp=tmp_path, folder=folder) for a in args]
    with open("/dev/full", "w") as full:
        p = subprocess.run([sys.executable, "-m", "shadertoy_cli", *argv], stdout=full,
                           stderr=subprocess.PIPE, text=True, timeout=120, cwd=tmp_path)
    assert "Traceback" not in p.stderr, p.stderr
    assert p.stderr.strip().splitlines()[-1] == (
        "error: cannot write to standard output: No space left on device"), p.stderr
    assert p.returncode == 1
