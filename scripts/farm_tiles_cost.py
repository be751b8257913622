"""What a farm's tile costs: one still of the draw-heavy shader on a local cluster already
started, drawn as one task, in the farm's own bands, and in many small tiles; the single-process
render beside them. The cost of a tile beyond its pixels is the difference between the many
small tiles and the few bands, per tile added. docs/scaling.md reports it.

    .venv/bin/python scripts/farm_tiles_cost.py [--size 1920x1080] [--workers 2] [--runs 3]

Rounds are interleaved (one of each, then again) and the best of each kind is shown, since
other tenants' load drifts; every output is checked byte for byte against the first.
"""

from __future__ import annotations

import argparse
import logging
import os
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHADER = ROOT / "shaders" / "marcher.glsl"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--small", default="240x135", help="the many small tiles, WxH")
    args = ap.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))
    small = tuple(int(v) for v in args.small.split("x"))
    assert len(size) == 2 and len(small) == 2

    import distributed

    from shadertoy_cli.farm import plan
    from shadertoy_cli.render import tiles
    from shadertoy_cli.render.job import RenderJob
    from shadertoy_cli.render.runner import run_render
    from shadertoy_cli.shader import load_shader

    threads = str(max(1, (os.cpu_count() or 1) // args.workers))
    opts = plan.RenderOptions()
    band = plan.auto_tile(load_shader(str(SHADER)), size, opts, args.workers)
    assert band is not None, f"{args.size} is below the farm's own tiling"
    counts = {"bands": sum(map(len, tiles.plan_tiles(size, band))),
              "small": sum(map(len, tiles.plan_tiles(size, small)))}
    best: dict[str, float] = {}
    with distributed.LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                  silence_logs=logging.CRITICAL,
                                  env={"LP_NUM_THREADS": threads}) as cluster, \
            tempfile.TemporaryDirectory() as tmp:
        address = cluster.scheduler_address
        kinds = {
            "one process": dict(),
            "farm, one task": dict(cluster=address),
            f"farm, {counts['bands']} bands of {band[0]}x{band[1]}": dict(cluster=address),
            f"farm, {counts['small']} tiles of {small[0]}x{small[1]}": dict(cluster=address,
                                                                         tile=small),
        }
        first: bytes | None = None
        for r in range(args.runs + 1):  # round 0 warms every worker and cache up
            for i, (name, kw) in enumerate(kinds.items()):
                out = Path(tmp) / f"{i}.png"
                saved = plan.AUTO_TILE_PIXELS
                if name == "farm, one task":
                    plan.AUTO_TILE_PIXELS = 1 << 62
                t0 = time.perf_counter()
                try:
                    run_render(RenderJob(str(SHADER), str(out), size=size, time=1.0, **kw))
                finally:
                    plan.AUTO_TILE_PIXELS = saved
                dt = time.perf_counter() - t0
                if "tile" not in kw:  # streamed by rows, a --tile file differs in its bytes
                    data = out.read_bytes()
                    first = first or data
                    assert data == first, f"{name}: not the bytes of the others"
                if r:
                    best[name] = min(best.get(name, dt), dt)
    print(f"{args.size}, {SHADER.name}, {args.workers} workers with LP_NUM_THREADS={threads}, "
          f"best of {args.runs} (s), load {os.getloadavg()[0]:.1f}:")
    for name, s in best.items():
        print(f"  {name:<36} {s:7.3f}")
    names = list(best)
    extra = counts["small"] - counts["bands"]
    per = (best[names[3]] - best[names[2]]) / extra
    print(f"  per tile beyond its pixels: {1000 * per:.1f} ms "
          f"(({best[names[3]]:.3f} - {best[names[2]]:.3f}) s / {extra} tiles more)")


if __name__ == "__main__":
    main()
