"""The GL worker: a process of its own that can be killed, and the parent's handle on it.

A GL draw cannot be interrupted from inside, so a shader that loops forever would hang the
process that issued it. All GL work therefore runs in a child process (:func:`serve`); the
parent waits for each reply with a deadline (:meth:`Worker.receive`) and kills the child when it
passes. The child sends its replies from a thread of its own (:class:`Outbox`), so it draws
ahead of a parent busy encoding (up to :data:`RUN_AHEAD_BYTES` of frames queued).

The child dies with its parent: it asks the kernel for SIGKILL when the parent goes
(``PR_SET_PDEATHSIG`` on Linux), and it stops when the pipe closes.

One worker is kept alive and reused between calls (:func:`shared`; a context costs ~0.2 s to
make). It serves one job at a time, for one thread at a time.
"""

from __future__ import annotations

import atexit
import collections
import ctypes
import gc
import faulthandler
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
from dataclasses import replace
from typing import Any

from shadertoy_cli.errors import RenderTimeout, ShadertoyError
from shadertoy_cli.render.protocol import (WITH_DATA, Block, BufferState, Compiled, Done,
                                           Drawn, Failed, Frame, FramesRequest, Info,
                                           InfoRequest, MediaRead, Reading, Reply, Request,
                                           SoundRequest, WarmUp)

#: How far the worker may draw ahead of the reader, in bytes of frames waiting to be sent.
RUN_AHEAD_BYTES = 32 << 20
#: The longest single wait for a reply, in seconds: ``poll`` takes an int of milliseconds, and
#: a frame's deadline covers the history drawn before it (36,001 frames x 60 s overflowed it)
_MAX_POLL_S = 1_000_000.0

PR_SET_PDEATHSIG = 1


# --- the worker process -----------------------------------------------------------------------

class Outbox:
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
        self.unsent = 0  # messages in items and being sent
        self.broken = False
        threading.Thread(target=self._run, name="shadertoy-send", daemon=True).start()

    def send(self, msg: object, data: Any = None) -> None:
        """Queue ``msg``, then ``data`` (bytes-like) as a raw message after it. Raises
        BrokenPipeError once the parent has gone, as a direct send would."""
        size = memoryview(data).nbytes if data is not None else 0
        with self.room:
            self.room.wait_for(lambda: self.broken or self.queued == 0
                               or self.queued + size <= RUN_AHEAD_BYTES)
            if self.broken:
                raise BrokenPipeError("the parent process has gone")
            self.queued += size
            self.unsent += 1
            self.items.append((msg, data, size))
            self.room.notify_all()

    def flush(self) -> None:
        """Wait until everything queued has been sent (BrokenPipeError if the parent has gone)."""
        with self.room:
            self.room.wait_for(lambda: self.broken or not self.unsent)
            if self.broken:
                raise BrokenPipeError("the parent process has gone")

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
                self.unsent -= 1
                self.room.notify_all()


def _die_with_parent(parent: int) -> None:
    """Have the kernel SIGKILL this process when its parent dies (Linux; the parent here is
    the thread that started it), and leave now if the parent has already gone."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # no prctl: the pipe-closed check still stops us
            pass
    if os.getppid() != parent:  # it died before the signal was asked for
        os._exit(0)


#: the signals the CLI handles (Ctrl-C, hang-up, SIGTERM): blocked while a worker starts
_PARENT_SIGNALS = {signal.SIGINT, signal.SIGHUP, signal.SIGTERM}


def _block(signals: set[signal.Signals]) -> set[int | signal.Signals] | None:
    """Block ``signals`` in this thread (POSIX); the mask before, to give back to _unblock."""
    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover - Windows
        return None
    return signal.pthread_sigmask(signal.SIG_BLOCK, signals)


def _unblock(mask: set[int | signal.Signals] | None) -> None:
    if mask is not None:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)


def serve(conn: Any, parent: int) -> None:
    """The worker process: serve jobs until the pipe closes. Owns the process's GL context."""
    # A terminal sends Ctrl-C and hang-up to the whole process group: the parent handles
    # them and stops us. SIGTERM, sent to a process, ends this one as it ends any (a forked
    # child would otherwise run the parent's Python handler). They arrive blocked (see
    # Worker): set our own dispositions first, then let them in.
    for sig in (signal.SIGINT, signal.SIGHUP):
        signal.signal(sig, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _PARENT_SIGNALS)
    _die_with_parent(parent)
    faulthandler.disable()  # a crash is reported by the parent, in one line
    from shadertoy_cli.render.gl import create_context

    ctx = None
    context_s = 0.0  # making the context took: told to the next job, once
    out = Outbox(conn)
    while True:
        try:
            job: Request = conn.recv()
        except (EOFError, OSError):
            break
        try:
            if ctx is None:
                t0 = time.perf_counter()
                try:
                    ctx = create_context()
                except ShadertoyError:
                    if isinstance(job, WarmUp):  # the next job tries again and says why
                        continue
                    raise
                context_s = time.perf_counter() - t0
            if isinstance(job, WarmUp):
                continue
            made, context_s = context_s, 0.0
            if isinstance(job, InfoRequest):
                from shadertoy_cli.render.gl import context_info

                out.send(Info(context_info(ctx)))
            elif isinstance(job, SoundRequest):
                _sound(job, ctx, out, made)
            else:
                _frames(job, ctx, out, made)
        except BrokenPipeError:  # from the outbox: the parent has gone
            break
        except Exception as e:  # noqa: BLE001 - a ShadertoyError as itself, a bug as internal
            try:
                out.send(Failed.of(e))
            except BrokenPipeError:
                break


def _read_media(job: FramesRequest | SoundRequest, out: Outbox) -> dict[str, Any]:
    """Read and decode every media file of ``job`` before compiling, each announced to the
    parent first (``Reading``), which gives each its own deadline; then ``MediaRead``."""
    from shadertoy_cli.render.channels import media_inputs, read_input, read_key

    t0 = time.perf_counter()
    sound = isinstance(job, SoundRequest)
    stand_in = None if isinstance(job, SoundRequest) else job.stand_in
    media: dict[str, Any] = {}
    for ch in media_inputs(job.shader, stand_in, sound=sound):
        out.send(Reading(str(ch.source)))
        media[read_key(ch)] = read_input(ch)
    out.send(MediaRead(time.perf_counter() - t0))
    return media


def _frames(job: FramesRequest, ctx: Any, out: Outbox, context_s: float) -> None:
    from shadertoy_cli.render.gl import Renderer

    media = _read_media(job, out)
    t0 = time.perf_counter()
    full = job.size if job.tile is None else (job.tile[2], job.tile[3])
    region = None if job.tile is None else (job.tile[0], job.tile[1]) + job.size
    with Renderer(job.shader, full, float_output=job.float_output, zero_init=job.zero_init,
                  ctx=ctx, stand_in=job.stand_in, cube_size=job.cube_size, region=region,
                  media=media) as r:
        if job.start is not None:
            r.load_buffer_state(job.start.buffers)
        r.finish()
        out.send(Compiled(context_s, time.perf_counter() - t0))
        out.flush()  # in the parent's hands before drawing starts: its deadline is its own
        for inputs, emit in job.run:  # each frame's inputs made as it is drawn
            t1 = time.perf_counter()
            r.draw(inputs)
            if not emit:
                continue
            r.finish()
            t2 = time.perf_counter()
            if job.draw_only:
                out.send(Drawn(t2 - t1))
                continue
            arr = r.read()  # a fresh array: the outbox may hold it while we draw on
            t3 = time.perf_counter()
            out.send(Frame(t2 - t1, t3 - t2), memoryview(arr).cast("B"))
        if job.keep_state:
            out.send(BufferState(r.buffer_state()))
    out.send(Done())


def _sound(job: SoundRequest, ctx: Any, out: Outbox, context_s: float) -> None:
    from shadertoy_cli.render.gl import SoundRenderer

    media = _read_media(job, out)
    t0 = time.perf_counter()
    with SoundRenderer(job.shader, ctx=ctx, media=media) as snd:
        out.send(Compiled(context_s, time.perf_counter() - t0))
        out.flush()
        for b in range(job.blocks):
            out.send(Block(), snd.block(b, job.inputs).tobytes())
    out.send(Done())


# --- the parent's handle ------------------------------------------------------------------------

class Worker:
    """The parent's side of one worker process: send a job, receive its replies."""

    def __init__(self) -> None:
        # Forking a process that holds a GL context leaves the child's EGL unusable (it hangs).
        # Without moderngl imported the parent can hold no context, so fork (fast) is safe;
        # otherwise start a fresh interpreter.
        safe_fork = "fork" in mp.get_all_start_methods() and "moderngl" not in sys.modules
        mpctx: Any = mp.get_context("fork" if safe_fork else "spawn")
        self.conn, child = mpctx.Pipe()
        self.proc = mpctx.Process(target=serve, args=(child, os.getpid()), daemon=True,
                                  name="shadertoy-gl")
        # A forked child must never collect the parent's garbage: freeing an FFmpeg codec
        # context there (PyAV, after a video was written or read) waits forever for threads
        # that only the parent has. Frozen objects are out of reach of the child's collector.
        gc.freeze()
        # The child starts with the signals the parent handles blocked, until it has set its
        # own: else a SIGTERM in between (multiprocessing's exit sends one to a daemon child)
        # runs the parent's Python handler there, which prints a traceback.
        mask = _block(_PARENT_SIGNALS)
        try:
            self.proc.start()
        finally:
            _unblock(mask)
            gc.unfreeze()
        child.close()
        #: a job is in flight: replies are still to come
        self.busy = False
        #: False once the worker is not to be trusted with another job
        self.usable = True
        #: the shader of the job in flight, named in the messages
        self.path: str | None = None

    def alive(self) -> bool:
        return self.usable and self.proc.is_alive()

    def send(self, job: Request) -> None:
        """Start ``job`` (one at a time: the previous job's replies must all be received)."""
        assert not self.busy, "the GL worker serves one job at a time"
        self.path = getattr(getattr(job, "shader", None), "path", None)
        self.busy = not isinstance(job, WarmUp)
        try:
            self.conn.send(job)
        except (OSError, ValueError):  # it died between jobs
            raise self._died("waiting for a job") from None

    def receive(self, deadline: float | None, *, late: str, doing: str) -> Reply:
        """The next reply, waiting until ``deadline`` (``time.monotonic()``; None waits for
        ever). Past it, the worker is killed and :class:`RenderTimeout` raised with ``late``
        as its message; if the worker dies, an error says how and that it was ``doing`` that;
        a ``Failed`` reply raises the exception it carries."""
        while True:
            wait = None if deadline is None else max(0.0, deadline - time.monotonic())
            try:  # poll takes an int of milliseconds: a long history's deadline waits in steps
                ready = self.conn.poll(None if wait is None else min(wait, _MAX_POLL_S))
            except (OSError, EOFError):
                ready = True  # closed: recv says so
            if ready or wait is None or wait <= _MAX_POLL_S:
                break
        if not ready:
            self.kill()
            raise RenderTimeout(late, path=self.path)
        try:
            msg: Reply = self.conn.recv()
            if isinstance(msg, WITH_DATA):
                msg = replace(msg, data=self.conn.recv_bytes())
        except (EOFError, OSError):
            raise self._died(doing) from None
        if isinstance(msg, (Done, Info, Failed)):
            self.busy = False
        if isinstance(msg, Failed):
            self.usable = self.usable and msg.usable
            raise msg.error
        return msg

    def _died(self, doing: str) -> ShadertoyError:
        """The worker has gone without a word: say how, and what to try."""
        self.proc.join(2)
        code = self.proc.exitcode
        self.kill()
        return ShadertoyError(f"the GL worker process {describe_death(code, doing)}",
                              path=self.path)

    def kill(self) -> None:
        self.usable = False
        try:
            self.proc.kill()
            self.proc.join(5)
        except Exception:
            pass
        try:
            self.conn.close()
        except Exception:
            pass


_CRASHES = {signal.SIGSEGV, signal.SIGBUS, signal.SIGILL, signal.SIGFPE, signal.SIGABRT}


def describe_death(exitcode: int | None, doing: str) -> str:
    """What is known of how a worker ended that we did not kill (``Process.exitcode``: a
    negative number is the signal), while ``doing`` what, and the next step to take; follows
    "the GL worker process "."""
    if exitcode is None:
        return f"stopped answering while {doing} (its pipe closed); run `shadertoy info`"
    if exitcode >= 0:
        return (f"exited with status {exitcode} while {doing}; run `shadertoy info` to check "
                "the GL setup")
    sig = -exitcode
    try:
        name = signal.Signals(sig).name
    except ValueError:
        name = f"signal {sig}"
    if sig == signal.SIGKILL:
        return (f"was killed by {name} while {doing}, possibly out of memory (the kernel's OOM "
                "killer sends SIGKILL); try a smaller --size, or free some memory")
    if sig in _CRASHES:
        return (f"crashed ({name}) while {doing}: the GL driver failed on this shader; check "
                "it with `shadertoy lint`, and report it with the output of `shadertoy info`")
    return f"was stopped by {name} from outside while {doing}"


# --- the shared worker --------------------------------------------------------------------------

_shared: Worker | None = None


def shared() -> Worker:
    """The worker kept for this process, started (or replaced) when needed. While one job is
    unfinished (a caller holds a half-read :func:`~shadertoy_cli.render.api.iter_frames`), a
    second gets a worker of its own."""
    global _shared
    if _shared is None or not _shared.alive():
        if _shared is not None:
            _shared.kill()
        _shared = Worker()
    elif _shared.busy:
        _shared = Worker()  # the busy one stays with its job; release() ends it
    return _shared


def release(worker: Worker) -> None:
    """A job on ``worker`` has ended: keep it for the next if it finished cleanly and is the
    shared one; otherwise (stopped mid-job, not trusted after a bug, or replaced meanwhile)
    kill it."""
    if worker.busy or not worker.usable or worker is not _shared:
        worker.kill()


def drop_shared() -> None:
    """Kill the shared worker (the next job starts a fresh one)."""
    global _shared
    if _shared is not None:
        _shared.kill()
        _shared = None


atexit.register(drop_shared)


def warm_up() -> None:
    """Start the shared worker and have it make its GL context now, without waiting for it:
    the context is made while the caller loads and checks its shader, and the first job after
    uses it. A failure is reported by that job. This module imports neither numpy nor
    moderngl, so a caller can start the worker before its own heavy imports."""
    try:
        shared().send(WarmUp())
    except ShadertoyError:
        pass  # the worker died already: the next job starts another and says why

