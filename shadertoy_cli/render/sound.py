"""The Sound pass as samples: the blocks the GL worker draws, decoded as the site decodes them."""

from __future__ import annotations

import numpy as np

from shadertoy_cli.frame import FrameInputs
from shadertoy_cli.media.wav import DEFAULT_DURATION, SAMPLE_RATE, blocks_for, decode_block
from shadertoy_cli.render.api import DEFAULT_TIMEOUT, render_sound_blocks
from shadertoy_cli.shader import Shader


def render_sound(shader: Shader, duration: float = DEFAULT_DURATION, *,
                 inputs: FrameInputs = FrameInputs(),
                 timeout: float | None = DEFAULT_TIMEOUT) -> np.ndarray:
    """``duration`` seconds of the Sound pass at 44100 Hz: an (n, 2) int16 array of stereo
    samples, the values ``shadertoy render -o x.wav`` writes."""
    nblocks, samples = blocks_for(duration, SAMPLE_RATE)
    out = [decode_block(b) for b in render_sound_blocks(shader, nblocks, inputs, timeout=timeout)]
    return np.concatenate(out)[:samples]
