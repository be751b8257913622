"""The render farm's costs, as ratios measured in one run (`make bench`; `--skip farm` leaves it
out). docs/scaling.md reports and uses them.

1. Overhead, the bar: the whole `shadertoy render ... --workers 1` command (120 frames of the
   draw-heavy shaders/marcher.glsl, 640x360, PNG sequence; Dask imported, the local cluster
   started and stopped) against the same command without it, as processes, in interleaved
   pairs: the median of the pairs' ratios, since other tenants' load drifts. The bar is 1.15x,
   on wall time; the CPU time's ratio (every process of the command) is printed beside it.
   `--workers 2` runs in the same rounds.
2. Warm clusters (already started, as `--cluster` finds one): one worker process against one
   process; on this machine's two cores, two workers with one llvmpipe thread each
   (LP_NUM_THREADS=1) against one worker with two threads.
3. Per-frame costs: the draw and readback in a worker, the transfer of a frame from a worker
   to the client (as pixels, and as the PNG file a worker encodes for a sequence), the PNG and
   GIF encodes; and the bytes a frame is.
"""

from __future__ import annotations

import logging
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHADER = ROOT / "shaders" / "marcher.glsl"
SIZE = (640, 360)
FRAMES = 120


def _cluster(workers: int, threads: str | None):
    import distributed

    env = {"LP_NUM_THREADS": threads} if threads else {}
    return distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                    host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                    silence_logs=logging.CRITICAL, env=env)


def _render(out: Path, **farm) -> float:
    from shadertoy_cli.render.job import RenderJob
    from shadertoy_cli.render.runner import run_render

    for p in out.glob("*.png"):
        p.unlink()
    t0 = time.perf_counter()
    run_render(RenderJob(str(SHADER), str(out / "%04d.png"), size=SIZE, frames=FRAMES, **farm))
    return time.perf_counter() - t0


def _costs(address: str) -> dict:
    """Per frame: draw and readback in a worker, transfer to the client, encodes here."""
    import distributed
    import numpy as np

    from shadertoy_cli.farm.plan import RenderOptions, plan
    from shadertoy_cli.farm.tasks import render_chunk
    from shadertoy_cli.frame import timeline
    from shadertoy_cli.media import output
    from shadertoy_cli.render.plan import FrameRun
    from shadertoy_cli.shader import load_shader

    shader = load_shader(SHADER)
    frames = timeline(count=16, fps=30.0)
    opts = RenderOptions(timeout=60.0, compile_timeout=60.0)
    run = FrameRun.listed(frames)
    raw = plan(shader, SIZE, run, opts, workers=1, chunk=16).chunks[0]
    png = plan(shader, SIZE, run, opts, workers=1, chunk=16,
               encode=".png").chunks[0]

    def transfer(client, chunk, name: str):
        best = None
        for rep in range(3):
            fut = client.submit(render_chunk, chunk, key=f"bench-{name}-{rep}")
            while not fut.done():  # rendered and held by the worker: what follows is transfer
                time.sleep(0.01)
            t0 = time.perf_counter()
            res = fut.result()
            dt = (time.perf_counter() - t0) / 16
            del fut
            if best is None or dt < best[0]:
                best = (dt, res)
        return best

    with distributed.Client(address, set_as_default=False, direct_to_workers=True) as client:
        transfer_png, encoded = transfer(client, png, "png")
        transfer_raw, res = transfer(client, raw, "raw")
    transfer = transfer_raw
    arrs = res.frames
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        for i, a in enumerate(arrs):
            output.write_still(f"{d}/{i}.png", a, fast=True)
        png_s = (time.perf_counter() - t0) / len(arrs)
    t0 = time.perf_counter()
    for a in arrs:
        output.gif_frame_bytes(output.quantize_frame(a), delay_ms=30)
    gif = (time.perf_counter() - t0) / len(arrs)
    s = res.stats
    return {"draw_ms": 1000 * s.draw_s / 16, "readback_ms": 1000 * s.readback_s / 16,
            "compile_ms": 1000 * s.compile_s,
            "transfer_ms": 1000 * transfer, "png_encode_ms": 1000 * png_s,
            "transfer_png_ms": 1000 * transfer_png,
            "png_bytes_per_frame": sum(len(b) for b in encoded.frames) / len(encoded.frames),
            "gif_encode_ms": 1000 * gif, "bytes_per_frame": int(np.asarray(arrs[0]).nbytes)}


def _command(args: list[str], env: dict[str, str]) -> tuple[float, float]:
    """The command's wall time, and its CPU time: the user's plus the system's of it and every
    process it waited for (its GL worker), which other tenants' load sways less."""
    shadertoy = str(Path(sys.executable).parent / "shadertoy")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([shadertoy, *args], check=True, capture_output=True, env=env)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _median_ratio(runs: dict[str, list[float]], a: str, b: str) -> float:
    """The median of the interleaved rounds' ratios a/b."""
    return statistics.median(x / y for x, y in zip(runs[a], runs[b]))


def _load() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]


def bench_commands(tmp: Path, pairs: int = 7) -> dict:
    """The whole commands, in interleaved rounds (one process, --workers 1, --workers 2)."""
    env = dict(os.environ)
    # as an installed package runs: its modules' bytecode cached (the warm-up round writes it)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    base = ["render", str(SHADER), "--size", f"{SIZE[0]}x{SIZE[1]}", "--frames", str(FRAMES)]
    variants = {"single": [], "workers1": ["--workers", "1"], "workers2": ["--workers", "2"]}
    runs: dict[str, list[float]] = {k: [] for k in variants}
    cpu: dict[str, list[float]] = {k: [] for k in variants}
    load = [_load()]
    for rnd in range(pairs + 1):  # the first round warms the page cache and bytecode
        for name, extra in variants.items():
            out = tmp / f"cmd-{name}"
            out.mkdir(exist_ok=True)
            for p in out.glob("*.png"):
                p.unlink()
            dt, cpu_s = _command(base + ["-o", str(out / "%04d.png")] + extra, env)
            if rnd:
                runs[name].append(dt)
                cpu[name].append(cpu_s)
    load.append(_load())
    same = all(frames == _frames(tmp / "cmd-single") for frames in
               (_frames(tmp / "cmd-workers1"), _frames(tmp / "cmd-workers2")))
    return {"runs_s": runs, "median_s": {k: statistics.median(v) for k, v in runs.items()},
            "pairs": pairs, "loadavg_before_after": load, "identical_output": same,
            "workers1_vs_single": _median_ratio(runs, "workers1", "single"),
            "workers1_vs_single_range": [min(x / y for x, y in zip(runs["workers1"],
                                                                    runs["single"])),
                                         max(x / y for x, y in zip(runs["workers1"],
                                                                   runs["single"]))],
            "workers2_vs_workers1": _median_ratio(runs, "workers2", "workers1"),
            "cpu_s": cpu, "workers1_vs_single_cpu": _median_ratio(cpu, "workers1", "single")}


def _frames(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.glob("*.png"))}


def bench_farm(reps: int = 5, pairs: int = 7) -> dict:
    import distributed  # noqa: F401  (the [cluster] extra)

    out: dict = {"frames": FRAMES, "size": f"{SIZE[0]}x{SIZE[1]}", "shader": SHADER.name}
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        out["command"] = bench_commands(tmp, pairs)
        out["overhead_ratio"] = out["command"]["workers1_vs_single"]
        out["identical_output"] = out["command"]["identical_output"]
        with _cluster(1, None) as one, _cluster(2, "1") as two:
            for name in ("single", "w1", "w2"):
                (tmp / name).mkdir()
            runs: dict[str, list[float]] = {"single": [], "workers1": [], "workers2": []}
            # warm: the single process's GL worker, each Dask worker's GL worker
            _render(tmp / "single")
            _render(tmp / "w1", cluster=one.scheduler_address)
            _render(tmp / "w2", cluster=two.scheduler_address)
            load = [_load()]
            for _ in range(reps):  # interleaved, so drift in the machine's load hits all alike
                runs["single"].append(_render(tmp / "single"))
                runs["workers1"].append(_render(tmp / "w1", cluster=one.scheduler_address))
                runs["workers2"].append(_render(tmp / "w2", cluster=two.scheduler_address))
            load.append(_load())
            same = all(_frames(tmp / "single") == _frames(tmp / n) for n in ("w1", "w2"))
            out["warm"] = {
                "seconds": {k: min(v) for k, v in runs.items()}, "runs_s": runs,
                "loadavg_before_after": load, "identical_output": same,
                "one_worker_process_vs_single": _median_ratio(runs, "workers1", "single"),
                "two_workers_1_thread_vs_one_worker_2_threads": _median_ratio(
                    runs, "workers2", "workers1"),
            }
            out["identical_output"] &= same
            out["costs"] = _costs(one.scheduler_address)
    return out


if __name__ == "__main__":
    import json

    print(json.dumps(bench_farm(), indent=2, default=float))
