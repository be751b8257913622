"""The results of a golden check (:class:`FrameResult`, :class:`CheckReport`) and their
Markdown report (``report.md`` in the results folder, and ``$GITHUB_STEP_SUMMARY``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from shadertoy_cli.golden import compare

from shadertoy_cli.media import output
from shadertoy_cli.errors import OutputError
from shadertoy_cli.golden.manifest import Case, FrameSpec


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


def ensure_dir(path: Path) -> Path:
    """Create a results folder (and its parents); OutputError when that fails."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(f"cannot write results: {e.strerror or e}", path=path) from None
    return path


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
    ensure_dir(results)
    path = results / "report.md"
    with output.atomic_path(path) as tmp:
        Path(tmp).write_text(markdown_report(report, results), encoding="utf-8")
    return path
