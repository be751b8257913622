"""The example shaders' golden frames (shaders/golden.toml, made by `shadertoy golden update shaders`)."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner

from shadertoy_cli.cli import cli

SHADERS = Path(__file__).resolve().parent.parent / "shaders"


def test_examples_match_their_golden_frames(tmp_path, monkeypatch):
    monkeypatch.delenv("GITHUB_STEP_SUMMARY", raising=False)
    r = CliRunner().invoke(cli, ["golden", "check", str(SHADERS), "--results",
                                 str(tmp_path / "results")], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    assert r.output.strip() == "16 frames pass"
