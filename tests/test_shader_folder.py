"""A shader carries its folder: what its chapter.toml says, wherever the folder is and however
it was named; and one function turns a file, folder, chapter number or slug into a path."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from shadertoy_cli.chapters import list_chapters
from shadertoy_cli.cli import cli
from shadertoy_cli.errors import InputError, ShaderNotFound
from shadertoy_cli.media.output import read_image
from shadertoy_cli.shader import load_shader, locate

CHAPTERS = Path(__file__).resolve().parent.parent / "chapters"
LIGHTING = CHAPTERS / "04-lighting"


def run(*args: str):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def copy_chapter(dest: Path, **settings: str) -> Path:
    """A copy of chapter 04 at ``dest`` whose chapter.toml top-level keys are replaced."""
    shutil.copytree(LIGHTING, dest, ignore=shutil.ignore_patterns("golden", "*.png"))
    toml = dest / "chapter.toml"
    lines = toml.read_text(encoding="utf-8").splitlines()
    for key, value in settings.items():
        lines = [f"{key} = {value}" if line.split("=")[0].strip() == key else line
                 for line in lines]
    toml.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return dest


# the copy keeps the chapter's folder name (so a lookup by name finds the original), or not
@pytest.mark.parametrize("name", ["04-lighting", "my-lighting"])
def test_a_copied_chapter_renders_at_its_own_size(tmp_path, name):
    folder = copy_chapter(tmp_path / name, size="[64, 32]")
    out = tmp_path / "still.png"
    r = run("render", str(folder), "-o", str(out))
    assert r.exit_code == 0, r.output
    assert read_image(out).shape[:2] == (32, 64)


def test_a_copied_chapter_uses_its_own_still_time_and_gif(tmp_path):
    folder = copy_chapter(tmp_path / "04-lighting", size="[64, 32]", still_time="0.5")
    (folder / "chapter.toml").write_text(
        (folder / "chapter.toml").read_text().replace("duration = 4.0", "duration = 0.3")
        .replace("fps = 20", "fps = 10"))
    for args in ([], ["--time", "0.5"], ["--time", "2.0"]):
        assert run("render", str(folder), "-o", str(tmp_path / f"{len(args)}{args[-1:]}.png"),
                   *args).exit_code == 0
    own, at_half, at_two = (read_image(tmp_path / n) for n in
                            ("0[].png", "2['0.5'].png", "2['2.0'].png"))
    assert np.array_equal(own, at_half)  # the copy's still_time, not the original's 2.0
    assert not np.array_equal(own, at_two)
    gif = tmp_path / "a.gif"
    assert run("render", str(folder), "-o", str(gif)).exit_code == 0
    with Image.open(gif) as im:  # the copy's [gif]: 0.3 s at 10 fps (the original: 4 s at 20)
        assert (im.size, im.n_frames, im.info["duration"]) == ((64, 32), 3, 100)


def test_the_shader_carries_its_chapter_toml():
    shader = load_shader("4")
    assert Path(shader.path) == LIGHTING
    assert shader.title == "Lighting"
    assert shader.chapter is not None
    assert (shader.chapter.size, shader.chapter.still_time) == ((640, 360), 2.0)
    assert shader.chapter.gif == {"duration": 4.0, "fps": 20}
    assert shader.chapter.golden == {"times": [0.5, 2.0]}
    assert load_shader(LIGHTING / "image.glsl").chapter is None  # a file is only its code


def test_locate_one_name_for_files_folders_and_chapters(tmp_path, monkeypatch):
    for spec in ("4", "04", "lighting", "04-lighting", " Lighting "):
        assert locate(spec) == LIGHTING, spec
    assert locate(LIGHTING) == LIGHTING
    (tmp_path / "04").mkdir()  # a path that exists wins over a chapter of that name
    monkeypatch.chdir(tmp_path)
    assert locate("04") == Path("04")
    (tmp_path / "a.glsl").write_text("x")
    assert locate("a.glsl", base=tmp_path) == tmp_path / "a.glsl"
    assert locate("lighting", base=tmp_path) == LIGHTING
    with pytest.raises(ShaderNotFound) as e:
        locate("nowhere.glsl", base=tmp_path)
    assert str(e.value) == ("nowhere.glsl: error: no such file, shader folder or chapter "
                            "(see `shadertoy chapters`)")
    assert (e.value.path, e.value.line) == ("nowhere.glsl", None)


def test_a_bad_chapter_toml_is_one_line_at_its_key(tmp_path):
    folder = copy_chapter(tmp_path / "c", size='[64, "tall"]')
    with pytest.raises(InputError) as e:
        load_shader(folder)
    assert str(e.value) == (f"{folder / 'chapter.toml'}:2: error: size must be [width, height] "
                            "in pixels (1..16384), got [64, 'tall']")
    r = run("render", str(folder), "-o", str(tmp_path / "x.png"))
    assert (r.exit_code, r.output) == (1, str(e.value) + "\n")
    assert not (tmp_path / "x.png").exists()


def test_chapters_show_prints_what_locate_finds(tmp_path):
    r = run("chapters", "show", "lighting")
    assert r.exit_code == 0
    assert r.output == (LIGHTING / "image.glsl").read_text(encoding="utf-8")
    r = run("chapters", "show", "99")
    assert (r.exit_code, r.output) == (1, "99: error: no such file, shader folder or chapter "
                                          "(see `shadertoy chapters`)\n")


def test_every_chapter_is_found_by_number_and_slug():
    for ch in list_chapters(CHAPTERS):
        assert locate(ch.number) == locate(ch.slug) == ch.path
