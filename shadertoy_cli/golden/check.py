"""Golden-frame checks: render the cases, compare each frame with its reference; update.

``check`` renders and compares (writing failure images and a report only when something
fails); only ``update`` writes references. The cases come from :mod:`.golden_manifest`, the
reference files are read and written by :mod:`.golden_references`, the results are reported by
:mod:`.golden_report`; their public names are importable from here too. See docs/golden.md.

Nothing here prints or imports click: results come back as values (and through a callback).
"""

from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator, Sequence

import numpy as np

from shadertoy_cli.golden import compare

from shadertoy_cli.media import files, output
from shadertoy_cli.errors import (InputError, OutputError, ShadertoyError, UsageError,
                                  format_message)
from shadertoy_cli.golden.manifest import DEFAULT_RESULTS, Case, FrameSpec
from shadertoy_cli.golden.references import (read_reference, read_sidecar, renderer_name,
                                             sidecar_path, sidecar_problem, write_reference)
from shadertoy_cli.golden.report import (CheckReport, FrameResult, ensure_dir, markdown_report,
                                         write_report)


# --- rendering -------------------------------------------------------------------------------


def render_case(case: Case, timeout: float | None = None) -> list[np.ndarray]:
    """Every frame of ``case`` (one compile); raises the renderer's errors."""
    from shadertoy_cli.render.api import DEFAULT_TIMEOUT, render_frames
    from shadertoy_cli.render.plan import needs_history
    from shadertoy_cli.render.plan import check_history
    from shadertoy_cli.shader import load_shader

    shader = load_shader(case.shader)
    frames = [f.inputs(case.mouse) for f in case.frames]
    shader.image  # a folder without an Image pass has no frame to compare (InputError)
    check_history(shader, frames, needs_history(shader), states_hint=False)
    return render_frames(shader, case.size, frames, timeout=timeout or DEFAULT_TIMEOUT)


def current_renderer() -> dict[str, str]:
    from shadertoy_cli.render.api import gl_info

    return gl_info()


class CaseRunner:
    """Where cases are rendered: in this process (this class), or on a Dask cluster
    (:class:`shadertoy_cli.farm.golden.ClusterCases`)."""

    def renderer(self) -> dict[str, str]:
        """GL vendor, renderer and version of the renders."""
        return current_renderer()

    def frames(self, cases: Sequence[Case],
               timeout: float | None) -> Iterator[list[np.ndarray] | ShadertoyError]:
        """For each case, in order: its frames, or the error that stopped its render."""
        for case in cases:
            try:
                yield render_case(case, timeout)
            except ShadertoyError as e:
                yield e


# --- check -----------------------------------------------------------------------------------


def check_writable_dir(path: Path) -> None:
    """Fail early when ``path`` cannot be created or written (it is made only when needed)."""
    p = path
    while not p.exists():
        if p.parent == p:
            break
        p = p.parent
    if p.exists() and not p.is_dir():
        raise OutputError(f"cannot write results: {p} is not a directory", path=path)
    if not os.access(p, os.W_OK):
        raise OutputError(f"cannot write results: {p} is not writable", path=path)


#: the pictures a failing frame leaves in the results folder, by kind
IMAGE_KINDS = ("actual", "expected", "diff", "triptych")


def _result_stem(case: Case, frame: FrameSpec, results: Path) -> Path:
    """``results/<suite>/<case>_<frame>``: the results of one frame, less the kind's suffix."""
    folder = results / case.suite if case.suite else results
    return folder / f"{case.name}_{frame.tag}"


def _remove_stale_images(case: Case, frame: FrameSpec, results: Path) -> None:
    """A frame that passes now: the pictures an earlier failure of it left go."""
    stem = _result_stem(case, frame, results)
    for kind in IMAGE_KINDS:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(f"{stem}.{kind}.png")


def _check_save_actual(cases: Sequence[Case], save_actual: Path) -> None:
    """--save-actual must not name a references folder: only `update` writes references."""
    for case in cases:
        for f in case.frames:
            dest = save_actual / case.suite / case.reference(f).name
            if os.path.realpath(dest) == os.path.realpath(case.reference(f)):
                raise UsageError(f"--save-actual {save_actual} would write over the references "
                                 f"of {case.name} (only `shadertoy golden update` writes them); "
                                 "choose another folder")


def _failure_images(res: FrameResult, expected: np.ndarray | None, actual: np.ndarray,
                    results: Path) -> None:
    folder = ensure_dir(results / res.case.suite) if res.case.suite else ensure_dir(results)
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
        title = f"{res.case.name} {res.frame.label} - {cmp.summary() if cmp else ''}"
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
    if not os.path.lexists(ref):
        res = FrameResult(case, frame, "missing",
                          format_message(f"{what}: no reference yet - expected for a new case; "
                                         f"create it with `{hint}`", ref))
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
    problem = sidecar_problem(ref)
    if problem is not None and cmp.passed:  # the pixels pass; the record beside them does not
        res = FrameResult(case, frame, "error", format_message(
            f"{what}: {problem} - rewrite it with `{hint}`", sidecar_path(ref)), cmp)
        if results is not None:
            _failure_images(res, expected, actual, results)
        return res
    if cmp.passed:
        return FrameResult(case, frame, "pass", "", cmp)
    res = FrameResult(case, frame, "fail", format_message(f"{what}: {cmp.summary()}", ref),
                      cmp)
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
          on_result: Callable[[FrameResult], None] | None = None,
          runner: CaseRunner | None = None) -> CheckReport:
    """Render every case (through ``runner``: in this process by default) and compare each
    frame with its reference.

    Failure images go under ``results`` (with a Markdown report there, also appended to
    ``$GITHUB_STEP_SUMMARY`` when set); every render also goes to ``save_actual`` when given,
    named as its reference would be."""
    for d in (results, save_actual):
        if d is not None:
            check_writable_dir(d)
    if save_actual is not None:
        _check_save_actual(cases, save_actual)
    runner = runner or CaseRunner()
    gl = runner.renderer()
    report = CheckReport([], renderer_notes(cases, gl))
    for case, frames in zip(cases, runner.frames(cases, timeout)):
        if isinstance(frames, ShadertoyError):
            e = frames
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
                dest = ensure_dir(save_actual / case.suite) / case.reference(f).name
                output.write_still(dest, arr)
            res = check_frame(case, f, arr, results)
            if res.passed and results is not None:
                _remove_stale_images(case, f, results)
            report.results.append(res)
            if on_result:
                on_result(res)
    if report.failed and results is not None:
        report.report = write_report(report, results)
    elif results is not None:  # an earlier failure's report must not outlive it
        with contextlib.suppress(FileNotFoundError):
            os.unlink(results / "report.md")
    summary = os.environ.get("GITHUB_STEP_SUMMARY")
    if summary:
        text = markdown_report(report, results or Path("."))
        try:
            with open(summary, "a", encoding="utf-8") as out:
                out.write(text + "\n")
        except OSError as e:
            raise OutputError(f"cannot append to $GITHUB_STEP_SUMMARY: {e.strerror or e}",
                              path=summary) from None
    return report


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


class NothingWritten(ShadertoyError):
    """``update`` wrote no reference because some cases failed to render: each case's error
    on its own line (``name: error``), then ``error: nothing was written``."""

    def __init__(self, failures: Sequence[tuple[str, ShadertoyError]]):
        self.failures = list(failures)
        super().__init__("nothing was written")

    def __str__(self) -> str:
        lines = [f"{name}: {err}" for name, err in self.failures]
        return "\n".join([*lines, super().__str__()])

    def __reduce__(self):
        return (NothingWritten, (self.failures,))


def update(cases: Sequence[Case], *, force: bool = False, timeout: float | None = None,
           on_result: Callable[[UpdateResult], None] | None = None) -> list[UpdateResult]:
    """Render every case and write the references that are missing or out of tolerance.

    Every case is rendered before anything is written, so a shader that fails leaves every
    reference as it was; each file is written atomically. With ``force`` every frame that is
    not pixel-identical is rewritten."""
    gl = current_renderer()
    rendered: list[tuple[Case, list[np.ndarray]]] = []
    failures: list[tuple[str, ShadertoyError]] = []
    for case in cases:
        try:
            rendered.append((case, render_case(case, timeout)))
        except ShadertoyError as e:
            failures.append((case.name, e))
    if failures:
        raise NothingWritten(failures)
    for case in cases:  # a reference that cannot be written fails the update before any is
        for f in case.frames:
            for path in (case.reference(f), sidecar_path(case.reference(f))):
                files.check_name(path)
                files.check_replaceable(path)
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
                    res = UpdateResult(case, f, "changed", was=e.message)
                else:
                    cmp = compare.compare(old, arr, case.tolerance)
                    identical = cmp.metrics is not None and np.array_equal(
                        compare.rgb(old), compare.rgb(arr))
                    problem = sidecar_problem(ref)
                    if problem is not None:  # the pixels may be right, their record is not
                        res = UpdateResult(case, f, "changed", was=problem)
                    elif identical:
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
