"""`shadertoy golden check/update` on the test scene in tests/golden_fixtures/sphere (160x90)."""

from __future__ import annotations

import json
import os
import shutil
import stat
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from shadertoy_cli.media import output
from shadertoy_cli.cli import cli

FIXTURES = Path(__file__).parent / "golden_fixtures"
REFS = ["sphere/golden/sphere_t0.5.png", "sphere/golden/sphere_t1.png",
        "sphere/golden/sphere-mouse_f30.png"]


@pytest.fixture
def scene(tmp_path, monkeypatch):
    """A copy of the test scene (shader, manifest, references); the working folder is its parent."""
    shutil.copytree(FIXTURES / "sphere", tmp_path / "sphere")
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("GITHUB_STEP_SUMMARY", raising=False)
    return tmp_path / "sphere"


def run(*args: str):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new))


# --- check -----------------------------------------------------------------------------------

def test_committed_references_pass(scene):
    r = run("golden", "check", "sphere", "-v")
    assert r.exit_code == 0, r.output
    assert r.stdout == "ok       sphere t=0.5\nok       sphere t=1\nok       sphere-mouse frame 30\n"
    assert r.stderr == "3 frames pass\n"
    assert not Path("golden-results").exists()  # nothing is written when all pass


def test_manifest_file_and_default_target(scene, monkeypatch):
    assert run("golden", "check", "sphere/golden.toml").exit_code == 0
    monkeypatch.chdir(scene)
    assert run("golden", "check").stderr == "3 frames pass\n"


def test_mismatch_fails_with_one_line_per_frame_and_pictures(scene, monkeypatch):
    summary = scene.parent / "summary.md"
    monkeypatch.setenv("GITHUB_STEP_SUMMARY", str(summary))
    edit(scene / "sphere.glsl", "#define RADIUS 1.0", "#define RADIUS 1.05")
    r = run("golden", "check", "sphere")
    assert r.exit_code == 1
    assert r.stdout.splitlines() == [
        "sphere/golden/sphere_t0.5.png: error: sphere t=0.5: rmse 9.188 > 1.500; "
        "differing pixels (> 2/255) 4.01% > 0.5%",
        "sphere/golden/sphere_t1.png: error: sphere t=1: rmse 7.564 > 1.500; "
        "differing pixels (> 2/255) 2.4% > 0.5%",
        "sphere/golden/sphere-mouse_f30.png: error: sphere-mouse frame 30: rmse 7.449 > 1.500; "
        "differing pixels (> 2/255) 2.76% > 0.5%",
    ]
    assert r.stderr == "3 of 3 frames failed; pictures and report in golden-results/report.md\n"
    res = Path("golden-results/sphere")
    for stem in ("sphere_t0.5", "sphere_t1", "sphere-mouse_f30"):
        for kind in ("expected", "actual", "diff", "triptych"):
            assert (res / f"{stem}.{kind}.png").is_file()
    exp = output.read_image(res / "sphere_t1.expected.png")
    assert np.array_equal(exp, output.read_image("sphere/golden/sphere_t1.png"))
    assert output.read_image(res / "sphere_t1.triptych.png").shape == (344, 1472, 3)
    report = Path("golden-results/report.md").read_text()
    assert report.startswith("### Golden frames: 3 of 3 failed\n")
    assert ("| sphere | t=1 | **FAIL** | 144 | 7.564 / 1.500 **over** | "
            "2.4% / 0.5% **over** (> 2/255) | 0.0200 / 0.0300 |") in report
    assert "- triptych: `golden-results/sphere/sphere_t1.triptych.png`" in report
    assert "![sphere t=1](sphere/sphere_t1.triptych.png)" in report
    assert summary.read_text() == report + "\n"


def test_step_summary_on_success(scene, monkeypatch):
    summary = scene.parent / "summary.md"
    summary.write_text("earlier step\n")
    monkeypatch.setenv("GITHUB_STEP_SUMMARY", str(summary))
    assert run("golden", "check", "sphere").exit_code == 0
    assert summary.read_text() == "earlier step\n### Golden frames: all 3 pass\n\n"


def test_missing_reference_says_it_is_expected_and_how_to_create_it(scene):
    (scene / "golden/sphere_t1.png").unlink()
    r = run("golden", "check", "sphere")
    assert r.exit_code == 1
    assert r.stdout == ("sphere/golden/sphere_t1.png: error: sphere t=1: no reference yet - "
                        "expected for a new case; create it with `shadertoy golden update "
                        "sphere/golden.toml --only sphere`\n")
    assert Path("golden-results/sphere/sphere_t1.actual.png").is_file()
    assert not Path("golden-results/sphere/sphere_t1.diff.png").exists()


def test_size_mismatch_is_reported_as_such(scene):
    edit(scene / "golden.toml", "size = [160, 90]", "size = [80, 45]")
    r = run("golden", "check", "sphere", "--only", "sphere")
    assert r.exit_code == 1
    assert r.stdout.splitlines()[0] == ("sphere/golden/sphere_t0.5.png: error: sphere t=0.5: "
                                        "size mismatch: the reference is 160x90, the render "
                                        "is 80x45")


def test_renderer_change_is_noted(scene):
    side = scene / "golden/sphere_t1.json"
    meta = json.loads(side.read_text())
    meta["renderer"] = {"GL_VENDOR": "NVIDIA Corporation", "GL_RENDERER": "RTX 4090",
                        "GL_VERSION": "4.6.0 NVIDIA 550"}
    side.write_text(json.dumps(meta))
    r = run("golden", "check", "sphere")
    assert r.exit_code == 0
    note = r.stderr.splitlines()[0]
    assert note.startswith("note: the references of sphere were made by RTX 4090, 4.6.0 "
                           "NVIDIA 550 (NVIDIA Corporation); this is llvmpipe")
    assert note.endswith(": differences may come from the renderer, not the shader")


def test_save_actual_writes_every_render_named_like_its_reference(scene):
    r = run("golden", "check", "sphere", "--save-actual", "candidates")
    assert r.exit_code == 0
    got = sorted(p.name for p in Path("candidates/sphere").iterdir())
    assert got == ["sphere-mouse_f30.png", "sphere_t0.5.png", "sphere_t1.png"]
    assert np.array_equal(output.read_image("candidates/sphere/sphere_t1.png"),
                          output.read_image("sphere/golden/sphere_t1.png"))


def test_per_case_tolerance_from_the_manifest(scene):
    edit(scene / "sphere.glsl", "#define LIGHT_ANGLE 40.0", "#define LIGHT_ANGLE 45.0")
    assert run("golden", "check", "sphere", "--only", "sphere").exit_code == 1
    edit(scene / "golden.toml", 'times = [0.5, 1.0]', 'times = [0.5, 1.0]\nmax_differing = 0.2')
    r = run("golden", "check", "sphere", "--only", "sphere")
    assert r.exit_code == 0, r.output


def test_shader_that_fails_to_compile_fails_the_check(scene):
    edit(scene / "sphere.glsl", "float sphere =", "float sphere = undefinedThing +")
    r = run("golden", "check", "sphere", "--only", "sphere")
    assert r.exit_code == 1
    assert r.stdout.splitlines()[0] == ("sphere/sphere.glsl:10:20: error: `undefinedThing' "
                                        "undeclared (rendering sphere t=0.5)")


# --- update ----------------------------------------------------------------------------------

def test_update_reports_added_changed_and_same(scene):
    (scene / "golden/sphere_t0.5.png").unlink()
    edit(scene / "golden.toml", "mouse = [120, 45]", "mouse = [100, 45]")
    r = run("golden", "update", "sphere")
    assert r.exit_code == 0
    assert r.stdout == (
        "added    sphere/golden/sphere_t0.5.png\n"
        "changed  sphere/golden/sphere-mouse_f30.png: max_abs 146, rmse 26.612, differing "
        "pixels 23.1%, flip_mean 0.1596\n")
    assert r.stderr == "1 added, 1 changed, 0 kept, 1 unchanged\n"
    assert run("golden", "check", "sphere").exit_code == 0
    meta = json.loads((scene / "golden/sphere-mouse_f30.json").read_text())
    assert meta["mouse"] == [100.0, 45.0, 100.0, -45.0]
    assert meta["iFrame"] == 30 and meta["iTime"] == 1.0
    assert meta["renderer"]["GL_RENDERER"].startswith("llvmpipe")
    umask = os.umask(0)
    os.umask(umask)
    for name in ("sphere_t0.5.png", "sphere_t0.5.json", "sphere-mouse_f30.png",
                 "sphere-mouse_f30.json"):  # written as any new file is, not 0600
        assert stat.S_IMODE((scene / "golden" / name).stat().st_mode) == 0o666 & ~umask, name


def test_update_keeps_a_reference_within_tolerance_unless_forced(scene):
    ref = scene / "golden/sphere_t1.png"
    arr = output.read_image(ref)
    arr[0, 0, 0] ^= 1  # one value off by one
    output.write_still(ref, arr)
    r = run("golden", "update", "sphere", "--only", "sphere")
    assert r.stdout == ("kept     sphere/golden/sphere_t1.png: max_abs 1, rmse 0.005, differing "
                        "pixels 0%, flip_mean 0.0000 (within tolerance; --force rewrites it)\n")
    r = run("golden", "update", "sphere", "--only", "sphere", "--force")
    assert r.stdout.startswith("changed  sphere/golden/sphere_t1.png: max_abs 1, rmse 0.005")
    assert run("golden", "update", "sphere").stderr == "0 added, 0 changed, 0 kept, 3 unchanged\n"


def test_update_lists_references_no_frame_uses(scene):
    edit(scene / "golden.toml", "times = [0.5, 1.0]", "times = [0.5]")
    r = run("golden", "update", "sphere")
    assert r.stderr.splitlines()[0] == ("unused   sphere/golden/sphere_t1.png (no case checks "
                                        "this frame any more; delete it)")


def test_update_writes_nothing_when_a_case_fails_to_render(scene):
    for ref in REFS:
        Path(ref).unlink()
    edit(scene / "golden.toml", 'name = "sphere-mouse"\nshader = "sphere.glsl"',
         'name = "sphere-mouse"\nshader = "broken.glsl"')
    (scene / "broken.glsl").write_text("void mainImage(out vec4 c, in vec2 p) { c = oops; }\n")
    r = run("golden", "update", "sphere")
    assert r.exit_code == 1
    assert r.stderr.splitlines()[-1] == "error: nothing was written"
    assert not any(Path(ref).exists() for ref in REFS)


def test_update_never_leaves_a_half_written_reference(scene, monkeypatch):
    edit(scene / "sphere.glsl", "#define RADIUS 1.0", "#define RADIUS 1.2")
    before = (scene / "golden/sphere_t0.5.png").read_bytes()

    def broken_write(path, arr, fmt_name=None, fast=False):
        Path(path).write_bytes(b"\x89PNG\r\n\x1a\n half")  # a partial file, then a failure
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(output, "_oiio_write", broken_write)
    r = run("golden", "update", "sphere", "--only", "sphere")
    assert r.exit_code == 1
    assert r.stderr == ("sphere/golden/sphere_t0.5.png: error: cannot write: "
                        "No space left on device\n")
    assert (scene / "golden/sphere_t0.5.png").read_bytes() == before
    assert sorted(p.name for p in (scene / "golden").iterdir()) == sorted(
        [Path(r).name for r in REFS] + [Path(r).with_suffix(".json").name for r in REFS])


def test_update_only_unknown_case_is_a_usage_error(scene):
    r = run("golden", "update", "sphere", "--only", "cube")
    assert r.exit_code == 2
    assert r.stderr == "Error: --only cube: no such case (cases: sphere, sphere-mouse)\n"


# --- bad input -------------------------------------------------------------------------------

def manifest(scene: Path, text: str) -> None:
    (scene / "golden.toml").write_text(text)


def check_error(*args: str) -> tuple[int, str]:
    r = run("golden", "check", *args)
    return r.exit_code, r.stderr


def test_manifest_syntax_error_names_the_line(scene):
    manifest(scene, '[[case]]\nname = "sphere"\nshader = "sphere.glsl\ntimes = [1.0]\n')
    assert check_error("sphere") == (2, "sphere/golden.toml:3:22: error: TOML syntax: "
                                        "Illegal character '\\n'\n")


def test_manifest_unknown_key_names_the_line(scene):
    manifest(scene, '[defaults]\nsize = [160, 90]\n\n[[case]]\nname = "a"\nshader = '
                    '"sphere.glsl"\ntimes = [1.0]\n\n[[case]]\nname = "b"\nshader = '
                    '"sphere.glsl"\ntimes = [1.0]\ntolerence = 3\n')
    assert check_error("sphere") == (
        2, "sphere/golden.toml:13: error: unknown key 'tolerence' in [[case]] 2 ('b') (known "
           "keys: name, shader, size, times, frames, fps, mouse, max_abs, rmse, "
           "pixel_threshold, max_differing, flip_mean)\n")


def test_manifest_unknown_top_level_key(scene):
    manifest(scene, 'refrences = "x"\n[[case]]\nname = "a"\nshader = "sphere.glsl"\n')
    assert check_error("sphere") == (2, "sphere/golden.toml:1: error: unknown key 'refrences' "
                                        "in the manifest (known keys: references, defaults, "
                                        "case)\n")


@pytest.mark.parametrize("body, message", [
    ('shader = "nowhere.glsl"\ntimes = [1.0]',
     "sphere/golden.toml:3: error: [[case]] 1 ('a'): shader 'nowhere.glsl' not found (no such "
     "file or folder beside golden.toml, nor a chapter of that name)"),
    ('shader = "sphere.glsl"',
     "sphere/golden.toml:1: error: [[case]] 1 ('a'): no frames to check (give times = [...] "
     "and/or frames = [...])"),
    ('shader = "sphere.glsl"\ntimes = [1.0]\nsize = [160]',
     "sphere/golden.toml:5: error: [[case]] 1 ('a'): size must be [width, height] in pixels "
     "(1..16384), got [160]"),
    ('shader = "sphere.glsl"\ntimes = [-1.0]',
     "sphere/golden.toml:4: error: [[case]] 1 ('a'): times must be a list of iTime values >= 0, "
     "got [-1.0]"),
    ('shader = "sphere.glsl"\ntimes = [1.0]\nrmse = "low"',
     "sphere/golden.toml:5: error: [[case]] 1 ('a'): rmse must be a number from 0 to 255 or "
     "false (not checked), got 'low'"),
    ('shader = "sphere.glsl"\ntimes = [1.0, 1.0]',
     "sphere/golden.toml:4: error: [[case]] 1 ('a'): frame 1 is listed twice"),
])
def test_bad_case_values(scene, body, message):
    manifest(scene, f'[[case]]\nname = "a"\n{body}\n')
    assert check_error("sphere") == (2, message + "\n")


def test_case_without_a_name(scene):
    manifest(scene, '[[case]]\nshader = "sphere.glsl"\n')
    assert check_error("sphere") == (2, "sphere/golden.toml:1: error: [[case]] 1: missing "
                                        "'name'\n")


def test_not_a_png_reference(scene):
    (scene / "golden/sphere_t1.png").write_text("<html>not found</html>\n")
    code, err = check_error("sphere")
    assert code == 1
    r = run("golden", "check", "sphere")
    assert r.stdout == ("sphere/golden/sphere_t1.png: error: the reference is not a PNG file - "
                        "replace it with `shadertoy golden update sphere/golden.toml --only "
                        "sphere`\n")


def test_truncated_png_reference(scene):
    ref = scene / "golden/sphere_t1.png"
    ref.write_bytes(ref.read_bytes()[:200])
    r = run("golden", "check", "sphere")
    assert r.exit_code == 1
    line = r.stdout.splitlines()[0]
    assert line.startswith("sphere/golden/sphere_t1.png: error: the reference is a corrupt PNG (")
    # update replaces it and says what it was
    r = run("golden", "update", "sphere", "--only", "sphere")
    assert r.stdout.startswith("changed  sphere/golden/sphere_t1.png: the reference is a "
                               "corrupt PNG (")
    assert run("golden", "check", "sphere").exit_code == 0


def test_unwritable_results_folder(scene):
    Path("blocker").write_text("a file where the results folder would go\n")
    assert check_error("sphere", "--results", "blocker/results") == (
        1, "blocker/results: error: cannot write results: blocker is not a directory\n")


def test_folder_without_manifest_is_a_usage_error(scene, tmp_path):
    (tmp_path / "empty").mkdir()
    assert check_error("empty") == (2, "Error: empty: no golden.toml, and no chapter folders "
                                       "with a [golden] table in it\n")
    assert check_error("no-such-thing") == (2, "Error: no-such-thing: no such manifest, folder "
                                               "or chapter\n")


# --- chapter folders -------------------------------------------------------------------------

@pytest.fixture
def chapters(scene):
    """Two chapter-style folders (image.glsl + chapter.toml [golden]) under book/."""
    for slug, extra in (("01-one", ""), ("02-two", "rmse = 2.0\n")):
        d = Path("book") / slug
        d.mkdir(parents=True)
        shutil.copy(scene / "sphere.glsl", d / "image.glsl")
        (d / "chapter.toml").write_text(f'title = "{slug}"\n[golden]\ntimes = [0.5]\n'
                                        f'size = [80, 45]\n{extra}')
    Path("book/notes").mkdir()  # a folder that is not a chapter is ignored
    return Path("book")


def test_chapter_folders_are_manifests(chapters):
    r = run("golden", "check", "book")
    assert r.exit_code == 1
    assert r.stdout.splitlines() == [
        "book/01-one/golden/01-one_t0.5.png: error: 01-one t=0.5: no reference yet - expected "
        "for a new case; create it with `shadertoy golden update book/01-one`",
        "book/02-two/golden/02-two_t0.5.png: error: 02-two t=0.5: no reference yet - expected "
        "for a new case; create it with `shadertoy golden update book/02-two`",
    ]
    r = run("golden", "update", "book")
    assert r.stdout == ("added    book/01-one/golden/01-one_t0.5.png\n"
                        "added    book/02-two/golden/02-two_t0.5.png\n")
    assert run("golden", "check", "book").exit_code == 0
    assert run("golden", "check", "book/02-two").stderr == "1 frames pass\n"
    assert run("golden", "check", "book/02-two/chapter.toml").exit_code == 0


def test_chapter_golden_unknown_key(chapters):
    toml = chapters / "01-one" / "chapter.toml"
    toml.write_text(toml.read_text() + "sizes = [1, 2]\n")
    assert check_error("book") == (
        2, "book/01-one/chapter.toml:5: error: unknown key 'sizes' in [golden] (known keys: "
           "size, times, frames, fps, mouse, max_abs, rmse, pixel_threshold, max_differing, "
           "flip_mean)\n")


def test_a_folder_is_searched_as_pytest_searches_for_tests(scene):
    """Every golden.toml and every chapter.toml with [golden] under the folder, at any depth,
    also below a folder that holds a golden.toml; hidden and tool folders are not entered."""
    tree = Path("tree")
    shutil.copytree(scene, tree)  # a golden.toml at the top of the tree
    chapter = tree / "book" / "part-1" / "01-dark"
    chapter.mkdir(parents=True)
    shutil.copy(scene / "sphere.glsl", chapter / "image.glsl")
    (chapter / "chapter.toml").write_text('title = "Dark"\n[golden]\ntimes = [0.5]\n'
                                          'size = [80, 45]\n')
    for skipped in (".git", "out", "node_modules/pkg", "golden-results", ".venv/lib"):
        (tree / skipped).mkdir(parents=True)
        (tree / skipped / "golden.toml").write_text("not toml [")  # an error, were it read
    assert run("golden", "update", str(chapter)).exit_code == 0
    r = run("golden", "check", "tree", "-v")
    assert r.exit_code == 0, r.output
    assert r.stdout.splitlines()[-1] == "ok       01-dark t=0.5"
    assert r.stderr == "4 frames pass\n"

    # the chapter's picture gets darker than its reference: the tree's check fails on it
    edit(chapter / "image.glsl", "fragColor = vec4(pow(col, vec3(1.0 / 2.2)), 1.0);",
         "fragColor = vec4(0.9 * pow(col, vec3(1.0 / 2.2)), 1.0);")
    r = run("golden", "check", "tree")
    assert r.exit_code == 1
    [line] = r.stdout.splitlines()
    assert line.startswith("tree/book/part-1/01-dark/golden/01-dark_t0.5.png: error: 01-dark "
                           "t=0.5: rmse ")
    assert r.stderr.startswith("1 of 4 frames failed; ")

    # update finds the same manifests
    r = run("golden", "update", "tree")
    assert r.stdout.startswith("changed  tree/book/part-1/01-dark/golden/01-dark_t0.5.png: ")
    assert r.stderr == "0 added, 1 changed, 0 kept, 3 unchanged\n"
    assert run("golden", "check", "tree").stderr == "4 frames pass\n"


def test_a_manifest_named_twice_is_checked_once(scene):
    r = run("golden", "check", "sphere", "sphere/golden.toml", ".")
    assert (r.exit_code, r.stderr) == (0, "3 frames pass\n")
