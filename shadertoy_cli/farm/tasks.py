"""What a Dask worker runs: the frames of one chunk, or one golden case, through the public
render API (:func:`shadertoy_cli.render.api.iter_frames`).

The render API keeps one GL worker process per process, so a Dask worker process keeps its GL
worker, and the GL context in it, for every task it runs. A lock keeps two tasks of a Dask
worker with several threads from using that one GL worker at once.

While a chunk is drawn its task tells the client how far it is (:class:`Drawn`, on the plan's
Dask event topic), so progress moves frame by frame however large the chunks are.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import socket
import tempfile
import threading
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Iterable, Iterator

import numpy as np

from shadertoy_cli.farm.plan import Chunk
from shadertoy_cli.media.output import FrameWriter, write_still

_GL_LOCK = threading.Lock()

#: A task reports its progress at most this often (so a farm of hundreds of workers sends the
#: scheduler a few messages a second each, not one a frame).
PROGRESS_EVERY_S = 0.25


#: The Dask event topic of every render's progress. One for all: a scheduler keeps each topic
#: it has seen, with its last events (``distributed.admin.low-level-log-length``, 1000), for
#: as long as it runs, so a topic per render would grow a shared scheduler by ~0.3 MB a render.
PROGRESS_TOPIC = "shadertoy-progress"


@dataclass(frozen=True)
class Drawn:
    """A task's message while it runs: ``frames`` of the frames that chunk ``chunk`` of the
    plan ``plan`` (a token of the render's own) sends back are drawn. It travels as a Dask
    event on :data:`PROGRESS_TOPIC` (:meth:`to_event`: events must be msgpack data)."""

    plan: str
    chunk: int
    frames: int

    def to_event(self) -> dict[str, Any]:
        return {"plan": self.plan, "chunk": self.chunk, "frames": self.frames}

    @classmethod
    def from_event(cls, msg: Any) -> Drawn | None:
        """The message of an event on :data:`PROGRESS_TOPIC`, or None for anything else."""
        try:
            return cls(str(msg["plan"]), int(msg["chunk"]), int(msg["frames"]))
        except (TypeError, KeyError, ValueError):
            return None


class _Reporter:
    """Sends :class:`Drawn` for chunk ``chunk`` of plan ``plan``, at most every
    :data:`PROGRESS_EVERY_S` (nothing outside a Dask worker, or without a plan)."""

    def __init__(self, plan: str | None, chunk: int):
        self.plan, self.chunk, self.last = plan, chunk, time.monotonic()
        self.worker: Any = None
        if plan is not None:
            from distributed import get_worker

            try:
                self.worker = get_worker()
            except ValueError:  # called outside a worker (a test, the bench)
                self.worker = None

    def counted(self, frames: Iterable[Any]) -> Iterator[Any]:
        for n, arr in enumerate(frames, 1):
            yield arr
            now = time.monotonic()
            if self.worker is not None and now - self.last >= PROGRESS_EVERY_S:
                self.last = now
                assert self.plan is not None
                self.worker.log_event(PROGRESS_TOPIC, Drawn(self.plan, self.chunk, n).to_event())


@dataclass(frozen=True)
class ChunkResult:
    #: the frames flagged in the chunk's ``emit``, in order: arrays, or with ``Chunk.encode``
    #: the bytes of each frame's file
    frames: list[Any] = field(repr=False)
    #: the buffers after the chunk's last frame (when asked for)
    state: Any = None
    #: the render API's RenderStats of the chunk
    stats: Any = None
    #: where it ran: "host:pid"
    worker: str = ""


def _prepare_process() -> None:
    proc = mp.current_process()
    if proc.daemon:
        # Dask starts its worker processes as daemons, and a daemon may not start children.
        # The GL worker is one that exits with this process anyway: its pipe closes.
        proc.daemon = False
    if _in_the_clients_process():
        # --workers 1: the Dask worker is the caller's own process, whose GL worker was forked
        # before Dask started (farm/cluster.py). A later one (after a failed render ended it)
        # is forked as one process forks it: spawning would re-run a calling script that has
        # no `if __name__ == "__main__":` guard
        return
    # A Dask worker runs threads (its event loop, comms): forking it could hand the GL worker a
    # lock held by one of them. With moderngl imported, the render API spawns its GL worker.
    import moderngl  # noqa: F401


def _in_the_clients_process() -> bool:
    """Whether this task runs on the in-process worker of ``--workers 1`` (Dask's in-process
    transport, ``inproc://``), in the client's own process."""
    from distributed import get_worker

    try:
        return str(get_worker().address).startswith("inproc://")
    except ValueError:  # not on a Dask worker at all
        return False


def render_chunk(chunk: Chunk, state: Any = None, *, plan: str | None = None,
                 index: int = 0) -> ChunkResult:
    """Draw ``chunk``'s frames, starting from ``chunk.state``, else ``state`` (the end state of
    the chunk before it in a chain), else frame 0. Each frame sent back is its sub-frames'
    average (``--motion-blur``) filtered down (``--ssaa``), as one process makes it; a tile's
    chunk sends back its tile alone. With a ``plan`` token, the frames drawn so far are
    reported as :class:`Drawn` for chunk ``index`` of that plan."""
    from shadertoy_cli.render import motion_blur, supersample
    from shadertoy_cli.render.api import iter_frames
    from shadertoy_cli.render.tiles import draw_tile

    _prepare_process()
    start = chunk.state if chunk.state is not None else state
    if chunk.chained and start is None:
        raise ValueError(f"{chunk.label}: a chained chunk was given no state")
    final: list | None = [] if chunk.keep_state else None
    stats: list = []
    o = chunk.options
    kw: dict[str, Any] = dict(
        float_output=o.float_output, zero_init=o.zero_init, stand_in=o.stand_in,
        timeout=o.timeout, compile_timeout=o.compile_timeout, read_timeout=o.read_timeout,
        cube_size=o.cube_size, resume=start, final_state=final, stats=stats)
    with _GL_LOCK, tempfile.TemporaryDirectory(prefix="shadertoy-farm-") as tmp:
        frames: list[Any]
        if chunk.tile is not None:
            tile = draw_tile(chunk.shader, chunk.size, chunk.run, chunk.tile, ssaa=o.ssaa,
                             filter_name=o.ssaa_filter, **kw)
            return _result([tile], final, stats)
        big = (chunk.size[0] * o.ssaa, chunk.size[1] * o.ssaa)
        drawn = iter_frames(chunk.shader, big, chunk.run, **kw)
        drawn = motion_blur.average(drawn, o.motion_blur)
        drawn = supersample.downsample_frames(drawn, o.ssaa, o.ssaa_filter)
        drawn = _Reporter(plan, index).counted(drawn)
        if chunk.encode:  # each frame encoded while the GL worker draws the next
            encoder = _FileBytes(Path(tmp) / f"frame{chunk.encode}")
            with encoder:
                for arr in drawn:
                    encoder.add(arr)
            frames = encoder.files
        else:
            frames = list(drawn)
    return _result(frames, final, stats)


def _result(frames: list[Any], final: list | None, stats: list) -> ChunkResult:
    return ChunkResult(frames, final[0] if final else None, stats[0] if stats else None,
                       f"{socket.gethostname()}:{os.getpid()}")


class _FileBytes(FrameWriter):
    """Each frame as the bytes of the file a sequence writes for it: the same writer with the
    same settings as :class:`~shadertoy_cli.media.output.SequenceWriter` (so the same bytes),
    and, as there, on a thread of lower priority that fills the time the draw leaves instead of
    preempting llvmpipe's rasterizer threads (docs/bench.md)."""

    def __init__(self, path: Path):
        self.path = path
        self.files: list[bytes] = []
        super().__init__()

    def _encode(self, arr: np.ndarray) -> None:
        write_still(self.path, arr, fast=True)
        self.files.append(self.path.read_bytes())


def frames_of(result: ChunkResult) -> ChunkResult:
    """``result`` without its state (which goes to the next chunk, not to the client)."""
    return replace(result, state=None)


def state_of(result: ChunkResult) -> Any:
    return result.state


def render_golden_case(case: Any, timeout: float | None) -> list[np.ndarray]:
    """Every frame of one golden case (:func:`shadertoy_cli.golden.check.render_case`)."""
    from shadertoy_cli.golden.check import render_case

    _prepare_process()
    with _GL_LOCK:
        return render_case(case, timeout)


def worker_gl_info() -> dict[str, str]:
    """The GL vendor, renderer and version a worker renders with."""
    from shadertoy_cli.render.api import gl_info

    _prepare_process()
    with _GL_LOCK:
        return gl_info()
