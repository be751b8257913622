"""Every chapter's golden frames (chapters/NN-slug/golden/, made by `make golden-update`)."""

from __future__ import annotations

from click.testing import CliRunner

from shadertoy_cli.chapters import chapters_root, list_chapters
from shadertoy_cli.cli import cli


def test_every_chapter_has_at_least_two_golden_frames():
    for ch in list_chapters():
        frames = len(ch.golden.get("times", [])) + len(ch.golden.get("frames", []))
        assert frames >= 2, f"{ch.path.name}: [golden] checks {frames} frame(s)"


def test_chapters_match_their_golden_frames(tmp_path, monkeypatch):
    monkeypatch.delenv("GITHUB_STEP_SUMMARY", raising=False)
    r = CliRunner().invoke(cli, ["golden", "check", str(chapters_root()), "--results",
                                 str(tmp_path / "results")], catch_exceptions=False)
    assert r.exit_code == 0, r.output
