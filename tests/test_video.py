"""Video files, written with real encoders and read back with real decoders (PyAV).

Each clip is tiny (64x36, a few frames) and compared with what the same command writes as PNGs
and as a WAV: exactly for lossless codecs and PCM/FLAC, within a stated tolerance for lossy ones.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import wave
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import av
import numpy as np
import pytest
from click.testing import CliRunner

from shadertoy_cli.cli import cli
from shadertoy_cli.media import output, video
from shadertoy_cli.media.output import read_image

SIZE = "64x36"
#: lossy 4:2:0 codecs against the PNG of the same frame, on PICTURE: peak signal-to-noise ratio
#: at least this, in dB (measured 35.7-37.3 dB for VP9 CRF 24 and H.264 CRF 18 at 64x36,
#: where colour at half resolution costs the most)
LOSSY_PSNR = 33.0

# A gradient with a white bar moving 8 px a frame at 30 fps (so each frame differs clearly),
# and a counter in Buffer A that proves the simulation ran from frame 0.
PICTURE = {
    "image.glsl": """
        void mainImage(out vec4 c, in vec2 f) {
            vec2 uv = f / iResolution.xy;
            float bar = step(abs(f.x - 4.0 - 240.0 * iTime), 3.0);
            float count = texelFetch(iChannel0, ivec2(0), 0).x;
            c = vec4(mix(vec3(0.3 + 0.4 * uv.x, 0.3 + 0.4 * uv.y, 0.5), vec3(0.9), bar), 1.0);
            if (f.y < 2.0) c = vec4(count / 255.0, 0.0, 0.0, 1.0);
        }
    """,
    "buffer_a.glsl": """
        void mainImage(out vec4 c, in vec2 f) { c = texelFetch(iChannel0, ivec2(f), 0) + 1.0; }
    """,
    "sound.glsl": """
        vec2 mainSound(int samp, float time) {
            return vec2(0.5 * sin(6.2831853 * 440.0 * time), 0.4 * sin(6.2831853 * 660.0 * time));
        }
    """,
    "shadertoy.toml": """
        [buffer_a]
        iChannel0 = { pass = "Buffer A", filter = "nearest" }
        [image]
        iChannel0 = { pass = "Buffer A", filter = "nearest" }
    """,
}
IMAGE_ONLY = """
void mainImage(out vec4 c, in vec2 f) {
    c = vec4(f / iResolution.xy, 0.5 + 0.5 * sin(iTime * 20.0), 1.0);
}
"""


def run(*args: str):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


@pytest.fixture
def picture(tmp_path) -> str:
    import textwrap

    d = tmp_path / "picture"
    d.mkdir()
    for name, text in PICTURE.items():
        (d / name).write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
    return str(d)


def render_ok(*args: str) -> None:
    r = run("render", *args)
    assert r.exit_code == 0, r.output


def pngs(tmp_path: Path, shader: str, *args: str) -> list[np.ndarray]:
    """The same frames as PNGs (RGB), through the same command."""
    d = tmp_path / "png"
    d.mkdir(exist_ok=True)
    render_ok(shader, "-o", str(d / "%03d.png"), *args)
    return [read_image(p)[..., :3] for p in sorted(d.glob("*.png"))]


def wav_samples(tmp_path: Path, shader: str, duration: str) -> np.ndarray:
    path = tmp_path / "sound.wav"
    render_ok(shader, "-o", str(path), "--duration", duration)
    with wave.open(str(path)) as w:
        return np.frombuffer(w.readframes(w.getnframes()), "<i2").reshape(-1, 2)


@dataclass
class Track:
    codec: str
    duration: Fraction | None  # the stream's, where the container stores one
    pix_fmt: str | None = None
    profile: str | None = None
    colour: tuple[int, int, int, int] | None = None  # matrix, range, primaries, transfer


def decode_video(path: Path) -> tuple[list[np.ndarray], list[Fraction], Track]:
    """Every frame as RGB (converted with the matrix the file is tagged with), its time, and
    what the stream says of itself."""
    with av.open(str(path)) as c:
        stream = c.streams.video[0]
        frames = list(c.decode(stream))
        cc = stream.codec_context
        info = Track(cc.name, stream.duration and stream.duration * stream.time_base,
                     cc.pix_fmt, cc.profile,
                     (cc.colorspace, cc.color_range, cc.color_primaries, cc.color_trc))
        return ([f.to_ndarray(format="rgb24") for f in frames],
                [f.pts * stream.time_base for f in frames], info)


def decode_audio(path: Path, rate: int | None = None) -> tuple[np.ndarray, Track]:
    """The first audio track as int16 stereo (resampled to ``rate`` when given)."""
    with av.open(str(path)) as c:
        stream = c.streams.audio[0]
        resampler = av.AudioResampler(format="s16", layout="stereo",
                                      rate=rate or stream.codec_context.sample_rate)
        chunks = []
        for frame in c.decode(stream):
            chunks += [f.to_ndarray().reshape(-1, 2) for f in resampler.resample(frame)]
        chunks += [f.to_ndarray().reshape(-1, 2) for f in resampler.resample(None)]
        info = Track(stream.codec_context.name,
                     stream.duration and stream.duration * stream.time_base)
        return np.concatenate(chunks), info


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    mse = np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2)
    return float("inf") if mse == 0 else 10 * np.log10(255.0 ** 2 / mse)


def check_lossy_frames(got: list[np.ndarray], want: list[np.ndarray]) -> None:
    assert len(got) == len(want)
    for i, g in enumerate(got):
        assert psnr(g, want[i]) >= LOSSY_PSNR, (i, psnr(g, want[i]))
        # and it is that frame, not a neighbour: the bar moved 8 px since the one before
        assert min(range(len(want)), key=lambda j: np.abs(g.astype(int) - want[j]).mean()) == i


def best_correlation(got: np.ndarray, want: np.ndarray, max_shift: int = 2048) -> float:
    """Correlation of two tracks at the best alignment (lossy codecs may delay by a few samples)."""
    n = len(want) - max_shift
    g = got.astype(np.float64)[:, 0]
    w = want.astype(np.float64)[:, 0]
    best = -1.0
    for shift in range(0, max_shift, 1):
        if shift + n > len(g):
            break
        best = max(best, float(np.corrcoef(g[shift:shift + n], w[:n])[0, 1]))
        if best > 0.999:
            break
    return best


# --- lossless: exact ------------------------------------------------------------------------

def test_mkv_is_ffv1_lossless_with_exact_timing_buffers_from_frame_0_and_flac_track(
        picture, tmp_path):
    out = tmp_path / "clip.mkv"
    args = ("--size", SIZE, "--fps", "30", "--start", "0.1", "--frames", "6")
    render_ok(picture, "-o", str(out), *args)
    frames, times, stream = decode_video(out)
    assert stream.codec == "ffv1"
    want = pngs(tmp_path, picture, *args)
    assert len(frames) == 6 and all(np.array_equal(f, w) for f, w in zip(frames, want))
    # the buffer counted every frame from 0: frame 3 (iTime 0.1) is its fourth draw
    assert [int(f[-1, 0, 0]) for f in frames] == [4, 5, 6, 7, 8, 9]  # bottom row
    # Matroska counts milliseconds: each frame at the nearest one to i/30 s
    assert times == [Fraction(round(i * 1000 / 30), 1000) for i in range(6)]
    with av.open(str(out)) as c:
        assert c.duration == 200_000  # microseconds: six frames of 1/30 s
    # the Sound pass from iTime 0.1 on, exactly the samples the WAV holds there
    pcm, astream = decode_audio(out)
    assert astream.codec == "flac"
    wav = wav_samples(tmp_path, picture, "0.3")
    assert pcm.shape == (8820, 2) and np.array_equal(pcm, wav[4410:13230])


@pytest.mark.parametrize("frames", [("--frames", "3:9"), ("--frames", "0:12", "--shard", "2/2")])
def test_the_sound_pass_plays_from_the_first_global_frame_of_a_range_or_shard(
        picture, tmp_path, frames):
    """--frames A:B and --shard K/N start the video at frame A's iTime: its sound from there,
    as --start does (it used to start the track at 0 s whatever the first frame)."""
    out = tmp_path / "clip.mkv"
    args = ("--size", SIZE, "--fps", "30") + frames
    render_ok(picture, "-o", str(out), *args)
    pcm, _ = decode_audio(out)
    shard = "--shard" in frames
    wav = wav_samples(tmp_path, picture, "0.4" if shard else "0.3")
    first = 8820 if shard else 4410  # frame 6 or frame 3 at 30 fps, 44100 Hz
    assert pcm.shape == (8820, 2) and np.array_equal(pcm, wav[first:first + 8820])


def test_mov_is_prores_4444_with_pcm_and_exact_ntsc_timestamps(picture, tmp_path):
    out = tmp_path / "clip.mov"
    args = ("--size", SIZE, "--fps", "30000/1001", "--frames", "6")
    render_ok(picture, "-o", str(out), *args)
    frames, times, stream = decode_video(out)
    assert (stream.codec, stream.profile) == ("prores", "4444")  # full chroma, for editing
    assert times == [Fraction(1001 * i, 30000) for i in range(6)]  # exact, not rounded
    assert stream.duration == Fraction(6 * 1001, 30000)
    want = pngs(tmp_path, picture, *args)
    assert all(np.abs(f.astype(int) - w).max() <= 2 for f, w in zip(frames, want))
    pcm, astream = decode_audio(out)
    assert astream.codec == "pcm_s16le"
    n = round(Fraction(6 * 1001, 30000) * 44100)  # 8829 samples: the video's length
    wav = wav_samples(tmp_path, picture, repr(6 * 1001 / 30000))
    assert len(wav) == n and np.array_equal(pcm, wav)


# --- lossy: by tolerance --------------------------------------------------------------------

def test_mp4_is_h264_yuv420p_faststart_aac_at_29_97(picture, tmp_path):
    out = tmp_path / "clip.mp4"
    args = ("--size", SIZE, "--fps", "29.97", "--frames", "6")
    render_ok(picture, "-o", str(out), *args)
    frames, times, stream = decode_video(out)
    assert (stream.codec, stream.pix_fmt) == ("h264", "yuv420p")
    assert stream.colour == (1, 1, 1, 1)  # tagged BT.709, limited range, as converted
    assert times == [Fraction(100 * i, 2997) for i in range(6)]  # 29.97 is 2997/100, exactly
    assert stream.duration == Fraction(600, 2997)
    check_lossy_frames(frames, pngs(tmp_path, picture, *args))
    data = out.read_bytes()
    assert data.index(b"moov") < data.index(b"mdat")  # +faststart: plays while downloading
    # x264 writes its settings into the stream: constant quality 18, 10 frames of lookahead
    assert b" crf=18.0 " in data and b" rc_lookahead=10 " in data
    pcm, astream = decode_audio(out)
    assert astream.codec == "aac"
    wav = wav_samples(tmp_path, picture, repr(6 / 29.97))
    assert astream.duration == Fraction(len(wav), 44100)  # 8829 samples, the video's length
    assert best_correlation(pcm, wav) > 0.99


def test_webm_is_vp9_with_opus(picture, tmp_path):
    out = tmp_path / "clip.webm"
    args = ("--size", SIZE, "--fps", "30", "--frames", "6")
    render_ok(picture, "-o", str(out), *args)
    frames, times, stream = decode_video(out)
    assert stream.codec == "vp9"
    assert times == [Fraction(round(i * 1000 / 30), 1000) for i in range(6)]
    check_lossy_frames(frames, pngs(tmp_path, picture, *args))
    pcm, astream = decode_audio(out, rate=44100)  # Opus runs at 48 kHz
    assert astream.codec == "opus"
    wav = wav_samples(tmp_path, picture, "0.2")
    assert abs(len(pcm) - len(wav)) <= 0.02 * 44100  # within one 20 ms Opus frame
    assert best_correlation(pcm, wav) > 0.99


@pytest.mark.parametrize("codec, decoder", [("hevc", "hevc"), ("av1", "libdav1d"),
                                            ("vp9", "vp9"), ("h264", "h264")])
def test_codec_choice(codec, decoder, shader_file, tmp_path):
    out = tmp_path / f"clip.mkv"
    render_ok(str(shader_file(IMAGE_ONLY)), "-o", str(out), "--codec", codec, "--size", SIZE,
              "--frames", "4", "--crf", "20")
    frames, times, stream = decode_video(out)
    assert stream.codec == decoder and len(frames) == 4


def test_bitrate_and_pix_fmt_override(shader_file, tmp_path):
    out = tmp_path / "clip.mp4"
    render_ok(str(shader_file(IMAGE_ONLY)), "-o", str(out), "--size", "63x35", "--frames", "3",
              "--pix-fmt", "yuv444p", "--bitrate", "500k")
    frames, _, stream = decode_video(out)
    assert stream.pix_fmt == "yuv444p" and frames[0].shape == (35, 63, 3)
    data = out.read_bytes()
    assert b" rc=abr " in data and b" bitrate=500 " in data and b"crf=" not in data


# --- the soundtrack ---------------------------------------------------------------------------

def test_audio_file_from_start_cut_and_padded_to_the_video(shader_file, tmp_path):
    music = tmp_path / "music.wav"
    ramp = (np.arange(6615 * 2).reshape(-1, 2) % 20000 - 10000).astype("<i2")  # 0.15 s
    with wave.open(str(music), "wb") as w:
        w.setnchannels(2)
        w.setsampwidth(2)
        w.setframerate(44100)
        w.writeframes(ramp.tobytes())
    out = tmp_path / "clip.mkv"
    render_ok(str(shader_file(IMAGE_ONLY)), "-o", str(out), "--size", SIZE, "--fps", "30",
              "--start", "0.05", "--frames", "6", "--audio", str(music))
    pcm, _ = decode_audio(out)
    want = np.concatenate([ramp[2205:], np.zeros((4410, 2), np.int16)])  # 0.2 s from 0.05 s
    assert np.array_equal(pcm, want)


def test_no_audio_and_no_sound_pass_give_no_track(picture, shader_file, tmp_path):
    for shader, extra in ((picture, ("--no-audio",)), (str(shader_file(IMAGE_ONLY)), ())):
        out = tmp_path / "clip.mp4"
        render_ok(shader, "-o", str(out), "--size", SIZE, "--frames", "2", *extra)
        with av.open(str(out)) as c:
            assert not c.streams.audio and len(c.streams.video) == 1


# --- errors ---------------------------------------------------------------------------------

@pytest.mark.parametrize("args, message", [
    (["-o", "x.avi"], "unknown output extension '.avi'"),
    (["-o", "x.mp4", "--size", "65x36"],
     "65x36 cannot be stored as yuv420p, which keeps colour at 1/2 x 1/2 of the pixels"),
    (["-o", "x.mp4", "--codec", "prores"], "a .mp4 file cannot hold prores video"),
    (["-o", "x.mkv", "--crf", "10"], "--crf/--bitrate do not apply to ffv1: FFV1 is lossless"),
    (["-o", "x.mp4", "--codec", "mpeg9"], "unknown --codec 'mpeg9'"),
    (["-o", "x.mp4", "--pix-fmt", "bgr0"], "libx264 cannot encode --pix-fmt bgr0"),
    (["-o", "x.mp4", "--crf", "18", "--bitrate", "1M"], "give --crf or --bitrate, not both"),
    (["-o", "x.png", "--codec", "h264"], "--codec: for video outputs only"),
    (["-o", "x.gif", "--no-audio"], "--no-audio: for video outputs only"),
    (["-o", "x.mp4", "--bitrate", "fast"], "'fast' is not a bitrate like 8M"),
    (["-o", "x.mp4", "--fps", "30/0"], "is not a frame rate"),
])
def test_bad_video_options_are_usage_errors(args, message, shader_file, tmp_path):
    os.chdir(tmp_path)
    r = run("render", str(shader_file(IMAGE_ONLY)), "--frames", "2", *args)
    assert r.exit_code == 2, r.output
    assert message in r.output
    assert not [p for p in tmp_path.iterdir() if p.suffix != ".glsl"]


NOISE = """
void mainImage(out vec4 c, in vec2 f) {
    // noise: FFV1 frames too big for the muxer's write buffer, so the file grows at once
    c = vec4(fract(sin(dot(f, vec2(12.9898, 78.233)) + iTime) * 43758.5453));
}
"""


def _children(pid: int) -> list[int]:
    with open(f"/proc/{pid}/task/{pid}/children") as f:
        return [int(p) for p in f.read().split()]


@pytest.mark.parametrize("how", ["SIGINT", "SIGTERM", "SIGINT to the group"])
def test_interrupt_leaves_nothing_and_keeps_the_old_file(how, shader_file, tmp_path):
    noise = shader_file(NOISE)
    target = tmp_path / "clip.mkv"  # FFV1 writes from the first frame on (x264 looks ahead)
    target.write_bytes(b"precious")
    p = subprocess.Popen([sys.executable, "-m", "shadertoy_cli", "render", str(noise), "-o",
                          str(target), "--size", "320x180", "--frames", "100000"],
                         stderr=subprocess.PIPE, start_new_session=True)
    try:
        # wait until the encoder has written into its temporary file
        for _ in range(600):
            tmp = [q for q in tmp_path.iterdir() if q.name.startswith(".clip.mkv.")]
            if tmp and tmp[0].stat().st_size > 0:
                break
            assert p.poll() is None, p.stderr.read()
            time.sleep(0.05)
        else:
            pytest.fail("the render did not start writing")
        workers = _children(p.pid)
        sig = signal.SIGTERM if how == "SIGTERM" else signal.SIGINT
        if how.endswith("group"):
            os.killpg(p.pid, sig)
        else:
            os.kill(p.pid, sig)
        err = p.communicate(timeout=60)[1].decode()
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert p.returncode == (143 if how == "SIGTERM" else 130), err
    assert "Traceback" not in err
    assert sorted(q.name for q in tmp_path.iterdir()) == ["clip.mkv", "shader.glsl"]
    assert target.read_bytes() == b"precious"
    assert workers and not [w for w in workers if os.path.exists(f"/proc/{w}")]


def test_writer_failure_leaves_nothing(tmp_path):
    target = tmp_path / "clip.mp4"
    plan = video.plan_video(".mp4", (64, 36), 30.0)
    with pytest.raises(Exception, match="frame 1 is 32x36"):
        with video.VideoWriter(target, plan) as w:
            w.add(np.zeros((36, 64, 4), np.uint8))
            w.add(np.zeros((36, 32, 4), np.uint8))
            w.close()
    assert list(tmp_path.iterdir()) == []


def test_every_container_is_known_to_output():
    assert output.VIDEO_EXTENSIONS == set(video.CONTAINERS)
    assert video.video_rate(29.97) == Fraction(2997, 100)
    assert video.video_rate(30000 / 1001) == Fraction(30000, 1001)
    assert video.parse_bitrate("2.5M") == 2_500_000


def test_a_new_gl_worker_never_frees_the_parents_ffmpeg_objects(picture, tmp_path):
    """Regression: the forked GL worker's garbage collector freed a PyAV decoder it inherited
    and hung for ever joining threads that only the parent has."""
    import gc

    from shadertoy_cli.render import api, worker
    from tests.conftest import image

    out = tmp_path / "clip.mkv"
    render_ok(picture, "-o", str(out), "--size", SIZE, "--frames", "2")
    container = av.open(str(out))
    stream = container.streams.video[0]
    stream.thread_type = "AUTO"  # a decoder with threads of its own
    next(container.decode(stream))
    cycle = [container, stream]
    cycle.append(cycle)  # garbage only the collector frees
    del container, stream, cycle
    worker.drop_shared()  # the next render forks a fresh worker
    arr = api.render_frame(image("c = vec4(1.0, 0.5, 0.0, 1.0);"), (4, 4), compile_timeout=20)
    assert tuple(arr[0, 0]) == (255, 128, 0, 255)
    gc.collect()


def test_the_gl_worker_dies_of_sigterm_whatever_the_parents_handler():
    """The CLI catches SIGTERM to clean up; the forked worker must not inherit that handler:
    multiprocessing stops daemon processes with SIGTERM at exit and waits for them, and a Python
    handler runs only when the worker's blocked read returns (the CLI then hung at exit)."""
    from shadertoy_cli.render import api, worker
    from tests.conftest import image

    old = signal.signal(signal.SIGTERM, lambda *a: None)
    try:
        worker.drop_shared()
        api.render_frame(image("c = vec4(1.0);"), (2, 2))
        pid = worker.shared().proc.pid
        with open(f"/proc/{pid}/status") as f:
            caught = int(next(l for l in f if l.startswith("SigCgt:")).split()[1], 16)
        assert not caught & (1 << (signal.SIGTERM - 1))
    finally:
        signal.signal(signal.SIGTERM, old)
        worker.drop_shared()


def test_a_chapter_video_is_30_fps_not_the_chapters_gif_rate(tmp_path):
    out = tmp_path / "chapter.mkv"
    render_ok("01", "-o", str(out), "--size", "32x18", "--duration", "0.1")
    frames, times, _ = decode_video(out)
    assert len(frames) == 3 and times[-1] == Fraction(67, 1000)  # 30 fps, not the GIF's 20


def test_the_video_sound_pass_compiles_under_compile_timeout(picture, tmp_path):
    """The Sound pass a video's track is drawn from compiles under --compile-timeout, as for a
    .wav (found in review: it had the default 60 s, and the Image job took the blame)."""
    r = run("render", picture, "-o", str(tmp_path / "v.mkv"), "--size", SIZE, "--frames", "2",
            "--compile-timeout", "0.001")
    assert r.exit_code == 1
    assert "compiling the Sound pass" in r.output and "--compile-timeout" in r.output
    assert not any(tmp_path.glob("*.mkv")) and not any(tmp_path.glob(".v.mkv*"))
