"""The preview's messages: every websocket message from the page is checked here before use,
and the query of a "what CI sees" request becomes :class:`FrameInputs` here.

A message is a JSON object of at most :data:`MAX_MESSAGE` bytes whose ``type`` is one of
:data:`SCHEMAS`, with exactly that type's keys, each of its type and within its bounds.
Anything else is refused with a :class:`BadMessage` saying why; nothing of it is acted on.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any, Mapping

from shadertoy_cli.frame import DEFAULT_FPS, FrameInputs

#: Largest message the page may send (a compile log is the big one).
MAX_MESSAGE = 256 * 1024
#: Bounds of what a frame's inputs may hold.
MAX_TIME = 1e6
MAX_FRAME = 10_000  # the "what CI sees" render simulates buffers from frame 0
MAX_SIDE = 2048
MAX_TEXT = 128 * 1024


class BadMessage(ValueError):
    """A message from the page that is not one the server accepts."""


def _num(v: Any, lo: float, hi: float, what: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise BadMessage(f"{what} must be a finite number")
    if not lo <= v <= hi:
        raise BadMessage(f"{what} must be within {lo:g}..{hi:g}")
    return float(v)


def _int(v: Any, lo: int, hi: int, what: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise BadMessage(f"{what} must be an integer")
    if not lo <= v <= hi:
        raise BadMessage(f"{what} must be within {lo}..{hi}")
    return v


def _str(v: Any, limit: int, what: str) -> str:
    if not isinstance(v, str):
        raise BadMessage(f"{what} must be a string")
    if len(v) > limit:
        raise BadMessage(f"{what} is longer than {limit} characters")
    return v


def _bool(v: Any, what: str) -> bool:
    if not isinstance(v, bool):
        raise BadMessage(f"{what} must be true or false")
    return v


def _keys(obj: Mapping[str, Any], required: set[str], what: str) -> None:
    if not isinstance(obj, dict):
        raise BadMessage(f"{what} must be an object")
    extra, missing = set(obj) - required, required - set(obj)
    if extra:
        raise BadMessage(f"{what}: unknown key(s) {', '.join(sorted(map(str, extra)))}")
    if missing:
        raise BadMessage(f"{what}: missing key(s) {', '.join(sorted(missing))}")


@dataclass(frozen=True)
class LiveInputs:
    """One frame's inputs as the page has them."""

    time: float
    frame: int
    fps: float
    mouse: tuple[float, float, float, float]
    size: tuple[int, int]
    #: key codes: held, went down this frame, toggled on (the keyboard texture's three rows)
    down: tuple[int, ...] = ()
    pressed: tuple[int, ...] = ()
    toggled: tuple[int, ...] = ()

    def keyboard(self) -> bytes:
        rows = [bytearray(256) for _ in range(3)]
        for row, codes in zip(rows, (self.down, self.pressed, self.toggled)):
            for k in codes:
                row[k] = 255
        return b"".join(bytes(r) for r in rows)

    def frame_inputs(self) -> FrameInputs:
        return FrameInputs(time=self.time, frame=self.frame, fps=self.fps, mouse=self.mouse,
                           keyboard=self.keyboard())

    def to_json(self) -> dict[str, Any]:
        return {"time": self.time, "frame": self.frame, "fps": self.fps,
                "mouse": list(self.mouse), "size": list(self.size),
                "keys": {"down": list(self.down), "pressed": list(self.pressed),
                         "toggled": list(self.toggled)}}


def _codes(v: Any, what: str) -> tuple[int, ...]:
    if not isinstance(v, list) or len(v) > 256:
        raise BadMessage(f"{what} must be a list of at most 256 key codes")
    return tuple(sorted({_int(k, 0, 255, what) for k in v}))


def live_inputs(obj: Any) -> LiveInputs:
    """``{"time", "frame", "fps", "mouse": [4], "size": [w, h], "keys": {"down", "pressed",
    "toggled"}}`` checked."""
    _keys(obj, {"time", "frame", "fps", "mouse", "size", "keys"}, "inputs")
    mouse = obj["mouse"]
    if not isinstance(mouse, list) or len(mouse) != 4:
        raise BadMessage("inputs.mouse must be [x, y, z, w]")
    size = obj["size"]
    if not isinstance(size, list) or len(size) != 2:
        raise BadMessage("inputs.size must be [width, height]")
    keys = obj["keys"]
    _keys(keys, {"down", "pressed", "toggled"}, "inputs.keys")
    m = tuple(_num(x, -1e5, 1e5, "inputs.mouse") for x in mouse)
    return LiveInputs(
        _num(obj["time"], 0.0, MAX_TIME, "inputs.time"),
        _int(obj["frame"], 0, MAX_FRAME, "inputs.frame"),
        _num(obj["fps"], 1.0, 1000.0, "inputs.fps"),
        (m[0], m[1], m[2], m[3]),
        (_int(size[0], 1, MAX_SIDE, "inputs.size"), _int(size[1], 1, MAX_SIDE, "inputs.size")),
        _codes(keys["down"], "inputs.keys.down"), _codes(keys["pressed"], "inputs.keys.pressed"),
        _codes(keys["toggled"], "inputs.keys.toggled"))


@dataclass(frozen=True)
class CompileLog:
    version: int
    pass_name: str
    log: str
    link_log: str
    link_failed: bool


@dataclass(frozen=True)
class Snapshot:
    inputs: LiveInputs


@dataclass(frozen=True)
class Ping:
    pass


Message = CompileLog | Snapshot | Ping

#: The keys of each message type (besides ``type``).
SCHEMAS: dict[str, set[str]] = {
    "compile_log": {"version", "pass", "log", "link_log", "link_failed"},
    "snapshot": {"inputs"},
    "ping": set(),
}


def parse_message(text: str | bytes) -> Message:
    """A websocket message from the page, checked; :class:`BadMessage` for anything else."""
    if isinstance(text, bytes):
        raise BadMessage("binary messages are not accepted")
    if len(text) > MAX_MESSAGE:
        raise BadMessage(f"message larger than {MAX_MESSAGE} bytes")
    try:
        obj = json.loads(text)
    except ValueError:
        raise BadMessage("not JSON") from None
    if not isinstance(obj, dict) or not isinstance(obj.get("type"), str):
        raise BadMessage("a message is an object with a string 'type'")
    kind = obj.pop("type")
    if kind not in SCHEMAS:
        raise BadMessage(f"unknown message type {kind[:40]!r}")
    _keys(obj, SCHEMAS[kind], kind)
    if kind == "compile_log":
        return CompileLog(_int(obj["version"], 0, 2**31, "version"),
                          _str(obj["pass"], 40, "pass"), _str(obj["log"], MAX_TEXT, "log"),
                          _str(obj["link_log"], MAX_TEXT, "link_log"),
                          _bool(obj["link_failed"], "link_failed"))
    if kind == "snapshot":
        return Snapshot(live_inputs(obj["inputs"]))
    return Ping()


def _floats(text: str, n: int, what: str) -> list[float]:
    try:
        vals = [float(x) for x in text.split(",")]
    except ValueError:
        raise BadMessage(f"{what} must be {n} comma-separated numbers") from None
    if len(vals) != n:
        raise BadMessage(f"{what} must be {n} comma-separated numbers")
    return vals


def _query_codes(text: str, what: str) -> list[int]:
    if not text:
        return []
    try:
        return [int(x) for x in text.split(",")]
    except ValueError:
        raise BadMessage(f"{what} must be comma-separated key codes") from None


def query_inputs(q: Mapping[str, str]) -> LiveInputs:
    """The inputs of a ``/api/ci.png?time=&frame=&fps=&mouse=x,y,z,w&size=WxH&down=&pressed=
    &toggled=`` request, checked like a message."""
    allowed = {"time", "frame", "fps", "mouse", "size", "down", "pressed", "toggled", "v"}
    extra = set(q) - allowed
    if extra:
        raise BadMessage(f"unknown parameter(s) {', '.join(sorted(extra))}")
    try:
        w, h = (int(x) for x in q.get("size", "").lower().split("x"))
        frame = int(q.get("frame", "0"))
    except ValueError:
        raise BadMessage("size must be WxH and frame an integer") from None
    obj = {
        "time": _floats(q.get("time", "0"), 1, "time")[0],
        "frame": frame,
        "fps": _floats(q.get("fps", str(DEFAULT_FPS)), 1, "fps")[0],
        "mouse": _floats(q.get("mouse", "0,0,0,0"), 4, "mouse"),
        "size": [w, h],
        "keys": {k: _query_codes(q.get(k, ""), k) for k in ("down", "pressed", "toggled")},
    }
    return live_inputs(obj)
