"""`shadertoy watch`: lint then render on every save, for real, in a child process."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from browser_fixtures import poll
from shadertoy_cli.media.output import read_image

SHADERTOY = Path(sys.executable).with_name("shadertoy")


def solid(r: float, g: float, b: float) -> str:
    return f"void mainImage(out vec4 c, in vec2 f)\n{{\n    c = vec4({r}, {g}, {b}, 1.0);\n}}\n"


def colour(path: Path) -> list[int] | None:
    try:
        return read_image(path)[0, 0, :3].tolist()
    except Exception:
        return None


def test_watch_rerenders_on_change_reports_errors_gcc_style_and_stops_on_ctrl_c(tmp_path):
    shader = tmp_path / "shader"
    shader.mkdir()
    image = shader / "image.glsl"
    image.write_text(solid(1.0, 0.0, 0.0), encoding="utf-8")
    out = tmp_path / "out.png"
    proc = subprocess.Popen([str(SHADERTOY), "watch", str(shader), "-o", str(out),
                             "--size", "16x9", "--debounce", "50"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=tmp_path)
    try:
        poll(lambda: colour(out) == [255, 0, 0], timeout=60)
        time.sleep(0.3)  # the watcher is set up right after the first render
        image.write_text(solid(0.0, 1.0, 0.0), encoding="utf-8")
        poll(lambda: colour(out) == [0, 255, 0], timeout=30)
        mtime = out.stat().st_mtime_ns
        # a broken save: lint's error in gcc form, and the last good output kept
        image.write_text("void mainImage(out vec4 c, in vec2 f)\n{\n    c = vec4(nope, 1.0);\n}\n",
                         encoding="utf-8")
        time.sleep(1.5)
        assert colour(out) == [0, 255, 0] and out.stat().st_mtime_ns == mtime
        image.write_text(solid(0.0, 0.0, 1.0), encoding="utf-8")
        poll(lambda: colour(out) == [0, 0, 255], timeout=30)
        assert out.stat().st_mtime_ns > mtime
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            stdout, stderr = proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            raise
    assert proc.returncode == 0, stderr
    assert "Traceback" not in stderr
    assert stderr.rstrip().endswith("stopped")
    assert "shader/image.glsl:3:14: error: 'nope': undeclared identifier" in stdout
    assert (stdout + stderr).count(str(out)) >= 3  # each render names its output (stdout)
    assert "not rendered" in stderr
    # nothing but the output is left beside it (the renders replaced it atomically)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.png", "shader"]
    assert os.listdir(shader) == ["image.glsl"]
