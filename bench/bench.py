"""`make bench`: speed as ratios measured in one run (the machines are shared and noisy).

1. Encoding overlap: a 60-frame GIF and a 60-frame PNG sequence against the pure draw time of
   the same frames, for a draw-heavy shader (shaders/marcher.glsl), a trivial one
   (shaders/plasma.glsl) and a two-buffer one (shaders/blur). The bar is 1.5x for the
   draw-heavy shader and for the two-buffer GIF.
   An ablation then undoes each choice behind the two-buffer GIF's ratio, one at a time.
2. Start-up: the whole process of a single-frame PNG render of the draw-heavy shader against the
   minimal moderngl script that does the same draw (bench/minimal_render.py); the bar is 1.2x.
3. Per-stage costs: context, compile, draw, readback, encode.
4. The GIF encoder, chosen by measurement: speed, file size, and banding on a gradient.
5. Lint (when bench/bench_lint.py is present): linting 100 shaders against glslangValidator alone.
6. Video: a 60-frame 640x360 MP4 of the draw-heavy shader against its pure draw (bar 1.3x), with
   the GIF of the same frames beside it.
7. A 16384x16384 tiled PNG: peak memory of the render's processes against the image's RGBA8
   size (bar 1.5x).
8. A long history: the parent's peak memory for a still at frame 99,999 of a shader with
   buffers (100,000 frames simulated) against frame 10 (bar 1.1x), and the request to the GL
   worker planned frame by frame (as before streaming) against the streamed run.
9. The render farm (bench/bench_farm.py, needs the [cluster] extra): the whole command of 120
   frames with `--workers 1` against the one-process command (the bar is 1.15x), two
   one-thread workers against one two-thread worker, and the per-frame costs docs/scaling.md
   builds on.

Prints a report; `--json PATH` also writes the numbers.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

from shadertoy_cli.media import output  # noqa: E402
from shadertoy_cli.frame import timeline  # noqa: E402
from shadertoy_cli.render.api import iter_frames  # noqa: E402
from shadertoy_cli.shader import load_shader  # noqa: E402

SIZE = (640, 360)
FRAMES = 60
FPS = 30.0
REPS = 5


def pure_draw(shader, frames) -> float:
    """Wall time of drawing the frames (render + finish, no readback), compile excluded."""
    it = iter_frames(shader, SIZE, frames, draw_only=True)
    first = next(it)  # the first frame includes the compile: time from here
    t0 = time.perf_counter()
    for _ in it:
        pass
    return (time.perf_counter() - t0) * len(frames) / (len(frames) - 1), first


def gif_job(shader, frames, path, writer=output.GifWriter) -> float:
    it = iter_frames(shader, SIZE, frames)
    gif = writer(path, FPS)
    gif.add(next(it))
    t0 = time.perf_counter()
    for arr in it:
        gif.add(arr)
    gif.close()
    return (time.perf_counter() - t0) * len(frames) / (len(frames) - 1)


def sequence_job(shader, frames, pattern) -> float:
    it = iter_frames(shader, SIZE, frames)
    seq = output.SequenceWriter(pattern)  # as `shadertoy render -o %04d.png`
    seq.add(next(it))
    t0 = time.perf_counter()
    for arr in it:
        seq.add(arr)
    seq.close()
    return (time.perf_counter() - t0) * len(frames) / (len(frames) - 1)


def bench_overlap(tmp: Path) -> dict:
    results = {}
    for name in ("marcher", "plasma", "blur"):
        path = ROOT / "shaders" / (name if name == "blur" else f"{name}.glsl")
        shader = load_shader(path)
        frames = timeline(count=FRAMES, fps=FPS)
        draws, gifs, seqs = [], [], []
        for rep in range(REPS):  # interleaved, so drift in machine load hits all three alike
            draws.append(pure_draw(shader, frames)[0])
            gifs.append(gif_job(shader, frames, tmp / f"{name}.gif"))
            seqs.append(sequence_job(shader, frames, str(tmp / f"{name}_%03d.png")))
        # the fastest of each: other tenants of a shared machine only ever add time
        draw, gif, seq = min(draws), min(gifs), min(seqs)
        results[name] = {
            "draw_ms_per_frame": 1000 * draw / FRAMES,
            "gif_ratio": gif / draw,
            "sequence_ratio": seq / draw,
            "gif_bytes": (tmp / f"{name}.gif").stat().st_size,
            "runs_ms_per_frame": {k: [round(1000 * v / FRAMES, 2) for v in vs]
                                  for k, vs in (("draw", draws), ("gif", gifs), ("sequence", seqs))},
        }
    return results


class SaveAllAtClose:
    """The GIF writer before streaming, for the ablation: frames quantised as they arrive on the
    caller's thread, then Pillow's ``save_all`` (delta boxes and LZW for every frame) at close."""

    def __init__(self, path, fps):
        self.path, self.fps, self.frames = path, fps, []

    def add(self, arr):
        self.frames.append(output.quantize_frame(arr))

    def close(self):
        self.frames[0].save(self.path, format="GIF", save_all=True, append_images=self.frames[1:],
                            duration=output.gif_delays_ms(len(self.frames), self.fps), loop=0,
                            optimize=False, disposal=1)


def bench_ablation() -> dict:
    """Each choice behind the two-buffer GIF's ratio, undone one at a time in the same run: the
    encoder thread's lower priority, the worker drawing ahead of the reader, streaming the GIF."""
    from shadertoy_cli.render import worker

    shader = load_shader(ROOT / "shaders" / "blur")
    frames = timeline(count=FRAMES, fps=FPS)
    shipped = (output.ENCODER_NICE, worker.RUN_AHEAD_BYTES)
    variants = {
        "as shipped": shipped,
        "encoder at normal priority": (0, shipped[1]),
        "no drawing ahead (one frame queued)": (shipped[0], 0),
        "GIF written at close (Pillow save_all)": shipped,
    }
    draws: list[float] = []
    gifs: dict[str, list[float]] = {k: [] for k in variants}
    try:
        with tempfile.TemporaryDirectory() as d:
            for rep in range(REPS):
                for name, (nice, ahead) in variants.items():
                    output.ENCODER_NICE, worker.RUN_AHEAD_BYTES = nice, ahead
                    worker.drop_shared()  # the worker takes the settings when it starts
                    if name == "as shipped":
                        draws.append(pure_draw(shader, frames)[0])
                    else:
                        pure_draw(shader, frames[:2])  # start the worker outside the timing
                    writer = SaveAllAtClose if "save_all" in name else output.GifWriter
                    gifs[name].append(gif_job(shader, frames, Path(d) / "x.gif", writer))
    finally:
        output.ENCODER_NICE, worker.RUN_AHEAD_BYTES = shipped
        worker.drop_shared()
    draw = min(draws)
    return {"draw_ms_per_frame": 1000 * draw / FRAMES,
            "gif_ratio": {k: min(v) / draw for k, v in gifs.items()}}


def bench_startup(pairs: int = 9) -> dict:
    """A one-frame 640x360 PNG of the draw-heavy shader: the whole `shadertoy render` process
    against the minimal moderngl script doing the same draw (bench/minimal_render.py), in
    interleaved pairs; the median of the pairs' ratios."""
    from shadertoy_cli.source import VERTEX_SHADER, assemble

    env = dict(os.environ)
    # as an installed package runs: its modules' bytecode cached (the warm-up run writes it)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    py = sys.executable
    shadertoy = str(Path(py).parent / "shadertoy")
    shader_path = ROOT / "shaders" / "marcher.glsl"

    def timed(cmd: list[str]) -> float:
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, env=env, capture_output=True)
        return time.perf_counter() - t0

    with tempfile.TemporaryDirectory() as d:
        frag, vert = Path(d, "frag.glsl"), Path(d, "vert.glsl")
        frag.write_text(assemble(load_shader(shader_path).image).source)
        vert.write_text(VERTEX_SHADER)
        minimal = [py, str(ROOT / "bench" / "minimal_render.py"), str(frag), str(vert),
                   "640x360", f"{d}/m.png"]
        render_cmd = [shadertoy, "render", str(shader_path), "-o", f"{d}/x.png",
                      "--size", "640x360"]
        timed(minimal), timed(render_cmd)  # warm the page cache
        mins, rens = [], []
        for _ in range(pairs):
            mins.append(timed(minimal))
            rens.append(timed(render_cmd))
    return {"minimal_s": statistics.median(mins), "render_png_s": statistics.median(rens),
            "ratio": statistics.median(r / m for r, m in zip(rens, mins)), "pairs": pairs}


def bench_stages() -> dict:
    """Context, compile, draw, readback, encode for one 640x360 frame of the draw-heavy shader."""
    from shadertoy_cli.render.worker import drop_shared

    drop_shared()  # a fresh worker, so the context cost is measured
    shader = load_shader(ROOT / "shaders" / "marcher.glsl")
    stats: list = []
    arrs = [a.copy() for a in iter_frames(shader, SIZE, timeline(count=5, fps=FPS), stats=stats)]
    s = stats[0]
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        for i in range(5):
            output.write_still(f"{d}/{i}.png", arrs[i])
        png = (time.perf_counter() - t0) / 5
    t0 = time.perf_counter()
    quantized = [output.quantize_frame(a) for a in arrs]
    quant = (time.perf_counter() - t0) / 5
    t0 = time.perf_counter()
    for q in quantized:  # what GifWriter does after quantising: a frame's LZW blocks
        output.gif_frame_bytes(q, delay_ms=30)
    gif_write = time.perf_counter() - t0
    return {"context_ms": 1000 * s.context_s, "compile_ms": 1000 * s.compile_s,
            "draw_ms": 1000 * s.draw_s / 5, "readback_ms": 1000 * s.readback_s / 5,
            "png_encode_ms": 1000 * png, "gif_quantize_ms": 1000 * quant,
            "gif_write_ms_per_frame": 1000 * gif_write / 5}


def _gradient() -> np.ndarray:
    x = np.linspace(0, 1, SIZE[0], dtype=np.float32)
    y = np.linspace(0, 1, SIZE[1], dtype=np.float32)[:, None]
    rgb = np.stack([np.broadcast_to(x, (SIZE[1], SIZE[0])),
                    np.broadcast_to(0.3 + 0.4 * y, (SIZE[1], SIZE[0])),
                    np.broadcast_to(1 - x * 0.8, (SIZE[1], SIZE[0]))], -1)
    return (rgb * 255 + 0.5).astype(np.uint8)


def _blur(a: np.ndarray, k: int = 7) -> np.ndarray:
    """Box blur: what the eye sees of dither noise; banding survives it, dither does not."""
    a = a.astype(np.float64)
    kernel = np.ones(k) / k
    for axis in (0, 1):
        a = np.apply_along_axis(lambda v: np.convolve(v, kernel, mode="same"), axis, a)
    return a


def bench_gif_encoders(tmp: Path) -> dict:
    shader = load_shader(ROOT / "shaders" / "marcher.glsl")
    frames = [a.copy() for a in iter_frames(shader, SIZE, timeline(count=20, fps=FPS))]
    grad = _gradient()
    candidates = {  # the first is what GifWriter uses
        "pillow-fastoctree-dither": dict(method="fastoctree", dither=True),
        "pillow-mediancut-dither": dict(method="mediancut", dither=True),
        "pillow-fastoctree-nodither": dict(method="fastoctree", dither=False),
    }
    out = {}
    inner = slice(8, -8)
    for name, kw in candidates.items():
        t0 = time.perf_counter()
        ims = [output.quantize_frame(f, **kw) for f in frames]
        path = tmp / f"{name}.gif"
        ims[0].save(path, save_all=True, append_images=ims[1:], duration=33, loop=0)
        dt = (time.perf_counter() - t0) / len(frames)
        g = np.asarray(output.quantize_frame(grad, **kw).convert("RGB"))
        band = np.abs(_blur(g) - _blur(grad))[inner, inner].mean()
        out[name] = {"ms_per_frame": 1000 * dt, "bytes_per_frame": path.stat().st_size / len(frames),
                     "gradient_blurred_error": band,
                     "gradient_rmse": float(np.sqrt(((g.astype(float) - grad) ** 2).mean()))}
    try:
        import OpenImageIO as oiio

        t0 = time.perf_counter()
        path = str(tmp / "oiio.gif")
        spec = oiio.ImageSpec(SIZE[0], SIZE[1], 3, oiio.UINT8)
        spec.attribute("FramesPerSecond", oiio.TypeRational, (30, 1))
        o = oiio.ImageOutput.create(path)
        o.open(path, [spec] * len(frames))
        for i, f in enumerate(frames):
            if i:
                o.open(path, spec, "AppendSubimage")
            o.write_image(np.ascontiguousarray(f[..., :3]))
        o.close()
        dt = (time.perf_counter() - t0) / len(frames)
        gpath = str(tmp / "oiio-grad.gif")
        o = oiio.ImageOutput.create(gpath)
        o.open(gpath, spec)
        o.write_image(grad)
        o.close()
        g = output.read_image(gpath)[..., :3]
        band = np.abs(_blur(g) - _blur(grad))[inner, inner].mean()
        out["openimageio"] = {"ms_per_frame": 1000 * dt,
                              "bytes_per_frame": Path(path).stat().st_size / len(frames),
                              "gradient_blurred_error": band,
                              "gradient_rmse": float(np.sqrt(((g.astype(float) - grad) ** 2).mean()))}
    except Exception as e:  # report, the comparison still stands for the others
        out["openimageio"] = {"error": str(e)}
    return out


def mp4_job(shader, frames, path) -> float:
    """A 60-frame MP4 as `shadertoy render -o x.mp4` writes it (H.264 CRF 18, on the writer's
    thread), first frame excluded as for the GIF; closing (the encoder's flush) included."""
    from shadertoy_cli.media.video import VideoWriter, plan_video

    it = iter_frames(shader, SIZE, frames)
    video = VideoWriter(path, plan_video(".mp4", SIZE, FPS))
    video.add(next(it))
    t0 = time.perf_counter()
    for arr in it:
        video.add(arr)
    video.close()
    return (time.perf_counter() - t0) * len(frames) / (len(frames) - 1)


def bench_video(tmp: Path) -> dict:
    shader = load_shader(ROOT / "shaders" / "marcher.glsl")
    frames = timeline(count=FRAMES, fps=FPS)
    draws, mp4s, gifs = [], [], []
    for rep in range(REPS):  # interleaved, as bench_overlap
        draws.append(pure_draw(shader, frames)[0])
        mp4s.append(mp4_job(shader, frames, tmp / "marcher.mp4"))
        gifs.append(gif_job(shader, frames, tmp / "marcher.gif"))
    draw, mp4, gif = min(draws), min(mp4s), min(gifs)
    return {"draw_ms_per_frame": 1000 * draw / FRAMES, "mp4_ratio": mp4 / draw,
            "gif_ratio": gif / draw, "mp4_bytes": (tmp / "marcher.mp4").stat().st_size,
            "runs_ms_per_frame": {k: [round(1000 * v / FRAMES, 2) for v in vs]
                                  for k, vs in (("draw", draws), ("mp4", mp4s), ("gif", gifs))}}


#: Runs the CLI, then reports the peak resident memory of its process and of the largest child
#: it waited for (the GL worker, stopped and reaped at exit before this runs: atexit is LIFO).
_PEAK_RSS = r"""
import atexit, json, resource, runpy, sys
def report():
    kib = lambda who: resource.getrusage(who).ru_maxrss
    sys.stderr.write('PEAK ' + json.dumps({'cli_kib': kib(resource.RUSAGE_SELF),
                                           'worker_kib': kib(resource.RUSAGE_CHILDREN)}) + '\n')
atexit.register(report)
sys.argv = ['shadertoy'] + sys.argv[1:]
runpy.run_module('shadertoy_cli', run_name='__main__')
"""


def bench_tiled_still(tmp: Path, side: int = 16384, tile: int = 4096) -> dict:
    """Peak memory of a side x side tiled PNG render, in a process of its own."""
    out = tmp / "big.png"
    cmd = [sys.executable, "-c", _PEAK_RSS, "render", str(ROOT / "shaders" / "plasma.glsl"),
           "-o", str(out), "--size", f"{side}x{side}", "--tile", f"{tile}x{tile}"]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        return {"error": p.stderr.strip()[-2000:]}
    peak = json.loads(p.stderr.split("PEAK ", 1)[1].splitlines()[0])
    rgba8 = side * side * 4
    cli, worker = peak["cli_kib"] * 1024, peak["worker_kib"] * 1024
    size = out.stat().st_size
    out.unlink()
    return {"size": f"{side}x{side}", "tile": f"{tile}x{tile}", "rgba8_mib": rgba8 / 2 ** 20,
            "cli_peak_mib": cli / 2 ** 20, "worker_peak_mib": worker / 2 ** 20,
            "cli_ratio": cli / rgba8, "both_ratio": (cli + worker) / rgba8,
            "png_mib": size / 2 ** 20, "wall_s": wall}


_PLAN_RSS = r"""
import json, pickle, resource, sys
from shadertoy_cli.frame import single_frame
from shadertoy_cli.render.plan import FrameRun, plan_frames, plan_run
from shadertoy_cli.render.protocol import FramesRequest
from shadertoy_cli.shader import load_shader
shader = load_shader(sys.argv[1])
asked = [single_frame(frame=int(sys.argv[2]))]
if sys.argv[3] == "list":  # as the parent planned before streaming: one FrameInputs a frame
    run = FrameRun.listed(*plan_frames(shader, asked))
else:
    run = plan_run(shader, asked)
size = len(pickle.dumps(FramesRequest(shader, (8, 8), run)))
print(json.dumps({"pickle_bytes": size,
                  "peak_kib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss}))
"""


def bench_history(tmp: Path, frame: int = 99_999) -> dict:
    """A still at the end of the longest history (frame 99,999 of the scripted two-pass
    shaders/keyboard: 100,000 frames simulated) against frame 10, each a whole `shadertoy
    render` at 8x8 in a process of its own: the parent's peak memory should not grow with the
    history. Beside it, the request to the GL worker planned as a list of 100,000 FrameInputs
    (what the parent built before streaming) against the streamed run, each in a process of
    its own: its pickled size and the planning process's peak."""
    shader = str(ROOT / "shaders" / "keyboard")
    out: dict = {"shader": "shaders/keyboard", "frame": frame}
    for n in (10, frame):
        cmd = [sys.executable, "-c", _PEAK_RSS, "render", shader, "-o", str(tmp / "h.png"),
               "--size", "8x8", "--frame", str(n)]
        t0 = time.perf_counter()
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            return {"error": p.stderr.strip()[-2000:]}
        peak = json.loads(p.stderr.split("PEAK ", 1)[1].splitlines()[0])
        out[f"render_{n}"] = {"cli_peak_mib": peak["cli_kib"] / 1024,
                              "worker_peak_mib": peak["worker_kib"] / 1024,
                              "wall_s": time.perf_counter() - t0}
    out["cli_peak_ratio"] = (out[f"render_{frame}"]["cli_peak_mib"]
                             / out["render_10"]["cli_peak_mib"])
    for form in ("list", "run"):
        p = subprocess.run([sys.executable, "-c", _PLAN_RSS, shader, str(frame), form],
                           capture_output=True, text=True, check=True)
        got = json.loads(p.stdout)
        out[f"plan_{form}"] = {"pickle_bytes": got["pickle_bytes"],
                               "peak_mib": got["peak_kib"] / 1024}
    out["plan_peak_ratio"] = out["plan_list"]["peak_mib"] / out["plan_run"]["peak_mib"]
    out["pickle_ratio"] = out["plan_list"]["pickle_bytes"] / out["plan_run"]["pickle_bytes"]
    return out


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", type=Path)
    ap.add_argument("--skip", action="append", default=[],
                    help="overlap|ablation|startup|stages|gif|lint|video|tiles|history|farm")
    args = ap.parse_args()
    report: dict = {"cpu_count": os.cpu_count(),
                    "LP_NUM_THREADS": os.environ.get("LP_NUM_THREADS", "(default)")}
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        if "overlap" not in args.skip:
            report["overlap"] = bench_overlap(tmp)
        if "ablation" not in args.skip:
            report["ablation"] = bench_ablation()
        if "stages" not in args.skip:
            report["stages"] = bench_stages()
        if "startup" not in args.skip:
            report["startup"] = bench_startup()
        if "gif" not in args.skip:
            report["gif_encoders"] = bench_gif_encoders(tmp)
        if "video" not in args.skip:
            report["video"] = bench_video(tmp)
        if "tiles" not in args.skip:
            report["tiled_still"] = bench_tiled_still(tmp)
        if "history" not in args.skip:
            report["history"] = bench_history(tmp)
    if "lint" not in args.skip and (ROOT / "bench" / "bench_lint.py").is_file():
        from bench_lint import bench_lint

        report["lint"] = bench_lint()
    if "farm" not in args.skip:
        from bench_farm import bench_farm

        report["farm"] = bench_farm()
    print(json.dumps(report, indent=2, default=float))
    verdicts: list[bool] = []

    def bar(value: float, limit: float, below: bool = False) -> str:
        """The bar's verdict for a message, remembered for the exit status."""
        met = value < limit if below else value <= limit
        verdicts.append(met)
        return "ok" if met else f"OVER the {limit:g}x bar"

    def failed(r: dict, what: str) -> bool:
        """Whether the section ``r`` could not be measured (said, and failing the run)."""
        if "error" in r:
            verdicts.append(False)
            print(f"{what} failed: {r['error']}")
        return "error" in r

    if "overlap" in report:
        # the bars: issue 2's draw-heavy shader, issue 6's two-buffer GIF
        for name, keys in (("marcher", ("gif_ratio", "sequence_ratio")), ("blur", ("gif_ratio",))):
            r = report["overlap"][name]
            for k in keys:
                print(f"{name} {k}: {r[k]:.2f}x pure draw ({bar(r[k], 1.5)})")
    if "startup" in report:
        r = report["startup"]
        print(f"start-up, one-frame PNG: {r['ratio']:.2f}x the minimal moderngl script "
              f"({bar(r['ratio'], 1.2)}; median of "
              f"{r['pairs']} interleaved pairs)")
    if "video" in report:
        r = report["video"]
        print(f"marcher 60-frame MP4: {r['mp4_ratio']:.2f}x pure draw "
              f"({bar(r['mp4_ratio'], 1.3)}); "
              f"the GIF of the same frames {r['gif_ratio']:.2f}x")
    if "tiled_still" in report:
        r = report["tiled_still"]
        if not failed(r, "tiled still"):
            print(f"{r['size']} PNG in {r['tile']} tiles: peak {r['cli_peak_mib']:.0f} MiB "
                  f"(CLI) + {r['worker_peak_mib']:.0f} MiB (GL worker) = {r['both_ratio']:.2f}x "
                  f"its {r['rgba8_mib']:.0f} MiB of RGBA8 "
                  f"({bar(r['both_ratio'], 1.5, below=True)})")
    if "history" in report:
        r = report["history"]
        if not failed(r, "long history"):
            print(f"frame {r['frame']} of {r['shader']} (100,000 frames simulated): the CLI's "
                  f"peak {r['cli_peak_ratio']:.2f}x frame 10's "
                  f"({bar(r['cli_peak_ratio'], 1.1, below=True)}); planned "
                  f"as a list (before streaming) {r['plan_list']['peak_mib']:.0f} MiB peak and "
                  f"{r['plan_list']['pickle_bytes'] / 2 ** 20:.1f} MiB pickled, as a run "
                  f"{r['plan_run']['peak_mib']:.0f} MiB and {r['plan_run']['pickle_bytes']} "
                  f"bytes ({r['plan_peak_ratio']:.2f}x, {r['pickle_ratio']:.0f}x)")
    if "lint" in report:
        r = report["lint"]
        print(f"lint 100 shaders: {r['ratio']:.2f}x glslangValidator alone "
              f"({bar(r['ratio'], 1.5)})")
    if "farm" in report:
        r = report["farm"]
        c, w = r["command"], r["warm"]
        verdicts.append(bool(r["identical_output"]))
        print(f"farm, {r['frames']} frames, the whole command with --workers 1: "
              f"{r['overhead_ratio']:.2f}x the one-process command "
              f"({bar(r['overhead_ratio'], 1.15)}; median of "
              f"{c['pairs']} interleaved pairs, {c['workers1_vs_single_range'][0]:.2f}x to "
              f"{c['workers1_vs_single_range'][1]:.2f}x; load average "
              f"{c['loadavg_before_after'][0][0]} -> {c['loadavg_before_after'][1][0]}; "
              f"CPU time {c['workers1_vs_single_cpu']:.2f}x); --workers 2 {c['workers2_vs_workers1']:.2f}x --workers 1")
        print(f"farm, warm clusters: one worker process {w['one_worker_process_vs_single']:.2f}x "
              "one process; two 1-thread workers against one 2-thread worker: "
              f"{w['two_workers_1_thread_vs_one_worker_2_threads']:.2f}x the time")
    if args.json:
        args.json.write_text(json.dumps(report, indent=2, default=float))
    return 0 if all(verdicts) else 1


if __name__ == "__main__":
    sys.exit(main())
