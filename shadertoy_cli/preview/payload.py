"""What the preview page is told about the shader: the renderer's own semantics, as JSON.

The page never assembles GLSL nor knows the site's wrapper: each pass comes with the fragment
source :func:`shadertoy_cli.source.assemble` makes (what the renderer and lint compile), its
channel bindings and sampler settings (as the renderer binds them), and for each uniform the
pass declares (from the one uniform table), which live value feeds it. Texture data is decoded
here by the renderer's own readers and handed over ready to upload (rows in GL order), so the
page only uploads, binds, draws and feeds uniforms.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from shadertoy_cli.errors import Diagnostic, InputError, ShadertoyError
from shadertoy_cli.frame import DEFAULT_DATE, DEFAULT_FPS, SAMPLE_RATE, date_uniform
from shadertoy_cli.manifest import BUFFER_PASSES
from shadertoy_cli.passes import ChannelInput, InputKind, Pass, PassKind
from shadertoy_cli.preview.files import Target
from shadertoy_cli.shader import Shader
from shadertoy_cli.source import Assembled, assemble
from shadertoy_cli.uniforms import BY_NAME, uniforms_for

#: Which live value feeds each uniform of the table (the page computes these per frame, with
#: the site's rules: SHADERTOY.md section 2). Every uniform of the table must have one.
FEEDS: dict[str, str] = {
    "iResolution": "resolution",          # (w, h, 1) of the pass's target
    "iTime": "time",                      # seconds since start (paused, scrubbed or running)
    "iChannelTime": "channel_time",       # 0 for every input (stills and buffers)
    "iMouse": "mouse",                    # the site's signs (the page tracks press/release)
    "iDate": "date",                      # date_base advanced by iTime, as render does
    "iSampleRate": "sample_rate",
    "iChannelResolution": "channel_resolution",
    "iFrame": "frame",
    "iTimeDelta": "time_delta",
    "iFrameRate": "frame_rate",
    "iTimeOffset": "time_offset",         # Sound only: the block's first sample / rate
    "iSampleOffset": "sample_offset",     # Sound only: block index * 512 * 512
}
if set(FEEDS) != set(BY_NAME):  # pragma: no cover - a new uniform must say how it is fed
    raise RuntimeError(f"preview: uniforms without a feed: {set(BY_NAME) ^ set(FEEDS)}")

#: Side of a Sound block (SoundRenderer's): 512 x 512 stereo samples, 16 bits per channel.
SOUND_BLOCK = 512
#: Seconds of sound the page makes when sound is switched on (the site's WAV export's length).
SOUND_SECONDS = 60.0
#: Size of a Cube A face, as the site and the renderer draw it (the page's ``?cube=N`` may
#: lower it where a software WebGL2 is slow).
CUBE_SIZE = 1024


@dataclass
class Asset:
    """Texel data ready for texImage2D/3D: rows in upload order, as the renderer uploads them."""

    data: bytes
    meta: dict[str, Any]


@dataclass
class Built:
    """A payload, the assets it names, and each drawn pass's assembly (to map browser logs)."""

    payload: dict[str, Any]
    assets: dict[str, Asset] = field(default_factory=dict)
    assembled: dict[str, Assembled] = field(default_factory=dict)


def diagnostic_json(d: Diagnostic, target: Target) -> dict[str, Any]:
    path = target.relative(d.path) if d.path and not d.path.startswith("<") else d.path
    shown = Diagnostic(path, d.line, d.column, d.severity, d.message, d.code, d.source_line)
    return {"path": path, "line": d.line, "column": d.column, "severity": d.severity,
            "message": d.message, "code": d.code, "source_line": d.source_line,
            "text": shown.format(with_source=False)}


def _sampler(ch: ChannelInput) -> dict[str, Any]:
    s = ch.sampler
    if ch.kind is InputKind.KEYBOARD:  # the renderer reads the keyboard nearest, clamped
        return {"filter": "nearest", "wrap": "clamp", "vflip": False, "srgb": False}
    return {"filter": s.filter, "wrap": s.wrap, "vflip": s.vflip, "srgb": s.srgb}


def _asset(ch: ChannelInput, assets: dict[str, Asset]) -> str:
    """Decode a texture, cubemap or volume exactly as the renderer does (``Renderer._load_texture``):
    vflip flips the rows of a texture and of every cubemap face."""
    from shadertoy_cli.media import textures

    key = f"{ch.kind.value}:{ch.source}:{ch.sampler.vflip}"
    aid = hashlib.sha1(key.encode()).hexdigest()[:16]
    if aid in assets:
        return aid
    if ch.kind is InputKind.TEXTURE:
        a = textures.read_rgba(ch.source)
        if ch.sampler.vflip:
            a = a[::-1]
        arrays, (h, w), depth, comps = [a], a.shape[:2], 1, 4
    elif ch.kind is InputKind.CUBEMAP:
        arrays = textures.cubemap_faces(ch.source)
        if ch.sampler.vflip:
            arrays = [f[::-1] for f in arrays]
        (h, w), depth, comps = arrays[0].shape[:2], 6, 4
    else:
        v = textures.read_volume(ch.source)
        arrays, (depth, h, w, comps) = [v], v.shape
    fmt = "u8" if arrays[0].dtype == np.uint8 else "f32"
    dtype = np.uint8 if fmt == "u8" else np.float32
    data = b"".join(np.ascontiguousarray(x, dtype).tobytes() for x in arrays)
    assets[aid] = Asset(data, {"width": int(w), "height": int(h), "depth": int(depth),
                               "components": int(comps), "format": fmt})
    return aid


def _channel(pass_: Pass, i: int, ch: ChannelInput | None, names: set[str],
             assets: dict[str, Asset], notes: list[str]) -> dict[str, Any] | None:
    if ch is None:
        return None
    out: dict[str, Any] = {"sampler": _sampler(ch), "sampler_type": ch.sampler_type}
    if ch.kind in (InputKind.BUFFER, InputKind.CUBEMAP) and ch.source in BUFFER_PASSES:
        if ch.source not in names:
            raise InputError(f"iChannel{i} reads {ch.source}, but the shader has no such pass",
                             path=pass_.path)
        out.update(kind="pass", source=ch.source,
                   target="cube" if ch.source == "Cube A" else "2d")
    elif ch.kind is InputKind.KEYBOARD:
        out.update(kind="keyboard", target="2d")
    elif ch.kind is InputKind.UNAVAILABLE:
        notes.append(f"{pass_.name} iChannel{i}: a {ch.source} input cannot exist offline; "
                     "the page leaves it unbound, as render does without --stand-in")
        out.update(kind="none", target="2d")
    else:
        meta_id = _asset(ch, assets)
        out.update(kind="asset", asset=meta_id, **assets[meta_id].meta,
                   target={InputKind.TEXTURE: "2d", InputKind.CUBEMAP: "cube"}.get(ch.kind, "3d"))
    return out


def _wrapper_uniforms(kind: PassKind) -> dict[str, Any]:
    """The uniforms of the site's header outside the table, as the renderer sets them
    (``Renderer._bind_channels``, ``_draw_cube``): each sampler on its unit, the Image pass's
    ``iChN`` structs, and Cube A's viewport and the ray corners of each face."""
    out: dict[str, Any] = {"samplers": [[f"iChannel{i}", i] for i in range(4)],
                           "channel_uniforms": []}
    if kind is PassKind.IMAGE:
        out["samplers"] += [[f"iCh{i}.sampler", i] for i in range(4)]
        out["channel_uniforms"] = [[f"iCh{i}.{f}", f, i] for i in range(4)
                                   for f in ("size", "loaded")]
    if kind is PassKind.CUBEMAP:
        from shadertoy_cli.render.gl import _FACES  # the renderer's face table, not a copy

        faces = []
        for major, s_ax, t_ax in _FACES:
            m, s, t = (np.array(v, np.float64) for v in (major, s_ax, t_ax))
            corners = [m - s - t, m + s - t, m + s + t, m - s + t, np.zeros(3)]
            faces.append([float(x) for c in corners for x in c])
        out["cube"] = {"viewport": "unViewport", "corners": "unCorners", "faces": faces}
    return out


def build(shader: Shader, target: Target) -> Built:
    """The page's description of ``shader``: passes in the site's draw order. Raises a
    :class:`ShadertoyError` when the shader cannot be drawn (a binding to a missing pass, an
    unreadable texture)."""
    built = Built({})
    notes: list[str] = []
    names = set(shader.passes)
    passes = []
    for p in shader.in_render_order():
        # the Sound pass is drawn into 512x512 blocks of samples when sound is switched on,
        # not every frame
        entry: dict[str, Any] = {"name": p.name, "kind": p.kind.value,
                                 "file": target.relative(p.path), "drawn": p.kind is not PassKind.SOUND}
        if p.kind is PassKind.SOUND:
            entry["block"] = SOUND_BLOCK
        # the site compiles the user's code unchanged; the browser zero-initialises by itself
        asm = assemble(p, shader.common, zero_init=False)
        built.assembled[p.name] = asm
        entry["source"] = asm.source
        entry["uniforms"] = [{"name": u.name, "type": u.glsl_type, "array": u.array or 0,
                              "feed": FEEDS[u.name]} for u in uniforms_for(p.kind)]
        entry["channels"] = [_channel(p, i, ch, names, built.assets, notes)
                             for i, ch in enumerate(p.channels)]
        entry.update(_wrapper_uniforms(p.kind))
        passes.append(entry)
    built.payload = {
        "ok": True,
        "title": shader.title or target.name,
        "passes": passes,
        "date_base": list(date_uniform(DEFAULT_DATE)),
        "date_iso": DEFAULT_DATE.isoformat(),
        "sample_rate": SAMPLE_RATE,
        "fps": DEFAULT_FPS,
        "cube_size": CUBE_SIZE,
        "sound_seconds": SOUND_SECONDS,
        "notes": notes,
        # a [script] of mouse/key events: replayed when the page jumps to a frame, as CI does
        "script": bool(shader.manifest and (shader.manifest.mouse or shader.manifest.keys)),
    }
    return built


def failed(err: ShadertoyError, target: Target) -> Built:
    """The payload of a shader that cannot be loaded: its error, to show over the last frame."""
    d = Diagnostic.from_error(err, target.spec)
    return Built({"ok": False, "title": target.name, "passes": [], "notes": [],
                  "diagnostics": [diagnostic_json(d, target)]})


def golden_cases(target: Target) -> list[dict[str, Any]]:
    """The golden cases of this shader (its chapter.toml [golden], or a golden.toml beside it or
    in the folder above naming it): per frame, its label, inputs and reference file."""
    from shadertoy_cli.golden import manifest as gm

    candidates = [target.folder / gm.CHAPTER_TOML, target.folder / gm.MANIFEST_NAME,
                  target.folder.parent / gm.MANIFEST_NAME]
    me = (target.file or target.folder).resolve()
    out: list[dict[str, Any]] = []
    seen: set[Path] = set()
    for c in candidates:
        if not c.is_file() or c in seen:
            continue
        seen.add(c)
        try:
            m = gm.load_chapter(c.parent) if c.name == gm.CHAPTER_TOML else gm.load_golden_manifest(c)
        except ShadertoyError:
            continue
        for case in m.cases:
            if Path(case.shader).resolve() != me:
                continue
            for f in case.frames:
                inputs = f.inputs(case.mouse)
                ref = case.reference(f)
                out.append({"case": case.name, "label": f.label, "time": inputs.time,
                            "frame": inputs.frame, "fps": inputs.fps,
                            "mouse": list(inputs.mouse), "size": list(case.size),
                            "reference": str(ref), "exists": ref.is_file()})
    return out
