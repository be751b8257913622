"""The client's side of a farmed render: submit the plan's tasks a window at a time, hand their
frames back in order, and turn a cluster's failures into one clear error.

Frames come back in the order of the plan whatever order the workers finish in, so the writers
of :mod:`shadertoy_cli.media.output` (sequences, GIFs, stills, raw streams; each written
atomically) work as they do for one machine. At most a window of tasks (two per worker
thread) is in flight, so a client slower than the workers (encoding a GIF, say) does not make
them pile up every frame of the render in memory.

Progress is counted from the workers' own reports (:class:`~shadertoy_cli.farm.tasks.Drawn`,
Dask events marked with the plan's token), not from the chunks that have come back, so it
moves frame by frame while a chunk is drawn.

A worker that dies mid-task is Dask's to handle: the scheduler runs its tasks again on another
worker (up to ``distributed.scheduler.allowed-failures`` times, 3 by default). Every frame is a
pure function of its inputs, so the output is the same frame for frame. A task that fails
(a compile error, a timeout) fails the same way anywhere: it is raised once, here, and the
rest of the tasks are cancelled.
"""

from __future__ import annotations

import asyncio
import collections
import contextlib
import queue
import uuid
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Generator, Iterator

import numpy as np

from shadertoy_cli.errors import ClusterError, ShadertoyError
from shadertoy_cli.farm.plan import (FarmPlan, RenderOptions, auto_tile, one_worker_chunk, plan,
                                     plan_tiles)
from shadertoy_cli.farm.tasks import (PROGRESS_TOPIC, ChunkResult, Drawn, frames_of,
                                     render_chunk, state_of)
from shadertoy_cli.media.output import SequenceWriter
from shadertoy_cli.render import tiles
from shadertoy_cli.render.plan import needs_history
from shadertoy_cli.shader import Shader, load_path, locate

if TYPE_CHECKING:
    from shadertoy_cli.render.job import RenderJob, ResolvedJob

#: Tasks in flight per worker thread.
WINDOW_PER_THREAD = 2
#: The longest the client waits for a chunk without looking at progress again (a safeguard:
#: each report and each chunk's end wake it at once).
WAKE_S = 1.0


def aligned(arr: np.ndarray) -> np.ndarray:
    """``arr`` as the writers need it. Dask packs small buffers into one message, so a frame
    can arrive at an address its dtype is not aligned to (image libraries refuse such a float
    array); that one is copied."""
    return arr if arr.flags.aligned and arr.flags.c_contiguous else np.require(arr, None, ["C", "A"])


def worker_threads(client: Any) -> int:
    """Threads across the cluster's workers now (at least 1, for a cluster still starting)."""
    return max(1, sum(client.nthreads().values()))


def _failure(exc: BaseException, what: str) -> ShadertoyError:
    """A cluster's failure as one line."""
    import distributed

    if isinstance(exc, ShadertoyError):
        return exc
    if isinstance(exc, distributed.KilledWorker):
        return ClusterError(f"the Dask workers running {what} kept dying (a worker ran out of "
                            "memory or was killed); see the workers' logs")
    if isinstance(exc, (distributed.client.FutureCancelledError, asyncio.CancelledError)):
        return ClusterError(f"the Dask cluster cancelled {what} (was it shut down?)")
    return ClusterError(f"{what} failed on the Dask cluster: {type(exc).__name__}: {exc}")


class _Progress:
    """The frames a plan's tasks have drawn, from their :class:`Drawn` reports (which arrive
    on Dask's event loop thread) and the chunks that came back, reported to ``progress`` on the
    client's own thread, never going back (a chunk retried elsewhere starts again at 0)."""

    def __init__(self, farm_plan: FarmPlan, token: str,
                 progress: Callable[[int, int], None] | None):
        self.progress, self.token = progress, token
        self.total = sum(c.outputs // c.options.motion_blur for c in farm_plan.chunks)
        self.drawn: dict[int, int] = {}
        self.shown = 0
        self.wake: queue.SimpleQueue = queue.SimpleQueue()

    def on_event(self, event: Any) -> None:
        """Dask's handler for the topic: an event is ``(timestamp, message)``."""
        d = Drawn.from_event(event[1] if isinstance(event, tuple) else event)
        if d is not None and d.plan == self.token:  # not another render's on the scheduler
            self.drawn[d.chunk] = d.frames
            self.wake.put(None)

    def done(self, chunk: int, frames: int) -> None:
        self.drawn[chunk] = frames
        self.show()

    def show(self) -> None:
        done = min(self.total, max(self.shown, sum(self.drawn.values())))
        if self.progress is not None and done != self.shown:
            self.shown = done
            self.progress(done, self.total)

    def wait(self, future: Any) -> None:
        """Until ``future`` is done, showing progress as reports come."""
        future.add_done_callback(lambda _: self.wake.put(None))
        while not future.done():
            with contextlib.suppress(queue.Empty):
                self.wake.get(timeout=WAKE_S)
            self.show()


def run_plan(client: Any, farm_plan: FarmPlan, *, final_state: list | None = None,
             stats: list | None = None,
             progress: Callable[[int, int], None] | None = None) -> Iterator[Any]:
    """Run ``farm_plan`` on ``client``'s cluster; yields every emitted frame in order.

    ``final_state`` receives the last chunk's end state when it kept one; ``stats`` each
    chunk's :class:`~shadertoy_cli.farm.tasks.ChunkResult` less its frames; ``progress(done,
    total)`` the frames drawn so far, as the workers draw them."""
    chunks = farm_plan.chunks
    token = uuid.uuid4().hex[:8]
    counter = _Progress(farm_plan, token, progress)
    # (chunk, its index, the future whose result comes to the client, the task's own future)
    pending: collections.deque = collections.deque()
    states: dict[int, Any] = {}  # chunk index -> future of its end state, for the next chunk
    submitted = 0
    window = WINDOW_PER_THREAD * worker_threads(client)

    def submit() -> None:
        nonlocal submitted
        i, c = submitted, chunks[submitted]
        submitted += 1
        key = f"shadertoy-{i:05d}-{token}"
        prev = states.pop(i - 1) if c.chained else None
        task = client.submit(render_chunk, c, prev, key=key,
                             plan=token if progress is not None else None, index=i)
        result = task
        if c.keep_state and i + 1 < len(chunks):  # the state goes on to the next chunk
            states[i] = client.submit(state_of, task, key=f"shadertoy-state-{i:05d}-{token}")
            result = client.submit(frames_of, task, key=f"shadertoy-frames-{i:05d}-{token}")
        pending.append((c, i, result, task))

    if progress is not None:
        client.subscribe_topic(PROGRESS_TOPIC, counter.on_event)
        progress(0, counter.total)
    try:
        while submitted < len(chunks) or pending:
            while submitted < len(chunks) and len(pending) < window:
                submit()
            c, i, result, task = pending.popleft()
            try:
                if progress is not None:
                    counter.wait(result)
                res: ChunkResult = result.result()
            except Exception as e:
                raise _failure(e, c.label) from None
            del result, task
            counter.done(i, len(res.frames))
            if stats is not None:
                stats.append(ChunkResult([], None, res.stats, res.worker))
            if final_state is not None and res.state is not None and not pending \
                    and submitted == len(chunks):
                final_state.append(res.state)
            for arr in res.frames:
                yield arr if isinstance(arr, bytes) else aligned(arr)
            del res
            window = WINDOW_PER_THREAD * worker_threads(client)
    finally:
        left = [f for _, _, r, t in pending for f in (r, t)] + list(states.values())
        if left:
            client.cancel(left)
        if progress is not None:
            with contextlib.suppress(Exception):  # a client already closed has no topics
                client.unsubscribe_topic(PROGRESS_TOPIC)


class EncodedSequenceWriter(SequenceWriter):
    """A sequence whose frames come already encoded (the bytes of each file, from
    :attr:`~shadertoy_cli.farm.plan.Chunk.encode`), numbered and written as
    :class:`SequenceWriter` numbers and writes them."""

    def _write_file(self, path: str, item: Any) -> None:
        """The bytes of a file the worker encoded (renamed into place with the rest, as
        :class:`SequenceWriter` does: a sequence is written as a whole or not at all)."""
        with open(path, "wb") as f:
            f.write(item)


@contextlib.contextmanager
def _farm(job: RenderJob, r: ResolvedJob) -> Iterator[tuple[Any, Shader, RenderOptions]]:
    """The client of the cluster ``job`` names (``--cluster``) or of a local one it starts
    (``--workers``), the shader as the workers load it, and how they draw."""
    from shadertoy_cli.checks import rules
    from shadertoy_cli.farm.cluster import open_client

    rules.precheck(r.shader)  # the site's rules once, here, in the words of one machine
    # a worker's working folder is its own: the shader's files (and the stand-in) by absolute
    # path, which a worker on a shared file system finds as the client does
    shader = (job.shader if isinstance(job.shader, Shader)  # the site's JSON, imported
              else load_path(locate(job.shader).resolve()))
    stand_in = str(Path(job.stand_in).resolve()) if job.stand_in else None
    options = RenderOptions(r.spec.wants_float, job.zero_init, stand_in, job.timeout,
                            job.compile_timeout, job.read_timeout, ssaa=job.ssaa,
                            ssaa_filter=job.ssaa_filter, motion_blur=job.motion_blur)
    with open_client(job.cluster, job.workers) as client:
        yield client, shader, options


def farm_tiles(job: RenderJob, r: ResolvedJob, bands: list[list[tiles.Tile]], *,
               final_state: list | None = None) -> Generator[np.ndarray, None, None]:
    """The tiles of ``bands`` (:func:`shadertoy_cli.render.tiles.plan_tiles`) of the still
    ``r`` describes, one task each, in order: what
    :func:`~shadertoy_cli.render.tiles.draw_tile` makes on one machine."""
    with _farm(job, r) as (client, shader, options):
        farm_plan = plan_tiles(shader, r.size, r.run, options, bands,
                               state=r.resume, keep_last_state=final_state is not None)
        yield from run_plan(client, farm_plan, final_state=final_state)


def chunk_for(job: RenderJob, r: ResolvedJob, encode: str | None) -> int | None:
    """Frames per task: the user's --chunk; else, for a sequence on one local worker (no load
    to balance), fewer and larger chunks (:func:`~shadertoy_cli.farm.plan.one_worker_chunk`,
    counting output frames, not motion blur's sub-frames); else None, which leaves
    :func:`~shadertoy_cli.farm.plan.plan` its own choice (for a shader with buffers, a chain
    sized by the frames drawn, its history, not by the frames sent back)."""
    if job.chunk is not None or not (encode and job.workers == 1) or needs_history(r.shader):
        return job.chunk
    # a chunk holds its output frames (filtered down and averaged on the worker): r.size each
    return one_worker_chunk(r.run.outputs // job.motion_blur, r.size, r.spec.wants_float)


def farm_frames(job: RenderJob, r: ResolvedJob, *, final_state: list | None = None,
                note: Callable[[str], None] | None = None,
                encode: str | None = None,
                progress: Callable[[int, int], None] | None = None) -> Iterator[Any]:
    """The frames of a resolved render, drawn on the cluster ``job`` names (``--cluster``) or on
    a local one it starts (``--workers``), in order: arrays, or with ``encode`` (".png",
    ".exr") each frame's file as bytes, encoded by the workers, for
    :class:`EncodedSequenceWriter`. A big still (:func:`~shadertoy_cli.farm.plan.auto_tile`)
    is drawn in tiles and put together here. ``progress(done, total)`` is told the frames
    drawn as the workers draw them."""
    segments = [(st.frame, st) for st in r.states if r.resume is None or st.frame > r.resume.frame]
    if r.resume is not None:
        segments.insert(0, (r.resume.frame, r.resume))
    with _farm(job, r) as (client, shader, options):
        workers = job.workers or worker_threads(client)
        tile = (auto_tile(shader, r.size, options, workers)
                if encode is None and r.run.outputs == job.motion_blur else None)
        if tile is not None:
            yield _whole(client, r, plan_tiles(shader, r.size, r.run, options,
                                               tiles.plan_tiles(r.size, tile, job.ssaa,
                                                                job.ssaa_filter),
                                               state=r.resume,
                                               keep_last_state=final_state is not None),
                         final_state)
            return
        farm_plan = plan(shader, r.size, r.run, options, workers=workers,
                         chunk=chunk_for(job, r, encode), segments=segments,
                         keep_last_state=final_state is not None, encode=encode)
        text = farm_plan.note(r.shader.path)  # the shader as the user named it
        if text and note:
            note(text)
        yield from run_plan(client, farm_plan, final_state=final_state, progress=progress)


def _whole(client: Any, r: ResolvedJob, farm_plan: FarmPlan,
           final_state: list | None) -> np.ndarray:
    """The still of a plan of tiles, put together from its tiles as they come."""
    width, height = r.size
    out: np.ndarray | None = None
    # (run_plan first: it runs to its end before zip stops)
    for arr, c in zip(run_plan(client, farm_plan, final_state=final_state), farm_plan.chunks):
        t = c.tile
        assert t is not None
        if out is None:
            out = np.empty((height, width) + arr.shape[2:], arr.dtype)
        out[t.y:t.y + t.h, t.x:t.x + t.w] = arr
    assert out is not None
    return out
