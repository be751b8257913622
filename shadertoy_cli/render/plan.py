"""Frame planning, pure: which frames to draw for the frames asked, with what scripted input.

A shader with buffers (or Cube A) carries state from frame to frame, so frame N is the site's
frame N only when every frame before it was drawn: :func:`plan_frames` draws them all, flagging
the ones asked for. The manifest's scripted mouse and keys become each frame's iMouse and
keyboard texture here too, so a frame stays a pure function of its :class:`FrameInputs`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Generic, Sequence, TypeVar

from shadertoy_cli.errors import UsageError
from shadertoy_cli.frame import MAX_FRAMES, FrameInputs
from shadertoy_cli.manifest import KeyEvent, MouseEvent, ShaderManifest
from shadertoy_cli.shader import Shader

T = TypeVar("T")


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
    if needs_history(shader):
        drawn, emit = with_history(frames, first)
    else:
        drawn, emit = list(frames), [True] * len(frames)
    return apply_script(shader.manifest, drawn), emit


def hand_back(asked: Sequence[FrameInputs], drawn: Sequence[FrameInputs],
              emit: Sequence[bool]) -> list[int]:
    """For each frame asked, the index among the frames sent back (``drawn`` flagged in
    ``emit``) that shows it. ``[0, 1, 2, ...]`` when they are sent in the order asked; otherwise
    (asked out of order, or twice, with history) each frame number was drawn once."""
    sent = [f.frame for f, e in zip(drawn, emit) if e]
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


# --- scripted interaction ---------------------------------------------------------------------

def mouse_at(events: list[MouseEvent], frame: int) -> tuple[float, float, float, float]:
    """iMouse on ``frame`` from a scripted path, with the site's signs: xy follows the pointer
    while the button is held; zw is where it was pressed; z > 0 while held and negated on
    release; w > 0 only on the frame of the press."""
    x = y = cx = cy = 0.0
    down = False
    press_frame = -1
    for ev in events:
        if ev.frame > frame:
            break
        if ev.down:
            if not down:
                cx, cy, press_frame = ev.x, ev.y, ev.frame
            x, y, down = ev.x, ev.y, True
        else:
            down = False
    if press_frame < 0:
        return (0.0, 0.0, 0.0, 0.0)
    z = cx if down else -abs(cx)
    w = cy if (down and press_frame == frame) else -abs(cy)
    return (x, y, z, w)


@dataclass(frozen=True)
class KeyboardState:
    down: bytes  # 256 bytes: 255 = held
    pressed: bytes  # went down on this frame
    toggled: bytes

    def texture(self) -> bytes:
        """The site's 256x3 keyboard texture, row 0 = down, 1 = pressed, 2 = toggled."""
        return self.down + self.pressed + self.toggled


def keyboard_at(events: list[KeyEvent], frame: int) -> KeyboardState:
    down = bytearray(256)
    pressed = bytearray(256)
    toggled = bytearray(256)
    for ev in events:
        if ev.frame > frame:
            break
        if ev.down:
            if not down[ev.keycode]:
                toggled[ev.keycode] ^= 255
                if ev.frame == frame:
                    pressed[ev.keycode] = 255
            down[ev.keycode] = 255
        else:
            down[ev.keycode] = 0
    return KeyboardState(bytes(down), bytes(pressed), bytes(toggled))


def apply_script(manifest: ShaderManifest | None, frames: list[FrameInputs]) -> list[FrameInputs]:
    """Frames with the manifest's scripted input: key events always, the mouse path on frames
    whose mouse was not given explicitly (all zero)."""
    if manifest is None or not (manifest.mouse or manifest.keys):
        return frames
    out = []
    # one object per distinct value: a 100,000-frame history shares a few keyboard textures
    # (768 bytes each) and mouse tuples, in memory and in the pickle sent to the GL worker
    shared: dict = {}
    for f in frames:
        kw: dict = {}
        if manifest.mouse and not any(f.mouse):
            m = mouse_at(manifest.mouse, f.frame)
            kw["mouse"] = shared.setdefault(m, m)
        if manifest.keys:
            k = keyboard_at(manifest.keys, f.frame).texture()
            kw["keyboard"] = shared.setdefault(k, k)
        out.append(replace(f, **kw))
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
