"""Renders are pure functions of their inputs: the same render written twice gives the same
bytes, in every format (no wall clock, no random id in any header).

The two runs differ in what a writer could leak: the clock's time zone (OpenEXR's capDate is
local time: UTC and UTC+14 never give the same string) and the wall clock itself (Matroska's
DateUTC counts nanoseconds; its SegmentUID is random unless the muxer runs bit-exact)."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from shadertoy_cli.cli import cli

SHADERS = Path(__file__).resolve().parent.parent / "shaders"
MOVING = ("void mainImage(out vec4 c, in vec2 f) "
          "{ c = vec4(fract(iTime), f.x / 64.0, f.y / 36.0, 1.0); }\n")

#: (-o name, shader, more options)
CASES = [
    ("o.png", None, ["--size", "64x36"]),
    ("o.exr", None, ["--size", "64x36"]),
    ("o.jpg", None, ["--size", "64x36"]),
    ("tiled.exr", None, ["--size", "64x36", "--tile", "32x16"]),
    ("f%02d.exr", None, ["--size", "64x36", "--frames", "2"]),
    ("o.gif", None, ["--size", "64x36", "--frames", "3"]),
    ("o.mp4", "sound", ["--size", "64x36", "--frames", "3"]),  # with its Sound pass as AAC
    ("o.webm", None, ["--size", "64x36", "--frames", "3"]),
    ("o.mov", None, ["--size", "64x36", "--frames", "2"]),
    ("o.mkv", "sound", ["--size", "64x36", "--frames", "3"]),
    ("o.wav", "sound", ["--duration", "0.05"]),
    ("gol.png", "game-of-life", ["--size", "32x18", "--frame", "3",
                                 "--save-state", "{out}/gol.state"]),
]


def _render_all(tmp_path: Path, out: Path, tz: str, monkeypatch) -> dict[str, bytes]:
    monkeypatch.setenv("TZ", tz)
    time.tzset()
    out.mkdir()
    moving = tmp_path / "moving.glsl"
    moving.write_text(MOVING)
    for name, shader, extra in CASES:
        src = str(SHADERS / shader) if shader else str(moving)
        args = [a.replace("{out}", str(out)) for a in extra]
        r = CliRunner().invoke(cli, ["render", src, "-o", str(out / name), *args])
        assert r.exit_code == 0, (name, r.output)
    return {p.name: p.read_bytes() for p in sorted(out.iterdir())}


def test_every_format_is_byte_identical_across_runs(tmp_path, monkeypatch):
    try:
        first = _render_all(tmp_path, tmp_path / "a", "UTC", monkeypatch)
        second = _render_all(tmp_path, tmp_path / "b", "Etc/GMT-14", monkeypatch)
    finally:
        monkeypatch.undo()
        time.tzset()
    assert sorted(first) == sorted(second)
    assert len(first) == len(CASES) + 2  # two sequence frames for one pattern, and the state
    differ = [name for name in first if first[name] != second[name]]
    assert differ == []


def test_an_exr_header_has_no_date(tmp_path):
    import OpenImageIO as oiio

    p = tmp_path / "m.glsl"
    p.write_text(MOVING)
    r = CliRunner().invoke(cli, ["render", str(p), "-o", str(tmp_path / "o.exr"),
                                 "--size", "8x4"])
    assert r.exit_code == 0, r.output
    inp = oiio.ImageInput.open(str(tmp_path / "o.exr"))
    names = [a.name for a in inp.spec().extra_attribs]
    inp.close()
    assert "Software" in names and "DateTime" not in names
