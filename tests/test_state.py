"""Resumable simulations: a render split into segments with --save-state/--resume-state is bit
for bit the one run, and a state file that does not fit is refused in one line (real GL)."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from shadertoy_cli.cli import cli
from shadertoy_cli.frame import frame_span
from shadertoy_cli.media.output import read_image
from shadertoy_cli.render import state as st
from shadertoy_cli.render.api import render_frames
from shadertoy_cli.shader import load_shader

ROOT = Path(__file__).resolve().parent.parent
LIFE = ROOT / "shaders" / "game-of-life"
BLUR = ROOT / "shaders" / "blur"
CUBE = Path(__file__).parent / "fixtures" / "cube_feedback"
SIZE = "48x27"


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def frames_in(folder: Path) -> dict[str, np.ndarray]:
    return {p.name: read_image(p) for p in sorted(folder.glob("*.png"))}


def render(shader, folder: Path, frames: str, *extra) -> dict[str, np.ndarray]:
    folder.mkdir(exist_ok=True)
    r = run("render", shader, "-o", folder / "%04d.png", "--size", SIZE, "--frames", frames,
            *extra)
    assert r.exit_code == 0, r.output
    return frames_in(folder)


@pytest.mark.parametrize("shader", [LIFE, BLUR], ids=["game-of-life", "blur"])
def test_segments_on_different_runs_equal_one_run(shader, tmp_path):
    whole = render(shader, tmp_path / "whole", "0:12", "--save-state", tmp_path / "whole.state")
    s1, s2 = tmp_path / "s1.state", tmp_path / "s2.state"
    seg = tmp_path / "seg"
    render(shader, seg, "0:5", "--save-state", s1)
    render(shader, seg, "5:9", "--resume-state", s1, "--save-state", s2)
    render(shader, seg, "9:12", "--resume-state", s2, "--save-state", tmp_path / "s3.state")
    got = frames_in(seg)
    assert list(got) == list(whole) == [f"{n:04d}.png" for n in range(12)]
    for name in whole:
        assert np.array_equal(got[name], whole[name]), name
    a, b = st.load_state(tmp_path / "whole.state"), st.load_state(tmp_path / "s3.state")
    assert a.frame == b.frame == 12 and set(a.buffers) == set(b.buffers)
    for name in a.buffers:
        assert a.buffers[name].dtype == np.float32
        assert np.array_equal(a.buffers[name], b.buffers[name]), name


def test_a_resumed_render_skips_to_later_frames(tmp_path):
    # resuming at 5 and asking for 8:10 draws 5, 6, 7 silently
    whole = render(LIFE, tmp_path / "whole", "0:10")
    render(LIFE, tmp_path / "a", "0:5", "--save-state", tmp_path / "s.state")
    got = render(LIFE, tmp_path / "b", "8:10", "--resume-state", tmp_path / "s.state")
    assert list(got) == ["0008.png", "0009.png"]
    assert all(np.array_equal(got[n], whole[n]) for n in got)


def test_the_state_is_what_carries_the_simulation():
    life = load_shader(LIFE)
    fin: list = []
    whole = render_frames(life, (32, 18), frame_span(0, 8), final_state=fin)
    assert fin[0].frame == 8
    blank = st.SimState(4, (32, 18), 60.0, st.sources_hash(life),
                        {"Buffer A": np.zeros((18, 32, 4), np.float32)})
    from_blank = render_frames(life, (32, 18), frame_span(4, 8), resume=blank)
    assert not np.array_equal(from_blank[-1], whole[-1])  # a dead board stays dead


def test_cube_a_state_is_saved_and_resumed(tmp_path):
    cube = load_shader(CUBE)
    size, opts = (16, 8), {"cube_size": 8}
    whole = render_frames(cube, size, frame_span(0, 9), **opts)
    fin: list = []
    render_frames(cube, size, frame_span(0, 4), final_state=fin, **opts)
    assert fin[0].buffers["Cube A"].shape == (6, 8, 8, 4)
    assert fin[0].buffers["Cube A"].dtype == np.float16
    st.save_state(tmp_path / "c.state", fin[0])
    rest = render_frames(cube, size, frame_span(4, 9), resume=st.load_state(tmp_path / "c.state"),
                         **opts)
    for n, (a, b) in enumerate(zip(whole[4:], rest), 4):
        assert np.array_equal(a, b), n
    blank = st.SimState(4, size, 60.0, st.sources_hash(cube),
                        {"Cube A": np.zeros((6, 8, 8, 4), np.float16)}, cube_size=8)
    assert not np.array_equal(render_frames(cube, size, frame_span(4, 5), resume=blank,
                                            **opts)[0], whole[4])


def test_the_file_is_the_documented_npz(tmp_path):
    path = tmp_path / "s.state"
    render(BLUR, tmp_path / "out", "0:3", "--save-state", path)
    with np.load(path, allow_pickle=False) as z:
        assert sorted(z.files) == ["buffer_a", "buffer_b", "keyboard", "meta"]
        meta = json.loads(z["meta"].tobytes())
        assert z["buffer_a"].shape == (27, 48, 4) and z["keyboard"].shape == (3, 256)
    assert meta["format"] == st.FORMAT and meta["version"] == 1
    assert (meta["frame"], meta["width"], meta["height"], meta["fps"]) == (3, 48, 27, 30.0)
    assert meta["buffers"] == {"Buffer A": "buffer_a", "Buffer B": "buffer_b"}
    assert meta["sources_sha256"] == st.sources_hash(load_shader(BLUR))


def _rewrite(src: Path, dest: Path, **changes) -> None:
    """A copy of a state file with some arrays (or meta keys, as meta_KEY) changed."""
    with np.load(src, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(arrays["meta"].tobytes())
    for k, v in changes.items():
        if k.startswith("meta_"):
            meta[k[5:]] = v
        else:
            arrays[k] = v
    arrays["meta"] = np.frombuffer(json.dumps(meta).encode(), np.uint8)
    with open(dest, "wb") as f:
        np.savez(f, **arrays)


def test_bad_state_files_are_refused_in_one_line(tmp_path, shader_file):
    good = tmp_path / "life.state"
    render(LIFE, tmp_path / "a", "0:4", "--save-state", good)
    blur_state = tmp_path / "blur.state"
    render(BLUR, tmp_path / "b", "0:4", "--save-state", blur_state)
    (tmp_path / "junk.state").write_bytes(b"not a state at all\n")
    (tmp_path / "cut.state").write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    _rewrite(good, tmp_path / "v2.state", meta_version=2)
    _rewrite(good, tmp_path / "shape.state", buffer_a=np.zeros((3, 3, 4), np.float32))
    with zipfile.ZipFile(tmp_path / "nometa.state", "w") as z:
        z.writestr("x.npy", b"")
    cases = [
        ("junk.state", f"{SIZE}", "4:6", "not a usable simulation state: not an NPZ archive"),
        ("cut.state", f"{SIZE}", "4:6", "not a usable simulation state: a damaged NPZ archive"),
        ("nometa.state", f"{SIZE}", "4:6", "not a usable simulation state: "),
        ("v2.state", f"{SIZE}", "4:6", "format version 2; this shadertoy-cli reads version 1"),
        ("shape.state", f"{SIZE}", "4:6", "buffer_a is float32[3, 3, 4], expected float32[27, 48, 4]"),
        ("blur.state", f"{SIZE}", "4:6", "this state was saved by other sources"),
        ("life.state", "32x18", "4:6", "this state was saved at 48x27; this render is 32x18"),
        ("life.state", f"{SIZE}", "2:6", "this state continues at frame 4; this render starts at "
                                          "frame 2"),
    ]
    out = tmp_path / "out"
    out.mkdir()
    for name, size, frames, message in cases:
        r = run("render", LIFE, "-o", out / "%04d.png", "--size", size, "--frames", frames,
                "--resume-state", tmp_path / name)
        assert r.exit_code == 1, (name, r.output)
        line = r.output.strip()
        assert "\n" not in line and line.startswith(f"{tmp_path / name}: error: "), line
        assert message in line, (name, line)
        assert list(out.iterdir()) == [], name  # nothing written
    r = run("render", LIFE, "-o", out / "%04d.png", "--size", SIZE, "--frames", "4:6", "--fps",
            "60", "--resume-state", good)
    assert r.exit_code == 1 and "simulated at 30 fps; this render runs at 60" in r.output


def test_a_shader_without_buffers_has_no_state(shader_file, tmp_path):
    p = shader_file("void mainImage(out vec4 c, in vec2 f) { c = vec4(1.0); }\n")
    r = run("render", p, "-o", tmp_path / "x.png", "--save-state", tmp_path / "s.state")
    assert r.exit_code == 2 and "has no buffers, so there is no state to carry" in r.output
    assert not (tmp_path / "x.png").exists() and not (tmp_path / "s.state").exists()


@pytest.mark.parametrize("shader", [LIFE, BLUR], ids=["game-of-life", "blur"])
def test_a_state_every_n_frames_gives_the_segment_states_of_one_run(shader, tmp_path):
    size = "64x36"
    one, plain, resumed = tmp_path / "one", tmp_path / "plain", tmp_path / "resumed"
    r = run("render", shader, "-o", one / "%03d.png", "--size", size, "--frames", "0:12",
            "--state-every", 4, "--save-state", tmp_path / "state-%06d.npz")
    assert r.exit_code == 0, r.output
    states = [tmp_path / f"state-{n:06d}.npz" for n in (4, 8, 12)]
    assert sorted(tmp_path.glob("*.npz")) == states
    assert r.output.splitlines()[-3:] == [str(p) for p in states]  # listed with the frames
    assert [st.load_state(p).frame for p in states] == [4, 8, 12]
    # the frames are those of one uncut run, and the last state is its --save-state
    r = run("render", shader, "-o", plain / "%03d.png", "--size", size, "--frames", "0:12",
            "--save-state", tmp_path / "end.npz")
    assert r.exit_code == 0, r.output
    got, want = frames_in(one), frames_in(plain)
    assert list(got) == list(want) == [f"{n:03d}.png" for n in range(12)]
    assert all(np.array_equal(got[k], want[k]) for k in want)
    end, last = st.load_state(tmp_path / "end.npz"), st.load_state(states[-1])
    assert all(np.array_equal(end.buffers[k], last.buffers[k]) for k in end.buffers)
    # a later run from the state at 8 draws frames 8-11 bit for bit as the one run did
    r = run("render", shader, "-o", resumed / "%03d.png", "--size", size, "--frames", "8:12",
            "--resume-state", states[1])
    assert r.exit_code == 0, r.output
    again = frames_in(resumed)
    assert list(again) == [f"{n:03d}.png" for n in range(8, 12)]
    assert all(np.array_equal(again[k], want[k]) for k in again)


def test_states_are_taken_at_multiples_of_n_and_at_the_end(tmp_path):
    from shadertoy_cli.render.checkpoints import state_frames
    from shadertoy_cli.render.plan import FrameRun

    assert state_frames(FrameRun.listed(frame_span(0, 12, fps=60.0)), 4) == [4, 8, 12]
    assert state_frames(FrameRun.listed(frame_span(0, 10, fps=60.0)), 4) == [4, 8, 10]
    assert state_frames(FrameRun.listed(frame_span(5, 9, fps=60.0)), 4) == [8, 9]
    assert state_frames(FrameRun.listed(frame_span(0, 3, fps=60.0)), 1) == [1, 2, 3]
    # a still of frame 10 simulates frames 0-10: the states along the way, then the end
    r = run("render", LIFE, "-o", tmp_path / "x.png", "--size", "16x9", "--frame", 10,
            "--state-every", 4, "--save-state", tmp_path / "s%03d.npz")
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in tmp_path.glob("*.npz")) == ["s004.npz", "s008.npz",
                                                               "s011.npz"]
    # resumed from frame 4: states from there on
    r = run("render", LIFE, "-o", tmp_path / "y.png", "--size", "16x9", "--frame", 10,
            "--resume-state", tmp_path / "s004.npz", "--state-every", 3,
            "--save-state", tmp_path / "t%03d.npz")
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in tmp_path.glob("t*.npz")) == ["t006.npz", "t009.npz",
                                                                "t011.npz"]
    assert np.array_equal(read_image(tmp_path / "x.png"), read_image(tmp_path / "y.png"))


def test_a_state_saved_with_ssaa_resumes_with_ssaa(tmp_path):
    """The buffers are drawn at the supersampled size, and so is the state: a --ssaa 2 state
    resumes a --ssaa 2 render (found in review: it was checked against the output's size and
    refused, "saved at 64x36; this render is 32x18") and equals the uncut render."""
    size = ("--size", "32x18", "--ssaa", "2")
    assert run("render", LIFE, "-o", tmp_path / "a.png", *size, "--frame", 6, "--save-state",
               tmp_path / "s.npz").exit_code == 0
    r = run("render", LIFE, "-o", tmp_path / "b.png", *size, "--frame", 12, "--resume-state",
            tmp_path / "s.npz")
    assert r.exit_code == 0, r.output
    assert run("render", LIFE, "-o", tmp_path / "c.png", *size, "--frame", 12).exit_code == 0
    assert (tmp_path / "b.png").read_bytes() == (tmp_path / "c.png").read_bytes()
    # a state of the other size is still refused, in one line
    r = run("render", LIFE, "-o", tmp_path / "d.png", "--size", "32x18", "--frame", 12,
            "--resume-state", tmp_path / "s.npz")
    assert r.exit_code == 1 and "saved at 64x36; this render is 32x18" in r.output
