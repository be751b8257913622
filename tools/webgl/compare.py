"""Agreement of shadertoy-cli with a real browser's WebGL2 (Chromium, ANGLE on SwiftShader).

    .venv/bin/python tools/webgl/compare.py [--size 320x180] [--out out/webgl] [--only render|zero|lint]

(a) render: every chapter and shaders/*.glsl at its still time, in WebGL2 and with our
    ``render_frame`` (zero_init=True); max abs diff, RMSE (0-255), % of pixels off by > 2/255;
    side-by-side PNGs (ours | WebGL2 | |diff| x 16) in out/webgl/.
(b) zero: size-coded shaders that read uninitialised locals, ours with zero_init=True and
    zero_init=False against WebGL2.
(d) probes: every probe WebGL2 compiles, rendered here too at 64x36 and compared.
(e) passes: every shader folder under shaders/ and tools/webgl/multipass/ (probes of the site's
    pass semantics), frames 1, 10, 60, against the site's player in WebGL2 (player.js): PSNR
    per frame (tools/webgl/passes.py).
(f) sound: the same folders' Sound pass, our WAV export against the site's, sample by sample.
(c) lint: every entry of tests/lint_corpus/{good,broken} and tools/webgl/probes, each pass
    assembled as lint assembles it, compiled (and linked) in WebGL2; the verdict and the first
    error's (file, line), mapped with ``Assembled.locate``, against `shadertoy lint --format json`.

Exit status 1 when any shader disagrees beyond what section 8 of SHADERTOY.md allows (listed in
KNOWN below with the reason and a looser bound), or any verdict or first-error line differs.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import re
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(ROOT))

from browser import WebGL, uniforms_js  # noqa: E402
import passes  # noqa: E402
from pictures import save_side_by_side  # noqa: E402

from shadertoy_cli.lint import engine as lint  # noqa: E402
from shadertoy_cli.chapters import list_chapters  # noqa: E402
from shadertoy_cli.errors import Diagnostic  # noqa: E402
from shadertoy_cli.frame import FrameInputs, single_frame  # noqa: E402
from shadertoy_cli.passes import PassKind  # noqa: E402
from shadertoy_cli.render.api import render_frame  # noqa: E402
from shadertoy_cli.shader import Shader, load_folder, read_source  # noqa: E402
from shadertoy_cli.source import Assembled, assemble  # noqa: E402

HERE = Path(__file__).resolve().parent
#: a pixel "differs" when a channel is off by more than this (of 255)
PIXEL_TOL = 2
#: a shader that does not amplify rounding agrees when at most this % of pixels differ ...
MAX_BAD_PCT = 0.5
#: ... and none by more than this (of 255)
MAX_ABS = 64

#: Shaders that amplify rounding (SHADERTOY.md section 8) or hit a SwiftShader defect, with the
#: reason and a looser bound they must still meet: (reason, max % of pixels off by > 2/255,
#: max abs diff). Measured and analysed in docs/webgl-agreement.md.
KNOWN: dict[str, tuple[str, float, int]] = {
    "10-fractals": ("Menger sponge: mod() walls; a last-bit difference in the ray position flips "
                    "hit/miss at hole edges (the differing pixels are isolated, on edges)", 2.0, 255),
    "11-noise": ("the same sponge (mod() walls) under fbm marble: edge pixels flip", 2.0, 255),
    "corpus-overloads": ("fract(sin(n) * 43758.5453) grain: sin of a large argument differs in "
                         "its last bits between any two GPUs; the grain is 0.05 strong", 100.0, 16),
    "corpus-sizecoded": ("SwiftShader's tanh(x) is NaN for x > ~89 (e^2x overflows), so "
                         "tanh(O*O) of the glow's hot pixels reads 0 in WebGL2 here; a real GPU "
                         "and llvmpipe give 1. With tanh(min(O*O, 80.)) it matches (max 5)",
                         3.0, 255),
    "probe-div_zero_const": ("integer division by zero is undefined in GLSL ES 3.00 (section "
                             "5.9): ANGLE folds the constant 1/0 to INT_MAX, Mesa to 0; a shader "
                             "relying on either is wrong everywhere; not emulated", 100.0, 255),
}


# --- (a) renders --------------------------------------------------------------------------

@dataclass
class Cmp:
    name: str
    time: float
    max_abs: int
    rmse: float
    bad_pct: float
    ms_ours: float
    ms_webgl: float
    #: % of the differing pixels that sit on an edge (3x3 range > EDGE in either image)
    at_edge: float = 0.0
    note: str = ""
    ok: bool = True
    psnr: float = math.inf


EDGE = 48


def local_range(a: np.ndarray) -> np.ndarray:
    """Per pixel, the largest channel range over its 3x3 neighbourhood."""
    x = np.pad(a[..., :3].astype(np.int16), ((1, 1), (1, 1), (0, 0)), mode="edge")
    h, w = a.shape[:2]
    win = [x[i:i + h, j:j + w] for i in range(3) for j in range(3)]
    return (np.max(win, axis=0) - np.min(win, axis=0)).max(axis=2)


def metrics(a: np.ndarray, b: np.ndarray) -> tuple[int, float, float, float]:
    d = np.abs(a.astype(np.int16) - b.astype(np.int16))
    bad = d.max(axis=2) > PIXEL_TOL
    edge = (local_range(a) > EDGE) | (local_range(b) > EDGE)
    at_edge = float(100.0 * np.mean(edge[bad])) if bad.any() else 0.0
    return (int(d.max()), float(np.sqrt(np.mean(d.astype(np.float64) ** 2))),
            float(100.0 * np.mean(bad)), at_edge)


def site_source(asm: Assembled) -> str:
    """The assembled source as the site would send it: the user's file with its own line
    endings (read_source and assemble make CR and CRLF into LF; ANGLE must see the original
    to show that it counts lines the same way)."""
    seg = asm.segments[-1]
    p = Path(seg.path)
    if not p.is_file():
        return asm.source
    raw = p.read_bytes().decode("utf-8")
    if "\r" not in raw:
        return asm.source
    lines = asm.source.split("\n")
    head = "\n".join(lines[:seg.first_line - 1]) + "\n"
    return head + raw + ("" if raw.endswith(("\n", "\r")) else "\n")


def webgl_render(wg: WebGL, shader: Shader, size: tuple[int, int], inputs: FrameInputs):
    w, h = size
    asm = assemble(shader.image, shader.common, zero_init=False)  # ANGLE zero-inits by itself
    t0 = time.perf_counter()
    r = wg.run(site_source(asm), w, h, uniforms_js(inputs, w, h, PassKind.IMAGE), timeout=300)
    ms = (time.perf_counter() - t0) * 1000
    if not (r.compile_ok and r.link_ok) or r.pixels is None:
        raise RuntimeError(f"WebGL2 failed: {r.compile_log or r.link_log or r.gl_error}")
    if r.gl_error or r.context_lost:
        raise RuntimeError(f"WebGL2 gl error {r.gl_error:#x}, context lost {r.context_lost}")
    return r.pixels, ms


def compare_one(wg: WebGL, name: str, shader: Shader, t: float | FrameInputs,
                size: tuple[int, int], out: Path, zero_init: bool = True, tag: str = "") -> Cmp:
    inputs = t if isinstance(t, FrameInputs) else single_frame(time=t)
    t = inputs.time
    t0 = time.perf_counter()
    ours = render_frame(shader, size, inputs, zero_init=zero_init)
    ms_ours = (time.perf_counter() - t0) * 1000
    theirs, ms_webgl = webgl_render(wg, shader, size, inputs)
    mx, rmse, bad, at_edge = metrics(ours, theirs)
    save_side_by_side(out / f"{name}{tag}.png", ours, theirs)
    return Cmp(name + tag, t, mx, rmse, bad, ms_ours, ms_webgl, at_edge,
               psnr=passes.psnr(ours, theirs))


def render_targets() -> list[tuple[str, Shader, float]]:
    out = []
    for ch in list_chapters():
        out.append((ch.path.name, load_folder(ch.path), ch.still_time))
    import tomllib

    golden = tomllib.loads((ROOT / "shaders" / "golden.toml").read_text())
    times = {c["shader"]: c.get("times", [0.0])[-1] for c in golden.get("case", [])}
    for f in sorted((ROOT / "shaders").glob("*.glsl")):
        t = float(times.get(f.name, 2.0))
        out.append((f"shaders-{f.stem}", Shader.from_code(read_source(f), str(f)), t))
    # the lint corpus's good single-file shaders (Image only, no channels) at iTime = 1
    for f in sorted((ROOT / "tests" / "lint_corpus" / "good").glob("*.glsl")):
        out.append((f"corpus-{f.stem}", Shader.from_code(read_source(f), str(f)), 1.0))
    # every uniform, with inputs that are not the defaults
    f = HERE / "uniforms.glsl"
    out.append(("uniforms", Shader.from_code(read_source(f), str(f)), UNIFORM_INPUTS))
    return out


UNIFORM_INPUTS = FrameInputs(time=3.7, frame=222, fps=30.0, mouse=(123.5, 45.25, -123.5, -45.25),
                             date=datetime.datetime(2024, 7, 19, 21, 33, 5, 250000))


def part_render(wg: WebGL, size, out: Path) -> list[Cmp]:
    rows = []
    for name, sh, t in render_targets():
        if passes.MATCH not in name:
            continue
        c = compare_one(wg, name, sh, t, size, out)
        judge(c)
        rows.append(c)
        print_row(c, flush=True)
    return rows


def judge(c: Cmp) -> None:
    """ok when close (MAX_BAD_PCT, MAX_ABS); a KNOWN shader is ok within its own bounds."""
    if c.bad_pct <= MAX_BAD_PCT and c.max_abs <= MAX_ABS:
        c.ok = True
    elif c.name in KNOWN:
        reason, pct, mx = KNOWN[c.name]
        c.ok = c.bad_pct <= pct and c.max_abs <= mx
        c.note = ("known: " if c.ok else f"WORSE THAN KNOWN ({pct}%, {mx}): ") + reason
    else:
        c.ok = False
        c.note = c.note or "DISAGREES"


HEAD = (f"{'shader':<34}{'iTime':>6}{'max':>5}{'RMSE':>8}{'PSNR':>6}{'>2/255':>9}{'@edge':>7}"
        f"{'ours ms':>9}{'webgl ms':>9}  verdict")


def print_row(c: Cmp, flush: bool = False) -> None:
    print(f"{c.name:<34}{c.time:>6g}{c.max_abs:>5}{c.rmse:>8.3f}{passes._fmt_psnr(c.psnr):>6}"
          f"{c.bad_pct:>8.2f}%"
          f"{c.at_edge:>6.0f}%{c.ms_ours:>9.0f}{c.ms_webgl:>9.0f}  {'ok' if c.ok else 'FAIL'} {c.note}",
          flush=flush)


# --- (b) zero-initialised locals ----------------------------------------------------------

def part_zero(wg: WebGL, size, out: Path) -> list[Cmp]:
    rows = []
    for f in sorted((HERE / "shaders").glob("*.glsl")):
        sh = Shader.from_code(read_source(f), str(f))
        c = compare_one(wg, f.stem, sh, 1.0, size, out, zero_init=True, tag="+zero_init")
        judge(c)
        rows.append(c)
        print_row(c, flush=True)
        c = compare_one(wg, f.stem, sh, 1.0, size, out, zero_init=False, tag="-zero_init")
        # without zero-init a desktop driver may or may not match: reported, never failing
        c.note = "no zero-init (informative)"
        c.ok = True
        rows.append(c)
        print_row(c, flush=True)
    return rows


# --- (d) probes that WebGL2 compiles, rendered ---------------------------------------------

#: compile-only probes: ANGLE zero-fills the 64 KiB array for every pixel (~40 s in
#: SwiftShader); a uniform block with no buffer bound cannot be drawn in WebGL2
SKIP_RENDER = {"local_array_limit_ok", "zero_uniform_block"}


def part_probes(wg: WebGL, out: Path, size=(64, 36)) -> list[Cmp]:
    """Every probe WebGL2 compiles must render here too, and alike (64x36, iTime=1)."""
    from shadertoy_cli.errors import ShadertoyError

    rows = []
    for f in sorted((HERE / "probes").glob("*.glsl")):
        if passes.MATCH not in f.stem:
            continue
        sh = Shader.from_code(read_source(f), str(f))
        r = wg.compile_only(site_source(assemble(sh.image, None, zero_init=False)))
        if not (r.compile_ok and r.link_ok) or f.stem in SKIP_RENDER:
            continue  # the site rejects it: part (c)'s business
        try:
            c = compare_one(wg, "probe-" + f.stem, sh, 1.0, size, out / "probes")
            judge(c)
        except ShadertoyError as e:
            c = Cmp("probe-" + f.stem, 1.0, 255, 0.0, 100.0, 0, 0, 0,
                    "OURS FAILS: " + str(e).splitlines()[0][-90:], False)
        rows.append(c)
        print_row(c, flush=True)
    return rows


# --- (c) lint verdicts --------------------------------------------------------------------

_ANGLE_RE = re.compile(r"^(ERROR|WARNING): (\d+):(\d+): (.*)$")


@dataclass
class Verdict:
    name: str
    lint_errors: list[tuple[str, int | None, str]] = field(default_factory=list)
    webgl_errors: list[tuple[str, int | None, str]] = field(default_factory=list)
    webgl_warnings: list[tuple[str, int | None, str]] = field(default_factory=list)
    lint_warnings: list[tuple[str, int | None, str]] = field(default_factory=list)
    note: str = ""

    @property
    def lint_ok(self) -> bool:
        return not self.lint_errors

    @property
    def webgl_ok(self) -> bool:
        return not self.webgl_errors

    @property
    def verdict_agrees(self) -> bool:
        return self.lint_ok == self.webgl_ok

    @property
    def agreement(self) -> str:
        """yes: same verdict and same first error (file, line). yes*: same verdict, and ANGLE's
        first error has no line (its call-graph errors) or lint reports it too, after an
        earlier error of its own. LINE: same verdict, ANGLE's first line not among lint's.
        NO: the verdicts differ."""
        if not self.verdict_agrees:
            return "NO"
        if self.lint_ok:
            return "yes"
        first = self.webgl_errors[0][:2]
        if self.lint_errors[0][:2] == first:
            return "yes"
        if first[1] is None or first in {e[:2] for e in self.lint_errors}:
            return "yes*"
        return "LINE"

    @property
    def line_agrees(self) -> bool:
        return self.agreement in ("yes", "yes*")


def corpus_entries() -> list[Path]:
    out = []
    for group in (ROOT / "tests" / "lint_corpus" / "good", ROOT / "tests" / "lint_corpus" / "broken",
                  HERE / "probes"):
        if group.is_dir():
            out += sorted(p for p in group.iterdir() if p.suffix == ".glsl" or p.is_dir())
    return out


def rel(p: str) -> str:
    return os.path.relpath(os.path.realpath(p), ROOT)


def parse_angle_log(log: str) -> list[tuple[str, int | None, str]]:
    """ANGLE's info log as (severity, (line, source string) or None, message). A message
    may span lines (its token can be a newline: `'\n' : extension directive must occur ...`);
    only "ERROR: " / "WARNING: " at a line start begins a new one."""
    out = []
    for m in re.finditer(r"^(ERROR|WARNING): (?:(\d+):(\d+): )?(.*?)(?=^(?:ERROR|WARNING): |\Z)",
                         log, re.S | re.M):
        msg = re.sub(r"\s+", " ", m.group(4).replace("'\n'", "'\\n'")).strip()
        out.append((m.group(1), (int(m.group(3)), int(m.group(2))) if m.group(3) else None,
                    msg))
    if not out and log.strip():
        out.append(("ERROR", None, log.strip()))
    return out


def angle_diags(asm: Assembled, pass_path: str, log: str) -> list[tuple[str, tuple, str]]:
    out = []
    for sev, where, msg in parse_angle_log(log):
        line = asm.physical_line(where[0], where[1]) if where is not None else None
        path, uline, _ = asm.locate(line) if line is not None else (None, None, None)
        place = (rel(pass_path), None) if uline is None else (rel(path), uline)
        out.append((sev, place, msg))
    return out


def run_lint(paths: list[Path]) -> list[dict]:
    exe = ROOT / ".venv" / "bin" / "shadertoy"
    r = subprocess.run([str(exe), "lint", "--format", "json", *map(str, paths)],
                       capture_output=True, text=True, cwd=ROOT)
    return json.loads(r.stdout or "[]")


def part_lint(wg: WebGL) -> list[Verdict]:
    entries = [e for e in corpus_entries() if passes.MATCH in str(e)]
    diags = run_lint(entries)
    rows = []
    for e in entries:
        name = rel(str(e))
        v = Verdict(name)
        for d in diags:
            p = rel(d["path"])
            if p == name or p.startswith(name + "/"):
                item = (p, d["line"], d["message"])
                (v.lint_errors if d["severity"] == "error" else v.lint_warnings).append(item)
        target = lint.collect([str(e)])[0]
        if isinstance(target, Diagnostic):
            v.webgl_errors.append((name, None, "not loadable: " + target.message))
            rows.append(v)
            continue
        order = {rel(p.path): i for i, p in enumerate(target.passes.values())}
        for u in lint._units(0, target):
            r = wg.compile_only(site_source(u.assembled))
            for sev, place, msg in angle_diags(u.assembled, u.pass_.path, r.compile_log):
                item = (place[0], place[1], msg)
                (v.webgl_errors if sev == "ERROR" else v.webgl_warnings).append(item)
            if r.compile_ok and not r.link_ok:
                v.webgl_errors.append((rel(u.pass_.path), None, "link: " + r.link_log.strip()))
            if not r.compile_ok and not any(x[0] in order for x in v.webgl_errors):
                v.webgl_errors.append((rel(u.pass_.path), None, "compile failed, no log"))
        key = lambda x: (order.get(x[0], -1), x[1] or 0)  # noqa: E731  (lint's own order)
        v.webgl_errors = _dedup(sorted(v.webgl_errors, key=key))
        v.webgl_warnings = _dedup(sorted(v.webgl_warnings, key=key))
        v.lint_errors.sort(key=key)
        rows.append(v)
    return rows


def _dedup(items):
    seen, out = set(), []
    for x in items:
        if x not in seen:
            seen.add(x)
            out.append(x)
    return out


def _place(x) -> str:
    return f"{x[0]}:{x[1]}" if x[1] is not None else f"{x[0]}:-"


def print_verdicts(rows: list[Verdict]) -> None:
    print(f"{'entry':<52}{'lint':>6}{'webgl':>7}  {'lint first error':<44}{'webgl first error':<44} agree")
    for v in rows:
        lf = _place(v.lint_errors[0]) if v.lint_errors else ""
        wf = _place(v.webgl_errors[0]) if v.webgl_errors else ""
        agree = v.agreement
        print(f"{v.name:<52}{'ok' if v.lint_ok else 'error':>6}{'ok' if v.webgl_ok else 'error':>7}"
              f"  {lf[-43:]:<44}{wf[-43:]:<44} {agree}")
        if agree not in ("yes",) or os.environ.get("WEBGL_VERBOSE"):
            for x in v.lint_errors[:3]:
                print(f"      lint : {_place(x)}: {x[2][:150]}")
            for x in v.webgl_errors[:3]:
                print(f"      webgl: {_place(x)}: {x[2][:150]}")
        for x in v.webgl_warnings[:2]:
            if os.environ.get("WEBGL_VERBOSE"):
                print(f"      webgl warning: {_place(x)}: {x[2][:150]}")


# --- main ---------------------------------------------------------------------------------

def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", default="320x180")
    ap.add_argument("--out", default=str(ROOT / "out" / "webgl"))
    ap.add_argument("--only", choices=("render", "zero", "lint", "probes", "passes", "sound"),
                    action="append")
    ap.add_argument("--json", help="also write the results here")
    ap.add_argument("--match", help="only shaders, probes and entries whose name contains this")
    args = ap.parse_args(argv)
    w, h = map(int, args.size.lower().split("x"))
    passes.MATCH = args.match or ""
    out = Path(args.out)
    parts = args.only or ["render", "zero", "probes", "passes", "sound", "lint"]
    failed = 0
    report: dict = {}
    summary: list[str] = []
    with WebGL() as wg:
        info = wg.info()
        report["browser"] = info
        print(f"browser : {info['browser']['product']} ({info['user_agent']})")
        print(f"WebGL   : {info['version']} / {info['shading_language_version']}")
        print(f"renderer: {info['unmasked_renderer']} ({info['unmasked_vendor']})")
        from shadertoy_cli.render.api import gl_info

        ours = gl_info()
        report["ours"] = ours
        print(f"ours    : {ours['GL_RENDERER']} / {ours['GL_VERSION']}")
        if "render" in parts:
            print(f"\n(a) renders at {w}x{h}: ours (zero_init=True) vs WebGL2\n{HEAD}")
            rows = part_render(wg, (w, h), out)
            failed += sum(not c.ok for c in rows)
            report["render"] = [c.__dict__ for c in rows]
            summary.append(f"(a) Image renders     : {sum(c.ok for c in rows)}/{len(rows)} agree")
        if "zero" in parts:
            print(f"\n(b) uninitialised locals at {w}x{h}, iTime=1: ours vs WebGL2\n{HEAD}")
            rows = part_zero(wg, (w, h), out)
            failed += sum(not c.ok for c in rows)
            report["zero"] = [c.__dict__ for c in rows]
            summary.append(f"(b) zero-init         : {sum(c.ok for c in rows)}/{len(rows)} agree")
        if "lint" in parts:
            print("\n(c) lint verdicts vs WebGL2 compile")
            vs = part_lint(wg)
            print_verdicts(vs)
            bad = [v for v in vs if not (v.verdict_agrees and v.line_agrees)]
            failed += len(bad)
            report["lint"] = [dict(v.__dict__, verdict_agrees=v.verdict_agrees,
                                   line_agrees=v.line_agrees) for v in vs]
            print(f"{len(vs) - len(bad)}/{len(vs)} entries agree")
            summary.append(f"(c) lint verdicts     : {len(vs) - len(bad)}/{len(vs)} agree "
                           f"({sum(v.verdict_agrees for v in vs)}/{len(vs)} in verdict)")
        if "probes" in parts:
            print(f"\n(d) probes WebGL2 compiles, rendered at 64x36, iTime=1: ours vs WebGL2\n{HEAD}")
            rows = part_probes(wg, out)
            failed += sum(not c.ok for c in rows)
            report["probes"] = [c.__dict__ for c in rows]
            summary.append(f"(d) probes rendered   : {sum(c.ok for c in rows)}/{len(rows)} agree "
                           f"({sum(c.max_abs == 0 for c in rows)} identical)")
        if "passes" in parts:
            print(f"\n(e) whole shaders at {w}x{h}, frames 1, 10, 60: ours vs the site's player "
                  "in WebGL2")
            rows = passes.part_passes(wg, (w, h), out)
            failed += sum(not c.ok for c in rows)
            report["passes"] = [c.__dict__ for c in rows]
            summary.append(f"(e) multipass shaders : {sum(c.ok for c in rows)}/{len(rows)} agree "
                           f"(PSNR >= {passes.MIN_PSNR:g} dB at every frame; "
                           f"{sum(bool(c.psnr) and all(map(math.isinf, c.psnr)) for c in rows)}"
                           " identical)")
        if "sound" in parts:
            print(f"\n(f) Sound passes, {passes.SOUND_BLOCKS} blocks: our WAV vs the site's "
                  "WAV export")
            rows = passes.part_sound(wg)
            failed += sum(not c.ok for c in rows)
            report["sound"] = [c.__dict__ for c in rows]
            plain = [c for c in rows if c.name not in passes.KNOWN_SOUND]
            known = [f"{c.name} {c.max_diff} (known)" for c in rows
                     if c.name in passes.KNOWN_SOUND]
            summary.append(f"(f) sound             : {sum(c.ok for c in rows)}/{len(rows)} agree "
                           f"(largest sample difference "
                           f"{max((c.max_diff for c in plain), default=0)}, at most "
                           f"{passes.MAX_SAMPLE_DIFF} allowed; {', '.join(known) or 'none known'})")
    print("\nsummary")
    for line in summary:
        print("  " + line)
    report["summary"] = summary
    print(f"\n{failed} disagreement(s); side-by-side images (ours | WebGL2 | |diff|x16) in {out}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
