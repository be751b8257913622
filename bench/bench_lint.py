"""Linting 100 shaders against glslangValidator alone on the same 100 pre-assembled sources.

Both sides are measured in one run, interleaved, best of ``REPEATS`` each (the machines are
shared and noisy):

- ``glslang_s``: one ``glslangValidator`` process given all 100 assembled sources (the cheapest
  way to run it; one process per source is reported too, as ``glslang_per_file_s``);
- ``lint_s``: :func:`shadertoy_cli.lint.engine.lint_paths` on the folder holding the 100 shader files:
  reading, site checks, assembly, glslang and mapping the messages back;
- ``lint_cli_s``: the whole ``shadertoy lint`` process, interpreter start-up included.

The bar: ``ratio = lint_s / glslang_s`` at most 1.5.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHADERS = 100
REPEATS = 15
BAR = 1.5


def _sources() -> list[tuple[str, str]]:
    """(name, code) of single-pass shaders: the chapters, shaders/ and the lint corpus's good
    shaders, repeated to 100 (each copy made distinct by a comment, so nothing is cached)."""
    files = sorted(ROOT.glob("chapters/*/image.glsl")) + sorted(ROOT.glob("shaders/*.glsl"))
    files += sorted((ROOT / "tests" / "lint_corpus" / "good").glob("*.glsl"))
    codes = [f.read_text(encoding="utf-8") for f in files]
    return [(f"s{i:03d}.glsl", f"// copy {i}\n" + codes[i % len(codes)]) for i in range(SHADERS)]


def bench_lint(repeats: int = REPEATS) -> dict:
    from shadertoy_cli.lint import glslang
    from shadertoy_cli.lint import engine as lint
    from shadertoy_cli.shader import Shader
    from shadertoy_cli.source import assemble

    validator = glslang.find_validator()
    with tempfile.TemporaryDirectory(prefix="bench-lint-") as d:
        tmp = Path(d)
        src = tmp / "shaders"
        asm = tmp / "assembled"
        src.mkdir()
        asm.mkdir()
        for name, code in _sources():
            (src / name).write_text(code, encoding="utf-8")
            a = assemble(Shader.from_code(code, name).image, zero_init=False)
            (asm / name.replace(".glsl", ".frag")).write_text(a.source, encoding="utf-8")
        frags = sorted(p.name for p in asm.iterdir())

        def baseline() -> float:
            t0 = time.perf_counter()
            subprocess.run([validator.path, *frags], cwd=asm, capture_output=True)
            return time.perf_counter() - t0

        def per_file() -> float:
            t0 = time.perf_counter()
            for f in frags:
                subprocess.run([validator.path, f], cwd=asm, capture_output=True)
            return time.perf_counter() - t0

        def lint_once() -> float:
            t0 = time.perf_counter()
            result = lint.lint_paths([str(src)])
            dt = time.perf_counter() - t0
            assert result.shaders == SHADERS and result.errors == 0, result.diagnostics[:3]
            return dt

        def lint_cli() -> float:
            t0 = time.perf_counter()
            p = subprocess.run([sys.executable, "-m", "shadertoy_cli", "lint", str(src)],
                               capture_output=True, text=True)
            dt = time.perf_counter() - t0
            assert p.returncode == 0, p.stderr
            return dt

        lint_once()  # warm the file cache and the validator probe
        base, lnt, cli = [], [], []
        for _ in range(repeats):
            base.append(baseline())
            lnt.append(lint_once())
            cli.append(lint_cli())
        out = {
            "shaders": SHADERS,
            "cpu_count": os.cpu_count(),
            "glslang_s": min(base),
            "glslang_per_file_s": per_file(),
            "lint_s": min(lnt),
            "lint_cli_s": min(cli),
        }
    out["ratio"] = out["lint_s"] / out["glslang_s"]
    out["cli_ratio"] = out["lint_cli_s"] / out["glslang_s"]
    out["bar"] = BAR
    out["ok"] = out["ratio"] <= BAR
    return out


if __name__ == "__main__":
    r = bench_lint()
    print(json.dumps(r, indent=2))
    verdict = "ok" if r["ok"] else f"OVER the {BAR}x bar"
    print(f"lint of {r['shaders']} shaders: {r['lint_s']:.3f} s; glslangValidator alone: "
          f"{r['glslang_s']:.3f} s; ratio {r['ratio']:.2f}x ({verdict})")
    sys.exit(0 if r["ok"] else 1)
