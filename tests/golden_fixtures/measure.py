"""Measure the golden metrics that pick the default tolerances (the tables in docs/golden.md).

    .venv/bin/python tests/golden_fixtures/measure.py [--size 320x180] [CHAPTER...]

For every chapter and each of its [golden] times it renders the chapter as it is, then:
  - the same again, and with LP_NUM_THREADS=1, LP_NUM_THREADS=8 and LP_NATIVE_VECTOR_WIDTH=128
    (llvmpipe on one thread, on more threads than cores, and as on a CPU with 128-bit vectors
    only), each in its own `shadertoy render` process so the variable reaches the GL worker;
  - the stand-ins for another build's rounding and the small real changes of mutations.py
    (on the shader's source, rendered in memory) and one frame later (iTime + 1/60).
and prints each comparison's metrics and whether the default Tolerance passes it.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path.insert(0, str(ROOT))

from shadertoy_cli.golden import compare  # noqa: E402

from shadertoy_cli.media import output

from shadertoy_cli.render import api as render
from shadertoy_cli.chapters import list_chapters  # noqa: E402
from shadertoy_cli.frame import single_frame  # noqa: E402
from shadertoy_cli.shader import Shader, load_shader  # noqa: E402

spec = importlib.util.spec_from_file_location("mutations", HERE / "mutations.py")
mutations = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mutations)  # type: ignore[union-attr]

ENV_VARIANTS = {"again": {}, "LP_NUM_THREADS=1": {"LP_NUM_THREADS": "1"},
                "LP_NUM_THREADS=8": {"LP_NUM_THREADS": "8"},
                "LP_NATIVE_VECTOR_WIDTH=128": {"LP_NATIVE_VECTOR_WIDTH": "128"}}


def cli_render(folder: Path, size: tuple[int, int], t: float, env: dict, dest: Path):
    exe = ROOT / ".venv" / "bin" / "shadertoy"
    subprocess.run([str(exe), "render", str(folder), "--size", f"{size[0]}x{size[1]}",
                    "--time", repr(t), "-o", str(dest)], check=True,
                   env={**os.environ, **env}, capture_output=True)
    return output.read_image(dest)


def row(label: str, m: compare.Metrics, ok: bool) -> str:
    return (f"| {label} | {m.max_abs} | {m.rmse:.3f} | {m.fraction * 100:.3f}% | "
            f"{m.flip_mean:.5f} | {'pass' if ok else 'FAIL'} |")


def main(argv: list[str]) -> int:
    size = (320, 180)
    names = []
    it = iter(argv)
    for a in it:
        if a == "--size":
            w, h = next(it).split("x")
            size = (int(w), int(h))
        else:
            names.append(a)
    tol = compare.Tolerance()
    print(f"default tolerance: {tol}\nsize {size[0]}x{size[1]}\n")
    print(f"| chapter, iTime: variant | max_abs | rmse | differing (>{tol.threshold:g}) | "
          "FLIP mean | default |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for ch in list_chapters():
            if names and ch.path.name not in names and ch.number not in names:
                continue
            shader = load_shader(str(ch.path))
            code = shader.image.code
            times = [float(t) for t in ch.golden.get("times", [0.5, 2.0])]
            for t in times:
                base = render.render_frame(shader, size, single_frame(time=t))
                variants: dict[str, object] = {}
                for label, env in ENV_VARIANTS.items():
                    variants[label] = cli_render(ch.path, size, t, env, tmp / "v.png")
                for label, fn in {**mutations.SOURCE_NOISE, **mutations.SOURCE_MUTATIONS}.items():
                    changed = fn(code)
                    if changed is None:
                        continue
                    s = Shader.from_code(changed, str(ch.image))
                    variants[label] = render.render_frame(s, size, single_frame(time=t))
                variants["1 frame later"] = render.render_frame(
                    shader, size, single_frame(time=t + 1 / 60))
                for label, arr in variants.items():
                    c = compare.compare(base, arr, tol)
                    print(row(f"{ch.path.name} t={t:g}: {label}", c.metrics, c.passed),
                          flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
