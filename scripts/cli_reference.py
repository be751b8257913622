"""Write docs/cli.md: the --help of every command, so the reference cannot drift from the code.

`python scripts/cli_reference.py` rewrites it; tests/test_docs.py fails when it is stale.
"""

from __future__ import annotations

import sys
from pathlib import Path

import click
from click.testing import CliRunner

from shadertoy_cli.cli import cli

OUT = Path(__file__).resolve().parent.parent / "docs" / "cli.md"


def commands(group: click.Group, prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    out = [prefix]
    ctx = click.Context(group)
    for name in group.list_commands(ctx):
        cmd = group.get_command(ctx, name)
        assert cmd is not None, name
        if isinstance(cmd, click.Group):
            out += commands(cmd, prefix + (name,))
        else:
            out.append(prefix + (name,))
    return out


def reference() -> str:
    parts = ["# Command-line reference", "",
             "Generated from `--help` by `scripts/cli_reference.py`; do not edit by hand.", ""]
    runner = CliRunner()
    for path in commands(cli):
        title = " ".join(("shadertoy",) + path)
        result = runner.invoke(cli, list(path) + ["--help"], terminal_width=100)
        parts += [f"## {title}", "", "```text", result.output.rstrip(), "```", ""]
    return "\n".join(parts)


if __name__ == "__main__":
    OUT.write_text(reference(), encoding="utf-8")
    print(OUT, file=sys.stderr)
