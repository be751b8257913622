"""The Sound pass to WAV, checked with analytic tones (SHADERTOY.md section 1, Sound)."""

from __future__ import annotations

import wave
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from shadertoy_cli.cli import cli
from shadertoy_cli.frame import SAMPLE_RATE
from shadertoy_cli.media.wav import BLOCK_SAMPLES, blocks_for, decode_block

EXAMPLE = Path(__file__).resolve().parent.parent / "shaders" / "sound"


def read_wav(path: Path) -> tuple[np.ndarray, wave._wave_params]:
    with wave.open(str(path), "rb") as w:
        params = w.getparams()
        data = np.frombuffer(w.readframes(params.nframes), "<i2").reshape(-1, 2)
    return data, params


@pytest.fixture(scope="module")
def tone(tmp_path_factory) -> tuple[np.ndarray, wave._wave_params]:
    out = tmp_path_factory.mktemp("snd") / "tone.wav"
    r = CliRunner().invoke(cli, ["render", str(EXAMPLE), "-o", str(out), "--duration", "7"])
    assert r.exit_code == 0, r.output
    return read_wav(out)


def test_wav_format_and_length(tone):
    data, p = tone
    assert (p.nchannels, p.sampwidth, p.framerate) == (2, 2, 44100)
    assert p.nframes == 7 * 44100 and data.shape == (7 * 44100, 2)


def test_frequency_amplitude_and_stereo_separation(tone):
    data, _ = tone
    seg = data[44100:88200].astype(float) / 32768.0  # one second, past the fade-in
    spec_l = np.abs(np.fft.rfft(seg[:, 0]))
    spec_r = np.abs(np.fft.rfft(seg[:, 1]))
    assert np.argmax(spec_l) == 440 and np.argmax(spec_r) == 660  # 1 Hz bins
    assert np.abs(seg[:, 0]).max() == pytest.approx(0.5, abs=2e-3)
    assert spec_l[660] < 1e-3 * spec_l[440] and spec_r[440] < 1e-3 * spec_r[660]


def test_continuous_across_the_block_boundary(tone):
    data, _ = tone
    t = np.arange(BLOCK_SAMPLES - 50, BLOCK_SAMPLES + 50) / SAMPLE_RATE
    expect = np.round(0.5 * np.sin(2 * np.pi * 440 * t) * 32768)
    got = data[BLOCK_SAMPLES - 50:BLOCK_SAMPLES + 50, 0].astype(float)
    # float32 sin of a ~16000 rad argument is good to ~1e-3: as on any GPU (SHADERTOY.md s8)
    assert np.abs(got - expect).max() <= 48
    # and no seam: the step across the boundary is like the steps around it
    steps = np.abs(np.diff(got))
    assert steps[49] <= 1.05 * max(steps[:49].max(), steps[50:].max())


def test_sample_index_and_packing_are_exact(tmp_path):
    d = tmp_path / "s"
    d.mkdir()
    (d / "sound.glsl").write_text(
        "vec2 mainSound(int samp, float time) {\n"
        "    // left: a sawtooth from the sample index; right: from the time\n"
        "    float a = float(samp % 1024) / 512.0 - 1.0;\n"
        "    float b = fract(time * 44100.0 / 1024.0) * 2.0 - 1.0;\n"
        "    return vec2(a, b);\n}\n")
    out = tmp_path / "x.wav"
    r = CliRunner().invoke(cli, ["render", str(d), "-o", str(out), "--duration", "6.5"])
    assert r.exit_code == 0, r.output
    data, _ = read_wav(out)
    n = np.arange(len(data))
    a = (n % 1024) / 512.0 - 1.0
    expect = np.floor((0.5 + 0.5 * a) * 65536) - 32767  # the site's packing and WAV export
    assert np.array_equal(data[:, 0], expect.astype(np.int16))  # every sample, both blocks
    diff = (data[:, 1].astype(int) - data[:, 0] + 32768) % 65536 - 32768  # the saw wraps
    assert np.abs(diff).max() <= 64  # time agrees with the sample index (float32 rounding)


def test_decode_and_block_count():
    assert blocks_for(60.0) == (11, 60 * 44100)
    # the site's WAV words (lo + 256*hi) - 32767, wrapped into 16 bits as an Int16Array does:
    # v = 0 (q = 32768) -> 1, q = 65535 -> 32768 -> -32768, v = -1 (q = 0) -> -32767,
    # v = +1 (q = 65536: high byte saturated, low byte 0) -> 32513
    texels = np.array([[0, 128, 255, 255], [0, 0, 0, 255], [254, 255, 1, 0]], np.uint8)
    assert decode_block(texels).tolist() == [[1, -32768], [-32767, 32513], [32767, -32766]]


def test_wav_options(tmp_path):
    r = CliRunner().invoke(cli, ["render", str(EXAMPLE), "-o", str(tmp_path / "x.wav"),
                                 "--frames", "3"])
    assert r.exit_code == 2 and "a .wav output takes --duration" in r.output
    no_sound = tmp_path / "img.glsl"
    no_sound.write_text("void mainImage(out vec4 c, in vec2 f) { c = vec4(1.0); }\n")
    r = CliRunner().invoke(cli, ["render", str(no_sound), "-o", str(tmp_path / "x.wav")])
    assert r.exit_code == 1 and r.output.strip() == (
        f"{no_sound}: error: shader has no Sound pass (sound.glsl)")
