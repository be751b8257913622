"""``shadertoy.toml``: a shader folder's channel bindings, sampler settings and input scripts.

Example::

    name = "Game of life"            # optional metadata
    order = ["Buffer B", "Buffer A"]  # the buffers' draw order (default A, B, C, D)
    [image]
    iChannel0 = { pass = "Buffer A", filter = "nearest" }
    [buffer_a]
    iChannel0 = { pass = "Buffer A", filter = "nearest", wrap = "repeat" }
    iChannel1 = { keyboard = true }
    iChannel2 = { texture = "media/rock.png", filter = "mipmap", vflip = true }
    iChannel3 = { cubemap = "media/sky" }      # a folder of six faces, or one cross image
    [script]
    mouse = [[0, 100, 80, true], [30, 200, 80, true], [31, 200, 80, false]]  # frame, x, y, down
    keys = [[10, 37, true], [20, 37, false]]                                  # frame, keyCode, down

Section names are the pass files' stems (``image``, ``buffer_a`` ... ``buffer_d``, ``cube_a``,
``sound``). ``order`` is the order the site's JSON lists the buffer passes in, which is the
order the site draws them each frame; buffers it leaves out follow in A-D order. Each channel
names exactly one source: ``pass`` (a buffer or "Cube A"),
``texture``, ``cubemap``, ``volume`` (file paths relative to the folder, never outside it),
``keyboard = true``, or ``media = "webcam|mic|music|musicstream|video|soundcloud"`` (inputs that
cannot exist offline; ``still = "file.png"`` binds an image in their place).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from shadertoy_cli.errors import InputError
from shadertoy_cli.tomlfile import TomlFile, read_toml
from shadertoy_cli.passes import (BUFFER_PASSES, BUFFERS, CUBE_A, PASS_FILES, ChannelInput,
                                  InputKind, Sampler, sound_input_problem)

MANIFEST_NAME = "shadertoy.toml"
SECTION_TO_PASS = {Path(f).stem: name for name, (_, f) in PASS_FILES.items()}
PASS_TO_SECTION = {v: k for k, v in SECTION_TO_PASS.items()}
OFFLINE_MEDIA = ("webcam", "mic", "music", "musicstream", "video", "soundcloud")
_SOURCE_KEYS = ("pass", "texture", "cubemap", "volume", "keyboard", "media")
_SAMPLER_KEYS = ("filter", "wrap", "vflip", "srgb")
_TOP_KEYS = {"name", "description", "author", "id", "tags", "script", "order"} | set(
    SECTION_TO_PASS)


@dataclass(frozen=True)
class MouseEvent:
    frame: int
    x: float
    y: float
    down: bool


@dataclass(frozen=True)
class KeyEvent:
    frame: int
    keycode: int
    down: bool


@dataclass
class ShaderManifest:
    channels: dict[str, tuple[ChannelInput | None, ...]] = field(default_factory=dict)
    mouse: list[MouseEvent] = field(default_factory=list)
    keys: list[KeyEvent] = field(default_factory=list)
    meta: dict[str, Any] = field(default_factory=dict)
    #: the buffers' draw order, as the site's JSON lists them ("Buffer B", "Buffer A"); () = A-D
    order: tuple[str, ...] = ()


def _line_of(text: str, needle: str) -> int | None:
    for i, line in enumerate(text.splitlines(), 1):
        if re.search(needle, line):
            return i
    return None


class _Reader:
    def __init__(self, path: Path, text: str):
        self.path = path
        self.text = text

    def fail(self, message: str, needle: str | None = None) -> InputError:
        line = _line_of(self.text, needle) if needle else None
        return InputError(message, path=self.path, line=line or None)

    def channel(self, section: str, slot: str, value: Any, folder: Path) -> ChannelInput:
        needle = rf"^\s*{re.escape(slot)}\s*="
        if not isinstance(value, dict):
            raise self.fail(f"[{section}] {slot} must be a table like {{ pass = \"Buffer A\" }}",
                            needle)
        unknown = set(value) - set(_SOURCE_KEYS) - set(_SAMPLER_KEYS) - {"still"}
        if unknown:
            raise self.fail(f"[{section}] {slot}: unknown key {sorted(unknown)[0]!r} (known: "
                            f"{', '.join(_SOURCE_KEYS + _SAMPLER_KEYS + ('still',))})", needle)
        sources = [k for k in _SOURCE_KEYS if k in value]
        if len(sources) != 1:
            raise self.fail(f"[{section}] {slot} must name exactly one of "
                            f"{', '.join(_SOURCE_KEYS)}", needle)
        src = sources[0]
        defaults = Sampler()
        sampler = Sampler(
            filter=self.choice(value, "filter", ("nearest", "linear", "mipmap"),
                               "linear" if src == "pass" else defaults.filter, section, slot),
            wrap=self.choice(value, "wrap", ("clamp", "repeat"),
                             "clamp" if src == "pass" else defaults.wrap, section, slot),
            vflip=self.boolean(value, "vflip", src in ("texture", "media"), section, slot),
            srgb=self.boolean(value, "srgb", False, section, slot),
        )
        v = value[src]
        if src == "pass":
            if v not in BUFFER_PASSES:
                raise self.fail(f"[{section}] {slot}: pass must be one of "
                                f"{', '.join(BUFFER_PASSES)}, not {v!r}", needle)
            kind = InputKind.CUBEMAP if v == CUBE_A else InputKind.BUFFER
            return ChannelInput(kind, v, sampler)
        if src == "keyboard":
            if v is not True:
                raise self.fail(f"[{section}] {slot}: write keyboard = true", needle)
            return ChannelInput(InputKind.KEYBOARD, "", sampler)
        if src == "media":
            if v not in OFFLINE_MEDIA:
                raise self.fail(f"[{section}] {slot}: media must be one of "
                                f"{', '.join(OFFLINE_MEDIA)}", needle)
            still = value.get("still")
            if still is not None:
                return ChannelInput(InputKind.TEXTURE, str(self.inside(folder, still, needle)),
                                    sampler)
            return ChannelInput(InputKind.UNAVAILABLE, v, sampler)
        kind = {"texture": InputKind.TEXTURE, "cubemap": InputKind.CUBEMAP,
                "volume": InputKind.VOLUME}[src]
        return ChannelInput(kind, str(self.inside(folder, v, needle)), sampler)

    def inside(self, folder: Path, rel: Any, needle: str) -> Path:
        if not isinstance(rel, str) or not rel:
            raise self.fail("a file path must be a non-empty string", needle)
        p = Path(rel)
        if p.is_absolute() or ".." in p.parts:
            raise self.fail(f"path {rel!r} must be relative and inside the shader folder",
                            needle)
        return folder / p

    def choice(self, value: dict, key: str, allowed: tuple, default: str, section: str,
               slot: str) -> str:
        v = value.get(key, default)
        if v not in allowed:
            raise self.fail(f"[{section}] {slot}: {key} must be one of {', '.join(allowed)}, "
                            f"not {v!r}", rf"^\s*{re.escape(slot)}\s*=")
        return v

    def boolean(self, value: dict, key: str, default: bool, section: str, slot: str) -> bool:
        v = value.get(key, default)
        if not isinstance(v, bool):
            raise self.fail(f"[{section}] {slot}: {key} must be true or false",
                            rf"^\s*{re.escape(slot)}\s*=")
        return v


def _parse(toml: TomlFile, folder: Path) -> ShaderManifest:
    r = _Reader(toml.path, toml.text)
    man = ShaderManifest()
    for key, value in toml.data.items():
        if key not in _TOP_KEYS:
            raise r.fail(f"unknown key {key!r} (known: {', '.join(sorted(_TOP_KEYS))})",
                         rf"^\s*\[?\s*{re.escape(key)}\s*[\]=]")
        if key in SECTION_TO_PASS:
            if not isinstance(value, dict):
                raise r.fail(f"[{key}] must be a table", rf"^\s*{re.escape(key)}\s*=")
            slots: list[ChannelInput | None] = [None] * 4
            for slot, v in value.items():
                m = re.fullmatch(r"iChannel([0-3])", slot)
                if not m:
                    raise r.fail(f"[{key}] unknown key {slot!r} (expected iChannel0..iChannel3)",
                                 rf"^\s*{re.escape(slot)}\s*=")
                ch = r.channel(key, slot, v, folder)
                problem = sound_input_problem(ch) if key == "sound" else None
                if problem is not None:
                    raise InputError(problem, path=str(toml.path),
                                     line=toml.line_of(key, slot))
                slots[int(m.group(1))] = ch
            man.channels[SECTION_TO_PASS[key]] = tuple(slots)
        elif key == "script":
            man.mouse, man.keys = _script(r, value)
        elif key == "order":
            man.order = _order(value, toml)
        else:
            man.meta[key] = value
    return man


def _script(r: _Reader, value: Any) -> tuple[list[MouseEvent], list[KeyEvent]]:
    if not isinstance(value, dict) or set(value) - {"mouse", "keys"}:
        raise r.fail("[script] takes only mouse = [[frame, x, y, down], ...] and "
                     "keys = [[frame, keyCode, down], ...]", r"^\s*\[script\]")
    mouse = []
    for ev in value.get("mouse", []):
        if not (isinstance(ev, list) and len(ev) == 4 and isinstance(ev[0], int)
                and all(isinstance(x, (int, float)) for x in ev[1:3]) and isinstance(ev[3], bool)):
            raise r.fail(f"[script] mouse event {ev!r} is not [frame, x, y, down]",
                         r"^\s*mouse\s*=")
        mouse.append(MouseEvent(ev[0], float(ev[1]), float(ev[2]), ev[3]))
    keys = []
    for ev in value.get("keys", []):
        if not (isinstance(ev, list) and len(ev) == 3 and isinstance(ev[0], int)
                and isinstance(ev[1], int) and 0 <= ev[1] < 256 and isinstance(ev[2], bool)):
            raise r.fail(f"[script] key event {ev!r} is not [frame, keyCode 0-255, down]",
                         r"^\s*keys\s*=")
        keys.append(KeyEvent(*ev))
    return sorted(mouse, key=lambda e: e.frame), sorted(keys, key=lambda e: e.frame)


def _order(value: Any, toml: TomlFile) -> tuple[str, ...]:
    ok = isinstance(value, list) and all(isinstance(v, str) for v in value)
    if ok:
        names = [SECTION_TO_PASS.get(v, v) for v in value]  # "buffer_b" or "Buffer B"
        ok = all(n in BUFFERS for n in names) and len(set(names)) == len(names)
    if not ok:
        raise InputError("order must list buffer passes, each once, in the order the site "
                         "draws them, like order = [\"Buffer B\", \"Buffer A\"]",
                         path=str(toml.path), line=toml.line_of(None, "order"))
    return tuple(names)


def load_shader_manifest(folder: Path) -> ShaderManifest | None:
    """The folder's ``shadertoy.toml``, or None when it has none."""
    path = folder / MANIFEST_NAME
    if not path.is_file():
        return None
    return _parse(read_toml(path), folder)


# --- writing (for `shadertoy import`) -------------------------------------------------------

def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(v)


def channel_table(ch: ChannelInput, folder: Path) -> dict[str, Any]:
    """The manifest table for one channel (paths made relative to ``folder``)."""
    t: dict[str, Any]
    if ch.kind is InputKind.BUFFER or (ch.kind is InputKind.CUBEMAP and ch.source == CUBE_A):
        t = {"pass": ch.source}
    elif ch.kind is InputKind.KEYBOARD:
        t = {"keyboard": True}
    elif ch.kind is InputKind.UNAVAILABLE:
        t = {"media": ch.source}
    else:
        key = {InputKind.TEXTURE: "texture", InputKind.CUBEMAP: "cubemap",
               InputKind.VOLUME: "volume"}[ch.kind]
        src = Path(ch.source)  # loaded as folder / relative path
        t = {key: (src.relative_to(folder) if src.is_relative_to(folder) else src).as_posix()}
    s = ch.sampler
    t.update(filter=s.filter, wrap=s.wrap, vflip=s.vflip, srgb=s.srgb)
    return t


def dump_manifest(man: ShaderManifest, folder: Path) -> str:
    lines = []
    for k, v in man.meta.items():
        lines.append(f"{k} = {_toml_value(v)}")
    if tuple(man.order) != tuple(sorted(man.order)):  # A-D is the default
        lines.append(f"order = {_toml_value(list(man.order))}")
    for pass_name, slots in man.channels.items():
        if not any(slots):
            continue
        lines.append("")
        lines.append(f"[{PASS_TO_SECTION[pass_name]}]")
        for i, ch in enumerate(slots):
            if ch is None:
                continue
            items = ", ".join(f"{k} = {_toml_value(v)}" for k, v in channel_table(ch, folder).items())
            lines.append(f"iChannel{i} = {{ {items} }}")
    if man.mouse or man.keys:
        lines.append("")
        lines.append("[script]")
        if man.mouse:
            lines.append("mouse = " + _toml_value([[e.frame, e.x, e.y, e.down] for e in man.mouse]))
        if man.keys:
            lines.append("keys = " + _toml_value([[e.frame, e.keycode, e.down] for e in man.keys]))
    return "\n".join(lines).lstrip("\n") + "\n"
