"""The public rendering API: frames of a shader, drawn in a worker process that can be killed.

A GL draw cannot be interrupted from inside, so a shader that loops forever would hang the
process that issued it. All GL work therefore runs in a child process; the parent waits for
each frame with a deadline and kills the child when it passes. The child sends frames from a
thread of its own, so it draws ahead of a parent busy encoding (up to RUN_AHEAD_BYTES of frames
queued): readback, transfer and encoding overlap with drawing (docs/bench.md measures this).

One worker is kept alive and reused between calls (a context costs ~0.2 s to make).
"""

from __future__ import annotations

import atexit
import collections
import multiprocessing as mp
import sys
import threading
import time
import traceback
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, Iterable, Iterator, Sequence

import numpy as np

from shadertoy_cli import errors

from shadertoy_cli.checks import rules as checks
from shadertoy_cli.frame import MAX_SIZE, FrameInputs
from shadertoy_cli.passes import CUBE_SIZE
from shadertoy_cli.shader import Shader

if TYPE_CHECKING:
    from shadertoy_cli.render.state import SimState

#: Default limit for the GL work of one frame (and for compiling), in seconds.
DEFAULT_TIMEOUT = 60.0
#: Default limit for making the context and compiling every pass, in seconds: apart from the
#: frames', since a cold compile of a big shader can take longer than one of its frames.
DEFAULT_COMPILE_TIMEOUT = 60.0


@dataclass(frozen=True)
class RenderStats:
    context_s: float
    compile_s: float
    draw_s: float
    readback_s: float


def _check_size(size: tuple[int, int]) -> tuple[int, int]:
    w, h = int(size[0]), int(size[1])
    if w <= 0 or h <= 0 or w > MAX_SIZE or h > MAX_SIZE:
        raise errors.UsageError(f"size {w}x{h} is out of range (1..{MAX_SIZE} each side)")
    return w, h


# --- the worker process ----------------------------------------------------------------------

@dataclass(frozen=True)
class RenderRequest:
    """One job for the worker: what to draw and which frames to send back."""

    shader: Shader
    size: tuple[int, int]
    frames: tuple[FrameInputs, ...]
    #: per frame: read it back and send it (False: drawn only to advance buffer state)
    emit: tuple[bool, ...]
    float_output: bool = False
    zero_init: bool = True
    draw_only: bool = False
    stand_in: str | None = None
    cube_size: int = CUBE_SIZE
    #: the buffers to start from (``Renderer.buffer_state()`` of an earlier render), or None
    state_in: dict | None = None
    #: send every buffer back after the last frame, before "done"
    keep_state: bool = False


#: How far the worker may draw ahead of the reader, in bytes of frames waiting to be sent.
RUN_AHEAD_BYTES = 32 << 20


class _Outbox:
    """The worker's sending side: messages go out in order from a thread of their own.

    A frame is far larger than the pipe's buffer, so sending it blocks until the parent has read
    it all. Sent from the GL thread, that would stall drawing whenever the parent is busy
    encoding; from here, the GL thread draws the next frames meanwhile (up to
    :data:`RUN_AHEAD_BYTES` queued, and always at least one frame)."""

    def __init__(self, conn: Any) -> None:
        self.conn = conn
        self.items: collections.deque = collections.deque()  # (msg, data, size) to send
        self.room = threading.Condition()  # guards items, queued and broken
        self.queued = 0  # bytes of data in items and being sent
        self.broken = False
        threading.Thread(target=self._run, name="shadertoy-send", daemon=True).start()

    def send(self, msg: tuple, data: Any = None) -> None:
        """Queue ``msg``, then ``data`` (bytes-like) as a raw message after it. Raises
        BrokenPipeError once the parent has gone, as a direct send would."""
        size = memoryview(data).nbytes if data is not None else 0
        with self.room:
            self.room.wait_for(lambda: self.broken or self.queued == 0
                               or self.queued + size <= RUN_AHEAD_BYTES)
            if self.broken:
                raise BrokenPipeError("the parent process has gone")
            self.queued += size
            self.items.append((msg, data, size))
            self.room.notify_all()

    def _run(self) -> None:
        while True:
            with self.room:
                self.room.wait_for(lambda: self.items)
                msg, data, size = self.items.popleft()
            try:
                self.conn.send(msg)
                if data is not None:
                    self.conn.send_bytes(data)
            except (OSError, ValueError):  # the parent has gone: stop the GL thread too
                with self.room:
                    self.broken = True
                    self.room.notify_all()
                return
            with self.room:
                self.queued -= size
                self.room.notify_all()


def _worker_main(conn: Any) -> None:
    """Serve render jobs until the pipe closes. Owns the one GL context of the process."""
    from shadertoy_cli.render.gl import Renderer, SoundRenderer, create_context, gl_info

    ctx = None
    out = _Outbox(conn)
    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):
            break
        try:
            if ctx is None:
                t0 = time.perf_counter()
                ctx = create_context()
                ctx_s = time.perf_counter() - t0
            else:
                ctx_s = 0.0
            if job[0] == "info":
                out.send(("info", gl_info(ctx)))
                continue
            if job[0] == "sound":
                _, shader, blocks, inputs = job
                with SoundRenderer(shader, ctx=ctx) as snd:
                    out.send(("compiled", ctx_s, 0.0))
                    for b in range(blocks):
                        data = snd.block(b, inputs).tobytes()
                        out.send(("block",), data)
                out.send(("done",))
                continue
            req: RenderRequest = job[1]
            t0 = time.perf_counter()
            with Renderer(req.shader, req.size, float_output=req.float_output,
                          zero_init=req.zero_init, ctx=ctx, stand_in=req.stand_in,
                          cube_size=req.cube_size) as r:
                if req.state_in is not None:
                    r.load_buffer_state(req.state_in)
                r.finish()
                compile_s = time.perf_counter() - t0
                out.send(("compiled", ctx_s, compile_s))
                for inputs, emit in zip(req.frames, req.emit):
                    t1 = time.perf_counter()
                    r.draw(inputs)
                    if not emit:
                        continue
                    r.finish()
                    t2 = time.perf_counter()
                    if req.draw_only:
                        out.send(("drawn", t2 - t1))
                        continue
                    arr = r.read()  # a fresh array: the outbox may hold it while we draw on
                    t3 = time.perf_counter()
                    out.send(("frame", t2 - t1, t3 - t2), memoryview(arr).cast("B"))
                if req.keep_state:
                    out.send(("state", r.buffer_state()))
            out.send(("done",))
        except errors.CompileError as e:
            out.send(("compile_error", e.diagnostics))
        except errors.ShadertoyError as e:
            out.send(("error", type(e).__name__, str(e)))
        except Exception as e:  # a bug: report with its traceback, keep serving
            out.send(("error", "ShadertoyError",
                       f"internal error in the GL worker: {e!r}\n{traceback.format_exc()}"))


class _Worker:
    def __init__(self) -> None:
        # Forking a process that holds a GL context leaves the child's EGL unusable (it hangs).
        # Without moderngl imported the parent can hold no context, so fork (fast) is safe;
        # otherwise start a fresh interpreter.
        safe_fork = "fork" in mp.get_all_start_methods() and "moderngl" not in sys.modules
        method = "fork" if safe_fork else "spawn"
        mpctx = mp.get_context(method)
        self.conn, child = mpctx.Pipe()
        self.proc = mpctx.Process(target=_worker_main, args=(child,), daemon=True,
                                  name="shadertoy-gl")
        self.proc.start()
        child.close()

    def alive(self) -> bool:
        return self.proc.is_alive()

    def kill(self) -> None:
        try:
            self.proc.kill()
            self.proc.join(5)
        except Exception:
            pass
        try:
            self.conn.close()
        except Exception:
            pass

    def wait(self, timeout: float | None, what: str) -> None:
        if not self.conn.poll(timeout):
            self.kill()
            raise errors.RenderTimeout(what)

    def recv(self) -> Any:
        try:
            return self.conn.recv()
        except (EOFError, OSError):
            self.kill()
            raise errors.ShadertoyError(
                "error: the GL worker process died (a driver crash?); run `shadertoy info`"
            ) from None


_shared: _Worker | None = None


def _get_worker() -> _Worker:
    global _shared
    if _shared is None or not _shared.alive():
        _shared = _Worker()
    return _shared


def _drop_worker() -> None:
    global _shared
    if _shared is not None:
        _shared.kill()
        _shared = None


atexit.register(_drop_worker)


def _raise_from(msg: tuple) -> None:
    if msg[0] == "compile_error":
        raise errors.CompileError(msg[1])
    if msg[0] == "error":
        cls = getattr(errors, msg[1], errors.ShadertoyError)
        raise cls(msg[2])


def _describe(shader: Shader, inputs: FrameInputs | None, timeout: float) -> str:
    if inputs is None:
        return (f"{shader.path}: error: compiling took longer than {timeout:g} s "
                "(raise --compile-timeout to allow more)")
    return (f"{shader.path}: error: frame {inputs.frame} (iTime={inputs.time:g}) did not finish "
            f"within {timeout:g} s; the shader may loop forever or be too slow at this size "
            "(raise --timeout to allow more)")


def needs_history(shader: Shader) -> bool:
    """Whether frame N depends on frames before it (the shader has buffers or Cube A)."""
    return any(p.kind.value in ("buffer", "cubemap") for p in shader.passes.values())


def with_history(frames: Sequence[FrameInputs],
                 first: int = 0) -> tuple[list[FrameInputs], list[bool]]:
    """The frames to draw so stateful passes reach ``frames``: first..last at the same fps
    (``first`` > 0 when the buffers start from a saved state), with the requested ones marked to
    be sent back. Frames already consecutive from ``first`` cost nothing extra."""
    if not frames:
        return [], []
    fps = frames[0].fps
    wanted = {f.frame: f for f in frames}
    last = max(wanted)
    base = frames[0]
    out, emit = [], []
    for n in range(first, last + 1):
        f = wanted.get(n) or replace(base, time=n / fps, frame=n,
                                     mouse=base.mouse, keyboard=base.keyboard)
        out.append(f)
        emit.append(n in wanted)
    return out, emit


def plan_frames(shader: Shader, frames: Sequence[FrameInputs],
                first: int = 0) -> tuple[list[FrameInputs], list[bool]]:
    """What to draw for ``frames``: with buffers, every frame from 0 (or from ``first``, the
    frame a resumed state continues at; those asked for flagged True, the rest only advance the
    state); and the manifest's scripted input applied."""
    from shadertoy_cli.media.textures import apply_script

    if needs_history(shader):
        drawn, emit = with_history(frames, first)
    else:
        drawn, emit = list(frames), [True] * len(frames)
    return apply_script(shader.manifest, drawn), emit


def iter_frames(
    shader: Shader,
    size: tuple[int, int],
    frames: Sequence[FrameInputs],
    *,
    float_output: bool = False,
    zero_init: bool = True,
    timeout: float | None = DEFAULT_TIMEOUT,
    compile_timeout: float | None = DEFAULT_COMPILE_TIMEOUT,
    stats: list | None = None,
    draw_only: bool = False,
    emit: Sequence[bool] | None = None,
    stand_in: str | None = None,
    cube_size: int = CUBE_SIZE,
    resume: SimState | None = None,
    final_state: list | None = None,
) -> Iterator[np.ndarray]:
    """Render ``frames`` of ``shader`` at ``size``; yields (h, w, 4) arrays, row 0 at the top,
    one per frame asked for, in the order asked.

    uint8 RGBA as the site's canvas shows it, or float32 RGBA with ``float_output``. Without
    ``emit``, a shader with buffers is simulated from frame 0 so each frame reaches the site's
    state, and the manifest's scripted input is applied. With ``emit`` the caller has planned the
    frames: those flagged False are drawn (advancing buffers) but not sent back. Each frame (and
    the compile) must finish within ``timeout`` seconds, else the worker is killed and
    :class:`RenderTimeout` raised. ``stats``, when given, receives a :class:`RenderStats`.

    ``resume`` (a :class:`~shadertoy_cli.render.state.SimState`) starts the buffers from a saved
    state instead of frame 0: the frames must then start at or after its frame. ``final_state``,
    when given, receives the :class:`SimState` after the last frame drawn (the buffers'
    contents; a shader without buffers has an empty one).
    """
    w, h = _check_size(size)
    frames = list(frames)
    if resume is not None and frames:
        from shadertoy_cli.render.state import check_resumable

        check_resumable(resume, shader, (w, h), frames[0].fps, min(f.frame for f in frames),
                        zero_init=zero_init, cube_size=cube_size)
    if emit is None:
        asked = frames
        frames, emit = plan_frames(shader, frames, resume.frame if resume else 0)
        if [f.frame for f in asked] != [f.frame for f, e in zip(frames, emit) if e]:
            # asked out of order or twice: simulate once, hand back in the order asked
            got = {}
            for f, arr in zip([f for f, e in zip(frames, emit) if e],
                              iter_frames(shader, size, frames, float_output=float_output,
                                          zero_init=zero_init, timeout=timeout,
                                          compile_timeout=compile_timeout, stats=stats,
                                          draw_only=draw_only, emit=emit, stand_in=stand_in,
                                          cube_size=cube_size, resume=resume,
                                          final_state=final_state)):
                got[f.frame] = arr.copy()
            for f in asked:
                yield got[f.frame]
            return
    emit = list(emit)
    checks.precheck(shader)  # the site's rules first, in the same words as `shadertoy lint`
    req = RenderRequest(shader, (w, h), tuple(frames), tuple(emit), float_output, zero_init,
                        draw_only, stand_in, cube_size,
                        resume.buffers if resume is not None else None,
                        final_state is not None and bool(frames))
    # a deadline per emitted frame covers the frames drawn silently before it
    per_emit = []
    pending = 0
    for f, e in zip(frames, emit):
        pending += 1
        if e:
            per_emit.append((f, pending))
            pending = 0
    worker = _get_worker()
    worker.conn.send(("render", req))
    done = False
    try:
        worker.wait(compile_timeout, _describe(shader, None, compile_timeout or 0))
        msg = worker.recv()
        _raise_from(msg)
        ctx_s, compile_s = msg[1], msg[2]
        draw_s = read_s = 0.0
        dtype = np.float32 if float_output else np.uint8
        for inputs, nframes in per_emit:
            limit = None if timeout is None else timeout * nframes
            worker.wait(limit, _describe(shader, inputs, timeout or 0))
            if draw_only:
                msg = worker.recv()
                _raise_from(msg)
                draw_s += msg[1]
                yield np.empty((0,), np.uint8)
                continue
            msg = worker.recv()
            _raise_from(msg)
            draw_s += msg[1]
            read_s += msg[2]
            data = worker.conn.recv_bytes()
            yield np.frombuffer(data, dtype=dtype).reshape(h, w, 4)
        worker.wait(timeout, _describe(shader, None, timeout or 0))
        msg = worker.recv()
        _raise_from(msg)
        if msg[0] == "state":
            final_state.append(_state_after(shader, (w, h), frames[-1], msg[1], zero_init,
                                            cube_size))
            worker.wait(timeout, _describe(shader, None, timeout or 0))
            msg = worker.recv()
            _raise_from(msg)
        done = True
        if stats is not None:
            stats.append(RenderStats(ctx_s, compile_s, draw_s, read_s))
    finally:
        if not done:
            # the consumer stopped early or something failed: the worker is mid-job, drop it
            _drop_worker()


def _state_after(shader: Shader, size: tuple[int, int], last: FrameInputs,
                 buffers: dict[str, np.ndarray], zero_init: bool, cube_size: int) -> SimState:
    from shadertoy_cli.render.state import SimState, sources_hash

    return SimState(last.frame + 1, size, last.fps, sources_hash(shader), buffers,
                    bytes(last.keyboard), cube_size, zero_init)


def render_frame(
    shader: Shader,
    size: tuple[int, int],
    inputs: FrameInputs = FrameInputs(),
    **kwargs: Any,
) -> np.ndarray:
    """One frame of ``shader``: an (h, w, 4) array, row 0 = top. See :func:`iter_frames`."""
    for arr in iter_frames(shader, size, [inputs], **kwargs):
        out = arr.copy()
    return out


def render_frames(shader: Shader, size: tuple[int, int], frames: Iterable[FrameInputs],
                  **kwargs: Any) -> list[np.ndarray]:
    return [a.copy() for a in iter_frames(shader, size, list(frames), **kwargs)]


def render_sound_blocks(shader: Shader, blocks: int, inputs: FrameInputs = FrameInputs(), *,
                        timeout: float | None = DEFAULT_TIMEOUT) -> Iterator[np.ndarray]:
    """The Sound pass's first ``blocks`` 512x512 blocks as (512*512, 4) uint8 arrays."""
    checks.precheck(shader)
    worker = _get_worker()
    worker.conn.send(("sound", shader, blocks, inputs))
    done = False
    try:
        for _ in range(blocks + 1):
            worker.wait(timeout, f"{shader.path}: error: the Sound pass did not finish a block "
                        f"within {timeout:g} s (raise --timeout to allow more)")
            msg = worker.recv()
            _raise_from(msg)
            if msg[0] == "block":
                yield np.frombuffer(worker.conn.recv_bytes(), np.uint8).reshape(-1, 4)
        worker.wait(timeout, f"{shader.path}: error: the Sound pass did not finish")
        _raise_from(worker.recv())
        done = True
    finally:
        if not done:
            _drop_worker()


def gl_info(timeout: float = 30.0) -> dict[str, str]:
    """GL vendor, renderer and version of the context the worker makes."""
    worker = _get_worker()
    worker.conn.send(("info",))
    worker.wait(timeout, "error: creating a GL context took too long")
    msg = worker.recv()
    _raise_from(msg)
    return msg[1]
