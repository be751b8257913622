"""Every chapter's golden frames (chapters/NN-slug/golden/, made by `make golden-update`)."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner

from shadertoy_cli.chapters import chapters_root, list_chapters
from shadertoy_cli.cli import cli
from shadertoy_cli.golden import manifest as golden_manifest

ROOT = Path(__file__).resolve().parent.parent


def test_every_chapter_has_at_least_two_golden_frames():
    for ch in list_chapters():
        frames = len(ch.golden.get("times", [])) + len(ch.golden.get("frames", []))
        assert frames >= 2, f"{ch.path.name}: [golden] checks {frames} frame(s)"


def test_chapters_match_their_golden_frames(tmp_path, monkeypatch):
    monkeypatch.delenv("GITHUB_STEP_SUMMARY", raising=False)
    r = CliRunner().invoke(cli, ["golden", "check", str(chapters_root()), "--results",
                                 str(tmp_path / "results")], catch_exceptions=False)
    assert r.exit_code == 0, r.output


def test_golden_check_at_the_repository_root_checks_every_frame(tmp_path, monkeypatch):
    """`shadertoy golden check .` in the repository: the chapters' frames, the examples' and
    the golden test scene's, none skipped."""
    monkeypatch.delenv("GITHUB_STEP_SUMMARY", raising=False)
    monkeypatch.chdir(ROOT)
    cases = golden_manifest.select(golden_manifest.collect(["."]))
    frames: dict[str, int] = {}
    for c in cases:
        top = c.references.parts[0]  # relative to the root, as the target was
        frames[top] = frames.get(top, 0) + len(c.frames)
    chapters = sum(len(ch.golden.get("times", [])) + len(ch.golden.get("frames", []))
                   for ch in list_chapters(ROOT / "chapters"))
    assert frames == {"chapters": chapters, "shaders": 16, "tests": 3}
    assert chapters == 24
    # (named absolutely: the warm GL worker may have been started in another test's folder,
    # and reads a texture's relative path from there)
    r = CliRunner().invoke(cli, ["golden", "check", str(ROOT), "--results",
                                 str(tmp_path / "r")], catch_exceptions=False)
    assert (r.exit_code, r.stderr) == (0, f"{chapters + 16 + 3} frames pass\n"), r.output
