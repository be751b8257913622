"""The Sound pass's output as audio: decoding the site's 16-bit packing, writing WAV.

The GL side (``renderer.SoundRenderer``) draws ``mainSound`` into 512x512 RGBA8 blocks; texel k
of a block holds sample k as (L.lo, L.hi, R.lo, R.hi) with ``q = floor((0.5 + 0.5*v) * 65536)``.
"""

from __future__ import annotations

import math
import wave
from typing import Iterable

import numpy as np

from shadertoy_cli.frame import SAMPLE_RATE
from shadertoy_cli.media.output import atomic_path
from shadertoy_cli.passes import SOUND_BLOCK

#: samples in one block the Sound pass draws (one per texel)
BLOCK_SAMPLES = SOUND_BLOCK * SOUND_BLOCK
#: the length of the site's WAV export, in seconds
DEFAULT_DURATION = 60.0


def blocks_for(duration: float, rate: int = SAMPLE_RATE) -> tuple[int, int]:
    """(number of blocks to render, number of samples to keep) for ``duration`` seconds."""
    samples = int(round(duration * rate))
    return max(1, math.ceil(samples / BLOCK_SAMPLES)), samples


def decode_block(block: np.ndarray) -> np.ndarray:
    """(n, 4) uint8 texels -> (n, 2) int16 stereo samples, as the site's WAV export writes
    them (effect.js ``saveScreenshot``): ``(lo + 256*hi) - 32767`` stored into an Int16Array,
    which wraps 32768 to -32768.

    So v = -1 gives -32767 and v = 0 gives +1 (q = 32768). v = +1 gives q = 65536, one past 16
    bits: the high byte saturates at 255 in the RGBA8 block and the low byte is 0, so it
    writes 32513. A v just below 1 (q = 65535) writes -32768, the wrapped 32768."""
    b = block.astype(np.int32)
    left = b[:, 0] + 256 * b[:, 1]
    right = b[:, 2] + 256 * b[:, 3]
    words = np.stack([left, right], axis=1) - 32767
    return ((words + 32768) % 65536 - 32768).astype(np.int16)


def write_wav(path: str, blocks: Iterable[np.ndarray], samples: int,
              rate: int = SAMPLE_RATE) -> None:
    """16-bit stereo WAV of the first ``samples`` samples of the decoded blocks, atomically."""
    with atomic_path(path) as tmp:
        with wave.open(tmp, "wb") as w:
            w.setnchannels(2)
            w.setsampwidth(2)
            w.setframerate(rate)
            left = samples
            for block in blocks:
                pcm = decode_block(block)[:left]
                w.writeframes(pcm.astype("<i2").tobytes())
                left -= len(pcm)
                if left <= 0:
                    break
