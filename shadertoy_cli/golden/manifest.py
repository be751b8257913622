"""Golden-frame manifests: the cases they define, read and validated.

A *manifest* is a ``golden.toml`` (``references``, ``[defaults]`` and ``[[case]]`` tables) or a
chapter's ``chapter.toml`` (its ``[golden]`` table is one case named after the chapter folder).
A :class:`Case` renders one shader at one size for a few :class:`FrameSpec` frames, and names
each frame's reference PNG (``<references>/<case>_<tag>.png``). Every mistake in a manifest is a
:class:`ManifestError` that names its file and line. See docs/golden.md.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Sequence

from shadertoy_cli.chapters import CHAPTER_TOML, ChapterMeta, read_chapter_meta
from shadertoy_cli.golden import compare
from shadertoy_cli.errors import InputError, ShaderNotFound, UsageError
from shadertoy_cli.frame import DEFAULT_FPS, MAX_SIZE, FrameInputs, mouse_uniform, single_frame
from shadertoy_cli.shader import locate
from shadertoy_cli.tomlfile import TomlFile, read_toml

MANIFEST_NAME = "golden.toml"
#: Where ``check`` writes the pictures of failures, by default.
DEFAULT_RESULTS = "golden-results"
#: Folders a search for manifests never enters (besides hidden ones and ``*.egg-info``):
#: environments, dependencies, build and tool output, and the check's own results.
SKIP_DIRS = frozenset({"node_modules", "__pycache__", "venv", "build", "dist", "out",
                       "site-packages", DEFAULT_RESULTS})
REFERENCE_DIR = "golden"
DEFAULT_SIZE = (320, 180)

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
class GoldenManifest:
    path: Path
    cases: tuple[Case, ...]


# --- reading manifests ---------------------------------------------------------------------------


class _Where:
    """Where in a manifest file a table is, for ``path:line: error:`` messages."""

    def __init__(self, toml: TomlFile, header: str | None, nth: int, label: str):
        self.toml, self.header, self.nth, self.label = toml, header, nth, label

    def error(self, key: str | None, message: str) -> ManifestError:
        return ManifestError(message, path=str(self.toml.path),
                             line=self.toml.line_of(self.header, key, self.nth))


def _chapter_meta(folder: Path) -> ChapterMeta | None:
    """The folder's chapter.toml; its errors are the manifest's (exit 2)."""
    try:
        return read_chapter_meta(folder)
    except ManifestError:
        raise
    except InputError as e:
        raise ManifestError(e.message, path=e.path, line=e.line, column=e.column) from None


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
                isinstance(x, int) and not isinstance(x, bool) and 1 <= x <= MAX_SIZE for x in v)):
            raise where.error("size", f"{where.label}: size must be [width, height] in pixels "
                                      f"(1..{MAX_SIZE}), got {v!r}")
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
        out["mouse"] = mouse_uniform(v)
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


def load_golden_manifest(path: str | os.PathLike[str]) -> GoldenManifest:
    """A ``golden.toml``: ``references``, ``[defaults]`` and ``[[case]]`` tables."""
    path = Path(path)
    toml = read_toml(path, error=ManifestError)
    data = toml.data
    top = _Where(toml, None, 0, "the manifest")
    _check_keys(data, TOP_KEYS, top)
    refs = data.get("references", REFERENCE_DIR)
    if not isinstance(refs, str) or not refs:
        raise top.error("references", f"references must be a folder name, got {refs!r}")
    references = path.parent / refs
    defaults_table = data.get("defaults", {})
    dwhere = _Where(toml, "defaults", 0, "[defaults]")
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
        where = _Where(toml, "case", i, label)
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
        try:
            shader = str(locate(table["shader"], base=path.parent))
        except ShaderNotFound:
            raise where.error("shader", f"{label}: shader {table['shader']!r} not found (no "
                                        f"such file or folder beside {path.name}, nor a "
                                        "chapter of that name)") from None
        settings = _merge(defaults, _frame_settings(table, where))
        hint = f"shadertoy golden update {path} --only {name}"
        cases.append(_build_case(name, shader, settings, references, suite, hint, where))
    return GoldenManifest(path, tuple(cases))


def load_chapter(folder: str | os.PathLike[str]) -> GoldenManifest:
    """A chapter folder's ``chapter.toml`` ``[golden]`` table as a one-case manifest."""
    folder = Path(folder)
    meta = _chapter_meta(folder)
    if meta is None:
        raise ManifestError("cannot read: no such file", path=str(folder / CHAPTER_TOML))
    path = meta.path
    table = meta.golden
    where = _Where(meta.toml, "golden", 0, "[golden]")
    if table is None:
        raise ManifestError("no [golden] table (add one with times = [...])", path=str(path))
    _check_keys(table, [*FRAME_KEYS, *compare.TOLERANCE_KEYS], where)
    if not (folder / "image.glsl").is_file():
        raise where.error(None, f"[golden]: the chapter has no image.glsl in {folder}")
    name = folder.resolve().name
    hint = f"shadertoy golden update {folder}"
    case = _build_case(name, str(folder), _frame_settings(table, where), folder / REFERENCE_DIR,
                       name, hint, where)
    return GoldenManifest(path, (case,))


def _has_golden(folder: Path) -> bool:
    try:
        meta = _chapter_meta(folder)
    except ManifestError:
        return True  # report its error when loading it
    return meta is not None and meta.golden is not None


def discover(root: Path) -> list[Path]:
    """Every ``golden.toml`` and every ``chapter.toml`` with a ``[golden]`` table under
    ``root``, in the order pytest would collect them (depth first, by name); hidden folders and
    :data:`SKIP_DIRS` (environments, build and tool output) are not searched."""
    found: list[Path] = []
    for folder, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if not d.startswith(".") and d not in SKIP_DIRS
                         and not d.endswith(".egg-info"))
        here = Path(folder)
        if MANIFEST_NAME in files:
            found.append(here / MANIFEST_NAME)
        if CHAPTER_TOML in files and _has_golden(here):
            found.append(here / CHAPTER_TOML)
    return found


def _load(path: Path) -> GoldenManifest:
    return load_chapter(path.parent) if path.name == CHAPTER_TOML else load_golden_manifest(path)


def collect(targets: Iterable[str]) -> list[GoldenManifest]:
    """The manifests named by ``targets``, each once: a manifest file (``golden.toml`` or a
    ``chapter.toml``), a folder (every manifest under it, as :func:`discover` finds them), or a
    chapter name ("04", "lighting")."""
    paths: list[Path] = []
    for target in targets:
        try:
            p = locate(target)
        except ShaderNotFound:
            raise UsageError("no such manifest, folder or chapter", path=target) from None
        if p.is_dir():
            found = discover(p)
            if not found:
                raise UsageError(f"no {MANIFEST_NAME}, and no chapter folders with a [golden] "
                                 "table in it", path=target)
            paths.extend(found)
        else:
            paths.append(p)
    out: list[GoldenManifest] = []
    seen: set[str] = set()
    for path in paths:
        key = os.path.realpath(path)
        if key not in seen:
            seen.add(key)
            out.append(_load(path))
    return out


def select(manifests: Sequence[GoldenManifest], only: Sequence[str] = ()) -> list[Case]:
    """Every case of ``manifests``, or those named in ``only`` (each must name one)."""
    cases = [c for m in manifests for c in m.cases]
    if not only:
        return cases
    names = {c.name for c in cases}
    for name in only:
        if name not in names:
            raise UsageError(f"--only {name}: no such case (cases: {', '.join(sorted(names))})")
    return [c for c in cases if c.name in only]

