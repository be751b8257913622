"""A whole shader as the site's player would run it, in WebGL2 (``player.js`` in page.html).

The job is built from what the site itself would be given: the shader's JSON as
``shadertoy export`` writes it (pass order, input types, sampler strings), the media files the
inputs name, the site's source of every pass (``assemble(..., zero_init=False)``: the site's
prefix and header, no rewrite of ours), and the frames' inputs. Nothing in it comes from our
renderer: the player decides draw order, channel binding, resolutions, texture upload, mipmaps
and the sound packing by itself, from the site's code.

    with WebGL() as wg:
        res = play(wg, shader, (320, 180), frames, sound_blocks=1)
        res.frames[10]   # (h, w, 4) uint8, row 0 at the top
        res.samples      # (n, 2) int16: the WAV export's samples
"""

from __future__ import annotations

import base64
import io
import json
import mimetypes
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from shadertoy_cli.frame import FrameInputs
from shadertoy_cli.media.textures import single_channel_stock
from shadertoy_cli.passes import InputKind, PassKind
from shadertoy_cli.shader import Shader
from shadertoy_cli.site.json_io import shader_to_json
from shadertoy_cli.source import assemble

_BUFFER_INDEX = {"Buffer A": 0, "Buffer B": 1, "Buffer C": 2, "Buffer D": 3}
_TYPE_OF = {"image": "image", "buffer": "buffer", "common": "common", "sound": "sound",
            "cubemap": "cubemap"}


class PlayerError(RuntimeError):
    pass


@dataclass
class PlayResult:
    frames: dict[int, np.ndarray] = field(default_factory=dict)
    samples: np.ndarray | None = None
    errors: list[dict] = field(default_factory=list)
    ms: float = 0.0


def _data_url(path: Path) -> str:
    mime = mimetypes.guess_type(path.name)[0]
    if mime not in ("image/png", "image/jpeg", "image/gif", "image/webp", "image/bmp"):
        raise PlayerError(f"{path}: a browser cannot decode {path.suffix} images "
                          "(the site's media are PNG and JPEG)")
    return f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode()


def _png_url(rgba: np.ndarray) -> str:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(rgba, np.uint8)).save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def _cube_faces(source: str) -> list[str]:
    """Six data URLs in the site's image order: <hash>.jpg, <hash>_1.jpg ... (a folder), or
    the faces cut from our cross-image format."""
    p = Path(source)
    if p.is_dir():
        from shadertoy_cli.media.textures import IMAGE_SUFFIXES

        files = sorted((f for f in p.iterdir() if f.suffix.lower() in IMAGE_SUFFIXES),
                       key=lambda f: (len(f.stem), f.name))
        return [_data_url(f) for f in files]
    from shadertoy_cli.media.textures import cubemap_faces

    return [_png_url(f) for f in cubemap_faces(p)]


def build_job(shader: Shader, size: tuple[int, int], frames: Sequence[FrameInputs],
              capture: Sequence[bool], *, sound_blocks: int = 0, cube_size: int = 1024
              ) -> dict[str, Any]:
    """The player's job for ``shader``: its exported JSON's passes in order, with sources and
    media attached."""
    site = shader_to_json(shader)["Shader"]
    assets: dict[str, dict] = {}
    passes = []
    keyboard = False
    for rp in site["renderpass"]:
        name = rp["name"]
        p = shader.passes[name]
        if p.kind is PassKind.COMMON:
            continue
        spec: dict[str, Any] = {"name": name, "type": _TYPE_OF[rp["type"]],
                                "fs": assemble(p, shader.common, zero_init=False).source,
                                "inputs": []}
        if p.kind is PassKind.BUFFER:
            spec["output"] = _BUFFER_INDEX[name]
        for inp in rp["inputs"]:
            ch = p.channels[inp["channel"]]
            assert ch is not None
            s = inp["sampler"]
            item: dict[str, Any] = {"channel": inp["channel"], "type": inp["ctype"],
                                    "sampler": {"filter": s["filter"], "wrap": s["wrap"],
                                                "vflip": s["vflip"] == "true"}}
            if ch.kind is InputKind.BUFFER:
                item["buffer"] = _BUFFER_INDEX[ch.source]
            elif ch.kind is InputKind.CUBEMAP and ch.source == "Cube A":
                item["asset"] = "Cube A"
            elif ch.kind is InputKind.KEYBOARD:
                keyboard = True
            elif ch.kind is InputKind.UNAVAILABLE:
                raise PlayerError(f"{p.path}: iChannel{inp['channel']} is {ch.source}: "
                                  "no offline media in the player")
            else:
                key = f"{ch.kind.value}:{ch.source}"
                if key not in assets:
                    if ch.kind is InputKind.TEXTURE:
                        # the site decides R8 by the input's asset id; an imported stock
                        # texture keeps the site's media name, which stands for that id
                        assets[key] = {"kind": "image", "url": _data_url(Path(ch.source)),
                                       "channels": 1 if single_channel_stock(ch.source) else 4}
                    elif ch.kind is InputKind.CUBEMAP:
                        assets[key] = {"kind": "cubemap", "faces": _cube_faces(ch.source)}
                    else:
                        assets[key] = {"kind": "volume", "data": base64.b64encode(
                            Path(ch.source).read_bytes()).decode()}
                item["asset"] = key
            spec["inputs"].append(item)
        passes.append(spec)
    job_frames = []
    for f, cap in zip(frames, capture):
        fr: dict[str, Any] = {"frame": f.frame, "time": f.time, "dtime": f.time_delta,
                              "fps": f.fps, "mouse": list(map(float, f.mouse)),
                              "date": list(f.date_value), "capture": bool(cap)}
        if keyboard:
            fr["keyboard"] = base64.b64encode(bytes(f.keyboard)).decode()
        job_frames.append(fr)
    sound = None
    if sound_blocks and "Sound" in shader.passes:
        first = frames[0] if frames else FrameInputs()
        sound = {"blocks": sound_blocks, "date": list(first.date_value)}
    return {"width": size[0], "height": size[1], "cubeSize": cube_size, "passes": passes,
            "assets": assets, "frames": job_frames, "sound": sound}


def play(wg: Any, shader: Shader, size: tuple[int, int], frames: Sequence[FrameInputs],
         capture: Sequence[bool] | None = None, *, sound_blocks: int = 0,
         cube_size: int = 1024, timeout: float = 900.0) -> PlayResult:
    """Run the job in the page; frames captured as (h, w, 4) uint8 arrays, row 0 at the top."""
    capture = [True] * len(frames) if capture is None else list(capture)
    job = build_job(shader, size, frames, capture, sound_blocks=sound_blocks,
                    cube_size=cube_size)
    r = wg.evaluate(f"stPlay({json.dumps(job)})", timeout)
    out = PlayResult(errors=r.get("errors") or [], ms=float(r.get("ms") or 0.0))
    if out.errors:
        return out
    if r.get("gl_error"):
        raise PlayerError(f"WebGL error {r['gl_error']:#x}")
    w, h = size
    for fr in r["frames"]:
        a = np.frombuffer(base64.b64decode(fr["pixels"]), np.uint8).reshape(h, w, 4)
        out.frames[fr["frame"]] = a[::-1].copy()
    snd = r.get("sound")
    if snd:
        if "error" in snd:
            out.errors.append({"pass": "Sound", "log": snd["error"]})
        else:
            out.samples = np.frombuffer(base64.b64decode(snd["words"]), "<i2").reshape(-1, 2)
    return out
