"""The site's JSON (API response or export) to a shader folder and back.

``import_json`` reads what shadertoy.com serves (``{"Shader": {...}}``, the bare shader object,
a list of them, or the API's ``{"Shaders": n, "Results": [...]}``), validates every part of it as
untrusted input, and writes a shader folder (``image.glsl`` ... plus ``shadertoy.toml``) into a
temporary directory beside the destination that is renamed into place only when all is well.
``shader_to_json`` / ``export_folder`` turn a shader folder back into the API's shape.

No path in the JSON ever names a file here: pass files have fixed names (``PASS_FILES``) and media
are looked up by a single checked file name in the ``--media`` folder. See docs/site-json.md.
"""

from __future__ import annotations

import json
import os
import re
import stat
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from shadertoy_cli.errors import InputError, OutputError, UsageError, format_message
from shadertoy_cli.media import reading
from shadertoy_cli.site import folder as site_folder
from shadertoy_cli.manifest import OFFLINE_MEDIA, ShaderManifest
from shadertoy_cli.passes import (BUFFERS, CUBE_A, PASS_FILES, ChannelInput, InputKind, PassKind,
                                  Sampler, render_order, sound_input_problem)
from shadertoy_cli.shader import MAX_SOURCE_BYTES, Shader, input_files, load_folder

MAX_JSON_BYTES = 16 << 20
MAX_PASSES = 8
MAX_INPUTS = 4

#: the player's asset ids for the buffers and Cube A (exports carry these or the numbers)
BUFFER_ASSET_IDS = dict(zip(("4dXGR8", "XsXGR8", "4sXGR8", "XdfGR8"), BUFFERS))
CUBE_ASSET_ID = "4dX3Rr"
BUFFER_NUMERIC_IDS = {257 + i: b for i, b in enumerate(BUFFERS)}
IMAGE_OUTPUT_ID = 37
KEYBOARD_ID = 33
KEYBOARD_SRC = "/presets/tex00.jpg"
CUBE_SRC = "/media/previz/cubemap00.png"
_BUFFER_SRC_RE = re.compile(r"/media/previz/buffer0([0-3])\.png")
_SITE_PREFIXES = ("https://www.shadertoy.com", "http://www.shadertoy.com",
                  "https://shadertoy.com", "http://shadertoy.com")
#: a media file name: one plain ASCII path component with an extension, never "." or ".."
_MEDIA_NAME_RE = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,127}\.[A-Za-z0-9]{1,8}")
_PASS_TYPES = {"image": PassKind.IMAGE, "buffer": PassKind.BUFFER, "common": PassKind.COMMON,
               "sound": PassKind.SOUND, "cubemap": PassKind.CUBEMAP}
_CTYPES = ("texture", "cubemap", "volume", "buffer", "keyboard") + OFFLINE_MEDIA
#: renderpass order of an export: the site lists Image first (it is pass 0 of every shader),
#: then the tabs in the order they were added; we use the order of the site's tab menu, with
#: the buffers in the shader's draw order (the site draws them in the order listed).
EXPORT_ORDER = ("Image", "Common", *BUFFERS, CUBE_A, "Sound")
_CONTROL_RE = re.compile(r"[\x00-\x08\x0b-\x1f\x7f]")


@dataclass(frozen=True)
class MediaRef:
    """Files one input needs from the media folder, and where they go in the shader folder."""

    where: str  # JSON path of the input, for messages
    names: tuple[str, ...]  # file names to find (six for a cubemap, in face order)
    dest: str  # "media/x.png", or "media/<hash>" (a folder) for a cubemap
    kind: InputKind = InputKind.TEXTURE  # what the files must decode as


@dataclass
class SiteShader:
    """A validated site shader, ready to be written as a folder."""

    meta: dict[str, Any] = field(default_factory=dict)
    code: dict[str, str] = field(default_factory=dict)  # pass name -> code
    channels: dict[str, tuple[ChannelInput | None, ...]] = field(default_factory=dict)
    media: list[MediaRef] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    #: the buffers in the order the JSON lists them: the order the site draws them
    order: tuple[str, ...] = ()


@dataclass(frozen=True)
class ImportResult:
    folder: Path
    notes: tuple[str, ...]


# --- reading and validating -----------------------------------------------------------------

def _jtype(v: Any) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true/false"
    return {dict: "an object", list: "a list", str: "a string", int: "an integer",
            float: "a float"}.get(type(v), type(v).__name__)


class _Checker:
    def __init__(self, origin: str):
        self.origin = origin

    def fail(self, where: str, message: str) -> InputError:
        place = f"{where}: " if where else ""
        return InputError(f"{place}{message}", path=self.origin)

    def get(self, obj: dict, key: str, where: str, kind: type | tuple, *, required: bool = True,
            default: Any = None) -> Any:
        path = f"{where}.{key}" if where else key
        if key not in obj:
            if required:
                raise self.fail(where or "(top level)", f"missing key {key!r}")
            return default
        v = obj[key]
        if not isinstance(v, kind) or (isinstance(v, bool) and bool not in _as_tuple(kind)):
            names = {dict: "an object", list: "a list", str: "a string", int: "an integer",
                     bool: "true/false"}
            want = " or ".join(names.get(k, k.__name__) for k in _as_tuple(kind))
            raise self.fail(path, f"must be {want}, not {_jtype(v)}")
        return v

    def text(self, v: str, path: str, *, meta: bool = False) -> str:
        """A string that becomes file content: valid UTF-8, at most 1 MiB, no NUL (in
        metadata control characters are removed instead, see ``_clean_meta``)."""
        try:
            size = len(v.encode("utf-8"))
        except UnicodeEncodeError:
            raise self.fail(path, "contains an invalid character (a lone UTF-16 surrogate)"
                            ) from None
        if size > MAX_SOURCE_BYTES:
            raise self.fail(path, f"is {size} bytes; a pass's code is at most "
                            f"{MAX_SOURCE_BYTES} bytes")
        if "\0" in v and not meta:
            raise self.fail(path, "contains a NUL character")
        return v


def _as_tuple(kind: type | tuple) -> tuple:
    return kind if isinstance(kind, tuple) else (kind,)


def read_json(path: str | os.PathLike[str]) -> Any:
    """The parsed JSON of ``path`` (``-``: standard input; a pipe or FIFO is read until its
    writer closes it, giving up when no data comes for a minute), refusing files over 16 MiB
    and malformed JSON in one line."""
    p = Path(path)
    name = "<stdin>" if str(path) == "-" else str(p)
    if str(path) == "-":
        data = reading.read_stream(sys.stdin.buffer, MAX_JSON_BYTES, "standard input", name)
    elif reading.is_stream(p):
        try:
            f = open(p, "rb", buffering=0, opener=_nonblocking)
        except OSError as e:
            raise InputError(f"cannot read: {e.strerror or e}", path=name) from None
        with f:
            data = reading.read_stream(f, MAX_JSON_BYTES, "the pipe", name)
    else:
        try:
            st = os.stat(p)
        except FileNotFoundError:
            raise InputError("no such file", path=name) from None
        except OSError as e:
            raise InputError(f"cannot read: {e.strerror or e}", path=name) from None
        if stat.S_ISDIR(st.st_mode):
            raise InputError("is a directory, not a JSON file", path=name)
        if st.st_size > MAX_JSON_BYTES:
            data = b"x" * (MAX_JSON_BYTES + 1)  # refused below without reading it
        else:
            data = reading.read_regular(p, MAX_JSON_BYTES, "the JSON file")
    if len(data) > MAX_JSON_BYTES:
        raise InputError(f"file is over {MAX_JSON_BYTES} bytes; a shader's JSON is at most "
                         "16 MiB", path=name)
    if not data.strip():
        raise InputError("empty file, not the site's JSON", path=name)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise InputError(f"invalid UTF-8 at byte {e.start}", path=name) from None
    try:
        return json.loads(text, parse_int=_parse_int, parse_constant=_no_constant)
    except json.JSONDecodeError as e:
        raise InputError(f"invalid JSON: {e.msg}", path=name, line=e.lineno,
                         column=e.colno) from None
    except _LongNumber as e:
        raise InputError(f"invalid JSON: an integer of {e.args[0]} digits", path=name) from None
    except _BadConstant as e:
        raise InputError(f"invalid JSON: {e.args[0]} is not a JSON number", path=name) from None
    except RecursionError:
        raise InputError("invalid JSON: nested too deeply", path=name) from None


def _nonblocking(path: str, flags: int) -> int:
    return os.open(path, flags | os.O_NONBLOCK)


class _BadConstant(ValueError):
    pass


def _no_constant(s: str) -> Any:
    """NaN and Infinity are not JSON (Python's reader accepts them by default)."""
    raise _BadConstant(s)


class _LongNumber(ValueError):
    pass


def _parse_int(s: str) -> int:
    """JSON integers up to 30 digits (Python refuses to parse very long ones at all)."""
    if len(s) > 30:
        raise _LongNumber(len(s.lstrip("-")))
    return int(s)


def select_shader(data: Any, origin: str, shader_id: str | None = None) -> dict:
    """The one shader object in ``data`` (unwrapping ``Shader``, lists and API results)."""
    c = _Checker(origin)
    if isinstance(data, dict) and "Error" in data and "renderpass" not in data:
        raise c.fail("", f"the site answered with an error: {str(data['Error'])[:200]}")
    if isinstance(data, dict) and "Results" in data and "renderpass" not in data:
        data = c.get(data, "Results", "", list)
    if isinstance(data, list):
        if data and all(isinstance(x, dict) and "code" in x for x in data):
            return {"renderpass": data}  # a bare renderpass list
        shaders = []
        for i, item in enumerate(data):
            if not isinstance(item, dict):
                raise c.fail(f"[{i}]", f"must be a shader object, not {_jtype(item)}")
            shaders.append(_unwrap(c, item, f"[{i}]"))
        if not shaders:
            raise c.fail("", "the list holds no shaders")
        if shader_id is not None:
            found = [s for s in shaders if _info_id(s) == shader_id]
            if not found:
                raise c.fail("", f"no shader with id {shader_id!r} in the list (ids: "
                             f"{', '.join(_info_id(s) or '?' for s in shaders)})")
            return found[0]
        if len(shaders) > 1:
            raise c.fail("", f"the list holds {len(shaders)} shaders ("
                         f"{', '.join(_info_id(s) or '?' for s in shaders)}); "
                         "choose one with --id")
        return shaders[0]
    if not isinstance(data, dict):
        raise c.fail("", f"expected a shader object, not {_jtype(data)}")
    shader = _unwrap(c, data, "")
    if shader_id is not None and _info_id(shader) != shader_id:
        raise c.fail("", f"the shader's id is {_info_id(shader)!r}, not {shader_id!r}")
    return shader


def _unwrap(c: _Checker, obj: dict, where: str) -> dict:
    if "Shader" in obj and "renderpass" not in obj:
        return c.get(obj, "Shader", where, dict)
    return obj


def _info_id(shader: dict) -> str | None:
    info = shader.get("info")
    v = info.get("id") if isinstance(info, dict) else None
    return v if isinstance(v, str) else None


def _clean_meta(s: str) -> str:
    """Metadata text as TOML can hold it: no control characters but newline and tab."""
    return _CONTROL_RE.sub("", s.replace("\r\n", "\n"))


def parse_shader(shader: dict, origin: str) -> SiteShader:
    """Validate one shader object and turn it into passes, channels and the media it needs."""
    c = _Checker(origin)
    out = SiteShader()
    ver = shader.get("ver", "0.1")
    if ver != "0.1":
        raise c.fail("ver", f"unsupported version {ver!r} (this reads \"0.1\")")
    info = c.get(shader, "info", "", dict, required=False, default={})
    for key, meta_key in (("name", "name"), ("username", "author"),
                          ("description", "description"), ("id", "id")):
        v = c.get(info, key, "info", str, required=False)
        if v is not None:
            c.text(v, f"info.{key}", meta=True)
            out.meta[meta_key] = _clean_meta(v)
    tags = c.get(info, "tags", "info", list, required=False)
    if tags is not None:
        for i, t in enumerate(tags):
            if not isinstance(t, str):
                raise c.fail(f"info.tags[{i}]", f"must be a string, not {_jtype(t)}")
            c.text(t, f"info.tags[{i}]", meta=True)
        out.meta["tags"] = [_clean_meta(t) for t in tags]

    passes = c.get(shader, "renderpass", "", list)
    if not passes:
        raise c.fail("renderpass", "is empty; a shader has at least an Image pass")
    if len(passes) > MAX_PASSES:
        raise c.fail("renderpass", f"has {len(passes)} passes; a shader has at most "
                     f"{MAX_PASSES}")
    seen: dict[str, int] = {}
    pending: list[tuple[str, int, dict]] = []
    for i, rp in enumerate(passes):
        where = f"renderpass[{i}]"
        if not isinstance(rp, dict):
            raise c.fail(where, f"must be an object, not {_jtype(rp)}")
        name = _pass_name(c, rp, where)
        if name in seen:
            raise c.fail(where, f"a second {name} pass (the first is renderpass[{seen[name]}])")
        seen[name] = i
        code = c.text(c.get(rp, "code", where, str), f"{where}.code")
        desc = c.get(rp, "description", where, str, required=False, default="")
        if desc.strip():
            out.notes.append(f"{where}: the pass description is not kept")
        if not code.strip():
            if name == "Common":
                out.notes.append(f"{where}: empty Common pass left out")
                continue
            raise c.fail(f"{where}.code", f"is empty ({name} pass)")
        out.code[name] = code
        pending.append((name, i, rp))
        if name in BUFFERS:
            out.order += (name,)
    if "Image" not in out.code and "Sound" not in out.code:
        raise c.fail("renderpass", "has no Image pass")
    media: dict[str, MediaRef] = {}
    for name, i, rp in pending:
        where = f"renderpass[{i}]"
        inputs = c.get(rp, "inputs", where, list, required=False, default=[])
        if inputs and name == "Common":
            out.notes.append(f"{where}.inputs: the Common pass has no channels; inputs left out")
            continue
        if len(inputs) > MAX_INPUTS:
            raise c.fail(f"{where}.inputs", f"has {len(inputs)} inputs; a pass has at most "
                         f"{MAX_INPUTS} (iChannel0-3)")
        slots: list[ChannelInput | None] = [None] * 4
        taken: dict[int, int] = {}
        for j, inp in enumerate(inputs):
            iw = f"{where}.inputs[{j}]"
            if not isinstance(inp, dict):
                raise c.fail(iw, f"must be an object, not {_jtype(inp)}")
            ch = c.get(inp, "channel", iw, int)
            if not 0 <= ch <= 3:
                raise c.fail(f"{iw}.channel", f"must be 0-3, not {ch}")
            if ch in taken:
                raise c.fail(f"{iw}.channel", f"channel {ch} is already bound by "
                             f"{where}.inputs[{taken[ch]}]")
            taken[ch] = j
            got = _input(c, inp, iw, media, out.notes)
            problem = sound_input_problem(got) if name == "Sound" else None
            if problem is not None:
                out.notes.append(f"{iw}: left out: {problem}")
                continue
            slots[ch] = got
        if any(slots):
            out.channels[name] = tuple(slots)
    out.media = list(media.values())
    return out


def _pass_name(c: _Checker, rp: dict, where: str) -> str:
    ptype = c.get(rp, "type", where, str)
    if ptype not in _PASS_TYPES:
        raise c.fail(f"{where}.type", f"unknown pass type {ptype[:40]!r} (known: "
                     f"{', '.join(_PASS_TYPES)})")
    raw_name = c.get(rp, "name", where, str, required=False, default="")
    fixed = {"image": "Image", "common": "Common", "sound": "Sound", "cubemap": CUBE_A}
    if ptype in fixed:
        return fixed[ptype]
    # a buffer: its output id says which one it is; else its name ("Buffer A", "Buf A")
    outputs = c.get(rp, "outputs", where, list, required=False, default=[])
    for k, o in enumerate(outputs):
        ow = f"{where}.outputs[{k}]"
        if not isinstance(o, dict):
            raise c.fail(ow, f"must be an object, not {_jtype(o)}")
        oid = c.get(o, "id", ow, (int, str))
        b = _buffer_of_id(oid)
        if b is None:
            raise c.fail(f"{ow}.id", f"{oid!r} is not a buffer's output id (257-260 or "
                         f"{', '.join(BUFFER_ASSET_IDS)})")
        return b
    m = re.fullmatch(r"(?:buffer|buf)\s*([a-d])", raw_name.strip(), re.IGNORECASE)
    if not m:
        raise c.fail(f"{where}.name", f"{raw_name[:40]!r} is not a buffer name (Buffer A-D) "
                     "and the pass has no output id")
    return BUFFERS["abcd".index(m.group(1).lower())]


def _buffer_of_id(oid: Any) -> str | None:
    if isinstance(oid, bool) or not isinstance(oid, (int, str)):
        return None
    if isinstance(oid, str) and oid.isdigit():
        oid = int(oid)
    if isinstance(oid, int):
        return BUFFER_NUMERIC_IDS.get(oid)
    return BUFFER_ASSET_IDS.get(oid)


def _sampler(c: _Checker, inp: dict, iw: str, notes: list[str]) -> Sampler:
    s = c.get(inp, "sampler", iw, dict, required=False, default={})
    sw = f"{iw}.sampler"
    d = Sampler()

    def choice(key: str, allowed: tuple[str, ...], default: str) -> str:
        v = c.get(s, key, sw, str, required=False, default=default)
        if v not in allowed:
            raise c.fail(f"{sw}.{key}", f"must be one of {', '.join(allowed)}, not {v[:40]!r}")
        return v

    def flag(key: str, default: bool) -> bool:
        v = c.get(s, key, sw, (str, bool), required=False, default=default)
        if isinstance(v, bool):
            return v
        if v not in ("true", "false"):
            raise c.fail(f"{sw}.{key}", f"must be \"true\" or \"false\", not {v[:40]!r}")
        return v == "true"

    internal = c.get(s, "internal", sw, str, required=False, default="byte")
    if internal != "byte":
        notes.append(f"{sw}.internal: {internal[:40]!r} is not kept (exported as \"byte\")")
    return Sampler(filter=choice("filter", ("nearest", "linear", "mipmap"), d.filter),
                   wrap=choice("wrap", ("clamp", "repeat"), d.wrap),
                   vflip=flag("vflip", d.vflip), srgb=flag("srgb", d.srgb))


def _src(c: _Checker, inp: dict, iw: str) -> tuple[str, str]:
    """The input's media path (``src``, or ``filepath`` in the player's own exports)."""
    key = "src" if "src" in inp else "filepath"
    v = c.get(inp, key, iw, str, required=False, default="")
    for prefix in _SITE_PREFIXES:
        if v.startswith(prefix + "/"):
            v = v[len(prefix):]
    # the player writes Cube A as "/media/a//media/previz/cubemap00.png"
    v = re.sub(r"^/media/a//media/", "/media/", v)
    return v, f"{iw}.{key}"


def _media_name(c: _Checker, src: str, path: str) -> str:
    if not src.startswith("/media/a/"):
        raise c.fail(path, f"{src[:80]!r} is not a site media path like /media/a/<file>")
    name = src[len("/media/a/"):]
    if not _MEDIA_NAME_RE.fullmatch(name) or ".." in name:
        raise c.fail(path, f"{src[:80]!r}: the file name must be plain ASCII letters, digits, "
                     "'.', '_' or '-' with an extension, inside /media/a/")
    return name


def _input(c: _Checker, inp: dict, iw: str, media: dict[str, MediaRef],
           notes: list[str]) -> ChannelInput:
    key = "ctype" if "ctype" in inp else "type"
    ctype = c.get(inp, key, iw, str)
    if ctype not in _CTYPES:
        raise c.fail(f"{iw}.{key}", f"unknown input type {ctype[:40]!r} (known: "
                     f"{', '.join(_CTYPES)})")
    sampler = _sampler(c, inp, iw, notes)
    src, src_path = _src(c, inp, iw)
    iid = inp.get("id")
    if ctype == "buffer":
        b = _buffer_of_id(iid)
        m = _BUFFER_SRC_RE.fullmatch(src)
        if b is None and m:
            b = BUFFERS[int(m.group(1))]
        if b is None:
            raise c.fail(iw, "a buffer input whose id (257-260, 4dXGR8 ...) or src "
                         "(/media/previz/buffer00.png ...) names no buffer")
        return ChannelInput(InputKind.BUFFER, b, sampler)
    if ctype == "keyboard":
        return ChannelInput(InputKind.KEYBOARD, "", sampler)
    if ctype in OFFLINE_MEDIA:
        if ctype in ("music", "musicstream", "soundcloud", "video") and src:
            notes.append(f"{src_path}: {ctype} {src[:80]!r} cannot play offline; bound as "
                         f"media = \"{ctype}\"")
        return ChannelInput(InputKind.UNAVAILABLE, ctype, sampler)
    if ctype == "cubemap" and (iid == CUBE_ASSET_ID or src == CUBE_SRC):
        return ChannelInput(InputKind.CUBEMAP, CUBE_A, sampler)
    name = _media_name(c, src, src_path)
    if ctype == "cubemap":
        stem, ext = os.path.splitext(name)
        names = (name,) + tuple(f"{stem}_{k}{ext}" for k in range(1, 6))
        kind = InputKind.CUBEMAP
        ref = MediaRef(iw, names, f"media/{stem}", kind)
    else:
        kind = InputKind.TEXTURE if ctype == "texture" else InputKind.VOLUME
        ref = MediaRef(iw, (name,), f"media/{name}", kind)
    prev = media.get(ref.dest)
    if prev is not None and (prev.names != ref.names or prev.kind != ref.kind):
        raise c.fail(iw, f"{src[:80]!r} clashes with the media of {prev.where}")
    media.setdefault(ref.dest, ref)
    return ChannelInput(kind, ref.dest, sampler)


# --- writing a folder -----------------------------------------------------------------------

def resolve_media(site: SiteShader, media_dir: Path | None, origin: str
                  ) -> list[tuple[Path, str]]:
    """(source file, destination relative to the shader folder) for every media file, each
    checked to be a regular file inside ``media_dir`` that decodes as what it claims to be;
    all missing files are named in one error."""
    copies: list[tuple[Path, str]] = []
    missing: list[str] = []
    for ref in site.media:
        stem = os.path.splitext(ref.names[0])[0]
        for name in ref.names:
            p = site_folder.find_media(media_dir, name, stem)
            if p is None:
                missing.append(f"{name} ({ref.where})")
            else:
                dest = f"{ref.dest}/{name}" if len(ref.names) > 1 else ref.dest
                copies.append((p, dest))
    if missing:
        where = f"in {media_dir}" if media_dir is not None else "(no --media DIR given)"
        raise InputError(f"{len(missing)} media file{'s' if len(missing) > 1 else ''} not "
                         f"found {where}: {', '.join(missing)}", path=origin)
    for ref in site.media:
        for p, dest in copies:
            if dest == ref.dest or dest.startswith(ref.dest + "/"):
                site_folder.check_media(p, ref.kind)
    return copies


def write_folder(site: SiteShader, dest: Path, copies: list[tuple[Path, str]],
                 force: bool = False, source: str | os.PathLike[str] | None = None) -> Path:
    """The shader folder of ``site`` at ``dest`` (see :func:`.folder.write_folder`)."""
    man = ShaderManifest(channels=dict(site.channels), meta=dict(site.meta), order=site.order)
    return site_folder.write_folder(site.code, man, dest, copies, force, source)


def import_json(json_path: str | os.PathLike[str], dest: str | os.PathLike[str], *,
                media_dir: str | os.PathLike[str] | None = None, force: bool = False,
                shader_id: str | None = None) -> ImportResult:
    """``shadertoy import``: the site's JSON at ``json_path`` as a shader folder ``dest``."""
    origin = "<stdin>" if str(json_path) == "-" else str(json_path)
    site_folder.check_dest(Path(dest), force, json_path)
    site = parse_shader(select_shader(read_json(json_path), origin, shader_id), origin)
    mdir = Path(media_dir) if media_dir is not None else None
    if mdir is not None and not mdir.is_dir():
        raise InputError("--media must be a directory", path=mdir)
    copies = resolve_media(site, mdir, origin)
    folder = write_folder(site, Path(dest), copies, force, json_path)
    return ImportResult(folder, tuple(format_message(n, origin, severity="note")
                                        for n in site.notes))


# --- a folder back to JSON ------------------------------------------------------------------

def _sampler_json(s: Sampler) -> dict[str, str]:
    return {"filter": s.filter, "wrap": s.wrap, "vflip": "true" if s.vflip else "false",
            "srgb": "true" if s.srgb else "false", "internal": "byte"}


def _input_json(ch: ChannelInput, channel: int) -> dict[str, Any]:
    if ch.kind is InputKind.BUFFER:
        i = BUFFERS.index(ch.source)
        iid: Any = 257 + i
        src, ctype = f"/media/previz/buffer0{i}.png", "buffer"
    elif ch.kind is InputKind.CUBEMAP and ch.source == CUBE_A:
        iid, src, ctype = CUBE_ASSET_ID, CUBE_SRC, "cubemap"
    elif ch.kind is InputKind.KEYBOARD:
        iid, src, ctype = KEYBOARD_ID, KEYBOARD_SRC, "keyboard"
    elif ch.kind is InputKind.UNAVAILABLE:
        iid, src, ctype = None, "", ch.source
    else:
        p = Path(ch.source)
        if ch.kind is InputKind.CUBEMAP and p.is_dir():
            # the first face in the loader's order (inputs.cubemap_faces): the site's
            # <hash>.jpg, whose siblings <hash>_1.jpg ... <hash>_5.jpg the site derives from it
            faces = sorted((f for f in p.iterdir() if f.is_file() and not f.name.startswith(".")),
                           key=lambda f: (len(f.stem), f.name))
            p = faces[0] if faces else p / p.name
        iid, src, ctype = None, f"/media/a/{p.name}", ch.kind.value
    return {"id": iid, "src": src, "ctype": ctype, "channel": channel,
            "sampler": _sampler_json(ch.sampler), "published": 1}


def _outputs_json(name: str) -> list[dict[str, Any]]:
    if name == "Image":
        return [{"id": IMAGE_OUTPUT_ID, "channel": 0}]
    if name in BUFFERS:
        return [{"id": 257 + BUFFERS.index(name), "channel": 0}]
    if name == CUBE_A:
        return [{"id": CUBE_ASSET_ID, "channel": 0}]
    return []


def shader_to_json(shader: Shader, fallback_name: str = "") -> dict[str, Any]:
    """A loaded shader folder in the API's shape: ``{"Shader": {"ver", "info", "renderpass"}}``."""
    meta = shader.manifest.meta if shader.manifest else {}
    info: dict[str, Any] = {
        "id": str(meta.get("id", "")),
        "name": str(meta.get("name", shader.title or fallback_name)),
        "username": str(meta.get("author", "")),
        "description": str(meta.get("description", "")),
        "tags": [str(t) for t in meta.get("tags", [])] if isinstance(meta.get("tags"), list)
        else [],
    }
    passes = []
    buffers = render_order(shader.buffer_order)[1:5]
    for name in EXPORT_ORDER[:2] + buffers + EXPORT_ORDER[6:]:
        p = shader.passes.get(name)
        if p is None:
            continue
        inputs = [_input_json(ch, i) for i, ch in enumerate(p.channels) if ch is not None]
        passes.append({"inputs": inputs, "outputs": _outputs_json(name), "code": p.code,
                       "name": name, "description": "", "type": PASS_FILES[name][0].value})
    return {"Shader": {"ver": "0.1", "info": info, "renderpass": passes}}


def export_json(folder: str | os.PathLike[str], output: str | os.PathLike[str] | None = None
                ) -> str:
    """The shader folder as the site's JSON text. ``output``: where it is to be written, refused
    when that is a file of the folder itself."""
    f = Path(folder)
    if not f.is_dir():
        raise InputError("not a shader folder", path=f)
    shader = load_folder(f)
    if output is not None:
        target = os.path.realpath(output)
        clash = next((p for p in input_files(shader) if os.path.realpath(p) == target), None)
        if clash is not None:
            raise UsageError(f"-o {output} would overwrite {clash}, a file of the folder being "
                             "exported; choose another output")
    data = shader_to_json(shader, Path(os.path.abspath(f)).name)
    return json.dumps(data, indent=2, ensure_ascii=False) + "\n"


def export_folder(folder: str | os.PathLike[str], output: str | os.PathLike[str]) -> Path:
    """``shadertoy export``: the shader folder as the site's JSON, written atomically."""
    from shadertoy_cli.media.output import atomic_path

    text = export_json(folder, output)
    with atomic_path(output) as tmp:
        Path(tmp).write_text(text, encoding="utf-8")
    return Path(output)
