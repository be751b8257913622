"""Video files with PyAV (FFmpeg inside its wheels): MP4, WebM, MOV and MKV, with a soundtrack.

Nothing GL here: frames arrive as RGBA8 arrays with row 0 at the top, as for GIFs, and are
converted and encoded on the writer's own lower-priority thread while the next ones are drawn
(:class:`~shadertoy_cli.media.output.FrameWriter`). The file is written beside its destination
and renamed into place at the end, so Ctrl-C, a timeout or a failure leaves nothing behind and
never replaces an existing file.

Timing is exact: the frame rate is a fraction (29.97 is 2997/100, ``30000/1001`` is NTSC), frame
``i`` has the timestamp ``i / rate`` in a time base of ``1 / rate`` where the container allows it
(MP4, MOV) and the nearest millisecond where it counts in milliseconds (WebM, MKV).

The same render gives the same bytes: the muxers run bit-exact (no date, no random segment id,
no version string of the muxer; :data:`BITEXACT`), and the encoders are deterministic for a
given build of FFmpeg (their own version strings stay in the stream, as x264's settings do).
"""

from __future__ import annotations

import contextlib
import math
import os
import re
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np

from shadertoy_cli.errors import OutputError, UsageError
from shadertoy_cli.media.output import AtomicFile, FrameWriter, to_rgba8
from shadertoy_cli.media.soundtrack import Soundtrack


@dataclass(frozen=True)
class VideoCodec:
    """A video codec as ``--codec`` names it, with the FFmpeg encoder and settings we use."""

    name: str
    encoder: str
    pix_fmt: str
    #: the default constant-quality value (``--crf``); None where the codec has no such knob
    crf: float | None
    options: dict[str, str] = field(default_factory=dict)
    #: what to tell a user asking for --crf/--bitrate where ``crf`` is None
    quality_note: str = ""


CODECS: dict[str, VideoCodec] = {c.name: c for c in (
    # x264's medium preset looks 40 frames ahead; 10 leaves less to encode after the last draw
    # (docs/bench.md), for files the same size within a few percent
    VideoCodec("h264", "libx264", "yuv420p", 18, {"preset": "medium",
                                                   "x264-params": "rc-lookahead=10"}),
    VideoCodec("hevc", "libx265", "yuv420p", 20, {"preset": "medium",
                                                   "x265-params": "log-level=error"}),
    VideoCodec("vp9", "libvpx-vp9", "yuv420p", 24, {"deadline": "good", "cpu-used": "4",
                                                     "row-mt": "1"}),
    VideoCodec("av1", "libsvtav1", "yuv420p", 26, {"preset": "8"}),
    VideoCodec("prores", "prores_ks", "yuv444p10le", None, {"profile": "4444", "vendor": "apl0"},
               "ProRes sets its quality by profile (4444 here)"),
    VideoCodec("ffv1", "ffv1", "bgr0", None, {"level": "3", "g": "1", "slicecrc": "1"},
               "FFV1 is lossless"),
)}


@dataclass(frozen=True)
class Container:
    format: str  # FFmpeg's muxer
    codec: str  # the default video codec
    audio: str  # the audio encoder
    codecs: frozenset[str]  # the video codecs it can hold
    #: the muxer counts time in milliseconds (Matroska): timestamps are the nearest ms
    ms_timestamps: bool = False
    options: dict[str, str] = field(default_factory=dict)


#: Muxer settings for every container: ``+bitexact`` leaves out what varies from run to run
#: (Matroska/WebM's DateUTC, the wall clock, and its random SegmentUID; the muxer's version in
#: the ``encoder`` tag), so the same render gives the same bytes.
BITEXACT = {"fflags": "+bitexact"}

CONTAINERS: dict[str, Container] = {
    ".mp4": Container("mp4", "h264", "aac", frozenset({"h264", "hevc", "av1", "vp9"}),
                      options={"movflags": "+faststart"}),
    ".webm": Container("webm", "vp9", "libopus", frozenset({"vp9", "av1"}), ms_timestamps=True),
    ".mov": Container("mov", "prores", "pcm_s16le", frozenset({"prores", "h264", "hevc"}),
                      options={"movflags": "+faststart"}),
    ".mkv": Container("matroska", "ffv1", "flac", frozenset(CODECS), ms_timestamps=True),
}
VIDEO_EXTENSIONS = frozenset(CONTAINERS)


@dataclass(frozen=True)
class VideoPlan:
    """Everything about a video file that is fixed before a frame is drawn."""

    container: Container
    codec: VideoCodec
    size: tuple[int, int]
    rate: Fraction
    pix_fmt: str
    crf: float | None
    bitrate: int | None

    def timestamp(self, index: int) -> Fraction:
        """Frame ``index``'s presentation time in seconds, exact."""
        return index / self.rate

    def samples_at(self, index: int, sample_rate: int) -> int:
        """Samples of a ``sample_rate`` track that play before frame ``index``."""
        return round(index / self.rate * sample_rate)


def video_rate(fps: float) -> Fraction:
    """The exact rate meant by ``fps``: 29.97 is 2997/100, 30000/1001 (as a float) is NTSC's
    30000/1001. Any p/q with q up to a million comes back exactly."""
    return Fraction(fps).limit_denominator(1_000_000)


_BITRATE_RE = re.compile(r"^\s*(\d+(?:\.\d+)?)\s*([kKmMgG]?)\s*(?:bps|b/s)?\s*$")


def parse_bitrate(text: str) -> int:
    """``8M``, ``2500k`` or ``800000`` as bits per second."""
    m = _BITRATE_RE.match(str(text))
    if not m:
        raise UsageError(f"{text!r} is not a bitrate like 8M, 2500k or 800000")
    scale = {"": 1, "k": 1_000, "m": 1_000_000, "g": 1_000_000_000}[m.group(2).lower()]
    value = int(float(m.group(1)) * scale)
    if value <= 0:
        raise UsageError(f"--bitrate must be > 0, got {text!r}")
    return value


def _subsampling(pix_fmt: str) -> tuple[int, int]:
    """(horizontal, vertical) chroma subsampling of ``pix_fmt``: (2, 2) for yuv420p."""
    import av

    fmt = av.VideoFormat(pix_fmt, 4, 4)
    chroma = [c for c in fmt.components if c.is_chroma]
    if not chroma:
        return 1, 1
    return 4 // chroma[0].width, 4 // chroma[0].height


def plan_video(ext: str, size: tuple[int, int], fps: float, *, codec: str | None = None,
               crf: float | None = None, bitrate: int | None = None,
               pix_fmt: str | None = None) -> VideoPlan:
    """Check a video's settings before anything is drawn: the codec fits the container and the
    wheel's FFmpeg has its encoder, the pixel format fits the codec and the size."""
    import av

    container = CONTAINERS[ext]
    name = (codec or container.codec).lower()
    name = {"h265": "hevc", "x264": "h264", "avc": "h264", "prores_ks": "prores"}.get(name, name)
    if name not in CODECS:
        raise UsageError(f"unknown --codec {codec!r} (use one of {', '.join(sorted(CODECS))})")
    vc = CODECS[name]
    if name not in container.codecs:
        raise UsageError(f"a {ext} file cannot hold {name} video (use one of "
                         f"{', '.join(sorted(container.codecs))}, or another container)")
    try:
        encoder = av.codec.Codec(vc.encoder, "w")
    except Exception:
        raise UsageError(f"this build of PyAV has no {vc.encoder} encoder for --codec {name}; "
                         "choose another codec") from None
    if vc.crf is None and (crf is not None or bitrate is not None):
        raise UsageError(f"--crf/--bitrate do not apply to {name}: {vc.quality_note}")
    if crf is not None and bitrate is not None:
        raise UsageError("give --crf or --bitrate, not both")
    pix = pix_fmt or vc.pix_fmt
    formats = [f.name for f in (encoder.video_formats or ())]
    if formats and pix not in formats:
        raise UsageError(f"{vc.encoder} cannot encode --pix-fmt {pix} (it takes "
                         f"{', '.join(formats)})")
    w, h = size
    sx, sy = _subsampling(pix)
    if w % sx or h % sy:
        even_w, even_h = w - w % sx, h - h % sy
        raise UsageError(
            f"{w}x{h} cannot be stored as {pix}, which keeps colour at 1/{sx} x 1/{sy} of the "
            f"pixels and so needs a width divisible by {sx} and a height divisible by {sy}: use "
            f"--size {max(even_w, sx)}x{max(even_h, sy)}, or a --pix-fmt without subsampling "
            "such as yuv444p (which fewer players play)")
    return VideoPlan(container, vc, (w, h), video_rate(fps), pix,
                     None if bitrate is not None else (crf if crf is not None else vc.crf),
                     bitrate)


# --- writing ---------------------------------------------------------------------------------

def _movie_timescale(plan: VideoPlan, soundtrack: Soundtrack | None) -> int:
    """MP4/MOV store each track's length (its edit list) in the movie's ticks, 1000 a second
    unless told: a tick that divides both a frame and a sample keeps both lengths exact."""
    # 1/rate = denominator/numerator s: a frame is whole ticks of 1/numerator s; and ms too
    ticks = math.lcm(plan.rate.numerator, 1000)
    if soundtrack is not None:
        ticks = math.lcm(ticks, soundtrack.rate)
    return ticks if ticks < 2 ** 31 else 1000


def _svt_quiet() -> None:
    # SVT-AV1 prints its configuration to stderr unless told otherwise (1: errors only)
    os.environ.setdefault("SVT_LOG", "1")


class VideoWriter(FrameWriter):
    """Frames in, a video file out, with an optional :class:`Soundtrack`.

    Each frame is converted to the codec's pixel format (BT.709, limited range for YUV, as HD
    video is tagged and players assume) and encoded on the writer's thread; the soundtrack is
    encoded alongside, up to each frame's time, so the file is interleaved as players expect.
    The output file is a temporary one until :meth:`close` renames it into place."""

    def __init__(self, path: str | os.PathLike[str], plan: VideoPlan,
                 soundtrack: Soundtrack | None = None):
        import av

        self.path = str(path)
        self.plan = plan
        self.soundtrack = soundtrack
        self.count = 0
        self._audio_done = 0  # samples of the soundtrack encoded so far
        self._file = AtomicFile(self.path)
        self._tmp = self._file.tmp
        options = {**BITEXACT, **plan.container.options}
        if plan.container.format in ("mp4", "mov"):
            options["movie_timescale"] = str(_movie_timescale(plan, soundtrack))
        self._container: Any = None
        self._audio: Any = None  # the audio stream, and the resampler feeding its encoder
        self._resampler: Any = None
        try:
            self._container = av.open(self._tmp, "w", format=plan.container.format,
                                      options=options)
            self._video: Any = self._add_video(plan)
            if soundtrack is not None and len(soundtrack.samples):
                self._add_audio(soundtrack)
        except Exception as e:
            self._discard()
            raise OutputError(f"cannot start the video: {e}", path=self.path) from None
        super().__init__()

    def _add_video(self, plan: VideoPlan) -> Any:
        from av.video.reformatter import ColorPrimaries, ColorRange, Colorspace, ColorTrc

        vc = plan.codec
        if vc.encoder == "libsvtav1":
            _svt_quiet()
        stream: Any = self._container.add_stream(vc.encoder, rate=plan.rate)
        stream.width, stream.height = plan.size
        stream.pix_fmt = plan.pix_fmt
        cc = stream.codec_context
        cc.time_base = 1 / plan.rate
        options = dict(vc.options)
        if plan.bitrate is not None:
            cc.bit_rate = plan.bitrate
        elif plan.crf is not None:
            options["crf"] = f"{plan.crf:g}"
            if vc.name == "vp9":
                options["b"] = "0"  # constant quality: libvpx takes crf as a cap otherwise
        cc.options = options
        if vc.name == "hevc" and plan.container.format in ("mp4", "mov"):
            cc.codec_tag = "hvc1"  # what Apple's players look for
        self._yuv = not plan.pix_fmt.startswith(("bgr", "rgb", "gbr"))
        if self._yuv:
            cc.colorspace = Colorspace.ITU709
            cc.color_range = ColorRange.MPEG
            cc.color_primaries = ColorPrimaries.BT709
            cc.color_trc = ColorTrc.BT709
        return stream

    def _add_audio(self, track: Soundtrack) -> None:
        import av

        name = self.plan.container.audio
        codec = av.codec.Codec(name, "w")
        rates = codec.audio_rates
        rate = track.rate if not rates or track.rate in rates else 48000
        stream: Any = self._container.add_stream(name, rate=rate)
        stream.layout = "stereo"
        fmts = [f.name for f in codec.audio_formats or ()]
        stream.format = "s16" if "s16" in fmts or not fmts else fmts[0]
        cc = stream.codec_context
        if name == "aac":
            cc.bit_rate = 192_000
        elif name == "libopus":
            cc.bit_rate = 160_000
        cc.open()  # fixes frame_size, which the resampler needs
        self._audio = stream
        self._resampler = av.AudioResampler(format=stream.format.name, layout="stereo",
                                            rate=rate, frame_size=cc.frame_size or None)

    # -- the encoder thread --------------------------------------------------------------------
    def _encode(self, arr: np.ndarray) -> None:
        import av
        from av.video.reformatter import ColorRange, Colorspace, Interpolation

        i = self.count
        w, h = self.plan.size
        if arr.shape[:2] != (h, w):
            raise OutputError(f"frame {i} is {arr.shape[1]}x{arr.shape[0]}, the video is "
                              f"{w}x{h}", path=self.path)
        rgba = np.ascontiguousarray(arr if arr.dtype == np.uint8 else to_rgba8(arr))
        frame = av.VideoFrame.from_ndarray(rgba, format="rgba")
        if self._yuv:
            exact = Interpolation.BILINEAR | Interpolation.ACCURATE_RND
            frame = frame.reformat(format=self.plan.pix_fmt, dst_colorspace=Colorspace.ITU709,
                                   dst_color_range=ColorRange.MPEG, interpolation=exact)
        else:
            frame = frame.reformat(format=self.plan.pix_fmt)
        frame.pts = i
        frame.time_base = 1 / self.plan.rate
        self._mux(self._video.encode(frame))
        self.count += 1
        self._encode_audio(self.plan.samples_at(self.count, self.soundtrack.rate)
                           if self.soundtrack is not None else 0)

    def _encode_audio(self, upto: int) -> None:
        """Encode the soundtrack up to sample ``upto`` (the time of the next frame)."""
        if self._audio is None:
            return
        import av

        track = self.soundtrack
        assert track is not None and self._resampler is not None
        upto = min(upto, len(track.samples))
        if upto <= self._audio_done:
            return
        chunk = np.ascontiguousarray(track.samples[self._audio_done:upto], dtype=np.int16)
        frame = av.AudioFrame.from_ndarray(chunk.reshape(1, -1), format="s16", layout="stereo")
        frame.sample_rate = track.rate
        frame.pts = self._audio_done
        frame.time_base = Fraction(1, track.rate)
        self._audio_done = upto
        for out in self._resampler.resample(frame):
            self._mux(self._audio.encode(out))

    def _mux(self, packets: Any) -> None:
        for packet in packets:
            self._container.mux(packet)

    # -- the caller's thread -------------------------------------------------------------------
    def _finish(self) -> None:
        try:
            if not self.count:
                raise OutputError("no frames to write", path=self.path)
            self._mux(self._video.encode(None))
            if self._audio is not None:
                assert self.soundtrack is not None and self._resampler is not None
                self._encode_audio(len(self.soundtrack.samples))
                for out in self._resampler.resample(None):
                    self._mux(self._audio.encode(out))
                self._mux(self._audio.encode(None))
            self._container.close()
        except BaseException as e:
            self._discard()
            if isinstance(e, Exception) and not isinstance(e, OutputError):
                raise OutputError(f"cannot write the video: {e}", path=self.path) from None
            raise
        self._file.commit()  # renames the finished file into place
        self.written.append(self.path)

    def _discard(self) -> None:
        """Close the container without finishing it and remove the temporary file."""
        container = getattr(self, "_container", None)
        if container is not None:
            with contextlib.suppress(Exception):
                container.close()
            self._container = None
        self._file.discard()
