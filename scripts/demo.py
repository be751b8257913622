"""`make demo`: render every tutorial chapter to out/ as a PNG still and a GIF, printing paths.

Falls back to the example shaders in shaders/ when there are no chapters.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from shadertoy_cli.chapters import list_chapters
from shadertoy_cli.errors import ShadertoyError
from shadertoy_cli.render.job import RenderJob
from shadertoy_cli.render.runner import run_render


def main(out: Path) -> int:
    out.mkdir(parents=True, exist_ok=True)
    targets = [(ch.path.name, str(ch.path)) for ch in list_chapters()]
    if not targets:
        targets = [(p.stem, str(p)) for p in sorted(Path("shaders").glob("*.glsl"))]
    for name, shader in targets:
        t0 = time.perf_counter()
        try:
            for suffix in ("png", "gif"):
                for path in run_render(RenderJob(shader=shader, output=str(out / f"{name}.{suffix}"))):
                    print(path)
        except ShadertoyError as e:
            print(e, file=sys.stderr)
            return 1
        print(f"  ({name}: {time.perf_counter() - t0:.1f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else "out")))
