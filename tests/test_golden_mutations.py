"""The default tolerances, measured: what must pass and what must fail (docs/golden.md).

Must pass: the same render again, llvmpipe at other thread counts, and stand-ins for another
build's rounding. Must fail: a light turned 5 degrees, a sphere 5% larger, a colour channel
10% lower, one frame later. On the test scene through the CLI, and on every chapter.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from shadertoy_cli.golden import compare

from shadertoy_cli.render import api as render
from shadertoy_cli.chapters import list_chapters
from shadertoy_cli.cli import cli
from shadertoy_cli.frame import single_frame
from shadertoy_cli.shader import Shader, load_shader

FIXTURES = Path(__file__).parent / "golden_fixtures"
_spec = importlib.util.spec_from_file_location("golden_mutations", FIXTURES / "mutations.py")
mutations = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(mutations)  # type: ignore[union-attr]


@pytest.fixture
def scene(tmp_path, monkeypatch):
    shutil.copytree(FIXTURES / "sphere", tmp_path / "sphere")
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("GITHUB_STEP_SUMMARY", raising=False)
    return tmp_path / "sphere"


def check(*args: str):
    return CliRunner().invoke(cli, ["golden", "check", "sphere", "--only", "sphere", *args],
                              catch_exceptions=False)


# --- the test scene, through `shadertoy golden check` ---------------------------------------

@pytest.mark.parametrize("old, new, failed", [
    ("#define LIGHT_ANGLE 40.0", "#define LIGHT_ANGLE 45.0",
     ["differing pixels (> 2/255) 7.58% > 0.5%", "differing pixels (> 2/255) 5.03% > 0.5%"]),
    ("#define RADIUS 1.0", "#define RADIUS 1.05",
     ["rmse 9.188 > 1.500; differing pixels (> 2/255) 4.01% > 0.5%",
      "rmse 7.564 > 1.500; differing pixels (> 2/255) 2.4% > 0.5%"]),
    ("vec3(0.9, 0.3, 0.2)", "vec3(0.81, 0.3, 0.2)",
     ["differing pixels (> 2/255) 11.2% > 0.5%", "differing pixels (> 2/255) 7.46% > 0.5%"]),
], ids=["light +5deg", "radius +5%", "red -10%"])
def test_small_real_changes_fail(scene, old, new, failed):
    text = (scene / "sphere.glsl").read_text()
    (scene / "sphere.glsl").write_text(text.replace(old, new))
    r = check()
    assert r.exit_code == 1
    assert [line.split(": ", 3)[-1] for line in r.stdout.splitlines()] == failed


def test_one_frame_later_fails(scene):
    toml = scene / "golden.toml"
    toml.write_text(toml.read_text().replace("times = [0.5, 1.0]",
                                             f"times = [{0.5 + 1 / 60!r}, {1 + 1 / 60!r}]"))
    for tag, new in (("t0.5", "t0.516667"), ("t1", "t1.01667")):  # the same references
        for ext in (".png", ".json"):
            (scene / f"golden/sphere_{tag}{ext}").rename(scene / f"golden/sphere_{new}{ext}")
    r = check()
    assert r.exit_code == 1
    assert [line.split(": ", 3)[-1] for line in r.stdout.splitlines()] == [
        "rmse 4.390 > 1.500; differing pixels (> 2/255) 2.56% > 0.5%",
        "rmse 1.943 > 1.500"]


@pytest.mark.parametrize("noise", ["1-LSB noise", "1/1000 px shift", "shift + noise"])
def test_rounding_noise_passes(scene, noise):
    src = scene / "sphere.glsl"
    src.write_text(mutations.SOURCE_NOISE[noise](src.read_text()))
    r = check()
    assert r.exit_code == 0, r.output


@pytest.mark.parametrize("threads", ["1", "8"])
def test_other_thread_counts_pass(scene, threads):
    # LP_NUM_THREADS must reach the GL worker when it starts: a process of its own
    exe = Path(sys.executable).with_name("shadertoy")
    out = subprocess.run([str(exe), "golden", "check", "sphere", "-v"], capture_output=True,
                         text=True, env={**os.environ, "LP_NUM_THREADS": threads}, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    assert out.stderr == "3 frames pass\n"


# --- every chapter, at 160x90 ----------------------------------------------------------------

SIZE = (160, 90)
CHAPTERS = list_chapters()


def _frames(ch):
    return [single_frame(time=float(t)) for t in ch.golden.get("times", [0.5, 2.0])]


@pytest.mark.parametrize("ch", CHAPTERS, ids=[c.path.name for c in CHAPTERS])
def test_chapter_mutations_fail_and_noise_passes(ch):
    shader = load_shader(str(ch.path))
    frames = _frames(ch)
    base = render.render_frames(shader, SIZE, frames)
    tol = compare.Tolerance()

    def variant(code: str | None) -> list:
        if code is None:
            return []
        return render.render_frames(Shader.from_code(code, str(ch.image)), SIZE, frames)

    for name, fn in mutations.SOURCE_NOISE.items():
        if name == "1/100 px shift":
            continue  # harsher than any rounding; measured for the docs only
        for b, a in zip(base, variant(fn(shader.image.code))):
            c = compare.compare(b, a, tol)
            assert c.passed, f"{ch.path.name} {name}: {c.summary()}"
    for name, fn in mutations.SOURCE_MUTATIONS.items():
        for b, a in zip(base, variant(fn(shader.image.code))):
            assert not compare.compare(b, a, tol).passed, f"{ch.path.name} {name} passed"
    later = render.render_frames(shader, SIZE, [single_frame(time=f.time + 1 / 60)
                                                for f in frames])
    for b, a in zip(base, later):
        assert not compare.compare(b, a, tol).passed, f"{ch.path.name} one frame later passed"


def test_mutations_apply_to_the_chapters():
    codes = [load_shader(str(ch.path)).image.code for ch in CHAPTERS]
    applies = {name: sum(fn(c) is not None for c in codes)
               for name, fn in mutations.SOURCE_MUTATIONS.items()}
    assert applies["red x0.9"] == len(CHAPTERS)
    assert applies["light +5deg"] >= len(CHAPTERS) - 3  # chapters 1-3 have no light yet
    assert applies["radius +5%"] >= len(CHAPTERS) // 2
