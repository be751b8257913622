"""What an install needs beyond the code: the chapters found wherever they are, one version,
the metadata files, shell completion."""

from __future__ import annotations

import importlib.metadata
import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

import shadertoy_cli
from shadertoy_cli import chapters
from shadertoy_cli.cli import cli

ROOT = Path(__file__).resolve().parent.parent


def run(*args: str):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


# --- the chapters -----------------------------------------------------------------------------

def test_chapters_come_from_the_repository_here_and_the_env_var_wins(tmp_path, monkeypatch):
    monkeypatch.delenv(chapters.ENV_VAR, raising=False)
    # this checkout is an editable install: no _chapters package data, the repository's own
    assert chapters.chapters_root() == ROOT / "chapters"
    mine = tmp_path / "mine"
    (mine / "01-only").mkdir(parents=True)
    (mine / "01-only" / "image.glsl").write_text("void mainImage(out vec4 c, in vec2 f) {}\n")
    monkeypatch.setenv(chapters.ENV_VAR, str(mine))
    r = run("chapters")
    assert (r.exit_code, r.stdout) == (0, "01  only                 only\n")


def test_shipped_chapters_are_preferred_to_a_repository(tmp_path, monkeypatch):
    """In a wheel, ``resources.files("shadertoy_cli") / "_chapters"`` is a folder."""
    monkeypatch.delenv(chapters.ENV_VAR, raising=False)
    (tmp_path / "_chapters").mkdir()
    monkeypatch.setattr(chapters.resources, "files", lambda pkg: tmp_path)
    assert chapters.chapters_root() == tmp_path / "_chapters"


def test_no_chapters_is_an_error_not_an_empty_list(tmp_path, monkeypatch):
    monkeypatch.setenv(chapters.ENV_VAR, str(tmp_path))
    r = run("chapters")
    assert (r.exit_code, r.stdout) == (1, "")
    assert r.stderr == (f"{tmp_path}: error: no chapters here (from $SHADERTOY_CHAPTERS): a "
                        "chapter is a folder NN-slug/ holding an image.glsl\n")
    monkeypatch.setenv(chapters.ENV_VAR, str(tmp_path / "gone"))
    r = run("chapters", "sheet", "-o", str(tmp_path / "s.png"))
    assert r.exit_code == 1 and r.stderr.startswith(f"{tmp_path / 'gone'}: error: no such folder")
    assert not (tmp_path / "s.png").exists()


# --- metadata ---------------------------------------------------------------------------------

def test_one_version():
    r = run("--version")
    assert r.stdout == f"shadertoy, version {shadertoy_cli.__version__}\n"
    # the installed metadata is read from shadertoy_cli.__version__ (pyproject: dynamic)
    assert importlib.metadata.version("shadertoy-cli") == shadertoy_cli.__version__


def test_license_and_metadata():
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License\n") and "shadertoy-cli contributors" in text
    meta = importlib.metadata.metadata("shadertoy-cli")
    assert meta["License-Expression"] == "MIT"
    assert meta["Author"] == "shadertoy-cli contributors"
    assert "Environment :: Console" in meta.get_all("Classifier")


def test_shell_completion_comes_from_click():
    env = dict(os.environ, _SHADERTOY_COMPLETE="bash_complete", COMP_WORDS="shadertoy lint --f",
               COMP_CWORD="2")
    p = subprocess.run([sys.executable, "-m", "shadertoy_cli"], env=env, capture_output=True,
                       text=True, timeout=60)
    assert (p.returncode, p.stdout) == (0, "plain,--format\n")
    env.update(COMP_WORDS="shadertoy lint --format ", COMP_CWORD="3")
    p = subprocess.run([sys.executable, "-m", "shadertoy_cli"], env=env, capture_output=True,
                       text=True, timeout=60)
    assert p.stdout.split() == ["plain,gcc", "plain,json", "plain,sarif", "plain,github"]
