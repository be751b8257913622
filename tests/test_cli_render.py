"""`shadertoy render` and `shadertoy info` through the CLI: outputs, exit codes, exact messages."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from shadertoy_cli.cli import cli
from shadertoy_cli.media.output import gif_delays_ms, read_image

SPLIT = """
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    // top half red, bottom half blue; the green channel counts frames
    bool top = fragCoord.y > iResolution.y * 0.5;
    fragColor = vec4(top ? 1.0 : 0.0, float(iFrame) / 255.0, top ? 0.0 : 1.0, 0.0);
}
"""
BRIGHT = "void mainImage(out vec4 c, in vec2 f) { c = vec4(2.5, f.x, -1.0, 1.0); }\n"
SITE_JSON = Path(__file__).parent / "site_json_fixtures"


def run(*args: str, input: bytes | None = None):
    return CliRunner().invoke(cli, list(args), input=input, catch_exceptions=False)


@pytest.fixture
def split(shader_file):
    return str(shader_file(SPLIT, "split.glsl"))


def test_png_is_written_top_row_first_with_alpha_one(split, tmp_path):
    out = tmp_path / "a.png"
    r = run("render", split, "-o", str(out), "--size", "8x4", "--frame", "7")
    assert r.exit_code == 0, r.output
    a = read_image(out)
    assert a.shape == (4, 8, 4) and a.dtype == np.uint8
    assert tuple(a[0, 0]) == (255, 7, 0, 255) and tuple(a[-1, 0]) == (0, 7, 255, 255)


def test_exr_keeps_floats_beyond_one(shader_file, tmp_path):
    out = tmp_path / "a.exr"
    r = run("render", str(shader_file(BRIGHT)), "-o", str(out), "--size", "4x2")
    assert r.exit_code == 0, r.output
    a = read_image(out)
    assert a.dtype == np.float32
    assert tuple(a[0, 1, :4]) == (2.5, 1.5, -1.0, 1.0)


def test_jpeg_is_written(split, tmp_path):
    out = tmp_path / "a.jpg"
    assert run("render", split, "-o", str(out), "--size", "16x16").exit_code == 0
    a = read_image(out)
    assert a.shape == (16, 16, 3) and a[0, 0, 0] > 240 and a[-1, 0, 2] > 240


def test_gif_frames_delays_and_loop(split, tmp_path):
    out = tmp_path / "a.gif"
    r = run("render", split, "-o", str(out), "--size", "8x8", "--fps", "30", "--frames", "6",
            "--start", "1")
    assert r.exit_code == 0, r.output
    delays = []
    greens = []
    with Image.open(out) as im:
        assert im.n_frames == 6 and im.info["loop"] == 0
        for i in range(im.n_frames):
            im.seek(i)
            delays.append(im.info["duration"])
            greens.append(im.convert("RGB").getpixel((0, 0))[1])
    assert delays == [30, 40, 30, 30, 40, 30]  # 30 fps in whole centiseconds, no drift
    assert sum(delays) == 200
    assert greens == [30, 31, 32, 33, 34, 35]  # iFrame = round(start*fps) + i


def test_gif_delays_keep_the_true_timeline():
    assert sum(gif_delays_ms(90, 30)) == 3000
    assert set(gif_delays_ms(50, 25)) == {40}


def test_sequence_pattern(split, tmp_path):
    pattern = tmp_path / "seq" / "f%03d.png"
    pattern.parent.mkdir()
    r = run("render", split, "-o", str(pattern), "--size", "4x4", "--frames", "3")
    assert r.exit_code == 0, r.output
    names = sorted(p.name for p in pattern.parent.iterdir())
    assert names == ["f000.png", "f001.png", "f002.png"]
    assert read_image(pattern.parent / "f002.png")[0, 0, 1] == 2


def test_stdout_png_and_raw_frames(split):
    r = CliRunner().invoke(cli, ["render", split, "-o", "-", "--size", "4x2"])
    assert r.exit_code == 0 and r.stdout_bytes.startswith(b"\x89PNG")
    r = CliRunner().invoke(cli, ["render", split, "-o", "-", "--size", "4x2", "--frames", "3"])
    assert r.exit_code == 0
    raw = np.frombuffer(r.stdout_bytes, np.uint8).reshape(3, 2, 4, 4)
    assert list(raw[:, 0, 0, 1]) == [0, 1, 2] and tuple(raw[0, 0, 0]) == (255, 0, 0, 255)


def test_same_inputs_give_byte_identical_png(split, tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    for out in (a, b):
        assert run("render", split, "-o", str(out), "--size", "16x8", "--time", "1.5").exit_code == 0
    assert a.read_bytes() == b.read_bytes()


# --- bad input ------------------------------------------------------------------------------

def test_compile_error_names_user_line_and_shows_it(shader_file, tmp_path):
    p = shader_file("void mainImage(out vec4 c, in vec2 f)\n{\n    float x = 1;\n    c = vec4(x);\n}\n")
    r = run("render", str(p), "-o", str(tmp_path / "x.png"))
    assert r.exit_code == 1
    assert r.output.splitlines() == [
        f"{p}:3:5: error: initializer of type int cannot be assigned to variable of type float",
        "        float x = 1;"]
    assert not (tmp_path / "x.png").exists()


def test_preprocessor_error_names_user_line_and_the_macro(shader_file, tmp_path):
    # Mesa's preprocessor, like WebGL2, rejects an undefined name in #if; it gives the end of
    # the directive as the column, so the column is the name's own
    p = shader_file("// q\n#if QUALITY\n#endif\nvoid mainImage(out vec4 c, in vec2 f) { c = vec4(1); }\n")
    r = run("render", str(p), "-o", str(tmp_path / "x.png"))
    assert r.exit_code == 1
    first, src = r.output.splitlines()
    assert first.startswith(f"{p}:2:5: error: ") and "QUALITY" in first, r.output
    assert src == "    #if QUALITY"


def test_missing_main_image_is_said_in_those_words(shader_file, tmp_path):
    p = shader_file("void mainImag(out vec4 c, in vec2 f) { c = vec4(1.0); }\n")
    r = run("render", str(p), "-o", str(tmp_path / "x.png"))
    assert r.exit_code == 1
    assert r.output.startswith(f"{p}: error: missing mainImage: the Image pass must define "
                               "`void mainImage(out vec4 fragColor, in vec2 fragCoord)`")
    p = shader_file("void mainImage(out vec4 c) { c = vec4(1.0); }\n", "b.glsl")
    r = run("render", str(p), "-o", str(tmp_path / "x.png"))
    assert r.exit_code == 1 and r.output.startswith(
        f"{p}:1:6: error: mainImage is declared wrongly: the site declares it as")


@pytest.mark.parametrize("args, message", [
    (["--size", "0x10"], "size 0x10 is out of range"),
    (["--size", "100000x10"], "out of range"),
    (["--size", "big"], "is not a size like 640x360"),
    (["--fps", "-5"], "--fps must be > 0, got -5"),
    (["--time", "1", "--frame", "3"], "give --time or --frame, not both"),
    (["--mouse", "1,2,3"], "is not X,Y or X,Y,CX,CY"),
    (["--date", "yesterday"], "is not a date like"),
])
def test_bad_options_are_usage_errors(split, tmp_path, args, message):
    r = run("render", split, "-o", str(tmp_path / "x.png"), *args)
    assert r.exit_code == 2 and message in r.output, r.output
    assert "Traceback" not in r.output


def test_gif_faster_than_browsers_play_is_refused(split, tmp_path):
    r = run("render", split, "-o", str(tmp_path / "x.gif"), "--fps", "60", "--frames", "2")
    assert r.exit_code == 2
    assert r.output.strip() == ("Error: --fps 60 is too fast for a GIF: its delays are whole "
                                "centiseconds and browsers play delays under 20 ms at 100 ms; "
                                "use --fps 50 or less, or a PNG sequence")


def test_unknown_extension_and_still_options_on_animation(split, tmp_path):
    r = run("render", split, "-o", str(tmp_path / "x.bmp"))
    assert r.exit_code == 2
    assert r.output.startswith("Error: unknown output extension '.bmp'")
    r = run("render", split, "-o", str(tmp_path / "x.gif"), "--time", "1")
    assert r.exit_code == 2 and "for an animation use --start" in r.output


def test_unwritable_output_and_nothing_replaced_on_failure(split, shader_file, tmp_path):
    (tmp_path / "file").write_text("a file, not a folder")
    r = run("render", split, "-o", str(tmp_path / "file" / "sub" / "x.png"))
    assert r.exit_code == 1
    assert r.output.strip() == (f"{tmp_path / 'file' / 'sub' / 'x.png'}: error: cannot write: "
                                f"cannot make folder {tmp_path / 'file' / 'sub'}: "
                                f"{tmp_path / 'file'} is not a directory")
    existing = tmp_path / "keep.png"
    existing.write_bytes(b"precious")
    bad = shader_file("void mainImage(out vec4 c, in vec2 f) { c = vec4(nope); }\n", "bad.glsl")
    assert run("render", str(bad), "-o", str(existing)).exit_code == 1
    assert existing.read_bytes() == b"precious"
    # a failed render makes no folder either
    assert run("render", str(bad), "-o", str(tmp_path / "new" / "x.png")).exit_code == 1
    assert run("render", str(bad), "-o", str(tmp_path / "seq" / "%03d.png"), "--frames", "2"
               ).exit_code == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.glsl", "file", "keep.png",
                                                          "split.glsl"]


def test_missing_output_folders_are_made_and_written_files_listed_on_stdout(split, tmp_path):
    still = tmp_path / "a" / "b" / "x.png"
    r = run("render", split, "-o", str(still), "--size", "8x4")
    assert (r.exit_code, r.stdout, r.stderr) == (0, f"{still}\n", "")
    assert tuple(read_image(still)[0, 0]) == (255, 0, 0, 255)
    pattern = tmp_path / "frames" / "%04d.png"
    r = run("render", split, "-o", str(pattern), "--size", "4x4", "--frames", "3")
    assert r.exit_code == 0 and r.stderr == ""
    assert r.stdout.splitlines() == [str(pattern) % i for i in range(3)]
    assert sorted(p.name for p in (tmp_path / "frames").iterdir()) == [
        "0000.png", "0001.png", "0002.png"]
    assert [read_image(str(pattern) % i)[0, 0, 1] for i in range(3)] == [0, 1, 2]


def test_timeout_stops_a_too_slow_shader(shader_file, tmp_path):
    p = shader_file("void mainImage(out vec4 c, in vec2 f) { float x = f.x;\n"
                    "  for (int i = 0; i < 60000; i++) { x = fract(sin(x * 1.37) + cos(x)); }\n"
                    "  c = vec4(x); }\n")
    r = run("render", str(p), "-o", str(tmp_path / "x.png"), "--size", "1024x1024",
            "--timeout", "0.5")
    assert r.exit_code == 1
    assert r.output.strip() == (
        f"{p}: error: frame 0 (iTime=0) did not finish within 0.5 s; the shader may loop "
        "forever or be too slow at this size (raise --timeout to allow more)")
    assert not (tmp_path / "x.png").exists()


def test_missing_shader(tmp_path):
    r = run("render", str(tmp_path / "none.glsl"), "-o", str(tmp_path / "x.png"))
    assert r.exit_code == 1
    assert r.output.strip() == (f"{tmp_path / 'none.glsl'}: error: no such file, shader folder "
                                "or chapter (see `shadertoy chapters`)")


def test_no_egl_names_the_packages(split, tmp_path):
    env = dict(os.environ, SHADERTOY_GL_BACKEND="no-such-backend")
    p = subprocess.run([sys.executable, "-m", "shadertoy_cli", "render", split, "-o",
                        str(tmp_path / "x.png")], env=env, capture_output=True, text=True)
    assert p.returncode == 1
    assert "cannot create an OpenGL context" in p.stderr
    assert "apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1" in p.stderr
    assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1


def test_info_reports_versions():
    r = run("info")
    assert r.exit_code == 0
    keys = [line.split(":")[0] for line in r.output.splitlines()]
    for k in ("shadertoy-cli", "GL vendor", "GL renderer", "GL version", "glslangValidator",
              "OpenImageIO"):
        assert k in keys
    assert "llvmpipe" in r.output or "GL renderer" in r.output


MOUSE = ("void mainImage(out vec4 c, in vec2 f) {\n"  # pixel 0: iMouse.xyz; 1: |w|, w < 0
         "  c = f.x < 1.0 ? vec4(iMouse.xyz / 255.0, 1.0)\n"
         "              : vec4(abs(iMouse.w) / 255.0, iMouse.w < 0.0 ? 1.0 : 0.0, 0.0, 1.0); }\n")


@pytest.mark.parametrize("mouse, imouse", [("10,20", (10, 20, 10, -20)),  # held: (x, y, x, -y)
                                           ("10,20,30,40", (10, 20, 30, 40))])  # raw
def test_mouse_is_held_at_x_y_or_given_raw(shader_file, tmp_path, mouse, imouse):
    out = tmp_path / "m.png"
    r = run("render", str(shader_file(MOUSE)), "-o", str(out), "--size", "2x1", "--mouse", mouse)
    assert r.exit_code == 0, r.output
    a = read_image(out)
    assert tuple(a[0, 0, :3]) == imouse[:3]
    assert tuple(a[0, 1, :2]) == (abs(imouse[3]), 255 if imouse[3] < 0 else 0)
# --- the site's JSON, directly --------------------------------------------------------------

@pytest.fixture
def private_tmp(tmp_path, monkeypatch):
    """A temporary directory of this test's own, so what a render leaves there can be seen."""
    d = tmp_path / "tmp"
    d.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(d))
    return d


def site_json(tmp_path: Path, image: str, name: str = "s.json", **info) -> Path:
    p = tmp_path / name
    p.write_text(json.dumps({"Shader": {"ver": "0.1", "info": info, "renderpass": [
        {"type": "image", "name": "Image", "code": image, "inputs": [], "outputs": []}]}}))
    return p


def test_site_json_renders_as_its_imported_folder_and_leaves_nothing(tmp_path, private_tmp):
    src = SITE_JSON / "multipass_api.json"  # two buffers, Common and a texture
    media = SITE_JSON / "media"
    folder = tmp_path / "imported"
    assert run("import", str(src), str(folder), "--media", str(media)).exit_code == 0
    a, b = tmp_path / "direct.png", tmp_path / "imported.png"
    common = ["--size", "32x18", "--frame", "5"]
    r = run("render", str(src), "--media", str(media), "-o", str(a), *common)
    assert (r.exit_code, r.stdout) == (0, f"{a}\n"), r.output
    assert run("render", str(folder), "-o", str(b), *common).exit_code == 0
    assert a.read_bytes() == b.read_bytes()
    assert list(private_tmp.iterdir()) == []


def test_site_json_errors_name_the_json(tmp_path, private_tmp):
    bad = site_json(tmp_path, "void mainImage(out vec4 c, in vec2 f)\n{\n    float x = 1;\n"
                    "    c = vec4(x);\n}\n")
    r = run("render", str(bad), "-o", str(tmp_path / "x.png"))
    assert r.exit_code == 1
    assert r.stderr.splitlines() == [
        f"{bad}[Image]:3:5: error: initializer of type int cannot be assigned to variable of "
        "type float", "        float x = 1;"]
    assert list(private_tmp.iterdir()) == [] and not (tmp_path / "x.png").exists()
    r = run("render", str(SITE_JSON / "multipass_api.json"), "-o", str(tmp_path / "x.png"))
    assert r.exit_code == 1 and r.stderr.startswith(
        f"{SITE_JSON / 'multipass_api.json'}: error: 1 media file not found (no --media DIR "
        "given): ")
    r = run("render", str(tmp_path / "none.json"), "-o", str(tmp_path / "x.png"))
    assert (r.exit_code, r.stderr) == (1, f"{tmp_path / 'none.json'}: error: no such file\n")
    r = run("render", "04", "--media", str(tmp_path), "-o", str(tmp_path / "x.png"))
    assert (r.exit_code, r.stderr) == (2, "Error: --media and --id are for the site's JSON (a "
                                          "SHADER ending in .json)\n")


def test_site_json_list_needs_an_id(tmp_path):
    red = "void mainImage(out vec4 c, in vec2 f) { c = vec4(1.0, 0.0, 0.0, 1.0); }\n"
    blue = red.replace("1.0, 0.0, 0.0", "0.0, 0.0, 1.0")
    shaders = [json.loads(site_json(tmp_path, code, id=i).read_text())
               for code, i in ((red, "red1"), (blue, "blu2"))]
    p = tmp_path / "list.json"
    p.write_text(json.dumps({"Shaders": 2, "Results": shaders}))
    r = run("render", str(p), "-o", str(tmp_path / "x.png"), "--size", "4x4")
    assert (r.exit_code, r.stderr) == (1, f"{p}: error: the list holds 2 shaders (red1, blu2); "
                                          "choose one with --id\n")
    r = run("render", str(p), "--id", "blu2", "-o", str(tmp_path / "x.png"), "--size", "4x4")
    assert r.exit_code == 0
    assert tuple(read_image(tmp_path / "x.png")[0, 0]) == (0, 0, 255, 255)
