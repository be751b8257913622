"""Golden checks on broken references, results and numbers (issue 12: messages, items 5, 10).

A reference path that is a folder or a FIFO, a corrupt sidecar, stale results of an earlier
failure, --save-actual aimed at the references, and manifest numbers that are not finite.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from shadertoy_cli.cli import cli

FIXTURES = Path(__file__).parent / "golden_fixtures"


@pytest.fixture
def scene(tmp_path, monkeypatch):
    shutil.copytree(FIXTURES / "sphere", tmp_path / "sphere")
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("GITHUB_STEP_SUMMARY", raising=False)
    return tmp_path / "sphere"


def run(*args: str):
    return CliRunner().invoke(cli, list(args))


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new))


def test_a_reference_path_that_is_a_folder_is_not_a_missing_reference(scene):
    ref = scene / "golden" / "sphere_t1.png"
    ref.unlink()
    ref.mkdir()
    r = run("golden", "check", "sphere", "--only", "sphere")
    assert r.exit_code == 1
    assert r.stdout.splitlines() == [(
        "sphere/golden/sphere_t1.png: error: cannot read the reference: a directory, not a "
        "regular file - replace it with `shadertoy golden update sphere/golden.toml --only "
        "sphere`")]
    r = run("golden", "update", "sphere", "--only", "sphere", "--force")
    assert (r.exit_code, r.stderr) == (1, "sphere/golden/sphere_t1.png: error: cannot write: "
                                          "is a directory\n")
    assert ref.is_dir()


def test_a_fifo_reference_does_not_block(scene):
    ref = scene / "golden" / "sphere_t1.png"
    ref.unlink()
    os.mkfifo(ref)
    r = run("golden", "check", "sphere", "--only", "sphere")
    assert r.exit_code == 1 and "a FIFO (named pipe), not a regular file" in r.stdout


def test_a_corrupt_sidecar_fails_the_frame_and_update_rewrites_it(scene):
    side = scene / "golden" / "sphere_t1.json"
    side.write_text('{"case": "sphere", "iTime": ')
    r = run("golden", "check", "sphere", "--only", "sphere")
    assert r.exit_code == 1
    assert r.stdout.splitlines() == [
        "sphere/golden/sphere_t1.json: error: sphere t=1: the sidecar is not valid JSON "
        "(Expecting value: line 1 column 29 (char 28)) - rewrite it with `shadertoy golden "
        "update sphere/golden.toml --only sphere`"]
    assert r.stderr.startswith("1 of 2 frames failed")
    r = run("golden", "update", "sphere", "--only", "sphere")
    assert r.exit_code == 0, r.output
    assert r.stdout == ("changed  sphere/golden/sphere_t1.png: the sidecar is not valid JSON "
                        "(Expecting value: line 1 column 29 (char 28))\n")
    assert run("golden", "check", "sphere").exit_code == 0


def test_a_later_pass_removes_the_earlier_failures_results(scene):
    edit(scene / "sphere.glsl", "#define RADIUS 1.0", "#define RADIUS 1.05")
    assert run("golden", "check", "sphere").exit_code == 1
    results = Path("golden-results")
    assert (results / "report.md").is_file()
    assert len(list((results / "sphere").glob("*.png"))) == 12
    edit(scene / "sphere.glsl", "#define RADIUS 1.05", "#define RADIUS 1.0")
    r = run("golden", "check", "sphere")
    assert (r.exit_code, r.stderr) == (0, "3 frames pass\n")
    assert not (results / "report.md").exists()
    assert list((results / "sphere").iterdir()) == []


def test_results_go_under_the_manifests_folder_name(scene):
    """docs/golden.md: results/<suite>/<case>_<frame>.<kind>.png, suite = the manifest's
    folder (a chapter's folder; for the pytest plugin, the test)."""
    edit(scene / "sphere.glsl", "#define RADIUS 1.0", "#define RADIUS 1.05")
    run("golden", "check", "sphere", "--only", "sphere-mouse")
    assert sorted(p.name for p in Path("golden-results/sphere").iterdir()) == [
        f"sphere-mouse_f30.{k}.png" for k in ("actual", "diff", "expected", "triptych")]
    text = (Path(__file__).parent.parent / "docs" / "golden.md").read_text()
    assert "`<suite>/<case>_<frame>.expected.png`" in text


def test_save_actual_may_not_write_over_the_references(scene):
    before = {p.name: p.read_bytes() for p in (scene / "golden").iterdir()}
    Path("review").mkdir()
    Path("review/sphere").symlink_to(scene / "golden")  # review/<suite> is the references
    edit(scene / "sphere.glsl", "#define RADIUS 1.0", "#define RADIUS 1.05")
    r = run("golden", "check", "sphere", "--save-actual", "review")
    assert (r.exit_code, r.output.splitlines()[-1]) == (2, (
        "Error: --save-actual review would write over the references of sphere (only "
        "`shadertoy golden update` writes them); choose another folder"))
    assert {p.name: p.read_bytes() for p in (scene / "golden").iterdir()} == before


@pytest.mark.parametrize("line,message", [
    ("times = [inf]", "times must be a list of iTime values from 0 to 2.14748e+06, got [inf]"),
    ("times = [nan]", "times must be a list of iTime values from 0 to 2.14748e+06, got [nan]"),
    ("times = [1e308]", "times must be a list of iTime values from 0 to 2.14748e+06"),
    ("fps = inf\ntimes = [1]", "fps must be a number from 0.001 to 1000, got inf"),
    ("frames = [2147483648]", "frames must be a list of iFrame numbers from 0 to 2147483647"),
    ("times = [1]\nmouse = [nan, 1]", "mouse must be [x, y] (button held there) or [x, y, cx, "
                                      "cy] of finite numbers, got [nan, 1]"),
    ("times = [1]\nrmse = nan", "rmse must be a number from 0 to 255 or false (not checked), "
                                "got nan"),
])
def test_manifest_numbers_must_be_finite_and_in_range(scene, line, message):
    (scene / "golden.toml").write_text(f'[[case]]\nname = "x"\nshader = "sphere.glsl"\n{line}\n')
    r = run("golden", "check", "sphere")
    assert r.exit_code == 2
    assert r.output.splitlines()[-1].startswith("sphere/golden.toml:")
    assert message in r.output
    assert "Traceback" not in r.output


def test_a_frame_beyond_the_history_bound_is_one_error(scene, tmp_path):
    gol = Path(__file__).parent.parent / "shaders" / "game-of-life"
    shutil.copytree(gol, tmp_path / "gol")
    (scene / "golden.toml").write_text(
        '[[case]]\nname = "gol"\nshader = "../gol"\nsize = [8, 8]\nframes = [30000000]\n')
    r = run("golden", "check", "sphere")
    assert r.exit_code == 1
    assert r.stdout.splitlines() == [
        "sphere/../gol: error: frame 30000000 (iTime 500000 s at 60 fps) of a shader "
        "with buffers needs 30000001 frames simulated from frame 0; at most 100000 (iTime "
        "1666.65 s at this fps) (rendering gol frame 30000000)"]


def test_golden_timeout_must_be_finite(scene):
    r = run("golden", "check", "sphere", "--timeout", "nan")
    assert r.exit_code == 2 and "--timeout must be a finite number, got nan" in r.output


def test_chapter_toml_numbers_must_be_finite(tmp_path):
    d = tmp_path / "c"
    d.mkdir()
    (d / "image.glsl").write_text("void mainImage(out vec4 c, in vec2 f) { c = vec4(1.0); }\n")
    (d / "chapter.toml").write_text("still_time = inf\n")
    r = run("render", str(d), "-o", str(tmp_path / "x.png"))
    assert (r.exit_code, r.output) == (1, f"{d / 'chapter.toml'}:1: error: still_time must be "
                                          "a number from 0 to 2.14748e+06, got inf\n")
    (d / "chapter.toml").write_text("[gif]\nfps = nan\n")
    r = run("render", str(d), "-o", str(tmp_path / "x.gif"))
    assert (r.exit_code, r.output) == (1, f"{d / 'chapter.toml'}:2: error: [gif] fps must be a "
                                          "number > 0, got nan\n")


def test_script_mouse_must_be_finite(tmp_path):
    d = tmp_path / "s"
    d.mkdir()
    (d / "image.glsl").write_text("void mainImage(out vec4 c, in vec2 f) { c = iMouse; }\n")
    (d / "shadertoy.toml").write_text("[script]\nmouse = [[0, nan, inf, true]]\n")
    r = run("render", str(d), "-o", str(tmp_path / "x.png"))
    assert (r.exit_code, r.output) == (1, f"{d / 'shadertoy.toml'}:2: error: [script] mouse "
                                          "event [0, nan, inf, True] is not [frame, x, y, "
                                          "down]\n")


def test_update_does_not_write_through_a_reference_linked_outside_the_references(scene, tmp_path):
    """A cloned repository's reference may be a symlink to any file of the user's: update
    refuses to overwrite what lies outside the references folder, and writes through a link
    that stays inside it."""
    precious = tmp_path / "bashrc"
    precious.write_text("export PATH=...\n")
    ref = scene / "golden" / "sphere_t1.png"
    ref.unlink()
    ref.symlink_to(precious)
    r = run("golden", "update", "sphere", "--only", "sphere", "--force")
    assert r.exit_code == 1
    assert r.stderr.splitlines()[0] == (
        f"sphere/golden/sphere_t1.png: error: is a symlink to {precious}, outside the "
        "references folder sphere/golden; golden update writes only inside it (remove the link "
        "to make a new reference)")
    assert precious.read_text() == "export PATH=...\n" and ref.is_symlink()
    # a link inside the references folder is written through, as any output is
    ref.unlink()
    (scene / "golden" / "real.png").write_bytes(b"")
    ref.symlink_to("real.png")
    r = run("golden", "update", "sphere", "--only", "sphere", "--force")
    assert r.exit_code == 0, r.output
    assert ref.is_symlink() and (scene / "golden" / "real.png").read_bytes()[:4] == b"\x89PNG"
