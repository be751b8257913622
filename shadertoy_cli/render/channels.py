"""Channel inputs as GL objects, uploaded and detached as the site's player does (piLibs.js
CreateTextureFromImage / CreateTexture / DettachTextures): textures, cubemaps and volumes,
their sampler objects, and the unbinding after every pass.

Runs in the GL worker only (it needs a moderngl context).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from shadertoy_cli.media import textures as inputs_mod
from shadertoy_cli.passes import (BUFFER_PASSES, BUFFERS, CUBE_A, ChannelInput, InputKind, Pass,
                                  PassKind, Sampler, render_order)
from shadertoy_cli.shader import Shader



def texture_key(ch: ChannelInput) -> str:
    """Inputs with the same key share one GL texture. (``srgb`` is not in it: the site's
    player never reads that flag, see :func:`load_texture`.)"""
    return f"{ch.kind.value}:{ch.source}:{ch.sampler.vflip}"


def read_key(ch: ChannelInput) -> str:
    """Inputs with the same key are read from the same file(s) the same way."""
    return f"{ch.kind.value}:{ch.source}"


def media_inputs(shader: Shader, stand_in: str | None = None,
                 sound: bool = False) -> list[ChannelInput]:
    """The inputs read from files (textures, cubemaps, volumes, the ``--stand-in`` image in
    place of an offline input) of the passes drawn (``sound``: of the Sound pass), each once,
    in the order the passes load them."""
    passes = ([shader.passes["Sound"]] if "Sound" in shader.passes else []) if sound else [
        p for p in shader.in_render_order() if p.kind is not PassKind.SOUND]
    found: dict[str, ChannelInput] = {}
    for p in passes:
        for ch in p.channels:
            if ch is None or (ch.kind in (InputKind.BUFFER, InputKind.CUBEMAP)
                              and ch.source in BUFFER_PASSES):
                continue
            if ch.kind is InputKind.UNAVAILABLE and stand_in is not None:
                ch = ChannelInput(InputKind.TEXTURE, stand_in, ch.sampler)
            if ch.kind in (InputKind.TEXTURE, InputKind.CUBEMAP, InputKind.VOLUME):
                found.setdefault(read_key(ch), ch)
    return list(found.values())


def read_input(ch: ChannelInput) -> Any:
    """A file input decoded, as :func:`load_texture` uploads it: an (h, w, 4) image, six
    faces, or a volume (the slow part: reading and decoding, no GL)."""
    if ch.kind is InputKind.TEXTURE:
        return inputs_mod.read_rgba(ch.source)
    if ch.kind is InputKind.CUBEMAP:
        return inputs_mod.cubemap_faces(ch.source)
    if ch.kind is InputKind.VOLUME:
        return inputs_mod.read_volume(ch.source)
    raise ValueError(f"not a file input: {ch.kind}")


def load_texture(ctx: Any, ch: ChannelInput,
                 data: Any = None) -> tuple[Any, tuple[float, float, float]]:
    """A texture, cubemap or volume input as a GL texture uploaded as the site uploads it,
    and the iChannelResolution the site reports for it. ``data`` is the input as
    :func:`read_input` read it (None: read it now)."""
    if data is None and ch.kind in (InputKind.TEXTURE, InputKind.CUBEMAP, InputKind.VOLUME):
        data = read_input(ch)
    if ch.kind is InputKind.TEXTURE:
        a = data
        if ch.sampler.vflip:
            a = a[::-1]  # the site's default: row 0 of the file is the top (v = 1)
        h, w = a.shape[:2]
        # The site's upload (effect.js NewTexture -> piLibs CreateTextureFromImage) is RGBA8 as
        # the file holds it whatever the sampler's `srgb` says: Sampler2Renderer passes only
        # filter, wrap and vflip, and nothing in the player reads `srgb`. So no sRGB decoding.
        # Four stock textures go up as R8 (the red channel; green and blue read 0).
        comps = 1 if inputs_mod.single_channel_stock(ch.source) else 4
        a = np.ascontiguousarray(a[..., :comps])
        if a.dtype == np.uint8:
            tex = ctx.texture((w, h), comps, a.tobytes())
        else:
            tex = ctx.texture((w, h), comps, np.ascontiguousarray(a, np.float32).tobytes(),
                              dtype="f4")
        res = (float(w), float(h), 1.0)
    elif ch.kind is InputKind.CUBEMAP:
        faces = list(data)
        n = faces[0].shape[0]
        if ch.sampler.vflip:
            # the site's upload (piLibs CreateTextureFromImage) flips every face and passes
            # image 3 as +Y and image 2 as -Y: a flipped cube is turned upside down whole
            faces = [f[::-1] for f in faces]
            faces[2], faces[3] = faces[3], faces[2]
        if faces[0].dtype == np.uint8:
            tex = ctx.texture_cube((n, n), 4, b"".join(f.tobytes() for f in faces))
        else:
            tex = ctx.texture_cube((n, n), 4, b"".join(
                np.ascontiguousarray(f, np.float32).tobytes() for f in faces), dtype="f4")
        # the site leaves iChannelResolution and iChN.size at 0 for a stock cubemap (its
        # Paint_Image sets no resolution for one; only Cube A reports its face size)
        res = (0.0, 0.0, 0.0)
    elif ch.kind is InputKind.VOLUME:
        v = data
        d, h, w, c = v.shape
        tex = ctx.texture3d((w, h, d), c, v.tobytes(),
                            dtype="f1" if v.dtype == np.uint8 else "f4")
        res = (float(w), float(h), float(d))
    else:
        raise ValueError(f"not a file input: {ch.kind}")
    if ch.sampler.filter == "mipmap":
        tex.build_mipmaps()
    return tex, res


def load_order(shader: Shader) -> list[Pass]:
    """The passes in the order the site's ``Effect.Load`` creates their inputs: the order of
    the shader's JSON ``renderpass`` list as ``shadertoy export`` writes it (Image, Common, the
    buffers in their draw order, Cube A, Sound). An imported JSON's own order of the Image pass
    among the others, and of the inputs within a pass, is not kept: inputs go in channel order."""
    names = ("Image", "Common") + render_order(shader.buffer_order)[1:5] + (CUBE_A, "Sound")
    return [shader.passes[n] for n in names if n in shader.passes]


def reads_buffer(ch: ChannelInput | None) -> bool:
    """Whether ``ch`` reads a pass's output (Buffer A-D or Cube A) rather than a file."""
    return ch is not None and ch.kind in (InputKind.BUFFER, InputKind.CUBEMAP) \
        and ch.source in BUFFER_PASSES


def site_samplers(shader: Shader) -> dict[tuple[str, int], Sampler]:
    """The filter and wrap the site's player really samples each buffer and Cube A channel
    with, by (pass name, channel); file inputs keep their own (each has a texture of its own
    there). The site has no sampler objects: it sets a buffer's state on its two textures.

    - Wrap, once, as the inputs are loaded (effect.js NewTexture's buffer branch ends with
      ``this.SetSamplerWrap(slot, url.mSampler.wrap, buffers)``, which sets it on both
      ``buffers[inp.id].mTexture[0]`` and ``[1]``), so the last input naming a buffer in
      :func:`load_order` gives its wrap to every pass that reads it. Cube A's textures are made
      CLAMP (ResizeCubemapBuffer) and no input sets their wrap.
    - Filter, before each pass, on the texture the pass reads (Paint_Image / ProcessInputs:
      "hack. in webgl2.0 we have samplers, so we don't need this crap here",
      ``SetSamplerFilter(texID[i], filter, false)`` for i = 0..3), so two channels of one pass
      reading one buffer both get the last channel's filter."""
    wrap: dict[str, str] = {}
    for p in load_order(shader):
        for ch in p.channels:
            if ch is not None and reads_buffer(ch) and ch.source in BUFFERS:
                wrap[ch.source] = ch.sampler.wrap
    out: dict[tuple[str, int], Sampler] = {}
    for p in shader.passes.values():
        last_filter = {ch.source: ch.sampler.filter for ch in p.channels
                       if ch is not None and reads_buffer(ch)}
        for i, ch in enumerate(p.channels):
            if ch is None or not reads_buffer(ch):
                continue
            w = "clamp" if ch.source == CUBE_A else wrap.get(ch.source, ch.sampler.wrap)
            out[(p.name, i)] = replace(ch.sampler, filter=last_filter[ch.source], wrap=w)
    return out


def make_sampler(ctx: Any, s: Sampler, cube_or_3d: bool) -> Any:
    """A sampler object with an input's filter and wrap."""
    import moderngl as gl

    filt = {"nearest": (gl.NEAREST, gl.NEAREST), "linear": (gl.LINEAR, gl.LINEAR),
            "mipmap": (gl.LINEAR_MIPMAP_LINEAR, gl.LINEAR)}[s.filter]
    rep = s.wrap == "repeat"
    smp = ctx.sampler(filter=filt, repeat_x=rep, repeat_y=rep, repeat_z=rep)
    if cube_or_3d and s.wrap == "clamp":
        smp.repeat_z = False
    return smp


def unbound_texture(ctx: Any) -> Any:
    """GL's texture name 0 as a moderngl texture: binding it detaches a unit's 2D texture."""
    return ctx.external_texture(0, (1, 1), 4, 0, "f1")


def detach(unbound: Any) -> None:
    """Detach the 2D texture of units 0-3, as the site does after every pass (piLibs
    DettachTextures): a channel the next pass does not bind then reads (0, 0, 0, 1), never a
    texture an earlier pass bound there. (samplerCube and sampler3D channels are bound
    whenever they are declared, so their targets need no detaching.)"""
    for unit in range(4):
        unbound.use(location=unit)
