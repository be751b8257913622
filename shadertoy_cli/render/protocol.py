"""The messages between the parent and the GL worker: jobs going in, replies coming back.

Each message is a small frozen dataclass, pickled across the pipe. A frame's pixels and a sound
block's samples do not travel inside their message: the worker sends them right after it as one
raw message (``send_bytes``), which costs no pickling, and the parent's
:meth:`~shadertoy_cli.render.worker.Worker.receive` puts them in ``data``.

A ``FramesRequest`` or ``SoundRequest`` is answered first by one ``Reading`` per media file
(before the worker reads and decodes it) and ``MediaRead`` (every file read), then by
``Compiled``, then one ``Frame`` / ``Drawn`` / ``Block`` per item sent
back, then (for a ``FramesRequest`` with ``keep_state``) one ``BufferState``, then ``Done``;
or, at any point, by ``Failed``, which carries the exception itself (a
:class:`ShadertoyError` pickles with its class and place). ``InfoRequest`` is answered by
``Info``; ``WarmUp`` by nothing.
"""

from __future__ import annotations

import pickle
import traceback
from dataclasses import dataclass, field
from typing import Union

from shadertoy_cli.errors import ShadertoyError
from shadertoy_cli.frame import FrameInputs
from shadertoy_cli.passes import CUBE_SIZE
from shadertoy_cli.render.plan import FrameRun
from shadertoy_cli.shader import Shader

# --- jobs: parent -> worker -----------------------------------------------------------------


@dataclass(frozen=True)
class FramesRequest:
    """Draw the frames of ``run`` with ``shader`` at ``size``, sending back those it flags.

    ``run`` describes the frames (:class:`~shadertoy_cli.render.plan.FrameRun`): a history of
    any length travels as its span, the frames asked for and the script, and the worker derives
    each frame's :class:`FrameInputs` as it draws it."""

    shader: Shader
    size: tuple[int, int]
    run: FrameRun
    float_output: bool = False
    zero_init: bool = True
    #: send ``Drawn`` (timings only) instead of ``Frame`` (no readback)
    draw_only: bool = False
    stand_in: str | None = None
    cube_size: int = CUBE_SIZE
    #: a tile: (x, y, full width, full height), with ``size`` the tile's size and y down from the
    #: top; fragCoord and iResolution are those of the full image (render/tiles.py plans these)
    tile: tuple[int, int, int, int] | None = None
    #: start the buffers from this state (an earlier job's ``BufferState``), not from zero
    start: "BufferState | None" = None
    #: after the last frame, send the buffers back as a ``BufferState`` (before ``Done``)
    keep_state: bool = False


@dataclass(frozen=True)
class BufferState:
    """Every buffer's and Cube A's front texture, as :meth:`Renderer.buffer_state
    <shadertoy_cli.render.gl.Renderer.buffer_state>` reads them: what the next frame reads.
    Goes in with a ``FramesRequest`` (``start``) and comes back after its frames (``keep_state``);
    :mod:`shadertoy_cli.render.state` saves it to a file."""

    buffers: dict = field(repr=False)


@dataclass(frozen=True)
class SoundRequest:
    """Draw the Sound pass's first ``blocks`` 512x512 blocks."""

    shader: Shader
    blocks: int
    inputs: FrameInputs = FrameInputs()


@dataclass(frozen=True)
class InfoRequest:
    """Report the GL context's vendor, renderer and version."""


@dataclass(frozen=True)
class WarmUp:
    """Make the GL context now, so a later job finds it made. Nothing is sent back: if making
    it fails, the next job tries again and reports why."""


Request = Union[FramesRequest, SoundRequest, InfoRequest, WarmUp]

# --- replies: worker -> parent --------------------------------------------------------------


@dataclass(frozen=True)
class Reading:
    """The worker starts reading (and decoding) the media file ``path``: the next reply is due
    within the read deadline, and a late one names this file."""

    path: str


@dataclass(frozen=True)
class MediaRead:
    """Every media file of the job is read (in ``read_s`` seconds); compiling follows."""

    read_s: float


@dataclass(frozen=True)
class Compiled:
    """Every pass compiled and every input uploaded: the job's frames follow."""

    #: seconds making the GL context took, if it was made for this job or by a warm-up since
    #: the previous job; else 0
    context_s: float
    compile_s: float


@dataclass(frozen=True)
class Frame:
    """One frame sent back; its pixels follow as a raw message (``data`` once received)."""

    draw_s: float
    readback_s: float
    data: bytes = field(default=b"", repr=False)


@dataclass(frozen=True)
class Drawn:
    """One frame drawn and finished, not read back (``FramesRequest.draw_only``)."""

    draw_s: float


@dataclass(frozen=True)
class Block:
    """One block of the Sound pass; its 512*512 RGBA8 texels follow as a raw message."""

    data: bytes = field(default=b"", repr=False)


@dataclass(frozen=True)
class Done:
    """The job is finished; the worker waits for the next."""


@dataclass(frozen=True)
class Info:
    info: dict[str, str]


@dataclass(frozen=True)
class Failed:
    """The job stopped with ``error``, raised again in the parent as the same class with the
    same place. ``usable`` is False after an unexpected exception: the worker's state is then
    not trusted, and the parent replaces it."""

    error: ShadertoyError
    usable: bool = True

    @classmethod
    def of(cls, exc: BaseException) -> "Failed":
        """``exc`` as it can cross the pipe: a :class:`ShadertoyError` as itself, anything
        else (a bug) as an internal error with its traceback."""
        if isinstance(exc, ShadertoyError):
            try:
                pickle.dumps(exc)
                return cls(exc)
            except Exception:  # a subclass holding something unpicklable: keep its words
                return cls(ShadertoyError(str(exc)))
        return cls(ShadertoyError(f"internal error in the GL worker: {exc!r}",
                                  detail="".join(traceback.format_exception(
                                      type(exc), exc, exc.__traceback__)).rstrip()),
                   usable=False)


#: replies followed by a raw message of bytes (their ``data``)
WITH_DATA = (Frame, Block)

Reply = Union[Reading, MediaRead, Compiled, Frame, Drawn, Block, BufferState, Done, Info,
              Failed]
