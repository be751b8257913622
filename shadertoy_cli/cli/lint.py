"""The ``shadertoy lint`` command: parses options, calls :mod:`shadertoy_cli.lint.engine`, prints."""

from __future__ import annotations

from typing import Any

import click

from shadertoy_cli.checks.rules import rule_list
from shadertoy_cli.cli.base import CONTEXT_SETTINGS

from shadertoy_cli.lint import glslang

from shadertoy_cli.lint import engine as lint


def _jobs(ctx: Any, param: Any, value: int | None) -> int | None:
    if value is not None and value < 1:
        raise click.BadParameter(f"must be >= 1, got {value}")
    return value


@click.command("lint", context_settings=CONTEXT_SETTINGS,
               epilog="\b\nThe site's rules (a message ends with its code; docs/lint.md has "
                      "them in full):\n" + rule_list())
@click.argument("paths", nargs=-1, required=True, metavar="PATH...")
@click.option("--format", "fmt", type=click.Choice(lint.FORMATS), default="gcc",
              show_default=True,
              help="gcc: path:line:col: error: message (editors, CI logs); json: a list of "
                   "objects; sarif: SARIF 2.1.0 (code-scanning UIs); github: workflow "
                   "annotations.")
@click.option("--strict", is_flag=True, help="Exit 1 on warnings too.")
@click.option("-j", "--jobs", type=int, callback=_jobs,
              help="glslangValidator processes to run at once (default: one per core).")
@click.option("--glslang", "glslang_path", metavar="PATH",
              help=f"The glslangValidator binary (default: ${glslang.ENV_VAR}, else the "
                   f"{glslang.EXTRA} extra's, else one beside this Python, else "
                   "glslangValidator on PATH; `shadertoy info` says which).")
@click.option("--engine", type=click.Choice(("glslang", "browser")), default="glslang",
              show_default=True,
              help="The compiler: glslangValidator with the site's rules, or a headless "
                   "Chromium's WebGL2 (ANGLE, the site's own compiler; its verdicts and words) "
                   "driven through Playwright.")
@click.option("--browser", "browser_path", metavar="PATH",
              help="The Chromium/Chrome binary for --engine browser (default: "
                   "$SHADERTOY_BROWSER, else chromium on PATH).")
@click.pass_context
def lint_command(ctx: click.Context, paths: tuple[str, ...], fmt: str, strict: bool,
                 jobs: int | None, glslang_path: str | None, engine: str,
                 browser_path: str | None) -> None:
    """Check shaders exactly as shadertoy.com compiles them.

    PATH is a .glsl file, a shader folder, a directory (searched recursively), a chapter
    name or the site's JSON (every shader in it). Every pass is assembled as the site
    assembles it and compiled with glslangValidator; the site's own rules (below) are checked
    beside it. Messages
    point at your own files and lines. Exit status: 0 clean, 1 errors (or warnings with
    --strict), 2 usage errors.
    """
    if engine == "browser":
        from shadertoy_cli.lint.browser import lint_paths_browser

        result = lint_paths_browser(paths, browser=browser_path)
    else:
        result = lint.lint_paths(paths, jobs=jobs, glslang_path=glslang_path)
    click.echo(lint.format_report(result, fmt), nl=False)
    click.echo(result.summary(), err=True)
    ctx.exit(result.exit_code(strict))
