"""Frame planning, pure: which frames to draw for the frames asked, with what scripted input.

A shader with buffers (or Cube A) carries state from frame to frame, so frame N is the site's
frame N only when every frame before it was drawn: :func:`plan_run` draws them all, flagging
the ones asked for. The manifest's scripted mouse and keys become each frame's iMouse and
keyboard texture here too, so a frame stays a pure function of its :class:`FrameInputs`.

The frames drawn are held as a :class:`FrameRun`: the frames asked for, the span of frames the
history covers and the script, not one :class:`FrameInputs` per frame drawn. The GL worker
derives each frame's inputs as it draws it (:meth:`FrameRun.__iter__`), so a 100,000-frame
history costs what one frame does, in the parent and in the request sent to the worker.
"""

from __future__ import annotations

import bisect
import operator
from dataclasses import dataclass, field, replace
from typing import Generic, Iterator, Sequence, TypeVar

from shadertoy_cli.errors import UsageError
from shadertoy_cli.frame import MAX_FRAMES, FrameInputs
from shadertoy_cli.manifest import KeyEvent, MouseEvent, ShaderManifest
from shadertoy_cli.shader import Shader

T = TypeVar("T")


def needs_history(shader: Shader) -> bool:
    """Whether frame N depends on frames before it (the shader has buffers or Cube A)."""
    return any(p.kind.value in ("buffer", "cubemap") for p in shader.passes.values())


# --- scripted interaction ---------------------------------------------------------------------

def mouse_at(events: Sequence[MouseEvent], frame: int) -> tuple[float, float, float, float]:
    """iMouse on ``frame`` from a scripted path, with the site's signs: xy follows the pointer
    while the button is held; zw is where it was pressed; z > 0 while held and negated on
    release; w > 0 only on the frame of the press."""
    return ScriptPlayer(Script(tuple(events), ())).at(frame)[0]


@dataclass(frozen=True)
class KeyboardState:
    down: bytes  # 256 bytes: 255 = held
    pressed: bytes  # went down on this frame
    toggled: bytes

    def texture(self) -> bytes:
        """The site's 256x3 keyboard texture, row 0 = down, 1 = pressed, 2 = toggled."""
        return self.down + self.pressed + self.toggled


def keyboard_at(events: Sequence[KeyEvent], frame: int) -> KeyboardState:
    k = ScriptPlayer(Script((), tuple(events)))
    k.at(frame)
    return KeyboardState(bytes(k.down), bytes(k.pressed), bytes(k.toggled))


@dataclass(frozen=True)
class Script:
    """A manifest's scripted input (``[script]``): mouse and key events, each sorted by frame."""

    mouse: tuple[MouseEvent, ...] = ()
    keys: tuple[KeyEvent, ...] = ()

    @classmethod
    def of(cls, manifest: ShaderManifest | None) -> "Script":
        if manifest is None:
            return cls()
        return cls(tuple(manifest.mouse), tuple(manifest.keys))

    def __bool__(self) -> bool:
        return bool(self.mouse or self.keys)

    def apply(self, frames: Sequence[FrameInputs]) -> list[FrameInputs]:
        """``frames`` with this script's input (see :meth:`ScriptPlayer.apply`)."""
        if not self:
            return list(frames)
        player = ScriptPlayer(self)
        return [player.apply(f) for f in frames]


class ScriptPlayer:
    """A :class:`Script` played forward: the mouse and keyboard on each frame asked, each event
    read once while the frames asked go forward (going back starts again from the first)."""

    def __init__(self, script: Script):
        self.script = script
        self._reset()

    def _reset(self) -> None:
        self.frame = -1  # the frame the state below is for
        self.mi = self.ki = 0  # the next mouse and key events to read
        self.x = self.y = self.cx = self.cy = 0.0
        self.held = False
        self.press_frame = -1
        self.down = bytearray(256)
        self.pressed = bytearray(256)
        self.toggled = bytearray(256)
        self._texture: bytes | None = None

    def at(self, frame: int) -> tuple[tuple[float, float, float, float], bytes]:
        """iMouse and the keyboard texture on ``frame``."""
        if frame < self.frame:
            self._reset()
        if frame != self.frame:
            self._advance(frame)
        if self.press_frame < 0:
            mouse = (0.0, 0.0, 0.0, 0.0)
        else:
            z = self.cx if self.held else -abs(self.cx)
            w = self.cy if (self.held and self.press_frame == frame) else -abs(self.cy)
            mouse = (self.x, self.y, z, w)
        if self._texture is None:
            self._texture = bytes(self.down) + bytes(self.pressed) + bytes(self.toggled)
        return mouse, self._texture

    def _advance(self, frame: int) -> None:
        mouse, keys = self.script.mouse, self.script.keys
        while self.mi < len(mouse) and mouse[self.mi].frame <= frame:
            ev = mouse[self.mi]
            if ev.down:
                if not self.held:
                    self.cx, self.cy, self.press_frame = ev.x, ev.y, ev.frame
                self.x, self.y, self.held = ev.x, ev.y, True
            else:
                self.held = False
            self.mi += 1
        if any(self.pressed):  # "pressed" is for the frame of the press only
            self.pressed = bytearray(256)
            self._texture = None
        while self.ki < len(keys) and keys[self.ki].frame <= frame:
            key = keys[self.ki]
            if key.down:
                if not self.down[key.keycode]:
                    self.toggled[key.keycode] ^= 255
                    if key.frame == frame:
                        self.pressed[key.keycode] = 255
                self.down[key.keycode] = 255
            else:
                self.down[key.keycode] = 0
            self.ki += 1
            self._texture = None
        self.frame = frame

    def apply(self, f: FrameInputs) -> FrameInputs:
        """``f`` with the script's input: the key events always, the mouse path when ``f``'s
        mouse was not given explicitly (all zero)."""
        if not self.script:
            return f
        mouse, keyboard = self.at(f.frame)
        kw: dict = {}
        if self.script.mouse and not any(f.mouse):
            kw["mouse"] = mouse
        if self.script.keys:
            kw["keyboard"] = keyboard
        return replace(f, **kw)


def apply_script(manifest: ShaderManifest | None, frames: list[FrameInputs]) -> list[FrameInputs]:
    """Frames with the manifest's scripted input: key events always, the mouse path on frames
    whose mouse was not given explicitly (all zero)."""
    return Script.of(manifest).apply(frames)


# --- the frames one job draws -----------------------------------------------------------------

@dataclass(frozen=True)
class FrameRun:
    """The frames one job draws, in order, and which of them are sent back, held compactly.

    Two forms. A *list* (``span`` None): ``frames`` are every frame drawn, in order, and
    ``emit`` flags those sent back (None: all). A *history* (``span`` = (first, last)): every
    frame from iFrame ``first`` to ``last`` is drawn; ``frames`` are those sent back (distinct
    iFrames in order, each with its own inputs), and every other one has ``base``'s inputs at
    iFrame n, iTime n/fps. Either way ``script`` is applied to each frame as it is drawn.

    A history's size does not grow with its length: iterating derives each frame when it is
    drawn, in the GL worker, and the script is played forward once."""

    frames: tuple[FrameInputs, ...]
    emit: tuple[bool, ...] | None = None
    span: tuple[int, int] | None = None
    base: FrameInputs | None = None
    script: Script = field(default_factory=Script)

    @classmethod
    def listed(cls, frames: Sequence[FrameInputs], emit: Sequence[bool] | None = None,
               script: Script = Script()) -> "FrameRun":
        """``frames`` drawn as given, those flagged in ``emit`` (None: all) sent back."""
        flags = None if emit is None or all(emit) else tuple(bool(e) for e in emit)
        if flags is not None and len(flags) != len(frames):
            raise ValueError(f"{len(frames)} frames but {len(flags)} emit flags")
        return cls(tuple(frames), flags, script=script)

    @classmethod
    def history(cls, frames: Sequence[FrameInputs], first: int = 0,
                script: Script = Script()) -> "FrameRun":
        """The frames to draw so stateful passes reach ``frames``: ``first`` .. the last of
        them at the same fps (``first`` > 0 when the buffers start from a saved state), the
        ones asked sent back (each iFrame once, with the inputs it was last asked with)."""
        if not frames:
            return cls((), script=script)
        wanted = {f.frame: f for f in frames}
        last = max(wanted)
        sent = tuple(wanted[n] for n in sorted(wanted) if n >= first)
        return cls(sent, span=(first, last), base=frames[0], script=script)

    # -- what is drawn

    def __len__(self) -> int:
        """How many frames are drawn."""
        if self.span is None:
            return len(self.frames)
        return max(0, self.span[1] - self.span[0] + 1)

    def __iter__(self) -> Iterator[tuple[FrameInputs, bool]]:
        """Each frame drawn, in order, with the script applied, and whether it is sent back."""
        player = ScriptPlayer(self.script)
        if self.span is None:
            flags = self.emit or (True,) * len(self.frames)
            for f, e in zip(self.frames, flags):
                yield player.apply(f), e
            return
        assert self.base is not None or not len(self)
        sent = iter(self.frames)
        nxt = next(sent, None)
        base = self.base
        for n in range(self.span[0], self.span[1] + 1):
            if nxt is not None and nxt.frame == n:
                yield player.apply(nxt), True
                nxt = next(sent, None)
            else:
                assert base is not None
                yield player.apply(replace(base, time=n / base.fps, frame=n)), False

    def inputs(self) -> Iterator[FrameInputs]:
        """Each frame drawn (scripted), in order."""
        return (f for f, _ in self)

    @property
    def sent(self) -> tuple[FrameInputs, ...]:
        """The frames sent back, in order, as asked (before the script)."""
        if self.emit is None:
            return self.frames
        return tuple(f for f, e in zip(self.frames, self.emit) if e)

    @property
    def outputs(self) -> int:
        """How many frames are sent back."""
        return len(self.frames) if self.emit is None else sum(self.emit)

    def first(self) -> FrameInputs | None:
        """The first frame drawn (scripted), or None."""
        return next(self.inputs(), None)

    def last(self) -> FrameInputs | None:
        """The last frame drawn (scripted), or None: what a saved state continues from."""
        if not len(self):
            return None
        return self.part(len(self) - 1, len(self)).first()

    def replies(self) -> tuple[list[int], int]:
        """For each frame sent back, how many frames are drawn for it (itself and the unsent
        ones just before it: its deadline covers them all); and how many unsent ones follow
        the last."""
        if self.span is None:
            return frames_per_reply(self.emit or (True,) * len(self.frames))
        counts, prev = [], self.span[0] - 1
        for f in self.frames:
            counts.append(f.frame - prev)
            prev = f.frame
        return counts, self.span[1] - prev

    def position(self, frame: int) -> int | None:
        """Where iFrame ``frame`` is first drawn, among the frames drawn (None: it is not)."""
        if self.span is None:
            return next((i for i, f in enumerate(self.frames) if f.frame == frame), None)
        return frame - self.span[0] if self.span[0] <= frame <= self.span[1] else None

    def part(self, lo: int, hi: int) -> "FrameRun":
        """The frames drawn at positions ``lo`` <= i < ``hi``, as a run of their own (with the
        same script: its events are by iFrame)."""
        lo, hi = max(0, lo), min(len(self), hi)
        if self.span is None:
            emit = None if self.emit is None else self.emit[lo:hi]
            return FrameRun.listed(self.frames[lo:hi], emit, self.script)
        a, b = self.span[0] + lo, self.span[0] + hi - 1
        key = operator.attrgetter("frame")  # a history's frames are in iFrame order
        inside = self.frames[bisect.bisect_left(self.frames, a, key=key):
                             bisect.bisect_right(self.frames, b, key=key)]
        return FrameRun(inside, span=(a, b), base=self.base, script=self.script)


def plan_run(shader: Shader, frames: Sequence[FrameInputs], first: int = 0) -> FrameRun:
    """What to draw for ``frames``: with buffers, every frame from 0 (or from ``first``, the
    frame a resumed state continues at; those asked for sent back, the rest only advance the
    state); and the manifest's scripted input, applied as each frame is drawn."""
    script = Script.of(shader.manifest)
    if needs_history(shader):
        return FrameRun.history(frames, first, script)
    return FrameRun.listed(frames, script=script)


def with_history(frames: Sequence[FrameInputs],
                 first: int = 0) -> tuple[list[FrameInputs], list[bool]]:
    """:meth:`FrameRun.history` as lists, one item per frame drawn: the frames and whether each
    is sent back (for tests and tools that give ``iter_frames`` their own ``emit``)."""
    run = FrameRun.history(frames, first)
    drawn = list(run)
    return [f for f, _ in drawn], [e for _, e in drawn]


def plan_frames(shader: Shader, frames: Sequence[FrameInputs],
                first: int = 0) -> tuple[list[FrameInputs], list[bool]]:
    """:func:`plan_run` as lists, one item per frame drawn (for tests and tools; a render
    sends the :class:`FrameRun` itself)."""
    drawn = list(plan_run(shader, frames, first))
    return [f for f, _ in drawn], [e for _, e in drawn]


def hand_back(asked: Sequence[FrameInputs], run: FrameRun) -> list[int]:
    """For each frame asked, the index among the frames ``run`` sends back that shows it.
    ``[0, 1, 2, ...]`` when they are sent in the order asked; otherwise (asked out of order, or
    twice, with history) each frame number was drawn once."""
    sent = [f.frame for f in run.sent]
    if [f.frame for f in asked] == sent:
        return list(range(len(sent)))
    index = {n: i for i, n in enumerate(sent)}
    return [index[f.frame] for f in asked]


def frames_per_reply(emit: Sequence[bool]) -> tuple[list[int], int]:
    """For each frame sent back, how many frames are drawn for it (itself and the unsent ones
    just before it: its deadline covers them all); and how many unsent ones follow the last."""
    counts: list[int] = []
    pending = 0
    for e in emit:
        pending += 1
        if e:
            counts.append(pending)
            pending = 0
    return counts, pending


class InOrder(Generic[T]):
    """Items arrive in the order sent and leave in the order asked (``order``: for each place
    asked, the index of the item sent that fills it, as :func:`hand_back` gives it). Each item
    leaves as soon as it and every place before it can be filled, and is kept no longer than its
    last place needs it."""

    def __init__(self, order: Sequence[int]):
        self.order = list(order)
        self.last_use = {src: place for place, src in enumerate(self.order)}
        self.held: dict[int, T] = {}
        self.next = 0  # the next place to fill
        self.received = 0

    def put(self, item: T) -> list[T]:
        """Take the next item sent; returns the items that can now leave, in order."""
        if self.received in self.last_use:
            self.held[self.received] = item
        self.received += 1
        out: list[T] = []
        while self.next < len(self.order) and self.order[self.next] in self.held:
            src = self.order[self.next]
            out.append(self.held[src] if self.last_use[src] > self.next else self.held.pop(src))
            self.next += 1
        return out


def check_history(shader: Shader, frames: list[FrameInputs], stateful: bool,
                  start: int = 0, states_hint: bool = True) -> None:
    """A shader with buffers is simulated from frame 0 (or from a saved state at ``start``):
    refuse a frame whose history would be over :data:`MAX_FRAMES` frames, before any of it is
    planned."""
    if not stateful or not frames:
        return
    last = max(f.frame for f in frames)
    if last - start >= MAX_FRAMES:
        t = max(frames, key=lambda f: f.frame)
        since = "frame 0" if not start else f"the saved state at frame {start}"
        raise UsageError(f"frame {last} (iTime {t.time:g} s at {t.fps:g} fps) of a shader with "
                         f"buffers needs {last - start + 1} frames simulated from {since}; at "
                         f"most {MAX_FRAMES} (iTime {(start + MAX_FRAMES - 1) / t.fps:g} s at "
                         "this fps" + ("; --save-state and --resume-state go further in steps)"
                                       if states_hint else ")"), path=shader.path)
