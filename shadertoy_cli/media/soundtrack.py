"""A video's soundtrack: the Sound pass's samples, or an audio file, cut to the video's length.

A track is int16 stereo samples at its own rate. The Sound pass gives exactly the samples
``-o x.wav`` writes (:mod:`shadertoy_cli.media.wav` decodes its blocks), from the sample that
plays at the video's first frame: the site starts the sound with iTime, so a video from
``--start T`` (or ``--frames A:B``, or a ``--shard``, from the iTime of its first frame) hears
the sound from T on. An audio file is read the same way, from T on, as a
``music`` channel would have played it; either is cut, or padded with silence, to the video's
length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Iterable

import numpy as np

from shadertoy_cli.errors import InputError
from shadertoy_cli.media import wav


@dataclass(frozen=True)
class Soundtrack:
    """A stereo track to mux: int16 samples (n, 2) at ``rate`` samples per second."""

    samples: np.ndarray
    rate: int

    @property
    def duration(self) -> float:
        return len(self.samples) / self.rate


def sound_pass_track(render_blocks: Callable[[int], Iterable[np.ndarray]], start: int,
                     count: int, rate: int = wav.SAMPLE_RATE) -> Soundtrack:
    """Samples ``start`` to ``start + count`` of the Sound pass. ``render_blocks(n)`` gives its
    first n 512x512 blocks (``render.api.render_sound_blocks``)."""
    nblocks = max(1, math.ceil((start + count) / wav.BLOCK_SAMPLES))
    pcm = np.concatenate([wav.decode_block(b) for b in render_blocks(nblocks)])
    return Soundtrack(np.ascontiguousarray(pcm[start:start + count]), rate)


def file_track(path: str, start: float, duration: float) -> Soundtrack:
    """The first audio stream of ``path`` (any format FFmpeg reads) as 16-bit stereo at its own
    rate, from ``start`` seconds for ``duration`` seconds (silence where the file ends first)."""
    import av

    try:
        container = av.open(str(path))
    except (OSError, av.FFmpegError) as e:
        raise InputError(f"cannot read audio: {getattr(e, 'strerror', None) or e}",
                         path=str(path)) from None
    with container:
        if not container.streams.audio:
            raise InputError("has no audio stream", path=str(path))
        stream = container.streams.audio[0]
        rate = stream.codec_context.sample_rate or wav.SAMPLE_RATE
        first = round(start * rate)
        count = round(duration * rate)
        resampler = av.AudioResampler(format="s16", layout="stereo", rate=rate)
        chunks: list[np.ndarray] = []
        have = 0
        try:
            for frame in container.decode(stream):
                for out in resampler.resample(frame):
                    chunks.append(out.to_ndarray().reshape(-1, 2))
                    have += len(chunks[-1])
                if have >= first + count:
                    break
        except av.FFmpegError as e:
            raise InputError(f"cannot decode audio: {e}", path=str(path)) from None
    pcm = np.concatenate(chunks) if chunks else np.zeros((0, 2), np.int16)
    pcm = pcm[first:first + count]
    if len(pcm) < count:
        pcm = np.concatenate([pcm, np.zeros((count - len(pcm), 2), np.int16)])
    return Soundtrack(np.ascontiguousarray(pcm, np.int16), rate)
