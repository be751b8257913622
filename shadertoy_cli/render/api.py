"""The public rendering API: frames and sound of a shader, drawn in a worker process.

GL runs in a worker process that can be killed (:mod:`shadertoy_cli.render.worker`); these
functions plan the frames (:mod:`shadertoy_cli.render.plan`), send the worker one job
(:mod:`shadertoy_cli.render.protocol`) and hand back what it sends, each reply within its limit:
reading each media file within ``read_timeout``, compiling within ``compile_timeout``, each
frame within ``timeout``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Iterable, Iterator, Sequence

import numpy as np

from shadertoy_cli import errors
from shadertoy_cli.checks import rules as checks
from shadertoy_cli.frame import MAX_SIZE, FrameInputs
from shadertoy_cli.passes import CUBE_SIZE
from shadertoy_cli.render import worker as workers
from shadertoy_cli.render.worker import warm_up  # noqa: F401  (public here too)
from shadertoy_cli.render.plan import (FrameRun, InOrder, hand_back,  # noqa: F401
                                       plan_frames, plan_run)
from shadertoy_cli.render.protocol import (Block, BufferState, Compiled, Done, Drawn, Frame,
                                           FramesRequest, Info, InfoRequest, MediaRead,
                                           Reading, Reply, SoundRequest)
from shadertoy_cli.shader import Shader

if TYPE_CHECKING:
    from shadertoy_cli.render.state import SimState

#: Default limit for the GL work of one frame, in seconds.
DEFAULT_TIMEOUT = 60.0
#: Default limit for making the context and compiling every pass, in seconds: apart from the
#: frames', since a cold compile of a big shader can take longer than one of its frames.
DEFAULT_COMPILE_TIMEOUT = 60.0
#: Default limit for reading and decoding one media file (texture, cubemap, volume, stand-in)
#: in the worker, in seconds: apart from compiling's, so a slow read is named as one.
DEFAULT_READ_TIMEOUT = 60.0

_COMPILE_OPTION = "raise --compile-timeout to allow more"
_FRAME_OPTION = "raise --timeout to allow more"
_READ_OPTION = "raise --read-timeout to allow more"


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


def _deadline(limit: float | None, frames: int = 1) -> float | None:
    """When ``frames`` frames of ``limit`` seconds each, from now, are over (None: never)."""
    return None if limit is None else time.monotonic() + limit * max(1, frames)


def _expect(msg: Reply, kind: type) -> Any:
    if not isinstance(msg, kind):  # a bug in the protocol, not in the shader
        raise errors.ShadertoyError(f"internal error: the GL worker sent {type(msg).__name__} "
                                    f"where {kind.__name__} was due")
    return msg


def _compile_late(limit: float | None, what: str = "every pass") -> str:
    return (f"making the GL context, compiling {what} and loading its inputs did not finish "
            f"within {limit or 0:g} s ({_COMPILE_OPTION})")


def _read_late(path: str, limit: float | None) -> str:
    return f"reading {path} took longer than {limit or 0:g} s ({_READ_OPTION})"


def _compiled(worker: workers.Worker, compile_timeout: float | None,
              read_timeout: float | None, what: str, doing: str) -> Compiled:
    """Wait for the job's media files to be read, each within ``read_timeout`` (a late one is
    named), then for ``Compiled``: making the context and compiling get ``compile_timeout``,
    the time spent reading not counted."""
    deadline = _deadline(compile_timeout)
    reading: str | None = None  # the file being read
    started = 0.0
    while True:
        if reading is None:
            msg = worker.receive(deadline, late=_compile_late(compile_timeout, what),
                                 doing=doing)
        else:
            msg = worker.receive(_deadline(read_timeout), late=_read_late(reading, read_timeout),
                                 doing=f"reading {reading}")
        if isinstance(msg, Reading):
            if reading is None:
                started = time.monotonic()
            reading = msg.path
        elif isinstance(msg, MediaRead):
            if reading is not None and deadline is not None:
                deadline += time.monotonic() - started
            reading = None
        else:
            return _expect(msg, Compiled)


def _frame_late(inputs: FrameInputs, limit: float | None, drawn: int) -> str:
    within = f"{limit or 0:g} s"
    if drawn > 1:  # the frames drawn silently before it share its deadline
        within = f"{(limit or 0) * drawn:g} s ({drawn} frames drawn to reach it, {within} each)"
    return (f"frame {inputs.frame} (iTime={inputs.time:g}) did not finish within {within}; the "
            f"shader may loop forever or be too slow at this size ({_FRAME_OPTION})")


def _done_late(limit: float | None, trailing: int) -> str:
    what = (f"the {trailing} frames drawn after the last one sent back" if trailing
            else "releasing the GL objects")
    return f"{what} did not finish within {(limit or 0) * max(1, trailing):g} s ({_FRAME_OPTION})"


def iter_frames(
    shader: Shader,
    size: tuple[int, int],
    frames: Sequence[FrameInputs] | FrameRun,
    *,
    float_output: bool = False,
    zero_init: bool = True,
    timeout: float | None = DEFAULT_TIMEOUT,
    compile_timeout: float | None = DEFAULT_COMPILE_TIMEOUT,
    read_timeout: float | None = DEFAULT_READ_TIMEOUT,
    stats: list | None = None,
    draw_only: bool = False,
    emit: Sequence[bool] | None = None,
    stand_in: str | None = None,
    cube_size: int = CUBE_SIZE,
    tile: tuple[int, int, int, int] | None = None,
    resume: SimState | None = None,
    final_state: list | None = None,
) -> Iterator[np.ndarray]:
    """Render ``frames`` of ``shader`` at ``size``; yields (h, w, 4) arrays, row 0 at the top,
    one per frame asked for, in the order asked.

    uint8 RGBA as the site's canvas shows it, or float32 RGBA with ``float_output``. Without
    ``emit``, a shader with buffers is simulated from frame 0 so each frame reaches the site's
    state (once, however the frames asked are ordered), and the manifest's scripted input is
    applied. With ``emit`` the caller has planned the frames: those flagged False are drawn
    (advancing buffers) but not sent back. ``frames`` may also be a
    :class:`~shadertoy_cli.render.plan.FrameRun` the caller planned (:func:`plan_run`): a
    history of any length then costs what its frames asked for do, here and in the worker. Making the context and compiling must finish within
    ``compile_timeout`` seconds and each frame within ``timeout``, else the worker is killed
    and :class:`RenderTimeout` raised. ``stats``, when given, receives a :class:`RenderStats`.
    ``tile`` (x, y, full width, full height) draws the ``size`` region at (x, y) of a larger
    image, with that image's fragCoord and iResolution (see :class:`FramesRequest`). Each
    media file (texture, cubemap, volume, ``stand_in``) is read and decoded in the worker
    before compiling, within ``read_timeout`` seconds each; that time is not counted against
    ``compile_timeout``.

    ``resume`` (a :class:`~shadertoy_cli.render.state.SimState`) starts the buffers from a saved
    state instead of frame 0: the frames must then start at or after its frame. ``final_state``,
    when given, receives the :class:`SimState` after the last frame drawn (the buffers'
    contents; a shader without buffers has an empty one).
    """
    w, h = _check_size(size)
    whole = (w, h) if tile is None else (tile[2], tile[3])  # the buffers' size
    if isinstance(frames, FrameRun):  # planned by the caller: sent back in its order
        if emit is not None:
            raise ValueError("give emit with a list of frames, not with a FrameRun")
        run = frames
    else:
        run = FrameRun.listed(list(frames), emit)
    first = run.first()
    if resume is not None and first is not None:
        from shadertoy_cli.render.state import check_resumable

        start = first.frame if run.span is not None else min(f.frame for f in run.frames)
        check_resumable(resume, shader, whole, first.fps, start, zero_init=zero_init,
                        cube_size=cube_size)
    if emit is None and not isinstance(frames, FrameRun):  # plan the history and the script
        asked = run.frames
        run = plan_run(shader, asked, resume.frame if resume else 0)
        order = hand_back(asked, run)
    else:
        order = list(range(run.outputs))
    checks.precheck(shader)  # the site's rules first, in the same words as `shadertoy lint`
    sent = run.sent
    counts, trailing = run.replies()
    worker = workers.shared()
    keep_state = final_state is not None and bool(len(run))
    worker.send(FramesRequest(shader, (w, h), run, float_output, zero_init, draw_only,
                              stand_in, cube_size, tile,
                              BufferState(resume.buffers) if resume is not None else None,
                              keep_state))
    try:
        compiled = _compiled(worker, compile_timeout, read_timeout, "every pass", "compiling")
        draw_s = read_s = 0.0
        dtype = np.float32 if float_output else np.uint8
        in_order: InOrder[np.ndarray] = InOrder(order)
        arr: np.ndarray
        for inputs, n in zip(sent, counts):
            msg = worker.receive(_deadline(timeout, n), late=_frame_late(inputs, timeout, n),
                                 doing=f"drawing frame {inputs.frame} (iTime={inputs.time:g})")
            if draw_only:
                draw_s += _expect(msg, Drawn).draw_s
                arr = np.empty((0,), np.uint8)
            else:
                frame = _expect(msg, Frame)
                draw_s += frame.draw_s
                read_s += frame.readback_s
                arr = np.frombuffer(frame.data, dtype=dtype).reshape(h, w, 4)
            yield from in_order.put(arr)
        msg = worker.receive(_deadline(timeout, trailing), late=_done_late(timeout, trailing),
                             doing="finishing the frames")
        if keep_state:
            assert final_state is not None
            last = run.last()
            assert last is not None
            final_state.append(_state_after(shader, whole, last,
                                            _expect(msg, BufferState).buffers, zero_init,
                                            cube_size))
            msg = worker.receive(_deadline(timeout), late=_done_late(timeout, 0),
                                 doing="finishing the frames")
        _expect(msg, Done)
        if stats is not None:
            stats.append(RenderStats(compiled.context_s, compiled.compile_s, draw_s, read_s))
    finally:
        # stopped early (by the consumer or an error): a worker mid-job is killed
        workers.release(worker)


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
                        timeout: float | None = DEFAULT_TIMEOUT,
                        compile_timeout: float | None = DEFAULT_COMPILE_TIMEOUT,
                        read_timeout: float | None = DEFAULT_READ_TIMEOUT,
                        ) -> Iterator[np.ndarray]:
    """The Sound pass's first ``blocks`` 512x512 blocks as (512*512, 4) uint8 arrays.
    Each media file must be read within ``read_timeout`` seconds, compiling must finish
    within ``compile_timeout`` and each block within ``timeout``."""
    checks.precheck(shader)
    worker = workers.shared()
    worker.send(SoundRequest(shader, blocks, inputs))
    try:
        _compiled(worker, compile_timeout, read_timeout, "the Sound pass",
                  "compiling the Sound pass")
        for b in range(blocks):
            msg = worker.receive(_deadline(timeout),
                                 late=f"block {b} of the Sound pass did not finish within "
                                      f"{timeout or 0:g} s ({_FRAME_OPTION})",
                                 doing=f"drawing block {b} of the Sound pass")
            yield np.frombuffer(_expect(msg, Block).data, np.uint8).reshape(-1, 4)
        _expect(worker.receive(_deadline(timeout),
                               late=f"the Sound pass did not finish within {timeout or 0:g} s "
                                    f"({_FRAME_OPTION})",
                               doing="finishing the Sound pass"), Done)
    finally:
        workers.release(worker)


def gl_info(timeout: float = 30.0) -> dict[str, str]:
    """GL vendor, renderer and version of the context the worker makes."""
    worker = workers.shared()
    worker.send(InfoRequest())
    try:
        msg = worker.receive(_deadline(timeout),
                             late=f"making a GL context did not finish within {timeout:g} s",
                             doing="making a GL context")
        return dict(_expect(msg, Info).info)
    finally:
        workers.release(worker)
