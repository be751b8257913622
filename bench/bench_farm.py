"""The render farm's costs, as ratios measured in one run (`make bench`; `--skip farm` leaves it
out). docs/scaling.md reports and uses them.

1. Overhead: 120 frames of the draw-heavy shader (shaders/marcher.glsl, 640x360, PNG sequence)
   through a one-worker local cluster against the single-process render, both warm (the
   cluster already started, as `--cluster` finds it), in interleaved runs: the median of the
   runs' ratios, since other tenants' load drifts. The bar is 1.15x. The whole command with
   `--workers 1` (starting and stopping the cluster) is timed too.
2. On this machine's two cores: two workers with one llvmpipe thread each
   (LP_NUM_THREADS=1) against one worker with two threads.
3. Per-frame costs: the draw and readback in a worker, the transfer of a frame from a worker
   to the client (as pixels, and as the PNG file a worker encodes for a sequence), the PNG and
   GIF encodes; and the bytes a frame is.
"""

from __future__ import annotations

import logging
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
    from shadertoy_cli.render.job import RenderJob, run_render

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


def _command(args: list[str]) -> float:
    shadertoy = str(Path(sys.executable).parent / "shadertoy")
    t0 = time.perf_counter()
    subprocess.run([shadertoy, *args], check=True, capture_output=True)
    return time.perf_counter() - t0


def bench_farm(reps: int = 5) -> dict:
    import distributed  # noqa: F401  (the [cluster] extra)

    out: dict = {"frames": FRAMES, "size": f"{SIZE[0]}x{SIZE[1]}", "shader": SHADER.name}
    with tempfile.TemporaryDirectory() as d, _cluster(1, None) as one, \
            _cluster(2, "1") as two:
        tmp = Path(d)
        for name in ("single", "w1", "w2"):
            (tmp / name).mkdir()
        runs: dict[str, list[float]] = {"single": [], "workers1": [], "workers2": []}
        # warm: the single process's GL worker, each Dask worker's GL worker
        _render(tmp / "single")
        _render(tmp / "w1", cluster=one.scheduler_address)
        _render(tmp / "w2", cluster=two.scheduler_address)
        for _ in range(reps):  # interleaved, so drift in the machine's load hits all alike
            runs["single"].append(_render(tmp / "single"))
            runs["workers1"].append(_render(tmp / "w1", cluster=one.scheduler_address))
            runs["workers2"].append(_render(tmp / "w2", cluster=two.scheduler_address))
        same = all((tmp / "single" / p.name).read_bytes() == p.read_bytes()
                   for p in (tmp / "w2").glob("*.png"))
        # the median of each interleaved run's ratio: other tenants' load drifts between runs
        def ratio(a: str, b: str) -> float:
            return statistics.median(x / y for x, y in zip(runs[a], runs[b]))

        out.update({
            "seconds": {k: min(v) for k, v in runs.items()}, "runs_s": runs,
            "identical_output": same,
            "overhead_ratio": ratio("workers1", "single"),
            "two_workers_1_thread_vs_one_worker_2_threads": ratio("workers2", "workers1"),
            "costs": _costs(one.scheduler_address),
        })
        # the whole command: starting and stopping a local cluster included
        args = ["render", str(SHADER), "-o", str(tmp / "single" / "%04d.png"),
                "--size", f"{SIZE[0]}x{SIZE[1]}", "--frames", str(FRAMES)]
        cmd: dict[str, list[float]] = {"single": [], "workers1": []}
        for _ in range(3):
            cmd["single"].append(_command(args))
            cmd["workers1"].append(_command(args + ["--workers", "1"]))
        out["command_s"] = cmd
        out["command_ratio"] = statistics.median(
            w / s for w, s in zip(cmd["workers1"], cmd["single"]))
    return out


if __name__ == "__main__":
    import json

    print(json.dumps(bench_farm(), indent=2, default=float))
