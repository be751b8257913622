"""What an install needs beyond the code: the chapters found wherever they are, glslang found
for this Python, one version, the metadata files, shell completion. (The real fresh-venv install
is tests/test_install.py, marked slow.)"""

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
from shadertoy_cli.lint import glslang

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


# --- finding glslangValidator ---------------------------------------------------------------

def fake_glslang(path: Path, needs_lib: Path | None = None) -> Path:
    """A stand-in that answers --version as glslang 13.1.1 does, and (like cmeel's binary,
    which has no RPATH) only when its lib/ folder is on LD_LIBRARY_PATH."""
    path.parent.mkdir(parents=True, exist_ok=True)
    check = (f'case ":$LD_LIBRARY_PATH:" in *":{needs_lib}:"*) ;; *) echo "error while loading '
             f'shared libraries" >&2; exit 127;; esac\n') if needs_lib else ""
    path.write_text(f"#!/bin/sh\n{check}echo 'Glslang Version: 11:13.1.1'\n")
    path.chmod(0o755)
    return path


@pytest.fixture
def no_glslang(tmp_path, monkeypatch):
    """No glslangValidator anywhere: not named, not on PATH, not beside a (made-up) Python."""
    monkeypatch.delenv(glslang.ENV_VAR, raising=False)
    monkeypatch.setenv("PATH", str(tmp_path / "empty-bin"))
    monkeypatch.setattr(sys, "executable", str(tmp_path / "venv" / "bin" / "python"))
    monkeypatch.setattr(sys, "path", [p for p in sys.path
                                      if not (Path(p or ".") / glslang.CMEEL_PREFIX).exists()])


def test_the_glslang_extra_is_found_for_this_python_with_its_libraries(tmp_path, monkeypatch,
                                                                       no_glslang):
    site = tmp_path / "venv" / "lib" / "site-packages"
    prefix = site / glslang.CMEEL_PREFIX
    exe = fake_glslang(prefix / "bin" / "glslangValidator", needs_lib=prefix / "lib")
    on_path = fake_glslang(tmp_path / "empty-bin" / "glslangValidator")
    monkeypatch.setattr(sys, "path", [*sys.path, str(site)])
    v = glslang.find_validator()
    assert (v.path, v.version, v.lib_dir) == (str(exe), (13, 1, 1), str(prefix / "lib"))
    assert v.describe() == f"13.1.1 at {exe} (the glslang extra, shadertoy-cli[glslang])"
    # named explicitly, the binary inside a cmeel prefix gets its libraries too
    monkeypatch.setenv(glslang.ENV_VAR, str(exe))
    assert glslang.find_validator().lib_dir == str(prefix / "lib")
    # and PATH is used when nothing is installed for this Python
    monkeypatch.delenv(glslang.ENV_VAR)
    monkeypatch.setattr(sys, "path", [p for p in sys.path if p != str(site)])
    assert glslang.find_validator().describe() == f"13.1.1 at {on_path} (PATH)"


def test_glslang_beside_the_python_of_an_unactivated_venv(tmp_path, no_glslang):
    exe = fake_glslang(tmp_path / "venv" / "bin" / "glslangValidator")
    v = glslang.find_validator()
    assert v.describe() == f"13.1.1 at {exe} (beside {tmp_path / 'venv' / 'bin' / 'python'})"


def test_no_glslang_anywhere_says_how_to_get_one(tmp_path, no_glslang):
    r = run("lint", str(ROOT / "chapters" / "01-basic-march"))
    assert r.exit_code == 1
    assert r.stderr == (
        f"error: cannot find glslangValidator (not installed for this Python, not beside "
        f"{tmp_path / 'venv' / 'bin' / 'python'}, not on PATH); install it with `apt-get "
        "install glslang-tools` (Debian/Ubuntu) or `pip install 'shadertoy-cli[glslang]'`, or "
        "name the binary with --glslang or $SHADERTOY_GLSLANG\n")
    info = run("info")
    assert info.exit_code == 0
    assert "glslangValidator: unavailable: cannot find glslangValidator" in info.stdout


def test_info_names_the_glslang_lint_uses():
    try:
        v = glslang.find_validator()
    except glslang.ValidatorUnavailable:
        pytest.skip("no glslangValidator here")
    line = [x for x in run("info").stdout.splitlines() if x.startswith("glslangValidator: ")]
    assert line == [f"glslangValidator: {v.version_text} at {v.path} ({v.origin})"]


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
    assert "glslang" in meta.get_all("Provides-Extra")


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
