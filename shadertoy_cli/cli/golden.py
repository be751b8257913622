"""``shadertoy golden check`` and ``shadertoy golden update``: thin wrappers over golden.py."""

from __future__ import annotations

from pathlib import Path
import click

from shadertoy_cli.cli.base import CONTEXT_SETTINGS, Group, cluster_options, timeout_option
from shadertoy_cli.golden import check as golden
from shadertoy_cli.golden import manifest as golden_manifest
from shadertoy_cli.golden import report as golden_report


_targets = click.argument("targets", nargs=-1, metavar="[MANIFEST|DIR|CHAPTER]...")
_only = click.option("--only", multiple=True, metavar="NAME",
                     help="Only the case with this name (repeatable).")


@click.group("golden", cls=Group, context_settings=CONTEXT_SETTINGS)
def golden_group() -> None:
    """Golden-frame checks: render cases and compare them with reference PNGs.

    A target is a golden.toml, a chapter.toml (its [golden] table), a chapter name, or a
    folder: every golden.toml and every chapter.toml with a [golden] table under it, at any
    depth, as pytest finds tests (hidden folders, out, build, dist, node_modules, venv and
    golden-results are not searched). With no target: the current folder."""

@golden_group.command("check", context_settings=CONTEXT_SETTINGS)
@_targets
@_only
@click.option("--results", type=click.Path(file_okay=False, path_type=Path),
              default=golden.DEFAULT_RESULTS, show_default=True,
              help="Where failures write expected/actual/diff/triptych PNGs and report.md.")
@click.option("--save-actual", type=click.Path(file_okay=False, path_type=Path),
              help="Also write every render here, named like its reference, for review.")
@timeout_option
@click.option("-v", "--verbose", is_flag=True, help="Also list the frames that pass.")
@cluster_options("the cases")
def check(targets: tuple[str, ...], only: tuple[str, ...], results: Path,
          save_actual: Path | None, timeout: float, verbose: bool, cluster: str | None,
          workers: int | None) -> None:
    """Render every case and compare it with its reference.

    Exit status: 0 when every frame passes, 1 on a mismatch, a missing or unreadable
    reference or a shader that fails to render, 2 on a usage or manifest error."""
    cases = golden_manifest.select(golden_manifest.collect(targets or (".",)), only)

    def show(res: golden_report.FrameResult) -> None:
        if res.passed:
            if verbose:
                click.echo(f"ok       {res.case.name} {res.frame.label}")
        else:
            click.echo(res.message)

    if cluster is not None and workers is not None:
        raise click.UsageError("give --cluster (a running scheduler) or --workers (a local "
                               "cluster), not both")
    if cluster is None and workers is None:
        report = golden.check(cases, results, save_actual=save_actual, timeout=timeout,
                              on_result=show)
    else:
        from shadertoy_cli.farm.golden import cluster_cases

        with cluster_cases(cluster, workers) as runner:
            report = golden.check(cases, results, save_actual=save_actual, timeout=timeout,
                                  on_result=show, runner=runner)
    for note in report.notes:
        click.echo(note, err=True)
    n, bad = len(report.results), len(report.failed)
    if bad:
        click.echo(f"{bad} of {n} frames failed; pictures and report in {report.report}",
                   err=True)
        click.get_current_context().exit(1)
    click.echo(f"{n} frame{'s pass' if n != 1 else ' passes'}", err=True)

@golden_group.command("update", context_settings=CONTEXT_SETTINGS)
@_targets
@_only
@click.option("--force", is_flag=True,
              help="Rewrite every reference that is not pixel-identical (by default one "
                   "within tolerance is kept, so the repository does not churn).")
@timeout_option
def update(targets: tuple[str, ...], only: tuple[str, ...], force: bool,
           timeout: float) -> None:
    """Write the references of every case: the only command that writes them.

    Reports each reference it added or changed (with the metrics of the change); every
    case is rendered before anything is written."""
    cases = golden_manifest.select(golden_manifest.collect(targets or (".",)), only)
    counts: dict[str, int] = {}

    def show(res: golden.UpdateResult) -> None:
        counts[res.status] = counts.get(res.status, 0) + 1
        if res.status != "unchanged":
            click.echo(res.describe())

    golden.update(cases, force=force, timeout=timeout, on_result=show)
    for path in golden.unused_references(cases):
        click.echo(f"unused   {path} (no case checks this frame any more; delete it)",
                   err=True)
    parts = [f"{counts.get(k, 0)} {k}" for k in ("added", "changed", "kept", "unchanged")]
    click.echo(", ".join(parts), err=True)
