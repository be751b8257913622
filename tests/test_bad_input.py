"""The standing bad-input harness: a table of hostile command lines (issue 12).

Each case gives the command, the exit code it must end with and the first line of its message
(the first line of stderr that is not click's usage preamble; a trailing ``...`` matches a
prefix). Every case also holds, without saying so:

- no Python traceback, and no exception escaping the command;
- the case's folder (``{t}``) is left exactly as it was: every file byte-identical, every link
  and FIFO still there, nothing new (no output, no temporary file, no lock) - so an output a
  case names must stay absent. ``changes`` lists what a case may write.

Cases run in this process (click's runner), except those with ``env`` or ``isolate``: they
run as a real process (with those variables: caps set low so no case needs gigabytes), its
address space limited to 2 GiB and its time to 90 s, so that a case that regresses (a FIFO
read that blocks, /dev/zero read into memory) fails instead of hanging the suite or filling the
machine. In-process cases get a 60 s alarm. ``{t}`` is the case's folder, ``{shaders}`` the
repository's ``shaders/``. Add a row for every bad input found.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import stat
import subprocess
import sys
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from shadertoy_cli.cli import cli
from shadertoy_cli.media.output import write_still
from shadertoy_cli.media.textures import write_volume

ROOT = Path(__file__).resolve().parent.parent
SHADERS = ROOT / "shaders"
SITE = Path(__file__).parent / "site_json_fixtures"
OK = "void mainImage(out vec4 c, in vec2 f) { c = vec4(f.x / iResolution.x, 0.5, 0.2, 1.0); }\n"
TEX = "void mainImage(out vec4 c, in vec2 f) { c = texture(iChannel0, vec2(0.5)); }\n"
VOL = "void mainImage(out vec4 c, in vec2 f) { c = texture(iChannel0, vec3(0.5)); }\n"


@dataclass(frozen=True)
class Bad:
    id: str
    args: tuple[str, ...]
    code: int
    first: str
    env: dict[str, str] | None = None
    stdin: bytes | None = None
    cwd: str | None = None  # relative to {t}
    changes: tuple[str, ...] = ()
    patch: dict[str, object] = field(default_factory=dict)  # "module:attr" -> value
    isolate: bool = False  # run as a process with bounded memory and time


def bad(id: str, *args: str, code: int = 1, first: str, **kw) -> Bad:
    return Bad(id, args, code, first, **kw)


NAN = "must be a finite number, got nan"
USAGE = 2
CASES = [
    # --- import: data loss and exposure (items 1, 2) --------------------------------------
    bad("import --force onto a home folder", "import", "{t}/s.json", "{t}/home", "--force",
        first="{t}/home: error: --force replaces only a shader folder (pass files, "
              "shadertoy.toml and the media an import wrote), and this one holds photos/; ..."),
    bad("import --force onto the current directory", "import", "s.json", ".", "--force",
        cwd=".", first=".: error: --force will not replace the current directory or a folder "
                       "holding it"),
    bad("import --force onto a folder with a stray file", "import", "{t}/s.json", "{t}/shader",
        "--force", first="{t}/shader: error: --force replaces only a shader folder (pass "
                         "files, shadertoy.toml and the media an import wrote), and this one "
                         "holds notes.txt; ..."),
    bad("import --media symlink to a secret", "import", "{t}/multi.json", "{t}/o", "--media",
        "{t}/evil", first=f"{{t}}/evil/{'3083c722c0c738cad0f468383167a0d246f91af2bfa373e9c5c094fb8c8413e0.png'}"
                          ": error: leads to {t}/secret, outside the --media folder {t}/evil; "
                          "refused (copy the file into it instead)"),
    bad("import --media a text file named .png", "import", "{t}/multi.json", "{t}/o", "--media",
        "{t}/fake", first=f"{{t}}/fake/{'3083c722c0c738cad0f468383167a0d246f91af2bfa373e9c5c094fb8c8413e0.png'}"
                          ": error: is not the image it is bound as: cannot read image: ..."),
    bad("import from a FIFO with no writer", "import", "{t}/fifo", "{t}/o",
        patch={"shadertoy_cli.media.reading:STREAM_IDLE_S": 0.2},
        isolate=True, first="{t}/fifo: error: cannot read the pipe: no data in 0.2 s (is anything writing "
              "to it?)"),
    bad("import - with nothing on stdin", "import", "-", "{t}/o", stdin=b"",
        first="<stdin>: error: empty file, not the site's JSON"),
    bad("import NaN", "import", "{t}/nan.json", "{t}/o",
        first="{t}/nan.json: error: invalid JSON: NaN is not a JSON number"),
    bad("import a directory", "import", "{t}/home", "{t}/o",
        first="{t}/home: error: is a directory, not a JSON file"),
    # --- a Sound-only folder cannot make a picture (item 3) -------------------------------
    bad("Sound-only folder to an existing PNG", "render", "{t}/sound", "-o", "{t}/keep.png",
        first="{t}/sound: error: has no Image pass (image.glsl), so there is no picture to "
              "write; render its Sound pass to a .wav"),
    bad("Sound-only folder to a GIF", "render", "{t}/sound", "-o", "{t}/x.gif", "--frames", "2",
        first="{t}/sound: error: has no Image pass (image.glsl), so there is no picture to "
              "write; render its Sound pass to a .wav"),
    bad("no Sound pass to a WAV", "render", "{t}/ok.glsl", "-o", "{t}/x.wav",
        first="{t}/ok.glsl: error: has no Sound pass (sound.glsl), so there is no sound to "
              "write"),
    # --- unbounded resources (items 4-6) ----------------------------------------------------
    bad("volume symlinked to /dev/zero", "render", "{t}/zero", "-o", "{t}/x.png",
        isolate=True, first="{t}/zero/shadertoy.toml:2: error: path 'v.bin' leads (through a symlink) to "
              "/dev/zero, outside the shader folder; copy the file into the folder"),
    bad("volume 3 GB with a 2x2x2 header", "render", "{t}/sparse", "-o", "{t}/x.png",
        "--size", "2x2", isolate=True, first="{t}/sparse/v.bin: error: volume file is longer than its header "
                               "says: its 2x2x2 header announces 8 bytes of voxels, the file "
                               "holds 3221225452"),
    bad("volume over the cap from the environment", "render", "{t}/vol", "-o", "{t}/x.png",
        "--size", "2x2", env={"SHADERTOY_MAX_INPUT_BYTES": "1K"},
        first="{t}/vol/v.bin: error: a 8x8x8 volume of 4 channels decodes to 2048 bytes, over "
              "the 1 KiB an input may take (set $SHADERTOY_MAX_INPUT_BYTES to allow more)"),
    bad("texture over the cap from the environment", "render", "{t}/tex", "-o", "{t}/x.png",
        "--size", "2x2", env={"SHADERTOY_MAX_INPUT_BYTES": "512"},
        first="{t}/tex/t.png: error: a 16x16 image of 4 channels decodes to 1024 bytes, over "
              "the 512 bytes an input may take (set $SHADERTOY_MAX_INPUT_BYTES to allow more)"),
    bad("a FIFO as a texture", "render", "{t}/fifotex", "-o", "{t}/x.png", "--size", "2x2",
        isolate=True, first="{t}/fifotex/t.png: error: cannot read image: a FIFO (named pipe), not a regular "
              "file"),
    bad("a FIFO as --stand-in", "render", "{t}/cam", "-o", "{t}/x.png", "--stand-in",
        "{t}/fifo", isolate=True, first="{t}/fifo: error: cannot read the --stand-in image: a FIFO (named "
                          "pipe), not a regular file"),
    bad("a corrupt texture", "render", "{t}/corrupt", "-o", "{t}/x.png", "--size", "2x2",
        first="{t}/corrupt/t.png: error: cannot read image: ..."),
    bad("history of 30,000,001 frames", "render", "{shaders}/game-of-life", "-o", "{t}/x.png",
        "--frame", "30000000", code=USAGE,
        first="Error: {shaders}/game-of-life: frame 30000000 (iTime 500000 s at 60 fps) of a "
              "shader with buffers needs 30000001 frames simulated from frame 0; at most 100000 "
              "(iTime 1666.65 s at this fps; --save-state and --resume-state go further in "
              "steps)"),
    bad("WAV of a million seconds", "render", "{t}/sound", "-o", "{t}/x.wav", "--duration",
        "1e6", code=USAGE, first="Error: --duration must be a finite number more than 0 and "
                                 "at most 3600, got 1e+06"),
    bad("WAV --start (ignored, exit 0, before)", "render", "{t}/sound", "-o", "{t}/x.wav",
        "--start", "1e308", "--duration", "1", code=USAGE,
        first="Error: a .wav output takes --duration (seconds of sound from 0 s), not --time/"
              "--start/..."),
    bad("video whose Sound pass track would run past an hour", "render", "{shaders}/sound", "-o",
        "{t}/x.mp4", "--start", "30000", "--frames", "2", "--size", "8x8", code=USAGE,
        first="Error: the video's sound track is its Sound pass drawn from 0 s to 30000.1 s, "
              "over the 3600 s a Sound pass may give; add --no-audio, or --audio FILE"),
    bad("--motion-blur past the frame bound", "render", "{t}/ok.glsl", "-o", "{t}/x.gif",
        "--frames", "50000", "--fps", "50", "--motion-blur", "3", code=USAGE,
        first="Error: --motion-blur 3 draws 3 sub-frames for each of 50000 frames, 150000 in "
              "all; one render draws at most 100000 (give fewer frames or sub-frames)"),
    bad("WAV of no samples", "render", "{t}/sound", "-o", "{t}/x.wav", "--duration", "1e-9",
        code=USAGE, first="Error: --duration 1e-09 s is less than one sample at 44100 Hz"),
    bad("--resume-state a FIFO", "render", "{shaders}/game-of-life", "-o", "{t}/x.png",
        "--size", "8x8", "--resume-state", "{t}/fifo", isolate=True,
        first="{t}/fifo: error: cannot read the state file: a FIFO (named pipe), not a regular "
              "file"),
    bad("--resume-state /dev/zero", "render", "{shaders}/game-of-life", "-o", "{t}/x.png",
        "--size", "8x8", "--resume-state", "/dev/zero", isolate=True,
        first="/dev/zero: error: cannot read the state file: a character device, not a regular "
              "file"),
    bad("--resume-state whose buffer claims 4 GiB (a zip bomb)", "render",
        "{shaders}/game-of-life", "-o", "{t}/x.png", "--size", "8x8", "--resume-state",
        "{t}/bomb.state", isolate=True,
        first="{t}/bomb.state: error: not a usable simulation state: buffer_a is "
              "float32[16384, 16384, 4], expected float32[8, 8, 4]"),
    bad("golden.toml that is /dev/zero", "golden", "check", "/dev/zero", code=USAGE,
        isolate=True, first="/dev/zero: error: cannot read: a character device, not a regular file"),
    # --- NaN, infinity, ranges (items 10, 11) --------------------------------------------------
    *[bad(f"{opt} {v}", "render", "{t}/ok.glsl", "-o", "{t}/x" + ext, opt, v, *more,
          code=USAGE, first=f"Error: Invalid value for '{opt}': {opt} {msg}")
      for opt, v, ext, more, msg in [
          ("--time", "nan", ".png", (), NAN), ("--time", "inf", ".png", (), NAN.replace(
              "nan", "inf")),
          ("--fps", "nan", ".png", (), NAN), ("--fps", "1e308", ".png", (),
                                              "must be at most 1000, got 1e+308"),
          ("--fps", "0", ".png", (), "must be > 0, got 0"),
          ("--timeout", "nan", ".png", (), NAN),
          ("--timeout", "1e308", ".png", (), "must be at most 86400, got 1e+308"),
          ("--compile-timeout", "inf", ".png", (), NAN.replace("nan", "inf")),
          ("--start", "inf", ".gif", ("--frames", "2"), NAN.replace("nan", "inf")),
          ("--duration", "nan", ".gif", (), NAN),
          ("--frame", "2147483648", ".png", (), "must be at most 2147483647, got 2147483648"),
          ("--frames", "100001", ".gif", (), "must be at most 100000, got 100001"),
      ]],
    bad("--mouse nan,inf", "render", "{t}/ok.glsl", "-o", "{t}/x.png", "--mouse", "nan,inf",
        code=USAGE, first="Error: Invalid value for '--mouse': 'nan,inf': iMouse values must be "
                          "finite numbers (at most 3.4e38 in size, as a float uniform holds)"),
    bad("--time beyond int32 iFrame", "render", "{t}/ok.glsl", "-o", "{t}/x.png", "--time",
        "4e7", code=USAGE, first="Error: --time 4e+07 at 60 fps gives iFrame 2400000000, beyond "
                                 "what a GLSL int holds (2147483647)"),
    bad("--time 1e308 (t x fps overflows)", "render", "{t}/ok.glsl", "-o", "{t}/x.png", "--time",
        "1e308", code=USAGE, first="Error: --time 1e+308 at 60 fps gives iFrame inf, beyond what "
                                   "a GLSL int holds (2147483647)"),
    bad("--start 1e308 of a GIF", "render", "{t}/ok.glsl", "-o", "{t}/x.gif", "--start", "1e308",
        "--frames", "2", code=USAGE,
        first="Error: --start 1e+308 at 30 fps gives iFrame inf, beyond what a GLSL int holds "
              "(2147483647)"),
    bad("--time 1e308 at 0.001 fps: the iFrame said briefly", "render", "{t}/ok.glsl", "-o",
        "{t}/x.png", "--time", "1e308", "--fps", "0.001", code=USAGE,
        first="Error: --time 1e+308 at 0.001 fps gives iFrame 1e+305, beyond what a GLSL int "
              "holds (2147483647)"),
    bad("--duration 1e300 at 0.002 fps: the count said briefly", "render", "{t}/ok.glsl", "-o",
        "{t}/x.gif", "--duration", "1e300", "--fps", "0.002", code=USAGE,
        first="Error: 1e+300 s at 0.002 fps is 2e+297 frames; an animation has at most 100000"),
    bad("--date too late for iTime", "render", "{t}/ok.glsl", "-o", "{t}/x.png", "--date",
        "9999-12-31T23:59:59", "--time", "100", code=USAGE,
        first="Error: --date 9999-12-31T23:59:59 plus iTime 100 s is past the year 9999 (iDate "
              "advances with iTime)"),
    bad("--fps 0.0001", "render", "{t}/ok.glsl", "-o", "{t}/x.png", "--fps", "0.0001",
        code=USAGE, first="Error: --fps must be a finite number at least 0.001 and at most "
                          "1000, got 0.0001"),
    bad("GIF at 0.001 fps", "render", "{t}/ok.glsl", "-o", "{t}/x.gif", "--fps", "0.001",
        "--frames", "2", code=USAGE,
        first="Error: --fps 0.001 is too slow for a GIF: a GIF shows one frame for at most "
              "655.35 s; use --fps 0.0016 or more"),
    bad("GIF at 60 fps", "render", "{t}/ok.glsl", "-o", "{t}/x.gif", "--fps", "60",
        code=USAGE, first="Error: --fps 60 is too fast for a GIF: ..."),
    bad("golden times = [inf]", "golden", "check", "{t}/golden", code=USAGE,
        first="{t}/golden/golden.toml:4: error: [[case]] 1 ('x'): times must be a list of "
              "iTime values from 0 to 2.14748e+06, got [inf]"),
    bad("golden --timeout nan", "golden", "check", "{t}/golden", "--timeout", "nan",
        code=USAGE, first="Error: Invalid value for '--timeout': --timeout " + NAN),
    # --- output names (item 12) --------------------------------------------------------------
    bad("pattern with %s", "render", "{t}/ok.glsl", "-o", "{t}/f%04d%s.png", "--frames", "2",
        code=USAGE, first="Error: '{t}/f%04d%s.png': a frame-sequence pattern takes exactly "
                          "one integer field like %04d in its file name (write %% for a literal "
                          "%)"),
    bad("pattern with two fields", "render", "{t}/ok.glsl", "-o", "{t}/f%04d%04d.png",
        code=USAGE, first="Error: '{t}/f%04d%04d.png': a frame-sequence pattern takes ..."),
    # --- --state-every (issue 15): the states' pattern and where they apply -----------------
    *[bad(f"--state-every {why}", "render", shader, "-o", "{t}/f%03d.png", "--size", "16x9",
          "--frames", "0:4", *more, code=USAGE, first=msg)
      for why, shader, more, msg in [
          ("0", "{shaders}/game-of-life", ("--state-every", "0", "--save-state",
                                            "{t}/s%03d.npz"),
           "Error: --state-every must be at least 1 (a state every N frames), got 0"),
          ("-3", "{shaders}/game-of-life", ("--state-every", "-3", "--save-state",
                                             "{t}/s%03d.npz"),
           "Error: --state-every must be at least 1 (a state every N frames), got -3"),
          ("without --save-state", "{shaders}/game-of-life", ("--state-every", "2"),
           "Error: --state-every N writes a state every N frames to --save-state's pattern: "
           "add --save-state state-%06d.npz"),
          ("with a plain --save-state", "{shaders}/game-of-life",
           ("--state-every", "2", "--save-state", "{t}/s.npz"),
           "Error: --state-every needs --save-state with one integer field for the frame "
           "number, like state-%06d.npz; '{t}/s.npz' has none"),
          ("with two fields", "{shaders}/game-of-life",
           ("--state-every", "2", "--save-state", "{t}/s%03d-%03d.npz"),
           "Error: '{t}/s%03d-%03d.npz': a frame-sequence pattern takes exactly one integer "
           "field like %04d in its file name (write %% for a literal %)"),
          ("missing, a --save-state pattern", "{shaders}/game-of-life",
           ("--save-state", "{t}/s%03d.npz"),
           "Error: --save-state {t}/s%03d.npz: a file name with an integer field is for a "
           "state every N frames; add --state-every N, or give a plain file name"),
          ("for a shader without buffers", "{t}/ok.glsl",
           ("--state-every", "2", "--save-state", "{t}/s%03d.npz"),
           "Error: --state-every: {t}/ok.glsl has no buffers, so there is no state to carry: "
           "every frame stands alone (render any range directly with --frames A:B)"),
          ("on a farm", "{shaders}/game-of-life",
           ("--state-every", "2", "--save-state", "{t}/s%03d.npz", "--workers", "1"),
           "Error: --state-every is not split across a farm yet: write the states without "
           "--cluster/--workers, then render the segments from them"),
      ]],
    bad("a 256-byte name", "render", "{t}/ok.glsl", "-o", "{t}/" + "a" * 252 + ".png",
        first="{t}/" + "a" * 252 + ".png: error: cannot write: the file name is 256 bytes "
              "long; the file system allows at most 255"),
    bad("-o under a 256-byte folder name", "render", "{t}/ok.glsl", "-o",
        "{t}/" + "g" * 256 + "/x.png",
        first="{t}/" + "g" * 256 + ": error: file name too long (a name in a path is at most "
              "255 bytes, a path at most 4095)"),
    bad("--save-state under a 256-byte folder name", "render", "{shaders}/game-of-life", "-o",
        "{t}/x.png", "--size", "8x8", "--save-state", "{t}/" + "g" * 256 + "/s.state",
        first="{t}/" + "g" * 256 + ": error: file name too long (a name in a path is at most "
              "255 bytes, a path at most 4095)"),
    bad("a shader of a 256-byte name", "render", "{t}/" + "g" * 256 + ".glsl", "-o", "{t}/x.png",
        first="{t}/" + "g" * 256 + ".glsl: error: file name too long (a name in a path is at "
              "most 255 bytes, a path at most 4095)"),
    bad("import into a 256-byte folder name", "import", "{t}/s.json", "{t}/" + "g" * 256,
        first="{t}/" + "g" * 256 + ": error: file name too long (a name in a path is at most "
              "255 bytes, a path at most 4095)"),
    bad("-o onto the shader file", "render", "{t}/img.png", "-o", "{t}/img.png", code=USAGE,
        first="Error: -o {t}/img.png would overwrite {t}/img.png, which this render reads; "
              "choose another output"),
    bad("-o onto a texture the shader reads", "render", "{t}/tex", "-o", "{t}/tex/t.png",
        code=USAGE, first="Error: -o {t}/tex/t.png would overwrite {t}/tex/t.png, which this "
                          "render reads; choose another output"),
    bad("-o a character device", "render", "{t}/ok.glsl", "-o", "{t}/null.png",
        isolate=True, first="{t}/null.png: error: cannot write: is a character device, not a regular file; "
              "refusing to replace it (-o - writes to standard output)"),
    bad("-o a directory", "render", "{t}/ok.glsl", "-o", "{t}/dir.png",
        first="{t}/dir.png: error: cannot write: is a directory"),
    bad("-o under a file", "render", "{t}/ok.glsl", "-o", "{t}/keep.png/sub/x.png",
        first="{t}/keep.png/sub/x.png: error: cannot write: cannot make folder "
              "{t}/keep.png/sub: {t}/keep.png is not a directory"),
    bad("unknown extension", "render", "{t}/ok.glsl", "-o", "{t}/x.bmp", code=USAGE,
        first="Error: unknown output extension '.bmp' in '{t}/x.bmp' (use one of ..."),
    bad("contact sheet as BMP", "chapters", "sheet", "-o", "{t}/x.bmp", code=USAGE,
        first="Error: '{t}/x.bmp': a contact sheet is a PNG or JPEG (.png, .jpg, .jpeg), not "
              ".bmp"),
    bad("export onto its own image.glsl", "export", "{t}/shader", "-o",
        "{t}/shader/image.glsl", code=USAGE,
        first="Error: -o {t}/shader/image.glsl would overwrite {t}/shader/image.glsl, a file "
              "of the folder being exported; choose another output"),
    # --- shaders and folders that are not what they seem --------------------------------------
    bad("a FIFO as image.glsl", "render", "{t}/fifopass", "-o", "{t}/x.png",
        isolate=True, first="{t}/fifopass/image.glsl: error: cannot read: a FIFO (named pipe), not a regular "
              "file"),
    bad("a FIFO shader", "render", "{t}/fifo", "-o", "{t}/x.png",
        isolate=True, first="{t}/fifo: error: not a regular file or folder"),
    bad("a missing shader", "render", "{t}/none.glsl", "-o", "{t}/x.png",
        first="{t}/none.glsl: error: no such file, shader folder or chapter (see `shadertoy "
              "chapters`)"),
    bad("[script] mouse that is not a list (found by tests/test_fuzz.py)", "render",
        "{t}/script", "-o", "{t}/x.png",
        first="{t}/script/shadertoy.toml:2: error: [script] mouse must be a list like "
              "[[frame, x, y, down], ...]"),
    bad("lint a FIFO", "lint", "{t}/fifo",
        isolate=True, first="0 shaders checked: 1 error, 0 warnings"),
]


def _setup(t: Path) -> None:
    """The folder every case starts from."""
    (t / "ok.glsl").write_text(OK)
    (t / "img.png").write_text(OK)  # GLSL in a file named like an image
    write_still(t / "keep.png", np.full((4, 4, 4), (10, 20, 30, 255), np.uint8))
    (t / "sound").mkdir()
    shutil.copy(SHADERS / "sound" / "sound.glsl", t / "sound" / "sound.glsl")
    shutil.copy(SITE / "sound_media.json", t / "s.json")
    shutil.copy(SITE / "multipass_api.json", t / "multi.json")
    (t / "nan.json").write_text('{"Shader": {"renderpass": [{"channel": NaN}]}}')
    os.mkfifo(t / "fifo")
    (t / "home" / "photos").mkdir(parents=True)
    (t / "home" / "thesis.tex").write_text("years of work")
    (t / "home" / "photos" / "a.jpg").write_bytes(b"\xff\xd8\xff")
    (t / "shader").mkdir()
    (t / "shader" / "image.glsl").write_text(OK)
    (t / "shader" / "notes.txt").write_text("mine")
    tex_name = "3083c722c0c738cad0f468383167a0d246f91af2bfa373e9c5c094fb8c8413e0.png"
    (t / "secret").write_text("root:$6$hash")
    (t / "evil").mkdir()
    (t / "evil" / tex_name).symlink_to(t / "secret")
    (t / "fake").mkdir()
    (t / "fake" / tex_name).write_text("not a picture")
    for name, toml, code in [("zero", 'volume = "v.bin"', VOL), ("sparse", 'volume = "v.bin"', VOL),
                             ("vol", 'volume = "v.bin"', VOL), ("tex", 'texture = "t.png"', TEX),
                             ("fifotex", 'texture = "t.png"', TEX),
                             ("corrupt", 'texture = "t.png"', TEX),
                             ("cam", 'media = "webcam"', TEX)]:
        (t / name).mkdir()
        (t / name / "image.glsl").write_text(code)
        (t / name / "shadertoy.toml").write_text(f"[image]\niChannel0 = {{ {toml} }}\n")
    (t / "zero" / "v.bin").symlink_to("/dev/zero")
    write_volume(t / "sparse" / "v.bin", np.zeros((2, 2, 2, 1), np.uint8))
    with open(t / "sparse" / "v.bin", "r+b") as f:
        f.truncate(3 << 30)  # sparse: no disk is used
    write_volume(t / "vol" / "v.bin", np.zeros((8, 8, 8, 4), np.uint8))
    write_still(t / "tex" / "t.png", np.zeros((16, 16, 4), np.uint8))
    os.mkfifo(t / "fifotex" / "t.png")
    (t / "corrupt" / "t.png").write_bytes((t / "keep.png").read_bytes()[:40])
    (t / "fifopass").mkdir()
    os.mkfifo(t / "fifopass" / "image.glsl")
    (t / "golden").mkdir()
    (t / "golden" / "golden.toml").write_text(
        '[[case]]\nname = "x"\nshader = "../ok.glsl"\ntimes = [inf]\n')
    (t / "script").mkdir()
    (t / "script" / "image.glsl").write_text(OK)
    (t / "script" / "shadertoy.toml").write_text("[script]\nmouse = 1.5\n")
    _bomb_state(t / "bomb.state")
    (t / "null.png").symlink_to("/dev/null")
    (t / "dir.png").mkdir()


def _bomb_state(path: Path) -> None:
    """A state file of a few hundred bytes whose buffer_a announces 16384x16384 RGBA32F (4 GiB)
    and holds nothing: read whole, it was allocated before its shape was checked."""
    meta = {"format": "shadertoy-cli simulation state", "version": 1, "frame": 5, "width": 8,
            "height": 8, "fps": 60.0, "cube_size": 1024, "zero_init": True,
            "sources_sha256": "0" * 64, "buffers": {"Buffer A": "buffer_a"}}
    with zipfile.ZipFile(path, "w") as z:
        with z.open("meta.npy", "w") as f:
            np.lib.format.write_array(f, np.frombuffer(json.dumps(meta).encode(), np.uint8))
        with z.open("keyboard.npy", "w") as f:
            np.lib.format.write_array(f, np.zeros((3, 256), np.uint8))
        with z.open("buffer_a.npy", "w") as f:
            np.lib.format.write_array_header_1_0(
                f, {"descr": "<f4", "fortran_order": False, "shape": (16384, 16384, 4)})


#: what an isolated case runs: the CLI, with a test's patch of a module constant applied
_CHILD = """
import os, sys
if "_SHADERTOY_TEST_STREAM_IDLE_S" in os.environ:
    from shadertoy_cli.media import reading
    reading.STREAM_IDLE_S = float(os.environ["_SHADERTOY_TEST_STREAM_IDLE_S"])
from shadertoy_cli.cli import main
sys.argv = ["shadertoy", *sys.argv[1:]]
main()
"""


def _bounded() -> None:
    """In the child: at most 2 GiB of address space (a render needs well under 1 GiB)."""
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))


class _Hung(Exception):
    pass


@contextlib.contextmanager
def _alarm(seconds: int):
    """Fail an in-process case that blocks, instead of hanging the suite."""
    def ring(signum, frame):
        raise _Hung(f"the command hung (stopped after {seconds} s)")

    old = signal.signal(signal.SIGALRM, ring)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def _state(t: Path) -> dict[str, object]:
    """Every path under ``t``: a file's bytes, a link's target, or what else it is."""
    out: dict[str, object] = {}
    for p in sorted(t.rglob("*")):
        st = os.lstat(p)
        key = str(p.relative_to(t))
        if stat.S_ISLNK(st.st_mode):
            out[key] = ("link", os.readlink(p))
        elif stat.S_ISREG(st.st_mode):
            out[key] = ("file", st.st_size, p.read_bytes() if st.st_size < 1 << 20 else
                        st.st_mtime_ns)
        else:
            out[key] = ("other", stat.S_IFMT(st.st_mode))
    return out


def _message(stderr: str) -> str:
    """The first line of the message: click's "Usage:" / "Try ..." preamble skipped."""
    for line in stderr.splitlines():
        if line.strip() and not line.startswith(("Usage:", "Try '")):
            return line
    return ""


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input(case: Bad, tmp_path: Path, monkeypatch):
    t = tmp_path / "t"
    t.mkdir()
    _setup(t)  # afresh for each case (a copy would write out the sparse 3 GB file)
    fmt = {"t": str(t), "shaders": str(SHADERS)}
    args = [a.format(**fmt) for a in case.args]
    before = _state(t)
    if case.cwd is not None:
        monkeypatch.chdir(t / case.cwd)
    for target, value in case.patch.items():
        module, attr = target.split(":")
        monkeypatch.setattr(__import__(module, fromlist=[attr]), attr, value)
    if case.env is not None or case.isolate:
        env = {**os.environ, **(case.env or {})}
        for target, value in case.patch.items():  # a module constant, for the child
            assert target == "shadertoy_cli.media.reading:STREAM_IDLE_S"
            env["_SHADERTOY_TEST_STREAM_IDLE_S"] = str(value)
        try:
            p = subprocess.run([sys.executable, "-c", _CHILD, *args], capture_output=True,
                               text=True, timeout=90, env=env, cwd=os.getcwd(),
                               preexec_fn=_bounded,
                               input=None if case.stdin is None else case.stdin.decode())
        except subprocess.TimeoutExpired:
            pytest.fail("the command hung (killed after 90 s)")
        code, stderr, everything = p.returncode, p.stderr, p.stdout + p.stderr
    else:
        with _alarm(60):
            r = CliRunner().invoke(cli, args, input=case.stdin)
        assert r.exception is None or isinstance(r.exception, SystemExit), (
            f"an exception escaped: {r.exception!r}")
        code, stderr, everything = r.exit_code, r.stderr, r.output
    assert "Traceback" not in everything, everything
    want = case.first.format(**fmt)
    got = _message(stderr)
    if want.endswith("..."):
        assert got.startswith(want[:-3]), got
    else:
        assert got == want
    assert code == case.code, everything
    after = _state(t)
    for name in case.changes:
        before.pop(name, None)
        after.pop(name, None)
    assert after == before, "the case's folder changed"


def test_motion_blur_up_to_the_frame_bound_is_planned(tmp_path):
    """The bound counts sub-frames: 50,000 frames of 2 sub-frames are the 100,000 allowed."""
    from shadertoy_cli.render.job import RenderJob, resolve

    (tmp_path / "ok.glsl").write_text(OK)
    r = resolve(RenderJob(shader=str(tmp_path / "ok.glsl"), output=str(tmp_path / "x.gif"),
                          frames=50_000, fps=50, motion_blur=2))
    assert len(r.run) == r.run.outputs == 100_000
    assert [f.time for f in r.run.sent[:2]] == [0.25 / 50 / 2, 0.75 / 50 / 2]


def test_every_case_has_a_distinct_id():
    ids = [c.id for c in CASES]
    assert len(ids) == len(set(ids))


def test_the_fixture_json_is_what_the_cases_expect():
    data = json.loads((SITE / "multipass_api.json").read_text())
    srcs = [i.get("src") for rp in data["Shader"]["renderpass"] for i in rp["inputs"]]
    assert "/media/a/3083c722c0c738cad0f468383167a0d246f91af2bfa373e9c5c094fb8c8413e0.png" in srcs


def test_a_gl_worker_starts_with_the_parents_signals_blocked():
    """Found by this harness: a CLI that fails at once exits while its GL worker is starting;
    a SIGTERM reaching the worker before it had set its own dispositions ran the parent's
    handler there (cli/signals.py) and printed a "Signalled: 15" traceback. The worker now
    starts with SIGINT, SIGHUP and SIGTERM blocked and lets them in once its own are set."""
    code = """
import signal
from shadertoy_cli.render import worker

def report(conn, parent):  # in place of serve: what the child starts with
    conn.send(sorted(int(s) for s in signal.pthread_sigmask(signal.SIG_BLOCK, [])))

worker.serve = report
w = worker.Worker()
print(w.conn.recv())
w.proc.join(10)
print(sorted(int(s) for s in signal.pthread_sigmask(signal.SIG_BLOCK, [])))
"""
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=60)
    assert p.returncode == 0, p.stderr
    child, parent = (json.loads(line) for line in p.stdout.splitlines())
    assert {int(signal.SIGINT), int(signal.SIGHUP), int(signal.SIGTERM)} <= set(child)
    assert parent == []  # the parent's mask is given back
