"""The one table of Shadertoy's uniforms.

Both the GLSL declarations of every pass header (``source.py``) and the values sent each
frame (``renderer.py``) are derived from ``UNIFORMS``, so the two cannot drift apart.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from shadertoy_cli.frame import FrameInputs
from shadertoy_cli.passes import PassKind


@dataclass(frozen=True)
class PassContext:
    """What a uniform's value depends on besides the frame: the pass target and its channels."""

    width: int
    height: int
    channel_resolutions: tuple[tuple[float, float, float], ...] = ((0.0, 0.0, 0.0),) * 4
    channel_times: tuple[float, ...] = (0.0,) * 4
    sample_offset: int = 0  # sound pass only


@dataclass(frozen=True)
class Uniform:
    name: str
    glsl_type: str
    array: int | None
    passes: frozenset[PassKind]
    value: Callable[[FrameInputs, PassContext], object]

    def declaration(self) -> str:
        suffix = f"[{self.array}]" if self.array else ""
        return f"uniform {self.glsl_type:<9} {self.name}{suffix};"


_IMG = frozenset({PassKind.IMAGE, PassKind.BUFFER, PassKind.CUBEMAP})
_SND = frozenset({PassKind.SOUND})
_ALL = _IMG | _SND
_ALLC = _ALL | {PassKind.COMMON}


def _sound_time_offset(f: FrameInputs, c: PassContext) -> float:
    return c.sample_offset / f.sample_rate


#: In the order the site declares them (SHADERTOY.md section 1); the sound-only ones last.
UNIFORMS: tuple[Uniform, ...] = (
    Uniform("iResolution", "vec3", None, _IMG, lambda f, c: (float(c.width), float(c.height), 1.0)),
    Uniform("iTime", "float", None, _IMG, lambda f, c: float(f.time)),
    Uniform("iChannelTime", "float", 4, _ALL, lambda f, c: tuple(c.channel_times)),
    Uniform("iMouse", "vec4", None, _IMG, lambda f, c: tuple(map(float, f.mouse))),
    Uniform("iDate", "vec4", None, _ALLC, lambda f, c: f.date_value),
    Uniform("iSampleRate", "float", None, _ALLC, lambda f, c: float(f.sample_rate)),
    Uniform("iChannelResolution", "vec3", 4, _ALL, lambda f, c: tuple(c.channel_resolutions)),
    Uniform("iFrame", "int", None, _IMG, lambda f, c: int(f.frame)),
    Uniform("iTimeDelta", "float", None, _IMG, lambda f, c: float(f.time_delta)),
    Uniform("iFrameRate", "float", None, _IMG, lambda f, c: float(f.fps)),
    Uniform("iTimeOffset", "float", None, _SND, _sound_time_offset),
    Uniform("iSampleOffset", "int", None, _SND, lambda f, c: int(c.sample_offset)),
)

_SOUND_ORDER = ("iChannelTime", "iTimeOffset", "iSampleOffset", "iDate", "iSampleRate",
                "iChannelResolution")
_COMMON_ORDER = ("iDate", "iSampleRate")

BY_NAME = {u.name: u for u in UNIFORMS}


def uniforms_for(kind: PassKind) -> tuple[Uniform, ...]:
    """The uniforms a pass of ``kind`` declares, in the site's order."""
    if kind is PassKind.SOUND:
        return tuple(BY_NAME[n] for n in _SOUND_ORDER)
    if kind is PassKind.COMMON:
        return tuple(BY_NAME[n] for n in _COMMON_ORDER)
    return tuple(u for u in UNIFORMS if kind in u.passes)


def values_for(kind: PassKind, inputs: FrameInputs, ctx: PassContext) -> dict[str, object]:
    """The value of every uniform of ``kind`` for this frame."""
    return {u.name: u.value(inputs, ctx) for u in uniforms_for(kind)}
