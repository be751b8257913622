"""Golden-frame checks: manifests of cases, their reference PNGs, and check / update.

A *manifest* is a ``golden.toml`` (``[[case]]`` tables) or a chapter's ``chapter.toml`` (its
``[golden]`` table is one case named after the chapter folder). Each case renders one shader at
one size for a few frames; each frame has a reference PNG, with a JSON sidecar recording the
renderer that made it, in the manifest's ``golden/`` folder. ``check`` renders and compares;
only ``update`` writes references. See docs/golden.md.

Nothing here prints or imports click: results come back as values (and through a callback).
"""

from __future__ import annotations

import json
import os
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

import numpy as np

from shadertoy_cli import __version__, compare, output
from shadertoy_cli.errors import InputError, OutputError, ShadertoyError, UsageError
from shadertoy_cli.frame import DEFAULT_FPS, FrameInputs, single_frame

MANIFEST_NAME = "golden.toml"
CHAPTER_TOML = "chapter.toml"
REFERENCE_DIR = "golden"
DEFAULT_SIZE = (320, 180)
DEFAULT_RESULTS = "golden-results"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

#: keys of a case (and of ``[defaults]`` / a chapter's ``[golden]``, less name and shader)
FRAME_KEYS = ("size", "times", "frames", "fps", "mouse")
CASE_KEYS = ("name", "shader", *FRAME_KEYS, *compare.TOLERANCE_KEYS)
TOP_KEYS = ("references", "defaults", "case")
_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")


class ManifestError(InputError):
    """A manifest that cannot be used as written: the check cannot run as asked (exit 2)."""

    exit_code = 2


# --- the model -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class FrameSpec:
    """One frame of a case: by iTime (``time``) or by iFrame (``frame``), at ``fps``."""

    time: float | None = None
    frame: int | None = None
    fps: float = DEFAULT_FPS

    def inputs(self, mouse: tuple[float, float, float, float]) -> FrameInputs:
        return single_frame(time=self.time, frame=self.frame, fps=self.fps, mouse=mouse)

    @property
    def label(self) -> str:
        return f"t={self.time:g}" if self.time is not None else f"frame {self.frame}"

    @property
    def tag(self) -> str:
        """The part of the reference's file name that names this frame: ``t0.5``, ``f30``."""
        return f"t{self.time:g}" if self.time is not None else f"f{self.frame}"


@dataclass(frozen=True)
class Case:
    name: str
    shader: str  # a path (file or folder) or a chapter name, as load_shader takes it
    size: tuple[int, int]
    frames: tuple[FrameSpec, ...]
    references: Path
    mouse: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    tolerance: compare.Tolerance = compare.Tolerance()
    suite: str = ""  # groups results: the chapter folder, or the manifest's folder
    #: how to (re)make this case's references, for messages
    update_hint: str = ""

    def reference(self, frame: FrameSpec) -> Path:
        return self.references / f"{self.name}_{frame.tag}.png"


@dataclass(frozen=True)
class Manifest:
    path: Path
    cases: tuple[Case, ...]


# --- reading manifests ---------------------------------------------------------------------------


def _line_of(text: str, header: str | None, nth: int, key: str | None) -> int | None:
    """The line of ``key`` in the ``nth`` table called ``header`` (None: the top level)."""
    lines = text.splitlines()
    header_re = re.compile(r"^\s*\[\[?\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")
    current, count, start = None, -1, 0
    for i, line in enumerate(lines):
        m = header_re.match(line)
        if m:
            current = m.group(1).strip()
            if current == header:
                count += 1
                if count == nth:
                    start = i
                    if key is None:
                        return i + 1
            continue
        in_table = (header is None and current is None) or (current == header and count == nth)
        if in_table and key is not None and re.match(
                rf"^\s*[\"']?{re.escape(key)}[\"']?\s*=", line):
            return i + 1
    return start + 1 if header is not None and count >= nth else None


class _Where:
    """Where in a manifest file a table is, for ``path:line: error:`` messages."""

    def __init__(self, path: Path, text: str, header: str | None, nth: int, label: str):
        self.path, self.text, self.header, self.nth, self.label = path, text, header, nth, label

    def error(self, key: str | None, message: str) -> ManifestError:
        line = _line_of(self.text, self.header, self.nth, key)
        place = f"{self.path}:{line}" if line else str(self.path)
        return ManifestError(f"{place}: error: {message}")


def _read_toml(path: Path) -> tuple[dict[str, Any], str]:
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ManifestError(f"{path}: error: not a text file (invalid UTF-8)") from None
    except OSError as e:
        raise ManifestError(f"{path}: error: cannot read: {e.strerror or e}") from None
    try:
        return tomllib.loads(text), text
    except tomllib.TOMLDecodeError as e:
        msg = str(e)
        m = re.search(r"\(at line (\d+), column (\d+)\)$", msg)
        if m:
            msg = msg[: m.start()].strip()
            raise ManifestError(f"{path}:{m.group(1)}:{m.group(2)}: error: TOML syntax: {msg}"
                                ) from None
        raise ManifestError(f"{path}: error: TOML syntax: {msg}") from None


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check_keys(table: dict[str, Any], allowed: Sequence[str], where: _Where) -> None:
    for key in table:
        if key not in allowed:
            raise where.error(key, f"unknown key {key!r} in {where.label} "
                                   f"(known keys: {', '.join(allowed)})")


def _frame_settings(table: dict[str, Any], where: _Where) -> dict[str, Any]:
    """Validate the frame and tolerance keys of one table; returns them converted."""
    out: dict[str, Any] = {}
    if "size" in table:
        v = table["size"]
        if not (isinstance(v, list) and len(v) == 2 and all(
                isinstance(x, int) and not isinstance(x, bool) and 1 <= x <= 16384 for x in v)):
            raise where.error("size", f"{where.label}: size must be [width, height] in pixels "
                                      f"(1..16384), got {v!r}")
        out["size"] = (v[0], v[1])
    if "fps" in table:
        v = table["fps"]
        if not _number(v) or v <= 0:
            raise where.error("fps", f"{where.label}: fps must be a number > 0, got {v!r}")
        out["fps"] = float(v)
    if "times" in table:
        v = table["times"]
        if not (isinstance(v, list) and all(_number(x) and x >= 0 for x in v)):
            raise where.error("times", f"{where.label}: times must be a list of iTime values "
                                       f">= 0, got {v!r}")
        out["times"] = [float(x) for x in v]
    if "frames" in table:
        v = table["frames"]
        if not (isinstance(v, list) and all(isinstance(x, int) and not isinstance(x, bool)
                                            and x >= 0 for x in v)):
            raise where.error("frames", f"{where.label}: frames must be a list of iFrame "
                                        f"numbers >= 0, got {v!r}")
        out["frames"] = list(v)
    if "mouse" in table:
        v = table["mouse"]
        if not (isinstance(v, list) and len(v) in (2, 4) and all(_number(x) for x in v)):
            raise where.error("mouse", f"{where.label}: mouse must be [x, y] (button held "
                                       f"there) or [x, y, cx, cy], got {v!r}")
        m = [float(x) for x in v]
        out["mouse"] = (m[0], m[1], m[0], -m[1]) if len(m) == 2 else tuple(m)
    tol: dict[str, Any] = {}
    for key in compare.TOLERANCE_KEYS:
        if key not in table:
            continue
        v = table[key]
        if v is False and key in compare.OPTIONAL_KEYS:
            tol[key] = None
        elif not _number(v) or v < 0 or (key in ("max_abs", "pixel_threshold") and v > 255) \
                or (key in ("max_differing", "flip_mean") and v > 1):
            top = "255" if key in ("max_abs", "rmse", "pixel_threshold") else "1"
            off = " or false (not checked)" if key in compare.OPTIONAL_KEYS else ""
            raise where.error(key, f"{where.label}: {key} must be a number from 0 to {top}"
                                   f"{off}, got {v!r}")
        else:
            tol[key] = float(v)
    if tol:
        out["tolerance"] = tol
    return out


def _build_case(name: str, shader: str, settings: dict[str, Any], references: Path,
                suite: str, hint: str, where: _Where) -> Case:
    fps = settings.get("fps", DEFAULT_FPS)
    specs = [FrameSpec(time=t, fps=fps) for t in settings.get("times", [])]
    specs += [FrameSpec(frame=n, fps=fps) for n in settings.get("frames", [])]
    if not specs:
        raise where.error(None, f"{where.label}: no frames to check (give times = [...] "
                                "and/or frames = [...])")
    tags = [s.tag for s in specs]
    dup = next((t for t in tags if tags.count(t) > 1), None)
    if dup:
        raise where.error("times" if dup.startswith("t") else "frames",
                          f"{where.label}: frame {dup[1:]} is listed twice")
    tol = compare.Tolerance().updated(settings.get("tolerance", {}))
    return Case(name=name, shader=shader, size=settings.get("size", DEFAULT_SIZE),
                frames=tuple(specs), references=references,
                mouse=settings.get("mouse", (0.0, 0.0, 0.0, 0.0)), tolerance=tol,
                suite=suite, update_hint=hint)


def _merge(defaults: dict[str, Any], own: dict[str, Any]) -> dict[str, Any]:
    out = {**defaults, **own}
    if "tolerance" in defaults or "tolerance" in own:
        out["tolerance"] = {**defaults.get("tolerance", {}), **own.get("tolerance", {})}
    if "times" in own or "frames" in own:  # a case's own frames replace the defaults' frames
        out["times"] = own.get("times", [])
        out["frames"] = own.get("frames", [])
    return out


def _resolve_shader(spec: str, base: Path) -> str | None:
    p = Path(spec)
    if not p.is_absolute():
        p = base / p
    if p.exists():
        return str(p)
    from shadertoy_cli.chapters import find_chapter

    ch = find_chapter(spec)
    return str(ch.path) if ch is not None else None


def load_manifest(path: str | os.PathLike[str]) -> Manifest:
    """A ``golden.toml``: ``references``, ``[defaults]`` and ``[[case]]`` tables."""
    path = Path(path)
    data, text = _read_toml(path)
    top = _Where(path, text, None, 0, "the manifest")
    _check_keys(data, TOP_KEYS, top)
    refs = data.get("references", REFERENCE_DIR)
    if not isinstance(refs, str) or not refs:
        raise top.error("references", f"references must be a folder name, got {refs!r}")
    references = path.parent / refs
    defaults_table = data.get("defaults", {})
    dwhere = _Where(path, text, "defaults", 0, "[defaults]")
    if not isinstance(defaults_table, dict):
        raise top.error("defaults", "defaults must be a table ([defaults])")
    _check_keys(defaults_table, [*FRAME_KEYS, *compare.TOLERANCE_KEYS], dwhere)
    defaults = _frame_settings(defaults_table, dwhere)
    cases_data = data.get("case", [])
    if not isinstance(cases_data, list) or not all(isinstance(c, dict) for c in cases_data):
        raise top.error("case", "case must be an array of tables ([[case]])")
    if not cases_data:
        raise top.error(None, "no cases: add [[case]] tables with name and shader")
    suite = path.parent.resolve().name
    cases: list[Case] = []
    for i, table in enumerate(cases_data):
        label = f"[[case]] {i + 1}" + (f" ({table['name']!r})" if isinstance(
            table.get("name"), str) else "")
        where = _Where(path, text, "case", i, label)
        _check_keys(table, CASE_KEYS, where)
        for key in ("name", "shader"):
            if key not in table:
                raise where.error(None, f"{label}: missing {key!r}")
            if not isinstance(table[key], str) or not table[key]:
                raise where.error(key, f"{label}: {key} must be a string")
        name = table["name"]
        if not _NAME_RE.match(name):
            raise where.error("name", f"{label}: name {name!r} must be letters, digits, '.', "
                                      "'_' or '-' (it names the reference files)")
        if any(c.name == name for c in cases):
            raise where.error("name", f"{label}: a case named {name!r} is already defined")
        shader = _resolve_shader(table["shader"], path.parent)
        if shader is None:
            raise where.error("shader", f"{label}: shader {table['shader']!r} not found (no "
                                        f"such file or folder beside {path.name}, nor a "
                                        "chapter of that name)")
        settings = _merge(defaults, _frame_settings(table, where))
        hint = f"shadertoy golden update {path} --only {name}"
        cases.append(_build_case(name, shader, settings, references, suite, hint, where))
    return Manifest(path, tuple(cases))


def load_chapter(folder: str | os.PathLike[str]) -> Manifest:
    """A chapter folder's ``chapter.toml`` ``[golden]`` table as a one-case manifest."""
    folder = Path(folder)
    path = folder / CHAPTER_TOML
    data, text = _read_toml(path)
    table = data.get("golden")
    where = _Where(path, text, "golden", 0, "[golden]")
    if not isinstance(table, dict):
        raise ManifestError(f"{path}: error: no [golden] table (add one with times = [...])")
    _check_keys(table, [*FRAME_KEYS, *compare.TOLERANCE_KEYS], where)
    if not (folder / "image.glsl").is_file():
        raise where.error(None, f"[golden]: the chapter has no image.glsl in {folder}")
    name = folder.resolve().name
    hint = f"shadertoy golden update {folder}"
    case = _build_case(name, str(folder), _frame_settings(table, where), folder / REFERENCE_DIR,
                       name, hint, where)
    return Manifest(path, (case,))


def _has_golden(chapter_toml: Path) -> bool:
    try:
        return isinstance(_read_toml(chapter_toml)[0].get("golden"), dict)
    except ManifestError:
        return True  # report its error when loading it


def collect(targets: Iterable[str]) -> list[Manifest]:
    """The manifests named by ``targets``: manifest files, folders holding one (or holding
    chapter folders, each a manifest), or chapter names ("04", "lighting")."""
    out: list[Manifest] = []
    for target in targets:
        p = Path(target)
        if p.is_file():
            out.append(load_chapter(p.parent) if p.name == CHAPTER_TOML else load_manifest(p))
        elif p.is_dir():
            if (p / MANIFEST_NAME).is_file():
                out.append(load_manifest(p / MANIFEST_NAME))
            elif (p / CHAPTER_TOML).is_file():
                out.append(load_chapter(p))
            else:
                found = []
                for sub in sorted(d for d in p.iterdir() if d.is_dir()):
                    if (sub / MANIFEST_NAME).is_file():
                        found.append(load_manifest(sub / MANIFEST_NAME))
                    elif (sub / CHAPTER_TOML).is_file() and _has_golden(sub / CHAPTER_TOML):
                        found.append(load_chapter(sub))
                if not found:
                    raise UsageError(f"{target}: no {MANIFEST_NAME}, and no chapter folders "
                                     "with a [golden] table in it")
                out.extend(found)
        else:
            from shadertoy_cli.chapters import find_chapter

            ch = find_chapter(target)
            if ch is None:
                raise UsageError(f"{target}: no such manifest, folder or chapter")
            out.append(load_chapter(ch.path))
    return out


def select(manifests: Sequence[Manifest], only: Sequence[str] = ()) -> list[Case]:
    """Every case of ``manifests``, or those named in ``only`` (each must name one)."""
    cases = [c for m in manifests for c in m.cases]
    if not only:
        return cases
    names = {c.name for c in cases}
    for name in only:
        if name not in names:
            raise UsageError(f"--only {name}: no such case (cases: {', '.join(sorted(names))})")
    return [c for c in cases if c.name in only]


# --- references ------------------------------------------------------------------------------


def read_reference(path: Path) -> np.ndarray:
    """A reference PNG as an (h, w, c) uint8 array; raises InputError when it is not one."""
    try:
        with open(path, "rb") as f:
            head = f.read(8)
    except OSError as e:
        raise InputError(f"{path}: error: cannot read the reference: {e.strerror or e}"
                         ) from None
    if head != PNG_SIGNATURE:
        raise InputError(f"{path}: error: the reference is not a PNG file")
    try:
        arr = output.read_image(path)
    except ShadertoyError as e:
        detail = str(e).split("error: ", 1)[-1]
        raise InputError(f"{path}: error: the reference is a corrupt PNG ({detail})") from None
    if arr.dtype != np.uint8:
        raise InputError(f"{path}: error: the reference is not an 8-bit PNG")
    return arr


def sidecar_path(reference: Path) -> Path:
    return reference.with_suffix(".json")


def read_sidecar(reference: Path) -> dict[str, Any] | None:
    try:
        data = json.loads(sidecar_path(reference).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def renderer_name(gl: dict[str, str]) -> str:
    return f"{gl.get('GL_RENDERER', '?')}, {gl.get('GL_VERSION', '?')} ({gl.get('GL_VENDOR', '?')})"


def write_reference(case: Case, frame: FrameSpec, arr: np.ndarray, gl: dict[str, str]) -> Path:
    """Write one reference and its sidecar, each atomically (never half-written)."""
    ref = case.reference(frame)
    try:
        ref.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(f"{ref.parent}: error: cannot create the references folder: "
                          f"{e.strerror or e}") from None
    output.write_still(ref, arr)
    inputs = frame.inputs(case.mouse)
    meta = {
        "case": case.name, "size": list(case.size), "iTime": inputs.time,
        "iFrame": inputs.frame, "fps": frame.fps, "mouse": list(case.mouse),
        "renderer": {k: gl.get(k, "") for k in ("GL_VENDOR", "GL_RENDERER", "GL_VERSION")},
        "tool": f"shadertoy-cli {__version__}",
    }
    with output.atomic_path(sidecar_path(ref)) as tmp:
        text = json.dumps(meta, indent=2)
        text = re.sub(r"\[\s+([^\[\]{}]*?)\s+\]", lambda m: "[" + re.sub(r",\s+", ", ",
                      m.group(1)) + "]", text)  # short lists on one line
        Path(tmp).write_text(text + "\n", encoding="utf-8")
    _share(ref, sidecar_path(ref))
    return ref


def _share(*paths: Path) -> None:
    """Give files the permissions a new file normally gets (the temp files were 0600)."""
    mask = os.umask(0)
    os.umask(mask)
    for p in paths:
        try:
            os.chmod(p, 0o666 & ~mask)
        except OSError:
            pass


# --- rendering -------------------------------------------------------------------------------


def render_case(case: Case, timeout: float | None = None) -> list[np.ndarray]:
    """Every frame of ``case`` (one compile); raises the renderer's errors."""
    from shadertoy_cli import checks
    from shadertoy_cli.render import DEFAULT_TIMEOUT, render_frames
    from shadertoy_cli.shader import load_shader

    shader = load_shader(case.shader)
    checks.precheck(shader)
    return render_frames(shader, case.size, [f.inputs(case.mouse) for f in case.frames],
                         timeout=timeout or DEFAULT_TIMEOUT)


def current_renderer() -> dict[str, str]:
    from shadertoy_cli.render import gl_info

    return gl_info()


# --- check -----------------------------------------------------------------------------------


@dataclass
class FrameResult:
    case: Case
    frame: FrameSpec
    status: str  # "pass" | "fail" | "missing" | "error"
    message: str = ""  # one line, for every status but "pass"
    comparison: compare.Comparison | None = None
    images: dict[str, Path] = field(default_factory=dict)  # expected/actual/diff/triptych
    detail: str = ""  # more than one line (a compile log), for the report

    @property
    def reference(self) -> Path:
        return self.case.reference(self.frame)

    @property
    def passed(self) -> bool:
        return self.status == "pass"


@dataclass
class CheckReport:
    results: list[FrameResult]
    notes: list[str]  # renderer changes since the references were made
    report: Path | None = None  # the Markdown report (written when something failed)

    @property
    def failed(self) -> list[FrameResult]:
        return [r for r in self.results if not r.passed]

    @property
    def passed(self) -> bool:
        return not self.failed


def check_writable_dir(path: Path) -> None:
    """Fail early when ``path`` cannot be created or written (it is made only when needed)."""
    p = path
    while not p.exists():
        if p.parent == p:
            break
        p = p.parent
    if p.exists() and not p.is_dir():
        raise OutputError(f"{path}: error: cannot write results: {p} is not a directory")
    if not os.access(p, os.W_OK):
        raise OutputError(f"{path}: error: cannot write results: {p} is not writable")


def _mkdir(path: Path) -> Path:
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(f"{path}: error: cannot write results: {e.strerror or e}") from None
    return path


def _failure_images(res: FrameResult, expected: np.ndarray | None, actual: np.ndarray,
                    results: Path) -> None:
    folder = _mkdir(results / res.case.suite) if res.case.suite else _mkdir(results)
    stem = f"{res.case.name}_{res.frame.tag}"
    paths = {"actual": folder / f"{stem}.actual.png"}
    output.write_still(paths["actual"], actual)
    if expected is not None:
        thr = res.case.tolerance.threshold
        paths["expected"] = folder / f"{stem}.expected.png"
        output.write_still(paths["expected"], expected)
        cmp = res.comparison
        if cmp is not None and cmp.metrics is not None:
            paths["diff"] = folder / f"{stem}.diff.png"
            output.write_still(paths["diff"], compare.heatmap(expected, actual, thr))
            m = cmp.metrics
            diff_cap = (f"difference: {m.fraction * 100:.2f}% > {thr:g}/255, "
                        f"max {m.max_abs}")
        else:
            diff_cap = "difference"
        paths["triptych"] = folder / f"{stem}.triptych.png"
        title = f"{res.case.name} {res.frame.label} - {res.comparison.summary() if cmp else ''}"
        output.write_still(paths["triptych"], compare.triptych(
            expected, actual, title,
            (f"expected ({compare.size_of(expected)})", f"actual ({compare.size_of(actual)})",
             diff_cap), thr))
    res.images = paths


def check_frame(case: Case, frame: FrameSpec, actual: np.ndarray, results: Path | None,
                hint: str | None = None) -> FrameResult:
    """Compare one rendered frame with its reference; writes the failure images to ``results``."""
    ref = case.reference(frame)
    hint = hint or case.update_hint
    what = f"{case.name} {frame.label}"
    if not ref.is_file():
        res = FrameResult(case, frame, "missing",
                          f"{ref}: error: {what}: no reference yet - expected for a new case; "
                          f"create it with `{hint}`")
        if results is not None:
            _failure_images(res, None, actual, results)
        return res
    try:
        expected = read_reference(ref)
    except InputError as e:
        res = FrameResult(case, frame, "error", f"{e} - replace it with `{hint}`")
        if results is not None:
            _failure_images(res, None, actual, results)
        return res
    cmp = compare.compare(expected, actual, case.tolerance)
    if cmp.passed:
        return FrameResult(case, frame, "pass", "", cmp)
    res = FrameResult(case, frame, "fail", f"{ref}: error: {what}: {cmp.summary()}", cmp)
    if results is not None:
        _failure_images(res, expected, actual, results)
    return res


def renderer_notes(cases: Sequence[Case], gl: dict[str, str]) -> list[str]:
    notes: list[str] = []
    now = renderer_name(gl)
    for case in cases:
        made = set()
        for f in case.frames:
            meta = read_sidecar(case.reference(f))
            if meta and isinstance(meta.get("renderer"), dict):
                made.add(renderer_name(meta["renderer"]))
        for name in sorted(made - {now}):
            notes.append(f"note: the references of {case.name} were made by {name}; this is "
                         f"{now}: differences may come from the renderer, not the shader")
    return notes


def check(cases: Sequence[Case], results: Path | None = Path(DEFAULT_RESULTS), *,
          save_actual: Path | None = None, timeout: float | None = None,
          on_result: Callable[[FrameResult], None] | None = None) -> CheckReport:
    """Render every case and compare each frame with its reference.

    Failure images go under ``results`` (with a Markdown report there, also appended to
    ``$GITHUB_STEP_SUMMARY`` when set); every render also goes to ``save_actual`` when given,
    named as its reference would be."""
    for d in (results, save_actual):
        if d is not None:
            check_writable_dir(d)
    gl = current_renderer()
    report = CheckReport([], renderer_notes(cases, gl))
    for case in cases:
        try:
            frames = render_case(case, timeout)
        except ShadertoyError as e:
            text = str(e)
            first = text.splitlines()[0] if text else type(e).__name__
            for f in case.frames:
                res = FrameResult(case, f, "error", f"{first} (rendering {case.name} "
                                  f"{f.label})", detail=text)
                report.results.append(res)
                if on_result:
                    on_result(res)
            continue
        for f, arr in zip(case.frames, frames):
            if save_actual is not None:
                dest = _mkdir(save_actual / case.suite) / case.reference(f).name
                output.write_still(dest, arr)
            res = check_frame(case, f, arr, results)
            report.results.append(res)
            if on_result:
                on_result(res)
    if report.failed and results is not None:
        report.report = write_report(report, results)
    summary = os.environ.get("GITHUB_STEP_SUMMARY")
    if summary:
        text = markdown_report(report, results or Path("."))
        try:
            with open(summary, "a", encoding="utf-8") as f:
                f.write(text + "\n")
        except OSError as e:
            raise OutputError(f"{summary}: error: cannot append to $GITHUB_STEP_SUMMARY: "
                              f"{e.strerror or e}") from None
    return report


# --- the report ------------------------------------------------------------------------------


def _cell(metric: str, value: float, limit: float | None, threshold: float) -> str:
    v = compare.format_value(metric, value)
    if limit is None:
        return v
    mark = " **over**" if value > limit else ""
    return f"{v} / {compare.format_value(metric, limit)}{mark}"


def markdown_report(report: CheckReport, results: Path) -> str:
    n, bad = len(report.results), len(report.failed)
    if not bad:
        return f"### Golden frames: all {n} pass\n"
    lines = [f"### Golden frames: {bad} of {n} failed", ""]
    lines += [f"> {note}" for note in report.notes]
    if report.notes:
        lines.append("")
    lines += ["| case | frame | result | max abs | RMSE | differing pixels | FLIP mean |",
              "|---|---|---|---|---|---|---|"]
    for r in report.results:
        c, tol = r.comparison, r.case.tolerance
        if c is not None and c.metrics is not None:
            m = c.metrics
            cells = [_cell("max_abs", m.max_abs, tol.max_abs, tol.threshold),
                     _cell("rmse", m.rmse, tol.rmse, tol.threshold),
                     _cell("max_differing", m.fraction, tol.max_fraction, tol.threshold)
                     + f" (> {tol.threshold:g}/255)",
                     _cell("flip_mean", m.flip_mean, tol.flip_mean, tol.threshold)]
        else:
            cells = ["", "", "", ""]
        status = "pass" if r.passed else f"**{r.status.upper()}**"
        lines.append(f"| {r.case.name} | {r.frame.label} | {status} | " + " | ".join(cells) + " |")
    for r in report.failed:
        lines += ["", f"#### {r.case.name} {r.frame.label}: {r.status}", "", r.message, ""]
        lines.append(f"- shader: `{r.case.shader}` at {r.case.size[0]}x{r.case.size[1]}, "
                     f"{r.frame.label}, {r.frame.fps:g} fps")
        lines.append(f"- reference: `{r.reference}`")
        for kind in ("expected", "actual", "diff", "triptych"):
            if kind in r.images:
                lines.append(f"- {kind}: `{r.images[kind]}`")
        if r.detail and "\n" in r.detail:
            lines += ["", "```", r.detail, "```"]
        if "triptych" in r.images:
            try:
                rel = r.images["triptych"].resolve().relative_to(results.resolve())
                lines += ["", f"![{r.case.name} {r.frame.label}]({rel.as_posix()})"]
            except ValueError:
                pass
    return "\n".join(lines) + "\n"


def write_report(report: CheckReport, results: Path) -> Path:
    _mkdir(results)
    path = results / "report.md"
    with output.atomic_path(path) as tmp:
        Path(tmp).write_text(markdown_report(report, results), encoding="utf-8")
    return path


# --- update ----------------------------------------------------------------------------------


@dataclass
class UpdateResult:
    case: Case
    frame: FrameSpec
    status: str  # "added" | "changed" | "unchanged" | "kept" (within tolerance)
    comparison: compare.Comparison | None = None
    was: str = ""  # for "changed": what the old reference was (e.g. "unreadable")

    @property
    def reference(self) -> Path:
        return self.case.reference(self.frame)

    def describe(self) -> str:
        ref = self.reference
        if self.status == "added":
            return f"added    {ref}"
        if self.status == "unchanged":
            return f"same     {ref}"
        c = self.comparison
        if c is not None and c.shape_error:
            change = c.shape_error
        elif c is not None and c.metrics is not None:
            m = c.metrics
            change = (f"max_abs {m.max_abs}, rmse {m.rmse:.3f}, differing pixels "
                      f"{compare.format_value('max_differing', m.fraction)}, "
                      f"flip_mean {m.flip_mean:.4f}")
        else:
            change = self.was
        word = "changed " if self.status == "changed" else "kept    "
        tail = "" if self.status == "changed" else " (within tolerance; --force rewrites it)"
        return f"{word} {ref}: {change}{tail}"


def update(cases: Sequence[Case], *, force: bool = False, timeout: float | None = None,
           on_result: Callable[[UpdateResult], None] | None = None) -> list[UpdateResult]:
    """Render every case and write the references that are missing or out of tolerance.

    Every case is rendered before anything is written, so a shader that fails leaves every
    reference as it was; each file is written atomically. With ``force`` every frame that is
    not pixel-identical is rewritten."""
    gl = current_renderer()
    rendered: list[tuple[Case, list[np.ndarray]]] = []
    errors: list[str] = []
    for case in cases:
        try:
            rendered.append((case, render_case(case, timeout)))
        except ShadertoyError as e:
            errors.append(f"{case.name}: {e}")
    if errors:
        raise ShadertoyError("\n".join(errors) + "\nerror: nothing was written")
    out: list[UpdateResult] = []
    for case, frames in rendered:
        for f, arr in zip(case.frames, frames):
            ref = case.reference(f)
            res: UpdateResult
            if not ref.exists():
                res = UpdateResult(case, f, "added")
            else:
                try:
                    old = read_reference(ref)
                except InputError as e:
                    res = UpdateResult(case, f, "changed", was=str(e).split("error: ", 1)[-1])
                else:
                    cmp = compare.compare(old, arr, case.tolerance)
                    identical = cmp.metrics is not None and np.array_equal(
                        compare.rgb(old), compare.rgb(arr))
                    if identical:
                        res = UpdateResult(case, f, "unchanged", cmp)
                    elif cmp.passed and not force:
                        res = UpdateResult(case, f, "kept", cmp)
                    else:
                        res = UpdateResult(case, f, "changed", cmp)
            if res.status in ("added", "changed"):
                write_reference(case, f, arr, gl)
            out.append(res)
            if on_result:
                on_result(res)
    return out


def unused_references(cases: Sequence[Case]) -> list[Path]:
    """References (PNGs with our sidecar) in the cases' folders that no frame of them uses."""
    used: dict[Path, set[Path]] = {}
    for c in cases:
        used.setdefault(c.references, set()).update(c.reference(f) for f in c.frames)
    names = {c.name for c in cases}
    out = []
    for folder, refs in used.items():
        if not folder.is_dir():
            continue
        for png in sorted(folder.glob("*.png")):
            meta = read_sidecar(png)
            if png not in refs and meta and meta.get("case") in names:
                out.append(png)
    return out
