"""A simulation's state between two frames: every buffer's contents, so a render can stop and
another (on another machine) continue it, bit for bit.

A shader with buffers is a simulation: frame n reads what the buffers held after frame n-1.
What a pass reads of a buffer is its front texture (the latest completed render), so the state
after a frame is the front texture of each buffer (RGBA32F) and of Cube A (RGBA16F, six
faces), plus the frame number to draw next. Nothing else carries over: every other input of a
frame (iTime, iMouse, the scripted keyboard, textures) is a function of its frame number.

The file (``--save-state``/``--resume-state``) is an NPZ archive (numpy's zip of ``.npy``
arrays, read with ``allow_pickle=False``); docs/scaling.md documents it. Format version 1:

- ``meta``: UTF-8 JSON as uint8: ``format`` (:data:`FORMAT`), ``version`` (1), ``frame`` (the
  next frame to draw), ``width``/``height``, ``fps``, ``cube_size``, ``zero_init``,
  ``sources_sha256`` (:func:`sources_hash`), ``buffers`` (pass name -> array name),
  ``shadertoy_cli`` (the version that wrote it).
- ``buffer_a`` .. ``buffer_d``: float32 (height, width, 4), row 0 the bottom row (GL's order).
- ``cube_a``: float16 (6, n, n, 4), faces in GL order +X -X +Y -Y +Z -Z.
- ``keyboard``: uint8 (3, 256), the keyboard texture of the last frame drawn.
"""

from __future__ import annotations

import hashlib
import json
import math
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, cast

import numpy as np

from shadertoy_cli.errors import InputError, UsageError
from shadertoy_cli.passes import CUBE_A, PASS_FILES, PassKind
from shadertoy_cli.shader import Shader

FORMAT = "shadertoy-cli simulation state"
VERSION = 1
#: A state file larger than this is refused before reading (16384^2 RGBA32F is 4 GiB a buffer).
MAX_STATE_BYTES = 64 << 30


@dataclass(frozen=True)
class SimState:
    """Every buffer after frame ``frame - 1``: a render from it draws ``frame`` next."""

    frame: int
    size: tuple[int, int]
    fps: float
    sources: str  # sources_hash of the shader
    #: pass name -> its front texture as GL stores it (see the module docstring)
    buffers: dict[str, np.ndarray] = field(repr=False)
    keyboard: bytes = bytes(768)
    cube_size: int = 1024
    zero_init: bool = True
    #: the file it was read from, for messages (None: made in this process)
    path: str | None = None


def sources_hash(shader: Shader) -> str:
    """SHA-256 of what a simulation's state depends on: every pass's code and its channel
    bindings (a texture by its file name, so the same shader checked out elsewhere matches)."""
    passes = []
    for name in sorted(shader.passes):
        p = shader.passes[name]
        chans = [None if c is None else
                 [c.kind.value, c.source if c.source in PASS_FILES else Path(c.source).name,
                  c.sampler.filter, c.sampler.wrap, c.sampler.vflip, c.sampler.srgb]
                 for c in p.channels]
        passes.append([name, p.kind.value, p.code, chans])
    return hashlib.sha256(json.dumps(passes, sort_keys=True).encode()).hexdigest()


def _array_name(pass_name: str) -> str:
    return PASS_FILES[pass_name][1].removesuffix(".glsl")  # "Buffer A" -> "buffer_a"


def stateful_passes(shader: Shader) -> list[str]:
    return [n for n, p in shader.passes.items() if p.kind in (PassKind.BUFFER, PassKind.CUBEMAP)]


def expected_shape(name: str, size: tuple[int, int], cube_size: int) -> tuple[tuple[int, ...], Any]:
    if name == CUBE_A:
        return (6, cube_size, cube_size, 4), np.float16
    return (size[1], size[0], 4), np.float32


def save_state(path: str | Path, state: SimState) -> None:
    """Write ``state`` to ``path`` atomically (format above)."""
    from shadertoy_cli import __version__
    from shadertoy_cli.media.output import atomic_path

    meta = {"format": FORMAT, "version": VERSION, "frame": state.frame,
            "width": state.size[0], "height": state.size[1], "fps": state.fps,
            "cube_size": state.cube_size, "zero_init": state.zero_init,
            "sources_sha256": state.sources,
            "buffers": {n: _array_name(n) for n in sorted(state.buffers)},
            "shadertoy_cli": __version__}
    arrays = {_array_name(n): np.ascontiguousarray(a) for n, a in state.buffers.items()}
    arrays["keyboard"] = np.frombuffer(state.keyboard, np.uint8).reshape(3, 256)
    arrays["meta"] = np.frombuffer(json.dumps(meta, indent=1).encode(), np.uint8)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:  # a file object: np.savez would add ".npz" to a name
            np.savez_compressed(f, **cast(dict[str, Any], arrays))


def _array_header(npz: Any, key: str) -> tuple[tuple[int, ...], np.dtype[Any]]:
    """The shape and dtype an ``.npy`` member announces, read from its header alone (so that
    an array is checked before its data is decompressed: a few bytes can announce gigabytes)."""
    with npz.zip.open(key + ".npy") as f:
        version = np.lib.format.read_magic(f)
        read = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                else np.lib.format.read_array_header_2_0)
        shape, _fortran, dtype = read(f)
    return tuple(shape), dtype


def load_state(path: str | Path) -> SimState:
    """Read a state file; an unreadable, corrupt or foreign file is an :class:`InputError`.

    Only a regular file is read (a FIFO or ``/dev/zero`` is refused, see
    :mod:`shadertoy_cli.media.reading`), and each array is decoded only once its header has
    been checked against the shape the meta record implies: a small file cannot make the
    process allocate what its headers claim."""
    from shadertoy_cli.frame import MAX_SIZE
    from shadertoy_cli.media import reading

    path = str(path)

    def bad(why: str) -> InputError:
        return InputError(f"not a usable simulation state: {why}", path=path)

    with reading.open_regular(path, "the state file", MAX_STATE_BYTES) as (f, _size):
        if f.read(4) != b"PK\x03\x04":
            raise bad("not an NPZ archive (a state file is a zip of .npy arrays, from "
                      "--save-state)")
        f.seek(0)
        try:
            with np.load(f, allow_pickle=False) as npz:
                return _read_state(npz, path, bad, MAX_SIZE)
        except (zipfile.BadZipFile, ValueError, OSError, EOFError, KeyError) as e:
            raise bad(f"a damaged NPZ archive "
                      f"({str(e).splitlines()[0] if str(e) else type(e).__name__})") from None


def _read_state(npz: Any, path: str, bad: Callable[[str], InputError],
                max_side: int) -> SimState:
    if "meta" not in npz.files:
        raise bad("it has no meta record")
    shape, dtype = _array_header(npz, "meta")
    if len(shape) != 1 or dtype != np.uint8 or shape[0] > 1 << 20:
        raise bad("its meta record is not a short uint8 array")
    try:
        meta = json.loads(npz["meta"].tobytes().decode("utf-8"))
    except (ValueError, UnicodeDecodeError) as e:
        raise bad(f"its meta record is not JSON ({e})") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise bad(f"its meta record does not say format {FORMAT!r}")
    if meta.get("version") != VERSION:
        raise bad(f"format version {meta.get('version')!r}; this shadertoy-cli reads version "
                  f"{VERSION}")
    try:
        size = (int(meta["width"]), int(meta["height"]))
        cube = int(meta["cube_size"])
        names = dict(meta["buffers"])
        frame = int(meta["frame"])
        fps = float(meta["fps"])
        sources = str(meta["sources_sha256"])
        zero_init = bool(meta["zero_init"])
    except (KeyError, TypeError, ValueError, OverflowError) as e:
        raise bad(f"its meta record lacks or garbles {e}") from None
    if not all(1 <= n <= max_side for n in (*size, cube)):
        raise bad(f"its size {size[0]}x{size[1]} (cube {cube}) is out of range "
                  f"(1..{max_side} each side)")
    if not math.isfinite(fps) or fps <= 0:
        raise bad(f"its fps {fps!r} is not a positive finite number")
    buffers = {}
    for name, key in names.items():
        if name not in PASS_FILES or key != _array_name(name):
            raise bad(f"unknown buffer {name!r}")
        if key not in npz.files:
            raise bad(f"the array {key!r} is missing")
        want_shape, want_dtype = expected_shape(name, size, cube)
        got_shape, got_dtype = _array_header(npz, key)
        if got_shape != want_shape or got_dtype != want_dtype:
            raise bad(f"{key} is {got_dtype}{list(got_shape)}, expected "
                      f"{np.dtype(want_dtype)}{list(want_shape)}")
        a = npz[key]
        if a.shape != want_shape or a.dtype != want_dtype:  # what was decoded, to be sure
            raise bad(f"{key} is {a.dtype}{list(a.shape)}, expected {np.dtype(want_dtype)}"
                      f"{list(want_shape)}")
        buffers[name] = a
    kb = None
    if "keyboard" in npz.files and _array_header(npz, "keyboard") == ((3, 256), np.uint8):
        kb = npz["keyboard"]
    if kb is None or kb.shape != (3, 256) or kb.dtype != np.uint8:
        raise bad("the keyboard array is missing or not uint8 [3, 256]")
    if frame < 1:
        raise bad(f"frame {frame}")
    return SimState(frame, size, fps, sources, buffers, kb.tobytes(), cube, zero_init, path)


def check_resumable(state: SimState, shader: Shader, size: tuple[int, int], fps: float,
                    first: int, *, zero_init: bool = True, cube_size: int = 1024) -> None:
    """Refuse, in one line naming the state file, a state that this render cannot continue
    from frame ``first`` on."""
    def refuse(why: str) -> InputError:
        return InputError(why, path=state.path or "<state>")

    if state.sources != sources_hash(shader):
        raise refuse(f"this state was saved by other sources: {shader.path} is not the shader "
                     "(or not the version of it) that saved it")
    if set(state.buffers) != set(stateful_passes(shader)):
        raise refuse(f"this state holds {', '.join(sorted(state.buffers)) or 'no buffers'}; "
                     f"{shader.path} has {', '.join(sorted(stateful_passes(shader)))}")
    if state.size != tuple(size):
        raise refuse(f"this state was saved at {state.size[0]}x{state.size[1]}; this render is "
                     f"{size[0]}x{size[1]}")
    if state.fps != fps:
        raise refuse(f"this state was simulated at {state.fps:g} fps; this render runs at "
                     f"{fps:g} (give --fps {state.fps:g})")
    if state.zero_init != zero_init:
        raise refuse("this state was simulated with" + ("" if state.zero_init else "out")
                     + " zero-initialised variables; give the same --no-zero-init")
    if CUBE_A in state.buffers and state.cube_size != cube_size:
        raise refuse(f"this state's Cube A is {state.cube_size}x{state.cube_size} a face; this "
                     f"render's is {cube_size}x{cube_size}")
    if first < state.frame:
        raise refuse(f"this state continues at frame {state.frame}; this render starts at frame "
                     f"{first} (a state only goes forward: render from frame {state.frame} on)")


def no_state_error(shader: Shader, option: str) -> UsageError:
    return UsageError(f"{option}: {shader.path} has no buffers, so there is no state to carry: "
                      "every frame stands alone (render any range directly with --frames A:B)")
