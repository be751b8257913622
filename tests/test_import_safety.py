"""`shadertoy import` pointed at places it must not harm (issue 12, items 1-2).

`--force` replaces only a shader folder, atomically; `--media` never follows a symlink out of
its folder, copies only what decodes as the image or volume it is bound as, and never widens a
file's permissions; the folder gets the umask's mode; the JSON may come from a pipe, a FIFO
(never waiting forever for a writer) or standard input.
"""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from shadertoy_cli.cli import cli
from shadertoy_cli.media import reading
from shadertoy_cli.site.folder import IMPORT_MARK

FIXTURES = Path(__file__).parent / "site_json_fixtures"
MEDIA = FIXTURES / "media"
SOUND = FIXTURES / "sound_media.json"
MULTI = FIXTURES / "multipass_api.json"
TEX = "3083c722c0c738cad0f468383167a0d246f91af2bfa373e9c5c094fb8c8413e0.png"


def run(*args: str, input: bytes | None = None):
    return CliRunner().invoke(cli, list(args), input=input, catch_exceptions=False)


def snapshot(folder: Path) -> dict[str, bytes | None]:
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None)
            for p in sorted(folder.rglob("*"))}


# --- --force replaces only a shader folder --------------------------------------------------

def test_force_refuses_a_home_directory_and_deletes_nothing(tmp_path):
    home = tmp_path / "home"
    (home / "photos").mkdir(parents=True)
    (home / "thesis.tex").write_text("years of work")
    (home / "photos" / "a.jpg").write_bytes(b"\xff\xd8")
    before = snapshot(home)
    r = run("import", str(SOUND), str(home), "--force")
    assert (r.exit_code, r.output) == (1, (
        f"{home}: error: --force replaces only a shader folder (pass files, shadertoy.toml and "
        "the media an import wrote), and this one holds photos/; remove what you want gone "
        "yourself, or import into a new folder\n"))
    assert snapshot(home) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["home"]


def test_force_refuses_the_current_directory_holding_the_json(tmp_path, monkeypatch):
    shutil.copy(SOUND, tmp_path / "s.json")
    monkeypatch.chdir(tmp_path)
    r = run("import", "s.json", ".", "--force")
    assert (r.exit_code, r.output) == (1, ".: error: --force will not replace the current "
                                          "directory or a folder holding it\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.json"]


def test_import_into_the_empty_current_directory_fills_that_directory(tmp_path, monkeypatch):
    """`mkdir s && cd s && shadertoy import ../s.json .`: the folder was renamed onto the
    empty directory, so the shell was left in a deleted directory (`ls` showed nothing) and
    the directory lost its own mode. Now the files are moved into it."""
    here = tmp_path / "s"
    here.mkdir()
    os.chmod(here, 0o750)
    ino = os.stat(here).st_ino
    monkeypatch.chdir(here)
    r = run("import", str(SOUND), ".")
    assert r.exit_code == 0, r.output
    assert os.stat(".").st_ino == ino and os.stat(here).st_ino == ino
    assert sorted(os.listdir(".")) == ["image.glsl", "shadertoy.toml", "sound.glsl"]
    assert stat.S_IMODE(os.stat(here).st_mode) == 0o750
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s"]  # no temporary folder left


def test_force_refuses_a_folder_holding_the_json_it_imports(tmp_path):
    """The JSON named like a pass file inside the folder --force replaces was deleted."""
    folder = tmp_path / "o"
    folder.mkdir()
    (folder / "image.glsl").write_text("void mainImage(out vec4 c, in vec2 f) { c = vec4(1); }")
    shutil.copy(SOUND, folder / "buffer_a.glsl")
    before = snapshot(folder)
    r = run("import", str(folder / "buffer_a.glsl"), str(folder), "--force")
    assert (r.exit_code, r.output) == (1, (
        f"{folder}: error: --force will not replace a folder holding {folder / 'buffer_a.glsl'}"
        ", the JSON being imported; move it out first\n"))
    assert snapshot(folder) == before


def test_force_refuses_a_folder_holding_the_current_directory(tmp_path, monkeypatch):
    (tmp_path / "o" / "image.glsl").parent.mkdir()
    (tmp_path / "o" / "image.glsl").write_text("x")
    monkeypatch.chdir(tmp_path / "o")
    r = run("import", str(SOUND), str(tmp_path / "o"), "--force")
    assert r.exit_code == 1 and "current directory" in r.output


@pytest.mark.parametrize("extra", ["notes.txt", ".git/", "media/", "image.glsl -> link"])
def test_force_refuses_a_shader_folder_with_anything_more(tmp_path, extra):
    dest = tmp_path / "o"
    dest.mkdir()
    (dest / "shadertoy.toml").write_text("")
    (tmp_path / "target.glsl").write_text("mine")
    if extra.endswith("/"):
        (dest / extra.rstrip("/")).mkdir()
        (dest / extra.rstrip("/") / "x").write_text("x")
        (dest / "image.glsl").write_text("x")
    elif "->" in extra:
        (dest / "image.glsl").symlink_to(tmp_path / "target.glsl")
    else:
        (dest / extra).write_text("x")
        (dest / "image.glsl").write_text("x")
    before = snapshot(dest)
    r = run("import", str(SOUND), str(dest), "--force")
    assert r.exit_code == 1 and "--force replaces only a shader folder" in r.output
    assert snapshot(dest) == before and (tmp_path / "target.glsl").read_text() == "mine"


def test_force_replaces_a_folder_import_wrote_media_and_all(tmp_path):
    dest = tmp_path / "o"
    assert run("import", str(MULTI), str(dest), "--media", str(MEDIA)).exit_code == 0
    assert (dest / "shadertoy.toml").read_text().startswith(IMPORT_MARK + "\n")
    assert (dest / "media" / TEX).is_file()
    r = run("import", str(SOUND), str(dest), "--force")
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in dest.iterdir()) == ["image.glsl", "shadertoy.toml",
                                                      "sound.glsl"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o"]


def test_force_refuses_an_imported_folder_once_a_stray_file_is_in_its_media(tmp_path):
    dest = tmp_path / "o"
    assert run("import", str(MULTI), str(dest), "--media", str(MEDIA)).exit_code == 0
    (dest / "media" / "mine.png").write_bytes(b"x")
    before = snapshot(dest)
    r = run("import", str(SOUND), str(dest), "--force")
    assert r.exit_code == 1 and r.output.endswith("holds media/mine.png; remove what you want "
                                                  "gone yourself, or import into a new folder\n")
    assert snapshot(dest) == before


def test_a_hand_made_media_folder_is_not_ours_to_replace(tmp_path):
    """Without the import's mark in shadertoy.toml, media/ is the user's own."""
    dest = tmp_path / "o"
    assert run("import", str(MULTI), str(dest), "--media", str(MEDIA)).exit_code == 0
    toml = dest / "shadertoy.toml"
    toml.write_text(toml.read_text().split("\n", 1)[1])
    r = run("import", str(SOUND), str(dest), "--force")
    assert r.exit_code == 1 and "holds media/" in r.output


def test_the_swap_is_one_exchange_where_linux_has_it(tmp_path, monkeypatch):
    """The old folder stays in place, whole, until the new one replaces it in one step."""
    from shadertoy_cli.site import folder as site_folder

    dest = tmp_path / "o"
    dest.mkdir()
    (dest / "image.glsl").write_text("old")
    seen = []
    real = site_folder._exchange

    def spy(a, b):
        seen.append(sorted(p.name for p in Path(b).iterdir()))  # dest, just before the swap
        return real(a, b)

    monkeypatch.setattr(site_folder, "_exchange", spy)
    assert run("import", str(SOUND), str(dest), "--force").exit_code == 0
    assert seen == [["image.glsl"]]
    assert (dest / "sound.glsl").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o"]


# --- permissions ----------------------------------------------------------------------------

def test_the_folder_gets_the_umask_mode_and_copies_are_never_wider(tmp_path):
    media = tmp_path / "m"
    media.mkdir()
    shutil.copy(MEDIA / TEX, media / TEX)
    os.chmod(media / TEX, 0o600)
    old = os.umask(0o022)
    try:
        r = run("import", str(MULTI), str(tmp_path / "o"), "--media", str(media))
    finally:
        os.umask(old)
    assert r.exit_code == 0, r.output
    assert stat.S_IMODE(os.stat(tmp_path / "o").st_mode) == 0o755
    assert stat.S_IMODE(os.stat(tmp_path / "o" / "image.glsl").st_mode) == 0o644
    assert stat.S_IMODE(os.stat(tmp_path / "o" / "media" / TEX).st_mode) == 0o600


# --- what --media may copy ------------------------------------------------------------------

def test_a_media_symlink_out_of_the_media_folder_is_refused(tmp_path):
    secret = tmp_path / "secret"
    secret.write_text("root:$6$hash")
    media = tmp_path / "m"
    media.mkdir()
    (media / TEX).symlink_to(secret)
    r = run("import", str(MULTI), str(tmp_path / "o"), "--media", str(media))
    assert (r.exit_code, r.output) == (1, (
        f"{media / TEX}: error: leads to {secret}, outside the --media folder {media}; refused "
        "(copy the file into it instead)\n"))
    assert not (tmp_path / "o").exists()


def test_a_media_symlink_inside_the_media_folder_is_followed(tmp_path):
    media = tmp_path / "m"
    (media / "store").mkdir(parents=True)
    shutil.copy(MEDIA / TEX, media / "store" / "rock.png")
    (media / TEX).symlink_to(media / "store" / "rock.png")
    r = run("import", str(MULTI), str(tmp_path / "o"), "--media", str(media))
    assert r.exit_code == 0, r.output
    assert not (tmp_path / "o" / "media" / TEX).is_symlink()
    assert (tmp_path / "o" / "media" / TEX).read_bytes() == (MEDIA / TEX).read_bytes()


@pytest.mark.parametrize("content,why", [
    (b"root:x:0:0:root:/root:/bin/bash\n", "cannot read image: "),
    (b"\x89PNG\r\n\x1a\n" + b"\0" * 40, "cannot read image: "),
])
def test_media_must_be_the_image_it_claims(tmp_path, content, why):
    media = tmp_path / "m"
    media.mkdir()
    (media / TEX).write_bytes(content)
    r = run("import", str(MULTI), str(tmp_path / "o"), "--media", str(media))
    assert r.exit_code == 1
    assert r.output.startswith(f"{media / TEX}: error: is not the image it is bound as: {why}")
    assert r.output.count("\n") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m"]


def test_a_fifo_in_the_media_folder_is_refused_without_blocking(tmp_path):
    media = tmp_path / "m"
    media.mkdir()
    os.mkfifo(media / TEX)
    r = run("import", str(MULTI), str(tmp_path / "o"), "--media", str(media))
    assert (r.exit_code, r.output) == (1, f"{media / TEX}: error: cannot read media file: a "
                                          "FIFO (named pipe), not a regular file\n")


# --- where the JSON comes from --------------------------------------------------------------

def test_import_dash_reads_standard_input(tmp_path):
    r = run("import", "-", str(tmp_path / "o"), input=SOUND.read_bytes())
    assert r.exit_code == 0, r.output
    assert (tmp_path / "o" / "sound.glsl").is_file()
    r = run("import", "-", str(tmp_path / "p"), input=b"{")
    assert (r.exit_code, r.output) == (1, "<stdin>:1:2: error: invalid JSON: Expecting "
                                          "property name enclosed in double quotes\n")


def test_import_from_a_fifo_reads_what_its_writer_sends(tmp_path):
    fifo = tmp_path / "s.json"
    os.mkfifo(fifo)

    def write() -> None:
        time.sleep(0.2)  # the reader is waiting by now
        with open(fifo, "wb") as f:
            f.write(SOUND.read_bytes())

    t = threading.Thread(target=write)
    t.start()
    r = run("import", str(fifo), str(tmp_path / "o"))
    t.join()
    assert r.exit_code == 0, r.output
    assert (tmp_path / "o" / "sound.glsl").is_file()


def test_import_from_a_fifo_with_no_writer_gives_up(tmp_path, monkeypatch):
    monkeypatch.setattr(reading, "STREAM_IDLE_S", 0.3)
    fifo = tmp_path / "s.json"
    os.mkfifo(fifo)
    r = run("import", str(fifo), str(tmp_path / "o"))
    assert (r.exit_code, r.output) == (1, f"{fifo}: error: cannot read the pipe: no data in "
                                          "0.3 s (is anything writing to it?)\n")
    assert not (tmp_path / "o").exists()


def test_import_from_a_process_substitution_pipe(tmp_path):
    """`shadertoy import <(cat s.json) DIR`: a pipe named /dev/fd/N."""
    code = ("import sys; from shadertoy_cli.cli import main; sys.argv = ['shadertoy', "
            f"'import', '/dev/fd/0', {str(tmp_path / 'o')!r}]; main()")
    with open(SOUND, "rb") as f:
        p = subprocess.run([sys.executable, "-c", code], input=f.read(), capture_output=True, timeout=60)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "o" / "sound.glsl").is_file()


def test_nan_is_not_json(tmp_path):
    p = tmp_path / "s.json"
    p.write_text('{"Shader": {"ver": "0.1", "renderpass": [{"channel": NaN}]}}')
    r = run("import", str(p), str(tmp_path / "o"))
    assert (r.exit_code, r.output) == (1, f"{p}: error: invalid JSON: NaN is not a JSON "
                                          "number\n")
