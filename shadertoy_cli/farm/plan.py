"""The client's plan of a farmed render: which frames each task draws, and in what order.

A shader without buffers has no state: each frame depends only on its own inputs, so the frames
are cut into chunks that any worker may draw in any order. ``--ssaa`` and ``--motion-blur`` are
done where the frames are drawn: a chunk holds every sub-frame of its frames, and the worker
averages and filters them down before anything crosses the network.

A still can be cut into tiles instead (:func:`plan_tiles`): one task per tile of
:func:`shadertoy_cli.render.tiles.plan_tiles`, in the order of its bands. The user's ``--tile``
does this; a farm also tiles a still of at least :data:`AUTO_TILE_PIXELS` drawn pixels by itself
(:func:`auto_tile`), in full-width bands. A shader with buffers (or Cube A) is
a simulation: frame n needs frame n-1's buffers. Its frames are still cut into chunks, but
each chunk starts from the end state of the one before (a chain, one task at a time), so the
frames come back while it runs and no worker holds the whole render. Segment states
(``--resume-state``) start chains of their own, which then run side by side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Sequence

from shadertoy_cli.errors import format_message
from shadertoy_cli.frame import FrameInputs
from shadertoy_cli.passes import CUBE_SIZE
from shadertoy_cli.render import supersample, tiles
from shadertoy_cli.render.plan import FrameRun, needs_history
from shadertoy_cli.shader import Shader

#: At most this many frames per task by default: enough to amortise a task's compile (about
#: 12 ms for the draw-heavy example, docs/scaling.md), few enough to balance the load.
MAX_CHUNK = 16
#: Aim for this many chunks per worker, so a slow worker does not hold up the end.
CHUNKS_PER_WORKER = 4
#: A simulation's chain has at most this many tasks by default: ``--frame 99999`` of a shader
#: with buffers is 64 tasks of about 1,563 frames drawn, not 100,000 of one
MAX_CHAIN_TASKS = 64
#: A still of at least this many pixels drawn (its size times --ssaa squared) is tiled by a
#: farm without --tile: a 1920x1080 still, or 1024x1024 at --ssaa 2 (docs/scaling.md)
AUTO_TILE_PIXELS = 2_000_000
#: ... in bands of at least this many rows, so a task's fixed costs stay small next to its draw
MIN_BAND_ROWS = 64


#: One local worker (``--workers 1``) has no load to balance: a sequence's frames go in as few
#: chunks as hold at most this many bytes of pixels each, or :data:`MAX_CHUNK` frames where
#: that is more (a window of two chunks is held at once).
#: Each chunk restarts the GL worker's pipeline (a compile, then the first frame's latency and
#: the last frame's encode with the GL worker idle): ~30-50 ms a chunk here. Progress does not
#: wait for a chunk to end: its task reports the frames it has drawn (farm/tasks.py).
ONE_WORKER_CHUNK_BYTES = 256 << 20


def one_worker_chunk(outputs: int, size: tuple[int, int], float_output: bool) -> int:
    """Frames per task for one local worker drawing a sequence (whose worker-encoded files
    the client only writes): all of them, in as few chunks of about equal size as keep each
    within :data:`ONE_WORKER_CHUNK_BYTES`, though a chunk may always hold :data:`MAX_CHUNK`
    frames, as a cluster's does (16 frames of 3840x2160 RGBA8 are 506 MiB). Not
    for other outputs: a GIF or video is encoded on the client, in order, so a larger last
    chunk leaves more of that encode after the last draw."""
    frame_bytes = size[0] * size[1] * (16 if float_output else 4)
    cap = max(MAX_CHUNK, ONE_WORKER_CHUNK_BYTES // max(1, frame_bytes))
    per = max(1, min(cap, outputs))
    return math.ceil(outputs / math.ceil(outputs / per)) if outputs else 1


@dataclass(frozen=True)
class RenderOptions:
    """How every frame is drawn: the render API's keyword arguments."""

    float_output: bool = False
    zero_init: bool = True
    stand_in: str | None = None
    timeout: float | None = None
    compile_timeout: float | None = None
    read_timeout: float | None = None
    cube_size: int = CUBE_SIZE
    #: draw ``ssaa`` times the size each side, filtered down with ``ssaa_filter`` on the worker
    ssaa: int = 1
    ssaa_filter: str = supersample.DEFAULT_FILTER
    #: each output frame the average of this many consecutive frames drawn (its sub-frames)
    motion_blur: int = 1


@dataclass(frozen=True)
class Chunk:
    """One task: the frames of ``run`` drawn in order by one worker, those it flags sent back
    (a part of a simulation's history travels as its span, not frame by frame)."""

    shader: Shader
    size: tuple[int, int]
    run: FrameRun
    options: RenderOptions
    #: start from the end state of the chunk before it in the plan (a simulation's chain)
    chained: bool = False
    #: start from this state (a segment state the user gave); None: from frame 0 or the chain
    state: Any = None
    #: hand the end state back (for the next chunk of a chain, or ``--save-state``)
    keep_state: bool = False
    #: encode each frame in the worker as a file of this extension (".png", ".exr") and send
    #: the file's bytes: a sequence's frames, which the client then only writes
    encode: str | None = None
    #: draw only this tile of the ``size`` still (its frames' average, filtered down)
    tile: tiles.Tile | None = None

    @property
    def label(self) -> str:
        """``frames A-B`` of the frames sent back (or drawn, when none is), or the tile."""
        if self.tile is not None:
            t = self.tile
            return f"the {t.w}x{t.h} tile at ({t.x}, {t.y}) of the still"
        sent = self.run.sent
        ends = (sent[0], sent[-1]) if sent else (self.run.first(), self.run.last())
        a, b = (f.frame if f is not None else 0 for f in ends)
        return f"frames {a}-{b}" if a != b else f"frame {a}"

    @property
    def frames(self) -> list[FrameInputs]:
        """Every frame the task draws (made one by one: for tests and messages)."""
        return list(self.run.inputs())

    @property
    def outputs(self) -> int:
        return self.run.outputs


@dataclass(frozen=True)
class FarmPlan:
    chunks: list[Chunk]
    #: a simulation with no segment states: one chain, nothing runs side by side
    sequential: bool = False

    def note(self, shader_path: str) -> str | None:
        """What to tell the user before the render (why a simulation runs in order), or None."""
        if not self.sequential:
            return None
        return format_message(
            "has buffers, so each frame depends on the one before: its frames render in "
            "order, one task at a time on one worker (give segment states with "
            "--resume-state to render segments side by side; docs/scaling.md)",
            shader_path, severity="note")


def chunk_size(outputs: int, workers: int, asked: int | None = None) -> int:
    """Frames per task: ``asked``, else about :data:`CHUNKS_PER_WORKER` tasks per worker, at
    most :data:`MAX_CHUNK` frames each."""
    if asked is not None:
        return max(1, asked)
    return max(1, min(MAX_CHUNK, math.ceil(outputs / (CHUNKS_PER_WORKER * max(1, workers)))))


def plan(shader: Shader, size: tuple[int, int], run: FrameRun, options: RenderOptions, *,
         workers: int,
         chunk: int | None = None, segments: Sequence[tuple[int, Any]] = (),
         keep_last_state: bool = False, encode: str | None = None) -> FarmPlan:
    """Cut ``run`` (as :func:`shadertoy_cli.render.job.resolve` planned it: with history
    from frame 0 for a simulation) into tasks.

    ``segments`` are ``(frame, state)`` pairs: a simulation's frames from ``frame`` on may
    start from ``state`` instead of from the frames before. ``keep_last_state`` asks the last
    chunk for its end state (``--save-state``); ``encode`` has the workers encode each frame
    as a file of that extension (:attr:`Chunk.encode`)."""
    n = chunk_size(run.outputs // options.motion_blur, workers, chunk)
    if not needs_history(shader):  # (the only shaders motion blur is for)
        n *= options.motion_blur  # whole frames: each with all its sub-frames
        return FarmPlan([Chunk(shader, size, run.part(i, i + n), options, encode=encode)
                         for i in range(0, len(run), n)])
    if chunk is None:  # a long history sent back sparsely: at most MAX_CHAIN_TASKS links
        n = max(n, math.ceil(len(run) / MAX_CHAIN_TASKS))
    starts = sorted(segments, key=lambda s: s[0])
    # each segment: its first position in frames, and the state it starts from
    bounds: list[tuple[int, Any]] = []
    for frame, state in starts:
        at = run.position(frame)
        if at is not None and (not bounds or at > bounds[-1][0]):
            bounds.append((at, state))
    if not bounds or bounds[0][0] > 0:
        bounds.insert(0, (0, None))
    chunks: list[Chunk] = []
    for s, (lo, state) in enumerate(bounds):
        last = s + 1 == len(bounds)
        hi = len(run) if last else bounds[s + 1][0]
        if not run.part(lo, hi).outputs and not (last and keep_last_state):
            continue  # history that a later segment's state makes unnecessary
        for i in range(lo, hi, n):
            j = min(i + n, hi)
            chunks.append(Chunk(shader, size, run.part(i, j), options, chained=i > lo, state=state if i == lo else None,
                                keep_state=j < hi, encode=encode))
    if keep_last_state:
        chunks[-1] = replace(chunks[-1], keep_state=True)
    return FarmPlan(chunks, sequential=all(c.chained for c in chunks[1:]))


def plan_tiles(shader: Shader, size: tuple[int, int], run: FrameRun, options: RenderOptions,
               bands: Sequence[Sequence[tiles.Tile]], *, state: Any = None,
               keep_last_state: bool = False) -> FarmPlan:
    """One task per tile of ``bands`` (:func:`shadertoy_cli.render.tiles.plan_tiles`), in
    order: each draws ``run`` (history, sub-frames) for its tile, starting from ``state``
    (``--resume-state``) when given. ``keep_last_state`` asks the last tile for its end state
    (every tile simulates the buffers whole)."""
    chunks = [Chunk(shader, size, run, options, state=state, tile=t)
              for row in bands for t in row]
    if keep_last_state:
        chunks[-1] = replace(chunks[-1], keep_state=True)
    return FarmPlan(chunks)


def auto_tile(shader: Shader, size: tuple[int, int], options: RenderOptions,
              workers: int) -> tuple[int, int] | None:
    """The tile a farm cuts a still into by itself (full-width bands, about
    :data:`CHUNKS_PER_WORKER` per worker, at least :data:`MIN_BAND_ROWS` rows each), or None
    to draw it as one task: when it has fewer than :data:`AUTO_TILE_PIXELS` pixels to draw, or
    has buffers (each tile would simulate them again, whole)."""
    width, height = size
    if needs_history(shader) or width * height * options.ssaa ** 2 < AUTO_TILE_PIXELS:
        return None
    bands = min(CHUNKS_PER_WORKER * max(1, workers), height // MIN_BAND_ROWS)
    if bands < 2:
        return None
    return (width, math.ceil(height / bands))
