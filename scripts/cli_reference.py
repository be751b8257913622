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


#: Shell completion, which click gives every command (the variable follows the program's name).
COMPLETION = """## Shell completion

click completes commands, options and their choices for bash (4.4 or newer), zsh and fish:

```sh
eval "$(_SHADERTOY_COMPLETE=bash_source shadertoy)"    # bash: add this line to ~/.bashrc
eval "$(_SHADERTOY_COMPLETE=zsh_source shadertoy)"     # zsh: add this line to ~/.zshrc
_SHADERTOY_COMPLETE=fish_source shadertoy > ~/.config/fish/completions/shadertoy.fish  # fish
```

A shell starts faster with the script saved once than generated at each start:
`_SHADERTOY_COMPLETE=bash_source shadertoy > ~/.shadertoy-complete.bash` and
`. ~/.shadertoy-complete.bash` in `~/.bashrc` (likewise for zsh).
"""


def reference() -> str:
    parts = ["# Command-line reference", "",
             "Generated from `--help` by `scripts/cli_reference.py`; do not edit by hand.", "",
             COMPLETION]
    runner = CliRunner()
    for path in commands(cli):
        title = " ".join(("shadertoy",) + path)
        result = runner.invoke(cli, list(path) + ["--help"], terminal_width=100,
                               prog_name="shadertoy")
        parts += [f"## {title}", "", "```text", result.output.rstrip(), "```", ""]
    return "\n".join(parts)


if __name__ == "__main__":
    OUT.write_text(reference(), encoding="utf-8")
    print(OUT, file=sys.stderr)
