"""Parts (e) and (f) of ``make webgl-check``: whole shaders (every pass, every channel) and
their Sound pass, ours against the site's player semantics in WebGL2 (``player.js``).

(e) every shader folder under ``shaders/`` and every probe folder under
    ``tools/webgl/multipass/``, frames 1, 10 and 60 (each simulated from frame 0): PSNR of the
    Image pass's RGB per frame, and the largest channel difference. A shader agrees when every
    frame is at least ``MIN_PSNR`` dB (identical frames count as ``inf``).
(f) every one of those with a Sound pass: our WAV export's samples against the site's WAV
    export words ``(lo + 256*hi) - 32767`` of the same blocks; it agrees when no sample differs
    by more than ``MAX_SAMPLE_DIFF``.
"""

from __future__ import annotations

import math
import tempfile
import time
import wave
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from player import PlayerError, play

from shadertoy_cli.errors import ShadertoyError
from shadertoy_cli.frame import single_frame
from shadertoy_cli.media.wav import write_wav
from shadertoy_cli.render.api import iter_frames, plan_frames, render_sound_blocks
from shadertoy_cli.shader import Shader, load_folder

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
FRAMES = (1, 10, 60)
MIN_PSNR = 30.0
MAX_SAMPLE_DIFF = 2
SOUND_BLOCKS = 2

#: Whole shaders that differ for a reason that is not ours, with the reason and a looser
#: PSNR bound they must still meet.
KNOWN: dict[str, tuple[str, float]] = {}
#: Sound passes likewise: (reason, largest sample difference allowed).
KNOWN_SOUND: dict[str, tuple[str, int]] = {
    "shaders/sound": ("SwiftShader's sin() loses accuracy as its argument grows (the difference "
                      "grows linearly with time: 4-6 in the first second, 47-58 at 11 s); our "
                      "samples are within 1 of sin computed in float64 from the same float32 "
                      "argument", 64),
}
#: only targets whose name contains this (compare.py --match)
MATCH = ""


@dataclass
class PassCmp:
    name: str
    frames: list[int] = field(default_factory=list)
    psnr: list[float] = field(default_factory=list)
    max_abs: list[int] = field(default_factory=list)
    ms_ours: float = 0.0
    ms_webgl: float = 0.0
    note: str = ""
    ok: bool = True


@dataclass
class SoundCmp:
    name: str
    samples: int = 0
    max_diff: int = 0
    differing: int = 0
    note: str = ""
    ok: bool = True


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    d = a[..., :3].astype(np.float64) - b[..., :3].astype(np.float64)
    mse = float(np.mean(d * d))
    return math.inf if mse == 0 else 10.0 * math.log10(255.0 ** 2 / mse)


def targets() -> list[tuple[str, Path]]:
    out = [(f"shaders/{d.name}", d) for d in sorted((ROOT / "shaders").iterdir())
           if d.is_dir() and (d / "image.glsl").is_file()]
    out += [(f"probe/{d.name}", d) for d in sorted((HERE / "multipass").iterdir())
            if d.is_dir()]
    return [(n, d) for n, d in out if MATCH in n]


def _side_by_side(path: Path, ours: np.ndarray, theirs: np.ndarray) -> None:
    from pictures import save_side_by_side

    save_side_by_side(path, ours, theirs)


def compare_shader(wg, name: str, shader: Shader, size: tuple[int, int], out: Path,
                   frames=FRAMES, cube_size: int = 1024) -> PassCmp:
    c = PassCmp(name)
    asked = [single_frame(frame=k) for k in frames]
    drawn, emit = plan_frames(shader, asked)
    t0 = time.perf_counter()
    try:
        ours = list(iter_frames(shader, size, drawn, emit=emit, cube_size=cube_size))
    except ShadertoyError as e:
        c.ok, c.note = False, "OURS FAILS: " + str(e).splitlines()[0][-100:]
        return c
    c.ms_ours = (time.perf_counter() - t0) * 1000
    t0 = time.perf_counter()
    res = play(wg, shader, size, drawn, emit, cube_size=cube_size)
    c.ms_webgl = (time.perf_counter() - t0) * 1000
    if res.errors:
        c.ok, c.note = False, f"WebGL2 fails: {res.errors[0]['pass']}: " + \
            " ".join(res.errors[0]["log"].split())[:100]
        return c
    for f, arr in zip([f for f, e in zip(drawn, emit) if e], ours):
        theirs = res.frames[f.frame]
        c.frames.append(f.frame)
        c.psnr.append(psnr(arr, theirs))
        c.max_abs.append(int(np.abs(arr[..., :3].astype(int) - theirs[..., :3].astype(int)).max()))
        _side_by_side(out / f"{name.replace('/', '-')}_f{f.frame}.png", arr, theirs)
    bound = KNOWN.get(name, ("", MIN_PSNR))[1]
    c.ok = min(c.psnr) >= bound
    if name in KNOWN:
        c.note = ("known: " if c.ok else "WORSE THAN KNOWN: ") + KNOWN[name][0]
    elif not c.ok:
        c.note = "DISAGREES"
    return c


def our_wav_samples(shader: Shader, blocks: int) -> np.ndarray:
    """Our WAV export of ``blocks`` blocks, read back from the file."""
    with tempfile.TemporaryDirectory() as tmp:
        path = str(Path(tmp) / "ours.wav")
        n = blocks * 512 * 512
        write_wav(path, render_sound_blocks(shader, blocks), n)
        with wave.open(path, "rb") as w:
            data = w.readframes(w.getnframes())
    return np.frombuffer(data, "<i2").reshape(-1, 2)


def compare_sound(wg, name: str, shader: Shader, blocks: int = SOUND_BLOCKS) -> SoundCmp:
    c = SoundCmp(name)
    try:
        ours = our_wav_samples(shader, blocks)
    except ShadertoyError as e:
        c.ok, c.note = False, "OURS FAILS: " + str(e).splitlines()[0][-100:]
        return c
    res = play(wg, shader, (8, 8), [], [], sound_blocks=blocks)
    if res.errors or res.samples is None:
        c.ok = False
        c.note = "WebGL2 fails: " + (" ".join(res.errors[0]["log"].split())[:100]
                                     if res.errors else "no samples")
        return c
    theirs = res.samples
    d = np.abs(ours.astype(np.int32) - theirs.astype(np.int32))
    c.samples = len(ours)
    c.max_diff = int(d.max())
    c.differing = int(np.count_nonzero(d.max(axis=1)))
    bound = KNOWN_SOUND.get(name, ("", MAX_SAMPLE_DIFF))[1]
    c.ok = c.max_diff <= bound
    if name in KNOWN_SOUND:
        c.note = ("known: " if c.ok else "WORSE THAN KNOWN: ") + KNOWN_SOUND[name][0]
    elif not c.ok:
        c.note = "DISAGREES"
    return c


def _fmt_psnr(p: float) -> str:
    return "inf" if math.isinf(p) else f"{p:.1f}"


def part_passes(wg, size, out: Path) -> list[PassCmp]:
    print(f"{'shader':<34}{'frames':>10}  {'PSNR dB per frame':<22}{'max':>12}"
          f"{'ours ms':>9}{'webgl ms':>9}  verdict")
    rows = []
    for name, d in targets():
        try:
            sh = load_folder(d)
        except ShadertoyError as e:
            rows.append(PassCmp(name, note=f"OURS FAILS: {str(e)[-100:]}", ok=False))
            print(f"{name:<34}  {rows[-1].note}")
            continue
        try:
            c = compare_shader(wg, name, sh, size, out / "passes")
        except PlayerError as e:
            c = PassCmp(name, note=f"player: {e}", ok=False)
        rows.append(c)
        print(f"{c.name:<34}{','.join(map(str, c.frames)):>10}  "
              f"{' '.join(_fmt_psnr(p) for p in c.psnr):<22}"
              f"{','.join(map(str, c.max_abs)):>12}{c.ms_ours:>9.0f}{c.ms_webgl:>9.0f}  "
              f"{'ok' if c.ok else 'FAIL'} {c.note}", flush=True)
    return rows


def part_sound(wg) -> list[SoundCmp]:
    print(f"{'shader':<34}{'samples':>9}{'max diff':>10}{'differ':>8}  verdict")
    rows = []
    for name, d in targets():
        if not (d / "sound.glsl").is_file():
            continue
        c = compare_sound(wg, name, load_folder(d))
        rows.append(c)
        print(f"{c.name:<34}{c.samples:>9}{c.max_diff:>10}{c.differing:>8}  "
              f"{'ok' if c.ok else 'FAIL'} {c.note}", flush=True)
    return rows
