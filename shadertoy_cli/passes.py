"""A shader's passes and their channel inputs, modelled as the site models them."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field


class PassKind(enum.Enum):
    IMAGE = "image"
    BUFFER = "buffer"
    COMMON = "common"
    SOUND = "sound"
    CUBEMAP = "cubemap"


#: The entry point each pass kind must define, and its exact signature as the site declares it.
ENTRY_POINTS: dict[PassKind, tuple[str, str]] = {
    PassKind.IMAGE: ("mainImage", "void mainImage(out vec4 fragColor, in vec2 fragCoord)"),
    PassKind.BUFFER: ("mainImage", "void mainImage(out vec4 fragColor, in vec2 fragCoord)"),
    PassKind.SOUND: ("mainSound", "vec2 mainSound(int samp, float time)"),
    PassKind.CUBEMAP: (
        "mainCubemap",
        "void mainCubemap(out vec4 fragColor, in vec2 fragCoord, in vec3 rayOri, in vec3 rayDir)",
    ),
}

#: The site's buffer passes, by the names its tabs show.
BUFFERS = ("Buffer A", "Buffer B", "Buffer C", "Buffer D")
#: The cubemap pass (the site has one).
CUBE_A = "Cube A"
#: The passes whose output a channel can read: the buffers and Cube A.
BUFFER_PASSES = (*BUFFERS, CUBE_A)

#: Pass names as the site shows them, and the file names a shader folder uses for them.
PASS_FILES: dict[str, tuple[PassKind, str]] = {
    "Common": (PassKind.COMMON, "common.glsl"),
    "Buffer A": (PassKind.BUFFER, "buffer_a.glsl"),
    "Buffer B": (PassKind.BUFFER, "buffer_b.glsl"),
    "Buffer C": (PassKind.BUFFER, "buffer_c.glsl"),
    "Buffer D": (PassKind.BUFFER, "buffer_d.glsl"),
    "Cube A": (PassKind.CUBEMAP, "cube_a.glsl"),
    "Image": (PassKind.IMAGE, "image.glsl"),
    "Sound": (PassKind.SOUND, "sound.glsl"),
}
#: The site's render order each frame when nothing says otherwise. The site draws Sound first
#: (once), then the buffers in the order its JSON lists them, then Cube A, then Image; a
#: shader folder gives the buffers' order in shadertoy.toml (``order``).
RENDER_ORDER = ("Sound", *BUFFERS, CUBE_A, "Image")


def render_order(buffer_order: tuple[str, ...] = ()) -> tuple[str, ...]:
    """RENDER_ORDER with the buffers in ``buffer_order`` first, in that order, then any other
    buffer in A-D order."""
    buffers = tuple(buffer_order) + tuple(b for b in BUFFERS if b not in buffer_order)
    return ("Sound",) + buffers + (CUBE_A, "Image")


#: The width and height of each face of Cube A: the site renders it at 1024x1024.
CUBE_SIZE = 1024
#: The Sound pass draws blocks of SOUND_BLOCK x SOUND_BLOCK texels, one stereo sample each.
SOUND_BLOCK = 512


class InputKind(enum.Enum):
    TEXTURE = "texture"
    CUBEMAP = "cubemap"
    VOLUME = "volume"
    BUFFER = "buffer"
    KEYBOARD = "keyboard"
    #: media that cannot exist offline (webcam, mic, music, video): reported, or replaced by a still
    UNAVAILABLE = "unavailable"


SAMPLER_TYPES = {
    InputKind.TEXTURE: "sampler2D",
    InputKind.BUFFER: "sampler2D",
    InputKind.KEYBOARD: "sampler2D",
    InputKind.UNAVAILABLE: "sampler2D",
    InputKind.CUBEMAP: "samplerCube",
    InputKind.VOLUME: "sampler3D",
}


@dataclass(frozen=True)
class Sampler:
    filter: str = "mipmap"  # nearest | linear | mipmap
    wrap: str = "repeat"  # clamp | repeat
    vflip: bool = True
    srgb: bool = False


@dataclass(frozen=True)
class ChannelInput:
    """What one iChannelN is bound to."""

    kind: InputKind
    #: a buffer's pass name ("Buffer A", "Cube A"), or a file path for textures/volumes/cubemaps
    source: str = ""
    sampler: Sampler = field(default_factory=Sampler)

    @property
    def sampler_type(self) -> str:
        return SAMPLER_TYPES[self.kind]


@dataclass(frozen=True)
class Pass:
    """One tab of a shader: its code, where the code came from, and four channel slots."""

    name: str  # "Image", "Buffer A", "Common", ...
    kind: PassKind
    code: str
    path: str = "<string>"
    channels: tuple[ChannelInput | None, ...] = (None, None, None, None)

    @property
    def sampler_types(self) -> tuple[str, ...]:
        return tuple(c.sampler_type if c else "sampler2D" for c in self.channels)


def sound_input_problem(ch: ChannelInput) -> str | None:
    """Why the site's Sound pass cannot read ``ch``, or None when it can.

    The site renders the Sound pass once, before any frame, binding only its texture inputs
    (effect.js ``iRenderSound``; a volume is bound but declared ``sampler2D`` there, so it reads
    black). Buffers, Cube A, the keyboard, cubemaps and media are never bound in it."""
    if ch.kind is InputKind.TEXTURE:
        return None
    what = {InputKind.BUFFER: f"{ch.source} (a buffer)", InputKind.KEYBOARD: "the keyboard",
            InputKind.CUBEMAP: "Cube A" if ch.source == "Cube A" else "a cubemap",
            InputKind.VOLUME: "a volume", InputKind.UNAVAILABLE: f"{ch.source} media"}[ch.kind]
    return (f"the Sound pass cannot read {what}: the site renders Sound once, before any "
            "frame, and binds only textures there (a volume is declared sampler2D and reads "
            "black); bind a texture or read it in another pass")
