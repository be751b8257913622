"""The frame writers (GIF, sequences) and the worker's outbox: pure Python, no GL."""

from __future__ import annotations

import os
import sys
import threading
import time

import numpy as np
import pytest
from PIL import Image

from shadertoy_cli.media import output

from shadertoy_cli.render import worker
from shadertoy_cli.errors import OutputError

W, H = 64, 32
COLOURS = np.array([[200, 30, 30], [30, 200, 30], [30, 30, 200], [240, 240, 240]], np.uint8)


def blocks(seed: int) -> np.ndarray:
    """An RGBA frame of 8x8 blocks in four flat colours: a palette from a quarter-size copy
    holds them exactly, so the GIF must give these pixels back unchanged."""
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, len(COLOURS), (H // 8, W // 8)).repeat(8, 0).repeat(8, 1)
    rgb = COLOURS[idx]
    return np.dstack([rgb, np.full((H, W), 255, np.uint8)])


def decoded(path) -> tuple[list[np.ndarray], list[int], list[tuple]]:
    """The GIF as shown: every frame composited, its delay, and the rectangle it stored."""
    frames, delays, boxes = [], [], []
    with Image.open(path) as im:
        assert im.info["loop"] == 0
        for i in range(im.n_frames):
            im.seek(i)
            boxes.append(im.dispose_extent)
            delays.append(im.info["duration"])
            frames.append(np.asarray(im.convert("RGB")))
    return frames, delays, boxes


def test_gif_frames_come_back_exactly(tmp_path):
    src = [blocks(i) for i in range(4)]
    with output.GifWriter(tmp_path / "a.gif", 30) as gif:
        for f in src:
            gif.add(f)
    frames, delays, boxes = decoded(tmp_path / "a.gif")
    assert len(frames) == 4
    for got, want in zip(frames, src):
        np.testing.assert_array_equal(got, want[..., :3])
    assert delays == [30, 40, 30, 30]
    assert boxes[0] == (0, 0, W, H)


def test_repeated_frames_lengthen_the_one_shown(tmp_path):
    a, b = blocks(1), blocks(2)
    with output.GifWriter(tmp_path / "a.gif", 30) as gif:
        for f in (a, a.copy(), a.copy(), b, b.copy()):
            gif.add(f)
    frames, delays, _ = decoded(tmp_path / "a.gif")
    assert len(frames) == 2
    np.testing.assert_array_equal(frames[1], b[..., :3])
    assert delays == [100, 70]  # frames 0-2 then 3-4 of a 30 fps timeline: 0, 100, 170 cs
    assert sum(delays) == sum(output.gif_delays_ms(5, 30))


def test_a_still_animation_is_one_frame_with_the_whole_duration(tmp_path):
    a = blocks(3)
    with output.GifWriter(tmp_path / "a.gif", 10) as gif:
        for _ in range(5):
            gif.add(a)
    frames, delays, _ = decoded(tmp_path / "a.gif")
    assert len(frames) == 1 and delays == [500]
    np.testing.assert_array_equal(frames[0], a[..., :3])


def test_a_partial_change_is_stored_as_its_rectangle(tmp_path):
    a = blocks(4)
    b = a.copy()
    b[8:16, 16:40, :3] = COLOURS[3] if (a[8, 16, :3] != COLOURS[3]).any() else COLOURS[0]
    b[9, 20, :3] = (10, 10, 10)  # one pixel of a colour the palette must learn
    with output.GifWriter(tmp_path / "a.gif", 30) as gif:
        gif.add(a)
        gif.add(b)
    frames, _, boxes = decoded(tmp_path / "a.gif")
    assert boxes[1] == (16, 8, 40, 16)  # x0, y0, x1, y1: only what changed is stored
    np.testing.assert_array_equal(frames[1], b[..., :3])  # outside the rectangle: kept


def test_changed_box():
    a = np.zeros((10, 20, 4), np.uint8)
    assert output._changed_box(None, a) == (0, 10, 0, 20)
    assert output._changed_box(a, a.copy()) is None
    b = a.copy()
    b[3, 5, 2] = 1  # one channel of one pixel
    b[6, 11, 0] = 9
    assert output._changed_box(a, b) == (3, 7, 5, 12)
    f = a.astype(np.float32)
    g = f.copy()
    g[9, 19, 3] = 0.5
    assert output._changed_box(f, g) == (9, 10, 19, 20)


def test_nothing_is_written_when_a_render_fails_part_way(tmp_path):
    dest = tmp_path / "a.gif"
    dest.write_bytes(b"old")
    with pytest.raises(RuntimeError):
        with output.GifWriter(dest, 30) as gif:
            gif.add(blocks(0))
            raise RuntimeError("the renderer failed")
    assert dest.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.gif"]


def test_an_encoder_error_reaches_the_caller_and_writes_nothing(tmp_path):
    dest = tmp_path / "a.gif"
    gif = output.GifWriter(dest, 30)
    gif.add(blocks(0))
    gif.add(np.zeros((8, 8, 4), np.uint8))
    with pytest.raises(OutputError, match=r"a\.gif: error: frame 1 is 8x8, the GIF is 64x32"):
        gif.close()
    assert not dest.exists() and not list(tmp_path.iterdir())


def test_no_frames_is_an_error(tmp_path):
    with pytest.raises(OutputError, match="no frames to write"):
        with output.GifWriter(tmp_path / "a.gif", 30):
            pass
    assert not list(tmp_path.iterdir())


def test_sequence_writer_numbers_frames_in_order(tmp_path):
    pattern = str(tmp_path / "f_%03d.png")
    src = [blocks(i) for i in range(3)]
    with output.SequenceWriter(pattern) as seq:
        for f in src:
            seq.add(f)
    assert seq.written == [pattern % i for i in range(3)]
    for path, want in zip(seq.written, src):
        np.testing.assert_array_equal(output.read_image(path), want)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="per-thread niceness is Linux's")
def test_the_encoder_runs_at_lower_priority(tmp_path):
    seen = []

    class Probe(output.FrameWriter):
        def _encode(self, arr):
            seen.append(os.getpriority(os.PRIO_PROCESS, threading.get_native_id()))

    base = os.getpriority(os.PRIO_PROCESS, 0)
    with Probe() as p:
        p.add(np.zeros((1, 1, 4), np.uint8))
    assert seen == [min(19, base + output.ENCODER_NICE)]
    assert os.getpriority(os.PRIO_PROCESS, 0) == base  # the caller's own thread is untouched


# --- the worker's outbox ---------------------------------------------------------------------

class SlowPipe:
    """A connection whose sends wait until the test lets them through."""

    def __init__(self, fail: bool = False):
        self.sent: list = []
        self.gate = threading.Semaphore(0)
        self.fail = fail

    def send(self, msg):
        self.gate.acquire()
        if self.fail:
            raise BrokenPipeError
        self.sent.append(msg)

    def send_bytes(self, data):
        self.sent.append(bytes(data))


def test_outbox_lets_the_gl_thread_run_ahead_within_its_limit(monkeypatch):
    monkeypatch.setattr(worker, "RUN_AHEAD_BYTES", 3000)
    pipe = SlowPipe()
    out = worker.Outbox(pipe)
    for i in range(3):  # 3 x 1000 bytes queue at once while nothing reaches the parent
        out.send(("frame", i), np.full(1000, i, np.uint8))
    blocked = threading.Event()
    done = threading.Event()

    def fourth():
        blocked.set()
        out.send(("frame", 3), np.full(1000, 3, np.uint8))
        done.set()

    t = threading.Thread(target=fourth)
    t.start()
    blocked.wait()
    assert not done.wait(0.2)  # over the limit: waits for the reader
    for _ in range(4):
        pipe.gate.release()
    t.join(5)
    assert done.is_set()
    out.send(("done",))
    pipe.gate.release()
    until = time.monotonic() + 5
    while len(pipe.sent) < 9 and time.monotonic() < until:
        time.sleep(0.01)
    assert pipe.sent[0::2][:4] == [("frame", i) for i in range(4)]
    assert [b[0] for b in pipe.sent[1:8:2]] == [0, 1, 2, 3]
    assert pipe.sent[-1] == ("done",)


def test_outbox_reports_a_parent_that_has_gone():
    pipe = SlowPipe(fail=True)
    out = worker.Outbox(pipe)
    out.send(("frame", 0), np.zeros(10, np.uint8))
    pipe.gate.release()
    until = time.monotonic() + 5
    while not out.broken and time.monotonic() < until:
        time.sleep(0.01)
    with pytest.raises(BrokenPipeError):  # as a direct send would: the worker then exits
        out.send(("frame", 1))
